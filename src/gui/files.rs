//! File handling of the editor: the file dialogs (rfd, behind [`Dialogs`]),
//! the in-app path prompt they fall back to when no native dialog exists, the
//! recent-files list, and the actions that must first ask about unsaved
//! changes.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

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

/// What a file dialog answered.
#[derive(Clone, Debug, PartialEq)]
pub enum Answer {
    /// The user picked this path.
    Picked(PathBuf),
    /// The user closed the dialog.
    Cancelled,
    /// No dialog could be shown, for this reason; the editor asks in-app.
    Unavailable(String),
}

/// Where the editor asks for file paths: the native dialogs ([`NativeDialogs`])
/// in the application, a fake in headless tests, so that Open, Save As and the
/// exports run the same code either way.
pub trait Dialogs {
    /// A scene file to open.
    fn pick_open(&mut self) -> Answer;

    /// Where to save a `what` file with extension `ext`, suggesting the file
    /// name `name`.
    fn pick_save(&mut self, name: &str, ext: &str, what: &str) -> Answer;
}

/// A dialog that answers sooner than this without a path was not shown: no
/// one cancels a file dialog that fast.
const NO_DIALOG_WITHIN: Duration = Duration::from_millis(300);

/// The platform's file dialogs (rfd). On Linux rfd asks the desktop portal
/// and then zenity; with neither it returns at once without a path, which
/// would look like a cancel. That case is told apart by the time it took
/// (under `NO_DIALOG_WITHIN`, with no zenity on the PATH) and reported as
/// [`Answer::Unavailable`]; later requests then go straight to the in-app
/// prompt.
#[derive(Clone, Debug, Default)]
pub struct NativeDialogs {
    unavailable: Option<String>,
}

impl NativeDialogs {
    /// Runs `dialog`, telling an absent dialog from a cancel.
    fn ask(&mut self, dialog: impl FnOnce() -> Option<PathBuf>) -> Answer {
        if let Some(why) = &self.unavailable {
            return Answer::Unavailable(why.clone());
        }
        let start = Instant::now();
        match dialog() {
            Some(p) => Answer::Picked(p),
            None if start.elapsed() < NO_DIALOG_WITHIN && !on_path("zenity") => {
                let why = "no file dialog could be shown: no desktop portal \
                           (xdg-desktop-portal) answered and zenity is not installed"
                    .to_string();
                self.unavailable = Some(why.clone());
                Answer::Unavailable(why)
            }
            None => Answer::Cancelled,
        }
    }
}

impl Dialogs for NativeDialogs {
    fn pick_open(&mut self) -> Answer {
        self.ask(|| {
            rfd::FileDialog::new()
                .add_filter("cellflow scene", &["ron"])
                .pick_file()
        })
    }

    fn pick_save(&mut self, name: &str, ext: &str, what: &str) -> Answer {
        self.ask(|| {
            rfd::FileDialog::new()
                .add_filter(what, &[ext])
                .set_file_name(name)
                .save_file()
        })
    }
}

/// Whether an executable named `program` is on the PATH.
fn on_path(program: &str) -> bool {
    std::env::var_os("PATH")
        .is_some_and(|paths| std::env::split_paths(&paths).any(|dir| dir.join(program).is_file()))
}

/// What a path asked for in-app is for.
#[derive(Clone, Debug, PartialEq)]
pub enum PathPurpose {
    /// Open a scene.
    Open,
    /// Save the scene, then go on with the action that asked (if any).
    SaveScene(Option<Pending>),
    /// Export the canvas as PNG.
    ExportPng,
    /// Export the plotted series as CSV.
    ExportCsv,
}

impl PathPurpose {
    /// The prompt's title.
    pub fn title(&self) -> &'static str {
        match self {
            PathPurpose::Open => "Open scene",
            PathPurpose::SaveScene(_) => "Save scene as",
            PathPurpose::ExportPng => "Export canvas as PNG",
            PathPurpose::ExportCsv => "Export plotted series as CSV",
        }
    }
}

/// The in-app path prompt, shown when no native file dialog is available:
/// a path field (relative paths are taken from the working directory) and
/// the recent files to pick from.
#[derive(Clone, Debug, PartialEq)]
pub struct PathPrompt {
    /// What the path is for.
    pub purpose: PathPurpose,
    /// The path typed so far.
    pub text: String,
    /// Why the native dialog was not used.
    pub why: String,
}

impl PathPrompt {
    /// A prompt for `purpose`, suggesting `name` in the working directory.
    pub fn new(purpose: PathPurpose, name: &str, why: String) -> Self {
        let dir = std::env::current_dir().unwrap_or_default();
        let text = if name.is_empty() {
            format!("{}{}", dir.display(), std::path::MAIN_SEPARATOR)
        } else {
            dir.join(name).display().to_string()
        };
        Self { purpose, text, why }
    }

    /// What is wrong with the typed path, if anything: empty, a directory,
    /// or (to open) a file that does not exist.
    pub fn problem(&self) -> Option<String> {
        let p = Path::new(self.text.trim());
        if self.text.trim().is_empty() {
            return Some("type a path".into());
        }
        if p.is_dir() {
            return Some(format!("{} is a directory: add a file name", p.display()));
        }
        match self.purpose {
            PathPurpose::Open if !p.is_file() => Some(format!("{} does not exist", p.display())),
            _ => None,
        }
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
