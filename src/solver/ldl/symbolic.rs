//! The symbolic phase of [`Ldl`], run once per sparsity pattern and
//! ordering: the elimination tree, the row pattern of every row of L with the
//! slot of each entry, the runs of nested columns stored as dense panels
//! (supernodes), and the chains of sparse columns a row follows as runs. It
//! records the whole elimination schedule, so that the numeric phase is
//! straight loops over precomputed indices, and sizes every numeric buffer,
//! so that refactorising and solving allocate nothing.

use super::{Crossing, Group, Ldl, MAX_PANEL_WIDTH, NONE, RowItem, Supernode};
use crate::solver::ordering::{Dissected, Dissection};
use crate::solver::pattern::SymPattern;

/// Narrowest run of nested columns stored as a dense panel; narrower runs gain
/// less from the dense loops than the panel bookkeeping costs.
const MIN_PANEL_WIDTH: usize = 3;

impl Ldl {
    /// Symbolic analysis of the pattern under the fill-reducing permutation
    /// `perm` (new index -> old index).
    pub fn new(pattern: &SymPattern, perm: Vec<u32>) -> Self {
        let tree = Dissection::whole(pattern.dim());
        Self::dissected(pattern, Dissected { perm, tree })
    }

    /// Symbolic analysis of the pattern under an ordering laid out in
    /// independent parts ([`amd_parts_order`](crate::solver::ordering::amd_parts_order)),
    /// which then factorise and solve in parallel.
    pub fn dissected(pattern: &SymPattern, ordering: Dissected) -> Self {
        let Dissected { perm, tree } = ordering;
        let (col_ptr, row_idx) = (&pattern.col_ptr, &pattern.row_idx);
        let n = pattern.dim();
        let mut pinv = vec![0u32; n];
        for (k, &p) in perm.iter().enumerate() {
            pinv[p as usize] = k as u32;
        }
        // Entries of A feeding each permuted row, the elimination tree, and
        // the columns of each row of L (the reach of the row's entries in the
        // tree, in the order the walk finds them).
        let mut a_start = vec![0u32];
        let mut a_col = Vec::new();
        let mut parent = vec![NONE; n];
        let mut l_nz = vec![0u32; n];
        let mut row_ptr = vec![0u32];
        let mut row_cols = Vec::with_capacity(4 * row_idx.len());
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
                    row_cols.push(i as u32);
                    flag[i] = k as u32;
                    i = parent[i] as usize;
                }
            }
            let row = a_start[k] as usize..;
            a_col[row].sort_unstable();
            a_start.push(a_col.len() as u32);
            row_ptr.push(row_cols.len() as u32);
        }
        let mut l_ptr = vec![0u32; n + 1];
        for k in 0..n {
            l_ptr[k + 1] = l_ptr[k] + l_nz[k];
        }
        // The rows of each column of L, ascending as the rows are visited in
        // order; then each row's (column, slot) pairs by transposing those,
        // columns ascending for the same reason.
        let mut l_idx = vec![0u32; l_ptr[n] as usize];
        let mut filled = vec![0u32; n];
        for k in 0..n {
            for &i in &row_cols[row_ptr[k] as usize..row_ptr[k + 1] as usize] {
                let i = i as usize;
                l_idx[(l_ptr[i] + filled[i]) as usize] = k as u32;
                filled[i] += 1;
            }
        }
        drop(row_cols);
        let mut entries = vec![(0u32, 0u32); row_ptr[n] as usize];
        let mut next = row_ptr[..n].to_vec();
        for i in 0..n {
            for slot in l_ptr[i]..l_ptr[i + 1] {
                let k = l_idx[slot as usize] as usize;
                entries[next[k] as usize] = (i as u32, slot);
                next[k] += 1;
            }
        }
        let rows = RowPatterns {
            start: row_ptr,
            entries,
        };
        let (groups, supernodes, panel_rows, supernode_of) =
            find_supernodes(&parent, &l_ptr, &l_idx, &tree.boundaries());
        let group_start: Vec<u32> = groups
            .iter()
            .map(|g| match *g {
                Group::Columns(start, _) => start,
                Group::Panel(sn) => supernodes[sn as usize].first,
            })
            .collect();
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
        let plan = SolvePlan::of(
            &tree,
            (&groups, &group_start),
            &supernodes,
            &panel_rows,
            (&l_ptr, &l_idx),
        );
        Self {
            perm,
            pinv,
            a_start,
            a_col,
            row_start,
            row_items,
            runs,
            simple,
            groups,
            group_start,
            tree,
            own_end: plan.own_end,
            panel_own_rows: plan.panel_own_rows,
            crossing_start: plan.crossing_start,
            crossings: plan.crossings,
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
}

/// The pattern of every row of L below the diagonal: (column, slot of the
/// entry in its column) pairs, columns ascending, rows one after another.
struct RowPatterns {
    start: Vec<u32>,
    entries: Vec<(u32, u32)>,
}

impl RowPatterns {
    fn len(&self) -> usize {
        self.start.len() - 1
    }

