//! A force term from outside the crate: a uniform traction field per unit
//! length of membrane, as a substrate gradient the cells follow would exert
//! (haptotaxis), added to a scene without touching the crate.
//!
//! A cell with a non-polar tension moves only under the field. The field
//! puts f (l_prev + l_next) / 2 on each node; the friction operator of a
//! rigid translation at velocity V puts eta V (l_prev + l_next) / 2 on it, so
//! the cell translates at exactly V = f / eta, whatever its mesh: the
//! example checks that.
//!
//! ```sh
//! cargo run --release --example custom_force
//! ```

use cellflow::prelude::*;

/// A uniform force per unit length of membrane.
struct TractionField {
    /// Force per unit length.
    force: DVec2,
}

impl ForceTerm for TractionField {
    fn name(&self) -> &'static str {
        "traction"
    }

    fn is_used(&self, _state: &Packed) -> bool {
        self.force != DVec2::ZERO
    }

    fn add_forces(&self, state: &Packed, forces: &mut [DVec2]) -> f64 {
        // Half of each segment's length belongs to each of its nodes.
        for (s, &[a, b]) in state.topo.segments.iter().enumerate() {
            let f = 0.5 * state.segs.length[s] * self.force;
            forces[a as usize] += f;
            forces[b as usize] += f;
        }
        // Not the gradient of an energy (the lengths are held fixed), so the
        // energy it reports is 0 and it says so below.
        0.0
    }

    fn is_potential(&self) -> bool {
        false
    }

    // No `add_stiffness`: the field does not depend on the positions, so an
    // implicit step treats it exactly as it is, explicitly. No
    // `stability_limit`: it does not limit the explicit step either.
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let field = DVec2::new(0.05, 0.02);
    let scene = Scene {
        name: "traction_field".into(),
        params: CellParams {
            k: 100.0,
            ..Default::default()
        },
        // The same tension all round: without the field the cell stays put.
        tension: TensionRule::Constant { gamma: 1.0 },
        ..Default::default()
    };
    let mut sim = Simulation::from_scene(&scene)?.with_force_term(TractionField { force: field });
    // Settle, then measure the centroid's drift.
    sim.run_until(0.5, |_| {})?;
    let (t0, c0) = (sim.time(), sim.cells()[0].centroid);
    sim.run_until(2.5, |_| {})?;
    let velocity = (sim.cells()[0].centroid - c0) / (sim.time() - t0);
    let expected = field / scene.params.eta_par;
    println!(
        "drift ({:.5}, {:.5}), expected f / eta = ({:.5}, {:.5}): {:.2e} relative",
        velocity.x,
        velocity.y,
        expected.x,
        expected.y,
        (velocity - expected).length() / expected.length()
    );
    Ok(())
}
