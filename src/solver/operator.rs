//! The friction operator M assembled into a sparse solver. When friction is
//! isotropic and mu = 0 on every segment, M = A (x) I2: the x and y components
//! decouple and one scalar matrix of the node graph is factorised (its chains
//! condensed onto its junctions, [`CondensedSolver`]) and solved for both, a
//! quarter of the work of the coupled 2n system, which sparse LDL^T solves.

use super::condensed::CondensedSolver;
use super::ldl::{Ldl, ZeroPivot};
use super::ordering::chain_first_order;
use super::pattern::SymPattern;
use crate::physics::friction::{SegmentFriction, segment_blocks};
use crate::physics::geometry::SegmentGeometry;
use crate::physics::mesh::Topology;
use crate::physics::topology_patch::TopologyChanges;
use glam::DVec2;

/// How the friction operator's unknowns are laid out: one scalar per node
/// (x and y solved separately) or two per node.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unknowns {
    /// M = A (x) I2: one scalar unknown per node, solved for x and y separately.
    Decoupled,
    /// Two unknowns per node (x, y interleaved).
    Coupled,
}

impl Unknowns {
    /// The unknowns the friction coefficients allow: decoupled when every segment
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
}

/// Sparse friction operator and its factorisation for one topology and layout.
#[derive(Clone, Debug)]
pub struct FrictionOperator {
    nodes: usize,
    solver: Solver,
}

/// The factorisation each layout uses.
#[derive(Clone, Debug)]
enum Solver {
    /// The scalar node-graph matrix, its chains condensed onto the junctions.
    Decoupled(Box<CondensedSolver>),
    /// The 2n system by sparse LDL^T.
    Coupled(Box<CoupledSolver>),
}

/// The coupled 2n system: values in [`Ldl`] input order and its factors.
#[derive(Clone, Debug)]
struct CoupledSolver {
    values: Vec<f64>,
    /// The value slots each segment's friction is added to, each symmetric
    /// entry once: the 2x2 blocks aa and bb as (xx, yx, yy) and ab as
    /// (xx, yx, xy, yy).
    slots: Vec<u32>,
    ldl: Ldl,
    component: Vec<f64>,
}

impl CoupledSolver {
    fn new(topo: &Topology) -> Self {
        let nodes = topo.node_count;
        let pairs = topo.segments.iter().flat_map(|&[a, b]| {
            (0..2).flat_map(move |p| {
                (0..2).flat_map(move |q| {
                    [
                        (2 * a + p, 2 * b + q),
                        (2 * a + p, 2 * a + q),
                        (2 * b + p, 2 * b + q),
                    ]
                })
            })
        });
        let pattern = SymPattern::from_pairs(2 * nodes, pairs);
        let perm = chain_first_order(&pattern.col_ptr, &pattern.row_idx);
        let ldl = Ldl::new(&pattern, perm);
        let slots = topo
            .segments
            .iter()
            .flat_map(|&[a, b]| {
                let (xa, ya, xb, yb) = (2 * a, 2 * a + 1, 2 * b, 2 * b + 1);
                [(xa, xa), (ya, xa), (ya, ya), (xb, xb), (yb, xb), (yb, yb)]
                    .into_iter()
                    .chain([(xa, xb), (ya, xb), (xa, yb), (ya, yb)])
                    .map(|(r, c)| ldl.slot(r, c))
                    .collect::<Vec<_>>()
            })
            .collect();
        Self {
            values: vec![0.0; ldl.input_len()],
            slots,
            ldl,
            component: vec![0.0; 2 * nodes],
        }
    }
}

impl FrictionOperator {
    /// Builds the pattern, the fill-reducing order and the symbolic factorisation.
    pub fn new(topo: &Topology, unknowns: Unknowns) -> Self {
        Self::reusing(topo, unknowns, None, None)
    }

    /// [`FrictionOperator::new`] after a topology change, reusing what it can
    /// of `previous`, the operator of the topology before: its analysis
    /// patched when the change was a patch (`changes`, see
    /// [`CondensedSolver::patched`]), else its ordering where the pattern
    /// allows (see [`CondensedSolver::reusing`]).
    pub fn reusing(
        topo: &Topology,
        unknowns: Unknowns,
        previous: Option<Self>,
        changes: Option<&TopologyChanges>,
    ) -> Self {
        let solver = match unknowns {
            Unknowns::Decoupled => {
                let previous = match previous.map(|p| p.solver) {
                    Some(Solver::Decoupled(s)) => Some(s),
                    _ => None,
                };
                let solver = match (previous, changes) {
                    (Some(previous), Some(changes)) => previous
                        .patched(topo, changes)
                        .unwrap_or_else(|p| Box::new(CondensedSolver::reusing(topo, Some(*p)))),
                    (previous, _) => Box::new(CondensedSolver::reusing(topo, previous.map(|p| *p))),
                };
                Solver::Decoupled(solver)
            }
            Unknowns::Coupled => Solver::Coupled(Box::new(CoupledSolver::new(topo))),
        };
        Self {
            nodes: topo.node_count,
            solver,
        }
    }

