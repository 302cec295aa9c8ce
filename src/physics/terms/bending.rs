//! The bending term 2 kappa (1 - t_ij . t_jk) / (l_ij + l_jk) over the
//! bending triplets: it resists sharp corners of the cell outline.

use super::{ForceTerm, LimitScale, StiffnessPattern, StiffnessSink, limit_of_rate};
use crate::physics::geometry::normal_projector;
use crate::physics::mesh::{NO_CELL, Topology};
use crate::physics::packed::Packed;
use crate::physics::params::CellParams;
use glam::{DMat2, DVec2};

/// Bending rigidity. A triplet shared by two rings is counted once, with the
/// mean kappa of its two cells. Its PSD stiffness is the Gauss-Newton
/// (2 kappa / S) J^T J of each triplet.
#[derive(Clone, Copy, Debug, Default)]
pub struct Bending;

impl ForceTerm for Bending {
    fn name(&self) -> &'static str {
        "bending"
    }

    fn is_used(&self, state: &Packed) -> bool {
        state.params.iter().any(|p| p.kappa != 0.0)
    }

    fn add_forces(&self, state: &Packed, forces: &mut [DVec2]) -> f64 {
        let (topo, pos) = (&state.topo, &state.pos);
        let mut energy = 0.0;
        for (t, &[i, j, k]) in topo.triplets.iter().enumerate() {
            let kappa = triplet_kappa(topo, &state.params, t);
            if kappa == 0.0 {
                continue;
            }
            let (pi, pj, pk) = (pos[i as usize], pos[j as usize], pos[k as usize]);
            let (d1, d2) = (pj - pi, pk - pj);
            let (l1, l2) = (d1.length(), d2.length());
            let (u, w) = (d1 / l1, d2 / l2);
            let c = u.dot(w);
            let s = l1 + l2;
            energy += 2.0 * kappa * (1.0 - c) / s;
            // F = 2 kappa / S dc/dr + 2 kappa (1 - c) / S^2 dS/dr
            let dc_i = -(w - c * u) / l1;
            let dc_k = (u - c * w) / l2;
            let a = 2.0 * kappa / s;
            let b = 2.0 * kappa * (1.0 - c) / (s * s);
            let fi = a * dc_i - b * u;
            let fk = a * dc_k + b * w;
            forces[i as usize] += fi;
            forces[k as usize] += fk;
            forces[j as usize] -= fi + fk;
        }
        energy
    }

    fn declare_stiffness(&self, state: &Packed, pattern: &mut StiffnessPattern) {
        let bent = (0..state.topo.triplets.len() as u32)
            .filter(|&t| triplet_kappa(&state.topo, &state.params, t as usize) > 0.0);
        pattern.triplets.extend(bent);
    }

    fn add_stiffness(&self, state: &Packed, sink: &mut dyn StiffnessSink) {
        let (topo, pos) = (&state.topo, &state.pos);
        for (t, &[i, j, k]) in topo.triplets.iter().enumerate() {
            let kappa = triplet_kappa(topo, &state.params, t);
            if kappa > 0.0 {
                let blocks =
                    bending_blocks(pos[i as usize], pos[j as usize], pos[k as usize], kappa);
                sink.triplet(t as u32, &blocks);
            }
        }
    }

    /// 2 / (48 kappa_max / (eta l^4)): the zig-zag mode of a chain of
    /// segments of length l with rigidity kappa_max.
    fn stability_limit(&self, state: &Packed, scale: LimitScale) -> Option<f64> {
        let kappa_max = state.params.iter().map(|p| p.kappa).fold(0.0, f64::max);
        limit_of_rate(48.0 * kappa_max / (scale.eta * scale.length.powi(4)))
    }
}

/// Kappa of bending triplet `t`: its cell's, or the mean of its two cells'.
pub fn triplet_kappa(topo: &Topology, params: &[CellParams], t: usize) -> f64 {
    let [c0, c1] = topo.triplet_cells[t];
    if c1 == NO_CELL {
        params[c0 as usize].kappa
    } else {
        0.5 * (params[c0 as usize].kappa + params[c1 as usize].kappa)
    }
}

/// Gauss-Newton stiffness of one bending triplet (i, j, k): (2 kappa / S) J^T J
/// with J = d(t_ij - t_jk)/d(r_i, r_j, r_k); block [a][b] couples node a to b.
pub fn bending_blocks(pi: DVec2, pj: DVec2, pk: DVec2, kappa: f64) -> [[DMat2; 3]; 3] {
    let (d1, d2) = (pj - pi, pk - pj);
    let (l1, l2) = (d1.length(), d2.length());
    let (pu, pw) = (
        normal_projector(d1 / l1) * (1.0 / l1),
        normal_projector(d2 / l2) * (1.0 / l2),
    );
    let jac = [-pu, pu + pw, -pw];
    let scale = 2.0 * kappa / (l1 + l2);
    let mut out = [[DMat2::ZERO; 3]; 3];
    for a in 0..3 {
        for b in 0..3 {
            out[a][b] = scale * (jac[a].transpose() * jac[b]);
        }
    }
    out
}
