//! What every figure needs: the output folder, the mode, running a sweep spec
//! of `sweeps/`, writing CSV, and the finding it reports.

use super::error::FigureError;
use crate::sweep::{Job, RunnerOptions, Shard, SweepError, SweepSpec, Table, run_jobs};
use std::path::{Path, PathBuf};

/// Quick (a few minutes on 2 cores) or full (the paper's ranges and times).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// Fewer points, shorter runs: each sweep's `quick` variant.
    Quick,
    /// The sweeps as written.
    Full,
}

/// Settings shared by all figures.
#[derive(Clone, Debug)]
pub struct Context {
    /// Output folder; each figure writes into `out/<figure>/`.
    pub out: PathBuf,
    /// Quick or full.
    pub mode: Mode,
    /// Worker threads for the sweeps (`None`: one per core).
    pub threads: Option<usize>,
    /// Folder of the sweep specs.
    pub sweeps: PathBuf,
    /// Print progress lines and bars.
    pub verbose: bool,
}

/// What a figure measured: the paper's claim and our numbers, as Markdown lines.
#[derive(Clone, Debug, Default)]
pub struct Finding {
    /// Figure name.
    pub figure: String,
    /// The paper's claim in one line.
    pub claim: String,
    /// Our numbers next to the analytic ones (Markdown, one item per line).
    pub lines: Vec<String>,
    /// Files written (relative to the output folder).
    pub files: Vec<String>,
}

impl Context {
    /// A context writing into `out`, with the specs of `sweeps/` (relative to
    /// the working directory, else to the crate's source folder).
    pub fn new(out: PathBuf, mode: Mode) -> Self {
        let local = PathBuf::from("sweeps");
        let sweeps = if local.is_dir() {
            local
        } else {
            Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps")
        };
        Self {
            out,
            mode,
            threads: None,
            sweeps,
            verbose: false,
        }
    }

    /// The folder of figure `name`, created.
    pub fn dir(&self, name: &str) -> Result<PathBuf, FigureError> {
        let d = self.out.join(name);
        std::fs::create_dir_all(&d).map_err(|source| FigureError::Write {
            path: d.clone(),
            source,
        })?;
        Ok(d)
    }

    /// A scene of `scenes/` (next to the sweeps folder).
    pub fn scene_path(&self, file: &str) -> PathBuf {
        self.sweeps.join("..").join("scenes").join(file)
    }

    /// Prints a progress line when verbose.
    pub fn say(&self, line: &str) {
        if self.verbose {
            eprintln!("{line}");
        }
    }

    /// Loads `sweeps/<file>` (its quick variant in quick mode).
    pub fn spec(&self, file: &str) -> Result<SweepSpec, SweepError> {
        let spec = SweepSpec::load(&self.sweeps.join(file))?;
        Ok(match self.mode {
            Mode::Quick => spec.quick_variant(),
            Mode::Full => spec,
        })
    }

    /// Runs a sweep spec into `out/sweeps/<name>` (resuming) and returns its
    /// table and output folder.
    pub fn run_spec(&self, spec: &SweepSpec) -> Result<(Table, PathBuf), SweepError> {
        let jobs = spec.jobs()?;
        let dir = self.out.join("sweeps").join(&spec.name);
        let opts = RunnerOptions {
            out: dir.clone(),
            shard: Shard::ALL,
            threads: self.threads,
            progress: self.verbose && std::io::IsTerminal::is_terminal(&std::io::stderr()),
            stop: None,
        };
        let (table, _) = run_jobs(&jobs, &spec.swept_paths(), &opts)?;
        Ok((table, dir))
    }

    /// Loads and runs `sweeps/<file>`.
    pub fn sweep(&self, file: &str) -> Result<(SweepSpec, Table, PathBuf), SweepError> {
        let spec = self.spec(file)?;
        let (t, d) = self.run_spec(&spec)?;
        Ok((spec, t, d))
    }

    /// Runs jobs a figure builds itself (not from a spec file) into
    /// `sweeps/<folder>`, resumably like a sweep; returns the table and that
    /// folder (whose `runs/NNNNN/final.ron` hold the end states).
    pub fn run_figure_jobs(
        &self,
        folder: &str,
        jobs: &[Job],
        swept: &[String],
    ) -> Result<(Table, PathBuf), SweepError> {
        let out = self.out.join("sweeps").join(folder);
        let opts = RunnerOptions {
            out: out.clone(),
            shard: Shard::ALL,
            threads: self.threads,
            progress: false,
            stop: None,
        };
        let (table, _) = run_jobs(jobs, swept, &opts)?;
        Ok((table, out))
    }
}

/// Writes a numeric CSV table.
pub fn write_csv(path: &Path, header: &[&str], rows: &[Vec<f64>]) -> Result<(), FigureError> {
    let mut text = header.join(",") + "\n";
    for r in rows {
        text += &r
            .iter()
            .map(|v| format!("{v}"))
            .collect::<Vec<_>>()
            .join(",");
        text += "\n";
    }
    std::fs::write(path, text).map_err(|source| FigureError::Write {
        path: path.to_path_buf(),
        source,
    })
}

/// The numbers of a column of a CSV file, by header name.
pub fn csv_column(path: &Path, name: &str) -> Result<Vec<f64>, FigureError> {
    let t = Table::read(path)?;
    let c = t.column(name).ok_or_else(|| FigureError::NoColumn {
        path: path.to_path_buf(),
        column: name.to_string(),
    })?;
    Ok(t.rows
        .iter()
        .map(|r| r[c].parse().unwrap_or(f64::NAN))
        .collect())
}

/// The number in column `column` of run `run` of a sweep table.
pub fn sweep_number(table: &Table, run: usize, column: &str) -> Result<f64, FigureError> {
    table
        .number(run, column)
        .ok_or_else(|| FigureError::NoNumber {
            column: column.to_string(),
            run,
        })
}

/// Relative error in percent, signed.
pub fn pct(measured: f64, expected: f64) -> f64 {
    100.0 * (measured / expected - 1.0)
}

/// The Markdown summary of all findings.
pub fn summary_markdown(ctx: &Context, findings: &[Result<Finding, FigureError>]) -> String {
    let mut s = format!(
        "# cellflow reproduce ({} mode)\n\nGenerated by `cellflow reproduce --{}`; every number below comes from the runs in this folder.\n\n",
        if ctx.mode == Mode::Quick {
            "quick"
        } else {
            "full"
        },
        if ctx.mode == Mode::Quick {
            "quick"
        } else {
            "full"
        },
    );
    for f in findings {
        match f {
            Ok(f) => {
                s += &format!("## {}\n\nPaper: {}\n\n", f.figure, f.claim);
                for l in &f.lines {
                    s += &format!("{l}\n");
                }
                if !f.files.is_empty() {
                    s += &format!("\nFiles: {}\n", f.files.join(", "));
                }
                s += "\n";
            }
            Err(e) => s += &format!("## FAILED\n\n{e}\n\n"),
        }
    }
    s
}
