//! `Simulation`: a World holding one scene's cell network and the step schedule
//! that advances it. The CLI, the tests and the editor all drive this.

use super::engine::{Clock, Engine, pack, rebuild, sync_to_ecs};
use super::remesh::RemeshStats;
use super::schedule::{StepFeatures, StepSchedule, evaluation_schedule, step_schedule};
use crate::model::components::NodeId;
use crate::model::edit::{CellSpawn, spawn_network};
use crate::model::invariants::{TopologyError, check_topology};
use crate::model::resources::{IdCounter, InnerTensionRes, Remeshing, Rng, WallsRes};
use crate::observe::recorder::Recorder;
use crate::physics::packed::Packed;
use crate::physics::params::{InnerTension, Walls};
use crate::physics::terms::Forces;
use crate::random::SplitMix64;
use crate::solver::Method;
use crate::solver::failure::StepError;
use crate::solver::stability::{ExplicitLimit, explicit_limit};
use crate::solver::stepper::Stepper;
use bevy_ecs::prelude::*;
use glam::DVec2;

/// Everything needed to start a simulation, resolved from a scene.
#[derive(Clone, Debug, PartialEq)]
pub struct Setup {
    /// Nodes as (stable id, position).
    pub nodes: Vec<(u32, DVec2)>,
    /// Cells with their rings (indices into `nodes`) and per-cell data.
    pub cells: Vec<CellSpawn>,
    /// Tension convention of shared segments.
    pub inner: InnerTension,
    /// Walls, if any.
    pub walls: Option<Walls>,
    /// Remeshing lengths, if remeshing is on.
    pub remesh: Option<Remeshing>,
    /// Time step (the first step when adaptive).
    pub dt: f64,
    /// Integration method.
    pub method: Method,
    /// Adaptive tolerance per step in length units (None = fixed dt).
    pub tolerance: Option<f64>,
    /// Simulated time at the start.
    pub t0: f64,
    /// Seed of the polarity noise.
    pub seed: u64,
    /// Time between recorded samples.
    pub sample_interval: f64,
}

/// A copy of a simulation's state with its geometry, tensions and forces
/// evaluated at the current positions.
#[derive(Clone, Debug)]
pub struct EvaluatedState {
    /// Positions, topology, coefficients, geometry and tensions.
    pub packed: Packed,
    /// Forces and energies.
    pub forces: Forces,
}

/// A read-only view of a simulation's packed arrays.
#[derive(Clone, Copy, Debug)]
pub struct PackedView<'a> {
    /// Positions, topology, coefficients, and the geometry and tensions of
    /// the last evaluation (the start of the last step, or the last sample).
    pub state: &'a Packed,
    /// Node velocities of the last step.
    pub velocity: &'a [DVec2],
    /// Forces and energies of the last evaluation.
    pub forces: &'a Forces,
    /// The stable id of each packed cell.
    pub cell_ids: &'a [u32],
    /// Changes whenever the packed topology does.
    pub topology_generation: u64,
}

/// One running simulation.
pub struct Simulation {
    world: World,
    schedule: Schedule,
    /// The features `schedule` was built for.
    features: StepFeatures,
    /// Edits made through [`Simulation::world_mut`] that the next step must
    /// catch up with.
    pending: PendingEdits,
}

/// What was edited from outside the step schedule since the last step.
#[derive(Clone, Copy, Debug, Default)]
struct PendingEdits {
    /// The world was handed out for editing: values may have changed.
    world: bool,
    /// The topology was edited: the packed index must be rebuilt.
    topology: bool,
}

impl Simulation {
    /// Spawns the network and resources of `setup`; fails if the topology is invalid.
    pub fn new(setup: &Setup) -> Result<Self, TopologyError> {
        let mut world = World::new();
        world.insert_resource(IdCounter::default());
        spawn_network(&mut world, &setup.nodes, &setup.cells);
        check_topology(&mut world)?;
        world.insert_resource(InnerTensionRes(setup.inner));
        if let Some(walls) = setup.walls {
            world.insert_resource(WallsRes(walls));
        }
        if let Some(remesh) = setup.remesh {
            world.insert_resource(remesh);
        }
        world.insert_resource(Rng(SplitMix64(setup.seed)));
        world.insert_resource(RemeshStats::default());
        world.insert_resource(Recorder {
            interval: setup.sample_interval,
            next: setup.t0 + setup.sample_interval,
            ..Default::default()
        });
        rebuild(&mut world);
        let mut engine = world.resource_mut::<Engine>();
        engine.stepper = Stepper::new(setup.method, setup.tolerance);
        engine.clock = Clock {
            t: setup.t0,
            dt: setup.dt,
            steps: 0,
        };
        let features = StepFeatures::of(&world);
        let mut sim = Self {
            world,
            schedule: Schedule::new(StepSchedule),
            features,
            pending: PendingEdits::default(),
        };
        sim.install_schedules(true);
        Ok(sim)
    }

