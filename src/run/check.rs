//! `cellflow check`: a scene's expectations evaluated on a headless run, one
//! outcome line each.

use super::headless::RunReport;
use super::record::{Record, Tolerances, record_path};
use crate::analytic::{round_cell_speed, shrinking_circle_radius, walls_speed};
use crate::physics::params::TensionRule;
use crate::scene::{Expectation, Reference, Scene};
use std::path::Path;

/// The result of one expectation.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// Whether the expectation held.
    pub passed: bool,
    /// What was expected and what was measured.
    pub detail: String,
}

/// Evaluates every expectation of `scene` on the report of its run;
/// `scene_path` (the scene's file, if it has one) locates its record.
pub fn evaluate(scene: &Scene, report: &RunReport, scene_path: Option<&Path>) -> Vec<Outcome> {
    let mut out: Vec<Outcome> = scene
        .expectations
        .iter()
        .map(|e| evaluate_one(scene, report, e, scene_path))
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

fn at_least(what: &str, count: u64, min: u64) -> Outcome {
    Outcome {
        passed: count >= min,
        detail: format!("{what}: {count} (at least {min})"),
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

fn evaluate_one(
    scene: &Scene,
    report: &RunReport,
    e: &Expectation,
    scene_path: Option<&Path>,
) -> Outcome {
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
        Expectation::EndsAttached => Outcome {
            passed: s.clusters.len() == 1,
            detail: format!(
                "cells end attached: {} cluster(s) at the end",
                s.clusters.len()
            ),
        },
        Expectation::EndsApart => Outcome {
            passed: s.clusters.len() >= 2,
            detail: format!(
                "cells end apart: {} cluster(s) at the end",
                s.clusters.len()
            ),
        },
        Expectation::Attaches => at_least("attachments", s.events.attachments, 1),
        Expectation::Detaches => at_least("detachments", s.events.detachments, 1),
        Expectation::Rearranges { min } => {
            at_least("neighbour exchanges", s.events.neighbour_exchanges, min)
        }
        Expectation::Sorts { min_drop } => {
            let [first, last] = s.heterotypic_share;
            let drop = if first > 0.0 { 1.0 - last / first } else { 0.0 };
            Outcome {
                passed: first > 0.0 && drop >= min_drop,
                detail: format!(
                    "heterotypic boundary share {first:.3} -> {last:.3}: fell by {:.0} % (at least {:.0} %)",
                    100.0 * drop,
                    100.0 * min_drop
                ),
            }
        }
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
        Expectation::MatchesRecord {
            ref file,
            tolerance,
            ref quantities,
            ref exclude,
            until,
        } => {
            let tol = Tolerances {
                default: tolerance,
                per_quantity: quantities,
                exclude,
                until,
            };
            matches_record(report, scene_path, file.as_deref(), &tol)
        }
    }
}

/// The run against its record: the first divergence, or how much matched.
fn matches_record(
    report: &RunReport,
    scene_path: Option<&Path>,
    file: Option<&str>,
    tol: &Tolerances,
) -> Outcome {
    let failed = |detail: String| Outcome {
        passed: false,
        detail,
    };
    let Some(scene_path) = scene_path else {
        return failed("matches record: the scene has no file to find its record beside".into());
    };
    let path = record_path(scene_path, file);
    let recorded = match Record::load(&path) {
        Ok(r) => r,
        Err(e) => {
            return failed(format!(
                "matches record: {e} (write it with `cellflow check --record {}`)",
                scene_path.display()
            ));
        }
    };
    let now = Record::of_run(report);
    let c = recorded.compare(&now, report.summary.final_time, tol);
    let short = if c.beyond_run > 0 {
        format!(
            "; {} recorded values after t = {} not compared",
            c.beyond_run, report.summary.final_time
        )
    } else {
        String::new()
    };
    match c.first {
        Some(first) => failed(format!(
            "matches record {}: {first}; {} of {} values diverge{short}",
            path.display(),
            c.diverged,
            c.compared
        )),
        None => Outcome {
            passed: c.compared > 0,
            detail: format!(
                "matches record {}: {} values within tolerance{short}",
                path.display(),
                c.compared
            ),
        },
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

/// A run's measured value against an analytical result (docs/model.md section 6).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Measured {
    /// A steady speed: the least-squares slope of the first cell's centroid x
    /// over the measuring window, and the analytical speed.
    Speed {
        /// Simulated steady vx.
        measured: f64,
        /// Analytical speed.
        expected: f64,
    },
    /// r(t): the worst relative error of the mean node radius over the samples
    /// while the exact radius exceeds 0.3 r0.
    Radius {
        /// Signed worst relative error.
        worst: f64,
        /// Time of the worst sample.
        at: f64,
        /// Samples compared.
        samples: usize,
    },
}

impl Measured {
    /// The signed relative error (NaN for a radius comparison without samples).
    pub fn error(&self) -> f64 {
        match *self {
            Measured::Speed { measured, expected } => measured / expected - 1.0,
            Measured::Radius { samples: 0, .. } => f64::NAN,
            Measured::Radius { worst, .. } => worst,
        }
    }
}

/// Worst relative error of the first cell's sampled mean node radius against
/// `exact(t - start_time)` while the exact radius exceeds 0.3 r0.
pub fn radius_error(scene: &Scene, report: &RunReport, exact: impl Fn(f64) -> f64) -> Measured {
    let t0 = scene.run.start_time;
    let (Some(cell), Some(&r0)) = (report.summary.cells.first(), report.initial_radius.first())
    else {
        return Measured::Radius {
            worst: f64::NAN,
            at: t0,
            samples: 0,
        };
    };
    let mut worst: (f64, f64) = (0.0, t0);
    let mut samples = 0;
    for s in report
        .simulation
        .recorder()
        .cells
        .iter()
        .filter(|s| s.cell == cell.id)
    {
        let exact = exact(s.t - t0);
        if exact > 0.3 * r0 {
            let err = s.radius / exact - 1.0;
            samples += 1;
            if err.abs() > worst.0.abs() {
                worst = (err, s.t);
            }
        }
    }
    Measured::Radius {
        worst: worst.0,
        at: worst.1,
        samples,
    }
}

/// Why an analytical reference does not apply to a scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum MeasureError {
    /// The run has no cell to measure.
    #[error("no cell")]
    NoCell,
    /// The analytical results are for isotropic friction.
    #[error("the analytic results assume isotropic friction (eta_par = eta_perp)")]
    AnisotropicFriction,
    /// Eq. 5 is for the Polar tension rule.
    #[error("Eq. 5 needs the Polar tension rule")]
    Eq5NeedsPolar,
    /// Eq. 6 is for the Polar tension rule between walls.
    #[error("Eq. 6 needs the Polar tension rule and walls")]
    Eq6NeedsPolarAndWalls,
    /// The shrinking circle is for a constant tension.
    #[error("the shrinking circle needs the Constant tension rule")]
    ShrinkingCircleNeedsConstant,
}

/// The measured value of `reference` on a run of `scene` and its analytical
/// value; `Err` says why the reference does not apply to the scene.
pub fn measure(
    scene: &Scene,
    report: &RunReport,
    reference: Reference,
) -> Result<Measured, MeasureError> {
    let Some(cell) = report.summary.cells.first() else {
        return Err(MeasureError::NoCell);
    };
    let p = scene.params;
    let eta = p.eta_par;
    if p.eta_par != p.eta_perp {
        return Err(MeasureError::AnisotropicFriction);
    }
    match reference {
        Reference::Eq5 => {
            let TensionRule::Polar { a, .. } = scene.tension else {
                return Err(MeasureError::Eq5NeedsPolar);
            };
            let radius = (cell.final_area / std::f64::consts::PI).sqrt();
            Ok(Measured::Speed {
                measured: cell.velocity[0],
                expected: round_cell_speed(a, radius, eta, p.mu),
            })
        }
        Reference::Eq6 => {
            let (TensionRule::Polar { a, .. }, Some(walls)) = (scene.tension, scene.walls) else {
                return Err(MeasureError::Eq6NeedsPolarAndWalls);
            };
            Ok(Measured::Speed {
                measured: cell.velocity[0],
                expected: walls_speed(walls.d, a, eta, p.a0),
            })
        }
        Reference::ShrinkingCircle => {
            let TensionRule::Constant { gamma } = scene.tension else {
                return Err(MeasureError::ShrinkingCircleNeedsConstant);
            };
            let r0 = report.initial_radius[0];
            Ok(radius_error(scene, report, |t| {
                shrinking_circle_radius(t, r0, gamma, eta, p.mu)
            }))
        }
    }
}

fn analytic(scene: &Scene, report: &RunReport, reference: Reference, tolerance: f64) -> Outcome {
    let measured = match measure(scene, report, reference) {
        Ok(m) => m,
        Err(why) => {
            return Outcome {
                passed: false,
                detail: format!("{reference:?}: {why}"),
            };
        }
    };
    match (reference, measured) {
        (_, Measured::Speed { measured, expected }) => {
            let what = if reference == Reference::Eq5 {
                "Eq. 5 speed"
            } else {
                "Eq. 6 speed"
            };
            relative(what, measured, expected, tolerance)
        }
        (_, Measured::Radius { worst, at, samples }) => Outcome {
            passed: samples > 0 && worst.abs() <= tolerance,
            detail: format!(
                "r(t) against Lambert W while r > 0.3 r0: worst error {:+.2}% at t = {:.3} over {samples} samples (tolerance {:.2}%)",
                100.0 * worst,
                at,
                100.0 * tolerance
            ),
        },
    }
}
