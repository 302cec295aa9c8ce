//! The cell network as ECS entities: nodes, segments (one entity per boundary,
//! shared by two adhering cells) and cells (CCW rings), plus the scene-wide
//! resources. The ECS is the source of truth for topology and for editing.

pub mod components;
pub mod draw;
pub mod edit;
pub mod invariants;
pub mod relink;
pub mod resources;
