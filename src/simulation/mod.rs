//! The library facade: [`Simulation`], one scene's cell network and the step
//! schedule that advances it. The CLI, the editor, the examples and the tests
//! all drive it.
//!
//! A simulation is built from a [`Scene`] (in code or from a RON file), is
//! read through stable node and cell ids ([`Simulation::nodes`],
//! [`Simulation::cells`], [`Simulation::clusters`]) and edited between steps
//! through methods that keep the packed state valid by construction
//! ([`Simulation::set`], [`Simulation::move_nodes`], [`Simulation::add_cell`],
//! [`Simulation::remove_cell`], ...). Force terms beyond the model's own are
//! added with [`Simulation::add_force_term`].
//!
//! ```
//! use cellflow::prelude::*;
//!
//! let mut sim = Simulation::from_scene(&default_scene())?;
//! sim.run_until(0.01, |_| {})?;
//! for cell in sim.cells() {
//!     println!("cell {} at {:?}, moving at {:?}", cell.id, cell.centroid, cell.velocity);
//! }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod edit;
mod read;

pub use edit::EditError;
pub use read::{CellState, ClusterState, EvaluatedState, NodeState, PackedView};

use crate::model::components::NodeId;
use crate::model::edit::spawn_network;
use crate::model::invariants::{TopologyError, check_topology};
use crate::model::resources::{
    ContactRes, IdCounter, InnerTensionRes, KindTensionsRes, Remeshing, Rng, WallsRes,
};
use crate::observe::events::EventLog;
use crate::observe::recorder::Recorder;
use crate::parallel::{StepThreads, ThreadsError};
use crate::physics::terms::ForceTerm;
use crate::random::SplitMix64;
use crate::scene::{Scene, SceneError};
use crate::solver::failure::StepError;
use crate::solver::stability::{ExplicitLimit, explicit_limit};
use crate::solver::stepper::Stepper;
use crate::systems::contact_events::{Hysteresis, RecentSplit};
use crate::systems::engine::{Clock, Engine, pack, rebuild};
use crate::systems::schedule::{
    EvaluationSchedule, StepFeatures, StepSchedule, evaluation_schedule, step_schedule,
};
use bevy_ecs::prelude::*;
use std::path::Path;

pub use crate::systems::remesh::RemeshStats;

/// How many schedules built for other features a simulation keeps.
const SPARE_SCHEDULES: usize = 3;

/// A step schedule, the features it was built for, and the evaluation
/// sub-schedule of an adaptive step.
struct BuiltSchedules {
    features: StepFeatures,
    step: Schedule,
    evaluation: Option<Schedule>,
}

/// One running simulation.
pub struct Simulation {
    world: World,
    schedule: Schedule,
    /// The features `schedule` was built for.
    features: StepFeatures,
    /// The contact list's build count and the topology generation when the
    /// terms' use was last asked.
    asked_at: (u64, u64),
    /// Schedules built before for other features (the oldest first): a
    /// scene whose use of a force term comes and goes (the contact
    /// repulsion, with its candidates) switches back without building them
    /// again, which allocates and costs as much as hundreds of steps.
    spare: Vec<BuiltSchedules>,
    /// The scene the simulation runs: its parameters as last set, and its
    /// initial geometry.
    scene: Scene,
    /// The threads the step runs on.
    threads: StepThreads,
}

