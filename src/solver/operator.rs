//! The friction operator M assembled into a sparse LDL^T solver. When friction
//! is isotropic and mu = 0 on every segment, M = A (x) I2: the x and y
//! components decouple and one scalar matrix of the node graph is factorised
//! and solved twice, a quarter of the work of the coupled 2n system.

use super::ldl::{Ldl, ZeroPivot};
use super::ordering::chain_first_order;
use super::pattern::SymPattern;
use crate::physics::friction::{SegmentFriction, segment_blocks};
use crate::physics::geometry::SegmentGeometry;
use crate::physics::mesh::Topology;
use glam::DVec2;

/// How the unknowns are laid out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// M = A (x) I2: one scalar unknown per node, solved for x and y separately.
    Decoupled,
    /// Two unknowns per node (x, y interleaved).
    Coupled,
}

impl Layout {
    /// The layout the friction coefficients allow: decoupled when every segment
    /// is isotropic and has no internal viscosity.
    pub fn for_friction(friction: &[SegmentFriction]) -> Self {
        if friction
            .iter()
            .all(|f| f.eta_par == f.eta_perp && f.mu == 0.0)
        {
            Self::Decoupled
        } else {
            Self::Coupled
        }
    }

    /// Unknowns per node.
    pub fn dofs_per_node(self) -> usize {
        match self {
            Self::Decoupled => 1,
            Self::Coupled => 2,
        }
    }
}

/// Sparse friction operator and its factorisation for one topology and layout.
#[derive(Clone, Debug)]
pub struct FrictionOperator {
    layout: Layout,
    values: Vec<f64>,
    /// The value slots each segment's friction is added to, each symmetric
    /// entry once: decoupled 3 per segment, coupled 10 (see [`FrictionOperator::new`]).
    slots: Vec<u32>,
    ldl: Ldl,
    component: Vec<f64>,
}

impl FrictionOperator {
    /// Builds the pattern, the fill-reducing order and the symbolic factorisation.
    pub fn new(topo: &Topology, layout: Layout) -> Self {
        let nodes = topo.node_count;
        let per = layout.dofs_per_node() as u32;
        let pairs = topo.segments.iter().flat_map(|&[a, b]| {
            (0..per).flat_map(move |p| {
                (0..per).flat_map(move |q| {
                    [
                        (per * a + p, per * b + q),
                        (per * a + p, per * a + q),
                        (per * b + p, per * b + q),
                    ]
                })
            })
        });
        let pattern = SymPattern::from_pairs(per as usize * nodes, pairs);
        let perm = chain_first_order(&pattern.col_ptr, &pattern.row_idx);
        let ldl = Ldl::new(&pattern, perm);
        // Each symmetric entry once: decoupled [aa, bb, ab]; coupled the 2x2
        // blocks aa and bb as (xx, yx, yy) and ab as (xx, yx, xy, yy).
        let slots = topo
            .segments
            .iter()
            .flat_map(|&[a, b]| match layout {
                Layout::Decoupled => vec![ldl.slot(a, a), ldl.slot(b, b), ldl.slot(a, b)],
                Layout::Coupled => {
                    let (xa, ya, xb, yb) = (2 * a, 2 * a + 1, 2 * b, 2 * b + 1);
                    [(xa, xa), (ya, xa), (ya, ya), (xb, xb), (yb, xb), (yb, yb)]
                        .into_iter()
                        .chain([(xa, xb), (ya, xb), (xa, yb), (ya, yb)])
                        .map(|(r, c)| ldl.slot(r, c))
                        .collect()
                }
            })
            .collect();
        Self {
            layout,
            values: vec![0.0; ldl.input_len()],
            slots,
            ldl,
            component: vec![0.0; per as usize * nodes],
        }
    }

    /// Number of nodes the operator was built for.
    pub fn nodes(&self) -> usize {
        self.component.len() / self.layout.dofs_per_node()
    }

    /// The layout of this operator.
    pub fn layout(&self) -> Layout {
        self.layout
    }

    /// Multiply-adds of one factorisation, for benchmarks.
    pub fn factor_work(&self) -> usize {
        self.ldl.factor_work()
    }

    /// Non-zeros of the factor, for benchmarks.
    pub fn factor_nnz(&self) -> usize {
        self.ldl.factor_nnz()
    }

    /// Writes the friction of every segment (its length, tangent and
    /// coefficients) into the matrix values. The decoupled layout needs only
    /// l eta / 3 and l eta / 6 per segment, so no 2x2 blocks are formed.
    pub fn assemble(&mut self, segs: &SegmentGeometry, friction: &[SegmentFriction]) {
        self.values.iter_mut().for_each(|v| *v = 0.0);
        match self.layout {
            Layout::Decoupled => {
                for ((s, &l), f) in self.slots.chunks_exact(3).zip(&segs.length).zip(friction) {
                    // Isotropic and inviscid: the blocks are l eta (1/3, 1/6) I.
                    let diag = l * f.eta_par * (1.0 / 3.0);
                    let off = l * f.eta_par * (1.0 / 6.0);
                    for (&slot, v) in s.iter().zip([diag, diag, off]) {
                        self.values[slot as usize] += v;
                    }
                }
            }
            Layout::Coupled => {
                for (seg, (s, f)) in self.slots.chunks_exact(10).zip(friction).enumerate() {
                    let b = segment_blocks(segs.length[seg], segs.tangent[seg], f);
                    let (d, o) = (b.diag, b.off);
                    let entries = [
                        d.x_axis.x, d.x_axis.y, d.y_axis.y, d.x_axis.x, d.x_axis.y, d.y_axis.y,
                        o.x_axis.x, o.x_axis.y, o.y_axis.x, o.y_axis.y,
                    ];
                    for (&slot, v) in s.iter().zip(entries) {
                        self.values[slot as usize] += v;
                    }
                }
            }
        }
    }

    /// Numerically factorises the assembled matrix; fails unless it is positive definite.
    pub fn factorize(&mut self) -> Result<(), ZeroPivot> {
        self.ldl.factorize(&self.values)?;
        if self.ldl.is_positive_definite() {
            Ok(())
        } else {
            Err(ZeroPivot(usize::MAX))
        }
    }

    /// Solves M v = f for the node velocities.
    pub fn solve(&mut self, forces: &[DVec2], velocity: &mut [DVec2]) {
        match self.layout {
            Layout::Decoupled => {
                // x and y are the two right-hand sides of one scalar system.
                self.ldl.solve2(
                    bytemuck::cast_slice(forces),
                    bytemuck::cast_slice_mut(velocity),
                );
            }
            Layout::Coupled => {
                for (c, f) in self.component.chunks_exact_mut(2).zip(forces) {
                    c[0] = f.x;
                    c[1] = f.y;
                }
                self.ldl.solve_in_place(&mut self.component);
                for (v, c) in velocity.iter_mut().zip(self.component.chunks_exact(2)) {
                    *v = DVec2::new(c[0], c[1]);
                }
            }
        }
    }
}
