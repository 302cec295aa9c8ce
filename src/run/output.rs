//! Tidy CSV time series, written as the run goes so an interrupted run keeps
//! what it computed (one row per cell, cluster or system per sample, and one
//! per topology event).

use crate::observe::events::EventLog;
use crate::observe::recorder::Recorder;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

/// Header of `timeseries.csv` (one row per cell per sample).
pub const CELL_COLUMNS: &str =
    "t,cell,cluster,cx,cy,vx,vy,area,perimeter,radius,nodes,polarity,turnover_vx,turnover_vy,kind";
/// Header of `clusters.csv` (one row per cluster per sample).
pub const CLUSTER_COLUMNS: &str = "t,cluster,cells,cx,cy,vx,vy,omega,n_z,zeta";
/// Header of `system.csv` (one row per sample).
pub const SYSTEM_COLUMNS: &str = "t,steps,energy,min_segment,max_segment,nodes,clusters,attachments,detachments,neighbour_exchanges,heterotypic_share";
/// Header of `events.csv` (one row per topology event; cells and nodes are
/// stable ids separated by spaces).
pub const EVENT_COLUMNS: &str = "t,step,kind,cells,nodes";

/// Appends the recorder's and the event log's new rows to the four CSV files
/// of a run directory.
pub struct SeriesWriter {
    cells: BufWriter<File>,
    clusters: BufWriter<File>,
    system: BufWriter<File>,
    events: BufWriter<File>,
    written: (usize, usize, usize, usize),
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
            events: open("events.csv", EVENT_COLUMNS)?,
            written: (0, 0, 0, 0),
        })
    }

    /// Writes the rows recorded since the last call and flushes them to disk.
    pub fn append(&mut self, rec: &Recorder, log: &EventLog) -> std::io::Result<()> {
        for s in &rec.cells[self.written.0..] {
            writeln!(
                self.cells,
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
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
                s.turnover.y,
                s.kind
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
                "{},{},{},{},{},{},{},{},{},{},{}",
                s.t,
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
            )?;
        }
        let ids = |ids: &[u32]| {
            let ids: Vec<String> = ids.iter().map(u32::to_string).collect();
            ids.join(" ")
        };
        for e in &log.events()[self.written.3..] {
            writeln!(
                self.events,
                "{},{},{},{},{}",
                e.t,
                e.step,
                e.kind.name(),
                ids(&e.cells),
                ids(&e.nodes)
            )?;
        }
        self.written = (
            rec.cells.len(),
            rec.clusters.len(),
            rec.system.len(),
            log.events().len(),
        );
        self.cells.flush()?;
        self.clusters.flush()?;
        self.system.flush()?;
        self.events.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::observe::events::{EventKind, TopologyEvent};

    #[test]
    fn events_are_written_once_each_as_they_come() {
        let dir = tempfile::tempdir().unwrap();
        let mut writer = SeriesWriter::create(dir.path()).unwrap();
        let mut log = EventLog::default();
        let rec = Recorder::default();
        log.push(TopologyEvent {
            t: 0.5,
            step: 5000,
            kind: EventKind::Attachment,
            cells: vec![3, 1],
            nodes: vec![40, 12, 41],
        });
        writer.append(&rec, &log).unwrap();
        log.push(TopologyEvent {
            t: 0.75,
            step: 7500,
            kind: EventKind::NeighbourExchange,
            cells: vec![0, 1, 2, 3],
            nodes: vec![7, 8],
        });
        writer.append(&rec, &log).unwrap();
        writer.append(&rec, &log).unwrap();
        let text = std::fs::read_to_string(dir.path().join("events.csv")).unwrap();
        assert_eq!(
            text,
            "t,step,kind,cells,nodes\n\
             0.5,5000,attachment,1 3,12 40 41\n\
             0.75,7500,neighbour_exchange,0 1 2 3,7 8\n"
        );
    }
}
