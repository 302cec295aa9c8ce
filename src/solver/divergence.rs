//! Divergence detection after each step, on the packed arrays: inverted cells,
//! crossing segments (every 100 steps), the step-to-step velocity reversal of an
//! explicit step beyond its stability limit (blow-up or the bounded zig-zag of
//! bending; nodes chattering across a wall's kink are exempt), and energy rising
//! where the dynamics must lower it. Non-finite values are caught earlier, by
//! the integrator. On detection the positions go back to the last good state.

use super::failure::{Failed, FailureSite, StepFailure};
use crate::physics::crossing::CrossingFinder;
use crate::physics::geometry::signed_area;
use crate::physics::mesh::NO_CELL;
use crate::physics::packed::Packed;
use glam::DVec2;

/// Consecutive sharp velocity reversals of one node that mark an unstable step.
const REVERSALS_TO_FAIL: u8 = 4;

/// Steps between two searches for crossing segments (an O(n log n) grid search).
const CROSSING_CHECK_EVERY: u64 = 100;

/// State of the divergence checks across steps: the previous velocities and
/// energy, a reversal count per node and the last good positions.
#[derive(Clone, Debug, Default)]
pub struct DivergenceCheck {
    generation: Option<u64>,
    previous_velocity: Vec<DVec2>,
    /// Mean square of `previous_velocity`, the scale below which a reversal
    /// is too small to count.
    previous_mean_square: f64,
    /// Largest |v|^2 of the velocities checked last.
    largest_square: f64,
    reversals: Vec<u8>,
    previous_energy: Option<f64>,
    /// Whether some node reversed sharply in the last step checked.
    reversing: bool,
    checkpoint: Vec<DVec2>,
    crossings: CrossingFinder,
}

impl DivergenceCheck {
    /// Checks the step just taken (`step` counts steps taken, this one
    /// included). `generation` identifies the topology: after a change the
    /// checks restart from the current state and find nothing. On a
    /// divergence, `packed.pos` is restored to the last good positions.
    ///
    /// `energy`: Some(U) of the state the step started from when the
    /// dynamics is a gradient flow (every tension constant, every force term
    /// a potential), so that U must not rise; None otherwise.
    ///
    /// `moved_for`: Some(dt) when every node moved by dt times its velocity
    /// from the state whose geometry `packed.cells` holds (a fixed step); the
    /// cells that such a move cannot have turned inside out are then not
    /// re-measured.
    pub fn check(
        &mut self,
        generation: u64,
        packed: &mut Packed,
        velocity: &[DVec2],
        energy: Option<f64>,
        step: u64,
        moved_for: Option<f64>,
    ) -> Option<Failed> {
        let n = packed.pos.len();
        if self.generation != Some(generation) || self.reversals.len() != n {
            self.restart(generation, packed, velocity);
            return None;
        }
        let reversal = self.reversal(packed, velocity);
        let largest_move = moved_for.map(|dt| dt * self.largest_square.sqrt());
        let failure = inverted_cell(packed, largest_move)
            .or(reversal)
            .or_else(|| {
                step.is_multiple_of(CROSSING_CHECK_EVERY)
                    .then(|| self.crossing(packed))
                    .flatten()
            })
            .or_else(|| self.energy_rise(energy));
        match failure {
            Some(_) => {
                packed.pos.copy_from_slice(&self.checkpoint);
                // The velocity history stops at the failure: start afresh.
                self.generation = None;
            }
            None if !self.reversing => self.checkpoint.copy_from_slice(&packed.pos),
            None => {}
        }
        failure
    }

    /// The largest node speed of the velocities checked last.
    pub fn largest_speed(&self) -> f64 {
        self.largest_square.sqrt()
    }

    /// Starts the checks afresh from the current state.
    fn restart(&mut self, generation: u64, packed: &Packed, velocity: &[DVec2]) {
        self.generation = Some(generation);
        self.previous_velocity.clear();
        self.previous_velocity.extend_from_slice(velocity);
        self.previous_mean_square = mean_square(velocity);
        self.largest_square = velocity
            .iter()
            .map(|v| v.length_squared())
            .fold(0.0, f64::max);
        self.reversals.clear();
        self.reversals.resize(packed.pos.len(), 0);
        self.previous_energy = None;
        self.checkpoint.clear();
        self.checkpoint.extend_from_slice(&packed.pos);
        self.crossings.reserve_for(&packed.topo);
    }

