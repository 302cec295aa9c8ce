//! A scalar symmetric positive definite system on the node graph of a tissue
//! (the decoupled friction operator), solved by condensing its chains onto its
//! junctions.
//!
//! The node graph is junctions (nodes with other than two neighbours) joined by
//! chains of two-neighbour nodes. A chain's unknowns form a tridiagonal block T
//! coupled to its two end junctions through one entry each (alpha at its first
//! node, beta at its last), so eliminating the chain changes the junction
//! system only by the corners of T^-1, which one forward sweep of T's LDL^T
//! gives. What is left is a small sparse system on the junctions, factorised by
//! [`Ldl`]. A ring without junctions (a lone cell) gets one of its nodes as a
//! junction and is a chain from that node back to it.
//!
//! Chains are swept in lockstep batches of `LANES` chains of similar length,
//! padded at their start: the pivot recurrence of one chain (a division per
//! node) then overlaps with the other lanes' instead of stalling the core, and
//! the junction factorisation does not carry the chains' fill.
//!
//! The work is split by job: `analysis` finds the chains and junctions, lays
//! the chains into lanes and says where each segment's entries go; `patch`
//! carries an analysis over a topology patch that only lengthened or
//! shortened chains; `numeric` assembles, factorises and solves. This module
//! holds the [`CondensedSolver`] type, the lane storage the three share, and
//! the solver's sizes.

mod analysis;
#[cfg(test)]
mod fixtures;
mod numeric;
mod patch;

use super::ldl::Ldl;
use super::pattern::SymPattern;
use crate::physics::mesh::Topology;
use numeric::Workspace;

/// Chains swept together.
const LANES: usize = 8;

/// No node, junction, cell or chain (a padding cell, a chain node's junction,
/// a junction's cell, an empty lane).
const NONE: u32 = u32::MAX;

/// Symbolic structure and numeric factors of one node graph.
#[derive(Clone, Debug)]
pub struct CondensedSolver {
    /// Chain storage is in cells: batch b's step t, lane q is cell
    /// `batches[b].start + t * LANES + q`.
    cells: usize,
    batches: Vec<Batch>,
    chains: Vec<ChainEnds>,
    /// (cell, node) of every chain node.
    chain_cells: Vec<(u32, u32)>,
    /// The node of each junction unknown.
    junction_nodes: Vec<u32>,
    /// Cells that hold no node (padding): diagonal 1, no coupling.
    pads: Vec<u32>,
    /// Per segment, the value slots of its (first, second) end's diagonal and
    /// of its off-diagonal entry.
    slots: Vec<[u32; 3]>,
    /// The junction system after the chains' elimination: its pattern (a
    /// later analysis with the same one reuses `ldl`'s), values and factors.
    pattern: SymPattern,
    ldl: Ldl,
    /// The values and the numeric factors.
    work: Workspace,
}

/// Up to [`LANES`] chains swept together, all ending at the batch's last step.
#[derive(Clone, Copy, Debug)]
struct Batch {
    /// First cell.
    start: u32,
    steps: u32,
    /// Step of each lane's first node (`steps` for an empty lane).
    first: [u32; LANES],
    /// Chain in each lane, or [`NONE`].
    chain: [u32; LANES],
}

impl Batch {
    /// Its cells, step by step.
    fn cells(&self) -> std::ops::Range<usize> {
        self.start as usize..(self.start + self.steps * LANES as u32) as usize
    }
}

/// How a chain enters the junction system.
#[derive(Clone, Copy, Debug)]
struct ChainEnds {
    /// Junction unknowns at the first and last node's ends (equal for a loop).
    a: u32,
    b: u32,
    /// Junction input slots of (a, a), (b, b) and (a, b).
    aa: u32,
    bb: u32,
    ab: u32,
}

impl ChainEnds {
    /// How often the coupling of a and b lands in its slot: twice for a loop
    /// (a == b, both on a's diagonal), else once.
    fn ab_weight(&self) -> f64 {
        if self.a == self.b { 2.0 } else { 1.0 }
    }
}

impl CondensedSolver {
    /// Finds the chains and junctions of `topo`'s node graph and analyses the
    /// junction system.
    pub fn new(topo: &Topology) -> Self {
        Self::reusing(topo, None)
    }

    /// Number of junction unknowns (nodes with other than two neighbours, and
    /// one node per ring without any).
    pub fn junctions(&self) -> usize {
        self.junction_nodes.len()
    }

    /// Non-zeros of the factors: one multiplier per chain node, the corners
    /// per chain, and the junction factor L, for diagnostics and benchmarks.
    pub fn factor_nnz(&self) -> usize {
        self.chain_cells.len() + 3 * self.chains.len() + self.ldl.factor_nnz()
    }

    /// Independent parts of the junction factorisation (see
    /// [`Ldl::parts`]), for benchmarks.
    pub fn parts(&self) -> usize {
        self.ldl.parts()
    }

    /// Multiply-adds of one factorisation (four per chain node, six per chain,
    /// and the junction factorisation's), for benchmarks.
    pub fn factor_work(&self) -> usize {
        4 * self.chain_cells.len() + 6 * self.chains.len() + self.ldl.factor_work()
    }
}
