//! How much the steady cluster speed depends on the initial layout, which the
//! paper does not give: the same N and gamma_b from different layouts.

use super::clusters::render_final;
use super::context::{Context, Finding, write_csv};
use super::error::FigureError;
use super::plot::{Chart, Kind, Series};
use crate::scene::{Geometry, Layout, load};
use crate::sweep::Job;

/// The layouts compared: (label, N, layout, rotation); `seeds` Voronoi
/// tilings (30 Lloyd steps) per N = 4 and 10.
fn layout_list(seeds: u64) -> Vec<(String, u32, Layout, f64)> {
    let mut list = vec![
        (
            "N2 sectors cut across x (= row)".to_string(),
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
        ("N3 row".to_string(), 3, Layout::Row, 0.0),
        ("N3 sectors".to_string(), 3, Layout::Sectors, 0.0),
        ("N4 row".to_string(), 4, Layout::Row, 0.0),
        ("N10 row".to_string(), 10, Layout::Row, 0.0),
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
    ];
    for n in [4, 10] {
        for seed in 0..seeds {
            list.push((
                format!("N{n} Voronoi seed {seed}"),
                n,
                Layout::Voronoi { seed, relax: 30 },
                0.0,
            ));
        }
    }
    list
}

/// The layout study.
pub fn layouts_figure(ctx: &Context) -> Result<Finding, FigureError> {
    let base = load(&ctx.scene_path("fig4_cluster_n4.ron"))?;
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
    let all = layout_list(if ctx.mode == super::Mode::Quick { 4 } else { 8 });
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
            scene.set("inner_tension.gamma_b", &g.to_string())?;
            scene.validate().map_err(|source| FigureError::Layout {
                layout: label.clone(),
                source: Box::new(source),
            })?;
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
    let (table, runs) = ctx.run_figure_jobs("layouts", &jobs, &swept)?;
    let out = ctx.dir("layouts")?;
    let mut chart = Chart {
        y_from_zero: true,
        ..Chart::new(
            "Cluster speed against gamma_b for different initial layouts",
            "gamma_b (per side)",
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
    // How much the speed depends on the layout: spread over all layouts of one N.
    lines.push(String::new());
    lines.push(
        "| N | gamma_b | layouts | slowest | fastest | (max - min) / mean | Voronoi seeds: mean +- sd |"
            .into(),
    );
    lines.push("|---|---|---|---|---|---|---|".into());
    for n in [2.0, 3.0, 4.0, 10.0] {
        for &g in gammas {
            let sel: Vec<&Vec<f64>> = rows
                .iter()
                .filter(|r| r[1] == n && (r[2] - g).abs() < 1e-12 && r[3].is_finite())
                .collect();
            if sel.is_empty() {
                continue;
            }
            let v: Vec<f64> = sel.iter().map(|r| r[3]).collect();
            let (lo, hi) = v
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                    (a.min(x), b.max(x))
                });
            let mean = v.iter().sum::<f64>() / v.len() as f64;
            let vor: Vec<f64> = sel
                .iter()
                .filter(|r| matches!(all[r[0] as usize].2, Layout::Voronoi { .. }))
                .map(|r| r[3])
                .collect();
            let vor_text = if vor.len() >= 2 {
                let m = vor.iter().sum::<f64>() / vor.len() as f64;
                let sd = (vor.iter().map(|x| (x - m).powi(2)).sum::<f64>()
                    / (vor.len() - 1) as f64)
                    .sqrt();
                format!("{m:.4} +- {sd:.4} ({} seeds)", vor.len())
            } else {
                "-".into()
            };
            lines.push(format!(
                "| {n} | {g} | {} | {lo:.4} | {hi:.4} | {:.0} % | {vor_text} |",
                v.len(),
                100.0 * (hi - lo) / mean
            ));
        }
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
    // The steady shapes (Fig. 4C) of every layout at the smallest and the
    // largest gamma_b, where the paper describes them.
    let (lo, hi) = (gammas[0], gammas[gammas.len() - 1]);
    let shapes = ctx.dir("layouts/shapes")?;
    for (r, job) in jobs.iter().enumerate() {
        let Some(g) = job
            .values
            .iter()
            .find(|(p, _)| p == "inner_tension.gamma_b")
            .and_then(|(_, v)| v.parse::<f64>().ok())
        else {
            continue;
        };
        if g != lo && g != hi {
            continue;
        }
        let name = format!("{}_gb{g}.png", file_name(&job.case));
        render_final(
            &runs.join(format!("runs/{r:05}/final.ron")),
            &shapes.join(name),
        )?;
    }
    Ok(Finding {
        figure: "Cluster layouts".into(),
        claim: "The paper gives no initial layouts for N = 2, 3, 4, 10.".into(),
        lines,
        files: vec![
            "layouts/layouts.{csv,svg,png}".into(),
            format!("layouts/shapes/<layout>_gb{{{lo},{hi}}}.png (steady shapes)"),
        ],
    })
}

/// A layout label as a file name: lower case, words joined by `_`.
fn file_name(label: &str) -> String {
    label
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '_'
            }
        })
        .collect::<String>()
        .split('_')
        .filter(|w| !w.is_empty())
        .collect::<Vec<_>>()
        .join("_")
}

/// `layouts` as a figure function.
pub fn layouts(ctx: &Context) -> Result<Finding, FigureError> {
    layouts_figure(ctx)
}
