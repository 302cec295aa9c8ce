//! Crash recovery: a drawn layout lives only in memory until it is saved, so
//! the editor autosaves the document every few seconds of changes to a
//! recovery file in the user's data directory, and on the next start offers
//! to restore the files left behind by an editor that did not exit cleanly.
//!
//! One file per document and editor: `<key>-<pid>.ron`, where `key` is a hash
//! of the document's path (or `untitled`) and `pid` the writing editor's
//! process id, so two editors open at once never write the same file. The file
//! is a scene file (written atomically) whose first line is a comment holding
//! the original document's path and the time of saving, so that
//! [`crate::scene::load`] reads it like any scene and the restore prompt can
//! say what it is.

use std::io::{BufRead, Read};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use serde::{Deserialize, Serialize};

use crate::scene::{Scene, SceneError};

/// The shortest time between two autosaves: edits in a burst (a drag) cost at
/// most one write per interval, and no change stays unwritten for longer.
pub const AUTOSAVE_INTERVAL: Duration = Duration::from_secs(3);

/// Starts the first line of a recovery file; the rest of the line is the
/// [`Header`] as JSON.
const HEADER_PREFIX: &str = "// cellflow recovery ";

/// The key of a document that has no file yet.
const UNTITLED_KEY: &str = "untitled";

/// The longest header line read: a guard against reading a whole large file
/// that is not a recovery file.
const HEADER_MAX_BYTES: u64 = 8192;

/// What the first line of a recovery file records about it.
#[derive(Debug, PartialEq, Serialize, Deserialize)]
struct Header {
    /// The document's path; `None` for an unsaved document, and for a path
    /// that is not valid UTF-8 (JSON cannot hold it), which is then restored
    /// as an unsaved document rather than under a mangled name.
    document: Option<String>,
    /// When the file was written, in seconds since the Unix epoch.
    saved_unix: u64,
}

/// The directory of recovery files, and the files this editor writes there.
#[derive(Clone, Debug)]
pub struct RecoveryStore {
    dir: PathBuf,
}

impl RecoveryStore {
    /// The store in the user's data directory: `cellflow/recovery` under
    /// `$XDG_DATA_HOME` or `~/.local/share` (Linux and other Unix),
    /// `%APPDATA%` (Windows) or `~/Library/Application Support` (macOS).
    /// `None` when the environment names no such directory.
    pub fn in_user_data_dir() -> Option<Self> {
        user_data_dir().map(|base| Self::at(base.join("cellflow").join("recovery")))
    }

    /// The store in `dir` (created on the first autosave).
    pub fn at(dir: PathBuf) -> Self {
        Self { dir }
    }

    /// Writes `scene` atomically to this editor's recovery file for
    /// `document` (`None`: an unsaved document) and returns the file's path.
    pub fn autosave(&self, document: Option<&Path>, scene: &Scene) -> std::io::Result<PathBuf> {
        self.write_as(std::process::id(), document, scene)
    }

    /// Removes this editor's recovery file for `document`, once the document
    /// is saved, closed or replaced; a file already gone is not an error.
    pub fn discard_own(&self, document: Option<&Path>) {
        remove_if_present(&self.file_for(std::process::id(), document));
    }

    /// The recovery files left by editors that are no longer running, newest
    /// first: what the editor offers to restore when it starts. Files that
    /// cannot be read as recovery files are skipped.
    pub fn orphans(&self) -> Vec<Recovered> {
        self.orphans_given(std::process::id(), process_alive)
    }

    /// [`Self::orphans`] for an editor with process id `own_pid` (whose files
    /// are never orphans), with `alive` telling whether a process is running.
    pub fn orphans_given(&self, own_pid: u32, alive: impl Fn(u32) -> bool) -> Vec<Recovered> {
        let Ok(entries) = std::fs::read_dir(&self.dir) else {
            return Vec::new();
        };
        let mut found: Vec<Recovered> = entries
            .flatten()
            .map(|entry| entry.path())
            .filter(|file| writer_pid(file).is_some_and(|pid| pid != own_pid && !alive(pid)))
            .filter_map(Recovered::read)
            .collect();
        found.sort_by_key(|recovered| std::cmp::Reverse(recovered.saved));
        found
    }

