//! The step schedule: named system sets chained in the order of the physics,
//!
//! ```text
//! MeasureGeometry -> Tensions -> ForceTerms -> AssembleFriction -> Integrate
//!     -> CheckDivergence -> Polarity -> TopologyEvents -> Observe
//! ```
//!
//! single-threaded and deterministic. The schedule is built for the features
//! of the scene ([`StepFeatures`]: the tension rule families, the force terms
//! and the integrator it uses, polarity alignment, remeshing) and rebuilt when
//! an edit changes them, so nothing the scene does not use is scheduled. The
//! three evaluation sets also make up [`EvaluationSchedule`], the sub-schedule
//! that adaptive step doubling runs to evaluate the state at the midpoint of
//! a step (as avian runs its substep schedule from one system).

use super::contact_events::{adhesion_events_due, contact_events};
use super::engine::Engine;
use super::evaluate::{family_tensions, force_term, inner_tension, measure};
use super::integrate::{
    assemble_friction, assemble_implicit, check_divergence, integrate_adaptive, integrate_fixed,
    step_succeeded,
};
use super::polarity::align_polarity;
use super::remesh::remesh;
use crate::model::resources::Remeshing;
use crate::observe::recorder::{record, sample_due};
use crate::physics::params::{InnerTension, TensionRule};
use crate::physics::tension::TensionFamily;
use crate::physics::terms::ForceTerms;
use crate::solver::Method;
use bevy_ecs::prelude::*;
use bevy_ecs::schedule::{
    LogLevel, ScheduleBuildError, ScheduleBuildSettings, ScheduleLabel, SingleThreadedExecutor,
};

/// Label of the schedule that advances the simulation by one step.
#[derive(ScheduleLabel, Debug, Clone, PartialEq, Eq, Hash)]
pub struct StepSchedule;

/// Label of the sub-schedule that evaluates the state at the current
/// positions (geometry, tensions, forces): run by integrators that evaluate
/// more than once per step.
#[derive(ScheduleLabel, Debug, Clone, PartialEq, Eq, Hash)]
pub struct EvaluationSchedule;

/// The sets of a step, in the order they run.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum StepSystems {
    /// Segment, cell and cluster geometry from the positions.
    MeasureGeometry,
    /// Segment tensions: one system per tension rule family used, then the
    /// inner-boundary convention.
    Tensions,
    /// Forces and energies: one system per used force term, in registration order.
    ForceTerms,
    /// The integrator's operator (friction, or friction plus stiffness).
    AssembleFriction,
    /// The step itself.
    Integrate,
    /// The divergence checks: the step is accepted or the last good state restored.
    CheckDivergence,
    /// Polarity dynamics (velocity alignment).
    Polarity,
    /// Edits of the topology (remeshing), patching the packed state.
    TopologyEvents,
    /// Recording the observables.
    Observe,
}

/// Orders the systems inside the sets that hold several: the tension
/// families, the inner convention after them, and the force terms.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum Slot {
    Family(usize),
    Inner,
    Term(usize),
}

/// The systems that run only after an accepted step.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
struct AfterAcceptedStep;

/// What a step schedule is built for.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StepFeatures {
    /// The tension rule families some cell uses, in evaluation order.
    pub families: Vec<TensionFamily>,
    /// Whether the inner-boundary convention fixes the shared segments' tension.
    pub fixed_inner: bool,
    /// Whether the scene uses each registered force term.
    pub terms: Vec<bool>,
    /// The integration method.
    pub method: Method,
    /// Whether the step is adaptive (step doubling).
    pub adaptive: bool,
    /// Some cell aligns its polarity with its velocity.
    pub aligning: bool,
    /// The scene remeshes.
    pub remeshing: bool,
    /// Adhesion events (attachment, detachment, neighbour exchange) are on.
    pub adhesion_events: bool,
}

impl StepFeatures {
    /// Whether `self` and `other` differ at most in the force terms' use.
    pub fn same_but_terms(&self, other: &Self) -> bool {
        // Taken apart field by field, so that a new feature is compared too.
        let Self {
            families,
            fixed_inner,
            terms: _,
            method,
            adaptive,
            aligning,
            remeshing,
            adhesion_events,
        } = self;
        *families == other.families
            && *fixed_inner == other.fixed_inner
            && *method == other.method
            && *adaptive == other.adaptive
            && *aligning == other.aligning
            && *remeshing == other.remeshing
            && *adhesion_events == other.adhesion_events
    }

