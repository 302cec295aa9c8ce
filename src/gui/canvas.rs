//! The canvas: draws the state (grid, walls, cells, segments by tension,
//! overlays, scale and colour bars, the outline being drawn) with the renderer's
//! colours, and turns pointer input into view changes and tool edits.

use super::document::{Document, EditRefused};
use super::picture::{EVENT_MARK_TIME, Picture, event_colour};
use super::tools::{Tool, ToolState};
use super::view::View;
use crate::model::components::NodeId;
use crate::render::colour::{self, Rgb};
use crate::render::grid_spacing;
use crate::simulation::Simulation;
use egui::{Color32, Key, Mesh, PointerButton, Pos2, Rect, Sense, Shape, Stroke, Ui, Vec2};
use glam::DVec2;
use std::collections::BTreeSet;

/// Optional layers of the canvas.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Overlays {
    /// Node dots.
    pub nodes: bool,
    /// Node velocity arrows.
    pub node_velocities: bool,
    /// Cell velocity arrows.
    pub cell_velocities: bool,
    /// Polarity arrows.
    pub polarity: bool,
    /// Cluster centre and rotation.
    pub cluster: bool,
    /// Marks where topology events (attachment, detachment, neighbour
    /// exchange) happened in the last simulated time unit.
    pub events: bool,
}

impl Default for Overlays {
    /// Polarity arrows, the cluster centre and event marks on, the rest off.
    fn default() -> Self {
        Self {
            nodes: false,
            node_velocities: false,
            cell_velocities: false,
            polarity: true,
            cluster: true,
            events: true,
        }
    }
}

fn c32(c: Rgb) -> Color32 {
    Color32::from_rgb(c[0], c[1], c[2])
}

/// Everything the canvas works on.
pub struct Canvas<'a> {
    /// The document.
    pub doc: &'a mut Document,
    /// The view.
    pub view: &'a mut View,
    /// Tool state.
    pub tools: &'a mut ToolState,
    /// Overlays.
    pub overlays: &'a Overlays,
    /// Paint the background (see `EditorApp::paint_background`).
    pub paint_background: bool,
    /// Set when the user panned or zoomed (which suspends following).
    pub view_moved: &'a mut bool,
}

