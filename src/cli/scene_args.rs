//! Loading a scene from the command line: a file or the built-in default, then
//! `--set` overrides and `--t-end`.

use cellflow::scene::{Scene, default_scene, load};
use std::path::PathBuf;

/// Loads a scene (or the default) and applies `--set` and `--t-end`.
pub fn prepare(
    path: Option<&PathBuf>,
    set: &[String],
    t_end: Option<f64>,
) -> Result<Scene, String> {
    let mut scene = match path {
        Some(p) => load(p).map_err(|e| e.to_string())?,
        None => default_scene(),
    };
    for assignment in set {
        let Some((key, value)) = assignment.split_once('=') else {
            return Err(format!(
                "--set {assignment}: expected PATH=VALUE, e.g. --set params.mu=0.1"
            ));
        };
        scene
            .set(key.trim(), value.trim())
            .map_err(|e| format!("--set {assignment}: {e}"))?;
    }
    if let Some(t) = t_end {
        scene.run.t_end = t;
    }
    scene.validate().map_err(|e| format!("after --set: {e}"))?;
    Ok(scene)
}
