//! The paper's explicit Euler step: solve M rdot = F for the node velocities,
//! then r += dt rdot.

use super::sparse::{FrictionSolver, SolveError};
use crate::physics::packed::Packed;
use glam::DVec2;

/// Node velocities rdot = M^-1 F from `forces` and the friction blocks of
/// `packed`. `rhs` is a reusable buffer of twice the node count.
pub fn velocities(
    packed: &Packed,
    forces: &[DVec2],
    solver: &mut FrictionSolver,
    rhs: &mut Vec<f64>,
    out: &mut Vec<DVec2>,
) -> Result<(), SolveError> {
    solver.assemble(&packed.blocks);
    solver.factorize()?;
    rhs.clear();
    rhs.extend(forces.iter().flat_map(|f| [f.x, f.y]));
    solver.solve_in_place(rhs);
    out.clear();
    out.extend(rhs.chunks_exact(2).map(|c| DVec2::new(c[0], c[1])));
    Ok(())
}

pub use super::stepper::advance;