impl Canvas<'_> {
    /// Shows the canvas in the remaining space; returns its rectangle.
    pub fn show(mut self, ui: &mut Ui, fit: &mut bool) -> Rect {
        let (response, painter) = ui.allocate_painter(ui.available_size(), Sense::click_and_drag());
        let rect = response.rect;
        let pic = self.doc.picture();
        if *fit {
            self.view.fit(rect, &pic.pos, pic.walls.as_ref());
            *fit = false;
        }
        self.input(ui, &response, rect, &pic);
        let pic = if self.doc.dragging() {
            self.doc.picture()
        } else {
            pic
        };
        self.paint(ui, &painter, rect, &pic);
        rect
    }

    /// Ages the message, zooms and pans the view, then hands the pointer to the
    /// active tool; Escape drops the outline being drawn and Delete deletes the
    /// selected cells.
    fn input(&mut self, ui: &Ui, r: &egui::Response, rect: Rect, pic: &Picture) {
        let (scroll, zoom, space, shift, enter, escape, dt) = ui.input(|i| {
            (
                i.smooth_scroll_delta.y,
                i.zoom_delta(),
                i.key_down(Key::Space),
                i.modifiers.shift,
                i.key_pressed(Key::Enter),
                i.key_pressed(Key::Escape),
                i.stable_dt,
            )
        });
        self.age_message(dt);
        if self.navigate(r, rect, zoom, scroll, space) {
            return;
        }
        let view = *self.view;
        let pointer = r.interact_pointer_pos().or(r.hover_pos());
        let g = Gesture {
            response: r,
            rect,
            view,
            px: 1.0 / view.scale(rect),
            pointer,
            origin: ui.input(|i| i.pointer.press_origin()),
            at: pointer.unwrap_or(rect.center()),
            shift,
            enter,
            seg_len: self.doc.segment_length(),
        };
        match self.tools.tool {
            Tool::Select => self.select_input(&g, pic),
            Tool::DrawPolygon => self.polygon_input(&g),
            Tool::DrawFreehand => self.freehand_input(&g),
            Tool::Stamp => self.stamp_input(&g),
            Tool::Delete => self.delete_input(&g, pic),
            Tool::Polarity => self.polarity_input(&g, pic),
        }
        if escape {
            self.tools.outline.clear();
        }
        if ui.input(|i| i.key_pressed(Key::Delete))
            && !self.tools.cells.is_empty()
            && !ui.ctx().egui_wants_keyboard_input()
        {
            self.delete_selected(g.at);
        }
    }

    /// Counts the shown message down by `dt` seconds and drops it when its time
    /// is up.
    fn age_message(&mut self, dt: f32) {
        if let Some((_, _, left)) = &mut self.tools.message {
            *left -= dt.min(0.1);
            if *left <= 0.0 {
                self.tools.message = None;
            }
        }
    }

    /// Zooms about the pointer (wheel, pinch) and pans (middle or right drag,
    /// or left drag with Space held); returns whether the view is being panned,
    /// in which case no tool sees the pointer.
    fn navigate(
        &mut self,
        r: &egui::Response,
        rect: Rect,
        zoom: f32,
        scroll: f32,
        space: bool,
    ) -> bool {
        if r.hovered()
            && let Some(pos) = r.hover_pos()
        {
            let factor = zoom as f64 * (scroll as f64 * 0.002).exp();
            if factor != 1.0 {
                self.view.zoom_about(rect, pos, factor);
                *self.view_moved = true;
            }
        }
        let panning = r.dragged_by(PointerButton::Middle)
            || r.dragged_by(PointerButton::Secondary)
            || (space && r.dragged_by(PointerButton::Primary));
        if panning {
            self.view.pan(rect, r.drag_delta());
            *self.view_moved = true;
        }
        panning
    }

    /// Select: a click selects what is under the pointer (node, segment, cell;
    /// Shift adds), a drag from a selected item moves the selection, a drag from
    /// empty space selects the cells in a box.
    fn select_input(&mut self, g: &Gesture, pic: &Picture) {
        let r = g.response;
        let radius = 6.0 * g.px;
        if let Some(o) = g.drag_start() {
            if self.select_at(pic, g.to_model(o), radius, true, g.shift) {
                self.doc.begin_drag();
            } else {
                self.tools.box_start = Some(o);
            }
        }
        if r.dragged_by(PointerButton::Primary) && self.doc.dragging() {
            let d = r.drag_delta();
            let delta = DVec2::new(d.x as f64 * g.px, -d.y as f64 * g.px);
            let (cells, nodes) = (&self.tools.cells, &self.tools.nodes);
            let moved = self
                .doc
                .drag(|sim| sim.move_nodes(selection_moved(sim, cells, nodes, delta)));
            if let Err(e) = moved {
                self.tools.say(e.to_string(), g.at);
            }
        }
        if r.drag_stopped() {
            if self.doc.dragging() {
                if let Err(e) = self.doc.end_drag() {
                    self.tools.say(format!("move undone: {e}"), g.at);
                }
            } else if let (Some(start), Some(end)) = (self.tools.box_start.take(), g.pointer) {
                self.select_in_box(g, pic, Rect::from_two_pos(start, end));
            }
        }
        if let Some(p) = g.click()
            && !self.select_at(pic, g.to_model(p), radius, false, g.shift)
            && !g.shift
        {
            self.tools.clear_selection();
        }
    }

    /// Selects the cells whose centroids lie in the screen rectangle `b`
    /// (replacing the selection unless Shift is held).
    fn select_in_box(&mut self, g: &Gesture, pic: &Picture, b: Rect) {
        if !g.shift {
            self.tools.clear_selection();
        }
        for c in &pic.cells {
            if b.contains(g.to_screen(c.centroid)) {
                self.tools.cells.insert(c.id);
            }
        }
    }

    /// Draw polygon: each click adds a vertex; a click near the first vertex (of
    /// three or more) or Enter closes the outline into a cell.
    fn polygon_input(&mut self, g: &Gesture) {
        if let Some(p) = g.click() {
            let close = self.tools.outline.len() >= 3
                && g.to_screen(self.tools.outline[0]).distance(p) < 10.0;
            if close {
                self.finish_outline(g.at, g.seg_len);
            } else {
                self.tools.outline.push(g.to_model(p));
            }
        }
        if g.enter && !self.tools.outline.is_empty() {
            self.finish_outline(g.at, g.seg_len);
        }
    }

    /// Draw freehand: a drag traces an outline (a point every quarter segment
    /// length) that becomes a cell when the button is released.
    fn freehand_input(&mut self, g: &Gesture) {
        if let Some(o) = g.drag_start() {
            self.tools.outline = vec![g.to_model(o)];
        }
        if let Some(p) = g.dragged_to() {
            let m = g.to_model(p);
            if self
                .tools
                .outline
                .last()
                .is_none_or(|q| q.distance(m) > 0.25 * g.seg_len)
            {
                self.tools.outline.push(m);
            }
        }
        if g.response.drag_stopped() && !self.tools.outline.is_empty() {
            self.finish_outline(g.at, g.seg_len);
        }
    }

    /// Stamp: a click places the chosen preset there.
    fn stamp_input(&mut self, g: &Gesture) {
        if let Some(p) = g.click() {
            self.stamp(g.to_model(p), g.at, g.seg_len);
        }
    }

    /// Delete: a click deletes the cell under the pointer.
    fn delete_input(&mut self, g: &Gesture, pic: &Picture) {
        let Some(p) = g.click() else {
            return;
        };
        match pic.cell_at(g.to_model(p)).map(|c| c.id) {
            Some(id) => {
                if let Err(e) = self.doc.edit(|sim| sim.remove_cell(id)) {
                    self.tools.say(e.to_string(), g.at);
                }
                self.tools.cells.remove(&id);
            }
            None => self.tools.say("click inside a cell to delete it", g.at),
        }
    }

    /// Polarity: a drag from inside a cell points its polarity from its
    /// centroid towards the pointer.
    fn polarity_input(&mut self, g: &Gesture, pic: &Picture) {
        if let Some(o) = g.drag_start() {
            self.tools.polarity_cell = pic.cell_at(g.to_model(o)).map(|c| c.id);
            if self.tools.polarity_cell.is_some() {
                self.doc.begin_drag();
            }
        }
        if let (Some(id), Some(p)) = (self.tools.polarity_cell, g.pointer)
            && g.response.dragged_by(PointerButton::Primary)
            && let Some(c) = pic.cells.iter().find(|c| c.id == id)
        {
            let d = g.to_model(p) - c.centroid;
            let angle = d.y.atan2(d.x);
            if let Err(e) = self.doc.drag(|sim| sim.set_polarity(id, angle)) {
                self.tools.say(e.to_string(), g.at);
            }
        }
        if g.response.drag_stopped()
            && self.tools.polarity_cell.take().is_some()
            && let Err(e) = self.doc.end_drag()
        {
            self.tools.say(e.to_string(), g.at);
        }
    }

    /// Deletes the selected cells in one edit (the Delete key); a failure is
    /// shown at `at`.
    fn delete_selected(&mut self, at: Pos2) {
        let ids: Vec<u32> = std::mem::take(&mut self.tools.cells).into_iter().collect();
        let result = self
            .doc
            .edit(|sim| ids.into_iter().try_for_each(|id| sim.remove_cell(id)));
        if let Err(e) = result {
            self.tools.say(e.to_string(), at);
        }
    }
    fn select_at(&mut self, pic: &Picture, p: DVec2, radius: f64, keep: bool, add: bool) -> bool {
        let t = &mut *self.tools;
        if let Some(i) = pic.node_near(p, radius) {
            let id = pic.node_ids[i];
            if keep && t.nodes.contains(&id) {
                return true;
            }
            if !add {
                t.clear_selection();
            }
            t.nodes.insert(id);
            return true;
        }
        if let Some([a, b]) = pic.segment_near(p, 0.6 * radius) {
            let ids = [pic.node_ids[a as usize], pic.node_ids[b as usize]];
            if keep && ids.iter().all(|i| t.nodes.contains(i)) {
                return true;
            }
            if !add {
                t.clear_selection();
            }
            t.nodes.extend(ids);
            return true;
        }
        if let Some(c) = pic.cell_at(p) {
            if keep && t.cells.contains(&c.id) {
                return true;
            }
            if !add {
                t.clear_selection();
            }
            t.cells.insert(c.id);
            return true;
        }
        false
    }

    fn finish_outline(&mut self, at: Pos2, seg_len: f64) {
        let points = std::mem::take(&mut self.tools.outline);
        let result = self
            .doc
            .edit(|sim| sim.add_cell(&points, seg_len).map(|_| ()));
        if let Err(e) = result {
            self.tools.say(e.to_string(), at);
        }
    }

    fn stamp(&mut self, p: DVec2, at: Pos2, seg_len: f64) {
        let result = self
            .tools
            .preset
            .geometry(&self.doc.scene, p, seg_len)
            .map_err(EditRefused::from)
            .and_then(|(nodes, rings)| {
                self.doc.edit(|sim| {
                    if rings.len() == 1 {
                        let outline: Vec<DVec2> = rings[0].iter().map(|&i| nodes[i]).collect();
                        sim.add_cell(&outline, seg_len).map(|_| ())
                    } else {
                        sim.add_cluster(&nodes, &rings).map(|_| ())
                    }
                })
            });
        if let Err(e) = result {
            self.tools.say(e.to_string(), at);
        }
    }

    /// Paints, back to front: background, grid, walls, cells, segments,
    /// selection, overlays, the tool previews, the scale and colour bars and the
    /// message.
    fn paint(&self, ui: &Ui, painter: &egui::Painter, rect: Rect, pic: &Picture) {
        let screen = Screen {
            view: *self.view,
            rect,
        };
        let scale = screen.scale();
        if self.paint_background {
            painter.rect_filled(rect, 0.0, c32(colour::BACKGROUND));
        }
        paint_grid(painter, &screen);
        if let Some(w) = pic.walls {
            paint_walls(painter, &screen, w.d);
        }
        paint_cells(painter, &screen, pic);
        let width = (0.04 * scale).clamp(1.0, 4.0);
        paint_segments(painter, &screen, pic, width);
        self.paint_selection(painter, &screen, pic, width);
        self.paint_overlays(painter, &screen, pic);
        self.paint_tool_previews(ui, painter, &screen);
        scale_bar(painter, rect, scale);
        colour_bar(painter, rect, pic.range);
        self.paint_message(painter);
    }

    /// The selected cells' outlines and the selected nodes, in orange, with
    /// lines 2 px wider than the segments (`width`).
    fn paint_selection(&self, painter: &egui::Painter, screen: &Screen, pic: &Picture, width: f32) {
        let sel = Stroke::new(width + 2.0, Color32::from_rgb(255, 140, 0));
        for cell in pic
            .cells
            .iter()
            .filter(|c| self.tools.cells.contains(&c.id))
        {
            let pts: Vec<Pos2> = cell
                .ring
                .iter()
                .map(|&i| screen.pos(pic.pos[i as usize]))
                .collect();
            painter.add(Shape::closed_line(pts, sel));
        }
        for (i, id) in pic.node_ids.iter().enumerate() {
            if self.tools.nodes.contains(id) {
                painter.circle_filled(screen.pos(pic.pos[i]), 5.0, sel.color);
            }
        }
    }

    /// The overlays that are switched on: node dots, node velocity arrows,
    /// polarity and cell velocity arrows, cluster centres with their rotation.
    fn paint_overlays(&self, painter: &egui::Painter, screen: &Screen, pic: &Picture) {
        let o = self.overlays;
        let ink = c32(colour::INK);
        if o.nodes {
            let r = (0.05 * screen.scale()).clamp(1.5, 4.0);
            for &p in &pic.pos {
                painter.circle_filled(screen.pos(p), r, ink);
            }
        }
        let mut legend = Vec::new();
        if o.node_velocities {
            let k = arrow_scale(pic.velocity.iter().map(|v| v.length()), 0.5);
            let arrows = pic.pos.iter().zip(&pic.velocity).map(|(&p, &v)| {
                let from = screen.pos(p);
                (from, screen.pos(p + k * v) - from)
            });
            paint_arrows(painter, arrows, Stroke::new(1.0, NODE_VELOCITY));
            legend.push(ArrowKey::Speed("node velocity", NODE_VELOCITY, k));
        }
        if o.cell_velocities {
            let radius = mean_radius(pic);
            let k = arrow_scale(pic.cells.iter().map(|c| c.velocity.length()), radius);
            paint_cell_velocities(painter, screen, pic, k);
            legend.push(ArrowKey::Speed("cell velocity", CELL_VELOCITY, k));
        }
        if o.polarity {
            paint_polarity(painter, screen, pic);
            legend.push(ArrowKey::Direction("polarity", c32(colour::INK)));
        }
        arrow_legend(painter, screen, &legend);
        if o.cluster {
            for &(centre, omega) in &pic.clusters {
                paint_cluster_marker(painter, screen.pos(centre), omega);
            }
        }
        if o.events {
            paint_event_marks(painter, screen, pic);
        }
    }

    /// What the active tool is making: the outline being drawn (to the pointer)
    /// and the selection box.
    fn paint_tool_previews(&self, ui: &Ui, painter: &egui::Painter, screen: &Screen) {
        let hover = ui.input(|i| i.pointer.hover_pos());
        if !self.tools.outline.is_empty() {
            let mut pts: Vec<Pos2> = self.tools.outline.iter().map(|&p| screen.pos(p)).collect();
            if let Some(h) = hover {
                pts.push(h);
            }
            let s = Stroke::new(2.0, Color32::from_rgb(0, 90, 200));
            painter.add(Shape::line(pts.clone(), s));
            for p in &pts[..self.tools.outline.len()] {
                painter.circle_filled(*p, 3.0, s.color);
            }
        }
        if let (Some(start), Some(now)) = (self.tools.box_start, hover) {
            painter.rect_stroke(
                Rect::from_two_pos(start, now),
                0.0,
                Stroke::new(1.0, c32(colour::INK)),
                egui::StrokeKind::Inside,
            );
        }
    }

    /// The tool message, if any, beside the point where it was given.
    fn paint_message(&self, painter: &egui::Painter) {
        if let Some((text, at, _)) = &self.tools.message {
            let galley = painter.layout_no_wrap(
                text.clone(),
                egui::FontId::proportional(14.0),
                Color32::from_rgb(160, 0, 0),
            );
            let pos = *at + Vec2::new(12.0, 12.0);
            let bg = Rect::from_min_size(pos, galley.size()).expand(4.0);
            painter.rect_filled(bg, 3.0, Color32::from_rgb(255, 240, 230));
            painter.galley(pos, galley, Color32::from_rgb(160, 0, 0));
        }
    }
}

