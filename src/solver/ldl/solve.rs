//! Solving with the factors of [`Ldl`]: forward substitution with L, scaling
//! by D^-1 and back substitution with L^T, over sparse columns and supernode
//! panels alike, for one or two right-hand sides in preallocated buffers.

use super::{Group, Ldl, MAX_PANEL_WIDTH};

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
