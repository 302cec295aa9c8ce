//! Solving with the factors of [`Ldl`]: forward substitution with L, scaling
//! by D^-1 and back substitution with L^T, over sparse columns and supernode
//! panels alike, for one or two right-hand sides in preallocated buffers.
//!
//! A dissected factorisation substitutes part by part: forward, a split
//! part's children run (in parallel on a thread pool's worker) with the
//! updates of their columns to rows outside them held back, which the part
//! then applies to its separator in column order before substituting the
//! separator itself; backward, the separator first, then its values are
//! taken from the children's rows, then the children run. Every update is
//! applied in an order fixed by the tree, whatever the threads.

use super::window::Window;
use super::{Group, Ldl, MAX_PANEL_WIDTH};
use crate::parallel;
use crate::solver::ordering::Part;
use std::ops::Range;

impl Ldl {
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
        let root = self.tree.root();
        self.forward_part(root, Window::whole(x));
        for (xj, inv_d) in x.iter_mut().zip(&self.inv_d) {
            for v in xj.iter_mut() {
                *v *= inv_d;
            }
        }
        self.backward_part(root, Window::whole(x));
    }

    /// Forward substitution of `part`'s columns into its rows (`x`); the
    /// updates of rows after the part are left to the parts that hold them.
    fn forward_part<const N: usize>(&self, part: &Part, mut x: Window<[f64; N]>) {
        let (lo, hi) = (part.lo as usize, part.hi as usize);
        let Some(split) = part.split else {
            return self.forward(lo..hi, lo..hi, &mut x);
        };
        let (sep, mid) = (split.sep as usize, split.mid as usize);
        {
            let (mut children, _) = x.split_at(sep);
            let (first, second) = children.split_at(mid);
            parallel::join(
                || self.forward_part(self.tree.part(split.first), first),
                || self.forward_part(self.tree.part(split.second), second),
            );
        }
        self.forward(lo..sep, sep..hi, &mut x);
        self.forward(sep..hi, sep..hi, &mut x);
    }

    /// Back substitution of `part`: its separator, the separator's values
    /// taken from the children's rows, then the children.
    fn backward_part<const N: usize>(&self, part: &Part, mut x: Window<[f64; N]>) {
        let (lo, hi) = (part.lo as usize, part.hi as usize);
        let Some(split) = part.split else {
            return self.backward(lo..hi, lo..hi, &mut x);
        };
        let (sep, mid) = (split.sep as usize, split.mid as usize);
        self.backward(sep..hi, sep..hi, &mut x);
        self.backward(lo..sep, sep..hi, &mut x);
        let (mut children, _) = x.split_at(sep);
        let (first, second) = children.split_at(mid);
        parallel::join(
            || self.backward_part(self.tree.part(split.first), first),
            || self.backward_part(self.tree.part(split.second), second),
        );
    }

    /// The groups of columns in `cols` (which start and end at boundaries
    /// of the dissection).
    fn groups_in(&self, cols: &Range<usize>) -> &[Group] {
        let first = self
            .group_start
            .partition_point(|&g| (g as usize) < cols.start);
        let end = self
            .group_start
            .partition_point(|&g| (g as usize) < cols.end);
        &self.groups[first..end]
    }

    /// Forward updates of the columns `cols` to the rows in `rows`: within a
    /// part (`rows` = `cols`, which includes the panels' diagonal blocks) or
    /// from a part's children to its separator.
    fn forward<const N: usize>(
        &self,
        cols: Range<usize>,
        rows: Range<usize>,
        x: &mut Window<[f64; N]>,
    ) {
        let within = rows == cols;
        for group in self.groups_in(&cols) {
            match *group {
                Group::Columns(start, end) => {
                    for j in start as usize..end as usize {
                        let xj = x[j];
                        let column = self.column_rows(j, &rows);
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
                    if within {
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
                    }
                    let xs: [[f64; N]; MAX_PANEL_WIDTH] =
                        std::array::from_fn(|c| if c < w { x[f + c] } else { [0.0; N] });
                    let below = self.panel_rows_in(s, &rows);
                    for r in below {
                        let row = self.panel_rows[s.rows_start as usize + r];
                        let lr = &self.panel_val[s.below_row(r)..][..w];
                        let mut acc = [0.0; N];
                        for (l, xc) in lr.iter().zip(&xs) {
                            for q in 0..N {
                                acc[q] += l * xc[q];
                            }
                        }
                        let xr = &mut x[row as usize];
                        for q in 0..N {
                            xr[q] -= acc[q];
                        }
                    }
                }
            }
        }
    }

    /// Back substitution of the columns `cols` against the rows in `rows`:
    /// within a part (`rows` = `cols`, which includes the panels' diagonal
    /// blocks, the columns in descending order), or a part's separator values
    /// taken from its children's columns.
    fn backward<const N: usize>(
        &self,
        cols: Range<usize>,
        rows: Range<usize>,
        x: &mut Window<[f64; N]>,
    ) {
        let within = rows == cols;
        for group in self.groups_in(&cols).iter().rev() {
            match *group {
                Group::Columns(start, end) => {
                    for j in (start as usize..end as usize).rev() {
                        let mut xj = x[j];
                        let column = self.column_rows(j, &rows);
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
                    for r in self.panel_rows_in(s, &rows) {
                        let row = self.panel_rows[s.rows_start as usize + r];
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
                        if within {
                            for r in c + 1..w {
                                let l = diag[r * w + c];
                                for q in 0..N {
                                    xc[q] -= l * x[f + r][q];
                                }
                            }
                        }
                        x[f + c] = xc;
                    }
                }
            }
        }
    }

    /// The entries of sparse column `j` of L whose rows lie in `rows` (the
    /// rows of a column are ascending).
    #[inline]
    fn column_rows(&self, j: usize, rows: &Range<usize>) -> Range<usize> {
        let (start, end) = (self.l_ptr[j] as usize, self.l_ptr[j + 1] as usize);
        if rows.end >= self.n && rows.start <= j {
            return start..end;
        }
        let idx = &self.l_idx[start..end];
        let from = idx.partition_point(|&i| (i as usize) < rows.start);
        let to = idx.partition_point(|&i| (i as usize) < rows.end);
        start + from..start + to
    }

    /// The positions among supernode `s`'s rows below of those in `rows`.
    #[inline]
    fn panel_rows_in(&self, s: &super::Supernode, rows: &Range<usize>) -> Range<usize> {
        let below = &self.panel_rows[s.rows_start as usize..][..s.rows as usize];
        if rows.end >= self.n && rows.start <= s.first as usize {
            return 0..below.len();
        }
        let from = below.partition_point(|&i| (i as usize) < rows.start);
        let to = below.partition_point(|&i| (i as usize) < rows.end);
        from..to
    }
}