/// What the pointer and keys did this frame, as the tool handlers need it.
struct Gesture<'r> {
    /// The canvas's response.
    response: &'r egui::Response,
    /// The canvas rectangle.
    rect: Rect,
    /// The view.
    view: View,
    /// Model units per screen pixel.
    px: f64,
    /// The pointer (interacting, else hovering), if any.
    pointer: Option<Pos2>,
    /// Where the current press began.
    origin: Option<Pos2>,
    /// Where a message is shown: the pointer, else the canvas centre.
    at: Pos2,
    /// Shift is held (add to the selection).
    shift: bool,
    /// Enter was pressed (close the outline).
    enter: bool,
    /// Segment length of new cells.
    seg_len: f64,
}

impl Gesture<'_> {
    /// A screen point in model coordinates.
    fn to_model(&self, p: Pos2) -> DVec2 {
        self.view.to_model(self.rect, p)
    }

    /// A model point on the screen.
    fn to_screen(&self, p: DVec2) -> Pos2 {
        self.view.to_screen(self.rect, p)
    }

    /// Where the primary button clicked, if it did.
    fn click(&self) -> Option<Pos2> {
        self.pointer
            .filter(|_| self.response.clicked_by(PointerButton::Primary))
    }

    /// Where a primary-button drag started, if one started this frame.
    fn drag_start(&self) -> Option<Pos2> {
        self.origin
            .filter(|_| self.response.drag_started_by(PointerButton::Primary))
    }

    /// Where the pointer is while the primary button drags.
    fn dragged_to(&self) -> Option<Pos2> {
        self.pointer
            .filter(|_| self.response.dragged_by(PointerButton::Primary))
    }
}

