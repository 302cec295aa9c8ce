//! The tension rules (gamma-hat, MODEL.md section 4): per-segment surface tension
//! from where each segment sits on its cell(s).

use super::geometry::{CellGeometry, SegmentGeometry};
use super::mesh::{NO_CELL, Topology};
use super::params::{InnerTension, TensionRule};
use glam::DVec2;
use std::f64::consts::PI;

/// What a cell's tension rule gives a segment whose centre sits at angle `theta`
/// (from the cell centre, radians) when the cell's effective polarity is `phi`.
pub fn rule_tension(rule: &TensionRule, theta: f64, phi: f64) -> f64 {
    match *rule {
        TensionRule::Constant { gamma } => gamma,
        TensionRule::Polar { gamma0, a }
        | TensionRule::Rotational { gamma0, a }
        | TensionRule::Aligning { gamma0, a, .. } => gamma0 - a * (theta - phi).cos(),
        TensionRule::LinearGradient { front, rear } => {
            front + (rear - front) * wrap_angle(theta - phi).abs() / PI
        }
    }
}

/// Wraps an angle into (-pi, pi].
pub fn wrap_angle(angle: f64) -> f64 {
    let wrapped = (angle + PI).rem_euclid(2.0 * PI) - PI;
    if wrapped <= -PI {
        wrapped + 2.0 * PI
    } else {
        wrapped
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
    /// Effective polarity angle of each cell (see [`effective_polarity`]).
    pub phi: &'a [f64],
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
        rule_tension(&inputs.rules[c], d.y.atan2(d.x), inputs.phi[c])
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
