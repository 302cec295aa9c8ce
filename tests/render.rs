//! Offscreen rendering of a hand-built two-cell cluster: PNG round trip, size,
//! what lands on which pixels, walls, tension colours, determinism and errors.

use cellflow::physics::packed::Packed;
use cellflow::physics::params::{CellParams, InnerTension, TensionRule, Walls};
use cellflow::physics::terms::{ForceTerms, Forces};
use cellflow::render::colour::{self, Rgb};
use cellflow::render::{
    Camera, RenderError, RenderOptions, View, fit_view, grid_spacing, render, render_png, save_png,
};
use glam::DVec2;
use tiny_skia::Pixmap;

/// Two 1.5 x 1.5 squares side by side sharing the segment x = 0; constant outer
/// tension 0.5 and shared tension 2, polarity 0 (pointing +x) on the left cell and
/// pi/2 (pointing +y) on the right one.
fn two_cells() -> Packed {
    let pos = vec![
        DVec2::new(-1.5, -0.75),
        DVec2::new(0.0, -0.75),
        DVec2::new(1.5, -0.75),
        DVec2::new(1.5, 0.75),
        DVec2::new(0.0, 0.75),
        DVec2::new(-1.5, 0.75),
    ];
    let rings = vec![vec![0, 1, 4, 5], vec![1, 2, 3, 4]];
    let params = vec![CellParams::default(); 2];
    let rules = vec![TensionRule::Constant { gamma: 0.5 }; 2];
    let polarity = vec![0.0, std::f64::consts::FRAC_PI_2];
    let mut packed = Packed::new(
        pos,
        &rings,
        params,
        rules,
        polarity,
        InnerTension::Total { gamma_b: 2.0 },
    )
    .expect("valid rings");
    ForceTerms::builtin().evaluate(&mut packed, &mut Forces::default());
    packed
}

/// 800x600 showing [-4, 4] x [-3, 3]: 100 pixels per unit, model (0, 0) at pixel
/// (400, 300), grid every unit.
fn fixed(show_polarity: bool) -> RenderOptions {
    RenderOptions {
        view: View::Fixed {
            centre: DVec2::ZERO,
            half_width: 4.0,
        },
        show_polarity,
        ..RenderOptions::default()
    }
}

fn rgb_at(pixmap: &Pixmap, cam: &Camera, p: DVec2) -> Rgb {
    let (x, y) = cam
        .pixel_of(p)
        .unwrap_or_else(|| panic!("{p} is outside the image"));
    let c = pixmap.pixel(x, y).unwrap().demultiply();
    assert_eq!(c.alpha(), 255, "pixel at {p} is opaque");
    [c.red(), c.green(), c.blue()]
}

fn decoded(packed: &Packed, walls: Option<&Walls>, opts: &RenderOptions) -> Pixmap {
    let bytes = render_png(packed, walls, opts).expect("renders");
    Pixmap::decode_png(&bytes).expect("a valid PNG")
}

#[test]
fn png_decodes_with_the_requested_size() {
    let packed = two_cells();
    for (w, h) in [(800, 600), (320, 480), (1, 1), (17, 5)] {
        let opts = RenderOptions {
            width: w,
            height: h,
            ..RenderOptions::default()
        };
        let img = decoded(&packed, None, &opts);
        assert_eq!((img.width(), img.height()), (w, h));
    }
}

#[test]
fn centroids_show_their_cell_colour_and_far_away_is_background() {
    let packed = two_cells();
    let opts = fixed(false);
    let img = decoded(&packed, None, &opts);
    let cam = opts.camera(&packed, None);
    assert_eq!(cam.scale(), 100.0);
    for c in 0..2 {
        let centroid = packed.cells.centroid[c];
        assert_eq!(
            rgb_at(&img, &cam, centroid),
            colour::cell_colour(c),
            "cell {c}"
        );
        assert_ne!(colour::cell_colour(c), colour::BACKGROUND);
    }
    assert_ne!(colour::cell_colour(0), colour::cell_colour(1));
    // Between grid lines, away from the cells, the scale bar and the colour bar.
    for p in [
        DVec2::new(-3.5, 2.5),
        DVec2::new(2.5, 2.5),
        DVec2::new(-2.5, -1.5),
        DVec2::new(2.5, -2.5),
    ] {
        assert_eq!(rgb_at(&img, &cam, p), colour::BACKGROUND, "at {p}");
    }
    // A grid line at x = -3.
    assert_eq!(rgb_at(&img, &cam, DVec2::new(-3.0, 2.5)), colour::GRID);
}

