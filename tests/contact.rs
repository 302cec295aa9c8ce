//! Contact between free surfaces: cells drawn apart meet without their
//! surfaces crossing, with the explicit and the implicit integrator; with
//! contact handling off, the crossing stops the run with a message that
//! names contact, not the time step.

mod common;

use cellflow::physics::crossing::CrossingFinder;
use cellflow::physics::geometry::distance_to_segment;
use cellflow::physics::packed::Packed;
use cellflow::physics::params::{InnerTension, TensionRule};
use cellflow::physics::terms::{
    ContactRepulsion, ForceTerm, LimitScale, StiffnessPattern, StiffnessSink,
};
use cellflow::scene::{CellOverride, Remesh, Scene, load};
use cellflow::simulation::Simulation;
use cellflow::solver::Method;
use cellflow::solver::failure::StepFailure;
use common::round_cells;
use glam::DVec2;
use std::path::Path;

/// Two round cells of radius 1 (32 nodes each) with centres `2 + gap`
/// apart on the x axis, polarised towards each other (polar rule, a 0.2,
/// K 100), remeshed at the paper's lengths, with attachment off: only the
/// repulsion acts between them.
fn head_on(gap: f64, method: Method, dt: f64) -> Scene {
    let x = 1.0 + gap / 2.0;
    let geometry = round_cells(&[
        (DVec2::new(-x, 0.0), 1.0, 32),
        (DVec2::new(x, 0.0), 1.0, 32),
    ]);
    let mut scene = Scene {
        name: "head_on".into(),
        tension: TensionRule::Polar {
            gamma0: 1.0,
            a: 0.2,
        },
        inner_tension: InnerTension::Total { gamma_b: 0.5 },
        geometry,
        remesh: Some(Remesh {
            l_long: 0.31,
            l_short: 0.12,
        }),
        cells: vec![CellOverride {
            id: 1,
            polarity: Some(std::f64::consts::PI),
            ..Default::default()
        }],
        ..Default::default()
    };
    scene.params.k = 100.0;
    scene.params.a0 = std::f64::consts::PI;
    scene.integrator.method = method;
    scene.integrator.dt = dt;
    scene.contact.attach_distance = 0.0;
    scene
}

/// The first pair of crossing segments of the current state, if any.
fn crossing(sim: &Simulation) -> Option<(u32, u32)> {
    let state = &sim.packed().state;
    CrossingFinder::default().first_crossing(&state.topo, &state.pos, 0.3)
}

/// The smallest distance between a node of one cell and the boundary of
/// the other.
fn gap_between_cells(sim: &Simulation) -> f64 {
    let cells = sim.cells();
    let nodes = sim.nodes();
    let position = |id| {
        nodes
            .iter()
            .find(|n| n.id == id)
            .expect("ring node")
            .position
    };
    let ring = |c: usize| -> Vec<DVec2> { cells[c].ring.iter().map(|&id| position(id)).collect() };
    let (first, second) = (ring(0), ring(1));
    let to_boundary = |p: DVec2, boundary: &[DVec2]| {
        (0..boundary.len())
            .map(|k| {
                let (a, b) = (boundary[k], boundary[(k + 1) % boundary.len()]);
                distance_to_segment(p, a, b)
            })
            .fold(f64::INFINITY, f64::min)
    };
    let one_way = |from: &[DVec2], to: &[DVec2]| {
        from.iter()
            .map(|&p| to_boundary(p, to))
            .fold(f64::INFINITY, f64::min)
    };
    one_way(&first, &second).min(one_way(&second, &first))
}

#[test]
fn cells_drawn_apart_meet_and_press_without_crossing() {
    for (method, dt) in [(Method::Explicit, 1e-4), (Method::Implicit, 1e-2)] {
        let mut sim = Simulation::from_scene(&head_on(0.6, method, dt)).unwrap();
        let contact = sim
            .packed()
            .forces
            .energy
            .len()
            .checked_sub(1)
            .expect("the contact term is registered last");
        let mut pressed = false;
        while sim.time() < 6.0 {
            sim.run_until(sim.time() + 0.5, |_| {})
                .unwrap_or_else(|e| panic!("{method:?}: {e}"));
            assert_eq!(
                crossing(&sim),
                None,
                "{method:?}: surfaces crossed at t = {}",
                sim.time()
            );
            pressed |= sim.packed().forces.energy[contact] > 0.0;
        }
        // They met (the repulsion worked against them) and stayed apart by
        // a part of the range.
        assert!(
            pressed,
            "{method:?}: the cells never came within the contact range"
        );
        let gap = gap_between_cells(&sim);
        assert!(gap > 0.01 && gap < 0.1, "{method:?}: gap {gap} at the end");
        sim.check_topology().unwrap();
    }
}

/// The contact repulsion with its own stiffness, in every step: beside a
/// scene whose own repulsion is as good as off, the reference for a run in
/// which the repulsion is always scheduled. It is registered after the
/// built-in terms, whose last is the repulsion, so the forces are summed
/// in the same order.
struct AlwaysRepelling {
    stiffness: f64,
}

