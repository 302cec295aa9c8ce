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
//! Chains are swept in lockstep batches of [`LANES`] chains of similar length,
//! padded at their start: the pivot recurrence of one chain (a division per
//! node) then overlaps with the other lanes' instead of stalling the core, and
//! the junction factorisation does not carry the chains' fill.

use super::ldl::{Ldl, ZeroPivot};
use super::ordering::amd_order;
use super::pattern::SymPattern;
use crate::physics::mesh::{NodeLists, Topology};
use crate::physics::topology_patch::TopologyChanges;

/// Chains swept together.
const LANES: usize = 8;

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

/// The numeric arrays of a [`CondensedSolver`], sized by its layout; a new
/// analysis recycles the last one's (their contents are overwritten before
/// they are read).
#[derive(Clone, Debug, Default)]
struct Workspace {
    /// The assembled values: chain diagonals (one per cell), chain couplings
    /// to the previous node (one per cell), each chain's (alpha, beta), then
    /// the junction system's entries in [`Ldl`] input order.
    values: Vec<f64>,
    /// Per cell: the multiplier of L (coupling / previous pivot), the
    /// reciprocal pivot, and P / d for entry P of L^-1 e_first (e_first: the
    /// chain's first node), the weight of the cell in (T^-1 b)_first.
    l: Vec<f64>,
    inv_d: Vec<f64>,
    first_weight: Vec<f64>,
    /// Per cell: the chain part of a solve (two right-hand sides).
    u: Vec<[f64; 2]>,
    /// The junction system's values, right-hand sides and solutions.
    junction_input: Vec<f64>,
    junction_rhs: Vec<[f64; 2]>,
    junction_x: Vec<[f64; 2]>,
}

impl Workspace {
    /// This workspace's arrays resized for `cells` cells, `values` values and
    /// a junction system of `junctions` unknowns and `junction_values` values.
    fn resized(
        mut self,
        cells: usize,
        values: usize,
        junctions: usize,
        junction_values: usize,
    ) -> Self {
        fn resize<T: Clone + Default>(v: &mut Vec<T>, n: usize) {
            v.truncate(n);
            v.resize(n, T::default());
        }
        resize(&mut self.values, values);
        resize(&mut self.l, cells);
        resize(&mut self.inv_d, cells);
        resize(&mut self.first_weight, cells);
        resize(&mut self.u, cells);
        resize(&mut self.junction_input, junction_values);
        resize(&mut self.junction_rhs, junctions);
        resize(&mut self.junction_x, junctions);
        self
    }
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

/// A chain found in the graph: its end nodes, and where its interior nodes
/// lie (in order) in [`FoundChains::nodes`].
#[derive(Clone, Copy, Debug)]
struct FoundChain {
    a: u32,
    b: u32,
    start: u32,
    end: u32,
}

/// The chains of a graph, their interior nodes in one array: every remesh
/// event finds them again, and an array per chain costs more than the walk.
#[derive(Debug, Default)]
struct FoundChains {
    chains: Vec<FoundChain>,
    nodes: Vec<u32>,
}

impl FoundChains {
    /// The interior nodes of chain `c`, in order from its end `a`.
    fn nodes(&self, c: &FoundChain) -> &[u32] {
        &self.nodes[c.start as usize..c.end as usize]
    }
}

impl CondensedSolver {
    /// Finds the chains and junctions of `topo`'s node graph and analyses the
    /// junction system.
    pub fn new(topo: &Topology) -> Self {
        Self::reusing(topo, None)
    }

    /// [`CondensedSolver::new`], reusing the fill-reducing order and symbolic
    /// factorisation of `previous` when the junction system's pattern is
    /// unchanged: most remesh events only lengthen or shorten chains, and
    /// those two are the most expensive part of the analysis. The result is
    /// the same either way (the order is a function of the pattern).
    pub fn reusing(topo: &Topology, previous: Option<Self>) -> Self {
        let n = topo.node_count;
        let found = balanced_chains(topo);
        let mut junction_of = vec![NONE; n];
        let mut junction_nodes = Vec::new();
        let mut in_chain = vec![false; n];
        found
            .nodes
            .iter()
            .for_each(|&i| in_chain[i as usize] = true);
        // Junctions numbered in ring order, not node order: remesh events
        // renumber nodes, and the junction system's pattern (and the analysis
        // reused with it) should change only when the junctions do.
        for &node in &topo.ring_nodes {
            let i = node as usize;
            if !in_chain[i] && junction_of[i] == NONE {
                junction_of[i] = junction_nodes.len() as u32;
                junction_nodes.push(node);
            }
        }
        // Junction system: direct segments between junctions and one coupling
        // per chain.
        let direct = topo.segments.iter().filter_map(|&[a, b]| {
            let (ja, jb) = (junction_of[a as usize], junction_of[b as usize]);
            (ja != NONE && jb != NONE).then_some((ja, jb))
        });
        let through = found
            .chains
            .iter()
            .map(|c| (junction_of[c.a as usize], junction_of[c.b as usize]));
        let pattern = SymPattern::from_pairs(junction_nodes.len(), direct.chain(through));
        let (ldl, work) = match previous {
            Some(previous) if previous.pattern == pattern => (previous.ldl, previous.work),
            previous => (
                Ldl::new(&pattern, amd_order(&pattern.col_ptr, &pattern.row_idx)),
                previous.map_or_else(Workspace::default, |p| p.work),
            ),
        };

        let Layout {
            batches,
            cell_of,
            chain_cells,
            pads,
            cells,
        } = Layout::of(&found, n);
        let diagonal = junction_diagonals(&ldl, junction_nodes.len());
        let chains: Vec<ChainEnds> = found
            .chains
            .iter()
            .map(|c| {
                let (a, b) = (junction_of[c.a as usize], junction_of[c.b as usize]);
                ChainEnds {
                    a,
                    b,
                    aa: diagonal[a as usize],
                    bb: diagonal[b as usize],
                    ab: ldl.slot(a, b),
                }
            })
            .collect();

        let slots = SlotFinder {
            batches: &batches,
            chains: &chains,
            cells: cells as u32,
            junction_of: &junction_of,
            cell_of: &cell_of,
            ldl: &ldl,
            diagonal: &diagonal,
        }
        .all(topo);
        let value_count = 2 * (cells + found.chains.len()) + ldl.input_len();
        let work = work.resized(cells, value_count, junction_nodes.len(), ldl.input_len());
        Self {
            cells,
            batches,
            chains,
            chain_cells,
            junction_nodes,
            pads,
            slots,
            pattern,
            ldl,
            work,
        }
    }

