//! The paper's analytical results (docs/model.md section 6), as references for
//! tests, scene expectations and plots.

use std::f64::consts::PI;

/// Principal branch W0 of the Lambert W function for x >= -1/e (Halley iteration).
pub fn lambert_w0(x: f64) -> f64 {
    if x == 0.0 {
        return 0.0;
    }
    let mut w = if x < 1.0 {
        (1.0 + x).ln().max(-0.9)
    } else {
        let l = x.ln();
        l - l.ln().max(0.0)
    };
    for _ in 0..64 {
        let e = w.exp();
        let f = w * e - x;
        let step = f / (e * (w + 1.0) - (w + 2.0) * f / (2.0 * w + 2.0));
        w -= step;
        if step.abs() <= 1e-15 * (1.0 + w.abs()) {
            break;
        }
    }
    w
}

/// Radius of the isotropically shrinking circle (Sec. 3.1, Fig. 1C):
/// eta r rdot + mu rdot / r = -gamma, solved with Lambert W (mu > 0) or
/// r^2 = r0^2 - 2 gamma t / eta (mu = 0). NaN once the circle has vanished.
pub fn shrinking_circle_radius(t: f64, r0: f64, gamma: f64, eta: f64, mu: f64) -> f64 {
    if mu == 0.0 {
        return (r0 * r0 - 2.0 * gamma * t / eta).sqrt();
    }
    // Work with the logarithm of the argument to avoid overflow of exp for small mu.
    let ln_arg = (eta / mu).ln() - (2.0 / mu) * (gamma * t - (0.5 * eta * r0 * r0 + mu * r0.ln()));
    let w = if ln_arg > 500.0 {
        // W0(e^y) ~ y - ln y + ln y / y for large y.
        let y = ln_arg;
        let mut w = y - y.ln();
        for _ in 0..50 {
            w -= (w + w.ln() - y) / (1.0 + 1.0 / w);
        }
        w
    } else {
        lambert_w0(ln_arg.exp())
    };
    (mu / eta * w).sqrt()
}

/// Radial velocity of the nodes of a regular N-gon of circumradius r under
/// constant tension, from W and U of the discrete model (isotropic eta):
/// rdot = -gamma / ((r eta / 3)(2 + cos(2 pi / N)) + mu / r). It tends to the
/// continuum law as N grows; the difference is the 1/N^2 polygon effect.
pub fn regular_polygon_rate(r: f64, n: usize, gamma: f64, eta: f64, mu: f64) -> f64 {
    let c = (2.0 * PI / n as f64).cos();
    -gamma / ((r * eta / 3.0) * (2.0 + c) + mu / r)
}

/// Circumradius of the regular N-gon at time t, integrating
/// [`regular_polygon_rate`] with RK4 at a fine internal step.
pub fn regular_polygon_radius(t: f64, r0: f64, n: usize, gamma: f64, eta: f64, mu: f64) -> f64 {
    let steps = ((t / 1e-5).ceil() as usize).max(1);
    let h = t / steps as f64;
    let f = |r: f64| regular_polygon_rate(r, n, gamma, eta, mu);
    let mut r = r0;
    for _ in 0..steps {
        let k1 = f(r);
        let k2 = f(r + 0.5 * h * k1);
        let k3 = f(r + 0.5 * h * k2);
        let k4 = f(r + h * k3);
        r += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    r
}

/// Steady speed of the round migrating cell, Eq. 5: a / (eta R (1 + 2 mu / (eta R^2))).
pub fn round_cell_speed(a: f64, radius: f64, eta: f64, mu: f64) -> f64 {
    a / (eta * radius * (1.0 + 2.0 * mu / (eta * radius * radius)))
}

/// The two terms of Eq. 6 for a cell between walls at y = +-d with the polar rule
/// of strength a and area a0: (caps, straight parts); the speed is their sum.
pub fn walls_speed_terms(d: f64, a: f64, eta: f64, a0: f64) -> (f64, f64) {
    let lx = stadium_half_length(d, a0);
    let gamma_rate = |xi: f64, offset: f64| {
        // d gamma(theta(xi)) / d xi with theta = atan2(d sin xi, d cos xi + offset)
        // and gamma = gamma0 - a cos theta.
        let (s, c) = xi.sin_cos();
        let theta = (d * s).atan2(d * c + offset);
        let dtheta = (d * d + offset * d * c) / (d * d + 2.0 * offset * d * c + offset * offset);
        a * theta.sin() * dtheta
    };
    let forward = simpson(|xi| xi.sin() * gamma_rate(xi, lx), 0.0, 0.5 * PI, 2000);
    let backward = simpson(|xi| xi.sin() * gamma_rate(xi, -lx), 0.5 * PI, PI, 2000);
    let caps = 2.0 / (PI * eta * d) * (forward + backward);
    let delta_gamma = 2.0 * a * lx / (lx * lx + d * d).sqrt();
    (caps, 2.0 * delta_gamma / (PI * eta * d))
}

/// Steady speed of the cell between walls, Eq. 6 evaluated by quadrature.
pub fn walls_speed(d: f64, a: f64, eta: f64, a0: f64) -> f64 {
    let (caps, straight) = walls_speed_terms(d, a, eta, a0);
    caps + straight
}

/// Where a point of a stadium's contour sits, for a tension rule to read.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContourPoint {
    /// Angle of the point about the stadium's centre, from +x (the front).
    pub theta: f64,
    /// Arc length from the front point (on +x) along the contour, the
    /// shorter way round (0 at the front, `half_perimeter` at the rear).
    pub arc_from_front: f64,
    /// Half the perimeter.
    pub half_perimeter: f64,
}

