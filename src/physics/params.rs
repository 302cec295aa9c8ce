//! Parameter types of the model (docs/model.md sections 2-4), shared by the kernels,
//! the ECS and the scene format.

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

/// What a number of the model must satisfy to be valid (checked by
/// `scene::validate`, which words the errors).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ValueRule {
    /// Any finite number.
    Finite,
    /// A finite number >= 0.
    NonNegative,
    /// A finite number > 0.
    Positive,
}

impl ValueRule {
    /// Whether `v` satisfies the rule.
    pub fn admits(self, v: f64) -> bool {
        match self {
            Self::Finite => v.is_finite(),
            Self::NonNegative => v.is_finite() && v >= 0.0,
            Self::Positive => v.is_finite() && v > 0.0,
        }
    }

    /// What a valid value is, in the words of the scene errors and the
    /// editor's help: "a finite number > 0".
    pub const fn describe(self) -> &'static str {
        match self {
            Self::Finite => "a finite number",
            Self::NonNegative => "a finite number >= 0",
            Self::Positive => "a finite number > 0",
        }
    }
}

/// One coefficient of [`CellParams`], for the code that treats them all alike
/// (validation, per-cell overrides, the editor). The kernels read the fields
/// directly.
#[derive(Clone, Copy, Debug)]
pub struct Coefficient {
    /// Field name in [`CellParams`], in scene files and in `--set` paths.
    pub name: &'static str,
    /// What a valid value satisfies.
    pub valid: ValueRule,
    /// A valid value, suggested by the help of an error.
    pub example: &'static str,
    /// Label in the editor (the paper's symbol).
    pub label: &'static str,
    /// Change per pixel when the value is dragged in the editor.
    pub drag_speed: f64,
    /// Reads the coefficient from a parameter set.
    pub get: fn(&CellParams) -> f64,
}

/// The table of cell coefficients, the one place they are listed.
/// `cell_coefficients!(generate)` calls the macro `generate!` with one entry per
/// coefficient, in declaration order:
///
/// ```text
/// /// Doc text of the field.
/// name { default: <expr>, valid: <ValueRule variant>, example: "<valid value>",
///        label: "<editor label>", drag_speed: <number> },
/// ```
///
/// This module generates [`CellParams`] (with its `Default`) and
/// [`CellParams::COEFFICIENTS`] from it; `scene::format` generates the optional
/// fields of `CellOverride`. docs/scene-format.md documents the same table.
macro_rules! cell_coefficients {
    ($generate:ident) => {
        $generate! {
            /// Substrate friction per unit length for motion along a segment.
            eta_par { default: 1.0, valid: Positive, example: "1.0", label: "eta_par", drag_speed: 0.01 },
            /// Substrate friction per unit length for motion across a segment.
            eta_perp { default: 1.0, valid: Positive, example: "1.0", label: "eta_perp", drag_speed: 0.01 },
            /// Internal viscosity of a segment against stretching.
            mu { default: 0.0, valid: NonNegative, example: "0.0", label: "mu", drag_speed: 0.01 },
            /// Area stiffness K.
            k { default: 0.0, valid: NonNegative, example: "100.0", label: "K", drag_speed: 1.0 },
            /// Preferred area A0 (also the cell area of a `Cluster` geometry).
            a0 { default: PI, valid: Positive, example: "3.141592653589793", label: "A0", drag_speed: 0.01 },
            /// Perimeter stiffness Kp.
            kp { default: 0.0, valid: NonNegative, example: "0.0", label: "Kp", drag_speed: 0.1 },
            /// Preferred perimeter L0.
            l0 { default: 0.0, valid: NonNegative, example: "0.0", label: "L0", drag_speed: 0.01 },
            /// Bending rigidity kappa.
            kappa { default: 0.0, valid: NonNegative, example: "0.0", label: "kappa", drag_speed: 0.01 },
        }
    };
}
pub(crate) use cell_coefficients;

