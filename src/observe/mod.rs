//! Observables (cell and cluster velocity, cluster angular velocity, the torque
//! N_z of the surface flow and zeta of Sec. 3.7, the Eq. 11 turnover velocity),
//! their periodic recording and the steady-state fits of a run.

pub mod events;
pub mod measures;
pub mod recorder;
pub mod summary;
