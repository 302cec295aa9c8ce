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
    /// Steady angular velocity (CCW positive), measured like the speed: the
    /// least-squares slope of each cell centroid's unwrapped angle about the
    /// cluster centre over the window, averaged with the weights area x
    /// squared distance from the centre (those of a rigid-rotation fit, so
    /// a cell at the centre, whose angle is ill-defined, hardly counts).
    pub omega: f64,
    /// Window mean of the instantaneous rigid-rotation fit of the cells'
    /// centroid velocities (`ClusterMotion::omega_fit`): it misses the
    /// centroids' jumps at remesh events, a few per cent of the rotation.
    pub omega_fit: f64,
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
    turning: Turning,
    last: CellSample,
}

/// The unwrapped angle of one cell's centroid about its cluster's centre,
/// fitted against time over the window; restarted when the cell changes
/// cluster (a new centre).
#[derive(Clone, Copy, Debug, Default)]
struct Turning {
    cluster: u32,
    angle: f64,
    fit: LineFit,
    weight: f64,
}

impl Turning {
    fn add(&mut self, t: f64, cluster: u32, r: glam::DVec2, area: f64) {
        let raw = r.y.atan2(r.x);
        if self.fit.samples() == 0 || cluster != self.cluster {
            *self = Turning {
                cluster,
                angle: raw,
                ..Default::default()
            };
        } else {
            let turn = raw - self.angle.rem_euclid(std::f64::consts::TAU);
            self.angle += (turn + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                - std::f64::consts::PI;
        }
        self.fit.add(t, [self.angle, 0.0]);
        self.weight += area * r.length_squared();
    }
}

#[derive(Clone, Debug)]
struct ClusterWindow {
    centre: LineFit,
    omega_and_torque: LineFit,
    zeta: LineFit,
    last: ClusterSample,
}

/// Cluster centres by sample time (bit pattern) and cluster index.
type Centres = std::collections::HashMap<(u64, u32), glam::DVec2>;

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
        let mut centres = Centres::new();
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
                w.omega_and_torque.add(s.t, [m.omega_fit, m.n_z]);
                w.zeta.add(s.t, [m.zeta, 0.0]);
                centres.insert((s.t.to_bits(), s.cluster), m.centre);
            }
        }
        for s in cells {
            let w = self.cells.entry(s.cell).or_insert_with(|| CellWindow {
                centroid: LineFit::default(),
                turnover: LineFit::default(),
                turning: Turning::default(),
                last: *s,
            });
            w.last = *s;
            if s.t >= from {
                w.centroid.add(s.t, s.centroid.to_array());
                w.turnover.add(s.t, s.turnover.to_array());
                if let Some(&centre) = centres.get(&(s.t.to_bits(), s.cluster)) {
                    w.turning.add(s.t, s.cluster, s.centroid - centre, s.area);
                }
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
                let omega = if m.cells > 1 {
                    self.turning_of(w.last.cluster)
                } else {
                    Some(0.0)
                };
                let (velocity, [omega_fit, n_z], zeta) = if w.centre.samples() > 0 {
                    (
                        w.centre.slope(),
                        w.omega_and_torque.mean(),
                        w.zeta.mean()[0],
                    )
                } else {
                    ([0.0; 2], [m.omega_fit, m.n_z], m.zeta)
                };
                ClusterSummary {
                    cluster: w.last.cluster,
                    cells: m.cells,
                    speed: velocity[0].hypot(velocity[1]),
                    velocity,
                    omega: omega.unwrap_or(omega_fit),
                    omega_fit,
                    n_z,
                    zeta,
                }
            })
            .collect();
        (cells, clusters, [from, end])
    }

    /// The steady angular velocity of cluster `k` at the end: the weighted
    /// mean of its cells' angle slopes (None if no cell has two samples in
    /// the window about this cluster's centre).
    fn turning_of(&self, k: u32) -> Option<f64> {
        let (mut sum, mut weight) = (0.0, 0.0);
        for w in self.cells.values() {
            let turning = &w.turning;
            if w.last.cluster == k && turning.cluster == k && turning.fit.samples() >= 2 {
                let mean_weight = turning.weight / turning.fit.samples() as f64;
                sum += mean_weight * turning.fit.slope()[0];
                weight += mean_weight;
            }
        }
        (weight > 0.0).then(|| sum / weight)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::observe::measures::ClusterMotion;
    use glam::DVec2;

    fn cell(t: f64, id: u32, cluster: u32, centroid: DVec2) -> CellSample {
        CellSample {
            t,
            cell: id,
            cluster,
            centroid,
            velocity: DVec2::ZERO,
            turnover: DVec2::ZERO,
            area: 1.0,
            perimeter: 3.5,
            radius: 0.56,
            nodes: 20,
            polarity: 0.0,
            kind: 0,
        }
    }

    fn cluster(t: f64, centre: DVec2, cells: usize, omega_fit: f64) -> ClusterSample {
        ClusterSample {
            t,
            cluster: 0,
            motion: ClusterMotion {
                centre,
                cells,
                omega_fit,
                ..Default::default()
            },
        }
    }

    fn system(t: f64) -> SystemSample {
        SystemSample {
            t,
            steps: 0,
            energy: 0.0,
            segment_length: (0.1, 0.2),
            nodes: 60,
            clusters: 1,
            events: EventCounts::default(),
            heterotypic_share: 0.0,
        }
    }

    /// Three cells turning rigidly at `omega` about a centre moving at
    /// `drift`, through several full turns (the angles wrap at +-pi); the
    /// instantaneous fit is reported as given.
    fn turning_summary(omega: f64, drift: DVec2) -> ClusterSummary {
        let mut summary = WindowSummary::new(0.0);
        for k in 0..400 {
            let t = 0.1 * k as f64;
            let centre = drift * t;
            let cells: Vec<CellSample> = (0..3)
                .map(|i| {
                    let angle = omega * t + 2.1 * i as f64;
                    let r = 1.0 + 0.3 * i as f64;
                    cell(t, i, 0, centre + r * DVec2::from_angle(angle))
                })
                .collect();
            summary.add(&cells, &[cluster(t, centre, 3, 0.9 * omega)], &[system(t)]);
        }
        summary.finish().1.remove(0)
    }

    #[test]
    fn omega_is_the_slope_of_the_unwrapped_centroid_angles() {
        for omega in [0.7, -1.3, 0.02] {
            let c = turning_summary(omega, DVec2::new(0.3, -0.1));
            assert!((c.omega - omega).abs() < 1e-9, "{} vs {omega}", c.omega);
            assert!((c.omega_fit - 0.9 * omega).abs() < 1e-12);
            assert!((c.velocity[0] - 0.3).abs() < 1e-9);
        }
    }

    #[test]
    fn a_single_cell_does_not_turn_and_a_cell_changing_cluster_restarts_its_angle() {
        let mut single = WindowSummary::new(0.0);
        for k in 0..10 {
            let t = k as f64;
            let wobble = 1e-12 * DVec2::from_angle(3.0 * t);
            single.add(
                &[cell(t, 0, 0, DVec2::X * t + wobble)],
                &[cluster(t, DVec2::X * t, 1, 0.0)],
                &[system(t)],
            );
        }
        assert_eq!(single.finish().1[0].omega, 0.0);

        // Cell 1 belongs to cluster 1 (centre far away) first, then joins
        // cluster 0: only its samples about cluster 0's centre count.
        let mut joined = WindowSummary::new(0.0);
        for k in 0..100 {
            let t = 0.1 * k as f64;
            let a = 0.5 * t;
            let far = DVec2::new(50.0, 0.0);
            let (c1, k1) = if k < 50 {
                (far + DVec2::from_angle(-4.0 * t), 1)
            } else {
                (-DVec2::from_angle(a), 0)
            };
            let mut clusters = vec![cluster(t, DVec2::ZERO, 2, 0.5)];
            if k < 50 {
                clusters.push(ClusterSample {
                    cluster: 1,
                    ..cluster(t, far, 1, 0.0)
                });
            }
            joined.add(
                &[cell(t, 0, 0, DVec2::from_angle(a)), cell(t, 1, k1, c1)],
                &clusters,
                &[system(t)],
            );
        }
        let c = &joined.finish().1[0];
        assert!((c.omega - 0.5).abs() < 1e-9, "{}", c.omega);
    }
}
