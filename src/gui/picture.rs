//! What the UI shows of the simulation, read from its packed arrays
//! (positions, rings, segment tensions, velocities) plus stable ids for hit
//! tests, the clock and the event log: the canvas, the run controls, the
//! inspector's live numbers and the plots' event marks all draw from one
//! picture, made by the stepper while running (see `live`).

use crate::observe::events::{EventKind, TopologyEvent};
use crate::observe::measures::{cell_velocities, cluster_motion};
use crate::physics::params::Walls;
use crate::render::RenderOptions;
use crate::render::colour::{self, Rgb};
use crate::simulation::Simulation;
use glam::DVec2;
use std::sync::Arc;

/// One cell as drawn.
#[derive(Clone, Debug)]
pub struct CellPicture {
    /// Stable id.
    pub id: u32,
    /// Packed node indices, CCW.
    pub ring: Vec<u32>,
    /// Area centroid.
    pub centroid: DVec2,
    /// Area.
    pub area: f64,
    /// Perimeter.
    pub perimeter: f64,
    /// Polarity angle as set (by the scene or an edit).
    pub polarity: f64,
    /// Effective polarity angle (what the tension rule uses).
    pub phi: f64,
    /// The cluster (connected group of adhering cells) it belongs to.
    pub cluster: u32,
    /// Centroid velocity.
    pub velocity: DVec2,
    /// Fill colour (by kind when the scene names kinds).
    pub fill: Rgb,
}

/// A frame's worth of geometry.
#[derive(Clone, Debug, Default)]
pub struct Picture {
    /// Simulated time.
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
    /// Every topology event so far, oldest first (shared between pictures
    /// while no event is added).
    pub log: Arc<[TopologyEvent]>,
    /// Node positions by packed index.
    pub pos: Vec<DVec2>,
    /// Stable node id by packed index.
    pub node_ids: Vec<u32>,
    /// Node velocities by packed index.
    pub velocity: Vec<DVec2>,
    /// Cells in packed order.
    pub cells: Vec<CellPicture>,
    /// Segments as packed node index pairs.
    pub segments: Vec<[u32; 2]>,
    /// Segment tensions (may be empty before the first evaluation).
    pub gamma: Vec<f64>,
    /// Tension range of the colour map.
    pub range: (f64, f64),
    /// Cluster centres and angular velocities.
    pub clusters: Vec<(DVec2, f64)>,
    /// Walls, if any.
    pub walls: Option<Walls>,
    /// The topology events of the last [`EVENT_MARK_TIME`]: where (the
    /// mean of their nodes, or of their cells), what, and how long ago.
    pub events: Vec<(DVec2, EventKind, f64)>,
}

/// The colour topology events are marked with, on the canvas and in the
/// plots: green for an attachment, red for a detachment, violet for a
/// neighbour exchange.
pub fn event_colour(kind: EventKind) -> Rgb {
    match kind {
        EventKind::Attachment => [0, 160, 60],
        EventKind::Detachment => [220, 40, 40],
        EventKind::NeighbourExchange => [140, 60, 200],
    }
}

/// How long (simulated time) the canvas marks a topology event.
pub const EVENT_MARK_TIME: f64 = 1.0;

impl Picture {
    /// Reads the current state of `sim`.
    /// The geometry, tensions and cluster motion are those of the current
    /// positions (an evaluated copy), the velocities those of the last step.
    /// The event log is shared with `earlier` when it is the same log.
    pub fn of(sim: &Simulation, earlier: Option<&Picture>) -> Self {
        let view = sim.packed();
        let evaluated = sim.evaluated_state();
        let packed = &evaluated.packed;
        let node_ids: Vec<u32> = sim.node_ids().into_iter().map(|id| id.0).collect();
        let velocity = view.velocity.to_vec();
        let cell_vel = cell_velocities(packed, &velocity);
        let clusters = cluster_motion(packed, &velocity, &cell_vel)
            .into_iter()
            .map(|m| (m.centre, m.omega_fit))
            .collect();
        let fills = colour::cell_fills(packed);
        let cells: Vec<CellPicture> = (0..packed.topo.cell_count())
            .map(|c| {
                let ring = packed.topo.ring(c).to_vec();
                CellPicture {
                    id: view.cell_ids[c],
                    ring,
                    centroid: packed.cells.centroid[c],
                    area: packed.cells.area[c],
                    perimeter: packed.cells.perimeter[c],
                    polarity: packed.polarity[c],
                    phi: packed.phi[c],
                    cluster: packed.cluster_of[c],
                    velocity: cell_vel[c],
                    fill: fills[c],
                }
            })
            .collect();
        let now = sim.time();
        let log = sim.events().events();
        let recent = log.iter().rev();
        let recent: Vec<_> = recent.take_while(|e| now - e.t < EVENT_MARK_TIME).collect();
        let mut events = Vec::with_capacity(recent.len());
        if !recent.is_empty() {
            let index: std::collections::HashMap<u32, usize> =
                (0..).zip(&node_ids).map(|(i, &id)| (id, i)).collect();
            for e in recent {
                let at: Vec<DVec2> = e
                    .nodes
                    .iter()
                    .filter_map(|id| index.get(id).map(|&i| packed.pos[i]))
                    .collect();
                let at = if at.is_empty() {
                    let centroids = cells
                        .iter()
                        .filter(|c: &&CellPicture| e.cells.contains(&c.id));
                    let centroids: Vec<DVec2> = centroids.map(|c| c.centroid).collect();
                    centroids.iter().sum::<DVec2>() / centroids.len().max(1) as f64
                } else {
                    at.iter().sum::<DVec2>() / at.len() as f64
                };
                events.push((at, e.kind, now - e.t));
            }
        }
        Self {
            time: now,
            steps: sim.steps(),
            log: match earlier {
                Some(e) if e.log.len() == log.len() && e.log.last() == log.last() => e.log.clone(),
                _ => log.into(),
            },
            events,
            pos: packed.pos.clone(),
            node_ids,
            velocity,
            cells,
            segments: packed.topo.segments.clone(),
            gamma: packed.gamma.clone(),
            range: RenderOptions::default().tension_range_for(packed),
            clusters,
            walls: sim.scene().walls,
        }
    }

    /// Packed index of the node within `radius` (model units) of `p`, nearest first.
    pub fn node_near(&self, p: DVec2, radius: f64) -> Option<usize> {
        self.pos
            .iter()
            .enumerate()
            .map(|(i, q)| (i, q.distance(p)))
            .filter(|(_, d)| *d <= radius)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(i, _)| i)
    }

    /// The segment within `radius` of `p`, nearest first.
    pub fn segment_near(&self, p: DVec2, radius: f64) -> Option<[u32; 2]> {
        self.segments
            .iter()
            .map(|&[a, b]| {
                let d = crate::model::draw::distance_to_segment(
                    p,
                    self.pos[a as usize],
                    self.pos[b as usize],
                );
                ([a, b], d)
            })
            .filter(|(_, d)| *d <= radius)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(s, _)| s)
    }

    /// The cell containing `p`.
    pub fn cell_at(&self, p: DVec2) -> Option<&CellPicture> {
        self.cells.iter().find(|c| {
            let poly: Vec<DVec2> = c.ring.iter().map(|&i| self.pos[i as usize]).collect();
            crate::model::draw::point_in_polygon(p, &poly)
        })
    }
}
