//! The edited document: the scene (the last edited state), the simulation
//! running from it, its file, and the undo history. Every edit goes through
//! here and through the simulation's facade: parameter edits are validated on
//! a scene copy (`Scene::set` + `Scene::validate`) and handed to
//! `Simulation::set_parameters`; geometric edits are the simulation's own
//! (`move_nodes`, `add_cell`, `remove_cell`, ...), and the state after them,
//! read back with `Simulation::to_scene`, is also what Save writes. The
//! simulation is shared with its stepping thread ([`Live`]): edits lock it
//! and land between two steps; the UI draws from its latest [`Picture`].

use super::history::{History, Snapshot};
use super::live::{Live, SteppingRate};
use super::picture::Picture;
use crate::model::invariants::TopologyError;
use crate::observe::recorder::Recorder;
use crate::scene::{CellOverride, Scene, SceneError, save_atomic};
use crate::simulation::{EditError, Simulation};
use crate::solver::failure::StepError;
use parking_lot::MutexGuard;
use std::path::{Path, PathBuf};
use std::sync::Arc;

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
    /// The simulation, running from `scene`, and its stepper.
    live: Live,
    /// The file the scene was loaded from or saved to.
    pub path: Option<PathBuf>,
    /// The revision of `scene`: a new number for every edit, the old one
    /// back on undo and redo.
    revision: u64,
    /// The revision last saved to (or loaded from) `path`.
    saved_revision: u64,
    /// The number the next edit gets.
    next_revision: u64,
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
            live: Live::new(sim),
            path,
            revision: 0,
            saved_revision: 0,
            next_revision: 1,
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

    /// The simulation itself, for reading or changing it; while it runs
    /// this waits for the step in progress (see [`Live::lock`]). Hold it only
    /// as long as needed: the stepper waits meanwhile.
    pub fn sim(&self) -> MutexGuard<'_, Simulation> {
        self.live.lock()
    }

    /// The latest picture of the simulation: what the UI draws each frame,
    /// without waiting on a step.
    pub fn picture(&self) -> Arc<Picture> {
        self.live.picture()
    }

    /// Steps in the background at `speed` (simulated time per wall second),
    /// or pauses (`None`); `repaint` is asked for a frame with each new
    /// picture. Fails only if the stepping thread cannot be started.
    pub fn run(&mut self, speed: Option<f64>, repaint: &egui::Context) -> std::io::Result<()> {
        self.live.run(speed, repaint)
    }

    /// Steps once now (the Step button).
    pub fn step(&self) -> Result<(), StepError> {
        self.live.step()
    }

    /// The recorder's samples since the last call, from whichever thread stepped.
    pub fn take_samples(&self) -> Recorder {
        self.live.take_samples()
    }

    /// The step error that paused the background stepping, if any since the
    /// last call.
    pub fn take_failure(&self) -> Option<StepError> {
        self.live.take_failure()
    }

    /// The steps taken in the background since the last call, and their wall time.
    pub fn take_rate(&self) -> SteppingRate {
        self.live.take_rate()
    }

    /// The current state (positions, polarity, time) as a scene.
    pub fn current_state(&self) -> Scene {
        self.sim().to_scene()
    }

    /// Writes the current state to `path` atomically and remembers the path.
    pub fn save(&mut self, path: &Path) -> Result<(), SceneError> {
        let state = self.current_state();
        save_atomic(&state, path)?;
        self.path = Some(path.to_path_buf());
        self.saved_revision = self.revision;
        Ok(())
    }

    /// Whether the scene differs from the one last saved or loaded (undoing
    /// back to the saved state makes it clean again).
    pub fn dirty(&self) -> bool {
        self.revision != self.saved_revision
    }

    /// The revision of the current scene: changes with every edit, undo and
    /// redo (what the autosave compares against).
    pub fn revision(&self) -> u64 {
        self.revision
    }

    /// Marks the current scene as changed since it was saved (a restored
    /// recovery file, which is not the file at `path`).
    pub fn mark_unsaved(&mut self) {
        self.saved_revision = u64::MAX;
    }

    /// The snapshot of the current scene for the undo history.
    fn snapshot(&self) -> Snapshot {
        Snapshot {
            scene: self.scene.clone(),
            revision: self.revision,
        }
    }

    /// Gives the current scene a new revision number (after an edit).
    fn new_revision(&mut self) {
        self.revision = self.next_revision;
        self.next_revision += 1;
    }

    /// Target segment length of drawn cells: half the remeshing split length,
    /// or 0.2 without remeshing.
    pub fn segment_length(&self) -> f64 {
        self.scene.remesh.map_or(0.2, |r| 0.5 * r.l_long)
    }

    fn rebuild_from(&mut self, scene: Scene) -> Result<(), SceneError> {
        let sim = Simulation::from_scene(&scene)?;
        self.scene = scene;
        self.live.replace(sim);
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
        let scene = with_value(self.scene.clone(), path, value)?;
        self.apply_params(scene, path)
    }

    /// Replaces scene values directly (toggles such as walls on/off), validated.
    pub fn edit_scene(
        &mut self,
        label: &str,
        edit: impl FnOnce(&mut Scene),
    ) -> Result<(), SceneError> {
        let mut scene = self.scene.clone();
        edit(&mut scene);
        self.apply_params(scene, label)
    }

    /// Applies the parameters of `scene` (a candidate made from the current
    /// scene with [`with_value`] or [`with_cell_value`]) to the running
    /// simulation; `label` names the edit, so that the changes of one drag
    /// make one undo step. On error nothing changes.
    pub fn apply_params(&mut self, scene: Scene, label: &str) -> Result<(), SceneError> {
        self.sim().set_parameters(&scene)?;
        if self.last_param.as_deref() != Some(label) {
            self.history.push(self.snapshot());
            self.new_revision();
        }
        self.last_param = Some(label.to_string());
        self.scene = scene;
        Ok(())
    }

    /// The explicit stability limit the running state would have with the
    /// parameters of `candidate`, if `candidate` steps explicitly with a fixed
    /// dt above it (`None`: stable, implicit, adaptive, or not estimable).
    /// Costs a copy of the state and a power iteration: milliseconds at tens
    /// of cells.
    pub fn unstable_with(&self, candidate: &Scene) -> Option<f64> {
        let fixed_explicit = candidate.integrator.method == crate::solver::Method::Explicit
            && candidate.integrator.tolerance.is_none();
        if !fixed_explicit {
            return None;
        }
        let mut probe = Simulation::from_scene(&self.current_state()).ok()?;
        probe.set_parameters(candidate).ok()?;
        let limit = probe.explicit_limit().estimate();
        (limit.is_finite() && candidate.integrator.dt > limit).then_some(limit)
    }

    /// Applies a geometric edit of the simulation. On success the state before the edit
    /// goes to the undo history and the state after it becomes the last edited
    /// state; on failure (the edit's refusal, or a state that does not
    /// validate as a scene) the state before is restored.
    pub fn edit(
        &mut self,
        edit: impl FnOnce(&mut Simulation) -> Result<(), EditError>,
    ) -> Result<(), EditRefused> {
        // One lock for the state before, the edit and its check: no step
        // comes between them, nor sees a state that is refused.
        let mut sim = self.live.lock();
        let before = sim.to_scene();
        let edited = edit(&mut sim).map_err(EditRefused::from);
        let after = checked_or_restored(&mut sim, &before, edited);
        drop(sim);
        self.commit(before, after)
    }

    /// Makes `after`, the state after a geometric edit, the last edited state
    /// (the state `before` goes to the undo history); a refusal is passed on.
    fn commit(
        &mut self,
        before: Scene,
        after: Result<Scene, EditRefused>,
    ) -> Result<(), EditRefused> {
        let after = after?;
        self.history.push(Snapshot {
            scene: before,
            revision: self.revision,
        });
        self.new_revision();
        self.last_param = None;
        self.scene = after;
        Ok(())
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
        edit(&mut self.sim())
    }

    /// Ends a drag: commits it like [`Document::edit`], or restores the
    /// state before it if the result is invalid.
    pub fn end_drag(&mut self) -> Result<(), EditRefused> {
        let Some(before) = self.drag_before.take() else {
            return Ok(());
        };
        let after = checked_or_restored(&mut self.live.lock(), &before, Ok(()));
        self.commit(before, after)
    }

    fn restore(&mut self, target: Snapshot) {
        let Snapshot { scene, revision } = target;
        let same_state = scene.geometry == self.scene.geometry
            && scene.run.start_time == self.scene.run.start_time;
        if same_state && self.sim().set_parameters(&scene).is_ok() {
            self.scene = scene;
        } else {
            let _ = self.rebuild_from(scene);
        }
        self.revision = revision;
        self.last_param = None;
    }

    /// Undoes the last edit; false if there is none.
    pub fn undo(&mut self) -> bool {
        let current = self.snapshot();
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
        let current = self.snapshot();
        match self.history.redo(current) {
            Some(s) => {
                self.restore(s);
                true
            }
            None => false,
        }
    }
}