impl Simulation {
    /// Builds the simulation of `scene`, after checking every value of it;
    /// the error names the field (and, for a file, the line) and the fix.
    pub fn from_scene(scene: &Scene) -> Result<Self, SceneError> {
        let built = scene.build()?;
        let integrator = scene.integrator.resolve(scene);
        let mut world = World::new();
        world.insert_resource(IdCounter::default());
        let nodes: Vec<(u32, glam::DVec2)> = built.nodes.iter().map(|n| (n.id, n.pos)).collect();
        spawn_network(&mut world, &nodes, &built.cells);
        check_topology(&mut world).map_err(|e| SceneError::at("geometry", e.to_string()))?;
        world.insert_resource(InnerTensionRes(scene.inner_tension));
        world.insert_resource(KindTensionsRes(scene.kind_tensions()));
        if let Some(walls) = scene.walls {
            world.insert_resource(WallsRes(walls));
        }
        world.insert_resource(ContactRes(scene.contact));
        if let Some(remesh) = scene.remesh {
            world.insert_resource(Remeshing(remesh));
        }
        let resume = scene.resume.as_ref();
        world.insert_resource(Rng(SplitMix64(
            resume.map_or(scene.seed, |r| r.random_state),
        )));
        if let Some(r) = resume {
            let mut ids = world.resource_mut::<IdCounter>();
            ids.next_node = ids.next_node.max(r.next_node_id);
            ids.next_cell = ids.next_cell.max(r.next_cell_id);
            world.insert_resource(Hysteresis {
                detached: r.detached.clone(),
                young: r.young.clone(),
                seeded: r.young_seeded,
                recent_splits: r
                    .recent_splits
                    .iter()
                    .map(|(cells, sides, t)| RecentSplit {
                        cells: cells.clone(),
                        sides: *sides,
                        t: *t,
                    })
                    .collect(),
            });
        }
        world.insert_resource(RemeshStats::default());
        world.insert_resource(EventLog::default());
        let t0 = scene.run.start_time;
        world.insert_resource(Recorder {
            interval: scene.run.sample_interval,
            next: resume.map_or(t0 + scene.run.sample_interval, |r| r.next_sample),
            ..Default::default()
        });
        rebuild(&mut world);
        let mut engine = world.resource_mut::<Engine>();
        engine.stepper = Stepper::new(integrator.method, integrator.tolerance);
        engine.clock = Clock {
            t: t0,
            dt: integrator.dt,
            steps: 0,
            carry: 0.0,
        };
        if let Some(r) = resume {
            engine.clock.dt = r.dt;
            engine.clock.steps = r.steps;
            engine.clock.carry = r.clock_carry;
        }
        let features = StepFeatures::of(&world);
        let mut sim = Self {
            world,
            schedule: Schedule::new(StepSchedule),
            features,
            asked_at: (0, 0),
            spare: Vec::new(),
            scene: scene.clone(),
            threads: StepThreads::default(),
        };
        sim.install_schedules(true);
        sim.evaluate_now();
        Ok(sim)
    }

