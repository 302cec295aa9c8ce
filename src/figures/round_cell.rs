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

/// Fig. 2B: speed against a (mu 0), and the error's convergence with the
/// mesh at small a.
pub fn fig2b(ctx: &Context) -> Result<Finding, FigureError> {
    let mut finding = speed_figure(
        ctx,
        "fig2b_speed_vs_a.sweep.ron",
        "fig2b",
        "tension.a",
        "a",
        "Fig. 2B: round cell, speed against a",
        "The steady speed against a agrees with Eq. 5, V = a / (eta R).",
    )?;
    finding.lines.extend(mesh_convergence(ctx)?);
    Ok(finding)
}

/// The Eq. 5 error at small a on the paper's mesh and finer ones (segment
/// and remesh lengths halved, dt quartered each time), with the order of
/// convergence in the segment length.
fn mesh_convergence(ctx: &Context) -> Result<Vec<String>, FigureError> {
    let (values, scales): (&[f64], &[f64]) = if ctx.mode == super::Mode::Quick {
        (&[0.05], &[1.0, 0.5])
    } else {
        (&[0.025, 0.05, 0.1], &[1.0, 0.5, 0.25])
    };
    let base = crate::scene::load(&ctx.scene_path("fig2a_round_cell.ron"))?;
    let mut jobs = vec![];
    for &a in values {
        for &scale in scales {
            let mut scene = base.clone();
            scene.expectations.clear();
            scene.set("tension.a", &a.to_string())?;
            scale_mesh(&mut scene, scale)?;
            jobs.push(crate::sweep::Job {
                index: jobs.len(),
                case: format!("a {a}, mesh x{scale}"),
                values: vec![
                    ("tension.a".into(), a.to_string()),
                    ("mesh_scale".into(), scale.to_string()),
                ],
                scene,
            });
        }
    }
    let swept = ["tension.a".to_string(), "mesh_scale".to_string()];
    let (table, _) = ctx.run_figure_jobs("fig2b_mesh", &jobs, &swept)?;
    let mut lines = vec![
        String::new(),
        "Eq. 5 error against the mesh (segment, l_long, l_short scaled; explicit dt scaled by the square; t 0..20, slope over 10..20), and the order p = log2(error ratio) per halving:".into(),
        String::new(),
        "| a | mesh | v ours | Eq. 5 | error | order p |".into(),
        "|---|---|---|---|---|---|".into(),
    ];
    for &a in values {
        let mut previous: Option<f64> = None;
        for &scale in scales {
            let Some(r) = (0..table.rows.len()).find(|&r| {
                table.number(r, "tension.a") == Some(a)
                    && table.number(r, "mesh_scale") == Some(scale)
            }) else {
                continue;
            };
            let vx = sweep_number(&table, r, "vx")?;
            let eq5 = round_cell_speed(a, radius(&table, r), 1.0, 0.0);
            let err = vx / eq5 - 1.0;
            let order = previous.map_or("-".to_string(), |e| format!("{:.2}", (e / err).log2()));
            previous = Some(err);
            lines.push(format!(
                "| {a} | x{scale} | {vx:.5} | {eq5:.5} | {:+.2} % | {order} |",
                100.0 * err
            ));
        }
    }
    Ok(lines)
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
/// sweep) and J along the surface against Eq. 12.1 (a = 0.1, mu = 0) on
/// the paper's mesh and finer ones.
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
    // J along the surface at the paper's mesh and finer ones, over the same
    // and over longer averaging times: what falls with the mesh at equal
    // averaging is discretisation, what falls with the averaging is noise.
    let base = crate::scene::load(&ctx.scene_path("fig2a_round_cell.ron"))?;
    let cases: &[(&str, f64, f64)] = if ctx.mode == super::Mode::Quick {
        &[("paper mesh", 1.0, 60.0), ("mesh/2", 0.5, 60.0)]
    } else {
        &[
            ("paper mesh", 1.0, 60.0),
            ("mesh/2", 0.5, 60.0),
            ("mesh/4", 0.25, 60.0),
            ("paper mesh", 1.0, 200.0),
            ("mesh/2", 0.5, 200.0),
        ]
    };
    let mut chart = Chart::new(
        "Eq. 12.1: surface turnover J along the round cell (a 0.1, mu 0)",
        "angle xi / R from the front",
        "J / rho0 = (dl/dt) / l",
    );
    let mut rows = vec![];
    lines.push(String::new());
    lines.push("J along the surface (a 0.1, mu 0, explicit; time average from t = 8 in 36 angle bins, samples every 0.05, those within 0.01 of a remesh skipped): the relative rms deviation from Eq. 12.1 and the residual's cos 2 xi / R and cos 4 xi / R parts (over the amplitude 2a / (eta R^2)).".into());
    lines.push(String::new());
    lines.push(
        "| mesh | dt | averaged over t | samples | rms deviation | cos 2 part | cos 4 part |"
            .into(),
    );
    lines.push("|---|---|---|---|---|---|---|".into());
    let mut amp = 0.0;
    for (k, &(label, scale, t_end)) in cases.iter().enumerate() {
        let mut scene = base.clone();
        scene.expectations.clear();
        scene.set("tension.a", "0.1")?;
        scale_mesh(&mut scene, scale)?;
        let profile = turnover_profile(&scene, 0.1, 8.0, t_end)?;
        amp = profile.amplitude;
        lines.push(format!(
            "| {label} | {:e} | 8..{t_end} | {} | {:.1} % | {:+.1} % | {:+.1} % |",
            scene.integrator.dt,
            profile.samples,
            100.0 * profile.rms,
            100.0 * profile.harmonics[0],
            100.0 * profile.harmonics[1]
        ));
        for &(theta, j, model) in &profile.bins {
            rows.push(vec![k as f64, scale, t_end, theta, j, model]);
        }
        chart = chart.with(Series::new(
            format!("simulation, {label}, t 8..{t_end}"),
            profile.bins.iter().map(|b| (b.0, b.1)).collect(),
            Kind::LineMarkers,
            2 + k,
        ));
    }
    let curve: Vec<(f64, f64)> = (0..=200)
        .map(|i| -std::f64::consts::PI + std::f64::consts::TAU * i as f64 / 200.0)
        .map(|t| (t, amp * t.cos()))
        .collect();
    write_csv(
        &out.join("eq12_1_flux.csv"),
        &[
            "case",
            "mesh_scale",
            "t_end",
            "theta",
            "j_over_rho0_sim",
            "j_over_rho0_eq12_1",
        ],
        &rows,
    )?;
    chart
        .with(Series::new(
            "Eq. 12.1: (2a / eta R^2) cos(xi / R)",
            curve,
            Kind::Line,
            0,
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
    Ok(Finding {
        figure: "Eq. 11 and Eq. 12.1: surface turnover".into(),
        claim: "V equals the turnover-weighted position integral (Eq. 11); for the round cell J = rho0 (2a/(eta R^2)) cos(xi/R).".into(),
        lines,
        files: vec!["eq11/eq11_velocity.{csv,svg,png}".into(), "eq11/eq12_1_flux.{csv,svg,png}".into()],
    })
}

/// Scales a circle's segment length, the remesh lengths and the explicit dt
/// (by `scale^2`: the tension stability limit goes as l^2).
fn scale_mesh(scene: &mut crate::scene::Scene, scale: f64) -> Result<(), FigureError> {
    if scale == 1.0 {
        return Ok(());
    }
    if let crate::scene::Geometry::Circle { segment_length, .. } = scene.geometry {
        scene.set(
            "geometry.segment_length",
            &(segment_length * scale).to_string(),
        )?;
    }
    if let Some(remesh) = scene.remesh {
        scene.set("remesh.l_long", &(remesh.l_long * scale).to_string())?;
        scene.set("remesh.l_short", &(remesh.l_short * scale).to_string())?;
    }
    scene.set(
        "integrator.dt",
        &(scene.integrator.dt * scale * scale).to_string(),
    )?;
    Ok(())
}

/// The time-averaged turnover J / rho0 = (dl/dt) / l along a round cell's
/// surface against Eq. 12.1.
struct TurnoverProfile {
    /// (bin centre angle, simulated J / rho0, Eq. 12.1 averaged over the bin).
    bins: Vec<(f64, f64, f64)>,
    /// Relative rms deviation from Eq. 12.1 over the bins.
    rms: f64,
    /// The residual's cos 2 theta and cos 4 theta parts over the amplitude.
    harmonics: [f64; 2],
    /// 2a / (eta R^2).
    amplitude: f64,
    /// Samples averaged.
    samples: usize,
}

/// J per outer segment, length-weighted and averaged over t in
/// [t_from, t_end] in 36 bins of the angle of the segment centre about the
/// cell centroid (from +x, the direction of motion); samples within 0.01 of
/// a remesh event (new nodes start with zero velocity) are skipped.
fn turnover_profile(
    scene: &crate::scene::Scene,
    a: f64,
    t_from: f64,
    t_end: f64,
) -> Result<TurnoverProfile, FigureError> {
    const BINS: usize = 36;
    let mut scene = scene.clone();
    scene.run.t_end = t_end;
    let mut sum = [0.0f64; BINS];
    let mut weight = [0.0f64; BINS];
    let mut samples = 0usize;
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
            let b = (((theta + std::f64::consts::PI) / std::f64::consts::TAU * BINS as f64)
                as usize)
                .min(BINS - 1);
            // Length-weighted mean of (dl/dt)/l: sum of dl/dt over sum of l.
            sum[b] += rate;
            weight[b] += p.segs.length[s];
        }
    })
    .map_err(|source| FigureError::Run {
        scene: scene.name.clone(),
        source,
    })?;
    let big_r = (area / samples.max(1) as f64 / std::f64::consts::PI).sqrt();
    let amplitude = 2.0 * a / (big_r * big_r);
    let mut bins = vec![];
    let (mut num, mut den) = (0.0, 0.0);
    let mut harmonics = [0.0; 2];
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
        let model = amplitude * (hi.sin() - lo.sin()) / (hi - lo);
        bins.push((theta, j, model));
        num += (j - model).powi(2);
        den += model * model;
        for (k, h) in harmonics.iter_mut().enumerate() {
            let m = 2.0 * (k + 1) as f64;
            *h += 2.0 * (j - model) * (m * theta).cos() / (BINS as f64 * amplitude);
        }
    }
    Ok(TurnoverProfile {
        bins,
        rms: (num / den).sqrt(),
        harmonics,
        amplitude,
        samples,
    })
}
