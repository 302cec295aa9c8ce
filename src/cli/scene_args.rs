//! Loading a scene from the command line: a file or the built-in default, then
//! `--set` overrides and `--t-end` (through [`cellflow::scene::overrides`]).

use cellflow::scene::Scene;
use cellflow::scene::overrides::{EndTime, Override, PrepareError};
use std::path::PathBuf;

/// Why the scene given on the command line cannot be run.
#[derive(Debug, thiserror::Error)]
pub enum SceneArgsError {
    /// A `--set` argument is not of the form `PATH=VALUE`.
    #[error("--set {assignment}: expected PATH=VALUE, e.g. --set params.mu=0.1")]
    SetSyntax {
        /// The argument as given.
        assignment: String,
    },
    /// The scene does not load, or an override does not apply.
    #[error(transparent)]
    Prepare(#[from] PrepareError),
}

/// Loads a scene (or the default) and applies `--set` and `--t-end`.
pub fn prepare(
    path: Option<&PathBuf>,
    set: &[String],
    t_end: Option<f64>,
) -> Result<Scene, SceneArgsError> {
    let overrides = set
        .iter()
        .map(|assignment| {
            let (path, value) =
                assignment
                    .split_once('=')
                    .ok_or_else(|| SceneArgsError::SetSyntax {
                        assignment: assignment.clone(),
                    })?;
            Ok(Override {
                path: path.trim().to_string(),
                value: value.trim().to_string(),
                label: format!("--set {assignment}"),
            })
        })
        .collect::<Result<Vec<_>, SceneArgsError>>()?;
    let t_end = t_end.map(|t| EndTime {
        t,
        label: format!("--t-end {t}"),
    });
    Ok(cellflow::scene::overrides::prepare(
        path.map(PathBuf::as_path),
        &overrides,
        t_end.as_ref(),
    )?)
}
