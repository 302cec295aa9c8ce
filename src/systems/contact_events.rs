//! The adhesion events after each accepted step (docs/model.md section 13):
//! junctions of four or more boundaries are resolved (a cell touching others
//! at one node is released, other junctions split: neighbour exchange),
//! short common boundaries that reach the free surface detach, and free
//! surfaces of different cells closer than the attachment distance attach.
//! Events are found in the packed state; each is applied to the ECS and the
//! packed state rebuilt from it, then the search goes on, so that several
//! events of one step each see the topology the last one left.

use super::engine::{Engine, MoveBound, rebuild, sync_to_ecs};
use crate::model::components::{NodeId, Position, Velocity};
use crate::model::relink::relink_rings;
use crate::model::resources::{IdCounter, Remeshing};
use crate::observe::events::{EventKind, EventLog, TopologyEvent};
use crate::physics::params::Contact;
use crate::physics::rearrange::{
    Incidence, Rearrangement, RingNode, attachment, detachment, junction_split, pinch_release,
    pinched_cell, surface_boundaries,
};
use bevy_ecs::prelude::*;

/// Upper bound on events per step: a rosette of n boundaries takes n - 3
/// splits, a zipped-up cluster a few attachments.
const MAX_EVENTS_PER_STEP: usize = 64;

/// The hysteresis of adhesion, by pairs of cells (stable ids, lower first).
#[derive(Resource, Clone, Debug, Default, PartialEq)]
pub struct Hysteresis {
    /// Pairs that detached: they do not attach again, nor become neighbours
    /// by an exchange, until no part of their free surfaces is closer than
    /// the attachment distance.
    pub detached: Vec<(u32, u32)>,
    /// Pairs whose common boundary has not yet been longer than the
    /// detachment length: it does not detach until it has. New boundaries
    /// (of an attachment or an exchange) start short, and so may boundaries
    /// as drawn; without this they would split at once.
    pub young: Vec<(u32, u32)>,
    /// Whether the boundaries as drawn were counted into `young`.
    pub seeded: bool,
    /// The junction splits of the last [`SPLIT_MEMORY`]: a junction of the
    /// same cells is not split the same way again within it.
    pub recent_splits: Vec<RecentSplit>,
}

/// How long (simulated time) a junction split is remembered after its
/// junction was last seen: a junction of the same cells that forms again
/// (remeshing merged the new segment back) is split another way, and once
/// every way was taken back it stays as it is while it lasts, so that an
/// exchange is not made and taken back over and over.
pub const SPLIT_MEMORY: f64 = 1.0;

/// Stands for the outside in [`RecentSplit::sides`].
const OUTSIDE: u32 = u32::MAX;

/// A junction split, by stable cell ids.
#[derive(Clone, Debug, PartialEq)]
pub struct RecentSplit {
    /// The cells at the junction, ascending.
    pub cells: Vec<u32>,
    /// The cells on the new segment's two sides (lower first; `OUTSIDE` for
    /// the outside of a free segment).
    pub sides: (u32, u32),
    /// When it was made.
    pub t: f64,
}

fn ordered(a: u32, b: u32) -> (u32, u32) {
    (a.min(b), a.max(b))
}

/// What the searches keep from step to step.
#[derive(Resource, Default)]
pub struct EventScratch {
    /// The topology generation the incidence is for.
    generation: Option<u64>,
    incidence: Incidence,
    /// Whether that topology's junctions were searched and none could be
    /// resolved (they change only with the topology).
    junctions_done: bool,
    /// That topology's common boundaries that reach the free surface, and
    /// their lengths at this step.
    surface: Vec<((u32, u32), Vec<u32>)>,
    boundaries: Vec<((u32, u32), f64)>,
    candidates: Vec<(f64, u32, u32)>,
}

/// What the run condition of [`contact_events`] reads to find a step with
/// nothing to do, left in the engine by the event system's last run so that
/// the condition looks up one resource (a lookup costs about as much as the
/// check).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct QuietEvents {
    /// The topology generation whose junctions were searched with none
    /// left to resolve.
    searched: Option<u64>,
    /// Whether a detached pair waits to be re-armed.
    rearming: bool,
    /// When the oldest remembered junction split was made.
    oldest_split: Option<f64>,
    /// How far the nodes may move, from `since`, before a common boundary
    /// at the surface could cross the detachment length or a contact
    /// candidate come within the attachment distance (see
    /// [`QuietEvents::settle`]); 0 when not known.
    quiet_for: f64,
    /// The engine's move bound when `quiet_for` was found.
    since: MoveBound,
    /// The contact list's build count then: a rebuilt list may hold new
    /// candidates.
    builds: u64,
    /// The contact parameters `quiet_for` was found with (an edit of them
    /// ends the quiet).
    contact: Option<Contact>,
}

