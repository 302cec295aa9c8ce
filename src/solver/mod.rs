//! Solving the force balance M rdot = F: the sparse SPD friction operator and
//! the time integrators.

pub mod condensed;
pub mod divergence;
pub mod explicit;
pub mod failure;
pub mod implicit;
pub mod ldl;
pub mod operator;
pub mod ordering;
pub mod pattern;
pub mod sparse;
pub mod stability;
pub mod stepper;

/// Time integration method of M dr/dt = F.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Method {
    /// Explicit Euler (the paper's method): stable only below the explicit limit.
    #[default]
    Explicit,
    /// Linearly implicit Euler, (M + dt H+) dr = dt F: stable at large dt.
    Implicit,
}
