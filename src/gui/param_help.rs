//! What each parameter the editor lets you change means: a plain-language
//! label, what it does physically and why one would change it, its unit and
//! the values scene validation accepts. The inspector shows it as tooltips
//! and beside the paper's symbols ("K (area stiffness)").
//!
//! **Keys.** A parameter is named by its dotted scene path ([`key`]): list
//! indices are dropped (`boundary_tensions[2].gamma_b` ->
//! `boundary_tensions.gamma_b`), and so are enum variant names
//! (`tension.Polar.a` -> `tension.a`). A per-cell override has the help of
//! the scene value it overrides: `cells[i].<coefficient>` that of
//! `params.<coefficient>`, `cells[i].tension.<field>` and
//! `kinds[k].tension.<field>` that of `tension.<field>`, `cells[i].polarity`
//! that of `polarity`. Every other path is looked up as it is, so the same
//! field name in two sections (`inner_tension.gamma_b`,
//! `boundary_tensions.gamma_b`) has two entries.
//!
//! **Units.** The model is non-dimensional (docs/model.md section 1): lengths
//! in units of sqrt(A0/pi) (the radius of the reference cell), forces, times
//! and energies (= force·length) in the units that make the reference area
//! stiffness and the substrate friction 1. The units below name which of
//! them a parameter carries, as its term of the energy or of the dissipation
//! fixes it; angles are in radians.
//!
//! **Ranges.** Where validation checks a value by a [`ValueRule`] alone, the
//! range is that rule's own wording ([`ValueRule::describe`], the one the
//! scene errors use), read from [`CellParams::COEFFICIENTS`] and
//! [`TensionRule::fields`] for the coefficients and tension fields; the
//! checks against other values (`scene::validate`, the contact resolution of
//! `scene::build`) are worded after it.

use std::sync::LazyLock;

use crate::physics::params::{CellParams, TensionRule, ValueRule};
use crate::scene::Integrator;
use crate::scene::build::MAX_RANGE_PER_SEGMENT;

/// Help for one editable parameter.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ParamHelp {
    /// A plain-language label, e.g. "area stiffness" (the inspector shows
    /// it beside the paper's symbol).
    pub plain: &'static str,
    /// What the parameter does physically and why one would change it.
    pub meaning: &'static str,
    /// Its unit in the model's non-dimensional units, e.g. "force/length³".
    pub unit: &'static str,
    /// The values scene validation accepts, e.g. "a finite number >= 0".
    pub range: &'static str,
}

/// Help for the parameter at the dotted scene path `path` (normalised by
/// [`key`]), e.g. `params.kp`, `cells[3].mu`, `tension.a`,
/// `boundary_tensions[2].gamma_b`, `contact.range`; None for a path without
/// help.
pub fn help(path: &str) -> Option<&'static ParamHelp> {
    let key = key(path);
    let table: &'static [(&'static str, ParamHelp)] = &HELP;
    table.iter().find(|(k, _)| *k == key).map(|(_, h)| h)
}

/// The tooltip of the parameter at `path`: its meaning, then "unit: ...",
/// then "valid: ...", one per line.
pub fn tooltip(path: &str) -> Option<String> {
    help(path).map(|h| format!("{}\nunit: {}\nvalid: {}", h.meaning, h.unit, h.range))
}

/// The key [`help`] looks `path` up by (see the module documentation):
/// indices and variant names dropped, per-cell and per-kind overrides
/// mapped to the scene value they override.
pub fn key(path: &str) -> String {
    let mut plain = String::with_capacity(path.len());
    let mut depth = 0usize;
    for ch in path.chars() {
        match ch {
            '[' => depth += 1,
            ']' => depth = depth.saturating_sub(1),
            _ if depth == 0 => plain.push(ch),
            _ => {}
        }
    }
    let parts: Vec<&str> = plain
        .split('.')
        .map(str::trim)
        .filter(|p| !p.is_empty() && !p.starts_with(|c: char| c.is_ascii_uppercase()))
        .collect();
    match parts.as_slice() {
        ["cells", name] if CellParams::COEFFICIENTS.iter().any(|c| c.name == *name) => {
            format!("params.{name}")
        }
        ["cells" | "kinds", "tension", field] => format!("tension.{field}"),
        ["cells", "polarity"] => "polarity".to_string(),
        _ => parts.join("."),
    }
}

