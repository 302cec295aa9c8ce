//! Scene files, generators, round trips and `--set` on the happy path.

use std::collections::HashMap;
use std::f64::consts::PI;
use std::path::PathBuf;

use cellflow::model::edit::CellSpawn;
use cellflow::physics::mesh::{NO_CELL, Topology};
use cellflow::physics::params::{InnerTension, TensionRule};
use cellflow::scene::*;

fn scenes_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes")
}

fn scene_files() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(scenes_dir())
        .expect("scenes/ exists")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .collect();
    files.sort();
    files
}

fn cluster(cells: u32, sl: f64, layout: Layout) -> Scene {
    Scene {
        geometry: Geometry::Cluster {
            cells,
            segment_length: sl,
            center: (0.3, -0.2),
            rotation: 0.0,
            layout,
        },
        ..Scene::default()
    }
}

/// Shared segment counts per unordered pair of cells.
fn shared_pairs(topo: &Topology) -> HashMap<(u32, u32), usize> {
    let mut m = HashMap::new();
    for s in 0..topo.segments.len() {
        if topo.is_shared(s) {
            let [a, b] = topo.segment_cells[s];
            *m.entry((a.min(b), a.max(b))).or_insert(0) += 1;
        }
    }
    m
}

fn max_segment(built: &BuiltScene, topo: &Topology) -> f64 {
    let pos = built.positions();
    topo.segments
        .iter()
        .map(|&[a, b]| pos[a as usize].distance(pos[b as usize]))
        .fold(0.0, f64::max)
}

#[test]
fn every_scene_file_parses_builds_and_round_trips() {
    let files = scene_files();
    assert!(
        files.len() >= 12,
        "expected the paper's scenes, found {files:?}"
    );
    for f in files {
        let scene = load(&f).unwrap_or_else(|e| panic!("{e}"));
        let built = scene
            .build()
            .unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        assert!(!built.cells.is_empty());
        built.topology().unwrap();
        for c in 0..built.cells.len() {
            assert!(
                built.cell_area(c) > 0.0,
                "{}: cell {c} not CCW",
                f.display()
            );
        }
        let again = parse(&scene.to_ron(), "roundtrip").unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(again, scene, "{} does not round-trip", f.display());
        assert!(
            !scene.expectations.is_empty(),
            "{} has no expectations",
            f.display()
        );
        let text = std::fs::read_to_string(&f).unwrap();
        assert!(
            text.starts_with("//"),
            "{} lacks its header comment",
            f.display()
        );
    }
}

#[test]
fn scene_files_carry_the_paper_parameters() {
    let fig5 = load(&scenes_dir().join("fig5_rotation_gb10.ron")).unwrap();
    assert_eq!(fig5.inner_tension, InnerTension::PerSide { gamma_b: 1.0 });
    assert!(matches!(fig5.tension, TensionRule::Rotational { .. }));
    let fig3 = load(&scenes_dir().join("fig3a_walls.ron")).unwrap();
    let b = fig3.build().unwrap();
    let area = b.cell_area(0);
    assert!((area - PI).abs() < 0.02 * PI, "stadium area {area}");
    assert!(b.nodes.iter().all(|n| n.pos.y.abs() <= 0.7 + 1e-12));
    let va = load(&scenes_dir().join("velocity_alignment.ron"))
        .unwrap()
        .build()
        .unwrap();
    let mut phis: Vec<f64> = va.cells.iter().map(|c| c.polarity).collect();
    phis.dedup();
    assert_eq!(phis.len(), 4, "polarities must be distinct");
}

#[test]
fn default_scene_is_a_valid_four_cell_cluster() {
    let s = default_scene();
    let b = s.build().unwrap();
    assert_eq!(b.cells.len(), 4);
    assert_eq!(s.inner_tension, InnerTension::Total { gamma_b: 0.5 });
    assert_eq!(s.run.t_end, 5.0);
    assert_eq!(parse(&s.to_ron(), "default").unwrap(), s);
}

