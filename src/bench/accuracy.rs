//! `cellflow bench accuracy`: a work-precision study. Every integrator (explicit
//! and linearly implicit Euler at fixed dt, and both under adaptive step
//! doubling over a range of tolerances) runs on the scenes with an exact answer,
//! on the paper's mesh and on one with half the segment length; each setting
//! gives one point (error, wall time) of `accuracy.csv` and of the charts.
//!
//! - Fig. 1C (shrinking circle): worst relative error of the sampled mean node
//!   radius while r > 0.3 r0, against the Lambert-W solution (time and polygon
//!   error) and against the exact ODE of the regular N-gon (time error only).
//! - Eq. 5 (round polar cell) and Eq. 6 (cell between walls): relative error of
//!   the steady speed (least-squares slope of the centroid over the second half
//!   of the run) against the formula, and against the paper's explicit
//!   dt = 1e-4 run on the same mesh (`error_vs_ref`: the time-stepping error
//!   alone, since the mesh error is common to both).
//!
//! Wall time is the median of repeated runs after a warm-up run; a run stopped
//! by the divergence guard (or any other error) is a failed setting, kept in the
//! CSV and left out of the charts.

use crate::analytic::regular_polygon_radius;
use crate::figures::FigureError;
use crate::figures::plot::{Chart, Kind, Series};
use crate::physics::params::TensionRule;
use crate::run::check::{MeasureError, Measured, measure, radius_error};
use crate::run::headless::{RunOptions, run_scene};
use crate::scene::{Geometry, Method, Reference, Scene, parse};
use std::fmt::Write as _;
use std::path::Path;

/// A scene with an exact answer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Problem {
    /// Fig. 1C, `scenes/fig1c_shrinking_circle.ron`.
    ShrinkingCircle,
    /// Eq. 5, `scenes/fig2a_round_cell.ron`.
    Eq5,
    /// Eq. 6, `scenes/fig3a_walls.ron`.
    Eq6,
}

/// The mesh of a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mesh {
    /// The scene file's mesh (segment length 0.2, remesh 0.31 / 0.12; Fig. 1C: the 40-gon).
    Paper,
    /// Half the segment length and remesh lengths (Fig. 1C: the 80-gon).
    Half,
}

impl Mesh {
    /// The name in the CSV.
    pub fn name(self) -> &'static str {
        match self {
            Mesh::Paper => "paper",
            Mesh::Half => "half",
        }
    }
}

/// An integrator configuration.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scheme {
    /// Explicit Euler at fixed dt.
    Explicit,
    /// Linearly implicit Euler at fixed dt.
    Implicit,
    /// Explicit Euler with adaptive step doubling.
    AdaptiveExplicit,
    /// Linearly implicit Euler with adaptive step doubling.
    AdaptiveImplicit,
}

/// All schemes, in chart order.
pub const SCHEMES: [Scheme; 4] = [
    Scheme::Explicit,
    Scheme::Implicit,
    Scheme::AdaptiveExplicit,
    Scheme::AdaptiveImplicit,
];

impl Scheme {
    /// The name in the CSV.
    pub fn name(self) -> &'static str {
        match self {
            Scheme::Explicit => "explicit",
            Scheme::Implicit => "implicit",
            Scheme::AdaptiveExplicit => "adaptive_explicit",
            Scheme::AdaptiveImplicit => "adaptive_implicit",
        }
    }

    /// The underlying method.
    pub fn method(self) -> Method {
        match self {
            Scheme::Explicit | Scheme::AdaptiveExplicit => Method::Explicit,
            Scheme::Implicit | Scheme::AdaptiveImplicit => Method::Implicit,
        }
    }

    /// Whether `step` is a tolerance (else a dt).
    pub fn adaptive(self) -> bool {
        matches!(self, Scheme::AdaptiveExplicit | Scheme::AdaptiveImplicit)
    }
}

