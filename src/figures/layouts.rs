//! How much the steady cluster speed depends on the initial layout, which the
//! paper does not give: the same N and gamma_b from different layouts.

use super::context::{Context, Finding, write_csv};
use super::plot::{Chart, Kind, Series};
use crate::scene::{Geometry, Layout, load};
use crate::sweep::{Job, RunnerOptions, Shard, run_jobs};

/// The layouts compared: (label, N, layout, rotation).
fn layout_list() -> Vec<(String, u32, Layout, f64)> {
    vec![
        (
            "N2 sectors cut across x".to_string(),
            2,
            Layout::Sectors,
            0.0,
        ),
        (
            "N2 sectors cut along x".to_string(),
            2,
            Layout::Sectors,
            std::f64::consts::FRAC_PI_2,
        ),
        (
            "N4 sectors (quadrants)".to_string(),
            4,
            Layout::Sectors,
            0.0,
        ),
        (
            "N4 sectors rotated 45 deg".to_string(),
            4,
            Layout::Sectors,
            std::f64::consts::FRAC_PI_4,
        ),
        (
            "N4 ring of 3 around 1".to_string(),
            4,
            Layout::Rings { inner: 1 },
            0.0,
        ),
        (
            "N10 ring of 7 around 3".to_string(),
            10,
            Layout::Rings { inner: 3 },
            0.0,
        ),
        (
            "N10 ring of 8 around 2".to_string(),
            10,
            Layout::Rings { inner: 2 },
            0.0,
        ),
    ]
}

/// The layout study.
pub fn layouts_figure(ctx: &Context) -> Result<Finding, String> {
    let base = load(&ctx.scene_path("fig4_cluster_n4.ron")).map_err(|e| e.to_string())?;
    let gammas: &[f64] = if ctx.mode == super::Mode::Quick {
        &[0.2, 1.0]
    } else {
        &[0.2, 0.5, 1.0]
    };
    let t_end = if ctx.mode == super::Mode::Quick {
        12.0
    } else {
        20.0
    };
    let all = layout_list();
    let mut jobs = vec![];
    for (k, (label, n, layout, rotation)) in all.iter().enumerate() {
        for &g in gammas {
            let mut scene = base.clone();
            scene.geometry = Geometry::Cluster {
                cells: *n,
                segment_length: 0.2,
                center: (0.0, 0.0),
                rotation: *rotation,
                layout: *layout,
            };
            scene.run.t_end = t_end;
            scene
                .set("inner_tension.gamma_b", &g.to_string())
                .map_err(|e| e.to_string())?;
            scene.validate().map_err(|e| format!("{label}: {e}"))?;
            jobs.push(Job {
                index: jobs.len(),
                case: label.clone(),
                values: vec![
                    ("layout".into(), k.to_string()),
                    ("inner_tension.gamma_b".into(), g.to_string()),
                ],
                scene,
            });
        }
    }
    let swept = vec!["layout".to_string(), "inner_tension.gamma_b".to_string()];
    let opts = RunnerOptions {
        out: ctx.out.join("sweeps/layouts"),
        shard: Shard::ALL,
        threads: ctx.threads,
        progress: false,
    };
    let (table, _) = run_jobs(&jobs, &swept, &opts).map_err(|e| e.to_string())?;
    let out = ctx.dir("layouts")?;
    let mut chart = Chart {
        y_from_zero: true,
        ..Chart::new(
            "Cluster speed against gamma_b for different initial layouts",
            "gamma_b (total)",
            "steady speed v",
        )
    };
    let mut lines = vec![
        "| layout | gamma_b | speed | vx | vy | max clusters |".into(),
        "|---|---|---|---|---|---|".into(),
    ];
    let mut rows = vec![];
    for (k, (label, n, _, _)) in all.iter().enumerate() {
        let mut pts = vec![];
        for r in (0..table.rows.len()).filter(|&r| table.text(r, "case") == Some(label)) {
            let g = table.number(r, "inner_tension.gamma_b").unwrap_or(f64::NAN);
            let v = table.number(r, "speed").unwrap_or(f64::NAN);
            let vx = table.number(r, "vx").unwrap_or(f64::NAN);
            let vy = table.number(r, "vy").unwrap_or(f64::NAN);
            let mc = table.number(r, "max_clusters").unwrap_or(f64::NAN);
            pts.push((g, v));
            rows.push(vec![k as f64, *n as f64, g, v, vx, vy, mc]);
            lines.push(format!(
                "| {label} | {g} | {v:.4} | {vx:+.4} | {vy:+.4} | {mc} |"
            ));
        }
        chart = chart.with(Series::new(label.clone(), pts, Kind::LineMarkers, k + 1));
    }
    write_csv(
        &out.join("layouts.csv"),
        &[
            "layout",
            "n_cells",
            "gamma_b",
            "speed",
            "vx",
            "vy",
            "max_clusters",
        ],
        &rows,
    )?;
    chart.save(&out.join("layouts"))?;
    Ok(Finding {
        figure: "Cluster layouts".into(),
        claim: "The paper gives no initial layouts for N = 2, 3, 4, 10.".into(),
        lines,
        files: vec!["layouts/layouts.{csv,svg,png}".into()],
    })
}

/// `layouts` as a figure function.
pub fn layouts(ctx: &Context) -> Result<Finding, String> {
    layouts_figure(ctx)
}
