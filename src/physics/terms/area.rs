//! The area term K/2 (A - A0)^2 of every cell: it keeps each cell near its
//! preferred area.

use super::{ForceTerm, LimitScale, StiffnessPattern, StiffnessSink, limit_of_rate};
use crate::physics::geometry::area_gradients;
use crate::physics::packed::Packed;
use crate::physics::params::CellParams;
use glam::DVec2;

/// Area elasticity. Its PSD stiffness is the rank-one K g g^T of each cell
/// (g the gradient of its area), a border unknown of the implicit operator;
/// the indefinite K (A - A0) d2A is left out.
#[derive(Clone, Copy, Debug, Default)]
pub struct Area;

impl ForceTerm for Area {
    fn name(&self) -> &'static str {
        "area"
    }

    fn is_used(&self, state: &Packed) -> bool {
        state.params.iter().any(|p| p.k != 0.0)
    }

    fn add_forces(&self, state: &Packed, forces: &mut [DVec2]) -> f64 {
        let topo = &state.topo;
        state
            .params
            .iter()
            .enumerate()
            .map(|(c, p)| cell_area(topo.ring(c), &state.pos, state.cells.area[c], p, forces))
            .sum()
    }

    fn declare_stiffness(&self, state: &Packed, pattern: &mut StiffnessPattern) {
        let stiff = state.params.iter().enumerate().filter(|(_, p)| p.k > 0.0);
        pattern.borders.extend(stiff.map(|(c, _)| c as u32));
    }

    fn add_stiffness(&self, state: &Packed, sink: &mut dyn StiffnessSink) {
        for (c, p) in state.params.iter().enumerate() {
            if p.k > 0.0 {
                let ring = state.topo.ring(c);
                let n = ring.len();
                let at = |k: usize| state.pos[ring[k % n] as usize];
                // dA/dr_k, as `area_gradients` gives it.
                let mut gradient = (0..n).map(|k| {
                    let (prev, next) = (at(k + n - 1), at(k + 1));
                    0.5 * DVec2::new(next.y - prev.y, prev.x - next.x)
                });
                sink.rank_one(c as u32, p.k, &mut gradient);
            }
        }
    }

    /// 2 / (K L / eta) with the largest K L of any cell (L its perimeter):
    /// the rate of the rank-one mode that changes the cell's area.
    fn stability_limit(&self, state: &Packed, scale: LimitScale) -> Option<f64> {
        let rate = state
            .params
            .iter()
            .zip(&state.cells.perimeter)
            .map(|(p, l)| p.k * l)
            .fold(0.0, f64::max);
        limit_of_rate(rate / scale.eta)
    }
}

/// The area term of one cell of area `area` (0 when K = 0): its energy, with
/// its forces added into `forces`.
#[inline]
pub fn cell_area(
    ring: &[u32],
    pos: &[DVec2],
    area: f64,
    p: &CellParams,
    forces: &mut [DVec2],
) -> f64 {
    if p.k == 0.0 {
        return 0.0;
    }
    let excess = area - p.a0;
    let scale = -p.k * excess;
    area_gradients(ring, pos, |k, grad| {
        forces[ring[k] as usize] += scale * grad
    });
    0.5 * p.k * excess * excess
}
