//! Remeshing after each step (Fig. 1B): split segments longer than l_long at
//! their midpoint, collapse segments shorter than l_short to their midpoint,
//! repeated until no segment is out of bounds or only refused collapses remain
//! (docs/model.md lists the rules for the cases the paper leaves open).

use super::engine::{Engine, FailedStep, MoveBound, sync_nodes_to_ecs};
use super::patch::{PackedEdits, Patched, patch};
use crate::model::components::{PackedCell, PackedIndex, Segment};
use crate::model::edit::{CollapseSite, collapse_segment_at, split_segment};
use crate::model::resources::Remeshing;
use crate::physics::mesh::{NO_CELL, node_flags};
use crate::physics::params::Remesh;
use crate::physics::rearrange::{self, merge_reverts};
use crate::solver::failure::{FailureSite, StepFailure};
use bevy_ecs::entity::EntityHashSet;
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
    /// Steps whose remeshing edited the topology; each patches the packed
    /// state and re-analyses the solver, the expensive part of remeshing.
    pub edited_steps: u64,
}

/// Upper bound on split/collapse passes per step; one or two suffice in practice.
const MAX_PASSES: usize = 8;

/// Below this many nodes a mesh may grow by half in one step (a coarse cell
/// resolving a stretch) without counting towards running away.
const RUNAWAY_MIN_NODES: usize = 64;

/// The remesh system: a cheap scan of the packed lengths, and topology edits on
/// the ECS only when some segment is out of bounds. After each pass of edits
/// the packed state is patched (`patch`) and scanned again, since a collapse
/// changes the lengths of its neighbours. A collapse at a node that an earlier edit of the
/// same pass moved or re-linked waits for the next pass: the cells and
/// segments around a collapse come from the packed topology of the pass, which
/// is still true everywhere else.
pub fn remesh(world: &mut World, mut near: Local<NearBounds>) {
    let bounds = world.resource::<Remeshing>().0;
    let (mut long, mut short) = scan(world, &mut near, &bounds);
    if long.is_empty() && short.is_empty() {
        return;
    }
    let mut stats = world
        .get_resource::<RemeshStats>()
        .copied()
        .unwrap_or_default();
    let edits_before = stats.splits + stats.collapses;
    let nodes_before = world.resource::<Engine>().packed.pos.len();
    let splits_before = stats.splits;
    let mut still_out = true;
    let mut changed = false;
    let exchanging = world
        .resource::<Engine>()
        .packed
        .contact
        .is_some_and(|c| c.exchanges());
    for _ in 0..MAX_PASSES {
        let splits = (stats.splits + long.len() as u64 - splits_before) as usize;
        if let Some(&first) = long.first()
            && watch_growth(world, nodes_before, splits, first)
        {
            break;
        }
        let check_merges = exchanging && {
            let topo = &world.resource::<Engine>().packed.topo;
            short.iter().any(|&(_, s)| topo.is_shared(s as usize))
        };
        if check_merges && changed {
            // The tensions are this step's evaluation's until the first patch.
            world.resource_mut::<Engine>().packed.update_tensions();
        }
        let engine = world.resource::<Engine>();
        let topo = &engine.packed.topo;
        if check_merges {
            // Junctions whose merge neighbour exchange would take straight
            // back keep their short segment, down to half of l_short: a
            // segment the forces shrink further merges all the same (kept,
            // it would shrink to nothing and stall the step).
            let inc = rearrange::Incidence::new(topo);
            let before = short.len();
            let guard = 0.5 * bounds.l_short;
            short.retain(|&(l, s)| {
                !(l > guard && topo.is_shared(s as usize) && merge_reverts(&engine.packed, &inc, s))
            });
            stats.refused += (before - short.len()) as u64;
        }
        let short_ends: Vec<u32> = short
            .iter()
            .flat_map(|&(_, s)| topo.segments[s as usize])
            .collect();
        let long_ends = long.iter().flat_map(|&s| topo.segments[s as usize]);
        // The edits read the positions and velocities of the ends only.
        let ends: Vec<u32> = short_ends.iter().copied().chain(long_ends).collect();
        // Only collapses need the incidence (built before this pass's splits).
        let around = (!short.is_empty()).then(|| Incidence::at(engine, &short_ends));
        let long_segments: Vec<Entity> = long
            .iter()
            .map(|&s| engine.segment_entities[s as usize])
            .collect();
        let mut short_segments: Vec<(f64, Entity)> = short
            .iter()
            .map(|&(l, s)| (l, engine.segment_entities[s as usize]))
            .collect();
        sync_nodes_to_ecs(world, &ends);
        let packed_cell =
            |world: &World, c: Entity| world.get::<PackedCell>(c).expect("packed cell").0;
        let mut edits = PackedEdits::default();
        let mut touched = EntityHashSet::default();
        for &seg in &long_segments {
            let segment = *world.get::<Segment>(seg).expect("scanned segment");
            touched.extend(segment.nodes);
            let cells = segment.cells.into_iter().flatten();
            edits.cells.extend(cells.map(|c| packed_cell(world, c)));
            edits.added.push(split_segment(world, seg));
            stats.splits += 1;
        }
        short_segments.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        for &(_, seg) in &short_segments {
            // Edits remove or re-link only segments at the nodes they touch, so
            // a segment with untouched ends still exists, with its scanned
            // length and its packed site; the others wait for the next pass.
            let [a, b] = world.get::<Segment>(seg).expect("untouched or kept").nodes;
            if touched.contains(&a) || touched.contains(&b) {
                continue;
            }
            let packed_index = |n: Entity| world.get::<PackedIndex>(n).expect("packed node").0;
            let (pa, pb) = (packed_index(a), packed_index(b));
            let around = around.as_ref().expect("built for the short segments");
            let site = around.site(pa, pb, seg);
            let sides = match world.get::<Segment>(seg).expect("kept").cells {
                [Some(c0), Some(c1)] => Some((packed_cell(world, c0), packed_cell(world, c1))),
                _ => None,
            };
            match collapse_segment_at(world, seg, &site) {
                Ok(_) => {
                    edits.unlinked.extend(sides);
                    touched.extend([a, b]);
                    let cells = site.cells_of_b.iter();
                    edits.cells.extend(cells.map(|&c| packed_cell(world, c)));
                    edits.collapsed.push((pb, pa));
                    stats.collapses += 1;
                }
                Err(_) => stats.refused += 1,
            }
        }
        if edits.is_empty() {
            // Only refused collapses are left.
            break;
        }
        changed = true;
        let patched = patch(world, edits);
        near.follow(world.resource::<Engine>(), &patched);
        #[cfg(any(debug_assertions, feature = "cross-checks"))]
        if let Err(e) = crate::model::invariants::check_topology(world) {
            panic!("remeshing broke the topology: {e}");
        }
        (long, short) = scan(world, &mut near, &bounds);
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
        let edits = stats.splits + stats.collapses - edits_before;
        watch_churn(world, edits);
    }
    world.insert_resource(stats);
}

