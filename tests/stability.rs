//! Stability where methods fail: explicit Euler just above its limit is
//! detected and stopped (blow-up, or the bounded zig-zag bending produces),
//! the run-time limit estimate agrees with the closed forms and with what
//! actually fails, and the implicit method at that dt stays stable and accurate.

mod common;

use cellflow::scene::Scene;
use cellflow::simulation::Simulation;
use cellflow::solver::Method;
use common::scene;

fn with(mut s: Scene, method: Method, dt: f64) -> Simulation {
    s.integrator.method = method;
    s.integrator.dt = dt;
    Simulation::from_scene(&s).unwrap()
}

/// Runs to `t_end`; Err carries the guard's message.
fn run(sim: &mut Simulation, t_end: f64) -> Result<f64, String> {
    let x0 = sim.packed().state.cells.centroid[0].x;
    sim.run_until(t_end, |_| {}).map_err(|e| e.to_string())?;
    Ok((sim.packed().state.cells.centroid[0].x - x0) / t_end)
}

#[test]
fn limit_estimate_agrees_with_closed_forms_and_with_failure() {
    let base = scene("fig2a_round_cell.ron");
    let limit = with(base.clone(), Method::Explicit, 1e-4).explicit_limit();
    println!("{limit:?}");
    // At the start the area term binds (K L / eta), as power iteration finds;
    // once segments shrink towards l_short the tension term (12 gamma / (eta l^2))
    // takes over: the worst case the run can reach.
    let ratio = limit.power_iteration / limit.closed_form();
    assert!(
        (0.7..1.5).contains(&ratio),
        "power {} vs closed forms {}",
        limit.power_iteration,
        limit.closed_form()
    );
    assert!(limit.worst_case < limit.power_iteration);
    let below = run(
        &mut with(base.clone(), Method::Explicit, 0.8 * limit.worst_case),
        10.0,
    );
    assert!(
        below.is_ok(),
        "0.8 x the worst-case limit should run: {below:?}"
    );
    let above = run(
        &mut with(base, Method::Explicit, 1.3 * limit.power_iteration),
        2.0,
    );
    let message = above.expect_err("1.3 x limit must be detected");
    assert!(message.contains("stability limit"), "{message}");
    assert!(
        message.contains("Implicit"),
        "the message says what to change: {message}"
    );
}

#[test]
fn implicit_at_the_failing_dt_is_stable_and_accurate() {
    let base = scene("fig2a_round_cell.ron");
    let dt_limit = with(base.clone(), Method::Explicit, 1e-4)
        .explicit_limit()
        .power_iteration;
    let reference = run(&mut with(base.clone(), Method::Explicit, 1e-4), 6.0).unwrap();
    let implicit = run(&mut with(base, Method::Implicit, 1.3 * dt_limit), 6.0).unwrap();
    println!(
        "reference {reference:.5}, implicit at {:.2e}: {implicit:.5}",
        1.3 * dt_limit
    );
    assert!((implicit / reference - 1.0).abs() < 0.01);
}

#[test]
fn bending_zig_zag_is_detected_and_implicit_handles_it() {
    // The elongated cell has kappa = 0.1 and short segments: its explicit
    // limit comes from bending, far below the tension limit.
    let base = scene("fig2d_elongated_cell.ron");
    let limit = with(base.clone(), Method::Explicit, 1e-4).explicit_limit();
    println!("{limit:?}");
    let closed = |term: &str| limit.closed_forms[term];
    assert!(
        closed("bending") < closed("tension"),
        "bending binds: {limit:?}"
    );
    let dt = 1.5 * limit.power_iteration;
    let explicit = run(&mut with(base.clone(), Method::Explicit, dt), 1.0);
    let message = explicit.expect_err("explicit above the bending limit must be detected");
    assert!(
        message.contains("stability limit") || message.contains("inside out"),
        "{message}"
    );
    let reference = run(&mut with(base.clone(), Method::Explicit, 1e-4), 3.0).unwrap();
    let implicit = run(&mut with(base, Method::Implicit, dt), 3.0).unwrap();
    println!("reference {reference:.5}, implicit at {dt:.2e}: {implicit:.5}");
    assert!(
        (implicit / reference - 1.0).abs() < 0.05,
        "implicit {implicit} vs {reference}"
    );
}

