//! The explicit Euler stability limit: dt < 2 / lambda_max of M^-1 H+,
//! estimated at run time by power iteration, with each force term's closed
//! form for comparison.

use super::operator::{FrictionOperator, Unknowns};
use crate::physics::packed::Packed;
use crate::physics::terms::{ForceTerms, LimitScale, StiffnessSink};
use glam::{DMat2, DVec2};
use serde::Serialize;
use std::collections::BTreeMap;

/// Estimates of the largest stable explicit time step.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ExplicitLimit {
    /// 2 / lambda_max from power iteration on M^-1 H+.
    pub power_iteration: f64,
    /// Each limiting term's closed form at the shortest segment present, by
    /// term name (e.g. tension: 2 / (12 gamma_max / (eta l_min^2))).
    #[serde(flatten)]
    pub closed_forms: BTreeMap<&'static str, f64>,
    /// The smallest closed form with the shortest segment the remesher
    /// allows (l_short): the limit segments may shrink to later.
    pub worst_case: f64,
}

impl ExplicitLimit {
    /// The smallest of the closed forms (infinite when no term limits the step).
    pub fn closed_form(&self) -> f64 {
        self.closed_forms
            .values()
            .copied()
            .fold(f64::INFINITY, f64::min)
    }

    /// The estimate a run is warned against: the smaller of the power
    /// iteration and the worst case.
    pub fn estimate(&self) -> f64 {
        self.worst_case.min(self.power_iteration)
    }
}

/// Power iteration on M^-1 H+ for the current state (friction coefficients,
/// tensions and geometry of `packed` must be current), plus the closed forms
/// of `terms`, also at `l_short` when remeshing lets segments shrink to it.
pub fn explicit_limit(
    packed: &Packed,
    terms: &ForceTerms,
    iterations: usize,
    l_short: Option<f64>,
) -> ExplicitLimit {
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
        let mut lambda = 0.0;
        for _ in 0..iterations {
            stiffness_times(packed, terms, &x, &mut hx);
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
    let closed_forms_at = |length: f64| -> BTreeMap<&'static str, f64> {
        let scale = LimitScale { eta, length };
        terms
            .iter()
            .filter_map(|t| Some((t.name(), t.stability_limit(packed, scale)?)))
            .collect()
    };
    let shortest = l_short.map_or(l_min, |s| s.min(l_min));
    let worst_case = closed_forms_at(shortest)
        .into_values()
        .fold(f64::INFINITY, f64::min);
    ExplicitLimit {
        power_iteration: if lambda > 0.0 {
            2.0 / lambda
        } else {
            f64::INFINITY
        },
        closed_forms: closed_forms_at(l_min),
        worst_case,
    }
}

/// out = H+ x: the PSD stiffness of every term applied to node displacements
/// `x` (tensions, geometry and coefficients of `packed` must be current).
pub fn stiffness_times(packed: &Packed, terms: &ForceTerms, x: &[DVec2], out: &mut [DVec2]) {
    out.iter_mut().for_each(|o| *o = DVec2::ZERO);
    let mut apply = Apply {
        packed,
        x,
        out,
        gradient: Vec::new(),
    };
    for term in terms.iter() {
        term.add_stiffness(packed, &mut apply);
    }
}

/// A term's stiffness applied to a vector instead of assembled.
struct Apply<'a> {
    packed: &'a Packed,
    x: &'a [DVec2],
    out: &'a mut [DVec2],
    /// The gradient of the rank-one term being applied.
    gradient: Vec<DVec2>,
}

impl StiffnessSink for Apply<'_> {
    fn is_step(&self) -> bool {
        false
    }

    fn node(&mut self, i: u32, block: DMat2) {
        let i = i as usize;
        self.out[i] += block * self.x[i];
    }

    fn segment_line(&mut self, s: u32, c: f64) {
        let [a, b] = self.packed.topo.segments[s as usize].map(|i| i as usize);
        let t = self.packed.segs.tangent[s as usize];
        let f = c * (crate::physics::geometry::normal_projector(t) * (self.x[a] - self.x[b]));
        self.out[a] += f;
        self.out[b] -= f;
    }

    fn triplet(&mut self, t: u32, blocks: &[[DMat2; 3]; 3]) {
        let idx = self.packed.topo.triplets[t as usize].map(|i| i as usize);
        for a in 0..3 {
            for b in 0..3 {
                self.out[idx[a]] += blocks[a][b] * self.x[idx[b]];
            }
        }
    }

    fn rank_one(&mut self, cell: u32, k: f64, gradient: &mut dyn Iterator<Item = DVec2>) {
        let ring = self.packed.topo.ring(cell as usize);
        self.gradient.clear();
        self.gradient.extend(gradient);
        let gx: f64 = ring
            .iter()
            .zip(&self.gradient)
            .map(|(&n, g)| g.dot(self.x[n as usize]))
            .sum();
        for (&n, g) in ring.iter().zip(&self.gradient) {
            self.out[n as usize] += k * gx * *g;
        }
    }
}