/// Steps in a row with edits after which remeshing is judged to churn.
/// Steps in a row whose remeshing grows the mesh by more than half that
/// count as running away. Resolving a coarse drawing or shorter remesh
/// lengths set live grows it in one or two steps, then stops.
const RUNAWAY_STEPS: u64 = 3;

/// Growth within one step that counts as running away at once: more than
/// this many times the mesh (or [`RUNAWAY_MIN_NODES`]) in new nodes, in a
/// step that moved some node further than l_long. Positions thrown far in
/// one step (a huge force) would otherwise be split into millions of nodes
/// before any later step could notice.
const RUNAWAY_AT_ONCE: usize = 16;

/// Mesh growth through consecutive steps (see [`watch_growth`]).
#[derive(Resource, Clone, Copy, Debug, Default)]
struct GrowthWatch {
    /// The last step that grew the mesh by more than half.
    last_step: u64,
    /// How many steps in a row up to it did.
    streak: u64,
}

/// Watches this step's splits (`splits` so far, about to be made, for a mesh
/// of `nodes` nodes at the step's start; `long_segment` one of them): a mesh
/// growing by more than [`RUNAWAY_AT_ONCE`] times itself in a step that threw
/// nodes further than l_long, or by
/// more than half in [`RUNAWAY_STEPS`] steps in a row, has
/// diverging positions (segments stretched far beyond l_long); the step
/// fails before its remeshing splits them, which would otherwise go on
/// without bound and slow every later step. Returns whether it failed.
fn watch_growth(world: &mut World, nodes: usize, splits: usize, long_segment: u32) -> bool {
    let base = nodes.max(RUNAWAY_MIN_NODES);
    if 2 * splits <= base {
        return false;
    }
    // Growth at once counts only if this step threw nodes further than
    // l_long (a coarse drawing or l_long shortened live grows the mesh as
    // much, but with the nodes where they were).
    let at_once = splits > RUNAWAY_AT_ONCE * base && {
        let engine = world.resource::<Engine>();
        let fastest = engine
            .velocity
            .iter()
            .map(|v| v.length())
            .fold(0.0, f64::max);
        fastest * engine.clock.dt > world.resource::<Remeshing>().0.l_long
    };
    let step = world.resource::<Engine>().clock.steps;
    let mut watch = *world.get_resource_or_insert_with(GrowthWatch::default);
    if watch.last_step == step {
        // Counted already in an earlier pass of this step.
    } else if watch.streak > 0 && step == watch.last_step + 1 {
        watch.streak += 1;
    } else {
        watch.streak = 1;
    }
    watch.last_step = step;
    world.insert_resource(watch);
    if watch.streak < RUNAWAY_STEPS && !at_once {
        return false;
    }
    let engine = world.resource::<Engine>();
    let failure = StepFailure::RunawayRemeshing { nodes, splits };
    let clock = engine.clock;
    let cell = engine.packed.topo.segment_cells[long_segment as usize]
        .into_iter()
        .find(|&c| c != NO_CELL)
        .unwrap_or(0);
    // The step was taken and its remeshing refused: the state is at the
    // start of the next step, which the error names (as every step error
    // names the step the state is at the start of).
    world.resource_mut::<Engine>().failure = Some(FailedStep {
        failed: (failure, FailureSite::cell(cell as usize)),
        step: clock.steps,
        t: clock.t,
        dt: clock.dt,
    });
    true
}

