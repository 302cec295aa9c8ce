//! The step schedule: systems in the paper's order, single-threaded and
//! deterministic. Features the scene does not use (remeshing, polarity
//! alignment, sampling) are left out by run conditions; force terms it does not
//! use are skipped inside `advance` by [`Terms`](super::engine::Terms).

use super::engine::{engine_behind, sync_packed};
use super::polarity::align_polarity;
use super::remesh::remesh;
use super::step::*;
use crate::observe::recorder::{record, sample_due};
use bevy_ecs::prelude::*;
use bevy_ecs::schedule::{LogLevel, ScheduleBuildSettings, ScheduleLabel, SingleThreadedExecutor};

/// Label of the schedule that advances the simulation by one step.
#[derive(ScheduleLabel, Debug, Clone, PartialEq, Eq, Hash)]
pub struct StepSchedule;

/// Builds the step schedule: pack -> advance (geometry, tensions, the used
/// forces, friction, the integrator, the divergence checks) -> polarity ->
/// remesh -> observe.
pub fn step_schedule() -> Schedule {
    let mut schedule = Schedule::new(StepSchedule);
    schedule.set_executor(SingleThreadedExecutor::new());
    schedule.set_build_settings(ScheduleBuildSettings {
        ambiguity_detection: LogLevel::Error,
        ..Default::default()
    });
    schedule.add_systems(
        (
            sync_packed.run_if(engine_behind),
            advance,
            // After a failed step nothing else runs: each condition checks it.
            align_polarity.run_if(align_due),
            remesh.run_if(remesh_due),
            record.run_if(sample_due),
        )
            .chain(),
    );
    schedule
}