/// Generates [`CellParams`] and its descriptors from the `cell_coefficients` table.
macro_rules! define_cell_params {
    ($(
        $(#[doc = $doc:literal])+
        $name:ident {
            default: $default:expr,
            valid: $valid:ident,
            example: $example:literal,
            label: $label:literal,
            drag_speed: $drag_speed:literal $(,)?
        }
    ),+ $(,)?) => {
        /// Mechanical and friction coefficients of one cell, after the scene's global
        /// defaults and per-cell overrides are resolved.
        #[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
        #[serde(default, deny_unknown_fields)]
        pub struct CellParams {
            $(
                $(#[doc = $doc])+
                pub $name: f64,
            )+
        }

        impl Default for CellParams {
            /// The paper's units: eta = 1, A0 = pi (radius 1), everything else off.
            fn default() -> Self {
                Self {
                    $($name: $default,)+
                }
            }
        }

        impl CellParams {
            /// Every coefficient, in declaration order (friction, area, perimeter,
            /// bending).
            pub const COEFFICIENTS: &[Coefficient] = &[
                $(Coefficient {
                    name: stringify!($name),
                    valid: ValueRule::$valid,
                    example: $example,
                    label: $label,
                    drag_speed: $drag_speed,
                    get: |p| p.$name,
                },)+
            ];
        }
    };
}
cell_coefficients!(define_cell_params);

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
    /// Tension rising linearly with the arc length from the front point (where
    /// the ray from the cell centre along the polarity meets the surface),
    /// the shorter way round, to the rear half a perimeter away: the other
    /// reading of Fig. S2's "constantly increased along the surface".
    ArcGradient {
        /// Tension at the front point.
        front: f64,
        /// Tension half a perimeter from it.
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
            Self::Polar { .. }
                | Self::LinearGradient { .. }
                | Self::ArcGradient { .. }
                | Self::Aligning { .. }
        )
    }

    /// Whether the rule needs the centre of the cell's cluster.
    pub fn uses_cluster_centre(&self) -> bool {
        matches!(self, Self::Rotational { .. })
    }

    /// The numbers of the active variant with their fields, in declaration order,
    /// for the code that treats them alike (validation, the editor).
    pub fn fields(&self) -> Vec<(TensionField, f64)> {
        const fn field(
            name: &'static str,
            valid: ValueRule,
            example: &'static str,
        ) -> TensionField {
            TensionField {
                name,
                valid,
                example,
            }
        }
        const GAMMA: TensionField = field("gamma", ValueRule::Finite, "1.0");
        const GAMMA0: TensionField = field("gamma0", ValueRule::Finite, "1.0");
        const A: TensionField = field("a", ValueRule::Finite, "0.1");
        const FRONT: TensionField = field("front", ValueRule::Finite, "0.8");
        const REAR: TensionField = field("rear", ValueRule::Finite, "1.2");
        const TAU: TensionField = field("tau", ValueRule::Positive, "1.0");
        const NOISE: TensionField = field("noise", ValueRule::NonNegative, "0.0");
        match *self {
            Self::Constant { gamma } => vec![(GAMMA, gamma)],
            Self::Polar { gamma0, a } | Self::Rotational { gamma0, a } => {
                vec![(GAMMA0, gamma0), (A, a)]
            }
            Self::LinearGradient { front, rear } | Self::ArcGradient { front, rear } => {
                vec![(FRONT, front), (REAR, rear)]
            }
            Self::Aligning {
                gamma0,
                a,
                tau,
                noise,
            } => vec![(GAMMA0, gamma0), (A, a), (TAU, tau), (NOISE, noise)],
        }
    }
}

/// One number of a [`TensionRule`] variant, as [`TensionRule::fields`] lists it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TensionField {
    /// Field name in the variant, in scene files and in `--set` paths.
    pub name: &'static str,
    /// What a valid value satisfies.
    pub valid: ValueRule,
    /// A valid value, suggested by the help of an error.
    pub example: &'static str,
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

