//! Regression records: a scene's sampled observables stored once
//! (`cellflow check --record`) and compared on every later check (the
//! `MatchesRecord` expectation), so that a change of behaviour shows as the
//! first value that moved: its time, its cell or cluster, its quantity, the
//! recorded and the new value.
//!
//! A record is a CSV file, `t,subject,id,quantity,value`, one row per value,
//! in the order of time; `#` lines are comments. Values are written with the
//! shortest text that reads back to the same `f64`, so a run of unchanged
//! code on the same machine matches its record exactly.

use super::headless::RunReport;
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// At most this many sample times (plus the last) are recorded: enough to
/// place a divergence in time, few enough to keep records small.
pub const RECORD_TIMES: usize = 10;

/// Per-cell quantities: area centroid, speed of the centroid, area.
pub const CELL_QUANTITIES: [&str; 4] = ["cx", "cy", "speed", "area"];
/// Per-cluster quantities: centre and the instantaneous rotation fit.
pub const CLUSTER_QUANTITIES: [&str; 3] = ["cx", "cy", "omega_fit"];
/// System quantities: the cluster count and the topology event counts.
pub const SYSTEM_QUANTITIES: [&str; 4] = [
    "clusters",
    "attachments",
    "detachments",
    "neighbour_exchanges",
];
/// Steady quantities of each cluster at the end (`summary.json`'s speed
/// and angular velocity over the measurement window).
pub const STEADY_QUANTITIES: [&str; 2] = ["steady_speed", "steady_omega"];

/// Every quantity name a record holds (the names a `MatchesRecord`
/// tolerance or exclusion may use).
pub fn quantity_names() -> Vec<&'static str> {
    let mut names: Vec<&str> = CELL_QUANTITIES
        .iter()
        .chain(&CLUSTER_QUANTITIES)
        .chain(&SYSTEM_QUANTITIES)
        .chain(&STEADY_QUANTITIES)
        .copied()
        .collect();
    names.sort_unstable();
    names.dedup();
    names
}

/// What a recorded value belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Subject {
    /// A cell, by stable id.
    Cell,
    /// A cluster, by index.
    Cluster,
    /// The whole system (id 0).
    System,
    /// A cluster's steady values at the end, by index.
    Steady,
}

impl Subject {
    /// The name written in the record.
    pub fn name(self) -> &'static str {
        match self {
            Subject::Cell => "cell",
            Subject::Cluster => "cluster",
            Subject::System => "system",
            Subject::Steady => "steady",
        }
    }

    fn parse(text: &str) -> Option<Self> {
        [
            Subject::Cell,
            Subject::Cluster,
            Subject::System,
            Subject::Steady,
        ]
        .into_iter()
        .find(|s| s.name() == text)
    }
}

/// One recorded value.
#[derive(Clone, Debug, PartialEq)]
pub struct Entry {
    /// Sample time.
    pub t: f64,
    /// What the value belongs to.
    pub subject: Subject,
    /// Cell id or cluster index (0 for the system).
    pub id: u32,
    /// Quantity name (one of [`quantity_names`]).
    pub quantity: String,
    /// The value.
    pub value: f64,
}

impl Entry {
    /// "cell 3 area" and the like.
    fn who(&self) -> String {
        match self.subject {
            Subject::System => format!("system {}", self.quantity),
            s => format!("{} {} {}", s.name(), self.id, self.quantity),
        }
    }
}

/// A run's recorded values, in the order of time.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Record {
    /// The values.
    pub entries: Vec<Entry>,
}

/// Why a record could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The record file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A line of the file is not a record row.
    #[error("{file}:{line}: {what}\n  help: {help}")]
    Syntax {
        /// The record file.
        file: String,
        /// 1-based line.
        line: usize,
        /// What is wrong.
        what: String,
        /// How to fix it.
        help: String,
    },
}

const HEADER: &str = "t,subject,id,quantity,value";

