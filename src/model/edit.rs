//! Topology edits on the ECS: building a network from rings, splitting a segment
//! and collapsing one. Remeshing and the editor both use these; each leaves the
//! topology valid (see `invariants::check_topology`) or refuses with a reason.

use super::components::{
    Cell, Kind, Mechanics, NodeId, Polarity, Position, Segment, Tension, Velocity,
};
use super::resources::IdCounter;
use crate::physics::params::{CellParams, TensionRule};
use bevy_ecs::prelude::*;
use glam::DVec2;
use std::collections::HashMap;

/// A cell to spawn: its stable id, CCW ring of node indices and per-cell data.
#[derive(Clone, Debug, PartialEq)]
pub struct CellSpawn {
    /// Stable cell id.
    pub id: u32,
    /// Indices into the node list, counter-clockwise.
    pub ring: Vec<usize>,
    /// Resolved coefficients.
    pub params: CellParams,
    /// Tension rule.
    pub tension: TensionRule,
    /// Polarity angle.
    pub polarity: f64,
    /// Kind index (0 = the unnamed kind).
    pub kind: u16,
}

/// Spawns nodes (stable id, position) and cells; segments follow from
/// consecutive node pairs, one entity per pair, shared by the two cells that
/// traverse it in opposite directions. Returns the cell entities in order.
pub fn spawn_network(
    world: &mut World,
    nodes: &[(u32, DVec2)],
    cells: &[CellSpawn],
) -> Vec<Entity> {
    let node_entities: Vec<Entity> = nodes
        .iter()
        .map(|&(id, p)| {
            world
                .spawn((NodeId(id), Position(p), Velocity::default()))
                .id()
        })
        .collect();
    let mut by_pair: HashMap<(usize, usize), Entity> = HashMap::new();
    let mut cell_entities = Vec::with_capacity(cells.len());
    for spec in cells {
        let cell_entity = world
            .spawn((
                Mechanics(spec.params),
                Tension(spec.tension),
                Polarity(spec.polarity),
                Kind(spec.kind),
            ))
            .id();
        let n = spec.ring.len();
        let mut ring_segments = Vec::with_capacity(n);
        for k in 0..n {
            let (a, b) = (spec.ring[k], spec.ring[(k + 1) % n]);
            let key = (a.min(b), a.max(b));
            let seg = match by_pair.get(&key) {
                Some(&seg) => {
                    let mut s = world.get_mut::<Segment>(seg).expect("segment just spawned");
                    s.cells[1] = Some(cell_entity);
                    seg
                }
                None => {
                    let seg = world
                        .spawn(Segment {
                            nodes: [node_entities[a], node_entities[b]],
                            cells: [Some(cell_entity), None],
                        })
                        .id();
                    by_pair.insert(key, seg);
                    seg
                }
            };
            ring_segments.push(seg);
        }
        world.entity_mut(cell_entity).insert(Cell {
            id: spec.id,
            nodes: spec.ring.iter().map(|&i| node_entities[i]).collect(),
            segments: ring_segments,
        });
        cell_entities.push(cell_entity);
    }
    let next_node = nodes.iter().map(|n| n.0 + 1).max().unwrap_or(0);
    let next_cell = cells.iter().map(|c| c.id + 1).max().unwrap_or(0);
    let mut ids = world.get_resource_or_insert_with(IdCounter::default);
    ids.next_node = ids.next_node.max(next_node);
    ids.next_cell = ids.next_cell.max(next_cell);
    cell_entities
}

/// Splits a segment at its midpoint; the new node belongs to every cell of the
/// segment (both, if it is shared). Returns the new node.
pub fn split_segment(world: &mut World, seg_entity: Entity) -> Entity {
    let seg = *world
        .get::<Segment>(seg_entity)
        .expect("split of a missing segment");
    let [a, b] = seg.nodes;
    let pa = world.get::<Position>(a).expect("segment node").0;
    let pb = world.get::<Position>(b).expect("segment node").0;
    let va = world.get::<Velocity>(a).map_or(DVec2::ZERO, |v| v.0);
    let vb = world.get::<Velocity>(b).map_or(DVec2::ZERO, |v| v.0);
    let id = {
        let mut ids = world.get_resource_or_insert_with(IdCounter::default);
        ids.next_node += 1;
        ids.next_node - 1
    };
    let m = world
        .spawn((
            NodeId(id),
            Position(0.5 * (pa + pb)),
            Velocity(0.5 * (va + vb)),
        ))
        .id();
    let first = world
        .spawn(Segment {
            nodes: [a, m],
            cells: seg.cells,
        })
        .id();
    let second = world
        .spawn(Segment {
            nodes: [m, b],
            cells: seg.cells,
        })
        .id();
    for (side, cell) in seg.cells.iter().enumerate() {
        let Some(cell) = cell else { continue };
        let mut cell = world.get_mut::<Cell>(*cell).expect("segment's cell");
        let k = cell
            .segments
            .iter()
            .position(|&s| s == seg_entity)
            .expect("cell lists its segment");
        // Forward side walks a -> m -> b, the backward side b -> m -> a.
        let (here, next) = if side == 0 {
            (first, second)
        } else {
            (second, first)
        };
        cell.segments[k] = here;
        cell.segments.insert(k + 1, next);
        cell.nodes.insert(k + 1, m);
    }
    world.despawn(seg_entity);
    m
}

