//! Text on a pixmap: labels of the scale bar and the colour bar, in the
//! DejaVu Sans shipped with the crate (the charts use the same font).

use super::colour::{self, Rgb};
use ab_glyph::{Font, FontRef, PxScale, ScaleFont, point};
use tiny_skia::Pixmap;

/// DejaVu Sans, shipped in `assets/`.
pub static DEJAVU_SANS: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

/// Where a label sits relative to its anchor point.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Align {
    /// The anchor is the left end of the baseline.
    Left,
    /// The anchor is the middle of the baseline.
    Centre,
    /// The anchor is the right end of the baseline.
    Right,
}

fn font() -> FontRef<'static> {
    FontRef::try_from_slice(DEJAVU_SANS).expect("the shipped font parses")
}

/// The width of `text` in pixels at `size` pixels per em.
pub fn width(text: &str, size: f32) -> f32 {
    let font = font();
    let scaled = font.as_scaled(PxScale::from(size));
    text.chars()
        .map(|c| scaled.h_advance(font.glyph_id(c)))
        .sum()
}

/// Draws `text` with its baseline at `y`, anchored at `x` as `align` says,
/// blending `colour` by the glyphs' coverage.
pub fn draw(pixmap: &mut Pixmap, text: &str, x: f32, y: f32, size: f32, align: Align, colour: Rgb) {
    let font = font();
    let scaled = font.as_scaled(PxScale::from(size));
    let start = match align {
        Align::Left => x,
        Align::Centre => x - 0.5 * width(text, size),
        Align::Right => x - width(text, size),
    };
    let (w, h) = (pixmap.width() as i64, pixmap.height() as i64);
    let ink = colour::skia(colour);
    let (r, g, b) = (ink.red(), ink.green(), ink.blue());
    let data = pixmap.pixels_mut();
    let mut pen = start;
    for c in text.chars() {
        let id = font.glyph_id(c);
        let glyph = id.with_scale_and_position(PxScale::from(size), point(pen, y));
        pen += scaled.h_advance(id);
        let Some(outlined) = font.outline_glyph(glyph) else {
            continue;
        };
        let bounds = outlined.px_bounds();
        outlined.draw(|gx, gy, coverage| {
            let (px, py) = (
                bounds.min.x as i64 + gx as i64,
                bounds.min.y as i64 + gy as i64,
            );
            if px < 0 || py < 0 || px >= w || py >= h {
                return;
            }
            let pixel = &mut data[(py * w + px) as usize];
            let a = coverage.clamp(0.0, 1.0);
            let blend = |under: u8, over: f32| {
                (f32::from(under) * (1.0 - a) + 255.0 * over * a).round() as u8
            };
            let under = pixel.demultiply();
            if let Some(p) = tiny_skia::PremultipliedColorU8::from_rgba(
                blend(under.red(), r),
                blend(under.green(), g),
                blend(under.blue(), b),
                255,
            ) {
                *pixel = p;
            }
        });
    }
}

/// A number for a label: three significant digits, no trailing zeros.
pub fn number(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = (2 - v.abs().log10().floor() as i32).max(0) as usize;
    let text = format!("{v:.digits$}");
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_ink_pixels_where_they_are_drawn() {
        let mut pixmap = Pixmap::new(80, 30).unwrap();
        pixmap.fill(tiny_skia::Color::WHITE);
        draw(
            &mut pixmap,
            "1.2",
            40.0,
            20.0,
            14.0,
            Align::Centre,
            colour::INK,
        );
        let dark: Vec<usize> = pixmap
            .pixels()
            .iter()
            .enumerate()
            .filter(|(_, p)| p.red() < 128)
            .map(|(k, _)| k % 80)
            .collect();
        assert!(!dark.is_empty());
        // Centred on x = 40: ink on both sides, none near the edges.
        assert!(dark.iter().any(|&x| x < 40) && dark.iter().any(|&x| x > 40));
        assert!(dark.iter().all(|&x| (20..60).contains(&x)), "{dark:?}");
        assert!(width("1.2", 14.0) > width("1", 14.0));
    }

    #[test]
    fn label_numbers_keep_three_significant_digits() {
        assert_eq!(number(1.2), "1.2");
        assert_eq!(number(0.8), "0.8");
        assert_eq!(number(0.123456), "0.123");
        assert_eq!(number(12.345), "12.3");
        assert_eq!(number(250.0), "250");
        assert_eq!(number(0.0), "0");
    }
}
