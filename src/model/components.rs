//! Components of node, segment and cell entities.

use crate::physics::params::{CellParams, TensionRule};
use bevy_ecs::prelude::*;
use glam::DVec2;

/// Stable id of a node, written to files and used by tests (never raw entity bits).
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct NodeId(pub u32);

/// Position of a node.
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct Position(pub DVec2);

/// Velocity of a node from the last step.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct Velocity(pub DVec2);

/// Index of a node in the packed arrays, valid while the topology is unchanged.
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq)]
pub struct PackedIndex(pub u32);

/// Index of a cell in the packed arrays, valid while the topology is unchanged.
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq)]
pub struct PackedCell(pub u32);

/// A segment between two nodes; one entity even when two cells share it.
///
/// `cells[0]` traverses the segment from `nodes[0]` to `nodes[1]` in its CCW
/// ring, `cells[1]` (if any) the other way.
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// End nodes, in the order that defines the tangent.
    pub nodes: [Entity; 2],
    /// The cells on either side.
    pub cells: [Option<Entity>; 2],
}

impl Segment {
    /// Whether two cells share this segment.
    pub fn is_shared(&self) -> bool {
        self.cells[1].is_some()
    }
}

/// A cell: a closed CCW ring of nodes; `segments[k]` joins `nodes[k]` to
/// `nodes[k + 1]` (cyclically).
#[derive(Component, Clone, Debug, PartialEq)]
pub struct Cell {
    /// Stable id of the cell.
    pub id: u32,
    /// Ring of node entities, counter-clockwise.
    pub nodes: Vec<Entity>,
    /// Ring of segment entities.
    pub segments: Vec<Entity>,
}

/// Mechanical and friction coefficients of a cell.
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct Mechanics(pub CellParams);

/// The tension rule of a cell.
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct Tension(pub TensionRule);

/// Polarity angle of a cell (radians, 0 = +x).
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct Polarity(pub f64);

/// Kind of a cell for differential adhesion: 0 is the unnamed kind, `k` the
/// scene's `kinds[k - 1]`.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Kind(pub u16);
