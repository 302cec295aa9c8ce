//! Offscreen snapshot images of the editor (egui_kittest `snapshot`, wgpu on
//! whatever adapter exists, e.g. Mesa llvmpipe). Skipped, with the reason
//! printed, only when no wgpu adapter can be created. Regenerate with
//! `UPDATE_SNAPSHOTS=1 cargo test --release --test gui_snapshots`.

use cellflow::gui::{Document, EditorApp};
use cellflow::scene::default_scene;
use egui_kittest::{Harness, SnapshotOptions};

/// Whether a wgpu adapter exists; prints why not.
fn have_gpu_adapter() -> bool {
    let made = std::panic::catch_unwind(|| {
        egui_kittest::wgpu::create_render_state(
            egui_kittest::wgpu::default_wgpu_setup(),
            Default::default(),
        )
    });
    if made.is_err() {
        eprintln!(
            "SKIPPED: no wgpu adapter (install mesa-vulkan-drivers and libvulkan1 for llvmpipe)"
        );
    }
    made.is_ok()
}

fn editor(configure: impl FnOnce(&mut EditorApp)) -> Harness<'static, EditorApp> {
    let mut app = EditorApp::new(Document::new(default_scene(), None).unwrap());
    app.show_fps = false;
    // Offscreen renders clear to transparent; the window clears to the background.
    app.paint_background = true;
    configure(&mut app);
    let mut h = Harness::builder()
        .with_size(egui::vec2(1100.0, 720.0))
        .build_ui_state(|ui, app: &mut EditorApp| app.show(ui), app);
    h.run_steps(3);
    h
}

fn options() -> SnapshotOptions {
    SnapshotOptions::new().threshold(2.0).max_failed_pixels(200)
}

#[test]
fn default_scene_snapshot() {
    if !have_gpu_adapter() {
        return;
    }
    let mut h = editor(|_| {});
    h.snapshot_options("editor_default_scene", &options());
}

#[test]
fn default_scene_with_overlays_snapshot() {
    if !have_gpu_adapter() {
        return;
    }
    let mut h = editor(|app| {
        app.overlays.nodes = true;
        app.overlays.cell_velocities = true;
        app.overlays.node_velocities = true;
        // A few steps so that velocities exist.
        for _ in 0..20 {
            app.doc.sim().step().unwrap();
        }
        app.doc.sim().evaluate_now();
        app.tools.cells.insert(0);
    });
    h.snapshot_options("editor_overlays_selection", &options());
}

/// Steps the default scene for `t` time units, feeding the plots as the
/// editor does.
fn run_for(app: &mut EditorApp, t: f64) {
    while app.doc.sim().time() < t {
        app.doc.step().unwrap();
        app.plots.ingest(&mut app.doc.take_samples());
    }
}

#[test]
fn selected_cell_inspector_snapshot() {
    if !have_gpu_adapter() {
        return;
    }
    let mut h = editor(|app| {
        run_for(app, 0.5);
        app.doc.sim().evaluate_now();
        app.tools.cells.insert(0);
        app.overlays.cell_velocities = true;
    });
    h.snapshot_options("editor_selected_cell_inspector", &options());
}

#[test]
fn plots_snapshot() {
    if !have_gpu_adapter() {
        return;
    }
    let mut h = editor(|app| {
        run_for(app, 3.0);
        app.tools.cells.insert(2);
    });
    h.snapshot_options("editor_plots_speed_smoothed", &options());
}
