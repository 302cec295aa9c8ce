//! Remeshing after each step (Fig. 1B): split segments longer than l_long at
//! their midpoint, collapse segments shorter than l_short to their midpoint,
//! repeated until no segment is out of bounds or only refused collapses remain
//! (docs/model.md lists the rules for the cases the paper leaves open).

use super::engine::{Engine, rebuild, sync_to_ecs};
use crate::model::components::{Position, Segment};
use crate::model::edit::{collapse_segment, split_segment};
use crate::model::resources::Remeshing;
use bevy_ecs::prelude::*;

/// Counts of remesh events since the simulation started.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RemeshStats {
    /// Segments split.
    pub splits: u64,
    /// Segments collapsed.
    pub collapses: u64,
    /// Collapses refused because they would break the topology.
    pub refused: u64,
    /// Steps after which some segment was still out of bounds.
    pub out_of_bounds_steps: u64,
    /// Steps whose remeshing edited the topology; each rebuilds the packed
    /// index and the solver's analysis, the expensive part of remeshing.
    pub edited_steps: u64,
}

/// Upper bound on split/collapse passes per step; one or two suffice in practice.
const MAX_PASSES: usize = 8;

/// The remesh system: a cheap scan of the packed lengths, and topology edits on
/// the ECS only when some segment is out of bounds. After each pass of edits
/// the packed index is rebuilt and scanned again, since a collapse changes the
/// lengths of its neighbours.
pub fn remesh(world: &mut World) {
    let bounds = *world.resource::<Remeshing>();
    let (mut long, mut short) = out_of_bounds(world.resource::<Engine>(), &bounds);
    if long.is_empty() && short.is_empty() {
        return;
    }
    sync_to_ecs(world);
    let mut stats = world
        .get_resource::<RemeshStats>()
        .copied()
        .unwrap_or_default();
    let mut still_out = true;
    let mut changed = false;
    for _ in 0..MAX_PASSES {
        let mut edited = false;
        for &seg in &long {
            split_segment(world, seg);
            stats.splits += 1;
            edited = true;
        }
        short.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        for &(_, seg) in &short {
            // An earlier collapse of this pass may have removed or lengthened it.
            if world.get::<Segment>(seg).is_none() || segment_length(world, seg) >= bounds.l_short {
                continue;
            }
            match collapse_segment(world, seg) {
                Ok(_) => {
                    stats.collapses += 1;
                    edited = true;
                }
                Err(_) => stats.refused += 1,
            }
        }
        if !edited {
            // Only refused collapses are left.
            break;
        }
        changed = true;
        rebuild(world);
        #[cfg(debug_assertions)]
        if let Err(e) = crate::model::invariants::check_topology(world) {
            panic!("remeshing broke the topology: {e}");
        }
        (long, short) = out_of_bounds(world.resource::<Engine>(), &bounds);
        if long.is_empty() && short.is_empty() {
            still_out = false;
            break;
        }
    }
    if still_out {
        stats.out_of_bounds_steps += 1;
    }
    if changed {
        stats.edited_steps += 1;
    }
    world.insert_resource(stats);
}

/// Segments longer than l_long, and those shorter than l_short with their
/// lengths, from the packed lengths.
fn out_of_bounds(engine: &Engine, bounds: &Remeshing) -> (Vec<Entity>, Vec<(f64, Entity)>) {
    let packed = &engine.packed;
    let mut long = Vec::new();
    let mut short = Vec::new();
    for (s, &[a, b]) in packed.topo.segments.iter().enumerate() {
        let l = packed.pos[a as usize].distance(packed.pos[b as usize]);
        if l > bounds.l_long {
            long.push(engine.segment_entities[s]);
        } else if l < bounds.l_short {
            short.push((l, engine.segment_entities[s]));
        }
    }
    (long, short)
}

fn segment_length(world: &World, seg: Entity) -> f64 {
    segment_length_of(world, world.get::<Segment>(seg).expect("existing segment"))
}

fn segment_length_of(world: &World, s: &Segment) -> f64 {
    let p = |e: Entity| world.get::<Position>(e).expect("segment node").0;
    p(s.nodes[0]).distance(p(s.nodes[1]))
}
