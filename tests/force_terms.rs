//! Force terms added from outside the crate through `ForceTerm`: their
//! forces move the cells as the analytics say, with every integrator; a term
//! that gives its stiffness is treated implicitly (and enters the stability
//! estimate), one that does not is left explicit.

use cellflow::prelude::*;

/// A uniform force per unit length of membrane (examples/custom_force.rs).
struct TractionField(DVec2);

impl ForceTerm for TractionField {
    fn name(&self) -> &'static str {
        "traction"
    }

    fn is_used(&self, _state: &Packed) -> bool {
        self.0 != DVec2::ZERO
    }

    fn add_forces(&self, state: &Packed, forces: &mut [DVec2]) -> f64 {
        for (s, &[a, b]) in state.topo.segments.iter().enumerate() {
            let f = 0.5 * state.segs.length[s] * self.0;
            forces[a as usize] += f;
            forces[b as usize] += f;
        }
        0.0
    }

    fn is_potential(&self) -> bool {
        false
    }
}

/// Every node tied to where it started by a spring k: U = k/2 sum |r - r0|^2,
/// whose Hessian is k I on each node's diagonal block. With `stiff` false
/// it keeps that to itself, and the implicit step treats it explicitly.
struct Tether {
    anchors: Vec<DVec2>,
    k: f64,
    stiff: bool,
}

impl ForceTerm for Tether {
    fn name(&self) -> &'static str {
        "tether"
    }

    fn is_used(&self, _state: &Packed) -> bool {
        true
    }

    fn add_forces(&self, state: &Packed, forces: &mut [DVec2]) -> f64 {
        let mut energy = 0.0;
        for ((f, p), anchor) in forces.iter_mut().zip(&state.pos).zip(&self.anchors) {
            let d = *p - *anchor;
            *f -= self.k * d;
            energy += 0.5 * self.k * d.length_squared();
        }
        energy
    }

    fn add_stiffness(&self, state: &Packed, sink: &mut dyn StiffnessSink) {
        if self.stiff {
            for i in 0..state.pos.len() as u32 {
                sink.node(i, glam::DMat2::from_diagonal(DVec2::splat(self.k)));
            }
        }
    }

    /// 2 / (3 k / (eta l)): the zig-zag mode of a chain whose consistent
    /// friction matrix has its smallest eigenvalue eta l / 3.
    fn stability_limit(&self, _state: &Packed, scale: LimitScale) -> Option<f64> {
        limit_of_rate(3.0 * self.k / (scale.eta * scale.length))
    }
}

/// One round cell of constant tension (it stays put by itself), no remeshing.
fn resting_cell(method: Method, dt: f64) -> Scene {
    let mut scene = Scene {
        params: CellParams {
            k: 100.0,
            ..Default::default()
        },
        tension: TensionRule::Constant { gamma: 1.0 },
        ..Default::default()
    };
    scene.integrator.method = method;
    scene.integrator.dt = dt;
    scene
}

/// Velocity of the cell's centroid from t = 0.5 to 1.5.
fn drift(sim: &mut Simulation) -> DVec2 {
    sim.run_until(0.5, |_| {}).expect("settles");
    let (t0, c0) = (sim.time(), sim.cells()[0].centroid);
    sim.run_until(1.5, |_| {}).expect("runs");
    (sim.cells()[0].centroid - c0) / (sim.time() - t0)
}

