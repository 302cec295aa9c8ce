//! Sweeps: resume skips finished runs, shards partition the grid, merge gives
//! the full table, and `cellflow check` verifies sweep-level expectations.

use cellflow::sweep::{RunnerOptions, Shard, SweepSpec, merge_tables, run_jobs};
use std::path::Path;
use std::process::Command;

/// A tiny sweep: the round cell of Fig. 2 over three polarity strengths,
/// 0.6 time units each (6000 steps).
fn tiny_spec(dir: &Path) -> SweepSpec {
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/fig2a_round_cell.ron");
    let text = format!(
        r#"(
    name: "tiny",
    base: "{}",
    t_end: Some(0.6),
    set: [("run.sample_interval", 0.05), ("run.measure_from", 0.3)],
    grid: [(path: "tension.a", values: [0.05, 0.1, 0.2])],
    expectations: [
        AllFinished,
        Monotonic(x: "tension.a", y: "vx", trend: Increasing),
        Range(y: "speed", min: 0.02, max: 0.3),
    ],
)"#,
        base.display()
    );
    let path = dir.join("tiny.sweep.ron");
    std::fs::write(&path, text).unwrap();
    SweepSpec::load(&path).unwrap()
}

fn opts(out: &Path, shard: Shard) -> RunnerOptions {
    RunnerOptions {
        out: out.to_path_buf(),
        shard,
        threads: Some(2),
        progress: false,
        stop: None,
    }
}

#[test]
fn resume_skips_finished_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = tiny_spec(tmp.path());
    let jobs = spec.jobs().unwrap();
    let swept = spec.swept_paths();
    let out = tmp.path().join("out");
    let (first, counts) = run_jobs(&jobs, &swept, &opts(&out, Shard::ALL)).unwrap();
    assert_eq!((counts.ran, counts.skipped), (3, 0));
    // Interrupt: forget one run's result; the rerun computes only that one.
    std::fs::remove_file(out.join("runs/00001/row.csv")).unwrap();
    let (again, counts) = run_jobs(&jobs, &swept, &opts(&out, Shard::ALL)).unwrap();
    assert_eq!((counts.ran, counts.skipped), (1, 2));
    assert_eq!(first.rows.len(), again.rows.len());
    let vx = again.number(2, "vx").unwrap();
    assert!(vx > 0.1, "a = 0.2 moves at {vx}");
    assert!(out.join("runs/00002/timeseries.csv").exists());
    assert!(out.join("results.csv").exists());
}

#[test]
fn shards_partition_the_grid_and_merge_joins_them() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = tiny_spec(tmp.path());
    let jobs = spec.jobs().unwrap();
    let swept = spec.swept_paths();
    let dirs: Vec<_> = (0..2)
        .map(|i| tmp.path().join(format!("shard{i}")))
        .collect();
    let mut sizes = vec![];
    for (i, d) in dirs.iter().enumerate() {
        let (t, _) = run_jobs(&jobs, &swept, &opts(d, Shard { index: i, count: 2 })).unwrap();
        sizes.push(t.rows.len());
        assert!(d.join(format!("results.shard-{i}-of-2.csv")).exists());
    }
    assert_eq!(sizes, [2, 1]);
    let merged = merge_tables(&dirs).unwrap();
    let runs: Vec<&str> = (0..3).map(|r| merged.text(r, "run").unwrap()).collect();
    assert_eq!(runs, ["0", "1", "2"]);
    assert_eq!(merged.text(1, "tension.a"), Some("0.1"));
    // The CLI merge writes the same table.
    let out = tmp.path().join("all.csv");
    let status = Command::new(env!("CARGO_BIN_EXE_cellflow"))
        .args(["sweep", "merge"])
        .args(&dirs)
        .arg("--out")
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success());
    assert_eq!(std::fs::read_to_string(&out).unwrap(), merged.to_csv());
}

#[test]
fn check_verifies_sweep_expectations() {
    let tmp = tempfile::tempdir().unwrap();
    tiny_spec(tmp.path());
    let output = Command::new(env!("CARGO_BIN_EXE_cellflow"))
        .current_dir(tmp.path())
        .args(["check", "tiny.sweep.ron"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&output.stdout);
    assert!(output.status.success(), "{text}");
    assert!(text.contains("3 passed, 0 failed"), "{text}");
    // A claim that is false fails the check.
    let path = tmp.path().join("tiny.sweep.ron");
    let src = std::fs::read_to_string(&path)
        .unwrap()
        .replace("trend: Increasing", "trend: Decreasing");
    std::fs::write(tmp.path().join("wrong.sweep.ron"), src).unwrap();
    let output = Command::new(env!("CARGO_BIN_EXE_cellflow"))
        .current_dir(tmp.path())
        .args(["check", "wrong.sweep.ron"])
        .output()
        .unwrap();
    assert!(!output.status.success());
}