/// First step of the adaptive controller.
pub const ADAPTIVE_FIRST_DT: f64 = 1e-4;

/// The paper's setting, the reference of `error_vs_ref`: explicit, dt = 1e-4.
pub const REFERENCE_DT: f64 = 1e-4;

/// One point of the study.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Setting {
    /// Scene.
    pub problem: Problem,
    /// Integrator.
    pub scheme: Scheme,
    /// dt (fixed step) or tolerance (adaptive).
    pub step: f64,
    /// Mesh.
    pub mesh: Mesh,
}

/// How the study runs.
#[derive(Clone, Copy, Debug)]
pub struct Config {
    /// Fewer settings, the paper's mesh only, Eq. 5 / Eq. 6 to t = 6 instead of 20.
    pub quick: bool,
    /// Timed runs per setting (the median is reported).
    pub repeats: usize,
}

impl Config {
    /// Quick (1 timed run) or full (3 timed runs) mode, each after one warm-up run.
    pub fn new(quick: bool) -> Self {
        Self {
            quick,
            repeats: if quick { 1 } else { 3 },
        }
    }
}

/// The settings of a study, in run order.
pub fn settings(quick: bool) -> Vec<Setting> {
    let mut out = vec![];
    let problems = [Problem::ShrinkingCircle, Problem::Eq5, Problem::Eq6];
    let meshes: &[Mesh] = if quick {
        &[Mesh::Paper]
    } else {
        &[Mesh::Paper, Mesh::Half]
    };
    for problem in problems {
        for &mesh in meshes {
            for scheme in SCHEMES {
                let steps: &[f64] = match (quick, problem, scheme) {
                    (true, _, Scheme::Explicit) => &[1e-4, 1e-3, 3e-3],
                    (true, _, Scheme::Implicit) => &[3e-3, 3e-2],
                    (true, _, _) => &[1e-3],
                    (false, Problem::ShrinkingCircle, Scheme::Explicit) => {
                        &[1e-4, 3e-4, 1e-3, 3e-3, 1e-2]
                    }
                    (false, Problem::ShrinkingCircle, Scheme::Implicit) => {
                        &[1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 3e-2]
                    }
                    (false, Problem::ShrinkingCircle, _) => &[1e-3, 1e-4, 1e-5, 1e-6],
                    (false, _, Scheme::Explicit) => &[1e-4, 3e-4, 1e-3, 2e-3, 3e-3, 5e-3],
                    (false, _, Scheme::Implicit) => &[1e-3, 3e-3, 1e-2, 3e-2, 1e-1],
                    (false, _, _) => &[1e-2, 1e-3, 1e-4, 1e-5],
                };
                out.extend(steps.iter().map(|&step| Setting {
                    problem,
                    scheme,
                    step,
                    mesh,
                }));
            }
        }
    }
    out
}

/// The scene of a setting: the bundled scene file with the mesh, run length
/// and integrator of the setting, and no expectations.
pub fn scene(s: &Setting, quick: bool) -> Scene {
    let (src, label) = match s.problem {
        Problem::ShrinkingCircle => (
            include_str!("../../scenes/fig1c_shrinking_circle.ron"),
            "scenes/fig1c_shrinking_circle.ron",
        ),
        Problem::Eq5 => (
            include_str!("../../scenes/fig2a_round_cell.ron"),
            "scenes/fig2a_round_cell.ron",
        ),
        Problem::Eq6 => (
            include_str!("../../scenes/fig3a_walls.ron"),
            "scenes/fig3a_walls.ron",
        ),
    };
    let mut scene = parse(src, label).expect("the bundled scenes parse");
    scene.expectations.clear();
    if s.mesh == Mesh::Half {
        match &mut scene.geometry {
            Geometry::Polygon { n, .. } => *n *= 2,
            Geometry::Circle { segment_length, .. } | Geometry::Stadium { segment_length, .. } => {
                *segment_length *= 0.5
            }
            _ => unreachable!("the bundled scenes are polygons, circles and stadiums"),
        }
        if let Some(r) = &mut scene.remesh {
            r.l_long *= 0.5;
            r.l_short *= 0.5;
        }
    }
    if quick && s.problem != Problem::ShrinkingCircle {
        scene.run.t_end = 6.0;
    }
    let i = &mut scene.integrator;
    i.method = s.scheme.method();
    if s.scheme.adaptive() {
        i.dt = ADAPTIVE_FIRST_DT;
        i.tolerance = Some(s.step);
    } else {
        i.dt = s.step;
        i.tolerance = None;
    }
    scene
}

