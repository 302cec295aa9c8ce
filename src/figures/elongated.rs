//! Fig. 2D: the elongated cell turns its long axis from y to x and ends faster:
//! trajectory, long-axis angle and speed over time (and its movie).

use super::context::{Context, Finding, write_csv};
use super::drive::{drive, packed_now};
use super::error::FigureError;
use super::movies::MovieWriter;
use super::plot::{Chart, Kind, Series};
use super::shape::long_axis_angle;
use crate::scene::load;
use crate::simulation::Simulation;
use glam::DVec2;

/// Length of the Fig. 2D runs: the symmetric start turns late (the turn grows
/// from the first remesh event that breaks its mirror symmetry), so the run
/// goes on well past the paper's t = 60.
const T_END: f64 = 150.0;

/// First time after which the long axis stays within 10 degrees of x.
fn settled(rows: &[Vec<f64>]) -> Option<f64> {
    let last_off = rows.iter().rposition(|r| r[6].abs() >= 10.0)?;
    rows.get(last_off + 1).map(|r| r[0])
}

/// Columns of the Fig. 2D tables, one row per recorded sample.
const COLUMNS: [&str; 7] = ["t", "cx", "cy", "vx", "vy", "speed", "long_axis_deg"];

/// The row of the latest recorded sample (time, centroid, velocity, speed,
/// long-axis angle in degrees), if a sample was recorded.
fn sample_row(sim: &Simulation) -> Option<Vec<f64>> {
    let c = sim.recorder().cells.last()?;
    let p = &sim.packed().state;
    let ring: Vec<DVec2> = p.topo.ring(0).iter().map(|&i| p.pos[i as usize]).collect();
    Some(vec![
        c.t,
        c.centroid.x,
        c.centroid.y,
        c.velocity.x,
        c.velocity.y,
        c.velocity.length(),
        long_axis_angle(&ring).to_degrees(),
    ])
}

/// Column `k` of the row nearest to time `t`.
fn at_time(rows: &[Vec<f64>], t: f64, k: usize) -> f64 {
    rows.iter()
        .min_by(|a, b| (a[0] - t).abs().total_cmp(&(b[0] - t).abs()))
        .map_or(f64::NAN, |r| r[k])
}

/// The tilted start: the same ellipse with its long axis `tilt_deg` off y.
fn tilted_rows(scene: &crate::scene::Scene, tilt_deg: f64) -> Result<Vec<Vec<f64>>, FigureError> {
    let mut s = scene.clone();
    if let crate::scene::Geometry::Ellipse { angle, .. } = &mut s.geometry {
        *angle += tilt_deg.to_radians();
    }
    let mut rows = vec![];
    drive(&s, |sim| {
        if let Some(row) = sample_row(sim) {
            rows.push(row);
        }
    })?;
    Ok(rows)
}

