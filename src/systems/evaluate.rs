//! The systems of one evaluation of the state at the current positions, in
//! the order the step schedule chains them: measure the geometry (and empty
//! the accumulators), add the tensions of each rule family used, fix the
//! inner boundaries' tension when the scene's convention does, and add the
//! forces of each used force term.

use super::engine::Engine;
use crate::physics::tension::TensionFamily;
use crate::physics::terms::ForceTerm;
use bevy_ecs::prelude::*;
use std::sync::Arc;

/// Measures segment, cell and cluster geometry from the positions, and
/// empties the tensions and the force accumulator the next systems add into.
pub fn measure(mut engine: ResMut<Engine>) {
    let engine = &mut *engine;
    // The move bound counts accepted steps; an adaptive step evaluates trial
    // positions it has not counted.
    let moved = engine.stepper.tolerance.is_none().then_some(engine.moved);
    engine.packed.update_geometry_moved(moved);
    engine.packed.reset_tensions();
    engine
        .forces
        .reset(engine.packed.pos.len(), engine.terms.len());
}

/// The system that adds what the cells of `family` contribute to the
/// segment tensions ([`Packed::add_family_tensions`](crate::physics::packed::Packed::add_family_tensions)).
pub fn family_tensions(family: TensionFamily) -> impl FnMut(ResMut<Engine>) {
    move |mut engine: ResMut<Engine>| engine.packed.add_family_tensions(family)
}

/// Gives the shared segments the tension the inner-boundary convention fixes.
pub fn inner_tension(mut engine: ResMut<Engine>) {
    engine.packed.apply_inner_tension();
}

/// The system that adds the forces of `term`, registered at `slot`, and
/// records its energy there.
pub fn force_term(slot: usize, term: Arc<dyn ForceTerm>) -> impl FnMut(ResMut<Engine>) {
    move |mut engine: ResMut<Engine>| {
        let engine = &mut *engine;
        engine.forces.energy[slot] = term.add_forces(&engine.packed, &mut engine.forces.node);
    }
}