/// One row of `accuracy.csv`.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// `fig1c_lambert_w`, `fig1c_ngon`, `eq5` or `eq6`.
    pub scene: &'static str,
    /// The setting.
    pub setting: Setting,
    /// Measured value: steady speed, or the worst radius error for Fig. 1C.
    pub measured: f64,
    /// Signed relative error against the exact answer (NaN if failed).
    pub error: f64,
    /// Signed relative speed error against the explicit dt = 1e-4 run on the
    /// same mesh (Eq. 5 / Eq. 6 only; NaN otherwise).
    pub error_vs_ref: f64,
    /// Median wall time of the timed runs, seconds (NaN if failed).
    pub wall_s: f64,
    /// Steps taken (accepted steps for adaptive runs).
    pub steps: u64,
    /// Why the run failed; `None` if it finished.
    pub failure: Option<String>,
}

impl Row {
    /// Whether the run finished.
    pub fn ok(&self) -> bool {
        self.failure.is_none()
    }

    /// `ok`, `failed` (diverged or could not run) or `budget` (stopped after
    /// more steps than the paper's dt = 1e-4 run).
    pub fn status(&self) -> &'static str {
        match &self.failure {
            None => "ok",
            Some(f) if f.starts_with("step budget") => "budget",
            Some(_) => "failed",
        }
    }
}

/// A run whose mesh grows beyond this many times its initial node count is
/// stopped as failed (a diverging cell that remeshing keeps refining).
pub const RUNAWAY_NODES_FACTOR: usize = 10;

