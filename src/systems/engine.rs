//! The `Engine` resource: the hot data of a step, grouped by job (the packed
//! state, the force accumulator and terms, the integrator, the divergence
//! checks, the index maps between packed indices and entities), and the
//! adapters between it and the ECS (`rebuild`, `pack`, `sync_to_ecs`).
//!
//! Every system of the step borrows this one resource: bevy fetches each
//! resource a system names at every run (about 10 ns apiece), and a step of a
//! small scene is about a microsecond, so the hot data is not spread over
//! several resources. Systems still own one job each and touch only their
//! part of it.

use super::contact_events::QuietEvents;
use super::integrate::Taken;
use crate::model::components::{
    Cell, Kind, Mechanics, PackedCell, PackedIndex, Polarity, Position, Tension, Velocity,
};
use crate::model::resources::{ContactRes, InnerTensionRes, KindTensionsRes, WallsRes};
pub use crate::physics::move_bound::MoveBound;
use crate::physics::packed::Packed;
use crate::physics::params::{InnerTension, TensionRule};
use crate::physics::terms::{ForceTerms, Forces};
use crate::solver::Method;
use crate::solver::divergence::DivergenceCheck;
use crate::solver::failure::{Failed, StepError, StepFailure};
use crate::solver::stepper::Stepper;
use bevy_ecs::prelude::*;
use glam::DVec2;

/// Simulated time and step counter.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Clock {
    /// Simulated time.
    pub t: f64,
    /// Time step (the next step's, when adaptive).
    pub dt: f64,
    /// Steps taken since the simulation was built.
    pub steps: u64,
    /// The round-off of `t` not yet added (compensated summation), so that
    /// `t` after n steps of a fixed dt is start + n dt to the last bit or
    /// two, not start + n dt plus n roundings (`--t-end 1` at dt = 1e-4 ends
    /// at 1, not at 0.9999999999999062).
    pub carry: f64,
}

impl Clock {
    /// Moves the time on by `dt` (Kahan's compensated summation).
    pub fn advance(&mut self, dt: f64) {
        let y = dt - self.carry;
        let t = self.t + y;
        self.carry = (t - self.t) - y;
        self.t = t;
    }
}

/// Packed state, force terms, integrator, checks and index maps.
#[derive(Resource, Default)]
pub struct Engine {
    /// Simulated time, time step and steps taken.
    pub(crate) clock: Clock,
    /// The packed arrays the kernels work on.
    pub(crate) packed: Packed,
    /// The forces and energies of the last evaluation.
    pub(crate) forces: Forces,
    /// The registered force terms.
    pub(crate) terms: ForceTerms,
    /// Node velocities of the last step, by packed index.
    pub(crate) velocity: Vec<DVec2>,
    /// The time integrator and its operators for the current topology.
    pub(crate) stepper: Stepper,
    /// The step the integrator took, for the divergence checks to accept
    /// (committing it to the clock) or reject.
    pub(crate) taken: Option<Taken>,
    /// The divergence checks run after every step.
    pub(crate) divergence: DivergenceCheck,
    /// Whether the dynamics is a gradient flow (every tension constant,
    /// every used force term a potential), so that the energy must fall.
    pub(crate) gradient_flow: bool,
    /// How far the nodes may have moved, for remeshing to skip the segments
    /// that cannot have left their bounds.
    pub(crate) moved: MoveBound,
    /// Set when a step failed; taken by the simulation, which locates it
    /// by stable ids ([`Engine::locate`]).
    pub(crate) failure: Option<FailedStep>,
    /// Node entity of each packed index.
    pub(crate) node_entities: Vec<Entity>,
    /// Cell entity of each packed cell index (sorted by cell id).
    pub(crate) cell_entities: Vec<Entity>,
    /// Segment entity of each packed segment index.
    pub(crate) segment_entities: Vec<Entity>,
    /// Cell id of each packed cell index (ascending).
    pub(crate) cell_ids: Vec<u32>,
    /// Incremented at every rebuild or patch of the packed index.
    pub(crate) topology_generation: u64,
    /// Whether the ECS positions and velocities lag the packed ones (see [`sync_to_ecs`]).
    pub(crate) ecs_stale: bool,
    /// What the adhesion events' last run leaves for its run condition.
    pub(crate) quiet_events: QuietEvents,
}

