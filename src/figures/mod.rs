//! The paper's figures regenerated from runs of the engine: each figure writes
//! its data as CSV and its chart as SVG and PNG, and returns the numbers it
//! measured (ours, the analytic ones, the paper's claim) for the report.
//! `cellflow reproduce` calls [`reproduce`].
//!
//! Submodules, one job each: [`context`] (output folders, quick/full mode,
//! running the sweeps of `sweeps/`), [`error`] (what kept a figure from being
//! made), [`plot`] (charts), [`gif`] (movie encoder), [`shape`] (long-axis
//! angle), [`drive`] (per-sample callbacks and end states with velocities), and
//! one module per group of figures.

pub mod alignment;
pub mod clusters;
pub mod context;
pub mod conventions;
pub mod drive;
pub mod elongated;
pub mod error;
pub mod gif;
pub mod layouts;
pub mod movies;
pub mod plot;
pub mod rotation;
pub mod round_cell;
pub mod shape;
pub mod shrinking;
pub mod walls;

pub use context::{Context, Finding, Mode};
pub use error::FigureError;

/// Every figure, in the paper's order: (name, function).
pub type FigureFn = fn(&Context) -> Result<Finding, FigureError>;

/// The figures `cellflow reproduce` makes.
pub const FIGURES: [(&str, FigureFn); 15] = [
    ("1C", shrinking::fig1c),
    ("2B", round_cell::fig2b),
    ("2C", round_cell::fig2c),
    ("Eq11", round_cell::eq11),
    ("2D", elongated::fig2d),
    ("3B", walls::fig3b),
    ("S2", walls::figs2),
    ("4B", clusters::fig4b),
    ("4C", clusters::fig4c),
    ("layouts", layouts::layouts),
    ("5C+S1", rotation::fig5c),
    ("5D+5E", rotation::fig5de),
    ("conventions", conventions::conventions),
    ("alignment", alignment::alignment),
    ("movies", movies::movies),
];

/// Makes the figures whose names are in `only` (all when empty), writes
/// `summary.md` in the output folder and returns the findings.
pub fn reproduce(ctx: &Context, only: &[String]) -> Vec<Result<Finding, FigureError>> {
    let mut out = Vec::new();
    for (name, f) in FIGURES {
        if !only.is_empty() && !only.iter().any(|o| o.eq_ignore_ascii_case(name)) {
            continue;
        }
        let started = std::time::Instant::now();
        let r = f(ctx).map_err(|e| FigureError::Figure {
            figure: name,
            source: Box::new(e),
        });
        ctx.say(&format!(
            "{name}: {} in {:.1} s",
            if r.is_ok() { "done" } else { "FAILED" },
            started.elapsed().as_secs_f64()
        ));
        out.push(r);
    }
    let text = context::summary_markdown(ctx, &out);
    let _ = std::fs::write(ctx.out.join("summary.md"), text);
    out
}