/// The step budget of a run: as many steps as the paper's explicit dt = 1e-4
/// run of the same scene. A setting that needs more is slower than the paper's
/// and is reported with status `budget` instead of being run to the end.
pub fn step_budget(scene: &Scene) -> u64 {
    ((scene.run.t_end - scene.run.start_time) / REFERENCE_DT).round() as u64 + 10
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Runs one setting: a warm-up run (which also gives the error; runs are
/// deterministic) and `repeats` timed runs. Fig. 1C gives two rows (Lambert W
/// and the N-gon ODE) from the same runs.
pub fn run_setting(s: &Setting, config: &Config) -> Vec<Row> {
    let scene = scene(s, config.quick);
    let opts = RunOptions {
        max_nodes: scene
            .build()
            .ok()
            .map(|b| RUNAWAY_NODES_FACTOR * b.nodes.len()),
        max_steps: Some(step_budget(&scene)),
        ..Default::default()
    };
    let report = match run_scene(&scene, &opts) {
        Ok(r) => r,
        Err(e) => return failed(s, e.to_string()),
    };
    if let Some(e) = &report.summary.error {
        return failed(s, e.clone());
    }
    let mut walls = vec![];
    for _ in 0..config.repeats {
        match run_scene(&scene, &opts) {
            Ok(r) if r.summary.error.is_none() => walls.push(r.summary.wall_time_s),
            Ok(r) => return failed(s, r.summary.error.unwrap_or_default()),
            Err(e) => return failed(s, e.to_string()),
        }
    }
    let wall_s = median(walls);
    let steps = report.summary.steps;
    let row = |scene_name, m: Result<Measured, MeasureError>| {
        let (measured, error, failure) = match m {
            Ok(m @ Measured::Speed { measured, .. }) => (measured, m.error(), None),
            Ok(m @ Measured::Radius { worst, .. }) => (worst, m.error(), None),
            Err(e) => (f64::NAN, f64::NAN, Some(e.to_string())),
        };
        Row {
            scene: scene_name,
            setting: *s,
            measured,
            error,
            error_vs_ref: f64::NAN,
            wall_s,
            steps,
            failure,
        }
    };
    match s.problem {
        Problem::ShrinkingCircle => {
            let p = scene.params;
            let (TensionRule::Constant { gamma }, Geometry::Polygon { n, .. }) =
                (scene.tension, &scene.geometry)
            else {
                unreachable!("the Fig. 1C scene is a polygon with constant tension")
            };
            let n = *n as usize;
            let r0 = report.initial_radius[0];
            let ngon = radius_error(&scene, &report, |t| {
                regular_polygon_radius(t, r0, n, gamma, p.eta_par, p.mu)
            });
            vec![
                row(
                    "fig1c_lambert_w",
                    measure(&scene, &report, Reference::ShrinkingCircle),
                ),
                row("fig1c_ngon", Ok(ngon)),
            ]
        }
        Problem::Eq5 => vec![row("eq5", measure(&scene, &report, Reference::Eq5))],
        Problem::Eq6 => vec![row("eq6", measure(&scene, &report, Reference::Eq6))],
    }
}

fn failed(s: &Setting, why: String) -> Vec<Row> {
    let names: &[&'static str] = match s.problem {
        Problem::ShrinkingCircle => &["fig1c_lambert_w", "fig1c_ngon"],
        Problem::Eq5 => &["eq5"],
        Problem::Eq6 => &["eq6"],
    };
    names
        .iter()
        .map(|&scene| Row {
            scene,
            setting: *s,
            measured: f64::NAN,
            error: f64::NAN,
            error_vs_ref: f64::NAN,
            wall_s: f64::NAN,
            steps: 0,
            failure: Some(why.clone()),
        })
        .collect()
}

/// Runs every setting in order, calling `progress` after each row, and fills
/// `error_vs_ref` of the speed rows from the reference setting's row.
pub fn run(settings: &[Setting], config: &Config, mut progress: impl FnMut(&Row)) -> Vec<Row> {
    let mut rows = vec![];
    for s in settings {
        for r in run_setting(s, config) {
            progress(&r);
            rows.push(r);
        }
    }
    fill_reference_errors(&mut rows);
    rows
}

/// Sets `error_vs_ref` of the Eq. 5 / Eq. 6 rows against the explicit
/// dt = 1e-4 row of the same scene and mesh.
pub fn fill_reference_errors(rows: &mut [Row]) {
    let refs: Vec<(&'static str, Mesh, f64)> = rows
        .iter()
        .filter(|r| {
            r.ok()
                && r.setting.scheme == Scheme::Explicit
                && r.setting.step == REFERENCE_DT
                && matches!(r.setting.problem, Problem::Eq5 | Problem::Eq6)
        })
        .map(|r| (r.scene, r.setting.mesh, r.measured))
        .collect();
    for r in rows.iter_mut().filter(|r| r.ok()) {
        if let Some(&(_, _, v)) = refs
            .iter()
            .find(|(s, m, _)| *s == r.scene && *m == r.setting.mesh)
        {
            r.error_vs_ref = r.measured / v - 1.0;
        }
    }
}

fn num(v: f64) -> String {
    if v.is_finite() {
        format!("{v:e}")
    } else {
        String::new()
    }
}

/// The CSV text: one row per (scene, setting).
pub fn csv(rows: &[Row]) -> String {
    let mut out = String::from(
        "scene,method,dt_or_tolerance,mesh,error,error_vs_ref,measured,wall_s,steps,status,detail\n",
    );
    for r in rows {
        let detail = r.failure.as_deref().unwrap_or("").replace('"', "'");
        let _ = writeln!(
            out,
            "{},{},{:e},{},{},{},{},{},{},{},\"{detail}\"",
            r.scene,
            r.setting.scheme.name(),
            r.setting.step,
            r.setting.mesh.name(),
            num(r.error),
            num(r.error_vs_ref),
            num(r.measured),
            num(r.wall_s),
            r.steps,
            r.status(),
        );
    }
    out
}

/// The scene names of the rows, in order of first appearance.
pub fn scene_names(rows: &[Row]) -> Vec<&'static str> {
    let mut names: Vec<&'static str> = vec![];
    for r in rows {
        if !names.contains(&r.scene) {
            names.push(r.scene);
        }
    }
    names
}

/// What the chart of `scene` measures, and against what.
fn title(scene: &str) -> &'static str {
    match scene {
        "fig1c_lambert_w" => "Fig. 1C r(t) against Lambert W: time-stepping + polygon error",
        "fig1c_ngon" => "Fig. 1C r(t) against the exact N-gon ODE: time-stepping error",
        "eq5" => "Eq. 5 speed against the formula: time-stepping + mesh error",
        _ => "Eq. 6 speed against the formula: time-stepping + mesh error",
    }
}

/// The time-stepping chart of a scene with a formula (Eq. 5, Eq. 6).
fn time_title(scene: &str) -> &'static str {
    match scene {
        "eq5" => "Eq. 5 speed: time-stepping error (against explicit dt 1e-4, same mesh)",
        _ => "Eq. 6 speed: time-stepping error (against explicit dt 1e-4, same mesh)",
    }
}

