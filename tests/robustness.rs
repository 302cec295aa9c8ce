//! What bad input and faults get (docs/robustness.md): located errors instead
//! of hangs, aborts and silent successes; a run stopped by a signal, a full
//! disk or a diverging mesh keeps its outputs whole; a stopped run continues
//! as if it had never stopped; the same scene writes the same bytes.

use cellflow::run::headless::{RunError, RunOptions, RunReport, run_scene};
use cellflow::run::stop::StopRequest;
use cellflow::scene::{Scene, default_scene, load, parse};
use cellflow::simulation::Simulation;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn cellflow() -> Command {
    Command::new(env!("CARGO_BIN_EXE_cellflow"))
}

fn scene_file(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(name)
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// A cluster scene with `geometry` in place of the default's.
fn cluster_scene(geometry: &str) -> String {
    format!(
        "(version: 1, name: \"g\", params: (a0: 3.141592653589793), remesh: None, \
         integrator: (dt: 1e-3), run: (t_end: 0.01, sample_interval: 0.01), geometry: {geometry})"
    )
}

#[test]
fn a_huge_lloyd_relaxation_is_refused_at_once() {
    let started = Instant::now();
    let e = parse(
        &cluster_scene(
            "Cluster(cells: 10, segment_length: 0.2, layout: Voronoi(seed: 1, relax: 4000000000))",
        ),
        "relax.ron",
    )
    .and_then(|s| s.build().map(|_| ()))
    .unwrap_err();
    assert_eq!(e.path, "geometry.layout.relax", "{e}");
    assert!(e.help.is_some(), "{e}");
    assert!(started.elapsed() < Duration::from_secs(5));
}

#[test]
fn a_settled_lloyd_relaxation_stops_early() {
    // 50 000 Lloyd steps of 10 cells would take about 25 s; the layout
    // settles within a few hundred, where the relaxation stops: the same
    // cells as after 2000 steps, in a fraction of the time.
    let build = |relax: u32| {
        let src = cluster_scene(&format!(
            "Cluster(cells: 10, segment_length: 0.2, layout: Voronoi(seed: 3, relax: {relax}))"
        ));
        parse(&src, "settles.ron").unwrap().build().unwrap().nodes
    };
    let started = Instant::now();
    let long = build(50_000);
    let took = started.elapsed();
    assert!(took < Duration::from_secs(5), "{took:?}");
    assert_eq!(long, build(2000));
}

#[test]
fn a_cluster_of_too_many_nodes_is_refused_before_it_is_made() {
    for geometry in [
        "Cluster(cells: 4, segment_length: 1e-9, layout: Sectors)",
        "Cluster(cells: 10000, segment_length: 1e-3, layout: Rings(inner: 3))",
    ] {
        let e = parse(&cluster_scene(geometry), "tiny.ron")
            .and_then(|s| s.build().map(|_| ()))
            .unwrap_err();
        assert_eq!(e.path, "geometry.segment_length", "{e}");
        assert!(e.message.contains("nodes"), "{e}");
        assert!(e.help.as_deref().unwrap_or("").contains("at least"), "{e}");
    }
}

#[test]
fn a_mesh_far_finer_than_the_contact_range_is_refused_unless_contact_is_off() {
    let started = Instant::now();
    let fine = "Cluster(cells: 2, segment_length: 4e-4, layout: Sectors)";
    let e = parse(&cluster_scene(fine), "fine.ron")
        .and_then(|s| s.build().map(|_| ()))
        .unwrap_err();
    assert_eq!(e.path, "geometry.segment_length", "{e}");
    assert!(
        e.help
            .as_deref()
            .unwrap_or("")
            .contains("contact.range = 0"),
        "{e}"
    );
    assert!(started.elapsed() < Duration::from_secs(5));
    let off = cluster_scene(fine).replace("geometry:", "contact: (range: 0.0), geometry:");
    parse(&off, "off.ron").unwrap().build().unwrap();
}

#[test]
fn a_huge_force_stops_the_run_at_its_first_step() {
    // One cell's tension anisotropy of 4e9 throws its nodes far in one step;
    // remeshing them would make millions of nodes.
    let text = std::fs::read_to_string(scene_file("sheet_leaders.ron")).unwrap();
    let huge = text.replace(
        "(id: 45, tension: Polar(gamma0: 1.0, a: 0.6))",
        "(id: 45, tension: Polar(gamma0: 1.0, a: 4294967295))",
    );
    assert_ne!(huge, text);
    let dir = tempfile::tempdir().unwrap();
    let started = Instant::now();
    let report = run_scene(
        &parse(&huge, "huge.ron").unwrap(),
        &RunOptions {
            out: Some(dir.path().to_path_buf()),
            ..Default::default()
        },
    )
    .unwrap();
    let error = report.summary.error.expect("the run stops");
    assert!(
        report.summary.steps <= 2,
        "{} steps: {error}",
        report.summary.steps
    );
    assert!(error.contains("remeshing would add"), "{error}");
    assert!(started.elapsed() < Duration::from_secs(60));
}

#[test]
fn a_sample_interval_below_the_clock_s_resolution_samples_every_step() {
    let mut scene = default_scene();
    scene.run.sample_interval = 1e-300;
    let mut sim = Simulation::from_scene(&scene).unwrap();
    for _ in 0..5 {
        sim.step().unwrap();
    }
    assert_eq!(sim.recorder().system.len(), 5);
}

#[test]
fn a_run_that_would_take_no_step_is_an_error() {
    let mut scene = default_scene();
    scene.integrator.dt = 1e300;
    let e = scene.validate().unwrap_err();
    assert_eq!(e.path, "integrator.dt", "{e}");
    // The implicit method too.
    scene.integrator.method = cellflow::solver::Method::Implicit;
    assert_eq!(scene.validate().unwrap_err().path, "integrator.dt");
    // A run of length zero writes the initial state and is valid.
    scene.run.t_end = scene.run.start_time;
    scene.validate().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let report = report_into(&scene, dir.path());
    assert_eq!(report.summary.steps, 0);
    assert!(dir.path().join("final.ron").exists());
}

#[test]
fn a_byte_order_mark_is_read_past() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bom.ron");
    let mut bytes = "\u{FEFF}".as_bytes().to_vec();
    bytes.extend(std::fs::read(scene_file("fig2a_round_cell.ron")).unwrap());
    std::fs::write(&path, bytes).unwrap();
    let with_mark = load(&path).unwrap();
    assert_eq!(
        with_mark,
        load(&scene_file("fig2a_round_cell.ron")).unwrap()
    );
    // Errors after it are where they are without it.
    let faulty = "(version: 1,\n nme: \"x\")";
    std::fs::write(&path, format!("\u{FEFF}{faulty}")).unwrap();
    let e = load(&path).unwrap_err();
    assert_eq!((e.line, e.col), (2, 2), "{e}");
    assert_eq!(e.path, "nme", "{e}");
}

