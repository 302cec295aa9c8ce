//! Fig. 1C: radius of the shrinking 40-gon against the Lambert-W solution and
//! the exact ODE of the discrete 40-gon.

use super::context::{Context, Finding, csv_column, pct, sweep_number, write_csv};
use super::error::FigureError;
use super::plot::{Chart, Kind, Series};
use crate::analytic::{regular_polygon_radius, shrinking_circle_radius};

/// Fig. 1C for mu = 0, 0.1, 0.5.
pub fn fig1c(ctx: &Context) -> Result<Finding, FigureError> {
    let (_, table, dir) = ctx.sweep("fig1c_shrinking_circle.sweep.ron")?;
    let out = ctx.dir("fig1c")?;
    let mut chart = Chart::new("Fig. 1C: shrinking circle", "t", "r(t)");
    let mut rows = vec![];
    let mut lines = vec![
        "| mu | r(0.4) ours | Lambert W | error | exact 40-gon ODE | error vs 40-gon | worst error vs Lambert W while r > 0.3 |".to_string(),
        "|---|---|---|---|---|---|---|".to_string(),
    ];
    for r in 0..table.rows.len() {
        let mu = sweep_number(&table, r, "params.mu")?;
        let run = dir.join(format!("runs/{:05}/timeseries.csv", r));
        let t = csv_column(&run, "t")?;
        let rad = csv_column(&run, "radius")?;
        let lw = |t: f64| shrinking_circle_radius(t, 1.0, 1.0, 1.0, mu);
        let mut sim = vec![];
        let mut worst: f64 = 0.0;
        for (&t, &r_sim) in t.iter().zip(&rad) {
            let exact = lw(t);
            let ngon = regular_polygon_radius(t, 1.0, 40, 1.0, 1.0, mu);
            rows.push(vec![mu, t, r_sim, exact, ngon]);
            sim.push((t, r_sim));
            if exact > 0.3 {
                let e = pct(r_sim, exact);
                if e.abs() > worst.abs() {
                    worst = e;
                }
            }
        }
        let k = t
            .iter()
            .position(|&x| (x - 0.4).abs() < 1e-6)
            .ok_or_else(|| FigureError::NoSample {
                path: run.clone(),
                t: 0.4,
            })?;
        let (ours, exact) = (rad[k], lw(0.4));
        let ngon = regular_polygon_radius(0.4, 1.0, 40, 1.0, 1.0, mu);
        lines.push(format!(
            "| {mu} | {ours:.4} | {exact:.4} | {:+.2} % | {ngon:.5} | {:.1e} | {worst:+.2} % |",
            pct(ours, exact),
            (ours - ngon).abs()
        ));
        let end = t.last().copied().unwrap_or(0.5);
        let curve: Vec<(f64, f64)> = (0..=200)
            .map(|i| end * i as f64 / 200.0)
            .map(|t| (t, lw(t)))
            .filter(|p| p.1.is_finite())
            .collect();
        let colour = 1 + r;
        chart = chart
            .with(Series::new(
                format!("mu = {mu}, simulation"),
                sim.into_iter().step_by(2).collect(),
                Kind::Markers,
                colour,
            ))
            .with(Series::new(
                format!("mu = {mu}, Lambert W"),
                curve,
                Kind::Line,
                colour,
            ));
    }
    write_csv(
        &out.join("fig1c.csv"),
        &["mu", "t", "r_sim", "r_lambert_w", "r_40gon_ode"],
        &rows,
    )?;
    chart.save(&out.join("fig1c"))?;
    Ok(Finding {
        figure: "Fig. 1C: shrinking circle".into(),
        claim: "r(t) of the simulated 40-gon agrees well with the Lambert-W solution (mu 0.1)."
            .into(),
        lines,
        files: vec!["fig1c/fig1c.{csv,svg,png}".into()],
    })
}
