//! The system that advances the simulation by one step, and the run
//! condition of the stages after it.

use super::engine::{Engine, StepError, StepFault};
use crate::model::resources::Clock;
use bevy_ecs::prelude::*;

/// Takes one step with the scene's integrator ([`Engine::advance`]: the used
/// terms, the integrator, the divergence checks). A failed step leaves the
/// state at the last good step and records a [`StepError`] that names the
/// step, the cell and what to change.
pub fn advance(mut engine: ResMut<Engine>, mut clock: ResMut<Clock>) {
    let engine = &mut *engine;
    match engine.advance(clock.dt, clock.steps) {
        Ok((taken, next)) => {
            clock.t += taken;
            clock.dt = next;
            clock.steps += 1;
        }
        Err(fault) => {
            let advice = engine.advice();
            let message = match fault {
                StepFault::Integrator(e) => format!("{e}; {advice} (dt = {})", clock.dt),
                StepFault::Divergence(d) => d.describe(|c| engine.cell_ids[c], advice),
            };
            engine.error = Some(StepError {
                step: clock.steps,
                t: clock.t,
                message,
            });
        }
    }
}

/// Run condition of the stages after `advance`: the step succeeded, so the
/// state moved on (a failed step leaves it at the last good step for the
/// caller to report).
pub fn step_succeeded(engine: Res<Engine>) -> bool {
    engine.error.is_none()
}
