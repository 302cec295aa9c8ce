//! A sparse LDL^T factorisation (the up-looking algorithm of T. A. Davis' LDL)
//! with the symbolic analysis done once per sparsity pattern and every numeric
//! buffer preallocated, so refactorising and solving allocate nothing.
//!
//! It works for symmetric positive definite matrices and for quasi-definite ones
//! (an SPD block bordered by a negative definite block), which the implicit
//! integrator's bordered systems are. For the small, ring-structured matrices of
//! this model it has a far smaller fixed cost per call than a general supernodal
//! code; faer's sparse Cholesky stays the reference the tests compare against.
//!
//! Large eliminations are split into two groups of independent subtrees
//! ([`two_way_split`]) that are factorised and solved on two threads when the
//! caller runs on a rayon worker thread, then the rows above them; every row is
//! computed exactly as in one thread, so the result has the same bits either way.

use super::parallel::join;
use super::subtrees::two_way_split;
use std::ops::Range;

/// Why a numeric factorisation failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("zero pivot at (permuted) row {0}")]
pub struct ZeroPivot(pub usize);

/// Symbolic and numeric LDL^T factors of one sparsity pattern.
///
/// The pattern is the full symmetric matrix in compressed columns (both
/// triangles, sorted rows); numeric values are passed aligned with it. The
/// symbolic phase records the whole elimination schedule (which entries of A
/// feed each row, the row patterns of L and where each entry of L is stored),
/// so the numeric phase is straight loops over precomputed indices.
#[derive(Clone, Debug)]
pub struct Ldl {
    sym: Symbolic,
    l_val: Vec<f64>,
    /// Reciprocals of the pivots of D (one division per row, not per entry).
    inv_d: Vec<f64>,
    y: Vec<f64>,
    work: Vec<[f64; 2]>,
}

/// The elimination schedule of one pattern.
#[derive(Clone, Debug)]
struct Symbolic {
    n: usize,
    perm: Vec<u32>,
    /// Per permuted row k: the entries (i <= k, index into the values of A).
    a_start: Vec<u32>,
    a_entries: Vec<(u32, u32)>,
    /// Per row k: the columns i < k of L's row k, in elimination order, and the
    /// slot of L[k, i] in `l_val`.
    row_start: Vec<u32>,
    row_entries: Vec<(u32, u32)>,
    l_ptr: Vec<u32>,
    l_idx: Vec<u32>,
    /// Rows `0..groups.0` and `groups.0..groups.1` are two groups of whole
    /// subtrees, done in parallel; the rows from `groups.1` on come after.
    groups: (usize, usize),
    /// Per column j < groups.1: the first entry of L's column j in a row at or
    /// after groups.1 (the entries before it stay in j's group).
    top_start: Vec<u32>,
}

const NONE: u32 = u32::MAX;

/// Per permuted row: the entries of A feeding it, and the elimination tree
/// with the column counts of L.
struct Analysis {
    a_start: Vec<u32>,
    a_entries: Vec<(u32, u32)>,
    parent: Vec<u32>,
    counts: Vec<u32>,
}

fn analyse(col_ptr: &[u32], row_idx: &[u32], perm: &[u32]) -> Analysis {
    let n = col_ptr.len() - 1;
    let mut pinv = vec![0u32; n];
    for (k, &p) in perm.iter().enumerate() {
        pinv[p as usize] = k as u32;
    }
    let mut a_start = vec![0u32];
    let mut a_entries = Vec::new();
    let mut parent = vec![NONE; n];
    let mut counts = vec![0u32; n];
    let mut flag = vec![NONE; n];
    for k in 0..n {
        flag[k] = k as u32;
        let kk = perm[k] as usize;
        for p in col_ptr[kk] as usize..col_ptr[kk + 1] as usize {
            let mut i = pinv[row_idx[p] as usize] as usize;
            if i <= k {
                a_entries.push((i as u32, p as u32));
            }
            while i < k && flag[i] != k as u32 {
                if parent[i] == NONE {
                    parent[i] = k as u32;
                }
                counts[i] += 1;
                flag[i] = k as u32;
                i = parent[i] as usize;
            }
        }
        a_start.push(a_entries.len() as u32);
    }
    Analysis {
        a_start,
        a_entries,
        parent,
        counts,
    }
}