impl EventScratch {
    /// Brings the incidence up to date with the engine's topology; true
    /// if the topology changed since the last call.
    fn refresh(&mut self, engine: &Engine) -> bool {
        if self.generation == Some(engine.topology_generation) {
            return false;
        }
        let topo = &engine.packed.topo;
        self.incidence = Incidence::new(topo);
        self.generation = Some(engine.topology_generation);
        // Junctions of four or more segments are what the junction search
        // looks for; without any it has nothing to do.
        let inc = &self.incidence;
        self.junctions_done = (0..topo.node_count as u32).all(|n| inc.segments_at(n).len() < 4);
        self.surface = surface_boundaries(&engine.packed, &self.incidence);
        true
    }
}

impl QuietEvents {
    /// Notes what the search left: `scratch`'s topology, if its junctions
    /// are done, and the hysteresis to update.
    fn note(&mut self, scratch: &EventScratch, hysteresis: Option<&Hysteresis>) {
        self.searched = scratch.generation.filter(|_| scratch.junctions_done);
        self.rearming = hysteresis.is_some_and(|h| !h.detached.is_empty());
        self.oldest_split = (hysteresis.into_iter())
            .flat_map(|h| h.recent_splits.iter().map(|r| r.t))
            .reduce(f64::min);
    }

    /// Finds how far the nodes may move from now before a detachment or an
    /// attachment could be due: a boundary of k segments changes its length
    /// by at most 2 k d when no node moves more than d, and a node's distance
    /// to a segment by at most 2 d. Boundaries count on both sides of the
    /// detachment length, since young ones stop being young above it.
    fn settle(&mut self, scratch: &EventScratch, engine: &Engine, contact: &Contact) {
        let packed = &engine.packed;
        let mut quiet = f64::INFINITY;
        if contact.detaches() {
            for (_, shared) in &scratch.surface {
                let length: f64 = shared.iter().map(|&s| packed.segs.length[s as usize]).sum();
                let k = shared.len().max(1) as f64;
                quiet = quiet.min((length - contact.detach_length).abs() / (2.0 * k));
            }
        }
        if contact.attaches() {
            for pair in packed.contacts.pairs() {
                let d = pair.distance(&packed.topo, &packed.pos);
                quiet = quiet.min(0.5 * (d - contact.attach_distance));
            }
        }
        self.quiet_for = quiet.max(0.0);
        self.since = engine.moved;
        self.builds = packed.contacts.builds();
        self.contact = Some(*contact);
    }

    /// Whether, by [`QuietEvents::settle`], no detachment or attachment can
    /// be due now.
    fn quiet(&self, engine: &Engine) -> bool {
        let Some(contact) = engine.packed.contact.filter(|&c| Some(c) == self.contact) else {
            return false;
        };
        let contacts = &engine.packed.contacts;
        let same_candidates = || contacts.is_current() && contacts.builds() == self.builds;
        (!contact.attaches() || same_candidates())
            && engine.moved.since(self.since) < self.quiet_for
    }

    /// Whether this step can have no event and no hysteresis to update,
    /// found from the packed state alone (most steps of most scenes): the
    /// topology is the one whose junctions were searched, no detached pair
    /// waits to be re-armed, no remembered split runs out, and the nodes
    /// have not moved far enough since the last search for a boundary to
    /// cross the detachment length or a contact candidate to come within
    /// the attachment distance.
    fn nothing_to_do(&self, engine: &Engine) -> bool {
        self.searched == Some(engine.topology_generation)
            && !self.rearming
            && !self.splits_run_out(engine.clock.t)
            && self.quiet(engine)
    }

    /// Whether some remembered split runs out at time `now` (the oldest
    /// does if any does).
    fn splits_run_out(&self, now: f64) -> bool {
        self.oldest_split.is_some_and(|t| now - t >= SPLIT_MEMORY)
    }
}

