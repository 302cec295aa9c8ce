//! Fig. 1C: a regular 40-gon under constant tension shrinks as the Lambert-W
//! solution of the continuum, and as the exact ODE of the regular N-gon
//! (derived from W and U) with first-order convergence in dt.

use cellflow::analytic::{regular_polygon_radius, shrinking_circle_radius};
use cellflow::physics::params::{CellParams, Remesh, TensionRule};
use cellflow::scene::{ExplicitCell, Geometry, Integrator, RunSettings, Scene};
use cellflow::simulation::Simulation;
use std::f64::consts::PI;

const N: usize = 40;
const MU: f64 = 0.1;

/// The regular 40-gon of radius 1 under constant tension, explicit Euler at `dt`.
fn polygon_scene(dt: f64, remesh: Option<Remesh>) -> Scene {
    let nodes = (0..N)
        .map(|k| {
            let a = 2.0 * PI * k as f64 / N as f64;
            (k as u32, a.cos(), a.sin())
        })
        .collect();
    Scene {
        params: CellParams {
            mu: MU,
            ..Default::default()
        },
        tension: TensionRule::Constant { gamma: 1.0 },
        remesh,
        integrator: Integrator {
            dt,
            ..Default::default()
        },
        run: RunSettings {
            sample_interval: 0.01,
            ..Default::default()
        },
        geometry: Geometry::Explicit {
            nodes,
            cells: vec![ExplicitCell {
                id: 0,
                nodes: (0..N as u32).collect(),
            }],
        },
        ..Default::default()
    }
}

/// Mean distance of the nodes from the cell centroid.
fn node_radius(sim: &Simulation) -> f64 {
    let p = &sim.packed().state;
    let c = cellflow::physics::geometry::polygon_area_centroid(p.pos.iter().copied()).1;
    p.pos.iter().map(|q| q.distance(c)).sum::<f64>() / p.pos.len() as f64
}

/// Largest relative error against the exact 40-gon ODE up to t_end.
fn polygon_error(dt: f64, t_end: f64) -> f64 {
    let mut sim = Simulation::from_scene(&polygon_scene(dt, None)).unwrap();
    let mut worst: f64 = 0.0;
    let mut next_check = 0.05;
    sim.run_until(t_end, |s| {
        if s.time() >= next_check - 1e-12 {
            let exact = regular_polygon_radius(s.time(), 1.0, N, 1.0, 1.0, MU);
            worst = worst.max((node_radius(s) / exact - 1.0).abs());
            next_check += 0.05;
        }
    })
    .unwrap();
    worst
}

#[test]
fn follows_the_regular_polygon_ode_with_first_order_convergence() {
    let coarse = polygon_error(1e-4, 0.4);
    let fine = polygon_error(1e-5, 0.4);
    println!("40-gon ODE error: dt 1e-4 {coarse:.3e}, dt 1e-5 {fine:.3e}");
    assert!(coarse < 3e-4, "dt 1e-4: {coarse:e}");
    let ratio = coarse / fine;
    assert!(
        (7.0..14.0).contains(&ratio),
        "first order means ~10x: got {ratio}"
    );
}

#[test]
fn follows_lambert_w_while_r_above_0_3() {
    // l_short below the side length at r = 0.3 (2 * 0.3 * sin(pi / 40) = 0.047),
    // so the polygon stays a 40-gon: see docs/model.md on the 1/N^2 effect.
    let remesh = Remesh {
        l_long: 0.31,
        l_short: 0.04,
    };
    let mut sim = Simulation::from_scene(&polygon_scene(1e-4, Some(remesh))).unwrap();
    let mut worst: f64 = 0.0;
    let mut checks = 0;
    while shrinking_circle_radius(sim.time(), 1.0, 1.0, 1.0, MU) > 0.3 {
        for _ in 0..100 {
            sim.step().unwrap();
        }
        let exact = shrinking_circle_radius(sim.time(), 1.0, 1.0, 1.0, MU);
        if exact > 0.3 {
            worst = worst.max((node_radius(&sim) / exact - 1.0).abs());
            checks += 1;
        }
    }
    println!("Lambert W: worst relative error {worst:.4} over {checks} checks");
    assert!(checks > 50);
    assert!(worst < 0.01, "worst relative error {worst}");
}