    /// Counts sharp reversals (the velocity turned by more than 120 degrees and
    /// is not small against the rms velocity of the previous step) and reports
    /// a node that reversed on `REVERSALS_TO_FAIL` consecutive steps. Keeps
    /// `velocity` as the previous velocity of the next check, in the same pass.
    fn reversal(&mut self, packed: &Packed, velocity: &[DVec2]) -> Option<Failed> {
        let walls = packed.walls.as_ref();
        let floor = 0.01 * self.previous_mean_square;
        let (mut sum_square, mut largest_square) = (0.0, 0.0f64);
        // A node chattering across a wall's kink (a force that switches on and
        // off) reverses too, and so do its neighbours through the friction
        // coupling: nodes within a segment length of a wall are exempt.
        let wall_band = walls.map(|_| packed.segs.length.iter().copied().fold(0.0, f64::max));
        let at_wall = |i: usize| {
            walls
                .zip(wall_band)
                .is_some_and(|(w, band)| (packed.pos[i].y.abs() - w.d).abs() < band)
        };
        let mut worst = None;
        self.reversing = false;
        for (i, ((v, prev), count)) in velocity
            .iter()
            .zip(&mut self.previous_velocity)
            .zip(&mut self.reversals)
            .enumerate()
        {
            let (dot, vv) = (v.dot(*prev), v.length_squared());
            let prev_square = prev.length_squared();
            *prev = *v;
            sum_square += vv;
            largest_square = largest_square.max(vv);
            // dot < -|v| |prev| / 2, without square roots; `&` rather than
            // `&&` keeps the loop free of branches that reversals would
            // mispredict. The wall test runs only for a sharp reversal.
            let sharp =
                (dot < 0.0) & (dot * dot > 0.25 * vv * prev_square) & (vv > floor) && !at_wall(i);
            *count = if sharp { count.saturating_add(1) } else { 0 };
            self.reversing |= sharp;
            if *count >= REVERSALS_TO_FAIL && worst.is_none() {
                worst = Some(i);
            }
        }
        self.previous_mean_square = sum_square / velocity.len().max(1) as f64;
        self.largest_square = largest_square;
        let node = worst?;
        let cell = (0..packed.topo.cell_count())
            .find(|&c| packed.topo.ring(c).contains(&(node as u32)))
            .unwrap_or(0);
        Some((
            StepFailure::Reversal {
                at: packed.pos[node],
            },
            FailureSite::node(cell, node),
        ))
    }

    /// The first pair of crossing segments, if any.
    fn crossing(&mut self, packed: &Packed) -> Option<Failed> {
        let bin = packed
            .segs
            .length
            .iter()
            .copied()
            .fold(0.0, f64::max)
            .max(1e-9);
        let (a, b) = self
            .crossings
            .first_crossing(&packed.topo, &packed.pos, bin)?;
        let cells = |s: u32| packed.topo.segment_cells[s as usize];
        let free = |s: u32| cells(s).contains(&NO_CELL);
        let cell = |s: u32| cells(s).into_iter().find(|&c| c != NO_CELL).unwrap_or(0);
        let site = FailureSite {
            cells: [Some(cell(a) as usize), Some(cell(b) as usize)],
            node: None,
        };
        let failure = if free(a) && free(b) {
            StepFailure::SurfacesCrossed
        } else {
            StepFailure::Crossing
        };
        Some((failure, site))
    }

    /// A rise of the energy (of the state the step started from) of a
    /// gradient flow.
    fn energy_rise(&mut self, energy: Option<f64>) -> Option<Failed> {
        let previous = std::mem::replace(&mut self.previous_energy, energy)?;
        let energy = energy?;
        let failure = StepFailure::EnergyRise {
            from: previous,
            to: energy,
        };
        (energy > previous + 1e-10 * previous.abs().max(1.0))
            .then_some((failure, FailureSite::default()))
    }
}

/// Mean of |v|^2 over the nodes.
fn mean_square(velocity: &[DVec2]) -> f64 {
    velocity.iter().map(|v| v.length_squared()).sum::<f64>() / velocity.len().max(1) as f64
}

