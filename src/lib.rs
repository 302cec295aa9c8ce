//! cellflow: K. Sato's 2D cell membrane model of cells migrating on a substrate.
//!
//! Cells are counter-clockwise polygons; adhering cells share the nodes and segments
//! of their common boundary. Every node is kept in force balance between a potential
//! (area, perimeter, bending, polarity-dependent surface tension, walls) and a
//! dissipation function (substrate friction per unit length and internal viscosity).
//!
//! The library's entry point is [`Simulation`](simulation::Simulation): build it
//! from a [`Scene`](scene::Scene) (in code, or a RON file), step it, read nodes,
//! cells and clusters by stable id, and edit it between steps. New forces enter
//! through [`ForceTerm`](physics::terms::ForceTerm) (see `docs/extending.md`).
//! The [`prelude`] has what a program needs.
//!
//! ```
//! use cellflow::prelude::*;
//!
//! // The built-in default scene: a migrating four-cell cluster.
//! let mut sim = Simulation::from_scene(&default_scene())?;
//! let start = sim.clusters()[0].motion.centre;
//! sim.run_until(0.05, |_| {})?;
//! let moved = sim.clusters()[0].motion.centre - start;
//! assert!(moved.x > 0.0, "the cluster migrates along its polarity (+x)");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![warn(missing_docs)]

pub mod analytic;
pub mod atomic_file;
pub mod bench;
pub mod figures;
#[cfg(feature = "gui")]
pub mod gui;
pub mod model;
pub mod observe;
pub mod parallel;
pub mod physics;
pub mod random;
pub mod render;
pub mod run;
pub mod scene;
pub mod simulation;
pub mod solver;
pub mod sweep;
pub mod systems;
pub mod vtk;

/// What a program driving simulations needs, in one import:
/// `use cellflow::prelude::*;`.
pub mod prelude {
    pub use crate::model::components::NodeId;
    pub use crate::physics::packed::Packed;
    pub use crate::physics::params::{CellParams, InnerTension, Remesh, TensionRule, Walls};
    pub use crate::physics::terms::{
        ForceTerm, LimitScale, StiffnessPattern, StiffnessSink, limit_of_rate,
    };
    pub use crate::scene::{Geometry, Layout, Scene, SceneError, default_scene, load};
    pub use crate::simulation::{
        CellState, ClusterState, EditError, NodeState, PackedView, Simulation,
    };
    pub use crate::solver::Method;
    pub use crate::solver::failure::{StepError, StepFailure};
    pub use glam::DVec2;
}
