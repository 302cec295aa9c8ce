//! Figs. 2B and 2C (steady speed of the round cell against a and mu, with
//! Eq. 5) and the Eq. 11 / Eq. 12.1 turnover checks.

use super::context::{Context, Finding, pct, sweep_number, write_csv};
use super::error::FigureError;
use super::plot::{Chart, Kind, Series};
use crate::analytic::round_cell_speed;
use crate::physics::kinematics::length_rates;
use crate::physics::mesh::NO_CELL;
use crate::sweep::Table;

fn radius(table: &Table, r: usize) -> f64 {
    (table
        .number(r, "final_area")
        .unwrap_or(std::f64::consts::PI)
        / std::f64::consts::PI)
        .sqrt()
}

fn speed_figure(
    ctx: &Context,
    spec: &str,
    name: &str,
    path: &str,
    label: &str,
    title: &str,
    claim: &str,
) -> Result<Finding, FigureError> {
    let (_, table, _) = ctx.sweep(spec)?;
    let out = ctx.dir(name)?;
    let mut rows = vec![];
    let mut sim = vec![];
    let mut lines = vec![
        format!(
            "| {label} | v ours | Eq. 5 (R from the area) | error | Eq. 11 turnover velocity |"
        ),
        "|---|---|---|---|---|".into(),
    ];
    for r in 0..table.rows.len() {
        let x = sweep_number(&table, r, path)?;
        let vx = sweep_number(&table, r, "vx")?;
        let turn = table.number(r, "turnover_vx").unwrap_or(f64::NAN);
        let (a, mu) = if path == "tension.a" {
            (x, 0.0)
        } else {
            (0.1, x)
        };
        let eq5 = round_cell_speed(a, radius(&table, r), 1.0, mu);
        rows.push(vec![x, vx, eq5, turn]);
        sim.push((x, vx));
        lines.push(format!(
            "| {x} | {vx:.5} | {eq5:.5} | {:+.2} % | {turn:.5} |",
            pct(vx, eq5)
        ));
    }
    let (lo, hi) = (
        sim.first().map_or(0.0, |p| p.0),
        sim.last().map_or(1.0, |p| p.0),
    );
    let curve: Vec<(f64, f64)> = (0..=100)
        .map(|i| lo + (hi - lo) * i as f64 / 100.0)
        .map(|x| {
            let (a, mu) = if path == "tension.a" {
                (x, 0.0)
            } else {
                (0.1, x)
            };
            (x, round_cell_speed(a, 1.0, 1.0, mu))
        })
        .collect();
    write_csv(
        &out.join(format!("{name}.csv")),
        &[label, "v_sim", "v_eq5", "v_turnover_eq11"],
        &rows,
    )?;
    Chart::new(title, label, "steady speed v")
        .with(Series::new("simulation", sim, Kind::LineMarkers, 0))
        .with(Series::new("Eq. 5 (R = 1)", curve, Kind::Line, 1))
        .save(&out.join(name))?;
    Ok(Finding {
        figure: title.into(),
        claim: claim.into(),
        lines,
        files: vec![format!("{name}/{name}.{{csv,svg,png}}")],
    })
}

/// Fig. 2B: speed against a (mu 0).
pub fn fig2b(ctx: &Context) -> Result<Finding, FigureError> {
    speed_figure(
        ctx,
        "fig2b_speed_vs_a.sweep.ron",
        "fig2b",
        "tension.a",
        "a",
        "Fig. 2B: round cell, speed against a",
        "The steady speed against a agrees with Eq. 5, V = a / (eta R).",
    )
}

/// Fig. 2C: speed against mu (a 0.1).
pub fn fig2c(ctx: &Context) -> Result<Finding, FigureError> {
    speed_figure(
        ctx,
        "fig2c_speed_vs_mu.sweep.ron",
        "fig2c",
        "params.mu",
        "mu",
        "Fig. 2C: round cell, speed against mu",
        "The steady speed against mu agrees with Eq. 5, V = a / (eta R (1 + 2 mu / (eta R^2))).",
    )
}