impl AlwaysRepelling {
    /// `state` with this term's stiffness.
    fn with_stiffness(&self, state: &Packed) -> Packed {
        let mut state = state.clone();
        if let Some(contact) = &mut state.contact {
            contact.stiffness = self.stiffness;
        }
        state
    }
}

impl ForceTerm for AlwaysRepelling {
    fn name(&self) -> &'static str {
        "always repelling"
    }

    fn is_used(&self, state: &Packed) -> bool {
        state.contact.is_some()
    }

    fn add_forces(&self, state: &Packed, forces: &mut [DVec2]) -> f64 {
        ContactRepulsion.add_forces(&self.with_stiffness(state), forces)
    }

    fn declare_stiffness(&self, state: &Packed, pattern: &mut StiffnessPattern) {
        ContactRepulsion.declare_stiffness(&self.with_stiffness(state), pattern)
    }

    fn add_stiffness(&self, state: &Packed, sink: &mut dyn StiffnessSink) {
        ContactRepulsion.add_stiffness(&self.with_stiffness(state), sink)
    }

    fn stability_limit(&self, state: &Packed, scale: LimitScale) -> Option<f64> {
        ContactRepulsion.stability_limit(&self.with_stiffness(state), scale)
    }
}

/// The repulsion is scheduled only while the contact list holds candidates
/// or has not been brought up to date after a topology change. The run must
/// be the one with the repulsion scheduled throughout, to the last bit:
/// two cells coming into reach on the way (attachment off, explicit and
/// implicit), attaching, and a doublet detaching. The reference keeps the
/// scene's repulsion at a stiffness of 1e-300, which finds the same
/// candidates and adds nothing a force of order one keeps (x + 1e-300 = x).
#[test]
fn repulsion_scheduled_on_demand_runs_as_if_always_scheduled() {
    let doublet = load(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenes")
            .join("contact_doublet_detach.ron"),
    )
    .unwrap();
    let mut attaching = head_on(0.6, Method::Explicit, 1e-4);
    attaching.contact.attach_distance = 0.1;
    let cases = [
        (
            "repulsion, explicit",
            head_on(0.6, Method::Explicit, 1e-4),
            6.0,
        ),
        (
            "repulsion, implicit",
            head_on(0.6, Method::Implicit, 1e-2),
            6.0,
        ),
        ("attachment", attaching, 4.0),
        ("detachment", doublet, 5.0),
    ];
    for (case, on_demand, until) in cases {
        let mut always = on_demand.clone();
        always.contact.stiffness = 1e-300;
        let reference = AlwaysRepelling {
            stiffness: on_demand.contact.stiffness,
        };
        let mut runs = [
            Simulation::from_scene(&on_demand).unwrap(),
            Simulation::from_scene(&always)
                .unwrap()
                .with_force_term(reference),
        ];
        for sim in &mut runs {
            sim.run_until(until, |_| {})
                .unwrap_or_else(|e| panic!("{case}: {e}"));
            assert_eq!(crossing(sim), None, "{case}: surfaces crossed");
        }
        let counts = runs[0].events().counts();
        match case {
            "attachment" => assert!(counts.attachments > 0, "{case}: the cells did not attach"),
            "detachment" => assert!(counts.detachments > 0, "{case}: the doublet did not detach"),
            _ => assert!(gap_between_cells(&runs[0]) < 0.1, "{case}: the cells met"),
        }
        let positions = runs.each_ref().map(|sim| &sim.packed().state.pos);
        assert!(positions[0] == positions[1], "{case}: the runs differ");
    }
}

#[test]
fn with_contact_off_the_meeting_stops_the_run_naming_contact() {
    let mut scene = head_on(0.6, Method::Explicit, 1e-4);
    scene.contact.range = 0.0;
    let mut sim = Simulation::from_scene(&scene).unwrap();
    let error = sim
        .run_until(6.0, |_| {})
        .expect_err("the surfaces cross without contact handling");
    assert_eq!(error.failure, StepFailure::SurfacesCrossed);
    let mut cells = error.cells.clone();
    cells.sort_unstable();
    assert_eq!(cells, vec![0, 1]);
    assert!(error.remedy.contains("contact.range"), "{}", error.remedy);
    assert!(!error.to_string().contains("reduce dt"), "{error}");
}

#[test]
fn contact_set_live_takes_effect_at_the_next_step() {
    let mut sim = Simulation::from_scene(&head_on(0.6, Method::Explicit, 1e-4)).unwrap();
    sim.run_until(4.0, |_| {})
        .expect("the cells meet and press");
    assert!(
        gap_between_cells(&sim) < 0.1,
        "the cells are pressed together"
    );
    sim.set("contact.range", "0").unwrap();
    let error = sim
        .run_until(6.0, |_| {})
        .expect_err("without repulsion the pressed surfaces cross");
    assert_eq!(error.failure, StepFailure::SurfacesCrossed);
    assert!(error.remedy.contains("switch it on"), "{}", error.remedy);
}