impl Record {
    /// The record of a finished run: every cell, cluster and system
    /// quantity at up to [`RECORD_TIMES`] evenly chosen sample times plus
    /// the last, then the steady values of each cluster at the end.
    pub fn of_run(report: &RunReport) -> Self {
        let rec = report.simulation.recorder();
        let mut times: Vec<f64> = rec.system.iter().map(|s| s.t).collect();
        times.dedup();
        let every = times.len().div_ceil(RECORD_TIMES).max(1);
        let last = times.last().copied();
        let chosen: Vec<f64> = times
            .iter()
            .copied()
            .enumerate()
            .filter(|&(k, t)| (k + 1) % every == 0 || Some(t) == last)
            .map(|(_, t)| t)
            .collect();
        let mut entries = Vec::new();
        let mut push = |t: f64, subject: Subject, id: u32, quantity: &str, value: f64| {
            entries.push(Entry {
                t,
                subject,
                id,
                quantity: quantity.to_string(),
                value,
            })
        };
        for &t in &chosen {
            for s in rec.cells.iter().filter(|s| s.t == t) {
                let values = [s.centroid.x, s.centroid.y, s.velocity.length(), s.area];
                for (q, v) in CELL_QUANTITIES.iter().zip(values) {
                    push(t, Subject::Cell, s.cell, q, v);
                }
            }
            for s in rec.clusters.iter().filter(|s| s.t == t) {
                let m = &s.motion;
                let values = [m.centre.x, m.centre.y, m.omega_fit];
                for (q, v) in CLUSTER_QUANTITIES.iter().zip(values) {
                    push(t, Subject::Cluster, s.cluster, q, v);
                }
            }
            for s in rec.system.iter().filter(|s| s.t == t) {
                let e = s.events;
                let values = [
                    s.clusters as f64,
                    e.attachments as f64,
                    e.detachments as f64,
                    e.neighbour_exchanges as f64,
                ];
                for (q, v) in SYSTEM_QUANTITIES.iter().zip(values) {
                    push(t, Subject::System, 0, q, v);
                }
            }
        }
        let end = report.summary.final_time;
        for c in &report.summary.clusters {
            push(
                end,
                Subject::Steady,
                c.cluster,
                STEADY_QUANTITIES[0],
                c.speed,
            );
            push(
                end,
                Subject::Steady,
                c.cluster,
                STEADY_QUANTITIES[1],
                c.omega,
            );
        }
        Self { entries }
    }

    /// The CSV text, with a comment naming the scene.
    pub fn to_csv(&self, scene_name: &str) -> String {
        let mut out = format!(
            "# cellflow regression record of scene `{scene_name}`: written by `cellflow check --record`, compared by its MatchesRecord expectation\n{HEADER}\n"
        );
        for e in &self.entries {
            let _ = writeln!(
                out,
                "{},{},{},{},{}",
                e.t,
                e.subject.name(),
                e.id,
                e.quantity,
                e.value
            );
        }
        out
    }

    /// Reads a record's CSV text; `file` labels the errors.
    pub fn parse(text: &str, file: &str) -> Result<Self, RecordError> {
        let syntax = |line: usize, what: String| RecordError::Syntax {
            file: file.to_string(),
            line,
            what,
            help: "write the record again with `cellflow check --record SCENE`".into(),
        };
        let mut entries = Vec::new();
        let mut header_seen = false;
        for (k, raw) in text.lines().enumerate() {
            let line = raw.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            if !header_seen {
                if line != HEADER {
                    return Err(syntax(
                        k + 1,
                        format!("the header is `{line}`, not `{HEADER}`"),
                    ));
                }
                header_seen = true;
                continue;
            }
            let cols: Vec<&str> = line.split(',').collect();
            let [t, subject, id, quantity, value] = cols[..] else {
                return Err(syntax(
                    k + 1,
                    format!("{} columns where a row has 5 ({HEADER})", cols.len()),
                ));
            };
            let number = |text: &str, what: &str| {
                text.parse::<f64>()
                    .map_err(|_| syntax(k + 1, format!("{what} `{text}` is not a number")))
            };
            let subject = Subject::parse(subject).ok_or_else(|| {
                syntax(
                    k + 1,
                    format!("subject `{subject}` is not one of cell, cluster, system, steady"),
                )
            })?;
            let id = id
                .parse::<u32>()
                .map_err(|_| syntax(k + 1, format!("id `{id}` is not a whole number")))?;
            if !quantity_names().contains(&quantity) {
                return Err(syntax(k + 1, format!("unknown quantity `{quantity}`")));
            }
            entries.push(Entry {
                t: number(t, "time")?,
                subject,
                id,
                quantity: quantity.to_string(),
                value: number(value, "value")?,
            });
        }
        if !header_seen {
            return Err(syntax(1, format!("no `{HEADER}` header: not a record")));
        }
        Ok(Self { entries })
    }