/// Run condition of [`contact_events`]: whether this step may have an event
/// or hysteresis to update. A plain system reading the engine alone, so
/// that the steps with nothing to do (most steps of most scenes) cost no
/// more than this check.
pub fn adhesion_events_due(engine: Res<Engine>) -> bool {
    engine.packed.contact.is_some() && !engine.quiet_events.nothing_to_do(&engine)
}

/// The adhesion event system: see the module documentation. Scheduled with
/// the run condition [`adhesion_events_due`].
pub fn contact_events(world: &mut World) {
    // Taken out and put back rather than scoped: a resource scope logs a
    // removal, which allocates.
    let mut scratch =
        std::mem::take(&mut *world.get_resource_or_insert_with(EventScratch::default));
    find_and_apply_events(world, &mut scratch);
    *world.resource_mut::<EventScratch>() = scratch;
}

/// The searches and edits of [`contact_events`], with its scratch.
fn find_and_apply_events(world: &mut World, scratch: &mut EventScratch) {
    let Some(contact) = world.resource::<Engine>().packed.contact else {
        return;
    };
    let fresh = scratch.refresh(world.resource::<Engine>());
    let engine = world.resource::<Engine>();
    let hysteresis = world.get_resource::<Hysteresis>();
    let mut quiet = engine.quiet_events;
    if fresh {
        // The quiet spell was found for the topology before.
        quiet.quiet_for = 0.0;
    }
    quiet.note(scratch, hysteresis);
    if quiet.splits_run_out(engine.clock.t) {
        // Remembered splits run out: search the junctions again, which
        // renews those of junctions that are still there.
        scratch.junctions_done = false;
    } else if quiet.nothing_to_do(engine) {
        world.resource_mut::<Engine>().quiet_events = quiet;
        return;
    }
    let now = engine.clock.t;
    let l_short = world.get_resource::<Remeshing>().map(|r| r.0.l_short);
    if fresh && !scratch.junctions_done {
        // Remeshing changed the topology after this step's evaluation: the
        // junction search reads the tensions of the new segments.
        world.resource_mut::<Engine>().packed.update_tensions();
    }
    // Taken out for the searches to update beside the world (removing the
    // resource instead would log a removal at every step).
    let mut hysteresis =
        std::mem::take(&mut *world.get_resource_or_insert_with(Hysteresis::default));
    for _ in 0..MAX_EVENTS_PER_STEP {
        let found = next_event(world, scratch, &mut hysteresis, &contact, l_short);
        let Some((kind, edit, split)) = found else {
            break;
        };
        if !apply(world, kind, &edit, &mut hysteresis) {
            // Refused by the ECS edit: leave this site for later steps.
            scratch.junctions_done = true;
            break;
        }
        hysteresis.recent_splits.extend(split);
    }
    hysteresis
        .recent_splits
        .retain(|r| now - r.t < SPLIT_MEMORY);
    rearm_detached(world, &contact, scratch, &mut hysteresis);
    let engine = world.resource::<Engine>();
    scratch.refresh(engine);
    let mut quiet = QuietEvents::default();
    quiet.note(scratch, Some(&hysteresis));
    quiet.settle(scratch, engine, &contact);
    world.resource_mut::<Engine>().quiet_events = quiet;
    *world.resource_mut::<Hysteresis>() = hysteresis;
}

/// An event found: what it is, its edit, and the split to remember if it
/// is a neighbour exchange.
type FoundEvent = (EventKind, Rearrangement, Option<RecentSplit>);

