//! Shared builders and measurements for the analytic tests.
#![allow(dead_code)]

use cellflow::observe::summary::slope;
use cellflow::physics::params::{CellParams, InnerTension, Remesh, TensionRule, Walls};
use cellflow::scene::{ExplicitCell, Geometry, Integrator, RunSettings, Scene};
use cellflow::simulation::Simulation;
use glam::DVec2;
use std::f64::consts::PI;

/// A scene of one cell whose ring is `points` (CCW), with the given
/// parameters and rule, explicit Euler at dt 1e-4, sampled every 0.05.
pub fn one_cell(
    points: Vec<DVec2>,
    params: CellParams,
    tension: TensionRule,
    remesh: Remesh,
    walls: Option<Walls>,
) -> Scene {
    Scene {
        params,
        tension,
        inner_tension: InnerTension::SumOfRules,
        walls,
        remesh: Some(remesh),
        integrator: Integrator {
            dt: 1e-4,
            ..Default::default()
        },
        run: RunSettings {
            sample_interval: 0.05,
            ..Default::default()
        },
        geometry: explicit_ring(&points),
        ..Default::default()
    }
}

/// Explicit geometry of one cell (id 0) whose ring is `points`, node ids in ring order.
pub fn explicit_ring(points: &[DVec2]) -> Geometry {
    Geometry::Explicit {
        nodes: (0..).zip(points).map(|(i, p)| (i, p.x, p.y)).collect(),
        cells: vec![ExplicitCell {
            id: 0,
            nodes: (0..points.len() as u32).collect(),
        }],
    }
}

/// Separate round cells with ids 0, 1, ..., each a regular polygon given as
/// (centre, radius, nodes); node ids count up from 0 cell by cell.
pub fn round_cells(cells: &[(DVec2, f64, u32)]) -> Geometry {
    let mut nodes = Vec::new();
    let mut rings = Vec::new();
    for (c, &(centre, r, count)) in (0u32..).zip(cells) {
        let first = nodes.len() as u32;
        for k in 0..count {
            let p = centre + r * DVec2::from_angle(2.0 * PI * k as f64 / count as f64);
            nodes.push((first + k, p.x, p.y));
        }
        rings.push(ExplicitCell {
            id: c,
            nodes: (first..first + count).collect(),
        });
    }
    Geometry::Explicit {
        nodes,
        cells: rings,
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
