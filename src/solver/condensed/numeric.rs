//! The numeric phase of [`CondensedSolver`]: assembling the matrix from the
//! segments' entries, factorising each batch of chains in lockstep (the
//! corners of each chain's T^-1 folded into the junction system, which
//! [`Ldl`] then factorises) and solving for two right-hand sides: forward
//! along the chains, the junction system, back along the chains.
//!
//! [`Ldl`]: crate::solver::ldl::Ldl

use super::{Batch, ChainEnds, CondensedSolver, LANES};
use crate::parallel::{self, Window};
use crate::solver::ldl::ZeroPivot;

/// The numeric arrays of a [`CondensedSolver`], sized by its layout; a new
/// analysis recycles the last one's (their contents are overwritten before
/// they are read).
#[derive(Clone, Debug, Default)]
pub(super) struct Workspace {
    /// The assembled values: chain diagonals (one per cell), chain couplings
    /// to the previous node (one per cell), each chain's (alpha, beta), then
    /// the junction system's entries in [`Ldl`](crate::solver::ldl::Ldl) input
    /// order.
    values: Vec<f64>,
    /// Per cell: the multiplier of L (coupling / previous pivot), the
    /// reciprocal pivot, and P / d for entry P of L^-1 e_first (e_first: the
    /// chain's first node), the weight of the cell in (T^-1 b)_first.
    l: Vec<f64>,
    inv_d: Vec<f64>,
    first_weight: Vec<f64>,
    /// Per cell: the chain part of a solve (two right-hand sides).
    u: Vec<[f64; 2]>,
    /// Per batch: what its chains fold into the junction system, lane by
    /// lane, written by the batches' sweeps (in parallel) and folded in
    /// batch order after them.
    folds: Vec<Fold>,
    /// The junction system's values, right-hand sides and solutions.
    junction_input: Vec<f64>,
    junction_rhs: Vec<[f64; 2]>,
    junction_x: Vec<[f64; 2]>,
}

impl Workspace {
    /// This workspace's arrays resized for `batches` batches of `cells` cells,
    /// `values` values and
    /// a junction system of `junctions` unknowns and `junction_values` values.
    pub(super) fn resized(
        mut self,
        batches: usize,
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
        resize(&mut self.folds, batches);
        resize(&mut self.junction_input, junction_values);
        resize(&mut self.junction_rhs, junctions);
        resize(&mut self.junction_x, junctions);
        self
    }
}

