//! `cellflow run`: one scene headless.

use super::scene_args::prepare;
use cellflow::run::headless::{RunOptions, run_scene};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

/// Runs one scene and prints its summary.
pub fn run(
    path: Option<PathBuf>,
    set: &[String],
    t_end: Option<f64>,
    out: Option<PathBuf>,
    frames: Option<PathBuf>,
    vtk: Option<PathBuf>,
) -> ExitCode {
    let scene = match prepare(path.as_ref(), set, t_end) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let name = if scene.name.is_empty() {
        "scene".to_string()
    } else {
        scene.name.clone()
    };
    let out = out.unwrap_or_else(|| PathBuf::from("out").join(&name));
    let opts = RunOptions {
        out: Some(out.clone()),
        frames,
        vtk,
        progress: std::io::stderr().is_terminal(),
        ..Default::default()
    };
    match run_scene(&scene, &opts) {
        Ok(report) => {
            let s = &report.summary;
            println!(
                "{name}: {} steps to t = {:.4} in {:.2} s; output in {}",
                s.steps,
                s.final_time,
                s.wall_time_s,
                out.display()
            );
            for c in &s.clusters {
                println!(
                    "  cluster {} ({} cells): velocity ({:+.5}, {:+.5}), speed {:.5}, omega {:+.5}",
                    c.cluster, c.cells, c.velocity[0], c.velocity[1], c.speed, c.omega
                );
            }
            if let Some(err) = &s.error {
                eprintln!(
                    "error: the run stopped early: {err}\n  the last good state is in {}",
                    out.join("final.ron").display()
                );
                return ExitCode::FAILURE;
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}
