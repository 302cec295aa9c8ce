//! The editor's own CPU time per frame, apart from stepping and from
//! rasterisation: building the UI (`EditorApp::show` minus the stepping it
//! does) and tessellating its shapes (`egui::Context::tessellate`), headless
//! at 1400x900, with the simulation running at speed 1 (one 60th of a time
//! unit per frame) and paused. Beside it the stepping time per frame and the
//! simulated time per second of stepping.
//!
//! Ratios: each figure against the target (4 ms at 10 cells, 8 ms at 100),
//! and the UI build against a baseline frame measured in the same process
//! (an egui frame of one panel with 50 labels), so that machines compare.
//!
//! Run: `cargo bench --bench editor_frame`

use cellflow::gui::{Document, EditorApp};
use cellflow::scene::{Geometry, Layout, Scene, load};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Frames before measuring (layout caches, plot bounds, font atlas).
const WARM_UP: usize = 60;

/// Frames measured.
const FRAMES: usize = 300;

/// Frame interval the input claims (60 fps).
const FRAME_DT: f64 = 1.0 / 60.0;

/// What one frame cost.
#[derive(Clone, Copy, Default)]
struct FrameCost {
    ui: Duration,
    tessellation: Duration,
    stepping: Duration,
}

fn input(frame: usize) -> egui::RawInput {
    egui::RawInput {
        screen_rect: Some(egui::Rect::from_min_size(
            egui::Pos2::ZERO,
            egui::vec2(1400.0, 900.0),
        )),
        time: Some(frame as f64 * FRAME_DT),
        predicted_dt: FRAME_DT as f32,
        ..Default::default()
    }
}

/// Runs `frame` for [`WARM_UP`] + [`FRAMES`] frames; the measured frames'
/// costs.
fn measure(
    ctx: &egui::Context,
    mut frame: impl FnMut(&mut egui::Ui) -> Duration,
) -> Vec<FrameCost> {
    let mut costs = Vec::with_capacity(FRAMES);
    for k in 0..WARM_UP + FRAMES {
        let mut stepping = Duration::ZERO;
        let start = Instant::now();
        let out = ctx.run_ui(input(k), |ui| stepping = frame(ui));
        let built = start.elapsed();
        let start = Instant::now();
        let prims = ctx.tessellate(out.shapes, out.pixels_per_point);
        let tessellation = start.elapsed();
        std::hint::black_box(prims);
        if k >= WARM_UP {
            costs.push(FrameCost {
                ui: built.saturating_sub(stepping),
                tessellation,
                stepping,
            });
        }
    }
    costs
}

fn median(mut v: Vec<Duration>) -> Duration {
    v.sort();
    v[v.len() / 2]
}

fn p90(mut v: Vec<Duration>) -> Duration {
    v.sort();
    v[v.len() * 9 / 10]
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// The baseline frame: one central panel with 50 labels.
fn baseline() -> Duration {
    let ctx = egui::Context::default();
    let costs = measure(&ctx, |ui| {
        egui::CentralPanel::default().show(ui, |ui| {
            for k in 0..50 {
                ui.label(format!("label {k}"));
            }
        });
        Duration::ZERO
    });
    median(costs.iter().map(|c| c.ui).collect())
}

/// A scene file of the repository, and its path.
fn scene(name: &str) -> (Scene, PathBuf) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(name);
    (load(&path).expect("scene loads"), path)
}

/// The Fig. 4 cluster as a Voronoi sheet of `cells` cells (the sheet of the
/// time-to-answer bench).
fn sheet(cells: u32) -> (Scene, PathBuf) {
    let (mut s, path) = scene("fig4_cluster_n4.ron");
    s.geometry = Geometry::Cluster {
        cells,
        segment_length: 0.2,
        center: (0.0, 0.0),
        rotation: 0.0,
        layout: Layout::Voronoi { seed: 1, relax: 5 },
    };
    s.expectations.clear();
    (s, path)
}

fn editor((scene, path): (Scene, PathBuf), playing: bool) -> (Vec<FrameCost>, f64) {
    let doc = Document::new(scene, Some(path)).expect("builds");
    let mut app = EditorApp::new(doc);
    app.playing = playing;
    // Overlays a user looks at: polarity, cell velocities, cluster centre.
    app.overlays.cell_velocities = true;
    let ctx = egui::Context::default();
    let costs = measure(&ctx, |ui| {
        app.show(ui);
        app.last_stepping
    });
    let stepping: Duration = costs.iter().map(|c| c.stepping).sum();
    let simulated = app.doc.sim.time();
    // Simulated time per second of stepping, over warm-up and measured frames
    // alike (the stepping of the warm-up frames is not in `costs`).
    let per_second = if stepping > Duration::ZERO {
        simulated * FRAMES as f64 / (WARM_UP + FRAMES) as f64 / stepping.as_secs_f64()
    } else {
        0.0
    };
    (costs, per_second)
}

fn report(name: &str, target_ms: f64, costs: &[FrameCost], per_second: f64, base: Duration) {
    let ui = median(costs.iter().map(|c| c.ui).collect());
    let tess = median(costs.iter().map(|c| c.tessellation).collect());

    let own: Vec<Duration> = costs.iter().map(|c| c.ui + c.tessellation).collect();
    let (own_median, own_p90) = (median(own.clone()), p90(own));
    let stepping = median(costs.iter().map(|c| c.stepping).collect());
    println!(
        "{name:<34} ui {:6.2} ms  tessellation {:5.2} ms  own {:6.2} ms (p90 {:6.2})  = {:4.2} x target {target_ms} ms  = {:5.1} x baseline  | stepping {:5.2} ms/frame, {:7.2} T per second of stepping",
        ms(ui),
        ms(tess),
        ms(own_median),
        ms(own_p90),
        ms(own_median) / target_ms,
        ui.as_secs_f64() / base.as_secs_f64(),
        ms(stepping),
        per_second,
    );
}

fn main() {
    let base = baseline();
    println!(
        "baseline frame (one panel, 50 labels): {:.3} ms; {WARM_UP} warm-up and {FRAMES} measured frames each, 1400x900",
        ms(base)
    );
    for (name, cells, target) in [
        ("fig4_cluster_n10.ron", 10, 4.0),
        ("sheet_leaders.ron", 100, 8.0),
        ("fig4_cluster_n4.ron", 1000, 16.0),
    ] {
        for playing in [true, false] {
            let scene = if cells == 1000 {
                sheet(cells)
            } else {
                scene(name)
            };
            let (costs, per_second) = editor(scene, playing);
            let state = if playing { "running" } else { "paused" };
            let what = if cells == 1000 {
                " as a Voronoi sheet"
            } else {
                ""
            };
            report(
                &format!("{cells} cells ({name}{what}), {state}"),
                target,
                &costs,
                per_second,
                base,
            );
        }
    }
}