/// The next event of this step, if any, in the order of the module documentation.
fn next_event(
    world: &World,
    scratch: &mut EventScratch,
    hysteresis: &mut Hysteresis,
    contact: &Contact,
    l_short: Option<f64>,
) -> Option<FoundEvent> {
    let engine = world.resource::<Engine>();
    let packed = &engine.packed;
    let topo = &packed.topo;
    scratch.refresh(engine);
    let ids = |a: u32, b: u32| ordered(engine.cell_ids[a as usize], engine.cell_ids[b as usize]);
    let detached = &hysteresis.detached;
    let blocked = |a: u32, b: u32| detached.contains(&ids(a, b));
    let inc = &scratch.incidence;
    if !scratch.junctions_done {
        for node in 0..topo.node_count as u32 {
            let at = inc.segments_at(node);
            if at.len() < 4 {
                continue;
            }
            if let Some(c) = pinched_cell(topo, inc, node) {
                if contact.detaches()
                    && let Some(edit) = pinch_release(packed, c, node)
                {
                    return Some((EventKind::Detachment, edit, None));
                }
                continue;
            }
            if !contact.exchanges() {
                continue;
            }
            let shortest = at
                .iter()
                .map(|&s| packed.segs.length[s as usize])
                .fold(f64::INFINITY, f64::min);
            let length = l_short.map_or(0.5 * shortest, |l| contact.exchange_ratio * l);
            let mut cells: Vec<u32> = inc
                .cells_at(topo, node)
                .iter()
                .map(|&c| engine.cell_ids[c as usize])
                .collect();
            cells.sort_unstable();
            // A junction of these cells formed again: its remembered splits
            // hold as long as it is there.
            for r in hysteresis.recent_splits.iter_mut() {
                if r.cells == cells {
                    r.t = engine.clock.t;
                }
            }
            let side = |c: Option<u32>| c.map_or(OUTSIDE, |c| engine.cell_ids[c as usize]);
            let sides = |a: Option<u32>, b: Option<u32>| ordered(side(a), side(b));
            let recent = &hysteresis.recent_splits;
            let forbidden = |a: Option<u32>, b: Option<u32>| {
                matches!((a, b), (Some(a), Some(b)) if blocked(a, b))
                    || recent
                        .iter()
                        .any(|r| r.cells == cells && r.sides == sides(a, b))
            };
            if let Some((edit, (a, b))) = junction_split(packed, inc, node, length, forbidden) {
                let split = RecentSplit {
                    sides: sides(a, b),
                    cells,
                    t: engine.clock.t,
                };
                return Some((EventKind::NeighbourExchange, edit, Some(split)));
            }
        }
        scratch.junctions_done = true;
    }
    if contact.detaches() && !scratch.surface.is_empty() {
        scratch.boundaries.clear();
        scratch
            .boundaries
            .extend(scratch.surface.iter().map(|(pair, shared)| {
                let length = shared.iter().map(|&s| packed.segs.length[s as usize]).sum();
                (*pair, length)
            }));
        let gap = if contact.range > 0.0 {
            0.5 * contact.range
        } else {
            0.25 * contact.detach_length
        };
        let short = |&((a, b), length): &((u32, u32), f64)| {
            (length < contact.detach_length).then(|| ids(a, b))
        };
        let young = &mut hysteresis.young;
        if !hysteresis.seeded {
            hysteresis.seeded = true;
            young.extend(scratch.boundaries.iter().filter_map(short));
        }
        // A boundary that has been longer than the detachment length, or no
        // longer reaches the surface, is no longer young.
        if !young.is_empty() {
            young.retain(|p| scratch.boundaries.iter().any(|b| short(b) == Some(*p)));
        }
        for &((a, b), length) in &scratch.boundaries {
            if length < contact.detach_length
                && !young.contains(&ids(a, b))
                && let Some(edit) = detachment(packed, inc, a, b, gap)
            {
                return Some((EventKind::Detachment, edit, None));
            }
        }
    }
    if contact.attaches() {
        scratch.candidates.clear();
        for pair in packed.contacts.pairs() {
            let d = pair.distance(topo, &packed.pos);
            if d < contact.attach_distance {
                scratch.candidates.push((d, pair.node, pair.segment));
            }
        }
        scratch
            .candidates
            .sort_unstable_by(|x, y| x.0.total_cmp(&y.0).then((x.1, x.2).cmp(&(y.1, y.2))));
        for &(_, node, segment) in &scratch.candidates {
            let cell_of_segment = topo.segment_cells[segment as usize][0];
            let Some(cell_of_node) = inc.only_cell(topo, node) else {
                continue;
            };
            if cell_of_node == cell_of_segment || blocked(cell_of_node, cell_of_segment) {
                continue;
            }
            if let Some(edit) = attachment(packed, inc, node, segment, contact.attach_distance) {
                return Some((EventKind::Attachment, edit, None));
            }
        }
    }
    None
}

