//! Reading a simulation: nodes, cells and clusters by stable id, the
//! evaluated state, and a view of the packed arrays for kernel-level work.

use super::Simulation;
use crate::model::components::NodeId;
use crate::observe::measures::{ClusterMotion, cell_velocities, cluster_motion};
use crate::observe::recorder::mean_radius;
use crate::physics::packed::Packed;
use crate::physics::terms::Forces;
use glam::DVec2;

/// A read-only view of a simulation's packed arrays.
#[derive(Clone, Copy, Debug)]
pub struct PackedView<'a> {
    /// Positions, topology, coefficients, and the geometry and tensions of
    /// the last evaluation (the start of the last step, the last sample, or
    /// the last edit).
    pub state: &'a Packed,
    /// Node velocities of the last step.
    pub velocity: &'a [DVec2],
    /// Forces and energies of the last evaluation.
    pub forces: &'a Forces,
    /// The stable id of each packed cell.
    pub cell_ids: &'a [u32],
    /// Changes whenever the packed topology does.
    pub topology_generation: u64,
}

/// A copy of a simulation's state with its geometry, tensions and forces
/// evaluated at the current positions.
#[derive(Clone, Debug)]
pub struct EvaluatedState {
    /// Positions, topology, coefficients, geometry and tensions.
    pub packed: Packed,
    /// Forces and energies.
    pub forces: Forces,
}

/// One node now.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NodeState {
    /// Stable id (kept across remeshing; new nodes get new ids).
    pub id: NodeId,
    /// Position.
    pub position: DVec2,
    /// Velocity over the last step (zero before the first step).
    pub velocity: DVec2,
}

/// One cell now.
#[derive(Clone, Debug, PartialEq)]
pub struct CellState {
    /// Stable id.
    pub id: u32,
    /// Its ring of nodes, counter-clockwise.
    pub ring: Vec<NodeId>,
    /// Area centroid.
    pub centroid: DVec2,
    /// Velocity of the area centroid over the last step.
    pub velocity: DVec2,
    /// Area.
    pub area: f64,
    /// Perimeter.
    pub perimeter: f64,
    /// Mean distance of the ring's nodes from the centroid.
    pub radius: f64,
    /// Its polarity angle (radians, 0 = +x): the state that velocity
    /// alignment turns and [`Simulation::set_polarity`] sets.
    pub polarity: f64,
    /// The polarity angle its tension rule acts with: `polarity`, or for
    /// the rotational rule the direction to the cluster centre minus pi/2.
    pub effective_polarity: f64,
    /// Index of its cluster in [`Simulation::clusters`].
    pub cluster: u32,
}

/// One cluster of adhering cells now.
#[derive(Clone, Debug, PartialEq)]
pub struct ClusterState {
    /// Stable ids of its cells.
    pub cells: Vec<u32>,
    /// Centre, velocity, angular velocity and the torque terms of Sec. 3.7.
    pub motion: ClusterMotion,
}

impl Simulation {
    /// The packed arrays of the current state, for kernels, renderers and
    /// benchmarks. Packed indices change whenever the topology does (every
    /// remesh event renumbers some nodes and segments); the ids of
    /// [`Simulation::nodes`] and [`Simulation::cells`] do not.
    pub fn packed(&self) -> PackedView<'_> {
        let engine = self.engine();
        PackedView {
            state: &engine.packed,
            velocity: &engine.velocity,
            forces: &engine.forces,
            cell_ids: &engine.cell_ids,
            topology_generation: engine.topology_generation,
        }
    }

    /// The stable id of each packed node.
    pub fn node_ids(&self) -> Vec<NodeId> {
        let engine = self.engine();
        engine
            .node_entities
            .iter()
            .map(|&e| {
                *self
                    .world
                    .get::<NodeId>(e)
                    .expect("every packed node has an id")
            })
            .collect()
    }

    /// A copy of the current state evaluated: geometry, tensions, forces and
    /// energies of the current positions.
    pub fn evaluated_state(&self) -> EvaluatedState {
        let engine = self.engine();
        let (mut packed, mut forces) = (engine.packed.clone(), engine.forces.clone());
        engine.terms.evaluate(&mut packed, &mut forces);
        EvaluatedState { packed, forces }
    }

    /// The potential energy U of the current state.
    pub fn energy(&self) -> f64 {
        self.evaluated_state().forces.total_energy()
    }

    /// Every node, in packed order.
    pub fn nodes(&self) -> Vec<NodeState> {
        let engine = self.engine();
        let nodes = self.node_ids().into_iter().zip(&engine.packed.pos);
        nodes
            .zip(&engine.velocity)
            .map(|((id, &position), &velocity)| NodeState {
                id,
                position,
                velocity,
            })
            .collect()
    }

    /// The node with stable id `id`, if there is one.
    pub fn node(&self, id: NodeId) -> Option<NodeState> {
        self.nodes().into_iter().find(|n| n.id == id)
    }

    /// Every cell, by ascending id.
    pub fn cells(&self) -> Vec<CellState> {
        let state = self.evaluated_state().packed;
        let engine = self.engine();
        let node_ids = self.node_ids();
        let velocity = cell_velocities(&state, &engine.velocity);
        (0..state.topo.cell_count())
            .map(|c| CellState {
                id: engine.cell_ids[c],
                ring: state
                    .topo
                    .ring(c)
                    .iter()
                    .map(|&i| node_ids[i as usize])
                    .collect(),
                centroid: state.cells.centroid[c],
                velocity: velocity[c],
                area: state.cells.area[c],
                perimeter: state.cells.perimeter[c],
                radius: mean_radius(&state, c),
                polarity: state.polarity[c],
                effective_polarity: state.phi[c],
                cluster: state.cluster_of[c],
            })
            .collect()
    }

    /// The cell with stable id `id`, if there is one.
    pub fn cell(&self, id: u32) -> Option<CellState> {
        self.cells().into_iter().find(|c| c.id == id)
    }

    /// Every cluster (connected group of adhering cells), numbered in order
    /// of their lowest cell id.
    pub fn clusters(&self) -> Vec<ClusterState> {
        let state = self.evaluated_state().packed;
        let engine = self.engine();
        let velocity = cell_velocities(&state, &engine.velocity);
        let motion = cluster_motion(&state, &engine.velocity, &velocity);
        let mut clusters: Vec<ClusterState> = motion
            .into_iter()
            .map(|motion| ClusterState {
                cells: Vec::new(),
                motion,
            })
            .collect();
        for (c, &k) in state.cluster_of.iter().enumerate() {
            clusters[k as usize].cells.push(engine.cell_ids[c]);
        }
        clusters
    }
}