    /// Writes the recovery file of the editor with process id `pid`.
    fn write_as(
        &self,
        pid: u32,
        document: Option<&Path>,
        scene: &Scene,
    ) -> std::io::Result<PathBuf> {
        std::fs::create_dir_all(&self.dir)?;
        let file = self.file_for(pid, document);
        let text = header_line(document, SystemTime::now()) + &scene.to_ron();
        crate::atomic_file::write_atomic(&file, text.as_bytes())?;
        Ok(file)
    }

    /// The recovery file of the editor with process id `pid` for `document`.
    fn file_for(&self, pid: u32, document: Option<&Path>) -> PathBuf {
        self.dir
            .join(format!("{}-{pid}.ron", document_key(document)))
    }
}

/// A recovery file left by an editor that is no longer running.
#[derive(Clone, Debug, PartialEq)]
pub struct Recovered {
    /// The recovery file.
    pub file: PathBuf,
    /// The document it holds changes to; `None` for an unsaved document.
    pub document: Option<PathBuf>,
    /// When it was written.
    pub saved: SystemTime,
}

impl Recovered {
    /// The recovered scene, read and validated like any scene file.
    pub fn load(&self) -> Result<Scene, SceneError> {
        crate::scene::load(&self.file)
    }

    /// Removes the recovery file (once restored or declined); a file already
    /// gone is not an error.
    pub fn discard(&self) {
        remove_if_present(&self.file);
    }

    /// One line for the restore prompt: what the changes are to, and how long
    /// ago they were saved.
    pub fn describe(&self) -> String {
        self.describe_at(SystemTime::now())
    }

    /// [`Self::describe`] as seen at `now`.
    fn describe_at(&self, now: SystemTime) -> String {
        let what = match &self.document {
            Some(path) => format!("unsaved changes to {}", path.display()),
            None => "an unsaved scene".to_string(),
        };
        let age = now.duration_since(self.saved).unwrap_or_default();
        format!("{what}, saved {}", time_ago(age))
    }

    /// The recovery file at `file`, if its first line is a recovery header.
    fn read(file: PathBuf) -> Option<Self> {
        let header = read_header(&file)?;
        Some(Self {
            document: header.document.map(PathBuf::from),
            saved: UNIX_EPOCH + Duration::from_secs(header.saved_unix),
            file,
        })
    }
}

/// What the editor last wrote for its document.
#[derive(Debug)]
struct Written {
    /// The revision written.
    revision: u64,
    /// The document it was written for, as the editor named it.
    document: Option<PathBuf>,
    /// The recovery file.
    file: PathBuf,
}

/// Decides when the editor autosaves: called every frame with the document's
/// state, it writes a changed, unsaved document at most once per
/// [`AUTOSAVE_INTERVAL`] and removes the recovery file once the document is
/// clean.
#[derive(Debug)]
pub struct Autosaver {
    store: Option<RecoveryStore>,
    written: Option<Written>,
    last_write: Option<Instant>,
    /// Why the last autosave failed, for the editor to show; cleared by the
    /// next successful one.
    pub error: Option<String>,
}

impl Autosaver {
    /// An autosaver writing to `store`; with `None` it does nothing.
    pub fn new(store: Option<RecoveryStore>) -> Self {
        Self {
            store,
            written: None,
            last_write: None,
            error: None,
        }
    }

