use cellflow::scene::*;
#[test]
fn scratch() {
    let s = default_scene();
    println!("{}", s.to_ron());
    for src in [
        "(version: 1, params: (mux: 1.0))",
        "(version: 1, params: (mu: \"a\"))",
        "(version: 1,\n tension: Polr(gamma0: 1.0, a: 0.1))",
        "(version: 1,\n tension: Polar(gamma0: 1.0))",
        "(version: 1,\n geometry: Circle(radius: 1.0, segment_length: 0.2, centre: (0.0, 0.0)))",
        "(version: 1,\n params: (mu: 1.0 k: 2.0))",
        "(version: 1,\n run: (t_end: 1.0),\n foo: 3)",
        "(version: 1,\n params: (mu: -1.0))",
        "(version: 2,\n params: (mu: -1.0))",
        "(version: 1,\n walls: Some((d: 0.0)))",
    ] {
        match parse(src, "x.ron") {
            Ok(_) => println!("OK"),
            Err(e) => println!("{e}\n   {:?}", e),
        }
    }
}
