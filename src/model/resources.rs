//! Scene-wide resources. Optional features (walls, remeshing) are resources that
//! exist only when the scene uses them, so their systems are not scheduled otherwise.

use crate::physics::params::{InnerTension, Walls};
use bevy_ecs::prelude::*;

/// The walls of a channel scene.
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct WallsRes(pub Walls);

/// Remeshing lengths (Fig. 1B).
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct Remeshing {
    /// Segments longer than this are split at their midpoint.
    pub l_long: f64,
    /// Segments shorter than this are collapsed to their midpoint.
    pub l_short: f64,
}

/// Tension convention of shared segments.
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct InnerTensionRes(pub InnerTension);

/// Simulated time and step counter.
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct Clock {
    /// Simulated time.
    pub t: f64,
    /// Time step.
    pub dt: f64,
    /// Steps taken since the simulation was built.
    pub steps: u64,
}

/// Next free stable ids for nodes and cells created by remeshing or editing.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq)]
pub struct IdCounter {
    /// Next node id.
    pub next_node: u32,
    /// Next cell id.
    pub next_cell: u32,
}

/// Seed of the random number stream (polarity noise).
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct Rng(pub u64);

impl Rng {
    /// Next uniform number in [0, 1) (SplitMix64; deterministic across platforms).
    pub fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Next standard normal number (Box-Muller).
    pub fn normal(&mut self) -> f64 {
        let u1 = self.uniform().max(f64::MIN_POSITIVE);
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}
