//! Regression records: `cellflow check --record` stores a scene's sampled
//! observables, its `MatchesRecord` expectation compares later runs, and a
//! perturbed scene fails at the first value the perturbation moves.

use std::path::{Path, PathBuf};
use std::process::Command;

fn scene_text(name: &str) -> String {
    std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenes")
            .join(name),
    )
    .unwrap()
}

/// `text` with `MatchesRecord(record)` as its first expectation, written to
/// `dir/name`.
fn with_record_check(dir: &Path, name: &str, text: &str, record: &str) -> PathBuf {
    // Scenes of the repository carry their own MatchesRecord: replace it.
    let plain: String = text
        .lines()
        .filter(|l| !l.trim_start().starts_with("MatchesRecord("))
        .map(|l| format!("{l}\n"))
        .collect();
    let checked = plain.replacen(
        "expectations: [",
        &format!("expectations: [\n        MatchesRecord({record}),"),
        1,
    );
    assert_ne!(checked, plain, "the scene has an expectations list");
    let path = dir.join(name);
    std::fs::write(&path, checked).unwrap();
    path
}

/// `text` (a perturbed copy of the scene at `original`) written beside it as
/// `<name>.ron`, with a copy of the original's record as its own.
fn perturbed_copy(original: &Path, name: &str, text: &str) -> PathBuf {
    let dir = original.parent().unwrap();
    let changed = dir.join(format!("{name}.ron"));
    std::fs::write(&changed, text).unwrap();
    let record = original.with_extension("record.csv");
    std::fs::copy(record, dir.join(format!("{name}.record.csv"))).unwrap();
    changed
}

fn cellflow(args: &[&std::ffi::OsStr]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_cellflow"))
        .args(args)
        .output()
        .unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    (out.status.success(), text)
}

fn check(path: &Path) -> (bool, String) {
    cellflow(&["check".as_ref(), path.as_os_str()])
}

fn record(path: &Path) -> (bool, String) {
    cellflow(&["check".as_ref(), "--record".as_ref(), path.as_os_str()])
}

/// The time of the first divergence a failed check reports.
fn divergence_time(text: &str) -> f64 {
    let at = text
        .split("first divergence at t = ")
        .nth(1)
        .unwrap_or_else(|| panic!("no divergence reported:\n{text}"));
    at.split(':').next().unwrap().trim().parse().unwrap()
}

#[test]
fn a_recorded_scene_matches_and_a_perturbed_cell_diverges_first() {
    let dir = tempfile::tempdir().unwrap();
    let text = scene_text("contact_catch_up.ron");
    let path = with_record_check(dir.path(), "catch_up.ron", &text, "");
    let (ok, out) = check(&path);
    assert!(!ok, "no record yet:\n{out}");
    assert!(out.contains("cellflow check --record"), "{out}");

    let (ok, out) = record(&path);
    assert!(ok, "{out}");
    let record_file = dir.path().join("catch_up.record.csv");
    assert!(record_file.exists(), "{out}");
    let (ok, out) = check(&path);
    assert!(ok, "{out}");
    assert!(out.contains("values within tolerance"), "{out}");

    // Cell 0 a little faster (a 0.3 -> 0.31): the cells are apart at first,
    // so the first value to move is cell 0's, at the first recorded time.
    let perturbed = std::fs::read_to_string(&path)
        .unwrap()
        .replace("Polar(gamma0: 1.0, a: 0.3)", "Polar(gamma0: 1.0, a: 0.31)");
    let changed = perturbed_copy(&path, "catch_up_faster", &perturbed);
    let (ok, out) = check(&changed);
    assert!(!ok, "{out}");
    let first_recorded: f64 = std::fs::read_to_string(&record_file)
        .unwrap()
        .lines()
        .find(|l| l.chars().next().is_some_and(|c| c.is_ascii_digit()))
        .and_then(|l| l.split(',').next()?.parse().ok())
        .unwrap();
    assert_eq!(divergence_time(&out), first_recorded, "{out}");
    assert!(out.contains(": cell 0 cx: recorded"), "{out}");
}

#[test]
fn a_later_attachment_diverges_only_once_the_cells_meet() {
    // The head-on pair attaches at t = 1.34 at the default attachment
    // distance 0.1; at 0.05 they attach later, and nothing differs before.
    let dir = tempfile::tempdir().unwrap();
    let text = scene_text("contact_head_on.ron");
    let path = with_record_check(dir.path(), "head_on.ron", &text, "tolerance: 1e-9");
    let (ok, out) = record(&path);
    assert!(ok, "{out}");
    let (ok, out) = check(&path);
    assert!(ok, "{out}");

    let later = std::fs::read_to_string(&path).unwrap().replacen(
        "    remesh:",
        "    contact: (attach_distance: 0.05),\n    remesh:",
        1,
    );
    let changed = perturbed_copy(&path, "head_on_later", &later);
    let (ok, out) = check(&changed);
    assert!(!ok, "{out}");
    let t = divergence_time(&out);
    assert!(t > 1.34 && t < 3.0, "first divergence at {t}:\n{out}");

    // Compared only up to t = 1.3, the record matches (the perturbed pair
    // no longer attaches, which its other expectations report).
    let until = std::fs::read_to_string(&changed).unwrap().replace(
        "MatchesRecord(tolerance: 1e-9)",
        "MatchesRecord(tolerance: 1e-9, until: Some(1.3))",
    );
    std::fs::write(&changed, until).unwrap();
    let (_, out) = check(&changed);
    let line = out
        .lines()
        .find(|l| l.contains("matches record"))
        .unwrap_or_else(|| panic!("{out}"));
    assert!(line.starts_with("ok"), "{out}");
}

#[test]
fn record_settings_are_validated_with_the_names_to_use() {
    let dir = tempfile::tempdir().unwrap();
    let text = scene_text("fig2a_round_cell.ron");
    let path = with_record_check(dir.path(), "bad.ron", &text, "exclude: [\"velocity\"]");
    let (ok, out) = check(&path);
    assert!(!ok);
    assert!(out.contains("unknown record quantity `velocity`"), "{out}");
    assert!(
        out.contains("use one of") && out.contains("steady_speed"),
        "{out}"
    );
    let (ok, out) = cellflow(&[
        "check".as_ref(),
        "--record".as_ref(),
        "--t-end".as_ref(),
        "1".as_ref(),
        path.as_os_str(),
    ]);
    assert!(!ok, "a record is of the scene as written:\n{out}");
}