    /// The features the scene in `world` uses now (after its packed arrays
    /// caught up with the last edits).
    pub fn of(world: &World) -> Self {
        let engine = world.resource::<Engine>();
        let packed = &engine.packed;
        Self {
            families: TensionFamily::ALL
                .into_iter()
                .filter(|&f| packed.uses_family(f))
                .collect(),
            fixed_inner: packed.inner != InnerTension::SumOfRules,
            terms: engine.terms.used(packed),
            method: engine.stepper.method,
            adaptive: engine.stepper.tolerance.is_some(),
            aligning: packed
                .rules
                .iter()
                .any(|r| matches!(r, TensionRule::Aligning { .. })),
            remeshing: world.contains_resource::<Remeshing>(),
            // Every adhesion event involves two cells, and only edits add
            // cells (and reinstall the schedule).
            adhesion_events: packed.contact.is_some_and(|c| c.has_events())
                && packed.topo.cell_count() >= 2,
        }
    }
}

/// A single-threaded schedule that fails to build on any ambiguity.
fn deterministic(label: impl ScheduleLabel) -> Schedule {
    let mut schedule = Schedule::new(label);
    schedule.set_executor(SingleThreadedExecutor::new());
    schedule.set_build_settings(ScheduleBuildSettings {
        ambiguity_detection: LogLevel::Error,
        ..Default::default()
    });
    // No system of a step defers commands, so none are applied after it:
    // that pass visits every system of every step.
    schedule.set_apply_final_deferred(false);
    schedule
}

/// Adds the evaluation sets (MeasureGeometry -> Tensions -> ForceTerms) with
/// the systems `features` needs, the force terms taken from `terms`.
fn add_evaluation(schedule: &mut Schedule, features: &StepFeatures, terms: &ForceTerms) {
    use StepSystems::*;
    schedule.configure_sets((MeasureGeometry, Tensions, ForceTerms).chain());
    schedule.add_systems(measure.in_set(MeasureGeometry));
    let mut slots = Vec::new();
    for (k, &family) in features.families.iter().enumerate() {
        schedule.add_systems(family_tensions(family).in_set(Slot::Family(k)));
        slots.push((Slot::Family(k), Tensions));
    }
    if features.fixed_inner {
        schedule.add_systems(inner_tension.in_set(Slot::Inner));
        slots.push((Slot::Inner, Tensions));
    }
    let used = terms.iter().zip(&features.terms).enumerate();
    for (k, (term, _)) in used.filter(|(_, (_, used))| **used) {
        schedule.add_systems(force_term(k, term.clone()).in_set(Slot::Term(k)));
        slots.push((Slot::Term(k), ForceTerms));
    }
    for (i, &(slot, set)) in slots.iter().enumerate() {
        match i.checked_sub(1).map(|j| slots[j]) {
            Some((previous, same)) if same == set => {
                schedule.configure_sets(slot.in_set(set).after(previous))
            }
            _ => schedule.configure_sets(slot.in_set(set)),
        };
    }
}

/// Builds and initialises the step schedule for `features` with the force
/// terms `terms`. After a failed step nothing after `CheckDivergence` runs
/// but sampling, which a step that left the clock where it was never makes due.
pub fn step_schedule(
    features: &StepFeatures,
    terms: &ForceTerms,
    world: &mut World,
) -> Result<Schedule, ScheduleBuildError> {
    use StepSystems::*;
    let mut schedule = deterministic(StepSchedule);
    add_evaluation(&mut schedule, features, terms);
    schedule.configure_sets(
        (
            ForceTerms,
            AssembleFriction,
            Integrate,
            CheckDivergence,
            Polarity,
            TopologyEvents,
            Observe,
        )
            .chain(),
    );
    schedule.configure_sets((Polarity, TopologyEvents).in_set(AfterAcceptedStep));
    schedule.configure_sets(AfterAcceptedStep.run_if(step_succeeded));
    match (features.adaptive, features.method) {
        // Step doubling assembles for each of its trial steps itself.
        (true, _) => schedule.add_systems(integrate_adaptive.in_set(Integrate)),
        (false, Method::Explicit) => schedule.add_systems((
            assemble_friction.in_set(AssembleFriction),
            integrate_fixed.in_set(Integrate),
        )),
        (false, Method::Implicit) => schedule.add_systems((
            assemble_implicit.in_set(AssembleFriction),
            integrate_fixed.in_set(Integrate),
        )),
    };
    schedule.add_systems(check_divergence.in_set(CheckDivergence));
    if features.aligning {
        schedule.add_systems(align_polarity.in_set(Polarity));
    }
    match (features.remeshing, features.adhesion_events) {
        (true, true) => schedule.add_systems(
            (remesh, contact_events.run_if(adhesion_events_due))
                .chain()
                .in_set(TopologyEvents),
        ),
        (true, false) => schedule.add_systems(remesh.in_set(TopologyEvents)),
        (false, true) => schedule.add_systems(
            contact_events
                .run_if(adhesion_events_due)
                .in_set(TopologyEvents),
        ),
        (false, false) => &mut schedule,
    };
    schedule.add_systems(record.run_if(sample_due).in_set(Observe));
    schedule.initialize(world)?;
    Ok(schedule)
}

