//! The editor under egui_kittest, shared by the editor's widget tests: a
//! harness of a given window size, the default scene with a fixed view, and
//! the File menu.
#![allow(dead_code)]

use cellflow::gui::view::View;
use cellflow::gui::{Document, EditorApp};
use cellflow::scene::default_scene;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use glam::DVec2;

/// `app` in a headless window of `size`.
pub fn harness_sized(app: EditorApp, size: egui::Vec2) -> Harness<'static, EditorApp> {
    Harness::builder()
        .with_size(size)
        .build_ui_state(|ui, app: &mut EditorApp| app.show(ui), app)
}

/// The editor on the default scene (the 4-cell cluster, explicit dt 1e-4)
/// in a window of `size`, its view fixed (centre (4, 0), half width 6) so
/// that model points land on known pixels; one frame drawn.
pub fn editor_sized(size: egui::Vec2) -> Harness<'static, EditorApp> {
    let mut app = EditorApp::new(Document::new(default_scene(), None).unwrap());
    app.fit = false;
    app.view = View {
        centre: DVec2::new(4.0, 0.0),
        half_width: 6.0,
    };
    let mut h = harness_sized(app, size);
    h.step();
    h
}

/// Clicks `item` in the File menu. Items with a shortcut carry it in their
/// label ("Save As... Ctrl+Shift+S"), so the label is matched by its start.
pub fn file_menu(h: &mut Harness<EditorApp>, item: &str) {
    h.get_by_label("File").click();
    h.run_steps(2);
    h.get_by_label_contains(item).click();
    h.run_steps(2);
}

/// Draws frames until `done` holds of the editor. The editor steps on a
/// thread of its own in wall time, so what a run reaches depends on time, not
/// on frames; fails after 60 s naming `what` was awaited.
pub fn frames_until(h: &mut Harness<EditorApp>, what: &str, done: impl Fn(&mut EditorApp) -> bool) {
    let start = std::time::Instant::now();
    while !done(h.state_mut()) {
        assert!(start.elapsed().as_secs() < 60, "no {what} after 60 s");
        h.step();
    }
}
