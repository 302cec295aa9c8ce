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
