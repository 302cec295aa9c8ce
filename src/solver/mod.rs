//! Solving the force balance M rdot = F: the sparse SPD friction operator and
//! the time integrators.

pub mod explicit;
pub mod implicit;
pub mod ldl;
pub mod operator;
pub mod pattern;
pub mod sparse;