    /// Builds the step schedule (and the evaluation sub-schedule, when the
    /// integrator evaluates more than once per step) for the features the
    /// scene uses now, unless they are those of the current one; `force`
    /// builds them anyway.
    fn install_schedules(&mut self, force: bool) {
        let features = StepFeatures::of(&self.world);
        let terms = self.world.resource::<Engine>().terms.clone();
        let mut engine = self.world.resource_mut::<Engine>();
        engine.gradient_flow = engine.is_gradient_flow();
        if features == self.features && !force {
            return;
        }
        self.schedule = step_schedule(&features, &terms, &mut self.world)
            .expect("every combination of step features builds (tested)");
        if features.adaptive {
            let evaluation = evaluation_schedule(&features, &terms, &mut self.world)
                .expect("every combination of step features builds (tested)");
            self.world.add_schedule(evaluation);
        }
        self.features = features;
    }

    /// Advances by one step; on failure the state stays at the last good step.
    pub fn step(&mut self) -> Result<(), StepError> {
        if self.pending.world {
            self.catch_up_with_edits();
        }
        self.schedule.run(&mut self.world);
        // Read before writing: a good step leaves the engine untouched here.
        if self.world.resource::<Engine>().failure.is_none() {
            return Ok(());
        }
        let failed = self.world.resource_mut::<Engine>().failure.take();
        let engine = self.world.resource::<Engine>();
        let node_id = |e: Entity| self.world.get::<NodeId>(e).map_or(u32::MAX, |id| id.0);
        failed.map_or(Ok(()), |f| Err(engine.locate(&f, node_id)))
    }

    /// Steps until the simulated time reaches `t_end`, calling `progress` after
    /// every step.
    pub fn run_until(
        &mut self,
        t_end: f64,
        mut progress: impl FnMut(&mut Self),
    ) -> Result<(), StepError> {
        while self.time() < t_end - 0.5 * self.dt() {
            self.step()?;
            progress(self);
        }
        Ok(())
    }

    /// Simulated time.
    pub fn time(&self) -> f64 {
        self.engine().clock.t
    }

    /// Time step.
    pub fn dt(&self) -> f64 {
        self.engine().clock.dt
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.engine().clock.steps
    }

