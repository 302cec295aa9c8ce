//! Parameter types of the model (docs/model.md sections 2-4), shared by the kernels,
//! the ECS and the scene format.

use serde::{Deserialize, Serialize};

/// Mechanical and friction coefficients of one cell, after the scene's global
/// defaults and per-cell overrides are resolved.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CellParams {
    /// Substrate friction per unit length for motion along a segment.
    pub eta_par: f64,
    /// Substrate friction per unit length for motion across a segment.
    pub eta_perp: f64,
    /// Internal viscosity of a segment against stretching.
    pub mu: f64,
    /// Area stiffness K.
    pub k: f64,
    /// Preferred area A0.
    pub a0: f64,
    /// Perimeter stiffness Kp.
    pub kp: f64,
    /// Preferred perimeter L0.
    pub l0: f64,
    /// Bending rigidity kappa.
    pub kappa: f64,
}

impl Default for CellParams {
    /// The paper's units: eta = 1, A0 = pi (radius 1), everything else off.
    fn default() -> Self {
        Self {
            eta_par: 1.0,
            eta_perp: 1.0,
            mu: 0.0,
            k: 0.0,
            a0: std::f64::consts::PI,
            kp: 0.0,
            l0: 0.0,
            kappa: 0.0,
        }
    }
}

/// How a cell's surface tension gamma-hat depends on where a segment sits on the cell
/// (docs/model.md section 4). Angles are in radians; the polarity angle is per cell state.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum TensionRule {
    /// gamma everywhere (Fig. 1C).
    Constant {
        /// Tension per unit length.
        gamma: f64,
    },
    /// gamma0 - a cos(theta - phi), phi the cell's polarity (Eq. 4).
    Polar {
        /// Mean tension.
        gamma0: f64,
        /// Polarity strength.
        a: f64,
    },
    /// Eq. 13: the polar rule with phi = (direction to the cluster centre) - pi/2,
    /// which makes a cluster turn counter-clockwise.
    Rotational {
        /// Mean tension.
        gamma0: f64,
        /// Polarity strength.
        a: f64,
    },
    /// Tension rising linearly with the angle from the polarity, front to rear (Fig. S2).
    LinearGradient {
        /// Tension at the front (theta = phi).
        front: f64,
        /// Tension at the rear (theta = phi + pi).
        rear: f64,
    },
    /// The polar rule whose polarity relaxes to the cell's velocity direction
    /// (velocity alignment, Sec. 3.7): dphi/dt = -sin(phi - angle(V)) / tau + noise.
    Aligning {
        /// Mean tension.
        gamma0: f64,
        /// Polarity strength.
        a: f64,
        /// Relaxation time of the polarity.
        tau: f64,
        /// Rotational diffusion coefficient of the polarity (0 for none).
        noise: f64,
    },
}

impl TensionRule {
    /// Whether the rule reads the cell's polarity angle.
    pub fn uses_polarity(&self) -> bool {
        matches!(
            self,
            Self::Polar { .. } | Self::LinearGradient { .. } | Self::Aligning { .. }
        )
    }

    /// Whether the rule needs the centre of the cell's cluster.
    pub fn uses_cluster_centre(&self) -> bool {
        matches!(self, Self::Rotational { .. })
    }
}

/// What tension a segment shared by two cells carries (docs/model.md section 4: the
/// paper's gamma_b is ambiguous, so the convention is explicit).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum InnerTension {
    /// The sum of what each cell's tension rule gives the segment.
    #[default]
    SumOfRules,
    /// A fixed total tension gamma_b on every shared segment.
    Total {
        /// Total tension of an inner boundary.
        gamma_b: f64,
    },
    /// Each of the two cells contributes gamma_b, so the total is 2 gamma_b.
    PerSide {
        /// What each side contributes.
        gamma_b: f64,
    },
}

/// Two parallel walls at y = +-d (Sec. 3.4): a node beyond a wall feels a constant
/// force w back towards the channel.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Walls {
    /// Half distance between the walls.
    pub d: f64,
    /// Strength of the wall potential (force on a node beyond a wall).
    #[serde(default = "default_wall_strength")]
    pub w: f64,
}

fn default_wall_strength() -> f64 {
    1.0
}