/// The state of `sim` after a geometric edit (`edited`: the edit's own
/// result) when the edit succeeded, the topology holds and the state
/// validates as a scene; otherwise `sim` goes back to `before` and the
/// refusal is returned.
fn checked_or_restored(
    sim: &mut Simulation,
    before: &Scene,
    edited: Result<(), EditRefused>,
) -> Result<Scene, EditRefused> {
    let after = edited.and_then(|()| {
        sim.check_topology()?;
        let after = sim.to_scene();
        after.validate()?;
        Ok(after)
    });
    if after.is_err()
        && let Ok(restored) = Simulation::from_scene(before)
    {
        *sim = restored;
    }
    after
}

/// `scene` with the value at dotted `path` set to `value` (as in scene files
/// and `--set`) and validated.
pub fn with_value(mut scene: Scene, path: &str, value: &str) -> Result<Scene, SceneError> {
    scene.set(path, value)?;
    scene.validate()?;
    Ok(scene)
}

/// `scene` with field `field` (e.g. `mu`, `tension.a`) of cell `id`'s
/// override set to `value` and validated, creating the override (and a copy
/// of the effective tension rule when a tension field is set) first.
pub fn with_cell_value(
    mut scene: Scene,
    id: u32,
    field: &str,
    value: &str,
) -> Result<Scene, SceneError> {
    let index = override_index(&mut scene, id);
    if field.starts_with("tension") && scene.cells[index].tension.is_none() {
        scene.cells[index].tension = Some(scene.tension);
    }
    with_value(scene, &format!("cells[{index}].{field}"), value)
}

/// The index of cell `id`'s override in `scene.cells`, adding an empty one
/// (every value inherited from the scene) if it has none.
pub fn override_index(scene: &mut Scene, id: u32) -> usize {
    match scene.cells.iter().position(|o| o.id == id) {
        Some(i) => i,
        None => {
            scene.cells.push(CellOverride {
                id,
                ..Default::default()
            });
            scene.cells.len() - 1
        }
    }
}
