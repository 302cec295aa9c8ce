//! Eq. 5: the steady speed of the round cell with the polar rule,
//! V = a / (eta R (1 + 2 mu / (eta R^2))), at the paper's remesh lengths and at
//! half of them.

mod common;

use cellflow::analytic::round_cell_speed;
use cellflow::physics::params::{CellParams, Remesh, TensionRule};
use cellflow::simulation::Simulation;
use common::{circle, one_cell, steady_velocity};

/// Relative error of the measured speed against Eq. 5.
fn speed_error(a: f64, mu: f64, mesh_scale: f64) -> f64 {
    let remesh = Remesh {
        l_long: 0.31 * mesh_scale,
        l_short: 0.12 * mesh_scale,
    };
    let params = CellParams {
        k: 100.0,
        mu,
        ..Default::default()
    };
    let scene = one_cell(
        circle(1.0, 0.2 * mesh_scale),
        params,
        TensionRule::Polar { gamma0: 1.0, a },
        remesh,
        None,
    );
    let mut sim = Simulation::from_scene(&scene).unwrap();
    let v = steady_velocity(&mut sim, 3.0, 15.0);
    // R from the actual area (K = 100 keeps it within ~0.1% of A0).
    let radius = (sim.packed().state.cells.area[0] / std::f64::consts::PI).sqrt();
    let expected = round_cell_speed(a, radius, 1.0, mu);
    assert!(
        v.y.abs() < 1e-3 * expected.max(1e-3) + 1e-4,
        "drift across x: {}",
        v.y
    );
    let err = v.x / expected - 1.0;
    println!(
        "a {a} mu {mu} mesh x{mesh_scale}: V {:.5} vs Eq. 5 {expected:.5}: {:+.2}%",
        v.x,
        100.0 * err
    );
    err
}

#[test]
fn eq5_polarity_strength_at_paper_mesh() {
    for (a, tol) in [(0.05, 0.06), (0.1, 0.03), (0.2, 0.03)] {
        let err = speed_error(a, 0.0, 1.0);
        assert!(err.abs() < tol, "a = {a}: {:+.2}%", 100.0 * err);
    }
}

#[test]
fn eq5_viscosity_at_paper_mesh() {
    for mu in [0.1, 0.5, 1.0] {
        let err = speed_error(0.1, mu, 1.0);
        assert!(err.abs() < 0.03, "mu = {mu}: {:+.2}%", 100.0 * err);
    }
}

#[test]
fn eq5_at_half_mesh() {
    for (a, mu) in [
        (0.05, 0.0),
        (0.1, 0.0),
        (0.2, 0.0),
        (0.1, 0.1),
        (0.1, 0.5),
        (0.1, 1.0),
    ] {
        let err = speed_error(a, mu, 0.5);
        assert!(err.abs() < 0.02, "a = {a}, mu = {mu}: {:+.2}%", 100.0 * err);
    }
}

/// Eq. 11: in the steady state the turnover-weighted position integral of the
/// surface equals the cell velocity (the round cell, mu = 0).
#[test]
fn eq11_turnover_velocity_equals_the_cell_velocity() {
    use cellflow::run::headless::{RunOptions, run_scene};
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/fig2a_round_cell.ron");
    let mut scene = cellflow::scene::load(&path).unwrap();
    scene.run.t_end = 6.0;
    scene.run.measure_from = Some(3.0);
    let report = run_scene(&scene, &RunOptions::default()).unwrap();
    let cell = &report.summary.cells[0];
    let (v, turnover) = (cell.velocity[0], cell.turnover_velocity[0]);
    println!("Eq. 11: turnover {turnover:.5} vs centroid slope {v:.5}");
    assert!(
        (turnover / v - 1.0).abs() < 0.01,
        "turnover {turnover} vs velocity {v}"
    );
    assert!(cell.turnover_velocity[1].abs() < 0.01 * v);
}

