//! Runs a scene from code and reads its observables: the paper's Fig. 2A
//! round cell (or any scene file given as the first argument), its steady
//! speed against Eq. 5, and the recorded time series.
//!
//! ```sh
//! cargo run --release --example run_scene                      # scenes/fig2a_round_cell.ron
//! cargo run --release --example run_scene -- scenes/fig4_cluster_n4.ron
//! ```

use cellflow::analytic::round_cell_speed;
use cellflow::prelude::*;
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes/fig2a_round_cell.ron")
        });
    let mut sim = Simulation::from_file(&path)?;
    let scene = sim.scene().clone();
    println!("{}: {}", scene.name, scene.description);

    // Run to the scene's end, reporting each tenth of the way.
    let (t0, t_end) = (scene.run.start_time, scene.run.t_end);
    let mut next_report = t0;
    sim.run_until(t_end, |sim| {
        if sim.time() >= next_report {
            let cells = sim.cells();
            let speed = cells.iter().map(|c| c.velocity.length()).sum::<f64>() / cells.len() as f64;
            println!("t = {:6.2}  mean cell speed {speed:.4}", sim.time());
            next_report += 0.1 * (t_end - t0);
        }
    })?;

    // Observables now, by stable id.
    for cell in sim.cells() {
        println!(
            "cell {}: centroid ({:.3}, {:.3}), area {:.3}, radius {:.3}, {} nodes",
            cell.id,
            cell.centroid.x,
            cell.centroid.y,
            cell.area,
            cell.radius,
            cell.ring.len()
        );
    }
    for (k, cluster) in sim.clusters().iter().enumerate() {
        let m = &cluster.motion;
        println!(
            "cluster {k} ({} cells): velocity ({:.4}, {:.4}), angular velocity {:.4}",
            m.cells, m.velocity.x, m.velocity.y, m.omega_fit
        );
    }

    // The steady speed from the recorded samples: a least-squares slope of
    // the centroid over the second half of the run, as `cellflow run` reports it.
    let samples = &sim.recorder().cells;
    let from = scene.run.measure_start();
    let (t, x): (Vec<f64>, Vec<f64>) = samples
        .iter()
        .filter(|s| s.cell == samples[0].cell && s.t >= from)
        .map(|s| (s.t, s.centroid.x))
        .unzip();
    if let Some(speed) = cellflow::observe::summary::slope(&t, &x) {
        println!(
            "steady speed of cell {} along x: {speed:.4}",
            samples[0].cell
        );
        if let (1, TensionRule::Polar { a, .. }) = (sim.cells().len(), scene.tension) {
            let radius = (sim.cells()[0].area / std::f64::consts::PI).sqrt();
            let eq5 = round_cell_speed(a, radius, scene.params.eta_par, scene.params.mu);
            println!(
                "Eq. 5 for this cell: {eq5:.4} ({:+.2} %)",
                100.0 * (speed / eq5 - 1.0)
            );
        }
    }
    Ok(())
}
