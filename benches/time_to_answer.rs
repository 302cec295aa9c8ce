//! Time to answer: the wall time until a run's steady speed is within 1 % of
//! the converged value, for the Eq. 5 cell and the N = 4 cluster, with each
//! integrator setting against the paper's explicit Euler at dt = 1e-4.
//!
//! The speed estimate at time t is the least-squares slope of the centre over
//! [t/2, t] (the first half is discarded as transient; the window grows, which
//! averages out the jitter of remesh events). The converged value is that
//! estimate at the end of a long explicit run at dt = 1e-4 on the same mesh, so
//! only the time-stepping error counts. A setting "answers" at the first sample
//! time from which its estimate stays within 1 % of the converged value.
//!
//! With `-- --sheet [--cells N]` it measures the answer at scale instead: a
//! Voronoi cluster of N cells (default 1000) with the Fig. 4 parameters (polar
//! rule, remeshing), its collective speed over t in [10, 20] per integrator
//! setting against the paper's explicit dt = 1e-4 over the same window, and
//! the wall time of the whole run from building the scene to t = 20, against
//! the target of 30 s within 1 %. The explicit reference alone takes about
//! four minutes at 1000 cells.
//!
//! Run: `cargo bench --bench time_to_answer [-- --sheet [--cells N]]`

use cellflow::observe::summary::slope;
use cellflow::scene::{Geometry, Layout, Scene, load};
use cellflow::simulation::Simulation;
use cellflow::solver::Method;
use std::path::Path;
use std::time::Instant;

/// Simulated time of every run.
const T_END: f64 = 24.0;

fn scene(name: &str) -> Scene {
    load(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenes")
            .join(name),
    )
    .expect("scene loads")
}

/// Sample times, centre x and wall seconds at each sample of one run.
type Trace = (Vec<f64>, Vec<f64>, Vec<f64>);

/// Runs to `t_end` and returns its [`Trace`], or why the run stopped (a
/// setting beyond its stability limit).
fn trace(
    mut s: Scene,
    method: Method,
    dt: f64,
    tolerance: Option<f64>,
    t_end: f64,
) -> Result<Trace, String> {
    s.integrator.method = method;
    s.integrator.dt = dt;
    s.integrator.tolerance = tolerance;
    s.run.t_end = t_end;
    s.run.sample_interval = 1e9;
    let mut sim = Simulation::from_scene(&s).expect("builds");
    let start = Instant::now();
    let (mut t, mut x, mut wall) = (Vec::new(), Vec::new(), Vec::new());
    let mut next = 0.0;
    sim.run_until(t_end, |s| {
        if s.time() >= next {
            let p = &s.packed().state;
            let area: f64 = p.cells.area.iter().sum();
            let cx: f64 = p
                .cells
                .area
                .iter()
                .zip(&p.cells.centroid)
                .map(|(a, c)| a * c.x)
                .sum::<f64>()
                / area;
            t.push(s.time());
            x.push(cx);
            wall.push(start.elapsed().as_secs_f64());
            next += 0.02;
        }
    })
    .map_err(|e| e.to_string())?;
    Ok((t, x, wall))
}

/// Speed over [t_k / 2, t_k].
fn speed_at(t: &[f64], x: &[f64], k: usize) -> Option<f64> {
    let from = t.partition_point(|&ti| ti < 0.5 * t[k]);
    (k > from + 2)
        .then(|| slope(&t[from..=k], &x[from..=k]))
        .flatten()
}

/// Wall time at the first sample from which the windowed speed stays within
/// 1 % of `converged`; None if it never settles.
fn time_to_answer(t: &[f64], x: &[f64], wall: &[f64], converged: f64) -> Option<(f64, f64)> {
    let ok: Vec<bool> = (0..t.len())
        .map(|k| speed_at(t, x, k).is_some_and(|v| (v / converged - 1.0).abs() <= 0.01))
        .collect();
    let last_bad = ok.iter().rposition(|&b| !b).map_or(0, |k| k + 1);
    (last_bad < t.len()).then(|| (wall[last_bad], t[last_bad]))
}

/// Window of the collective speed at scale.
const SHEET_WINDOW: (f64, f64) = (10.0, 20.0);

/// Wall time to answer at scale and the tolerance of the answer.
const SHEET_TARGET: (f64, f64) = (30.0, 0.01);

/// The Fig. 4 cluster (polar rule, gamma_b 0.5 per side, remeshing) as a
/// Voronoi cluster of `cells` cells.
fn sheet(cells: u32) -> Scene {
    let mut s = scene("fig4_cluster_n4.ron");
    s.name = format!("sheet{cells}");
    s.geometry = Geometry::Cluster {
        cells,
        segment_length: 0.2,
        center: (0.0, 0.0),
        rotation: 0.0,
        layout: Layout::Voronoi { seed: 1, relax: 5 },
    };
    s.expectations.clear();
    s
}