    /// This analysis carried over to `topo`, a patch of its topology
    /// (`changes`), when the patch only lengthened or shortened chains within
    /// their batches: the junctions, the chains' ends, the junction system
    /// and its factorisation stay, and only the lanes of the chains through
    /// the patch's nodes are laid out again. Gives the analysis back
    /// unchanged when the patch did more (a junction made, removed or
    /// merged, a chain made or gone, a chain longer than its batch), for
    /// [`CondensedSolver::reusing`].
    pub fn patched(
        mut self: Box<Self>,
        topo: &Topology,
        changes: &TopologyChanges,
    ) -> Result<Box<Self>, Box<Self>> {
        let n = topo.node_count;
        let node_of = &changes.node_of;
        let renamed = |i: u32| node_of[i as usize];
        let mut junction_nodes = Vec::with_capacity(self.junction_nodes.len());
        let mut junction_of = vec![NONE; n];
        for (j, &old) in self.junction_nodes.iter().enumerate() {
            // A junction collapsed into a neighbour lives on in it.
            let merged = || changes.merged.iter().find(|m| m.0 == old).map(|m| m.1);
            let i = match renamed(old) {
                NONE => merged().unwrap_or(NONE),
                i => i,
            };
            if i == NONE || junction_of[i as usize] != NONE {
                // Removed, or merged with another junction.
                return Err(self);
            }
            junction_of[i as usize] = j as u32;
            junction_nodes.push(i);
        }
        // The lanes through the dirty nodes or a removed one, and the
        // neighbours of every node in them or dirty (the only nodes their
        // chains can hold now).
        let mut lanes = Vec::new();
        let mut node_at = vec![NONE; self.cells];
        let mut cell_of = vec![NONE; n];
        for &(cell, old) in &self.chain_cells {
            match renamed(old) {
                NONE => lanes.extend(self.lane_of(cell)),
                i => {
                    node_at[cell as usize] = i;
                    cell_of[i as usize] = cell;
                }
            }
        }
        let mut marked = vec![false; n];
        for &i in &changes.dirty {
            marked[i as usize] = true;
            if let Some(lane) = self.lane_of(cell_of[i as usize]) {
                lanes.push(lane);
            }
        }
        lanes.sort_unstable();
        lanes.dedup();
        for &(b, q) in &lanes {
            let batch = &self.batches[b];
            let cells = (batch.first[q]..batch.steps)
                .map(|t| batch.start as usize + t as usize * LANES + q);
            for cell in cells {
                match node_at[cell] {
                    NONE => {}
                    i => marked[i as usize] = true,
                }
            }
        }
        // The segments at marked nodes: the only ones whose slots can change.
        let (mut pairs, mut at_marked) = (Vec::new(), Vec::<u32>::new());
        for (u, s) in topo.segments_at(&marked) {
            let [a, b] = topo.segments[s as usize];
            pairs.push((u, if u == a { b } else { a }));
            if at_marked.last() != Some(&s) {
                at_marked.push(s);
            }
        }
        let neighbours = NodeLists::new(n, &pairs);
        // A dirty node must keep its kind: a junction stays one, a chain node
        // stays a chain node (a new one joins a lane below).
        let mut covered = vec![false; n];
        for &i in &changes.dirty {
            let is_junction = junction_of[i as usize] != NONE;
            if is_junction == (neighbours.at(i).len() == 2) {
                return Err(self);
            }
            covered[i as usize] = is_junction;
        }
        // Each lane's chain walked again through its surviving nodes.
        let mut batches = self.batches.clone();
        for &(b, q) in &lanes {
            let batch = &mut batches[b];
            let lane_cells = |t: u32| batch.start as usize + t as usize * LANES + q;
            let start = (batch.first[q]..batch.steps)
                .map(lane_cells)
                .find(|&c| node_at[c] != NONE && junction_of[node_at[c] as usize] == NONE);
            let Some(start) = start else {
                return Err(self);
            };
            let Some(nodes) = walk_chain(&neighbours, &marked, &junction_of, node_at[start]) else {
                return Err(self);
            };
            let ends = &self.chains[batch.chain[q] as usize];
            let (a, b) = (
                junction_nodes[ends.a as usize],
                junction_nodes[ends.b as usize],
            );
            let (first, interior, last) = nodes;
            let interior = match (first == a && last == b, first == b && last == a) {
                (true, _) => interior,
                (_, true) => interior.into_iter().rev().collect(),
                _ => return Err(self),
            };
            if interior.len() > batch.steps as usize {
                return Err(self);
            }
            let first_step = batch.steps - interior.len() as u32;
            for t in 0..first_step {
                node_at[lane_cells(t)] = NONE;
            }
            for (t, &i) in (first_step..).zip(&interior) {
                node_at[lane_cells(t)] = i;
                cell_of[i as usize] = lane_cells(t) as u32;
                covered[i as usize] = true;
            }
            batch.first[q] = first_step;
        }
        if changes.dirty.iter().any(|&i| !covered[i as usize]) {
            // A new chain (a split between two junctions), or a node left
            // in a lane that was not walked.
            return Err(self);
        }
        let chain_nodes = node_at.iter().filter(|&&i| i != NONE).count();
        if chain_nodes + junction_nodes.len() != n {
            return Err(self);
        }
        let (chain_cells, pads) = cells_in_order(&node_at, chain_nodes);
        // Every other segment's ends kept their kind, cells and chain.
        for segments in &changes.segments {
            segments.carry(&mut self.slots, [0; 3]);
        }
        let diagonal = junction_diagonals(&self.ldl, junction_nodes.len());
        let finder = SlotFinder {
            batches: &batches,
            chains: &self.chains,
            cells: self.cells as u32,
            junction_of: &junction_of,
            cell_of: &cell_of,
            ldl: &self.ldl,
            diagonal: &diagonal,
        };
        for s in at_marked {
            self.slots[s as usize] = finder.of(topo.segments[s as usize]);
        }
        self.batches = batches;
        self.chain_cells = chain_cells;
        self.pads = pads;
        self.junction_nodes = junction_nodes;
        Ok(self)
    }

