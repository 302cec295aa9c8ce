//! The summary of a run: steady velocities and rotation over the measurement
//! window, written as `summary.json`.

use crate::observe::events::EventCounts;
use crate::observe::recorder::{CellSample, ClusterSample, SystemSample};
use crate::observe::summary::LineFit;
use crate::solver::stability::ExplicitLimit;
use crate::systems::remesh::RemeshStats;
use serde::Serialize;
use std::collections::BTreeMap;

/// Steady motion of one cell over the measurement window.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CellSummary {
    /// Stable cell id.
    pub id: u32,
    /// Least-squares slope of the centroid (vx, vy).
    pub velocity: [f64; 2],
    /// Length of `velocity`.
    pub speed: f64,
    /// Mean Eq. 11 turnover velocity over the window.
    pub turnover_velocity: [f64; 2],
    /// Area at the end.
    pub final_area: f64,
    /// Node count at the end.
    pub final_nodes: u32,
}

/// Steady motion of one cluster over the measurement window.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ClusterSummary {
    /// Cluster index (at the end of the run).
    pub cluster: u32,
    /// Number of cells.
    pub cells: usize,
    /// Least-squares slope of the cluster centre.
    pub velocity: [f64; 2],
    /// Length of `velocity`.
    pub speed: f64,
    /// Mean angular velocity (CCW positive).
    pub omega: f64,
    /// Mean torque of the outer surface flow.
    pub n_z: f64,
    /// Mean rotational friction of the inner boundaries.
    pub zeta: f64,
}

/// Remesh counts.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct RemeshSummary {
    /// Segments split.
    pub splits: u64,
    /// Segments collapsed.
    pub collapses: u64,
    /// Collapses refused to keep the topology valid.
    pub refused: u64,
    /// Steps after which a segment stayed outside [l_short, l_long].
    pub out_of_bounds_steps: u64,
    /// Steps whose remeshing edited the topology (each patches the packed state and re-analyses the solver).
    pub edited_steps: u64,
}

impl From<RemeshStats> for RemeshSummary {
    fn from(s: RemeshStats) -> Self {
        Self {
            splits: s.splits,
            collapses: s.collapses,
            refused: s.refused,
            out_of_bounds_steps: s.out_of_bounds_steps,
            edited_steps: s.edited_steps,
        }
    }
}

/// Everything `summary.json` holds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunSummary {
    /// Scene name.
    pub scene: String,
    /// Steps taken.
    pub steps: u64,
    /// Wall-clock seconds of the run.
    pub wall_time_s: f64,
    /// Simulated time at the end.
    pub final_time: f64,
    /// The measurement window [from, to].
    pub window: [f64; 2],
    /// Per cell.
    pub cells: Vec<CellSummary>,
    /// Per cluster (at the end).
    pub clusters: Vec<ClusterSummary>,
    /// Largest number of clusters seen at any sample (cells detaching raise it).
    pub max_clusters: usize,
    /// Remesh counts.
    pub remesh: RemeshSummary,
    /// Topology event counts (attachments, detachments, neighbour exchanges).
    pub events: EventCounts,
    /// Share of the inner-boundary length between cells of different kinds
    /// at the first and the last sample (sorting lowers it).
    pub heterotypic_share: [f64; 2],
    /// The error that stopped the run early, if any.
    pub error: Option<String>,
    /// Whether the run was stopped on request (Ctrl-C, SIGTERM) before its
    /// end: its outputs hold the state up to `final_time`.
    pub interrupted: bool,
    /// The explicit Euler stability limit estimated at the start.
    pub explicit_limit: ExplicitLimit,
}

/// The steady observables of a run, fitted as its samples come, so that a
/// run of any length keeps a bounded number of them in memory: per cell and
/// per cluster a line through the centre over the measurement window (from
/// `from` on) and the means of the turnover velocity, rotation and torque
/// terms, plus the last sample of each. A run that stops before the window
/// is summarised by its last sample (no velocity).
#[derive(Clone, Debug)]
pub struct WindowSummary {
    from: f64,
    cells: BTreeMap<u32, CellWindow>,
    clusters: Vec<Option<ClusterWindow>>,
    first_system: Option<SystemSample>,
    last_system: Option<SystemSample>,
    max_clusters: usize,
}

#[derive(Clone, Debug)]
struct CellWindow {
    centroid: LineFit,
    turnover: LineFit,
    last: CellSample,
}

