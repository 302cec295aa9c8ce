//! Fig. 4B (cluster speed against gamma_b for N = 2, 3, 4, 10) and Fig. 4C (the
//! steady shapes, rendered offscreen).

use super::context::{Context, Finding, write_csv};
use super::drive::packed_now;
use super::error::FigureError;
use super::plot::{Chart, Kind, Series};
use crate::render::{RenderOptions, save_png};
use crate::scene::load;
use crate::simulation::Simulation;

/// Fig. 4B.
pub fn fig4b(ctx: &Context) -> Result<Finding, FigureError> {
    let (_, table, _) = ctx.sweep("fig4b_clusters.sweep.ron")?;
    let out = ctx.dir("fig4b")?;
    let mut chart = Chart {
        y_from_zero: true,
        ..Chart::new(
            "Fig. 4B: cluster speed against gamma_b (per side)",
            "gamma_b",
            "steady speed v",
        )
    };
    let mut rows = vec![];
    let mut lines = vec![
        "| N | gamma_b | v ours | vx | vy | clusters (max) |".into(),
        "|---|---|---|---|---|---|".into(),
    ];
    let mut cases: Vec<String> = vec![];
    for r in 0..table.rows.len() {
        let c = table.text(r, "case").unwrap_or("").to_string();
        if !cases.contains(&c) {
            cases.push(c);
        }
    }
    for (k, case) in cases.iter().enumerate() {
        let mut pts = vec![];
        for r in (0..table.rows.len()).filter(|&r| table.text(r, "case") == Some(case)) {
            let n: f64 = case.trim_start_matches('N').parse().unwrap_or(f64::NAN);
            let g = table.number(r, "inner_tension.gamma_b").unwrap_or(f64::NAN);
            let v = table.number(r, "speed").unwrap_or(f64::NAN);
            let (vx, vy) = (
                table.number(r, "vx").unwrap_or(f64::NAN),
                table.number(r, "vy").unwrap_or(f64::NAN),
            );
            let mc = table.number(r, "max_clusters").unwrap_or(f64::NAN);
            rows.push(vec![n, g, v, vx, vy, mc]);
            pts.push((g, v));
            lines.push(format!(
                "| {n} | {g} | {v:.4} | {vx:+.4} | {vy:+.4} | {mc} |"
            ));
        }
        chart = chart.with(Series::new(
            format!("N = {}", case.trim_start_matches('N')),
            pts,
            Kind::LineMarkers,
            k + 1,
        ));
    }
    write_csv(
        &out.join("fig4b.csv"),
        &["n_cells", "gamma_b", "speed", "vx", "vy", "max_clusters"],
        &rows,
    )?;
    chart.save(&out.join("fig4b"))?;
    Ok(Finding {
        figure: "Fig. 4B: cluster migration".into(),
        claim: "Cluster speed tends to increase with gamma_b (for N = 2, 3, 4, 10).".into(),
        lines,
        files: vec!["fig4b/fig4b.{csv,svg,png}".into()],
    })
}

/// The state of a run's `final.ron` as a 400 x 300 PNG.
pub fn render_final(state: &std::path::Path, png: &std::path::Path) -> Result<(), FigureError> {
    let scene = load(state)?;
    let sim = Simulation::from_scene(&scene)?;
    let packed = packed_now(&sim);
    let opts = RenderOptions {
        width: 400,
        height: 300,
        ..RenderOptions::default()
    };
    save_png(png, &packed, scene.walls.as_ref(), &opts)?;
    Ok(())
}

/// Fig. 4C: the final state of every Fig. 4B run as a PNG.
pub fn fig4c(ctx: &Context) -> Result<Finding, FigureError> {
    let (_, table, dir) = ctx.sweep("fig4b_clusters.sweep.ron")?;
    let out = ctx.dir("fig4c")?;
    let mut files = vec![];
    for r in 0..table.rows.len() {
        let case = table.text(r, "case").unwrap_or("");
        let g = table.text(r, "inner_tension.gamma_b").unwrap_or("");
        let name = format!("{case}_gb{g}.png");
        render_final(
            &dir.join(format!("runs/{r:05}/final.ron")),
            &out.join(&name),
        )?;
        files.push(format!("fig4c/{name}"));
    }
    Ok(Finding {
        figure: "Fig. 4C: steady cluster shapes".into(),
        claim: "Small gamma_b gives a round cluster; large gamma_b shrinks the inner boundaries and rounds the outer cells.".into(),
        lines: vec![format!("- {} final states rendered (one per N and gamma_b), see the files.", files.len())],
        files,
    })
}
