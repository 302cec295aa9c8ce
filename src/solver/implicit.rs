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
use super::ordering::{GONE, amd_order, carried_order, expand_order};
use super::pattern::SymPattern;
use crate::physics::friction::segment_blocks;
use crate::physics::geometry::normal_projector;
use crate::physics::packed::Packed;
use crate::physics::terms::{ForceTerms, StiffnessPattern, StiffnessSink};
use crate::physics::topology_patch::REMOVED;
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
    /// The order of the pattern's vertices (nodes, then borders) the
    /// factorisation eliminates them in.
    order: Vec<u32>,
    /// Nodes of the topology it was built for.
    nodes: usize,
    /// Factor work per unknown of the last fresh minimum-degree ordering this
    /// one descends from.
    fresh_work: f64,
    /// Whether the ordering is a fresh minimum degree (else carried over).
    reordered: bool,
}

/// How much more factor work per unknown a carried-over ordering may cost
/// than the fresh minimum-degree ordering it descends from before the next
/// analysis orders afresh.
const CARRIED_WORK_GROWTH: f64 = 0.1;

/// The operator a new analysis may start from: the last one, and the new
/// index of each of its nodes (the node it merged into for a collapsed one,
/// [`REMOVED`] if gone).
pub struct Predecessor<'a> {
    /// The operator of the last topology.
    pub operator: ImplicitOperator,
    /// New index of each of its nodes, the node a collapsed one merged into,
    /// or [`REMOVED`].
    pub node_of: &'a [u32],
}

impl ImplicitOperator {
    /// Builds the pattern (node blocks and segments, plus the bending
    /// triplets and the rank-one borders the terms declare) and its symbolic
    /// factorisation under a fresh minimum-degree ordering.
    pub fn new(packed: &Packed, terms: &ForceTerms) -> Self {
        Self::reusing(packed, terms, None)
    }

