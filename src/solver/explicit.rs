//! The paper's explicit Euler step: solve M rdot = F for the node velocities,
//! then r += dt rdot.

use super::sparse::{FrictionSolver, SolveError};
use crate::physics::packed::Packed;
use glam::DVec2;

/// Node velocities rdot = M^-1 F from the current forces and friction blocks.
/// `rhs` is a reusable buffer of twice the node count.
pub fn velocities(
    packed: &Packed,
    solver: &mut FrictionSolver,
    rhs: &mut Vec<f64>,
    out: &mut Vec<DVec2>,
) -> Result<(), SolveError> {
    solver.assemble(&packed.blocks);
    solver.factorize()?;
    rhs.clear();
    rhs.extend(packed.forces.iter().flat_map(|f| [f.x, f.y]));
    solver.solve_in_place(rhs);
    out.clear();
    out.extend(rhs.chunks_exact(2).map(|c| DVec2::new(c[0], c[1])));
    Ok(())
}

pub use super::stepper::advance;
