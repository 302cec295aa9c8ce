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
    pub fn from_pairs(n: usize, pairs: impl IntoIterator<Item = (u32, u32)> + Clone) -> Self {
        // Counting sort into columns (every remesh event builds one), then
        // each column sorted and its repeats dropped in place.
        let mut start = vec![1u32; n + 1];
        for (i, j) in pairs.clone() {
            if i != j {
                start[i as usize] += 1;
                start[j as usize] += 1;
            }
        }
        let mut total = 0;
        for s in &mut start {
            (*s, total) = (total, total + *s);
        }
        let mut next = start.clone();
        let mut rows = vec![0u32; total as usize];
        let mut put = |col: u32, row: u32| {
            rows[next[col as usize] as usize] = row;
            next[col as usize] += 1;
        };
        for i in 0..n as u32 {
            put(i, i);
        }
        for (i, j) in pairs {
            if i != j {
                put(j, i);
                put(i, j);
            }
        }
        let mut col_ptr = Vec::with_capacity(n + 1);
        col_ptr.push(0);
        let mut kept = 0;
        for c in 0..n {
            let column = start[c] as usize..start[c + 1] as usize;
            rows[column.clone()].sort_unstable();
            let mut last = None;
            for k in column {
                if last != Some(rows[k]) {
                    last = Some(rows[k]);
                    rows[kept] = rows[k];
                    kept += 1;
                }
            }
            col_ptr.push(kept as u32);
        }
        rows.truncate(kept);
        Self {
            col_ptr,
            row_idx: rows,
        }
    }

    /// The scalar pattern of a block matrix from its block pattern (this one):
    /// vertex v stands for `widths[v]` consecutive unknowns (in vertex order),
    /// each vertex's own block is full, and two vertices' unknowns are coupled
    /// wherever the vertices are. Building the block pattern and expanding it
    /// costs a fraction of building the scalar one from pairs (a 2x2 block
    /// is one pair instead of four, and nothing is sorted again).
    pub fn expand(&self, widths: &[u32]) -> SymPattern {
        assert_eq!(widths.len(), self.dim(), "one width per vertex");
        let first = block_starts(widths);
        let mut col_ptr = Vec::with_capacity(first[widths.len()] as usize + 1);
        col_ptr.push(0u32);
        let mut row_idx = Vec::new();
        for (v, &width) in widths.iter().enumerate() {
            let column = &self.row_idx[self.col_ptr[v] as usize..self.col_ptr[v + 1] as usize];
            for _ in 0..width {
                for &w in column {
                    let w = w as usize;
                    row_idx.extend(first[w]..first[w + 1]);
                }
                col_ptr.push(row_idx.len() as u32);
            }
        }
        SymPattern { col_ptr, row_idx }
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

/// The first unknown of each vertex of a block pattern whose vertex v stands
/// for `widths[v]` consecutive unknowns, and the number of unknowns last.
pub fn block_starts(widths: &[u32]) -> Vec<u32> {
    let mut first = Vec::with_capacity(widths.len() + 1);
    let mut next = 0u32;
    first.push(next);
    for &w in widths {
        next += w;
        first.push(next);
    }
    first
}
