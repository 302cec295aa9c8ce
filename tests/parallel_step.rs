//! A large system factorises and solves on two threads when stepped on a rayon
//! worker (`Simulation::run_until`), and the result is the same bits as
//! stepping it on one thread.

use cellflow::run::setup::simulation_from_scene;
use cellflow::scene::{Geometry, Layout, load};
use cellflow::solver::operator::{FrictionOperator, Layout as OperatorLayout};
use std::path::Path;

#[test]
fn two_threads_give_the_same_bits_as_one() {
    let mut scene = load(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenes")
            .join("fig4_cluster_n4.ron"),
    )
    .unwrap();
    scene.geometry = Geometry::Cluster {
        cells: 300,
        segment_length: 0.2,
        center: (0.0, 0.0),
        rotation: 0.0,
        layout: Layout::Voronoi { seed: 1, relax: 10 },
    };
    scene.expectations.clear();
    let mut parallel = simulation_from_scene(&scene).unwrap();
    let mut serial = simulation_from_scene(&scene).unwrap();
    let packed = &serial.engine().packed;
    let op = FrictionOperator::new(&packed.topo, OperatorLayout::for_friction(&packed.friction));
    assert!(op.is_split(), "the test needs a split elimination");

    let t_end = 200.5 * scene.integrator.dt;
    parallel.run_until(t_end, |_| {}).unwrap();
    while serial.steps() < parallel.steps() {
        serial.step().unwrap();
    }
    assert!(parallel.steps() >= 200);
    let (a, b) = (&parallel.engine().packed.pos, &serial.engine().packed.pos);
    assert_eq!(a.len(), b.len());
    for (p, q) in a.iter().zip(b) {
        assert_eq!(
            (p.x.to_bits(), p.y.to_bits()),
            (q.x.to_bits(), q.y.to_bits())
        );
    }
}
