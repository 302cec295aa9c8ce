//! The tension rules (gamma-hat, docs/model.md section 4): per-segment surface tension
//! from where each segment sits on its cell(s).

use super::geometry::{CellGeometry, SegmentGeometry};
use super::mesh::{NO_CELL, Topology};
use super::params::{InnerTension, TensionRule};
use glam::DVec2;
use std::f64::consts::PI;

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
pub fn effective_polarity(
    rule: &TensionRule,
    polarity: f64,
    cell_centre: DVec2,
    cluster_centre: DVec2,
) -> f64 {
    match rule {
        TensionRule::Rotational { .. } => {
            let to_cluster = cluster_centre - cell_centre;
            to_cluster.y.atan2(to_cluster.x) - 0.5 * PI
        }
        _ => polarity,
    }
}

/// Everything the tension rules read, per cell.
pub struct TensionInputs<'a> {
    /// Tension rule of each cell.
    pub rules: &'a [TensionRule],
    /// Unit vector of each cell's effective polarity (see [`effective_polarity`]).
    pub polarity_dir: &'a [DVec2],
    /// Convention for segments shared by two cells.
    pub inner: InnerTension,
}

/// Computes gamma-hat for every segment. A segment shared by two cells gets the
/// sum of what each side contributes, or the fixed inner tension of the scene.
pub fn segment_tensions(
    topo: &Topology,
    segs: &SegmentGeometry,
    cells: &CellGeometry,
    inputs: &TensionInputs,
    gamma: &mut Vec<f64>,
) {
    gamma.clear();
    gamma.resize(topo.segments.len(), 0.0);
    let side_value = |c: u32, s: usize| {
        let c = c as usize;
        let d = segs.centre[s] - cells.centroid[c];
        let cos_rel = d.dot(inputs.polarity_dir[c]) / d.length();
        rule_tension(&inputs.rules[c], cos_rel)
    };
    for (s, g) in gamma.iter_mut().enumerate() {
        let [c0, c1] = topo.segment_cells[s];
        let shared = c0 != NO_CELL && c1 != NO_CELL;
        *g = match (shared, inputs.inner) {
            (true, InnerTension::Total { gamma_b }) => gamma_b,
            (true, InnerTension::PerSide { gamma_b }) => 2.0 * gamma_b,
            _ => [c0, c1]
                .into_iter()
                .filter(|&c| c != NO_CELL)
                .map(|c| side_value(c, s))
                .sum(),
        };
    }
}