/// Builds and initialises the evaluation sub-schedule for `features` with the
/// force terms `terms`.
pub fn evaluation_schedule(
    features: &StepFeatures,
    terms: &ForceTerms,
    world: &mut World,
) -> Result<Schedule, ScheduleBuildError> {
    let mut schedule = deterministic(EvaluationSchedule);
    add_evaluation(&mut schedule, features, terms);
    schedule.initialize(world)?;
    Ok(schedule)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::terms::ForceTerms;
    use core::any::TypeId;

    fn type_of<M>(system: impl IntoSystem<(), (), M>) -> TypeId {
        IntoSystem::into_system(system).system_type()
    }

    /// Every combination of features builds without ambiguities and schedules
    /// exactly the systems it names: one per used family and term, the
    /// integrator's own, and the optional stages only when used.
    #[test]
    fn every_feature_combination_builds_with_only_its_systems() {
        let terms = ForceTerms::builtin();
        for bits in 0..4096u32 {
            let bit = |k: u32| bits & (1 << k) != 0;
            // The cosine family and the surface tension are always there.
            let families = [bit(0), true, bit(1)];
            let used_terms = [bit(3), true, bit(4), bit(5), bit(6)];
            let features = StepFeatures {
                families: TensionFamily::ALL
                    .into_iter()
                    .zip(families)
                    .filter_map(|(f, used)| used.then_some(f))
                    .collect(),
                fixed_inner: bit(2),
                terms: used_terms.to_vec(),
                method: if bit(7) {
                    Method::Implicit
                } else {
                    Method::Explicit
                },
                adaptive: bit(8),
                aligning: bit(9),
                remeshing: bit(10),
                adhesion_events: bit(11),
            };
            let mut world = World::new();
            let schedule = step_schedule(&features, &terms, &mut world).expect("schedule builds");
            let scheduled: Vec<TypeId> = schedule
                .systems()
                .expect("initialised")
                .map(|(_, s)| s.system_type())
                .collect();
            let has = |system: TypeId| scheduled.contains(&system);
            assert!(
                has(type_of(measure)) && has(type_of(check_divergence)) && has(type_of(record))
            );
            assert_eq!(has(type_of(align_polarity)), features.aligning);
            assert_eq!(has(type_of(remesh)), features.remeshing);
            assert_eq!(has(type_of(contact_events)), features.adhesion_events);
            assert_eq!(has(type_of(inner_tension)), features.fixed_inner);
            assert_eq!(has(type_of(integrate_adaptive)), features.adaptive);
            assert_eq!(has(type_of(integrate_fixed)), !features.adaptive);
            let assembly = features.method == Method::Explicit && !features.adaptive;
            assert_eq!(has(type_of(assemble_friction)), assembly);
            let used_terms = features.terms.iter().filter(|&&u| u).count();
            let integrator = if features.adaptive { 1 } else { 2 };
            let expected = 3 // measure, check_divergence, record
                + features.families.len()
                + usize::from(features.fixed_inner)
                + used_terms
                + integrator
                + usize::from(features.aligning)
                + usize::from(features.remeshing)
                + usize::from(features.adhesion_events);
            assert_eq!(scheduled.len(), expected, "{features:?}");
            let evaluation =
                evaluation_schedule(&features, &terms, &mut world).expect("sub-schedule builds");
            let evaluating = evaluation.systems().expect("initialised").count();
            let evaluated =
                1 + features.families.len() + usize::from(features.fixed_inner) + used_terms;
            assert_eq!(evaluating, evaluated, "{features:?}");
        }
    }
}
