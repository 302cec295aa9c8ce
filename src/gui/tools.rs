//! Editing tools and their transient state: the active tool, the outline being
//! drawn, stamp presets, the selection and the message shown at the cursor.

use crate::model::draw::DrawnCell;
use crate::scene::{Geometry, Layout, Scene, SceneError, generate};
use egui::Pos2;
use glam::DVec2;
use std::collections::BTreeSet;

/// What a primary click or drag on the canvas does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tool {
    /// Click a cell, node or segment (shift adds); drag on empty space for a
    /// box; drag a selected item to move the selection.
    Select,
    /// Click polygon vertices; click the first vertex (or press Enter) to close.
    DrawPolygon,
    /// Drag a freehand outline; releasing closes it.
    DrawFreehand,
    /// Click to place the current preset.
    Stamp,
    /// Click a cell to delete it.
    Delete,
    /// Drag from a cell to set its polarity.
    Polarity,
}

impl Tool {
    /// Every tool, in toolbar order.
    pub const ALL: [Tool; 6] = [
        Tool::Select,
        Tool::DrawPolygon,
        Tool::DrawFreehand,
        Tool::Stamp,
        Tool::Delete,
        Tool::Polarity,
    ];

    /// Toolbar label.
    pub fn label(self) -> &'static str {
        match self {
            Tool::Select => "Select",
            Tool::DrawPolygon => "Draw (clicks)",
            Tool::DrawFreehand => "Draw (freehand)",
            Tool::Stamp => "Stamp",
            Tool::Delete => "Delete",
            Tool::Polarity => "Polarity",
        }
    }
}

/// Shapes the stamp tool places.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Preset {
    /// A round cell of area A0.
    Round,
    /// An ellipse of area A0 with axis ratio 2.
    Ellipse,
    /// A cluster of this many cells of area A0 each.
    Cluster(u32),
}

impl Preset {
    /// Menu label.
    pub fn label(self) -> String {
        match self {
            Preset::Round => "round cell (A0)".into(),
            Preset::Ellipse => "ellipse (A0, 2:1)".into(),
            Preset::Cluster(n) => format!("{n}-cell cluster"),
        }
    }

    /// Nodes and CCW rings of the preset centred at `at`, from the scene's
    /// generators with the scene's A0 and segment length `seg_len`.
    pub fn geometry(
        self,
        scene: &Scene,
        at: DVec2,
        seg_len: f64,
    ) -> Result<(Vec<DVec2>, Vec<Vec<usize>>), SceneError> {
        let a0 = scene.params.a0;
        let center = (at.x, at.y);
        let r = (a0 / std::f64::consts::PI).sqrt();
        let g = match self {
            Preset::Round => Geometry::Circle {
                radius: r,
                segment_length: seg_len,
                center,
            },
            Preset::Ellipse => Geometry::Ellipse {
                semi_x: r * std::f64::consts::SQRT_2,
                semi_y: r / std::f64::consts::SQRT_2,
                segment_length: seg_len,
                center,
                angle: 0.0,
            },
            Preset::Cluster(n) => Geometry::Cluster {
                cells: n,
                segment_length: seg_len,
                center,
                rotation: 0.0,
                layout: Layout::Sectors,
            },
        };
        let made = generate(&g, a0)?;
        Ok((made.nodes, made.rings))
    }
}

/// The data a new cell gets: the scene's defaults.
pub fn new_cell_data(scene: &Scene) -> DrawnCell {
    DrawnCell {
        params: scene.params,
        tension: scene.tension,
        polarity: scene.polarity,
    }
}

/// Transient state of the tools.
#[derive(Clone, Debug)]
pub struct ToolState {
    /// The active tool.
    pub tool: Tool,
    /// Vertices (model units) of the outline being drawn.
    pub outline: Vec<DVec2>,
    /// The preset the stamp tool places.
    pub preset: Preset,
    /// Selected cells (stable ids).
    pub cells: BTreeSet<u32>,
    /// Selected nodes (stable ids).
    pub nodes: BTreeSet<u32>,
    /// Corner where a box selection started (screen).
    pub box_start: Option<Pos2>,
    /// Cell whose polarity is being dragged.
    pub polarity_cell: Option<u32>,
    /// A message shown at the cursor (text, where, seconds left).
    pub message: Option<(String, Pos2, f32)>,
}

impl Default for ToolState {
    /// Select tool, nothing selected.
    fn default() -> Self {
        Self {
            tool: Tool::Select,
            outline: Vec::new(),
            preset: Preset::Round,
            cells: BTreeSet::new(),
            nodes: BTreeSet::new(),
            box_start: None,
            polarity_cell: None,
            message: None,
        }
    }
}

impl ToolState {
    /// Shows `text` at `at` for a few seconds.
    pub fn say(&mut self, text: impl Into<String>, at: Pos2) {
        self.message = Some((text.into(), at, 4.0));
    }

    /// Clears the selection.
    pub fn clear_selection(&mut self) {
        self.cells.clear();
        self.nodes.clear();
    }
}