impl Engine {
    /// Whether the dynamics is a gradient flow of the energy: every tension
    /// constant and every used force term a potential.
    pub(crate) fn is_gradient_flow(&self) -> bool {
        let constant = |r: &TensionRule| matches!(r, TensionRule::Constant { .. });
        self.packed.rules.iter().all(constant) && self.terms.all_potentials(&self.packed)
    }

    /// What to change after `failure` with the current method and contact
    /// handling.
    pub(crate) fn remedy(&self, failure: &StepFailure) -> &'static str {
        if *failure == StepFailure::SurfacesCrossed {
            return if self.packed.contact.is_some_and(|c| c.repels()) {
                "the contact repulsion was too weak for how fast the surfaces met: \
                 raise contact.stiffness or contact.range, or reduce dt"
            } else {
                "contact handling is off: switch it on (contact.range > 0 and contact.stiffness > 0)"
            };
        }
        match self.stepper.method {
            Method::Explicit => {
                "reduce dt or use the implicit integrator (integrator.method: Implicit)"
            }
            Method::Implicit => "reduce dt or check the geometry",
        }
    }

    /// Records the failure of the step `clock` was about to take; the state
    /// must be at the last good step.
    pub(crate) fn fail(&mut self, failed: Failed) {
        let clock = self.clock;
        self.failure = Some(FailedStep {
            failed,
            step: clock.steps,
            t: clock.t,
            dt: clock.dt,
        });
    }

    /// The user's error for `failed`: its cells and node by stable ids
    /// (`node_id` gives a node entity's), and the remedy.
    pub(crate) fn locate(&self, failed: &FailedStep, node_id: impl Fn(Entity) -> u32) -> StepError {
        let (failure, site) = failed.failed;
        let cells = site.cells.iter().flatten();
        StepError {
            step: failed.step,
            t: failed.t,
            dt: failed.dt,
            failure,
            cells: cells.map(|&c| self.cell_ids[c]).collect(),
            node: site.node.map(|n| node_id(self.node_entities[n])),
            remedy: self.remedy(&failure),
        }
    }
}

/// A step that failed, in packed indices, with the clock it started from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct FailedStep {
    /// What went wrong and where.
    pub(crate) failed: Failed,
    /// Index of the step.
    pub(crate) step: u64,
    /// Time at its start.
    pub(crate) t: f64,
    /// The step size tried.
    pub(crate) dt: f64,
}

