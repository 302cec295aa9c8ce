//! The sweep spec (a RON file, `docs/sweep-format.md`) and its expansion into
//! jobs: one fully resolved scene per point of `cases x grid`.

use super::error::SweepError;
use super::expect::SweepExpectation;
use crate::scene::{Scene, load};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// One value of a swept or fixed field: a number or a text (both are handed to
/// [`Scene::set`] as text, so every `--set` rule applies).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum SweepValue {
    /// A number (`0.5`, `4`).
    Number(f64),
    /// Anything else, as `--set` would read it (`"true"`, `"None"`).
    Text(String),
}

impl SweepValue {
    /// The text handed to [`Scene::set`]; whole numbers print without a point.
    pub fn as_text(&self) -> String {
        match self {
            SweepValue::Number(v) => format!("{v}"),
            SweepValue::Text(t) => t.clone(),
        }
    }
}

/// One swept field: a dotted path (as for `--set`) and its values.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axis {
    /// Dotted path, e.g. `inner_tension.gamma_b`.
    pub path: String,
    /// The values, in order.
    pub values: Vec<SweepValue>,
}

/// A named set of overrides applied together (values that must change in step,
/// e.g. the wall distance and the stadium that fits it), optionally on its own
/// base scene.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// Name, written in the `case` column.
    pub name: String,
    /// Base scene of this case instead of the spec's, relative to the spec file.
    #[serde(default)]
    pub base: Option<String>,
    /// Overrides of this case.
    #[serde(default)]
    pub set: Vec<(String, SweepValue)>,
}

/// A cheaper variant of the sweep for `--quick` (and `cellflow reproduce --quick`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Quick {
    /// End time replacing the spec's `t_end`.
    pub t_end: Option<f64>,
    /// Axes replacing the spec's axes of the same path.
    pub grid: Vec<Axis>,
    /// Names of the cases to keep (all when `None`).
    pub cases: Option<Vec<String>>,
    /// Extra overrides applied last.
    pub set: Vec<(String, SweepValue)>,
}

/// A sweep: a base scene, fixed overrides, cases and a grid (cartesian product
/// of the axes), run to `t_end`, and claims about the resulting table.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SweepSpec {
    /// Short name (reports and default output directory).
    pub name: String,
    /// Free text: what the sweep shows.
    pub description: String,
    /// Base scene, relative to the spec file.
    pub base: String,
    /// End time of every run (overrides `run.t_end`).
    pub t_end: Option<f64>,
    /// Overrides applied to every run before the case and the grid.
    pub set: Vec<(String, SweepValue)>,
    /// Cases (one unnamed case when empty).
    pub cases: Vec<Case>,
    /// Axes of the grid; the last varies fastest.
    pub grid: Vec<Axis>,
    /// The `--quick` variant.
    pub quick: Option<Quick>,
    /// Claims about the table that `cellflow check SPEC` verifies.
    pub expectations: Vec<SweepExpectation>,
    /// Directory the relative paths are resolved against (the spec file's).
    #[serde(skip)]
    pub origin: PathBuf,
}

/// One run of a sweep: its number, its swept values and the resolved scene.
#[derive(Clone, Debug)]
pub struct Job {
    /// Position in the full expansion (stable across shards and resumes).
    pub index: usize,
    /// Case name (empty without cases).
    pub case: String,
    /// The swept values as (path, text): the case's overrides, then the grid's.
    pub values: Vec<(String, String)>,
    /// The scene to run.
    pub scene: Scene,
}

impl Job {
    /// Directory name of this run inside the sweep's `runs/`.
    pub fn dir_name(&self) -> String {
        format!("{:05}", self.index)
    }
}

impl SweepSpec {
    /// Reads a spec file; relative paths in it are resolved against its directory.
    pub fn load(path: &Path) -> Result<Self, SweepError> {
        let src = std::fs::read_to_string(path).map_err(|source| SweepError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        let mut spec = Self::parse(&src).map_err(|source| SweepError::Parse {
            path: path.to_path_buf(),
            source: Box::new(source),
        })?;
        spec.origin = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Ok(spec)
    }

    /// Reads the spec file at `path` as a sweep runs it: its `quick` variant
    /// folded in when `quick` is set, and named after the file
    /// (`NAME.sweep.ron` -> `NAME`) when it names itself nothing.
    pub fn load_to_run(path: &Path, quick: bool) -> Result<Self, SweepError> {
        let spec = Self::load(path)?;
        let mut spec = if quick { spec.quick_variant() } else { spec };
        if spec.name.is_empty() {
            spec.name = path
                .file_name()
                .and_then(|n| n.to_str())
                .map(|n| {
                    n.trim_end_matches(".ron")
                        .trim_end_matches(".sweep")
                        .to_string()
                })
                .unwrap_or_else(|| "sweep".into());
        }
        Ok(spec)
    }

    /// Parses spec text (relative paths then resolve against the working directory).
    pub fn parse(src: &str) -> Result<Self, ron::error::SpannedError> {
        ron::Options::default()
            .with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
            .from_str(src)
    }

    /// The spec with its `quick` variant folded in (unchanged without one).
    pub fn quick_variant(&self) -> Self {
        let mut spec = self.clone();
        let Some(q) = &self.quick else { return spec };
        if q.t_end.is_some() {
            spec.t_end = q.t_end;
        }
        for axis in &q.grid {
            match spec.grid.iter_mut().find(|a| a.path == axis.path) {
                Some(a) => a.values = axis.values.clone(),
                None => spec.grid.push(axis.clone()),
            }
        }
        if let Some(keep) = &q.cases {
            spec.cases.retain(|c| keep.contains(&c.name));
        }
        spec.set.extend(q.set.iter().cloned());
        spec.quick = None;
        spec
    }

    /// Number of runs of the full expansion.
    pub fn len(&self) -> usize {
        self.cases.len().max(1) * self.grid.iter().map(|a| a.values.len()).product::<usize>()
    }

    /// Whether the expansion is empty (an axis without values).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The swept columns of the result table: every path a case sets, then the
    /// grid's paths (each once, in first-seen order).
    pub fn swept_paths(&self) -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        let paths = self
            .cases
            .iter()
            .flat_map(|c| c.set.iter().map(|(p, _)| p))
            .chain(self.grid.iter().map(|a| &a.path));
        for p in paths {
            if !out.contains(p) {
                out.push(p.clone());
            }
        }
        out
    }