    /// Reads the record file at `path`.
    pub fn load(path: &Path) -> Result<Self, RecordError> {
        let text = std::fs::read_to_string(path).map_err(|source| RecordError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text, &path.display().to_string())
    }

    /// Writes the record to `path` (atomically: a failed write leaves the
    /// old record).
    pub fn save(&self, path: &Path, scene_name: &str) -> Result<(), RecordError> {
        crate::atomic_file::write_atomic(path, self.to_csv(scene_name).as_bytes()).map_err(
            |source| RecordError::Io {
                path: path.to_path_buf(),
                source,
            },
        )
    }
}

/// How closely a run must match its record.
#[derive(Clone, Debug, PartialEq)]
pub struct Tolerances<'a> {
    /// Largest absolute difference of any quantity not named in `per_quantity`.
    pub default: f64,
    /// Largest absolute difference per quantity name.
    pub per_quantity: &'a [(String, f64)],
    /// Quantities not compared at all.
    pub exclude: &'a [String],
    /// Values recorded after this time are not compared.
    pub until: Option<f64>,
}

impl Tolerances<'_> {
    fn of(&self, quantity: &str) -> Option<f64> {
        if self.exclude.iter().any(|q| q == quantity) {
            return None;
        }
        Some(
            self.per_quantity
                .iter()
                .find(|(q, _)| q == quantity)
                .map_or(self.default, |&(_, tol)| tol),
        )
    }
}

/// The first recorded value a run does not reproduce.
#[derive(Clone, Debug, PartialEq)]
pub struct Divergence {
    /// The recorded entry.
    pub recorded: Entry,
    /// The run's value (None: the run has no such value, e.g. a cell or a
    /// sample time that no longer exists).
    pub now: Option<f64>,
    /// The tolerance it exceeded.
    pub tolerance: f64,
}

impl std::fmt::Display for Divergence {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let r = &self.recorded;
        match self.now {
            Some(now) => write!(
                f,
                "first divergence at t = {}: {}: recorded {}, now {} (difference {:.3e}, tolerance {:e})",
                r.t,
                r.who(),
                r.value,
                now,
                (now - r.value).abs(),
                self.tolerance
            ),
            None => write!(
                f,
                "first divergence at t = {}: {}: recorded {}, missing in this run",
                r.t,
                r.who(),
                r.value
            ),
        }
    }
}

/// The outcome of comparing a run with its record.
#[derive(Clone, Debug, PartialEq)]
pub struct Comparison {
    /// Values compared.
    pub compared: usize,
    /// Values outside their tolerance (or missing).
    pub diverged: usize,
    /// The earliest of them.
    pub first: Option<Divergence>,
    /// Recorded values after the run's last sample, not compared (a run cut
    /// short with `--t-end`).
    pub beyond_run: usize,
}

impl Record {
    /// Compares a new run's record with this (recorded) one, value by
    /// value in the order of time; `end` is the new run's final time.
    pub fn compare(&self, now: &Record, end: f64, tol: &Tolerances) -> Comparison {
        let key = |e: &Entry| (e.t.to_bits(), e.subject, e.id, e.quantity.clone());
        let new: HashMap<_, f64> = now.entries.iter().map(|e| (key(e), e.value)).collect();
        let mut out = Comparison {
            compared: 0,
            diverged: 0,
            first: None,
            beyond_run: 0,
        };
        for e in &self.entries {
            let Some(limit) = tol.of(&e.quantity) else {
                continue;
            };
            if tol.until.is_some_and(|u| e.t > u) {
                continue;
            }
            if e.t > end + 1e-9 * end.abs().max(1.0) {
                out.beyond_run += 1;
                continue;
            }
            out.compared += 1;
            let value = new.get(&key(e)).copied();
            let within = value.is_some_and(|v| (v - e.value).abs() <= limit);
            if !within {
                out.diverged += 1;
                if out.first.is_none() {
                    out.first = Some(Divergence {
                        recorded: e.clone(),
                        now: value,
                        tolerance: limit,
                    });
                }
            }
        }
        out
    }
}