/// Rebuilds the packed topology, parameters and solver from the ECS. Every
/// remesh event runs this, so the world is read through query states (their
/// columns resolved once, not at every lookup).
pub fn rebuild(world: &mut World) {
    keep_rotational_polarity(world);
    let mut cell_query = world.query::<(
        &Cell,
        Option<&Mechanics>,
        &Tension,
        Option<&Polarity>,
        Option<&Kind>,
    )>();
    let mut cells: Vec<(u32, Entity)> = world
        .query::<(Entity, &Cell)>()
        .iter(world)
        .map(|(e, c)| (c.id, e))
        .collect();
    cells.sort_unstable();
    // Sized for the last topology's nodes: growing the map costs more than filling it.
    let known_nodes = world
        .get_resource::<Engine>()
        .map_or(0, |e| e.node_entities.len());
    let mut node_index =
        bevy_ecs::entity::EntityHashMap::with_capacity(known_nodes + known_nodes / 8);
    let mut node_entities = Vec::with_capacity(known_nodes);
    let mut rings = Vec::with_capacity(cells.len());
    let mut ring_segments = Vec::new();
    let (mut params, mut rules, mut polarity) = (Vec::new(), Vec::new(), Vec::new());
    let mut kind = Vec::with_capacity(cells.len());
    for &(_, e) in &cells {
        let (cell, mechanics, tension, phi, cell_kind) =
            cell_query.get(world, e).expect("queried cell");
        ring_segments.extend_from_slice(&cell.segments);
        let ring = cell
            .nodes
            .iter()
            .map(|n| {
                *node_index.entry(*n).or_insert_with(|| {
                    node_entities.push(*n);
                    node_entities.len() as u32 - 1
                })
            })
            .collect();
        rings.push(ring);
        params.push(mechanics.map_or_else(Default::default, |m| m.0));
        rules.push(tension.0);
        polarity.push(phi.map_or(0.0, |p| p.0));
        kind.push(cell_kind.map_or(0, |k| k.0));
    }
    let mut node_query = world.query::<(&Position, Option<&Velocity>)>();
    let (pos, velocity): (Vec<DVec2>, Vec<DVec2>) = node_entities
        .iter()
        .map(|&n| {
            let (p, v) = node_query.get(world, n).expect("ring node has a position");
            (p.0, v.map_or(DVec2::ZERO, |v| v.0))
        })
        .unzip();
    set_indices(world, &node_entities, PackedIndex);
    let inner = world
        .get_resource::<InnerTensionRes>()
        .map_or(InnerTension::SumOfRules, |r| r.0);
    let mut packed = Packed::new(pos, &rings, params, rules, polarity, inner)
        .expect("ECS topology passed the invariants, so the packed index builds");
    packed.kind = kind;
    packed.kind_tensions = world
        .get_resource::<KindTensionsRes>()
        .map(|k| k.0.clone())
        .unwrap_or_default();
    packed.walls = world.get_resource::<WallsRes>().map(|w| w.0);
    packed.contact = world.get_resource::<ContactRes>().map(|c| c.0);
    // Keep geometry valid between a rebuild and the next step's geometry system.
    packed.update_geometry();
    // Cell rings list their segments in the packed rings' order.
    let mut segment_entities = vec![Entity::PLACEHOLDER; packed.topo.segments.len()];
    for (&s, &e) in packed.topo.ring_segments.iter().zip(&ring_segments) {
        segment_entities[s as usize] = e;
    }

    let cell_entities: Vec<Entity> = cells.iter().map(|&(_, e)| e).collect();
    set_indices(world, &cell_entities, PackedCell);
    let mut engine = world.get_resource_or_insert_with(Engine::default);
    engine.velocity = velocity;
    engine.packed = packed;
    let (nodes, terms) = (engine.packed.pos.len(), engine.terms.len());
    engine.forces.reset(nodes, terms);
    engine.stepper.invalidate();
    engine.topology_generation += 1;
    engine.node_entities = node_entities;
    engine.cell_ids = cells.iter().map(|&(id, _)| id).collect();
    engine.cell_entities = cell_entities;
    engine.segment_entities = segment_entities;
}

/// Writes the polarity each rotational-rule cell last acted with into its
/// `Polarity`, before a rebuild: a cell that the new topology leaves alone
/// (or at its cluster's centre) acts with it
/// ([`tension::effective_polarity`](crate::physics::tension::effective_polarity)).
/// Bypasses change detection: the rebuild reads it anyway.
fn keep_rotational_polarity(world: &mut World) {
    let Some(engine) = world.get_resource::<Engine>() else {
        return;
    };
    let packed = &engine.packed;
    let last: Vec<(Entity, f64)> = (0..packed.rules.len().min(packed.phi.len()))
        .filter(|&c| matches!(packed.rules[c], TensionRule::Rotational { .. }))
        .filter_map(|c| Some((*engine.cell_entities.get(c)?, packed.phi[c])))
        .filter(|(_, phi)| phi.is_finite())
        .collect();
    for (cell, phi) in last {
        if let Some(mut polarity) = world.get_mut::<Polarity>(cell) {
            polarity.bypass_change_detection().0 = phi;
        }
    }
}

/// Gives `entities[i]` the index component `index(i)`: overwritten where the
/// entity has one (most do after the first rebuild), inserted where not.
fn set_indices<C: Component<Mutability = bevy_ecs::component::Mutable> + PartialEq>(
    world: &mut World,
    entities: &[Entity],
    index: impl Fn(u32) -> C,
) {
    let mut query = world.query::<&mut C>();
    let mut missing = Vec::new();
    for (i, &e) in entities.iter().enumerate() {
        match query.get_mut(world, e) {
            Ok(mut c) => {
                c.set_if_neq(index(i as u32));
            }
            Err(_) => missing.push((e, index(i as u32))),
        }
    }
    for (e, c) in missing {
        world.entity_mut(e).insert(c);
    }
}

