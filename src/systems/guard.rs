//! Divergence detection after each step: non-finite values (caught by the
//! integrator), inverted cells, crossing segments (every 100 steps), the step-to-step velocity reversal of an
//! explicit step beyond its stability limit (blow-up or the bounded zig-zag of
//! bending; nodes chattering across a wall's kink are exempt), and energy rising where the dynamics must lower it. On detection
//! the run stops at the last good state with a message naming the step, the
//! cell and what to change.

use super::engine::{Engine, StepError};
use crate::model::components::Cell;
use crate::model::resources::{Clock, WallsRes};
use crate::physics::crossing::CrossingFinder;
use crate::physics::geometry::signed_area;
use crate::physics::params::TensionRule;
use crate::solver::Method;
use bevy_ecs::prelude::*;
use glam::DVec2;

/// Consecutive sharp velocity reversals of one node that mark an unstable step.
const REVERSALS_TO_FAIL: u8 = 4;

/// State of the divergence checks.
#[derive(Resource, Clone, Debug, Default)]
pub struct Guard {
    generation: u64,
    previous_velocity: Vec<DVec2>,
    reversals: Vec<u8>,
    previous_energy: Option<f64>,
    checkpoint: Vec<DVec2>,
    crossings: CrossingFinder,
}

/// Steps between two searches for crossing segments (an O(n log n) grid search).
const CROSSING_CHECK_EVERY: u64 = 100;

/// The divergence checks; see the module documentation.
pub fn guard(
    mut engine: ResMut<Engine>,
    mut guard: ResMut<Guard>,
    clock: Res<Clock>,
    walls: Option<Res<WallsRes>>,
    cells: Query<&Cell>,
) {
    let engine = &mut *engine;
    let guard = &mut *guard;
    let packed = &engine.packed;
    let n = packed.pos.len();
    if guard.generation != engine.topology_generation || guard.reversals.len() != n {
        guard.generation = engine.topology_generation;
        guard.previous_velocity.clear();
        guard.previous_velocity.extend_from_slice(&engine.velocity);
        guard.reversals.clear();
        guard.reversals.resize(n, 0);
        guard.previous_energy = None;
        guard.checkpoint.clear();
        guard.checkpoint.extend_from_slice(&packed.pos);
        guard.crossings.reserve_for(&packed.topo);
        return;
    }
    let step = clock.steps.saturating_sub(1);
    let cell_id = |c: usize| {
        cells
            .get(engine.cell_entities[c])
            .map_or(c as u32, |cell| cell.id)
    };
    let method = engine.stepper.method;
    let change = match method {
        Method::Explicit => {
            "reduce dt or use the implicit integrator (integrator.method: Implicit)"
        }
        Method::Implicit => "reduce dt",
    };
    let mut failure = None;
    for c in 0..packed.topo.cell_count() {
        let area = signed_area(packed.topo.ring(c), &packed.pos);
        if area.is_nan() || area <= 0.0 {
            failure = Some(format!(
                "cell {} turned inside out (area {area:.3e}); {change}",
                cell_id(c)
            ));
            break;
        }
    }
    if failure.is_none() {
        let rms = (engine
            .velocity
            .iter()
            .map(|v| v.length_squared())
            .sum::<f64>()
            / n.max(1) as f64)
            .sqrt();
        let wall_band = packed.segs.length.iter().copied().fold(0.0, f64::max);
        let mut worst: Option<usize> = None;
        let mut any_reversal = false;
        for (i, (v, prev)) in engine
            .velocity
            .iter()
            .zip(&guard.previous_velocity)
            .enumerate()
        {
            // A node chattering across a wall's kink (a force that switches on and
            // off) reverses too, and so do its neighbours through the friction
            // coupling: nodes within a segment length of a wall are exempt.
            let at_wall = walls
                .as_ref()
                .is_some_and(|w| (packed.pos[i].y.abs() - w.0.d).abs() < wall_band);
            let sharp = !at_wall
                && v.dot(*prev) < -0.5 * v.length() * prev.length()
                && v.length() > 0.1 * rms;
            guard.reversals[i] = if sharp {
                guard.reversals[i].saturating_add(1)
            } else {
                0
            };
            any_reversal |= sharp;
            if guard.reversals[i] >= REVERSALS_TO_FAIL && worst.is_none() {
                worst = Some(i);
            }
        }
        if let Some(i) = worst {
            let c = (0..packed.topo.cell_count())
                .find(|&c| packed.topo.ring(c).contains(&(i as u32)))
                .unwrap_or(0);
            failure = Some(format!(
                "node velocities reverse every step near cell {} (node index {i} at ({:.4}, {:.4})): the time step exceeds the stability limit; {change}",
                cell_id(c),
                packed.pos[i].x,
                packed.pos[i].y
            ));
        }
        if failure.is_none() && clock.steps.is_multiple_of(CROSSING_CHECK_EVERY) {
            let bin = packed
                .segs
                .length
                .iter()
                .copied()
                .fold(0.0, f64::max)
                .max(1e-9);
            if let Some((a, b)) = guard
                .crossings
                .first_crossing(&packed.topo, &packed.pos, bin)
            {
                let [ca, _] = packed.topo.segment_cells[a as usize];
                let [cb, _] = packed.topo.segment_cells[b as usize];
                failure = Some(format!(
                    "segments of cells {} and {} cross (a cell folded over itself or two cells overlap); {change}",
                    cell_id(ca as usize),
                    cell_id(cb as usize)
                ));
            }
        }
        let energy = packed.energy.total();
        let must_fall = packed
            .rules
            .iter()
            .all(|r| matches!(r, TensionRule::Constant { .. }));
        if failure.is_none()
            && must_fall
            && let Some(prev) = guard.previous_energy
            && energy > prev + 1e-10 * prev.abs().max(1.0)
        {
            failure = Some(format!(
                "the energy rose from {prev:.6e} to {energy:.6e} although the tension is constant; {change}"
            ));
        }
        guard.previous_energy = Some(energy);
        if failure.is_none() && !any_reversal {
            guard.checkpoint.copy_from_slice(&packed.pos);
        }
    }
    guard.previous_velocity.copy_from_slice(&engine.velocity);
    if let Some(message) = failure {
        engine.packed.pos.copy_from_slice(&guard.checkpoint);
        engine.ecs_stale = true;
        engine.error = Some(StepError {
            step,
            t: clock.t,
            message,
        });
    }
}
