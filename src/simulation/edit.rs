//! Editing a simulation between steps: parameters by dotted path or from a
//! whole scene, node positions and polarities by stable id, cells drawn,
//! stamped or removed, and the current state written back as a scene. Every
//! edit leaves the packed state, the schedule and the evaluation of the
//! current positions up to date before it returns, and an edit that is
//! refused changes nothing.

use super::Simulation;
use crate::model::components::{Cell, Kind, Mechanics, NodeId, Polarity, Position, Tension};
use crate::model::draw::{DrawRefusal, DrawnCell, add_cell, delete_cell, spawn_cluster};
use crate::model::resources::{
    ContactRes, IdCounter, InnerTensionRes, KindTensionsRes, Remeshing, Rng, WallsRes,
};
use crate::observe::events::EventLog;
use crate::observe::recorder::Recorder;
use crate::scene::{CellOverride, ExplicitCell, Geometry, Resume, Scene, SceneError};
use crate::solver::stepper::Stepper;
use crate::systems::contact_events::Hysteresis;
use crate::systems::remesh::RemeshStats;
use bevy_ecs::prelude::*;
use glam::DVec2;

/// Why an edit was refused; the simulation is left as it was.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum EditError {
    /// No node has this id.
    #[error("there is no node with id {0}")]
    NoNode(u32),
    /// No cell has this id.
    #[error("there is no cell with id {0}")]
    NoCell(u32),
    /// The edit would break the topology, the outline is unusable, or a new
    /// cell would overlap an existing one ([`DrawRefusal::Overlaps`]).
    #[error(transparent)]
    Refused(#[from] DrawRefusal),
}

impl Simulation {
    /// Sets the scene value at dotted `path` (the paths of scene files and
    /// `--set`: `params.mu`, `tension.a`, `cells[0].k`, `walls.d`,
    /// `integrator.dt`, ...) from its text `value`, validated as a scene file
    /// would be, and applies it from the next step on. The initial state
    /// (`geometry`, `run.start_time`, `seed`, polarities) cannot change live:
    /// build a new simulation from the scene for that. On error nothing
    /// changes.
    ///
    /// ```
    /// # use cellflow::prelude::*;
    /// let mut sim = Simulation::from_scene(&default_scene())?;
    /// sim.set("params.mu", "0.1")?;
    /// assert_eq!(sim.scene().params.mu, 0.1);
    /// assert!(sim.set("params.mu", "-1").is_err());
    /// # Ok::<(), SceneError>(())
    /// ```
    pub fn set(&mut self, path: &str, value: &str) -> Result<(), SceneError> {
        let mut scene = self.scene.clone();
        scene.set(path, value)?;
        let initial = |s: &Scene| {
            let polarities: Vec<_> = s.cells.iter().map(|c| (c.id, c.polarity)).collect();
            (
                s.geometry.clone(),
                s.run.start_time,
                s.seed,
                s.polarity,
                polarities,
            )
        };
        if initial(&scene) != initial(&self.scene) {
            return Err(SceneError::at(
                path,
                format!(
                    "`{path}` belongs to the initial state, which a running simulation has left"
                ),
            )
            .help("set it in the scene and build a new simulation (Simulation::from_scene)"));
        }
        self.set_parameters(&scene)
    }

    /// Takes every parameter of `scene` (coefficients and their per-cell
    /// overrides, tension rules, the inner-boundary convention, walls,
    /// remeshing, the integrator, the run settings and expectations), checked
    /// as a scene file would be, from the next step on; its initial state
    /// (geometry, start time, seed, polarities) is ignored. On error nothing
    /// changes.
    pub fn set_parameters(&mut self, scene: &Scene) -> Result<(), SceneError> {
        scene.validate()?;
        let integrator_changed = scene.integrator != self.scene.integrator;
        let mut next = scene.clone();
        next.geometry = self.scene.geometry.clone();
        next.run.start_time = self.scene.run.start_time;
        next.seed = self.scene.seed;
        self.scene = next;
        self.apply_parameters(integrator_changed);
        Ok(())
    }

