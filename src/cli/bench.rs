//! `cellflow bench accuracy`: the work-precision study of
//! [`cellflow::bench::accuracy`], written as CSV, charts and a Markdown table.

use cellflow::bench::accuracy::{self, Config};
use cellflow::figures::FigureError;
use clap::Subcommand;
use std::path::PathBuf;
use std::process::ExitCode;

/// The benchmarks.
#[derive(Subcommand)]
pub enum Bench {
    /// Error against wall time of every integrator on the scenes with an exact
    /// answer (Fig. 1C, Eq. 5, Eq. 6): accuracy.csv, accuracy_*.svg/png, accuracy.md.
    Accuracy {
        /// Quick mode: fewer settings, the paper's mesh only, shorter runs, one timed run each.
        #[arg(long)]
        quick: bool,
        /// Output directory [default: out/bench-accuracy or out/bench-accuracy-quick].
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

/// Runs a benchmark.
pub fn bench(which: Bench) -> ExitCode {
    match which {
        Bench::Accuracy { quick, out } => accuracy_cmd(quick, out),
    }
}

fn accuracy_cmd(quick: bool, out: Option<PathBuf>) -> ExitCode {
    let out = out.unwrap_or_else(|| {
        PathBuf::from(if quick {
            "out/bench-accuracy-quick"
        } else {
            "out/bench-accuracy"
        })
    });
    if let Err(e) = std::fs::create_dir_all(&out) {
        eprintln!("error: cannot create {}: {e}", out.display());
        return ExitCode::from(2);
    }
    let config = Config::new(quick);
    let settings = accuracy::settings(quick);
    eprintln!(
        "{} settings, 1 warm-up + {} timed run(s) each",
        settings.len(),
        config.repeats
    );
    let rows = accuracy::run(&settings, &config, |r| {
        let s = &r.setting;
        match &r.failure {
            None => eprintln!(
                "{:16} {:18} {:8.0e} {:5}  error {:+9.4} %  wall {:.4} s  {} steps",
                r.scene,
                s.scheme.name(),
                s.step,
                s.mesh.name(),
                100.0 * r.error,
                r.wall_s,
                r.steps
            ),
            Some(e) => eprintln!(
                "{:16} {:18} {:8.0e} {:5}  failed: {e}",
                r.scene,
                s.scheme.name(),
                s.step,
                s.mesh.name()
            ),
        }
    });
    let write = |name: &str, text: String| {
        let path = out.join(name);
        std::fs::write(&path, text).map_err(|source| FigureError::Write { path, source })
    };
    let result = write("accuracy.csv", accuracy::csv(&rows))
        .and_then(|_| write("accuracy.md", accuracy::markdown(&rows)))
        .and_then(|_| accuracy::charts(&rows, &out));
    match result {
        Ok(stems) => {
            println!("{}", accuracy::markdown(&rows));
            println!(
                "wrote {}/accuracy.csv, accuracy.md and {} charts ({}.svg/png)",
                out.display(),
                stems.len(),
                stems.join(", ")
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}
