//! A sparse LDL^T factorisation (the up-looking algorithm of T. A. Davis' LDL)
//! with the symbolic analysis done once per sparsity pattern and every numeric
//! buffer preallocated, so refactorising and solving allocate nothing.
//!
//! It works for symmetric positive definite matrices and for quasi-definite ones
//! (an SPD block bordered by a negative definite block), which the implicit
//! integrator's bordered systems are. For the small, ring-structured matrices of
//! this model it has a far smaller fixed cost per call than a general supernodal
//! code; faer's sparse Cholesky stays the reference the tests compare against.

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
    l_val: Vec<f64>,
    /// Reciprocals of the pivots of D (one division per row, not per entry).
    inv_d: Vec<f64>,
    y: Vec<f64>,
    work: Vec<[f64; 2]>,
}

const NONE: u32 = u32::MAX;

impl Ldl {
    /// Symbolic analysis of the pattern under the fill-reducing permutation
    /// `perm` (new index -> old index).
    pub fn new(col_ptr: Vec<u32>, row_idx: Vec<u32>, perm: Vec<u32>) -> Self {
        let n = col_ptr.len() - 1;
        let mut pinv = vec![0u32; n];
        for (k, &p) in perm.iter().enumerate() {
            pinv[p as usize] = k as u32;
        }
        // Entries of A feeding each permuted row, and the elimination tree.
        let mut a_start = vec![0u32];
        let mut a_entries = Vec::new();
        let mut parent = vec![NONE; n];
        let mut l_nz = vec![0u32; n];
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
                    l_nz[i] += 1;
                    flag[i] = k as u32;
                    i = parent[i] as usize;
                }
            }
            a_start.push(a_entries.len() as u32);
        }
        let mut l_ptr = vec![0u32; n + 1];
        for k in 0..n {
            l_ptr[k + 1] = l_ptr[k] + l_nz[k];
        }
        // Row patterns in the order the up-looking algorithm eliminates them
        // (a topological order of the elimination tree), with their slots in L.
        let mut row_start = vec![0u32];
        let mut row_entries = Vec::new();
        let mut l_idx = vec![0u32; l_ptr[n] as usize];
        let mut filled = vec![0u32; n];
        let mut stack = vec![0u32; n];
        flag.iter_mut().for_each(|f| *f = NONE);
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
        let nnz = l_idx.len();
        Self {
            n,
            perm,
            a_start,
            a_entries,
            row_start,
            row_entries,
            l_ptr,
            l_idx,
            l_val: vec![0.0; nnz],
            inv_d: vec![0.0; n],
            y: vec![0.0; n],
            work: vec![[0.0; 2]; n],
        }
    }

    /// Multiply-adds of one numeric factorisation (the sum of the squared column
    /// counts of L), for benchmarks: the fill's cost, which nnz alone hides.
    pub fn factor_work(&self) -> usize {
        self.l_ptr
            .windows(2)
            .map(|w| ((w[1] - w[0]) as usize).pow(2))
            .sum()
    }

    /// Dimension of the matrix.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// Non-zeros of L (fill included), for diagnostics and benchmarks.
    pub fn factor_nnz(&self) -> usize {
        self.l_idx.len()
    }

    /// Numeric factorisation of the matrix whose values are `values` (aligned
    /// with the pattern given to [`Ldl::new`]).
    pub fn factorize(&mut self, values: &[f64]) -> Result<(), ZeroPivot> {
        let y = &mut self.y;
        for k in 0..self.n {
            for &(i, p) in &self.a_entries[self.a_start[k] as usize..self.a_start[k + 1] as usize] {
                y[i as usize] += values[p as usize];
            }
            let mut d = y[k];
            y[k] = 0.0;
            for &(i, slot) in
                &self.row_entries[self.row_start[k] as usize..self.row_start[k + 1] as usize]
            {
                let i = i as usize;
                let yi = y[i];
                y[i] = 0.0;
                let column = self.l_ptr[i] as usize..slot as usize;
                for (&r, &l) in self.l_idx[column.clone()].iter().zip(&self.l_val[column]) {
                    y[r as usize] -= l * yi;
                }
                let l_ki = yi * self.inv_d[i];
                d -= l_ki * yi;
                self.l_val[slot as usize] = l_ki;
            }
            if d == 0.0 || !d.is_finite() {
                return Err(ZeroPivot(k));
            }
            self.inv_d[k] = 1.0 / d;
        }
        Ok(())
    }

    /// Whether every pivot is positive (the matrix is positive definite).
    pub fn is_positive_definite(&self) -> bool {
        self.inv_d.iter().all(|&d| d > 0.0)
    }

    /// Solves A x = b for two right-hand sides at once (one pass over the
    /// factors), in place: `b[i]` holds entry i of both.
    pub fn solve2_in_place(&mut self, b: &mut [[f64; 2]]) {
        let n = self.n;
        for k in 0..n {
            self.work[k] = b[self.perm[k] as usize];
        }
        let x = &mut self.work;
        for j in 0..n {
            let xj = x[j];
            let column = self.l_ptr[j] as usize..self.l_ptr[j + 1] as usize;
            for (&i, &l) in self.l_idx[column.clone()].iter().zip(&self.l_val[column]) {
                let xi = &mut x[i as usize];
                xi[0] -= l * xj[0];
                xi[1] -= l * xj[1];
            }
        }
        for (xj, inv_d) in x.iter_mut().zip(&self.inv_d) {
            xj[0] *= inv_d;
            xj[1] *= inv_d;
        }
        for j in (0..n).rev() {
            let mut xj = x[j];
            let column = self.l_ptr[j] as usize..self.l_ptr[j + 1] as usize;
            for (&i, &l) in self.l_idx[column.clone()].iter().zip(&self.l_val[column]) {
                let xi = x[i as usize];
                xj[0] -= l * xi[0];
                xj[1] -= l * xi[1];
            }
            x[j] = xj;
        }
        for k in 0..n {
            b[self.perm[k] as usize] = self.work[k];
        }
    }

    /// Solves A x = b in place with the current factors.
    pub fn solve_in_place(&mut self, b: &mut [f64]) {
        let n = self.n;
        for k in 0..n {
            self.work[k] = [b[self.perm[k] as usize], 0.0];
        }
        let x = &mut self.work;
        for j in 0..n {
            let xj = x[j][0];
            for p in self.l_ptr[j] as usize..self.l_ptr[j + 1] as usize {
                x[self.l_idx[p] as usize][0] -= self.l_val[p] * xj;
            }
        }
        for (xj, inv_d) in x.iter_mut().zip(&self.inv_d) {
            xj[0] *= inv_d;
        }
        for j in (0..n).rev() {
            let mut xj = x[j][0];
            for p in self.l_ptr[j] as usize..self.l_ptr[j + 1] as usize {
                xj -= self.l_val[p] * x[self.l_idx[p] as usize][0];
            }
            x[j][0] = xj;
        }
        for k in 0..n {
            b[self.perm[k] as usize] = self.work[k][0];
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
}
