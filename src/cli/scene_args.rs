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
    /// A `--set` override names no field or gives it a value it cannot take.
    #[error("--set {assignment}: {source}")]
    Set {
        /// The argument as given.
        assignment: String,
        /// What the scene said.
        source: Box<SceneError>,
    },
    /// The scene with every override and `--t-end` applied is not valid.
    #[error("after --set: {0}")]
    Overridden(Box<SceneError>),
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
            .map_err(|source| SceneArgsError::Set {
                assignment: assignment.clone(),
                source: Box::new(source),
            })?;
    }
    if let Some(t) = t_end {
        scene.run.t_end = t;
    }
    scene
        .validate()
        .map_err(|e| SceneArgsError::Overridden(Box::new(e)))?;
    Ok(scene)
}
