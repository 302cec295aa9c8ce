//! Undo/redo as whole-scene snapshots: every edit pushes the state it replaced,
//! tagged with the revision it had, so that the document knows when undo or
//! redo lands back on the saved state.

use crate::scene::Scene;

/// Most snapshots kept for undo.
const LIMIT: usize = 200;

/// A state of the document and its revision number (unique per edit).
#[derive(Clone, Debug)]
pub struct Snapshot {
    /// The scene.
    pub scene: Scene,
    /// The revision it had.
    pub revision: u64,
}

/// Undo and redo stacks of scene snapshots.
#[derive(Clone, Debug, Default)]
pub struct History {
    undo: Vec<Snapshot>,
    redo: Vec<Snapshot>,
}

impl History {
    /// Records the state an edit is about to replace; clears the redo stack.
    pub fn push(&mut self, before: Snapshot) {
        self.undo.push(before);
        if self.undo.len() > LIMIT {
            self.undo.remove(0);
        }
        self.redo.clear();
    }

    /// Takes the state to go back to, remembering `current` for redo.
    pub fn undo(&mut self, current: Snapshot) -> Option<Snapshot> {
        let prev = self.undo.pop()?;
        self.redo.push(current);
        Some(prev)
    }

    /// Takes the state to go forward to, remembering `current` for undo.
    pub fn redo(&mut self, current: Snapshot) -> Option<Snapshot> {
        let next = self.redo.pop()?;
        self.undo.push(current);
        Some(next)
    }

    /// Whether there is something to undo.
    pub fn can_undo(&self) -> bool {
        !self.undo.is_empty()
    }

    /// Whether there is something to redo.
    pub fn can_redo(&self) -> bool {
        !self.redo.is_empty()
    }
}
