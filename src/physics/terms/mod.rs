//! The terms of the potential U behind one interface, [`ForceTerm`]: each
//! supplies its forces F = -dU/dr and energy, optionally its part of the PSD
//! stiffness H+ (for the linearly implicit integrator and the stability
//! estimate) and the closed-form explicit stability limit it imposes.
//!
//! [`ForceTerms`] is the one place terms are registered: the built-in ones
//! ([`ForceTerms::builtin`]) and any added through the library facade
//! (`Simulation::add_force_term`). The step schedule runs one system per used
//! term, in registration order; an evaluation outside the schedule
//! ([`ForceTerms::evaluate`]) calls the same terms in the same order.

mod area;
mod bending;
mod perimeter;
mod repulsion;
mod surface_tension;
mod walls;

pub use area::Area;
pub use bending::Bending;
pub use perimeter::Perimeter;
pub use repulsion::ContactRepulsion;
pub use surface_tension::SurfaceTension;
pub use walls::WallPotential;

use super::packed::Packed;
use glam::{DMat2, DVec2};
use std::sync::Arc;

/// One term of the potential.
///
/// Implementations read the evaluated state (positions, topology, per-cell
/// coefficients, geometry and tensions of the current evaluation) from
/// [`Packed`] and add into the force accumulator they are given. A term with a
/// Hessian coupling inside the mesh pattern (node blocks, segments, bending
/// triplets, rank-one cell borders) can make the implicit integrator treat it
/// implicitly through [`ForceTerm::add_stiffness`]; a term whose coupling lies
/// outside it (contacts between distant nodes, say) is left explicit (the
/// default) or gives only its node-diagonal blocks.
///
/// ```
/// use cellflow::physics::packed::Packed;
/// use cellflow::physics::terms::ForceTerm;
/// use glam::DVec2;
///
/// /// A uniform force per unit length along +x, as from a substrate
/// /// gradient the cells follow.
/// struct Drift(f64);
///
/// impl ForceTerm for Drift {
///     fn name(&self) -> &'static str {
///         "drift"
///     }
///     fn is_used(&self, _state: &Packed) -> bool {
///         self.0 != 0.0
///     }
///     fn add_forces(&self, state: &Packed, forces: &mut [DVec2]) -> f64 {
///         // Half of each segment's length goes to each of its nodes.
///         for (s, &[a, b]) in state.topo.segments.iter().enumerate() {
///             let f = DVec2::new(0.5 * self.0 * state.segs.length[s], 0.0);
///             forces[a as usize] += f;
///             forces[b as usize] += f;
///         }
///         0.0
///     }
///     fn is_potential(&self) -> bool {
///         false
///     }
/// }
/// ```
pub trait ForceTerm: Send + Sync + 'static {
    /// Short name: the term's system, its energy and its stability limit are
    /// reported under it (e.g. `"area"`).
    fn name(&self) -> &'static str;

    /// Whether the term contributes to `state` at all (some cell has a
    /// non-zero coefficient, the scene has walls, ...). Asked when the step
    /// schedule is built, after every edit, and after every step that
    /// rebuilt the contact list or changed the topology (so a term may
    /// depend on the contact candidates, but on nothing else that changes
    /// from step to step): a term that is not used is not scheduled.
    fn is_used(&self, state: &Packed) -> bool;

    /// Adds the term's forces F = -dU/dr into `forces` (one per node, packed
    /// order) and returns its energy U. The geometry and tensions of `state`
    /// are those of the current evaluation.
    fn add_forces(&self, state: &Packed, forces: &mut [DVec2]) -> f64;

    /// Whether the forces derive from the returned energy. The divergence
    /// checks treat a rising energy as a failed step only when every used term
    /// is a potential and every tension is constant (a gradient flow).
    fn is_potential(&self) -> bool {
        true
    }

    /// Declares the couplings [`ForceTerm::add_stiffness`] will use beyond
    /// node blocks and segments (which are always available): bending
    /// triplets and rank-one cell borders. Called when the implicit operator
    /// is built for a topology and set of coefficients.
    fn declare_stiffness(&self, _state: &Packed, _pattern: &mut StiffnessPattern) {}

    /// Adds the term's part of the PSD stiffness H+ through `sink`: node
    /// blocks, segment line stiffnesses, and the triplets and borders
    /// declared by [`ForceTerm::declare_stiffness`], each in the order
    /// declared.
    /// The default adds nothing: the implicit integrator then treats the
    /// term explicitly.
    fn add_stiffness(&self, _state: &Packed, _sink: &mut dyn StiffnessSink) {}

    /// The largest explicit Euler step this term alone allows, in closed
    /// form, with friction coefficient `scale.eta` and segments of length
    /// `scale.length`; `None` when it does not limit the step.
    fn stability_limit(&self, _state: &Packed, _scale: LimitScale) -> Option<f64> {
        None
    }
}

/// The scales a closed-form stability limit is evaluated at.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LimitScale {
    /// Smallest friction coefficient per unit length of any segment.
    pub eta: f64,
    /// Segment length (the shortest present, or the shortest remeshing allows).
    pub length: f64,
}

/// The explicit limit of a stiffness `rate` (the largest eigenvalue of
/// M^-1 H the term contributes): 2 / rate, or `None` without stiffness.
pub fn limit_of_rate(rate: f64) -> Option<f64> {
    (rate > 0.0).then(|| 2.0 / rate)
}