/// Error floor of the log chart (an error of exactly 0 is drawn here).
const FLOOR: f64 = 1e-7;

/// Whether a row is the reference run of `error_vs_ref` (explicit, dt 1e-4).
fn is_reference(r: &Row) -> bool {
    r.setting.scheme == Scheme::Explicit && r.setting.step == REFERENCE_DT
}

/// One series per method and mesh of `scene`: log10 |error| (as `error`
/// picks it) against log10 wall time, failed settings left out (counted in
/// the label). Paper mesh: filled circles, half mesh: open squares, dashed.
fn method_series(rows: &[Row], scene: &str, error: impl Fn(&Row) -> Option<f64>) -> Vec<Series> {
    let mut out = vec![];
    for (k, scheme) in SCHEMES.iter().enumerate() {
        for mesh in [Mesh::Paper, Mesh::Half] {
            let mut these: Vec<&Row> = rows
                .iter()
                .filter(|r| {
                    r.scene == scene && r.setting.scheme == *scheme && r.setting.mesh == mesh
                })
                .collect();
            if these.is_empty() {
                continue;
            }
            these.sort_by(|a, b| b.setting.step.total_cmp(&a.setting.step));
            let failed = these.iter().filter(|r| r.status() == "failed").count();
            let budget = these.iter().filter(|r| r.status() == "budget").count();
            let points = these
                .iter()
                .filter(|r| r.ok())
                .filter_map(|r| {
                    let e = error(r)?;
                    e.is_finite()
                        .then(|| (r.wall_s.log10(), e.abs().max(FLOOR).log10()))
                })
                .collect();
            let mut label = format!("{}, {} mesh", scheme.name().replace('_', " "), mesh.name());
            if failed > 0 {
                label += &format!(" ({failed} failed)");
            }
            if budget > 0 {
                label += &format!(" ({budget} over budget)");
            }
            let kind = match mesh {
                Mesh::Paper => Kind::LineMarkers,
                Mesh::Half => Kind::DashedMarkers,
            };
            out.push(Series::new(label, points, kind, k + 1));
        }
    }
    out
}

