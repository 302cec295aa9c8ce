//! Pure math on packed arrays: geometry, the terms of the potential (forces,
//! stiffness, stability limits), tension rules and friction-operator blocks.
//! Knows nothing of the ECS or UI.

pub mod contact;
pub mod crossing;
pub mod friction;
pub mod geometry;
pub mod kinds;
pub mod kinematics;
pub mod mesh;
pub mod move_bound;
pub mod overlap;
pub mod packed;
pub mod params;
pub mod rearrange;
pub mod tension;
pub mod terms;
pub mod topology_patch;
