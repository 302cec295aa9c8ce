//! The result table of a sweep: one row per run, the swept values then the
//! summary numbers (`docs/sweep-format.md` lists the columns). Tidy CSV that
//! `pandas.read_csv` loads in one line.

use super::error::SweepError;
use super::spec::Job;
use crate::run::summary::RunSummary;
use std::path::Path;

/// The summary columns after the swept ones. Cluster numbers are those of
/// cluster 0 at the end of the run, cell numbers those of the first cell.
pub const SUMMARY_COLUMNS: [&str; 24] = [
    "status",
    "final_time",
    "steps",
    "wall_time_s",
    "cells",
    "max_clusters",
    "vx",
    "vy",
    "speed",
    "omega",
    "omega_fit",
    "n_z",
    "zeta",
    "cell_vx",
    "cell_vy",
    "turnover_vx",
    "turnover_vy",
    "final_area",
    "final_nodes",
    "splits",
    "collapses",
    "refused",
    "out_of_bounds_steps",
    "error",
];

/// A table of text cells with a header.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Table {
    /// Column names.
    pub header: Vec<String>,
    /// Rows, each as long as the header.
    pub rows: Vec<Vec<String>>,
}

/// The header of a sweep's table given its swept paths.
pub fn header(swept: &[String]) -> Vec<String> {
    ["run", "case"]
        .iter()
        .map(|s| s.to_string())
        .chain(swept.iter().cloned())
        .chain(SUMMARY_COLUMNS.iter().map(|s| s.to_string()))
        .collect()
}

/// Makes free text safe for an unquoted CSV cell.
fn clean(text: &str) -> String {
    text.replace([',', '\n', '\r'], ";").replace('"', "'")
}

/// The row of one finished (or failed) run.
pub fn row(job: &Job, swept: &[String], outcome: Result<&RunSummary, &str>) -> Vec<String> {
    let mut row = vec![job.index.to_string(), clean(&job.case)];
    for path in swept {
        let v = job.values.iter().find(|(p, _)| p == path);
        row.push(v.map(|(_, t)| clean(t)).unwrap_or_default());
    }
    let s = match outcome {
        Ok(s) => s,
        Err(e) => {
            row.push("failed".into());
            row.extend(std::iter::repeat_n(
                String::new(),
                SUMMARY_COLUMNS.len() - 2,
            ));
            row.push(clean(e));
            return row;
        }
    };
    let k = s.clusters.first();
    let c = s.cells.first();
    let f = |v: Option<f64>| v.map(|v| format!("{v}")).unwrap_or_default();
    row.extend([
        if s.error.is_some() { "stopped" } else { "ok" }.to_string(),
        format!("{}", s.final_time),
        s.steps.to_string(),
        format!("{:.3}", s.wall_time_s),
        k.map(|k| k.cells.to_string()).unwrap_or_default(),
        s.max_clusters.to_string(),
        f(k.map(|k| k.velocity[0])),
        f(k.map(|k| k.velocity[1])),
        f(k.map(|k| k.speed)),
        f(k.map(|k| k.omega)),
        f(k.map(|k| k.omega_fit)),
        f(k.map(|k| k.n_z)),
        f(k.map(|k| k.zeta)),
        f(c.map(|c| c.velocity[0])),
        f(c.map(|c| c.velocity[1])),
        f(c.map(|c| c.turnover_velocity[0])),
        f(c.map(|c| c.turnover_velocity[1])),
        f(c.map(|c| c.final_area)),
        c.map(|c| c.final_nodes.to_string()).unwrap_or_default(),
        s.remesh.splits.to_string(),
        s.remesh.collapses.to_string(),
        s.remesh.refused.to_string(),
        s.remesh.out_of_bounds_steps.to_string(),
        s.error.as_deref().map(clean).unwrap_or_default(),
    ]);
    row
}

impl Table {
    /// An empty table with `header`.
    pub fn new(header: Vec<String>) -> Self {
        Self {
            header,
            rows: vec![],
        }
    }

    /// Index of column `name`.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    /// Column `name` of row `r` as a number (`None` when absent or empty).
    pub fn number(&self, r: usize, name: &str) -> Option<f64> {
        let c = self.column(name)?;
        self.rows.get(r)?.get(c)?.parse().ok()
    }

    /// Column `name` of row `r` as text.
    pub fn text(&self, r: usize, name: &str) -> Option<&str> {
        let c = self.column(name)?;
        self.rows.get(r)?.get(c).map(String::as_str)
    }

    /// The CSV text: header line, then one line per row.
    pub fn to_csv(&self) -> String {
        let mut out = self.header.join(",") + "\n";
        for r in &self.rows {
            out += &(r.join(",") + "\n");
        }
        out
    }

    /// Parses CSV text written by [`Table::to_csv`].
    pub fn from_csv(text: &str) -> Result<Self, CsvError> {
        let mut lines = text.lines().filter(|l| !l.trim().is_empty());
        let header: Vec<String> = lines
            .next()
            .ok_or(CsvError::Empty)?
            .split(',')
            .map(str::to_string)
            .collect();
        let mut rows = vec![];
        for (k, line) in lines.enumerate() {
            let row: Vec<String> = line.split(',').map(str::to_string).collect();
            if row.len() != header.len() {
                return Err(CsvError::RowLength {
                    line: k + 2,
                    cells: row.len(),
                    columns: header.len(),
                });
            }
            rows.push(row);
        }
        Ok(Self { header, rows })
    }

    /// Reads a CSV file.
    pub fn read(path: &Path) -> Result<Self, SweepError> {
        let text = std::fs::read_to_string(path).map_err(|source| SweepError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_csv(&text).map_err(|source| SweepError::Table {
            path: path.to_path_buf(),
            source,
        })
    }

    /// Writes the table atomically (temporary file, then rename).
    pub fn write(&self, path: &Path) -> std::io::Result<()> {
        crate::atomic_file::write_atomic(path, self.to_csv().as_bytes())
    }

    /// Sorts the rows by their `run` number.
    pub fn sort_by_run(&mut self) {
        let Some(c) = self.column("run") else { return };
        self.rows
            .sort_by_key(|r| r[c].parse::<usize>().unwrap_or(usize::MAX));
    }
}

/// Why CSV text is not a [`Table`].
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum CsvError {
    /// There is not even a header line.
    #[error("empty table")]
    Empty,
    /// A row has more or fewer cells than the header has columns.
    #[error("line {line}: {cells} cells, the header has {columns}")]
    RowLength {
        /// 1-based line number.
        line: usize,
        /// Cells in that line.
        cells: usize,
        /// Columns of the header.
        columns: usize,
    },
}