/// Fig. 2D.
pub fn fig2d(ctx: &Context) -> Result<Finding, FigureError> {
    let mut scene = load(&ctx.scene_path("fig2d_elongated_cell.ron"))?;
    scene.run.t_end = T_END;
    let out = ctx.dir("fig2d")?;
    let mut rows: Vec<Vec<f64>> = vec![];
    let mut movie = MovieWriter::new(&scene, 2.5);
    // The node count at each sample: the mirror symmetry about the x axis
    // breaks where the centroid's y first leaves round-off, at a remesh event.
    let mut nodes: Vec<usize> = vec![];
    drive(&scene, |sim| {
        let Some(row) = sample_row(sim) else { return };
        let t = row[0];
        rows.push(row);
        nodes.push(sim.packed().state.pos.len());
        movie.offer(t, &packed_now(sim));
    })?;
    let broken = rows.iter().position(|r| r[2].abs() > 1e-12);
    let symmetry = match broken {
        Some(k) if k > 0 => format!(
            "- mirror symmetry: |cy| stays at round-off ({:.1e}) until t = {:.1}; at t = {:.1} it is {:.1e}, the node count having gone from {} to {} between the samples (remeshing that is not mirror-paired); cy {:.1e} at t = 6, {:.1e} at t = 12, {:.1e} at t = 20, {:.1e} at t = 25",
            rows[k - 1][2].abs(),
            rows[k - 1][0],
            rows[k][0],
            rows[k][2],
            nodes[k - 1],
            nodes[k],
            at_time(&rows, 6.0, 2),
            at_time(&rows, 12.0, 2),
            at_time(&rows, 20.0, 2),
            at_time(&rows, 25.0, 2)
        ),
        _ => "- mirror symmetry: kept at round-off over the whole run".into(),
    };
    movie.save(&out.join("fig2d_movie.gif"))?;
    write_csv(&out.join("fig2d.csv"), &COLUMNS, &rows)?;
    let col = |k: usize| rows.iter().map(|r| (r[0], r[k])).collect::<Vec<_>>();
    Chart {
        equal_aspect: true,
        ..Chart::new("Fig. 2D: trajectory of the centroid", "x", "y")
    }
    .with(Series::new(
        "centroid",
        rows.iter().map(|r| (r[1], r[2])).collect(),
        Kind::Line,
        2,
    ))
    .save(&out.join("fig2d_trajectory"))?;
    let tilted = tilted_rows(&scene, 2.0)?;
    write_csv(&out.join("fig2d_tilt2.csv"), &COLUMNS, &tilted)?;
    // The axis angle folded to [0, 90]: the symmetric start may turn either way.
    let fold = |rs: &[Vec<f64>]| rs.iter().map(|r| (r[0], r[6].abs())).collect::<Vec<_>>();
    Chart::new(
        "Fig. 2D: |long-axis angle| (0 = along x, 90 = along y)",
        "t",
        "|long axis angle| (degrees)",
    )
    .with(Series::new(
        "started along y (as the paper)",
        fold(&rows),
        Kind::Line,
        1,
    ))
    .with(Series::new(
        "started 2 degrees off y",
        fold(&tilted),
        Kind::Dashed,
        2,
    ))
    .save(&out.join("fig2d_axis"))?;
    Chart {
        y_from_zero: true,
        ..Chart::new("Fig. 2D: speed of the centroid", "t", "|V|")
    }
    .with(Series::new("", col(5), Kind::Line, 0))
    .save(&out.join("fig2d_speed"))?;
    let mean_over = |t0: f64, t1: f64, k: usize| {
        let v: Vec<f64> = rows
            .iter()
            .filter(|r| r[0] >= t0 && r[0] <= t1)
            .map(|r| r[k])
            .collect();
        v.iter().sum::<f64>() / v.len().max(1) as f64
    };
    let at = |t: f64, k: usize| at_time(&rows, t, k);
    let end = rows.last().map_or(0.0, |r| r[0]);
    let when = |r: Option<f64>| r.map_or("not within t_end".to_string(), |t| format!("t = {t:.1}"));
    let at_tilt = |t: f64| at_time(&tilted, t, 6);
    Ok(Finding {
        figure: "Fig. 2D: elongated cell".into(),
        claim: "Started with its long axis along y, the cell moves along x, tilts (around t = 25), ends with its long axis along x and moves faster than before.".into(),
        lines: vec![
            format!("- run: explicit Euler dt 1e-4 (the paper's), t = 0..{end:.0}, ellipse 1.8 x 1/1.8 along y"),
            format!("- long-axis angle: {:.1} deg at t = 0, {:.1} at t = 8, {:.1} at t = 25, {:.1} at t = 60, {:.1} at t = 100, {:.1} at t = {end:.0}; within 10 deg of x from {}", at(0.0, 6), at(8.0, 6), at(25.0, 6), at(60.0, 6), at(100.0, 6), at(end, 6), when(settled(&rows))),
            format!("- started 2 deg off y: {:.1} deg at t = 25, {:.1} at t = 60; within 10 deg of x from {}", at_tilt(25.0), at_tilt(60.0), when(settled(&tilted))),
            format!("- speed: {:.4} (mean over t 4-8), {:.4} (mean over the last 10 time units)", mean_over(4.0, 8.0, 5), mean_over(end - 10.0, end, 5)),
            format!("- largest |vy| {:.4}; final position ({:.2}, {:.2})", rows.iter().map(|r| r[4].abs()).fold(0.0, f64::max), at(end, 1), at(end, 2)),
            symmetry,
        ],
        files: vec!["fig2d/fig2d.csv".into(), "fig2d/fig2d_tilt2.csv".into(), "fig2d/fig2d_{trajectory,axis,speed}.{svg,png}".into(), "fig2d/fig2d_movie.gif".into()],
    })
}
