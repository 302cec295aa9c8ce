//! Differential adhesion (docs/model.md section 14): cell kinds, the
//! inner-boundary tension of each pair of kinds and the free-surface tension
//! of each kind reach the segments, can be set live, are refused with located
//! errors when wrong, and make two kinds sort out where equal tensions do not.

use cellflow::observe::measures::heterotypic_share;
use cellflow::physics::mesh::NO_CELL;
use cellflow::scene::{Scene, load, parse};
use cellflow::simulation::Simulation;
use std::path::Path;

/// Three sector cells: cell 0 of kind "a", cells 1 and 2 of kind "b"; kind
/// "b" has free tension 3, cell 2 its own 4; a-b boundaries gamma_b 2,
/// the others the convention's 0.5.
fn three_cells(convention: &str) -> String {
    format!(
        r#"(
    version: 1,
    tension: Constant(gamma: 1.0),
    inner_tension: {convention}(gamma_b: 0.5),
    kinds: [(name: "a"), (name: "b", tension: Some(Constant(gamma: 3.0)))],
    boundary_tensions: [(kinds: ("b", "a"), gamma_b: 2.0)],
    geometry: Cluster(cells: 3, segment_length: 0.2),
    cells: [
        (id: 0, kind: Some("a")),
        (id: 1, kind: Some("b")),
        (id: 2, kind: Some("b"), tension: Some(Constant(gamma: 4.0))),
    ],
)"#
    )
}

/// Every distinct segment tension of the current state, by the kinds of the
/// cells on its sides (`None` for the free side).
fn tensions(sim: &mut Simulation) -> Vec<((u32, Option<u32>), f64)> {
    sim.evaluate_now();
    let view = sim.packed();
    let state = view.state;
    let mut out: Vec<((u32, Option<u32>), f64)> = Vec::new();
    for (s, &[c0, c1]) in state.topo.segment_cells.iter().enumerate() {
        let id = |c: u32| view.cell_ids[c as usize];
        let mut key = (id(c0), (c1 != NO_CELL).then(|| id(c1)));
        if let (a, Some(b)) = key
            && b < a
        {
            key = (b, Some(a));
        }
        let g = state.gamma[s];
        match out.iter().find(|(k, _)| *k == key) {
            Some(&(_, seen)) => assert_eq!(seen, g, "segments between {key:?} differ"),
            None => out.push((key, g)),
        }
    }
    out.sort_by_key(|(k, _)| *k);
    out
}

#[test]
fn pair_and_kind_tensions_reach_their_segments() {
    let scene = parse(&three_cells("Total"), "t.ron").expect("scene parses");
    let mut sim = Simulation::from_scene(&scene).expect("scene builds");
    let want = vec![
        ((0, None), 1.0),    // kind a: the scene's rule
        ((0, Some(1)), 2.0), // a-b: the pair's gamma_b
        ((0, Some(2)), 2.0),
        ((1, None), 3.0),    // kind b: the kind's rule
        ((1, Some(2)), 0.5), // b-b: the convention's
        ((2, None), 4.0),    // the cell's own rule beats its kind's
    ];
    assert_eq!(tensions(&mut sim), want);

    let scene = parse(&three_cells("PerSide"), "t.ron").expect("scene parses");
    let mut sim = Simulation::from_scene(&scene).expect("scene builds");
    let doubled: Vec<_> = want
        .iter()
        .map(|&(k, g)| (k, if k.1.is_some() { 2.0 * g } else { g }))
        .collect();
    assert_eq!(
        tensions(&mut sim),
        doubled,
        "PerSide: both sides give gamma_b"
    );
}

#[test]
fn kinds_and_pair_tensions_can_be_set_while_running() {
    let scene = parse(&three_cells("Total"), "t.ron").expect("scene parses");
    let mut sim = Simulation::from_scene(&scene).expect("scene builds");
    sim.step().expect("a step");
    sim.set("boundary_tensions[0].gamma_b", "0.8").expect("set");
    let t = tensions(&mut sim);
    assert!(t.contains(&((0, Some(1)), 0.8)), "{t:?}");
    sim.set("cells[1].kind", "a").expect("set");
    let t = tensions(&mut sim);
    assert!(t.contains(&((0, Some(1)), 0.5)), "now a-a: {t:?}");
    assert!(t.contains(&((1, None), 1.0)), "kind a's rule: {t:?}");
    assert!(t.contains(&((1, Some(2)), 0.8)), "now a-b: {t:?}");
    let e = sim.set("cells[1].kind", "c").expect_err("no kind c");
    assert!(e.to_string().contains("there is no kind `c`"), "{e}");
    sim.step()
        .expect("the simulation goes on after a refused value");
}

