//! `cellflow check`: scenes run headless, their expectations evaluated.

use super::scene_args::prepare;
use cellflow::run::check::evaluate;
use cellflow::run::headless::{RunOptions, run_scene};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

/// Checks every scene's expectations (and every sweep spec's, for files named
/// `*.sweep.ron`); prints `N passed, N failed`.
pub fn check(paths: &[PathBuf], set: &[String], t_end: Option<f64>, quick: bool) -> ExitCode {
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
