//! The systems that take the step from the evaluated state: assemble the
//! operator of the integrator, integrate (a fixed step, or adaptive step
//! doubling that evaluates the state again through the evaluation
//! sub-schedule), and judge the step (the divergence checks: accept it and
//! advance the clock, or restore the last good state and record the failure).

use super::engine::Engine;
use super::schedule::EvaluationSchedule;
use crate::solver::stepper::{StepHost, StepParts, advance};
use bevy_ecs::prelude::*;

/// What the integrator leaves for the divergence checks of its step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Taken {
    /// The step size taken.
    pub(crate) dt: f64,
    /// The step size proposed for the next step.
    pub(crate) next: f64,
    /// The energy of the state the step started from, when the dynamics is
    /// a gradient flow.
    pub(crate) energy: Option<f64>,
}

/// Assembles the friction operator M from the evaluated geometry (explicit Euler).
pub fn assemble_friction(mut engine: ResMut<Engine>) {
    let engine = &mut *engine;
    engine.stepper.assemble(&engine.packed, &engine.terms, 0.0);
}

/// Assembles M + dt H+ from the evaluated state and the terms' stiffness
/// (the linearly implicit step).
pub fn assemble_implicit(mut engine: ResMut<Engine>) {
    let engine = &mut *engine;
    let dt = engine.clock.dt;
    engine.stepper.assemble(&engine.packed, &engine.terms, dt);
}

/// A fixed step: solves the assembled operator for the node velocities and
/// moves the nodes by dt times them.
pub fn integrate_fixed(mut engine: ResMut<Engine>) {
    let engine = &mut *engine;
    let dt = engine.clock.dt;
    let energy = engine.gradient_flow.then(|| engine.forces.total_energy());
    engine
        .velocity
        .resize(engine.packed.pos.len(), Default::default());
    match engine
        .stepper
        .solve(&engine.forces, dt, &mut engine.velocity)
    {
        Ok(()) => {
            advance(&mut engine.packed.pos, &engine.velocity, dt);
            engine.taken = Some(Taken {
                dt,
                next: dt,
                energy,
            });
        }
        Err(failed) => engine.fail(failed),
    }
}

/// An adaptive step by step doubling ([`Stepper::step`](crate::solver::stepper::Stepper::step)),
/// evaluating the state at its midpoints through [`EvaluationSchedule`].
pub fn integrate_adaptive(world: &mut World) {
    let engine = world.resource_mut::<Engine>().into_inner();
    let dt = engine.clock.dt;
    let energy = engine.gradient_flow.then(|| engine.forces.total_energy());
    // The stepper is lent out while the evaluation sub-schedule borrows the engine.
    let mut stepper = std::mem::take(&mut engine.stepper);
    let result = stepper.step(&mut WorldHost(world), dt);
    let engine = world.resource_mut::<Engine>().into_inner();
    engine.stepper = stepper;
    match result {
        Ok((dt, next)) => engine.taken = Some(Taken { dt, next, energy }),
        Err(failed) => engine.fail(failed),
    }
}

/// The world as the host of an adaptive step.
struct WorldHost<'w>(&'w mut World);

impl StepHost for WorldHost<'_> {
    fn parts(&mut self) -> StepParts<'_> {
        let engine = self.0.resource_mut::<Engine>().into_inner();
        StepParts {
            packed: &mut engine.packed,
            forces: &engine.forces,
            terms: &engine.terms,
            velocity: &mut engine.velocity,
        }
    }

    fn evaluate(&mut self) {
        self.0.run_schedule(EvaluationSchedule);
    }
}

/// Runs the divergence checks on the step just taken: accepts it (the clock
/// advances) or restores the last good state and records the failure. Does
/// nothing after a step the integrator could not take.
pub fn check_divergence(mut engine: ResMut<Engine>) {
    let engine = &mut *engine;
    let Some(taken) = engine.taken.take() else {
        return;
    };
    engine.ecs_stale = true;
    // A fixed step moved every node by dt v from the evaluated geometry;
    // an adaptive one re-evaluated it at its midpoint.
    let moved_for = engine.stepper.tolerance.is_none().then_some(taken.dt);
    let failure = engine.divergence.check(
        engine.topology_generation,
        &mut engine.packed,
        &engine.velocity,
        taken.energy,
        engine.clock.steps + 1,
        moved_for,
    );
    let largest = moved_for.map(|dt| dt * engine.divergence.largest_speed());
    engine.moved.add(largest.filter(|_| failure.is_none()));
    match failure {
        Some(failed) => engine.fail(failed),
        None => {
            let clock = &mut engine.clock;
            clock.advance(taken.dt);
            clock.dt = taken.next;
            clock.steps += 1;
        }
    }
}

/// Run condition of the systems after the step: it was accepted, so the
/// state moved on (a failed step leaves it at the last good step for the
/// caller to report).
pub fn step_succeeded(engine: Res<Engine>) -> bool {
    engine.failure.is_none()
}
