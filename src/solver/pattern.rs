//! Symmetric sparsity patterns in compressed columns (both triangles stored,
//! rows sorted), built once per topology, with slot lookup for assembly.

/// A symmetric sparsity pattern with every diagonal entry present.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SymPattern {
    /// Column starts, length n + 1.
    pub col_ptr: Vec<u32>,
    /// Row indices, sorted within each column.
    pub row_idx: Vec<u32>,
}

impl SymPattern {
    /// The pattern of an n x n matrix with the given off-diagonal couplings
    /// (each pair stored in both triangles) and a full diagonal.
    pub fn from_pairs(n: usize, pairs: impl IntoIterator<Item = (u32, u32)>) -> Self {
        let mut columns: Vec<Vec<u32>> = (0..n as u32).map(|i| vec![i]).collect();
        for (i, j) in pairs {
            if i != j {
                columns[j as usize].push(i);
                columns[i as usize].push(j);
            }
        }
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::new();
        col_ptr.push(0);
        for mut col in columns {
            col.sort_unstable();
            col.dedup();
            row_idx.extend(col);
            col_ptr.push(row_idx.len() as u32);
        }
        Self { col_ptr, row_idx }
    }

    /// Dimension.
    pub fn dim(&self) -> usize {
        self.col_ptr.len() - 1
    }

    /// Index of entry (row, col) in the value array; the entry must be in the pattern.
    pub fn slot(&self, row: u32, col: u32) -> u32 {
        let (start, end) = (
            self.col_ptr[col as usize] as usize,
            self.col_ptr[col as usize + 1] as usize,
        );
        let k = self.row_idx[start..end]
            .binary_search(&row)
            .unwrap_or_else(|_| panic!("entry ({row}, {col}) is not in the pattern"));
        (start + k) as u32
    }
}