const CHURN_STEPS: u64 = 50;

/// Edits per step, as a share of the segments, that make such a run of steps churn.
const CHURN_SHARE: f64 = 0.25;

/// Remeshing in every step at a large share of the segments. Nodes that
/// oscillate from step to step (a time step above the stability limit) are
/// split and collapsed again and again: the new nodes hide the velocity
/// reversal the divergence checks look for, and the run would go on to a wrong
/// answer that looks settled. Healthy runs edit a few segments now and then
/// (the 1000-cell tissue: 0.03 % of its segments in the steps that edit).
#[derive(Resource, Clone, Copy, Debug, Default)]
struct ChurnWatch {
    /// The last step that edited, the number of steps in a row up to it that
    /// did, their edits and the segments they were made on.
    last_step: u64,
    streak: u64,
    edits: u64,
    segments: u64,
}

/// Counts `edits` of the step just taken towards [`ChurnWatch`] and fails the
/// step when remeshing churns.
fn watch_churn(world: &mut World, edits: u64) {
    let step = world.resource::<Engine>().clock.steps;
    let segments = world.resource::<Engine>().packed.topo.segments.len() as u64;
    let mut watch = *world.get_resource_or_insert_with(ChurnWatch::default);
    if watch.streak > 0 && step == watch.last_step + 1 {
        watch.streak += 1;
        watch.edits += edits;
        watch.segments += segments;
    } else {
        watch = ChurnWatch {
            last_step: step,
            streak: 1,
            edits,
            segments,
        };
    }
    watch.last_step = step;
    world.insert_resource(watch);
    if watch.streak < CHURN_STEPS || (watch.edits as f64) < CHURN_SHARE * watch.segments as f64 {
        return;
    }
    let clock = world.resource::<Engine>().clock;
    let failure = StepFailure::RemeshChurn {
        steps: watch.streak,
        share: watch.edits as f64 / watch.segments as f64,
    };
    // The step itself was accepted; the run stops after it, and the error
    // names the next step, the one the state is at the start of.
    world.resource_mut::<Engine>().failure = Some(FailedStep {
        failed: (failure, FailureSite::default()),
        step: clock.steps,
        t: clock.t,
        dt: clock.dt,
    });
}

/// The cells and segments at some nodes of the packed topology.
struct Incidence {
    /// (node, cell) and (node, segment) pairs, sorted by node.
    cells: Vec<(u32, Entity)>,
    segments: Vec<(u32, Entity)>,
}

impl Incidence {
    /// The cells and segments at `nodes` (packed indices), in packed order;
    /// none elsewhere. Every cell at a node has two segments there, so the
    /// segments alone give both.
    fn at(engine: &Engine, nodes: &[u32]) -> Self {
        let topo = &engine.packed.topo;
        let wanted = node_flags(topo.node_count, nodes);
        let (mut cells, mut segments) = (Vec::new(), Vec::new());
        for (n, s) in topo.segments_at(&wanted) {
            segments.push((n, engine.segment_entities[s as usize]));
            let sides = topo.segment_cells[s as usize].into_iter();
            cells.extend(sides.filter(|&c| c != NO_CELL).map(|c| (n, c)));
        }
        cells.sort_unstable();
        cells.dedup();
        segments.sort_by_key(|&(n, _)| n);
        let cell_entity = |(n, c): (u32, u32)| (n, engine.cell_entities[c as usize]);
        Self {
            cells: cells.into_iter().map(cell_entity).collect(),
            segments,
        }
    }