/// The round cell of Fig. 2A (a 0.1, mu 0) run into its steady state, with
/// `each` called at `instants` times 0.05 apart from t = 6 on, skipping any
/// instant within 100 steps of a remesh edit (new nodes start at rest).
fn steady_round_cell(instants: usize, mut each: impl FnMut(&Simulation)) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/fig2a_round_cell.ron");
    let mut scene = cellflow::scene::load(&path).unwrap();
    scene.expectations.clear();
    let mut sim = Simulation::from_scene(&scene).unwrap();
    while sim.time() < 6.0 {
        sim.step().unwrap();
    }
    let mut seen = 0;
    while seen < instants {
        let generation = sim.packed().topology_generation;
        for _ in 0..500 {
            sim.step().unwrap();
        }
        if sim.packed().topology_generation == generation {
            each(&sim);
            seen += 1;
        }
    }
}

/// Eq. 10: in the steady state the turnover J = rho0 (dl/dt) / l integrates
/// to zero over the surface, i.e. the outer length rates sum to dL/dt = 0,
/// while each segment's rate is of the size of V / R. Measured: the sum is
/// 1-2.4e-3 of the sum of magnitudes, positive: the perimeter grows back
/// slowly between the remesh collapses that shorten it.
#[test]
fn eq10_the_turnover_integrates_to_zero() {
    use cellflow::physics::kinematics::length_rates;
    let mut rates = Vec::new();
    steady_round_cell(10, |sim| {
        let p = sim.packed();
        length_rates(&p.state.topo, &p.state.segs, p.velocity, &mut rates);
        let net: f64 = rates.iter().sum();
        let gross: f64 = rates.iter().map(|r| r.abs()).sum();
        println!("Eq. 10: sum of dl/dt {net:+.3e}, sum of |dl/dt| {gross:.3e}");
        assert!(gross > 0.1, "no surface turnover: {gross}");
        assert!(net.abs() < 5e-3 * gross, "net turnover {net} of {gross}");
    });
}

/// Eq. 12: the steady surface velocity of the round cell is
/// v(theta) = (a / (eta R)) (cos 2 theta, sin 2 theta), theta the node's angle
/// about the centroid from +x: the front moves at +V, the sides at -V. Each
/// node stands for half of each of its segments (the nodes bunch at the rear).
#[test]
fn eq12_the_surface_velocity_profile() {
    let (mut sq, mut length) = (0.0, 0.0);
    let mut harmonic = [0.0; 2];
    steady_round_cell(10, |sim| {
        let p = sim.packed();
        let s = p.state;
        let centre = s.cells.centroid[0];
        let radius = (s.cells.area[0] / std::f64::consts::PI).sqrt();
        let v0 = round_cell_speed(0.1, radius, 1.0, 0.0);
        let mut share = vec![0.0; s.pos.len()];
        for (&[a, b], &l) in s.topo.segments.iter().zip(&s.segs.length) {
            share[a as usize] += 0.5 * l;
            share[b as usize] += 0.5 * l;
        }
        let perimeter: f64 = share.iter().sum();
        for ((x, v), w) in s.pos.iter().zip(p.velocity).zip(&share) {
            let theta = (*x - centre).to_angle();
            let expected = v0 * glam::DVec2::from_angle(2.0 * theta);
            sq += w * ((*v - expected).length() / v0).powi(2);
            length += w;
            // The cos 2 theta and sin 2 theta content of vx and vy, over V.
            harmonic[0] += 2.0 * w * v.x * (2.0 * theta).cos() / (perimeter * v0);
            harmonic[1] += 2.0 * w * v.y * (2.0 * theta).sin() / (perimeter * v0);
        }
    });
    let rms = (sq / length).sqrt();
    let h = harmonic.map(|h| h / 10.0);
    println!(
        "Eq. 12: rms |v - v_Eq12| / V = {rms:.4}; cos 2theta of vx {:.4}, sin 2theta of vy {:.4} (Eq. 12: 1)",
        h[0], h[1]
    );
    for k in h {
        assert!((k - 1.0).abs() < 0.05, "harmonic {k}");
    }
    assert!(rms < 0.2, "rms deviation {rms}");
}
