//! `cellflow gui [SCENE]` (and `cellflow` with no arguments): the editor.

use cellflow::gui::Document;
use cellflow::scene::default_scene;
use std::path::PathBuf;
use std::process::ExitCode;

/// Whether a window can be opened: on Linux and the BSDs that needs an X11 or
/// Wayland display.
fn has_display() -> bool {
    if cfg!(any(
        target_os = "linux",
        target_os = "freebsd",
        target_os = "openbsd"
    )) {
        ["DISPLAY", "WAYLAND_DISPLAY"]
            .iter()
            .any(|v| std::env::var_os(v).is_some_and(|s| !s.is_empty()))
    } else {
        true
    }
}

/// Opens the editor on `scene` (the built-in default scene if `None`).
pub fn gui(scene: Option<PathBuf>) -> ExitCode {
    if !has_display() {
        eprintln!(
            "cellflow: no display (neither DISPLAY nor WAYLAND_DISPLAY is set), so the editor cannot open.\n  \
             help: run a scene headless instead: `cellflow run [SCENE]` (or `cargo run --release -- run`)"
        );
        return ExitCode::from(2);
    }
    let doc = match &scene {
        Some(path) => Document::load(path),
        None => Document::new(default_scene(), None),
    };
    let doc = match doc {
        Ok(d) => d,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::from(2);
        }
    };
    match cellflow::gui::run(doc) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!(
                "cellflow: the editor could not open a window: {e}\n  \
                 help: run a scene headless instead: `cellflow run [SCENE]`"
            );
            ExitCode::from(2)
        }
    }
}
