//! The versioned RON scene format: data types, generators of initial geometry,
//! validation with located errors, `--set` overrides, saving and loading.
//!
//! Data flows `RON text --parse--> Scene --build--> BuiltScene` (nodes, CCW rings,
//! resolved per-cell parameters); the format is documented in
//! `docs/scene-format.md`.
//!
//! Submodules, one job each: [`mod@format`] (the types), [`locate`] (dotted path <->
//! line:col in the source), [`error`], [`validate`] (scalar checks), [`geometry`]
//! (generators), [`build`] (rings, overrides), [`set`] (`--set`), [`overrides`]
//! (a scene file with `--set` and `--t-end` applied), [`io`] (parse/load/save),
//! [`defaults`].

pub mod accuracy;
pub mod build;
pub mod defaults;
pub mod error;
pub mod format;
pub mod geometry;
pub mod io;
pub mod locate;
pub mod overrides;
pub mod set;
pub mod validate;
pub mod voronoi;

pub use build::{BuiltScene, NodeSpec};
pub use defaults::default_scene;
pub use error::SceneError;
pub use format::{
    BoundaryTension, CellKind, CellOverride, Expectation, ExplicitCell, FORMAT_VERSION, Geometry,
    Integrator, Layout, Method, Point, Reference, Remesh, Resume, RunSettings, Scene,
    default_tension,
};
pub use geometry::{Generated, generate, ring_area};
pub use io::{load, parse, parse_unvalidated, save_atomic};