#[test]
fn polarity_arrows_point_along_phi() {
    let packed = two_cells();
    let opts = fixed(true);
    let img = decoded(&packed, None, &opts);
    let cam = opts.camera(&packed, None);
    let (left, right) = (packed.cells.centroid[0], packed.cells.centroid[1]);
    // Left cell points +x, right cell +y.
    assert_eq!(rgb_at(&img, &cam, left + DVec2::new(0.2, 0.0)), colour::INK);
    assert_eq!(
        rgb_at(&img, &cam, right + DVec2::new(0.0, 0.2)),
        colour::INK
    );
    // Not behind or beside the arrow.
    assert_eq!(
        rgb_at(&img, &cam, left + DVec2::new(-0.3, 0.0)),
        colour::cell_colour(0)
    );
    assert_eq!(
        rgb_at(&img, &cam, right + DVec2::new(0.3, 0.0)),
        colour::cell_colour(1)
    );
    // Without arrows those pixels are fill.
    let plain = decoded(&packed, None, &fixed(false));
    assert_eq!(
        rgb_at(&plain, &cam, left + DVec2::new(0.2, 0.0)),
        colour::cell_colour(0)
    );
}

#[test]
fn segments_are_coloured_by_tension() {
    let packed = two_cells();
    let opts = fixed(false);
    let img = decoded(&packed, None, &opts);
    let cam = opts.camera(&packed, None);
    assert_eq!(opts.tension_range_for(&packed), (0.5, 2.0));
    // Shared segment (gamma 2, the maximum) is red, outer segments (0.5) blue.
    assert_eq!(
        rgb_at(&img, &cam, DVec2::new(0.0, 0.3)),
        colour::TENSION_HIGH
    );
    assert_eq!(
        rgb_at(&img, &cam, DVec2::new(-0.75, -0.75)),
        colour::TENSION_LOW
    );
    assert_eq!(
        rgb_at(&img, &cam, DVec2::new(1.5, 0.3)),
        colour::TENSION_LOW
    );
    // An explicit range puts 0.5 in the middle of [0, 1] and clamps 2 to the top.
    let ranged = RenderOptions {
        tension_range: Some((0.0, 1.0)),
        ..opts
    };
    let img = decoded(&packed, None, &ranged);
    assert_eq!(
        rgb_at(&img, &cam, DVec2::new(-0.75, -0.75)),
        colour::tension_colour(0.5)
    );
    assert_eq!(
        rgb_at(&img, &cam, DVec2::new(0.0, 0.3)),
        colour::TENSION_HIGH
    );
}

#[test]
fn nodes_are_dots_when_asked() {
    let packed = two_cells();
    let opts = RenderOptions {
        show_nodes: true,
        ..fixed(false)
    };
    let cam = opts.camera(&packed, None);
    let img = decoded(&packed, None, &opts);
    for &p in &packed.pos {
        assert_eq!(rgb_at(&img, &cam, p), colour::INK, "node at {p}");
    }
    let img = decoded(&packed, None, &fixed(false));
    assert_ne!(rgb_at(&img, &cam, packed.pos[0]), colour::INK);
}

#[test]
fn walls_are_grey_bands_beyond_d() {
    let packed = two_cells();
    let walls = Walls { d: 1.0, w: 1.0 };
    let opts = fixed(false);
    let cam = opts.camera(&packed, Some(&walls));
    let img = decoded(&packed, Some(&walls), &opts);
    for p in [
        DVec2::new(2.5, 2.5),
        DVec2::new(-3.5, 1.5),
        DVec2::new(2.5, -2.5),
        DVec2::new(-2.0, -1.5),
    ] {
        assert_eq!(rgb_at(&img, &cam, p), colour::WALL, "at {p}");
    }
    // Inside the channel, outside the cells: background; cells still drawn.
    assert_eq!(
        rgb_at(&img, &cam, DVec2::new(-2.5, 0.5)),
        colour::BACKGROUND
    );
    assert_eq!(
        rgb_at(&img, &cam, packed.cells.centroid[0]),
        colour::cell_colour(0)
    );
    // Without walls the same pixels are background.
    let img = decoded(&packed, None, &opts);
    assert_eq!(rgb_at(&img, &cam, DVec2::new(2.5, 2.5)), colour::BACKGROUND);
}

