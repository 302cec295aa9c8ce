//! Steady-state fits over the measurement window of a run.

/// Least-squares slope of `y` against `t` (None with fewer than two distinct times).
pub fn slope(t: &[f64], y: &[f64]) -> Option<f64> {
    let n = t.len() as f64;
    if t.len() < 2 {
        return None;
    }
    let tm = t.iter().sum::<f64>() / n;
    let ym = y.iter().sum::<f64>() / n;
    let (mut num, mut den) = (0.0, 0.0);
    for (ti, yi) in t.iter().zip(y) {
        num += (ti - tm) * (yi - ym);
        den += (ti - tm) * (ti - tm);
    }
    (den > 0.0).then(|| num / den)
}

/// Mean of a slice (None if empty).
pub fn mean(y: &[f64]) -> Option<f64> {
    (!y.is_empty()).then(|| y.iter().sum::<f64>() / y.len() as f64)
}
