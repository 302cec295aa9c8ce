//! The potential U (Eq. 2) term by term: each function adds its forces
//! F = -dU/dr (tension frozen, Eq. 3) into `forces` and returns its energy.

use super::geometry::{CellGeometry, SegmentGeometry, area_gradients};
use super::mesh::{NO_CELL, Topology};
use super::params::{CellParams, Walls};
use glam::DVec2;

/// Area term K/2 (A - A0)^2 of every cell.
pub fn area(
    topo: &Topology,
    pos: &[DVec2],
    cells: &CellGeometry,
    params: &[CellParams],
    forces: &mut [DVec2],
) -> f64 {
    params
        .iter()
        .enumerate()
        .map(|(c, p)| cell_area(topo.ring(c), pos, cells.area[c], p, forces))
        .sum()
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

/// Perimeter term Kp/2 (L - L0)^2 of every cell.
pub fn perimeter(
    topo: &Topology,
    cells: &CellGeometry,
    segs: &SegmentGeometry,
    params: &[CellParams],
    forces: &mut [DVec2],
) -> f64 {
    let mut energy = 0.0;
    for (c, p) in params.iter().enumerate() {
        if p.kp == 0.0 {
            continue;
        }
        let excess = cells.perimeter[c] - p.l0;
        energy += 0.5 * p.kp * excess * excess;
        for &s in &topo.ring_segments[topo.ring_range(c)] {
            let [a, b] = topo.segments[s as usize];
            let f = p.kp * excess * segs.tangent[s as usize];
            forces[a as usize] += f;
            forces[b as usize] -= f;
        }
    }
    energy
}

/// Surface tension term sum gamma l, with gamma held fixed.
pub fn tension(
    topo: &Topology,
    segs: &SegmentGeometry,
    gamma: &[f64],
    forces: &mut [DVec2],
) -> f64 {
    let mut energy = 0.0;
    for (s, &[a, b]) in topo.segments.iter().enumerate() {
        energy += gamma[s] * segs.length[s];
        let f = gamma[s] * segs.tangent[s];
        forces[a as usize] += f;
        forces[b as usize] -= f;
    }
    energy
}

/// Bending term 2 kappa (1 - t_ij . t_jk) / (l_ij + l_jk) over every triplet; a
/// triplet shared by two cells uses the mean of their kappa.
pub fn bending(topo: &Topology, pos: &[DVec2], params: &[CellParams], forces: &mut [DVec2]) -> f64 {
    let mut energy = 0.0;
    for (t, &[i, j, k]) in topo.triplets.iter().enumerate() {
        let [c0, c1] = topo.triplet_cells[t];
        let kappa = if c1 == NO_CELL {
            params[c0 as usize].kappa
        } else {
            0.5 * (params[c0 as usize].kappa + params[c1 as usize].kappa)
        };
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

/// Wall term: a node beyond y = +-d feels a constant force w back into the channel.
pub fn walls(pos: &[DVec2], walls: &Walls, forces: &mut [DVec2]) -> f64 {
    let mut energy = 0.0;
    for (p, f) in pos.iter().zip(forces.iter_mut()) {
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