    /// The items of `pairs` at `node`.
    fn list(pairs: &[(u32, Entity)], node: u32) -> impl Iterator<Item = Entity> + '_ {
        let from = pairs.partition_point(|p| p.0 < node);
        let to = pairs.partition_point(|p| p.0 <= node);
        pairs[from..to].iter().map(|p| p.1)
    }

    /// The site of a collapse of segment `seg` from packed node `a` to `b`.
    fn site(&self, a: u32, b: u32, seg: Entity) -> CollapseSite {
        CollapseSite {
            cells_of_b: Self::list(&self.cells, b).collect(),
            segments_at_ends: Self::list(&self.segments, a)
                .chain(Self::list(&self.segments, b))
                .filter(|&e| e != seg)
                .collect(),
        }
    }
}

/// What the last full out-of-bounds scan leaves for the steps after it: when
/// it ran (by the engine's [`MoveBound`]) and the
/// segments then within `NEAR` of a bound. A segment's length changes by at
/// most twice the largest node displacement since, so until that reaches the
/// margin only those segments can be out of bounds, and checking them gives
/// what a full scan would.
#[derive(Clone, Debug, Default)]
pub struct NearBounds {
    /// The topology generation, bounds, node and segment counts the scan
    /// (or the patches it followed) was for.
    generation: u64,
    bounds: Option<Remesh>,
    nodes: usize,
    segments: usize,
    mark: MoveBound,
    /// The margin and the segments within it, ascending.
    margin: f64,
    near: Vec<u32>,
}

impl NearBounds {
    /// Follows a patch of the topology that the last full scan saw: the
    /// near segments are renumbered as the patch moved them, and those it
    /// measured again (new, or at moved nodes) are added, so the next scans
    /// need not be full ones.
    fn follow(&mut self, engine: &Engine, patched: &Patched) {
        let up_to_date = self.generation + 1 == engine.topology_generation
            && self.nodes != 0
            && patched.segments.before == self.segments;
        if !up_to_date {
            return;
        }
        patched.segments.renumber(&mut self.near);
        let mut measured = patched.measured.clone();
        measured.sort_unstable();
        self.near = merge_sorted(&self.near, &measured);
        (self.generation, self.nodes, self.segments) = (
            engine.topology_generation,
            engine.packed.pos.len(),
            engine.packed.topo.segments.len(),
        );
    }
}

/// The union of two ascending lists, ascending and without repeats.
fn merge_sorted(a: &[u32], b: &[u32]) -> Vec<u32> {
    let mut out = Vec::with_capacity(a.len() + b.len());
    let (mut i, mut j) = (0, 0);
    while i < a.len() || j < b.len() {
        let next = match (a.get(i), b.get(j)) {
            (Some(&x), Some(&y)) if x <= y => {
                i += 1;
                j += usize::from(x == y);
                x
            }
            (_, Some(&y)) => {
                j += 1;
                y
            }
            (Some(&x), None) => {
                i += 1;
                x
            }
            (None, None) => unreachable!("the loop ends first"),
        };
        if out.last() != Some(&next) {
            out.push(next);
        }
    }
    out
}

/// The margin of [`NearBounds`] as a share of l_short: nodes move about 1e-5
/// per step in the paper's scenes, so a full scan comes every few hundred
/// steps, and the near segments are a few percent of all.
const NEAR: f64 = 0.25;