/// Every row of a CSV file has the header's number of fields, and the file
/// ends on a whole row.
fn assert_whole_rows(path: &Path) -> usize {
    let text = std::fs::read_to_string(path).unwrap();
    assert!(text.ends_with('\n'), "{} ends mid-row", path.display());
    let mut lines = text.lines();
    let fields = lines.next().expect("a header").split(',').count();
    let mut rows = 0;
    for line in lines {
        assert_eq!(
            line.split(',').count(),
            fields,
            "{}: {line}",
            path.display()
        );
        rows += 1;
    }
    rows
}

const CSV_FILES: [&str; 4] = ["timeseries.csv", "clusters.csv", "system.csv", "events.csv"];

#[test]
fn a_stop_request_ends_the_run_with_its_outputs_whole() {
    let dir = tempfile::tempdir().unwrap();
    let stop = StopRequest::default();
    let mut scene = default_scene();
    scene.run.t_end = 1000.0;
    stop.request();
    let report = run_scene(
        &scene,
        &RunOptions {
            out: Some(dir.path().to_path_buf()),
            stop: Some(stop),
            ..Default::default()
        },
    )
    .unwrap();
    assert!(report.summary.interrupted);
    assert!(report.summary.error.is_none());
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["interrupted"], true);
    for f in CSV_FILES {
        assert_whole_rows(&dir.path().join(f));
    }
    // The state continues to the run's own end.
    let resumed = load(&dir.path().join("final.ron")).unwrap();
    assert_eq!(resumed.run.t_end, 1000.0);
    assert!(resumed.resume.is_some());
}

/// Runs `scene` into `dir` with the default options.
fn report_into(scene: &Scene, dir: &Path) -> RunReport {
    run_scene(
        scene,
        &RunOptions {
            out: Some(dir.to_path_buf()),
            ..Default::default()
        },
    )
    .unwrap()
}