    /// Copies the scene's parameters into the world and the engine. Unchanged
    /// values are not touched, so change detection repacks only what changed.
    fn apply_parameters(&mut self, integrator_changed: bool) {
        let scene = self.scene.clone();
        let world = &mut self.world;
        let mut cells = world.query::<(
            Entity,
            &Cell,
            &mut Mechanics,
            &mut Tension,
            Option<&mut Kind>,
        )>();
        let mut kindless = Vec::new();
        for (e, cell, mut mechanics, mut tension, kind) in cells.iter_mut(world) {
            let o = scene.cells.iter().find(|o| o.id == cell.id);
            let params = o.map_or(scene.params, |o| o.apply(scene.params));
            mechanics.set_if_neq(Mechanics(params));
            tension.set_if_neq(Tension(scene.cell_rule(o)));
            let k = Kind(scene.kind_index(o));
            match kind {
                Some(mut kind) => {
                    kind.set_if_neq(k);
                }
                None => kindless.push((e, k)),
            }
        }
        for (e, k) in kindless {
            world.entity_mut(e).insert(k);
        }
        if let Some(mut inner) = world.get_resource_mut::<InnerTensionRes>() {
            inner.set_if_neq(InnerTensionRes(scene.inner_tension));
        }
        let kinds = KindTensionsRes(scene.kind_tensions());
        match world.get_resource_mut::<KindTensionsRes>() {
            Some(mut res) => {
                res.set_if_neq(kinds);
            }
            None => world.insert_resource(kinds),
        }
        match scene.walls {
            Some(w) => world.insert_resource(WallsRes(w)),
            None => drop(world.remove_resource::<WallsRes>()),
        }
        world.insert_resource(ContactRes(scene.contact));
        match scene.remesh {
            Some(r) => world.insert_resource(Remeshing(r)),
            None => drop(world.remove_resource::<Remeshing>()),
        }
        world
            .resource_mut::<crate::observe::recorder::Recorder>()
            .interval = scene.run.sample_interval;
        if integrator_changed {
            let integrator = scene.integrator.resolve(&scene);
            let engine = self.engine_mut();
            engine.clock.dt = integrator.dt;
            let stepper = &engine.stepper;
            if stepper.method != integrator.method || stepper.tolerance != integrator.tolerance {
                engine.stepper = Stepper::new(integrator.method, integrator.tolerance);
            }
        }
        self.catch_up(false);
    }

    /// Moves each node of `moves` (by stable id) to its new position, from
    /// the next step on. Refused if an id is unknown.
    pub fn move_nodes(
        &mut self,
        moves: impl IntoIterator<Item = (NodeId, DVec2)>,
    ) -> Result<(), EditError> {
        self.sync_world();
        let mut targets: Vec<(NodeId, DVec2)> = moves.into_iter().collect();
        let mut nodes = self.world.query::<(&NodeId, &mut Position)>();
        targets.sort_by_key(|m| m.0);
        let mut known: Vec<NodeId> = nodes.iter(&self.world).map(|(id, _)| *id).collect();
        known.sort_unstable();
        if let Some(&(missing, _)) = targets
            .iter()
            .find(|(id, _)| known.binary_search(id).is_err())
        {
            return Err(EditError::NoNode(missing.0));
        }
        for (id, mut position) in nodes.iter_mut(&mut self.world) {
            if let Ok(k) = targets.binary_search_by_key(id, |m| m.0) {
                position.0 = targets[k].1;
            }
        }
        self.catch_up(false);
        Ok(())
    }

    /// Sets the polarity angle (radians, 0 = +x) of cell `id`.
    pub fn set_polarity(&mut self, id: u32, angle: f64) -> Result<(), EditError> {
        let cell = self.cell_entity(id)?;
        self.world.entity_mut(cell).insert(Polarity(angle));
        self.catch_up(false);
        Ok(())
    }

    /// Adds a cell with the scene's default coefficients, rule and polarity
    /// inside the closed outline `outline` (counter-clockwise or not; it is
    /// resampled to segments of about `segment_length`). Free boundary nodes
    /// of cells it touches snap, so that the new cell shares a boundary with
    /// them; refused, changing nothing, if the cell so snapped would still
    /// overlap an existing cell ([`DrawRefusal::Overlaps`] with its id).
    /// Returns the new cell's id.
    pub fn add_cell(&mut self, outline: &[DVec2], segment_length: f64) -> Result<u32, EditError> {
        let outline = crate::model::draw::prepare_outline(outline, segment_length)?;
        let cell = self.new_cell_data();
        self.sync_world();
        let entity = add_cell(&mut self.world, &outline, segment_length, cell)?;
        let id = self.world.get::<Cell>(entity).expect("the new cell").id;
        self.catch_up(true);
        Ok(id)
    }

    /// Adds a cluster of cells with the scene's defaults: the CCW `rings` of
    /// indices into `nodes`, adjacent rings sharing their common nodes.
    /// Refused if it overlaps an existing cell. Returns the new cells' ids.
    pub fn add_cluster(
        &mut self,
        nodes: &[DVec2],
        rings: &[Vec<usize>],
    ) -> Result<Vec<u32>, EditError> {
        let cell = self.new_cell_data();
        self.sync_world();
        let entities = spawn_cluster(&mut self.world, nodes, rings, cell)?;
        let ids = entities
            .iter()
            .map(|&e| self.world.get::<Cell>(e).expect("a new cell").id)
            .collect();
        self.catch_up(true);
        Ok(ids)
    }

    /// Removes cell `id`: its own nodes and segments go, the boundary it
    /// shared stays with its neighbours. Refused if what is left would break
    /// the topology.
    pub fn remove_cell(&mut self, id: u32) -> Result<(), EditError> {
        let cell = self.cell_entity(id)?;
        self.sync_world();
        delete_cell(&mut self.world, cell)?;
        self.catch_up(true);
        Ok(())
    }

