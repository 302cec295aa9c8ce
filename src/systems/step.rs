//! The systems of one explicit step, in schedule order.

use super::engine::{Engine, StepError, Terms};
use crate::model::resources::{Clock, WallsRes};
use crate::physics::packed::Packed;
use crate::physics::params::Walls;
use crate::solver::Method;
use bevy_ecs::prelude::*;

/// Segment and cell geometry, cluster centres, and a cleared force accumulator.
pub fn geometry(mut engine: ResMut<Engine>) {
    let packed = &mut engine.packed;
    packed.update_geometry();
    packed.clear_forces();
    packed.energy = Default::default();
}

/// Tension rules (gamma-hat) and the tension forces with gamma frozen.
pub fn tensions(mut engine: ResMut<Engine>) {
    let packed = &mut engine.packed;
    packed.update_tensions();
    packed.add_tension_forces();
}

/// Area forces (scheduled when some cell has K > 0).
pub fn area_forces(mut engine: ResMut<Engine>) {
    engine.packed.add_area_forces();
}

/// Perimeter forces (scheduled when some cell has Kp > 0).
pub fn perimeter_forces(mut engine: ResMut<Engine>) {
    engine.packed.add_perimeter_forces();
}

/// Bending forces (scheduled when some cell has kappa > 0).
pub fn bending_forces(mut engine: ResMut<Engine>) {
    engine.packed.add_bending_forces();
}

/// Wall forces (scheduled when the scene has walls).
pub fn wall_forces(mut engine: ResMut<Engine>, walls: Res<WallsRes>) {
    engine.packed.add_wall_forces(&walls.0);
}

/// Friction blocks of every segment (the integrator assembles them into its operator).
pub fn assemble(mut engine: ResMut<Engine>) {
    engine.packed.update_friction_blocks();
}

/// Geometry, tensions, the used force terms and friction blocks in one call: the
/// re-evaluation an adaptive step needs at its midpoint, gated by the same
/// [`Terms`] as the systems above.
pub fn evaluate_used(packed: &mut Packed, terms: &Terms, walls: Option<&Walls>) {
    packed.update_geometry();
    packed.clear_forces();
    packed.energy = Default::default();
    packed.update_tensions();
    packed.add_tension_forces();
    if terms.area {
        packed.add_area_forces();
    }
    if terms.perimeter {
        packed.add_perimeter_forces();
    }
    if terms.bending {
        packed.add_bending_forces();
    }
    if let Some(w) = walls {
        packed.add_wall_forces(w);
    }
    packed.update_friction_blocks();
}

/// Solves the force balance and takes one step with the scene's integrator; a
/// failed step leaves the state at the last good step and records a [`StepError`].
pub fn solve_and_integrate(
    mut engine: ResMut<Engine>,
    mut clock: ResMut<Clock>,
    terms: Res<Terms>,
    walls: Option<Res<WallsRes>>,
) {
    let engine = &mut *engine;
    let walls = walls.map(|w| w.0);
    engine.stepper.walls = walls;
    let result = engine
        .stepper
        .step(&mut engine.packed, clock.dt, &mut engine.velocity, |p| {
            evaluate_used(p, &terms, walls.as_ref())
        });
    let (taken, next) = match result {
        Ok(dts) => dts,
        Err(e) => {
            let advice = match engine.stepper.method {
                Method::Explicit => {
                    "reduce dt or use the implicit integrator (integrator.method: Implicit)"
                }
                Method::Implicit => "reduce dt or check the geometry",
            };
            engine.error = Some(StepError {
                step: clock.steps,
                t: clock.t,
                message: format!("{e}; {advice} (dt = {})", clock.dt),
            });
            return;
        }
    };
    engine.ecs_stale = true;
    clock.t += taken;
    clock.dt = next;
    clock.steps += 1;
}

/// Run condition: some cell has K > 0.
pub fn uses_area(terms: Res<Terms>) -> bool {
    terms.area
}

/// Run condition: some cell has Kp > 0.
pub fn uses_perimeter(terms: Res<Terms>) -> bool {
    terms.perimeter
}

/// Run condition: some cell has kappa > 0.
pub fn uses_bending(terms: Res<Terms>) -> bool {
    terms.bending
}

/// Run condition: some cell aligns its polarity with its velocity.
pub fn uses_alignment(terms: Res<Terms>) -> bool {
    terms.aligning
}

/// Run condition: the last step succeeded.
pub fn step_ok(engine: Res<Engine>) -> bool {
    engine.error.is_none()
}
