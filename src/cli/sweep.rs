//! `cellflow sweep SPEC` and `cellflow sweep merge DIR...`: parameter sweeps in
//! parallel, resumable and sharded, and the join of their shard tables; plus
//! the sweep half of `cellflow check`.

use cellflow::run::check::Outcome;
use cellflow::run::stop::StopRequest;
use cellflow::sweep::{RunnerOptions, Shard, SweepError, SweepSpec, merge_tables, run_sweep};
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
    let spec = match SweepSpec::load_to_run(spec_path, opts.quick) {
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

/// Runs a slice of the sweep into `out`, says what it did, and returns the
/// spec's expectations evaluated on the slice's table (only when it is the
/// whole sweep).
fn run(
    spec: &SweepSpec,
    out: &Path,
    shard: Shard,
    jobs: Option<usize>,
) -> Result<Vec<Outcome>, SweepError> {
    let opts = RunnerOptions {
        out: out.to_path_buf(),
        shard,
        threads: jobs,
        progress: std::io::stderr().is_terminal(),
        stop: StopRequest::on_signals().ok(),
    };
    let done = run_sweep(spec, &opts)?;
    eprintln!(
        "{}: {} run(s) of {} in shard {shard}: {} computed, {} already done, {} failed; table {}",
        spec.name,
        done.table.rows.len(),
        done.jobs,
        done.counts.ran,
        done.counts.skipped,
        done.counts.failed,
        done.table_path.display()
    );
    Ok(done.expectations)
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
    let result = SweepSpec::load_to_run(path, quick).and_then(|spec| {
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
