//! The step schedule: systems in the paper's order, single-threaded and
//! deterministic, with terms and features the scene does not use left out by
//! run conditions.

use super::engine::{pack, rebuild, topology_dirty};
use super::guard::guard;
use super::polarity::align_polarity;
use super::remesh::remesh;
use super::step::*;
use crate::model::resources::{Remeshing, WallsRes};
use crate::observe::recorder::{record, sample_due};
use bevy_ecs::prelude::*;
use bevy_ecs::schedule::{LogLevel, ScheduleBuildSettings, ScheduleLabel, SingleThreadedExecutor};

/// Label of the schedule that advances the simulation by one step.
#[derive(ScheduleLabel, Debug, Clone, PartialEq, Eq, Hash)]
pub struct StepSchedule;

/// Builds the step schedule: pack -> tensions -> forces -> assemble -> solve and
/// integrate -> polarity -> remesh -> observe.
pub fn step_schedule() -> Schedule {
    let mut schedule = Schedule::new(StepSchedule);
    schedule.set_executor(SingleThreadedExecutor::new());
    schedule.set_build_settings(ScheduleBuildSettings {
        ambiguity_detection: LogLevel::Error,
        ..Default::default()
    });
    schedule.add_systems(
        (
            rebuild.run_if(topology_dirty),
            pack,
            geometry,
            tensions,
            area_forces.run_if(uses_area),
            perimeter_forces.run_if(uses_perimeter),
            bending_forces.run_if(uses_bending),
            wall_forces.run_if(resource_exists::<WallsRes>),
            assemble,
            solve_and_integrate,
            guard.run_if(step_ok),
            align_polarity.run_if(uses_alignment.and_then(step_ok)),
            remesh.run_if(resource_exists::<Remeshing>.and_then(step_ok)),
            record.run_if(sample_due.and_then(step_ok)),
        )
            .chain(),
    );
    schedule
}
