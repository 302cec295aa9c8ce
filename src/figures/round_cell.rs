//! Figs. 2B and 2C (steady speed of the round cell against a and mu, with
//! Eq. 5) and the Eq. 11 / Eq. 12.1 turnover checks.

use super::context::{Context, Finding, pct, write_csv};
use super::drive::state_with_velocity;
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
) -> Result<Finding, String> {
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
        let x = table.number(r, path).ok_or("missing swept column")?;
        let vx = table.number(r, "vx").ok_or("missing vx")?;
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
pub fn fig2b(ctx: &Context) -> Result<Finding, String> {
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
pub fn fig2c(ctx: &Context) -> Result<Finding, String> {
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
pub fn eq11(ctx: &Context) -> Result<Finding, String> {
    let (_, table, dir) = ctx.sweep("fig2b_speed_vs_a.sweep.ron")?;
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
    let r = (0..table.rows.len())
        .find(|&r| table.number(r, "tension.a") == Some(0.1))
        .ok_or("the Fig. 2B sweep has no a = 0.1 run")?;
    let (_, packed, vel) = state_with_velocity(&dir.join(format!("runs/{r:05}/final.ron")))?;
    let mut rates = vec![];
    length_rates(&packed.topo, &packed.segs, &vel, &mut rates);
    let centre = packed.cells.centroid[0];
    let big_r = (packed.cells.area[0] / std::f64::consts::PI).sqrt();
    let amp = 2.0 * 0.1 / (big_r * big_r);
    let mut rows = vec![];
    let mut sim = vec![];
    let (mut num, mut den) = (0.0, 0.0);
    for (s, &rate) in rates.iter().enumerate() {
        if packed.topo.segment_cells[s][1] != NO_CELL && packed.topo.segment_cells[s][0] != NO_CELL
        {
            continue;
        }
        let d = packed.segs.centre[s] - centre;
        let theta = d.y.atan2(d.x);
        let j = rate / packed.segs.length[s];
        let model = amp * theta.cos();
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
        "simulation (per segment)",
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
        "J along the surface (a 0.1, R = {big_r:.4}, {} outer segments): relative rms deviation from Eq. 12.1 = {:.1} % (amplitude 2a/(eta R^2) = {amp:.4}).",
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
