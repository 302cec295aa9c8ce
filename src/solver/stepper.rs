//! One time step of M dr/dt = F with the chosen method: explicit Euler, the
//! linearly implicit Euler, and adaptive stepping by step doubling on either.
//! Operators are built lazily for the current topology and reused.

use super::Method;
use super::failure::{Failed, FailureSite, StepFailure};
use super::implicit::{ImplicitOperator, Predecessor};
use super::operator::{FrictionOperator, Unknowns};
use crate::physics::packed::Packed;
use crate::physics::terms::{ForceTerms, Forces};
use crate::physics::topology_patch::{REMOVED, TopologyChanges};
use glam::DVec2;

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
    /// Whether `implicit` belongs to an earlier topology or parameters (kept
    /// so that the next one can start from its ordering).
    implicit_stale: bool,
    /// New index of each node of `implicit`'s topology (the node it merged
    /// into for a collapsed one, [`REMOVED`] if gone), when only patches
    /// changed it.
    implicit_moved: Option<Vec<u32>>,
    start: Vec<DVec2>,
    full: Vec<DVec2>,
    /// Steps rejected by the adaptive controller so far.
    pub rejected: u64,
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
        self.implicit_stale = true;
        self.patch = None;
        self.implicit_moved = None;
    }

    /// [`Stepper::invalidate`] after a patch of the topology (a remesh pass)
    /// that changed the nodes as `changes` says, so that the next friction
    /// operator can patch the last one's analysis.
    pub fn topology_patched(&mut self, changes: TopologyChanges) {
        let moved = match (self.implicit_stale, self.implicit_moved.take()) {
            _ if self.implicit.is_none() => None,
            (false, _) => Some(changes.node_moves()),
            (true, Some(earlier)) => {
                let step = changes.node_moves();
                Some(
                    earlier
                        .into_iter()
                        .map(|i| match i {
                            REMOVED => REMOVED,
                            i => step[i as usize],
                        })
                        .collect(),
                )
            }
            (true, None) => None,
        };
        let patch = match (self.friction_stale, self.patch.take()) {
            _ if self.friction.is_none() => None,
            (false, _) => Some(changes),
            (true, Some(earlier)) => earlier.then(&changes),
            // Stale for another reason already: nothing to patch from.
            (true, None) => None,
        };
        self.invalidate();
        self.patch = patch;
        self.implicit_moved = moved;
    }

    /// Builds the operator of the current method for `packed` if it is out
    /// of date, and assembles it for a step of size `dt` from the evaluated
    /// state (geometry and tensions current): the friction operator M for
    /// explicit Euler, M + dt H+ (with the stiffness of `terms`) for the
    /// linearly implicit step.
    pub fn assemble(&mut self, packed: &Packed, terms: &ForceTerms, dt: f64) {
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
            }
            Method::Implicit => {
                let op = match &mut self.implicit {
                    Some(op) if !self.implicit_stale => op,
                    slot => {
                        let moved = self.implicit_moved.take();
                        let from = slot
                            .take()
                            .zip(moved.as_deref())
                            .map(|(operator, node_of)| Predecessor { operator, node_of });
                        self.implicit_stale = false;
                        slot.insert(ImplicitOperator::reusing(packed, terms, from))
                    }
                };
                op.assemble(packed, dt, terms);
            }
        }
    }

    /// Node velocities for a step of size `dt` with the assembled operator
    /// and `forces`: M^-1 F for explicit Euler, dr / dt of the linearly
    /// implicit step otherwise.
    pub fn solve(&mut self, forces: &Forces, dt: f64, out: &mut [DVec2]) -> Result<(), Failed> {
        let unfactorised = |system| {
            (
                StepFailure::Factorisation { system },
                FailureSite::default(),
            )
        };
        match self.method {
            Method::Explicit => {
                let op = self.friction.as_mut().expect("assembled before solving");
                op.factorize().map_err(|_| unfactorised("friction"))?;
                op.solve(&forces.node, out);
            }
            Method::Implicit => {
                let op = self.implicit.as_mut().expect("assembled before solving");
                op.factorize().map_err(|_| unfactorised("implicit"))?;
                op.solve(&forces.node, dt, out);
            }
        }
        // One branch-free pass (it vectorises); the search runs only on failure.
        if out.iter().fold(true, |finite, v| finite & v.is_finite()) {
            return Ok(());
        }
        match out.iter().position(|v| !v.is_finite()) {
            Some(bad) => Err((
                StepFailure::NonFinite,
                FailureSite {
                    node: Some(bad),
                    ..Default::default()
                },
            )),
            None => Ok(()),
        }
    }

    /// [`Stepper::assemble`] then [`Stepper::solve`].
    pub fn velocity(
        &mut self,
        packed: &Packed,
        forces: &Forces,
        terms: &ForceTerms,
        dt: f64,
        out: &mut [DVec2],
    ) -> Result<(), Failed> {
        self.assemble(packed, terms, dt);
        self.solve(forces, dt, out)
    }

    /// Advances the positions of `host` by one step from its evaluated
    /// state. With a tolerance, the step is taken twice as two halves
    /// (re-evaluating the state through the host at the midpoint); the halves
    /// are kept when they agree with the full step within the tolerance, else
    /// dt shrinks and the step is retried. Returns (dt taken, dt proposed for
    /// the next step); the host's velocity holds the mean velocity of the step
    /// taken.
    pub fn step(&mut self, host: &mut impl StepHost, dt: f64) -> Result<(f64, f64), Failed> {
        let parts = host.parts();
        parts.velocity.resize(parts.packed.pos.len(), DVec2::ZERO);
        let Some(tol) = self.tolerance else {
            self.velocity(parts.packed, parts.forces, parts.terms, dt, parts.velocity)?;
            advance(&mut parts.packed.pos, parts.velocity, dt);
            return Ok((dt, dt));
        };
        self.start.clear();
        self.start.extend_from_slice(&parts.packed.pos);
        let mut dt = dt;
        let mut evaluated_at_start = true;
        loop {
            if !evaluated_at_start {
                host.parts().packed.pos.copy_from_slice(&self.start);
                host.evaluate();
            }
            // Full step.
            let p = host.parts();
            self.velocity(p.packed, p.forces, p.terms, dt, p.velocity)?;
            self.full.clear();
            self.full.extend(
                self.start
                    .iter()
                    .zip(p.velocity.iter())
                    .map(|(r, v)| *r + dt * *v),
            );
            // Two half steps.
            if self.method == Method::Implicit {
                self.velocity(p.packed, p.forces, p.terms, 0.5 * dt, p.velocity)?;
            }
            advance(&mut p.packed.pos, p.velocity, 0.5 * dt);
            host.evaluate();
            let p = host.parts();
            self.velocity(p.packed, p.forces, p.terms, 0.5 * dt, p.velocity)?;
            advance(&mut p.packed.pos, p.velocity, 0.5 * dt);
            let err = p
                .packed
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
                let moved = p.velocity.iter_mut().zip(&p.packed.pos).zip(&self.start);
                for ((v, r), s) in moved {
                    *v = (*r - *s) / dt;
                }
                return Ok((dt, dt * factor.clamp(0.2, 2.0)));
            }
            self.rejected += 1;
            dt *= factor.clamp(0.1, 0.9);
            if dt < DT_MIN {
                p.packed.pos.copy_from_slice(&self.start);
                let failure = StepFailure::StepTooSmall { dt_min: DT_MIN };
                return Err((failure, FailureSite::default()));
            }
            evaluated_at_start = false;
        }
    }
}

/// What a step works on: the evaluated state and force terms of the host
/// (the step schedule's world, or packed arrays driven directly), and how to
/// evaluate it again.
pub trait StepHost {
    /// The state, its forces, the force terms and the node velocities.
    fn parts(&mut self) -> StepParts<'_>;

    /// Evaluates geometry, tensions and forces at the current positions.
    fn evaluate(&mut self);
}

/// The parts of a [`StepHost`] a step reads and writes.
pub struct StepParts<'a> {
    /// Positions (advanced by the step), topology, geometry and tensions.
    pub packed: &'a mut Packed,
    /// Forces of the last evaluation.
    pub forces: &'a Forces,
    /// The force terms (their stiffness for the implicit step).
    pub terms: &'a ForceTerms,
    /// Node velocities of the step.
    pub velocity: &'a mut Vec<DVec2>,
}

/// Moves every node by dt times its velocity.
pub fn advance(pos: &mut [DVec2], velocity: &[DVec2], dt: f64) {
    for (p, v) in pos.iter_mut().zip(velocity) {
        *p += dt * *v;
    }
}
