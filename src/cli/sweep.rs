//! `cellflow sweep SPEC` and `cellflow sweep merge DIR...`: parameter sweeps in
//! parallel, resumable and sharded, and the join of their shard tables; plus
//! the sweep half of `cellflow check`.

use cellflow::run::check::Outcome;
use cellflow::run::stop::StopRequest;
use cellflow::sweep::{
    RunnerOptions, Shard, SweepError, SweepSpec, evaluate, merge_tables, run_jobs,
};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Options of `cellflow sweep`.
pub struct SweepArgs {
    /// Output directory (default `out/sweeps/<name>`).
    pub out: Option<PathBuf>,
    /// Slice to run.
    pub shard: Shard,
    /// Worker threads.
    pub jobs: Option<usize>,
    /// Use the spec's quick variant.
    pub quick: bool,
}

/// `cellflow sweep SPEC` or `cellflow sweep merge DIR...`.
pub fn sweep(args: &[PathBuf], opts: &SweepArgs) -> ExitCode {
    if args.first().is_some_and(|a| a.as_os_str() == "merge") {
        return merge(&args[1..], opts.out.as_deref());
    }
    let [spec_path] = args else {
        eprintln!("error: give one sweep spec (or `merge DIR...`)");
        return ExitCode::from(2);
    };
    let spec = match load(spec_path, opts.quick) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let out = opts
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out/sweeps").join(&spec.name));
    match run(&spec, &out, opts.shard, opts.jobs) {
        Ok(outcomes) => {
            let failed = report(&spec_path.display().to_string(), &outcomes);
            if failed > 0 {
                ExitCode::FAILURE
            } else {
                ExitCode::SUCCESS
            }
        }
        Err(e @ SweepError::Interrupted { .. }) => {
            eprintln!("{e}");
            ExitCode::from(cellflow::run::stop::INTERRUPTED_EXIT_CODE)
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

fn load(path: &Path, quick: bool) -> Result<SweepSpec, SweepError> {
    let spec = SweepSpec::load(path)?;
    let mut spec = if quick { spec.quick_variant() } else { spec };
    if spec.name.is_empty() {
        spec.name = path
            .file_name()
            .and_then(|n| n.to_str())
            .map(|n| {
                n.trim_end_matches(".ron")
                    .trim_end_matches(".sweep")
                    .to_string()
            })
            .unwrap_or_else(|| "sweep".into());
    }
    Ok(spec)
}

/// Runs a slice of the sweep into `out` and evaluates the spec's expectations
/// on the slice's table (only when it is the whole sweep).
fn run(
    spec: &SweepSpec,
    out: &Path,
    shard: Shard,
    jobs: Option<usize>,
) -> Result<Vec<Outcome>, SweepError> {
    let all = spec.jobs()?;
    let swept = spec.swept_paths();
    let opts = RunnerOptions {
        out: out.to_path_buf(),
        shard,
        threads: jobs,
        progress: std::io::stderr().is_terminal(),
        stop: StopRequest::on_signals().ok(),
    };
    let (table, counts) = run_jobs(&all, &swept, &opts)?;
    eprintln!(
        "{}: {} run(s) of {} in shard {shard}: {} computed, {} already done, {} failed; table {}",
        spec.name,
        table.rows.len(),
        all.len(),
        counts.ran,
        counts.skipped,
        counts.failed,
        out.join(shard.table_name()).display()
    );
    Ok(if shard == Shard::ALL {
        let grid: Vec<String> = spec.grid.iter().map(|a| a.path.clone()).collect();
        evaluate(&spec.expectations, &table, &grid)
    } else {
        vec![]
    })
}

fn report(label: &str, outcomes: &[Outcome]) -> usize {
    let mut failed = 0;
    for o in outcomes {
        println!(
            "{} {label}: {}",
            if o.passed { "ok  " } else { "FAIL" },
            o.detail
        );
        failed += usize::from(!o.passed);
    }
    failed
}

fn merge(dirs: &[PathBuf], out: Option<&Path>) -> ExitCode {
    if dirs.is_empty() {
        eprintln!("error: `cellflow sweep merge DIR...` needs at least one directory");
        return ExitCode::from(2);
    }
    let path = out.map_or_else(|| dirs[0].join("results.csv"), Path::to_path_buf);
    match merge_tables(dirs).and_then(|t| {
        t.write(&path).map_err(|source| SweepError::Io {
            path: path.clone(),
            source,
        })?;
        Ok(t)
    }) {
        Ok(t) => {
            println!("{} runs merged into {}", t.rows.len(), path.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

/// `cellflow check` on a sweep spec (`*.sweep.ron`): runs the sweep (resuming
/// in `out/check/<name>`) and prints one line per expectation; returns
/// (passed, failed).
pub fn check_spec(path: &Path, quick: bool) -> (usize, usize) {
    let label = path.display().to_string();
    let result = load(path, quick).and_then(|spec| {
        let out = PathBuf::from("out/check").join(&spec.name);
        if spec.expectations.is_empty() {
            println!("note {label}: no expectations");
        }
        run(&spec, &out, Shard::ALL, None)
    });
    match result {
        Ok(outcomes) => {
            let failed = report(&label, &outcomes);
            (outcomes.len() - failed, failed)
        }
        Err(e) => {
            println!("FAIL {label}: {e}");
            (0, 1)
        }
    }
}