    /// Loads the scene file at `path` and builds its simulation.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self, SceneError> {
        let path = path.as_ref();
        let scene = crate::scene::load(path)?;
        Self::from_scene(&scene).map_err(|e| {
            if e.file.is_empty() {
                e.in_file(path.display().to_string())
            } else {
                e
            }
        })
    }

    /// [`Simulation::add_force_term`], for building a simulation in one expression.
    pub fn with_force_term(mut self, term: impl ForceTerm) -> Self {
        self.add_force_term(term);
        self
    }

    /// Registers `term` after the model's own force terms: from the next step
    /// on its forces act on the nodes (and, if it gives one, its stiffness
    /// enters the implicit step), whenever [`ForceTerm::is_used`] says the
    /// scene uses it.
    pub fn add_force_term(&mut self, term: impl ForceTerm) {
        let mut engine = self.world.resource_mut::<Engine>();
        engine.terms.register(term);
        engine.stepper.invalidate();
        self.install_schedules(true);
        self.evaluate_now();
    }

    /// Advances by one step; on failure the state stays at the last good step
    /// and the error says which step, where, what went wrong and what to change.
    pub fn step(&mut self) -> Result<(), StepError> {
        let nodes = self.engine().packed.pos.len();
        let (schedule, world) = (&mut self.schedule, &mut self.world);
        self.threads.run(nodes, || schedule.run(world));
        // Read before writing: a good step leaves the engine untouched here.
        let engine = self.engine();
        if engine.failure.is_none() {
            if Self::term_use_inputs(engine) != self.asked_at {
                self.check_term_use();
            }
            return Ok(());
        }
        let failed = self.engine_mut().failure.take();
        let engine = self.engine();
        let node_id = |e: Entity| self.world.get::<NodeId>(e).map_or(u32::MAX, |id| id.0);
        failed.map_or(Ok(()), |f| Err(engine.locate(&f, node_id)))
    }

    /// Runs the step on `threads` threads (1: the calling thread only; the
    /// default is one per core). Results are bit-identical whatever the
    /// number: the work is split into pieces fixed by the tissue, which run
    /// in parallel on a pool of threads for tissues of at least
    /// [`PARALLEL_MIN_NODES`](crate::parallel::PARALLEL_MIN_NODES) nodes.
    pub fn set_threads(&mut self, threads: usize) -> Result<(), ThreadsError> {
        self.threads = StepThreads::new(threads)?;
        Ok(())
    }

    /// [`Simulation::set_threads`], for building a simulation in one expression.
    pub fn with_threads(mut self, threads: usize) -> Result<Self, ThreadsError> {
        self.set_threads(threads)?;
        Ok(self)
    }

    /// The number of threads the step runs on.
    pub fn threads(&self) -> usize {
        self.threads.count()
    }

    /// Steps until the simulated time reaches `t_end`, calling `progress` after
    /// every step.
    pub fn run_until(
        &mut self,
        t_end: f64,
        mut progress: impl FnMut(&mut Self),
    ) -> Result<(), StepError> {
        while !self.has_reached(t_end) {
            self.step()?;
            progress(self);
        }
        Ok(())
    }

    /// Whether the simulated time is at `t` or past it, to within half a
    /// step (where [`Simulation::run_until`] stops).
    pub fn has_reached(&self, t: f64) -> bool {
        self.time() >= t - 0.5 * self.dt()
    }

    /// Simulated time.
    pub fn time(&self) -> f64 {
        self.engine().clock.t
    }

    /// Time step (the next step's, when adaptive).
    pub fn dt(&self) -> f64 {
        self.engine().clock.dt
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.engine().clock.steps
    }

    /// The scene the simulation runs: its parameters as last set (see
    /// [`Simulation::set`]) and its initial geometry. [`Simulation::to_scene`]
    /// gives the current state instead.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The topology events (attachments, detachments, neighbour exchanges)
    /// so far, in order.
    pub fn events(&self) -> &EventLog {
        self.world.resource::<EventLog>()
    }

    /// Counts of the splits and collapses remeshing made so far.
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

    /// Runs the topology check on the current state.
    pub fn check_topology(&mut self) -> Result<(), TopologyError> {
        self.sync_world();
        check_topology(&mut self.world)
    }

    /// Estimates the explicit Euler stability limit of the current state (power
    /// iteration on M^-1 H+ and the closed forms per term).
    pub fn explicit_limit(&self) -> ExplicitLimit {
        let state = self.evaluated_state();
        let l_short = self.scene.remesh.map(|r| r.l_short);
        explicit_limit(&state.packed, &self.engine().terms, 60, l_short)
    }

    /// The world, with its positions and velocities brought up to date, for
    /// white-box tests of the systems.
    #[cfg(test)]
    pub(crate) fn synced_world(&mut self) -> &mut World {
        self.sync_world();
        &mut self.world
    }

    /// Applies `edit` to the synced world and catches the packed state up
    /// with it (rebuilding its index when `topology` is set), for tests that
    /// set up states the facade's checked edits refuse.
    #[cfg(test)]
    pub(crate) fn edit_world<R>(
        &mut self,
        topology: bool,
        edit: impl FnOnce(&mut World) -> R,
    ) -> R {
        self.sync_world();
        let result = edit(&mut self.world);
        self.catch_up(topology);
        result
    }

    pub(crate) fn engine(&self) -> &Engine {
        self.world.resource::<Engine>()
    }

    fn engine_mut(&mut self) -> &mut Engine {
        self.world.resource_mut::<Engine>().into_inner()
    }

    /// What a force term's use may change with during a run, besides edits:
    /// the contact list's build count and the topology generation.
    fn term_use_inputs(engine: &Engine) -> (u64, u64) {
        (engine.packed.contacts.builds(), engine.topology_generation)
    }

    /// After a step that rebuilt the contact list or changed the topology:
    /// a force term may depend on the contact candidates
    /// ([`ForceTerm::is_used`]), so the schedule changes if a term's use
    /// did, to one built before for the same features where there is one.
    /// Asks each term, and switches to a spare schedule, without allocating.
    fn check_term_use(&mut self) {
        let engine = self.world.resource::<Engine>();
        self.asked_at = Self::term_use_inputs(engine);
        let uses_now = |features: &StepFeatures| {
            features.terms.len() == engine.terms.len()
                && (engine.terms.iter().zip(&features.terms))
                    .all(|(term, &used)| term.is_used(&engine.packed) == used)
        };
        if uses_now(&self.features) {
            return;
        }
        let current = &self.features;
        let spare = (self.spare.iter())
            .position(|built| built.features.same_but_terms(current) && uses_now(&built.features));
        match spare {
            Some(i) => {
                let built = self.spare.remove(i);
                let previous = self.replace_schedules(built);
                self.spare.push(previous);
            }
            None => self.install_schedules(false),
        }
    }

    /// Builds the step schedule (and the evaluation sub-schedule, when the
    /// integrator evaluates more than once per step) for the features the
    /// scene uses now, unless they are those of the current one or of a
    /// spare one; `force` builds them anyway and drops the spares (the
    /// force terms changed).
    fn install_schedules(&mut self, force: bool) {
        let features = StepFeatures::of(&self.world);
        self.asked_at = Self::term_use_inputs(self.engine());
        if features == self.features && !force {
            self.update_gradient_flow();
            return;
        }
        let spare = (self.spare.iter()).position(|built| built.features == features);
        let built = match spare {
            Some(i) if !force => self.spare.remove(i),
            _ => {
                let terms = self.engine().terms.clone();
                let step = step_schedule(&features, &terms, &mut self.world)
                    .expect("every combination of step features builds (tested)");
                let evaluation = features.adaptive.then(|| {
                    evaluation_schedule(&features, &terms, &mut self.world)
                        .expect("every combination of step features builds (tested)")
                });
                BuiltSchedules {
                    features,
                    step,
                    evaluation,
                }
            }
        };
        let previous = self.replace_schedules(built);
        if force {
            self.spare.clear();
        } else {
            if self.spare.len() == SPARE_SCHEDULES {
                self.spare.remove(0);
            }
            self.spare.push(previous);
        }
    }

    /// Makes `built` the schedules the steps run and returns the ones they
    /// ran before. Moves schedules only, so allocates nothing once the
    /// world holds an evaluation schedule.
    fn replace_schedules(&mut self, built: BuiltSchedules) -> BuiltSchedules {
        let evaluation = match self.features.adaptive {
            true => (self.world.get_resource_mut::<Schedules>())
                .and_then(|mut schedules| schedules.remove(EvaluationSchedule)),
            false => None,
        };
        if let Some(next) = built.evaluation {
            self.world.add_schedule(next);
        }
        let previous = BuiltSchedules {
            features: std::mem::replace(&mut self.features, built.features),
            step: std::mem::replace(&mut self.schedule, built.step),
            evaluation,
        };
        self.update_gradient_flow();
        previous
    }

    /// Whether the step is a gradient flow depends on the rules and terms
    /// in use: asked again whenever they may have changed.
    fn update_gradient_flow(&mut self) {
        let engine = self.engine_mut();
        engine.gradient_flow = engine.is_gradient_flow();
    }

    /// Brings the packed state up to date with edits made to the world (a
    /// rebuild of the packed index after a topology edit, then a copy of the
    /// edited values), the evaluation (geometry, tensions, forces) with the
    /// edit, and the schedule with the features the scene now uses.
    fn catch_up(&mut self, topology: bool) {
        if topology {
            rebuild(&mut self.world);
        }
        self.world
            .run_system_cached(pack)
            .expect("pack's resources exist after a rebuild");
        // Evaluated first: a term's use may depend on the contact list,
        // which the evaluation brings up to date with the edit.
        self.evaluate_now();
        self.install_schedules(false);
    }

    /// Evaluates geometry, tensions and forces at the current positions into
    /// the packed state, which after a step holds those of the step's start
    /// (the next step computes the same again, so results do not change):
    /// for readers of [`Simulation::packed`] such as renderers. Edits do this
    /// themselves.
    pub fn evaluate_now(&mut self) {
        let engine = self.engine_mut();
        engine
            .terms
            .evaluate(&mut engine.packed, &mut engine.forces);
    }

    /// Brings the world's positions and velocities up to date with the
    /// packed ones, before an edit or a check reads them.
    fn sync_world(&mut self) {
        crate::systems::engine::sync_to_ecs(&mut self.world);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::params::{Remesh, TensionRule};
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
        Simulation::from_scene(&scene).expect("default scene builds")
    }

    fn polarity(sim: &Simulation) -> f64 {
        sim.cells()[0].polarity
    }

    /// Switching remeshing on and off takes effect at the next step: the
    /// schedule follows the features the scene uses.
    #[test]
    fn remeshing_switched_live_takes_effect_at_the_next_step() {
        let mut sim = moving_cell();
        sim.step().expect("step");
        assert!(!sim.features.remeshing);
        // Bounds every segment violates: the next step must split them all.
        let everything = Remesh {
            l_long: 1e-3,
            l_short: 1e-4,
        };
        sim.set_parameters(&Scene {
            remesh: Some(everything),
            ..sim.scene().clone()
        })
        .expect("valid bounds");
        let nodes = sim.packed().state.pos.len();
        sim.step().expect("step");
        assert!(sim.remesh_stats().splits >= nodes as u64);
        assert!(sim.packed().state.pos.len() > nodes);
        sim.set_parameters(&Scene {
            remesh: None,
            ..sim.scene().clone()
        })
        .expect("no remeshing");
        let splits = sim.remesh_stats().splits;
        let nodes = sim.packed().state.pos.len();
        sim.step().expect("step");
        assert_eq!(sim.remesh_stats().splits, splits);
        assert_eq!(sim.packed().state.pos.len(), nodes);
    }

    /// A cell switched to the aligning rule (here with rotational noise, since
    /// a round cell's velocity already follows its polarity) changes its
    /// polarity from the next step on; switched back, its polarity stays.
    #[test]
    fn alignment_switched_live_takes_effect_at_the_next_step() {
        let mut sim = moving_cell();
        sim.step().expect("step");
        let before = polarity(&sim);
        assert!(!sim.features.aligning);
        let noisy = TensionRule::Aligning {
            gamma0: 1.0,
            a: 0.1,
            tau: 1.0,
            noise: 10.0,
        };
        let set_rule = |sim: &mut Simulation, rule| {
            let scene = Scene {
                tension: rule,
                ..sim.scene().clone()
            };
            sim.set_parameters(&scene).expect("valid rule");
        };
        set_rule(&mut sim, noisy);
        sim.step().expect("step");
        let turned = polarity(&sim);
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
        assert_eq!(polarity(&sim), turned);
    }
}
