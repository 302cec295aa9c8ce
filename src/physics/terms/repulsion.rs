//! The contact repulsion between free surfaces (docs/model.md section 12):
//! for each contact pair (free node n, free segment s) at distance d below
//! the range r, U = k / 2 (r - d)^2.
//!
//! The distance is to the closest point c = a + u (b - a) of s, so the force
//! k (r - d) along the unit normal (n - c) / d pushes the node away and its
//! reaction is shared by the segment's ends as (1 - u) and u: net force and
//! torque vanish pair by pair, and the forces are the exact gradient of U
//! (d is stationary in u where u is interior, and u is fixed where clamped).
//! A node facing a vertex sees both segments at it, so the repulsion there
//! is up to twice as stiff as along a segment.

use super::{ForceTerm, LimitScale, StiffnessSink, limit_of_rate};
use crate::physics::geometry::closest_on_segment;
use crate::physics::packed::Packed;
use crate::physics::params::Contact;
use glam::{DMat2, DVec2};

/// Repulsion between free surfaces closer than `Packed::contact`'s range.
///
/// The pairs change from step to step, outside the mesh pattern the
/// implicit operator is analysed for, so the implicit integrator gets only
/// node-diagonal blocks: per pair 3 k (g_i^2) n n^T for the node and the two
/// segment ends (g = (1, -(1 - u), -u)), which by Cauchy-Schwarz bound the
/// pair's Hessian k (g g^T) (x) n n^T from above, so an implicit step stays
/// stable whatever the stiffness (at the price of extra damping of the
/// contact). Explicit steps are limited by the closed form of
/// [`ForceTerm::stability_limit`].
#[derive(Clone, Copy, Debug, Default)]
pub struct ContactRepulsion;

impl ContactRepulsion {
    /// The contact parameters if the surfaces repel and some candidate may
    /// be in range (the list says when none can be, without measuring).
    #[inline]
    fn active(state: &Packed) -> Option<&Contact> {
        state
            .contact
            .as_ref()
            .filter(|c| state.contacts.may_be_within(c.range) && c.repels())
    }

    /// Calls `each(node, a, b, u, normal, depth)` for every contact pair of
    /// `state` inside the range of `contact`.
    fn for_each_contact(
        state: &Packed,
        contact: &Contact,
        mut each: impl FnMut(usize, usize, usize, f64, DVec2, f64),
    ) {
        let range = contact.range;
        for pair in state.contacts.pairs() {
            let n = pair.node as usize;
            let [a, b] = state.topo.segments[pair.segment as usize];
            let (a, b) = (a as usize, b as usize);
            let p = state.pos[n];
            let (c, u) = closest_on_segment(p, state.pos[a], state.pos[b]);
            let d = p.distance(c);
            // At d = 0 the direction is undefined (and the surfaces cross).
            if d < range && d > 1e-12 * range {
                each(n, a, b, u, (p - c) / d, range - d);
            }
        }
    }

    /// The forces and the energy of the pairs in range (out of line: most
    /// steps have none, and return before).
    #[inline(never)]
    fn add_contact_forces(state: &Packed, contact: &Contact, forces: &mut [DVec2]) -> f64 {
        let k = contact.stiffness;
        let mut energy = 0.0;
        Self::for_each_contact(state, contact, |n, a, b, u, normal, depth| {
            let f = k * depth * normal;
            forces[n] += f;
            forces[a] -= (1.0 - u) * f;
            forces[b] -= u * f;
            energy += 0.5 * k * depth * depth;
        });
        energy
    }
}

