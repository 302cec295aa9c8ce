//! Fixed colours of the renderer: background, grid, walls, the cell palette and the
//! blue->red colour map of segment tension. Exposed so tests and the GUI can match
//! what the renderer draws.

/// An opaque sRGB colour.
pub type Rgb = [u8; 3];

/// Background colour (white).
pub const BACKGROUND: Rgb = [255, 255, 255];

/// Colour of the model-unit grid lines.
pub const GRID: Rgb = [228, 228, 228];

/// Fill colour of the wall bands beyond |y| = d.
pub const WALL: Rgb = [190, 190, 190];

/// Colour of the wall edges at |y| = d.
pub const WALL_EDGE: Rgb = [110, 110, 110];

/// Colour of nodes, polarity arrows, the scale bar and the colour-bar frame.
pub const INK: Rgb = [30, 30, 30];

/// Pastel fill colours of cells; cell `c` gets `PALETTE[c % PALETTE.len()]`.
pub const PALETTE: [Rgb; 12] = [
    [255, 179, 186],
    [186, 225, 255],
    [255, 223, 186],
    [186, 255, 201],
    [218, 196, 255],
    [255, 255, 176],
    [176, 240, 240],
    [255, 204, 229],
    [214, 240, 176],
    [240, 214, 196],
    [196, 208, 255],
    [240, 196, 240],
];

/// Low end (t = 0) of the tension colour map.
pub const TENSION_LOW: Rgb = [40, 80, 220];

/// High end (t = 1) of the tension colour map.
pub const TENSION_HIGH: Rgb = [220, 40, 40];

/// Fill colour of cell `c`.
pub fn cell_colour(c: usize) -> Rgb {
    PALETTE[c % PALETTE.len()]
}

/// Fill colours of cell kinds in a scene that names kinds: the unnamed kind
/// grey, then strongly different hues, so that sorting shows at a glance.
pub const KIND_PALETTE: [Rgb; 6] = [
    [215, 215, 215],
    [255, 236, 150],
    [120, 160, 230],
    [240, 140, 140],
    [150, 215, 150],
    [200, 160, 230],
];

/// The fill colour of every cell of `packed`: by kind when some cell has a
/// named kind ([`KIND_PALETTE`]), else the cell palette by index.
pub fn cell_fills(packed: &crate::physics::packed::Packed) -> Vec<Rgb> {
    let cells = packed.topo.cell_count();
    let kind = |c: usize| packed.kind.get(c).copied().unwrap_or(0) as usize;
    if (0..cells).any(|c| kind(c) != 0) {
        (0..cells)
            .map(|c| KIND_PALETTE[kind(c) % KIND_PALETTE.len()])
            .collect()
    } else {
        (0..cells).map(cell_colour).collect()
    }
}

/// Blue->red colour map: `t` in [0, 1] (clamped; NaN gives the middle).
pub fn tension_colour(t: f64) -> Rgb {
    let t = if t.is_nan() { 0.5 } else { t.clamp(0.0, 1.0) };
    let mix = |a: u8, b: u8| (a as f64 + (b as f64 - a as f64) * t).round() as u8;
    [
        mix(TENSION_LOW[0], TENSION_HIGH[0]),
        mix(TENSION_LOW[1], TENSION_HIGH[1]),
        mix(TENSION_LOW[2], TENSION_HIGH[2]),
    ]
}

/// Position of `gamma` in the range `(lo, hi)` as a colour-map parameter in [0, 1];
/// an empty or inverted range maps everything to 0.5.
pub fn tension_t(gamma: f64, (lo, hi): (f64, f64)) -> f64 {
    if hi > lo {
        ((gamma - lo) / (hi - lo)).clamp(0.0, 1.0)
    } else {
        0.5
    }
}

/// The tiny-skia colour of an [`Rgb`].
pub(crate) fn skia(c: Rgb) -> tiny_skia::Color {
    tiny_skia::Color::from_rgba8(c[0], c[1], c[2], 255)
}
