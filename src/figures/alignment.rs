//! Velocity alignment (movies S13, S14): a four-cell cluster whose polarities
//! relax to the cell velocities, from random initial polarities over many
//! seeds: how many end rotating, and which way.

use super::context::{Context, Finding, write_csv};
use super::error::FigureError;
use crate::scene::{CellOverride, load};
use crate::sweep::Job;

/// SplitMix64: the initial polarities of seed `s`.
fn polarities(seed: u64, n: usize) -> Vec<f64> {
    let mut x = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15).wrapping_add(1);
    (0..n)
        .map(|_| {
            x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = x;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^= z >> 31;
            (z >> 11) as f64 / (1u64 << 53) as f64 * std::f64::consts::TAU
        })
        .collect()
}

/// |omega| above this counts as rotating.
const ROTATING: f64 = 0.01;

/// The velocity-alignment statistics.
pub fn alignment(ctx: &Context) -> Result<Finding, FigureError> {
    let base = load(&ctx.scene_path("velocity_alignment.ron"))?;
    let (seeds, t_end) = if ctx.mode == super::Mode::Quick {
        (20, 30.0)
    } else {
        (40, 50.0)
    };
    let mut jobs = vec![];
    for s in 0..seeds {
        let mut scene = base.clone();
        let phis = polarities(s, 4);
        scene.cells = phis
            .iter()
            .enumerate()
            .map(|(id, &p)| CellOverride {
                id: id as u32,
                polarity: Some(p),
                ..Default::default()
            })
            .collect();
        scene.seed = s;
        scene.run.t_end = t_end;
        let mut values = vec![("seed".to_string(), s.to_string())];
        values.extend(
            phis.iter()
                .enumerate()
                .map(|(k, p)| (format!("cells[{k}].polarity"), format!("{p:.4}"))),
        );
        jobs.push(Job {
            index: jobs.len(),
            case: String::new(),
            values,
            scene,
        });
    }
    let swept: Vec<String> = jobs[0].values.iter().map(|v| v.0.clone()).collect();
    let (table, _) = ctx.run_figure_jobs("alignment", &jobs, &swept)?;
    let out = ctx.dir("alignment")?;
    let (mut ccw, mut cw, mut other, mut detached) = (0, 0, 0, 0);
    let mut rows = vec![];
    for r in 0..table.rows.len() {
        let w = table.number(r, "omega").unwrap_or(f64::NAN);
        let v = table.number(r, "speed").unwrap_or(f64::NAN);
        let mc = table.number(r, "max_clusters").unwrap_or(f64::NAN);
        if mc > 1.0 {
            detached += 1;
        }
        let class = if w > ROTATING {
            ccw += 1;
            1.0
        } else if w < -ROTATING {
            cw += 1;
            -1.0
        } else {
            other += 1;
            0.0
        };
        rows.push(vec![r as f64, w, v, class, mc]);
    }
    write_csv(
        &out.join("alignment.csv"),
        &["seed", "omega", "speed", "rotation", "max_clusters"],
        &rows,
    )?;
    let n = table.rows.len();
    Ok(Finding {
        figure: "Velocity alignment (S13, S14)".into(),
        claim: "From any initial polarities the cluster ends rotating; clockwise or counter-clockwise depending on the initial polarities.".into(),
        lines: vec![
            format!("- {n} seeds (uniform random initial polarities, tau 1, no noise, gamma_b 0.2 per side), t = 0..{t_end}, omega measured over the second half"),
            format!("- rotating (|omega| > {ROTATING}): {} of {n} ({:.0} %): {ccw} counter-clockwise, {cw} clockwise; not rotating: {other}; runs where a cell detached: {detached}", ccw + cw, 100.0 * (ccw + cw) as f64 / n as f64),
        ],
        files: vec!["alignment/alignment.csv".into()],
    })
}
