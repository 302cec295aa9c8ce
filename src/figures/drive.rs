//! Driving the engine for figures that need more than a run's summary: a
//! callback at every recorded sample, and the state (with node velocities) at
//! the end of a finished run.

use super::error::FigureError;
use crate::physics::packed::Packed;
use crate::scene::{Scene, load};
use crate::simulation::Simulation;
use glam::DVec2;
use std::path::Path;

/// Runs `scene` to its `run.t_end`, calling `on_sample` after every step that
/// recorded a sample. Returns the simulation at the end.
pub fn drive(
    scene: &Scene,
    mut on_sample: impl FnMut(&Simulation),
) -> Result<Simulation, FigureError> {
    let mut sim = Simulation::from_scene(scene)?;
    let mut seen = 0;
    sim.run_until(scene.run.t_end, |s| {
        let n = s.recorder().system.len();
        if n > seen {
            seen = n;
            on_sample(s);
        }
    })
    .map_err(|source| FigureError::Run {
        scene: scene.name.clone(),
        source,
    })?;
    Ok(sim)
}

/// The packed state of `sim` with current geometry and tensions.
pub fn packed_now(sim: &Simulation) -> Packed {
    sim.evaluated_state().packed
}

/// A stored state (a run's `final.ron`) one step on: its packed state and the
/// node velocities of that step. Remeshing is off for that step, so the
/// velocities belong to the nodes of the returned state.
pub fn state_with_velocity(path: &Path) -> Result<(Scene, Packed, Vec<DVec2>), FigureError> {
    let mut scene = load(path)?;
    scene.run.t_end = scene.run.start_time + scene.integrator.dt;
    scene.remesh = None;
    scene.expectations.clear();
    let sim = drive(&scene, |_| {})?;
    let packed = packed_now(&sim);
    let vel = sim.packed().velocity.to_vec();
    Ok((scene, packed, vel))
}
