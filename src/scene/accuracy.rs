//! `integrator: (accuracy: Some(0.01))`: an accuracy target instead of a dt,
//! resolved to the cheapest integrator setting that reached it in the
//! work-precision study (`cellflow bench accuracy`, docs/performance.md,
//! section "Work-precision").
//!
//! The target is the relative error the *time stepping* adds to the scene's
//! observables, measured against the paper's explicit dt = 1e-4 on the same
//! mesh (Eq. 5 / Eq. 6 steady speeds) or against the exact ODE of the same
//! polygon (Fig. 1C radius). The mesh error (segment length, remeshing) is
//! separate and not controlled by the integrator.

use super::error::SceneError;
use super::format::{Integrator, Method, Scene};
use crate::physics::params::TensionRule;

/// Which measured scene type a scene is resolved by.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SceneKind {
    /// Every cell under constant tension (Fig. 1C, the shrinking circle).
    ConstantTension,
    /// Channel walls (Eq. 6).
    Walls,
    /// Anything else: migrating cells and clusters (Eq. 5 measured).
    Migrating,
}

/// The measured scene type `scene` is resolved by.
pub fn scene_kind(scene: &Scene) -> SceneKind {
    let constant = |t: &TensionRule| matches!(t, TensionRule::Constant { .. });
    if scene.walls.is_some() {
        SceneKind::Walls
    } else if constant(&scene.tension)
        && scene
            .cells
            .iter()
            .all(|c| c.tension.as_ref().is_none_or(constant))
    {
        SceneKind::ConstantTension
    } else {
        SceneKind::Migrating
    }
}

/// One recommended setting: (scene type, target, method, dt, adaptive tolerance).
type Entry = (SceneKind, f64, Method, f64, Option<f64>);

/// The cheapest setting that reached each target on the paper's mesh, with
/// every finer step of the same method also within it. Produced by
/// `cellflow bench accuracy` (full mode) and tabulated in docs/performance.md,
/// section "Work-precision"; rerun and update both together.
const RECOMMENDED: [Entry; 9] = [
    (
        SceneKind::ConstantTension,
        0.1,
        Method::Implicit,
        3e-2,
        None,
    ),
    (
        SceneKind::ConstantTension,
        0.01,
        Method::Implicit,
        3e-3,
        None,
    ),
    (
        SceneKind::ConstantTension,
        0.001,
        Method::Implicit,
        3e-4,
        None,
    ),
    (
        SceneKind::Migrating,
        0.1,
        Method::Implicit,
        1e-4,
        Some(1e-3),
    ),
    (
        SceneKind::Migrating,
        0.01,
        Method::Explicit,
        1e-4,
        Some(1e-3),
    ),
    (
        SceneKind::Migrating,
        0.001,
        Method::Implicit,
        1e-4,
        Some(1e-5),
    ),
    // Re-measured after the implicit operator gained the wall stiffness that
    // keeps it stable at large dt (Eq. 6 vs explicit dt 1e-4: -4.2 % at 1e-2,
    // -0.25 % at 1e-3, -0.04 % at 3e-4).
    (SceneKind::Walls, 0.1, Method::Implicit, 1e-2, None),
    (SceneKind::Walls, 0.01, Method::Implicit, 1e-3, None),
    (SceneKind::Walls, 0.001, Method::Implicit, 3e-4, None),
];

/// Checks an accuracy target: in (0, 1), and not combined with `method:
/// Implicit`, a `tolerance` or a dt other than the default (it replaces them).
pub fn validate(integrator: &Integrator, accuracy: f64) -> Result<(), SceneError> {
    if !(accuracy.is_finite() && accuracy > 0.0 && accuracy < 1.0) {
        return Err(SceneError::at(
            "integrator.accuracy",
            format!("`accuracy` must be a relative error in (0, 1), found {accuracy}"),
        )
        .help("write e.g. `accuracy: Some(0.01)` for 1 %"));
    }
    let default = Integrator::default();
    if integrator.tolerance.is_some()
        || integrator.method != default.method
        || integrator.dt != default.dt
    {
        return Err(SceneError::at(
            "integrator.accuracy",
            "`accuracy` chooses dt, method and tolerance itself and cannot be combined with them",
        )
        .help("give either `accuracy: Some(...)` or `dt`/`method`/`tolerance`, not both"));
    }
    Ok(())
}

impl Integrator {
    /// The concrete settings: `self` without an accuracy target; with one, the
    /// recommended setting for the scene's type at the loosest measured target
    /// not looser than it. Targets below the smallest measured one (0.1 %)
    /// scale that setting's dt (or tolerance) down in proportion, as for a
    /// first-order method; that is an extrapolation, not a measurement.
    pub fn resolve(&self, scene: &Scene) -> Integrator {
        let Some(accuracy) = self.accuracy else {
            return *self;
        };
        let kind = scene_kind(scene);
        let entries = RECOMMENDED.iter().filter(|e| e.0 == kind);
        let chosen = entries
            .clone()
            .filter(|e| e.1 <= accuracy)
            .max_by(|a, b| a.1.total_cmp(&b.1));
        let (_, _, method, dt, tolerance) = match chosen {
            Some(e) => *e,
            None => {
                let finest = entries
                    .min_by(|a, b| a.1.total_cmp(&b.1))
                    .expect("every scene type has entries");
                let scale = accuracy / finest.1;
                (
                    kind,
                    accuracy,
                    finest.2,
                    if finest.4.is_none() {
                        finest.3 * scale
                    } else {
                        finest.3
                    },
                    finest.4.map(|t| t * scale),
                )
            }
        };
        Integrator {
            dt,
            method,
            tolerance,
            accuracy: None,
        }
    }
}