impl Ldl {
    /// Symbolic analysis of the pattern under the fill-reducing permutation
    /// `perm` (new index -> old index); a large elimination is reordered into
    /// two parallel groups (same fill).
    pub fn new(col_ptr: Vec<u32>, row_idx: Vec<u32>, perm: Vec<u32>) -> Self {
        let n = col_ptr.len() - 1;
        let mut analysis = analyse(&col_ptr, &row_idx, &perm);
        let (perm, groups) = match two_way_split(&analysis.parent, &analysis.counts) {
            Some(split) => {
                let perm: Vec<u32> = split.order.iter().map(|&k| perm[k as usize]).collect();
                analysis = analyse(&col_ptr, &row_idx, &perm);
                (perm, (split.first_end, split.second_end))
            }
            None => (perm, (0, 0)),
        };
        let Analysis {
            a_start,
            a_entries,
            parent,
            counts,
        } = analysis;
        let mut l_ptr = vec![0u32; n + 1];
        for k in 0..n {
            l_ptr[k + 1] = l_ptr[k] + counts[k];
        }
        // Row patterns in the order the up-looking algorithm eliminates them
        // (a topological order of the elimination tree), with their slots in L.
        let mut row_start = vec![0u32];
        let mut row_entries = Vec::new();
        let mut l_idx = vec![0u32; l_ptr[n] as usize];
        let mut filled = vec![0u32; n];
        let mut stack = vec![0u32; n];
        let mut flag = vec![NONE; n];
        for k in 0..n {
            let mut top = n;
            flag[k] = k as u32;
            for &(i, _) in &a_entries[a_start[k] as usize..a_start[k + 1] as usize] {
                let mut i = i as usize;
                let mut len = 0;
                while flag[i] != k as u32 {
                    stack[len] = i as u32;
                    len += 1;
                    flag[i] = k as u32;
                    i = parent[i] as usize;
                }
                while len > 0 {
                    top -= 1;
                    len -= 1;
                    stack[top] = stack[len];
                }
            }
            for &i in &stack[top..n] {
                let slot = l_ptr[i as usize] + filled[i as usize];
                filled[i as usize] += 1;
                l_idx[slot as usize] = k as u32;
                row_entries.push((i, slot));
            }
            row_start.push(row_entries.len() as u32);
        }
        // Columns are filled in increasing row order, so the entries in rows
        // above the groups are a suffix of each column.
        let top_start = (0..groups.1)
            .map(|j| {
                let column = &l_idx[l_ptr[j] as usize..l_ptr[j + 1] as usize];
                l_ptr[j] + column.partition_point(|&i| (i as usize) < groups.1) as u32
            })
            .collect();
        let nnz = l_idx.len();
        Self {
            sym: Symbolic {
                n,
                perm,
                a_start,
                a_entries,
                row_start,
                row_entries,
                l_ptr,
                l_idx,
                groups,
                top_start,
            },
            l_val: vec![0.0; nnz],
            inv_d: vec![0.0; n],
            y: vec![0.0; n],
            work: vec![[0.0; 2]; n],
        }
    }

    /// Multiply-adds of one numeric factorisation (the sum of the squared column
    /// counts of L), for benchmarks: the fill's cost, which nnz alone hides.
    pub fn factor_work(&self) -> usize {
        self.sym
            .l_ptr
            .windows(2)
            .map(|w| ((w[1] - w[0]) as usize).pow(2))
            .sum()
    }

    /// Whether the elimination is split into two groups done in parallel.
    pub fn is_split(&self) -> bool {
        self.sym.groups.1 > 0
    }

    /// Dimension of the matrix.
    pub fn dim(&self) -> usize {
        self.sym.n
    }

    /// Non-zeros of L (fill included), for diagnostics and benchmarks.
    pub fn factor_nnz(&self) -> usize {
        self.sym.l_idx.len()
    }

