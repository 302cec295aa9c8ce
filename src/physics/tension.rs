//! The tension rules (gamma-hat, docs/model.md section 4): what a cell's rule
//! gives a segment from where the segment sits on the cell, grouped in families.

use super::params::TensionRule;
use glam::DVec2;
use std::f64::consts::PI;

/// The families of tension rules. The rules of a family share one formula,
/// and the step schedule evaluates each family used by some cell with its own
/// system (`Packed::add_family_tensions`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TensionFamily {
    /// The same tension everywhere (`Constant`).
    Uniform,
    /// gamma0 - a cos(theta - phi) (`Polar`, `Rotational`, `Aligning`).
    Cosine,
    /// Rising linearly with |theta - phi| from front to rear (`LinearGradient`).
    Gradient,
    /// Rising linearly with the arc length from the front point
    /// (`ArcGradient`): needs a walk round each ring.
    ArcGradient,
}

impl TensionFamily {
    /// Every family, in the order the step schedule evaluates them.
    pub const ALL: [Self; 4] = [
        Self::Uniform,
        Self::Cosine,
        Self::Gradient,
        Self::ArcGradient,
    ];

    /// The family of `rule`.
    pub fn of(rule: &TensionRule) -> Self {
        match rule {
            TensionRule::Constant { .. } => Self::Uniform,
            TensionRule::Polar { .. }
            | TensionRule::Rotational { .. }
            | TensionRule::Aligning { .. } => Self::Cosine,
            TensionRule::LinearGradient { .. } => Self::Gradient,
            TensionRule::ArcGradient { .. } => Self::ArcGradient,
        }
    }
}

/// What a cell's tension rule gives a segment whose centre lies in direction
/// `cos_rel` = cos(theta - phi) from the cell centre, relative to the cell's
/// effective polarity phi. (Working with the cosine avoids an atan2 per segment.)
/// `ArcGradient`, which reads the arc length along the ring
/// ([`arc_gradient_tensions`]), is estimated here by the angle, as for
/// `LinearGradient` (exact on a circle).
pub fn rule_tension(rule: &TensionRule, cos_rel: f64) -> f64 {
    match *rule {
        TensionRule::Constant { gamma } => gamma,
        TensionRule::Polar { gamma0, a }
        | TensionRule::Rotational { gamma0, a }
        | TensionRule::Aligning { gamma0, a, .. } => gamma0 - a * cos_rel,
        TensionRule::LinearGradient { front, rear } | TensionRule::ArcGradient { front, rear } => {
            // |wrap(theta - phi)| = acos(cos(theta - phi)).
            front + (rear - front) * cos_rel.clamp(-1.0, 1.0).acos() / PI
        }
    }
}

/// The polarity angle a rule acts with: the cell's own polarity, or for the
/// rotational rule (Eq. 13) the direction to the cluster centre minus pi/2.
/// Where that direction is undefined (the cell's centroid is its cluster's
/// centre: a cell alone, or the middle of a symmetric cluster) the rotational
/// rule acts with the cell's own polarity too, which the engine keeps at the
/// direction it last had (a shed cell goes on the way it was going).
pub fn effective_polarity(
    rule: &TensionRule,
    polarity: f64,
    cell_centre: DVec2,
    cluster_centre: DVec2,
) -> f64 {
    match rule {
        TensionRule::Rotational { .. } => {
            let to_cluster = cluster_centre - cell_centre;
            let at_centre = to_cluster.length() <= 1e-9 * (1.0 + cell_centre.length());
            if at_centre {
                polarity
            } else {
                to_cluster.y.atan2(to_cluster.x) - 0.5 * PI
            }
        }
        _ => polarity,
    }
}

/// `ArcGradient` on one ring: `out[k]` is the tension of the ring's k-th
/// segment, `front + (rear - front) s / (L / 2)` with s the arc length from
/// the front point to the segment's centre the shorter way round and L the
/// perimeter. The front point is where the ray from `centre` along `dir`
/// leaves the ring (the farthest crossing, for a ring the ray crosses more
/// than once); a ring it misses (a centre outside a concave cell) takes the
/// node farthest along `dir`. `points[k]` is the ring's k-th node, segment k
/// joins nodes k and k + 1 and has length `lengths[k]`.
pub fn arc_gradient_tensions(
    front: f64,
    rear: f64,
    centre: DVec2,
    dir: DVec2,
    points: impl Fn(usize) -> DVec2,
    lengths: &[f64],
    out: &mut Vec<f64>,
) {
    let n = lengths.len();
    out.clear();
    if n == 0 {
        return;
    }
    let perimeter: f64 = lengths.iter().sum();
    // Arc position of the front point from node 0.
    let mut start = 0.0;
    let (mut best_t, mut front_arc) = (f64::NEG_INFINITY, 0.0);
    for (k, &l) in lengths.iter().enumerate() {
        let (a, b) = (points(k) - centre, points((k + 1) % n) - centre);
        let (da, db) = (dir.perp_dot(a), dir.perp_dot(b));
        if (da <= 0.0) != (db <= 0.0) {
            let f = da / (da - db);
            let along = (a + f * (b - a)).dot(dir);
            if along > best_t {
                best_t = along;
                front_arc = start + f * l;
            }
        }
        start += l;
    }
    if best_t == f64::NEG_INFINITY {
        let (mut best, mut arc, mut at) = (f64::NEG_INFINITY, 0.0, 0.0);
        for (k, &l) in lengths.iter().enumerate() {
            let along = (points(k) - centre).dot(dir);
            if along > best {
                best = along;
                at = arc;
            }
            arc += l;
        }
        front_arc = at;
    }
    let half = 0.5 * perimeter;
    let mut start = 0.0;
    for &l in lengths {
        let s = (start + 0.5 * l - front_arc).rem_euclid(perimeter);
        out.push(front + (rear - front) * s.min(perimeter - s) / half);
        start += l;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_arc_gradient_rises_with_the_arc_length_from_the_front() {
        // A 2 x 1 rectangle centred at the origin, polarity +x: the front
        // point is (1, 0), half way along the right side.
        let pts = [
            DVec2::new(1.0, -0.5),
            DVec2::new(1.0, 0.5),
            DVec2::new(-1.0, 0.5),
            DVec2::new(-1.0, -0.5),
        ];
        let lengths = [1.0, 2.0, 1.0, 2.0];
        let mut out = vec![];
        arc_gradient_tensions(
            0.8,
            1.2,
            DVec2::ZERO,
            DVec2::X,
            |k| pts[k],
            &lengths,
            &mut out,
        );
        // Segment centres at arc 0 (front), 1.5 (top), 3 (rear), 1.5 (bottom)
        // from the front; half the perimeter is 3.
        let want = [0.8, 1.0, 1.2, 1.0];
        for (g, w) in out.iter().zip(want) {
            assert!((g - w).abs() < 1e-12, "{out:?}");
        }
        // Turned to +y the front point is the top side's centre.
        arc_gradient_tensions(
            0.8,
            1.2,
            DVec2::ZERO,
            DVec2::Y,
            |k| pts[k],
            &lengths,
            &mut out,
        );
        assert!((out[1] - 0.8).abs() < 1e-12, "{out:?}");
        assert!((out[3] - 1.2).abs() < 1e-12, "{out:?}");
    }
}
