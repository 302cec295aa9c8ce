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
/// triangles, sorted rows); numeric values are passed aligned with it.
#[derive(Clone, Debug)]
pub struct Ldl {
    n: usize,
    col_ptr: Vec<u32>,
    row_idx: Vec<u32>,
    perm: Vec<u32>,
    pinv: Vec<u32>,
    parent: Vec<u32>,
    l_ptr: Vec<u32>,
    l_nz: Vec<u32>,
    l_idx: Vec<u32>,
    l_val: Vec<f64>,
    d: Vec<f64>,
    y: Vec<f64>,
    pattern: Vec<u32>,
    flag: Vec<u32>,
    work: Vec<f64>,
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
        let mut parent = vec![NONE; n];
        let mut l_nz = vec![0u32; n];
        let mut flag = vec![NONE; n];
        for k in 0..n {
            flag[k] = k as u32;
            let kk = perm[k] as usize;
            for &row in &row_idx[col_ptr[kk] as usize..col_ptr[kk + 1] as usize] {
                let mut i = pinv[row as usize] as usize;
                if i < k {
                    while flag[i] != k as u32 {
                        if parent[i] == NONE {
                            parent[i] = k as u32;
                        }
                        l_nz[i] += 1;
                        flag[i] = k as u32;
                        i = parent[i] as usize;
                    }
                }
            }
        }
        let mut l_ptr = vec![0u32; n + 1];
        for k in 0..n {
            l_ptr[k + 1] = l_ptr[k] + l_nz[k];
        }
        let nnz = l_ptr[n] as usize;
        Self {
            n,
            col_ptr,
            row_idx,
            perm,
            pinv,
            parent,
            l_ptr,
            l_nz,
            l_idx: vec![0; nnz],
            l_val: vec![0.0; nnz],
            d: vec![0.0; n],
            y: vec![0.0; n],
            pattern: vec![0; n],
            flag,
            work: vec![0.0; n],
        }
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
        let n = self.n;
        for k in 0..n {
            self.y[k] = 0.0;
            let mut top = n;
            self.flag[k] = k as u32;
            self.l_nz[k] = 0;
            let kk = self.perm[k] as usize;
            let column = self.col_ptr[kk] as usize..self.col_ptr[kk + 1] as usize;
            for (&row, &value) in self.row_idx[column.clone()].iter().zip(&values[column]) {
                let mut i = self.pinv[row as usize] as usize;
                if i <= k {
                    self.y[i] += value;
                    let mut len = 0;
                    while self.flag[i] != k as u32 {
                        self.pattern[len] = i as u32;
                        len += 1;
                        self.flag[i] = k as u32;
                        i = self.parent[i] as usize;
                    }
                    while len > 0 {
                        top -= 1;
                        len -= 1;
                        self.pattern[top] = self.pattern[len];
                    }
                }
            }
            self.d[k] = self.y[k];
            self.y[k] = 0.0;
            for &i in &self.pattern[top..n] {
                let i = i as usize;
                let yi = self.y[i];
                self.y[i] = 0.0;
                let start = self.l_ptr[i] as usize;
                let end = start + self.l_nz[i] as usize;
                for p in start..end {
                    self.y[self.l_idx[p] as usize] -= self.l_val[p] * yi;
                }
                let l_ki = yi / self.d[i];
                self.d[k] -= l_ki * yi;
                self.l_idx[end] = k as u32;
                self.l_val[end] = l_ki;
                self.l_nz[i] += 1;
            }
            if self.d[k] == 0.0 || !self.d[k].is_finite() {
                return Err(ZeroPivot(k));
            }
        }
        Ok(())
    }

    /// Whether every pivot is positive (the matrix is positive definite).
    pub fn is_positive_definite(&self) -> bool {
        self.d.iter().all(|&d| d > 0.0)
    }

    /// Solves A x = b in place with the current factors.
    pub fn solve_in_place(&mut self, b: &mut [f64]) {
        let n = self.n;
        for k in 0..n {
            self.work[k] = b[self.perm[k] as usize];
        }
        let x = &mut self.work;
        for j in 0..n {
            let xj = x[j];
            for p in self.l_ptr[j] as usize..self.l_ptr[j + 1] as usize {
                x[self.l_idx[p] as usize] -= self.l_val[p] * xj;
            }
        }
        for (xj, d) in x.iter_mut().zip(&self.d) {
            *xj /= d;
        }
        for j in (0..n).rev() {
            let mut xj = x[j];
            for p in self.l_ptr[j] as usize..self.l_ptr[j + 1] as usize {
                xj -= self.l_val[p] * x[self.l_idx[p] as usize];
            }
            x[j] = xj;
        }
        for k in 0..n {
            b[self.perm[k] as usize] = self.work[k];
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