    /// Numeric factorisation of the matrix whose values are `values` (aligned
    /// with the pattern given to [`Ldl::new`]).
    pub fn factorize(&mut self, values: &[f64]) -> Result<(), ZeroPivot> {
        let sym = &self.sym;
        let (a, b) = sym.groups;
        if b > 0 {
            let (a_slot, b_slot) = (sym.l_ptr[a] as usize, sym.l_ptr[b] as usize);
            let (l0, l1) = self.l_val[..b_slot].split_at_mut(a_slot);
            let (y0, y1) = self.y[..b].split_at_mut(a);
            let (d0, d1) = self.inv_d[..b].split_at_mut(a);
            let (r0, r1) = join(
                || sym.factor_rows(0..a, 0, values, l0, y0, d0),
                || sym.factor_rows(a..b, a, values, l1, y1, d1),
            );
            r0.and(r1)?;
        }
        sym.factor_rows(
            b..sym.n,
            0,
            values,
            &mut self.l_val,
            &mut self.y,
            &mut self.inv_d,
        )
    }

    /// Whether every pivot is positive (the matrix is positive definite).
    pub fn is_positive_definite(&self) -> bool {
        self.inv_d.iter().all(|&d| d > 0.0)
    }

    /// Solves A x = b for two right-hand sides at once (one pass over the
    /// factors), in place: `b[i]` holds entry i of both.
    pub fn solve2_in_place(&mut self, b: &mut [[f64; 2]]) {
        let sym = &self.sym;
        let (g0, g1) = sym.groups;
        for (x, &p) in self.work.iter_mut().zip(&sym.perm) {
            *x = b[p as usize];
        }
        let l = &self.l_val;
        // Forward: the groups within themselves, then their columns' entries
        // in the rows above (in column order, as one thread would), then the
        // rest.
        if g1 > 0 {
            let (x0, x1) = self.work[..g1].split_at_mut(g0);
            join(
                || sym.forward_in_group(0..g0, l, x0),
                || sym.forward_in_group(g0..g1, l, x1),
            );
        }
        let x = &mut self.work;
        for j in 0..g1 {
            let xj = x[j];
            for p in sym.top_start[j] as usize..sym.l_ptr[j + 1] as usize {
                let xi = &mut x[sym.l_idx[p] as usize];
                xi[0] -= l[p] * xj[0];
                xi[1] -= l[p] * xj[1];
            }
        }
        for j in g1..sym.n {
            let xj = x[j];
            let column = sym.l_ptr[j] as usize..sym.l_ptr[j + 1] as usize;
            for (&i, &lij) in sym.l_idx[column.clone()].iter().zip(&l[column]) {
                let xi = &mut x[i as usize];
                xi[0] -= lij * xj[0];
                xi[1] -= lij * xj[1];
            }
        }
        for (xj, inv_d) in x.iter_mut().zip(&self.inv_d) {
            xj[0] *= inv_d;
            xj[1] *= inv_d;
        }
        // Backward: the rows above the groups, then both groups in parallel.
        for j in (g1..sym.n).rev() {
            let mut xj = x[j];
            let column = sym.l_ptr[j] as usize..sym.l_ptr[j + 1] as usize;
            for (&i, &lij) in sym.l_idx[column.clone()].iter().zip(&l[column]) {
                let xi = x[i as usize];
                xj[0] -= lij * xi[0];
                xj[1] -= lij * xi[1];
            }
            x[j] = xj;
        }
        if g1 > 0 {
            let (groups, above) = x.split_at_mut(g1);
            let (x0, x1) = groups.split_at_mut(g0);
            let above = &*above;
            join(
                || sym.backward_in_group(0..g0, l, x0, above),
                || sym.backward_in_group(g0..g1, l, x1, above),
            );
        }
        for (x, &p) in self.work.iter().zip(&sym.perm) {
            b[p as usize] = *x;
        }
    }

