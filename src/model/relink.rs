//! Giving some cells new rings of nodes and relinking the segments to match:
//! the one ECS edit behind attachment, detachment and neighbour exchange.
//!
//! A segment between two nodes that some new ring joins keeps its entity
//! (cells outside the edit keep their side of it); a joined pair of nodes
//! without a segment gets a new one; a segment no new ring uses is removed,
//! or kept as a free segment of the cell outside the edit that still uses it.
//! Nodes of the old rings that no ring holds any more are removed.

use super::components::{Cell, Segment};
use bevy_ecs::entity::EntityHashSet;
use bevy_ecs::prelude::*;
use std::collections::HashMap;

/// Why new rings were refused; the world is left untouched.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum RelinkRefusal {
    /// A ring has fewer than three nodes or visits a node twice.
    #[error("cell {0}: a ring needs at least 3 distinct nodes")]
    BadRing(u32),
    /// Two rings traverse a segment in the same direction (one of them
    /// would not be counter-clockwise next to the other).
    #[error("two cells would traverse one segment in the same direction")]
    SameSide,
}

type Key = (Entity, Entity);

fn key(a: Entity, b: Entity) -> Key {
    if a < b { (a, b) } else { (b, a) }
}

/// Gives each `(cell, ring)` its new counter-clockwise ring of node
/// entities and relinks the segments (see the module documentation). The
/// nodes must exist; the caller keeps the rings counter-clockwise and
/// non-crossing.
pub fn relink_rings(
    world: &mut World,
    rings: &[(Entity, Vec<Entity>)],
) -> Result<(), RelinkRefusal> {
    let edited: EntityHashSet = rings.iter().map(|(c, _)| *c).collect();
    let mut old_segments: Vec<Entity> = Vec::new();
    let mut old_nodes: Vec<Entity> = Vec::new();
    for (cell, ring) in rings {
        let c = world.get::<Cell>(*cell).expect("relinked cell exists");
        let distinct: EntityHashSet = ring.iter().copied().collect();
        if ring.len() < 3 || distinct.len() != ring.len() {
            return Err(RelinkRefusal::BadRing(c.id));
        }
        old_segments.extend(&c.segments);
        old_nodes.extend(&c.nodes);
    }
    old_segments.sort_unstable();
    old_segments.dedup();
    // Every segment of the new rings by its nodes: an old one (its entity,
    // with the sides held by cells outside the edit) or a new one.
    // In a fixed order (old ones first, then new ones as the rings meet
    // them), so that reruns spawn and remove the same entities.
    let mut segments: Vec<(Option<Entity>, Segment)> = Vec::with_capacity(old_segments.len() + 8);
    let mut index: HashMap<Key, usize> = HashMap::with_capacity(old_segments.len() + 8);
    for &e in &old_segments {
        let mut s = *world.get::<Segment>(e).expect("ring segment exists");
        for side in &mut s.cells {
            if side.is_some_and(|c| edited.contains(&c)) {
                *side = None;
            }
        }
        index.insert(key(s.nodes[0], s.nodes[1]), segments.len());
        segments.push((Some(e), s));
    }
    let mut ring_keys: Vec<Vec<Key>> = Vec::with_capacity(rings.len());
    for (cell, ring) in rings {
        let mut keys = Vec::with_capacity(ring.len());
        for k in 0..ring.len() {
            let (a, b) = (ring[k], ring[(k + 1) % ring.len()]);
            let i = *index.entry(key(a, b)).or_insert_with(|| {
                segments.push((
                    None,
                    Segment {
                        nodes: [a, b],
                        cells: [None, None],
                    },
                ));
                segments.len() - 1
            });
            let seg = &mut segments[i].1;
            let side = usize::from(seg.nodes != [a, b]);
            if seg.cells[side].is_some() {
                return Err(RelinkRefusal::SameSide);
            }
            seg.cells[side] = Some(*cell);
            keys.push(key(a, b));
        }
        ring_keys.push(keys);
    }

    // Nothing is refused from here on.
    let mut entity_of: HashMap<Key, Entity> = HashMap::with_capacity(segments.len());
    for (e, mut s) in segments {
        let kk = key(s.nodes[0], s.nodes[1]);
        if s.cells[0].is_none() {
            s.cells.swap(0, 1);
            s.nodes.swap(0, 1);
        }
        match (e, s.cells[0].is_some()) {
            (Some(e), true) => {
                *world.get_mut::<Segment>(e).expect("ring segment exists") = s;
                entity_of.insert(kk, e);
            }
            (Some(e), false) => {
                world.despawn(e);
            }
            (None, _) => {
                entity_of.insert(kk, world.spawn(s).id());
            }
        }
    }
    let mut kept: EntityHashSet = EntityHashSet::default();
    for ((cell, ring), keys) in rings.iter().zip(ring_keys) {
        kept.extend(ring.iter().copied());
        let mut c = world.get_mut::<Cell>(*cell).expect("relinked cell exists");
        c.nodes.clone_from(ring);
        c.segments = keys.iter().map(|k| entity_of[k]).collect();
    }
    old_nodes.retain(|n| !kept.contains(n));
    if !old_nodes.is_empty() {
        // A node may stay on a cell outside the edit that touches it there.
        let elsewhere: EntityHashSet = world
            .query::<(Entity, &Cell)>()
            .iter(world)
            .filter(|(e, _)| !edited.contains(e))
            .flat_map(|(_, c)| c.nodes.iter().copied())
            .filter(|n| old_nodes.contains(n))
            .collect();
        old_nodes.sort_unstable();
        old_nodes.dedup();
        for n in old_nodes.into_iter().filter(|n| !elsewhere.contains(n)) {
            world.despawn(n);
        }
    }
    Ok(())
}
