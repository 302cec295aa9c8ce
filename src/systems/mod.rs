//! The step schedule: advance (forces, friction, integrator, divergence checks
//! on the packed arrays) -> polarity -> remesh -> observe, as thin adapters
//! from the ECS to the physics kernels and the solver; `Simulation` packs what
//! was edited through the world before a step.

pub mod engine;
pub mod patch;
pub mod polarity;
pub mod remesh;
pub mod schedule;
pub mod simulation;
pub mod step;
