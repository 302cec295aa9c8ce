//! A sparse LDL^T factorisation (the up-looking algorithm of T. A. Davis' LDL)
//! with the symbolic analysis done once per sparsity pattern and every numeric
//! buffer preallocated, so refactorising and solving allocate nothing.
//!
//! It works for symmetric positive definite matrices and for quasi-definite ones
//! (an SPD block bordered by a negative definite block), which the implicit
//! integrator's bordered systems are. For the small, ring-structured matrices of
//! this model it has a far smaller fixed cost per call than a general supernodal
//! code; faer's sparse Cholesky stays the reference the tests compare against.

use super::pattern::SymPattern;

/// Why a numeric factorisation failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("zero pivot at (permuted) row {0}")]
pub struct ZeroPivot(pub usize);

/// Symbolic and numeric LDL^T factors of one sparsity pattern.
///
/// The pattern is the full symmetric matrix in compressed columns (both
/// triangles, sorted rows). Numeric values are passed in the factorisation's
/// own order, one value per symmetric entry ([`Ldl::slot`] says where each
/// goes), so the factorisation reads them sequentially. The symbolic phase
/// records the whole elimination schedule (the row patterns of L and where
/// each entry of L is stored), so the numeric phase is straight loops over
/// precomputed indices.
///
/// Runs of columns with nested structure (supernodes: each column's rows are
/// the next column and that column's rows), which the junctions of large
/// tissues produce, are stored as dense row-major panels: a row of the
/// factorisation or of a solve then updates every row below a supernode once,
/// with a short dense dot product, instead of once per column.
#[derive(Clone, Debug)]
pub struct Ldl {
    n: usize,
    perm: Vec<u32>,
    /// Permuted index of each original index (the inverse of `perm`).
    pinv: Vec<u32>,
    /// Per permuted row k: the columns i <= k of its entries of A, ascending;
    /// the values come in the same order.
    a_start: Vec<u32>,
    a_col: Vec<u32>,
    /// Per row k: the columns i < k of L's row k, in ascending order, grouped
    /// by how they are stored.
    row_start: Vec<u32>,
    row_items: Vec<RowItem>,
    /// The (column, slot in this row) of the chains of sparse columns that
    /// [`RowItem::Run`] items name.
    runs: Vec<(u32, u32)>,
    /// Rows whose pattern is their own entries of A, each the first entry of
    /// its column of L (the interior of chains and rings): they need no
    /// scatter, only a_ki / d_i per entry.
    simple: Vec<bool>,
    /// The columns in ascending order, grouped by how they are stored.
    groups: Vec<Group>,
    /// Sparse columns of L (compressed, rows ascending); unused for panel columns.
    l_ptr: Vec<u32>,
    l_idx: Vec<u32>,
    l_val: Vec<f64>,
    supernodes: Vec<Supernode>,
    /// Rows below each supernode, concatenated.
    panel_rows: Vec<u32>,
    /// Each supernode's w x w diagonal block (row-major, strictly lower part
    /// used) followed by its rows below (row-major, w per row).
    panel_val: Vec<f64>,
    /// Reciprocals of the pivots of D (one division per row, not per entry).
    inv_d: Vec<f64>,
    y: Vec<f64>,
    work: Vec<[f64; 2]>,
    work1: Vec<[f64; 1]>,
}

/// Narrowest run of nested columns stored as a dense panel; narrower runs gain
/// less from the dense loops than the panel bookkeeping costs.
const MIN_PANEL_WIDTH: usize = 3;

/// Widest panel (the dense loops keep one value per column on the stack).
const MAX_PANEL_WIDTH: usize = 32;

/// How a run of columns of L is stored.
#[derive(Clone, Copy, Debug)]
enum Group {
    /// Sparse columns [start, end).
    Columns(u32, u32),
    /// One supernode (index into `supernodes`).
    Panel(u32),
}

/// The columns of L that one row of the factorisation reads, in order.
#[derive(Clone, Copy, Debug)]
enum RowItem {
    /// Sparse column `col`, whose entry in this row is at `slot` of `l_val`.
    Column { col: u32, slot: u32 },
    /// Sparse columns `runs[start..start + len]`, a chain: each column's only
    /// row before this one is the next column, whose own row holds just the
    /// previous column, and this row has no entry of A in the next column. So
    /// nothing else reaches the next column's accumulator, and the chain's
    /// value passes from column to column in a register, one multiplication
    /// per column (the shortest dependency the recurrence allows).
    Run { start: u32, len: u32 },
    /// The columns of supernode `sn` before this row; `below` is this row's
    /// position among the rows below the supernode, or [`NONE`] for a row of
    /// the supernode itself.
    Panel { sn: u32, below: u32 },
}