    /// The (batch, lane) of a chain cell ([`NONE`] for a junction: None).
    fn lane_of(&self, cell: u32) -> Option<(usize, usize)> {
        if cell == NONE {
            return None;
        }
        let b = self.batches.partition_point(|b| b.start <= cell) - 1;
        Some((b, (cell - self.batches[b].start) as usize % LANES))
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

    /// Multiply-adds of one factorisation (four per chain node, six per chain,
    /// and the junction factorisation's), for benchmarks.
    pub fn factor_work(&self) -> usize {
        4 * self.chain_cells.len() + 6 * self.chains.len() + self.ldl.factor_work()
    }

    /// Sets the matrix from each segment's (diagonal, off-diagonal) entries,
    /// in the topology's segment order: the diagonal is added at both ends.
    pub fn assemble(&mut self, segment_entries: impl Iterator<Item = (f64, f64)>) {
        self.work.values.iter_mut().for_each(|v| *v = 0.0);
        for (&[da, db, off], (diag, coupling)) in self.slots.iter().zip(segment_entries) {
            self.work.values[da as usize] += diag;
            self.work.values[db as usize] += diag;
            self.work.values[off as usize] += coupling;
        }
        for &pad in &self.pads {
            self.work.values[pad as usize] = 1.0;
        }
    }

    /// Factorises the assembled matrix; fails unless it is positive definite.
    pub fn factorize(&mut self) -> Result<(), ZeroPivot> {
        let (diag, rest) = self.work.values.split_at(self.cells);
        let (off, rest) = rest.split_at(self.cells);
        let (ends, junction) = rest.split_at(2 * self.chains.len());
        self.work.junction_input.copy_from_slice(junction);
        for batch in &self.batches {
            let cells = batch.cells();
            let steps = lanes(&diag[cells.clone()])
                .iter()
                .zip(lanes(&off[cells.clone()]))
                .zip(lanes_mut(&mut self.work.l[cells.clone()]))
                .zip(lanes_mut(&mut self.work.inv_d[cells.clone()]))
                .zip(lanes_mut(&mut self.work.first_weight[cells]));
            let mut inv_prev = [0.0; LANES];
            let mut p_prev = [0.0; LANES];
            let mut sigma = [0.0; LANES];
            for (t, ((((diag, off), l), inv_d), weight)) in steps.enumerate() {
                // Lane by lane in plain loops over arrays, so that they vectorise.
                let start = batch.first.map(|f| if f == t as u32 { 1.0 } else { 0.0 });
                for q in 0..LANES {
                    l[q] = off[q] * inv_prev[q];
                    inv_prev[q] = 1.0 / (diag[q] - l[q] * off[q]);
                    p_prev[q] = start[q] - l[q] * p_prev[q];
                    weight[q] = p_prev[q] * inv_prev[q];
                    sigma[q] += p_prev[q] * weight[q];
                }
                *inv_d = inv_prev;
            }
            // The corners of T^-1: (first, first) = sigma, (first, last) =
            // P_last / d_last, (last, last) = 1 / d_last.
            for (q, e, [alpha, beta]) in occupied(batch, &self.chains, ends) {
                let input = &mut self.work.junction_input;
                input[e.aa as usize] -= alpha * alpha * sigma[q];
                input[e.bb as usize] -= beta * beta * inv_prev[q];
                input[e.ab as usize] -= e.ab_weight() * alpha * beta * p_prev[q] * inv_prev[q];
            }
        }
        // A pivot is positive and finite exactly when its reciprocal is; one
        // branch-free pass, the search only on failure.
        let valid = |d: f64| d > 0.0 && d < f64::INFINITY;
        if !self.work.inv_d.iter().fold(true, |all, &d| all & valid(d)) {
            let k = self.work.inv_d.iter().position(|&d| !valid(d));
            return Err(ZeroPivot(k.unwrap_or_default()));
        }
        self.ldl
            .factorize_positive_definite(&self.work.junction_input)
    }

    /// Solves A x = b for two right-hand sides at once with the current
    /// factors: `b[i]` and `x[i]` hold entry i of both, indexed by node.
    pub fn solve2(&mut self, b: &[[f64; 2]], x: &mut [[f64; 2]]) {
        let ends = &self.work.values[2 * self.cells..][..2 * self.chains.len()];
        for &(cell, node) in &self.chain_cells {
            self.work.u[cell as usize] = b[node as usize];
        }
        // Padding enters the sweeps multiplied by zero couplings, which a
        // non-finite leftover of an earlier solve would still poison.
        for &pad in &self.pads {
            self.work.u[pad as usize] = [0.0; 2];
        }
        for (r, &node) in self.work.junction_rhs.iter_mut().zip(&self.junction_nodes) {
            *r = b[node as usize];
        }
        // Forward: u = L^-1 b on each chain, and the junction right-hand side
        // less alpha (T^-1 b)_first and beta (T^-1 b)_last.
        for batch in &self.batches {
            let cells = batch.cells();
            let steps = lanes(&self.work.l[cells.clone()])
                .iter()
                .zip(lanes(&self.work.first_weight[cells.clone()]))
                .zip(lanes_mut(&mut self.work.u[cells.clone()]));
            let mut u_prev = [[0.0; 2]; LANES];
            let mut first = [[0.0; 2]; LANES];
            for ((l, weight), u) in steps {
                for q in 0..LANES {
                    // Whole values in registers: storing halves and reloading
                    // the pair would defeat store-to-load forwarding.
                    let mut v = u[q];
                    for r in 0..2 {
                        v[r] -= l[q] * u_prev[q][r];
                        first[q][r] += weight[q] * v[r];
                    }
                    (u[q], u_prev[q]) = (v, v);
                }
            }
            let inv_d_last = lanes(&self.work.inv_d[cells])
                .last()
                .copied()
                .unwrap_or_default();
            for (q, e, [alpha, beta]) in occupied(batch, &self.chains, ends) {
                for r in 0..2 {
                    self.work.junction_rhs[e.a as usize][r] -= alpha * first[q][r];
                    self.work.junction_rhs[e.b as usize][r] -= beta * inv_d_last[q] * u_prev[q][r];
                }
            }
        }
        self.ldl
            .solve2(&self.work.junction_rhs, &mut self.work.junction_x);
        // Back: x = L^-T D^-1 (u - alpha x_a P - beta x_b e_last) on each chain.
        for batch in &self.batches {
            let mut from_a = [[0.0; 2]; LANES];
            let mut from_b = [[0.0; 2]; LANES];
            for (q, e, [alpha, beta]) in occupied(batch, &self.chains, ends) {
                let (xa, xb) = (
                    self.work.junction_x[e.a as usize],
                    self.work.junction_x[e.b as usize],
                );
                from_a[q] = [alpha * xa[0], alpha * xa[1]];
                from_b[q] = [beta * xb[0], beta * xb[1]];
            }
            let cells = batch.cells();
            let steps = lanes(&self.work.l[cells.clone()])
                .iter()
                .zip(lanes(&self.work.inv_d[cells.clone()]))
                .zip(lanes(&self.work.first_weight[cells.clone()]))
                .zip(lanes_mut(&mut self.work.u[cells]))
                .rev();
            let mut x_next = [[0.0; 2]; LANES];
            let mut l_next = [0.0; LANES];
            let mut at_last = 1.0;
            for (((l, inv_d), weight), u) in steps {
                for q in 0..LANES {
                    let mut v = u[q];
                    for r in 0..2 {
                        v[r] = inv_d[q] * (v[r] - at_last * from_b[q][r])
                            - weight[q] * from_a[q][r]
                            - l_next[q] * x_next[q][r];
                    }
                    (u[q], x_next[q]) = (v, v);
                }
                l_next = *l;
                at_last = 0.0;
            }
        }
        for &(cell, node) in &self.chain_cells {
            x[node as usize] = self.work.u[cell as usize];
        }
        for (xj, &node) in self.work.junction_x.iter().zip(&self.junction_nodes) {
            x[node as usize] = *xj;
        }
    }
}

/// The occupied lanes of `batch`: each lane, how its chain enters the
/// junction system, and the chain's (alpha, beta) from `ends`.
fn occupied<'a>(
    batch: &'a Batch,
    chains: &'a [ChainEnds],
    ends: &'a [f64],
) -> impl Iterator<Item = (usize, &'a ChainEnds, [f64; 2])> + 'a {
    batch.chain.iter().enumerate().filter_map(move |(q, &ci)| {
        let e = chains.get(ci as usize)?;
        let ci = ci as usize;
        Some((q, e, [ends[2 * ci], ends[2 * ci + 1]]))
    })
}

impl Batch {
    /// Its cells, step by step.
    fn cells(&self) -> std::ops::Range<usize> {
        self.start as usize..(self.start + self.steps * LANES as u32) as usize
    }
}

/// A batch's per-cell values as one array of lanes per step.
fn lanes<T>(cells: &[T]) -> &[[T; LANES]] {
    cells.as_chunks().0
}

/// [`lanes`], mutable.
fn lanes_mut<T>(cells: &mut [T]) -> &mut [[T; LANES]] {
    cells.as_chunks_mut().0
}

/// Where the chains' nodes live: batches of [`LANES`] chains of similar
/// length, each padded at its start.
struct Layout {
    batches: Vec<Batch>,
    /// Cell of each chain node ([`NONE`] for a junction).
    cell_of: Vec<u32>,
    /// (cell, node) of every chain node, by cell.
    chain_cells: Vec<(u32, u32)>,
    /// Cells that hold no node.
    pads: Vec<u32>,
    cells: usize,
}

impl Layout {
    /// The layout of the `found` chains in a graph of `nodes` nodes.
    fn of(found: &FoundChains, nodes: usize) -> Self {
        let chains = &found.chains;
        let length = |c: usize| (chains[c].end - chains[c].start) as usize;
        let mut by_length: Vec<usize> = (0..chains.len()).collect();
        by_length.sort_by_key(|&c| length(c));
        let mut batches = Vec::with_capacity(chains.len().div_ceil(LANES));
        let mut cells = 0;
        for group in by_length.chunks(LANES) {
            let steps = group.iter().map(|&c| length(c)).max().unwrap_or(0);
            let mut batch = Batch {
                start: cells as u32,
                steps: steps as u32,
                first: [steps as u32; LANES],
                chain: [NONE; LANES],
            };
            for (q, &c) in group.iter().enumerate() {
                batch.first[q] = (steps - length(c)) as u32;
                batch.chain[q] = c as u32;
            }
            cells += steps * LANES;
            batches.push(batch);
        }
        // Each lane's nodes into their cells, then the cells in storage order,
        // so that `chain_cells` comes out sorted.
        let mut node_at = vec![NONE; cells];
        let mut cell_of = vec![NONE; nodes];
        for batch in &batches {
            for (q, (&c, &first)) in batch.chain.iter().zip(&batch.first).enumerate() {
                if c == NONE {
                    continue;
                }
                let cell = |j: usize| batch.start as usize + (first as usize + j) * LANES + q;
                for (j, &node) in found.nodes(&chains[c as usize]).iter().enumerate() {
                    node_at[cell(j)] = node;
                    cell_of[node as usize] = cell(j) as u32;
                }
            }
        }
        let (chain_cells, pads) = cells_in_order(&node_at, found.nodes.len());
        Self {
            batches,
            cell_of,
            chain_cells,
            pads,
            cells,
        }
    }
}

/// The (cell, node) of every chain cell and the padding cells, in storage
/// order, from the node in each cell (`nodes` of them; [`NONE`] for padding).
fn cells_in_order(node_at: &[u32], nodes: usize) -> (Vec<(u32, u32)>, Vec<u32>) {
    let mut chain_cells = Vec::with_capacity(nodes);
    let mut pads = Vec::with_capacity(node_at.len().saturating_sub(nodes));
    for (cell, &node) in node_at.iter().enumerate() {
        match node {
            NONE => pads.push(cell as u32),
            node => chain_cells.push((cell as u32, node)),
        }
    }
    (chain_cells, pads)
}

/// The input slot of each junction's diagonal in `ldl`, looked up once each:
/// most segments end at a junction.
fn junction_diagonals(ldl: &Ldl, junctions: usize) -> Vec<u32> {
    (0..junctions as u32).map(|j| ldl.slot(j, j)).collect()
}

/// The value slots of a segment's two ends' diagonals and of its coupling,
/// in the value layout of [`Workspace::values`]: `cells` cells laid out in
/// `batches` for `chains`, then the junction system of `ldl` (whose diagonal
/// slots are `diagonal`).
struct SlotFinder<'a> {
    batches: &'a [Batch],
    chains: &'a [ChainEnds],
    cells: u32,
    junction_of: &'a [u32],
    cell_of: &'a [u32],
    ldl: &'a Ldl,
    diagonal: &'a [u32],
}

impl SlotFinder<'_> {
    /// The slots of every segment of `topo`.
    fn all(&self, topo: &Topology) -> Vec<[u32; 3]> {
        topo.segments.iter().map(|&ends| self.of(ends)).collect()
    }

