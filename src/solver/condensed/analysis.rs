//! The analysis of a node graph for [`CondensedSolver`]: its chains (long
//! ones cut when there are too few to fill the lanes) and junctions, the
//! junction system's pattern and symbolic factorisation (reused from the last
//! analysis when the pattern is unchanged), the chains laid out in batches of
//! lanes, and the value slots each segment's entries go to. A remesh event
//! that [`CondensedSolver::patched`] cannot carry over runs all of it again.

use super::numeric::Workspace;
use super::{Batch, ChainEnds, CondensedSolver, LANES, NONE};
use crate::physics::mesh::Topology;
use crate::solver::ldl::Ldl;
use crate::solver::ordering::amd_parts_order;
use crate::solver::pattern::SymPattern;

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
                Ldl::dissected(
                    &pattern,
                    amd_parts_order(&pattern.col_ptr, &pattern.row_idx),
                ),
                previous.map_or_else(Workspace::default, |p| p.work),
            ),
        };

        let LaneLayout {
            batches,
            cell_of,
            chain_cells,
            pads,
            cells,
        } = LaneLayout::of(&found, n);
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
        let work = work.resized(
            batches.len(),
            cells,
            value_count,
            junction_nodes.len(),
            ldl.input_len(),
        );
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
}

/// Where the chains' nodes live: batches of [`LANES`] chains of similar
/// length, each padded at its start.
struct LaneLayout {
    batches: Vec<Batch>,
    /// Cell of each chain node ([`NONE`] for a junction).
    cell_of: Vec<u32>,
    /// (cell, node) of every chain node, by cell.
    chain_cells: Vec<(u32, u32)>,
    /// Cells that hold no node.
    pads: Vec<u32>,
    cells: usize,
}

impl LaneLayout {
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
pub(super) fn cells_in_order(node_at: &[u32], nodes: usize) -> (Vec<(u32, u32)>, Vec<u32>) {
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
pub(super) fn junction_diagonals(ldl: &Ldl, junctions: usize) -> Vec<u32> {
    (0..junctions as u32).map(|j| ldl.slot(j, j)).collect()
}

/// The value slots of a segment's two ends' diagonals and of its coupling,
/// in the value layout of [`Workspace::values`]: `cells` cells laid out in
/// `batches` for `chains`, then the junction system of `ldl` (whose diagonal
/// slots are `diagonal`).
pub(super) struct SlotFinder<'a> {
    pub(super) batches: &'a [Batch],
    pub(super) chains: &'a [ChainEnds],
    pub(super) cells: u32,
    pub(super) junction_of: &'a [u32],
    pub(super) cell_of: &'a [u32],
    pub(super) ldl: &'a Ldl,
    pub(super) diagonal: &'a [u32],
}

impl SlotFinder<'_> {
    /// The slots of every segment of `topo`.
    fn all(&self, topo: &Topology) -> Vec<[u32; 3]> {
        topo.segments.iter().map(|&ends| self.of(ends)).collect()
    }

    /// The slots of the segment from node `x` to `y`.
    pub(super) fn of(&self, [x, y]: [u32; 2]) -> [u32; 3] {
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
    use crate::solver::condensed::fixtures::{grid, solve_with};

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
}