#[test]
fn clusters_are_ccw_equal_area_shared_and_fine() {
    let cases = [
        (1, Layout::Sectors),
        (2, Layout::Sectors),
        (3, Layout::Sectors),
        (4, Layout::Sectors),
        (7, Layout::Sectors),
        (10, Layout::Rings { inner: 3 }),
        (5, Layout::Rings { inner: 1 }),
        (6, Layout::Rings { inner: 2 }),
        (12, Layout::Rings { inner: 4 }),
        (2, Layout::Row),
        (3, Layout::Row),
        (4, Layout::Row),
        (10, Layout::Row),
    ];
    for sl in [0.2, 0.35] {
        for (n, layout) in cases {
            let scene = cluster(n, sl, layout);
            let b = scene
                .build()
                .unwrap_or_else(|e| panic!("{n} {layout:?}: {e}"));
            assert_eq!(b.cells.len(), n as usize);
            let topo = b.topology().unwrap();
            let total: f64 = (0..b.cells.len()).map(|c| b.cell_area(c)).sum();
            assert!((total - n as f64 * PI).abs() < 1e-9, "total area {total}");
            for c in 0..b.cells.len() {
                let a = b.cell_area(c);
                assert!(a > 0.0, "cell {c} not CCW");
                assert!(
                    (a - PI).abs() < 0.03 * PI,
                    "{n} {layout:?}: cell {c} area {a}"
                );
            }
            let longest = max_segment(&b, &topo);
            assert!(longest <= 1.5 * sl, "{n} {layout:?}: segment of {longest}");
            let pairs = shared_pairs(&topo);
            if n >= 2 {
                let connected = (0..n).all(|c| pairs.keys().any(|&(a, b)| a == c || b == c));
                assert!(
                    connected,
                    "{n} {layout:?}: a cell shares nothing: {pairs:?}"
                );
            }
            if let Layout::Sectors = layout {
                for k in 0..n {
                    let next = (k + 1) % n;
                    if n >= 2 && k != next {
                        let key = (k.min(next), k.max(next));
                        assert!(
                            pairs.get(&key).copied().unwrap_or(0) > 0,
                            "sectors {key:?} share nothing"
                        );
                    }
                }
            } else {
                // No four-way junctions: count the cells around each node.
                let mut around = vec![0; b.nodes.len()];
                for c in &b.cells {
                    for &i in &c.ring {
                        around[i] += 1;
                    }
                }
                // (Only the centre of 4+ central sectors may have more.)
                let inner = match layout {
                    Layout::Rings { inner } => inner as usize,
                    Layout::Sectors | Layout::Row | Layout::Voronoi { .. } => 0,
                };
                let big = around.iter().filter(|&&k| k > 3).count();
                let allowed = usize::from(inner > 3);
                assert!(big <= allowed, "{n} {layout:?} has a 4-way junction");
            }
        }
    }
}

#[test]
fn four_sectors_share_their_radial_lines() {
    let b = cluster(4, 0.2, Layout::Sectors).build().unwrap();
    let topo = b.topology().unwrap();
    let pairs = shared_pairs(&topo);
    // Radius 2, so each radial line is 10 segments, shared by two cells.
    assert_eq!(pairs.len(), 4);
    assert!(pairs.values().all(|&k| k == 10), "{pairs:?}");
    // Every shared segment is traversed once in each direction.
    for s in 0..topo.segments.len() {
        assert_ne!(topo.segment_cells[s][0], NO_CELL);
    }
}

#[test]
fn two_cells_sit_one_behind_the_other_in_x() {
    let b = cluster(2, 0.2, Layout::Sectors).build().unwrap();
    let pos = b.positions();
    let centroid =
        |c: &CellSpawn| c.ring.iter().map(|&i| pos[i]).sum::<glam::DVec2>() / c.ring.len() as f64;
    let (c0, c1) = (centroid(&b.cells[0]), centroid(&b.cells[1]));
    assert!((c0.x - c1.x).abs() > 1.0, "{c0} {c1}");
    assert!((c0.y - c1.y).abs() < 1e-9, "{c0} {c1}");
    // The cut is along y: every shared node has x = centre x.
    let topo = b.topology().unwrap();
    for s in (0..topo.segments.len()).filter(|&s| topo.is_shared(s)) {
        for &i in &topo.segments[s] {
            assert!((pos[i as usize].x - 0.3).abs() < 1e-9);
        }
    }
}