/// The field's force per node is what friction per unit length asks of a
/// rigid translation at f / eta, so the cell drifts at exactly that, with
/// the explicit, the implicit and the adaptive integrator.
#[test]
fn a_traction_field_moves_a_cell_at_f_over_eta() {
    let f = DVec2::new(0.05, -0.02);
    for (method, dt, adaptive) in [
        (Method::Explicit, 1e-4, false),
        (Method::Implicit, 1e-2, false),
        (Method::Explicit, 1e-4, true),
    ] {
        let mut scene = resting_cell(method, dt);
        scene.integrator.tolerance = adaptive.then_some(1e-4);
        let mut sim = Simulation::from_scene(&scene)
            .expect("scene builds")
            .with_force_term(TractionField(f));
        // Registered after the model's six terms, with its own energy slot.
        assert_eq!(sim.packed().forces.energy.len(), 7);
        let v = drift(&mut sim);
        let error = (v - f).length() / f.length();
        println!("{method:?} dt {dt} adaptive {adaptive}: drift {v:?}, relative error {error:.2e}");
        assert!(error < 1e-6, "{method:?}: drift {v:?} against {f:?}");
    }
    // Without the term the cell stays put.
    let mut still = Simulation::from_scene(&resting_cell(Method::Explicit, 1e-4)).unwrap();
    assert!(drift(&mut still).length() < 1e-9);
}

/// A polar round cell tethered by springs k to its nodes' starting
/// positions, pulled off them, with the integrator `method` at `dt`: the
/// largest distance of a node from its anchor at t = 0.5.
fn tethered(method: Method, dt: f64, k: f64, stiff: bool) -> Result<f64, StepError> {
    let mut scene = Scene {
        params: CellParams {
            k: 100.0,
            ..Default::default()
        },
        ..Default::default()
    };
    scene.integrator.method = method;
    scene.integrator.dt = dt;
    let probe = Simulation::from_scene(&scene).unwrap();
    let anchors: Vec<DVec2> = probe.packed().state.pos.clone();
    let mut sim = probe.with_force_term(Tether {
        anchors: anchors.clone(),
        k,
        stiff,
    });
    let pulled: Vec<(NodeId, DVec2)> = sim
        .nodes()
        .iter()
        .map(|n| (n.id, n.position * 1.02 + DVec2::new(0.01, 0.0)))
        .collect();
    sim.move_nodes(pulled).expect("known nodes");
    sim.run_until(0.5, |_| {})?;
    let offsets = sim.packed().state.pos.iter().zip(&anchors);
    Ok(offsets.map(|(p, a)| p.distance(*a)).fold(0.0, f64::max))
}

/// A stiff tether far above its explicit limit: the implicit step that is
/// given the tether's stiffness is stable and settles the cell where a fine
/// explicit run settles it; given none, it is an explicit step for the
/// tether and diverges; explicit Euler diverges too. The stability
/// estimate sees the stiffness.
#[test]
fn a_term_with_stiffness_is_implicit_and_one_without_is_explicit() {
    let (k, dt) = (200.0, 0.02);
    let reference = tethered(Method::Explicit, 1e-4, k, true).expect("fine explicit steps");
    let implicit = tethered(Method::Implicit, dt, k, true).expect("the implicit tether is stable");
    println!("tethered offset: explicit dt 1e-4 {reference:.6e}, implicit dt {dt} {implicit:.6e}");
    assert!(
        (implicit / reference - 1.0).abs() < 1e-3,
        "settles where the fine run does: {implicit} against {reference}"
    );
    let lagging = tethered(Method::Implicit, dt, k, false);
    assert!(
        lagging.is_err(),
        "an explicit tether at dt {dt} must diverge: {lagging:?}"
    );
    let explicit = tethered(Method::Explicit, dt, k, true);
    assert!(
        explicit.is_err(),
        "explicit Euler at dt {dt} must diverge: {explicit:?}"
    );

    let scene = resting_cell(Method::Explicit, 1e-4);
    let probe = Simulation::from_scene(&scene).unwrap();
    let anchors = probe.packed().state.pos.clone();
    let sim = probe.with_force_term(Tether {
        anchors,
        k,
        stiff: true,
    });
    let limit = sim.explicit_limit();
    let closed = limit.closed_forms["tether"];
    println!(
        "tether: power iteration {:.3e}, closed form {closed:.3e}",
        limit.power_iteration
    );
    assert!(
        closed < limit.closed_forms["tension"],
        "the tether binds: {limit:?}"
    );
    let ratio = limit.power_iteration / closed;
    assert!(
        (0.7..1.5).contains(&ratio),
        "power iteration {ratio} x the closed form"
    );
}