#[derive(Clone, Debug)]
struct ClusterWindow {
    centre: LineFit,
    omega_and_torque: LineFit,
    zeta: LineFit,
    last: ClusterSample,
}

impl WindowSummary {
    /// An empty summary whose measurement window starts at `from`.
    pub fn new(from: f64) -> Self {
        Self {
            from,
            cells: BTreeMap::new(),
            clusters: Vec::new(),
            first_system: None,
            last_system: None,
            max_clusters: 0,
        }
    }

    /// Adds samples recorded after the ones added before.
    pub fn add(
        &mut self,
        cells: &[CellSample],
        clusters: &[ClusterSample],
        system: &[SystemSample],
    ) {
        let from = self.from;
        for s in cells {
            let w = self.cells.entry(s.cell).or_insert_with(|| CellWindow {
                centroid: LineFit::default(),
                turnover: LineFit::default(),
                last: *s,
            });
            w.last = *s;
            if s.t >= from {
                w.centroid.add(s.t, s.centroid.to_array());
                w.turnover.add(s.t, s.turnover.to_array());
            }
        }
        for s in clusters {
            let k = s.cluster as usize;
            if self.clusters.len() <= k {
                self.clusters.resize(k + 1, None);
            }
            let w = self.clusters[k].get_or_insert_with(|| ClusterWindow {
                centre: LineFit::default(),
                omega_and_torque: LineFit::default(),
                zeta: LineFit::default(),
                last: *s,
            });
            w.last = *s;
            if s.t >= from {
                let m = &s.motion;
                w.centre.add(s.t, m.centre.to_array());
                w.omega_and_torque.add(s.t, [m.omega, m.n_z]);
                w.zeta.add(s.t, [m.zeta, 0.0]);
            }
        }
        for s in system {
            self.first_system.get_or_insert(*s);
            self.last_system = Some(*s);
            self.max_clusters = self.max_clusters.max(s.clusters);
        }
    }

    /// The last system sample added.
    pub fn last_system(&self) -> Option<&SystemSample> {
        self.last_system.as_ref()
    }

    /// The first system sample added.
    pub fn first_system(&self) -> Option<&SystemSample> {
        self.first_system.as_ref()
    }

    /// The largest cluster count of any sample.
    pub fn max_clusters(&self) -> usize {
        self.max_clusters
    }

    /// The cells, the clusters at the end and the window [from, end] that
    /// was fitted.
    pub fn finish(&self) -> (Vec<CellSummary>, Vec<ClusterSummary>, [f64; 2]) {
        let end = self.last_system.map_or(self.from, |s| s.t);
        let from = self.from.min(end);
        // A sample is in the summary if it falls in the window, or (for a
        // run that ended before the window) is the one at the end.
        let present = |samples: usize, last_t: f64| samples > 0 || last_t >= end;
        let cells = self
            .cells
            .iter()
            .filter(|(_, w)| present(w.centroid.samples(), w.last.t))
            .map(|(&id, w)| {
                let (velocity, turnover) = if w.centroid.samples() > 0 {
                    (w.centroid.slope(), w.turnover.mean())
                } else {
                    ([0.0; 2], w.last.turnover.to_array())
                };
                CellSummary {
                    id,
                    speed: velocity[0].hypot(velocity[1]),
                    velocity,
                    turnover_velocity: turnover,
                    final_area: w.last.area,
                    final_nodes: w.last.nodes,
                }
            })
            .collect();
        let final_clusters = self.last_system.map_or(0, |s| s.clusters);
        let clusters = self
            .clusters
            .iter()
            .take(final_clusters)
            .flatten()
            .filter(|w| present(w.centre.samples(), w.last.t))
            .map(|w| {
                let m = &w.last.motion;
                let (velocity, [omega, n_z], zeta) = if w.centre.samples() > 0 {
                    (
                        w.centre.slope(),
                        w.omega_and_torque.mean(),
                        w.zeta.mean()[0],
                    )
                } else {
                    ([0.0; 2], [m.omega, m.n_z], m.zeta)
                };
                ClusterSummary {
                    cluster: w.last.cluster,
                    cells: m.cells,
                    speed: velocity[0].hypot(velocity[1]),
                    velocity,
                    omega,
                    n_z,
                    zeta,
                }
            })
            .collect();
        (cells, clusters, [from, end])
    }
}