/// The model-to-screen mapping of one frame.
struct Screen {
    /// The view.
    view: View,
    /// The canvas rectangle.
    rect: Rect,
}

impl Screen {
    /// A model point on the screen.
    fn pos(&self, p: DVec2) -> Pos2 {
        self.view.to_screen(self.rect, p)
    }

    /// Pixels per model unit.
    fn scale(&self) -> f32 {
        self.view.scale(self.rect) as f32
    }
}

/// The grid: one-pixel lines on pixel boundaries, as plain quads (no
/// anti-aliasing needed, and a software renderer pays per triangle).
fn paint_grid(painter: &egui::Painter, screen: &Screen) {
    let (view, rect) = (screen.view, screen.rect);
    let cam = view.camera(rect);
    let spacing = grid_spacing(2.0 * view.half_width);
    let (lo, hi) = (cam.min(), cam.max());
    let mut grid = Mesh::default();
    let line = |a: Pos2, b: Pos2| Rect::from_two_pos(a.round(), b.round() + Vec2::splat(1.0));
    let mut x = (lo.x / spacing).floor() * spacing;
    while x <= hi.x {
        let sx = screen.pos(DVec2::new(x, 0.0)).x;
        grid.add_colored_rect(
            line(Pos2::new(sx, rect.min.y), Pos2::new(sx, rect.max.y - 1.0)),
            c32(colour::GRID),
        );
        x += spacing;
    }
    let mut y = (lo.y / spacing).floor() * spacing;
    while y <= hi.y {
        let sy = screen.pos(DVec2::new(0.0, y)).y;
        grid.add_colored_rect(
            line(Pos2::new(rect.min.x, sy), Pos2::new(rect.max.x - 1.0, sy)),
            c32(colour::GRID),
        );
        y += spacing;
    }
    painter.add(Shape::mesh(grid));
}

/// The walls at y = +-`d`: filled outside, with an edge line.
fn paint_walls(painter: &egui::Painter, screen: &Screen, d: f64) {
    let rect = screen.rect;
    let top = screen.pos(DVec2::new(0.0, d)).y;
    let bottom = screen.pos(DVec2::new(0.0, -d)).y;
    let wall = c32(colour::WALL);
    let above = Rect::from_min_max(rect.min, Pos2::new(rect.max.x, top.max(rect.min.y)));
    let below = Rect::from_min_max(Pos2::new(rect.min.x, bottom.min(rect.max.y)), rect.max);
    painter.rect_filled(above, 0.0, wall);
    painter.rect_filled(below, 0.0, wall);
    let edge = Stroke::new(2.0, c32(colour::WALL_EDGE));
    painter.hline(rect.x_range(), top, edge);
    painter.hline(rect.x_range(), bottom, edge);
}

/// The cells, filled in the renderer's cell colours, as one mesh.
fn paint_cells(painter: &egui::Painter, screen: &Screen, pic: &Picture) {
    let mut mesh = Mesh::default();
    mesh.reserve_vertices(pic.pos.len() + pic.cells.len());
    mesh.reserve_triangles(pic.pos.len());
    let mut pts = Vec::new();
    for cell in &pic.cells {
        pts.clear();
        pts.extend(cell.ring.iter().map(|&i| screen.pos(pic.pos[i as usize])));
        add_fill(&mut mesh, &pts, c32(cell.fill));
    }
    painter.add(Shape::mesh(mesh));
}