/// A run of `width` columns from `first` whose rows below are shared.
#[derive(Clone, Copy, Debug)]
struct Supernode {
    first: u32,
    width: u32,
    /// Start of its rows below in `panel_rows`, and how many.
    rows_start: u32,
    rows: u32,
    /// Start of its values in `panel_val`.
    val_start: u32,
}

impl Supernode {
    fn columns(&self) -> std::ops::Range<usize> {
        self.first as usize..(self.first + self.width) as usize
    }
    fn w(&self) -> usize {
        self.width as usize
    }
    /// Offset in `panel_val` of row `r` below the supernode.
    fn below_row(&self, r: usize) -> usize {
        self.val_start as usize + (self.w() + r) * self.w()
    }
}

const NONE: u32 = u32::MAX;

impl Ldl {
    /// Symbolic analysis of the pattern under the fill-reducing permutation
    /// `perm` (new index -> old index).
    pub fn new(pattern: &SymPattern, perm: Vec<u32>) -> Self {
        let (col_ptr, row_idx) = (&pattern.col_ptr, &pattern.row_idx);
        let n = pattern.dim();
        let mut pinv = vec![0u32; n];
        for (k, &p) in perm.iter().enumerate() {
            pinv[p as usize] = k as u32;
        }
        // Entries of A feeding each permuted row, and the elimination tree.
        let mut a_start = vec![0u32];
        let mut a_col = Vec::new();
        let mut parent = vec![NONE; n];
        let mut l_nz = vec![0u32; n];
        let mut flag = vec![NONE; n];
        for k in 0..n {
            flag[k] = k as u32;
            let kk = perm[k] as usize;
            for p in col_ptr[kk] as usize..col_ptr[kk + 1] as usize {
                let mut i = pinv[row_idx[p] as usize] as usize;
                if i <= k {
                    a_col.push(i as u32);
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
            let row = a_start[k] as usize..;
            a_col[row].sort_unstable();
            a_start.push(a_col.len() as u32);
        }
        let mut l_ptr = vec![0u32; n + 1];
        for k in 0..n {
            l_ptr[k + 1] = l_ptr[k] + l_nz[k];
        }
        // Row patterns (the reach of each row's entries in the elimination
        // tree) with the slot of every entry in the columns of L.
        let mut rows: Vec<Vec<(u32, u32)>> = vec![Vec::new(); n];
        let mut l_idx = vec![0u32; l_ptr[n] as usize];
        let mut filled = vec![0u32; n];
        flag.iter_mut().for_each(|f| *f = NONE);
        for k in 0..n {
            flag[k] = k as u32;
            for &i in &a_col[a_start[k] as usize..a_start[k + 1] as usize] {
                let mut i = i as usize;
                while flag[i] != k as u32 {
                    flag[i] = k as u32;
                    let slot = l_ptr[i] + filled[i];
                    filled[i] += 1;
                    l_idx[slot as usize] = k as u32;
                    rows[k].push((i as u32, slot));
                    i = parent[i] as usize;
                }
            }
            // Ascending columns are a topological order of the row's subtree.
            rows[k].sort_unstable();
        }
        let (groups, supernodes, panel_rows, supernode_of) =
            find_supernodes(&parent, &l_ptr, &l_idx);
        let (row_start, row_items, runs) = row_items(
            &rows,
            (&a_start, &a_col),
            &l_ptr,
            &l_idx,
            &supernodes,
            &panel_rows,
            &supernode_of,
        );
        let simple = (0..n)
            .map(|k| {
                let items = &row_items[row_start[k] as usize..row_start[k + 1] as usize];
                items.len() + 1 == (a_start[k + 1] - a_start[k]) as usize
                    && items.iter().all(|item| {
                        matches!(*item, RowItem::Column { col, slot } if slot == l_ptr[col as usize])
                    })
            })
            .collect();
        let panel_len = supernodes
            .last()
            .map_or(0, |s| s.below_row(s.rows as usize));
        let nnz = l_idx.len();
        Self {
            n,
            perm,
            pinv,
            a_start,
            a_col,
            row_start,
            row_items,
            runs,
            simple,
            groups,
            l_ptr,
            l_idx,
            l_val: vec![0.0; nnz],
            supernodes,
            panel_rows,
            panel_val: vec![0.0; panel_len],
            inv_d: vec![0.0; n],
            y: vec![0.0; n],
            work: vec![[0.0; 2]; n],
            work1: vec![[0.0; 1]; n],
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

    /// Non-zeros of L (fill included), for diagnostics and benchmarks.
    pub fn factor_nnz(&self) -> usize {
        self.l_idx.len()
    }

    /// Length of the value array [`Ldl::factorize`] takes: one value per
    /// symmetric entry of the pattern.
    pub fn input_len(&self) -> usize {
        self.a_col.len()
    }

    /// Where the value of entry (row, col) of the pattern goes in the input
    /// of [`Ldl::factorize`], or None for the mirrored orientation of an
    /// off-diagonal entry, whose value the other orientation already gives
    /// (for callers that write both triangles). The entry must be in the pattern.
    pub fn oriented_slot(&self, row: u32, col: u32) -> Option<u32> {
        // Permuted row k holds its entries (i, k) with i <= k, columns ascending.
        let (i, k) = (self.pinv[row as usize], self.pinv[col as usize] as usize);
        if i > k as u32 {
            return None;
        }
        let start = self.a_start[k] as usize;
        let at = self.a_col[start..self.a_start[k + 1] as usize]
            .binary_search(&i)
            .unwrap_or_else(|_| panic!("entry ({row}, {col}) is not in the pattern"));
        Some((start + at) as u32)
    }

    /// Where the value of the symmetric entry {row, col} goes in the input of
    /// [`Ldl::factorize`] (for callers that write each entry once).
    pub fn slot(&self, row: u32, col: u32) -> u32 {
        self.oriented_slot(row, col)
            .or_else(|| self.oriented_slot(col, row))
            .expect("one orientation of an entry is stored")
    }

    /// Numeric factorisation of the matrix whose values are `values`, one per
    /// symmetric entry at the slots [`Ldl::slot`] gives.
    pub fn factorize(&mut self, values: &[f64]) -> Result<(), ZeroPivot> {
        let y = &mut self.y;
        for k in 0..self.n {
            let entries = self.a_start[k] as usize..self.a_start[k + 1] as usize;
            if self.simple[k] {
                // The diagonal is the last (largest) column of the row's entries.
                let (&a_kk, off) = values[entries.clone()].split_last().expect("diagonal");
                let mut d = a_kk;
                for (&i, &a_ki) in self.a_col[entries].iter().zip(off) {
                    let l_ki = a_ki * self.inv_d[i as usize];
                    d -= l_ki * a_ki;
                    self.l_val[self.l_ptr[i as usize] as usize] = l_ki;
                }
                self.inv_d[k] = reciprocal_pivot(d, k)?;
                continue;
            }
            for (&i, &v) in self.a_col[entries.clone()].iter().zip(&values[entries]) {
                y[i as usize] += v;
            }
            let mut d = y[k];
            y[k] = 0.0;
            for item in &self.row_items[self.row_start[k] as usize..self.row_start[k + 1] as usize]
            {
                match *item {
                    RowItem::Column { col, slot } => {
                        let i = col as usize;
                        let yi = y[i];
                        y[i] = 0.0;
                        let column = self.l_ptr[i] as usize..slot as usize;
                        scatter(y, &self.l_idx[column.clone()], &self.l_val[column], yi);
                        let l_ki = yi * self.inv_d[i];
                        d -= l_ki * yi;
                        self.l_val[slot as usize] = l_ki;
                    }
                    RowItem::Run { start, len } => {
                        let run = &self.runs[start as usize..(start + len) as usize];
                        let mut yc = std::mem::take(&mut y[run[0].0 as usize]);
                        for (j, &(col, slot)) in run.iter().enumerate() {
                            let c = col as usize;
                            let l_kc = yc * self.inv_d[c];
                            d -= l_kc * yc;
                            self.l_val[slot as usize] = l_kc;
                            match run.get(j + 1) {
                                // y[next] is zero: no entry of A and no other
                                // column reaches it (see `RowItem::Run`).
                                Some(_) => yc *= -self.l_val[self.l_ptr[c] as usize],
                                None => {
                                    let column = self.l_ptr[c] as usize..slot as usize;
                                    let (rows, ls) =
                                        (&self.l_idx[column.clone()], &self.l_val[column]);
                                    scatter(y, rows, ls, yc);
                                }
                            }
                        }
                    }
                    RowItem::Panel { sn, below } => {
                        let s = self.supernodes[sn as usize];
                        let (f, w) = (s.first as usize, s.w());
                        // Columns of the supernode in this row: all of them
                        // for a row below it, those before the row inside it.
                        let (cols, out) = if below == NONE {
                            (k - f, s.val_start as usize + (k - f) * w)
                        } else {
                            (w, s.below_row(below as usize))
                        };
                        let mut yv = [0.0; MAX_PANEL_WIDTH];
                        let diag = &self.panel_val[s.val_start as usize..][..w * w];
                        solve_unit_lower(&mut y[f..f + cols], diag, w, &mut yv[..cols]);
                        if below != NONE {
                            let rows = &self.panel_rows[s.rows_start as usize..][..below as usize];
                            let block = &self.panel_val[s.below_row(0)..][..rows.len() * w];
                            subtract_products(y, rows, block, &yv[..w]);
                        }
                        let outputs = self.panel_val[out..][..cols].iter_mut();
                        for ((l_kc, &yc), inv_d) in outputs.zip(&yv).zip(&self.inv_d[f..]) {
                            *l_kc = yc * inv_d;
                            d -= *l_kc * yc;
                        }
                    }
                }
            }
            self.inv_d[k] = reciprocal_pivot(d, k)?;
        }
        Ok(())
    }

    /// [`Ldl::factorize`] of a matrix that must be positive definite (a
    /// friction operator): fails unless every pivot is positive.
    pub fn factorize_positive_definite(&mut self, values: &[f64]) -> Result<(), ZeroPivot> {
        self.factorize(values)?;
        if self.is_positive_definite() {
            Ok(())
        } else {
            Err(ZeroPivot(usize::MAX))
        }
    }

    /// Whether every pivot is positive (the matrix is positive definite).
    pub fn is_positive_definite(&self) -> bool {
        self.inv_d.iter().all(|&d| d > 0.0)
    }

    /// Solves A x = b for two right-hand sides at once (one pass over the
    /// factors): `b[i]` and `x[i]` hold entry i of both.
    pub fn solve2(&mut self, b: &[[f64; 2]], x: &mut [[f64; 2]]) {
        let mut work = std::mem::take(&mut self.work);
        for (w, &p) in work.iter_mut().zip(&self.perm) {
            *w = b[p as usize];
        }
        self.substitute(&mut work);
        for (w, &p) in work.iter().zip(&self.perm) {
            x[p as usize] = *w;
        }
        self.work = work;
    }

    /// Solves A x = b in place with the current factors.
    pub fn solve_in_place(&mut self, b: &mut [f64]) {
        let mut x = std::mem::take(&mut self.work1);
        for (xk, &p) in x.iter_mut().zip(&self.perm) {
            *xk = [b[p as usize]];
        }
        self.substitute(&mut x);
        for (xk, &p) in x.iter().zip(&self.perm) {
            b[p as usize] = xk[0];
        }
        self.work1 = x;
    }

    /// Forward substitution with L, scaling by D^-1 and back substitution with
    /// L^T, on `N` right-hand sides in the permuted order.
    fn substitute<const N: usize>(&self, x: &mut [[f64; N]]) {
        for group in &self.groups {
            match *group {
                Group::Columns(start, end) => {
                    for j in start as usize..end as usize {
                        let xj = x[j];
                        let column = self.l_ptr[j] as usize..self.l_ptr[j + 1] as usize;
                        for (&i, &l) in self.l_idx[column.clone()].iter().zip(&self.l_val[column]) {
                            let xi = &mut x[i as usize];
                            for q in 0..N {
                                xi[q] -= l * xj[q];
                            }
                        }
                    }
                }
                Group::Panel(sn) => {
                    let s = &self.supernodes[sn as usize];
                    let (f, w) = (s.first as usize, s.w());
                    let diag = &self.panel_val[s.val_start as usize..][..w * w];
                    for c in 0..w {
                        let xc = x[f + c];
                        for r in c + 1..w {
                            let l = diag[r * w + c];
                            for q in 0..N {
                                x[f + r][q] -= l * xc[q];
                            }
                        }
                    }
                    let (head, tail) = x.split_at_mut(f + w);
                    let xs = &head[f..];
                    let rows = &self.panel_rows[s.rows_start as usize..][..s.rows as usize];
                    for (r, &row) in rows.iter().enumerate() {
                        let lr = &self.panel_val[s.below_row(r)..][..w];
                        let mut acc = [0.0; N];
                        for (l, xc) in lr.iter().zip(xs) {
                            for q in 0..N {
                                acc[q] += l * xc[q];
                            }
                        }
                        let xr = &mut tail[row as usize - f - w];
                        for q in 0..N {
                            xr[q] -= acc[q];
                        }
                    }
                }
            }
        }
        for (xj, inv_d) in x.iter_mut().zip(&self.inv_d) {
            for v in xj.iter_mut() {
                *v *= inv_d;
            }
        }
        for group in self.groups.iter().rev() {
            match *group {
                Group::Columns(start, end) => {
                    for j in (start as usize..end as usize).rev() {
                        let mut xj = x[j];
                        let column = self.l_ptr[j] as usize..self.l_ptr[j + 1] as usize;
                        for (&i, &l) in self.l_idx[column.clone()].iter().zip(&self.l_val[column]) {
                            let xi = x[i as usize];
                            for q in 0..N {
                                xj[q] -= l * xi[q];
                            }
                        }
                        x[j] = xj;
                    }
                }
                Group::Panel(sn) => {
                    let s = &self.supernodes[sn as usize];
                    let (f, w) = (s.first as usize, s.w());
                    let mut acc = [[0.0; N]; MAX_PANEL_WIDTH];
                    let rows = &self.panel_rows[s.rows_start as usize..][..s.rows as usize];
                    for (r, &row) in rows.iter().enumerate() {
                        let lr = &self.panel_val[s.below_row(r)..][..w];
                        let xr = x[row as usize];
                        for (a, l) in acc.iter_mut().zip(lr) {
                            for q in 0..N {
                                a[q] += l * xr[q];
                            }
                        }
                    }
                    let diag = &self.panel_val[s.val_start as usize..][..w * w];
                    for c in (0..w).rev() {
                        let mut xc = x[f + c];
                        for q in 0..N {
                            xc[q] -= acc[c][q];
                        }
                        for r in c + 1..w {
                            let l = diag[r * w + c];
                            for q in 0..N {
                                xc[q] -= l * x[f + r][q];
                            }
                        }
                        x[f + c] = xc;
                    }
                }
            }
        }
    }
}

/// 1 / d for the pivot d of row k, which must be non-zero and finite.
#[inline]
fn reciprocal_pivot(d: f64, k: usize) -> Result<f64, ZeroPivot> {
    if d == 0.0 || !d.is_finite() {
        return Err(ZeroPivot(k));
    }
    Ok(1.0 / d)
}

/// y[r] -= l yi for the rows and values of part of a column of L.
#[inline]
fn scatter(y: &mut [f64], rows: &[u32], values: &[f64], yi: f64) {
    for (&r, &l) in rows.iter().zip(values) {
        y[r as usize] -= l * yi;
    }
}

/// yv = L^-1 y for the leading `yv.len()` rows of a supernode's unit lower
/// triangular diagonal block (row-major, `w` wide), taking y (left zero).
/// A whole block of a common narrow width gets loops of fixed length.
#[inline]
fn solve_unit_lower(y: &mut [f64], diag: &[f64], w: usize, yv: &mut [f64]) {
    fn fixed<const W: usize>(y: &mut [f64], diag: &[f64], yv: &mut [f64]) {
        let rows = diag.as_chunks::<W>().0;
        let (y, yv): (&mut [f64; W], &mut [f64; W]) =
            (y.try_into().expect("width"), yv.try_into().expect("width"));
        for c in 0..W {
            let mut sum = 0.0;
            for j in 0..c {
                sum += rows[c][j] * yv[j];
            }
            yv[c] = y[c] - sum;
        }
        *y = [0.0; W];
    }
    match (yv.len() == w).then_some(w) {
        Some(3) => fixed::<3>(y, diag, yv),
        Some(4) => fixed::<4>(y, diag, yv),
        Some(5) => fixed::<5>(y, diag, yv),
        Some(6) => fixed::<6>(y, diag, yv),
        Some(7) => fixed::<7>(y, diag, yv),
        Some(8) => fixed::<8>(y, diag, yv),
        _ => {
            for c in 0..yv.len() {
                yv[c] = y[c] - dot(&diag[c * w..][..c], &yv[..c]);
                y[c] = 0.0;
            }
        }
    }
}

/// y[rows[r]] -= block row r . yv for the row-major rows of `block` (as wide
/// as `yv`): a row of the factorisation updating the rows below a supernode.
/// Common narrow widths get loops of fixed length, which the compiler unrolls.
#[inline]
fn subtract_products(y: &mut [f64], rows: &[u32], block: &[f64], yv: &[f64]) {
    fn fixed<const W: usize>(y: &mut [f64], rows: &[u32], block: &[f64], yv: &[f64]) {
        let yv: &[f64; W] = yv.try_into().expect("panel width");
        for (lr, &row) in block.as_chunks::<W>().0.iter().zip(rows) {
            let mut sum = 0.0;
            for c in 0..W {
                sum += lr[c] * yv[c];
            }
            y[row as usize] -= sum;
        }
    }
    match yv.len() {
        3 => fixed::<3>(y, rows, block, yv),
        4 => fixed::<4>(y, rows, block, yv),
        5 => fixed::<5>(y, rows, block, yv),
        6 => fixed::<6>(y, rows, block, yv),
        7 => fixed::<7>(y, rows, block, yv),
        8 => fixed::<8>(y, rows, block, yv),
        w => {
            for (lr, &row) in block.chunks_exact(w).zip(rows) {
                y[row as usize] -= dot(lr, yv);
            }
        }
    }
}

/// Dot product of two short slices, with four independent partial sums: a
/// single running sum would wait on each addition's latency.
#[inline]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let b = &b[..a.len()];
    let (a4, a_rest) = a.as_chunks::<4>();
    let (b4, b_rest) = b.as_chunks::<4>();
    let mut acc = [0.0; 4];
    for (p, q) in a4.iter().zip(b4) {
        for i in 0..4 {
            acc[i] += p[i] * q[i];
        }
    }
    let mut sum = (acc[0] + acc[2]) + (acc[1] + acc[3]);
    for (p, q) in a_rest.iter().zip(b_rest) {
        sum += p * q;
    }
    sum
}

/// The items of every row of the factorisation (see [`RowItem`]) from the row
/// patterns `rows` ((column, slot) pairs, ascending): sparse columns, chains of
/// them followed as runs, and one item per supernode. Returns the row starts,
/// the items and the runs' (column, slot) pairs.
fn row_items(
    rows: &[Vec<(u32, u32)>],
    (a_start, a_col): (&[u32], &[u32]),
    l_ptr: &[u32],
    l_idx: &[u32],
    supernodes: &[Supernode],
    panel_rows: &[u32],
    supernode_of: &[u32],
) -> (Vec<u32>, Vec<RowItem>, Vec<(u32, u32)>) {
    // The row whose run last took each column.
    let mut taken = vec![NONE; rows.len()];
    let mut row_start = vec![0u32];
    let mut row_items = Vec::new();
    let mut runs = Vec::new();
    let chain = Chain {
        rows,
        l_ptr,
        l_idx,
        supernode_of,
    };
    for (k, row) in rows.iter().enumerate() {
        let mut last_sn = NONE;
        for &(i, slot) in row {
            match supernode_of[i as usize] {
                NONE if taken[i as usize] == k as u32 => {}
                NONE => {
                    let entries = &a_col[a_start[k] as usize..a_start[k + 1] as usize];
                    let first = (i, slot);
                    row_items.push(chain.follow(k, row, entries, first, &mut taken, &mut runs));
                }
                sn if sn == last_sn => {}
                sn => {
                    last_sn = sn;
                    let s = &supernodes[sn as usize];
                    let below = if s.columns().contains(&k) {
                        NONE
                    } else {
                        let r = &panel_rows[s.rows_start as usize..][..s.rows as usize];
                        r.binary_search(&(k as u32))
                            .expect("a row reached from a supernode is below it")
                            as u32
                    };
                    row_items.push(RowItem::Panel { sn, below });
                }
            }
        }
        row_start.push(row_items.len() as u32);
    }
    (row_start, row_items, runs)
}

/// What following a chain of sparse columns in a row needs to read.
struct Chain<'a> {
    rows: &'a [Vec<(u32, u32)>],
    l_ptr: &'a [u32],
    l_idx: &'a [u32],
    supernode_of: &'a [u32],
}

impl Chain<'_> {
    /// The item for sparse column `first` (with its slot) of row `k`: a
    /// [`RowItem::Run`] when the column's only row before k is a sparse column
    /// whose own row holds just this column and which is not among row k's
    /// `entries` of A, and so on, else a [`RowItem::Column`]. Marks the columns
    /// it takes in `taken`.
    fn follow(
        &self,
        k: usize,
        row: &[(u32, u32)],
        entries: &[u32],
        first: (u32, u32),
        taken: &mut [u32],
        runs: &mut Vec<(u32, u32)>,
    ) -> RowItem {
        let start = runs.len();
        let (mut col, mut slot) = first;
        runs.push(first);
        while slot == self.l_ptr[col as usize] + 1 {
            let next = self.l_idx[self.l_ptr[col as usize] as usize];
            let next_row = &self.rows[next as usize];
            if self.supernode_of[next as usize] != NONE
                || next_row.len() != 1
                || next_row[0].0 != col
                || entries.binary_search(&next).is_ok()
            {
                break;
            }
            (col, slot) = row[row.partition_point(|&(c, _)| c < next)];
            taken[col as usize] = k as u32;
            runs.push((col, slot));
        }
        if runs.len() - start == 1 {
            runs.pop();
            return RowItem::Column {
                col: first.0,
                slot: first.1,
            };
        }
        RowItem::Run {
            start: start as u32,
            len: (runs.len() - start) as u32,
        }
    }
}

/// Splits the columns of L into runs stored as dense panels (supernodes of at
/// least [`MIN_PANEL_WIDTH`] columns, each column's rows being the next column
/// and that column's rows) and runs of sparse columns. Returns the groups in
/// column order, the supernodes, their rows below (concatenated) and the
/// supernode of each column ([`NONE`] for a sparse one).
fn find_supernodes(
    parent: &[u32],
    l_ptr: &[u32],
    l_idx: &[u32],
) -> (Vec<Group>, Vec<Supernode>, Vec<u32>, Vec<u32>) {
    let n = parent.len();
    let count = |c: usize| l_ptr[c + 1] - l_ptr[c];
    let mut groups = Vec::new();
    let mut supernodes: Vec<Supernode> = Vec::new();
    let mut panel_rows = Vec::new();
    let mut supernode_of = vec![NONE; n];
    let mut sparse_start = 0;
    let mut val_start = 0;
    let mut f = 0;
    while f < n {
        let mut end = f + 1;
        while end < n
            && end - f < MAX_PANEL_WIDTH
            && parent[end - 1] == end as u32
            && count(end - 1) == count(end) + 1
        {
            end += 1;
        }
        if end - f < MIN_PANEL_WIDTH {
            f = end;
            continue;
        }
        if sparse_start < f {
            groups.push(Group::Columns(sparse_start as u32, f as u32));
        }
        let below = &l_idx[l_ptr[end - 1] as usize..l_ptr[end] as usize];
        let s = Supernode {
            first: f as u32,
            width: (end - f) as u32,
            rows_start: panel_rows.len() as u32,
            rows: below.len() as u32,
            val_start,
        };
        panel_rows.extend_from_slice(below);
        val_start = s.below_row(below.len()) as u32;
        groups.push(Group::Panel(supernodes.len() as u32));
        supernode_of[f..end].fill(supernodes.len() as u32);
        supernodes.push(s);
        sparse_start = end;
        f = end;
    }
    if sparse_start < n {
        groups.push(Group::Columns(sparse_start as u32, n as u32));
    }
    (groups, supernodes, panel_rows, supernode_of)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::ordering::{amd_order, chain_first_order};

    /// Factors of a dense symmetric matrix (given row-major) under the
    /// ordering `order` computes from its pattern, with each value written at
    /// the slot the factorisation gives it.
    fn factor_dense(a: &[Vec<f64>], order: fn(&[u32], &[u32]) -> Vec<u32>) -> Ldl {
        let n = a.len();
        let nonzeros = || {
            (0..n)
                .flat_map(move |i| (0..n).map(move |j| (i, j)))
                .filter(|&(i, j)| a[i][j] != 0.0)
        };
        let pattern = SymPattern::from_pairs(n, nonzeros().map(|(i, j)| (i as u32, j as u32)));
        let perm = order(&pattern.col_ptr, &pattern.row_idx);
        let mut ldl = Ldl::new(&pattern, perm);
        let mut values = vec![0.0; ldl.input_len()];
        for (i, j) in nonzeros() {
            if let Some(q) = ldl.oriented_slot(i as u32, j as u32) {
                values[q as usize] += a[i][j];
            }
        }
        ldl.factorize(&values).unwrap();
        ldl
    }

    /// A x for a dense row-major A.
    fn multiply(a: &[Vec<f64>], x: &[f64]) -> Vec<f64> {
        a.iter()
            .map(|row| row.iter().zip(x).map(|(p, q)| p * q).sum())
            .collect()
    }

    /// Solves A x = A x_true with `ldl` (one right-hand side) and checks x
    /// against x_true entry by entry within `tol`.
    fn assert_solves(ldl: &mut Ldl, a: &[Vec<f64>], x_true: &[f64], tol: f64) {
        let mut x = multiply(a, x_true);
        ldl.solve_in_place(&mut x);
        for (got, want) in x.iter().zip(x_true) {
            assert!((got - want).abs() < tol, "{got} vs {want}");
        }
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
        let mut ldl = factor_dense(&a, amd_order);
        assert!(!ldl.is_positive_definite());
        let x_true: Vec<f64> = (0..=n).map(|i| (i as f64).sin() + 0.5).collect();
        assert_solves(&mut ldl, &a, &x_true, 1e-12);
    }

    #[test]
    fn chains_between_junctions_solve_exactly() {
        // Two junction nodes joined by three chains of 9 nodes (two cells
        // sharing a boundary): the chain rows take the simple path and the
        // junction rows read the chains as runs.
        let (junctions, chain_len) = (2, 9);
        let n = junctions + 3 * chain_len;
        let mut a = vec![vec![0.0; n]; n];
        let mut couple = |i: usize, j: usize, w: f64| {
            a[i][j] += w / 6.0;
            a[j][i] += w / 6.0;
            a[i][i] += w / 3.0;
            a[j][j] += w / 3.0;
        };
        for c in 0..3 {
            let node = |k: usize| junctions + c * chain_len + k;
            couple(0, node(0), 1.0 + 0.1 * c as f64);
            for k in 1..chain_len {
                couple(node(k - 1), node(k), 0.7 + 0.05 * (k + c) as f64);
            }
            couple(node(chain_len - 1), 1, 0.9);
        }
        let mut ldl = factor_dense(&a, chain_first_order);
        assert!(ldl.simple.iter().filter(|&&s| s).count() >= 3 * (chain_len - 2));
        assert!(
            ldl.row_items
                .iter()
                .any(|i| matches!(i, RowItem::Run { len, .. } if *len > 2))
        );
        let x_true: Vec<f64> = (0..n).map(|i| (0.61 * i as f64).sin() - 0.3).collect();
        assert_solves(&mut ldl, &a, &x_true, 1e-12);
    }

    #[test]
    fn panels_of_a_grid_with_a_dense_border_solve_exactly() {
        // A 12 x 12 grid graph (the fill of a 2D mesh makes wide supernodes)
        // with uneven weights, bordered by a negative unknown coupled to one
        // row of the grid (the implicit area term's structure).
        let side = 12;
        let n = side * side;
        let mut a = vec![vec![0.0; n + 1]; n + 1];
        for i in 0..n {
            let (r, c) = (i / side, i % side);
            for j in [
                (c + 1 < side).then_some(i + 1),
                (r + 1 < side).then_some(i + side),
            ]
            .into_iter()
            .flatten()
            {
                let w = 0.5 + 0.4 * ((i * 7 + j * 3) as f64).sin();
                a[i][j] = -w;
                a[j][i] = -w;
                a[i][i] += w;
                a[j][j] += w;
            }
            a[i][i] += 0.05 + 0.01 * (i % 5) as f64;
            if i < side {
                a[i][n] = 0.2 + 0.03 * i as f64;
                a[n][i] = a[i][n];
            }
        }
        a[n][n] = -0.7;
        let mut ldl = factor_dense(&a, amd_order);
        let widest = ldl.supernodes.iter().map(|s| s.width).max().unwrap_or(0);
        assert!(
            widest >= 6,
            "the grid's separators should form panels, widest {widest}"
        );
        let x_true: Vec<f64> = (0..=n).map(|i| (0.37 * i as f64).cos() + 0.2).collect();
        assert_solves(&mut ldl, &a, &x_true, 1e-10);
        let rhs: Vec<[f64; 2]> = multiply(&a, &x_true)
            .iter()
            .map(|&v| [v, -2.0 * v])
            .collect();
        let mut two = vec![[0.0; 2]; rhs.len()];
        ldl.solve2(&rhs, &mut two);
        for (pair, want) in two.iter().zip(&x_true) {
            assert!((pair[0] - want).abs() < 1e-10 && (pair[1] + 2.0 * want).abs() < 1e-10);
        }
    }
}
