//! The numeric phase of [`Ldl`]: the factors L and D of one matrix of the
//! analysed pattern, row by row along the schedule the symbolic phase
//! recorded (simple chain rows, sparse columns, runs of chained columns
//! carried in a register, and supernode panels updated by short dense loops).

use super::{Ldl, MAX_PANEL_WIDTH, NONE, RowItem, ZeroPivot};
use crate::parallel::{self, Window};
use crate::solver::ordering::Part;
use std::ops::IndexMut;

/// The numeric arrays of the factorisation a part writes (all of them for
/// the whole): the row accumulator, the sparse columns' and the panels'
/// values of L, and the reciprocal pivots.
struct Factors<'a> {
    y: Window<'a, f64>,
    l_val: Window<'a, f64>,
    panel_val: Window<'a, f64>,
    inv_d: Window<'a, f64>,
}

impl Factors<'_> {
    /// The arrays of the columns before `col` and of those from it on (of
    /// `ldl`'s layout; no supernode crosses a part's boundary).
    fn split_at(&mut self, col: usize, ldl: &Ldl) -> (Factors<'_>, Factors<'_>) {
        let (y0, y1) = self.y.split_at(col);
        let (l0, l1) = self.l_val.split_at(ldl.l_ptr[col] as usize);
        let (p0, p1) = self.panel_val.split_at(ldl.panel_offset(col));
        let (d0, d1) = self.inv_d.split_at(col);
        (
            Factors {
                y: y0,
                l_val: l0,
                panel_val: p0,
                inv_d: d0,
            },
            Factors {
                y: y1,
                l_val: l1,
                panel_val: p1,
                inv_d: d1,
            },
        )
    }
}

impl Ldl {
    /// Numeric factorisation of the matrix whose values are `values`, one per
    /// symmetric entry at the slots [`Ldl::slot`] gives. The parts of the
    /// dissection factorise in parallel on a thread pool's worker.
    pub fn factorize(&mut self, values: &[f64]) -> Result<(), ZeroPivot> {
        let mut y = std::mem::take(&mut self.y);
        let mut l_val = std::mem::take(&mut self.l_val);
        let mut panel_val = std::mem::take(&mut self.panel_val);
        let mut inv_d = std::mem::take(&mut self.inv_d);
        let factors = Factors {
            y: Window::whole(&mut y),
            l_val: Window::whole(&mut l_val),
            panel_val: Window::whole(&mut panel_val),
            inv_d: Window::whole(&mut inv_d),
        };
        let result = self.factorize_part(self.tree.root(), values, factors);
        (self.y, self.l_val, self.panel_val, self.inv_d) = (y, l_val, panel_val, inv_d);
        result
    }

    /// Factorises the rows of `part`: a split part's children (independent,
    /// so in parallel), then its separator; `f` holds the part's columns.
    fn factorize_part(&self, part: &Part, values: &[f64], mut f: Factors) -> Result<(), ZeroPivot> {
        let Some(split) = part.split else {
            return self.factorize_rows(part.lo as usize..part.hi as usize, values, &mut f);
        };
        let (mut children, _) = f.split_at(split.sep as usize, self);
        let (first, second) = children.split_at(split.mid as usize, self);
        let (a, b) = parallel::join(
            || self.factorize_part(self.tree.part(split.first), values, first),
            || self.factorize_part(self.tree.part(split.second), values, second),
        );
        a?;
        b?;
        self.factorize_rows(split.sep as usize..part.hi as usize, values, &mut f)
    }

