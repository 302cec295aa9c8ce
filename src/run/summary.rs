//! The summary of a run: steady velocities and rotation over the measurement
//! window, written as `summary.json`.

use crate::observe::events::EventCounts;
use crate::observe::recorder::Recorder;
use crate::observe::summary::{mean, slope};
use crate::solver::stability::ExplicitLimit;
use crate::systems::remesh::RemeshStats;
use serde::Serialize;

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
    /// The explicit Euler stability limit estimated at the start.
    pub explicit_limit: ExplicitLimit,
}

/// Fits the steady observables of the samples in [from, end of run].
pub fn summarise(
    recorder: &Recorder,
    from: f64,
) -> (Vec<CellSummary>, Vec<ClusterSummary>, [f64; 2]) {
    let end = recorder.system.last().map_or(from, |s| s.t);
    let from = from.min(end);
    let mut ids: Vec<u32> = recorder.cells.iter().map(|s| s.cell).collect();
    ids.sort_unstable();
    ids.dedup();
    let cells = ids
        .into_iter()
        .filter_map(|id| {
            let rows: Vec<_> = recorder
                .cells
                .iter()
                .filter(|s| s.cell == id && s.t >= from)
                .collect();
            let last = *rows.last()?;
            let t: Vec<f64> = rows.iter().map(|s| s.t).collect();
            let fit = |f: &dyn Fn(&&crate::observe::recorder::CellSample) -> f64| {
                slope(&t, &rows.iter().map(f).collect::<Vec<_>>()).unwrap_or(0.0)
            };
            let velocity = [fit(&|s| s.centroid.x), fit(&|s| s.centroid.y)];
            let tx = mean(&rows.iter().map(|s| s.turnover.x).collect::<Vec<_>>()).unwrap_or(0.0);
            let ty = mean(&rows.iter().map(|s| s.turnover.y).collect::<Vec<_>>()).unwrap_or(0.0);
            Some(CellSummary {
                id,
                speed: velocity[0].hypot(velocity[1]),
                velocity,
                turnover_velocity: [tx, ty],
                final_area: last.area,
                final_nodes: last.nodes,
            })
        })
        .collect();
    let final_clusters = recorder.system.last().map_or(0, |s| s.clusters);
    let clusters = (0..final_clusters as u32)
        .filter_map(|k| {
            let rows: Vec<_> = recorder
                .clusters
                .iter()
                .filter(|s| s.cluster == k && s.t >= from)
                .collect();
            let last = *rows.last()?;
            let t: Vec<f64> = rows.iter().map(|s| s.t).collect();
            let series = |f: &dyn Fn(&&crate::observe::recorder::ClusterSample) -> f64| {
                rows.iter().map(f).collect::<Vec<_>>()
            };
            let velocity = [
                slope(&t, &series(&|s| s.motion.centre.x)).unwrap_or(0.0),
                slope(&t, &series(&|s| s.motion.centre.y)).unwrap_or(0.0),
            ];
            Some(ClusterSummary {
                cluster: k,
                cells: last.motion.cells,
                speed: velocity[0].hypot(velocity[1]),
                velocity,
                omega: mean(&series(&|s| s.motion.omega)).unwrap_or(0.0),
                n_z: mean(&series(&|s| s.motion.n_z)).unwrap_or(0.0),
                zeta: mean(&series(&|s| s.motion.zeta)).unwrap_or(0.0),
            })
        })
        .collect();
    (cells, clusters, [from, end])
}
