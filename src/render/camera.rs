//! Mapping between model coordinates (y up) and pixel coordinates (y down), and
//! fitting a view to a state.

use crate::physics::params::Walls;
use glam::DVec2;

/// Smallest half width a view may have; anything smaller (or not finite) falls back
/// to one model unit.
const MIN_HALF_WIDTH: f64 = 1e-9;

/// A resolved view onto an image of a given size: model point `centre` sits at the
/// image centre and `half_width` model units span half the image width. Pixels are
/// square, so the visible height follows from the aspect ratio.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Model point at the image centre.
    pub centre: DVec2,
    /// Half of the visible width, in model units.
    pub half_width: f64,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
}

impl Camera {
    /// A camera; a non-positive or non-finite `half_width` becomes 1.
    pub fn new(centre: DVec2, half_width: f64, width: u32, height: u32) -> Self {
        let half_width = if half_width.is_finite() && half_width >= MIN_HALF_WIDTH {
            half_width
        } else {
            1.0
        };
        let centre = if centre.is_finite() {
            centre
        } else {
            DVec2::ZERO
        };
        Self {
            centre,
            half_width,
            width: width.max(1),
            height: height.max(1),
        }
    }

    /// Pixels per model unit.
    pub fn scale(&self) -> f64 {
        self.width as f64 / (2.0 * self.half_width)
    }

    /// Half of the visible height, in model units.
    pub fn half_height(&self) -> f64 {
        self.half_width * self.height as f64 / self.width as f64
    }

    /// Lower-left corner of the visible region, in model units.
    pub fn min(&self) -> DVec2 {
        self.centre - DVec2::new(self.half_width, self.half_height())
    }

    /// Upper-right corner of the visible region, in model units.
    pub fn max(&self) -> DVec2 {
        self.centre + DVec2::new(self.half_width, self.half_height())
    }

    /// Continuous pixel coordinates of a model point (pixel `(i, j)` covers
    /// `[i, i+1) x [j, j+1)`; y grows downwards).
    pub fn to_pixel(&self, p: DVec2) -> DVec2 {
        let s = self.scale();
        DVec2::new(
            self.width as f64 * 0.5 + (p.x - self.centre.x) * s,
            self.height as f64 * 0.5 - (p.y - self.centre.y) * s,
        )
    }

    /// Model point at continuous pixel coordinates (inverse of [`Camera::to_pixel`]).
    pub fn to_model(&self, px: DVec2) -> DVec2 {
        let s = self.scale();
        DVec2::new(
            self.centre.x + (px.x - self.width as f64 * 0.5) / s,
            self.centre.y - (px.y - self.height as f64 * 0.5) / s,
        )
    }

    /// The pixel containing a model point, if it lies inside the image.
    pub fn pixel_of(&self, p: DVec2) -> Option<(u32, u32)> {
        let q = self.to_pixel(p).floor();
        let inside =
            q.x >= 0.0 && q.y >= 0.0 && q.x < self.width as f64 && q.y < self.height as f64;
        inside.then_some((q.x as u32, q.y as u32))
    }
}

/// Centre and half width of a view that shows every point of `points` (and, with
/// walls, the whole channel `|y| <= d`) plus `margin` model units on each side, on
/// an image of aspect ratio `aspect` = width / height.
///
/// A movie calls this once on its first frame and renders every frame with
/// [`View::Fixed`](super::View::Fixed). Non-finite node positions are ignored; with
/// no nodes the box is `[-1, 1]^2`.
pub fn fit_view(points: &[DVec2], walls: Option<&Walls>, margin: f64, aspect: f64) -> (DVec2, f64) {
    let mut lo = DVec2::splat(f64::INFINITY);
    let mut hi = DVec2::splat(f64::NEG_INFINITY);
    for &p in points.iter().filter(|p| p.is_finite()) {
        lo = lo.min(p);
        hi = hi.max(p);
    }
    if lo.x > hi.x {
        lo = DVec2::splat(-1.0);
        hi = DVec2::splat(1.0);
    }
    if let Some(w) = walls.filter(|w| w.d.is_finite()) {
        lo.y = lo.y.min(-w.d.abs());
        hi.y = hi.y.max(w.d.abs());
    }
    let margin = if margin.is_finite() {
        margin.max(0.0)
    } else {
        0.0
    };
    let (lo, hi) = (lo - margin, hi + margin);
    let aspect = if aspect.is_finite() && aspect > 0.0 {
        aspect
    } else {
        1.0
    };
    let half = 0.5 * (hi - lo);
    let half_width = half.x.max(half.y * aspect);
    let half_width = if half_width >= MIN_HALF_WIDTH {
        half_width
    } else {
        1.0
    };
    (0.5 * (lo + hi), half_width)
}
