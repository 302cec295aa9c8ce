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

/// A least-squares line of a 2D quantity against time, fitted as the samples
/// come (Welford's updates of the means and co-moments): a fit over a long
/// window keeps no samples.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LineFit {
    samples: f64,
    mean_t: f64,
    mean_y: [f64; 2],
    moment_tt: f64,
    moment_ty: [f64; 2],
}

impl LineFit {
    /// Adds the sample `y` at time `t`.
    pub fn add(&mut self, t: f64, y: [f64; 2]) {
        self.samples += 1.0;
        let dt = t - self.mean_t;
        self.mean_t += dt / self.samples;
        for (k, &yk) in y.iter().enumerate() {
            let dy = yk - self.mean_y[k];
            self.mean_y[k] += dy / self.samples;
            self.moment_ty[k] += dt * (yk - self.mean_y[k]);
        }
        self.moment_tt += dt * (t - self.mean_t);
    }

    /// Samples added so far.
    pub fn samples(&self) -> usize {
        self.samples as usize
    }

    /// The slopes dy/dt (zero with fewer than two distinct times).
    pub fn slope(&self) -> [f64; 2] {
        if self.moment_tt > 0.0 {
            self.moment_ty.map(|m| m / self.moment_tt)
        } else {
            [0.0; 2]
        }
    }

    /// The means of y (zero without samples).
    pub fn mean(&self) -> [f64; 2] {
        self.mean_y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_streaming_fit_agrees_with_the_two_pass_one() {
        let t: Vec<f64> = (0..500).map(|k| 3.0 + 0.01 * k as f64).collect();
        let x: Vec<f64> = t.iter().map(|t| 0.3 * t + (7.0 * t).sin() * 1e-3).collect();
        let y: Vec<f64> = t.iter().map(|t| -2.0 * t + 1e4).collect();
        let mut fit = LineFit::default();
        for k in 0..t.len() {
            fit.add(t[k], [x[k], y[k]]);
        }
        let [sx, sy] = fit.slope();
        assert!((sx - slope(&t, &x).unwrap()).abs() < 1e-12);
        assert!((sy - slope(&t, &y).unwrap()).abs() < 1e-9);
        assert!((fit.mean()[0] - mean(&x).unwrap()).abs() < 1e-12);
        assert_eq!(fit.samples(), 500);
        let mut one = LineFit::default();
        one.add(1.0, [2.0, 3.0]);
        assert_eq!(one.slope(), [0.0, 0.0]);
        assert_eq!(one.mean(), [2.0, 3.0]);
    }
}
