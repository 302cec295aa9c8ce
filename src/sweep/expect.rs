//! Sweep-level expectations: claims about how a summary column changes along a
//! swept field (the paper's qualitative results), evaluated on the result table
//! by `cellflow check SPEC`.

use super::table::Table;
use crate::run::check::Outcome;
use serde::{Deserialize, Serialize};

/// Direction of a trend.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Trend {
    /// y rises with x.
    Increasing,
    /// y falls as x rises.
    Decreasing,
}

/// A result column, named as in the table (`speed`, `vx`, `omega`, `n_z`, ...).
pub type Metric = String;

fn neg_inf() -> f64 {
    f64::NEG_INFINITY
}

fn pos_inf() -> f64 {
    f64::INFINITY
}

/// A claim about the result table of a sweep.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum SweepExpectation {
    /// Along swept column `x`, column `y` moves in direction `trend` from each value of x to the
    /// next, by more than `-tolerance` (absolute).
    Monotonic {
        /// Swept column: a path of the grid (rows are then grouped by case and
        /// the other grid paths) or a path the cases set (rows are grouped by
        /// the grid paths, across cases).
        x: String,
        /// Result column.
        y: Metric,
        /// Direction.
        trend: Trend,
        /// Only the rows of this case (all when `None`).
        #[serde(default)]
        case: Option<String>,
        /// Allowed step against the trend (default 0).
        #[serde(default)]
        tolerance: f64,
    },
    /// Every row (of `case`, if given) has `min <= y <= max`.
    Range {
        /// Result column.
        y: Metric,
        /// Only the rows of this case.
        #[serde(default)]
        case: Option<String>,
        /// Lower bound.
        #[serde(default = "neg_inf")]
        min: f64,
        /// Upper bound.
        #[serde(default = "pos_inf")]
        max: f64,
    },
    /// Every run finished without error and its cells stayed one cluster.
    AllFinished,
}

/// Evaluates every expectation on `table` (`grid`: the paths of the grid axes).
pub fn evaluate(expectations: &[SweepExpectation], table: &Table, grid: &[String]) -> Vec<Outcome> {
    expectations
        .iter()
        .map(|e| evaluate_one(e, table, grid))
        .collect()
}

fn rows_of<'a>(table: &'a Table, case: &'a Option<String>) -> impl Iterator<Item = usize> + 'a {
    (0..table.rows.len()).filter(move |&r| match case {
        Some(c) => table.text(r, "case") == Some(c.as_str()),
        None => true,
    })
}

fn fail(detail: String) -> Outcome {
    Outcome {
        passed: false,
        detail,
    }
}

fn evaluate_one(e: &SweepExpectation, table: &Table, grid: &[String]) -> Outcome {
    match e {
        SweepExpectation::Monotonic {
            x,
            y,
            trend,
            case,
            tolerance,
        } => {
            if table.column(x).is_none() || table.column(y).is_none() {
                return fail(format!("monotonic: no column `{x}` or `{y}` in the table"));
            }
            let along_grid = grid.contains(x);
            let mut groups: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
            for r in rows_of(table, case) {
                let mut key = if along_grid {
                    table.text(r, "case").unwrap_or("").to_string()
                } else {
                    String::new()
                };
                for p in grid.iter().filter(|p| *p != x) {
                    key += &format!(" {p}={}", table.text(r, p).unwrap_or(""));
                }
                let (Some(xv), Some(yv)) = (table.number(r, x), table.number(r, y)) else {
                    return fail(format!(
                        "monotonic: run {r} has no number for `{x}` or `{y}`"
                    ));
                };
                match groups.iter_mut().find(|(k, _)| *k == key) {
                    Some((_, g)) => g.push((xv, yv)),
                    None => groups.push((key, vec![(xv, yv)])),
                }
            }
            if groups.iter().all(|(_, g)| g.len() < 2) {
                return fail(format!("{y} {trend:?} in {x}: fewer than two points"));
            }
            let sign = if *trend == Trend::Increasing {
                1.0
            } else {
                -1.0
            };
            let mut passed = true;
            let mut details = Vec::new();
            for (key, mut g) in groups {
                g.sort_by(|a, b| a.0.total_cmp(&b.0));
                let ok = g.windows(2).all(|w| sign * (w[1].1 - w[0].1) > -tolerance);
                passed &= ok;
                let series = g
                    .iter()
                    .map(|(a, b)| format!("{a}: {b:.4}"))
                    .collect::<Vec<_>>()
                    .join(", ");
                let key = key.trim();
                let label = if key.is_empty() {
                    String::new()
                } else {
                    format!(" [{key}]")
                };
                details.push(format!("{}{label} {series}", if ok { "ok" } else { "NOT" }));
            }
            Outcome {
                passed,
                detail: format!("{y} {trend:?} in {x}: {}", details.join("; ")),
            }
        }
        SweepExpectation::Range { y, case, min, max } => {
            let mut values = Vec::new();
            for r in rows_of(table, case) {
                match table.number(r, y) {
                    Some(v) => values.push(v),
                    None => return fail(format!("range: run {r} has no number for `{y}`")),
                }
            }
            if values.is_empty() {
                return fail(format!("range of {y}: no rows"));
            }
            let passed = values.iter().all(|v| v >= min && v <= max);
            let shown = values
                .iter()
                .map(|v| format!("{v:.4}"))
                .collect::<Vec<_>>()
                .join(", ");
            Outcome {
                passed,
                detail: format!(
                    "{y}{} in [{min}, {max}]: {shown}",
                    case.as_deref()
                        .map(|c| format!(" of case {c}"))
                        .unwrap_or_default()
                ),
            }
        }
        SweepExpectation::AllFinished => {
            let bad: Vec<String> = (0..table.rows.len())
                .filter(|&r| {
                    table.text(r, "status") != Some("ok")
                        || table.number(r, "max_clusters") != Some(1.0)
                })
                .map(|r| table.text(r, "run").unwrap_or("?").to_string())
                .collect();
            Outcome {
                passed: bad.is_empty() && !table.rows.is_empty(),
                detail: format!(
                    "every run finished as one cluster: {} of {} ({})",
                    table.rows.len() - bad.len(),
                    table.rows.len(),
                    if bad.is_empty() {
                        "all".to_string()
                    } else {
                        format!("not runs {}", bad.join(" "))
                    }
                ),
            }
        }
    }
}