    /// Number of nodes the operator was built for.
    pub fn nodes(&self) -> usize {
        self.nodes
    }

    /// The unknowns of this operator.
    pub fn unknowns(&self) -> Unknowns {
        match self.solver {
            Solver::Decoupled(_) => Unknowns::Decoupled,
            Solver::Coupled(_) => Unknowns::Coupled,
        }
    }

    /// Multiply-adds of one factorisation, for benchmarks.
    pub fn factor_work(&self) -> usize {
        match &self.solver {
            Solver::Decoupled(s) => s.factor_work(),
            Solver::Coupled(s) => s.ldl.factor_work(),
        }
    }

    /// Independent parts of the factorisation (the leaves of its nested
    /// dissection; 1 when it has none), for benchmarks.
    pub fn parts(&self) -> usize {
        match &self.solver {
            Solver::Decoupled(s) => s.parts(),
            Solver::Coupled(s) => s.ldl.parts(),
        }
    }

    /// Non-zeros of the factors, for benchmarks.
    pub fn factor_nnz(&self) -> usize {
        match &self.solver {
            Solver::Decoupled(s) => s.factor_nnz(),
            Solver::Coupled(s) => s.ldl.factor_nnz(),
        }
    }

    /// Writes the friction of every segment (its length, tangent and
    /// coefficients) into the matrix values. The decoupled layout needs only
    /// l eta / 3 and l eta / 6 per segment, so no 2x2 blocks are formed.
    pub fn assemble(&mut self, segs: &SegmentGeometry, friction: &[SegmentFriction]) {
        match &mut self.solver {
            Solver::Decoupled(s) => {
                // Isotropic and inviscid: the blocks are l eta (1/3, 1/6) I.
                s.assemble(
                    segs.length
                        .iter()
                        .zip(friction)
                        .map(|(&l, f)| (l * f.eta_par * (1.0 / 3.0), l * f.eta_par * (1.0 / 6.0))),
                );
            }
            Solver::Coupled(s) => {
                s.values.iter_mut().for_each(|v| *v = 0.0);
                for (seg, (slots, f)) in s.slots.chunks_exact(10).zip(friction).enumerate() {
                    let b = segment_blocks(segs.length[seg], segs.tangent[seg], f);
                    let (d, o) = (b.diag, b.off);
                    let entries = [
                        d.x_axis.x, d.x_axis.y, d.y_axis.y, d.x_axis.x, d.x_axis.y, d.y_axis.y,
                        o.x_axis.x, o.x_axis.y, o.y_axis.x, o.y_axis.y,
                    ];
                    for (&slot, v) in slots.iter().zip(entries) {
                        s.values[slot as usize] += v;
                    }
                }
            }
        }
    }

    /// Numerically factorises the assembled matrix; fails unless it is positive definite.
    pub fn factorize(&mut self) -> Result<(), ZeroPivot> {
        match &mut self.solver {
            Solver::Decoupled(s) => s.factorize(),
            Solver::Coupled(s) => s.ldl.factorize_positive_definite(&s.values),
        }
    }

    /// Solves M v = f for the node velocities.
    pub fn solve(&mut self, forces: &[DVec2], velocity: &mut [DVec2]) {
        match &mut self.solver {
            // x and y are the two right-hand sides of one scalar system.
            Solver::Decoupled(s) => s.solve2(
                bytemuck::cast_slice(forces),
                bytemuck::cast_slice_mut(velocity),
            ),
            Solver::Coupled(s) => {
                for (c, f) in s.component.chunks_exact_mut(2).zip(forces) {
                    c[0] = f.x;
                    c[1] = f.y;
                }
                s.ldl.solve_in_place(&mut s.component);
                for (v, c) in velocity.iter_mut().zip(s.component.chunks_exact(2)) {
                    *v = DVec2::new(c[0], c[1]);
                }
            }
        }
    }
}
