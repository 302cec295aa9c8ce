//! The one error type of the scene module: what is wrong, where, and what to write
//! instead.

use std::fmt;

use super::locate::SourceMap;

/// A problem with a scene, located in its source text when one is known.
///
/// Displays as
/// `FILE:LINE:COL: error at `dotted.path`: WHAT IS WRONG` followed by
/// `\n  help: WHAT TO WRITE INSTEAD` when there is a hint. Parts that are unknown
/// (no position, no path) are left out.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SceneError {
    /// File name or label of the source (`<memory>`, `--set`, ...).
    pub file: String,
    /// 1-based line, 0 if unknown.
    pub line: usize,
    /// 1-based column (in characters), 0 if unknown.
    pub col: usize,
    /// Dotted path of the offending field, e.g. `geometry.cells[2].nodes`; empty if
    /// unknown.
    pub path: String,
    /// What is wrong.
    pub message: String,
    /// What to write instead, if there is a useful hint.
    pub help: Option<String>,
}

impl SceneError {
    /// An error about the field at `path` (not yet located in any source).
    pub fn at(path: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            file: String::new(),
            line: 0,
            col: 0,
            path: path.into(),
            message: message.into(),
            help: None,
        }
    }

    /// Adds a hint on what to write instead.
    pub fn help(mut self, help: impl Into<String>) -> Self {
        self.help = Some(help.into());
        self
    }

    /// Sets the file label.
    pub fn in_file(mut self, file: impl Into<String>) -> Self {
        self.file = file.into();
        self
    }

    /// Locates the error's path in the RON source `src` (falling back to the
    /// nearest enclosing item that is written there) and labels it with `file`.
    pub fn located_in(mut self, src: &str, file: &str) -> Self {
        self.file = file.to_string();
        if self.line == 0 {
            let map = SourceMap::parse(src);
            if let Some(pos) = map.locate(&self.path) {
                self.line = pos.line;
                self.col = pos.col;
            }
        }
        self
    }
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let file = if self.file.is_empty() {
            "<scene>"
        } else {
            &self.file
        };
        if self.line > 0 {
            write!(f, "{file}:{}:{}: error", self.line, self.col)?;
        } else {
            write!(f, "{file}: error")?;
        }
        if !self.path.is_empty() {
            write!(f, " at `{}`", self.path)?;
        }
        write!(f, ": {}", self.message)?;
        if let Some(help) = &self.help {
            write!(f, "\n  help: {help}")?;
        }
        Ok(())
    }
}

impl std::error::Error for SceneError {}