    /// The current state as a scene: the parameters as last set, explicit
    /// geometry with the current node positions and stable ids, each cell's
    /// current polarity, and the start time set to now (the run's length
    /// kept), so that loading it continues the run.
    pub fn to_scene(&self) -> Scene {
        let mut nodes: Vec<(u32, f64, f64)> = self
            .nodes()
            .iter()
            .map(|n| (n.id.0, n.position.x, n.position.y))
            .collect();
        nodes.sort_by_key(|n| n.0);
        let cells = self.cells();
        let mut out = self.scene.clone();
        for cell in &cells {
            let polarity = Some(cell.polarity);
            match out.cells.iter_mut().find(|o| o.id == cell.id) {
                Some(o) => o.polarity = polarity,
                None => out.cells.push(CellOverride {
                    id: cell.id,
                    polarity,
                    ..Default::default()
                }),
            }
        }
        out.cells.sort_by_key(|o| o.id);
        let cells = cells.into_iter().map(|c| ExplicitCell {
            id: c.id,
            nodes: c.ring.iter().map(|n| n.0).collect(),
        });
        out.geometry = Geometry::Explicit {
            nodes,
            cells: cells.collect(),
        };
        let t = self.time();
        out.run.start_time = t;
        out.run.t_end = t + (self.scene.run.t_end - self.scene.run.start_time);
        out.run.measure_from = None;
        out.resume = None;
        out
    }

    /// [`Simulation::to_scene`] with the run's state beyond the geometry
    /// ([`Resume`]: the step count, the next dt, the clock's round-off, the
    /// random stream, the sampling phase, the id counters and the adhesion
    /// hysteresis): a run continued from it (`final.ron`) takes the steps
    /// the uninterrupted run would have taken.
    pub fn to_checkpoint(&self) -> Scene {
        let mut out = self.to_scene();
        // A run stopped before its end continues to it, measured over the
        // window it would have had.
        let run = &self.scene.run;
        if self.time() < run.t_end {
            out.run.t_end = run.t_end;
            let from = run.measure_start();
            out.run.measure_from = (from >= self.time()).then_some(from);
        }
        let clock = self.engine().clock;
        let ids = self
            .world
            .get_resource::<IdCounter>()
            .copied()
            .unwrap_or_default();
        let hysteresis = self
            .world
            .get_resource::<Hysteresis>()
            .cloned()
            .unwrap_or_default();
        out.resume = Some(Resume {
            steps: clock.steps,
            dt: clock.dt,
            clock_carry: clock.carry,
            random_state: self.world.resource::<Rng>().0.0,
            next_sample: self.recorder().next,
            next_node_id: ids.next_node,
            next_cell_id: ids.next_cell,
            detached: hysteresis.detached,
            young: hysteresis.young,
            young_seeded: hysteresis.seeded,
            recent_splits: hysteresis
                .recent_splits
                .into_iter()
                .map(|r| (r.cells, r.sides, r.t))
                .collect(),
        });
        out
    }

    /// Rebuilds this simulation from its own checkpoint
    /// ([`Simulation::to_checkpoint`]), keeping its samples, event log and
    /// remesh counts. Remeshing patches the packed arrays in place, so after
    /// an edit they hold the nodes and segments in another order than a
    /// simulation built afresh, and sums round differently; renewed, the
    /// state is exactly the one a run continued from `final.ron` starts
    /// from. Headless runs renew at every sample after a topology change, so
    /// a run split at a sample time continues bit for bit. Force terms added
    /// with [`Simulation::add_force_term`] are not carried over.
    pub fn renew(&mut self) -> Result<(), SceneError> {
        let mut renewed = Simulation::from_scene(&self.to_checkpoint())?;
        let events = std::mem::take(&mut *self.world.resource_mut::<EventLog>());
        let remesh = *self.world.resource::<RemeshStats>();
        let recorder = std::mem::take(&mut *self.world.resource_mut::<Recorder>());
        renewed.world.insert_resource(events);
        renewed.world.insert_resource(remesh);
        renewed.world.insert_resource(recorder);
        renewed.scene = std::mem::take(&mut self.scene);
        renewed.threads = self.threads.clone();
        *self = renewed;
        Ok(())
    }

    /// The entity of cell `id`.
    fn cell_entity(&mut self, id: u32) -> Result<Entity, EditError> {
        let mut cells = self.world.query::<(Entity, &Cell)>();
        cells
            .iter(&self.world)
            .find(|(_, c)| c.id == id)
            .map(|(e, _)| e)
            .ok_or(EditError::NoCell(id))
    }

    /// What a new cell starts with: the scene's default coefficients, rule
    /// and polarity.
    fn new_cell_data(&self) -> DrawnCell {
        DrawnCell {
            params: self.scene.params,
            tension: self.scene.tension,
            polarity: self.scene.polarity,
        }
    }
}
