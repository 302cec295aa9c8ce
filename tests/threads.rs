//! The step on several threads: a tissue whose solve splits into parallel
//! pieces gives the same bits stepped on the calling thread and on pools of
//! one, two and three threads (where the pieces run in parallel), with
//! remeshing editing its topology on the way; a simulation's own thread
//! setting gives the same bits too; a thread count of zero is refused with
//! the fix.

use cellflow::parallel::ThreadsError;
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

/// Node positions (by id) after `steps` steps of `sim`, each step run by
/// `on`, and the steps whose remeshing edited the topology.
fn run(
    mut sim: Simulation,
    steps: usize,
    on: impl Fn(&mut (dyn FnMut() + Send)),
) -> (Vec<(u32, [u64; 2])>, u64) {
    for _ in 0..steps {
        on(&mut || sim.step().expect("step succeeds"));
    }
    let nodes = sim
        .nodes()
        .iter()
        .map(|n| (n.id.0, [n.position.x.to_bits(), n.position.y.to_bits()]))
        .collect();
    (nodes, sim.remesh_stats().edited_steps)
}

/// Whether two runs' nodes are the same bits.
fn assert_same(a: &[(u32, [u64; 2])], b: &[(u32, [u64; 2])], what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: node count");
    let differing = a.iter().zip(b).filter(|(a, b)| a != b).count();
    assert_eq!(differing, 0, "{what}: {differing} nodes differ");
}

#[test]
fn the_same_bits_on_any_number_of_threads() {
    let scene = large_cluster();
    let sim = || Simulation::from_scene(&scene).expect("scene builds");
    let (calling, edited) = run(sim(), 150, |step| step());
    assert!(edited > 0, "no remesh event in the run");
    for threads in [1, 2, 3] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let (on_pool, _) = run(sim(), 150, |step| pool.install(&mut *step));
        assert_same(&calling, &on_pool, &format!("a pool of {threads}"));
    }
    let with_setting = sim().with_threads(2).expect("threads start");
    assert_eq!(with_setting.threads(), 2);
    let (set, _) = run(with_setting, 150, |step| step());
    assert_same(&calling, &set, "with_threads(2)");
}

#[test]
fn zero_threads_is_refused_with_the_fix() {
    let mut sim = Simulation::from_scene(&cellflow::scene::default_scene()).unwrap();
    let err = sim.set_threads(0).unwrap_err();
    assert!(matches!(err, ThreadsError::Zero));
    assert!(err.to_string().contains("--threads"), "{err}");
    assert!(sim.threads() >= 1);
}
