//! The perimeter term Kp/2 (L - L0)^2 of every cell: cortical elasticity
//! against stretching the cell's outline.

use super::{ForceTerm, StiffnessPattern, StiffnessSink};
use crate::physics::packed::Packed;
use glam::DVec2;

/// Perimeter elasticity. Its PSD stiffness is the line stiffness
/// max(Kp (L - L0), 0) / l of each of the cell's segments (a contractile
/// perimeter pulls like a tension) plus the rank-one Kp g g^T of each cell (g
/// the gradient of its perimeter), a border unknown of the implicit operator.
#[derive(Clone, Copy, Debug, Default)]
pub struct Perimeter;

impl ForceTerm for Perimeter {
    fn name(&self) -> &'static str {
        "perimeter"
    }

    fn is_used(&self, state: &Packed) -> bool {
        state.params.iter().any(|p| p.kp != 0.0)
    }

    fn add_forces(&self, state: &Packed, forces: &mut [DVec2]) -> f64 {
        let topo = &state.topo;
        let mut energy = 0.0;
        for (c, p) in state.params.iter().enumerate() {
            if p.kp == 0.0 {
                continue;
            }
            let excess = state.cells.perimeter[c] - p.l0;
            energy += 0.5 * p.kp * excess * excess;
            for &s in &topo.ring_segments[topo.ring_range(c)] {
                let [a, b] = topo.segments[s as usize];
                let f = p.kp * excess * state.segs.tangent[s as usize];
                forces[a as usize] += f;
                forces[b as usize] -= f;
            }
        }
        energy
    }

    fn declare_stiffness(&self, state: &Packed, pattern: &mut StiffnessPattern) {
        let stiff = state.params.iter().enumerate().filter(|(_, p)| p.kp > 0.0);
        pattern.borders.extend(stiff.map(|(c, _)| c as u32));
    }

    fn add_stiffness(&self, state: &Packed, sink: &mut dyn StiffnessSink) {
        let topo = &state.topo;
        for (c, p) in state.params.iter().enumerate() {
            if p.kp == 0.0 {
                continue;
            }
            let pull = (p.kp * (state.cells.perimeter[c] - p.l0)).max(0.0);
            if pull > 0.0 {
                for &s in &topo.ring_segments[topo.ring_range(c)] {
                    sink.segment_line(s, pull / state.segs.length[s as usize]);
                }
            }
            if p.kp > 0.0 {
                sink.rank_one(c as u32, p.kp, &mut perimeter_gradient(state, c));
            }
        }
    }
}

/// Gradient of the perimeter of cell `c` with respect to each of its ring
/// nodes, in ring order: the unit vector along the ring into the node minus
/// the one out of it.
fn perimeter_gradient(state: &Packed, c: usize) -> impl Iterator<Item = DVec2> + '_ {
    let topo = &state.topo;
    let start = topo.ring_start[c] as usize;
    let n = topo.ring_range(c).len();
    // Segment k leaves ring node k towards node k + 1.
    let along = move |k: usize| {
        let entry = start + k % n;
        let t = state.segs.tangent[topo.ring_segments[entry] as usize];
        if topo.ring_forward[entry] { t } else { -t }
    };
    (0..n).map(move |k| along(k + n - 1) - along(k))
}
