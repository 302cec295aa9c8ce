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
//! The work is split by phase: `symbolic` analyses a pattern once (the
//! elimination schedule, and how each column of L is stored), `numeric`
//! factorises a matrix of that pattern, and `solve` substitutes with the
//! factors. This module holds the [`Ldl`] type, the storage layout the three
//! share, and the look-ups of where each input value goes.

mod numeric;
mod solve;
mod symbolic;
#[cfg(test)]
mod tests;

use super::ordering::Dissection;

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
///
/// A dissected ordering ([`Ldl::dissected`]) factorises and solves its
/// independent parts in parallel when called on a thread pool's worker; the
/// arithmetic is the same on any number of threads.
#[derive(Clone, Debug)]
pub struct Ldl {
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
    /// The columns in ascending order, grouped by how they are stored (no
    /// group crosses a boundary of the dissection), and each group's first
    /// column.
    groups: Vec<Group>,
    group_start: Vec<u32>,
    /// The parts that factorise and solve independently.
    tree: Dissection,
    /// Per sparse column, the end of its entries in rows of its own part
    /// (the part or separator that holds it); per supernode, how many of
    /// its rows below are.
    own_end: Vec<u32>,
    panel_own_rows: Vec<u32>,
    /// Per split part (by index, `crossing_start[i]..crossing_start[i + 1]`),
    /// the entries of its children's columns in its separator's rows.
    crossing_start: Vec<u32>,
    crossings: Vec<Crossing>,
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

/// Entries of L from a split part's children into its separator's rows.
#[derive(Clone, Copy, Debug)]
enum Crossing {
    /// Entries `start..end` (of `l_idx`) of sparse column `col`.
    Column { col: u32, start: u32, end: u32 },
    /// Rows below `from..to` (positions among them) of supernode `sn`.
    Panel { sn: u32, from: u32, to: u32 },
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

/// No index: no parent in the elimination tree, no supernode, or a row of
/// the supernode itself.
const NONE: u32 = u32::MAX;

impl Ldl {
    /// Offset in the panel values of the first supernode from column `col`
    /// on (the end of the panel values if none).
    fn panel_offset(&self, col: usize) -> usize {
        let next = self
            .supernodes
            .partition_point(|s| (s.first as usize) < col);
        self.supernodes
            .get(next)
            .map_or(self.panel_val.len(), |s| s.val_start as usize)
    }

    /// Number of independent parts (the leaves of the dissection; 1 without).
    pub fn parts(&self) -> usize {
        self.tree.leaves()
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
}