#[test]
fn kinds_survive_a_save_and_load() {
    let scene = parse(&three_cells("Total"), "t.ron").expect("scene parses");
    let sim = Simulation::from_scene(&scene).expect("scene builds");
    let saved = sim.to_scene();
    let text = ron::ser::to_string_pretty(&saved, Default::default()).expect("writes");
    let back: Scene = parse(&text, "saved.ron").expect("reads back");
    assert_eq!(back.kinds, scene.kinds);
    assert_eq!(back.boundary_tensions, scene.boundary_tensions);
    let kind_of = |s: &Scene, id: u32| {
        s.cells
            .iter()
            .find(|o| o.id == id)
            .and_then(|o| o.kind.clone())
    };
    for id in 0..3 {
        assert_eq!(kind_of(&back, id), kind_of(&scene, id), "cell {id}");
    }
}

/// The error of `text` with `from` replaced by `to`: file:line, path, hint.
fn error_of(from: &str, to: &str) -> String {
    let text = three_cells("Total").replacen(from, to, 1);
    assert_ne!(text, three_cells("Total"), "`{from}` is in the scene");
    parse(&text, "t.ron")
        .expect_err("the scene is refused")
        .to_string()
}

#[test]
fn wrong_kinds_are_refused_with_their_line() {
    let e = error_of(r#"(id: 1, kind: Some("b"))"#, r#"(id: 1, kind: Some("x"))"#);
    assert!(e.starts_with("t.ron:10:"), "{e}");
    assert!(e.contains("`cells[1].kind`") && e.contains("there is no kind `x`"));
    assert!(e.contains("write one of `a`, `b`"), "{e}");

    let e = error_of(r#"("b", "a")"#, r#"("b", "z")"#);
    assert!(e.starts_with("t.ron:6:"), "{e}");
    assert!(e.contains("boundary_tensions[0].kinds"), "{e}");

    let e = error_of(
        "gamma_b: 2.0",
        "gamma_b: 2.0), (kinds: (\"a\", \"b\"), gamma_b: 1.0",
    );
    assert!(
        e.contains("already has a tension in boundary_tensions[0]"),
        "{e}"
    );

    let e = error_of(r#"(name: "b", "#, r#"(name: "a", "#);
    assert!(e.starts_with("t.ron:5:"), "{e}");
    assert!(
        e.contains("kind `a` is already declared by kinds[0]"),
        "{e}"
    );

    let e = error_of("Total(gamma_b: 0.5)", "SumOfRules");
    assert!(e.contains("need a fixed inner-tension convention"), "{e}");
    assert!(
        e.contains("Total(gamma_b: 0.5)"),
        "the hint shows a fix: {e}"
    );
}

fn sorting_scene() -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/two_kinds_sorting.ron");
    let mut scene = load(&path).expect("scene file loads");
    scene.expectations.clear();
    scene.run.t_end = 2.0;
    scene
}

/// The dark kind's (index 2) share of the free-surface length.
fn dark_surface_share(sim: &Simulation) -> f64 {
    let state = sim.packed().state;
    let (mut dark, mut all) = (0.0, 0.0);
    for (&[c0, c1], &l) in state.topo.segment_cells.iter().zip(&state.segs.length) {
        if c1 == NO_CELL {
            all += l;
            if state.kind[c0 as usize] == 2 {
                dark += l;
            }
        }
    }
    dark / all
}

/// The heterotypic share and the dark share of the free surface at t = 0
/// and at the end of the run, and the exchanges made.
fn shares_over_run(scene: &Scene) -> ([f64; 2], [f64; 2], u64) {
    let mut sim = Simulation::from_scene(scene).expect("scene builds");
    sim.evaluate_now();
    let shares = |sim: &Simulation| {
        [
            heterotypic_share(sim.packed().state),
            dark_surface_share(sim),
        ]
    };
    let first = shares(&sim);
    sim.run_until(scene.run.t_end, |_| {}).expect("runs");
    (
        first,
        shares(&sim),
        sim.events().counts().neighbour_exchanges,
    )
}

#[test]
fn differential_adhesion_sorts_and_engulfs_and_equal_tensions_do_not() {
    let scene = sorting_scene();
    let (first, last, exchanges) = shares_over_run(&scene);
    assert!(
        (0.4..0.55).contains(&first[0]),
        "the kinds start mixed: {first:?}"
    );
    assert!(
        last[0] < 0.7 * first[0],
        "differential adhesion sorts: {first:?} -> {last:?}"
    );
    assert!(
        last[1] < 0.5 * first[1],
        "the light cells, of the lower free tension, engulf the dark ones: {first:?} -> {last:?}"
    );
    assert!(exchanges >= 5, "by neighbour exchange: {exchanges}");

    // The same cells with the kinds' tensions made equal.
    let mut control = scene;
    control
        .set("boundary_tensions[0].gamma_b", "0.3")
        .expect("set");
    control.set("kinds[1].tension.gamma", "1.0").expect("set");
    let (first, control_last, _) = shares_over_run(&control);
    assert!(
        control_last[0] > 0.9 * first[0],
        "equal tensions leave the kinds mixed: {first:?} -> {control_last:?}"
    );
    assert!(
        control_last[1] > 0.9 * first[1],
        "and the dark cells at the surface: {first:?} -> {control_last:?}"
    );
}
