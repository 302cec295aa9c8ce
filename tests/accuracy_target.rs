//! `integrator: (accuracy: Some(0.01))` instead of a dt: validation, and the
//! resolved setting keeps the Eq. 5 speed within 1 % of the paper's explicit
//! dt = 1e-4 on the same mesh (the mesh error is separate and common to both).

use cellflow::run::check::{Measured, measure};
use cellflow::run::headless::{RunOptions, run_scene};
use cellflow::scene::{Reference, parse};

const SCENE: &str = include_str!("../scenes/fig2a_round_cell.ron");

fn with_integrator(integrator: &str) -> String {
    SCENE.replace("integrator: (dt: 1e-4, method: Explicit),", integrator)
}

fn speed(src: &str) -> (f64, u64) {
    let scene = parse(src, "fig2a").unwrap();
    let report = run_scene(&scene, &RunOptions::default()).unwrap();
    assert_eq!(report.summary.error, None);
    let Measured::Speed { measured, .. } = measure(&scene, &report, Reference::Eq5).unwrap() else {
        panic!("Eq. 5 is a speed")
    };
    (measured, report.summary.steps)
}

#[test]
fn accuracy_target_resolves_and_meets_it_on_eq5() {
    let src = with_integrator("integrator: (accuracy: Some(0.01)),");
    assert!(src.contains("accuracy: Some(0.01)"));
    let (target, steps) = speed(&src);
    let (reference, ref_steps) = speed(SCENE);
    let err = target / reference - 1.0;
    assert!(
        err.abs() < 0.01,
        "accuracy 0.01: speed {target:.5} vs dt 1e-4 {reference:.5} ({:+.2} %)",
        100.0 * err
    );
    assert!(
        steps < ref_steps,
        "{steps} steps vs {ref_steps}: no cheaper"
    );
}

#[test]
fn accuracy_target_is_validated() {
    for bad in ["0.0", "1.0", "-0.1", "2.0"] {
        let src = with_integrator(&format!("integrator: (accuracy: Some({bad})),"));
        let e = parse(&src, "fig2a").unwrap_err().to_string();
        assert!(e.contains("integrator.accuracy"), "{bad}: {e}");
    }
    let both = with_integrator("integrator: (dt: 1e-3, accuracy: Some(0.01)),");
    let e = parse(&both, "fig2a").unwrap_err().to_string();
    assert!(e.contains("cannot be combined"), "{e}");
    let implicit = with_integrator("integrator: (method: Implicit, accuracy: Some(0.01)),");
    assert!(parse(&implicit, "fig2a").is_err());
}

#[test]
fn accuracy_target_round_trips_and_resolves_per_scene_type() {
    let src = with_integrator("integrator: (accuracy: Some(0.1)),");
    let scene = parse(&src, "fig2a").unwrap();
    let text = ron::ser::to_string_pretty(&scene, Default::default()).unwrap();
    assert!(text.contains("accuracy: Some(0.1)"), "{text}");
    let resolved = scene.integrator.resolve(&scene);
    assert_eq!(resolved.accuracy, None);
    assert_ne!(resolved, cellflow::scene::Integrator::default());
    // Without a target the integrator is used as written.
    let plain = parse(SCENE, "fig2a").unwrap();
    assert_eq!(plain.integrator.resolve(&plain), plain.integrator);
    // A tighter target resolves to a setting at least as fine (here: the
    // 0.1 % setting with its tolerance scaled down).
    let tight = parse(
        &with_integrator("integrator: (accuracy: Some(0.0001)),"),
        "fig2a",
    )
    .unwrap();
    let r = tight.integrator.resolve(&tight);
    let finest = parse(
        &with_integrator("integrator: (accuracy: Some(0.001)),"),
        "fig2a",
    )
    .unwrap();
    let f = finest.integrator.resolve(&finest);
    assert_eq!(r.method, f.method);
    assert!(r.dt <= f.dt);
    assert!(r.tolerance.unwrap_or(0.0) <= f.tolerance.unwrap_or(0.0) * 0.1 + 1e-15);
}