/// The segments, `width` px wide, coloured by tension, as one mesh (a
/// thousand cells have twenty thousand segments, and egui tessellates each
/// shape on its own).
fn paint_segments(painter: &egui::Painter, screen: &Screen, pic: &Picture, width: f32) {
    let feather = feathering(painter.ctx());
    let mut mesh = Mesh::default();
    mesh.reserve_vertices(8 * pic.segments.len());
    mesh.reserve_triangles(10 * pic.segments.len());
    for (s, &[a, b]) in pic.segments.iter().enumerate() {
        let t = pic
            .gamma
            .get(s)
            .map_or(0.5, |&g| colour::tension_t(g, pic.range));
        let ends = [
            screen.pos(pic.pos[a as usize]),
            screen.pos(pic.pos[b as usize]),
        ];
        add_segment(
            &mut mesh,
            ends,
            width,
            c32(colour::tension_colour(t)),
            feather,
        );
    }
    painter.add(Shape::mesh(mesh));
}

/// How wide (in points) egui fades the edges of what it strokes: one
/// physical pixel, or nothing with feathering off.
fn feathering(ctx: &egui::Context) -> f32 {
    ctx.tessellation_options(|o| {
        if o.feathering {
            o.feathering_size_in_pixels
        } else {
            0.0
        }
    }) / ctx.pixels_per_point()
}

/// Arrows from each origin by each vector, drawn as `Painter::arrow` draws
/// one (a shaft and two barbs a quarter of its length at 36 degrees), as one
/// mesh: a thousand cells have a thousand arrows of three strokes each.
fn paint_arrows(
    painter: &egui::Painter,
    arrows: impl Iterator<Item = (Pos2, egui::Vec2)>,
    stroke: Stroke,
) {
    let feather = feathering(painter.ctx());
    let rot = egui::emath::Rot2::from_angle(std::f32::consts::TAU / 10.0);
    let mut mesh = Mesh::default();
    for (origin, vec) in arrows {
        let tip = origin + vec;
        let (dir, barb) = (vec.normalized(), 0.25 * vec.length());
        let barbs = [tip - barb * (rot * dir), tip - barb * (rot.inverse() * dir)];
        for ends in [[origin, tip], [tip, barbs[0]], [tip, barbs[1]]] {
            add_segment(&mut mesh, ends, stroke.width, stroke.color, feather);
        }
    }
    painter.add(Shape::mesh(mesh));
}

/// Adds the segment `a`-`b` to `mesh` as egui strokes a two-point line
/// `width` wide: a band whose sides and ends fade to transparent over
/// `feather` (one physical pixel; none if 0); thinner than 0.9 feather, a
/// ridge two feathers wide whose middle has the colour at `width / feather`
/// of its opacity.
fn add_segment(mesh: &mut Mesh, [a, b]: [Pos2; 2], width: f32, colour: Color32, feather: f32) {
    let along = b - a;
    let length = along.length();
    if length == 0.0 {
        return;
    }
    let normal = along.rot90() / length;
    let first = mesh.vertices.len() as u32;
    if width <= 0.9 * feather {
        let middle = colour.gamma_multiply(width / feather);
        for p in [a, b] {
            mesh.colored_vertex(p + normal * feather, Color32::TRANSPARENT);
            mesh.colored_vertex(p, middle);
            mesh.colored_vertex(p - normal * feather, Color32::TRANSPARENT);
        }
        let (i0, i1) = (first, first + 3);
        for [x, y, z] in [
            [i0, i0 + 1, i1],
            [i0 + 1, i1, i1 + 1],
            [i0 + 1, i0 + 2, i1 + 1],
            [i0 + 2, i1 + 1, i1 + 2],
        ] {
            mesh.add_triangle(x, y, z);
        }
        return;
    }
    if feather == 0.0 {
        let half = 0.5 * width * normal;
        for p in [a + half, a - half, b + half, b - half] {
            mesh.colored_vertex(p, colour);
        }
        mesh.add_triangle(first, first + 1, first + 2);
        mesh.add_triangle(first + 2, first + 1, first + 3);
        return;
    }
    let (inner, outer) = (0.5 * (width - feather), 0.5 * (width + feather));
    let back = along / length * feather;
    for (p, out) in [(a, -back), (b, back)] {
        mesh.colored_vertex(p + normal * outer + out, Color32::TRANSPARENT);
        mesh.colored_vertex(p + normal * inner, colour);
        mesh.colored_vertex(p - normal * inner, colour);
        mesh.colored_vertex(p - normal * outer + out, Color32::TRANSPARENT);
    }
    let (i0, i1) = (first, first + 4);
    for [x, y, z] in [
        // The start's extension, the band between the ends, the end's.
        [i0, i0 + 1, i0 + 2],
        [i0, i0 + 2, i0 + 3],
        [i0, i0 + 1, i1],
        [i0 + 1, i1, i1 + 1],
        [i0 + 1, i0 + 2, i1 + 1],
        [i0 + 2, i1 + 1, i1 + 2],
        [i0 + 2, i0 + 3, i1 + 2],
        [i0 + 3, i1 + 2, i1 + 3],
        [i1, i1 + 1, i1 + 2],
        [i1, i1 + 2, i1 + 3],
    ] {
        mesh.add_triangle(x, y, z);
    }
}

/// Colour of the node velocity arrows.
const NODE_VELOCITY: Color32 = Color32::from_rgb(0, 120, 0);

/// Colour of the cell velocity arrows.
const CELL_VELOCITY: Color32 = Color32::from_rgb(0, 150, 0);

/// The longest reference arrow of the arrow legend, in pixels.
const LEGEND_ARROW: f32 = 60.0;

/// Per cell, from its centroid, the polarity arrow: direction only, 0.6 of
/// the cell's radius long.
fn paint_polarity(painter: &egui::Painter, screen: &Screen, pic: &Picture) {
    let arrows = pic.cells.iter().map(|cell| {
        let r = (cell.area.abs() / std::f64::consts::PI).sqrt();
        let from = screen.pos(cell.centroid);
        let tip = cell.centroid + 0.6 * r * DVec2::from_angle(cell.phi);
        (from, screen.pos(tip) - from)
    });
    paint_arrows(painter, arrows, Stroke::new(2.0, c32(colour::INK)));
}

/// Per cell, from its centroid, the velocity arrow: `k` model units of
/// length per unit of speed.
fn paint_cell_velocities(painter: &egui::Painter, screen: &Screen, pic: &Picture, k: f64) {
    let arrows = pic.cells.iter().map(|cell| {
        let from = screen.pos(cell.centroid);
        (from, screen.pos(cell.centroid + k * cell.velocity) - from)
    });
    paint_arrows(painter, arrows, Stroke::new(2.0, CELL_VELOCITY));
}