    /// The slots of the segment from node `x` to `y`.
    fn of(&self, [x, y]: [u32; 2]) -> [u32; 3] {
        let (junction_of, cell_of) = (self.junction_of, self.cell_of);
        let (off_base, ends_base) = (self.cells, 2 * self.cells);
        let junction_slot = |i: u32, j: u32| {
            2 * (self.cells + self.chains.len() as u32)
                + if i == j {
                    self.diagonal[i as usize]
                } else {
                    self.ldl.slot(i, j)
                }
        };
        let diagonal = |node: u32| match junction_of[node as usize] {
            NONE => cell_of[node as usize],
            j => junction_slot(j, j),
        };
        // The chain in a cell's lane, and whether the cell holds its first node.
        let lane = |cell: u32| {
            let batches = self.batches;
            let batch = &batches[batches.partition_point(|b| b.start <= cell) - 1];
            let offset = cell - batch.start;
            let q = offset as usize % LANES;
            (batch.chain[q], offset / LANES as u32 == batch.first[q])
        };
        let coupling = match (junction_of[x as usize], junction_of[y as usize]) {
            // Neighbours in one chain: the later one's coupling (a lane's later
            // steps have the higher cells).
            (NONE, NONE) => off_base + cell_of[x as usize].max(cell_of[y as usize]),
            (NONE, j) | (j, NONE) => {
                let node = if junction_of[x as usize] == NONE {
                    x
                } else {
                    y
                };
                let (chain, first) = lane(cell_of[node as usize]);
                // alpha joins the first node to a, beta the last to b.
                let is_alpha = first && j == self.chains[chain as usize].a;
                ends_base + 2 * chain + u32::from(!is_alpha)
            }
            (jx, jy) => junction_slot(jx, jy),
        };
        [diagonal(x), diagonal(y), coupling]
    }
}

