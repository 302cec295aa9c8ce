//! What can make a step fail: the integrator (a system that does not
//! factorise, a non-finite velocity, an adaptive step that cannot meet its
//! tolerance), the divergence checks after a step, and remeshing that churns.
//! The kernels report a [`StepFailure`] with the packed cells and node where
//! it happened ([`FailureSite`]); the simulation turns that into a
//! `StepError` with stable ids, the step, the time and the remedy.

use glam::DVec2;

/// Why a step failed.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum StepFailure {
    /// The linear system of the step was singular or not positive definite.
    #[error("the {system} system could not be factorised (degenerate or non-finite geometry)")]
    Factorisation {
        /// Which system: `friction` or `implicit`.
        system: &'static str,
    },
    /// A node velocity came out non-finite.
    #[error("a node velocity is not finite")]
    NonFinite,
    /// The adaptive controller could not meet its tolerance even at its
    /// smallest step.
    #[error("the adaptive step fell below {dt_min:e} without meeting the tolerance")]
    StepTooSmall {
        /// The smallest step tried.
        dt_min: f64,
    },
    /// A cell's signed area became zero, negative or NaN.
    #[error("the cell turned inside out (area {area:.3e})")]
    Inverted {
        /// Its signed area.
        area: f64,
    },
    /// A node's velocity reversed sharply on several consecutive steps.
    #[error(
        "node velocities reverse every step (near ({:.4}, {:.4})): the time step exceeds the stability limit",
        at.x,
        at.y
    )]
    Reversal {
        /// The node's position.
        at: DVec2,
    },
    /// Two segments cross.
    #[error("segments cross (a cell folded over itself or two cells overlap)")]
    Crossing,
    /// Two free surfaces (of two cells, or far apart on one) crossed: they
    /// met and the contact handling did not keep them apart.
    #[error("the free surfaces of the cells met and crossed")]
    SurfacesCrossed,
    /// The energy rose although the dynamics is a gradient flow.
    #[error("the energy rose from {from:.6e} to {to:.6e} although the tension is constant")]
    EnergyRise {
        /// Energy of the previous step.
        from: f64,
        /// Energy of this step.
        to: f64,
    },
    /// Remeshing edited a large share of the mesh in every step of a long
    /// run of steps: nodes oscillate faster than remeshing can follow.
    #[error(
        "remeshing edited the mesh in each of the last {steps} steps, {:.0} % of its segments per step: \
         nodes oscillate from step to step and remeshing keeps replacing them",
        100.0 * share
    )]
    RemeshChurn {
        /// Steps in a row that edited.
        steps: u64,
        /// Edits per step as a share of the segments.
        share: f64,
    },
    /// Remeshing would grow the mesh more than 16-fold in one step, or grew
    /// it by more than half in several steps in a row and would again:
    /// segments stretch far beyond l_long, so the positions diverge.
    #[error(
        "remeshing would add {splits} nodes to a mesh of {nodes} in one step (more than 16 times \
         the mesh, or more than half of it after growing by half in each of the steps before): \
         segments stretch far beyond l_long, the positions are diverging"
    )]
    RunawayRemeshing {
        /// Nodes before the step's remeshing.
        nodes: usize,
        /// Splits the step's remeshing would have made.
        splits: usize,
    },
}

/// Where a failure happened, in packed indices.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FailureSite {
    /// The cells involved (a crossing involves two).
    pub cells: [Option<usize>; 2],
    /// The node involved.
    pub node: Option<usize>,
}

impl FailureSite {
    /// A failure in cell `c`.
    pub fn cell(c: usize) -> Self {
        Self {
            cells: [Some(c), None],
            node: None,
        }
    }

    /// A failure at node `node` of cell `c`.
    pub fn node(c: usize, node: usize) -> Self {
        Self {
            cells: [Some(c), None],
            node: Some(node),
        }
    }
}

/// A failure with its site, as the kernels return it.
pub type Failed = (StepFailure, FailureSite);

/// A step that could not be completed, located for the user: the state is
/// left at the last good step.
#[derive(Clone, Debug, PartialEq)]
pub struct StepError {
    /// Index of the failed step (the steps taken before it).
    pub step: u64,
    /// Simulated time at the start of the failed step.
    pub t: f64,
    /// The time step tried.
    pub dt: f64,
    /// What went wrong.
    pub failure: StepFailure,
    /// Stable ids of the cells where it happened (two for a crossing).
    pub cells: Vec<u32>,
    /// Stable id of the node where it happened.
    pub node: Option<u32>,
    /// What to change.
    pub remedy: &'static str,
}

impl std::fmt::Display for StepError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // Twelve decimals: the clock's round-off (0.13090000000000002) is noise.
        let t = (self.t * 1e12).round() / 1e12;
        write!(f, "step {} (t = {t})", self.step)?;
        match (self.node, self.cells.as_slice()) {
            (Some(node), [cell, ..]) => write!(f, " at node {node} of cell {cell}")?,
            (Some(node), []) => write!(f, " at node {node}")?,
            (None, [a, b, ..]) => write!(f, " in cells {a} and {b}")?,
            (None, [cell]) => write!(f, " in cell {cell}")?,
            (None, []) => {}
        }
        write!(f, ": {}; {} (dt = {})", self.failure, self.remedy, self.dt)
    }
}

impl std::error::Error for StepError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&self.failure)
    }
}
