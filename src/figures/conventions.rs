//! The two readings of the paper's gamma_b on both figures that use it: the
//! Fig. 4B speed and the Fig. 5C angular velocity of the four-cell row, with
//! the inner boundaries carrying gamma_b in total or gamma_b per side.

use super::context::{Context, Finding, write_csv};
use super::error::FigureError;
use super::plot::{Chart, Kind, Series};
use crate::physics::params::InnerTension;
use crate::scene::{Scene, load};
use crate::sweep::{Job, Table};

/// The gamma_b values of each figure, full and quick.
fn grid(ctx: &Context) -> (&'static [f64], &'static [f64]) {
    if ctx.mode == super::Mode::Quick {
        (&[0.1, 0.5, 1.0], &[0.2, 0.6, 1.0])
    } else {
        (&[0.1, 0.2, 0.5, 1.0], &[0.1, 0.2, 0.4, 0.6, 0.8, 1.0])
    }
}

/// `scene` with the inner boundaries carrying `gamma_b` by `convention`.
fn with_convention(scene: &Scene, convention: &str, gamma_b: f64) -> Scene {
    let mut s = scene.clone();
    s.inner_tension = match convention {
        "Total" => InnerTension::Total { gamma_b },
        _ => InnerTension::PerSide { gamma_b },
    };
    s.expectations.clear();
    s
}

/// The table's numbers of `column` for one figure and convention, by gamma_b.
fn series(table: &Table, case: &str, column: &str) -> Vec<(f64, f64)> {
    let mut pts: Vec<(f64, f64)> = (0..table.rows.len())
        .filter(|&r| table.text(r, "case") == Some(case))
        .filter_map(|r| Some((table.number(r, "gamma_b")?, table.number(r, column)?)))
        .collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    pts
}

/// Both conventions on Fig. 4B (N = 4 row, t 0..20) and Fig. 5C (the Fig. 5
/// scene, t 0..30), at the paper's mesh.
pub fn conventions(ctx: &Context) -> Result<Finding, FigureError> {
    let fig4 = load(&ctx.scene_path("fig4_cluster_n4.ron"))?;
    let fig5 = load(&ctx.scene_path("fig5_rotation_gb02.ron"))?;
    let (g4, g5) = grid(ctx);
    let mut jobs = vec![];
    for convention in ["Total", "PerSide"] {
        for (figure, base, gammas) in [("4B", &fig4, g4), ("5C", &fig5, g5)] {
            for &g in gammas {
                jobs.push(Job {
                    index: jobs.len(),
                    case: format!("{figure} {convention}"),
                    values: vec![("gamma_b".into(), g.to_string())],
                    scene: with_convention(base, convention, g),
                });
            }
        }
    }
    let (table, _) = ctx.run_figure_jobs("conventions", &jobs, &["gamma_b".to_string()])?;
    let out = ctx.dir("conventions")?;
    let columns = [
        ("4B Total", "speed"),
        ("4B PerSide", "speed"),
        ("5C Total", "omega"),
        ("5C PerSide", "omega"),
    ];
    let data: Vec<Vec<(f64, f64)>> = columns
        .iter()
        .map(|(case, column)| series(&table, case, column))
        .collect();
    let mut gammas: Vec<f64> = data.iter().flatten().map(|p| p.0).collect();
    gammas.sort_by(f64::total_cmp);
    gammas.dedup();
    let mut lines = vec![
        "| gamma_b | 4B speed, Total | 4B speed, PerSide | 5C omega, Total | 5C omega, PerSide |"
            .into(),
        "|---|---|---|---|---|".into(),
    ];
    let mut rows = vec![];
    for &g in &gammas {
        let cell = |k: usize| data[k].iter().find(|p| p.0 == g).map(|p| p.1);
        let text = |k: usize| cell(k).map_or(String::new(), |v| format!("{v:.4}"));
        lines.push(format!(
            "| {g} | {} | {} | {} | {} |",
            text(0),
            text(1),
            text(2),
            text(3)
        ));
        rows.push(
            std::iter::once(g)
                .chain((0..4).map(|k| cell(k).unwrap_or(f64::NAN)))
                .collect(),
        );
    }
    let ends = |k: usize| match (data[k].first(), data[k].last()) {
        (Some(a), Some(b)) => format!("{:.2}", b.1 / a.1),
        _ => "-".into(),
    };
    lines.push(String::new());
    lines.push(format!(
        "Last over first gamma_b: 4B speed {} (Total), {} (PerSide); 5C omega {} (Total), {} (PerSide). Four-cell row at the paper's mesh; Total(g) is PerSide(g / 2).",
        ends(0),
        ends(1),
        ends(2),
        ends(3)
    ));
    write_csv(
        &out.join("conventions.csv"),
        &[
            "gamma_b",
            "speed_4b_total",
            "speed_4b_per_side",
            "omega_5c_total",
            "omega_5c_per_side",
        ],
        &rows,
    )?;
    let mut speed = Chart {
        y_from_zero: true,
        ..Chart::new(
            "Fig. 4B (N = 4 row) in both conventions",
            "gamma_b",
            "steady speed v",
        )
    };
    let mut omega = Chart {
        y_from_zero: true,
        ..Chart::new(
            "Fig. 5C (four-cell row) in both conventions",
            "gamma_b",
            "omega (CCW > 0)",
        )
    };
    for (k, (case, _)) in columns.iter().enumerate() {
        let kind = if case.ends_with("Total") {
            Kind::DashedMarkers
        } else {
            Kind::LineMarkers
        };
        let label = if case.ends_with("Total") {
            "gamma_b in total (Total)"
        } else {
            "gamma_b per side (PerSide)"
        };
        let s = Series::new(label, data[k].clone(), kind, 1 + k % 2);
        if k < 2 {
            speed = speed.with(s);
        } else {
            omega = omega.with(s);
        }
    }
    speed.save(&out.join("conventions_4b"))?;
    omega.save(&out.join("conventions_5c"))?;
    Ok(Finding {
        figure: "One convention for Figs. 4 and 5".into(),
        claim: "Sec. 3.7 uses the parameters of Sec. 3.6: one reading of gamma_b should give both the rise of the Fig. 4B speed and the fall of the Fig. 5C omega.".into(),
        lines,
        files: vec![
            "conventions/conventions.csv".into(),
            "conventions/conventions_{4b,5c}.{svg,png}".into(),
        ],
    })
}