impl CondensedSolver {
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
    /// The batches of chains sweep in parallel on a thread pool's worker,
    /// then fold into the junction system in batch order.
    pub fn factorize(&mut self) -> Result<(), ZeroPivot> {
        let (diag, rest) = self.work.values.split_at(self.cells);
        let (off, rest) = rest.split_at(self.cells);
        let (ends, junction) = rest.split_at(2 * self.chains.len());
        self.work.junction_input.copy_from_slice(junction);
        let sweep = FactorSweep {
            l: Window::whole(&mut self.work.l),
            inv_d: Window::whole(&mut self.work.inv_d),
            weight: Window::whole(&mut self.work.first_weight),
            folds: Window::whole(&mut self.work.folds),
        };
        sweep.run(&self.batches, 0, diag, off);
        for (batch, fold) in self.batches.iter().zip(&self.work.folds) {
            // The corners of T^-1: (first, first) = sigma, (first, last) =
            // P_last / d_last, (last, last) = 1 / d_last.
            let Fold {
                sigma,
                p_last,
                inv_last,
                ..
            } = fold;
            for (q, e, [alpha, beta]) in occupied(batch, &self.chains, ends) {
                let input = &mut self.work.junction_input;
                input[e.aa as usize] -= alpha * alpha * sigma[q];
                input[e.bb as usize] -= beta * beta * inv_last[q];
                input[e.ab as usize] -= e.ab_weight() * alpha * beta * p_last[q] * inv_last[q];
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
        let sweep = ForwardSweep {
            u: Window::whole(&mut self.work.u),
            folds: Window::whole(&mut self.work.folds),
        };
        sweep.run(&self.batches, 0, &self.work.l, &self.work.first_weight);
        for (batch, fold) in self.batches.iter().zip(&self.work.folds) {
            let inv_d_last = lanes(&self.work.inv_d[batch.cells()])
                .last()
                .copied()
                .unwrap_or_default();
            for (q, e, [alpha, beta]) in occupied(batch, &self.chains, ends) {
                for r in 0..2 {
                    self.work.junction_rhs[e.a as usize][r] -= alpha * fold.first[q][r];
                    self.work.junction_rhs[e.b as usize][r] -=
                        beta * inv_d_last[q] * fold.last[q][r];
                }
            }
        }
        self.ldl
            .solve2(&self.work.junction_rhs, &mut self.work.junction_x);
        // Back: x = L^-T D^-1 (u - alpha x_a P - beta x_b e_last) on each chain.
        let back = BackSweep {
            chains: &self.chains,
            ends,
            junction_x: &self.work.junction_x,
            l: &self.work.l,
            inv_d: &self.work.inv_d,
            weight: &self.work.first_weight,
        };
        back.run(&self.batches, Window::whole(&mut self.work.u));
        for &(cell, node) in &self.chain_cells {
            x[node as usize] = self.work.u[cell as usize];
        }
        for (xj, &node) in self.work.junction_x.iter().zip(&self.junction_nodes) {
            x[node as usize] = *xj;
        }
    }
}

/// Batches of chains swept as one piece of parallel work: fixed, so the
/// pieces are the same whatever the threads (and each batch's arithmetic
/// is the same in any piece).
const BATCHES_PER_PIECE: usize = 64;

/// What one batch's chains fold into the junction system, per lane: from
/// the factorisation the corners of T^-1 (sigma, P_last, 1 / d_last), from
/// a forward sweep (T^-1 b)_first's sum and the last node's value of L^-1 b.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Fold {
    sigma: [f64; LANES],
    p_last: [f64; LANES],
    inv_last: [f64; LANES],
    first: [[f64; 2]; LANES],
    last: [[f64; 2]; LANES],
}

/// A run of batches longer than one piece split in two at a whole number
/// of pieces: the number of batches in the first half, both halves, and
/// the first cell of the second.
fn halves(batches: &[Batch]) -> Option<(usize, &[Batch], &[Batch], usize)> {
    if batches.len() <= BATCHES_PER_PIECE {
        return None;
    }
    let half = batches.len().div_ceil(2 * BATCHES_PER_PIECE) * BATCHES_PER_PIECE;
    let (left, right) = batches.split_at(half);
    Some((half, left, right, right[0].start as usize))
}

/// The arrays a factorisation's sweep of a run of batches writes.
struct FactorSweep<'a> {
    l: Window<'a, f64>,
    inv_d: Window<'a, f64>,
    weight: Window<'a, f64>,
    folds: Window<'a, Fold>,
}

impl FactorSweep<'_> {
    /// Sweeps `batches` (from batch index `first`), halves in parallel.
    fn run(mut self, batches: &[Batch], first: usize, diag: &[f64], off: &[f64]) {
        if let Some((half, left, right, cell)) = halves(batches) {
            let (l0, l1) = self.l.split_at(cell);
            let (d0, d1) = self.inv_d.split_at(cell);
            let (w0, w1) = self.weight.split_at(cell);
            let (f0, f1) = self.folds.split_at(first + half);
            let (a, b) = (
                FactorSweep {
                    l: l0,
                    inv_d: d0,
                    weight: w0,
                    folds: f0,
                },
                FactorSweep {
                    l: l1,
                    inv_d: d1,
                    weight: w1,
                    folds: f1,
                },
            );
            parallel::join(
                || a.run(left, first, diag, off),
                || b.run(right, first + half, diag, off),
            );
            return;
        }
        for (i, batch) in batches.iter().enumerate() {
            let cells = batch.cells();
            let steps = lanes(&diag[cells.clone()])
                .iter()
                .zip(lanes(&off[cells.clone()]))
                .zip(lanes_mut(&mut self.l[cells.clone()]))
                .zip(lanes_mut(&mut self.inv_d[cells.clone()]))
                .zip(lanes_mut(&mut self.weight[cells]));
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
            let fold = &mut self.folds[first + i];
            (fold.sigma, fold.p_last, fold.inv_last) = (sigma, p_prev, inv_prev);
        }
    }
}