    /// The packed arrays of the current state, for kernels, renderers and
    /// benchmarks. Packed indices change whenever the topology does (every
    /// remesh event renumbers some nodes and segments); the node and cell
    /// ids of the facade's reads do not.
    pub fn packed(&self) -> PackedView<'_> {
        let engine = self.engine();
        PackedView {
            state: &engine.packed,
            velocity: &engine.velocity,
            forces: &engine.forces,
            cell_ids: &engine.cell_ids,
            topology_generation: engine.topology_generation,
        }
    }

    pub(crate) fn engine(&self) -> &Engine {
        self.world.resource::<Engine>()
    }

    /// Remesh event counts.
    pub fn remesh_stats(&self) -> RemeshStats {
        self.world
            .get_resource::<RemeshStats>()
            .copied()
            .unwrap_or_default()
    }

    /// Recorded samples.
    pub fn recorder(&self) -> &Recorder {
        self.world.resource::<Recorder>()
    }

    /// Recorded samples, to drain while running.
    pub fn recorder_mut(&mut self) -> Mut<'_, Recorder> {
        self.world.resource_mut::<Recorder>()
    }

    /// The world, for editing and inspection. Mark topology edits with
    /// [`Simulation::topology_changed`].
    pub fn world_mut(&mut self) -> &mut World {
        sync_to_ecs(&mut self.world);
        self.pending.world = true;
        &mut self.world
    }

    /// Tells the engine that the topology was edited, so the next step rebuilds
    /// the packed index.
    pub fn topology_changed(&mut self) {
        self.pending = PendingEdits {
            world: true,
            topology: true,
        };
    }

    /// Brings the packed arrays up to date with the edits made through the
    /// world (a rebuild after a topology edit, then a copy of the edited
    /// values), and the schedule with the features the scene now uses.
    fn catch_up_with_edits(&mut self) {
        if self.pending.topology {
            rebuild(&mut self.world);
        }
        self.pending = PendingEdits::default();
        self.world
            .run_system_cached(pack)
            .expect("pack's resources exist after a rebuild");
        self.install_schedules(false);
    }

    /// Runs the topology check on the current state.
    pub fn check_topology(&mut self) -> Result<(), TopologyError> {
        check_topology(self.world_mut())
    }

    /// A copy of the current state evaluated: geometry, tensions, forces and
    /// energies of the current positions.
    pub fn evaluated_state(&self) -> EvaluatedState {
        let engine = self.engine();
        let (mut packed, mut forces) = (engine.packed.clone(), engine.forces.clone());
        engine.terms.evaluate(&mut packed, &mut forces);
        EvaluatedState { packed, forces }
    }

    /// Estimates the explicit Euler stability limit of the current state (power
    /// iteration on M^-1 H+ and the closed forms per term).
    pub fn explicit_limit(&self) -> ExplicitLimit {
        let state = self.evaluated_state();
        let l_short = self.world.get_resource::<Remeshing>().map(|r| r.l_short);
        explicit_limit(&state.packed, &self.engine().terms, 60, l_short)
    }

    /// Switches the integrator for the next steps (live edits in the editor).
    pub fn set_integrator(&mut self, method: Method, tolerance: Option<f64>) {
        let mut engine = self.world.resource_mut::<Engine>();
        if engine.stepper.method != method || engine.stepper.tolerance != tolerance {
            engine.stepper = Stepper::new(method, tolerance);
            self.pending.world = true;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::components::{Polarity, Tension};
    use crate::physics::params::TensionRule;
    use crate::run::setup::simulation_from_scene;
    use crate::scene::{Geometry, default_scene};

    /// A round cell moving under the polar rule, without remeshing.
    fn moving_cell() -> Simulation {
        let mut scene = default_scene();
        scene.geometry = Geometry::Circle {
            radius: 1.0,
            segment_length: 0.2,
            center: (0.0, 0.0),
        };
        scene.remesh = None;
        simulation_from_scene(&scene).expect("default scene builds")
    }

    fn polarity(sim: &mut Simulation) -> f64 {
        let world = sim.world_mut();
        world
            .query::<&Polarity>()
            .single(world)
            .expect("one cell")
            .0
    }

    /// Switching remeshing on and off through the world takes effect at the
    /// next step: the schedule follows the features the scene uses.
    #[test]
    fn remeshing_switched_live_takes_effect_at_the_next_step() {
        let mut sim = moving_cell();
        sim.step().expect("step");
        assert!(!sim.features.remeshing);
        // Bounds every segment violates: the next step must split them all.
        sim.world_mut().insert_resource(Remeshing {
            l_long: 1e-3,
            l_short: 1e-4,
        });
        let nodes = sim.engine().packed.pos.len();
        sim.step().expect("step");
        assert!(sim.remesh_stats().splits >= nodes as u64);
        assert!(sim.engine().packed.pos.len() > nodes);
        sim.world_mut().remove_resource::<Remeshing>();
        let splits = sim.remesh_stats().splits;
        let nodes = sim.engine().packed.pos.len();
        sim.step().expect("step");
        assert_eq!(sim.remesh_stats().splits, splits);
        assert_eq!(sim.engine().packed.pos.len(), nodes);
    }

    /// A cell switched to the aligning rule (here with rotational noise, since
    /// a round cell's velocity already follows its polarity) changes its
    /// polarity from the next step on; switched back, its polarity stays.
    #[test]
    fn alignment_switched_live_takes_effect_at_the_next_step() {
        let mut sim = moving_cell();
        sim.step().expect("step");
        let before = polarity(&mut sim);
        assert!(!sim.features.aligning);
        let set_rule = |sim: &mut Simulation, rule: TensionRule| {
            let world = sim.world_mut();
            world
                .query::<&mut Tension>()
                .single_mut(world)
                .expect("one cell")
                .0 = rule;
        };
        let noisy = TensionRule::Aligning {
            gamma0: 1.0,
            a: 0.1,
            tau: 1.0,
            noise: 10.0,
        };
        set_rule(&mut sim, noisy);
        sim.step().expect("step");
        let turned = polarity(&mut sim);
        // One kick has a standard deviation of sqrt(2 D dt) = 0.045.
        assert!(
            (turned - before).abs() > 1e-4,
            "polarity {turned} did not move from {before}"
        );
        set_rule(
            &mut sim,
            TensionRule::Polar {
                gamma0: 1.0,
                a: 0.1,
            },
        );
        sim.step().expect("step");
        assert_eq!(polarity(&mut sim), turned);
    }
}
