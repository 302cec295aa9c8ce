//! Offscreen drawing of a state to a PNG with tiny-skia: no window, no GPU. Used by
//! the CLI (`--frames DIR`), the tests and the GUI's export.
//!
//! A picture shows, back to front: a white background, a light grid at model-unit
//! spacing, the walls as grey bands beyond `|y| = d`, each cell filled with its
//! palette colour, every segment in a blue->red colour of its tension, the nodes
//! (optional), a polarity arrow per cell (optional), a one-unit scale bar in the
//! bottom-left corner and a tension colour bar at the right edge, both labelled
//! (the bar's length; the colour map's title and range). Model y points up.

mod camera;
pub mod colour;
mod draw;
mod error;
pub mod text;

pub use camera::{Camera, fit_view};
pub use draw::grid_spacing;
pub use error::RenderError;

use crate::physics::packed::Packed;
use crate::physics::params::Walls;
use glam::DVec2;
use std::path::Path;
use tiny_skia::Pixmap;

/// Largest image side, in pixels, that [`render_png`] and [`save_png`] accept and
/// [`render`] clamps to.
pub const MAX_SIDE: u32 = 16384;

/// Which part of the model plane an image shows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum View {
    /// The bounding box of all nodes (and the walls' y-range `[-d, d]` when walls
    /// are present) plus `margin` model units on each side, centred, with square
    /// pixels (the aspect ratio of the model is kept).
    Fit {
        /// Space around the box, in model units.
        margin: f64,
    },
    /// A fixed window, e.g. for every frame of a movie (see [`fit_view`]).
    Fixed {
        /// Model point at the image centre.
        centre: DVec2,
        /// Half of the visible width, in model units.
        half_width: f64,
    },
}

impl Default for View {
    /// `Fit` with a margin of one model unit.
    fn default() -> Self {
        View::Fit { margin: 1.0 }
    }
}

/// What to draw and how large.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderOptions {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Visible part of the model plane.
    pub view: View,
    /// Draw every node as a small dot.
    pub show_nodes: bool,
    /// Draw an arrow from each cell's centroid in the direction of its effective
    /// polarity `phi`.
    pub show_polarity: bool,
    /// Tensions mapped to the ends of the colour map; `None` uses the min and max
    /// of the state's segment tensions.
    pub tension_range: Option<(f64, f64)>,
}

impl Default for RenderOptions {
    /// 800x600, fitted view with a one-unit margin, polarity arrows, no node dots,
    /// automatic tension range.
    fn default() -> Self {
        Self {
            width: 800,
            height: 600,
            view: View::default(),
            show_nodes: false,
            show_polarity: true,
            tension_range: None,
        }
    }
}

impl RenderOptions {
    /// The camera these options give for a state: the view resolved against the
    /// image size (clamped to `1..=MAX_SIDE`).
    pub fn camera(&self, packed: &Packed, walls: Option<&Walls>) -> Camera {
        let (width, height) = (clamp_side(self.width), clamp_side(self.height));
        let (centre, half_width) = match self.view {
            View::Fit { margin } => {
                fit_view(&packed.pos, walls, margin, width as f64 / height as f64)
            }
            View::Fixed { centre, half_width } => (centre, half_width),
        };
        Camera::new(centre, half_width, width, height)
    }

    /// The tension range of the colour map for a state: `tension_range`, or the min
    /// and max of the finite segment tensions (`(0, 1)` if there are none).
    pub fn tension_range_for(&self, packed: &Packed) -> (f64, f64) {
        if let Some(r) = self.tension_range {
            return r;
        }
        let finite = packed.gamma.iter().copied().filter(|g| g.is_finite());
        let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), g| {
            (lo.min(g), hi.max(g))
        });
        if lo <= hi { (lo, hi) } else { (0.0, 1.0) }
    }
}

fn clamp_side(n: u32) -> u32 {
    n.clamp(1, MAX_SIDE)
}

/// Draws a state. Uses the geometry and tensions stored in `packed` (call
/// `packed.evaluate(..)` first for current tensions and centroids; missing ones are
/// tolerated). The image size is clamped to `1..=MAX_SIDE` per side. Deterministic:
/// the same input gives the same pixels.
pub fn render(packed: &Packed, walls: Option<&Walls>, opts: &RenderOptions) -> Pixmap {
    let cam = opts.camera(packed, walls);
    let mut pixmap = Pixmap::new(cam.width, cam.height).expect("clamped image size is allocatable");
    pixmap.fill(colour::skia(colour::BACKGROUND));
    let mut canvas = draw::Canvas { pixmap, cam };
    canvas.grid();
    if let Some(w) = walls {
        canvas.walls(w);
    }
    canvas.cells(packed);
    canvas.segments(packed, opts.tension_range_for(packed));
    if opts.show_nodes {
        canvas.nodes(packed);
    }
    if opts.show_polarity {
        canvas.polarity(packed);
    }
    canvas.scale_bar();
    canvas.colour_bar(opts.tension_range_for(packed));
    canvas.pixmap
}

/// Draws a state (see [`render`]) and encodes it as PNG bytes. Fails on an image
/// side outside `1..=MAX_SIDE` or if encoding fails.
pub fn render_png(
    packed: &Packed,
    walls: Option<&Walls>,
    opts: &RenderOptions,
) -> Result<Vec<u8>, RenderError> {
    if clamp_side(opts.width) != opts.width || clamp_side(opts.height) != opts.height {
        return Err(RenderError::Size {
            width: opts.width,
            height: opts.height,
        });
    }
    render(packed, walls, opts)
        .encode_png()
        .map_err(|e| RenderError::Encode(e.to_string()))
}

/// Draws a state (see [`render`]) and writes it as a PNG file at `path`.
pub fn save_png(
    path: impl AsRef<Path>,
    packed: &Packed,
    walls: Option<&Walls>,
    opts: &RenderOptions,
) -> Result<(), RenderError> {
    let bytes = render_png(packed, walls, opts)?;
    let path = path.as_ref();
    std::fs::write(path, bytes).map_err(|source| RenderError::Write {
        path: path.to_path_buf(),
        source,
    })
}
