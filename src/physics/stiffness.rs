//! A positive semi-definite part H+ of the Hessian of U, for the linearly
//! implicit integrator and the stability estimate: the parts of tension,
//! perimeter, bending and area that are PSD (tension and perimeter line terms
//! when their coefficient is positive, Gauss-Newton bending, the rank-one
//! outer products of the area and perimeter gradients). Indefinite remainders
//! (K (A - A0) d2A, contracted perimeter) are left out.

use super::geometry::area_gradients;
use super::mesh::{NO_CELL, Topology};
use super::packed::Packed;
use glam::{DMat2, DVec2};

/// Coefficient c of each segment's line stiffness c (I - t t^T) on [[+, -], [-, +]]:
/// max(gamma, 0) / l plus max(Kp (L - L0), 0) / l for each cell on the segment.
pub fn segment_line_stiffness(packed: &Packed, out: &mut Vec<f64>) {
    out.clear();
    out.extend(packed.topo.segments.iter().enumerate().map(|(s, _)| {
        let l = packed.segs.length[s];
        let mut c = packed.gamma.get(s).copied().unwrap_or(0.0).max(0.0);
        for cell in packed.topo.segment_cells[s] {
            if cell != NO_CELL {
                let p = &packed.params[cell as usize];
                c += (p.kp * (packed.cells.perimeter[cell as usize] - p.l0)).max(0.0);
            }
        }
        c / l
    }));
}

/// The projector I - t t^T.
pub fn normal_projector(t: DVec2) -> DMat2 {
    DMat2::IDENTITY - DMat2::from_cols(t * t.x, t * t.y)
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

/// Kappa of a bending triplet: its cell's, or the mean of its two cells'.
pub fn triplet_kappa(topo: &Topology, packed: &Packed, t: usize) -> f64 {
    let [c0, c1] = topo.triplet_cells[t];
    if c1 == NO_CELL {
        packed.params[c0 as usize].kappa
    } else {
        0.5 * (packed.params[c0 as usize].kappa + packed.params[c1 as usize].kappa)
    }
}

/// Gradient of the area of cell `c` with respect to each of its ring nodes.
pub fn area_gradient(packed: &Packed, c: usize, out: &mut Vec<DVec2>) {
    out.clear();
    area_gradients(packed.topo.ring(c), &packed.pos, |_, grad| out.push(grad));
}

/// Gradient of the perimeter of cell `c` with respect to each of its ring nodes.
pub fn perimeter_gradient(packed: &Packed, c: usize, out: &mut Vec<DVec2>) {
    let range = packed.topo.ring_range(c);
    let n = range.len();
    out.clear();
    out.resize(n, DVec2::ZERO);
    for (k, &s) in packed.topo.ring_segments[range].iter().enumerate() {
        // Segment k leaves ring node k towards node k + 1.
        let t = packed.segs.tangent[s as usize]
            * if packed.topo.ring_forward[packed.topo.ring_start[c] as usize + k] {
                1.0
            } else {
                -1.0
            };
        out[k] -= t;
        out[(k + 1) % n] += t;
    }
}

/// Reusable buffers for [`stiffness_matvec`].
#[derive(Clone, Debug, Default)]
pub struct StiffnessWork {
    line: Vec<f64>,
    grad: Vec<DVec2>,
}

/// out = H+ x, the PSD stiffness applied to node displacements `x` (tensions,
/// geometry and parameters of `packed` must be current).
pub fn stiffness_matvec(packed: &Packed, x: &[DVec2], out: &mut [DVec2], work: &mut StiffnessWork) {
    out.iter_mut().for_each(|o| *o = DVec2::ZERO);
    let topo = &packed.topo;
    segment_line_stiffness(packed, &mut work.line);
    for (s, &[a, b]) in topo.segments.iter().enumerate() {
        let (a, b) = (a as usize, b as usize);
        let f = work.line[s] * (normal_projector(packed.segs.tangent[s]) * (x[a] - x[b]));
        out[a] += f;
        out[b] -= f;
    }
    for t in 0..topo.triplets.len() {
        let kappa = triplet_kappa(topo, packed, t);
        if kappa == 0.0 {
            continue;
        }
        let idx = topo.triplets[t].map(|i| i as usize);
        let blocks = bending_blocks(
            packed.pos[idx[0]],
            packed.pos[idx[1]],
            packed.pos[idx[2]],
            kappa,
        );
        for a in 0..3 {
            for b in 0..3 {
                out[idx[a]] += blocks[a][b] * x[idx[b]];
            }
        }
    }
    for (c, p) in packed.params.iter().enumerate() {
        for (k, gradient) in [
            (p.k, area_gradient as fn(&Packed, usize, &mut Vec<DVec2>)),
            (p.kp, perimeter_gradient),
        ] {
            if k == 0.0 {
                continue;
            }
            gradient(packed, c, &mut work.grad);
            let ring = topo.ring(c);
            let gx: f64 = ring
                .iter()
                .zip(&work.grad)
                .map(|(&n, g)| g.dot(x[n as usize]))
                .sum();
            for (&n, g) in ring.iter().zip(&work.grad) {
                out[n as usize] += k * gx * *g;
            }
        }
    }
}
