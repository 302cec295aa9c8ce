//! Scene-wide resources. Optional features (walls, remeshing) are resources that
//! exist only when the scene uses them, so their systems are not scheduled otherwise.

use crate::physics::kinds::KindTensions;
use crate::physics::params::{Contact, InnerTension, Remesh, Walls};
use crate::random::SplitMix64;
use bevy_ecs::prelude::*;

/// The walls of a channel scene.
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct WallsRes(pub Walls);

/// How free surfaces interact (contact repulsion).
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct ContactRes(pub Contact);

/// The remeshing lengths of a scene that remeshes (Fig. 1B).
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct Remeshing(pub Remesh);

/// Tension convention of shared segments.
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct InnerTensionRes(pub InnerTension);

/// The inner-boundary tensions of kind pairs that have their own
/// (differential adhesion).
#[derive(Resource, Clone, Debug, Default, PartialEq)]
pub struct KindTensionsRes(pub KindTensions);

/// Next free stable ids for nodes and cells created by remeshing or editing.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq)]
pub struct IdCounter {
    /// Next node id.
    pub next_node: u32,
    /// Next cell id.
    pub next_cell: u32,
}

/// The random number stream of the polarity noise, seeded by the scene.
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct Rng(pub SplitMix64);