impl InnerTension {
    /// The gamma_b of a fixed convention and how many sides contribute it
    /// (`Total`: 1, `PerSide`: 2); None for `SumOfRules`.
    pub fn fixed(self) -> Option<(f64, f64)> {
        match self {
            Self::SumOfRules => None,
            Self::Total { gamma_b } => Some((gamma_b, 1.0)),
            Self::PerSide { gamma_b } => Some((gamma_b, 2.0)),
        }
    }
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

/// How free surfaces that come close interact, and how cells attach,
/// detach and exchange neighbours (docs/model.md sections 12 and 13). The
/// defaults switch all of it on, so that cells drawn apart can meet, stick
/// and part without their surfaces crossing; a zero switches each rule off.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Contact {
    /// Distance below which parts of free surfaces repel (length); 0
    /// switches the repulsion and attachment off.
    pub range: f64,
    /// Stiffness of the repulsion: the force on a node per unit depth inside
    /// the range, for each free segment it faces (force per length).
    pub stiffness: f64,
    /// Free surfaces of two cells closer than this merge into one shared
    /// boundary (length, at most `range`); 0 switches attachment off.
    pub attach_distance: f64,
    /// A common boundary of two cells that reaches the free surface and is
    /// shorter than this in total splits into two free surfaces (length,
    /// above the remeshing `l_short`); 0 switches detachment off.
    pub detach_length: f64,
    /// Length of the shared segment that resolves a junction of four or more
    /// boundaries, as a multiple of the remeshing `l_short` (> 1, so that
    /// remeshing does not collapse it straight back); 0 switches neighbour
    /// exchange off.
    pub exchange_ratio: f64,
}

impl Default for Contact {
    fn default() -> Self {
        Self {
            range: 0.1,
            stiffness: 5.0,
            attach_distance: 0.1,
            detach_length: 0.2,
            exchange_ratio: 1.5,
        }
    }
}

impl Contact {
    /// Whether free surfaces repel.
    pub fn repels(&self) -> bool {
        self.range > 0.0 && self.stiffness > 0.0
    }

    /// Whether free surfaces of different cells attach.
    pub fn attaches(&self) -> bool {
        self.attach_distance > 0.0 && self.range > 0.0
    }

    /// Whether short common boundaries detach.
    pub fn detaches(&self) -> bool {
        self.detach_length > 0.0
    }

    /// Whether junctions of four or more boundaries are resolved.
    pub fn exchanges(&self) -> bool {
        self.exchange_ratio > 0.0
    }

    /// Whether any adhesion event (attachment, detachment, exchange) is on.
    pub fn has_events(&self) -> bool {
        self.attaches() || self.detaches() || self.exchanges()
    }

    /// Whether the contact candidates are needed (for repulsion or attachment).
    pub fn finds_pairs(&self) -> bool {
        self.repels() || self.attaches()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coefficients_name_and_read_every_field() {
        let p = CellParams {
            eta_par: 1.5,
            eta_perp: 2.5,
            mu: 3.5,
            k: 4.5,
            a0: 5.5,
            kp: 6.5,
            l0: 7.5,
            kappa: 8.5,
        };
        let json = serde_json::to_value(p).unwrap();
        let fields = json.as_object().unwrap();
        assert_eq!(fields.len(), CellParams::COEFFICIENTS.len());
        for c in CellParams::COEFFICIENTS {
            assert_eq!(fields[c.name].as_f64(), Some((c.get)(&p)), "{}", c.name);
        }
    }

    #[test]
    fn tension_fields_name_and_read_every_field() {
        let rules = [
            TensionRule::Constant { gamma: 1.5 },
            TensionRule::Polar {
                gamma0: 1.5,
                a: 2.5,
            },
            TensionRule::Rotational {
                gamma0: 1.5,
                a: 2.5,
            },
            TensionRule::LinearGradient {
                front: 1.5,
                rear: 2.5,
            },
            TensionRule::Aligning {
                gamma0: 1.5,
                a: 2.5,
                tau: 3.5,
                noise: 4.5,
            },
        ];
        for rule in rules {
            let json = serde_json::to_value(rule).unwrap();
            let (variant, fields) = json.as_object().unwrap().iter().next().unwrap();
            let fields = fields.as_object().unwrap();
            let listed = rule.fields();
            assert_eq!(fields.len(), listed.len(), "{variant}");
            for (f, v) in listed {
                assert_eq!(fields[f.name].as_f64(), Some(v), "{variant}.{}", f.name);
            }
        }
    }
}

/// Remeshing lengths (docs/model.md section 5): a segment longer than `l_long` is split
/// at its midpoint, one shorter than `l_short` collapses to its midpoint.
/// Valid only with `0 < l_short` and `l_long > 2 l_short`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Remesh {
    /// Split threshold.
    pub l_long: f64,
    /// Merge threshold.
    pub l_short: f64,
}