/// The mean radius of the cells (of their areas), 1 without cells.
fn mean_radius(pic: &Picture) -> f64 {
    if pic.cells.is_empty() {
        return 1.0;
    }
    let sum: f64 = pic
        .cells
        .iter()
        .map(|c| (c.area.abs() / std::f64::consts::PI).sqrt())
        .sum();
    sum / pic.cells.len() as f64
}

/// The largest 1-2-5 number (1, 2, 5, 10, 20, ...) not above `x` (> 0).
fn one_two_five_below(x: f64) -> f64 {
    let decade = 10f64.powf(x.log10().floor());
    let m = x / decade;
    let step = if m >= 5.0 {
        5.0
    } else if m >= 2.0 {
        2.0
    } else {
        1.0
    };
    step * decade
}

/// Model units of arrow per unit of speed, so that the fastest of `speeds`
/// gets an arrow of at most `longest` model units: a 1-2-5 number, so the
/// scale (and the legend) changes in steps, not every frame. 0 when nothing
/// moves.
fn arrow_scale(speeds: impl Iterator<Item = f64>, longest: f64) -> f64 {
    let max = speeds.fold(0.0, f64::max);
    if max > 0.0 && max.is_finite() {
        one_two_five_below(longest / max)
    } else {
        0.0
    }
}

