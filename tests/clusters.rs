//! Cluster scenes: cells stay attached and migrate towards +x, the Eq. 13
//! cluster turns counter-clockwise, and 10^4 steps of every cluster scene keep
//! the topology valid with every segment within [l_short, l_long] after each
//! remesh, including the degenerate inner-boundary collapse of docs/model.md section 10.

mod common;

use cellflow::physics::params::InnerTension;
use cellflow::run::headless::{RunOptions, run_scene};
use cellflow::scene::Scene;
use cellflow::simulation::Simulation;
use common::scene;

#[test]
fn two_and_four_cell_clusters_stay_attached_and_move_to_plus_x() {
    for name in ["fig4_cluster_n2.ron", "fig4_cluster_n4.ron"] {
        let mut s = scene(name);
        s.run.t_end = 8.0;
        s.run.measure_from = Some(4.0);
        let report = run_scene(&s, &RunOptions::default()).unwrap();
        let sum = &report.summary;
        assert_eq!(sum.max_clusters, 1, "{name}: cells detached");
        let v = sum.clusters[0].velocity;
        println!("{name}: cluster velocity ({:.4}, {:.4})", v[0], v[1]);
        assert!(v[0] > 0.02, "{name}: vx {}", v[0]);
        assert!(v[1].abs() < 0.2 * v[0], "{name}: vy {}", v[1]);
    }
}

#[test]
fn rotational_rule_turns_the_cluster_counter_clockwise() {
    let mut s = scene("fig5_rotation_gb02.ron");
    s.run.t_end = 6.0;
    s.run.measure_from = Some(3.0);
    let report = run_scene(&s, &RunOptions::default()).unwrap();
    let c = &report.summary.clusters[0];
    println!("omega {:.4}, N_z {:.4}, zeta {:.4}", c.omega, c.n_z, c.zeta);
    assert_eq!(report.summary.max_clusters, 1);
    assert!(c.omega > 0.02, "omega {}", c.omega);
    // The cluster rotates in place: its centre barely moves.
    assert!(c.speed < 0.2 * c.omega, "centre speed {}", c.speed);
}

/// Runs `steps` steps, checking the topology after every remesh event and the
/// segment lengths after every step.
fn soak(mut s: Scene, steps: u64) {
    let remesh = s.remesh.expect("cluster scenes remesh");
    s.run.t_end = steps as f64 * s.integrator.dt;
    let mut sim = Simulation::from_scene(&s).unwrap();
    let mut last = sim.remesh_stats();
    for step in 0..steps {
        sim.step().unwrap_or_else(|e| panic!("{}: {e}", s.name));
        let stats = sim.remesh_stats();
        if stats != last {
            sim.check_topology()
                .unwrap_or_else(|e| panic!("{} step {step}: {e}", s.name));
            last = stats;
        }
        let p = &sim.packed().state;
        for &[a, b] in &p.topo.segments {
            let l = p.pos[a as usize].distance(p.pos[b as usize]);
            assert!(
                l >= remesh.l_short && l <= remesh.l_long,
                "{} step {step}: segment length {l} outside [{}, {}] ({:?})",
                s.name,
                remesh.l_short,
                remesh.l_long,
                stats
            );
        }
    }
    sim.check_topology().unwrap();
    println!("{}: {:?}", s.name, sim.remesh_stats());
}

#[test]
fn ten_thousand_steps_of_every_cluster_scene_keep_the_topology_valid() {
    for name in [
        "fig4_cluster_n2.ron",
        "fig4_cluster_n3.ron",
        "fig4_cluster_n4.ron",
        "fig4_cluster_n10.ron",
        "fig5_rotation_gb02.ron",
        "fig5_rotation_gb10.ron",
        "velocity_alignment.ron",
    ] {
        soak(scene(name), 10_000);
    }
}

#[test]
fn per_side_gamma_b_one_collapses_an_inner_boundary_safely() {
    // docs/model.md section 10: with gamma_b = 1 per side, the quadrant N = 4 migration
    // layout shrinks an inner boundary between two junctions to nothing.
    let mut s = scene("fig4_cluster_n4.ron");
    s.inner_tension = InnerTension::PerSide { gamma_b: 1.0 };
    soak(s, 20_000);
}
