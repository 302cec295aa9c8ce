//! Pure math on packed arrays: geometry, potential terms and their gradients,
//! tension rules and friction-operator blocks. Knows nothing of the ECS or UI.

pub mod crossing;
pub mod friction;
pub mod geometry;
pub mod kinematics;
pub mod mesh;
pub mod packed;
pub mod params;
pub mod potential;
pub mod stiffness;
pub mod tension;
pub mod topology_patch;