/// One run of `s` with the given step to the end of [`SHEET_WINDOW`]: the
/// least-squares speed of the area-weighted centre over the window (sampled
/// every 0.1), the wall seconds from building the scene to the end, and the
/// steps taken; or why the run stopped.
fn sheet_run(mut s: Scene, method: Method, dt: f64) -> Result<(f64, f64, u64), String> {
    s.integrator.method = method;
    s.integrator.dt = dt;
    s.run.sample_interval = 1e9;
    let (from, to) = SHEET_WINDOW;
    let start = Instant::now();
    let mut sim = Simulation::from_scene(&s).map_err(|e| e.to_string())?;
    let (mut t, mut x) = (Vec::new(), Vec::new());
    let mut next = from;
    sim.run_until(to + 1e-9, |s| {
        if s.time() >= next - 1e-9 {
            let p = &s.packed().state;
            let area: f64 = p.cells.area.iter().sum();
            let cx = p.cells.area.iter().zip(&p.cells.centroid);
            t.push(s.time());
            x.push(cx.map(|(a, c)| a * c.x).sum::<f64>() / area);
            next += 0.1;
        }
    })
    .map_err(|e| e.to_string())?;
    let wall = start.elapsed().as_secs_f64();
    let speed = slope(&t, &x).ok_or("too few samples in the window")?;
    Ok((speed, wall, sim.steps()))
}

/// The answer at scale (see the module comment).
fn sheet_table(cells: u32) {
    let (from, to) = SHEET_WINDOW;
    let (target_wall, target_error) = SHEET_TARGET;
    println!(
        "Collective speed over t in [{from}, {to}] of a {cells}-cell Voronoi cluster (Fig. 4 parameters, remeshing); wall time from building to t = {to}"
    );
    println!(
        "{:<26} {:>7} {:>10} {:>9} {:>9} {:>9}  target ({target_wall} s, {:.0} %)",
        "setting",
        "steps",
        "speed",
        "error",
        "wall [s]",
        "vs paper",
        100.0 * target_error
    );
    let base = sheet(cells);
    let settings: [(&str, Method, f64); 5] = [
        ("explicit dt 1e-4 (paper)", Method::Explicit, 1e-4),
        ("implicit dt 1e-2", Method::Implicit, 1e-2),
        ("implicit dt 2e-2", Method::Implicit, 2e-2),
        ("implicit dt 3e-2", Method::Implicit, 3e-2),
        ("implicit dt 4e-2", Method::Implicit, 4e-2),
    ];
    let mut paper = None;
    for (label, method, dt) in settings {
        match sheet_run(base.clone(), method, dt) {
            Ok((speed, wall, steps)) => {
                let (reference, paper_wall) = *paper.get_or_insert((speed, wall));
                let error = speed / reference - 1.0;
                let met = wall <= target_wall && error.abs() <= target_error;
                println!(
                    "{label:<26} {steps:>7} {speed:>10.6} {:>+8.2}% {wall:>9.2} {:>8.1}x  {}",
                    100.0 * error,
                    paper_wall / wall,
                    if met { "met" } else { "not met" }
                );
            }
            Err(why) => println!(
                "{label:<26} (stopped: {})",
                why.lines().next().unwrap_or("")
            ),
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.iter().any(|a| a == "--sheet") {
        let cells = args
            .iter()
            .position(|a| a == "--cells")
            .and_then(|i| args.get(i + 1))
            .map_or(1000, |n| {
                n.parse().expect("--cells takes a number of cells")
            });
        sheet_table(cells);
        return;
    }
    println!("Time to a steady speed within 1 % of the converged value (estimate over [t/2, t])");
    println!(
        "{:<22} {:<24} {:>10} {:>10} {:>9}",
        "scene", "setting", "sim time", "wall [s]", "vs paper"
    );
    for name in ["fig2a_round_cell.ron", "fig4_cluster_n4.ron"] {
        let t_end = T_END;
        let base = scene(name);
        let (t, x, _) = trace(base.clone(), Method::Explicit, 1e-4, None, t_end)
            .expect("the paper's setting runs");
        let converged = speed_at(&t, &x, t.len() - 1).expect("reference speed");
        let settings: [(&str, Method, f64, Option<f64>); 6] = [
            ("explicit dt 1e-4 (paper)", Method::Explicit, 1e-4, None),
            ("explicit dt 1e-3", Method::Explicit, 1e-3, None),
            ("implicit dt 5e-3", Method::Implicit, 5e-3, None),
            ("implicit dt 1e-2", Method::Implicit, 1e-2, None),
            ("implicit dt 2e-2", Method::Implicit, 2e-2, None),
            ("implicit adaptive 1e-4", Method::Implicit, 1e-3, Some(1e-4)),
        ];
        let mut paper = None;
        for (label, method, dt, tol) in settings {
            // Best of three: the machine may be shared.
            let mut stopped = None;
            let best = (0..3)
                .filter_map(|_| match trace(base.clone(), method, dt, tol, t_end) {
                    Ok((t, x, wall)) => time_to_answer(&t, &x, &wall, converged),
                    Err(e) => {
                        stopped = Some(e);
                        None
                    }
                })
                .min_by(|a, b| a.0.total_cmp(&b.0));
            if let Some(why) = stopped {
                println!(
                    "{:<22} {:<24} {:>10} (stopped: {})",
                    name.trim_end_matches(".ron"),
                    label,
                    "-",
                    why.split(':').next().unwrap_or(&why)
                );
                continue;
            }
            match best {
                Some((wall, sim_t)) => {
                    let paper_wall = *paper.get_or_insert(wall);
                    println!(
                        "{:<22} {:<24} {:>10.2} {:>10.4} {:>8.1}x",
                        name.trim_end_matches(".ron"),
                        label,
                        sim_t,
                        wall,
                        paper_wall / wall
                    );
                }
                None => println!(
                    "{:<22} {:<24} {:>10} (never within 1 %)",
                    name.trim_end_matches(".ron"),
                    label,
                    "-"
                ),
            }
        }
        println!(
            "  converged speed {converged:.5} (explicit dt 1e-4 over [{}, {t_end}])",
            t_end / 2.0
        );
    }
}