    /// Solves A x = b in place with the current factors.
    pub fn solve_in_place(&mut self, b: &mut [f64]) {
        let sym = &self.sym;
        let n = sym.n;
        for k in 0..n {
            self.work[k] = [b[sym.perm[k] as usize], 0.0];
        }
        let x = &mut self.work;
        for j in 0..n {
            let xj = x[j][0];
            for p in sym.l_ptr[j] as usize..sym.l_ptr[j + 1] as usize {
                x[sym.l_idx[p] as usize][0] -= self.l_val[p] * xj;
            }
        }
        for (xj, inv_d) in x.iter_mut().zip(&self.inv_d) {
            xj[0] *= inv_d;
        }
        for j in (0..n).rev() {
            let mut xj = x[j][0];
            for p in sym.l_ptr[j] as usize..sym.l_ptr[j + 1] as usize {
                xj -= self.l_val[p] * x[sym.l_idx[p] as usize][0];
            }
            x[j][0] = xj;
        }
        for k in 0..n {
            b[sym.perm[k] as usize] = self.work[k][0];
        }
    }
}

impl Symbolic {
    /// Factorises `rows`, given the numeric arrays from row `base` on (and L's
    /// values from the first slot of column `base` on): a group, or with
    /// `base` 0 every row after the groups. Inlined so that the call with
    /// `base` 0 has no index offsets.
    #[inline(always)]
    fn factor_rows(
        &self,
        rows: Range<usize>,
        base: usize,
        values: &[f64],
        l_val: &mut [f64],
        y: &mut [f64],
        inv_d: &mut [f64],
    ) -> Result<(), ZeroPivot> {
        let slot_base = self.l_ptr[base] as usize;
        for k in rows {
            let entries = self.a_start[k] as usize..self.a_start[k + 1] as usize;
            for &(i, p) in &self.a_entries[entries] {
                y[i as usize - base] += values[p as usize];
            }
            let mut d = y[k - base];
            y[k - base] = 0.0;
            let pattern = self.row_start[k] as usize..self.row_start[k + 1] as usize;
            for &(i, slot) in &self.row_entries[pattern] {
                let (i, slot) = (i as usize, slot as usize);
                let yi = y[i - base];
                y[i - base] = 0.0;
                let start = self.l_ptr[i] as usize;
                let column = &l_val[start - slot_base..slot - slot_base];
                for (&r, &l) in self.l_idx[start..slot].iter().zip(column) {
                    y[r as usize - base] -= l * yi;
                }
                let l_ki = yi * inv_d[i - base];
                d -= l_ki * yi;
                l_val[slot - slot_base] = l_ki;
            }
            if d == 0.0 || !d.is_finite() {
                return Err(ZeroPivot(k));
            }
            inv_d[k - base] = 1.0 / d;
        }
        Ok(())
    }

    /// Forward substitution of a group's columns within the group (`x` holds
    /// the group's rows).
    fn forward_in_group(&self, rows: Range<usize>, l_val: &[f64], x: &mut [[f64; 2]]) {
        let base = rows.start;
        for j in rows {
            let xj = x[j - base];
            let column = self.l_ptr[j] as usize..self.top_start[j] as usize;
            for (&i, &l) in self.l_idx[column.clone()].iter().zip(&l_val[column]) {
                let xi = &mut x[i as usize - base];
                xi[0] -= l * xj[0];
                xi[1] -= l * xj[1];
            }
        }
    }

    /// Backward substitution of a group's rows (`x` holds the group's rows,
    /// `above` the solved rows after the groups).
    fn backward_in_group(
        &self,
        rows: Range<usize>,
        l_val: &[f64],
        x: &mut [[f64; 2]],
        above: &[[f64; 2]],
    ) {
        let (base, above_base) = (rows.start, self.groups.1);
        for j in rows.rev() {
            let mut xj = x[j - base];
            let (start, split, end) = (
                self.l_ptr[j] as usize,
                self.top_start[j] as usize,
                self.l_ptr[j + 1] as usize,
            );
            for (&i, &l) in self.l_idx[start..split].iter().zip(&l_val[start..split]) {
                let xi = x[i as usize - base];
                xj[0] -= l * xi[0];
                xj[1] -= l * xi[1];
            }
            for (&i, &l) in self.l_idx[split..end].iter().zip(&l_val[split..end]) {
                let xi = above[i as usize - above_base];
                xj[0] -= l * xi[0];
                xj[1] -= l * xi[1];
            }
            x[j - base] = xj;
        }
    }
}