/// The out-of-bounds segments (see [`out_of_bounds`]), from a full scan (which
/// renews `near`) only when the nodes may have moved a segment across a bound
/// that was not near it.
fn scan(world: &World, near: &mut NearBounds, bounds: &Remesh) -> (Vec<u32>, Vec<(f64, u32)>) {
    let engine = world.resource::<Engine>();
    let pos = &engine.packed.pos;
    let same_mesh = near.generation == engine.topology_generation
        && near.bounds == Some(*bounds)
        && near.nodes == pos.len();
    let moved = match same_mesh {
        true => engine.moved.since(near.mark),
        false => f64::INFINITY,
    };
    // Within the margin with room for rounding.
    if 2.0 * moved < 0.99 * near.margin {
        let found = out_of_bounds(engine, bounds, near.near.iter().copied());
        #[cfg(any(debug_assertions, feature = "cross-checks"))]
        {
            let all = 0..engine.packed.topo.segments.len() as u32;
            assert_eq!(found, out_of_bounds(engine, bounds, all), "near segments");
        }
        return found;
    }
    let margin = NEAR * bounds.l_short;
    let (long2, short2) = (
        (bounds.l_long - margin).max(0.0).powi(2),
        (bounds.l_short + margin).powi(2),
    );
    let topo = &engine.packed.topo;
    let near_segments = (0..topo.segments.len() as u32).filter(|&s| {
        let [a, b] = topo.segments[s as usize];
        let l2 = pos[a as usize].distance_squared(pos[b as usize]);
        l2 > long2 || l2 < short2
    });
    near.near.clear();
    near.near.extend(near_segments);
    (near.generation, near.bounds, near.margin, near.mark) = (
        engine.topology_generation,
        Some(*bounds),
        margin,
        engine.moved,
    );
    (near.nodes, near.segments) = (pos.len(), topo.segments.len());
    // Every out-of-bounds segment is near a bound.
    out_of_bounds(engine, bounds, near.near.iter().copied())
}