/// Runs `scene` into `dir` and returns the final state.
fn run_into(scene: &Scene, dir: &Path) -> Scene {
    let report = report_into(scene, dir);
    assert_eq!(report.summary.error, None);
    load(&dir.join("final.ron")).unwrap()
}

/// A run split at `split` and continued from its `final.ron` ends in the
/// state of the run that was never split, to the last bit. Returns the
/// steps remeshing edited in each half.
fn assert_split_run_matches(mut scene: Scene, split: f64) -> (u64, u64) {
    let t_end = scene.run.t_end;
    let whole_dir = tempfile::tempdir().unwrap();
    let whole = run_into(&scene, whole_dir.path());
    let first_dir = tempfile::tempdir().unwrap();
    scene.run.t_end = split;
    let mut middle = run_into(&scene, first_dir.path());
    middle.run.t_end = t_end;
    let second_dir = tempfile::tempdir().unwrap();
    let end = run_into(&middle, second_dir.path());
    assert_eq!(
        end.geometry, whole.geometry,
        "{}: positions differ",
        scene.name
    );
    assert_eq!(end.cells, whole.cells, "{}: polarities differ", scene.name);
    assert_eq!(
        end.resume, whole.resume,
        "{}: run state differs",
        scene.name
    );
    assert_eq!(end.run.start_time, whole.run.start_time);
    // The second half's samples are the uninterrupted run's.
    let rows = |dir: &Path, from: f64| -> Vec<String> {
        std::fs::read_to_string(dir.join("timeseries.csv"))
            .unwrap()
            .lines()
            .skip(1)
            .filter(|l| l.split(',').next().unwrap().parse::<f64>().unwrap() > from)
            .map(str::to_string)
            .collect()
    };
    assert_eq!(
        rows(second_dir.path(), split),
        rows(whole_dir.path(), split)
    );
    let edited = |dir: &Path| {
        let summary: serde_json::Value =
            serde_json::from_slice(&std::fs::read(dir.join("summary.json")).unwrap()).unwrap();
        summary["remesh"]["edited_steps"].as_u64().unwrap()
    };
    (edited(first_dir.path()), edited(second_dir.path()))
}

#[test]
fn a_run_continued_from_its_final_state_is_the_run_never_stopped() {
    // The polarity noise draws from the random stream every step, and
    // remeshing edits the mesh before and after the split.
    let text = std::fs::read_to_string(scene_file("velocity_alignment.ron")).unwrap();
    let mut noisy = parse(&text.replace("noise: 0.0", "noise: 0.05"), "noisy.ron").unwrap();
    noisy.run.t_end = 2.0;
    noisy.run.sample_interval = 0.1;
    let edits = assert_split_run_matches(noisy, 1.0);
    assert!(edits.0 > 0 && edits.1 > 0, "remesh edits {edits:?}");
    // An adaptive step carries its step size over.
    let mut adaptive = load(&scene_file("fig2a_round_cell.ron")).unwrap();
    adaptive.integrator.tolerance = Some(1e-4);
    adaptive.integrator.dt = 1e-3;
    adaptive.run.t_end = 1.0;
    assert_split_run_matches(adaptive, 0.5);
}

#[test]
fn time_is_exact_for_a_fixed_step() {
    let mut scene = default_scene();
    scene.run.t_end = 1.0;
    scene.run.sample_interval = 0.1;
    let dir = tempfile::tempdir().unwrap();
    let report = report_into(&scene, dir.path());
    assert_eq!(report.summary.final_time, 1.0);
    let text = std::fs::read_to_string(dir.path().join("system.csv")).unwrap();
    let times: Vec<&str> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    let expected: Vec<String> = (1..=10)
        .map(|k| cellflow::run::output::format_time(k as f64 / 10.0, 1))
        .collect();
    assert_eq!(times, expected);
}

#[test]
fn samples_leave_memory_once_written() {
    let dir = tempfile::tempdir().unwrap();
    let mut scene = default_scene();
    scene.run.t_end = 2.0;
    scene.run.sample_interval = 0.01;
    let report = report_into(&scene, dir.path());
    assert!(report.simulation.recorder().cells.is_empty());
    assert_eq!(assert_whole_rows(&dir.path().join("system.csv")), 200);
    // Without an output directory the report keeps them.
    let kept = run_scene(&scene, &RunOptions::default()).unwrap();
    assert_eq!(kept.simulation.recorder().system.len(), 200);
    assert_eq!(kept.summary.clusters, report.summary.clusters);
}

