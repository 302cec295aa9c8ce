//! `cellflow check`: a scene's expectations evaluated on a headless run, one
//! outcome line each.

use super::headless::RunReport;
use crate::analytic::{round_cell_speed, shrinking_circle_radius, walls_speed};
use crate::physics::params::TensionRule;
use crate::scene::{Expectation, Reference, Scene};

/// The result of one expectation.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// Whether the expectation held.
    pub passed: bool,
    /// What was expected and what was measured.
    pub detail: String,
}

/// Evaluates every expectation of `scene` on the report of its run.
pub fn evaluate(scene: &Scene, report: &RunReport) -> Vec<Outcome> {
    let mut out: Vec<Outcome> = scene
        .expectations
        .iter()
        .map(|e| evaluate_one(scene, report, e))
        .collect();
    if let Some(err) = &report.summary.error {
        out.push(Outcome {
            passed: false,
            detail: format!("run finished: stopped early: {err}"),
        });
    }
    out
}

fn in_range(what: String, value: f64, min: f64, max: f64) -> Outcome {
    Outcome {
        passed: value >= min && value <= max,
        detail: format!("{what} = {value:.5} in [{min}, {max}]"),
    }
}

/// The values an expectation on "a cell, or the whole cluster" refers to.
fn subjects(
    report: &RunReport,
    cell: Option<u32>,
    of: impl Fn([f64; 2]) -> f64,
) -> Vec<(String, f64)> {
    let s = &report.summary;
    match cell {
        Some(id) => s
            .cells
            .iter()
            .filter(|c| c.id == id)
            .map(|c| (format!("cell {id}"), of(c.velocity)))
            .collect(),
        None => s
            .clusters
            .iter()
            .map(|c| (format!("cluster {}", c.cluster), of(c.velocity)))
            .collect(),
    }
}

fn all_of(name: &str, outcomes: Vec<Outcome>) -> Outcome {
    if outcomes.is_empty() {
        return Outcome {
            passed: false,
            detail: format!("{name}: nothing to measure"),
        };
    }
    Outcome {
        passed: outcomes.iter().all(|o| o.passed),
        detail: outcomes
            .iter()
            .map(|o| o.detail.clone())
            .collect::<Vec<_>>()
            .join("; "),
    }
}

fn evaluate_one(scene: &Scene, report: &RunReport, e: &Expectation) -> Outcome {
    let s = &report.summary;
    match *e {
        Expectation::Speed { cell, min, max } => all_of(
            "speed",
            subjects(report, cell, |v| v[0].hypot(v[1]))
                .into_iter()
                .map(|(who, v)| in_range(format!("speed of {who}"), v, min, max))
                .collect(),
        ),
        Expectation::VelocityX { cell, min, max } => all_of(
            "velocity x",
            subjects(report, cell, |v| v[0])
                .into_iter()
                .map(|(who, v)| in_range(format!("vx of {who}"), v, min, max))
                .collect(),
        ),
        Expectation::AngularVelocity { min, max } => all_of(
            "angular velocity",
            s.clusters
                .iter()
                .filter(|c| c.cells > 1)
                .map(|c| in_range(format!("omega of cluster {}", c.cluster), c.omega, min, max))
                .collect(),
        ),
        Expectation::StaysAttached => Outcome {
            passed: s.max_clusters == 1,
            detail: format!(
                "cells stay attached: at most {} cluster(s) at any sample",
                s.max_clusters
            ),
        },
        Expectation::SegmentLengths => Outcome {
            passed: s.remesh.out_of_bounds_steps == 0,
            detail: format!(
                "segment lengths within [l_short, l_long] after every remesh: {} step(s) out of bounds ({} refused collapses)",
                s.remesh.out_of_bounds_steps, s.remesh.refused
            ),
        },
        Expectation::Analytic {
            reference,
            tolerance,
        } => analytic(scene, report, reference, tolerance),
    }
}

fn relative(what: &str, measured: f64, expected: f64, tolerance: f64) -> Outcome {
    let err = measured / expected - 1.0;
    Outcome {
        passed: err.abs() <= tolerance,
        detail: format!(
            "{what}: measured {measured:.5}, analytic {expected:.5}, error {:+.2}% (tolerance {:.2}%)",
            100.0 * err,
            100.0 * tolerance
        ),
    }
}

fn analytic(scene: &Scene, report: &RunReport, reference: Reference, tolerance: f64) -> Outcome {
    let Some(cell) = report.summary.cells.first() else {
        return Outcome {
            passed: false,
            detail: "analytic reference: no cell".into(),
        };
    };
    let p = scene.params;
    let eta = p.eta_par;
    let not_applicable = |why: &str| Outcome {
        passed: false,
        detail: format!("{reference:?}: {why}"),
    };
    if p.eta_par != p.eta_perp {
        return not_applicable(
            "the analytic results assume isotropic friction (eta_par = eta_perp)",
        );
    }
    match reference {
        Reference::Eq5 => {
            let TensionRule::Polar { a, .. } = scene.tension else {
                return not_applicable("Eq. 5 needs the Polar tension rule");
            };
            let radius = (cell.final_area / std::f64::consts::PI).sqrt();
            relative(
                "Eq. 5 speed",
                cell.velocity[0],
                round_cell_speed(a, radius, eta, p.mu),
                tolerance,
            )
        }
        Reference::Eq6 => {
            let (TensionRule::Polar { a, .. }, Some(walls)) = (scene.tension, scene.walls) else {
                return not_applicable("Eq. 6 needs the Polar tension rule and walls");
            };
            relative(
                "Eq. 6 speed",
                cell.velocity[0],
                walls_speed(walls.d, a, eta, p.a0),
                tolerance,
            )
        }
        Reference::ShrinkingCircle => {
            let TensionRule::Constant { gamma } = scene.tension else {
                return not_applicable("the shrinking circle needs the Constant tension rule");
            };
            let r0 = report.initial_radius[0];
            let t0 = scene.run.start_time;
            let rows = report
                .simulation
                .recorder()
                .cells
                .iter()
                .filter(|s| s.cell == cell.id);
            let mut worst: (f64, f64) = (0.0, t0);
            let mut count = 0;
            for s in rows {
                let exact = shrinking_circle_radius(s.t - t0, r0, gamma, eta, p.mu);
                if exact > 0.3 * r0 {
                    let err = s.radius / exact - 1.0;
                    count += 1;
                    if err.abs() > worst.0.abs() {
                        worst = (err, s.t);
                    }
                }
            }
            Outcome {
                passed: count > 0 && worst.0.abs() <= tolerance,
                detail: format!(
                    "r(t) against Lambert W while r > 0.3 r0: worst error {:+.2}% at t = {:.3} over {count} samples (tolerance {:.2}%)",
                    100.0 * worst.0,
                    worst.1,
                    100.0 * tolerance
                ),
            }
        }
    }
}