#[test]
fn a_row_puts_the_cells_one_behind_the_other_elongated_in_y() {
    for n in [3, 4, 10] {
        let b = cluster(n, 0.1, Layout::Row).build().unwrap();
        let pos = b.positions();
        let centroids: Vec<glam::DVec2> = b
            .cells
            .iter()
            .map(|c| c.ring.iter().map(|&i| pos[i]).sum::<glam::DVec2>() / c.ring.len() as f64)
            .collect();
        // In order along x, on the axis of the disc (centre (0.3, -0.2)).
        for w in centroids.windows(2) {
            assert!(w[1].x > w[0].x + 0.1, "{n}: {centroids:?}");
        }
        for c in &centroids {
            assert!((c.y + 0.2).abs() < 1e-9, "{n}: centroid {c}");
        }
        // The inner cells are taller (y) than wide (x); every cut is along y.
        for c in &b.cells[1..n as usize - 1] {
            let (lo, hi) = c.ring.iter().fold(
                (glam::DVec2::INFINITY, glam::DVec2::NEG_INFINITY),
                |(lo, hi), &i| (lo.min(pos[i]), hi.max(pos[i])),
            );
            let size = hi - lo;
            assert!(size.y > 1.3 * size.x, "{n}: inner cell {size}");
        }
        let topo = b.topology().unwrap();
        for s in (0..topo.segments.len()).filter(|&s| topo.is_shared(s)) {
            let [a, b] = topo.segments[s];
            let d = pos[b as usize] - pos[a as usize];
            assert!(d.x.abs() < 1e-9, "{n}: shared segment {d} is not along y");
        }
    }
}

#[test]
fn single_cell_generators() {
    let circle = Scene::default().build().unwrap();
    assert_eq!(circle.nodes.len(), 31); // round(2 pi / 0.2)
    let poly = Scene {
        geometry: Geometry::Polygon {
            n: 40,
            radius: 1.0,
            center: (1.0, 2.0),
        },
        ..Scene::default()
    }
    .build()
    .unwrap();
    assert_eq!(poly.nodes.len(), 40);
    assert!((poly.nodes[0].pos - glam::DVec2::new(2.0, 2.0)).length() < 1e-12);

    let ell = Scene {
        geometry: Geometry::Ellipse {
            semi_x: 0.5,
            semi_y: 2.0,
            segment_length: 0.2,
            center: (0.0, 0.0),
            angle: 0.0,
        },
        ..Scene::default()
    }
    .build()
    .unwrap();
    let pos = ell.positions();
    let n = pos.len();
    let lens: Vec<f64> = (0..n).map(|k| pos[k].distance(pos[(k + 1) % n])).collect();
    let (lo, hi) = lens
        .iter()
        .fold((f64::MAX, 0.0f64), |(a, b), &l| (a.min(l), b.max(l)));
    assert!(hi / lo < 1.1, "ellipse segments {lo}..{hi}");
    assert!((lens.iter().sum::<f64>() / n as f64 - 0.2).abs() < 0.02);
    assert!(ell.cell_area(0) > 0.0);
    let ymax = pos.iter().map(|p| p.y).fold(0.0, f64::max);
    assert!((ymax - 2.0).abs() < 0.01, "long axis along y");

    let st = Scene {
        geometry: Geometry::Stadium {
            half_length: 1.0,
            radius: 0.5,
            segment_length: 0.2,
            center: (0.0, 0.0),
        },
        ..Scene::default()
    }
    .build()
    .unwrap();
    let area = st.cell_area(0);
    let exact = 4.0 * 1.0 * 0.5 + PI * 0.25;
    assert!((area - exact).abs() < 0.01 * exact, "{area} vs {exact}");
    let topo = st.topology().unwrap();
    assert!(max_segment(&st, &topo) <= 0.3);
}

#[test]
fn explicit_cells_share_an_edge() {
    let src = r#"(
        version: 1,
        geometry: Explicit(
            nodes: [(10, 0.0, 0.0), (11, 1.0, 0.0), (12, 2.0, 0.0), (13, 2.0, 1.0), (14, 1.0, 1.0), (15, 0.0, 1.0)],
            cells: [(id: 5, nodes: [10, 11, 14, 15]), (id: 6, nodes: [11, 12, 13, 14])],
        ),
        cells: [(id: 6, mu: 0.5, polarity: 1.0, tension: Some(Constant(gamma: 2.0)))],
    )"#;
    let b = parse(src, "two.ron").unwrap().build().unwrap();
    assert_eq!(b.cells[1].id, 6);
    assert_eq!(b.cells[1].params.mu, 0.5);
    assert_eq!(b.cells[0].params.mu, 0.0);
    assert_eq!(b.cells[1].polarity, 1.0);
    assert_eq!(b.cells[1].tension, TensionRule::Constant { gamma: 2.0 });
    assert_eq!(b.cells[0].tension, default_tension());
    assert_eq!(b.node_index(14), Some(4));
    let topo = b.topology().unwrap();
    assert_eq!(shared_pairs(&topo).get(&(0, 1)), Some(&1));
}

