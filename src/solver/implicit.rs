//! The linearly implicit Euler step (M + dt H+) dr = dt F, with H+ the PSD
//! stiffness of `physics::stiffness`. The rank-one area and perimeter terms
//! k g g^T are not assembled as dense per-cell blocks; each becomes one extra
//! unknown s = k g^T dr of a bordered, quasi-definite system
//!
//! ```text
//! [ M + dt H_sparse   dt G     ] [dr]   [dt F]
//! [ dt G^T           -dt / k   ] [s ] = [ 0  ]
//! ```
//!
//! which the LDL^T factorisation handles without pivoting.

use super::ldl::{Ldl, ZeroPivot};
use super::ordering::amd_order;
use super::pattern::SymPattern;
use crate::physics::friction::segment_blocks;
use crate::physics::packed::Packed;
use crate::physics::params::Walls;
use crate::physics::stiffness::{
    area_gradient, bending_blocks, normal_projector, perimeter_gradient, segment_line_stiffness,
    triplet_kappa,
};
use glam::{DMat2, DVec2};

/// Which rank-one term a border unknown carries.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum BorderKind {
    Area,
    Perimeter,
}

/// One bordered unknown: its cell, its term and the slots of its couplings.
#[derive(Clone, Debug)]
struct Border {
    cell: usize,
    kind: BorderKind,
    /// Slots of (border row, node dof) and (node dof, border row) per ring node and axis.
    slots: Vec<[u32; 4]>,
    diag: u32,
}

/// Marks the mirrored orientation of an off-diagonal entry, which the
/// assembly skips because the other orientation carries its value.
const MIRRORED: u32 = u32::MAX;

/// The input slot of entry (r, c) for an assembly that writes both triangles.
fn entry_slot(ldl: &Ldl, r: u32, c: u32) -> u32 {
    ldl.oriented_slot(r, c).unwrap_or(MIRRORED)
}

/// Block slots (xx, yx, xy, yy) of the 2x2 block coupling node r (rows) to node c.
fn block_slots(ldl: &Ldl, r: u32, c: u32) -> [u32; 4] {
    [
        entry_slot(ldl, 2 * r, 2 * c),
        entry_slot(ldl, 2 * r + 1, 2 * c),
        entry_slot(ldl, 2 * r, 2 * c + 1),
        entry_slot(ldl, 2 * r + 1, 2 * c + 1),
    ]
}

/// Adds `v` at `slot` unless it is the mirrored orientation.
fn add(values: &mut [f64], slot: u32, v: f64) {
    if slot != MIRRORED {
        values[slot as usize] += v;
    }
}

fn add_block(values: &mut [f64], slots: &[u32; 4], m: DMat2) {
    add(values, slots[0], m.x_axis.x);
    add(values, slots[1], m.x_axis.y);
    add(values, slots[2], m.y_axis.x);
    add(values, slots[3], m.y_axis.y);
}

/// Bordered operator M + dt H+ for one topology and set of active terms.
#[derive(Clone, Debug)]
pub struct ImplicitOperator {
    nodes: usize,
    values: Vec<f64>,
    segment_slots: Vec<[[u32; 4]; 4]>,
    /// Slot of each node's (y, y) diagonal entry, for the wall stiffness.
    node_yy: Vec<u32>,
    triplets: Vec<(usize, [[[u32; 4]; 3]; 3])>,
    borders: Vec<Border>,
    ldl: Ldl,
    rhs: Vec<f64>,
    line: Vec<f64>,
    grad: Vec<DVec2>,
}

impl ImplicitOperator {
    /// Builds the pattern (node blocks, bending couplings of triplets with
    /// kappa > 0, one border unknown per cell with K > 0 and per cell with Kp > 0)
    /// and its symbolic factorisation.
    pub fn new(packed: &Packed) -> Self {
        let topo = &packed.topo;
        let nodes = topo.node_count;
        let mut pairs: Vec<(u32, u32)> = Vec::new();
        let node_pair = |a: u32, b: u32, pairs: &mut Vec<(u32, u32)>| {
            for p in 0..2 {
                for q in 0..2 {
                    pairs.push((2 * a + p, 2 * b + q));
                    pairs.push((2 * a + p, 2 * a + q));
                    pairs.push((2 * b + p, 2 * b + q));
                }
            }
        };
        for &[a, b] in &topo.segments {
            node_pair(a, b, &mut pairs);
        }
        let bent: Vec<usize> = (0..topo.triplets.len())
            .filter(|&t| triplet_kappa(topo, packed, t) > 0.0)
            .collect();
        for &t in &bent {
            let [i, _, k] = topo.triplets[t];
            node_pair(i, k, &mut pairs);
        }
        let mut border_specs = Vec::new();
        for (c, p) in packed.params.iter().enumerate() {
            if p.k > 0.0 {
                border_specs.push((c, BorderKind::Area));
            }
            if p.kp > 0.0 {
                border_specs.push((c, BorderKind::Perimeter));
            }
        }
        for (b, &(c, _)) in border_specs.iter().enumerate() {
            let row = (2 * nodes + b) as u32;
            for &n in topo.ring(c) {
                pairs.push((row, 2 * n));
                pairs.push((row, 2 * n + 1));
            }
        }
        let dim = 2 * nodes + border_specs.len();
        let pattern = SymPattern::from_pairs(dim, pairs);
        let perm = amd_order(&pattern.col_ptr, &pattern.row_idx);
        let ldl = Ldl::new(&pattern, perm);
        let node_yy = (0..nodes as u32)
            .map(|i| ldl.slot(2 * i + 1, 2 * i + 1))
            .collect();
        let segment_slots = topo
            .segments
            .iter()
            .map(|&[a, b]| {
                [
                    block_slots(&ldl, a, a),
                    block_slots(&ldl, b, b),
                    block_slots(&ldl, a, b),
                    block_slots(&ldl, b, a),
                ]
            })
            .collect();
        let triplets = bent
            .into_iter()
            .map(|t| {
                let nodes3 = topo.triplets[t];
                let mut slots = [[[0u32; 4]; 3]; 3];
                for a in 0..3 {
                    for b in 0..3 {
                        slots[a][b] = block_slots(&ldl, nodes3[a], nodes3[b]);
                    }
                }
                (t, slots)
            })
            .collect();
        let borders = border_specs
            .iter()
            .enumerate()
            .map(|(b, &(cell, kind))| {
                let row = (2 * nodes + b) as u32;
                let slots = topo
                    .ring(cell)
                    .iter()
                    .map(|&n| {
                        [
                            entry_slot(&ldl, row, 2 * n),
                            entry_slot(&ldl, 2 * n, row),
                            entry_slot(&ldl, row, 2 * n + 1),
                            entry_slot(&ldl, 2 * n + 1, row),
                        ]
                    })
                    .collect();
                Border {
                    cell,
                    kind,
                    slots,
                    diag: ldl.slot(row, row),
                }
            })
            .collect();
        Self {
            nodes,
            values: vec![0.0; ldl.input_len()],
            segment_slots,
            node_yy,
            triplets,
            borders,
            ldl,
            rhs: vec![0.0; dim],
            line: Vec::new(),
            grad: Vec::new(),
        }
    }

