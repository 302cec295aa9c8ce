//! The systems of one explicit step, in schedule order.

use super::engine::{Engine, StepError, Terms};
use crate::model::components::{PackedIndex, Position, Velocity};
use crate::model::resources::{Clock, WallsRes};
use crate::solver::explicit;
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

/// Friction blocks of every segment, written into the sparse operator.
pub fn assemble(mut engine: ResMut<Engine>) {
    let engine = &mut *engine;
    engine.packed.update_friction_blocks();
    if let Some(solver) = engine.solver.as_mut() {
        solver.assemble(&engine.packed.blocks);
    }
}

/// Solves M rdot = F and takes the explicit Euler step; a failed or non-finite
/// solve leaves the state at the last good step and records a [`StepError`].
pub fn solve_and_integrate(
    mut engine: ResMut<Engine>,
    mut clock: ResMut<Clock>,
    mut nodes: Query<(&PackedIndex, &mut Position, &mut Velocity)>,
) {
    let engine = &mut *engine;
    let fail = |message: String| StepError {
        step: clock.steps,
        t: clock.t,
        message,
    };
    let Some(solver) = engine.solver.as_mut() else {
        engine.error = Some(fail(
            "the friction operator could not be built for this topology".into(),
        ));
        return;
    };
    if let Err(e) = solver.factorize() {
        engine.error = Some(fail(format!(
            "the friction operator is not positive definite ({e}): degenerate or \
             non-finite geometry; reduce dt"
        )));
        return;
    }
    solver.solve(&engine.packed.forces, &mut engine.velocity);
    if let Some(bad) = engine.velocity.iter().position(|v| !v.is_finite()) {
        engine.error = Some(fail(format!(
            "non-finite velocity at node index {bad}: the explicit step diverged; \
             reduce dt (now {})",
            clock.dt
        )));
        return;
    }
    explicit::advance(&mut engine.packed.pos, &engine.velocity, clock.dt);
    for (i, mut p, mut v) in &mut nodes {
        p.0 = engine.packed.pos[i.0 as usize];
        v.0 = engine.velocity[i.0 as usize];
    }
    clock.t += clock.dt;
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
