//! The step schedule: pack -> tensions -> forces -> assemble friction operator
//! -> solve and integrate -> polarity -> remesh -> observe, as thin adapters
//! from the ECS to the physics kernels and the solver.

pub mod engine;
pub mod guard;
pub mod polarity;
pub mod remesh;
pub mod schedule;
pub mod simulation;
pub mod step;
