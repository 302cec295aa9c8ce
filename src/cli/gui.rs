//! `cellflow gui [SCENE]` (and `cellflow` with no arguments): the editor, or, in a
//! build without the `gui` feature, a message saying how to get it.

use std::path::PathBuf;
use std::process::ExitCode;

/// Whether a window can be opened: on Linux and the BSDs that needs an X11 or
/// Wayland display.
#[cfg(feature = "gui")]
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
#[cfg(feature = "gui")]
pub fn gui(scene: Option<PathBuf>) -> ExitCode {
    if !has_display() {
        eprintln!(
            "cellflow: no display (neither DISPLAY nor WAYLAND_DISPLAY is set), so the editor cannot open.\n  \
             help: run a scene headless instead: `cellflow run [SCENE]` (or `cargo run --release -- run`)"
        );
        return ExitCode::from(2);
    }
    // A scene that does not open still opens the editor: on the default
    // scene, with the located error shown (and printed, for the terminal).
    let (doc, error) = match cellflow::gui::starting_document(scene.as_deref()) {
        Ok(started) => started,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::from(2);
        }
    };
    if let Some(e) = &error {
        eprintln!("{e}");
    }
    match cellflow::gui::run(doc, error) {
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

/// Says that this build has no editor (it was built without the `gui` feature), how
/// to get one, and how to run `scene` headless instead; exit code 2.
#[cfg(not(feature = "gui"))]
pub fn gui(scene: Option<PathBuf>) -> ExitCode {
    let run = match &scene {
        Some(path) => format!("cellflow run {}", path.display()),
        None => "cellflow run [SCENE]".to_string(),
    };
    eprintln!(
        "cellflow: this build has no editor (it was built without the `gui` feature).\n  \
         help: build with the default features (they include `gui`) to get it, e.g. `cargo build --release`\n  \
         help: run a scene headless instead: `{run}` (see `cellflow --help`)"
    );
    ExitCode::from(2)
}
