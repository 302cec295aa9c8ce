//! Loading a scene from the command line: a file or the built-in default, then
//! `--set` overrides and `--t-end`.

use cellflow::scene::{Scene, SceneError, default_scene, load};
use std::path::PathBuf;

/// Why the scene given on the command line cannot be run.
#[derive(Debug, thiserror::Error)]
pub enum SceneArgsError {
    /// The scene file does not load.
    #[error(transparent)]
    Load(Box<SceneError>),
    /// A `--set` argument is not of the form `PATH=VALUE`.
    #[error("--set {assignment}: expected PATH=VALUE, e.g. --set params.mu=0.1")]
    SetSyntax {
        /// The argument as given.
        assignment: String,
    },
    /// A `--set` override names no field or gives it a value it cannot take
    /// (the error is labelled with the argument).
    #[error(transparent)]
    Set(Box<SceneError>),
    /// The scene with every override and `--t-end` applied is not valid.
    #[error("{error}\n  (with {overrides})")]
    Overridden {
        /// What is wrong, in the scene file or the argument that set it.
        error: Box<SceneError>,
        /// The command-line overrides applied, as given.
        overrides: String,
    },
}

/// Loads a scene (or the default) and applies `--set` and `--t-end`.
pub fn prepare(
    path: Option<&PathBuf>,
    set: &[String],
    t_end: Option<f64>,
) -> Result<Scene, SceneArgsError> {
    let mut scene = match path {
        Some(p) => load(p).map_err(|e| SceneArgsError::Load(Box::new(e)))?,
        None => default_scene(),
    };
    for assignment in set {
        let Some((key, value)) = assignment.split_once('=') else {
            return Err(SceneArgsError::SetSyntax {
                assignment: assignment.clone(),
            });
        };
        scene
            .set(key.trim(), value.trim())
            .map_err(|e| SceneArgsError::Set(Box::new(e.in_file(format!("--set {assignment}")))))?;
    }
    if let Some(t) = t_end {
        scene.run.t_end = t;
    }
    let file = path.map_or("<default scene>".to_string(), |p| p.display().to_string());
    scene.validate().map_err(|e| {
        // The value at fault came from an argument if one set it.
        let from_argument = set
            .iter()
            .find(|a| a.split_once('=').is_some_and(|(k, _)| k.trim() == e.path))
            .map(|a| format!("--set {a}"))
            .or_else(|| {
                t_end
                    .filter(|_| e.path == "run.t_end")
                    .map(|t| format!("--t-end {t}"))
            });
        let mut overrides: Vec<String> = set.iter().map(|a| format!("--set {a}")).collect();
        if let Some(t) = t_end {
            overrides.push(format!("--t-end {t}"));
        }
        let error = Box::new(e.in_file(from_argument.unwrap_or(file)));
        if overrides.is_empty() {
            SceneArgsError::Load(error)
        } else {
            SceneArgsError::Overridden {
                error,
                overrides: overrides.join(" "),
            }
        }
    })?;
    Ok(scene)
}
