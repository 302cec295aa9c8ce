//! The layers of a picture, drawn in order onto a pixmap: grid, walls, cells,
//! segments, nodes, polarity arrows, scale bar and tension colour bar.

use super::camera::Camera;
use super::colour::{self, Rgb};
use super::text::{self, Align};
use crate::physics::geometry::polygon_area_centroid;
use crate::physics::packed::Packed;
use crate::physics::params::Walls;
use glam::DVec2;
use tiny_skia::{
    FillRule, LineCap, LineJoin, Paint, Path, PathBuilder, Pixmap, Rect, Stroke, Transform,
};

/// Size of the labels of the scale bar and the colour bar, in pixels per em.
const LABEL_SIZE: f32 = 12.0;

/// Grid spacings preferred in this order when they give 5 to 20 lines.
const PREFERRED_SPACINGS: [f64; 3] = [1.0, 0.5, 0.1];

/// Spacing of the grid, in model units, for a view `width` model units wide: the
/// first of 1, 0.5, 0.1 that gives 5 to 20 lines; otherwise the smallest spacing of
/// the 1-2-5 sequence that gives at most 20 lines.
pub fn grid_spacing(width: f64) -> f64 {
    if !(width.is_finite() && width > 0.0) {
        return 1.0;
    }
    if let Some(&s) = PREFERRED_SPACINGS
        .iter()
        .find(|&&s| (5.0..=20.0).contains(&(width / s)))
    {
        return s;
    }
    let decade = 10f64.powf((width / 20.0).log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * decade)
        .find(|&s| width / s <= 20.0)
        .unwrap_or(10.0 * decade)
}

/// A pixmap with the camera that maps model coordinates onto it.
pub(crate) struct Canvas {
    pub pixmap: Pixmap,
    pub cam: Camera,
}

fn paint(c: Rgb) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color(colour::skia(c));
    p.anti_alias = true;
    p
}

fn stroke(width: f32) -> Stroke {
    Stroke {
        width,
        line_cap: LineCap::Round,
        line_join: LineJoin::Round,
        ..Stroke::default()
    }
}

/// Whether a pixel coordinate can be handed to tiny-skia (finite and not absurdly
/// far outside the image, which would only waste time or overflow).
fn sane(p: DVec2) -> bool {
    p.is_finite() && p.abs().max_element() < 1e7
}

impl Canvas {
    fn px(&self, p: DVec2) -> DVec2 {
        self.cam.to_pixel(p)
    }

    fn w(&self) -> f32 {
        self.pixmap.width() as f32
    }

    fn h(&self) -> f32 {
        self.pixmap.height() as f32
    }

    /// Fills an axis-aligned pixel rectangle, clipped to the image.
    fn rect(&mut self, x0: f32, y0: f32, x1: f32, y1: f32, c: Rgb) {
        let (x0, x1) = (x0.max(0.0), x1.min(self.w()));
        let (y0, y1) = (y0.max(0.0), y1.min(self.h()));
        if let Some(r) = Rect::from_ltrb(x0, y0, x1, y1) {
            let mut p = paint(c);
            p.anti_alias = false;
            self.pixmap.fill_rect(r, &p, Transform::identity(), None);
        }
    }

    fn polyline(&self, points: impl IntoIterator<Item = DVec2>, close: bool) -> Option<Path> {
        let mut pb = PathBuilder::new();
        for (k, p) in points.into_iter().enumerate() {
            let q = self.px(p);
            if !sane(q) {
                return None;
            }
            if k == 0 {
                pb.move_to(q.x as f32, q.y as f32);
            } else {
                pb.line_to(q.x as f32, q.y as f32);
            }
        }
        if close {
            pb.close();
        }
        pb.finish()
    }

