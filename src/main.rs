//! The `cellflow` command line: headless runs and scene checks.

use cellflow::run::check::evaluate;
use cellflow::run::headless::{RunOptions, run_scene};
use cellflow::scene::{Scene, default_scene, load};
use clap::{Parser, Subcommand};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

/// Sato's 2D cell membrane model: cells migrating on a substrate.
#[derive(Parser)]
#[command(version, about)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scene headless and write its time series, summary and final state.
    Run {
        /// Scene file (RON); the built-in default scene (a migrating 4-cell cluster) if omitted.
        scene: Option<PathBuf>,
        /// Override a scalar field by its dotted path (repeatable), e.g. --set params.mu=0.1.
        #[arg(long = "set", value_name = "PATH=VALUE")]
        set: Vec<String>,
        /// End time (overrides run.t_end).
        #[arg(long)]
        t_end: Option<f64>,
        /// Output directory [default: out/<scene name>].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Also write a PNG snapshot per sample into this directory.
        #[arg(long)]
        frames: Option<PathBuf>,
    },
    /// Run scenes headless and check their expectations; exit code 1 if any fails.
    Check {
        /// Scene files (RON).
        #[arg(required = true)]
        scenes: Vec<PathBuf>,
        /// Override a scalar field of every scene (repeatable).
        #[arg(long = "set", value_name = "PATH=VALUE")]
        set: Vec<String>,
        /// End time (overrides run.t_end).
        #[arg(long)]
        t_end: Option<f64>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let command = cli.command.unwrap_or(Command::Run {
        scene: None,
        set: vec![],
        t_end: None,
        out: None,
        frames: None,
    });
    match command {
        Command::Run {
            scene,
            set,
            t_end,
            out,
            frames,
        } => run(scene, &set, t_end, out, frames),
        Command::Check { scenes, set, t_end } => check(&scenes, &set, t_end),
    }
}

/// Loads a scene (or the default) and applies `--set` and `--t-end`.
fn prepare(path: Option<&PathBuf>, set: &[String], t_end: Option<f64>) -> Result<Scene, String> {
    let mut scene = match path {
        Some(p) => load(p).map_err(|e| e.to_string())?,
        None => default_scene(),
    };
    for assignment in set {
        let Some((key, value)) = assignment.split_once('=') else {
            return Err(format!(
                "--set {assignment}: expected PATH=VALUE, e.g. --set params.mu=0.1"
            ));
        };
        scene
            .set(key.trim(), value.trim())
            .map_err(|e| format!("--set {assignment}: {e}"))?;
    }
    if let Some(t) = t_end {
        scene.run.t_end = t;
    }
    scene.validate().map_err(|e| format!("after --set: {e}"))?;
    Ok(scene)
}

fn run(
    path: Option<PathBuf>,
    set: &[String],
    t_end: Option<f64>,
    out: Option<PathBuf>,
    frames: Option<PathBuf>,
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
        progress: std::io::stderr().is_terminal(),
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

fn check(paths: &[PathBuf], set: &[String], t_end: Option<f64>) -> ExitCode {
    let (mut passed, mut failed) = (0, 0);
    for path in paths {
        let label = path.display().to_string();
        let scene = match prepare(Some(path), set, t_end) {
            Ok(s) => s,
            Err(e) => {
                println!("FAIL {label}: {e}");
                failed += 1;
                continue;
            }
        };
        let opts = RunOptions {
            progress: std::io::stderr().is_terminal(),
            ..Default::default()
        };
        match run_scene(&scene, &opts) {
            Ok(report) => {
                let outcomes = evaluate(&scene, &report);
                if outcomes.is_empty() {
                    println!("note {label}: no expectations");
                }
                for o in outcomes {
                    println!(
                        "{} {label}: {}",
                        if o.passed { "ok  " } else { "FAIL" },
                        o.detail
                    );
                    if o.passed { passed += 1 } else { failed += 1 }
                }
            }
            Err(e) => {
                println!("FAIL {label}: {e}");
                failed += 1;
            }
        }
    }
    println!("{passed} passed, {failed} failed");
    if failed > 0 {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}
