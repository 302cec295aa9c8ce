//! `cellflow check`: scenes run headless, their expectations evaluated.

use super::scene_args::prepare;
use cellflow::run::check::evaluate;
use cellflow::run::headless::{RunOptions, run_scene};
use cellflow::run::record::{Record, record_path};
use cellflow::scene::{Expectation, load};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Checks every scene's expectations (and every sweep spec's, for files named
/// `*.sweep.ron`); prints `N passed, N failed`.
pub fn check(
    paths: &[PathBuf],
    set: &[String],
    t_end: Option<f64>,
    quick: bool,
    threads: Option<usize>,
) -> ExitCode {
    let (mut passed, mut failed) = (0, 0);
    for path in paths {
        let label = path.display().to_string();
        if label.ends_with(".sweep.ron") {
            let (p, f) = super::sweep::check_spec(path, quick);
            passed += p;
            failed += f;
            continue;
        }
        let scene = match prepare(Some(path), set, t_end) {
            Ok(s) => s,
            Err(e) => {
                println!("FAIL {label}: {e}");
                failed += 1;
                continue;
            }
        };
        match run_scene(&scene, &run_options(threads)) {
            Ok(report) => {
                let outcomes = evaluate(&scene, &report, Some(path));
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

/// The options of the runs a check makes.
fn run_options(threads: Option<usize>) -> RunOptions {
    RunOptions {
        progress: std::io::stderr().is_terminal(),
        threads,
        ..Default::default()
    }
}

/// Runs every scene as written and stores its regression record (beside
/// the scene, where its `MatchesRecord` names, or at `to` for one scene).
pub fn record(paths: &[PathBuf], to: Option<&Path>, threads: Option<usize>) -> ExitCode {
    if to.is_some() && paths.len() != 1 {
        eprintln!(
            "error: --record-to names the record of one scene; give one scene or leave it out"
        );
        return ExitCode::FAILURE;
    }
    let mut failed = 0;
    for path in paths {
        let label = path.display().to_string();
        let scene = match load(path) {
            Ok(s) => s,
            Err(e) => {
                println!("FAIL {label}: {e}");
                failed += 1;
                continue;
            }
        };
        let named = scene.expectations.iter().find_map(|e| match e {
            Expectation::MatchesRecord { file, .. } => Some(file.clone()),
            _ => None,
        });
        let target = match to {
            Some(t) => t.to_path_buf(),
            None => record_path(path, named.clone().flatten().as_deref()),
        };
        let report = match run_scene(&scene, &run_options(threads)) {
            Ok(r) => r,
            Err(e) => {
                println!("FAIL {label}: {e}");
                failed += 1;
                continue;
            }
        };
        if let Some(err) = &report.summary.error {
            println!("FAIL {label}: not recorded: the run stopped early: {err}");
            failed += 1;
            continue;
        }
        let rec = Record::of_run(&report);
        match rec.save(&target, &scene.name) {
            Ok(()) => {
                println!(
                    "recorded {label}: {} values to {}",
                    rec.entries.len(),
                    target.display()
                );
                if named.is_none() {
                    println!(
                        "note {label}: add `MatchesRecord()` to its expectations to check runs against the record"
                    );
                }
            }
            Err(e) => {
                println!("FAIL {label}: {e}");
                failed += 1;
            }
        }
    }
    if failed > 0 {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}