#[test]
fn a_run_that_would_write_too_much_is_refused_with_a_sample_interval_that_fits() {
    let mut scene = default_scene();
    scene.run.t_end = 1000.0;
    scene.run.sample_interval = 1e-4;
    let dir = tempfile::tempdir().unwrap();
    let e = run_scene(
        &scene,
        &RunOptions {
            out: Some(dir.path().to_path_buf()),
            ..Default::default()
        },
    )
    .err()
    .expect("refused");
    let RunError::OutputTooLarge {
        expected,
        limit,
        suggested_interval,
        ..
    } = e
    else {
        panic!("{e}")
    };
    assert!(expected > limit);
    // The suggested interval fits under the limit.
    scene.run.sample_interval = suggested_interval;
    run_scene(
        &scene,
        &RunOptions {
            out: Some(dir.path().to_path_buf()),
            max_steps: Some(1),
            ..Default::default()
        },
    )
    .unwrap();
}

#[test]
fn the_output_estimate_is_within_a_factor_two_of_the_output() {
    let dir = tempfile::tempdir().unwrap();
    let mut scene = load(&scene_file("fig4_cluster_n10.ron")).unwrap();
    scene.run.t_end = 0.5;
    scene.run.sample_interval = 0.01;
    run_into(&scene, dir.path());
    let written: u64 = CSV_FILES
        .iter()
        .map(|f| std::fs::metadata(dir.path().join(f)).unwrap().len())
        .sum();
    // A limit just below the estimate refuses the run, and the estimate is
    // honest: between the output and twice it.
    let e = run_scene(
        &scene,
        &RunOptions {
            out: Some(dir.path().to_path_buf()),
            max_output_bytes: Some(1),
            ..Default::default()
        },
    )
    .err()
    .unwrap();
    let RunError::OutputTooLarge { expected, .. } = e else {
        panic!("{e}")
    };
    assert!(
        expected >= written && expected <= 2 * written,
        "estimate {expected} for {written} bytes"
    );
}

#[test]
fn a_diverging_mesh_stops_the_run_within_a_few_steps() {
    let dir = tempfile::tempdir().unwrap();
    let mut scene = load(&scene_file("fig4_cluster_n4.ron")).unwrap();
    scene.integrator.dt = 0.0187;
    let started = Instant::now();
    let report = report_into(&scene, dir.path());
    let error = report.summary.error.expect("the run stops");
    assert!(
        report.summary.steps < 30,
        "{} steps: {error}",
        report.summary.steps
    );
    assert!(error.contains("dt"), "the remedy: {error}");
    assert!(started.elapsed() < Duration::from_secs(30));
}

#[test]
fn the_same_scene_writes_the_same_bytes() {
    let run = |dir: &Path| {
        let status = cellflow()
            .args(["run", "scenes/contact_head_on.ron", "--t-end", "6", "--out"])
            .arg(dir)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .unwrap();
        assert!(status.status.success(), "{}", text(&status));
    };
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    run(a.path());
    run(b.path());
    for f in CSV_FILES.iter().chain(&["final.ron"]) {
        assert_eq!(
            std::fs::read(a.path().join(f)).unwrap(),
            std::fs::read(b.path().join(f)).unwrap(),
            "{f} differs"
        );
    }
    let summary = |dir: &Path| {
        let mut v: serde_json::Value =
            serde_json::from_slice(&std::fs::read(dir.join("summary.json")).unwrap()).unwrap();
        v["wall_time_s"] = serde_json::Value::Null;
        v
    };
    assert_eq!(summary(a.path()), summary(b.path()));
}

/// `cellflow run` of a long scene into a fresh directory, started.
fn long_run(out: &Path) -> std::process::Child {
    cellflow()
        .args(["run", "--t-end", "100000", "--out"])
        .arg(out)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap()
}

/// Waits until the run has written samples.
fn wait_for_samples(out: &Path) {
    let started = Instant::now();
    while std::fs::read_to_string(out.join("system.csv")).map_or(true, |t| t.lines().count() < 3) {
        assert!(started.elapsed() < Duration::from_secs(60), "no samples");
        std::thread::sleep(Duration::from_millis(100));
    }
}