/// Where the valid range of an entry comes from.
enum Valid {
    /// The rule of the coefficient of this name in [`CellParams::COEFFICIENTS`].
    Coefficient(&'static str),
    /// The rule of the tension field of this name in [`TensionRule::fields`].
    TensionField(&'static str),
    /// A rule validation checks the value by, and nothing else.
    Rule(ValueRule),
    /// A rule, and checks against other values, worded after them.
    RuleAnd(ValueRule, fn() -> String),
}

impl Valid {
    /// The rule the value is checked by on its own.
    fn rule(&self) -> ValueRule {
        match *self {
            Self::Coefficient(name) => {
                CellParams::COEFFICIENTS
                    .iter()
                    .find(|c| c.name == name)
                    .unwrap_or_else(|| panic!("no coefficient `{name}`"))
                    .valid
            }
            Self::TensionField(name) => {
                every_tension_rule()
                    .iter()
                    .flat_map(TensionRule::fields)
                    .find(|(f, _)| f.name == name)
                    .unwrap_or_else(|| panic!("no tension field `{name}`"))
                    .0
                    .valid
            }
            Self::Rule(rule) | Self::RuleAnd(rule, _) => rule,
        }
    }

    /// The range text.
    fn describe(&self) -> &'static str {
        match self {
            Self::RuleAnd(rule, more) => {
                // Built once, for the table that lives as long as the program.
                let text = format!("{}; {}", rule.describe(), more());
                Box::leak(text.into_boxed_str())
            }
            other => other.rule().describe(),
        }
    }
}

/// One rule of each variant, so that the fields of every variant are known.
fn every_tension_rule() -> [TensionRule; 6] {
    let rules = [
        TensionRule::Constant { gamma: 1.0 },
        TensionRule::Polar {
            gamma0: 1.0,
            a: 0.1,
        },
        TensionRule::Rotational {
            gamma0: 1.0,
            a: 0.1,
        },
        TensionRule::LinearGradient {
            front: 0.8,
            rear: 1.2,
        },
        TensionRule::ArcGradient {
            front: 0.8,
            rear: 1.2,
        },
        TensionRule::Aligning {
            gamma0: 1.0,
            a: 0.1,
            tau: 1.0,
            noise: 0.0,
        },
    ];
    // A new variant stops this match from compiling: list it above as well.
    for rule in &rules {
        match rule {
            TensionRule::Constant { .. }
            | TensionRule::Polar { .. }
            | TensionRule::Rotational { .. }
            | TensionRule::LinearGradient { .. }
            | TensionRule::ArcGradient { .. }
            | TensionRule::Aligning { .. } => {}
        }
    }
    rules
}

/// One parameter's help as written here, before its range is worded.
struct Entry {
    key: &'static str,
    plain: &'static str,
    meaning: &'static str,
    unit: &'static str,
    valid: Valid,
}

const FRICTION: &str = "force·time/length²";
const TENSION: &str = "force (energy per length)";

/// Every parameter with help, keyed as [`key`] normalises paths.
const ENTRIES: &[Entry] = &[
    // Coefficients of every cell (docs/model.md sections 2 and 3).
    Entry {
        key: "params.eta_par",
        plain: "friction along the membrane",
        meaning: "Substrate friction per unit length of membrane moving along itself, as the \
            cortical flow does. With eta_perp it sets how fast everything moves (the paper's \
            eta = 1 is the unit of time): with mu = 0, halving both doubles every speed.",
        unit: FRICTION,
        valid: Valid::Coefficient("eta_par"),
    },
    Entry {
        key: "params.eta_perp",
        plain: "friction across the membrane",
        meaning: "Substrate friction per unit length of membrane moving across itself, as it \
            does when the outline advances or retracts. Raising it above eta_par makes shape \
            changes slower than the flow along the surface.",
        unit: FRICTION,
        valid: Valid::Coefficient("eta_perp"),
    },
    Entry {
        key: "params.mu",
        plain: "membrane viscosity",
        meaning: "Internal viscosity of each segment against stretching and compression, which \
            resists the surface flow that drives migration: a round cell moves at \
            a / (eta R (1 + 2 mu / (eta R²))) (Eq. 5). 0 switches it off.",
        unit: "force·time",
        valid: Valid::Coefficient("mu"),
    },
    Entry {
        key: "params.k",
        plain: "area stiffness",
        meaning: "How strongly each cell holds its area at A0, with energy K/2 (A - A0)². \
            Large values (the paper's 100) keep the area close to A0; 0 lets the tension \
            shrink them.",
        unit: "force/length³",
        valid: Valid::Coefficient("k"),
    },
    Entry {
        key: "params.a0",
        plain: "preferred area",
        meaning: "The area the area stiffness pulls each cell towards, and the cell area of a \
            Cluster geometry. The default pi is a round cell of radius 1, the unit of length.",
        unit: "length²",
        valid: Valid::Coefficient("a0"),
    },
    Entry {
        key: "params.kp",
        plain: "perimeter stiffness",
        meaning: "How strongly each cell holds its perimeter at L0, with energy Kp/2 (L - L0)². \
            With an L0 longer than a circle's it keeps cells elongated (Fig. 2D); 0 switches \
            it off.",
        unit: "force/length",
        valid: Valid::Coefficient("kp"),
    },
    Entry {
        key: "params.l0",
        plain: "preferred perimeter",
        meaning: "The perimeter the perimeter stiffness pulls each cell towards (read only when \
            Kp > 0). Above the circle's 2 sqrt(pi A0) the cell must elongate to reach it.",
        unit: "length",
        valid: Valid::Coefficient("l0"),
    },
    Entry {
        key: "params.kappa",
        plain: "bending rigidity",
        meaning: "Resistance of the membrane to bending: two consecutive segments cost \
            2 kappa (1 - cos of the angle between them) / (their total length). It rounds off \
            sharp corners of the outline; 0 switches it off.",
        unit: "force·length²",
        valid: Valid::Coefficient("kappa"),
    },
    // Fields of the tension rules (docs/model.md section 4).
    Entry {
        key: "tension.gamma",
        plain: "surface tension",
        meaning: "Tension of the free membrane, the same all around the cell (Constant rule). \
            It pulls the outline inwards: without an area stiffness the cell shrinks \
            (Fig. 1C).",
        unit: TENSION,
        valid: Valid::TensionField("gamma"),
    },
    Entry {
        key: "tension.gamma0",
        plain: "mean surface tension",
        meaning: "Mean tension of the free membrane of the polar, rotational and aligning \
            rules, gamma0 - a cos(theta - phi). It sets how hard the outline contracts; the \
            speed of a round cell depends on a, not on gamma0 (Eq. 5).",
        unit: TENSION,
        valid: Valid::TensionField("gamma0"),
    },
    Entry {
        key: "tension.a",
        plain: "polarity strength",
        meaning: "How far the tension falls below gamma0 at the front and rises above it at \
            the rear. The difference drives a cortical flow from front to rear that moves the \
            cell along its polarity at about a / (eta R) (Eq. 5); a negative value reverses \
            it.",
        unit: TENSION,
        valid: Valid::TensionField("a"),
    },
    Entry {
        key: "tension.front",
        plain: "tension at the front",
        meaning: "Tension of the membrane at the front (theta = phi) of the gradient rules, \
            from which it changes linearly with the angle (LinearGradient) or with the arc \
            length along the surface (ArcGradient) to the rear's value. Below the rear value \
            the cell migrates along its polarity (Fig. S2: 0.8 and 1.2).",
        unit: TENSION,
        valid: Valid::TensionField("front"),
    },
    Entry {
        key: "tension.rear",
        plain: "tension at the rear",
        meaning: "Tension of the membrane at the rear (theta = phi + pi, or half a perimeter \
            from the front) of the gradient rules. The larger it is than the front's, the \
            faster the cell migrates.",
        unit: TENSION,
        valid: Valid::TensionField("rear"),
    },
    Entry {
        key: "tension.tau",
        plain: "polarity alignment time",
        meaning: "How fast the polarity of the aligning rule turns towards the cell's \
            velocity: dphi/dt = -sin(phi - angle(V)) / tau. A shorter time makes cells follow \
            their own motion sooner, so that neighbours align into collective migration or \
            rotation.",
        unit: "time",
        valid: Valid::TensionField("tau"),
    },
    Entry {
        key: "tension.noise",
        plain: "polarity noise",
        meaning: "Rotational diffusion coefficient D of the aligning rule's polarity: each step \
            turns it by sqrt(2 D dt) times a standard normal number drawn from the scene's \
            seed. 0 keeps the polarities deterministic; larger values make cells wander.",
        unit: "rad²/time",
        valid: Valid::TensionField("noise"),
    },
    Entry {
        key: "polarity",
        plain: "polarity angle",
        meaning: "The direction a cell is polarised towards (0 = +x, counter-clockwise \
            positive; angles 2 pi apart are the same): the front of the polar, gradient and \
            aligning rules, where the tension is lowest, so the cell migrates this way.",
        unit: "rad",
        valid: Valid::Rule(ValueRule::Finite),
    },
    // Boundaries shared by two cells (docs/model.md sections 4 and 14).
    Entry {
        key: "inner_tension.gamma_b",
        plain: "cell-cell boundary tension",
        meaning: "Tension of the boundaries shared by two cells: Total gives a boundary \
            gamma_b, PerSide 2 gamma_b. Below the sum of the two free tensions it replaces, \
            contact lowers the energy and cells adhere; raised (PerSide) it slows a rotating \
            cluster (Fig. 5C).",
        unit: TENSION,
        valid: Valid::Rule(ValueRule::Finite),
    },
    Entry {
        key: "boundary_tensions.gamma_b",
        plain: "boundary tension of a pair of kinds",
        meaning: "The gamma_b of the boundaries between cells of these two kinds, in place of \
            the scene's inner tension (Total: the boundary's tension, PerSide: half of it). \
            Cheaper boundaries within a kind than between kinds make the cells sort out.",
        unit: TENSION,
        valid: Valid::RuleAnd(ValueRule::Finite, || {
            "needs inner_tension Total or PerSide (not SumOfRules)".to_string()
        }),
    },
    // Channel walls (Sec. 3.4).
    Entry {
        key: "walls.d",
        plain: "half channel width",
        meaning: "The walls stand at y = +d and y = -d, and a cell between them is squeezed \
            into a stadium. A narrower channel makes a polar cell migrate faster (Eq. 6).",
        unit: "length",
        valid: Valid::Rule(ValueRule::Positive),
    },
    Entry {
        key: "walls.w",
        plain: "wall force",
        meaning: "The constant force pushing a node beyond a wall back into the channel (the \
            paper's 1). Raise it if cells push through the walls; 0 makes them inert.",
        unit: "force",
        valid: Valid::Rule(ValueRule::NonNegative),
    },
    // Remeshing (docs/model.md section 5).
    Entry {
        key: "remesh.l_long",
        plain: "longest segment",
        meaning: "After each step a segment longer than this is split at its midpoint. With \
            l_short it sets the resolution of the outline: shorter segments are more accurate \
            but cost more nodes and a smaller stable time step.",
        unit: "length",
        valid: Valid::RuleAnd(ValueRule::Positive, || {
            "above 2 × remesh.l_short (the halves of a split segment must not be merged \
             straight back)"
                .to_string()
        }),
    },
    Entry {
        key: "remesh.l_short",
        plain: "shortest segment",
        meaning: "After each step a segment shorter than this collapses to its midpoint. The \
            explicit step is stable only below about eta l_short² / (6 gamma), so a smaller \
            l_short needs a smaller dt.",
        unit: "length",
        valid: Valid::RuleAnd(ValueRule::Positive, || {
            "below remesh.l_long / 2; below contact.detach_length while detachment is on"
                .to_string()
        }),
    },
    // Contact, attachment, detachment, neighbour exchange (docs/model.md
    // sections 12 and 13).
    Entry {
        key: "contact.range",
        plain: "contact range",
        meaning: "Parts of free surfaces closer than this repel, so that cells meeting (or one \
            folding back on itself) do not pass through each other. 0 switches repulsion and \
            attachment off.",
        unit: "length",
        valid: Valid::RuleAnd(ValueRule::NonNegative, || {
            format!(
                "0 (off) or at least contact.attach_distance; at most \
                 {MAX_RANGE_PER_SEGMENT} times the mean segment length of the scene's geometry"
            )
        }),
    },
    Entry {
        key: "contact.stiffness",
        plain: "contact stiffness",
        meaning: "Force on a node per unit depth inside the contact range, for each free \
            segment it faces (energy k/2 (range - distance)²). Raise it if surfaces still \
            cross; the explicit step needs a dt below eta l / (6 k).",
        unit: "force/length",
        valid: Valid::Rule(ValueRule::NonNegative),
    },
    Entry {
        key: "contact.attach_distance",
        plain: "attachment distance",
        meaning: "Free surfaces of two cells closer than this merge into one shared boundary, \
            which then carries the inner tension: cells that meet stick. 0 switches \
            attachment off, so that meeting cells only repel.",
        unit: "length",
        valid: Valid::RuleAnd(ValueRule::NonNegative, || {
            "at most contact.range while the range is above 0".to_string()
        }),
    },
    Entry {
        key: "contact.detach_length",
        plain: "detachment length",
        meaning: "A common boundary of two cells that reaches the free surface and is shorter \
            than this in total splits into two free surfaces, so that cells can part. 0 \
            switches detachment off.",
        unit: "length",
        valid: Valid::RuleAnd(ValueRule::NonNegative, || {
            "0 (off) or above remesh.l_short when the scene remeshes".to_string()
        }),
    },
    Entry {
        key: "contact.exchange_ratio",
        plain: "neighbour-exchange segment",
        meaning: "A junction of four or more boundaries splits into two three-way junctions \
            joined by a new segment this many times remesh.l_short long, so that cells can \
            exchange neighbours. 0 switches it off and keeps four-way junctions, as the \
            paper's clusters do.",
        unit: "multiple of remesh.l_short (dimensionless)",
        valid: Valid::RuleAnd(ValueRule::NonNegative, || "0 (off) or above 1".to_string()),
    },
    // Time stepping and sampling.
    Entry {
        key: "integrator.dt",
        plain: "time step",
        meaning: "The integrator's time step (with an adaptive tolerance, only its first). \
            Explicit Euler is stable only below about eta l_short² / (6 gamma), 2.4e-3 at the \
            paper's values. Smaller steps are more accurate and slower; the implicit method stays \
            stable at larger ones.",
        unit: "time",
        valid: Valid::RuleAnd(ValueRule::Positive, || {
            format!(
                "below twice the run's length (run.t_end - run.start_time) when that is above \
                 0 and the scene does not continue a saved run; left at {:e} while \
                 integrator.accuracy is set",
                Integrator::default().dt
            )
        }),
    },
    Entry {
        key: "integrator.tolerance",
        plain: "adaptive step tolerance",
        meaning: "The largest local error per step that adaptive step doubling allows; it then \
            chooses dt itself. Smaller values make runs more accurate and slower.",
        unit: "length",
        valid: Valid::RuleAnd(ValueRule::Positive, || {
            "not together with integrator.accuracy".to_string()
        }),
    },
    Entry {
        key: "run.sample_interval",
        plain: "sample interval",
        meaning: "Time between recorded samples (the time series, the plots, the measured \
            speeds). Shorter intervals give finer plots and more output; the motion itself \
            does not change.",
        unit: "time",
        valid: Valid::Rule(ValueRule::Positive),
    },
];

/// The help of [`ENTRIES`] with their ranges worded.
static HELP: LazyLock<Vec<(&'static str, ParamHelp)>> = LazyLock::new(|| {
    ENTRIES
        .iter()
        .map(|e| {
            let help = ParamHelp {
                plain: e.plain,
                meaning: e.meaning,
                unit: e.unit,
                range: e.valid.describe(),
            };
            (e.key, help)
        })
        .collect()
});

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::params::{InnerTension, Walls};
    use crate::scene::{BoundaryTension, CellKind, Scene, default_scene};

    /// Every path the inspector edits (src/gui/inspector.rs), besides the
    /// coefficients and tension fields the tests below iterate.
    const INSPECTOR_PATHS: &[&str] = &[
        "polarity",
        "cells[0].polarity",
        "inner_tension.gamma_b",
        "boundary_tensions[0].gamma_b",
        "boundary_tensions[12].gamma_b",
        "walls.d",
        "walls.w",
        "remesh.l_long",
        "remesh.l_short",
        "contact.range",
        "contact.stiffness",
        "contact.attach_distance",
        "contact.detach_length",
        "contact.exchange_ratio",
        "integrator.dt",
        "integrator.tolerance",
        "run.sample_interval",
    ];

    #[test]
    fn every_inspector_path_has_help() {
        for path in INSPECTOR_PATHS {
            let h = help(path).unwrap_or_else(|| panic!("no help for `{path}`"));
            for (what, text) in [
                ("plain", h.plain),
                ("meaning", h.meaning),
                ("unit", h.unit),
                ("range", h.range),
            ] {
                assert!(!text.trim().is_empty(), "`{path}`: empty {what}");
            }
        }
    }

    #[test]
    fn every_coefficient_has_help_with_its_rule() {
        for c in CellParams::COEFFICIENTS {
            for path in [format!("params.{}", c.name), format!("cells[3].{}", c.name)] {
                let h = help(&path).unwrap_or_else(|| panic!("no help for `{path}`"));
                assert_eq!(h.range, c.valid.describe(), "{path}");
            }
        }
    }

    #[test]
    fn every_tension_field_has_help_with_its_rule() {
        for rule in every_tension_rule() {
            for (f, _) in rule.fields() {
                for path in [
                    format!("tension.{}", f.name),
                    format!("cells[1].tension.{}", f.name),
                    format!("kinds[0].tension.{}", f.name),
                ] {
                    let h = help(&path).unwrap_or_else(|| panic!("no help for `{path}`"));
                    assert_eq!(h.range, f.valid.describe(), "{path}");
                }
            }
        }
    }

    #[test]
    fn keys_drop_indices_variants_and_overrides() {
        for (path, expected) in [
            ("params.kp", "params.kp"),
            ("cells[2].kp", "params.kp"),
            ("tension.a", "tension.a"),
            ("tension.Polar.a", "tension.a"),
            ("cells[0].tension.Aligning.tau", "tension.tau"),
            ("kinds[1].tension.gamma", "tension.gamma"),
            ("cells[4].polarity", "polarity"),
            ("inner_tension.Total.gamma_b", "inner_tension.gamma_b"),
            ("boundary_tensions[2].gamma_b", "boundary_tensions.gamma_b"),
            ("contact.range", "contact.range"),
            ("cells[0].kind", "cells.kind"),
        ] {
            assert_eq!(key(path), expected, "{path}");
        }
        for path in [
            "params",
            "params.unknown",
            "range",
            "kp",
            "cells[0].id",
            "cells[0].kind",
            "kinds[0].name",
            "geometry.segment_length",
        ] {
            assert!(help(path).is_none(), "`{path}` should have no help");
        }
    }

    #[test]
    fn tooltip_lists_meaning_unit_and_range() {
        let t = tooltip("params.k").unwrap();
        let h = help("params.k").unwrap();
        assert_eq!(
            t,
            format!("{}\nunit: {}\nvalid: {}", h.meaning, h.unit, h.range)
        );
        assert_eq!(h.unit, "force/length³");
        assert_eq!(h.range, "a finite number >= 0");
        assert!(tooltip("params.unknown").is_none());
    }

    #[test]
    fn every_entry_is_reachable_and_unique() {
        for (i, e) in ENTRIES.iter().enumerate() {
            assert_eq!(
                key(e.key),
                e.key,
                "entry `{}` is not a normalised key",
                e.key
            );
            assert!(
                ENTRIES[..i].iter().all(|o| o.key != e.key),
                "entry `{}` twice",
                e.key
            );
            assert!(help(e.key).is_some());
        }
    }

    /// A scene in which every entry's path exists: walls, an adaptive
    /// tolerance and a boundary tension of a pair of kinds.
    fn probe_scene(tension: TensionRule) -> Scene {
        let mut s = default_scene();
        s.tension = tension;
        s.walls = Some(Walls { d: 1.0, w: 1.0 });
        s.integrator.tolerance = Some(1e-4);
        s.inner_tension = InnerTension::Total { gamma_b: 0.5 };
        s.kinds = vec![CellKind {
            name: "a".to_string(),
            tension: None,
        }];
        s.boundary_tensions = vec![BoundaryTension {
            kinds: ("a".to_string(), "a".to_string()),
            gamma_b: 0.5,
        }];
        s.validate().expect("the probe scene is valid");
        s
    }

    /// Whether scene validation accepts `value` at `path` of `scene`; a
    /// refusal must be reported at `path`.
    fn accepts(scene: &Scene, path: &str, value: f64) -> bool {
        let mut s = scene.clone();
        s.set(path, &value.to_string())
            .unwrap_or_else(|e| panic!("{path}: {e}"));
        match s.validate() {
            Ok(()) => true,
            Err(e) => {
                assert_eq!(e.path, path, "{path} = {value}: {e}");
                false
            }
        }
    }

    #[test]
    fn ranges_agree_with_validation() {
        for rule in every_tension_rule() {
            let scene = probe_scene(rule);
            for e in ENTRIES {
                if let Valid::TensionField(name) = e.valid
                    && !rule.fields().iter().any(|(f, _)| f.name == name)
                {
                    continue;
                }
                let path = match e.key {
                    "boundary_tensions.gamma_b" => "boundary_tensions[0].gamma_b",
                    key => key,
                };
                let (refused, accepted): (&[f64], &[f64]) = match e.valid.rule() {
                    ValueRule::Finite => (&[], &[-1.0, 1.0]),
                    ValueRule::NonNegative => (&[-1.0], &[0.0, 1.0]),
                    ValueRule::Positive => (&[0.0, -1.0], &[1.0]),
                };
                for &v in refused {
                    assert!(!accepts(&scene, path, v), "{path} = {v} accepted");
                }
                // The checks against other values may refuse these.
                if !matches!(e.valid, Valid::RuleAnd(..)) {
                    for &v in accepted {
                        assert!(accepts(&scene, path, v), "{path} = {v} refused");
                    }
                }
            }
        }
    }

    #[test]
    fn the_conditions_on_other_values_agree_with_validation() {
        // The probe scene: remesh 0.6 / 0.08, contact range 0.1, attach 0.1,
        // detach 0.2, exchange off, t_end 5 from 0, dt 1e-4.
        let scene = probe_scene(TensionRule::Polar {
            gamma0: 1.0,
            a: 0.1,
        });
        for (path, value, ok) in [
            ("remesh.l_long", 0.16, false),
            ("remesh.l_long", 0.17, true),
            ("remesh.l_short", 0.3, false),
            ("remesh.l_short", 0.25, false),
            ("remesh.l_short", 0.19, true),
            ("contact.range", 0.05, false),
            ("contact.range", 0.0, true),
            ("contact.range", 0.2, true),
            ("contact.attach_distance", 0.2, false),
            ("contact.detach_length", 0.08, false),
            ("contact.detach_length", 0.0, true),
            ("contact.exchange_ratio", 1.0, false),
            ("contact.exchange_ratio", 1.01, true),
            ("integrator.dt", 10.0, false),
            ("integrator.dt", 9.0, true),
        ] {
            // These checks may report at the other value's path.
            let mut s = scene.clone();
            s.set(path, &value.to_string()).unwrap();
            assert_eq!(s.validate().is_ok(), ok, "{path} = {value}");
        }
        let mut accuracy = scene.clone();
        accuracy.integrator.tolerance = None;
        accuracy.integrator.accuracy = Some(0.01);
        accuracy.validate().unwrap();
        for (path, value) in [("integrator.dt", 2e-4), ("integrator.tolerance", 1e-4)] {
            let mut s = accuracy.clone();
            match path {
                "integrator.tolerance" => s.integrator.tolerance = Some(value),
                _ => s.set(path, &value.to_string()).unwrap(),
            }
            assert!(s.validate().is_err(), "{path} with accuracy accepted");
        }
        let mut sum = scene.clone();
        sum.inner_tension = InnerTension::SumOfRules;
        assert!(
            sum.validate().is_err(),
            "boundary tensions under SumOfRules"
        );
    }
}
