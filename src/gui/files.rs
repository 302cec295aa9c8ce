//! File handling of the editor: the file dialogs (rfd, behind [`Dialogs`]),
//! the recent-files list, and the actions that must first ask about unsaved
//! changes.

use std::path::{Path, PathBuf};

/// Most recent files remembered.
const RECENT_MAX: usize = 8;

/// An action that replaces or closes the document, so it asks first when there
/// are unsaved changes.
#[derive(Clone, Debug, PartialEq)]
pub enum Pending {
    /// Start from the built-in default scene.
    New,
    /// Open a file (`None`: ask for one).
    Open(Option<PathBuf>),
    /// Close the window.
    Close,
}

/// Where the editor asks for file paths: the native dialogs ([`NativeDialogs`])
/// in the application, a fake in headless tests, so that Open, Save As and the
/// exports run the same code either way.
pub trait Dialogs {
    /// A scene file to open; `None` if cancelled.
    fn pick_open(&mut self) -> Option<PathBuf>;

    /// Where to save a `what` file with extension `ext`, suggesting the file
    /// name `name`; `None` if cancelled.
    fn pick_save(&mut self, name: &str, ext: &str, what: &str) -> Option<PathBuf>;
}

/// The platform's file dialogs (rfd).
#[derive(Clone, Copy, Debug, Default)]
pub struct NativeDialogs;

impl Dialogs for NativeDialogs {
    fn pick_open(&mut self) -> Option<PathBuf> {
        rfd::FileDialog::new()
            .add_filter("cellflow scene", &["ron"])
            .pick_file()
    }

    fn pick_save(&mut self, name: &str, ext: &str, what: &str) -> Option<PathBuf> {
        rfd::FileDialog::new()
            .add_filter(what, &[ext])
            .set_file_name(name)
            .save_file()
    }
}

/// Recently opened or saved files, most recent first, kept in a small text
/// file (one path per line) when a store path is given.
#[derive(Clone, Debug, Default)]
pub struct Recent {
    /// The files.
    pub files: Vec<PathBuf>,
    store: Option<PathBuf>,
}

impl Recent {
    /// The list kept in `$XDG_CONFIG_HOME/cellflow/recent.txt` (or
    /// `~/.config/...`); empty if there is none.
    pub fn from_config_dir() -> Self {
        let base = std::env::var_os("XDG_CONFIG_HOME")
            .map(PathBuf::from)
            .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".config")));
        let store = base.map(|b| b.join("cellflow").join("recent.txt"));
        let files = store
            .as_ref()
            .and_then(|p| std::fs::read_to_string(p).ok())
            .map(|s| {
                s.lines()
                    .filter(|l| !l.is_empty())
                    .map(PathBuf::from)
                    .collect()
            })
            .unwrap_or_default();
        Self { files, store }
    }

    /// Puts `path` first and writes the list (errors writing it are ignored: the
    /// list is a convenience).
    pub fn add(&mut self, path: &Path) {
        let path = path.canonicalize().unwrap_or_else(|_| path.to_path_buf());
        self.files.retain(|p| *p != path);
        self.files.insert(0, path);
        self.files.truncate(RECENT_MAX);
        if let Some(store) = &self.store {
            if let Some(dir) = store.parent() {
                let _ = std::fs::create_dir_all(dir);
            }
            let text: String = self
                .files
                .iter()
                .map(|p| format!("{}\n", p.display()))
                .collect();
            let _ = std::fs::write(store, text);
        }
    }
}
