//! `cellflow sweep merge DIR...`: the shard tables of one sweep joined into one
//! `results.csv`, one row per run, sorted by run number.

use super::error::SweepError;
use super::table::Table;
use std::path::{Path, PathBuf};

/// Every result table (`results*.csv`) directly inside `dir`.
pub fn tables_in(dir: &Path) -> Result<Vec<PathBuf>, SweepError> {
    let entries = std::fs::read_dir(dir).map_err(|source| SweepError::Read {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut out: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("results") && n.ends_with(".csv"))
        })
        .collect();
    out.sort();
    Ok(out)
}

/// Joins the result tables found in `dirs` (files or directories): the headers
/// must agree; a run present in several tables is kept once.
pub fn merge_tables(inputs: &[PathBuf]) -> Result<Table, SweepError> {
    let mut files = Vec::new();
    for p in inputs {
        if p.is_dir() {
            files.extend(tables_in(p)?);
        } else {
            files.push(p.clone());
        }
    }
    if files.is_empty() {
        return Err(SweepError::NoTables);
    }
    let mut merged: Option<Table> = None;
    for f in &files {
        let t = Table::read(f)?;
        let m = merged.get_or_insert_with(|| Table::new(t.header.clone()));
        if m.header != t.header {
            return Err(SweepError::ColumnsDiffer { path: f.clone() });
        }
        let run = m
            .column("run")
            .ok_or_else(|| SweepError::NoRunColumn { path: f.clone() })?;
        for r in t.rows {
            if !m.rows.iter().any(|q| q[run] == r[run]) {
                m.rows.push(r);
            }
        }
    }
    let mut m = merged.expect("at least one table");
    m.sort_by_run();
    Ok(m)
}
