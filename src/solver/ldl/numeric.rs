//! The numeric phase of [`Ldl`]: the factors L and D of one matrix of the
//! analysed pattern, row by row along the schedule the symbolic phase
//! recorded (simple chain rows, sparse columns, runs of chained columns
//! carried in a register, and supernode panels updated by short dense loops).

use super::{Ldl, MAX_PANEL_WIDTH, NONE, RowItem, ZeroPivot};

impl Ldl {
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
