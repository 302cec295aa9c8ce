//! `cellflow run`: one scene headless.

use super::scene_args::prepare;
use cellflow::run::headless::{RunError, RunOptions, run_scene};
use cellflow::run::output::{format_time, time_decimals};
use cellflow::run::stop::{INTERRUPTED_EXIT_CODE, StopRequest};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

/// What `cellflow run` was given besides the scene (its command-line options).
#[derive(clap::Args)]
pub struct RunArgs {
    /// Override a scalar field by its dotted path (repeatable), e.g. --set params.mu=0.1.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    set: Vec<String>,
    /// End time (overrides run.t_end).
    #[arg(long, allow_negative_numbers = true)]
    t_end: Option<f64>,
    /// Output directory [default: out/<scene name>].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Also write a PNG snapshot per sample into this directory.
    #[arg(long)]
    frames: Option<PathBuf>,
    /// Also write ParaView files (one .vtp per sample and states.pvd) into this directory.
    #[arg(long)]
    vtk: Option<PathBuf>,
    /// Allow the run to write up to this many gigabytes [default: 10].
    #[arg(long, value_name = "GB")]
    max_output_gb: Option<f64>,
    /// Threads the step runs on [default: one per core]; results are the
    /// same bits on any number.
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
}

/// Runs one scene and prints its summary.
pub fn run(path: Option<PathBuf>, args: RunArgs) -> ExitCode {
    let scene = match prepare(path.as_ref(), &args.set, args.t_end) {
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
    let out = args.out.unwrap_or_else(|| PathBuf::from("out").join(&name));
    let stop = match StopRequest::on_signals() {
        Ok(s) => Some(s),
        Err(e) => {
            eprintln!("warning: Ctrl-C will not stop the run cleanly: {e}");
            None
        }
    };
    if let Some(gb) = args.max_output_gb
        && !(gb.is_finite() && gb > 0.0)
    {
        eprintln!(
            "error: --max-output-gb {gb}: write a positive number of gigabytes, e.g. --max-output-gb 20"
        );
        return ExitCode::from(2);
    }
    let defaults = RunOptions::default();
    let opts = RunOptions {
        out: Some(out.clone()),
        frames: args.frames,
        vtk: args.vtk,
        progress: std::io::stderr().is_terminal(),
        max_output_bytes: args
            .max_output_gb
            .map(|gb| (gb * 1e9) as u64)
            .or(defaults.max_output_bytes),
        stop,
        threads: args.threads,
        ..defaults
    };
    let time = |t: f64| format_time(t, time_decimals(&scene));
    match run_scene(&scene, &opts) {
        Ok(report) => {
            let s = &report.summary;
            println!(
                "{name}: {} steps to t = {} in {:.2} s; output in {}",
                s.steps,
                time(s.final_time),
                s.wall_time_s,
                out.display()
            );
            for c in &s.clusters {
                println!(
                    "  cluster {} ({} cells): velocity ({:+.5}, {:+.5}), speed {:.5}, omega {:+.5}",
                    c.cluster, c.cells, c.velocity[0], c.velocity[1], c.speed, c.omega
                );
            }
            let final_ron = out.join("final.ron");
            if s.interrupted {
                eprintln!(
                    "interrupted at t = {} (step {}): the outputs so far are in {}; continue with\n  cellflow run {}",
                    time(s.final_time),
                    s.steps,
                    out.display(),
                    final_ron.display()
                );
                return ExitCode::from(INTERRUPTED_EXIT_CODE);
            }
            if let Some(err) = &s.error {
                eprintln!(
                    "error: the run stopped early: {err}\n  the last good state is in {}",
                    final_ron.display()
                );
                return ExitCode::FAILURE;
            }
            ExitCode::SUCCESS
        }
        Err(e @ RunError::Io { .. }) => {
            eprintln!(
                "error: {e}\n  help: check that the disk has space and the directory can be written, or choose another with --out DIR"
            );
            ExitCode::from(2)
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}