#[test]
fn ctrl_c_finishes_the_step_and_writes_the_state() {
    for signal in ["-INT", "-TERM"] {
        let dir = tempfile::tempdir().unwrap();
        let child = long_run(dir.path());
        wait_for_samples(dir.path());
        let kill = Command::new("kill")
            .args([signal, &child.id().to_string()])
            .status()
            .unwrap();
        assert!(kill.success());
        let output = child.wait_with_output().unwrap();
        assert_eq!(output.status.code(), Some(130), "{}", text(&output));
        assert!(text(&output).contains("final.ron"), "{}", text(&output));
        let summary: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.path().join("summary.json")).unwrap(),
        )
        .unwrap();
        assert_eq!(summary["interrupted"], true);
        let state = load(&dir.path().join("final.ron")).unwrap();
        assert!(state.run.start_time > 0.0);
        assert_eq!(state.run.t_end, 100000.0);
        for f in CSV_FILES {
            assert_whole_rows(&dir.path().join(f));
        }
        Simulation::from_scene(&state).unwrap();
    }
}

#[test]
fn a_full_disk_stops_the_run_at_the_first_failed_write() {
    // A file-size limit of 64 kB stands for a disk that fills up.
    let dir = tempfile::tempdir().unwrap();
    let started = Instant::now();
    let output = Command::new("bash")
        .arg("-c")
        .arg(format!(
            "ulimit -f 64 && exec '{}' run --t-end 100000 --out '{}'",
            env!("CARGO_BIN_EXE_cellflow"),
            dir.path().display()
        ))
        .output()
        .unwrap();
    let said = text(&output);
    assert_eq!(output.status.code(), Some(2), "{said}");
    assert!(said.contains("timeseries.csv"), "names the file: {said}");
    assert!(said.contains("too large"), "the OS error: {said}");
    assert!(started.elapsed() < Duration::from_secs(60));
    for f in CSV_FILES {
        assert_whole_rows(&dir.path().join(f));
    }
    // The small files are whole or absent.
    if let Ok(json) = std::fs::read_to_string(dir.path().join("summary.json")) {
        serde_json::from_str::<serde_json::Value>(&json).unwrap();
    }
    if dir.path().join("final.ron").exists() {
        load(&dir.path().join("final.ron")).unwrap();
    }
}

#[test]
fn command_line_errors_name_what_was_given() {
    let run = |args: &[&str]| {
        let o = cellflow().args(args).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{}", text(&o));
        text(&o)
    };
    let nan = run(&["run", "scenes/fig2a_round_cell.ron", "--t-end", "NaN"]);
    assert!(nan.contains("--t-end NaN"), "{nan}");
    assert!(!nan.contains("--set"), "{nan}");
    let negative = run(&["run", "--t-end", "-1"]);
    assert!(negative.contains("t_end"), "{negative}");
    assert!(!negative.contains("'-- -1'"), "{negative}");
    let set = run(&["run", "--set", "params.zeta=1"]);
    assert_eq!(set.matches("--set").count(), 1, "{set}");
    let out = run(&["run", "--t-end", "0.01", "--out", "/proc/cellflow"]);
    assert!(out.contains("help:"), "{out}");
}

#[test]
fn an_interrupted_sweep_counts_no_run_as_done() {
    use cellflow::sweep::{RunnerOptions, Shard, SweepError, SweepSpec, run_jobs};
    let dir = tempfile::tempdir().unwrap();
    let spec = SweepSpec::parse(&format!(
        "(name: \"s\", base: \"{}\", t_end: Some(0.05), grid: [(path: \"params.mu\", values: [0.0, 0.1])])",
        scene_file("fig2a_round_cell.ron").display()
    ))
    .unwrap();
    let stop = StopRequest::default();
    stop.request();
    let opts = RunnerOptions {
        out: dir.path().to_path_buf(),
        shard: Shard::ALL,
        threads: Some(1),
        progress: false,
        stop: Some(stop),
    };
    let e = run_jobs(&spec.jobs().unwrap(), &spec.swept_paths(), &opts).unwrap_err();
    assert!(
        matches!(
            e,
            SweepError::Interrupted {
                finished: 0,
                total: 2
            }
        ),
        "{e}"
    );
    // No run left a row that a later call would take as done.
    let rows = walk(dir.path())
        .into_iter()
        .filter(|p| p.ends_with("row.csv"))
        .count();
    assert_eq!(rows, 0);
}

fn walk(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let p = e.path();
        if p.is_dir() {
            out.extend(walk(&p));
        } else {
            out.push(p);
        }
    }
    out
}
