//! Shared builders and measurements for the analytic tests.
#![allow(dead_code)]

use cellflow::model::edit::CellSpawn;
use cellflow::model::resources::Remeshing;
use cellflow::observe::summary::slope;
use cellflow::physics::params::{CellParams, InnerTension, TensionRule, Walls};
use cellflow::solver::Method;
use cellflow::systems::simulation::{Setup, Simulation};
use glam::DVec2;
use std::f64::consts::PI;

/// One cell whose ring is `points` (CCW), with the given parameters and rule.
pub fn one_cell(
    points: Vec<DVec2>,
    params: CellParams,
    tension: TensionRule,
    remesh: Remeshing,
    walls: Option<Walls>,
) -> Setup {
    Setup {
        nodes: points
            .iter()
            .enumerate()
            .map(|(i, &p)| (i as u32, p))
            .collect(),
        cells: vec![CellSpawn {
            id: 0,
            ring: (0..points.len()).collect(),
            params,
            tension,
            polarity: 0.0,
        }],
        inner: InnerTension::SumOfRules,
        walls,
        remesh: Some(remesh),
        dt: 1e-4,
        method: Method::Explicit,
        tolerance: None,
        t0: 0.0,
        seed: 0,
        sample_interval: 0.05,
    }
}

/// A circle of radius r discretised at about `segment` length.
pub fn circle(r: f64, segment: f64) -> Vec<DVec2> {
    let n = ((2.0 * PI * r / segment).round() as usize).max(3);
    (0..n)
        .map(|k| DVec2::from_angle(2.0 * PI * k as f64 / n as f64) * r)
        .collect()
}

/// A stadium: straight part 2 lx along x, caps of radius d, at about `segment` length.
pub fn stadium(lx: f64, d: f64, segment: f64) -> Vec<DVec2> {
    let mut pts = Vec::new();
    let straight = ((2.0 * lx / segment).round() as usize).max(1);
    let cap = ((PI * d / segment).round() as usize).max(2);
    for k in 0..straight {
        pts.push(DVec2::new(-lx + 2.0 * lx * k as f64 / straight as f64, -d));
    }
    for k in 0..cap {
        let a = -0.5 * PI + PI * k as f64 / cap as f64;
        pts.push(DVec2::new(lx + d * a.cos(), d * a.sin()));
    }
    for k in 0..straight {
        pts.push(DVec2::new(lx - 2.0 * lx * k as f64 / straight as f64, d));
    }
    for k in 0..cap {
        let a = 0.5 * PI + PI * k as f64 / cap as f64;
        pts.push(DVec2::new(-lx + d * a.cos(), d * a.sin()));
    }
    pts
}

/// Steady velocity of cell 0 as the least-squares slope of its centroid over
/// [t_from, t_to], sampling after every `every` steps.
pub fn steady_velocity(sim: &mut Simulation, t_from: f64, t_to: f64) -> DVec2 {
    sim.run_until(t_from, |_| {}).expect("warm-up runs");
    let (mut t, mut x, mut y) = (Vec::new(), Vec::new(), Vec::new());
    let mut count = 0u64;
    sim.run_until(t_to, |s| {
        count += 1;
        if count.is_multiple_of(100) {
            let c = s.packed().state.cells.centroid[0];
            t.push(s.time());
            x.push(c.x);
            y.push(c.y);
        }
    })
    .expect("run completes");
    DVec2::new(slope(&t, &x).unwrap(), slope(&t, &y).unwrap())
}

/// A scene file of `scenes/`, loaded.
pub fn scene(name: &str) -> cellflow::scene::Scene {
    cellflow::scene::load(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenes")
            .join(name),
    )
    .unwrap()
}
