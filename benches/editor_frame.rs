//! The editor's own CPU time per frame, apart from rasterisation: building
//! the UI (`EditorApp::show`) and tessellating its shapes
//! (`egui::Context::tessellate`), headless at 1400x900, with the simulation
//! running at speed 1 and paused. The simulation steps on the editor's
//! stepping thread meanwhile; beside the frame costs, its steps and busy time
//! per frame and the simulated time per wall second it reached. The
//! 1000-cell sheet also runs with the implicit integrator (dt 2e-2), whose
//! step takes longer than a frame: the frames must not wait for it.
//!
//! Ratios: each figure against the target (4 ms at 10 cells, 8 ms at 100),
//! and the UI build against a baseline frame measured in the same process
//! (an egui frame of one panel with 50 labels), so that machines compare.
//!
//! Run: `cargo bench --bench editor_frame`

use cellflow::gui::{Document, EditorApp};
use cellflow::scene::{Geometry, Layout, Scene, load};
use cellflow::solver::Method;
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
}

/// What the stepping thread did over the measured frames.
#[derive(Clone, Copy, Default)]
struct Stepping {
    steps: usize,
    busy: Duration,
    /// Simulated time per wall second.
    rate: f64,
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
/// `frame` is also told when the measured frames start.
fn measure(ctx: &egui::Context, mut frame: impl FnMut(&mut egui::Ui, bool)) -> Vec<FrameCost> {
    let mut costs = Vec::with_capacity(FRAMES);
    for k in 0..WARM_UP + FRAMES {
        let start = Instant::now();
        let out = ctx.run_ui(input(k), |ui| frame(ui, k == WARM_UP));
        let ui = start.elapsed();
        let start = Instant::now();
        let prims = ctx.tessellate(out.shapes, out.pixels_per_point);
        let tessellation = start.elapsed();
        std::hint::black_box(prims);
        if k >= WARM_UP {
            costs.push(FrameCost { ui, tessellation });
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
    let costs = measure(&ctx, |ui, _| {
        egui::CentralPanel::default().show(ui, |ui| {
            for k in 0..50 {
                ui.label(format!("label {k}"));
            }
        });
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

fn editor((scene, path): (Scene, PathBuf), playing: bool) -> (Vec<FrameCost>, Stepping) {
    let doc = Document::new(scene, Some(path)).expect("builds");
    let mut app = EditorApp::new(doc);
    app.playing = playing;
    // Overlays a user looks at: polarity, cell velocities, cluster centre.
    app.overlays.cell_velocities = true;
    let ctx = egui::Context::default();
    let mut stepping = Stepping::default();
    let mut from = (Instant::now(), 0.0);
    let costs = measure(&ctx, |ui, first_measured| {
        app.show(ui);
        if first_measured {
            stepping = Stepping::default();
            from = (Instant::now(), app.doc.picture().time);
        }
        stepping.steps += app.last_rate.steps;
        stepping.busy += app.last_rate.busy;
    });
    app.playing = false;
    let simulated = app.doc.sim().time() - from.1;
    stepping.rate = simulated / from.0.elapsed().as_secs_f64();
    (costs, stepping)
}

fn report(name: &str, target_ms: f64, costs: &[FrameCost], stepping: Stepping, base: Duration) {
    let ui = median(costs.iter().map(|c| c.ui).collect());
    let tess = median(costs.iter().map(|c| c.tessellation).collect());
    let own: Vec<Duration> = costs.iter().map(|c| c.ui + c.tessellation).collect();
    let (own_median, own_p90) = (median(own.clone()), p90(own.clone()));
    let longest = own.iter().max().copied().unwrap_or_default();
    let frames = costs.len() as f64;
    println!(
        "{name:<46} ui {:6.2} ms  tessellation {:5.2} ms  own {:6.2} ms (p90 {:6.2}, max {:6.2})  = {:4.2} x target {target_ms} ms  = {:5.1} x baseline  | stepping thread {:6.1} steps, {:5.2} ms busy per frame, {:5.2} T per s",
        ms(ui),
        ms(tess),
        ms(own_median),
        ms(own_p90),
        ms(longest),
        ms(own_median) / target_ms,
        ui.as_secs_f64() / base.as_secs_f64(),
        stepping.steps as f64 / frames,
        ms(stepping.busy) / frames,
        stepping.rate,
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
            let (costs, stepping) = editor(scene, playing);
            let state = if playing { "running" } else { "paused" };
            let what = if cells == 1000 {
                " as a Voronoi sheet"
            } else {
                ""
            };
            let name = format!("{cells} cells ({name}{what}), {state}");
            report(&name, target, &costs, stepping, base);
        }
    }
    // A step longer than a frame: the implicit integrator on the 1000-cell sheet.
    let (mut implicit, path) = sheet(1000);
    implicit.integrator.method = Method::Implicit;
    implicit.integrator.dt = 2e-2;
    let (costs, stepping) = editor((implicit, path), true);
    let name = "1000 cells, implicit dt 2e-2, running";
    report(name, 16.0, &costs, stepping, base);
}
