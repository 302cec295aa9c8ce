//! Periodic recording of observables during a run (the `observe` system).

use super::events::{EventCounts, EventLog};
use super::measures::{
    ClusterMotion, cell_velocities, cluster_motion, heterotypic_share, turnover_velocities,
};
use crate::systems::engine::Engine;
use crate::systems::integrate::step_succeeded;
use bevy_ecs::prelude::*;
use glam::DVec2;

/// One cell at one sample time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellSample {
    /// Simulated time.
    pub t: f64,
    /// Stable cell id.
    pub cell: u32,
    /// Cluster index at this time.
    pub cluster: u32,
    /// Area centroid.
    pub centroid: DVec2,
    /// Velocity of the centroid.
    pub velocity: DVec2,
    /// Velocity predicted by the surface turnover (Eq. 11).
    pub turnover: DVec2,
    /// Area.
    pub area: f64,
    /// Perimeter.
    pub perimeter: f64,
    /// Mean distance of the ring's nodes from the centroid.
    pub radius: f64,
    /// Number of nodes of the ring.
    pub nodes: u32,
    /// Effective polarity angle.
    pub polarity: f64,
    /// Kind index (0 = the unnamed kind, `k` = the scene's `kinds[k - 1]`).
    pub kind: u16,
}

/// One cluster at one sample time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClusterSample {
    /// Simulated time.
    pub t: f64,
    /// Cluster index.
    pub cluster: u32,
    /// Centre, velocity, rotation and torque terms.
    pub motion: ClusterMotion,
}

/// System-wide quantities at one sample time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SystemSample {
    /// Simulated time.
    pub t: f64,
    /// Steps taken.
    pub steps: u64,
    /// Potential energy U.
    pub energy: f64,
    /// Shortest and longest segment.
    pub segment_length: (f64, f64),
    /// Number of nodes.
    pub nodes: usize,
    /// Number of clusters.
    pub clusters: usize,
    /// Topology events so far.
    pub events: EventCounts,
    /// Share of the inner-boundary length between cells of different kinds
    /// ([`heterotypic_share`]).
    pub heterotypic_share: f64,
}

/// Samples recorded so far; a writer may drain them while the run goes on.
#[derive(Resource, Clone, Debug, Default)]
pub struct Recorder {
    /// Time between samples.
    pub interval: f64,
    /// Time of the next sample.
    pub next: f64,
    /// Cell rows.
    pub cells: Vec<CellSample>,
    /// Cluster rows.
    pub clusters: Vec<ClusterSample>,
    /// System rows.
    pub system: Vec<SystemSample>,
}

/// Run condition: the last step succeeded and the clock has reached the next
/// sample time.
pub fn sample_due(engine: Res<Engine>, recorder: Res<Recorder>) -> bool {
    let clock = engine.clock;
    clock.t >= recorder.next - 1e-6 * clock.dt && step_succeeded(engine)
}

/// Records one sample of every cell, cluster and the system.
pub fn record(mut engine: ResMut<Engine>, mut recorder: ResMut<Recorder>, events: Res<EventLog>) {
    // Geometry after the step (and any remeshing) for consistent samples; the
    // next step's geometry system recomputes the same from the same positions.
    engine.packed.update_geometry();
    let clock = engine.clock;
    sample_into(
        &engine.packed,
        &engine,
        &clock,
        events.counts(),
        &mut recorder,
    );
    recorder.next += recorder.interval;
    if recorder.next <= clock.t {
        // Steps longer than the interval skip the sample times they passed
        // (in one go: an interval far below the step would take forever one
        // by one, and one below the clock's resolution would never advance).
        let behind = ((clock.t - recorder.next) / recorder.interval).floor() + 1.0;
        recorder.next += behind * recorder.interval;
        if recorder.next <= clock.t {
            recorder.next = clock.t + recorder.interval;
        }
    }
}

fn sample_into(
    packed: &crate::physics::packed::Packed,
    engine: &Engine,
    clock: &crate::systems::engine::Clock,
    events: EventCounts,
    recorder: &mut Recorder,
) {
    let vel = &engine.velocity;
    let cell_vel = cell_velocities(packed, vel);
    let turnover = turnover_velocities(packed, vel);
    let t = clock.t;
    for c in 0..packed.topo.cell_count() {
        recorder.cells.push(CellSample {
            t,
            cell: engine.cell_ids[c],
            cluster: packed.cluster_of[c],
            centroid: packed.cells.centroid[c],
            velocity: cell_vel[c],
            turnover: turnover[c],
            area: packed.cells.area[c],
            perimeter: packed.cells.perimeter[c],
            radius: mean_radius(packed, c),
            nodes: packed.topo.ring_range(c).len() as u32,
            polarity: packed.phi.get(c).copied().unwrap_or(packed.polarity[c]),
            kind: packed.kind.get(c).copied().unwrap_or(0),
        });
    }
    for (k, motion) in cluster_motion(packed, vel, &cell_vel)
        .into_iter()
        .enumerate()
    {
        recorder.clusters.push(ClusterSample {
            t,
            cluster: k as u32,
            motion,
        });
    }
    let lengths = &packed.segs.length;
    recorder.system.push(SystemSample {
        t,
        steps: clock.steps,
        energy: engine.forces.total_energy(),
        segment_length: (
            lengths.iter().copied().fold(f64::INFINITY, f64::min),
            lengths.iter().copied().fold(0.0, f64::max),
        ),
        nodes: packed.pos.len(),
        clusters: packed.cluster_count(),
        events,
        heterotypic_share: heterotypic_share(packed),
    });
}

/// Mean distance of cell `c`'s nodes from its centroid (geometry must be current).
pub fn mean_radius(packed: &crate::physics::packed::Packed, c: usize) -> f64 {
    let ring = packed.topo.ring(c);
    let centre = packed.cells.centroid[c];
    ring.iter()
        .map(|&i| packed.pos[i as usize].distance(centre))
        .sum::<f64>()
        / ring.len() as f64
}