    /// Whether this operator's structure still fits `packed` (same topology size
    /// and the same cells with area, perimeter and bending terms).
    pub fn fits(&self, packed: &Packed) -> bool {
        let borders = packed
            .params
            .iter()
            .map(|p| (p.k > 0.0) as usize + (p.kp > 0.0) as usize)
            .sum::<usize>();
        let bent = (0..packed.topo.triplets.len())
            .filter(|&t| triplet_kappa(&packed.topo, packed, t) > 0.0)
            .count();
        self.nodes == packed.topo.node_count
            && self.borders.len() == borders
            && self.triplets.len() == bent
    }

    /// Assembles M + dt H+ from the packed state (tensions and geometry must be
    /// current) and factorises it.
    ///
    /// The wall potential is piecewise linear, so its Hessian vanishes and a
    /// large step would throw nodes far across a wall and back. Nodes within
    /// delta (a quarter of the shortest segment) of a wall get the stiffness
    /// w / delta of the wall smoothed over that width, which bounds their
    /// excursion beyond the wall by about delta.
    pub fn factorize(
        &mut self,
        packed: &Packed,
        dt: f64,
        walls: Option<&Walls>,
    ) -> Result<(), ZeroPivot> {
        self.values.iter_mut().for_each(|v| *v = 0.0);
        if let Some(w) = walls {
            let delta = 0.25
                * packed
                    .segs
                    .length
                    .iter()
                    .copied()
                    .fold(f64::INFINITY, f64::min);
            for (p, &slot) in packed.pos.iter().zip(&self.node_yy) {
                if p.y.abs() > w.d - delta {
                    self.values[slot as usize] += dt * w.w / delta;
                }
            }
        }
        segment_line_stiffness(packed, &mut self.line);
        for (s, slots) in self.segment_slots.iter().enumerate() {
            let b = segment_blocks(
                packed.segs.length[s],
                packed.segs.tangent[s],
                &packed.friction[s],
            );
            let stiff = (dt * self.line[s]) * normal_projector(packed.segs.tangent[s]);
            add_block(&mut self.values, &slots[0], b.diag + stiff);
            add_block(&mut self.values, &slots[1], b.diag + stiff);
            add_block(&mut self.values, &slots[2], b.off - stiff);
            add_block(&mut self.values, &slots[3], b.off - stiff);
        }
        for (t, slots) in &self.triplets {
            let [i, j, k] = packed.topo.triplets[*t];
            let kappa = triplet_kappa(&packed.topo, packed, *t);
            let blocks = bending_blocks(
                packed.pos[i as usize],
                packed.pos[j as usize],
                packed.pos[k as usize],
                kappa,
            );
            for a in 0..3 {
                for b in 0..3 {
                    add_block(&mut self.values, &slots[a][b], dt * blocks[a][b]);
                }
            }
        }
        for border in &self.borders {
            let p = &packed.params[border.cell];
            let k = match border.kind {
                BorderKind::Area => {
                    area_gradient(packed, border.cell, &mut self.grad);
                    p.k
                }
                BorderKind::Perimeter => {
                    perimeter_gradient(packed, border.cell, &mut self.grad);
                    p.kp
                }
            };
            for (g, s) in self.grad.iter().zip(&border.slots) {
                add(&mut self.values, s[0], dt * g.x);
                add(&mut self.values, s[1], dt * g.x);
                add(&mut self.values, s[2], dt * g.y);
                add(&mut self.values, s[3], dt * g.y);
            }
            self.values[border.diag as usize] -= dt / k;
        }
        self.ldl.factorize(&self.values)
    }

    /// Solves for the displacement of one step, dr = dt (M + dt H+)^-1 F, and
    /// writes the mean velocity dr / dt.
    pub fn solve(&mut self, forces: &[DVec2], dt: f64, velocity: &mut [DVec2]) {
        self.rhs.iter_mut().for_each(|r| *r = 0.0);
        for (r, f) in self.rhs.chunks_exact_mut(2).zip(forces) {
            r[0] = dt * f.x;
            r[1] = dt * f.y;
        }
        self.ldl.solve_in_place(&mut self.rhs);
        for (v, r) in velocity.iter_mut().zip(self.rhs.chunks_exact(2)) {
            *v = DVec2::new(r[0], r[1]) / dt;
        }
    }
}
