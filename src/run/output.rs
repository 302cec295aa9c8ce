//! Tidy CSV time series, written as the run goes so an interrupted run keeps
//! what it computed (one row per cell, cluster or system per sample).

use crate::observe::recorder::Recorder;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

/// Header of `timeseries.csv` (one row per cell per sample).
pub const CELL_COLUMNS: &str =
    "t,cell,cluster,cx,cy,vx,vy,area,perimeter,radius,nodes,polarity,turnover_vx,turnover_vy";
/// Header of `clusters.csv` (one row per cluster per sample).
pub const CLUSTER_COLUMNS: &str = "t,cluster,cells,cx,cy,vx,vy,omega,n_z,zeta";
/// Header of `system.csv` (one row per sample).
pub const SYSTEM_COLUMNS: &str = "t,steps,energy,min_segment,max_segment,nodes,clusters";

/// Appends the recorder's new rows to the three CSV files of a run directory.
pub struct SeriesWriter {
    cells: BufWriter<File>,
    clusters: BufWriter<File>,
    system: BufWriter<File>,
    written: (usize, usize, usize),
}

impl SeriesWriter {
    /// Creates (truncating) the CSV files in `dir` and writes their headers.
    pub fn create(dir: &Path) -> std::io::Result<Self> {
        let open = |name: &str, header: &str| -> std::io::Result<BufWriter<File>> {
            let mut w = BufWriter::new(File::create(dir.join(name))?);
            writeln!(w, "{header}")?;
            Ok(w)
        };
        Ok(Self {
            cells: open("timeseries.csv", CELL_COLUMNS)?,
            clusters: open("clusters.csv", CLUSTER_COLUMNS)?,
            system: open("system.csv", SYSTEM_COLUMNS)?,
            written: (0, 0, 0),
        })
    }

    /// Writes the rows recorded since the last call and flushes them to disk.
    pub fn append(&mut self, rec: &Recorder) -> std::io::Result<()> {
        for s in &rec.cells[self.written.0..] {
            writeln!(
                self.cells,
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                s.t,
                s.cell,
                s.cluster,
                s.centroid.x,
                s.centroid.y,
                s.velocity.x,
                s.velocity.y,
                s.area,
                s.perimeter,
                s.radius,
                s.nodes,
                s.polarity,
                s.turnover.x,
                s.turnover.y
            )?;
        }
        for s in &rec.clusters[self.written.1..] {
            let m = &s.motion;
            writeln!(
                self.clusters,
                "{},{},{},{},{},{},{},{},{},{}",
                s.t,
                s.cluster,
                m.cells,
                m.centre.x,
                m.centre.y,
                m.velocity.x,
                m.velocity.y,
                m.omega,
                m.n_z,
                m.zeta
            )?;
        }
        for s in &rec.system[self.written.2..] {
            writeln!(
                self.system,
                "{},{},{},{},{},{},{}",
                s.t, s.steps, s.energy, s.segment_length.0, s.segment_length.1, s.nodes, s.clusters
            )?;
        }
        self.written = (rec.cells.len(), rec.clusters.len(), rec.system.len());
        self.cells.flush()?;
        self.clusters.flush()?;
        self.system.flush()
    }
}
