//! The topology check: one function that tests, debug builds and the
//! `cross-checks` feature call after every topology change.

use super::components::{Cell, NodeId, Position, Segment};
use crate::physics::geometry::polygon_area_centroid;
use bevy_ecs::prelude::*;
use std::collections::{HashMap, HashSet};

/// A violated topology invariant, with the ids involved.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("topology check failed: {0}")]
pub struct TopologyError(pub String);

/// Checks every topology invariant: every ring closed, at least 3 nodes, free of
/// repeated nodes and counter-clockwise; every segment used by one or two cells
/// and listed consistently in their rings; no two segments joining the same
/// nodes; no node outside every ring.
pub fn check_topology(world: &mut World) -> Result<(), TopologyError> {
    let fail = |msg: String| Err(TopologyError(msg));
    let mut node_ids: HashMap<Entity, u32> = HashMap::new();
    let mut positions = HashMap::new();
    for (e, id, p) in world.query::<(Entity, &NodeId, &Position)>().iter(world) {
        node_ids.insert(e, id.0);
        positions.insert(e, p.0);
    }
    let segments: HashMap<Entity, Segment> = world
        .query::<(Entity, &Segment)>()
        .iter(world)
        .map(|(e, s)| (e, *s))
        .collect();
    let node_name = |e: &Entity| {
        node_ids
            .get(e)
            .map_or_else(|| format!("{e:?} (not a node)"), |id| format!("node {id}"))
    };

    let mut uses: HashMap<Entity, Vec<(Entity, bool)>> = HashMap::new();
    let mut used_nodes: HashSet<Entity> = HashSet::new();
    for (cell_entity, cell) in world.query::<(Entity, &Cell)>().iter(world) {
        let id = cell.id;
        let n = cell.nodes.len();
        if n < 3 || cell.segments.len() != n {
            return fail(format!(
                "cell {id} has {n} nodes and {} segments",
                cell.segments.len()
            ));
        }
        let distinct: HashSet<_> = cell.nodes.iter().collect();
        if distinct.len() != n {
            return fail(format!("cell {id} visits a node twice"));
        }
        for (k, seg_entity) in cell.segments.iter().enumerate() {
            let (a, b) = (cell.nodes[k], cell.nodes[(k + 1) % n]);
            let Some(seg) = segments.get(seg_entity) else {
                return fail(format!(
                    "cell {id} refers to a missing segment at ring position {k}"
                ));
            };
            let forward = seg.nodes == [a, b];
            if !forward && seg.nodes != [b, a] {
                return fail(format!(
                    "cell {id}: segment at ring position {k} does not join {} and {}",
                    node_name(&a),
                    node_name(&b)
                ));
            }
            let side = if forward { 0 } else { 1 };
            if seg.cells[side] != Some(cell_entity) {
                return fail(format!(
                    "cell {id}: segment {}-{} does not list the cell on its {} side",
                    node_name(&seg.nodes[0]),
                    node_name(&seg.nodes[1]),
                    if forward { "forward" } else { "backward" }
                ));
            }
            uses.entry(*seg_entity)
                .or_default()
                .push((cell_entity, forward));
        }
        let mut points = Vec::with_capacity(n);
        for e in &cell.nodes {
            let Some(p) = positions.get(e) else {
                return fail(format!("cell {id} refers to {}", node_name(e)));
            };
            points.push(*p);
            used_nodes.insert(*e);
        }
        let (area, _) = polygon_area_centroid(points.iter().copied());
        if area.is_nan() || area <= 0.0 {
            return fail(format!(
                "cell {id} is not counter-clockwise (signed area {area:e})"
            ));
        }
    }
    let mut pairs = HashSet::new();
    for (e, seg) in &segments {
        let list = uses.get(e).map_or(&[][..], |v| v.as_slice());
        let expected = seg.cells.iter().flatten().count();
        if list.is_empty() || list.len() != expected || seg.cells[0].is_none() {
            return fail(format!(
                "segment {}-{} is used by {} ring(s) but lists {expected} cell(s)",
                node_name(&seg.nodes[0]),
                node_name(&seg.nodes[1]),
                list.len()
            ));
        }
        let key = if seg.nodes[0] < seg.nodes[1] {
            (seg.nodes[0], seg.nodes[1])
        } else {
            (seg.nodes[1], seg.nodes[0])
        };
        if !pairs.insert(key) {
            return fail(format!(
                "two segments join {} and {}",
                node_name(&seg.nodes[0]),
                node_name(&seg.nodes[1])
            ));
        }
    }
    if let Some(orphan) = node_ids.keys().find(|e| !used_nodes.contains(e)) {
        return fail(format!("{} belongs to no cell", node_name(orphan)));
    }
    Ok(())
}
