//! The desktop editor (eframe/egui): draw cells and clusters with the mouse,
//! edit every parameter live, run, watch and plot, save and load scenes.
//!
//! One job per module: [`app`] (layout, run control, files, prompts),
//! [`document`] (the scene, its simulation and every edit), [`history`]
//! (undo/redo snapshots), [`canvas`] (drawing and pointer input), [`picture`]
//! (what the canvas reads from the engine each frame), [`view`] (pan/zoom on
//! the renderer's camera), [`tools`] (tools, presets, selection),
//! [`inspector`] (parameters), [`plots`] (live plots, CSV), [`files`]
//! (dialogs, recent files).

pub mod app;
pub mod canvas;
pub mod document;
pub mod files;
pub mod history;
pub mod inspector;
pub mod picture;
pub mod plots;
pub mod tools;
pub mod view;

pub use app::EditorApp;
pub use document::Document;

/// Opens the editor window on `doc` (glow renderer) and blocks until it closes.
pub fn run(doc: Document) -> Result<(), eframe::Error> {
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("cellflow")
            .with_inner_size([1280.0, 800.0])
            .with_drag_and_drop(true),
        renderer: eframe::Renderer::Glow,
        // The flat colours have no banding to dither away, and on a software
        // renderer the dithering shader costs a fifth of the CPU time per
        // frame (docs/gui.md, "Stepping and frame rate").
        dithering: false,
        ..Default::default()
    };
    eframe::run_native(
        "cellflow",
        options,
        Box::new(move |_cc| {
            let mut app = EditorApp::new(doc);
            app.recent = files::Recent::from_config_dir();
            if let Some(p) = app.doc.path.clone() {
                app.recent.add(&p);
            }
            Ok(Box::new(app))
        }),
    )
}