    /// Expands the spec into its jobs, each scene loaded, overridden and
    /// validated, so a bad path fails before anything runs.
    pub fn jobs(&self) -> Result<Vec<Job>, SweepError> {
        if let Some(axis) = self.grid.iter().find(|a| a.values.is_empty()) {
            return Err(SweepError::EmptyAxis {
                sweep: self.name.clone(),
                path: axis.path.clone(),
            });
        }
        let unnamed = [Case {
            name: String::new(),
            base: None,
            set: vec![],
        }];
        let cases: &[Case] = if self.cases.is_empty() {
            &unnamed
        } else {
            &self.cases
        };
        let mut bases: HashMap<PathBuf, Scene> = HashMap::new();
        let mut jobs = Vec::with_capacity(self.len());
        for case in cases {
            let base = self.origin.join(case.base.as_deref().unwrap_or(&self.base));
            if !bases.contains_key(&base) {
                let scene = load(&base).map_err(|source| SweepError::Scene {
                    context: format!("base scene of case `{}`", case.name),
                    source: Box::new(source),
                })?;
                bases.insert(base.clone(), scene);
            }
            for point in grid_points(&self.grid) {
                let mut scene = bases[&base].clone();
                let mut values = Vec::new();
                let context = |what: &str| format!("run {} ({what})", jobs.len());
                for (path, v) in &self.set {
                    apply(&mut scene, path, &v.as_text(), &context("set"))?;
                }
                for (path, v) in &case.set {
                    let text = v.as_text();
                    apply(&mut scene, path, &text, &context(&case.name))?;
                    values.push((path.clone(), text));
                }
                for (axis, k) in self.grid.iter().zip(&point) {
                    let text = axis.values[*k].as_text();
                    apply(&mut scene, &axis.path, &text, &context("grid"))?;
                    values.push((axis.path.clone(), text));
                }
                if let Some(t) = self.t_end {
                    scene.run.t_end = t;
                }
                scene.validate().map_err(|source| SweepError::Scene {
                    context: context("after the overrides"),
                    source: Box::new(source),
                })?;
                jobs.push(Job {
                    index: jobs.len(),
                    case: case.name.clone(),
                    values,
                    scene,
                });
            }
        }
        Ok(jobs)
    }
}

fn apply(scene: &mut Scene, path: &str, value: &str, context: &str) -> Result<(), SweepError> {
    scene.set(path, value).map_err(|source| SweepError::Scene {
        context: context.to_string(),
        source: Box::new(source),
    })
}

/// Every index tuple of the grid, the last axis fastest.
fn grid_points(grid: &[Axis]) -> Vec<Vec<usize>> {
    let mut points = vec![vec![]];
    for axis in grid {
        points = points
            .into_iter()
            .flat_map(|p| {
                (0..axis.values.len()).map(move |k| {
                    let mut q = p.clone();
                    q.push(k);
                    q
                })
            })
            .collect();
    }
    points
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_read_as_numbers_or_text() {
        let spec =
            SweepSpec::parse(r#"(base: "x.ron", grid: [(path: "a", values: [0.5, 4, "true"])])"#)
                .unwrap();
        let texts: Vec<String> = spec.grid[0].values.iter().map(|v| v.as_text()).collect();
        assert_eq!(texts, ["0.5", "4", "true"]);
    }

    #[test]
    fn grid_is_the_cartesian_product() {
        let axis = |n: usize| Axis {
            path: String::new(),
            values: vec![SweepValue::Number(0.0); n],
        };
        let points = grid_points(&[axis(2), axis(3)]);
        assert_eq!(points.len(), 6);
        assert_eq!(points[1], vec![0, 1]);
    }
}