    /// [`ImplicitOperator::new`], starting from the last operator's ordering
    /// when its topology was only patched since (a remesh pass): at a
    /// thousand cells a remesh event happens at nearly every implicit step,
    /// and the minimum-degree search would be a third of the analysis. The
    /// carried ordering is kept while its factor work per unknown stays
    /// within `CARRIED_WORK_GROWTH` of the fresh ordering it descends from.
    pub fn reusing(packed: &Packed, terms: &ForceTerms, from: Option<Predecessor>) -> Self {
        let topo = &packed.topo;
        let nodes = topo.node_count;
        // The pattern by nodes (one vertex per node, standing for its x and y)
        // and borders (one unknown each), expanded to unknowns.
        let mut pairs: Vec<(u32, u32)> = topo.segments.iter().map(|&[a, b]| (a, b)).collect();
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
            pairs.push((i, k));
        }
        let mut vertex = nodes as u32;
        for &c in declared.iter().flat_map(|d| &d.borders) {
            pairs.extend(topo.ring(c as usize).iter().map(|&n| (vertex, n)));
            vertex += 1;
        }
        let mut widths = vec![2u32; nodes];
        widths.resize(vertex as usize, 1);
        let dim = 2 * nodes + (vertex as usize - nodes);
        let blocks = SymPattern::from_pairs(vertex as usize, pairs);
        let pattern = blocks.expand(&widths);
        let borders = vertex as usize - nodes;
        let carried = from.filter(|p| {
            p.node_of.len() == p.operator.nodes
                && p.operator.order.len() == p.operator.nodes + borders
        });
        let (order, ldl, fresh_work, reordered) = match carried {
            Some(Predecessor { operator, node_of }) => {
                // A removed node is gone from the ordering; the borders stay.
                const _: () = assert!(REMOVED == GONE);
                let moved: Vec<u32> = node_of
                    .iter()
                    .copied()
                    .chain((0..borders as u32).map(|b| nodes as u32 + b))
                    .collect();
                let order = carried_order(&blocks, &operator.order, &moved);
                let ldl = Ldl::new(&pattern, expand_order(&order, &widths));
                let work = ldl.factor_work() as f64 / dim as f64;
                if work <= (1.0 + CARRIED_WORK_GROWTH) * operator.fresh_work {
                    (order, ldl, operator.fresh_work, false)
                } else {
                    Self::ordered_afresh(&blocks, &pattern, &widths)
                }
            }
            None => Self::ordered_afresh(&blocks, &pattern, &widths),
        };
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
            order,
            nodes,
            fresh_work,
            reordered,
        }
    }

    /// The vertex order, symbolic factorisation, work per unknown and
    /// reordered flag of a fresh minimum-degree ordering of `blocks`.
    fn ordered_afresh(
        blocks: &SymPattern,
        pattern: &SymPattern,
        widths: &[u32],
    ) -> (Vec<u32>, Ldl, f64, bool) {
        let order = amd_order(&blocks.col_ptr, &blocks.row_idx);
        let ldl = Ldl::new(pattern, expand_order(&order, widths));
        let work = ldl.factor_work() as f64 / pattern.dim() as f64;
        (order, ldl, work, true)
    }

    /// Whether this operator's ordering is a fresh minimum degree rather
    /// than the last operator's carried over.
    pub fn reordered(&self) -> bool {
        self.reordered
    }

    /// Multiply-adds of one factorisation, a measure of the ordering's fill.
    pub fn factor_work(&self) -> usize {
        self.ldl.factor_work()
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::topology_patch::TopologyChanges;
    use crate::physics::topology_patch::tests::{Edit, random_edit};
    use crate::random::SplitMix64;
    use crate::scene::{Geometry, Layout, defaults::default_scene};
    use crate::simulation::Simulation;

    /// The packed state of a 200-cell Voronoi cluster with the default
    /// scene's coefficients (area stiffness, so every cell has a border).
    fn cluster() -> Packed {
        let mut scene = default_scene();
        scene.geometry = Geometry::Cluster {
            cells: 200,
            segment_length: 0.2,
            center: (0.0, 0.0),
            rotation: 0.0,
            layout: Layout::Voronoi { seed: 2, relax: 3 },
        };
        Simulation::from_scene(&scene)
            .expect("the cluster builds")
            .packed()
            .state
            .clone()
    }

    /// `packed` after `edit`: a split node at the midpoint of its segment,
    /// every other node where it was.
    fn edited(packed: &Packed, edit: &Edit) -> Packed {
        let mut pos = vec![DVec2::NAN; edit.node_count];
        for (i, &to) in edit.node_of.iter().enumerate() {
            if to != REMOVED {
                pos[to as usize] = packed.pos[i];
            }
        }
        for ring in &edit.rings {
            for k in 0..ring.len() {
                let n = ring[k] as usize;
                if pos[n].is_nan() {
                    let (before, after) = (
                        ring[(k + ring.len() - 1) % ring.len()],
                        ring[(k + 1) % ring.len()],
                    );
                    pos[n] = 0.5 * (pos[before as usize] + pos[after as usize]);
                }
            }
        }
        let mut next = Packed::new(
            pos,
            &edit.rings,
            packed.params.clone(),
            packed.rules.clone(),
            packed.polarity.clone(),
            packed.inner,
        )
        .expect("the edited rings are a valid topology");
        next.update_geometry();
        next.update_tensions();
        next
    }

    /// Velocities of one implicit step of `op` for `packed` and the forces `f`.
    fn step(
        op: &mut ImplicitOperator,
        packed: &Packed,
        terms: &ForceTerms,
        f: &[DVec2],
    ) -> Vec<DVec2> {
        op.assemble(packed, 0.01, terms);
        op.factorize().expect("the operator is definite");
        let mut v = vec![DVec2::ZERO; f.len()];
        op.solve(f, 0.01, &mut v);
        v
    }

    /// Through chains of random splits and collapses, an operator ordered by
    /// the last one's carried ordering steps as one ordered afresh (to
    /// rounding), its factor work stays within the allowed growth of the
    /// fresh ordering it descends from, and most analyses carry the order.
    #[test]
    fn a_carried_ordering_steps_like_a_fresh_one() {
        let terms = ForceTerms::builtin();
        let mut rng = SplitMix64(5);
        let mut packed = cluster();
        let mut op = ImplicitOperator::new(&packed, &terms);
        let (mut carried, mut edits) = (0, 0);
        while edits < 120 {
            let edit = random_edit(&packed.topo, &mut rng);
            if crate::physics::mesh::Topology::from_rings(edit.node_count, &edit.rings).is_err() {
                continue; // a collapse that would break the topology
            }
            edits += 1;
            let next = edited(&packed, &edit);
            let changes = TopologyChanges {
                node_of: edit.node_of.clone(),
                merged: edit.merged.clone(),
                ..Default::default()
            };
            let moved = changes.node_moves();
            let from = Predecessor {
                operator: op,
                node_of: &moved,
            };
            op = ImplicitOperator::reusing(&next, &terms, Some(from));
            let mut fresh = ImplicitOperator::new(&next, &terms);
            carried += usize::from(!op.reordered());
            let work = op.factor_work() as f64 / fresh.factor_work() as f64;
            assert!(
                work <= 1.0 + 2.0 * CARRIED_WORK_GROWTH,
                "edit {edits}: the carried ordering costs {work:.3} times a fresh one"
            );
            let f: Vec<DVec2> = (0..next.pos.len())
                .map(|_| DVec2::new(rng.uniform() - 0.5, rng.uniform() - 0.5))
                .collect();
            let (a, b) = (
                step(&mut op, &next, &terms, &f),
                step(&mut fresh, &next, &terms, &f),
            );
            let scale = b.iter().fold(0.0f64, |m, v| m.max(v.length()));
            let worst = a
                .iter()
                .zip(&b)
                .fold(0.0f64, |m, (p, q)| m.max(p.distance(*q)));
            assert!(
                worst <= 1e-10 * scale,
                "edit {edits}: velocities differ by {worst:e} (largest {scale:e})"
            );
            packed = next;
        }
        assert!(
            carried > 100,
            "{carried} of {edits} analyses carried the order"
        );
    }
}
