//! The canvas view: which part of the model plane is shown, as a
//! `render::Camera` placed on the canvas rectangle (so the canvas and the PNG
//! export map model coordinates the same way).

use crate::physics::params::Walls;
use crate::render::{Camera, fit_view};
use egui::{Pos2, Rect, Vec2};
use glam::DVec2;

/// Centre and zoom of the canvas.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    /// Model point at the canvas centre.
    pub centre: DVec2,
    /// Half of the visible width, in model units.
    pub half_width: f64,
}

impl Default for View {
    /// The square [-3, 3] around the origin.
    fn default() -> Self {
        Self {
            centre: DVec2::ZERO,
            half_width: 3.0,
        }
    }
}

impl View {
    /// The camera of this view on a canvas of `rect`'s size.
    pub fn camera(&self, rect: Rect) -> Camera {
        Camera::new(
            self.centre,
            self.half_width,
            rect.width().max(1.0).round() as u32,
            rect.height().max(1.0).round() as u32,
        )
    }

    /// Screen position of a model point.
    pub fn to_screen(&self, rect: Rect, p: DVec2) -> Pos2 {
        let q = self.camera(rect).to_pixel(p);
        rect.min + Vec2::new(q.x as f32, q.y as f32)
    }

    /// Model point under a screen position.
    pub fn to_model(&self, rect: Rect, pos: Pos2) -> DVec2 {
        let d = pos - rect.min;
        self.camera(rect)
            .to_model(DVec2::new(d.x as f64, d.y as f64))
    }

    /// Pixels per model unit.
    pub fn scale(&self, rect: Rect) -> f64 {
        self.camera(rect).scale()
    }

    /// Zooms by `factor` (> 1 zooms in) keeping the model point under `pos` fixed.
    pub fn zoom_about(&mut self, rect: Rect, pos: Pos2, factor: f64) {
        if !(factor.is_finite() && factor > 0.0) {
            return;
        }
        let anchor = self.to_model(rect, pos);
        self.half_width = (self.half_width / factor).clamp(1e-3, 1e4);
        let moved = self.to_model(rect, pos);
        self.centre += anchor - moved;
    }

    /// Moves the view by a screen-space drag `delta`.
    pub fn pan(&mut self, rect: Rect, delta: Vec2) {
        let s = self.scale(rect);
        self.centre -= DVec2::new(delta.x as f64 / s, -delta.y as f64 / s);
    }

    /// Fits every node (and the channel, with walls) with a one-unit margin.
    pub fn fit(&mut self, rect: Rect, points: &[DVec2], walls: Option<&Walls>) {
        let aspect = (rect.width() / rect.height().max(1.0)) as f64;
        let (centre, half_width) = fit_view(points, walls, 1.0, aspect);
        self.centre = centre;
        self.half_width = half_width;
    }
}
