//! Tidy CSV time series, written as the run goes so an interrupted run keeps
//! what it computed (one row per cell, cluster or system per sample, and one
//! per topology event).

use crate::observe::events::EventLog;
use crate::observe::recorder::{CellSample, ClusterSample, Recorder, SystemSample};
use crate::scene::Scene;
use std::fmt::Write as _;
use std::fs::File;
use std::io::{Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

/// Header of `timeseries.csv` (one row per cell per sample).
pub const CELL_COLUMNS: &str =
    "t,cell,cluster,cx,cy,vx,vy,area,perimeter,radius,nodes,polarity,turnover_vx,turnover_vy,kind";
/// Header of `clusters.csv` (one row per cluster per sample).
pub const CLUSTER_COLUMNS: &str = "t,cluster,cells,cx,cy,vx,vy,omega_fit,n_z,zeta";
/// Header of `system.csv` (one row per sample).
pub const SYSTEM_COLUMNS: &str = "t,steps,energy,min_segment,max_segment,nodes,clusters,attachments,detachments,neighbour_exchanges,heterotypic_share";
/// Header of `events.csv` (one row per topology event; cells and nodes are
/// stable ids separated by spaces).
pub const EVENT_COLUMNS: &str = "t,step,kind,cells,nodes";

/// Most decimals a time is written with.
const MAX_TIME_DECIMALS: usize = 12;

/// Decimals that show the times of a run of `scene` to the precision its
/// clock has: with a fixed step every time is the start time plus a whole
/// number of steps, so the decimals of the start time (unless the run is a
/// continued one), the step and the sample interval suffice (t = 2.9, not 2.9000000000016954); an adaptive
/// step samples at the first step past each sample time, so its times get
/// six decimals more than the sample interval's.
pub fn time_decimals(scene: &Scene) -> usize {
    let run = &scene.run;
    let integrator = scene.integrator.resolve(scene);
    // A continued run's start time is where the run stopped, not a time
    // anyone chose: its decimals say nothing.
    let start = if scene.resume.is_some() {
        0
    } else {
        decimals(run.start_time)
    };
    let sampling = decimals(run.sample_interval).max(start);
    let decimals = if integrator.tolerance.is_some() {
        sampling + 6
    } else {
        sampling.max(decimals(integrator.dt))
    };
    decimals.min(MAX_TIME_DECIMALS)
}

/// The fewest decimals (up to [`MAX_TIME_DECIMALS`]) that write `x` to within
/// a millionth of its last decimal.
fn decimals(x: f64) -> usize {
    (0..MAX_TIME_DECIMALS)
        .find(|&d| {
            let scaled = x * 10f64.powi(d as i32);
            (scaled - scaled.round()).abs() < 1e-6
        })
        .unwrap_or(MAX_TIME_DECIMALS)
}

/// `t` with `decimals` decimals, trailing zeros left out (`2.9`, `3`, `0.0125`).
pub fn format_time(t: f64, decimals: usize) -> String {
    let text = format!("{t:.decimals$}");
    if !text.contains('.') {
        return text;
    }
    let text = text.trim_end_matches('0').trim_end_matches('.');
    if text == "-0" {
        "0".to_string()
    } else {
        text.to_string()
    }
}

/// One CSV file of a run, grown a batch of whole rows at a time: a batch is
/// formatted in memory and written at once, and a write that fails part way
/// is cut back to the last whole row, so the file always ends on a complete
/// row (a full disk leaves what was written before, readable).
struct CsvFile {
    path: PathBuf,
    file: File,
    /// Bytes of whole rows on disk.
    length: u64,
    /// The batch being formatted.
    batch: String,
}

impl CsvFile {
    fn create(path: PathBuf, header: &str) -> Result<Self, WriteError> {
        let file = File::create(&path).map_err(|source| WriteError {
            path: path.clone(),
            source,
        })?;
        let mut csv = Self {
            path,
            file,
            length: 0,
            batch: String::new(),
        };
        csv.batch.push_str(header);
        csv.batch.push('\n');
        csv.commit()?;
        Ok(csv)
    }

    /// Writes the batch; on failure cuts the file back to its whole rows.
    fn commit(&mut self) -> Result<(), WriteError> {
        if self.batch.is_empty() {
            return Ok(());
        }
        let written = self.file.write_all(self.batch.as_bytes());
        let result = match written {
            Ok(()) => {
                self.length += self.batch.len() as u64;
                Ok(())
            }
            Err(source) => {
                // Best effort: the length of whole rows, at the end.
                let _ = self.file.set_len(self.length);
                let _ = self.file.seek(SeekFrom::Start(self.length));
                Err(WriteError {
                    path: self.path.clone(),
                    source,
                })
            }
        };
        self.batch.clear();
        result
    }
}

/// A file that could not be written, and why.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {}: {source}", path.display())]
pub struct WriteError {
    /// The file.
    pub path: PathBuf,
    /// What the operating system said.
    pub source: std::io::Error,
}

/// Appends samples and topology events to the four CSV files of a run
/// directory, in batches of whole rows.
pub struct SeriesWriter {
    cells: CsvFile,
    clusters: CsvFile,
    system: CsvFile,
    events: CsvFile,
    /// Events written so far (the event log keeps them all).
    events_written: usize,
    /// Decimals of the time column ([`time_decimals`]).
    time_decimals: usize,
}

impl SeriesWriter {
    /// Creates (truncating) the CSV files in `dir` and writes their headers;
    /// times will be written with `time_decimals` decimals at most.
    pub fn create(dir: &Path, time_decimals: usize) -> Result<Self, WriteError> {
        Ok(Self {
            cells: CsvFile::create(dir.join("timeseries.csv"), CELL_COLUMNS)?,
            clusters: CsvFile::create(dir.join("clusters.csv"), CLUSTER_COLUMNS)?,
            system: CsvFile::create(dir.join("system.csv"), SYSTEM_COLUMNS)?,
            events: CsvFile::create(dir.join("events.csv"), EVENT_COLUMNS)?,
            events_written: 0,
            time_decimals,
        })
    }

    /// Writes `rows` (the samples recorded since the last call) and the
    /// events of `log` not written yet; stops at the first file that cannot
    /// be written.
    pub fn append(&mut self, rows: &Samples<'_>, log: &EventLog) -> Result<(), WriteError> {
        let decimals = self.time_decimals;
        let time = |t: f64| format_time(t, decimals);
        // Writing into a String cannot fail.
        for s in rows.cells {
            let _ = writeln!(
                self.cells.batch,
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                time(s.t),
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
                s.turnover.y,
                s.kind
            );
        }
        for s in rows.clusters {
            let m = &s.motion;
            let _ = writeln!(
                self.clusters.batch,
                "{},{},{},{},{},{},{},{},{},{}",
                time(s.t),
                s.cluster,
                m.cells,
                m.centre.x,
                m.centre.y,
                m.velocity.x,
                m.velocity.y,
                m.omega_fit,
                m.n_z,
                m.zeta
            );
        }
        for s in rows.system {
            let _ = writeln!(
                self.system.batch,
                "{},{},{},{},{},{},{},{},{},{},{}",
                time(s.t),
                s.steps,
                s.energy,
                s.segment_length.0,
                s.segment_length.1,
                s.nodes,
                s.clusters,
                s.events.attachments,
                s.events.detachments,
                s.events.neighbour_exchanges,
                s.heterotypic_share
            );
        }
        let ids = |ids: &[u32]| {
            let ids: Vec<String> = ids.iter().map(u32::to_string).collect();
            ids.join(" ")
        };
        for e in &log.events()[self.events_written..] {
            let _ = writeln!(
                self.events.batch,
                "{},{},{},{},{}",
                time(e.t),
                e.step,
                e.kind.name(),
                ids(&e.cells),
                ids(&e.nodes)
            );
        }
        self.events_written = log.events().len();
        self.cells.commit()?;
        self.clusters.commit()?;
        self.system.commit()?;
        self.events.commit()
    }
}

/// Samples of the three kinds recorded over the same span of a run.
#[derive(Clone, Copy, Debug, Default)]
pub struct Samples<'a> {
    /// Cell rows.
    pub cells: &'a [CellSample],
    /// Cluster rows.
    pub clusters: &'a [ClusterSample],
    /// System rows.
    pub system: &'a [SystemSample],
}