/// The chain through chain node `u`: its end junctions (nodes with a
/// `junction_of`) and its interior from the first end, walked through the
/// neighbour lists of the `marked` nodes; None if the walk leaves them or
/// meets a node that is no longer a chain node.
fn walk_chain(
    neighbours: &NodeLists<u32>,
    marked: &[bool],
    junction_of: &[u32],
    u: u32,
) -> Option<(u32, Vec<u32>, u32)> {
    let [left, right] = <[u32; 2]>::try_from(neighbours.at(u)).ok()?;
    // From `u` through `next` to the next junction.
    let run = |mut next: u32, nodes: &mut Vec<u32>| -> Option<u32> {
        let mut prev = u;
        loop {
            if junction_of[next as usize] != NONE {
                return Some(next);
            }
            let nb = neighbours.at(next);
            if !marked[next as usize] || nb.len() != 2 || next == u {
                return None;
            }
            nodes.push(next);
            let after = if nb[0] == prev { nb[1] } else { nb[0] };
            (prev, next) = (next, after);
        }
    };
    let mut back = Vec::new();
    let first = run(left, &mut back)?;
    let mut interior: Vec<u32> = back.into_iter().rev().collect();
    interior.push(u);
    let last = run(right, &mut interior)?;
    Some((first, interior, last))
}