/// Applies `edit` to the ECS, rebuilds the packed state from it and logs
/// the event; false (nothing changed) when the ECS refuses the new rings.
fn apply(
    world: &mut World,
    kind: EventKind,
    edit: &Rearrangement,
    hysteresis: &mut Hysteresis,
) -> bool {
    sync_to_ecs(world);
    let engine = world.resource::<Engine>();
    let (clock, cells) = (engine.clock, edit.cells());
    let cell_ids: Vec<u32> = cells.iter().map(|&c| engine.cell_ids[c as usize]).collect();
    let joined = edit
        .joined
        .map(|(a, b)| (engine.cell_ids[a as usize], engine.cell_ids[b as usize]));
    let node_entities = engine.node_entities.clone();
    let cell_entities: Vec<Entity> = edit
        .rings
        .iter()
        .map(|r| engine.cell_entities[r.0 as usize])
        .collect();
    let velocities: Vec<_> = edit
        .new_nodes
        .iter()
        .map(|&(_, copied)| engine.velocity[copied as usize])
        .collect();
    let mut spawned = Vec::with_capacity(edit.new_nodes.len());
    for (&(p, _), &v) in edit.new_nodes.iter().zip(&velocities) {
        let mut ids = world.get_resource_or_insert_with(IdCounter::default);
        ids.next_node += 1;
        let id = NodeId(ids.next_node - 1);
        spawned.push(world.spawn((id, Position(p), Velocity(v))).id());
    }
    let entity = |n: RingNode| match n {
        RingNode::Old(i) => node_entities[i as usize],
        RingNode::New(k) => spawned[k],
    };
    let rings: Vec<(Entity, Vec<Entity>)> = edit
        .rings
        .iter()
        .zip(&cell_entities)
        .map(|((_, ring), &c)| (c, ring.iter().map(|&n| entity(n)).collect()))
        .collect();
    // Ids first: nodes that merge are removed by the relink.
    let id = |world: &World, e: Entity| world.get::<NodeId>(e).map(|id| id.0);
    let nodes: Vec<u32> = edit
        .nodes
        .iter()
        .map(|&n| node_entities[n as usize])
        .chain(spawned.iter().copied())
        .filter_map(|e| id(world, e))
        .collect();
    if relink_rings(world, &rings).is_err() {
        for e in spawned {
            world.despawn(e);
        }
        return false;
    }
    for &(n, p) in &edit.moves {
        if let Some(mut position) = world.get_mut::<Position>(node_entities[n as usize]) {
            position.bypass_change_detection().0 = p;
        }
    }
    #[cfg(any(debug_assertions, feature = "cross-checks"))]
    if let Err(e) = crate::model::invariants::check_topology(world) {
        panic!("{} broke the topology: {e}", kind.name());
    }
    rebuild(world);
    // The next search in this step reads the tensions (junction splits).
    world.resource_mut::<Engine>().packed.update_tensions();
    if kind == EventKind::Detachment && cell_ids.len() == 2 {
        let pair = ordered(cell_ids[0], cell_ids[1]);
        if !hysteresis.detached.contains(&pair) {
            hysteresis.detached.push(pair);
        }
    }
    if let Some((a, b)) = joined {
        let pair = ordered(a, b);
        if !hysteresis.young.contains(&pair) {
            hysteresis.young.push(pair);
        }
    }
    world.resource_mut::<EventLog>().push(TopologyEvent {
        t: clock.t,
        step: clock.steps,
        kind,
        cells: cell_ids,
        nodes,
    });
    true
}

/// Forgets the detached pairs whose free surfaces are nowhere closer than
/// the attachment distance (once the contact candidates are current).
fn rearm_detached(
    world: &World,
    contact: &Contact,
    scratch: &mut EventScratch,
    hysteresis: &mut Hysteresis,
) {
    let engine = world.resource::<Engine>();
    let packed = &engine.packed;
    if hysteresis.detached.is_empty() || !packed.contacts.is_current() {
        return;
    }
    scratch.refresh(engine);
    let topo = &packed.topo;
    let id = |c: u32| engine.cell_ids[c as usize];
    let detached = &hysteresis.detached;
    let mut close = vec![false; detached.len()];
    for pair in packed.contacts.pairs() {
        if pair.distance(topo, &packed.pos) >= contact.attach_distance {
            continue;
        }
        let of_segment = id(topo.segment_cells[pair.segment as usize][0]);
        let of_node = scratch.incidence.cells_at(topo, pair.node);
        for (k, &(a, b)) in detached.iter().enumerate() {
            let other = match of_segment {
                x if x == a => b,
                x if x == b => a,
                _ => continue,
            };
            close[k] |= of_node.iter().any(|&c| id(c) == other);
        }
    }
    let mut k = 0;
    hysteresis.detached.retain(|_| {
        k += 1;
        close[k - 1]
    });
}
