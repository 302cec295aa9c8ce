//! One time step of M dr/dt = F with the chosen method: explicit Euler, the
//! linearly implicit Euler, and adaptive stepping by step doubling on either.
//! Operators are built lazily for the current topology and reused.

use super::Method;
use super::implicit::ImplicitOperator;
use super::operator::{FrictionOperator, Unknowns};
use crate::physics::packed::Packed;
use crate::physics::params::Walls;
use crate::physics::topology_patch::TopologyChanges;
use glam::DVec2;

/// Why a step failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum StepFailure {
    /// The linear system was singular or not positive definite.
    #[error("the {0} system could not be factorised (degenerate or non-finite geometry)")]
    Factorisation(&'static str),
    /// A velocity came out non-finite.
    #[error("non-finite velocity at node index {0}")]
    NonFinite(usize),
    /// The adaptive controller could not meet its tolerance even at the smallest step.
    #[error("the adaptive step fell below {0:e} without meeting the tolerance")]
    StepTooSmall(f64),
}

/// Settings and reusable state of the time integrator.
#[derive(Clone, Debug, Default)]
pub struct Stepper {
    /// Integration method.
    pub method: Method,
    /// Adaptive tolerance (largest local error per step, length units); None = fixed dt.
    pub tolerance: Option<f64>,
    friction: Option<FrictionOperator>,
    /// Whether `friction` belongs to an earlier topology or parameters (kept
    /// so that the next one can reuse its analysis).
    friction_stale: bool,
    /// How the nodes changed since `friction`'s topology, when only patches
    /// changed it (its analysis is then patched too).
    patch: Option<TopologyChanges>,
    implicit: Option<ImplicitOperator>,
    start: Vec<DVec2>,
    full: Vec<DVec2>,
    /// Steps rejected by the adaptive controller so far.
    pub rejected: u64,
    /// The scene's walls, which the implicit operator stiffens against.
    pub walls: Option<Walls>,
}

/// Smallest step the adaptive controller tries before giving up.
const DT_MIN: f64 = 1e-9;

impl Stepper {
    /// A stepper with the given method and optional adaptive tolerance.
    pub fn new(method: Method, tolerance: Option<f64>) -> Self {
        Self {
            method,
            tolerance,
            ..Default::default()
        }
    }

    /// Marks the operators out of date (after a topology or parameter
    /// change); they are rebuilt on the next step.
    pub fn invalidate(&mut self) {
        self.friction_stale = true;
        self.implicit = None;
        self.patch = None;
    }

    /// [`Stepper::invalidate`] after a patch of the topology (a remesh pass)
    /// that changed the nodes as `changes` says, so that the next friction
    /// operator can patch the last one's analysis.
    pub fn topology_patched(&mut self, changes: TopologyChanges) {
        let patch = match (self.friction_stale, self.patch.take()) {
            (false, _) => Some(changes),
            (true, Some(earlier)) => earlier.then(&changes),
            // Stale for another reason already: nothing to patch from.
            (true, None) => None,
        };
        self.invalidate();
        self.patch = patch;
    }