/// The first cell whose signed area is not positive. With `largest_move`
/// (no node moved further since `packed.cells` was measured), a cell of area
/// A and perimeter P whose n nodes each moved at most d changed its area by
/// at most d P + n d^2 / 2, so it is measured again only when that bound
/// reaches half its area.
fn inverted_cell(packed: &Packed, largest_move: Option<f64>) -> Option<Failed> {
    (0..packed.topo.cell_count()).find_map(|cell| {
        let ring = packed.topo.ring(cell);
        if let Some(d) = largest_move {
            let bound = d * packed.cells.perimeter[cell] + 0.5 * ring.len() as f64 * d * d;
            if bound < 0.5 * packed.cells.area[cell] {
                return None;
            }
        }
        let area = signed_area(ring, &packed.pos);
        (area.is_nan() || area <= 0.0)
            .then_some((StepFailure::Inverted { area }, FailureSite::cell(cell)))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::params::{CellParams, InnerTension, TensionRule};

    /// A regular 12-gon cell of radius 1 with constant tension.
    fn ring() -> Packed {
        let pos = (0..12)
            .map(|i| DVec2::from_angle(i as f64 * std::f64::consts::TAU / 12.0))
            .collect();
        Packed::new(
            pos,
            &[(0..12).collect()],
            vec![CellParams::default()],
            vec![TensionRule::Constant { gamma: 1.0 }],
            vec![0.0],
            InnerTension::SumOfRules,
        )
        .unwrap()
    }

    #[test]
    fn an_inverted_cell_is_reported_and_the_last_good_state_restored() {
        let mut packed = ring();
        let velocity = vec![DVec2::ZERO; 12];
        let mut check = DivergenceCheck::default();
        assert_eq!(check.check(0, &mut packed, &velocity, None, 1, None), None);
        let good = packed.pos.clone();
        // Mirror the cell: its ring turns clockwise.
        packed.pos.iter_mut().for_each(|p| p.x = -p.x);
        let found = check.check(0, &mut packed, &velocity, None, 2, None);
        assert!(
            matches!(found, Some((StepFailure::Inverted { area }, site)) if area < 0.0 && site == FailureSite::cell(0)),
            "{found:?}"
        );
        assert_eq!(packed.pos, good);
        // A new topology generation restarts the checks from the current state.
        packed.pos.iter_mut().for_each(|p| p.x = -p.x);
        assert_eq!(check.check(1, &mut packed, &velocity, None, 3, None), None);
    }

    #[test]
    fn a_step_that_turns_a_cell_inside_out_is_caught_by_the_move_bound() {
        let mut packed = ring();
        packed.update_geometry();
        let mut check = DivergenceCheck::default();
        let still = vec![DVec2::ZERO; 12];
        assert_eq!(
            check.check(0, &mut packed, &still, None, 1, Some(1.0)),
            None
        );
        // Velocities that mirror the cell in one unit step.
        let velocity: Vec<DVec2> = packed
            .pos
            .iter()
            .map(|p| DVec2::new(-2.0 * p.x, 0.0))
            .collect();
        let start = packed.pos.clone();
        for (p, v) in packed.pos.iter_mut().zip(&velocity) {
            *p += *v;
        }
        let found = check.check(0, &mut packed, &velocity, None, 2, Some(1.0));
        assert!(
            matches!(found, Some((StepFailure::Inverted { .. }, site)) if site == FailureSite::cell(0)),
            "{found:?}"
        );
        assert_eq!(packed.pos, start);
    }

    #[test]
    fn a_node_reversing_on_consecutive_steps_is_reported() {
        let mut packed = ring();
        let mut velocity = vec![DVec2::new(0.0, 0.1); 12];
        let mut check = DivergenceCheck::default();
        check.check(0, &mut packed, &velocity, None, 1, None);
        let mut found = None;
        for step in 2..10 {
            velocity[3] = -velocity[3];
            found = check.check(0, &mut packed, &velocity, None, step, None);
            if found.is_some() {
                assert_eq!(step, 1 + u64::from(REVERSALS_TO_FAIL));
                break;
            }
        }
        assert!(
            matches!(
                found,
                Some((StepFailure::Reversal { .. }, site)) if site == FailureSite::node(0, 3)
            ),
            "{found:?}"
        );
    }
}