/// Writes `accuracy_<scene>.svg` and `.png` into `dir` for every scene: the
/// error against the exact answer; for Eq. 5 and Eq. 6 with each mesh's
/// floor (the error of the explicit dt = 1e-4 run, which the time-stepping
/// cannot go below) drawn as a line, and a second chart
/// `accuracy_<scene>_time` of the time-stepping error alone (against the
/// explicit dt = 1e-4 run on the same mesh).
pub fn charts(rows: &[Row], dir: &Path) -> Result<Vec<String>, FigureError> {
    let mut stems = vec![];
    for scene in scene_names(rows) {
        let mut chart = Chart::new(
            title(scene),
            "log10 wall time [s]",
            "log10 |relative error|",
        );
        for s in method_series(rows, scene, |r| Some(r.error)) {
            chart = chart.with(s);
        }
        let has_formula = matches!(scene, "eq5" | "eq6");
        if has_formula {
            let times: Vec<f64> = rows
                .iter()
                .filter(|r| r.scene == scene && r.ok())
                .map(|r| r.wall_s.log10())
                .collect();
            let (lo, hi) = times
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &t| {
                    (a.min(t), b.max(t))
                });
            for (mesh, colour) in [(Mesh::Paper, 7), (Mesh::Half, 6)] {
                if let Some(r) = rows.iter().find(|r| {
                    r.scene == scene && r.ok() && is_reference(r) && r.setting.mesh == mesh
                }) {
                    let y = r.error.abs().max(FLOOR).log10();
                    chart = chart.with(Series::new(
                        format!(
                            "mesh floor, {} mesh: explicit dt 1e-4 {:+.2} %",
                            mesh.name(),
                            100.0 * r.error
                        ),
                        vec![(lo, y), (hi, y)],
                        Kind::Dashed,
                        colour,
                    ));
                }
            }
        }
        let stem = format!("accuracy_{scene}");
        chart.save(&dir.join(&stem))?;
        stems.push(stem);
        if has_formula {
            let mut time = Chart::new(
                time_title(scene),
                "log10 wall time [s]",
                "log10 |relative error|",
            );
            for s in method_series(rows, scene, |r| {
                (!is_reference(r)).then_some(r.error_vs_ref)
            }) {
                time = time.with(s);
            }
            let stem = format!("accuracy_{scene}_time");
            time.save(&dir.join(&stem))?;
            stems.push(stem);
        }
    }
    Ok(stems)
}

/// Which error a recommendation is judged by.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Judge {
    /// Against the exact answer (time, mesh and window error together).
    Exact,
    /// Against the explicit dt = 1e-4 run on the same mesh (time-stepping error).
    Reference,
}

fn judged(r: &Row, judge: Judge) -> f64 {
    match judge {
        Judge::Exact => r.error,
        Judge::Reference => r.error_vs_ref,
    }
}

/// The cheapest finished setting of `scene` (restricted to `mesh` if given)
/// whose |error| is at most `target`, counting a setting only if every finer
/// setting of the same method and mesh (smaller dt or tolerance) also finished
/// within the target, so that a lucky cancellation at one coarse step is not
/// recommended. The reference run itself is not a candidate for
/// [`Judge::Reference`]. With `robust`, the same method and step must also
/// have finished (not diverged) on every other mesh measured, since a scene's
/// own mesh may be finer than the one judged.
pub fn recommend<'a>(
    rows: &'a [Row],
    scene: &str,
    target: f64,
    judge: Judge,
    mesh: Option<Mesh>,
    robust: bool,
) -> Option<&'a Row> {
    let within = |r: &Row| r.ok() && judged(r, judge).abs() <= target;
    let finishes_everywhere = |r: &Row| {
        rows.iter()
            .filter(|o| {
                o.scene == r.scene
                    && o.setting.scheme == r.setting.scheme
                    && o.setting.step == r.setting.step
            })
            .all(Row::ok)
    };
    rows.iter()
        .filter(|r| !robust || finishes_everywhere(r))
        .filter(|r| r.scene == scene && mesh.is_none_or(|m| r.setting.mesh == m))
        .filter(|r| {
            !(judge == Judge::Reference
                && r.setting.scheme == Scheme::Explicit
                && r.setting.step == REFERENCE_DT)
        })
        .filter(|r| {
            within(r)
                && rows
                    .iter()
                    .filter(|o| {
                        o.scene == r.scene
                            && o.setting.scheme == r.setting.scheme
                            && o.setting.mesh == r.setting.mesh
                            && o.setting.step < r.setting.step
                    })
                    .all(within)
        })
        .min_by(|a, b| a.wall_s.total_cmp(&b.wall_s))
}