/// A fill-reducing ordering of a symmetric pattern (full, sorted CSC) from
/// faer's approximate minimum degree.
pub fn amd_order(col_ptr: &[u32], row_idx: &[u32]) -> Vec<u32> {
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::sparse::SymbolicSparseColMatRef;
    use faer::sparse::linalg::amd;
    let n = col_ptr.len() - 1;
    let mut perm = vec![0u32; n];
    let mut perm_inv = vec![0u32; n];
    let pattern = SymbolicSparseColMatRef::new_checked(n, n, col_ptr, None, row_idx);
    let mut mem = MemBuffer::new(amd::order_scratch::<u32>(n, row_idx.len()));
    match amd::order(
        &mut perm,
        &mut perm_inv,
        pattern,
        Default::default(),
        MemStack::new(&mut mem),
    ) {
        Ok(_) => perm,
        Err(_) => (0..n as u32).collect(),
    }
}

/// Stretches of chain nodes [`chain_first_order`] interleaves.
const CHAIN_LANES: usize = 4;

/// A fill-reducing ordering that keeps memory access sequential on ring
/// networks: nodes coupled to at most two others (the interior nodes of the
/// chains between junctions, and whole rings of lone cells) come first in their
/// own order, then the rest in the relative order of [`amd_order`].
///
/// Eliminating such a node couples its two neighbours and never raises a
/// degree, so the fill is what minimum degree gives, while the chains, which
/// are contiguous in the packed node order, are factorised and solved in a
/// streaming pass instead of the scattered order AMD picks among equal degrees.
pub fn chain_first_order(col_ptr: &[u32], row_idx: &[u32]) -> Vec<u32> {
    let n = col_ptr.len() - 1;
    // Full pattern with the diagonal: a chain node has 3 entries in its column.
    let is_chain = |j: usize| col_ptr[j + 1] - col_ptr[j] <= 3;
    let chain: Vec<u32> = (0..n as u32).filter(|&j| is_chain(j as usize)).collect();
    // Interleave CHAIN_LANES far-apart stretches of the chain nodes, so that
    // consecutive rows rarely depend on each other (the pivot recurrence along
    // a chain is serial) while each stretch is still read sequentially.
    let lane_len = chain.len().div_ceil(CHAIN_LANES).max(1);
    let mut order: Vec<u32> = (0..lane_len)
        .flat_map(|i| chain.iter().skip(i).step_by(lane_len).copied())
        .collect();
    order.extend(
        amd_order(col_ptr, row_idx)
            .into_iter()
            .filter(|&j| !is_chain(j as usize)),
    );
    order
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Full CSC of a dense symmetric matrix given row-major.
    fn dense_to_csc(a: &[Vec<f64>]) -> (Vec<u32>, Vec<u32>, Vec<f64>) {
        let n = a.len();
        let (mut cp, mut ri, mut v) = (vec![0u32], Vec::new(), Vec::new());
        for j in 0..n {
            for (i, row) in a.iter().enumerate() {
                if row[j] != 0.0 {
                    ri.push(i as u32);
                    v.push(row[j]);
                }
            }
            cp.push(ri.len() as u32);
        }
        (cp, ri, v)
    }

    #[test]
    fn solves_a_cyclic_tridiagonal_and_a_quasi_definite_system() {
        // Cyclic tridiagonal SPD (a ring's friction operator) bordered by one
        // negative diagonal unknown coupled to every node.
        let n = 7;
        let mut a = vec![vec![0.0; n + 1]; n + 1];
        for i in 0..n {
            a[i][i] = 2.0 / 3.0 + 0.1 * i as f64;
            a[i][(i + 1) % n] = 1.0 / 6.0;
            a[(i + 1) % n][i] = 1.0 / 6.0;
            a[i][n] = 0.3 + 0.05 * i as f64;
            a[n][i] = a[i][n];
        }
        a[n][n] = -0.5;
        let (cp, ri, v) = dense_to_csc(&a);
        let perm = amd_order(&cp, &ri);
        let mut ldl = Ldl::new(cp, ri, perm);
        ldl.factorize(&v).unwrap();
        assert!(!ldl.is_positive_definite());
        let x_true: Vec<f64> = (0..=n).map(|i| (i as f64).sin() + 0.5).collect();
        let mut b: Vec<f64> = a
            .iter()
            .map(|row| row.iter().zip(&x_true).map(|(p, q)| p * q).sum())
            .collect();
        ldl.solve_in_place(&mut b);
        for (got, want) in b.iter().zip(&x_true) {
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
    }

    /// A 30 x 30 grid of junctions whose edges are chains of four nodes (a
    /// tissue-like friction operator: diagonally dominant, 1/6 couplings).
    fn chain_grid() -> (Vec<u32>, Vec<u32>, Vec<f64>) {
        let (m, chain) = (30u32, 4u32);
        let mut edges = Vec::new();
        let mut next = m * m;
        for r in 0..m {
            for c in 0..m {
                for (rr, cc) in [(r + 1, c), (r, c + 1)] {
                    if rr < m && cc < m {
                        let mut prev = r * m + c;
                        for _ in 0..chain {
                            edges.push((prev, next));
                            prev = next;
                            next += 1;
                        }
                        edges.push((prev, rr * m + cc));
                    }
                }
            }
        }
        let n = next as usize;
        let mut columns: Vec<Vec<(u32, f64)>> = (0..n as u32).map(|i| vec![(i, 0.0)]).collect();
        for (k, &(a, b)) in edges.iter().enumerate() {
            let l = 1.0 + 0.1 * (k % 5) as f64;
            columns[a as usize][0].1 += l / 3.0;
            columns[b as usize][0].1 += l / 3.0;
            columns[a as usize].push((b, l / 6.0));
            columns[b as usize].push((a, l / 6.0));
        }
        let (mut cp, mut ri, mut v) = (vec![0u32], Vec::new(), Vec::new());
        for mut col in columns {
            col.sort_by_key(|e| e.0);
            for (i, x) in col {
                ri.push(i);
                v.push(x);
            }
            cp.push(ri.len() as u32);
        }
        (cp, ri, v)
    }

    #[test]
    fn a_split_elimination_solves_exactly_as_one_thread_would() {
        let (cp, ri, v) = chain_grid();
        let n = cp.len() - 1;
        let perm = chain_first_order(&cp, &ri);
        let mut ldl = Ldl::new(cp.clone(), ri.clone(), perm);
        assert!(ldl.is_split(), "work {}", ldl.factor_work());
        ldl.factorize(&v).unwrap();
        let b: Vec<[f64; 2]> = (0..n)
            .map(|i| [(i as f64).sin(), (0.3 * i as f64).cos()])
            .collect();
        let mut x2 = b.clone();
        ldl.solve2_in_place(&mut x2);
        // The one-thread column-oriented solve gives the same bits.
        for k in 0..2 {
            let mut x1: Vec<f64> = b.iter().map(|e| e[k]).collect();
            ldl.solve_in_place(&mut x1);
            for (one, two) in x1.iter().zip(&x2) {
                assert_eq!(one.to_bits(), two[k].to_bits());
            }
        }
        // And A x = b.
        let mut residual = vec![[0.0f64; 2]; n];
        for j in 0..n {
            for p in cp[j] as usize..cp[j + 1] as usize {
                let i = ri[p] as usize;
                residual[i][0] += v[p] * x2[j][0];
                residual[i][1] += v[p] * x2[j][1];
            }
        }
        for (r, bi) in residual.iter().zip(&b) {
            assert!((r[0] - bi[0]).abs() < 1e-12 && (r[1] - bi[1]).abs() < 1e-12);
        }
    }
}
