//! Every file in `scenes/` loads, runs a short time with a valid topology, and
//! `cellflow check` passes on it (the paper's claims as expectations).

use cellflow::scene::load;
use cellflow::simulation::Simulation;
use std::path::{Path, PathBuf};
use std::process::Command;

fn scene_files() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .collect();
    files.sort();
    assert!(files.len() >= 12, "one scene per paper setup");
    files
}

#[test]
fn every_scene_loads_and_runs_a_short_time() {
    for path in scene_files() {
        let scene = load(&path).unwrap_or_else(|e| panic!("{e}"));
        let mut sim = Simulation::from_scene(&scene).unwrap();
        for _ in 0..200 {
            sim.step()
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        }
        sim.check_topology().unwrap();
    }
}

#[test]
fn cellflow_check_passes_on_every_scene() {
    let output = Command::new(env!("CARGO_BIN_EXE_cellflow"))
        .arg("check")
        .args(scene_files())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&output.stdout);
    println!("{stdout}");
    let last = stdout.lines().last().unwrap_or_default();
    assert!(last.ends_with(" 0 failed"), "closing line: {last}");
    assert!(output.status.success());
}

#[test]
fn a_failing_expectation_fails_check_with_exit_code_1() {
    let dir = tempfile::tempdir().unwrap();
    let src = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/fig2a_round_cell.ron"),
    )
    .unwrap();
    // Demand the wrong direction of migration.
    let wrong = src.replacen(
        "expectations: [",
        "expectations: [\n        VelocityX(max: 0.0),",
        1,
    );
    let path = dir.path().join("wrong.ron");
    std::fs::write(&path, wrong).unwrap();
    let output = Command::new(env!("CARGO_BIN_EXE_cellflow"))
        .args(["check", "--t-end", "2"])
        .arg(&path)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(stdout.contains("FAIL"), "{stdout}");
    assert_eq!(output.status.code(), Some(1));
}

#[test]
fn final_state_loads_and_continues_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let status = Command::new(env!("CARGO_BIN_EXE_cellflow"))
        .args(["run", "--t-end", "0.5", "--set", "params.mu=0.05", "--out"])
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success());
    for file in [
        "timeseries.csv",
        "clusters.csv",
        "system.csv",
        "events.csv",
        "summary.json",
        "final.ron",
    ] {
        assert!(out.join(file).exists(), "{file} missing");
    }
    let header = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    assert!(header.starts_with("t,cell,cluster,cx,cy,vx,vy,area,perimeter,"));
    // The default cluster keeps its neighbours over half a time unit: the
    // event log is its header alone, and every count is zero.
    let events = std::fs::read_to_string(out.join("events.csv")).unwrap();
    assert_eq!(events, "t,step,kind,cells,nodes\n");
    let system = std::fs::read_to_string(out.join("system.csv")).unwrap();
    let last = system.lines().last().unwrap();
    assert!(
        last.ends_with(",0,0,0"),
        "event counts in system.csv: {last}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert!(summary["steps"].as_u64().unwrap() >= 4999);
    assert_eq!(summary["events"]["attachments"], 0);
    assert_eq!(summary["events"]["neighbour_exchanges"], 0);
    let final_scene = load(&out.join("final.ron")).unwrap();
    assert!((final_scene.run.start_time - 0.5).abs() < 1e-9);
    assert_eq!(final_scene.params.mu, 0.05);
    let mut sim = Simulation::from_scene(&final_scene).unwrap();
    sim.step().unwrap();
    assert!(sim.time() > 0.5);
}

#[test]
fn bad_set_path_is_reported_with_exit_code_2() {
    let output = Command::new(env!("CARGO_BIN_EXE_cellflow"))
        .args(["run", "--t-end", "0.01", "--set", "params.nope=1"])
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("params.nope"), "{stderr}");
}
