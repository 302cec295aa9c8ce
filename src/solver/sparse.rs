//! The friction operator M as a sparse SPD matrix, factorised with faer's sparse
//! Cholesky. The sparsity pattern and the symbolic factorisation are built once per
//! topology and reused, and the numeric buffers are preallocated, so a step
//! allocates nothing.

use crate::physics::friction::FrictionBlocks;
use crate::physics::mesh::Topology;
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{
    LltRef, SymbolicCholesky, SymmetricOrdering, factorize_symbolic_cholesky,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};

/// Why the friction operator could not be solved.
#[derive(Debug, thiserror::Error)]
pub enum SolveError {
    /// The operator is not positive definite (a degenerate segment, or a
    /// non-finite position upstream).
    #[error("the friction operator is not positive definite (degenerate or non-finite geometry)")]
    NotPositiveDefinite,
    /// faer could not build the symbolic factorisation.
    #[error("symbolic factorisation failed: {0}")]
    Symbolic(String),
}

/// Where a segment's blocks land in the lower triangle's value array: three
/// entries of each node's diagonal block (xx, yx, yy) and four of the coupling block.
#[derive(Clone, Copy, Debug)]
struct SegmentSlots {
    diag_a: [u32; 3],
    diag_b: [u32; 3],
    /// Entries (row, col) = (hi.x, lo.x), (hi.y, lo.x), (hi.x, lo.y), (hi.y, lo.y),
    /// where lo < hi are the segment's node indices.
    off: [u32; 4],
}

/// Sparse Cholesky solver of the friction operator for one topology.
pub struct FrictionSolver {
    dofs: usize,
    col_ptr: Vec<u32>,
    row_idx: Vec<u32>,
    values: Vec<f64>,
    slots: Vec<SegmentSlots>,
    symbolic: SymbolicCholesky<u32>,
    factor: Vec<f64>,
    scratch: MemBuffer,
}

impl FrictionSolver {
    /// Builds the sparsity pattern of M (lower triangle, dof order x0, y0, x1, ...)
    /// and its symbolic factorisation for `topo`.
    pub fn new(topo: &Topology) -> Result<Self, SolveError> {
        let n = topo.node_count;
        let dofs = 2 * n;
        let mut neighbours: Vec<Vec<u32>> = vec![Vec::new(); n];
        for &[a, b] in &topo.segments {
            let (lo, hi) = (a.min(b), a.max(b));
            neighbours[lo as usize].push(hi);
        }
        let mut col_ptr = Vec::with_capacity(dofs + 1);
        let mut row_idx = Vec::new();
        col_ptr.push(0u32);
        for (i, nb) in neighbours.iter_mut().enumerate() {
            nb.sort_unstable();
            nb.dedup();
            for axis in 0..2u32 {
                for row in 2 * i as u32 + axis..2 * i as u32 + 2 {
                    row_idx.push(row);
                }
                for &j in nb.iter() {
                    row_idx.push(2 * j);
                    row_idx.push(2 * j + 1);
                }
                col_ptr.push(row_idx.len() as u32);
            }
        }
        let find = |row: u32, col: u32| -> u32 {
            let (start, end) = (
                col_ptr[col as usize] as usize,
                col_ptr[col as usize + 1] as usize,
            );
            let k = row_idx[start..end]
                .binary_search(&row)
                .expect("entry is in the pattern by construction");
            (start + k) as u32
        };
        let diag = |i: u32| {
            [
                find(2 * i, 2 * i),
                find(2 * i + 1, 2 * i),
                find(2 * i + 1, 2 * i + 1),
            ]
        };
        let slots = topo
            .segments
            .iter()
            .map(|&[a, b]| {
                let (lo, hi) = (a.min(b), a.max(b));
                SegmentSlots {
                    diag_a: diag(a),
                    diag_b: diag(b),
                    off: [
                        find(2 * hi, 2 * lo),
                        find(2 * hi + 1, 2 * lo),
                        find(2 * hi, 2 * lo + 1),
                        find(2 * hi + 1, 2 * lo + 1),
                    ],
                }
            })
            .collect();
        let pattern = SymbolicSparseColMatRef::new_checked(dofs, dofs, &col_ptr, None, &row_idx);
        let symbolic = factorize_symbolic_cholesky(
            pattern,
            Side::Lower,
            SymmetricOrdering::Amd,
            Default::default(),
        )
        .map_err(|e| SolveError::Symbolic(format!("{e:?}")))?;
        let scratch = MemBuffer::new(StackReq::any_of(&[
            symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()),
            symbolic.solve_in_place_scratch::<f64>(1, Par::Seq),
        ]));
        Ok(Self {
            dofs,
            values: vec![0.0; row_idx.len()],
            factor: vec![0.0; symbolic.len_val()],
            col_ptr,
            row_idx,
            slots,
            symbolic,
            scratch,
        })
    }

    /// Number of unknowns (twice the node count).
    pub fn dofs(&self) -> usize {
        self.dofs
    }

    /// Writes the segments' friction blocks into the matrix values.
    pub fn assemble(&mut self, blocks: &[FrictionBlocks]) {
        self.values.iter_mut().for_each(|v| *v = 0.0);
        for (slot, b) in self.slots.iter().zip(blocks) {
            let d = b.diag;
            for idx in [slot.diag_a, slot.diag_b] {
                self.values[idx[0] as usize] += d.x_axis.x;
                self.values[idx[1] as usize] += d.x_axis.y;
                self.values[idx[2] as usize] += d.y_axis.y;
            }
            // The coupling block is symmetric, so its orientation does not matter.
            let o = b.off;
            self.values[slot.off[0] as usize] += o.x_axis.x;
            self.values[slot.off[1] as usize] += o.x_axis.y;
            self.values[slot.off[2] as usize] += o.y_axis.x;
            self.values[slot.off[3] as usize] += o.y_axis.y;
        }
    }

    /// Numerically factorises the assembled matrix.
    pub fn factorize(&mut self) -> Result<(), SolveError> {
        let pattern = SymbolicSparseColMatRef::new_checked(
            self.dofs,
            self.dofs,
            &self.col_ptr,
            None,
            &self.row_idx,
        );
        let matrix = SparseColMatRef::new(pattern, &self.values);
        self.symbolic
            .factorize_numeric_llt::<f64>(
                &mut self.factor,
                matrix,
                Side::Lower,
                LltRegularization::default(),
                Par::Seq,
                MemStack::new(&mut self.scratch),
                Default::default(),
            )
            .map(|_| ())
            .map_err(|_| SolveError::NotPositiveDefinite)
    }

    /// Solves M x = rhs in place with the current factorisation; `rhs` holds
    /// interleaved (x, y) components per node.
    pub fn solve_in_place(&mut self, rhs: &mut [f64]) {
        let llt = LltRef::new(&self.symbolic, &self.factor);
        let rhs = MatMut::from_column_major_slice_mut(rhs, self.dofs, 1);
        llt.solve_in_place_with_conj(Conj::No, rhs, Par::Seq, MemStack::new(&mut self.scratch));
    }
}
