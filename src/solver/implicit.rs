//! The linearly implicit Euler step (M + dt H+) dr = dt F, with H+ the PSD
//! stiffness the force terms supply (`physics::terms`). Rank-one terms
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
use crate::physics::geometry::normal_projector;
use crate::physics::packed::Packed;
use crate::physics::terms::{ForceTerms, StiffnessPattern, StiffnessSink};
use glam::{DMat2, DVec2};

/// One bordered unknown: its cell and the slots of its couplings.
#[derive(Clone, Debug)]
struct Border {
    cell: u32,
    /// Slots of (border row, node dof) and (node dof, border row) per ring node and axis.
    slots: Vec<[u32; 4]>,
    diag: u32,
}

/// The couplings one registered term declared, with their value slots.
#[derive(Clone, Debug, Default)]
struct TermSlots {
    /// Each declared triplet and the slots of its 3x3 blocks.
    triplets: Vec<(u32, [[[u32; 4]; 3]; 3])>,
    borders: Vec<Border>,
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

/// Bordered operator M + dt H+ for one topology and set of coefficients.
#[derive(Clone, Debug)]
pub struct ImplicitOperator {
    values: Vec<f64>,
    segment_slots: Vec<[[u32; 4]; 4]>,
    /// Slots of each node's diagonal block.
    node_slots: Vec<[u32; 4]>,
    /// What each registered term declared (registration order).
    terms: Vec<TermSlots>,
    ldl: Ldl,
    rhs: Vec<f64>,
}

impl ImplicitOperator {
    /// Builds the pattern (node blocks and segments, plus the bending
    /// triplets and the rank-one borders the terms declare) and its symbolic
    /// factorisation.
    pub fn new(packed: &Packed, terms: &ForceTerms) -> Self {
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
        let declared: Vec<StiffnessPattern> = terms
            .iter()
            .map(|term| {
                let mut pattern = StiffnessPattern::default();
                term.declare_stiffness(packed, &mut pattern);
                pattern
            })
            .collect();
        for &t in declared.iter().flat_map(|d| &d.triplets) {
            let [i, _, k] = topo.triplets[t as usize];
            node_pair(i, k, &mut pairs);
        }
        let mut row = 2 * nodes as u32;
        for &c in declared.iter().flat_map(|d| &d.borders) {
            for &n in topo.ring(c as usize) {
                pairs.push((row, 2 * n));
                pairs.push((row, 2 * n + 1));
            }
            row += 1;
        }
        let dim = row as usize;
        let pattern = SymPattern::from_pairs(dim, pairs);
        let perm = amd_order(&pattern.col_ptr, &pattern.row_idx);
        let ldl = Ldl::new(&pattern, perm);
        let node_slots = (0..nodes as u32).map(|i| block_slots(&ldl, i, i)).collect();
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
        let mut row = 2 * nodes as u32;
        let terms = declared
            .into_iter()
            .map(|d| {
                let triplets = d
                    .triplets
                    .into_iter()
                    .map(|t| {
                        let nodes3 = topo.triplets[t as usize];
                        let mut slots = [[[0u32; 4]; 3]; 3];
                        for a in 0..3 {
                            for b in 0..3 {
                                slots[a][b] = block_slots(&ldl, nodes3[a], nodes3[b]);
                            }
                        }
                        (t, slots)
                    })
                    .collect();
                let borders = d
                    .borders
                    .into_iter()
                    .map(|cell| {
                        let slots = topo
                            .ring(cell as usize)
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
                        let border = Border {
                            cell,
                            slots,
                            diag: ldl.slot(row, row),
                        };
                        row += 1;
                        border
                    })
                    .collect();
                TermSlots { triplets, borders }
            })
            .collect();
        Self {
            values: vec![0.0; ldl.input_len()],
            segment_slots,
            node_slots,
            terms,
            ldl,
            rhs: vec![0.0; dim],
        }
    }

    /// Assembles M + dt H+ from the packed state (tensions and geometry must be
    /// current), each term adding its stiffness.
    pub fn assemble(&mut self, packed: &Packed, dt: f64, terms: &ForceTerms) {
        self.values.iter_mut().for_each(|v| *v = 0.0);
        for (s, slots) in self.segment_slots.iter().enumerate() {
            let b = segment_blocks(
                packed.segs.length[s],
                packed.segs.tangent[s],
                &packed.friction[s],
            );
            add_block(&mut self.values, &slots[0], b.diag);
            add_block(&mut self.values, &slots[1], b.diag);
            add_block(&mut self.values, &slots[2], b.off);
            add_block(&mut self.values, &slots[3], b.off);
        }
        for (term, declared) in terms.iter().zip(&self.terms) {
            let mut assembly = Assembly {
                values: &mut self.values,
                segment_slots: &self.segment_slots,
                node_slots: &self.node_slots,
                tangent: &packed.segs.tangent,
                declared,
                dt,
                triplets: 0,
                borders: 0,
            };
            term.add_stiffness(packed, &mut assembly);
            assert_eq!(
                (assembly.triplets, assembly.borders),
                (declared.triplets.len(), declared.borders.len()),
                "the {} term gave other stiffness couplings than it declared",
                term.name()
            );
        }
    }

    /// Factorises the assembled operator.
    pub fn factorize(&mut self) -> Result<(), ZeroPivot> {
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

/// A term's stiffness written into the operator's values, scaled by dt.
struct Assembly<'a> {
    values: &'a mut [f64],
    segment_slots: &'a [[[u32; 4]; 4]],
    node_slots: &'a [[u32; 4]],
    tangent: &'a [DVec2],
    declared: &'a TermSlots,
    dt: f64,
    /// The declared triplets and borders given so far.
    triplets: usize,
    borders: usize,
}

impl StiffnessSink for Assembly<'_> {
    fn is_step(&self) -> bool {
        true
    }

    fn node(&mut self, i: u32, block: DMat2) {
        add_block(self.values, &self.node_slots[i as usize], self.dt * block);
    }

    fn segment_line(&mut self, s: u32, c: f64) {
        let stiff = (self.dt * c) * normal_projector(self.tangent[s as usize]);
        let slots = &self.segment_slots[s as usize];
        add_block(self.values, &slots[0], stiff);
        add_block(self.values, &slots[1], stiff);
        add_block(self.values, &slots[2], -stiff);
        add_block(self.values, &slots[3], -stiff);
    }

    fn triplet(&mut self, t: u32, blocks: &[[DMat2; 3]; 3]) {
        let (declared, slots) = &self.declared.triplets[self.triplets];
        assert_eq!(*declared, t, "triplets must come in the order declared");
        for a in 0..3 {
            for b in 0..3 {
                add_block(self.values, &slots[a][b], self.dt * blocks[a][b]);
            }
        }
        self.triplets += 1;
    }

    fn rank_one(&mut self, cell: u32, k: f64, gradient: &mut dyn Iterator<Item = DVec2>) {
        let border = &self.declared.borders[self.borders];
        assert_eq!(border.cell, cell, "borders must come in the order declared");
        let dt = self.dt;
        for (g, s) in gradient.zip(&border.slots) {
            add(self.values, s[0], dt * g.x);
            add(self.values, s[1], dt * g.x);
            add(self.values, s[2], dt * g.y);
            add(self.values, s[3], dt * g.y);
        }
        self.values[border.diag as usize] -= dt / k;
        self.borders += 1;
    }
}