/// The accuracy targets of the recommendations.
pub const TARGETS: [f64; 3] = [0.1, 0.01, 0.001];

fn describe(r: &Row, judge: Judge) -> String {
    let s = &r.setting;
    let what = if s.scheme.adaptive() {
        format!("{} tol {:e}", s.scheme.name().replace('_', " "), s.step)
    } else {
        format!("{} dt {:e}", s.scheme.name(), s.step)
    };
    format!(
        "{what}, {} mesh ({:+.3} %, {:.3} s)",
        s.mesh.name(),
        100.0 * judged(r, judge),
        r.wall_s
    )
}

fn pct(v: f64) -> String {
    if v.is_finite() {
        format!("{:+.3} %", 100.0 * v)
    } else {
        "-".into()
    }
}

/// Markdown: the full table of measurements and the recommendations.
pub fn markdown(rows: &[Row]) -> String {
    let mut out = String::new();
    out += "| scene | method | dt / tol | mesh | error vs exact | error vs dt 1e-4 | wall s | steps | status |\n";
    out += "|---|---|---|---|---|---|---|---|---|\n";
    for r in rows {
        let _ = writeln!(
            out,
            "| {} | {} | {:e} | {} | {} | {} | {} | {} | {} |",
            r.scene,
            r.setting.scheme.name(),
            r.setting.step,
            r.setting.mesh.name(),
            pct(r.error),
            pct(r.error_vs_ref),
            if r.wall_s.is_finite() {
                format!("{:.4}", r.wall_s)
            } else {
                "-".into()
            },
            r.steps,
            r.status(),
        );
    }
    out += "\n**Against the exact answer** (any mesh; cheapest setting whose error and that of every finer step of the same method are within the target):\n\n";
    out += "| scene | 10 % | 1 % | 0.1 % |\n|---|---|---|---|\n";
    for scene in scene_names(rows) {
        let cells: Vec<String> = TARGETS
            .iter()
            .map(
                |&t| match recommend(rows, scene, t, Judge::Exact, None, false) {
                    Some(r) => describe(r, Judge::Exact),
                    None => "not reached".into(),
                },
            )
            .collect();
        let _ = writeln!(out, "| {scene} | {} |", cells.join(" | "));
    }
    out += "\n**Time-stepping error only** (paper's mesh; Eq. 5 / Eq. 6 against the explicit dt = 1e-4 run, Fig. 1C against the 40-gon ODE; the setting must also finish on the half mesh; what `integrator: (accuracy: ...)` resolves to):\n\n";
    out += "| scene | 10 % | 1 % | 0.1 % |\n|---|---|---|---|\n";
    for (scene, judge) in [
        ("fig1c_ngon", Judge::Exact),
        ("eq5", Judge::Reference),
        ("eq6", Judge::Reference),
    ] {
        if !rows.iter().any(|r| r.scene == scene) {
            continue;
        }
        let cells: Vec<String> = TARGETS
            .iter()
            .map(
                |&t| match recommend(rows, scene, t, judge, Some(Mesh::Paper), true) {
                    Some(r) => describe(r, judge),
                    None => "not reached".into(),
                },
            )
            .collect();
        let _ = writeln!(out, "| {scene} | {} |", cells.join(" | "));
    }
    out
}
