//! The `cellflow` command line: the editor (default), headless runs and scene checks.

mod cli;

use clap::{Parser, Subcommand};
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
    /// Open the editor on a scene (the built-in default scene if omitted); also
    /// what `cellflow` without arguments does.
    #[cfg_attr(
        not(feature = "gui"),
        command(
            about = "Open the editor: not in this build (built without the `gui` feature); use `run`"
        )
    )]
    Gui {
        /// Scene file (RON).
        scene: Option<PathBuf>,
    },
    /// Run a scene headless and write its time series, summary and final state.
    Run {
        /// Scene file (RON); the built-in default scene (a migrating 4-cell cluster) if omitted.
        scene: Option<PathBuf>,
        #[command(flatten)]
        args: cli::run::RunArgs,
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
        #[arg(long, allow_negative_numbers = true)]
        t_end: Option<f64>,
        /// Sweep specs (`*.sweep.ron`): run their quick variant.
        #[arg(long)]
        quick: bool,
        /// Write each scene's regression record (its sampled observables)
        /// instead of checking: beside the scene as `<stem>.record.csv`, or
        /// where its `MatchesRecord(file: ...)` says.
        #[arg(long, conflicts_with_all = ["set", "t_end", "quick"])]
        record: bool,
        /// With --record and one scene: write the record to this file.
        #[arg(long, value_name = "FILE", requires = "record")]
        record_to: Option<PathBuf>,
        /// Threads each run's step runs on [default: one per core]; results
        /// are the same bits on any number.
        #[arg(long, value_name = "N")]
        threads: Option<usize>,
    },
    /// Regenerate the paper's figures (CSV, SVG, PNG, GIF) and a summary of the numbers.
    Reproduce {
        /// Quick mode (default): fewer points and shorter runs, a few minutes on 2 cores.
        #[arg(long, conflicts_with = "full")]
        quick: bool,
        /// Full mode: the sweeps as written in sweeps/.
        #[arg(long)]
        full: bool,
        /// Output directory [default: out/reproduce-quick or out/reproduce-full].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Only these figures (repeatable): 1C 2B 2C Eq11 2D 3B S2 4B 4C layouts 5C+S1 5D+5E conventions alignment movies.
        #[arg(long)]
        only: Vec<String>,
        /// Worker threads [default: one per core].
        #[arg(long)]
        jobs: Option<usize>,
    },
    /// Benchmarks: `bench accuracy` charts error against wall time for every integrator.
    Bench {
        #[command(subcommand)]
        which: cli::bench::Bench,
    },
    /// Run a parameter sweep (`sweep SPEC`) or join shard tables (`sweep merge DIR...`).
    Sweep {
        /// A sweep spec (RON, docs/sweep-format.md), or `merge` followed by directories.
        #[arg(required = true)]
        args: Vec<PathBuf>,
        /// Output directory [default: out/sweeps/<name>]; for merge, the merged table.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Run one slice i/n of the runs (0 <= i < n), e.g. for a Slurm array job.
        #[arg(long, default_value = "0/1")]
        shard: cellflow::sweep::Shard,
        /// Worker threads [default: one per core].
        #[arg(long)]
        jobs: Option<usize>,
        /// Use the spec's quick variant.
        #[arg(long)]
        quick: bool,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let command = cli.command.unwrap_or(Command::Gui { scene: None });
    match command {
        Command::Gui { scene } => cli::gui::gui(scene),
        Command::Run { scene, args } => cli::run::run(scene, args),
        Command::Check {
            scenes,
            set,
            t_end,
            quick,
            record,
            record_to,
            threads,
        } => {
            if record {
                cli::check::record(&scenes, record_to.as_deref(), threads)
            } else {
                cli::check::check(&scenes, &set, t_end, quick, threads)
            }
        }
        Command::Reproduce {
            quick: _,
            full,
            out,
            only,
            jobs,
        } => cli::reproduce::run(full, out, &only, jobs),
        Command::Bench { which } => cli::bench::bench(which),
        Command::Sweep {
            args,
            out,
            shard,
            jobs,
            quick,
        } => cli::sweep::sweep(
            &args,
            &cli::sweep::SweepArgs {
                out,
                shard,
                jobs,
                quick,
            },
        ),
    }
}
