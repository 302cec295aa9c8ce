//! The step on several threads: a tissue large enough for its pieces to run
//! in parallel gives the same bits on one, two and three threads, with
//! remeshing editing its topology on the way; a thread count of zero is
//! refused with the fix.

use cellflow::parallel::{PARALLEL_MIN_NODES, ThreadsError};
use cellflow::scene::{Geometry, Layout, Scene, load};
use cellflow::simulation::Simulation;
use std::path::Path;

/// A Voronoi cluster of 700 cells with the Fig. 4 parameters and remeshing.
fn large_cluster() -> Scene {
    let mut scene =
        load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/fig4_cluster_n10.ron"))
            .expect("scene loads");
    scene.geometry = Geometry::Cluster {
        cells: 700,
        segment_length: 0.2,
        center: (0.0, 0.0),
        rotation: 0.0,
        layout: Layout::Voronoi { seed: 3, relax: 5 },
    };
    scene.expectations.clear();
    scene
}

/// Node positions (by id) after `steps` steps on `threads` threads, and
/// the steps whose remeshing edited the topology.
fn run(scene: &Scene, threads: usize, steps: usize) -> (Vec<(u32, [u64; 2])>, u64) {
    let mut sim = Simulation::from_scene(scene)
        .expect("scene builds")
        .with_threads(threads)
        .expect("threads start");
    assert_eq!(sim.threads(), threads);
    for _ in 0..steps {
        sim.step().expect("step succeeds");
    }
    let nodes = sim
        .nodes()
        .iter()
        .map(|n| (n.id.0, [n.position.x.to_bits(), n.position.y.to_bits()]))
        .collect();
    (nodes, sim.remesh_stats().edited_steps)
}

#[test]
fn the_same_bits_on_any_number_of_threads() {
    let scene = large_cluster();
    let nodes = Simulation::from_scene(&scene).unwrap().nodes().len();
    assert!(
        nodes >= PARALLEL_MIN_NODES,
        "{nodes} nodes: too few for the step to run in parallel"
    );
    let (one, edited) = run(&scene, 1, 150);
    assert!(edited > 0, "no remesh event in the run");
    for threads in [2, 3] {
        let (many, _) = run(&scene, threads, 150);
        assert_eq!(one.len(), many.len(), "{threads} threads: node count");
        let differing = one.iter().zip(&many).filter(|(a, b)| a != b).count();
        assert_eq!(differing, 0, "{threads} threads: {differing} nodes differ");
    }
}

#[test]
fn zero_threads_is_refused_with_the_fix() {
    let mut sim = Simulation::from_scene(&cellflow::scene::default_scene()).unwrap();
    let err = sim.set_threads(0).unwrap_err();
    assert!(matches!(err, ThreadsError::Zero));
    assert!(err.to_string().contains("--threads"), "{err}");
    assert!(sim.threads() >= 1);
}