    /// Autosaves `scene` if it is `dirty`, its `revision` was not written yet
    /// and the last write is at least [`AUTOSAVE_INTERVAL`] old (the first
    /// change after a quiet spell is written at once); removes the recovery
    /// file when the document is clean, or when `document` is not the one it
    /// was written for (after Save As). A failed write is kept in
    /// [`Self::error`] and retried an interval later.
    pub fn tick(
        &mut self,
        now: Instant,
        revision: u64,
        dirty: bool,
        document: Option<&Path>,
        scene: &Scene,
    ) {
        if self.store.is_none() {
            return;
        }
        if self
            .written
            .as_ref()
            .is_some_and(|w| w.document.as_deref() != document)
        {
            self.remove_written();
        }
        if !dirty {
            self.remove_written();
            self.error = None;
            return;
        }
        if self.next_write_in(now, revision, dirty) == Some(Duration::ZERO) {
            self.write(now, revision, document, scene);
        }
    }

    /// How long until [`Self::tick`] would write, `None` if there is nothing
    /// to write: the editor repaints after that long, since an idle window
    /// gets no frames and so no ticks.
    pub fn next_write_in(&self, now: Instant, revision: u64, dirty: bool) -> Option<Duration> {
        let unwritten = self.written.as_ref().is_none_or(|w| w.revision != revision);
        if self.store.is_none() || !dirty || !unwritten {
            return None;
        }
        let since_last = self
            .last_write
            .map_or(AUTOSAVE_INTERVAL, |t| now.duration_since(t));
        Some(AUTOSAVE_INTERVAL.saturating_sub(since_last))
    }

    /// Removes the recovery file and forgets the revision written, when the
    /// document is replaced (New, Open, Revert): the next document numbers
    /// its revisions afresh.
    pub fn forget(&mut self) {
        self.remove_written();
        self.last_write = None;
        self.error = None;
    }

    /// Writes `scene` through the store and records the outcome.
    fn write(&mut self, now: Instant, revision: u64, document: Option<&Path>, scene: &Scene) {
        let Some(store) = &self.store else {
            return;
        };
        self.last_write = Some(now);
        match store.autosave(document, scene) {
            Ok(file) => {
                self.written = Some(Written {
                    revision,
                    document: document.map(Path::to_path_buf),
                    file,
                });
                self.error = None;
            }
            Err(e) => self.error = Some(format!("cannot autosave for crash recovery: {e}")),
        }
    }

    /// Removes the recovery file last written, if any.
    fn remove_written(&mut self) {
        if let Some(written) = self.written.take() {
            remove_if_present(&written.file);
        }
    }
}

/// The first line of a recovery file for `document` saved at `saved`.
fn header_line(document: Option<&Path>, saved: SystemTime) -> String {
    let header = Header {
        document: document.and_then(Path::to_str).map(str::to_string),
        saved_unix: saved.duration_since(UNIX_EPOCH).map_or(0, |d| d.as_secs()),
    };
    // A struct of a string and a number always serialises.
    let json = serde_json::to_string(&header).unwrap_or_default();
    format!("{HEADER_PREFIX}{json}\n")
}

/// The header on the first line of `file`; `None` if it has none or cannot be
/// read.
fn read_header(file: &Path) -> Option<Header> {
    let opened = std::fs::File::open(file).ok()?;
    let mut line = String::new();
    std::io::BufReader::new(opened.take(HEADER_MAX_BYTES))
        .read_line(&mut line)
        .ok()?;
    serde_json::from_str(line.strip_prefix(HEADER_PREFIX)?).ok()
}

/// The process id in a recovery file's name `<key>-<pid>.ron`.
fn writer_pid(file: &Path) -> Option<u32> {
    let stem = file.file_name()?.to_str()?.strip_suffix(".ron")?;
    let (_key, pid) = stem.rsplit_once('-')?;
    pid.parse().ok()
}

