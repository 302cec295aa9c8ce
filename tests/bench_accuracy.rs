//! The quick path of `cellflow bench accuracy`: one CSV row per (scene,
//! setting), and the implicit method stays accurate on Eq. 5 at a dt where
//! explicit Euler fails.

use cellflow::bench::accuracy::{self, Config, Problem, Scheme};

#[test]
fn quick_bench_rows_and_implicit_where_explicit_fails() {
    let settings = accuracy::settings(true);
    let rows = accuracy::run(&settings, &Config::new(true), |_| {});
    // Fig. 1C gives two rows per setting (Lambert W and the N-gon ODE).
    let expected: usize = settings
        .iter()
        .map(|s| match s.problem {
            Problem::ShrinkingCircle => 2,
            _ => 1,
        })
        .sum();
    assert_eq!(rows.len(), expected);
    let csv = accuracy::csv(&rows);
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), expected + 1, "{csv}");
    assert!(lines[0].starts_with("scene,method,dt_or_tolerance,mesh,error,"));
    for (line, row) in lines[1..].iter().zip(&rows) {
        assert!(line.starts_with(&format!("{},{},", row.scene, row.setting.scheme.name())));
        assert!(line.contains(&format!(",{},", row.status())), "{line}");
    }
    // A dt where explicit Euler fails on Eq. 5 ...
    let eq5 = |scheme: Scheme, dt: f64| {
        rows.iter()
            .find(|r| r.scene == "eq5" && r.setting.scheme == scheme && r.setting.step == dt)
            .unwrap_or_else(|| panic!("no eq5 row for {scheme:?} at {dt}"))
    };
    let dt = rows
        .iter()
        .filter(|r| r.scene == "eq5" && r.setting.scheme == Scheme::Explicit)
        .find(|r| r.status() == "failed")
        .map(|r| r.setting.step)
        .expect("explicit Euler fails at some dt of the quick grid");
    // ... where the implicit method is within 2 % of the paper's dt = 1e-4
    // (the mesh error of about -2 % is common to both and left out).
    let implicit = eq5(Scheme::Implicit, dt);
    assert!(implicit.ok(), "{:?}", implicit.failure);
    assert!(
        implicit.error_vs_ref.abs() < 0.02,
        "implicit at dt {dt}: {:+.2} % against explicit dt 1e-4",
        100.0 * implicit.error_vs_ref
    );
    assert!(eq5(Scheme::Explicit, 1e-4).ok());
    // The charts and the Markdown summary are written: one per scene, plus a
    // time-stepping chart for each scene with a formula (Eq. 5, Eq. 6).
    let dir = tempfile::tempdir().unwrap();
    let stems = accuracy::charts(&rows, dir.path()).unwrap();
    assert_eq!(stems.len(), 6, "{stems:?}");
    assert!(
        stems.contains(&"accuracy_eq5_time".to_string()),
        "{stems:?}"
    );
    for s in &stems {
        assert!(dir.path().join(format!("{s}.svg")).exists());
        assert!(dir.path().join(format!("{s}.png")).exists());
    }
    assert!(accuracy::markdown(&rows).contains("| eq5 |"));
}