#[test]
fn set_changes_nested_values() {
    let mut s = default_scene();
    s.set("params.mu", "0.25").unwrap();
    assert_eq!(s.params.mu, 0.25);
    s.set("tension.a", "0.3").unwrap();
    assert_eq!(
        s.tension,
        TensionRule::Polar {
            gamma0: 1.0,
            a: 0.3
        }
    );
    s.set("tension.Polar.gamma0", "2").unwrap();
    assert_eq!(
        s.tension,
        TensionRule::Polar {
            gamma0: 2.0,
            a: 0.3
        }
    );
    s.set("inner_tension.gamma_b", "1.0").unwrap();
    assert_eq!(s.inner_tension, InnerTension::Total { gamma_b: 1.0 });
    s.set("inner_tension", "SumOfRules").unwrap();
    assert_eq!(s.inner_tension, InnerTension::SumOfRules);
    s.set("remesh.l_long", "0.5").unwrap();
    assert_eq!(s.remesh.unwrap().l_long, 0.5);
    s.set("integrator.dt", "2e-4").unwrap();
    assert_eq!(s.integrator.dt, 2e-4);
    s.set("run.t_end", "7").unwrap();
    assert_eq!(s.run.t_end, 7.0);
    s.set("run.measure_from", "3").unwrap();
    assert_eq!(s.run.measure_from, Some(3.0));
    s.set("geometry.segment_length", "0.25").unwrap();
    s.set("geometry.cells", "3").unwrap();
    assert!(matches!(
        s.geometry,
        Geometry::Cluster {
            cells: 3,
            segment_length: 0.25,
            ..
        }
    ));
    s.set("geometry.layout.inner", "1").ok(); // Sectors has no fields: rejected, unchanged
    assert!(matches!(
        s.geometry,
        Geometry::Cluster {
            layout: Layout::Sectors,
            ..
        }
    ));
    s.set("walls.d", "0.9").unwrap();
    assert_eq!(s.walls.unwrap().d, 0.9);
    assert_eq!(s.walls.unwrap().w, 1.0);
    s.set("walls.w", "2").unwrap();
    assert_eq!(s.walls.unwrap().w, 2.0);
    s.set("seed", "42").unwrap();
    assert_eq!(s.seed, 42);
    s.set("name", "renamed").unwrap();
    assert_eq!(s.name, "renamed");
    s.validate().unwrap();

    let mut va = load(&scenes_dir().join("velocity_alignment.ron")).unwrap();
    va.set("cells[2].polarity", "1.25").unwrap();
    assert_eq!(va.cells[2].polarity, Some(1.25));
    va.set("cells[1].mu", "0.5").unwrap();
    assert_eq!(va.cells[1].mu, Some(0.5));
    va.set("tension.tau", "2").unwrap();
    assert!(matches!(va.tension, TensionRule::Aligning { tau: 2.0, .. }));
    va.validate().unwrap();
}

#[test]
fn save_atomic_writes_a_loadable_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("saved.ron");
    let mut s = default_scene();
    s.cells.push(CellOverride {
        id: 1,
        polarity: Some(0.5),
        ..CellOverride::default()
    });
    save_atomic(&s, &path).unwrap();
    save_atomic(&s, &path).unwrap(); // replaces an existing file
    assert_eq!(load(&path).unwrap(), s);
    let leftovers: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert_eq!(leftovers.len(), 1, "temporary file left behind");
}

#[test]
fn lenient_syntax_integers_bare_options_and_comments() {
    let src = "/* block */ (\n    version: 1, // line\n    params: (k: 100),\n    walls: (d: 0.7),\n    run: (measure_from: 4),\n)";
    let s = parse(src, "lenient").unwrap();
    assert_eq!(s.params.k, 100.0);
    assert_eq!(s.walls.unwrap().w, 1.0);
    assert_eq!(s.run.measure_from, Some(4.0));
    assert_eq!(parse(&s.to_ron(), "again").unwrap(), s);
}
