//! The wall potential of a channel scene (Sec. 3.4): a node beyond y = +-d
//! feels a constant force w back into the channel.

use super::{ForceTerm, StiffnessSink};
use crate::physics::packed::Packed;
use glam::{DMat2, DVec2};

/// The walls at y = +-d of `Packed::walls`. The potential is piecewise
/// linear, so its Hessian vanishes and a large implicit step would throw
/// nodes far across a wall and back: for implicit steps, nodes within delta
/// (a quarter of the shortest segment) of a wall get the stiffness w / delta
/// of the wall smoothed over that width, which bounds their excursion beyond
/// the wall by about delta.
#[derive(Clone, Copy, Debug, Default)]
pub struct WallPotential;

impl ForceTerm for WallPotential {
    fn name(&self) -> &'static str {
        "walls"
    }

    fn is_used(&self, state: &Packed) -> bool {
        state.walls.is_some()
    }

    fn add_forces(&self, state: &Packed, forces: &mut [DVec2]) -> f64 {
        let Some(walls) = state.walls else {
            return 0.0;
        };
        let mut energy = 0.0;
        for (p, f) in state.pos.iter().zip(forces.iter_mut()) {
            if p.y > walls.d {
                energy += walls.w * (p.y - walls.d);
                f.y -= walls.w;
            } else if p.y < -walls.d {
                energy += walls.w * (-p.y - walls.d);
                f.y += walls.w;
            }
        }
        energy
    }

    fn add_stiffness(&self, state: &Packed, sink: &mut dyn StiffnessSink) {
        let Some(walls) = state.walls.filter(|_| sink.is_step()) else {
            return;
        };
        let shortest = state
            .segs
            .length
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        let delta = 0.25 * shortest;
        let stiffness = DMat2::from_cols(DVec2::ZERO, DVec2::new(0.0, walls.w / delta));
        for (i, p) in state.pos.iter().enumerate() {
            if p.y.abs() > walls.d - delta {
                sink.node(i as u32, stiffness);
            }
        }
    }
}