/// Why a collapse was refused; the segment is left as it is.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum CollapseRefusal {
    /// A cell of the segment has only three nodes left.
    #[error("a cell of the segment has only 3 nodes")]
    CellTooSmall,
    /// The two end nodes are both on a cell that does not contain the segment,
    /// which would make that ring visit a node twice.
    #[error("both end nodes lie on another cell, which would pinch it")]
    PinchesCell,
    /// A third node is joined to both end nodes: merging would duplicate a segment.
    #[error("a neighbour is joined to both end nodes (merging would duplicate a segment)")]
    DuplicatesSegment,
}

/// Replaces a segment by one node at its midpoint (the first end node is kept,
/// the second removed). Refuses, leaving everything untouched, when the result
/// would break the topology: see [`CollapseRefusal`].
///
/// Two junctions may merge: the cells that met at either end then meet at one
/// node (the first half of a T1 transition).
pub fn collapse_segment(world: &mut World, seg_entity: Entity) -> Result<Entity, CollapseRefusal> {
    let site = CollapseSite::scan(world, seg_entity);
    collapse_segment_at(world, seg_entity, &site)
}

/// The entities a collapse of segment (a, b) reads and edits besides the
/// segment itself: the cells whose ring holds b, and the other segments at a
/// or at b.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CollapseSite {
    /// Cells whose ring holds the second end node.
    pub cells_of_b: Vec<Entity>,
    /// Segments, other than the collapsed one, with an end at either end node.
    pub segments_at_ends: Vec<Entity>,
}

impl CollapseSite {
    /// The site of `seg_entity`, found by scanning every cell and segment.
    pub fn scan(world: &mut World, seg_entity: Entity) -> Self {
        let [a, b] = world
            .get::<Segment>(seg_entity)
            .expect("collapse of a missing segment")
            .nodes;
        let cells_of_b = world
            .query::<(Entity, &Cell)>()
            .iter(world)
            .filter(|(_, cell)| cell.nodes.contains(&b))
            .map(|(e, _)| e)
            .collect();
        let segments_at_ends = world
            .query::<(Entity, &Segment)>()
            .iter(world)
            .filter(|&(e, s)| e != seg_entity && (s.nodes.contains(&a) || s.nodes.contains(&b)))
            .map(|(e, _)| e)
            .collect();
        Self {
            cells_of_b,
            segments_at_ends,
        }
    }
}

/// [`collapse_segment`] with its site known (remeshing finds it in the packed
/// topology instead of scanning the world for every collapse).
pub fn collapse_segment_at(
    world: &mut World,
    seg_entity: Entity,
    site: &CollapseSite,
) -> Result<Entity, CollapseRefusal> {
    let seg = *world
        .get::<Segment>(seg_entity)
        .expect("collapse of a missing segment");
    let [a, b] = seg.nodes;
    let seg_cells: Vec<Entity> = seg.cells.iter().flatten().copied().collect();
    for &e in &site.cells_of_b {
        let cell = world.get::<Cell>(e).expect("cell of the site");
        if seg_cells.contains(&e) {
            if cell.nodes.len() <= 3 {
                return Err(CollapseRefusal::CellTooSmall);
            }
        } else if cell.nodes.contains(&a) {
            return Err(CollapseRefusal::PinchesCell);
        }
    }
    let mut neighbours_a = Vec::new();
    let mut segments_of_b = Vec::new();
    for &e in &site.segments_at_ends {
        let s = world.get::<Segment>(e).expect("segment of the site");
        let other = |n: Entity| {
            if s.nodes[0] == n {
                s.nodes[1]
            } else {
                s.nodes[0]
            }
        };
        if s.nodes.contains(&a) {
            neighbours_a.push(other(a));
        }
        if s.nodes.contains(&b) {
            segments_of_b.push((e, other(b)));
        }
    }
    if segments_of_b
        .iter()
        .any(|(_, other)| neighbours_a.contains(other))
    {
        return Err(CollapseRefusal::DuplicatesSegment);
    }

    let pa = world.get::<Position>(a).expect("segment node").0;
    let pb = world.get::<Position>(b).expect("segment node").0;
    let vb = world.get::<Velocity>(b).map_or(DVec2::ZERO, |v| v.0);
    world.get_mut::<Position>(a).expect("segment node").0 = 0.5 * (pa + pb);
    if let Some(mut va) = world.get_mut::<Velocity>(a) {
        va.0 = 0.5 * (va.0 + vb);
    }
    for &cell_entity in &site.cells_of_b {
        let mut cell = world.get_mut::<Cell>(cell_entity).expect("cell of node");
        if let Some(k) = cell.segments.iter().position(|&s| s == seg_entity) {
            // segments[k] joins nodes[k] to nodes[k + 1]; one of them is b.
            let n = cell.nodes.len();
            cell.segments.remove(k);
            if cell.nodes[k] == b {
                cell.nodes.remove(k);
            } else {
                cell.nodes.remove((k + 1) % n);
                if k + 1 == n {
                    // b was the ring's first node: a (now last) must lead again.
                    cell.nodes.rotate_right(1);
                }
            }
        } else {
            for n in cell.nodes.iter_mut().filter(|n| **n == b) {
                *n = a;
            }
        }
    }
    for (e, _) in segments_of_b {
        let mut s = world.get_mut::<Segment>(e).expect("segment of b");
        for n in s.nodes.iter_mut().filter(|n| **n == b) {
            *n = a;
        }
    }
    world.despawn(seg_entity);
    world.despawn(b);
    Ok(a)
}