    /// Light grid lines at multiples of [`grid_spacing`], one pixel wide.
    pub fn grid(&mut self) {
        let (lo, hi) = (self.cam.min(), self.cam.max());
        let s = grid_spacing(hi.x - lo.x);
        for k in (lo.x / s).ceil() as i64..=(hi.x / s).floor() as i64 {
            let x = self.px(DVec2::new(k as f64 * s, 0.0)).x.floor() as f32;
            self.rect(x, 0.0, x + 1.0, self.h(), colour::GRID);
        }
        for k in (lo.y / s).ceil() as i64..=(hi.y / s).floor() as i64 {
            let y = self.px(DVec2::new(0.0, k as f64 * s)).y.floor() as f32;
            self.rect(0.0, y, self.w(), y + 1.0, colour::GRID);
        }
    }

    /// Grey bands beyond `y = d` and `y = -d`, with a darker edge line.
    pub fn walls(&mut self, walls: &Walls) {
        let d = walls.d.abs();
        if !d.is_finite() {
            return;
        }
        let top = self
            .px(DVec2::new(0.0, d))
            .y
            .clamp(-1.0, self.h() as f64 + 1.0) as f32;
        let bottom = self
            .px(DVec2::new(0.0, -d))
            .y
            .clamp(-1.0, self.h() as f64 + 1.0) as f32;
        self.rect(0.0, 0.0, self.w(), top, colour::WALL);
        self.rect(0.0, bottom, self.w(), self.h(), colour::WALL);
        let edge = 2.0;
        self.rect(0.0, top - edge, self.w(), top, colour::WALL_EDGE);
        self.rect(0.0, bottom, self.w(), bottom + edge, colour::WALL_EDGE);
    }

    /// Every cell's polygon filled with its colour ([`colour::cell_fills`]).
    pub fn cells(&mut self, packed: &Packed) {
        let fills = colour::cell_fills(packed);
        for (c, &fill) in fills.iter().enumerate() {
            let ring = packed.topo.ring(c);
            let points = ring.iter().map(|&i| packed.pos.get(i as usize).copied());
            let Some(points) = points.collect::<Option<Vec<_>>>() else {
                continue;
            };
            if let Some(path) = self.polyline(points, true) {
                let p = paint(fill);
                self.pixmap
                    .fill_path(&path, &p, FillRule::Winding, Transform::identity(), None);
            }
        }
    }

    /// Every segment stroked in the colour of its tension; segments without a
    /// tension (state not evaluated) are drawn in the middle colour.
    pub fn segments(&mut self, packed: &Packed, range: (f64, f64)) {
        let width = (0.04 * self.cam.scale()).clamp(1.0, 4.0) as f32;
        let st = stroke(width);
        for (s, &[a, b]) in packed.topo.segments.iter().enumerate() {
            let (Some(&pa), Some(&pb)) = (packed.pos.get(a as usize), packed.pos.get(b as usize))
            else {
                continue;
            };
            let t = packed
                .gamma
                .get(s)
                .map_or(0.5, |&g| colour::tension_t(g, range));
            if let Some(path) = self.polyline([pa, pb], false) {
                let p = paint(colour::tension_colour(t));
                self.pixmap
                    .stroke_path(&path, &p, &st, Transform::identity(), None);
            }
        }
    }

    /// Every node as a small dot.
    pub fn nodes(&mut self, packed: &Packed) {
        let r = (0.05 * self.cam.scale()).clamp(1.5, 4.0) as f32;
        let mut pb = PathBuilder::new();
        for &p in &packed.pos {
            let q = self.px(p);
            if sane(q) {
                pb.push_circle(q.x as f32, q.y as f32, r);
            }
        }
        if let Some(path) = pb.finish() {
            self.pixmap.fill_path(
                &path,
                &paint(colour::INK),
                FillRule::Winding,
                Transform::identity(),
                None,
            );
        }
    }

