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

use super::{Crossing, Group, Ldl, MAX_PANEL_WIDTH, Supernode};
use crate::parallel::{self, Window};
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
        self.forward_part(0, Window::whole(x));
        for (xj, inv_d) in x.iter_mut().zip(&self.inv_d) {
            for v in xj.iter_mut() {
                *v *= inv_d;
            }
        }
        self.backward_part(0, Window::whole(x));
    }

    /// Forward substitution of part `index`'s columns into its rows (`x`);
    /// the updates of rows after the part are left to the parts that hold them.
    fn forward_part<const N: usize>(&self, index: u32, mut x: Window<[f64; N]>) {
        let part = self.tree.part(index);
        let Some(split) = part.split else {
            return self.forward_own(part.lo as usize..part.hi as usize, &mut x);
        };
        {
            let (mut children, _) = x.split_at(split.sep as usize);
            let (first, second) = children.split_at(split.mid as usize);
            parallel::join(
                || self.forward_part(split.first, first),
                || self.forward_part(split.second, second),
            );
        }
        for crossing in self.crossings_of(index) {
            match *crossing {
                Crossing::Column { col, start, end } => {
                    let j = col as usize;
                    self.scatter_column(j, start as usize..end as usize, &mut x);
                }
                Crossing::Panel { sn, from, to } => {
                    self.scatter_panel(
                        &self.supernodes[sn as usize],
                        from as usize..to as usize,
                        &mut x,
                    );
                }
            }
        }
        self.forward_own(split.sep as usize..part.hi as usize, &mut x);
    }

    /// Back substitution of part `index`: its separator, the separator's
    /// values taken from the children's rows, then the children.
    fn backward_part<const N: usize>(&self, index: u32, mut x: Window<[f64; N]>) {
        let part = self.tree.part(index);
        let Some(split) = part.split else {
            return self.backward_own(part.lo as usize..part.hi as usize, &mut x);
        };
        self.backward_own(split.sep as usize..part.hi as usize, &mut x);
        for crossing in self.crossings_of(index).iter().rev() {
            match *crossing {
                Crossing::Column { col, start, end } => {
                    let j = col as usize;
                    x[j] = self.gather_column(x[j], start as usize..end as usize, &x);
                }
                Crossing::Panel { sn, from, to } => {
                    let s = &self.supernodes[sn as usize];
                    let acc = self.gather_panel(s, from as usize..to as usize, &x);
                    for c in 0..s.w() {
                        for q in 0..N {
                            x[s.first as usize + c][q] -= acc[c][q];
                        }
                    }
                }
            }
        }
        let (mut children, _) = x.split_at(split.sep as usize);
        let (first, second) = children.split_at(split.mid as usize);
        parallel::join(
            || self.backward_part(split.first, first),
            || self.backward_part(split.second, second),
        );
    }

    /// The crossings of split part `index`.
    fn crossings_of(&self, index: u32) -> &[Crossing] {
        let i = index as usize;
        &self.crossings[self.crossing_start[i] as usize..self.crossing_start[i + 1] as usize]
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

    /// x[i] -= l_ij x[j] for the entries `entries` of sparse column `j`.
    #[inline]
    fn scatter_column<const N: usize>(
        &self,
        j: usize,
        entries: Range<usize>,
        x: &mut Window<[f64; N]>,
    ) {
        let xj = x[j];
        for (&i, &l) in self.l_idx[entries.clone()].iter().zip(&self.l_val[entries]) {
            let xi = &mut x[i as usize];
            for q in 0..N {
                xi[q] -= l * xj[q];
            }
        }
    }

    /// x[row] -= L[row, panel] x[panel] for supernode `s`'s rows below at
    /// positions `rows`.
    #[inline]
    fn scatter_panel<const N: usize>(
        &self,
        s: &Supernode,
        rows: Range<usize>,
        x: &mut Window<[f64; N]>,
    ) {
        let (f, w) = (s.first as usize, s.w());
        let xs: [[f64; N]; MAX_PANEL_WIDTH] =
            std::array::from_fn(|c| if c < w { x[f + c] } else { [0.0; N] });
        for r in rows {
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

    /// xj - sum l_ij x[i] over the entries `entries` of a sparse column.
    #[inline]
    fn gather_column<const N: usize>(
        &self,
        mut xj: [f64; N],
        entries: Range<usize>,
        x: &Window<[f64; N]>,
    ) -> [f64; N] {
        for (&i, &l) in self.l_idx[entries.clone()].iter().zip(&self.l_val[entries]) {
            let xi = x[i as usize];
            for q in 0..N {
                xj[q] -= l * xi[q];
            }
        }
        xj
    }

    /// L[rows, panel]^T x[rows] for supernode `s`'s rows below at positions `rows`.
    #[inline]
    fn gather_panel<const N: usize>(
        &self,
        s: &Supernode,
        rows: Range<usize>,
        x: &Window<[f64; N]>,
    ) -> [[f64; N]; MAX_PANEL_WIDTH] {
        let w = s.w();
        let mut acc = [[0.0; N]; MAX_PANEL_WIDTH];
        for r in rows {
            let row = self.panel_rows[s.rows_start as usize + r];
            let lr = &self.panel_val[s.below_row(r)..][..w];
            let xr = x[row as usize];
            for (a, l) in acc.iter_mut().zip(lr) {
                for q in 0..N {
                    a[q] += l * xr[q];
                }
            }
        }
        acc
    }

    /// Forward substitution of the columns `cols` (a leaf part or a
    /// separator) into the rows of their own part.
    fn forward_own<const N: usize>(&self, cols: Range<usize>, x: &mut Window<[f64; N]>) {
        for group in self.groups_in(&cols) {
            match *group {
                Group::Columns(start, end) => {
                    for j in start as usize..end as usize {
                        let entries = self.l_ptr[j] as usize..self.own_end[j] as usize;
                        self.scatter_column(j, entries, x);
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
                    self.scatter_panel(s, 0..self.panel_own_rows[sn as usize] as usize, x);
                }
            }
        }
    }

    /// Back substitution of the columns `cols` (a leaf part or a separator)
    /// against the rows of their own part, the columns in descending order.
    fn backward_own<const N: usize>(&self, cols: Range<usize>, x: &mut Window<[f64; N]>) {
        for group in self.groups_in(&cols).iter().rev() {
            match *group {
                Group::Columns(start, end) => {
                    for j in (start as usize..end as usize).rev() {
                        let entries = self.l_ptr[j] as usize..self.own_end[j] as usize;
                        x[j] = self.gather_column(x[j], entries, x);
                    }
                }
                Group::Panel(sn) => {
                    let s = &self.supernodes[sn as usize];
                    let (f, w) = (s.first as usize, s.w());
                    let acc = self.gather_panel(s, 0..self.panel_own_rows[sn as usize] as usize, x);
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
