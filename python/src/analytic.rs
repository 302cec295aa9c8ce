//! The paper's analytical results, from the library's `analytic` module,
//! for comparing runs with theory in Python (`cellflow.analytic`).

use pyo3::prelude::*;

/// Steady speed of the round migrating cell, Eq. 5:
/// V = a / (eta R (1 + 2 mu / (eta R^2))), for the polar rule of strength `a`,
/// a cell of radius `radius`, substrate friction `eta` and internal viscosity `mu`.
#[pyfunction]
pub fn round_cell_speed(a: f64, radius: f64, eta: f64, mu: f64) -> f64 {
    cellflow::analytic::round_cell_speed(a, radius, eta, mu)
}

/// Steady speed of a cell between walls at y = +-d, Eq. 6 (quadrature), for
/// the polar rule of strength `a`, friction `eta` and cell area `a0`.
#[pyfunction]
pub fn walls_speed(d: f64, a: f64, eta: f64, a0: f64) -> f64 {
    cellflow::analytic::walls_speed(d, a, eta, a0)
}

/// Radius at time `t` of the isotropically shrinking circle of initial radius
/// `r0` under tension `gamma` (Sec. 3.1, Fig. 1C; NaN once it has vanished).
#[pyfunction]
pub fn shrinking_circle_radius(t: f64, r0: f64, gamma: f64, eta: f64, mu: f64) -> f64 {
    cellflow::analytic::shrinking_circle_radius(t, r0, gamma, eta, mu)
}