/// The arrays a forward sweep of a run of batches writes.
struct ForwardSweep<'a> {
    u: Window<'a, [f64; 2]>,
    folds: Window<'a, Fold>,
}

impl ForwardSweep<'_> {
    /// Sweeps `batches` (from batch index `first`), halves in parallel.
    fn run(mut self, batches: &[Batch], first: usize, l: &[f64], weights: &[f64]) {
        if let Some((half, left, right, cell)) = halves(batches) {
            let (u0, u1) = self.u.split_at(cell);
            let (f0, f1) = self.folds.split_at(first + half);
            let (a, b) = (
                ForwardSweep { u: u0, folds: f0 },
                ForwardSweep { u: u1, folds: f1 },
            );
            parallel::join(
                || a.run(left, first, l, weights),
                || b.run(right, first + half, l, weights),
            );
            return;
        }
        for (i, batch) in batches.iter().enumerate() {
            let cells = batch.cells();
            let steps = lanes(&l[cells.clone()])
                .iter()
                .zip(lanes(&weights[cells.clone()]))
                .zip(lanes_mut(&mut self.u[cells]));
            let mut u_prev = [[0.0; 2]; LANES];
            let mut first_sum = [[0.0; 2]; LANES];
            for ((l, weight), u) in steps {
                for q in 0..LANES {
                    // Whole values in registers: storing halves and reloading
                    // the pair would defeat store-to-load forwarding.
                    let mut v = u[q];
                    for r in 0..2 {
                        v[r] -= l[q] * u_prev[q][r];
                        first_sum[q][r] += weight[q] * v[r];
                    }
                    (u[q], u_prev[q]) = (v, v);
                }
            }
            let fold = &mut self.folds[first + i];
            (fold.first, fold.last) = (first_sum, u_prev);
        }
    }
}

/// What a back sweep reads: the chains' ends and couplings, the junctions'
/// solution and the chains' factors.
struct BackSweep<'a> {
    chains: &'a [ChainEnds],
    ends: &'a [f64],
    junction_x: &'a [[f64; 2]],
    l: &'a [f64],
    inv_d: &'a [f64],
    weight: &'a [f64],
}

impl BackSweep<'_> {
    /// Sweeps `batches` back, writing their cells of `u`; halves in parallel.
    fn run(&self, batches: &[Batch], mut u: Window<[f64; 2]>) {
        if let Some((_, left, right, cell)) = halves(batches) {
            let (u0, u1) = u.split_at(cell);
            parallel::join(|| self.run(left, u0), || self.run(right, u1));
            return;
        }
        for batch in batches {
            let mut from_a = [[0.0; 2]; LANES];
            let mut from_b = [[0.0; 2]; LANES];
            for (q, e, [alpha, beta]) in occupied(batch, self.chains, self.ends) {
                let (xa, xb) = (self.junction_x[e.a as usize], self.junction_x[e.b as usize]);
                from_a[q] = [alpha * xa[0], alpha * xa[1]];
                from_b[q] = [beta * xb[0], beta * xb[1]];
            }
            let cells = batch.cells();
            let steps = lanes(&self.l[cells.clone()])
                .iter()
                .zip(lanes(&self.inv_d[cells.clone()]))
                .zip(lanes(&self.weight[cells.clone()]))
                .zip(lanes_mut(&mut u[cells]))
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

/// A batch's per-cell values as one array of lanes per step.
fn lanes<T>(cells: &[T]) -> &[[T; LANES]] {
    cells.as_chunks().0
}

/// [`lanes`], mutable.
fn lanes_mut<T>(cells: &mut [T]) -> &mut [[T; LANES]] {
    cells.as_chunks_mut().0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::mesh::Topology;
    use crate::solver::condensed::fixtures::{entries, grid, solve_with};

    fn solve(topo: &Topology, seed: u64) -> f64 {
        solve_with(topo, CondensedSolver::new(topo), seed).0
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