/// One entry of the arrow legend.
enum ArrowKey {
    /// Arrows whose length is speed times the scale (model units per unit
    /// of speed).
    Speed(&'static str, Color32, f64),
    /// Arrows that show a direction only.
    Direction(&'static str, Color32),
}

/// The legend of the arrow overlays, above the scale bar: for a speed arrow
/// a reference arrow with the speed it stands for, for a direction arrow a
/// note that its length means nothing.
fn arrow_legend(painter: &egui::Painter, screen: &Screen, keys: &[ArrowKey]) {
    if keys.is_empty() {
        return;
    }
    let ink = c32(colour::INK);
    let font = egui::FontId::proportional(12.0);
    let row = 18.0;
    let rect = screen.rect;
    let top = rect.max.y - 44.0 - row * keys.len() as f32;
    let left = rect.min.x + 16.0;
    let entries: Vec<(Color32, f32, std::sync::Arc<egui::Galley>)> = keys
        .iter()
        .map(|key| {
            let (colour, length, text) = match *key {
                ArrowKey::Speed(name, colour, scale) => {
                    let px_per_speed = (scale * screen.scale() as f64) as f32;
                    if px_per_speed > 0.0 {
                        let speed = one_two_five_below(f64::from(LEGEND_ARROW / px_per_speed));
                        (
                            colour,
                            speed as f32 * px_per_speed,
                            format!("{name}: {speed} L/T"),
                        )
                    } else {
                        (colour, 0.0, format!("{name}: at rest"))
                    }
                }
                ArrowKey::Direction(name, colour) => (
                    colour,
                    0.5 * LEGEND_ARROW,
                    format!("{name} (direction only)"),
                ),
            };
            (
                colour,
                length,
                painter.layout_no_wrap(text, font.clone(), ink),
            )
        })
        .collect();
    let text_width = entries.iter().map(|e| e.2.size().x).fold(0.0, f32::max);
    let back = Rect::from_min_size(
        Pos2::new(left - 6.0, top - 4.0),
        Vec2::new(
            LEGEND_ARROW + 20.0 + text_width,
            row * keys.len() as f32 + 4.0,
        ),
    );
    painter.rect_filled(back, 2.0, Color32::from_white_alpha(220));
    for (k, (colour, length, galley)) in entries.into_iter().enumerate() {
        let y = top + row * (k as f32 + 0.5);
        if length > 0.0 {
            painter.arrow(
                Pos2::new(left, y),
                Vec2::new(length, 0.0),
                Stroke::new(2.0, colour),
            );
        }
        let at = Pos2::new(left + LEGEND_ARROW + 8.0, y - 0.5 * galley.size().y);
        painter.galley(at, galley, ink);
    }
}

/// A cluster centre at `c` (screen) and, if it turns, an arrowed arc in the
/// sense of its angular velocity `omega`.
/// A ring around each recent topology event, fading as it ages: green for
/// an attachment, red for a detachment, violet for a neighbour exchange.
fn paint_event_marks(painter: &egui::Painter, screen: &Screen, pic: &Picture) {
    for &(at, kind, age) in &pic.events {
        let fade = (1.0 - age / EVENT_MARK_TIME).clamp(0.0, 1.0);
        let [r, g, b] = event_colour(kind);
        let colour = Color32::from_rgba_unmultiplied(r, g, b, (255.0 * fade) as u8);
        let radius = (0.25 * screen.scale()).clamp(8.0, 40.0);
        painter.circle_stroke(screen.pos(at), radius, Stroke::new(3.0, colour));
    }
}

fn paint_cluster_marker(painter: &egui::Painter, c: Pos2, omega: f64) {
    let ink = c32(colour::INK);
    painter.circle_stroke(c, 5.0, Stroke::new(2.0, ink));
    if omega.abs() > 1e-9 {
        let rad = 18.0;
        let n = 16;
        let sweep = (omega.signum() * 1.5 * std::f64::consts::PI) as f32;
        let pts: Vec<Pos2> = (0..=n)
            .map(|k| {
                let a = sweep * k as f32 / n as f32;
                c + rad * Vec2::new(a.cos(), -a.sin())
            })
            .collect();
        let end = pts[n];
        let prev = pts[n - 1];
        painter.add(Shape::line(pts, Stroke::new(2.0, ink)));
        painter.arrow(prev, (end - prev) * 2.0, Stroke::new(2.0, ink));
    }
}

fn scale_bar(painter: &egui::Painter, rect: Rect, scale: f32) {
    let ink = c32(colour::INK);
    let start = Pos2::new(rect.min.x + 16.0, rect.max.y - 16.0);
    let end = start + Vec2::new(scale, 0.0);
    painter.rect_filled(
        Rect::from_min_max(start - Vec2::new(6.0, 20.0), end + Vec2::new(6.0, 6.0)),
        2.0,
        Color32::from_white_alpha(220),
    );
    painter.line_segment([start, end], Stroke::new(2.0, ink));
    for p in [start, end] {
        painter.line_segment(
            [p - Vec2::new(0.0, 4.0), p + Vec2::new(0.0, 4.0)],
            Stroke::new(2.0, ink),
        );
    }
    painter.text(
        start + Vec2::new(0.0, -6.0),
        egui::Align2::LEFT_BOTTOM,
        "1",
        egui::FontId::proportional(12.0),
        ink,
    );
}

fn colour_bar(painter: &egui::Painter, rect: Rect, (lo, hi): (f64, f64)) {
    let ink = c32(colour::INK);
    let (w, h) = (14.0, (rect.height() * 0.4).min(200.0));
    let x = rect.max.x - w - 40.0;
    let top = rect.min.y + 20.0;
    let n = 32;
    let mut bar = Mesh::default();
    for k in 0..n {
        let t = 1.0 - k as f64 / (n - 1) as f64;
        let y0 = top + h * k as f32 / n as f32;
        let r = Rect::from_min_size(Pos2::new(x, y0), Vec2::new(w, h / n as f32));
        bar.add_colored_rect(r, c32(colour::tension_colour(t)));
    }
    painter.add(Shape::mesh(bar));
    let frame = Rect::from_min_size(Pos2::new(x, top), Vec2::new(w, h));
    painter.rect_stroke(frame, 0.0, Stroke::new(1.0, ink), egui::StrokeKind::Outside);
    let font = egui::FontId::proportional(11.0);
    painter.text(
        frame.right_top() + Vec2::new(3.0, 0.0),
        egui::Align2::LEFT_TOP,
        format!("{hi:.3}"),
        font.clone(),
        ink,
    );
    painter.text(
        frame.right_bottom() + Vec2::new(3.0, 0.0),
        egui::Align2::LEFT_BOTTOM,
        format!("{lo:.3}"),
        font.clone(),
        ink,
    );
    painter.text(
        frame.center_top() - Vec2::new(0.0, 3.0),
        egui::Align2::CENTER_BOTTOM,
        "tension",
        font,
        ink,
    );
}

/// Adds a filled polygon (any simple polygon) to `mesh`: a fan from the mean
/// of its points when it is star-shaped from there (every cell but the most
/// contorted), which costs one pass; by ear clipping otherwise, which costs
/// a pass per ear.
pub fn add_fill(mesh: &mut Mesh, pts: &[Pos2], colour: Color32) {
    let n = pts.len();
    if n < 3 {
        return;
    }
    let first = mesh.vertices.len() as u32;
    let centre = pts.iter().fold(Vec2::ZERO, |s, p| s + p.to_vec2()) / n as f32;
    let centre = centre.to_pos2();
    let turn = |k: usize| {
        let (a, b) = (pts[k] - centre, pts[(k + 1) % n] - centre);
        a.x * b.y - a.y * b.x
    };
    let sign = turn(0).signum();
    if sign != 0.0 && (1..n).all(|k| turn(k) * sign > 0.0) {
        for &p in pts {
            mesh.colored_vertex(p, colour);
        }
        mesh.colored_vertex(centre, colour);
        let centre = first + n as u32;
        for k in 0..n as u32 {
            mesh.add_triangle(centre, first + k, first + (k + 1) % n as u32);
        }
        return;
    }
    for &p in pts {
        mesh.colored_vertex(p, colour);
    }
    for [a, b, c] in triangulate(pts) {
        mesh.add_triangle(first + a as u32, first + b as u32, first + c as u32);
    }
}

/// Ear-clipping triangulation of a simple polygon in screen coordinates (either
/// orientation); a fan if no ear is found (degenerate input).
pub fn triangulate(pts: &[Pos2]) -> Vec<[usize; 3]> {
    let n = pts.len();
    if n < 3 {
        return Vec::new();
    }
    let area: f32 = (0..n)
        .map(|k| {
            let (p, q) = (pts[k], pts[(k + 1) % n]);
            p.x * q.y - q.x * p.y
        })
        .sum();
    let sign = area.signum();
    let cross = |a: Pos2, b: Pos2, c: Pos2| ((b - a).x * (c - a).y - (b - a).y * (c - a).x) * sign;
    let mut idx: Vec<usize> = (0..n).collect();
    let mut out = Vec::with_capacity(n - 2);
    let mut guard = 0;
    while idx.len() > 3 && guard < 4 * n * n {
        guard += 1;
        let m = idx.len();
        let mut clipped = false;
        for k in 0..m {
            let (ia, ib, ic) = (idx[(k + m - 1) % m], idx[k], idx[(k + 1) % m]);
            let (a, b, c) = (pts[ia], pts[ib], pts[ic]);
            if cross(a, b, c) <= 0.0 {
                continue;
            }
            let inside = idx.iter().any(|&j| {
                j != ia
                    && j != ib
                    && j != ic
                    && cross(a, b, pts[j]) > 0.0
                    && cross(b, c, pts[j]) > 0.0
                    && cross(c, a, pts[j]) > 0.0
            });
            if !inside {
                out.push([ia, ib, ic]);
                idx.remove(k);
                clipped = true;
                break;
            }
        }
        if !clipped {
            break;
        }
    }
    if idx.len() == 3 {
        out.push([idx[0], idx[1], idx[2]]);
    } else {
        for k in 1..idx.len() - 1 {
            out.push([idx[0], idx[k], idx[k + 1]]);
        }
    }
    out
}

/// Where the selected nodes and every node of the selected cells go when
/// moved by `delta`.
fn selection_moved(
    sim: &Simulation,
    cells: &BTreeSet<u32>,
    nodes: &BTreeSet<u32>,
    delta: DVec2,
) -> Vec<(NodeId, DVec2)> {
    let mut targets: BTreeSet<NodeId> = nodes.iter().map(|&id| NodeId(id)).collect();
    for cell in sim.cells().into_iter().filter(|c| cells.contains(&c.id)) {
        targets.extend(cell.ring);
    }
    sim.nodes()
        .into_iter()
        .filter(|n| targets.contains(&n.id))
        .map(|n| (n.id, n.position + delta))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Area of the triangles of a mesh and of a polygon.
    fn mesh_area(mesh: &Mesh) -> f32 {
        let v = |i: u32| mesh.vertices[i as usize].pos;
        let tri = mesh.indices.chunks(3);
        tri.map(|t| {
            0.5 * ((v(t[1]) - v(t[0])).x * (v(t[2]) - v(t[0])).y
                - (v(t[1]) - v(t[0])).y * (v(t[2]) - v(t[0])).x)
                .abs()
        })
        .sum()
    }

    fn polygon_area(pts: &[Pos2]) -> f32 {
        let n = pts.len();
        let twice: f32 = (0..n)
            .map(|k| pts[k].x * pts[(k + 1) % n].y - pts[(k + 1) % n].x * pts[k].y)
            .sum();
        0.5 * twice.abs()
    }

    /// A star-shaped cell is a fan from its mean point (one vertex and one
    /// triangle per node); a C shape, not star-shaped from its mean, is
    /// clipped by ears; both cover the polygon exactly, and several fills
    /// share one mesh.
    #[test]
    fn fills_cover_their_polygons_in_one_mesh() {
        let star: Vec<Pos2> = (0..12)
            .map(|k| {
                let a = k as f32 * std::f32::consts::TAU / 12.0;
                let r = if k % 2 == 0 { 10.0 } else { 6.0 };
                Pos2::new(50.0 + r * a.cos(), 50.0 + r * a.sin())
            })
            .collect();
        let c_shape = [
            (0., 0.),
            (10., 0.),
            (10., 2.),
            (2., 2.),
            (2., 8.),
            (10., 8.),
            (10., 10.),
            (0., 10.),
        ]
        .map(|(x, y)| Pos2::new(x, y));
        let mut mesh = Mesh::default();
        add_fill(&mut mesh, &star, Color32::RED);
        assert_eq!((mesh.vertices.len(), mesh.indices.len()), (13, 36), "a fan");
        assert!((mesh_area(&mesh) - polygon_area(&star)).abs() < 1e-3);
        let mut c_mesh = Mesh::default();
        add_fill(&mut c_mesh, &c_shape, Color32::RED);
        assert_eq!(
            (c_mesh.vertices.len(), c_mesh.indices.len()),
            (8, 18),
            "ears"
        );
        assert!((mesh_area(&c_mesh) - polygon_area(&c_shape)).abs() < 1e-3);
        add_fill(&mut mesh, &c_shape, Color32::BLUE);
        let both = polygon_area(&star) + polygon_area(&c_shape);
        assert!(
            (mesh_area(&mesh) - both).abs() < 1e-3,
            "the second fill indexes its own vertices"
        );
    }

    /// A segment is a band of its width whose edges fade over the feathering
    /// (transparent outer vertices, beyond the ends too), a plain quad without
    /// feathering, and nothing when its ends coincide.
    #[test]
    fn segments_are_feathered_bands() {
        let (a, b) = (Pos2::new(0.0, 0.0), Pos2::new(10.0, 0.0));
        let mut mesh = Mesh::default();
        add_segment(&mut mesh, [a, b], 2.0, Color32::RED, 1.0);
        assert_eq!((mesh.vertices.len(), mesh.indices.len()), (8, 30));
        let opaque: Vec<Pos2> = mesh
            .vertices
            .iter()
            .filter(|v| v.color == Color32::RED)
            .map(|v| v.pos)
            .collect();
        assert!(
            opaque
                .iter()
                .all(|p| p.y.abs() == 0.5 && (p.x == 0.0 || p.x == 10.0)),
            "{opaque:?}"
        );
        let faded = mesh
            .vertices
            .iter()
            .filter(|v| v.color == Color32::TRANSPARENT);
        assert!(
            faded
                .map(|v| v.pos)
                .all(|p| p.y.abs() == 1.5 && (p.x == -1.0 || p.x == 11.0))
        );
        // The band and its fades cover (length + 2 feather) x (width + feather).
        assert!((mesh_area(&mesh) - 12.0 * 3.0).abs() < 1e-3);
        let mut plain = Mesh::default();
        add_segment(&mut plain, [a, b], 2.0, Color32::RED, 0.0);
        assert_eq!((plain.vertices.len(), plain.indices.len()), (4, 6));
        assert!((mesh_area(&plain) - 20.0).abs() < 1e-3);
        add_segment(&mut plain, [a, a], 2.0, Color32::RED, 1.0);
        assert_eq!(
            plain.vertices.len(),
            4,
            "a zero-length segment adds nothing"
        );
    }

    /// Our segment is egui's stroke of the same line, vertex for vertex, for a
    /// thick line (a band) and one thinner than a pixel (a faded ridge).
    #[test]
    fn segments_are_what_egui_tessellates_for_a_line() {
        let options = egui::epaint::TessellationOptions::default();
        let mut egui = egui::epaint::Tessellator::new(1.0, options, [1, 1], Vec::new());
        let (a, b) = (Pos2::new(3.0, 4.0), Pos2::new(17.5, 9.25));
        for width in [2.0, 0.5] {
            let mut theirs = Mesh::default();
            egui.tessellate_line_segment([a, b], Stroke::new(width, Color32::RED), &mut theirs);
            let mut ours = Mesh::default();
            add_segment(&mut ours, [a, b], width, Color32::RED, 1.0);
            let key = |m: &Mesh| {
                let mut v: Vec<_> = m
                    .vertices
                    .iter()
                    .map(|v| {
                        (
                            (v.pos.x * 1e3).round() as i64,
                            (v.pos.y * 1e3).round() as i64,
                            v.color,
                        )
                    })
                    .collect();
                v.sort_by_key(|&(x, y, c)| (x, y, c.to_array()));
                v
            };
            assert_eq!(key(&ours), key(&theirs), "width {width}");
            assert_eq!(ours.indices.len(), theirs.indices.len(), "width {width}");
            assert!((mesh_area(&ours) - mesh_area(&theirs)).abs() < 1e-3);
        }
    }
}
