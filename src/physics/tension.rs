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
}

impl TensionFamily {
    /// Every family, in the order the step schedule evaluates them.
    pub const ALL: [Self; 3] = [Self::Uniform, Self::Cosine, Self::Gradient];

    /// The family of `rule`.
    pub fn of(rule: &TensionRule) -> Self {
        match rule {
            TensionRule::Constant { .. } => Self::Uniform,
            TensionRule::Polar { .. }
            | TensionRule::Rotational { .. }
            | TensionRule::Aligning { .. } => Self::Cosine,
            TensionRule::LinearGradient { .. } => Self::Gradient,
        }
    }
}

/// What a cell's tension rule gives a segment whose centre lies in direction
/// `cos_rel` = cos(theta - phi) from the cell centre, relative to the cell's
/// effective polarity phi. (Working with the cosine avoids an atan2 per segment.)
pub fn rule_tension(rule: &TensionRule, cos_rel: f64) -> f64 {
    match *rule {
        TensionRule::Constant { gamma } => gamma,
        TensionRule::Polar { gamma0, a }
        | TensionRule::Rotational { gamma0, a }
        | TensionRule::Aligning { gamma0, a, .. } => gamma0 - a * cos_rel,
        TensionRule::LinearGradient { front, rear } => {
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
