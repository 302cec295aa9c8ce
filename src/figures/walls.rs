//! Fig. 3B (speed against the wall half-distance d with Eq. 6 and its two
//! terms) and Fig. S2 (the same with the linear-gradient rule).

use super::context::{Context, Finding, pct, write_csv};
use super::error::FigureError;
use super::plot::{Chart, Kind, Series};
use crate::analytic::{walls_speed, walls_speed_terms};
use crate::sweep::Table;
use std::f64::consts::PI;

fn points(table: &Table) -> Vec<(f64, f64)> {
    let mut p: Vec<(f64, f64)> = (0..table.rows.len())
        .filter_map(|r| Some((table.number(r, "walls.d")?, table.number(r, "vx")?)))
        .collect();
    p.sort_by(|a, b| a.0.total_cmp(&b.0));
    p
}

/// Fig. 3B.
pub fn fig3b(ctx: &Context) -> Result<Finding, FigureError> {
    let (_, table, _) = ctx.sweep("fig3b_walls.sweep.ron")?;
    let out = ctx.dir("fig3b")?;
    let sim = points(&table);
    let mut lines = vec![
        "| d | v ours | Eq. 6 | error | caps term | straight term |".into(),
        "|---|---|---|---|---|---|".into(),
    ];
    let mut rows = vec![];
    for &(d, v) in &sim {
        let (caps, straight) = walls_speed_terms(d, 0.2, 1.0, PI);
        let eq6 = caps + straight;
        rows.push(vec![d, v, eq6, caps, straight]);
        lines.push(format!(
            "| {d} | {v:.4} | {eq6:.4} | {:+.2} % | {caps:.4} | {straight:.4} |",
            pct(v, eq6)
        ));
    }
    write_csv(
        &out.join("fig3b.csv"),
        &["d", "v_sim", "v_eq6", "eq6_caps", "eq6_straight"],
        &rows,
    )?;
    let ds: Vec<f64> = (0..=100).map(|i| 0.45 + 0.5 * i as f64 / 100.0).collect();
    let curve = |f: &dyn Fn(f64) -> f64| ds.iter().map(|&d| (d, f(d))).collect::<Vec<_>>();
    Chart {
        y_from_zero: true,
        ..Chart::new(
            "Fig. 3B: cell between walls, speed against d",
            "wall half-distance d",
            "steady speed v",
        )
    }
    .with(Series::new("simulation", sim, Kind::LineMarkers, 0))
    .with(Series::new(
        "Eq. 6",
        curve(&|d| walls_speed(d, 0.2, 1.0, PI)),
        Kind::Line,
        1,
    ))
    .with(Series::new(
        "Eq. 6, first term (caps)",
        curve(&|d| walls_speed_terms(d, 0.2, 1.0, PI).0),
        Kind::Dashed,
        4,
    ))
    .with(Series::new(
        "Eq. 6, second term (straight parts)",
        curve(&|d| walls_speed_terms(d, 0.2, 1.0, PI).1),
        Kind::Dashed,
        3,
    ))
    .save(&out.join("fig3b"))?;
    Ok(Finding {
        figure: "Fig. 3B: cell between walls".into(),
        claim: "The speed rises as d falls, in good agreement with Eq. 6; the caps term falls and the straight-part term rises as d falls.".into(),
        lines,
        files: vec!["fig3b/fig3b.{csv,svg,png}".into()],
    })
}

/// Fig. S2.
pub fn figs2(ctx: &Context) -> Result<Finding, FigureError> {
    let (_, table, _) = ctx.sweep("figS2_walls_gradient.sweep.ron")?;
    let out = ctx.dir("figS2")?;
    let sim = points(&table);
    let polar = ctx
        .sweep("fig3b_walls.sweep.ron")
        .map(|(_, t, _)| points(&t))
        .unwrap_or_default();
    write_csv(
        &out.join("figS2.csv"),
        &["d", "v_sim"],
        &sim.iter().map(|p| vec![p.0, p.1]).collect::<Vec<_>>(),
    )?;
    let mut lines = vec![
        "| d | v, linear gradient (0.8 front, 1.2 rear) | v, polar rule (Fig. 3B) |".into(),
        "|---|---|---|".into(),
    ];
    for &(d, v) in &sim {
        let p = polar
            .iter()
            .find(|q| (q.0 - d).abs() < 1e-9)
            .map_or("".into(), |q| format!("{:.4}", q.1));
        lines.push(format!("| {d} | {v:.4} | {p} |"));
    }
    if let (Some(a), Some(b)) = (sim.first(), sim.last()) {
        lines.push(format!(
            "\nRatio v(d = {}) / v(d = {}): {:.2} with the gradient rule{}",
            a.0,
            b.0,
            a.1 / b.1,
            match (polar.first(), polar.last()) {
                (Some(p), Some(q)) => format!(", {:.2} with the polar rule", p.1 / q.1),
                _ => String::new(),
            }
        ));
    }
    Chart {
        y_from_zero: true,
        ..Chart::new(
            "Fig. S2: walls with the linear-gradient rule",
            "wall half-distance d",
            "steady speed v",
        )
    }
    .with(Series::new(
        "linear gradient 0.8 / 1.2",
        sim,
        Kind::LineMarkers,
        2,
    ))
    .with(Series::new(
        "polar rule (Fig. 3B)",
        polar,
        Kind::LineMarkers,
        7,
    ))
    .save(&out.join("figS2"))?;
    Ok(Finding {
        figure: "Fig. S2: walls, linear-gradient rule".into(),
        claim: "With tension rising linearly from 0.8 (front) to 1.2 (rear) the speed still rises as d falls, more moderately than in Fig. 3B.".into(),
        lines,
        files: vec!["figS2/figS2.{csv,svg,png}".into()],
    })
}