#[test]
fn fit_view_covers_nodes_and_channel() {
    let packed = two_cells();
    let (centre, half_width) = fit_view(&packed.pos, None, 0.5, 4.0 / 3.0);
    assert!((centre - DVec2::ZERO).length() < 1e-12);
    // Box [-2, 2] x [-1.25, 1.25]: the width decides at 4:3.
    assert!((half_width - 2.0).abs() < 1e-12);
    // The channel |y| <= 3 plus margin decides the height: 3.5 * 4/3.
    let walls = Walls { d: 3.0, w: 1.0 };
    let (_, hw) = fit_view(&packed.pos, Some(&walls), 0.5, 4.0 / 3.0);
    assert!((hw - 3.5 * 4.0 / 3.0).abs() < 1e-12);

    let opts = RenderOptions {
        view: View::Fit { margin: 0.5 },
        show_polarity: false,
        ..RenderOptions::default()
    };
    let cam = opts.camera(&packed, Some(&walls));
    assert!(cam.min().y <= -3.5 + 1e-9 && cam.max().y >= 3.5 - 1e-9);
    let img = decoded(&packed, Some(&walls), &opts);
    for &p in &packed.pos {
        assert!(cam.pixel_of(p).is_some(), "node {p} visible");
    }
    assert_eq!(
        rgb_at(&img, &cam, packed.cells.centroid[1]),
        colour::cell_colour(1)
    );
    assert_eq!(rgb_at(&img, &cam, DVec2::new(0.3, 3.25)), colour::WALL);
    // A fixed view from fit_view draws the same picture as the fitted one.
    let fixed = RenderOptions {
        view: View::Fixed {
            centre: cam.centre,
            half_width: cam.half_width,
        },
        ..opts
    };
    assert_eq!(
        render_png(&packed, Some(&walls), &fixed).unwrap(),
        render_png(&packed, Some(&walls), &opts).unwrap()
    );
}

#[test]
fn rendering_is_deterministic() {
    let packed = two_cells();
    let walls = Walls { d: 1.0, w: 1.0 };
    let opts = RenderOptions {
        show_nodes: true,
        ..RenderOptions::default()
    };
    let a = render_png(&packed, Some(&walls), &opts).unwrap();
    let b = render_png(&packed.clone(), Some(&walls), &opts).unwrap();
    assert_eq!(a, b);
    assert_eq!(
        render(&packed, Some(&walls), &opts).data(),
        Pixmap::decode_png(&a).unwrap().data()
    );
}

#[test]
fn save_png_writes_a_file_and_names_the_path_on_failure() {
    let packed = two_cells();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("frame.png");
    let opts = RenderOptions::default();
    save_png(&path, &packed, None, &opts).unwrap();
    let loaded = Pixmap::load_png(&path).unwrap();
    assert_eq!((loaded.width(), loaded.height()), (800, 600));
    assert_eq!(
        std::fs::read(&path).unwrap(),
        render_png(&packed, None, &opts).unwrap()
    );

    let bad = dir.path().join("missing").join("frame.png");
    let err = save_png(&bad, &packed, None, &opts).unwrap_err();
    assert!(matches!(err, RenderError::Write { .. }));
    assert!(err.to_string().contains("frame.png"), "{err}");
}

#[test]
fn impossible_sizes_are_errors() {
    let packed = two_cells();
    let opts = RenderOptions {
        width: 0,
        ..RenderOptions::default()
    };
    assert!(matches!(
        render_png(&packed, None, &opts),
        Err(RenderError::Size { .. })
    ));
    // render itself clamps instead of failing.
    assert_eq!(render(&packed, None, &opts).width(), 1);
}

#[test]
fn unevaluated_and_empty_states_still_render() {
    let mut packed = two_cells();
    packed.gamma.clear();
    packed.phi.clear();
    packed.cells = Default::default();
    let img = render(&packed, None, &RenderOptions::default());
    assert_eq!(img.width(), 800);
    let empty = Packed::default();
    let img = render(&empty, None, &RenderOptions::default());
    assert_eq!(img.height(), 600);
}

#[test]
fn grid_spacing_gives_5_to_20_lines() {
    assert_eq!(grid_spacing(8.0), 1.0);
    assert_eq!(grid_spacing(3.0), 0.5);
    assert_eq!(grid_spacing(1.0), 0.1);
    assert_eq!(grid_spacing(100.0), 5.0);
    for w in [0.05, 0.3, 2.0, 4.0, 7.0, 30.0, 250.0, 1e4] {
        let n = w / grid_spacing(w);
        assert!((4.0..=20.0 + 1e-9).contains(&n), "width {w}: {n} lines");
    }
}

#[test]
fn camera_round_trips_and_keeps_y_up() {
    let cam = Camera::new(DVec2::new(1.0, -2.0), 5.0, 640, 480);
    for p in [DVec2::ZERO, DVec2::new(3.5, -1.25), DVec2::new(-4.0, 1.0)] {
        assert!((cam.to_model(cam.to_pixel(p)) - p).length() < 1e-12);
    }
    assert!(cam.to_pixel(DVec2::new(1.0, 0.0)).y < cam.to_pixel(DVec2::new(1.0, -2.0)).y);
    assert_eq!(cam.to_pixel(cam.centre), DVec2::new(320.0, 240.0));
}