/// The file-name key of `document`: the FNV-1a 64 hash of its canonical
/// path's bytes in hex, or `untitled` for an unsaved document.
fn document_key(document: Option<&Path>) -> String {
    let Some(path) = document else {
        return UNTITLED_KEY.to_string();
    };
    let canonical = path.canonicalize().unwrap_or_else(|_| path.to_path_buf());
    format!(
        "{:016x}",
        fnv1a_64(canonical.as_os_str().as_encoded_bytes())
    )
}

/// The 64-bit FNV-1a hash of `bytes`: short, stable across builds and
/// platforms (unlike `std`'s hasher).
fn fnv1a_64(bytes: &[u8]) -> u64 {
    const OFFSET_BASIS: u64 = 0xcbf2_9ce4_8422_2325;
    const PRIME: u64 = 0x0000_0100_0000_01b3;
    bytes.iter().fold(OFFSET_BASIS, |hash, &byte| {
        (hash ^ u64::from(byte)).wrapping_mul(PRIME)
    })
}

/// `age` in the largest whole unit, e.g. "3 min ago".
fn time_ago(age: Duration) -> String {
    let secs = age.as_secs();
    match secs {
        0..60 => format!("{secs} s ago"),
        60..3600 => format!("{} min ago", secs / 60),
        3600..86400 => format!("{} h ago", secs / 3600),
        _ => {
            let days = secs / 86400;
            format!("{days} day{} ago", if days == 1 { "" } else { "s" })
        }
    }
}

/// Removes `file`, ignoring errors: a recovery file that is already gone is
/// the wanted outcome, and one that cannot be removed is offered again later.
fn remove_if_present(file: &Path) {
    let _ = std::fs::remove_file(file);
}

/// Whether the process `pid` is a running editor: `/proc/<pid>` exists, is
/// not a zombie (a killed editor stays in `/proc` until its parent reaps it,
/// which can take a while), and runs a program of the same name as this one.
/// The name check keeps a pid reused after a reboot by another program from
/// hiding a recovery file.
#[cfg(target_os = "linux")]
fn process_alive(pid: u32) -> bool {
    let proc_dir = PathBuf::from(format!("/proc/{pid}"));
    if !proc_dir.exists() || is_zombie(&proc_dir) {
        return false;
    }
    match (
        std::fs::read(proc_dir.join("comm")),
        std::fs::read("/proc/self/comm"),
    ) {
        (Ok(theirs), Ok(ours)) => theirs == ours,
        _ => true,
    }
}

/// Whether the process whose `/proc` directory is `proc_dir` has ended and
/// waits to be reaped: the state after the command name in its `stat` is
/// `Z` (zombie) or `X` (dead).
#[cfg(target_os = "linux")]
fn is_zombie(proc_dir: &Path) -> bool {
    let Ok(stat) = std::fs::read_to_string(proc_dir.join("stat")) else {
        return false;
    };
    // The command name is in parentheses and may itself hold spaces or
    // parentheses, so the state is the first field after the last ')'.
    let state = stat
        .rfind(')')
        .and_then(|end| stat[end + 1..].split_whitespace().next());
    matches!(state, Some("Z") | Some("X"))
}

/// Whether the process `pid` is running. Without `/proc` there is no way to
/// tell using `std` alone, so every other editor's files count as orphans:
/// offered once too often rather than lost.
#[cfg(not(target_os = "linux"))]
fn process_alive(_pid: u32) -> bool {
    false
}

/// The base of per-user application data on Windows: `%APPDATA%`.
#[cfg(windows)]
fn user_data_dir() -> Option<PathBuf> {
    absolute_env_path("APPDATA")
}

/// The base of per-user application data on macOS:
/// `~/Library/Application Support`.
#[cfg(target_os = "macos")]
fn user_data_dir() -> Option<PathBuf> {
    absolute_env_path("HOME").map(|home| home.join("Library").join("Application Support"))
}