    /// Factorises `rows` in order, into `f`, which holds every column they read.
    fn factorize_rows(
        &self,
        rows: std::ops::Range<usize>,
        values: &[f64],
        f: &mut Factors,
    ) -> Result<(), ZeroPivot> {
        let Factors {
            y,
            l_val,
            panel_val,
            inv_d,
        } = f;
        for k in rows {
            let entries = self.a_start[k] as usize..self.a_start[k + 1] as usize;
            if self.simple[k] {
                // The diagonal is the last (largest) column of the row's entries.
                let (&a_kk, off) = values[entries.clone()].split_last().expect("diagonal");
                let mut d = a_kk;
                for (&i, &a_ki) in self.a_col[entries].iter().zip(off) {
                    let l_ki = a_ki * inv_d[i as usize];
                    d -= l_ki * a_ki;
                    l_val[self.l_ptr[i as usize] as usize] = l_ki;
                }
                inv_d[k] = reciprocal_pivot(d, k)?;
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
                        scatter(y, &self.l_idx[column.clone()], &l_val[column], yi);
                        let l_ki = yi * inv_d[i];
                        d -= l_ki * yi;
                        l_val[slot as usize] = l_ki;
                    }
                    RowItem::Run { start, len } => {
                        let run = &self.runs[start as usize..(start + len) as usize];
                        let mut yc = std::mem::take(&mut y[run[0].0 as usize]);
                        for (j, &(col, slot)) in run.iter().enumerate() {
                            let c = col as usize;
                            let l_kc = yc * inv_d[c];
                            d -= l_kc * yc;
                            l_val[slot as usize] = l_kc;
                            match run.get(j + 1) {
                                // y[next] is zero: no entry of A and no other
                                // column reaches it (see `RowItem::Run`).
                                Some(_) => yc *= -l_val[self.l_ptr[c] as usize],
                                None => {
                                    let column = self.l_ptr[c] as usize..slot as usize;
                                    let (rows, ls) = (&self.l_idx[column.clone()], &l_val[column]);
                                    scatter(y, rows, ls, yc);
                                }
                            }
                        }
                    }
                    RowItem::Panel { sn, below } => {
                        let s = self.supernodes[sn as usize];
                        let (first, w) = (s.first as usize, s.w());
                        // Columns of the supernode in this row: all of them
                        // for a row below it, those before the row inside it.
                        let (cols, out) = if below == NONE {
                            (k - first, s.val_start as usize + (k - first) * w)
                        } else {
                            (w, s.below_row(below as usize))
                        };
                        let mut yv = [0.0; MAX_PANEL_WIDTH];
                        let diag_start = s.val_start as usize;
                        let diag = &panel_val[diag_start..diag_start + w * w];
                        solve_unit_lower(&mut y[first..first + cols], diag, w, &mut yv[..cols]);
                        if below != NONE {
                            let rows = &self.panel_rows[s.rows_start as usize..][..below as usize];
                            let block_start = s.below_row(0);
                            let block = &panel_val[block_start..block_start + rows.len() * w];
                            subtract_products(y, rows, block, &yv[..w]);
                        }
                        let outputs = panel_val[out..out + cols].iter_mut();
                        let pivots = &inv_d[first..first + cols];
                        for ((l_kc, &yc), pivot) in outputs.zip(&yv).zip(pivots) {
                            *l_kc = yc * pivot;
                            d -= *l_kc * yc;
                        }
                    }
                }
            }
            inv_d[k] = reciprocal_pivot(d, k)?;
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
fn scatter(y: &mut impl IndexMut<usize, Output = f64>, rows: &[u32], values: &[f64], yi: f64) {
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
fn subtract_products<Y: IndexMut<usize, Output = f64>>(
    y: &mut Y,
    rows: &[u32],
    block: &[f64],
    yv: &[f64],
) {
    fn fixed<const W: usize, Y: IndexMut<usize, Output = f64>>(
        y: &mut Y,
        rows: &[u32],
        block: &[f64],
        yv: &[f64],
    ) {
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
        3 => fixed::<3, Y>(y, rows, block, yv),
        4 => fixed::<4, Y>(y, rows, block, yv),
        5 => fixed::<5, Y>(y, rows, block, yv),
        6 => fixed::<6, Y>(y, rows, block, yv),
        7 => fixed::<7, Y>(y, rows, block, yv),
        8 => fixed::<8, Y>(y, rows, block, yv),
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
