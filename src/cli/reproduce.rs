//! `cellflow reproduce`: every figure of the paper (CSV, SVG, PNG, GIFs) and a
//! Markdown summary of the numbers.

use cellflow::figures::{Context, FigureError, Mode, reproduce};
use std::path::PathBuf;
use std::process::ExitCode;

/// Makes the figures (all, or those named in `only`) into `out`.
pub fn run(full: bool, out: Option<PathBuf>, only: &[String], jobs: Option<usize>) -> ExitCode {
    let mode = if full { Mode::Full } else { Mode::Quick };
    let out = out.unwrap_or_else(|| {
        PathBuf::from(if full {
            "out/reproduce-full"
        } else {
            "out/reproduce-quick"
        })
    });
    let mut ctx = Context::new(out.clone(), mode);
    ctx.threads = jobs;
    ctx.verbose = true;
    let started = std::time::Instant::now();
    let results = reproduce(&ctx, only);
    let failed: Vec<&FigureError> = results.iter().filter_map(|r| r.as_ref().err()).collect();
    for e in &failed {
        eprintln!("error: {e}");
    }
    println!(
        "{} figure group(s) in {:.0} s; summary in {}",
        results.len(),
        started.elapsed().as_secs_f64(),
        out.join("summary.md").display()
    );
    if failed.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
