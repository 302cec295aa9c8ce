//! Velocity alignment (Sec. 3.7, ref. 41): the polarity of an aligning cell
//! relaxes towards the direction of the cell's velocity, with optional
//! rotational noise.

use super::engine::Engine;
use crate::model::components::Polarity;
use crate::model::resources::Rng;
use crate::physics::kinematics::centroid_velocity;
use crate::physics::params::TensionRule;
use bevy_ecs::prelude::*;

/// dphi = -sin(phi - angle(V)) / tau dt + sqrt(2 D dt) xi for every aligning
/// cell, written to the packed arrays and to the ECS (bypassing change
/// detection, since the packed value is already current).
pub fn align_polarity(
    mut engine: ResMut<Engine>,
    mut rng: ResMut<Rng>,
    mut cells: Query<&mut Polarity>,
) {
    let engine = &mut *engine;
    let dt = engine.clock.dt;
    let packed = &mut engine.packed;
    for c in 0..packed.rules.len() {
        let rule = packed.rules[c];
        let TensionRule::Aligning { tau, noise, .. } = rule else {
            continue;
        };
        let v = centroid_velocity(&packed.topo, &packed.pos, &engine.velocity, c);
        let Ok(mut polarity) = cells.get_mut(engine.cell_entities[c]) else {
            continue;
        };
        let phi = polarity.0;
        let drift = if v.length_squared() > 0.0 {
            -(phi - v.y.atan2(v.x)).sin() / tau
        } else {
            0.0
        };
        let kick = if noise > 0.0 {
            (2.0 * noise * dt).sqrt() * rng.0.normal()
        } else {
            0.0
        };
        let phi = phi + drift * dt + kick;
        polarity.bypass_change_detection().0 = phi;
        packed.polarity[c] = phi;
    }
}