    fn row(&self, k: usize) -> &[(u32, u32)] {
        &self.entries[self.start[k] as usize..self.start[k + 1] as usize]
    }
}

/// The items of every row of the factorisation (see [`RowItem`]) from the row
/// patterns `rows` ((column, slot) pairs, ascending): sparse columns, chains of
/// them followed as runs, and one item per supernode. Returns the row starts,
/// the items and the runs' (column, slot) pairs.
fn row_items(
    rows: &RowPatterns,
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
    for k in 0..rows.len() {
        let row = rows.row(k);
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
    rows: &'a RowPatterns,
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
            let next_row = self.rows.row(next as usize);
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
/// and that column's rows) and runs of sparse columns, none crossing one of
/// the `boundaries` (ascending columns). Returns the groups in column order,
/// the supernodes, their rows below (concatenated) and the supernode of each
/// column ([`NONE`] for a sparse one).
fn find_supernodes(
    parent: &[u32],
    l_ptr: &[u32],
    l_idx: &[u32],
    boundaries: &[u32],
) -> (Vec<Group>, Vec<Supernode>, Vec<u32>, Vec<u32>) {
    let n = parent.len();
    let mut is_boundary = vec![false; n + 1];
    for &b in boundaries {
        is_boundary[b as usize] = true;
    }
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
            && !is_boundary[end]
            && end - f < MAX_PANEL_WIDTH
            && parent[end - 1] == end as u32
            && count(end - 1) == count(end) + 1
        {
            end += 1;
        }
        if end - f < MIN_PANEL_WIDTH {
            // A run of sparse columns ends at a boundary.
            for c in (f + 1..=end).filter(|&c| c < n && is_boundary[c]) {
                if sparse_start < c {
                    groups.push(Group::Columns(sparse_start as u32, c as u32));
                    sparse_start = c;
                }
            }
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

/// Where a dissected solve finds each part's entries of L: the end of every
/// column's (and supernode's) entries in its own part, and each split part's
/// crossings from its children into its separator, so that a solve walks
/// precomputed ranges instead of searching the columns.
struct SolvePlan {
    own_end: Vec<u32>,
    panel_own_rows: Vec<u32>,
    crossing_start: Vec<u32>,
    crossings: Vec<Crossing>,
}

impl SolvePlan {
    /// The plan of the parts of `tree` for the factor's column groups (and
    /// their first columns), supernodes with their rows below, and sparse
    /// columns.
    fn of(
        tree: &Dissection,
        (groups, group_start): (&[Group], &[u32]),
        supernodes: &[Supernode],
        panel_rows: &[u32],
        (l_ptr, l_idx): (&[u32], &[u32]),
    ) -> Self {
        let n = l_ptr.len() - 1;
        // The end of each column's own part: a leaf's end, or for a
        // separator's column the end of its split part.
        let mut owner_hi = vec![n as u32; n];
        for part in tree.parts() {
            let own = match part.split {
                None => part.lo..part.hi,
                Some(s) => s.sep..part.hi,
            };
            for c in own {
                owner_hi[c as usize] = part.hi;
            }
        }
        let rows_below = |s: &Supernode| &panel_rows[s.rows_start as usize..][..s.rows as usize];
        let count_below = |rows: &[u32], end: u32| rows.partition_point(|&r| r < end) as u32;
        let own_end = (0..n)
            .map(|j| {
                let column = &l_idx[l_ptr[j] as usize..l_ptr[j + 1] as usize];
                l_ptr[j] + count_below(column, owner_hi[j])
            })
            .collect();
        let panel_own_rows = supernodes
            .iter()
            .map(|s| count_below(rows_below(s), owner_hi[s.first as usize]))
            .collect();
        let mut crossing_start = vec![0u32];
        let mut crossings = Vec::new();
        for part in tree.parts() {
            if let Some(split) = part.split {
                let first = group_start.partition_point(|&g| g < part.lo);
                let end = group_start.partition_point(|&g| g < split.sep);
                for group in &groups[first..end] {
                    match *group {
                        Group::Columns(start, end) => {
                            for j in start as usize..end as usize {
                                let base = l_ptr[j];
                                let column = &l_idx[base as usize..l_ptr[j + 1] as usize];
                                let (from, to) =
                                    (count_below(column, split.sep), count_below(column, part.hi));
                                if from < to {
                                    crossings.push(Crossing::Column {
                                        col: j as u32,
                                        start: base + from,
                                        end: base + to,
                                    });
                                }
                            }
                        }
                        Group::Panel(sn) => {
                            let rows = rows_below(&supernodes[sn as usize]);
                            let (from, to) =
                                (count_below(rows, split.sep), count_below(rows, part.hi));
                            if from < to {
                                crossings.push(Crossing::Panel { sn, from, to });
                            }
                        }
                    }
                }
            }
            crossing_start.push(crossings.len() as u32);
        }
        Self {
            own_end,
            panel_own_rows,
            crossing_start,
            crossings,
        }
    }
}
