//! Sweeps: resume skips finished runs, shards partition the grid, merge gives
//! the full table, and `cellflow check` verifies sweep-level expectations.

use cellflow::sweep::{RunnerOptions, Shard, SweepSpec, Table, merge_tables, run_jobs};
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

/// The result table at `path` without its wall-clock column (the one value a
/// rerun does not reproduce).
fn results_without_wall_time(path: &Path) -> Vec<Vec<String>> {
    let table = Table::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let wall = table.column("wall_time_s").expect("a wall_time_s column");
    std::iter::once(&table.header)
        .chain(&table.rows)
        .map(|r| {
            let mut r = r.clone();
            r.remove(wall);
            r
        })
        .collect()
}

/// The tiny sweep run whole in-process: the table sharded runs must give.
fn unsharded_results(dir: &Path) -> Vec<Vec<String>> {
    let spec = tiny_spec(dir);
    let out = dir.join("whole");
    run_jobs(
        &spec.jobs().unwrap(),
        &spec.swept_paths(),
        &opts(&out, Shard::ALL),
    )
    .unwrap();
    results_without_wall_time(&out.join("results.csv"))
}

/// Runs `line` with bash in `dir`, `cellflow` on its PATH as the binary under
/// test (and `extra` before it), and asserts it succeeds.
fn bash(dir: &Path, extra_path: Option<&Path>, line: &str) -> String {
    let bin = Path::new(env!("CARGO_BIN_EXE_cellflow")).parent().unwrap();
    let mut path = std::env::split_paths(&std::env::var_os("PATH").unwrap()).collect::<Vec<_>>();
    path.insert(0, bin.to_path_buf());
    if let Some(p) = extra_path {
        path.insert(0, p.to_path_buf());
    }
    let output = Command::new("bash")
        .args(["-c", line])
        .current_dir(dir)
        .env("PATH", std::env::join_paths(path).unwrap())
        .output()
        .unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    assert!(output.status.success(), "`{line}` failed:\n{text}");
    text
}

/// A stand-in for Slurm's `sbatch`: it logs its arguments and runs the job at
/// once (an array's tasks one after another, with the task's variables set
/// and the output where `--output` says), then prints a job id.
const FAKE_SBATCH: &str = r#"#!/usr/bin/env bash
set -euo pipefail
echo "$*" >> "$(dirname "$0")/sbatch.log"
array= wrap= output=/dev/null cpus=1
while [[ $# -gt 0 ]]; do
  case $1 in
    --array=*) array=${1#--array=} ;;
    --output=*) output=${1#--output=} ;;
    --cpus-per-task=*) cpus=${1#--cpus-per-task=} ;;
    --wrap) wrap=$2; shift ;;
  esac
  shift
done
id=$(( $(wc -l < "$(dirname "$0")/sbatch.log") + 1000 ))
if [[ -n $array ]]; then
  for ((i = ${array%-*}; i <= ${array#*-}; i++)); do
    out=${output//%A/$id}
    SLURM_ARRAY_TASK_ID=$i SLURM_CPUS_PER_TASK=$cpus bash -c "$wrap" > "${out//%a/$i}" 2>&1
  done
else
  out=${output//%j/$id}
  bash -c "$wrap" > "$out" 2>&1
fi
echo "$id"
"#;

#[test]
fn the_slurm_script_runs_the_shards_and_the_merge() {
    let tmp = tempfile::tempdir().unwrap();
    let expected = unsharded_results(tmp.path());
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/sweep-slurm.sh");
    // The docs show the script as it is.
    let docs =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/sweep-format.md"))
            .unwrap();
    let text = std::fs::read_to_string(&script).unwrap();
    assert!(
        docs.contains(&text),
        "docs/sweep-format.md shows scripts/sweep-slurm.sh verbatim"
    );
    // Submitted to the stand-in sbatch: three shards, then the merge after them.
    let fake = tmp.path().join("fake-slurm");
    std::fs::create_dir(&fake).unwrap();
    let sbatch = fake.join("sbatch");
    std::fs::write(&sbatch, FAKE_SBATCH).unwrap();
    Command::new("chmod")
        .arg("+x")
        .arg(&sbatch)
        .status()
        .unwrap();
    let said = bash(
        tmp.path(),
        Some(&fake),
        &format!(
            "{} tiny.sweep.ron slurm 3 --cpus-per-task=2",
            script.display()
        ),
    );
    assert!(said.contains("array job 1001"), "{said}");
    let log = std::fs::read_to_string(fake.join("sbatch.log")).unwrap();
    let calls: Vec<&str> = log.lines().collect();
    assert_eq!(calls.len(), 2, "{log}");
    assert!(calls[0].contains("--array=0-2"), "{log}");
    assert!(calls[1].contains("--dependency=afterok:1001"), "{log}");
    for i in 0..3 {
        let table = tmp.path().join(format!("slurm/results.shard-{i}-of-3.csv"));
        assert_eq!(Table::read(&table).unwrap().rows.len(), 1, "shard {i}");
        let task_log =
            std::fs::read_to_string(tmp.path().join(format!("slurm/slurm-1001_{i}.out"))).unwrap();
        assert!(task_log.contains(&format!("shard {i}/3")), "{task_log}");
    }
    assert_eq!(
        results_without_wall_time(&tmp.path().join("slurm/results.csv")),
        expected
    );
    // --print gives the same commands to run by hand.
    let printed = bash(
        tmp.path(),
        None,
        &format!("{} --print tiny.sweep.ron by-hand 2", script.display()),
    );
    let lines: Vec<&str> = printed.lines().collect();
    assert_eq!(lines.len(), 3, "{printed}");
    for line in lines {
        bash(tmp.path(), None, line);
    }
    assert_eq!(
        results_without_wall_time(&tmp.path().join("by-hand/results.csv")),
        expected
    );
    // A wrong shard count is refused with the usage.
    let refused = Command::new("bash")
        .arg(&script)
        .args(["tiny.sweep.ron", "x", "0"])
        .output()
        .unwrap();
    assert_eq!(refused.status.code(), Some(2));
}

#[test]
fn the_gnu_parallel_line_runs_the_shards_and_the_merge() {
    let tmp = tempfile::tempdir().unwrap();
    let expected = unsharded_results(tmp.path());
    let docs =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/sweep-format.md"))
            .unwrap();
    let line = docs
        .lines()
        .find(|l| l.starts_with("parallel "))
        .expect("docs/sweep-format.md has a GNU parallel line");
    let (spec, out) = ("sweeps/fig4b_clusters.sweep.ron", "out/sweep4b");
    assert!(line.contains(spec) && line.contains(out), "{line}");
    let line = line
        .replace(spec, "tiny.sweep.ron")
        .replace(out, "parallel-out");
    let has_parallel = Command::new("parallel").arg("--version").output().is_ok();
    if has_parallel {
        bash(tmp.path(), None, &line);
    } else {
        // Without GNU parallel, the commands it would run, one after another.
        let (shards, merge) = line.split_once(" && ").expect("shards && merge");
        let (command, args) = shards.split_once(" ::: ").expect("parallel CMD ::: ARGS");
        let command = command.trim_start_matches("parallel ");
        for arg in args.split_whitespace() {
            bash(tmp.path(), None, &command.replace("{}", arg));
        }
        bash(tmp.path(), None, merge);
        eprintln!("note: GNU parallel is not installed; ran the commands it generates in turn");
    }
    assert_eq!(
        results_without_wall_time(&tmp.path().join("parallel-out/results.csv")),
        expected
    );
}
