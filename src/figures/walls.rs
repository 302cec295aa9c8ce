//! Fig. 3B (speed against the wall half-distance d with Eq. 6 and its two
//! terms) and Fig. S2 (the same with the linear-gradient rule).

use super::context::{Context, Finding, pct, write_csv};
use super::error::FigureError;
use super::plot::{Chart, Kind, Series};
use crate::analytic::{stadium_speed, walls_speed, walls_speed_terms};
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
    let (_, arc_table, _) = ctx.sweep("figS2_walls_arc_gradient.sweep.ron")?;
    let out = ctx.dir("figS2")?;
    let angle = points(&table);
    let arc = points(&arc_table);
    let polar = ctx
        .sweep("fig3b_walls.sweep.ron")
        .map(|(_, t, _)| points(&t))
        .unwrap_or_default();
    // The analytic speeds of the exact stadium for the three rules.
    let (front, rear, a) = (0.8, 1.2, 0.2);
    let exact = |d: f64| {
        (
            stadium_speed(d, 1.0, PI, |p| front + (rear - front) * p.theta.abs() / PI),
            stadium_speed(d, 1.0, PI, |p| {
                front + (rear - front) * p.arc_from_front / p.half_perimeter
            }),
            stadium_speed(d, 1.0, PI, |p| 1.0 - a * p.theta.cos()),
        )
    };
    let mut rows = vec![];
    let mut lines = vec![
        "| d | v, angle reading (LinearGradient) | analytic | v, arc-length reading (ArcGradient) | analytic | v, polar rule (Fig. 3B) | Eq. 6 |".into(),
        "|---|---|---|---|---|---|---|".into(),
    ];
    let at = |pts: &[(f64, f64)], d: f64| {
        pts.iter()
            .find(|q| (q.0 - d).abs() < 1e-9)
            .map_or(f64::NAN, |q| q.1)
    };
    for &(d, v) in &angle {
        let (ea, el, ep) = exact(d);
        let (va, vp) = (at(&arc, d), at(&polar, d));
        rows.push(vec![d, v, ea, va, el, vp, ep]);
        lines.push(format!(
            "| {d} | {v:.4} | {ea:.4} | {va:.4} | {el:.4} | {vp:.4} | {ep:.4} |"
        ));
    }
    if let (Some(first), Some(last)) = (rows.first(), rows.last()) {
        lines.push(String::new());
        lines.push(format!(
            "From d = {} to d = {}: ratio v(first) / v(last) and difference v(first) - v(last)",
            first[0], last[0]
        ));
        lines.push(String::new());
        lines.push("| rule | simulated ratio | analytic ratio | simulated difference | analytic difference |".into());
        lines.push("|---|---|---|---|---|".into());
        for (name, sim, model) in [
            ("angle reading", 1, 2),
            ("arc-length reading", 3, 4),
            ("polar rule (Fig. 3B)", 5, 6),
        ] {
            lines.push(format!(
                "| {name} | {:.3} | {:.3} | {:.4} | {:.4} |",
                first[sim] / last[sim],
                first[model] / last[model],
                first[sim] - last[sim],
                first[model] - last[model]
            ));
        }
    }
    write_csv(
        &out.join("figS2.csv"),
        &[
            "d",
            "v_angle_sim",
            "v_angle_exact",
            "v_arc_sim",
            "v_arc_exact",
            "v_polar_sim",
            "v_polar_eq6",
        ],
        &rows,
    )?;
    let col = |k: usize| rows.iter().map(|r| (r[0], r[k])).collect::<Vec<_>>();
    Chart {
        y_from_zero: true,
        ..Chart::new(
            "Fig. S2: walls with the tension rising from front (0.8) to rear (1.2)",
            "wall half-distance d",
            "steady speed v",
        )
    }
    .with(Series::new(
        "linear in the angle, simulated",
        col(1),
        Kind::LineMarkers,
        2,
    ))
    .with(Series::new(
        "linear in the angle, exact stadium",
        col(2),
        Kind::Dashed,
        2,
    ))
    .with(Series::new(
        "linear in the arc length, simulated",
        col(3),
        Kind::LineMarkers,
        3,
    ))
    .with(Series::new(
        "linear in the arc length, exact stadium",
        col(4),
        Kind::Dashed,
        3,
    ))
    .with(Series::new(
        "polar rule (Fig. 3B), simulated",
        col(5),
        Kind::LineMarkers,
        7,
    ))
    .with(Series::new("Eq. 6", col(6), Kind::Dashed, 7))
    .save(&out.join("figS2"))?;
    Ok(Finding {
        figure: "Fig. S2: walls, linear-gradient rule".into(),
        claim: "With tension rising linearly from 0.8 (front) to 1.2 (rear) the speed still rises as d falls, more moderately than in Fig. 3B.".into(),
        lines,
        files: vec!["figS2/figS2.{csv,svg,png}".into()],
    })
}
