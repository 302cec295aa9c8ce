//! A scene to run: a scene file (or the built-in default) with overrides of
//! its values by dotted path and of its end time, validated together. Every
//! error names the file or the override the wrong value came from, so the
//! command line's `--set` and `--t-end` and the Python bindings' `set=` and
//! `t_end=` report alike.

use super::{Scene, SceneError, default_scene, load};
use std::path::Path;

/// One override: the value `value` (as text, as a scene file writes it) for
/// the field at dotted `path`, and how the user wrote it (`--set
/// params.mu=0.1`, `set={'params.mu': 0.1}`), for error messages.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Override {
    /// Dotted path of the field, e.g. `params.mu`.
    pub path: String,
    /// The value as text.
    pub value: String,
    /// How the user wrote the override.
    pub label: String,
}

/// An end time that replaces the scene's `run.t_end`, and how the user
/// wrote it (`--t-end 5`, `t_end=5.0`).
#[derive(Clone, Debug, PartialEq)]
pub struct EndTime {
    /// The end time.
    pub t: f64,
    /// How the user wrote it.
    pub label: String,
}

/// Why a scene with overrides cannot be run.
#[derive(Debug, thiserror::Error)]
pub enum PrepareError {
    /// The scene file does not load.
    #[error(transparent)]
    Load(Box<SceneError>),
    /// An override names no field or gives it a value it cannot take (the
    /// error's file is the override's label).
    #[error(transparent)]
    Set(Box<SceneError>),
    /// The scene with every override applied is not valid.
    #[error("{error}\n  (with {overrides})")]
    Overridden {
        /// What is wrong, in the scene file or the override that set it.
        error: Box<SceneError>,
        /// The overrides applied, as the user wrote them.
        overrides: String,
    },
}

impl PrepareError {
    /// The located scene error inside.
    pub fn scene_error(&self) -> &SceneError {
        match self {
            Self::Load(e) | Self::Set(e) | Self::Overridden { error: e, .. } => e,
        }
    }
}

/// Loads the scene at `path` (the built-in default scene for `None`), applies
/// `overrides` in order and then `t_end`, and validates the result.
pub fn prepare(
    path: Option<&Path>,
    overrides: &[Override],
    t_end: Option<&EndTime>,
) -> Result<Scene, PrepareError> {
    let mut scene = match path {
        Some(p) => load(p).map_err(|e| PrepareError::Load(Box::new(e)))?,
        None => default_scene(),
    };
    for o in overrides {
        scene
            .set(&o.path, &o.value)
            .map_err(|e| PrepareError::Set(Box::new(e.in_file(o.label.clone()))))?;
    }
    if let Some(end) = t_end {
        scene.run.t_end = end.t;
    }
    let file = path.map_or("<default scene>".to_string(), |p| p.display().to_string());
    scene.validate().map_err(|e| {
        // The value at fault came from an override if one set it.
        let from_override = overrides
            .iter()
            .rev()
            .find(|o| o.path == e.path)
            .map(|o| o.label.clone())
            .or_else(|| {
                t_end
                    .filter(|_| e.path == "run.t_end")
                    .map(|end| end.label.clone())
            });
        let mut labels: Vec<&str> = overrides.iter().map(|o| o.label.as_str()).collect();
        if let Some(end) = t_end {
            labels.push(&end.label);
        }
        let error = Box::new(e.in_file(from_override.unwrap_or(file)));
        if labels.is_empty() {
            PrepareError::Load(error)
        } else {
            PrepareError::Overridden {
                error,
                overrides: labels.join(" "),
            }
        }
    })?;
    Ok(scene)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn set(path: &str, value: &str) -> Override {
        Override {
            path: path.into(),
            value: value.into(),
            label: format!("set {path}={value}"),
        }
    }

    #[test]
    fn overrides_apply_in_order_then_the_end_time() {
        let end = EndTime {
            t: 2.5,
            label: "t_end 2.5".into(),
        };
        let scene = prepare(
            None,
            &[set("params.mu", "0.2"), set("params.mu", "0.3")],
            Some(&end),
        )
        .unwrap();
        assert_eq!(scene.params.mu, 0.3);
        assert_eq!(scene.run.t_end, 2.5);
    }

    #[test]
    fn a_wrong_override_is_labelled_with_how_it_was_written() {
        let err = prepare(None, &[set("params.nope", "1")], None).unwrap_err();
        assert!(matches!(err, PrepareError::Set(_)), "{err}");
        assert_eq!(err.scene_error().file, "set params.nope=1");
        let end = EndTime {
            t: -1.0,
            label: "t_end -1".into(),
        };
        let err = prepare(None, &[set("params.mu", "0.2")], Some(&end)).unwrap_err();
        assert_eq!(err.scene_error().file, "t_end -1");
        assert_eq!(err.scene_error().path, "run.t_end");
        assert!(
            err.to_string()
                .contains("(with set params.mu=0.2 t_end -1)"),
            "{err}"
        );
    }
}
