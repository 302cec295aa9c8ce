//! Carrying a [`CondensedSolver`]'s analysis over a topology patch (a remesh
//! event's split or collapse) when the patch only lengthened or shortened
//! chains within their batches: the junctions, the chains' ends, the junction
//! system and its factorisation stay, only the lanes through the patch's
//! nodes are walked again, and only the segments at them get new value
//! slots. Most remesh events are such patches, and they then skip the chain
//! search, the lane layout and the junction system's analysis.

use super::analysis::{SlotFinder, cells_in_order, junction_diagonals};
use super::{CondensedSolver, LANES, NONE};
use crate::physics::mesh::{NodeLists, Topology};
use crate::physics::topology_patch::TopologyChanges;

impl CondensedSolver {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::random::SplitMix64;
    use crate::solver::condensed::fixtures::{grid, solve_with};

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
}
