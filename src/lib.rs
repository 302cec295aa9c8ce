//! cellflow: K. Sato's 2D cell membrane model of cells migrating on a substrate.
//!
//! Cells are counter-clockwise polygons; adhering cells share the nodes and segments
//! of their common boundary. Every node is kept in force balance between a potential
//! (area, perimeter, bending, polarity-dependent surface tension, walls) and a
//! dissipation function (substrate friction per unit length and internal viscosity).

pub mod analytic;
pub mod bench;
pub mod figures;
pub mod gui;
pub mod model;
pub mod observe;
pub mod physics;
pub mod random;
pub mod render;
pub mod run;
pub mod scene;
pub mod solver;
pub mod sweep;
pub mod systems;
pub mod vtk;