/// Steady speed of a stadium of cap radius `d` (area `a0`) between walls at
/// y = +-d whose surface tension is `gamma` along the contour:
/// V = -(1 / (eta pi d)) times the contour integral of (d gamma / ds) t_x ds
/// (t the unit tangent, counter-clockwise), which integrates by parts to
/// -(1 / (eta pi d)) times the integral of gamma cos(psi) d psi over both caps
/// (psi the angle on the cap; t_x is constant on the straight parts). With the
/// polar rule it is Eq. 6 ([`walls_speed`]); it also gives the Fig. S2 rules.
pub fn stadium_speed(d: f64, eta: f64, a0: f64, gamma: impl Fn(ContourPoint) -> f64) -> f64 {
    let lx = stadium_half_length(d, a0);
    let half_perimeter = 2.0 * lx + PI * d;
    // psi in [0, pi/2] on the front cap's upper half, [pi/2, pi] on the rear
    // cap's; the lower halves mirror them.
    let at = |psi: f64| {
        let (centre, arc) = if psi <= 0.5 * PI {
            (lx, d * psi)
        } else {
            (-lx, 2.0 * lx + d * psi)
        };
        let (sin, cos) = psi.sin_cos();
        let point = ContourPoint {
            theta: (d * sin).atan2(centre + d * cos),
            arc_from_front: arc,
            half_perimeter,
        };
        gamma(point) * cos
    };
    let integral = 2.0 * (simpson(at, 0.0, 0.5 * PI, 2000) + simpson(at, 0.5 * PI, PI, 2000));
    -integral / (eta * PI * d)
}

/// Half length L_x of the straight part of a stadium of cap radius d and area a0
/// (4 L_x d + pi d^2 = a0).
pub fn stadium_half_length(d: f64, a0: f64) -> f64 {
    (a0 - PI * d * d) / (4.0 * d)
}

fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, intervals: usize) -> f64 {
    let n = intervals + intervals % 2;
    let h = (b - a) / n as f64;
    let mut sum = f(a) + f(b);
    for i in 1..n {
        sum += f(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    sum * h / 3.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lambert_w_inverts_w_exp_w() {
        for x in [1e-8, 0.1, 1.0, 10.0, 1e5, 1e30] {
            let w = lambert_w0(x);
            assert!((w * w.exp() - x).abs() <= 1e-12 * x, "x = {x}");
        }
    }

    #[test]
    fn shrinking_circle_satisfies_its_ode() {
        let (gamma, eta, mu) = (1.0, 1.0, 0.1);
        for t in [0.1, 0.3, 0.5] {
            let h = 1e-6;
            let r = shrinking_circle_radius(t, 1.0, gamma, eta, mu);
            let rdot = (shrinking_circle_radius(t + h, 1.0, gamma, eta, mu)
                - shrinking_circle_radius(t - h, 1.0, gamma, eta, mu))
                / (2.0 * h);
            assert!((eta * r * rdot + mu * rdot / r + gamma).abs() < 1e-6);
        }
        assert!((shrinking_circle_radius(0.0, 1.0, gamma, eta, mu) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn the_contour_integral_gives_eq6_for_the_polar_rule() {
        for d in [0.5, 0.6, 0.7, 0.8, 0.9] {
            let a = 0.2;
            let contour = stadium_speed(d, 1.0, PI, |p| 1.0 - a * p.theta.cos());
            let eq6 = walls_speed(d, a, 1.0, PI);
            assert!(
                (contour / eq6 - 1.0).abs() < 1e-6,
                "d = {d}: {contour} vs {eq6}"
            );
        }
        // A uniform tension does not move the cell.
        assert!(stadium_speed(0.7, 1.0, PI, |_| 1.3).abs() < 1e-12);
    }

    #[test]
    fn eq6_matches_the_independent_quadrature() {
        // docs/model.md section 8 lists Eq. 6 for a = 0.2 as 0.4999 / 0.3383 / 0.2371.
        for (d, v) in [(0.5, 0.4999), (0.7, 0.3383), (0.9, 0.2371)] {
            let got = walls_speed(d, 0.2, 1.0, PI);
            assert!((got - v).abs() < 6e-4, "d = {d}: {got} vs {v}");
        }
    }
}