#[test]
fn adaptive_stepping_meets_its_tolerance_and_takes_larger_steps() {
    let mut s = scene("fig2a_round_cell.ron");
    s.integrator.method = Method::Implicit;
    s.integrator.tolerance = Some(1e-5);
    s.integrator.dt = 1e-3;
    let mut adaptive = Simulation::from_scene(&s).unwrap();
    let v = run(&mut adaptive, 6.0).unwrap();
    let reference = run(
        &mut with(scene("fig2a_round_cell.ron"), Method::Explicit, 1e-4),
        6.0,
    )
    .unwrap();
    let steps = adaptive.steps();
    println!("adaptive: {steps} steps, speed {v:.5} vs {reference:.5}");
    assert!(steps < 60_000 / 10, "adaptive took {steps} steps");
    assert!((v / reference - 1.0).abs() < 0.01);
}

#[test]
fn implicit_with_walls_stays_bounded_at_large_dt() {
    // The wall potential is piecewise linear; without its smoothed stiffness in
    // the implicit operator a large step throws nodes across the wall and the
    // mesh grows without bound.
    let base = scene("fig3a_walls.ron");
    let reference = run(&mut with(base.clone(), Method::Explicit, 1e-4), 4.0).unwrap();
    for dt in [1e-2, 3e-2] {
        let mut sim = with(base.clone(), Method::Implicit, dt);
        let v = run(&mut sim, 4.0).unwrap();
        let nodes = sim.packed().state.pos.len();
        println!("walls, implicit dt {dt}: speed {v:.4} vs {reference:.4}, {nodes} nodes");
        assert!(nodes < 200, "the mesh stays bounded: {nodes} nodes");
        assert!((v / reference - 1.0).abs() < 0.15);
    }
}

#[test]
fn remesh_churn_above_the_limit_is_detected() {
    // Explicit Euler at 6x the limit on the half mesh of the walls scene: the
    // nodes oscillate, and remeshing splits and collapses a third of the
    // segments every step, replacing the nodes before their velocities can be
    // seen to reverse. Without the churn guard this ran to t = 20 at a
    // speed of -0.047 (Eq. 6: +0.338).
    let mut half = scene("fig3a_walls.ron");
    if let cellflow::scene::Geometry::Stadium { segment_length, .. } = &mut half.geometry {
        *segment_length *= 0.5;
    }
    let remesh = half.remesh.as_mut().expect("the walls scene remeshes");
    remesh.l_long *= 0.5;
    remesh.l_short *= 0.5;
    // With contact handling on, the oscillating surface also meets itself
    // and the repulsion (explicit, its own limit exceeded too) throws the
    // nodes apart: the mesh grows by more than half in step after step
    // (100 to 405 nodes by step 34), which the growth guard stops there
    // instead of letting remeshing split it without bound.
    let err = run(&mut with(half.clone(), Method::Explicit, 3e-3), 20.0).unwrap_err();
    assert!(err.contains("the positions are diverging"), "{err}");
    assert!(err.contains("reduce dt"), "{err}");
    // The churn guard, on the oscillation alone (contact off).
    let mut no_contact = half.clone();
    no_contact.contact.range = 0.0;
    let err = run(&mut with(no_contact, Method::Explicit, 3e-3), 20.0).unwrap_err();
    assert!(err.contains("remeshing edited the mesh"), "{err}");
    assert!(err.contains("reduce dt"), "{err}");
    // Below the limit the same mesh runs without tripping it.
    let v = run(&mut with(half, Method::Explicit, 3e-4), 4.0).unwrap();
    assert!(v > 0.3, "speed {v}");
}