/// Shortest piece [`balanced_chains`] cuts a chain into.
const MIN_PIECE: usize = 4;

/// The chains of `topo`'s node graph, with long chains cut into pieces (their
/// cut nodes become junctions) when there are too few chains to fill the
/// lanes: a lone ring is one chain, and would otherwise keep one lane busy
/// while the others sweep padding.
fn balanced_chains(topo: &Topology) -> FoundChains {
    let mut degree = vec![0u8; topo.node_count];
    for &[a, b] in &topo.segments {
        degree[a as usize] = degree[a as usize].saturating_add(1);
        degree[b as usize] = degree[b as usize].saturating_add(1);
    }
    let mut is_end: Vec<bool> = degree.iter().map(|&d| d != 2).collect();
    let found = ring_chains(topo, &mut is_end);
    let longest = MIN_PIECE.max(found.nodes.len().div_ceil(2 * LANES));
    let mut cut = false;
    for c in &found.chains {
        let nodes = found.nodes(c);
        let len = nodes.len();
        if len <= longest {
            continue;
        }
        let pieces = (len + 1).div_ceil(longest + 1);
        for i in 1..pieces {
            is_end[nodes[i * (len + 1) / pieces - 1] as usize] = true;
            cut = true;
        }
    }
    if cut {
        ring_chains(topo, &mut is_end)
    } else {
        found
    }
}

