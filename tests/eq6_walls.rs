//! Eq. 6: the steady speed of a cell between walls at y = +-d, against Eq. 6
//! evaluated by quadrature; and the paper's claim that speed rises as d falls.

mod common;

use cellflow::analytic::{stadium_half_length, walls_speed};
use cellflow::physics::params::{CellParams, Remesh, TensionRule, Walls};
use cellflow::simulation::Simulation;
use common::{one_cell, stadium, steady_velocity};
use std::f64::consts::PI;

const A: f64 = 0.2;

fn measured_speed(d: f64, mesh_scale: f64) -> f64 {
    let remesh = Remesh {
        l_long: 0.31 * mesh_scale,
        l_short: 0.12 * mesh_scale,
    };
    let params = CellParams {
        k: 100.0,
        ..Default::default()
    };
    let shape = stadium(stadium_half_length(d, PI), d, 0.2 * mesh_scale);
    let walls = Some(Walls { d, w: 1.0 });
    let scene = one_cell(
        shape,
        params,
        TensionRule::Polar { gamma0: 1.0, a: A },
        remesh,
        walls,
    );
    let mut sim = Simulation::from_scene(&scene).unwrap();
    steady_velocity(&mut sim, 3.0, 13.0).x
}

fn error(d: f64, mesh_scale: f64) -> f64 {
    let v = measured_speed(d, mesh_scale);
    let expected = walls_speed(d, A, 1.0, PI);
    let err = v / expected - 1.0;
    println!(
        "d {d} mesh x{mesh_scale}: V {v:.4} vs Eq. 6 {expected:.4}: {:+.2}%",
        100.0 * err
    );
    err
}

#[test]
fn eq6_at_paper_mesh_and_speed_rises_as_d_falls() {
    let mut speeds = Vec::new();
    for d in [0.5, 0.7, 0.9] {
        let err = error(d, 1.0);
        assert!(err.abs() < 0.05, "d = {d}: {:+.2}%", 100.0 * err);
        speeds.push(walls_speed(d, A, 1.0, PI) * (1.0 + err));
    }
    assert!(
        speeds[0] > speeds[1] && speeds[1] > speeds[2],
        "speeds {speeds:?}"
    );
}

#[test]
fn eq6_at_half_mesh() {
    for d in [0.5, 0.7] {
        let err = error(d, 0.5);
        assert!(err.abs() < 0.015, "d = {d}: {:+.2}%", 100.0 * err);
    }
}
