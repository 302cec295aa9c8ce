//! The explicit Euler stability limit: dt < 2 / lambda_max of M^-1 H+,
//! estimated at run time by power iteration, with the closed forms of each
//! term for comparison.

use super::operator::{FrictionOperator, Unknowns};
use crate::physics::packed::Packed;
use crate::physics::stiffness::{StiffnessWork, stiffness_matvec};
use glam::DVec2;

/// Estimates of the largest stable explicit time step.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct ExplicitLimit {
    /// 2 / lambda_max from power iteration on M^-1 H+.
    pub power_iteration: f64,
    /// Tension: 2 / (12 gamma_max / (eta l_min^2)).
    pub tension: f64,
    /// Bending: 2 / (48 kappa_max / (eta l_min^4)) (infinite without bending).
    pub bending: f64,
    /// Area: 2 / (K_max L_max / eta) (infinite without an area term).
    pub area: f64,
    /// The tension and bending closed forms with the shortest segment the
    /// remesher allows (l_short): the limit segments may shrink to later.
    pub worst_case: f64,
}

impl ExplicitLimit {
    /// The smallest of the closed forms.
    pub fn closed_form(&self) -> f64 {
        self.tension.min(self.bending).min(self.area)
    }
}

/// Power iteration on M^-1 H+ for the current state (friction blocks, tensions
/// and geometry of `packed` must be current), plus the closed forms, also at
/// `l_short` when remeshing lets segments shrink to it.
pub fn explicit_limit(packed: &Packed, iterations: usize, l_short: Option<f64>) -> ExplicitLimit {
    let n = packed.pos.len();
    let mut op = FrictionOperator::new(&packed.topo, Unknowns::for_friction(&packed.friction));
    op.assemble(&packed.segs, &packed.friction);
    let lambda = if op.factorize().is_ok() {
        let mut x: Vec<DVec2> = (0..n)
            .map(|i| {
                let s = (i as f64 * 1.618_033_988_75).fract() - 0.5;
                DVec2::new(s, ((i * 7 + 3) as f64 * 0.754_877_666).fract() - 0.5)
            })
            .collect();
        let (mut hx, mut y) = (vec![DVec2::ZERO; n], vec![DVec2::ZERO; n]);
        let mut work = StiffnessWork::default();
        let mut lambda = 0.0;
        for _ in 0..iterations {
            stiffness_matvec(packed, &x, &mut hx, &mut work);
            op.solve(&hx, &mut y);
            let norm = y.iter().map(|v| v.length_squared()).sum::<f64>().sqrt();
            let xnorm = x.iter().map(|v| v.length_squared()).sum::<f64>().sqrt();
            if norm == 0.0 || xnorm == 0.0 {
                break;
            }
            lambda = norm / xnorm;
            for (xi, yi) in x.iter_mut().zip(&y) {
                *xi = *yi / norm;
            }
        }
        lambda
    } else {
        f64::NAN
    };
    let eta = packed
        .friction
        .iter()
        .map(|f| f.eta_par.min(f.eta_perp))
        .fold(f64::INFINITY, f64::min);
    let l_min = packed
        .segs
        .length
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    let gamma_max = packed.gamma.iter().copied().fold(0.0, f64::max);
    let kappa_max = packed.params.iter().map(|p| p.kappa).fold(0.0, f64::max);
    let area_rate = packed
        .params
        .iter()
        .zip(&packed.cells.perimeter)
        .map(|(p, l)| p.k * l)
        .fold(0.0, f64::max);
    let limit = |rate: f64| {
        if rate > 0.0 {
            2.0 / rate
        } else {
            f64::INFINITY
        }
    };
    let tension = |l: f64| limit(12.0 * gamma_max / (eta * l * l));
    let bending = |l: f64| limit(48.0 * kappa_max / (eta * l.powi(4)));
    let shortest = l_short.map_or(l_min, |s| s.min(l_min));
    ExplicitLimit {
        power_iteration: limit(lambda),
        tension: tension(l_min),
        bending: bending(l_min),
        area: limit(area_rate / eta),
        worst_case: tension(shortest)
            .min(bending(shortest))
            .min(limit(area_rate / eta)),
    }
}
