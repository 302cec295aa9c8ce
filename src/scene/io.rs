//! Reading and writing scene files: RON parsing with located errors, pretty
//! printing, atomic saving.

use std::path::Path;

use serde::Deserialize;

use super::error::SceneError;
use super::format::{FORMAT_VERSION, Scene};
use super::locate::{Pos, SourceMap, skip_blank};

/// Reads just the version, ignoring everything else, so that a file of another
/// version is reported as such rather than by its first unknown field.
#[derive(Deserialize)]
struct VersionProbe {
    #[serde(default)]
    version: u32,
}

/// Parses and validates a scene from RON text. `file_label` names the source in
/// error messages (a path, or e.g. `<memory>`).
pub fn parse(src: &str, file_label: &str) -> Result<Scene, SceneError> {
    let src = without_byte_order_mark(src);
    let scene = parse_unvalidated(src, file_label)?;
    scene
        .validate()
        .map_err(|e| e.located_in(src, file_label))?;
    Ok(scene)
}

/// Parses a scene from RON text without checking its values (syntax, types and
/// field names are still checked). Useful to load a scene in order to fix it.
pub fn parse_unvalidated(src: &str, file_label: &str) -> Result<Scene, SceneError> {
    let src = without_byte_order_mark(src);
    let options = ron_options();
    if let Ok(probe) = options.from_str::<VersionProbe>(src)
        && probe.version != FORMAT_VERSION
        && probe.version != 0
    {
        return Err(SceneError::at(
            "version",
            format!(
                "scene format version {} is not supported; this build reads version {FORMAT_VERSION}",
                probe.version
            ),
        )
        .help(format!(
            "write `version: {FORMAT_VERSION},` and check the fields against docs/scene-format.md"
        ))
        .located_in(src, file_label));
    }
    options
        .from_str::<Scene>(src)
        .map_err(|e| ron_error(&e, src, file_label))
}

/// `src` without a leading UTF-8 byte-order mark, which some editors (on
/// Windows) write at the start of a file: it is invisible, so an error at it
/// would be one the user cannot see.
fn without_byte_order_mark(src: &str) -> &str {
    src.strip_prefix('\u{FEFF}').unwrap_or(src)
}

/// Reading options: `implicit_some` is on, so an optional value may be written
/// bare (`polarity: 0.3`) or wrapped (`polarity: Some(0.3)`).
fn ron_options() -> ron::Options {
    ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
}

/// Reads, parses and validates the scene file at `path`.
pub fn load(path: &Path) -> Result<Scene, SceneError> {
    let label = path.display().to_string();
    let src = std::fs::read_to_string(path).map_err(|e| {
        SceneError::at("", format!("cannot read the scene file: {e}"))
            .in_file(label.clone())
            .help("check the path; scene files live in `scenes/`")
    })?;
    parse(&src, &label)
}

impl Scene {
    /// Pretty RON text of the scene; [`parse`] reads it back to an equal scene.
    pub fn to_ron(&self) -> String {
        let config = ron::ser::PrettyConfig::new()
            .struct_names(false)
            .indentor("    ".to_string());
        // Serialising plain data with string keys cannot fail.
        ron::ser::to_string_pretty(self, config).unwrap_or_default() + "\n"
    }
}

/// Writes `scene` to `path` atomically: a temporary file in the same directory,
/// flushed, then renamed over `path`.
pub fn save_atomic(scene: &Scene, path: &Path) -> Result<(), SceneError> {
    crate::atomic_file::write_atomic(path, scene.to_ron().as_bytes()).map_err(|e| {
        SceneError::at("", format!("cannot write the scene: {e}"))
            .in_file(path.display().to_string())
    })
}

/// Splits serde's "..., expected one of `a`, `b`" into the list of names.
fn backticked(s: &str) -> Vec<String> {
    s.split('`')
        .enumerate()
        .filter(|(i, _)| i % 2 == 1)
        .map(|(_, t)| t.to_string())
        .collect()
}

/// The character at 1-based `pos` of `src`.
fn char_at(src: &str, pos: Pos) -> Option<char> {
    src.lines()
        .nth(pos.line.checked_sub(1)?)?
        .chars()
        .nth(pos.col.checked_sub(1)?)
}