impl ForceTerm for ContactRepulsion {
    fn name(&self) -> &'static str {
        "contact"
    }

    /// Used while some pair may come into range before the schedule is
    /// checked again: when the contact list holds candidates or is not
    /// current (after a topology change, which can make surfaces meet at
    /// once: a detachment leaves two in contact). Without candidates, no
    /// pair is within range + skin, and none can come within the range
    /// before the list is rebuilt; the simulation asks again after every
    /// step that rebuilt the list or changed the topology, so a round cell
    /// or a cluster whose free surfaces are apart does not pay for a system
    /// that has nothing to repel. A rebuild at a later stage of a
    /// multi-stage step finds every pair at least the range apart; the term
    /// then joins from the next step.
    fn is_used(&self, state: &Packed) -> bool {
        state.contact.is_some_and(|c| {
            c.repels() && (!state.contacts.is_current() || state.contacts.has_candidates())
        })
    }

    fn add_forces(&self, state: &Packed, forces: &mut [DVec2]) -> f64 {
        match Self::active(state) {
            Some(contact) => Self::add_contact_forces(state, contact, forces),
            None => 0.0,
        }
    }

    fn add_stiffness(&self, state: &Packed, sink: &mut dyn StiffnessSink) {
        let Some(contact) = Self::active(state).filter(|_| sink.is_step()) else {
            return;
        };
        let k = contact.stiffness;
        Self::for_each_contact(state, contact, |n, a, b, u, normal, _| {
            let block = |g: f64| {
                let nn = DMat2::from_cols(normal * normal.x, normal * normal.y);
                nn * (3.0 * k * g * g)
            };
            sink.node(n as u32, block(1.0));
            sink.node(a as u32, block(1.0 - u));
            sink.node(b as u32, block(u));
        });
    }

    fn stability_limit(&self, state: &Packed, scale: LimitScale) -> Option<f64> {
        let contact = state.contact.filter(|c| c.repels())?;
        // A node facing a vertex (stiffness 2k) and its reaction on the
        // facing ends, against the smallest friction eigenvalue of a ring,
        // eta l / 3: a rate of 12 k / (eta l) with a factor 2 of margin for
        // several surfaces meeting.
        limit_of_rate(12.0 * contact.stiffness / (scale.eta * scale.length))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::params::{CellParams, InnerTension, TensionRule};

    /// Two squares of side 1 whose facing sides are `gap` apart, with nodes
    /// every `h` along them, contact on.
    fn facing_squares(gap: f64, h: f64) -> Packed {
        let per_side = (1.0 / h).round() as usize;
        let mut pos = Vec::new();
        let mut rings = Vec::new();
        for (x0, shift) in [(0.0, 0.0), (1.0 + gap, 0.37 * h)] {
            let first = pos.len() as u32;
            let corners = [
                DVec2::new(x0, shift),
                DVec2::new(x0 + 1.0, shift),
                DVec2::new(x0 + 1.0, shift + 1.0),
                DVec2::new(x0, shift + 1.0),
            ];
            for side in 0..4 {
                for k in 0..per_side {
                    let t = k as f64 / per_side as f64;
                    pos.push(corners[side].lerp(corners[(side + 1) % 4], t));
                }
            }
            rings.push((first..pos.len() as u32).collect());
        }
        let mut packed = Packed::new(
            pos,
            &rings,
            vec![CellParams::default(); 2],
            vec![TensionRule::Constant { gamma: 1.0 }; 2],
            vec![0.0; 2],
            InnerTension::SumOfRules,
        )
        .unwrap();
        packed.contact = Some(Contact {
            range: 0.1,
            stiffness: 5.0,
            ..Contact::default()
        });
        packed.update_geometry();
        packed
    }

    fn forces_and_energy(packed: &Packed) -> (Vec<DVec2>, f64) {
        let mut forces = vec![DVec2::ZERO; packed.pos.len()];
        let energy = ContactRepulsion.add_forces(packed, &mut forces);
        (forces, energy)
    }

    #[test]
    fn facing_surfaces_inside_the_range_repel_with_zero_net_force_and_torque() {
        let packed = facing_squares(0.06, 0.1);
        let (forces, energy) = forces_and_energy(&packed);
        assert!(energy > 0.0);
        let net: DVec2 = forces.iter().sum();
        let torque: f64 = packed
            .pos
            .iter()
            .zip(&forces)
            .map(|(p, f)| p.perp_dot(*f))
            .sum();
        assert!(net.length() < 1e-12, "net force {net}");
        assert!(torque.abs() < 1e-12, "net torque {torque}");
        // The left square is pushed to -x, the right one to +x.
        let n = packed.pos.len() / 2;
        let left: f64 = forces[..n].iter().map(|f| f.x).sum();
        assert!(left < 0.0);
        // Out of range: nothing.
        let apart = facing_squares(0.15, 0.1);
        assert_eq!(forces_and_energy(&apart).1, 0.0);
    }

    #[test]
    fn forces_are_the_gradient_of_the_energy() {
        let mut packed = facing_squares(0.05, 0.1);
        let (forces, _) = forces_and_energy(&packed);
        let h = 1e-7;
        let mut checked = 0;
        for (i, force) in forces.iter().enumerate() {
            if *force == DVec2::ZERO {
                continue;
            }
            for axis in 0..2 {
                let mut energy_at = |delta: f64| {
                    let mut p = packed.pos[i];
                    p[axis] += delta;
                    let saved = std::mem::replace(&mut packed.pos[i], p);
                    let e = forces_and_energy(&packed).1;
                    packed.pos[i] = saved;
                    e
                };
                let derivative = (energy_at(h) - energy_at(-h)) / (2.0 * h);
                assert!(
                    (force[axis] + derivative).abs() < 1e-6,
                    "node {i} axis {axis}: force {} against -dU/dx {}",
                    force[axis],
                    -derivative
                );
                checked += 1;
            }
        }
        assert!(checked > 8);
    }

    #[test]
    fn the_limit_scales_with_friction_and_length_over_stiffness() {
        let packed = facing_squares(0.05, 0.1);
        let limit = |eta, length| {
            ContactRepulsion
                .stability_limit(&packed, LimitScale { eta, length })
                .unwrap()
        };
        assert!((limit(1.0, 0.12) - 0.12 / (6.0 * 5.0)).abs() < 1e-15);
        assert!((limit(2.0, 0.12) - 2.0 * limit(1.0, 0.12)).abs() < 1e-15);
    }
}
