//! `cellflow run --vtk DIR`: one well-formed .vtp per sample whose counts match
//! the state, and a .pvd index listing them by time.

use std::path::Path;
use std::process::Command;

/// Minimal XML well-formedness check: every tag closes in order.
fn well_formed(xml: &str) -> Result<(), String> {
    let mut stack: Vec<String> = vec![];
    let mut rest = xml;
    while let Some(start) = rest.find('<') {
        let end = rest[start..].find('>').ok_or("unclosed tag")? + start;
        let tag = &rest[start + 1..end];
        rest = &rest[end + 1..];
        if tag.starts_with('?') || tag.ends_with('/') {
            continue;
        }
        if let Some(name) = tag.strip_prefix('/') {
            let open = stack
                .pop()
                .ok_or(format!("</{name}> without an opening tag"))?;
            if open != name {
                return Err(format!("<{open}> closed by </{name}>"));
            }
        } else {
            stack.push(tag.split_whitespace().next().unwrap_or("").to_string());
        }
    }
    if stack.is_empty() {
        Ok(())
    } else {
        Err(format!("unclosed {stack:?}"))
    }
}

fn attr(xml: &str, name: &str) -> usize {
    let key = format!("{name}=\"");
    let i = xml.find(&key).unwrap() + key.len();
    xml[i..i + xml[i..].find('"').unwrap()].parse().unwrap()
}

/// Numbers in the DataArray named `name` (the first one).
fn array(xml: &str, name: &str) -> Vec<f64> {
    let i = xml.find(&format!("Name=\"{name}\"")).unwrap();
    let start = i + xml[i..].find('>').unwrap() + 1;
    let end = start + xml[start..].find('<').unwrap();
    xml[start..end]
        .split_whitespace()
        .map(|t| t.parse().unwrap())
        .collect()
}

#[test]
fn vtk_output_is_well_formed_and_counts_match() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/fig4_cluster_n4.ron");
    let vtk = tmp.path().join("vtk");
    let status = Command::new(env!("CARGO_BIN_EXE_cellflow"))
        .arg("run")
        .arg(&scene)
        .args([
            "--t-end",
            "0.3",
            "--set",
            "run.sample_interval=0.1",
            "--out",
        ])
        .arg(tmp.path().join("out"))
        .arg("--vtk")
        .arg(&vtk)
        .status()
        .unwrap();
    assert!(status.success());
    let pvd = std::fs::read_to_string(vtk.join("states.pvd")).unwrap();
    well_formed(&pvd).unwrap();
    let files: Vec<&str> = pvd
        .match_indices("file=\"")
        .map(|(i, _)| {
            let s = &pvd[i + 6..];
            &s[..s.find('"').unwrap()]
        })
        .collect();
    let system = std::fs::read_to_string(tmp.path().join("out/system.csv")).unwrap();
    let samples = system.lines().count() - 1;
    assert_eq!(files.len(), samples, "one .vtp per sample");
    let rows: Vec<Vec<String>> = system
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    for (k, f) in files.iter().enumerate() {
        let xml = std::fs::read_to_string(vtk.join(f)).unwrap();
        well_formed(&xml).unwrap();
        let (points, lines, polys) = (
            attr(&xml, "NumberOfPoints"),
            attr(&xml, "NumberOfLines"),
            attr(&xml, "NumberOfPolys"),
        );
        assert_eq!(polys, 4);
        assert_eq!(points.to_string(), rows[k][5], "node count of sample {k}");
        assert_eq!(array(&xml, "velocity").len(), 3 * points);
        assert_eq!(array(&xml, "tension").len(), lines + polys);
        let offsets = array(&xml, "offsets");
        assert_eq!(offsets.len(), lines, "line offsets");
        assert!(
            array(&xml, "tension")[..lines]
                .iter()
                .all(|g| g.is_finite() && *g > 0.0)
        );
    }
}
