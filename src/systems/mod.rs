//! The step schedule and its systems, thin adapters from the ECS to the
//! physics kernels and the solver: an evaluation (geometry, tensions, force
//! terms), the integrator (assembly, step, divergence checks), polarity
//! dynamics, topology events (remeshing) and the observers. The
//! [`Simulation`](crate::simulation::Simulation) facade drives it; the
//! engine's state and its systems are internal.

pub mod contact_events;
pub(crate) mod engine;
pub(crate) mod evaluate;
pub(crate) mod integrate;
pub(crate) mod patch;
pub(crate) mod polarity;
pub mod remesh;
pub mod schedule;