/// Eq. 11 (turnover integral against the measured velocity, from the Fig. 2B
/// sweep) and J along the surface against Eq. 12.1 (a = 0.1, mu = 0).
pub fn eq11(ctx: &Context) -> Result<Finding, FigureError> {
    let (_, table, _) = ctx.sweep("fig2b_speed_vs_a.sweep.ron")?;
    let out = ctx.dir("eq11")?;
    let mut lines = vec![
        "| a | V measured (centroid slope) | V from Eq. 11 (turnover integral) | difference |"
            .into(),
        "|---|---|---|---|".into(),
    ];
    let mut pts = vec![];
    for r in 0..table.rows.len() {
        let (a, v, t) = (
            table.number(r, "tension.a").unwrap_or(f64::NAN),
            table.number(r, "vx").unwrap_or(f64::NAN),
            table.number(r, "turnover_vx").unwrap_or(f64::NAN),
        );
        pts.push((v, t));
        lines.push(format!("| {a} | {v:.5} | {t:.5} | {:+.2} % |", pct(t, v)));
    }
    // J = rho0 (dl/dt)/l per outer segment, averaged over the steady state
    // (t 8..t_end) in bins of the angle of the segment centre about the cell
    // centroid, measured from +x (the direction of motion); samples taken within
    // 0.01 of a remesh event (new nodes start with zero velocity) are skipped.
    let mut scene = crate::scene::load(&ctx.scene_path("fig2a_round_cell.ron"))?;
    scene.expectations.clear();
    scene.set("tension.a", "0.1")?;
    let t_end = if ctx.mode == super::Mode::Quick {
        60.0
    } else {
        200.0
    };
    let t_from = 8.0;
    scene.run.t_end = t_end;
    const BINS: usize = 36;
    let mut sum = [0.0f64; BINS];
    let mut weight = [0.0f64; BINS];
    let (mut samples, mut skipped) = (0usize, 0usize);
    let mut area = 0.0;
    let mut sim = crate::simulation::Simulation::from_scene(&scene)?;
    let mut generation = sim.packed().topology_generation;
    let mut last_remesh = f64::NEG_INFINITY;
    let mut next_sample = t_from;
    let mut rates = vec![];
    sim.run_until(t_end, |sim| {
        let e = sim.packed();
        let t = sim.time();
        if e.topology_generation != generation {
            generation = e.topology_generation;
            last_remesh = t;
        }
        if t + 1e-9 < next_sample {
            return;
        }
        next_sample += 0.05;
        if t - last_remesh < 0.01 || e.velocity.len() != e.state.pos.len() {
            skipped += 1;
            return;
        }
        samples += 1;
        let p = e.state;
        length_rates(&p.topo, &p.segs, e.velocity, &mut rates);
        let centre = p.cells.centroid[0];
        area += p.cells.area[0];
        for (s, &rate) in rates.iter().enumerate() {
            if p.topo.segment_cells[s][1] != NO_CELL && p.topo.segment_cells[s][0] != NO_CELL {
                continue;
            }
            let d = p.segs.centre[s] - centre;
            let theta = d.y.atan2(d.x);
            let l = p.segs.length[s];
            let b = (((theta + std::f64::consts::PI) / std::f64::consts::TAU * BINS as f64)
                as usize)
                .min(BINS - 1);
            // Length-weighted mean of (dl/dt)/l: sum of dl/dt over sum of l.
            sum[b] += rate;
            weight[b] += l;
        }
    })
    .map_err(|source| FigureError::Run {
        scene: scene.name.clone(),
        source,
    })?;
    let big_r = (area / samples.max(1) as f64 / std::f64::consts::PI).sqrt();
    let amp = 2.0 * 0.1 / (big_r * big_r);
    let mut rows = vec![];
    let mut sim = vec![];
    let (mut num, mut den) = (0.0, 0.0);
    for b in 0..BINS {
        if weight[b] <= 0.0 {
            continue;
        }
        let (lo, hi) = (
            -std::f64::consts::PI + std::f64::consts::TAU * b as f64 / BINS as f64,
            -std::f64::consts::PI + std::f64::consts::TAU * (b + 1) as f64 / BINS as f64,
        );
        let theta = 0.5 * (lo + hi);
        let j = sum[b] / weight[b];
        // Eq. 12.1 averaged over the bin.
        let model = amp * (hi.sin() - lo.sin()) / (hi - lo);
        rows.push(vec![theta, j, model]);
        sim.push((theta, j));
        num += (j - model).powi(2);
        den += model * model;
    }
    sim.sort_by(|a, b| a.0.total_cmp(&b.0));
    rows.sort_by(|a, b| a[0].total_cmp(&b[0]));
    let curve: Vec<(f64, f64)> = (0..=200)
        .map(|i| -std::f64::consts::PI + std::f64::consts::TAU * i as f64 / 200.0)
        .map(|t| (t, amp * t.cos()))
        .collect();
    write_csv(
        &out.join("eq12_1_flux.csv"),
        &["theta", "j_over_rho0_sim", "j_over_rho0_eq12_1"],
        &rows,
    )?;
    Chart::new(
        "Eq. 12.1: surface turnover J along the round cell (a 0.1, mu 0)",
        "angle xi / R from the front",
        "J / rho0 = (dl/dt) / l",
    )
    .with(Series::new(
        "simulation (time average, 36 bins)",
        sim,
        Kind::Markers,
        0,
    ))
    .with(Series::new(
        "Eq. 12.1: (2a / eta R^2) cos(xi / R)",
        curve,
        Kind::Line,
        1,
    ))
    .save(&out.join("eq12_1_flux"))?;
    let lo = pts.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
    let hi = pts.iter().map(|p| p.0).fold(0.0, f64::max);
    write_csv(
        &out.join("eq11_velocity.csv"),
        &["v_measured", "v_turnover"],
        &pts.iter().map(|p| vec![p.0, p.1]).collect::<Vec<_>>(),
    )?;
    Chart::new(
        "Eq. 11: turnover velocity against measured velocity",
        "V measured",
        "V from the turnover integral (Eq. 11)",
    )
    .with(Series::new("round cell, a swept", pts, Kind::Markers, 0))
    .with(Series::new(
        "identity",
        vec![(lo, lo), (hi, hi)],
        Kind::Dashed,
        1,
    ))
    .save(&out.join("eq11_velocity"))?;
    lines.push(String::new());
    lines.push(format!(
        "J along the surface (a 0.1, mu 0, R = {big_r:.4}, explicit dt 1e-4): time average over t = {t_from}..{t_end} ({samples} samples every 0.05, {skipped} skipped within 0.01 of a remesh) in {} angle bins: relative rms deviation from Eq. 12.1 = {:.1} % (amplitude 2a/(eta R^2) = {amp:.4}).",
        rows.len(),
        100.0 * (num / den).sqrt()
    ));
    Ok(Finding {
        figure: "Eq. 11 and Eq. 12.1: surface turnover".into(),
        claim: "V equals the turnover-weighted position integral (Eq. 11); for the round cell J = rho0 (2a/(eta R^2)) cos(xi/R).".into(),
        lines,
        files: vec!["eq11/eq11_velocity.{csv,svg,png}".into(), "eq11/eq12_1_flux.{csv,svg,png}".into()],
    })
}