/// Among `segments` (ascending), those longer than l_long, and those shorter
/// than l_short with their lengths (packed segment indices), from the packed
/// positions.
fn out_of_bounds(
    engine: &Engine,
    bounds: &Remesh,
    segments: impl Iterator<Item = u32>,
) -> (Vec<u32>, Vec<(f64, u32)>) {
    let packed = &engine.packed;
    let mut long = Vec::new();
    let mut short = Vec::new();
    // Squared lengths: a square root only for the few segments out of bounds.
    let (long2, short2) = (
        bounds.l_long * bounds.l_long,
        bounds.l_short * bounds.l_short,
    );
    for s in segments {
        let [a, b] = packed.topo.segments[s as usize];
        let l2 = packed.pos[a as usize].distance_squared(packed.pos[b as usize]);
        if l2 > long2 {
            long.push(s);
        } else if l2 < short2 {
            short.push((l2.sqrt(), s));
        }
    }
    (long, short)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::invariants::check_topology;
    use crate::scene::default_scene;
    use crate::simulation::Simulation;
    use crate::systems::patch::tests::assert_packed_matches_world;
    use glam::DVec2;

    fn sorted(mut v: Vec<Entity>) -> Vec<Entity> {
        v.sort();
        v
    }

    #[test]
    fn merging_keeps_the_union_ascending_without_repeats() {
        assert_eq!(merge_sorted(&[1, 3, 3, 7], &[0, 3, 8]), vec![0, 1, 3, 7, 8]);
        assert_eq!(merge_sorted(&[], &[2]), vec![2]);
        assert_eq!(merge_sorted(&[5], &[]), vec![5]);
    }

    /// The collapse site read from the packed topology is the one a scan of
    /// the world finds, for every segment of a cluster (shared and outer
    /// segments, junctions of three cells).
    #[test]
    fn packed_collapse_sites_match_a_scan_of_the_world() {
        let mut sim = Simulation::from_scene(&default_scene()).expect("default scene builds");
        let world = sim.synced_world();
        let segments: Vec<(Entity, Segment)> = world
            .query::<(Entity, &Segment)>()
            .iter(world)
            .map(|(e, s)| (e, *s))
            .collect();
        let engine = world.resource::<Engine>();
        let all: Vec<u32> = (0..engine.packed.topo.node_count as u32).collect();
        let around = Incidence::at(engine, &all);
        for (e, s) in segments {
            let index = |n: Entity| world.get::<PackedIndex>(n).expect("packed").0;
            let packed = around.site(index(s.nodes[0]), index(s.nodes[1]), e);
            let scanned = CollapseSite::scan(world, e);
            assert_eq!(sorted(packed.cells_of_b), sorted(scanned.cells_of_b));
            assert_eq!(
                sorted(packed.segments_at_ends),
                sorted(scanned.segments_at_ends)
            );
        }
    }

    /// The out-of-bounds segments from the near list are those of a full
    /// scan, at every step of a run with remesh events, and most steps need
    /// no full scan.
    #[test]
    fn the_near_segments_give_what_a_full_scan_gives() {
        let mut sim = Simulation::from_scene(&default_scene()).expect("default scene builds");
        let bounds = Remesh {
            l_long: 0.3,
            l_short: 0.15,
        };
        sim.edit_world(false, |world| world.insert_resource(Remeshing(bounds)));
        let (mut near, mut near_only) = (NearBounds::default(), 0);
        let mut scanned_at = Vec::new();
        for _ in 0..400 {
            sim.step().expect("step");
            let world = sim.synced_world();
            let before = (near.generation, near.mark);
            let from_scan = scan(world, &mut near, &bounds);
            let engine = world.resource::<Engine>();
            let all = 0..engine.packed.topo.segments.len() as u32;
            assert_eq!(from_scan, out_of_bounds(engine, &bounds, all));
            if before == (near.generation, near.mark) {
                near_only += 1;
                // The engine's bound holds every node's displacement since.
                let moved = engine.packed.pos.iter().zip(&scanned_at);
                let moved = moved.map(|(p, q): (&DVec2, &DVec2)| p.distance(*q));
                let bound = engine.moved.since(near.mark);
                // Up to the rounding of the position updates (the scan keeps
                // a 1 % margin for it).
                let largest = moved.fold(0.0, f64::max);
                assert!(largest <= bound * (1.0 + 1e-9), "{largest} > {bound}");
            } else {
                scanned_at.clone_from(&engine.packed.pos);
            }
        }
        let stats = sim.remesh_stats();
        assert!(stats.edited_steps >= 5, "{stats:?}");
        assert!(
            near_only >= 200,
            "{near_only} of 400 steps without a full scan"
        );
    }

    /// Collapsing the only segment two cells share leaves them touching at
    /// one node: two clusters, recounted by the patch.
    #[test]
    fn collapsing_the_last_shared_segment_splits_the_cluster() {
        use crate::scene::{ExplicitCell, Geometry, Remesh};
        let mut scene = default_scene();
        scene.expectations.clear();
        let nodes = [
            (0.0, 0.0),
            (0.9, 0.0),
            (1.0, 0.45),
            (1.0, 0.55),
            (0.9, 1.0),
            (0.0, 1.0),
            (1.1, 0.0),
            (2.0, 0.0),
            (2.0, 1.0),
            (1.1, 1.0),
        ];
        scene.geometry = Geometry::Explicit {
            nodes: (0..).zip(nodes).map(|(i, (x, y))| (i, x, y)).collect(),
            cells: vec![
                ExplicitCell {
                    id: 0,
                    nodes: vec![0, 1, 2, 3, 4, 5],
                },
                ExplicitCell {
                    id: 1,
                    nodes: vec![6, 7, 8, 9, 3, 2],
                },
            ],
        };
        scene.remesh = Some(Remesh {
            l_long: 5.0,
            l_short: 0.15,
        });
        let mut sim = Simulation::from_scene(&scene).expect("two cells sharing one segment");
        assert_eq!(sim.engine().packed.cluster_count(), 1);
        sim.step().expect("step");
        assert_eq!(sim.remesh_stats().collapses, 1);
        assert_eq!(sim.engine().packed.cluster_count(), 2);
        assert_packed_matches_world(sim.synced_world());
    }

    /// Remeshing keeps a cluster's topology valid, and the patched packed
    /// state the world's, through passes that edit neighbouring segments:
    /// every segment split at once, then most of them collapsed again
    /// (neighbouring collapses wait for a later pass).
    #[test]
    fn remeshing_keeps_the_topology_valid() {
        let mut sim = Simulation::from_scene(&default_scene()).expect("default scene builds");
        let segments = sim.engine().packed.topo.segments.len();
        for (l_long, l_short) in [(0.12, 0.05), (0.5, 0.2)] {
            let bounds = Remeshing(Remesh { l_long, l_short });
            sim.edit_world(false, |world| world.insert_resource(bounds));
            for _ in 0..20 {
                sim.step().expect("step");
                check_topology(sim.synced_world()).expect("valid topology after remeshing");
                assert_packed_matches_world(sim.synced_world());
            }
        }
        let stats = sim.remesh_stats();
        assert!(stats.splits >= segments as u64, "{stats:?}");
        assert!(stats.collapses >= segments as u64, "{stats:?}");
        let remeshed = &sim.engine().packed;
        let out = remeshed.topo.segments.iter().filter(|&&[a, b]| {
            let l = remeshed.pos[a as usize].distance(remeshed.pos[b as usize]);
            !(0.2..=0.5).contains(&l)
        });
        assert_eq!(out.count(), 0);
    }
}