    /// Node velocities for a step of size `dt` from the evaluated state in
    /// `packed` (geometry and forces current): M^-1 F for explicit Euler,
    /// dr / dt of the linearly implicit step otherwise.
    pub fn velocity(
        &mut self,
        packed: &Packed,
        dt: f64,
        out: &mut [DVec2],
    ) -> Result<(), StepFailure> {
        match self.method {
            Method::Explicit => {
                // The layout follows the friction coefficients, which change only
                // with an `invalidate`.
                let op = match &mut self.friction {
                    Some(op) if !self.friction_stale && op.nodes() == packed.pos.len() => op,
                    slot => {
                        let layout = Unknowns::for_friction(&packed.friction);
                        let previous = slot.take();
                        self.friction_stale = false;
                        let changes = self.patch.take();
                        let op = FrictionOperator::reusing(
                            &packed.topo,
                            layout,
                            previous,
                            changes.as_ref(),
                        );
                        slot.insert(op)
                    }
                };
                op.assemble(&packed.segs, &packed.friction);
                op.factorize()
                    .map_err(|_| StepFailure::Factorisation("friction"))?;
                op.solve(&packed.forces, out);
            }
            Method::Implicit => {
                let op = match &mut self.implicit {
                    Some(op) if op.fits(packed) => op,
                    slot => slot.insert(ImplicitOperator::new(packed)),
                };
                op.factorize(packed, dt, self.walls.as_ref())
                    .map_err(|_| StepFailure::Factorisation("implicit"))?;
                op.solve(&packed.forces, dt, out);
            }
        }
        // One branch-free pass (it vectorises); the search runs only on failure.
        if out.iter().fold(true, |finite, v| finite & v.is_finite()) {
            return Ok(());
        }
        match out.iter().position(|v| !v.is_finite()) {
            Some(bad) => Err(StepFailure::NonFinite(bad)),
            None => Ok(()),
        }
    }

    /// Advances `packed.pos` by one step from the evaluated state. With a
    /// tolerance, the step is taken twice as two halves (re-evaluating the state
    /// with `evaluate` at the midpoint); the halves are kept when they agree with
    /// the full step within the tolerance, else dt shrinks and the step is
    /// retried. Returns (dt taken, dt proposed for the next step); `velocity`
    /// holds the mean velocity of the step taken.
    pub fn step(
        &mut self,
        packed: &mut Packed,
        dt: f64,
        velocity: &mut Vec<DVec2>,
        mut evaluate: impl FnMut(&mut Packed),
    ) -> Result<(f64, f64), StepFailure> {
        velocity.resize(packed.pos.len(), DVec2::ZERO);
        let Some(tol) = self.tolerance else {
            self.velocity(packed, dt, velocity)?;
            advance(&mut packed.pos, velocity, dt);
            return Ok((dt, dt));
        };
        self.start.clear();
        self.start.extend_from_slice(&packed.pos);
        let mut dt = dt;
        let mut evaluated_at_start = true;
        loop {
            if !evaluated_at_start {
                packed.pos.copy_from_slice(&self.start);
                evaluate(packed);
            }
            // Full step.
            self.velocity(packed, dt, velocity)?;
            self.full.clear();
            self.full.extend(
                self.start
                    .iter()
                    .zip(velocity.iter())
                    .map(|(p, v)| *p + dt * *v),
            );
            // Two half steps.
            if self.method == Method::Implicit {
                self.velocity(packed, 0.5 * dt, velocity)?;
            }
            advance(&mut packed.pos, velocity, 0.5 * dt);
            evaluate(packed);
            self.velocity(packed, 0.5 * dt, velocity)?;
            advance(&mut packed.pos, velocity, 0.5 * dt);
            let err = packed
                .pos
                .iter()
                .zip(&self.full)
                .map(|(a, b)| a.distance_squared(*b))
                .fold(0.0, f64::max)
                .sqrt();
            // First-order method: the local error scales as dt^2.
            let factor = if err > 0.0 {
                0.9 * (tol / err).sqrt()
            } else {
                2.0
            };
            if err <= tol {
                for ((v, p), s) in velocity.iter_mut().zip(&packed.pos).zip(&self.start) {
                    *v = (*p - *s) / dt;
                }
                return Ok((dt, dt * factor.clamp(0.2, 2.0)));
            }
            self.rejected += 1;
            dt *= factor.clamp(0.1, 0.9);
            if dt < DT_MIN {
                packed.pos.copy_from_slice(&self.start);
                return Err(StepFailure::StepTooSmall(DT_MIN));
            }
            evaluated_at_start = false;
        }
    }
}

/// Moves every node by dt times its velocity.
pub fn advance(pos: &mut [DVec2], velocity: &[DVec2], dt: f64) {
    for (p, v) in pos.iter_mut().zip(velocity) {
        *p += dt * *v;
    }
}