/// The cell data `pack` copies when it changed.
type EditedCell = (
    &'static PackedCell,
    Ref<'static, Mechanics>,
    Ref<'static, Tension>,
    &'static Polarity,
    Option<&'static Kind>,
);

/// Cells whose coefficients, tension rule, polarity or kind changed.
type EditedCellFilter = Or<(
    Changed<Mechanics>,
    Changed<Tension>,
    Changed<Polarity>,
    Changed<Kind>,
)>;

/// Copies what was edited in the ECS since the last step (positions,
/// polarity, coefficients, tension rules, the inner-tension convention) into the
/// packed arrays. The engine's own write-backs bypass change detection, so
/// only outside edits are copied. Run by the simulation before a step only when
/// the world may have been edited since the last one.
pub fn pack(
    mut engine: ResMut<Engine>,
    nodes: Query<(&PackedIndex, &Position), Changed<Position>>,
    cells: Query<EditedCell, EditedCellFilter>,
    inner: Option<Res<InnerTensionRes>>,
    kind_tensions: Option<Res<KindTensionsRes>>,
    walls: Option<Res<WallsRes>>,
    contact: Option<Res<ContactRes>>,
) {
    let engine = &mut *engine;
    for (i, p) in &nodes {
        engine.packed.pos[i.0 as usize] = p.0;
    }
    if !nodes.is_empty() {
        engine.moved.add(None);
    }
    let mut params_changed = false;
    for (c, mech, tension, polarity, kind) in &cells {
        let c = c.0 as usize;
        if let Some(slot) = engine.packed.kind.get_mut(c) {
            *slot = kind.map_or(0, |k| k.0);
        }
        if mech.is_changed() || tension.is_changed() {
            engine.packed.params[c] = mech.0;
            engine.packed.rules[c] = tension.0;
            params_changed = true;
        }
        engine.packed.polarity[c] = polarity.0;
    }
    if params_changed {
        engine.packed.update_segment_friction();
        engine.stepper.invalidate();
    }
    if let Some(inner) = inner
        && inner.is_changed()
    {
        engine.packed.inner = inner.0;
    }
    if let Some(kinds) = kind_tensions
        && kinds.is_changed()
    {
        engine.packed.kind_tensions = kinds.0.clone();
    }
    // Walls come and go as a resource, which change detection does not see.
    engine.packed.walls = walls.map(|w| w.0);
    engine.packed.contact = contact.map(|c| c.0);
}

/// Writes the packed positions and velocities back into the ECS if they are
/// behind (the step loop leaves them in the packed arrays; readers of the world
/// sync first). Bypasses change detection, so `pack` does not copy them back.
pub fn sync_to_ecs(world: &mut World) {
    if !world.get_resource::<Engine>().is_some_and(|e| e.ecs_stale) {
        return;
    }
    let mut nodes = world.query::<(&PackedIndex, &mut Position, &mut Velocity)>();
    world.resource_scope(|world, mut engine: Mut<Engine>| {
        for (i, mut p, mut v) in nodes.iter_mut(world) {
            p.bypass_change_detection().0 = engine.packed.pos[i.0 as usize];
            v.bypass_change_detection().0 = engine.velocity[i.0 as usize];
        }
        engine.ecs_stale = false;
    });
}

/// Writes the packed positions and velocities of `nodes` (packed indices)
/// back into the ECS, for edits that read a few nodes of a world whose other
/// nodes may stay behind. Bypasses change detection, as [`sync_to_ecs`] does.
pub fn sync_nodes_to_ecs(world: &mut World, nodes: &[u32]) {
    if !world.get_resource::<Engine>().is_some_and(|e| e.ecs_stale) {
        return;
    }
    let mut query = world.query::<(&mut Position, &mut Velocity)>();
    world.resource_scope(|world, engine: Mut<Engine>| {
        for &i in nodes {
            let e = engine.node_entities[i as usize];
            if let Ok((mut p, mut v)) = query.get_mut(world, e) {
                p.bypass_change_detection().0 = engine.packed.pos[i as usize];
                v.bypass_change_detection().0 = engine.velocity[i as usize];
            }
        }
    });
}