/// Where a scene's record lives: `file` relative to the scene's directory,
/// or `<scene stem>.record.csv` beside the scene.
pub fn record_path(scene_path: &Path, file: Option<&str>) -> PathBuf {
    let dir = scene_path.parent().unwrap_or_else(|| Path::new(""));
    match file {
        Some(f) => dir.join(f),
        None => {
            let stem = scene_path
                .file_stem()
                .map_or_else(|| "scene".into(), |s| s.to_string_lossy().into_owned());
            dir.join(format!("{stem}.record.csv"))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entry(t: f64, subject: Subject, id: u32, quantity: &str, value: f64) -> Entry {
        Entry {
            t,
            subject,
            id,
            quantity: quantity.into(),
            value,
        }
    }

    fn sample() -> Record {
        Record {
            entries: vec![
                entry(0.5, Subject::Cell, 0, "cx", 0.1 + 0.2),
                entry(0.5, Subject::Cell, 1, "area", std::f64::consts::PI),
                entry(1.0, Subject::Cell, 1, "area", 3.1),
                entry(1.0, Subject::System, 0, "attachments", 2.0),
                entry(1.0, Subject::Steady, 0, "steady_omega", -1e-300),
            ],
        }
    }

    #[test]
    fn a_record_reads_back_bit_for_bit() {
        let r = sample();
        let back = Record::parse(&r.to_csv("demo"), "demo.record.csv").unwrap();
        assert_eq!(back, r);
    }

    #[test]
    fn bad_lines_are_located_and_say_how_to_mend() {
        let text = format!("# note\n{HEADER}\n0.5,cell,0,cx,0.3\n0.5,cell,0,cx\n");
        let err = Record::parse(&text, "r.csv").unwrap_err().to_string();
        assert!(err.starts_with("r.csv:4: 4 columns"), "{err}");
        assert!(err.contains("cellflow check --record"), "{err}");
        let err = Record::parse(&format!("{HEADER}\n0.5,cell,0,volume,1\n"), "r.csv")
            .unwrap_err()
            .to_string();
        assert!(err.contains("r.csv:2: unknown quantity `volume`"), "{err}");
        let err = Record::parse("t,x\n", "r.csv").unwrap_err().to_string();
        assert!(err.contains("r.csv:1: the header"), "{err}");
    }

    #[test]
    fn the_first_divergence_is_the_earliest_value_outside_its_tolerance() {
        let recorded = sample();
        let mut now = sample();
        now.entries[2].value = 3.2; // cell 1 area at t = 1
        now.entries[3].value = 3.0; // attachments at t = 1
        let tol = Tolerances {
            default: 1e-9,
            per_quantity: &[],
            exclude: &[],
            until: None,
        };
        let c = recorded.compare(&now, 1.0, &tol);
        assert_eq!((c.compared, c.diverged), (5, 2));
        let first = c.first.unwrap();
        assert_eq!(first.recorded.t, 1.0);
        assert_eq!(first.recorded.who(), "cell 1 area");
        let text = first.to_string();
        assert!(
            text.contains("t = 1: cell 1 area: recorded 3.1, now 3.2"),
            "{text}"
        );

        // A looser area tolerance leaves the event count; excluding it and
        // stopping before t = 1 leaves nothing.
        let loose = [("area".to_string(), 0.5)];
        let c = recorded.compare(
            &now,
            1.0,
            &Tolerances {
                per_quantity: &loose,
                ..tol.clone()
            },
        );
        assert_eq!(c.first.unwrap().recorded.who(), "system attachments");
        let excluded = ["attachments".to_string()];
        let c = recorded.compare(
            &now,
            1.0,
            &Tolerances {
                per_quantity: &loose,
                exclude: &excluded,
                ..tol.clone()
            },
        );
        assert_eq!(c.diverged, 0);
        let c = recorded.compare(
            &now,
            1.0,
            &Tolerances {
                until: Some(0.7),
                ..tol.clone()
            },
        );
        assert_eq!((c.compared, c.diverged), (2, 0));

        // A run cut short compares what it has; a missing cell diverges.
        let c = recorded.compare(&now, 0.5, &tol);
        assert_eq!((c.compared, c.beyond_run), (2, 3));
        now.entries.remove(1);
        let c = recorded.compare(&now, 1.0, &tol);
        let first = c.first.unwrap();
        assert_eq!((first.recorded.t, first.now), (0.5, None));
        assert!(first.to_string().contains("missing in this run"));
    }

    #[test]
    fn records_live_beside_their_scene_unless_named() {
        let scene = Path::new("scenes/fig2a_round_cell.ron");
        assert_eq!(
            record_path(scene, None),
            Path::new("scenes/fig2a_round_cell.record.csv")
        );
        assert_eq!(
            record_path(scene, Some("records/a.csv")),
            Path::new("scenes/records/a.csv")
        );
    }
}