/// The base of per-user application data elsewhere: `$XDG_DATA_HOME`, else
/// `~/.local/share`.
#[cfg(not(any(windows, target_os = "macos")))]
fn user_data_dir() -> Option<PathBuf> {
    absolute_env_path("XDG_DATA_HOME")
        .or_else(|| absolute_env_path("HOME").map(|home| home.join(".local").join("share")))
}

/// The environment variable `name` as a path, if set to an absolute one (the
/// XDG rule: a relative value is ignored).
fn absolute_env_path(name: &str) -> Option<PathBuf> {
    std::env::var_os(name)
        .map(PathBuf::from)
        .filter(|path| path.is_absolute())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::default_scene;

    /// A process id no test run has (above every platform's maximum).
    const DEAD_PID: u32 = u32::MAX - 1;

    /// The recovery file names in `dir`, sorted.
    fn file_names(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    /// A scene unlike the default one.
    fn edited_scene() -> Scene {
        let mut scene = default_scene();
        scene.name = "edited".to_string();
        scene
    }

    #[test]
    fn an_orphan_round_trips_its_scene_document_and_time() {
        let dir = tempfile::tempdir().unwrap();
        let store = RecoveryStore::at(dir.path().to_path_buf());
        let document = dir.path().join("layout.ron");
        let scene = default_scene();
        let before = SystemTime::now() - Duration::from_secs(1);
        store.write_as(DEAD_PID, Some(&document), &scene).unwrap();

        let orphans = store.orphans_given(std::process::id(), |_| false);
        assert_eq!(orphans.len(), 1);
        let orphan = &orphans[0];
        assert_eq!(orphan.document.as_deref(), Some(document.as_path()));
        assert!(orphan.saved >= before && orphan.saved <= SystemTime::now());
        assert_eq!(orphan.load().unwrap(), scene);
    }

    #[test]
    fn the_scene_loader_reads_a_file_starting_with_the_header_comment() {
        let dir = tempfile::tempdir().unwrap();
        let store = RecoveryStore::at(dir.path().to_path_buf());
        let file = store.autosave(None, &edited_scene()).unwrap();
        let text = std::fs::read_to_string(&file).unwrap();
        assert!(text.starts_with(HEADER_PREFIX), "{text}");
        assert_eq!(crate::scene::load(&file).unwrap(), edited_scene());
    }

    #[test]
    fn files_are_named_by_document_key_and_pid() {
        let dir = tempfile::tempdir().unwrap();
        let store = RecoveryStore::at(dir.path().to_path_buf());
        let document = dir.path().join("layout.ron");
        let untitled = store.autosave(None, &default_scene()).unwrap();
        let titled = store.autosave(Some(&document), &default_scene()).unwrap();
        let pid = std::process::id();
        assert_eq!(untitled, dir.path().join(format!("untitled-{pid}.ron")));
        let name = titled.file_name().unwrap().to_str().unwrap().to_string();
        let (key, rest) = name.split_once('-').unwrap();
        assert_eq!(key.len(), 16);
        assert!(key.chars().all(|c| c.is_ascii_hexdigit()));
        assert_eq!(rest, format!("{pid}.ron"));
        assert_eq!(writer_pid(&titled), Some(pid));
    }

    #[test]
    fn fnv1a_matches_the_published_test_vectors() {
        assert_eq!(fnv1a_64(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a_64(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a_64(b"foobar"), 0x8594_4171_f739_67e8);
    }

    #[test]
    fn the_key_of_a_document_follows_its_canonical_path() {
        let dir = tempfile::tempdir().unwrap();
        let document = dir.path().join("layout.ron");
        std::fs::write(&document, "").unwrap();
        let roundabout = dir.path().join(".").join("layout.ron");
        assert_eq!(
            document_key(Some(&document)),
            document_key(Some(&roundabout))
        );
        assert_ne!(
            document_key(Some(&document)),
            document_key(Some(&dir.path().join("other.ron")))
        );
    }

    #[test]
    fn two_documents_give_two_files() {
        let dir = tempfile::tempdir().unwrap();
        let store = RecoveryStore::at(dir.path().to_path_buf());
        let first = dir.path().join("first.ron");
        let second = dir.path().join("second.ron");
        store
            .write_as(DEAD_PID, Some(&first), &default_scene())
            .unwrap();
        store
            .write_as(DEAD_PID, Some(&second), &edited_scene())
            .unwrap();
        assert_eq!(file_names(dir.path()).len(), 2);

        let orphans = store.orphans_given(std::process::id(), |_| false);
        let mut documents: Vec<PathBuf> =
            orphans.iter().filter_map(|o| o.document.clone()).collect();
        documents.sort();
        assert_eq!(documents, vec![first, second]);
    }

    #[test]
    fn discard_own_removes_only_this_editors_file_for_that_document() {
        let dir = tempfile::tempdir().unwrap();
        let store = RecoveryStore::at(dir.path().to_path_buf());
        let document = dir.path().join("layout.ron");
        let other_document = dir.path().join("other.ron");
        let own = store.autosave(Some(&document), &default_scene()).unwrap();
        let own_other = store
            .autosave(Some(&other_document), &default_scene())
            .unwrap();
        let foreign = store
            .write_as(DEAD_PID, Some(&document), &default_scene())
            .unwrap();

        store.discard_own(Some(&document));
        assert!(!own.exists());
        assert!(own_other.exists());
        assert!(foreign.exists());
        // Already gone: not an error.
        store.discard_own(Some(&document));
        store.discard_own(None);
    }

    #[test]
    fn orphans_skip_own_files_live_writers_and_unreadable_files() {
        let dir = tempfile::tempdir().unwrap();
        let store = RecoveryStore::at(dir.path().to_path_buf());
        let own_pid = 1000;
        let live_pid = 2000;
        store.write_as(own_pid, None, &default_scene()).unwrap();
        store.write_as(live_pid, None, &default_scene()).unwrap();
        let orphan = store.write_as(DEAD_PID, None, &default_scene()).unwrap();
        std::fs::write(dir.path().join("untitled-3000.ron"), "garbage").unwrap();
        std::fs::write(dir.path().join("untitled-3001.ron"), [0xff, 0xfe, 0x00]).unwrap();
        std::fs::write(dir.path().join("untitled-3002.ron"), "").unwrap();
        std::fs::write(
            dir.path().join("untitled-3003.ron"),
            format!("{HEADER_PREFIX}{{not json\n"),
        )
        .unwrap();
        std::fs::write(dir.path().join("notes.txt"), "not a recovery file").unwrap();
        std::fs::write(dir.path().join("no-pid.ron"), "").unwrap();
        std::fs::create_dir(dir.path().join("untitled-3004.ron")).unwrap();

        let orphans = store.orphans_given(own_pid, |pid| pid == live_pid);
        let files: Vec<&Path> = orphans.iter().map(|o| o.file.as_path()).collect();
        assert_eq!(files, vec![orphan.as_path()]);
    }

    #[test]
    fn orphans_of_a_missing_directory_are_none() {
        let dir = tempfile::tempdir().unwrap();
        let store = RecoveryStore::at(dir.path().join("never-created"));
        assert!(store.orphans().is_empty());
    }

    #[test]
    fn orphans_come_newest_first() {
        let dir = tempfile::tempdir().unwrap();
        let store = RecoveryStore::at(dir.path().to_path_buf());
        let older = dir.path().join("untitled-11.ron");
        let newer = dir.path().join("untitled-12.ron");
        let body = default_scene().to_ron();
        let at = |secs: u64| header_line(None, UNIX_EPOCH + Duration::from_secs(secs));
        std::fs::write(&older, at(1_000) + &body).unwrap();
        std::fs::write(&newer, at(2_000) + &body).unwrap();

        let orphans = store.orphans_given(std::process::id(), |_| false);
        let files: Vec<&Path> = orphans.iter().map(|o| o.file.as_path()).collect();
        assert_eq!(files, vec![newer.as_path(), older.as_path()]);
    }

    #[test]
    fn discarding_an_orphan_removes_its_file() {
        let dir = tempfile::tempdir().unwrap();
        let store = RecoveryStore::at(dir.path().to_path_buf());
        store.write_as(DEAD_PID, None, &default_scene()).unwrap();
        let orphans = store.orphans_given(std::process::id(), |_| false);
        orphans[0].discard();
        assert!(file_names(dir.path()).is_empty());
        orphans[0].discard();
    }

    #[test]
    fn describe_names_the_document_and_the_age() {
        let saved = UNIX_EPOCH + Duration::from_secs(1_000_000);
        let recovered = |document: Option<&str>| Recovered {
            file: PathBuf::from("r.ron"),
            document: document.map(PathBuf::from),
            saved,
        };
        let later = |secs: u64| saved + Duration::from_secs(secs);
        assert_eq!(
            recovered(Some("/x/y.ron")).describe_at(later(12)),
            "unsaved changes to /x/y.ron, saved 12 s ago"
        );
        assert_eq!(
            recovered(None).describe_at(later(180)),
            "an unsaved scene, saved 3 min ago"
        );
        assert_eq!(
            recovered(None).describe_at(later(2 * 3600 + 5)),
            "an unsaved scene, saved 2 h ago"
        );
        assert_eq!(
            recovered(None).describe_at(later(86400)),
            "an unsaved scene, saved 1 day ago"
        );
        // A clock set back: no negative age.
        assert_eq!(
            recovered(None).describe_at(saved - Duration::from_secs(5)),
            "an unsaved scene, saved 0 s ago"
        );
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn this_process_is_alive_and_an_impossible_pid_is_not() {
        assert!(process_alive(std::process::id()));
        assert!(!process_alive(DEAD_PID));
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn an_ended_process_not_yet_reaped_counts_as_dead() {
        let mut child = std::process::Command::new("true").spawn().unwrap();
        let proc_dir = PathBuf::from(format!("/proc/{}", child.id()));
        // Until this process waits for it, the ended child stays a zombie.
        let deadline = Instant::now() + Duration::from_secs(5);
        while !is_zombie(&proc_dir) && Instant::now() < deadline {
            std::thread::sleep(Duration::from_millis(10));
        }
        assert!(proc_dir.exists() && is_zombie(&proc_dir));
        assert!(!is_zombie(Path::new("/proc/self")));
        child.wait().unwrap();
    }

    #[test]
    fn the_autosaver_writes_a_new_revision_at_most_once_per_interval() {
        let dir = tempfile::tempdir().unwrap();
        let mut autosaver = Autosaver::new(Some(RecoveryStore::at(dir.path().to_path_buf())));
        let own_file = dir
            .path()
            .join(format!("untitled-{}.ron", std::process::id()));
        let scene = default_scene();
        let start = Instant::now();
        let after = |secs: f64| start + Duration::from_secs_f64(secs);

        // Clean: nothing written.
        autosaver.tick(start, 0, false, None, &scene);
        assert!(!own_file.exists());
        // The first change is written at once.
        autosaver.tick(after(0.1), 1, true, None, &scene);
        assert!(own_file.exists());
        // A later change waits for the interval.
        autosaver.tick(after(1.0), 2, true, None, &edited_scene());
        assert_eq!(crate::scene::load(&own_file).unwrap(), scene);
        assert_eq!(
            autosaver.next_write_in(after(1.0), 2, true),
            Some(Duration::from_secs_f64(2.1))
        );
        autosaver.tick(after(3.2), 2, true, None, &edited_scene());
        assert_eq!(crate::scene::load(&own_file).unwrap(), edited_scene());
        // The same revision is not written again.
        assert_eq!(autosaver.next_write_in(after(10.0), 2, true), None);
        std::fs::remove_file(&own_file).unwrap();
        autosaver.tick(after(10.0), 2, true, None, &edited_scene());
        assert!(!own_file.exists());
        assert!(autosaver.error.is_none());
    }

    #[test]
    fn the_autosaver_removes_its_file_once_the_document_is_clean() {
        let dir = tempfile::tempdir().unwrap();
        let mut autosaver = Autosaver::new(Some(RecoveryStore::at(dir.path().to_path_buf())));
        let start = Instant::now();
        autosaver.tick(start, 1, true, None, &default_scene());
        assert_eq!(file_names(dir.path()).len(), 1);
        autosaver.tick(start, 1, false, None, &default_scene());
        assert!(file_names(dir.path()).is_empty());
    }

    #[test]
    fn the_autosaver_follows_a_save_as_to_a_new_document() {
        let dir = tempfile::tempdir().unwrap();
        let store = RecoveryStore::at(dir.path().to_path_buf());
        let mut autosaver = Autosaver::new(Some(store.clone()));
        let document = dir.path().join("layout.ron");
        let start = Instant::now();
        autosaver.tick(start, 1, true, None, &default_scene());
        // Saved as `layout.ron` and edited again: the untitled file goes at
        // once, the new one is written an interval after the last write.
        autosaver.tick(start, 2, true, Some(&document), &default_scene());
        assert!(file_names(dir.path()).is_empty());
        let later = start + AUTOSAVE_INTERVAL;
        autosaver.tick(later, 2, true, Some(&document), &default_scene());
        let names = file_names(dir.path());
        assert_eq!(names.len(), 1);
        assert!(!names[0].starts_with(UNTITLED_KEY), "{names:?}");
        autosaver.tick(later, 2, false, Some(&document), &default_scene());
        assert!(file_names(dir.path()).is_empty());
        assert!(store.orphans_given(DEAD_PID, |_| false).is_empty());
    }

    #[test]
    fn forget_removes_the_file_and_lets_the_next_document_reuse_revisions() {
        let dir = tempfile::tempdir().unwrap();
        let mut autosaver = Autosaver::new(Some(RecoveryStore::at(dir.path().to_path_buf())));
        let own_file = dir
            .path()
            .join(format!("untitled-{}.ron", std::process::id()));
        let start = Instant::now();
        autosaver.tick(start, 1, true, None, &default_scene());
        autosaver.forget();
        assert!(!own_file.exists());
        // New: revision 1 again, and written at once.
        autosaver.tick(start, 1, true, None, &edited_scene());
        assert_eq!(crate::scene::load(&own_file).unwrap(), edited_scene());
    }

    #[test]
    fn a_failed_autosave_is_reported_and_retried_after_the_interval() {
        let dir = tempfile::tempdir().unwrap();
        // A file where the directory should be.
        let blocked = dir.path().join("recovery");
        std::fs::write(&blocked, "").unwrap();
        let mut autosaver = Autosaver::new(Some(RecoveryStore::at(blocked.clone())));
        let start = Instant::now();
        autosaver.tick(start, 1, true, None, &default_scene());
        assert!(autosaver.error.is_some());
        assert_eq!(
            autosaver.next_write_in(start, 1, true),
            Some(AUTOSAVE_INTERVAL)
        );
        std::fs::remove_file(&blocked).unwrap();
        autosaver.tick(start + AUTOSAVE_INTERVAL, 1, true, None, &default_scene());
        assert!(autosaver.error.is_none());
        assert_eq!(file_names(&blocked).len(), 1);
    }

    #[test]
    fn an_autosaver_without_a_store_does_nothing() {
        let mut autosaver = Autosaver::new(None);
        autosaver.tick(Instant::now(), 1, true, None, &default_scene());
        assert_eq!(autosaver.next_write_in(Instant::now(), 1, true), None);
        assert!(autosaver.error.is_none());
    }
}
