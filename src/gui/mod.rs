//! The desktop editor (eframe/egui): draw cells and clusters with the mouse,
//! edit every parameter live, run, watch and plot, save and load scenes.
//!
//! One job per module: [`app`] (layout, run control, files, prompts),
//! [`document`] (the scene, its simulation and every edit), [`history`]
//! (undo/redo snapshots), [`canvas`] (drawing and pointer input), [`picture`]
//! (what the canvas reads from the engine each frame), [`view`] (pan/zoom on
//! the renderer's camera), [`tools`] (tools, presets, selection),
//! [`inspector`] (parameters), [`param_help`] (what each parameter means,
//! its unit and valid range), [`plots`] (live plots, CSV), [`files`]
//! (dialogs, recent files), [`recovery`] (autosave for crash recovery).

pub mod app;
pub mod canvas;
pub mod document;
pub mod files;
pub mod history;
pub mod inspector;
pub mod live;
pub mod param_help;
pub mod picture;
pub mod plots;
pub mod recovery;
pub mod tools;
pub mod view;

pub use app::EditorApp;
pub use document::Document;

/// The document the editor starts on: the scene at `path` (the built-in
/// default scene without one), or, if that file does not open, the default
/// scene and the located error to show, so that a broken file still opens
/// the editor. Fails only if the default scene itself does not build.
pub fn starting_document(
    path: Option<&std::path::Path>,
) -> Result<(Document, Option<String>), crate::scene::SceneError> {
    let default = || Document::new(crate::scene::default_scene(), None);
    match path.map(|p| (p, Document::load(p))) {
        None => Ok((default()?, None)),
        Some((_, Ok(doc))) => Ok((doc, None)),
        Some((p, Err(e))) => {
            let error = format!(
                "cannot open {}:\n{e}\n\nThe editor shows the default scene instead.",
                p.display()
            );
            Ok((default()?, Some(error)))
        }
    }
}

/// Opens the editor window on `doc` (glow renderer) and blocks until it
/// closes. `error` (a scene that failed to open, say) is shown in a modal
/// window at start. Work that editors ended without saving is offered for
/// restoring, and this editor autosaves to the user's data directory.
pub fn run(doc: Document, error: Option<String>) -> Result<(), eframe::Error> {
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("cellflow")
            .with_inner_size([1280.0, 800.0])
            .with_min_inner_size([480.0, 360.0])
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
            app.file_error = error;
            app.recent = files::Recent::from_config_dir();
            if let Some(p) = app.doc.path.clone() {
                app.recent.add(&p);
            }
            let store = recovery::RecoveryStore::in_user_data_dir();
            if let Some(store) = &store {
                app.recovery_offer = store.orphans();
            }
            app.autosaver = recovery::Autosaver::new(store);
            Ok(Box::new(app))
        }),
    )
}
