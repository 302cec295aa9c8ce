//! The surface tension term sum gamma l over the segments, with the tensions
//! gamma of the current evaluation held fixed while differentiating (Eq. 3).

use super::{ForceTerm, LimitScale, StiffnessSink, limit_of_rate};
use crate::physics::packed::Packed;
use glam::DVec2;

/// Surface tension: the force +gamma t on a segment's first node and -gamma t
/// on its second. Its PSD stiffness is the line stiffness max(gamma, 0) / l of
/// each segment.
#[derive(Clone, Copy, Debug, Default)]
pub struct SurfaceTension;

impl ForceTerm for SurfaceTension {
    fn name(&self) -> &'static str {
        "tension"
    }

    /// Every cell has a tension rule, so the term is always scheduled.
    fn is_used(&self, _state: &Packed) -> bool {
        true
    }

    fn add_forces(&self, state: &Packed, forces: &mut [DVec2]) -> f64 {
        let mut energy = 0.0;
        for (s, &[a, b]) in state.topo.segments.iter().enumerate() {
            energy += state.gamma[s] * state.segs.length[s];
            let f = state.gamma[s] * state.segs.tangent[s];
            forces[a as usize] += f;
            forces[b as usize] -= f;
        }
        energy
    }

    fn add_stiffness(&self, state: &Packed, sink: &mut dyn StiffnessSink) {
        for (s, (&gamma, &l)) in state.gamma.iter().zip(&state.segs.length).enumerate() {
            if gamma > 0.0 {
                sink.segment_line(s as u32, gamma / l);
            }
        }
    }

    /// 2 / (12 gamma_max / (eta l^2)): the zig-zag mode of a chain of
    /// segments of length l under tension gamma_max.
    fn stability_limit(&self, state: &Packed, scale: LimitScale) -> Option<f64> {
        let gamma_max = state.gamma.iter().copied().fold(0.0, f64::max);
        limit_of_rate(12.0 * gamma_max / (scale.eta * scale.length * scale.length))
    }
}
