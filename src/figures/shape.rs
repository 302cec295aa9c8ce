//! Shape observables of a polygon: the long-axis angle from the second moment
//! of area.

use glam::DVec2;

/// Angle of the long axis of the polygon `ring` (CCW or CW), in radians in
/// (-pi/2, pi/2], from the covariance of its area about the area centroid:
/// 0.5 atan2(2 Cxy, Cxx - Cyy).
pub fn long_axis_angle(ring: &[DVec2]) -> f64 {
    let n = ring.len();
    let (mut a, mut c) = (0.0, DVec2::ZERO);
    for k in 0..n {
        let (p, q) = (ring[k], ring[(k + 1) % n]);
        let cross = p.perp_dot(q);
        a += cross;
        c += (p + q) * cross;
    }
    let centre = c / (3.0 * a);
    let (mut xx, mut yy, mut xy) = (0.0, 0.0, 0.0);
    for k in 0..n {
        let (p, q) = (ring[k] - centre, ring[(k + 1) % n] - centre);
        let cross = p.perp_dot(q);
        xx += cross * (p.x * p.x + p.x * q.x + q.x * q.x);
        yy += cross * (p.y * p.y + p.y * q.y + q.y * q.y);
        xy += cross * (p.x * q.y + 2.0 * p.x * p.y + 2.0 * q.x * q.y + q.x * p.y);
    }
    // xx and yy carry a factor 1/12, xy a factor 1/24 (so the 2 of 2 Cxy
    // cancels); the sign of the area undoes a clockwise ring.
    let s = a.signum();
    let theta = 0.5 * (s * xy).atan2(s * (xx - yy));
    // Fold into (-pi/2, pi/2].
    let pi = std::f64::consts::PI;
    let t = theta.rem_euclid(pi);
    if t > 0.5 * pi { t - pi } else { t }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ellipse_axis_is_found() {
        for angle in [0.0f64, 0.4, 1.2, -0.7, std::f64::consts::FRAC_PI_2] {
            let ring: Vec<DVec2> = (0..64)
                .map(|k| {
                    let t = k as f64 / 64.0 * std::f64::consts::TAU;
                    let p = DVec2::new(2.0 * t.cos(), 0.5 * t.sin());
                    DVec2::from_angle(angle).rotate(p) + DVec2::new(3.0, -1.0)
                })
                .collect();
            let got = long_axis_angle(&ring);
            let diff = (got - angle).rem_euclid(std::f64::consts::PI);
            assert!(
                diff.min(std::f64::consts::PI - diff) < 1e-9,
                "{angle}: {got}"
            );
        }
    }
}
