//! The edited document: the scene (the last edited state), the simulation
//! running from it, its file, and the undo history. Every edit goes through
//! here and through the simulation's facade: parameter edits are validated on
//! a scene copy (`Scene::set` + `Scene::validate`) and handed to
//! `Simulation::set_parameters`; geometric edits are the simulation's own
//! (`move_nodes`, `add_cell`, `remove_cell`, ...), and the state after them,
//! read back with `Simulation::to_scene`, is also what Save writes.

use super::history::History;
use crate::model::invariants::TopologyError;
use crate::scene::{CellOverride, Scene, SceneError, save_atomic};
use crate::simulation::{EditError, Simulation};
use crate::solver::failure::StepError;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Why a geometric edit of the document was refused; the document is left
/// as it was before the edit.
#[derive(Debug, thiserror::Error)]
pub enum EditRefused {
    /// The simulation refused the edit.
    #[error(transparent)]
    Edit(#[from] EditError),
    /// The edited state breaks a topology invariant.
    #[error(transparent)]
    Topology(#[from] TopologyError),
    /// The edited state is not a valid scene (a ring crosses itself, say),
    /// or a preset does not build.
    #[error(transparent)]
    Scene(#[from] SceneError),
}

/// One open scene and its running simulation.
pub struct Document {
    /// The last edited state: what Reset goes back to.
    pub scene: Scene,
    /// The simulation, running from `scene`.
    pub sim: Simulation,
    /// The file the scene was loaded from or saved to.
    pub path: Option<PathBuf>,
    /// Whether there are changes not saved to `path`.
    pub dirty: bool,
    /// Undo/redo snapshots.
    pub history: History,
    /// Path of the last parameter edit, to merge the snapshots of one drag.
    last_param: Option<String>,
    /// The state before a drag started.
    drag_before: Option<Scene>,
}

impl Document {
    /// Opens `scene`; fails (with the scene loader's error) if it does not build.
    pub fn new(scene: Scene, path: Option<PathBuf>) -> Result<Self, SceneError> {
        scene.validate()?;
        let sim = Simulation::from_scene(&scene)?;
        let doc = Self {
            scene,
            sim,
            path,
            dirty: false,
            history: History::default(),
            last_param: None,
            drag_before: None,
        };
        Ok(doc)
    }

    /// Loads the file at `path`; on error nothing changes and the located error
    /// of the scene loader is returned.
    pub fn load(path: &Path) -> Result<Self, SceneError> {
        let scene = crate::scene::load(path)?;
        Self::new(scene, Some(path.to_path_buf())).map_err(|e| {
            if e.file.is_empty() {
                e.in_file(path.display().to_string())
            } else {
                e
            }
        })
    }

    /// The current state (positions, polarity, time) as a scene.
    pub fn current_state(&self) -> Scene {
        self.sim.to_scene()
    }

    /// Writes the current state to `path` atomically and remembers the path.
    pub fn save(&mut self, path: &Path) -> Result<(), SceneError> {
        let state = self.current_state();
        save_atomic(&state, path)?;
        self.path = Some(path.to_path_buf());
        self.dirty = false;
        Ok(())
    }

    /// Target segment length of drawn cells: half the remeshing split length,
    /// or 0.2 without remeshing.
    pub fn segment_length(&self) -> f64 {
        self.scene.remesh.map_or(0.2, |r| 0.5 * r.l_long)
    }

    fn rebuild_from(&mut self, scene: Scene) -> Result<(), SceneError> {
        let sim = Simulation::from_scene(&scene)?;
        self.scene = scene;
        self.sim = sim;
        Ok(())
    }

    /// Goes back to the last edited state.
    pub fn reset(&mut self) {
        let scene = self.scene.clone();
        // The scene built before, so it builds again.
        let _ = self.rebuild_from(scene);
    }

    /// Sets a scene value by dotted path (as in scene files and `--set`),
    /// validated as in scene files, and applies it to the running simulation
    /// from the next step on. On error nothing changes.
    pub fn set_param(&mut self, path: &str, value: &str) -> Result<(), SceneError> {
        let mut scene = self.scene.clone();
        scene.set(path, value)?;
        self.commit_params(scene, path)
    }

    /// Replaces scene values directly (toggles such as walls on/off), validated.
    pub fn edit_scene(
        &mut self,
        label: &str,
        edit: impl FnOnce(&mut Scene),
    ) -> Result<(), SceneError> {
        let mut scene = self.scene.clone();
        edit(&mut scene);
        self.commit_params(scene, label)
    }

    /// Sets field `field` (e.g. `mu`, `tension.a`, `polarity`) of cell `id`'s
    /// override, creating the override (and a copy of the effective tension rule
    /// when a tension field is set) first.
    pub fn set_cell_param(&mut self, id: u32, field: &str, value: &str) -> Result<(), SceneError> {
        let mut scene = self.scene.clone();
        let index = match scene.cells.iter().position(|o| o.id == id) {
            Some(i) => i,
            None => {
                scene.cells.push(CellOverride {
                    id,
                    ..Default::default()
                });
                scene.cells.len() - 1
            }
        };
        if field.starts_with("tension") && scene.cells[index].tension.is_none() {
            scene.cells[index].tension = Some(scene.tension);
        }
        let path = format!("cells[{index}].{field}");
        scene.set(&path, value)?;
        self.commit_params(scene, &path)
    }

    fn commit_params(&mut self, scene: Scene, label: &str) -> Result<(), SceneError> {
        self.sim.set_parameters(&scene)?;
        if self.last_param.as_deref() != Some(label) {
            self.history.push(self.scene.clone());
        }
        self.last_param = Some(label.to_string());
        self.scene = scene;
        self.dirty = true;
        Ok(())
    }

    /// Applies a geometric edit of the simulation. On success the state before the edit
    /// goes to the undo history and the state after it becomes the last edited
    /// state; on failure (the edit's refusal, or a state that does not
    /// validate as a scene) the state before is restored.
    pub fn edit(
        &mut self,
        edit: impl FnOnce(&mut Simulation) -> Result<(), EditError>,
    ) -> Result<(), EditRefused> {
        let before = self.current_state();
        let edited = edit(&mut self.sim).map_err(EditRefused::from);
        self.commit_checked(before, edited)
    }

    /// Commits the simulation's state after a geometric edit when `edited` is Ok,
    /// the topology is valid and the state validates as a scene (the state
    /// `before` goes to the undo history); otherwise restores `before`.
    fn commit_checked(
        &mut self,
        before: Scene,
        edited: Result<(), EditRefused>,
    ) -> Result<(), EditRefused> {
        let result = edited.and_then(|()| {
            self.sim.check_topology()?;
            let after = self.current_state();
            after.validate()?;
            Ok(after)
        });
        match result {
            Ok(after) => {
                self.history.push(before);
                self.last_param = None;
                self.scene = after;
                self.dirty = true;
                Ok(())
            }
            Err(e) => {
                let _ = self.rebuild_from(before);
                Err(e)
            }
        }
    }

    /// Starts a drag: remembers the state to go back to.
    pub fn begin_drag(&mut self) {
        self.drag_before = Some(self.current_state());
    }

    /// Whether a drag is in progress.
    pub fn dragging(&self) -> bool {
        self.drag_before.is_some()
    }

    /// Applies one drag movement to the simulation (no history entry yet);
    /// a refused movement is shown and the drag goes on.
    pub fn drag(
        &mut self,
        edit: impl FnOnce(&mut Simulation) -> Result<(), EditError>,
    ) -> Result<(), EditError> {
        edit(&mut self.sim)
    }

    /// Ends a drag: commits it like [`Document::edit`], or restores the
    /// state before it if the result is invalid.
    pub fn end_drag(&mut self) -> Result<(), EditRefused> {
        let Some(before) = self.drag_before.take() else {
            return Ok(());
        };
        self.commit_checked(before, Ok(()))
    }

    fn restore(&mut self, target: Scene) {
        let same_state = target.geometry == self.scene.geometry
            && target.run.start_time == self.scene.run.start_time;
        if same_state && self.sim.set_parameters(&target).is_ok() {
            self.scene = target;
        } else {
            let _ = self.rebuild_from(target);
        }
        self.last_param = None;
        self.dirty = true;
    }

    /// Undoes the last edit; false if there is none.
    pub fn undo(&mut self) -> bool {
        let current = self.scene.clone();
        match self.history.undo(current) {
            Some(s) => {
                self.restore(s);
                true
            }
            None => false,
        }
    }

    /// Redoes the last undone edit; false if there is none.
    pub fn redo(&mut self) -> bool {
        let current = self.scene.clone();
        match self.history.redo(current) {
            Some(s) => {
                self.restore(s);
                true
            }
            None => false,
        }
    }

    /// Steps until `sim_time` more simulated time has passed or `budget` wall
    /// time is used up, whichever comes first; returns the steps taken. On a
    /// step error the state stays at the last good step.
    pub fn advance(&mut self, sim_time: f64, budget: Duration) -> Result<usize, StepError> {
        let start = Instant::now();
        let target = self.sim.time() + sim_time;
        let mut steps = 0;
        while self.sim.time() < target - 0.5 * self.sim.dt() && start.elapsed() < budget {
            self.sim.step()?;
            steps += 1;
        }
        Ok(steps)
    }
}