/// The chains between the nodes marked in `is_end` (initially those with
/// other than two neighbours), read off the rings: a chain's nodes follow
/// each other in every ring that holds them, so one pass over the rings finds
/// each chain, in the first ring that holds it. A ring with no end node gets
/// its first node marked, and is one chain from that node back to it.
fn ring_chains(topo: &Topology, is_end: &mut [bool]) -> FoundChains {
    let mut taken = vec![false; topo.node_count];
    let mut found = FoundChains {
        chains: Vec::new(),
        nodes: Vec::with_capacity(topo.node_count),
    };
    for c in 0..topo.cell_count() {
        let ring = topo.ring(c);
        let n = ring.len();
        let s = match ring.iter().position(|&i| is_end[i as usize]) {
            Some(s) => s,
            None if taken[ring[0] as usize] => continue,
            None => {
                is_end[ring[0] as usize] = true;
                0
            }
        };
        // From each end node to the next; a run whose first node is taken is
        // a chain another ring already gave.
        let (mut a, mut start, mut seen) = (ring[s], found.nodes.len(), false);
        for k in 1..=n {
            let i = ring[(s + k) % n];
            if is_end[i as usize] {
                let end = found.nodes.len();
                if end > start {
                    let chain = FoundChain {
                        a,
                        b: i,
                        start: start as u32,
                        end: end as u32,
                    };
                    found.chains.push(chain);
                }
                (a, start, seen) = (i, end, false);
            } else if seen || taken[i as usize] {
                seen = true;
            } else {
                taken[i as usize] = true;
                found.nodes.push(i);
            }
        }
    }
    found
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::random::SplitMix64;

    /// A rows x cols grid of square cells whose sides are cut into `k`
    /// segments: junctions of three and four segments, chains between them
    /// (k > 1) or segments joining junctions directly (k = 1).
    fn grid(rows: u32, cols: u32, k: u32) -> Topology {
        let width = cols * k + 1;
        let id = |x: u32, y: u32| y * width + x;
        let rings: Vec<Vec<u32>> = (0..rows)
            .flat_map(|r| (0..cols).map(move |c| (r, c)))
            .map(|(r, c)| {
                let (x0, y0) = (c * k, r * k);
                let bottom = (0..k).map(|i| id(x0 + i, y0));
                let right = (0..k).map(|i| id(x0 + k, y0 + i));
                let top = (0..k).map(|i| id(x0 + k - i, y0 + k));
                let left = (0..k).map(|i| id(x0, y0 + k - i));
                bottom.chain(right).chain(top).chain(left).collect()
            })
            .collect();
        // Node ids are lattice points; those off every ring stay isolated
        // and are left out by renumbering.
        let mut number = vec![NONE; (width * (rows * k + 1)) as usize];
        let mut count = 0;
        let rings: Vec<Vec<u32>> = rings
            .into_iter()
            .map(|ring| {
                ring.into_iter()
                    .map(|i| {
                        if number[i as usize] == NONE {
                            number[i as usize] = count;
                            count += 1;
                        }
                        number[i as usize]
                    })
                    .collect()
            })
            .collect();
        Topology::from_rings(count as usize, &rings).expect("valid grid")
    }

    /// Random positive entries per segment with the diagonal above the
    /// coupling, so the assembled matrix is positive definite (as the friction
    /// operator's l eta / 3 and l eta / 6 are).
    fn entries(topo: &Topology, seed: u64) -> Vec<(f64, f64)> {
        let mut rng = SplitMix64(seed);
        (0..topo.segments.len())
            .map(|_| {
                let diag = 0.1 + rng.uniform();
                (diag, diag * (0.2 + 0.7 * rng.uniform()))
            })
            .collect()
    }

    /// Largest |A x - b| over both right-hand sides, relative to max |b|.
    fn residual(topo: &Topology, entries: &[(f64, f64)], x: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
        let mut ax = vec![[0.0; 2]; b.len()];
        for (&[i, j], &(diag, off)) in topo.segments.iter().zip(entries) {
            let (i, j) = (i as usize, j as usize);
            for r in 0..2 {
                ax[i][r] += diag * x[i][r] + off * x[j][r];
                ax[j][r] += diag * x[j][r] + off * x[i][r];
            }
        }
        let scale = b.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        let worst = ax.iter().flatten().zip(b.iter().flatten());
        worst.fold(0.0f64, |m, (p, q)| m.max((p - q).abs())) / scale
    }

    fn solve(topo: &Topology, seed: u64) -> f64 {
        solve_with(topo, CondensedSolver::new(topo), seed).0
    }

    /// The residual of `solver` on `topo`'s matrix, and the solution.
    fn solve_with(topo: &Topology, mut solver: CondensedSolver, seed: u64) -> (f64, Vec<[f64; 2]>) {
        let values = entries(topo, seed);
        solver.assemble(values.iter().copied());
        solver.factorize().expect("positive definite");
        let mut rng = SplitMix64(seed + 1);
        let b: Vec<[f64; 2]> = (0..topo.node_count)
            .map(|_| [rng.uniform() - 0.5, rng.uniform() - 0.5])
            .collect();
        let mut x = vec![[0.0; 2]; b.len()];
        solver.solve2(&b, &mut x);
        (residual(topo, &values, &x, &b), x)
    }

    /// An analysis reusing the previous topology's gives the same solution bit
    /// for bit as a fresh one: when only the chains changed (the junction
    /// pattern is the same, so its symbolic factorisation is reused), and when
    /// the junctions changed too (it is not).
    #[test]
    fn reusing_an_earlier_analysis_changes_nothing() {
        let before = grid(3, 4, 3);
        for after in [grid(3, 4, 5), grid(4, 4, 3)] {
            let reused = CondensedSolver::reusing(&after, Some(CondensedSolver::new(&before)));
            let (residual, x) = solve_with(&after, reused, 9);
            assert!(residual < 1e-12, "residual {residual}");
            assert_eq!(x, solve_with(&after, CondensedSolver::new(&after), 9).1);
        }
    }

    #[test]
    fn solves_tissues_of_every_junction_kind() {
        let cases = [
            (
                "lone ring, cut into pieces",
                Topology::from_rings(40, &[(0..40).collect()]),
            ),
            ("two cells sharing a chain", Ok(grid(1, 2, 5))),
            ("grid, direct junction segments", Ok(grid(3, 3, 1))),
            ("grid with chains", Ok(grid(4, 5, 3))),
            // Node 0 joins two rings: each is a chain from 0 back to 0.
            (
                "two cells touching at a node",
                Topology::from_rings(9, &[vec![0, 1, 2, 3, 4], vec![0, 5, 6, 7, 8]]),
            ),
        ];
        for (name, topo) in cases {
            let topo = topo.expect("valid rings");
            for seed in [1, 2, 3] {
                let r = solve(&topo, seed);
                assert!(r < 1e-13, "{name}, seed {seed}: relative residual {r:e}");
            }
        }
    }

    #[test]
    fn cuts_a_lone_ring_so_that_its_pieces_fill_the_lanes() {
        let ring = Topology::from_rings(40, &[(0..40).collect()]).unwrap();
        let solver = CondensedSolver::new(&ring);
        // 40 nodes cut into pieces of at most MIN_PIECE, one junction per cut.
        assert_eq!(solver.junctions(), 40usize.div_ceil(MIN_PIECE + 1));
        assert!(
            solver.chains.len() >= LANES,
            "{} chains",
            solver.chains.len()
        );
        // A large tissue has chains enough: only its true junctions remain.
        let tissue = grid(10, 10, 4);
        let junctions = (0..tissue.node_count as u32)
            .filter(|&i| {
                let segments = tissue.segments.iter().filter(|s| s.contains(&i)).count();
                segments != 2
            })
            .count();
        assert_eq!(CondensedSolver::new(&tissue).junctions(), junctions);
    }

    /// A solve with a non-finite right-hand side (a diverging step) leaves
    /// nothing behind that spoils the next solve.
    #[test]
    fn a_non_finite_solve_does_not_spoil_the_next() {
        let topo = grid(3, 4, 3);
        let mut solver = CondensedSolver::new(&topo);
        let fresh = solve_with(&topo, solver.clone(), 5).1;
        let poisoned = vec![[f64::NAN; 2]; topo.node_count];
        let mut x = vec![[0.0; 2]; topo.node_count];
        solver.assemble(entries(&topo, 5).into_iter());
        solver.factorize().expect("positive definite");
        solver.solve2(&poisoned, &mut x);
        assert!(!solver.pads.is_empty(), "the test needs padding");
        assert_eq!(solve_with(&topo, solver, 5).1, fresh);
    }

    /// Through chains of random splits and collapses, an analysis patched
    /// from the last one solves the new system as a fresh analysis does, and
    /// most patches apply (the others fall back to a fresh analysis).
    #[test]
    fn a_patched_analysis_solves_like_a_fresh_one() {
        use crate::physics::topology_patch::tests::{Edit, random_edit};
        let mut rng = SplitMix64(11);
        let mut topo = grid(4, 5, 4);
        let mut solver = CondensedSolver::new(&topo);
        let (mut patched, mut refused) = (0, 0);
        for seed in 0..400 {
            let Edit {
                rings,
                node_of,
                node_count: count,
                cells,
                merged,
            } = random_edit(&topo, &mut rng);
            if Topology::from_rings(count, &rings).is_err() {
                continue; // a collapse that would break the topology
            }
            // Patched as remeshing does, which reorders the segments.
            let replaced: Vec<(usize, Vec<u32>)> =
                cells.iter().map(|&c| (c, rings[c].clone())).collect();
            let mut next = topo.clone();
            let segments = next.patch(&node_of, count, &replaced).expect("patch");
            let mut dirty: Vec<u32> = cells.iter().flat_map(|&c| rings[c].clone()).collect();
            dirty.sort_unstable();
            dirty.dedup();
            let changes = TopologyChanges {
                node_of,
                dirty,
                merged,
                segments: vec![segments],
            };
            solver = match Box::new(solver).patched(&next, &changes) {
                Ok(s) => {
                    patched += 1;
                    *s
                }
                Err(s) => {
                    refused += 1;
                    CondensedSolver::reusing(&next, Some(*s))
                }
            };
            let (residual, x) = solve_with(&next, solver.clone(), seed);
            let (_, fresh) = solve_with(&next, CondensedSolver::new(&next), seed);
            assert!(residual < 1e-12, "edit {seed}: residual {residual:e}");
            let worst = x.iter().flatten().zip(fresh.iter().flatten());
            let worst = worst.fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));
            assert!(
                worst < 1e-12,
                "edit {seed}: differs from a fresh analysis by {worst:e}"
            );
            topo = next;
        }
        assert!(
            patched > 150 && refused > 10,
            "{patched} patched, {refused} refused"
        );
    }

    #[test]
    fn refuses_a_matrix_that_is_not_positive_definite() {
        for (topo, chain_node) in [(grid(2, 2, 3), true), (grid(2, 2, 3), false)] {
            let mut values = entries(&topo, 7);
            // Make one node's diagonal negative: a chain node or a junction.
            let node = (0..topo.node_count as u32)
                .find(|&i| {
                    let segments = topo.segments.iter().filter(|s| s.contains(&i)).count();
                    (segments == 2) == chain_node
                })
                .unwrap();
            for (s, v) in topo.segments.iter().zip(&mut values) {
                if s.contains(&node) {
                    v.0 = -5.0;
                }
            }
            let mut solver = CondensedSolver::new(&topo);
            solver.assemble(values.into_iter());
            assert!(solver.factorize().is_err(), "chain node: {chain_node}");
        }
    }
}
