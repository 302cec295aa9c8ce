//! The paper's qualitative claims, as the sweep-level expectations of
//! `sweeps/*.sweep.ron`, verified by `cellflow check --quick`: speed rises with
//! a and as d falls, cluster speed rises with gamma_b (N = 2), the Eq. 13
//! cluster turns counter-clockwise and omega falls as gamma_b (per side) rises.

use std::path::Path;
use std::process::Command;

fn check(spec: &str) {
    let tmp = tempfile::tempdir().unwrap();
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("sweeps")
        .join(spec);
    let output = Command::new(env!("CARGO_BIN_EXE_cellflow"))
        .current_dir(tmp.path())
        .args(["check", "--quick"])
        .arg(&path)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&output.stdout);
    println!("{text}");
    assert!(output.status.success(), "{spec}:\n{text}");
    assert!(text.contains(" 0 failed"), "{text}");
}

#[test]
fn speed_rises_with_a() {
    check("fig2b_speed_vs_a.sweep.ron");
}

#[test]
fn speed_rises_as_d_falls() {
    check("fig3b_walls.sweep.ron");
}

#[test]
fn rotation_is_ccw_and_slows_with_gamma_b() {
    check("fig5c_rotation.sweep.ron");
}

#[test]
fn cluster_speed_rises_with_gamma_b() {
    check("fig4b_clusters.sweep.ron");
}