    /// An arrow from each cell's centroid in the direction of its effective
    /// polarity `phi` (falling back to the polarity state), 0.6 of the cell's
    /// equivalent radius long.
    pub fn polarity(&mut self, packed: &Packed) {
        let st = stroke((0.03 * self.cam.scale()).clamp(1.0, 3.0) as f32);
        let ink = paint(colour::INK);
        for c in 0..packed.topo.cell_count() {
            let Some(&phi) = packed.phi.get(c).or_else(|| packed.polarity.get(c)) else {
                continue;
            };
            let (area, centre) = match (packed.cells.area.get(c), packed.cells.centroid.get(c)) {
                (Some(&a), Some(&m)) => (a, m),
                _ => {
                    let ring = packed.topo.ring(c);
                    if ring.iter().any(|&i| i as usize >= packed.pos.len()) {
                        continue;
                    }
                    polygon_area_centroid(ring.iter().map(|&i| packed.pos[i as usize]))
                }
            };
            let len = 0.6 * (area.abs() / std::f64::consts::PI).sqrt();
            if !(len.is_finite() && len > 0.0 && phi.is_finite()) {
                continue;
            }
            let dir = DVec2::from_angle(phi);
            let tip = centre + len * dir;
            let head = 0.3 * len;
            let base = tip - head * dir;
            let side = 0.5 * head * dir.perp();
            if let Some(shaft) = self.polyline([centre, base], false) {
                self.pixmap
                    .stroke_path(&shaft, &ink, &st, Transform::identity(), None);
            }
            if let Some(tri) = self.polyline([tip, base + side, base - side], true) {
                self.pixmap
                    .fill_path(&tri, &ink, FillRule::Winding, Transform::identity(), None);
            }
        }
    }

    /// A bar one model unit long in the bottom-left corner, with end ticks and
    /// its length written above it ("1", in the model's length unit), on a
    /// white backing.
    pub fn scale_bar(&mut self) {
        let len = self.cam.scale() as f32;
        let (x0, y) = (12.0f32, self.h() - 12.0);
        if !(len.is_finite() && len >= 2.0) || y < 26.0 {
            return;
        }
        let x1 = x0 + len;
        self.rect(x0 - 4.0, y - 22.0, x1 + 4.0, y + 4.0, colour::BACKGROUND);
        self.rect(x0, y - 1.0, x1, y + 1.0, colour::INK);
        self.rect(x0, y - 6.0, x0 + 2.0, y + 1.0, colour::INK);
        self.rect(x1 - 2.0, y - 6.0, x1, y + 1.0, colour::INK);
        let label = "1 (length unit)";
        let (size, centre) = (LABEL_SIZE, 0.5 * (x0 + x1));
        let room = text::width(label, size) <= len.max(60.0) + 8.0;
        let label = if room { label } else { "1" };
        text::draw(
            &mut self.pixmap,
            label,
            centre.max(x0 + 0.5 * text::width(label, size)),
            y - 9.0,
            size,
            Align::Centre,
            colour::INK,
        );
    }

    /// A vertical strip at the right edge running through the tension colour map
    /// over `range`, low at the bottom, high at the top, framed in ink, with
    /// its title ("tension") above it and the range's ends beside it.
    pub fn colour_bar(&mut self, (lo, hi): (f64, f64)) {
        let (w, h) = (self.w(), self.h());
        let bar = 14.0f32;
        let (x1, x0) = (w - 12.0, w - 12.0 - bar);
        let (y0, y1) = ((0.15 * h).round(), (0.85 * h).round());
        if x0 < 0.5 * w || y1 - y0 < 4.0 {
            return;
        }
        self.rect(x0 - 1.0, y0 - 1.0, x1 + 1.0, y1 + 1.0, colour::INK);
        let rows = (y1 - y0) as i64;
        for k in 0..rows {
            let t = 1.0 - (k as f64 + 0.5) / rows as f64;
            let y = y0 + k as f32;
            self.rect(x0, y, x1, y + 1.0, colour::tension_colour(t));
        }
        let size = LABEL_SIZE;
        let pix = &mut self.pixmap;
        text::draw(
            pix,
            "tension",
            x1 + 1.0,
            y0 - 6.0,
            size,
            Align::Right,
            colour::INK,
        );
        let (top, bottom) = (text::number(hi), text::number(lo));
        text::draw(
            pix,
            &top,
            x0 - 4.0,
            y0 + size - 2.0,
            size,
            Align::Right,
            colour::INK,
        );
        text::draw(pix, &bottom, x0 - 4.0, y1, size, Align::Right, colour::INK);
    }
}