/// Where a term's stiffness goes: an implicit operator being assembled, or
/// H+ applied to a vector (the stability estimate's power iteration).
/// Blocks are in units of force per length; an implicit assembly scales them
/// by its time step.
pub trait StiffnessSink {
    /// Whether this assembles an implicit step. Regularisations of a
    /// potential's kinks (which its Hessian does not see) apply only then,
    /// not to the stability estimate.
    fn is_step(&self) -> bool;

    /// Adds `block` to the diagonal block of node `i`.
    fn node(&mut self, i: u32, block: DMat2);

    /// Adds the line stiffness c (I - t t^T) of segment `s` (t its tangent)
    /// between its two nodes: + on the diagonal blocks, - off them.
    fn segment_line(&mut self, s: u32, c: f64);

    /// Adds the 3x3 blocks of bending triplet `t` (block `[a][b]` couples its
    /// a-th node to its b-th); triplets must come as declared, in order.
    fn triplet(&mut self, t: u32, blocks: &[[DMat2; 3]; 3]);

    /// Adds the rank-one term k g g^T of cell `cell` (`gradient` yields g,
    /// one vector per node of its ring, in ring order); borders must come as
    /// declared, in order.
    fn rank_one(&mut self, cell: u32, k: f64, gradient: &mut dyn Iterator<Item = DVec2>);
}

/// The couplings a term's stiffness needs beyond node blocks and segments.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct StiffnessPattern {
    /// Bending triplets (indices into `Topology::triplets`), ascending.
    pub triplets: Vec<u32>,
    /// Cells with a rank-one border unknown, in the order of `rank_one` calls.
    pub borders: Vec<u32>,
}

/// The force accumulator of one evaluation: the force on every node and the
/// energy of every registered term.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Forces {
    /// Total force on each node (packed order).
    pub node: Vec<DVec2>,
    /// Energy of each registered term (registration order); 0 for terms not used.
    pub energy: Vec<f64>,
}

impl Forces {
    /// Empties the accumulator for an evaluation of `nodes` nodes and `terms` terms.
    pub fn reset(&mut self, nodes: usize, terms: usize) {
        self.node.clear();
        self.node.resize(nodes, DVec2::ZERO);
        self.energy.clear();
        self.energy.resize(terms, 0.0);
    }

    /// The potential energy U: the sum of the terms' energies.
    pub fn total_energy(&self) -> f64 {
        self.energy.iter().sum()
    }
}

/// The registered force terms, in the order their forces are added.
#[derive(Clone)]
pub struct ForceTerms {
    terms: Vec<Arc<dyn ForceTerm>>,
}

impl Default for ForceTerms {
    fn default() -> Self {
        Self::builtin()
    }
}

impl std::fmt::Debug for ForceTerms {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list()
            .entries(self.terms.iter().map(|t| t.name()))
            .finish()
    }
}

impl ForceTerms {
    /// The model's terms (Eq. 2): area, surface tension, perimeter, bending
    /// and walls, in this order, then the contact repulsion between free
    /// surfaces.
    pub fn builtin() -> Self {
        Self {
            terms: vec![
                Arc::new(Area),
                Arc::new(SurfaceTension),
                Arc::new(Perimeter),
                Arc::new(Bending),
                Arc::new(WallPotential),
                Arc::new(ContactRepulsion),
            ],
        }
    }

    /// Adds `term` after the registered ones.
    pub fn register(&mut self, term: impl ForceTerm) {
        self.terms.push(Arc::new(term));
    }

    /// The registered terms, in order.
    pub fn iter(&self) -> impl Iterator<Item = &Arc<dyn ForceTerm>> {
        self.terms.iter()
    }

    /// Number of registered terms.
    pub fn len(&self) -> usize {
        self.terms.len()
    }

    /// Whether no term is registered.
    pub fn is_empty(&self) -> bool {
        self.terms.is_empty()
    }

    /// Which terms `state` uses, one flag per registered term.
    pub fn used(&self, state: &Packed) -> Vec<bool> {
        self.terms.iter().map(|t| t.is_used(state)).collect()
    }

    /// Whether every term `state` uses is a potential.
    pub fn all_potentials(&self, state: &Packed) -> bool {
        self.terms
            .iter()
            .all(|t| t.is_potential() || !t.is_used(state))
    }

    /// Evaluates `state` outside the step schedule: geometry, tensions, then
    /// the forces and energy of every term `state` uses into `forces`, as the
    /// schedule's evaluation sets do.
    pub fn evaluate(&self, state: &mut Packed, forces: &mut Forces) {
        self.evaluate_where(state, forces, |_, term, state| term.is_used(state));
    }

    /// [`ForceTerms::evaluate`] with the `used` flags (one per registered
    /// term) known.
    pub fn evaluate_used(&self, state: &mut Packed, forces: &mut Forces, used: &[bool]) {
        self.evaluate_where(state, forces, |k, _, _| used[k]);
    }

    fn evaluate_where(
        &self,
        state: &mut Packed,
        forces: &mut Forces,
        used: impl Fn(usize, &dyn ForceTerm, &Packed) -> bool,
    ) {
        state.update_geometry();
        forces.reset(state.pos.len(), self.len());
        state.update_tensions();
        for (k, (term, energy)) in self.terms.iter().zip(&mut forces.energy).enumerate() {
            if used(k, term.as_ref(), state) {
                *energy = term.add_forces(state, &mut forces.node);
            }
        }
    }
}