impl<'a> Samples<'a> {
    /// The rows of `rec` from the given counts of each kind on.
    pub fn of(rec: &'a Recorder, from: (usize, usize, usize)) -> Self {
        Self {
            cells: &rec.cells[from.0..],
            clusters: &rec.clusters[from.1..],
            system: &rec.system[from.2..],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::observe::events::{EventKind, TopologyEvent};

    #[test]
    fn events_are_written_once_each_as_they_come() {
        let dir = tempfile::tempdir().unwrap();
        let mut writer = SeriesWriter::create(dir.path(), 12).unwrap();
        let mut log = EventLog::default();
        let rec = Recorder::default();
        log.push(TopologyEvent {
            t: 0.5,
            step: 5000,
            kind: EventKind::Attachment,
            cells: vec![3, 1],
            nodes: vec![40, 12, 41],
        });
        writer.append(&Samples::of(&rec, (0, 0, 0)), &log).unwrap();
        log.push(TopologyEvent {
            t: 0.75,
            step: 7500,
            kind: EventKind::NeighbourExchange,
            cells: vec![0, 1, 2, 3],
            nodes: vec![7, 8],
        });
        writer.append(&Samples::of(&rec, (0, 0, 0)), &log).unwrap();
        writer.append(&Samples::of(&rec, (0, 0, 0)), &log).unwrap();
        let text = std::fs::read_to_string(dir.path().join("events.csv")).unwrap();
        assert_eq!(
            text,
            "t,step,kind,cells,nodes\n\
             0.5,5000,attachment,1 3,12 40 41\n\
             0.75,7500,neighbour_exchange,0 1 2 3,7 8\n"
        );
    }

    #[test]
    fn times_are_written_to_the_clock_s_precision() {
        assert_eq!(decimals(1e-4), 4);
        assert_eq!(decimals(0.1), 1);
        assert_eq!(decimals(2.0), 0);
        assert_eq!(decimals(0.0125), 4);
        assert_eq!(decimals(1.0 / 3.0), MAX_TIME_DECIMALS);
        assert_eq!(format_time(2.9000000000016954, 4), "2.9");
        assert_eq!(format_time(3.0, 4), "3");
        assert_eq!(format_time(0.0125, 4), "0.0125");
        assert_eq!(format_time(-1e-17, 4), "0");
    }
}
