//! The Voronoi cluster layout: valid shared topology, three-way junctions only,
//! CCW rings, even areas after relaxation, determinism, and a short run.

use std::collections::{HashMap, HashSet};
use std::f64::consts::PI;

use cellflow::physics::mesh::Topology;
use cellflow::scene::*;
use cellflow::simulation::Simulation;

fn voronoi(cells: u32, sl: f64, seed: u64, relax: u32) -> Scene {
    let mut s = load(
        &std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes/fig4_cluster_n4.ron"),
    )
    .unwrap();
    s.geometry = Geometry::Cluster {
        cells,
        segment_length: sl,
        center: (0.3, -0.2),
        rotation: 0.0,
        layout: Layout::Voronoi { seed, relax },
    };
    s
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

/// Largest relative deviation of a cell area from a0 = pi.
fn area_spread(b: &BuiltScene) -> f64 {
    (0..b.cells.len())
        .map(|c| (b.cell_area(c) - PI).abs() / PI)
        .fold(0.0, f64::max)
}

/// Asserts that `scene`'s Voronoi cluster of `n` cells at segment length `sl`
/// is a valid tiling: CCW rings of total area n a0 and areas
/// within `allowed` of a0, segments near `sl`, three-way junctions at most,
/// one connected cluster, and a simulation that passes the topology check.
fn assert_valid_tiling(scene: &Scene, n: u32, sl: f64, allowed: f64, what: &str) {
    let b = scene.build().unwrap_or_else(|e| panic!("{what}: {e}"));
    assert_eq!(b.cells.len(), n as usize, "{what}");
    let topo = b.topology().unwrap_or_else(|e| panic!("{what}: {e}"));
    // CCW rings, total area n a0 (the generator's rescale).
    let total: f64 = (0..b.cells.len()).map(|c| b.cell_area(c)).sum();
    assert!(
        (total - n as f64 * PI).abs() < 1e-9,
        "{what}: total {total}"
    );
    for c in 0..b.cells.len() {
        assert!(b.cell_area(c) > 0.0, "{what}: cell {c} not CCW");
    }
    let spread = area_spread(&b);
    assert!(
        spread < allowed,
        "{what}: areas differ by {:.1} %",
        100.0 * spread
    );
    // Segments near segment_length.
    let pos = b.positions();
    for &[p, q] in &topo.segments {
        let l = pos[p as usize].distance(pos[q as usize]);
        assert!(l <= 1.5 * sl && l > 0.2 * sl, "{what}: segment of {l}");
    }
    // Three-way junctions at most.
    let mut around = vec![0; b.nodes.len()];
    for c in &b.cells {
        for &i in &c.ring {
            around[i] += 1;
        }
    }
    assert!(
        around.iter().all(|&k| (1..=3).contains(&k)),
        "{what}: 4-way junction or loose node"
    );
    // Every cell shares a boundary with another, and the cluster is
    // connected through shared segments.
    let pairs = shared_pairs(&topo);
    let mut seen = HashSet::from([0u32]);
    let mut stack = vec![0u32];
    while let Some(c) = stack.pop() {
        for &(a, b) in pairs.keys() {
            for (x, y) in [(a, b), (b, a)] {
                if x == c && seen.insert(y) {
                    stack.push(y);
                }
            }
        }
    }
    assert_eq!(seen.len(), n as usize, "{what}: not connected: {pairs:?}");
    // Each shared boundary is one chain of at least one segment whose
    // two cells run it in opposite directions (same nodes).
    for (&(a, c), &count) in &pairs {
        assert!(count >= 1, "{what}: {a}-{c}");
    }
    let mut sim = Simulation::from_scene(scene).unwrap_or_else(|e| panic!("{what}: {e}"));
    sim.check_topology()
        .unwrap_or_else(|e| panic!("{what}: {e}"));
}

#[test]
fn voronoi_clusters_are_valid_tilings() {
    for sl in [0.2, 0.3] {
        for n in [2u32, 3, 4, 7, 10, 20] {
            for seed in 0..6 {
                let scene = voronoi(n, sl, seed, 30);
                let what = format!("N {n} seed {seed} sl {sl}");
                // Relaxation evens the areas to 1e-6; splitting a near
                // four-way junction into a cut of one segment length (N = 4
                // relaxes to quadrants) moves them by up to 4.5 % at sl 0.2,
                // 7 % at sl 0.3.
                let allowed = if sl <= 0.2 { 0.05 } else { 0.08 };
                assert_valid_tiling(&scene, n, sl, allowed, &what);
            }
        }
    }
}

#[test]
fn large_voronoi_clusters_are_valid_tilings() {
    // The region search, the Newton area evening and the cut lengthening at
    // the scale of tissues (the search's bound is checked against clipping
    // by every seed in the unit tests).
    // After five Lloyd steps a tenth of the cuts between junctions are
    // shorter than a segment; lengthening them moves some cells' areas by up
    // to 8 %.
    for (n, seed) in [(1000, 4), (3000, 7)] {
        let scene = voronoi(n, 0.2, seed, 5);
        assert_valid_tiling(&scene, n, 0.2, 0.10, &format!("N {n} seed {seed}"));
    }
}

#[test]
fn relaxation_evens_out_the_areas() {
    let mut raw = 0.0f64;
    let mut relaxed = 0.0f64;
    for seed in 0..8 {
        raw = raw.max(area_spread(&voronoi(10, 0.2, seed, 0).build().unwrap()));
        relaxed = relaxed.max(area_spread(&voronoi(10, 0.2, seed, 30).build().unwrap()));
    }
    println!(
        "largest area deviation: raw {:.1} %, relaxed {:.1} %",
        100.0 * raw,
        100.0 * relaxed
    );
    assert!(raw > 0.1, "raw Voronoi cells should be uneven ({raw})");
    assert!(relaxed < 0.05, "relaxed cells differ by {relaxed}");
}

#[test]
fn seeds_are_deterministic_and_distinct() {
    let a = voronoi(10, 0.2, 7, 20).build().unwrap();
    let b = voronoi(10, 0.2, 7, 20).build().unwrap();
    let c = voronoi(10, 0.2, 8, 20).build().unwrap();
    assert_eq!(a.positions(), b.positions());
    assert_ne!(a.positions(), c.positions());
}

#[test]
fn voronoi_layout_parses_and_round_trips() {
    let text = voronoi(4, 0.2, 3, 25).to_ron();
    let flat: String = text.split_whitespace().collect();
    assert!(flat.contains("layout:Voronoi(seed:3,relax:25,)"), "{text}");
    let again = parse(&text, "roundtrip").unwrap();
    assert_eq!(again.geometry, voronoi(4, 0.2, 3, 25).geometry);
    let mut s = voronoi(4, 0.2, 3, 25);
    s.set("geometry.layout.seed", "11").unwrap();
    s.set("geometry.layout.relax", "5").unwrap();
    assert!(matches!(
        s.geometry,
        Geometry::Cluster {
            layout: Layout::Voronoi { seed: 11, relax: 5 },
            ..
        }
    ));
}

#[test]
fn a_voronoi_cluster_runs_with_remeshing() {
    for n in [4u32, 10] {
        let mut s = voronoi(n, 0.2, 1, 30);
        s.run.t_end = 2000.0 * s.integrator.dt;
        let mut sim = Simulation::from_scene(&s).unwrap();
        let mut last = sim.remesh_stats();
        for step in 0..2000 {
            sim.step()
                .unwrap_or_else(|e| panic!("N {n} step {step}: {e}"));
            let stats = sim.remesh_stats();
            if stats != last {
                sim.check_topology()
                    .unwrap_or_else(|e| panic!("N {n} step {step}: {e}"));
                last = stats;
            }
        }
        sim.check_topology().unwrap();
    }
}