/// Converts a ron error into a located [`SceneError`] with a hint.
fn ron_error(e: &ron::error::SpannedError, src: &str, file: &str) -> SceneError {
    use ron::error::Error as E;
    let start = skip_blank(
        src,
        Pos {
            line: e.span.start.line,
            col: e.span.start.col,
        },
    );
    let map = SourceMap::parse(src);
    let mut path = map.path_at(start);
    let (message, help) = match &e.code {
        E::NoSuchStructField {
            expected, found, ..
        } => {
            // The path ends at the enclosing item; name the unknown field.
            if !path.ends_with(found.as_str()) {
                if !path.is_empty() {
                    path.push('.');
                }
                path.push_str(found);
            }
            (
                format!("unknown field `{found}`"),
                Some(format!(
                    "the fields allowed here are: {}",
                    expected.join(", ")
                )),
            )
        }
        E::NoSuchEnumVariant {
            expected, found, ..
        } => (
            format!("unknown variant `{found}`"),
            Some(format!("write one of: {}", expected.join(", "))),
        ),
        E::MissingStructField { field, .. } => (
            format!("missing field `{field}`"),
            Some(format!("add `{field}: ...` (see docs/scene-format.md)")),
        ),
        E::DuplicateStructField { field, .. } => (
            format!("field `{field}` is given twice"),
            Some("keep only one of them".to_string()),
        ),
        E::InvalidValueForType { expected, found } => (
            format!("expected {expected} but found {found}"),
            Some(format!("write {expected} here")),
        ),
        E::ExpectedDifferentLength { expected, found } => (
            format!("expected {expected} but found {found} elements"),
            Some(format!("write {expected}")),
        ),
        E::Message(m) => {
            let names = backticked(m);
            let help = if m.contains("unknown field") && names.len() > 1 {
                Some(format!(
                    "the fields allowed here are: {}",
                    names[1..].join(", ")
                ))
            } else if m.contains("unknown variant") && names.len() > 1 {
                Some(format!("write one of: {}", names[1..].join(", ")))
            } else if m.contains("missing field") && !names.is_empty() {
                Some(format!(
                    "add `{}: ...` (see docs/scene-format.md)",
                    names[0]
                ))
            } else {
                None
            };
            (m.clone(), help)
        }
        E::ExpectedComma if char_at(src, start) == Some('.') => (
            "expected a whole number".to_string(),
            Some("this field takes a whole number: drop the decimal part".to_string()),
        ),
        E::ExpectedComma => (
            "expected a comma".to_string(),
            Some("separate fields and list elements with `,`".to_string()),
        ),
        E::Eof => (
            "unexpected end of file".to_string(),
            Some("close every `(` and `[`".to_string()),
        ),
        E::TrailingCharacters => (
            "text after the end of the scene".to_string(),
            Some("the file holds a single `( ... )`; remove what follows it".to_string()),
        ),
        E::ExpectedFloat => (
            "expected a number".to_string(),
            Some("write a number such as `0.1` or `1.0`".to_string()),
        ),
        E::ExpectedInteger => (
            "expected a whole number".to_string(),
            Some("write a whole number such as `4` (no decimal point)".to_string()),
        ),
        E::ExpectedBoolean => (
            "expected `true` or `false`".to_string(),
            Some("write `true` or `false`".to_string()),
        ),
        E::ExpectedString => (
            "expected a string".to_string(),
            Some("write text in double quotes, e.g. `\"my scene\"`".to_string()),
        ),
        E::ExpectedArray => (
            "expected a list".to_string(),
            Some("write a list in square brackets, e.g. `[]`".to_string()),
        ),
        E::ExpectedStructLike | E::ExpectedNamedStructLike(_) => (
            "expected a group in parentheses".to_string(),
            Some("write `( field: value, ... )`".to_string()),
        ),
        E::ExpectedOption => (
            "expected `None` or `Some(...)`".to_string(),
            Some("write `None`, or wrap the value: `Some(...)`".to_string()),
        ),
        E::ExpectedArrayEnd | E::ExpectedStructLikeEnd | E::ExpectedOptionEnd => (
            e.code.to_string(),
            Some("check for a missing `,` or an extra value before this point".to_string()),
        ),
        other => (other.to_string(), None),
    };
    SceneError {
        file: file.to_string(),
        line: start.line,
        col: start.col,
        path,
        message,
        help,
    }
}
