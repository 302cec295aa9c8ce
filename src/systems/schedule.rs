//! The step schedule: systems in the paper's order, single-threaded and
//! deterministic. Features the scene does not use (polarity alignment,
//! remeshing) are not scheduled at all: the schedule is built for the features
//! of the scene ([`StepFeatures`]) and rebuilt when an edit changes them. Force
//! terms it does not use are skipped inside `advance` by
//! [`Terms`](super::engine::Terms).

use super::engine::Engine;
use super::polarity::align_polarity;
use super::remesh::remesh;
use super::step::{advance, step_succeeded};
use crate::model::resources::Remeshing;
use crate::observe::recorder::{record, sample_due};
use crate::physics::params::TensionRule;
use bevy_ecs::prelude::*;
use bevy_ecs::schedule::{
    LogLevel, ScheduleBuildError, ScheduleBuildSettings, ScheduleLabel, SingleThreadedExecutor,
};

/// Label of the schedule that advances the simulation by one step.
#[derive(ScheduleLabel, Debug, Clone, PartialEq, Eq, Hash)]
pub struct StepSchedule;

/// The optional stages of a step, in the order they run.
#[derive(SystemSet, Debug, Clone, PartialEq, Eq, Hash)]
enum Stage {
    Advance,
    Polarity,
    Remesh,
    Observe,
}

/// The optional features a step schedule includes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StepFeatures {
    /// Some cell aligns its polarity with its velocity.
    pub aligning: bool,
    /// The scene remeshes.
    pub remeshing: bool,
}

impl StepFeatures {
    /// The features the scene in `world` uses now (after its packed arrays
    /// caught up with the last edits, which set [`Terms`]).
    pub fn of(world: &World) -> Self {
        Self {
            aligning: world.get_resource::<Engine>().is_some_and(|e| {
                e.packed
                    .rules
                    .iter()
                    .any(|r| matches!(r, TensionRule::Aligning { .. }))
            }),
            remeshing: world.contains_resource::<Remeshing>(),
        }
    }
}

/// Builds and initialises the step schedule for `features`: advance
/// (geometry, tensions, the used forces, friction, the integrator, the
/// divergence checks) -> polarity -> remesh -> observe. After a failed step
/// nothing after `advance` runs.
pub fn step_schedule(
    features: StepFeatures,
    world: &mut World,
) -> Result<Schedule, ScheduleBuildError> {
    let mut schedule = Schedule::new(StepSchedule);
    schedule.set_executor(SingleThreadedExecutor::new());
    schedule.set_build_settings(ScheduleBuildSettings {
        ambiguity_detection: LogLevel::Error,
        ..Default::default()
    });
    schedule.configure_sets(
        (
            Stage::Advance,
            Stage::Polarity,
            Stage::Remesh,
            Stage::Observe,
        )
            .chain(),
    );
    schedule.add_systems(advance.in_set(Stage::Advance));
    if features.aligning {
        schedule.add_systems(
            align_polarity
                .run_if(step_succeeded)
                .in_set(Stage::Polarity),
        );
    }
    if features.remeshing {
        schedule.add_systems(remesh.run_if(step_succeeded).in_set(Stage::Remesh));
    }
    // The sampling condition checks the step itself: one condition per step.
    schedule.add_systems(record.run_if(sample_due).in_set(Stage::Observe));
    schedule.initialize(world)?;
    Ok(schedule)
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::any::TypeId;

    fn type_of<M>(system: impl IntoSystem<(), (), M>) -> TypeId {
        IntoSystem::into_system(system).system_type()
    }

    /// Every combination of features builds without ambiguities and schedules
    /// exactly the systems it names.
    #[test]
    fn every_feature_combination_builds_with_only_its_systems() {
        for aligning in [false, true] {
            for remeshing in [false, true] {
                let mut world = World::new();
                let features = StepFeatures {
                    aligning,
                    remeshing,
                };
                let schedule = step_schedule(features, &mut world).expect("schedule builds");
                let scheduled: Vec<TypeId> = schedule
                    .systems()
                    .expect("initialised")
                    .map(|(_, s)| s.system_type())
                    .collect();
                let has = |system: TypeId| scheduled.contains(&system);
                assert!(has(type_of(advance)) && has(type_of(record)));
                assert_eq!(has(type_of(align_polarity)), aligning);
                assert_eq!(has(type_of(remesh)), remeshing);
                assert_eq!(scheduled.len(), 2 + aligning as usize + remeshing as usize);
            }
        }
    }
}
