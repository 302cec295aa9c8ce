//! The library facade: reads by stable id that survive remeshing, edits
//! that keep the state consistent or change nothing, and the state written
//! back as a scene that continues the run.

use cellflow::model::draw::DrawRefusal;
use cellflow::prelude::*;
use cellflow::scene::ExplicitCell;

fn default_sim() -> Simulation {
    Simulation::from_scene(&default_scene()).expect("the default scene builds")
}

/// Node and cell ids stay with their nodes and cells while remeshing
/// renumbers the packed arrays: from step to step a node that survives
/// keeps its id and stays where it was (it moves by v dt, or to the midpoint
/// of a collapsed segment, at most l_short / 2 away), and new nodes
/// get ids never used before.
#[test]
fn ids_are_stable_across_remeshing() {
    // Tight bounds around the starting segment length 0.2, for many events.
    let mut scene = default_scene();
    scene.remesh = Some(Remesh {
        l_long: 0.25,
        l_short: 0.11,
    });
    let mut sim = Simulation::from_scene(&scene).expect("scene builds");
    let cells_before: Vec<u32> = sim.cells().iter().map(|c| c.id).collect();
    let mut largest = sim.nodes().iter().map(|n| n.id.0).max().expect("nodes");
    let mut renumbered = 0;
    for _ in 0..1500 {
        let before = sim.nodes();
        let generation = sim.packed().topology_generation;
        sim.step().expect("step");
        renumbered += usize::from(sim.packed().topology_generation != generation);
        for node in sim.nodes() {
            match before.iter().find(|n| n.id == node.id) {
                Some(old) => assert!(
                    node.position.distance(old.position) <= 0.06,
                    "node {:?} jumped from {:?} to {:?}",
                    node.id,
                    old.position,
                    node.position
                ),
                None => {
                    assert!(node.id.0 > largest, "new node {:?} reuses an id", node.id);
                    largest = node.id.0;
                }
            }
        }
    }
    assert!(
        renumbered >= 3,
        "{renumbered} remesh events: the test needs some"
    );
    let cells_after: Vec<u32> = sim.cells().iter().map(|c| c.id).collect();
    assert_eq!(cells_before, cells_after);
}

/// A refused edit changes nothing; an accepted one shows at once in the reads.
#[test]
fn edits_apply_at_once_or_change_nothing() {
    let mut sim = default_sim();
    let scene = sim.to_scene();
    // Values are checked as in scene files.
    assert!(sim.set("params.k", "-1").is_err());
    assert!(sim.set("params.no_such_field", "1").is_err());
    // The initial state cannot change under a running simulation.
    let refused = sim
        .set("geometry.segment_length", "0.3")
        .expect_err("initial state");
    assert!(refused.to_string().contains("initial state"), "{refused}");
    assert_eq!(sim.to_scene(), scene, "refused edits change nothing");
    // Unknown ids are refused by name.
    assert_eq!(sim.remove_cell(99), Err(EditError::NoCell(99)));
    assert_eq!(
        sim.move_nodes([(NodeId(9999), DVec2::ZERO)]),
        Err(EditError::NoNode(9999))
    );
    assert_eq!(sim.set_polarity(42, 0.0), Err(EditError::NoCell(42)));
    assert_eq!(sim.to_scene(), scene);

    sim.set("params.mu", "0.2").expect("a valid value");
    assert_eq!(sim.scene().params.mu, 0.2);
    let node = sim.nodes()[0];
    let target = node.position + DVec2::new(0.01, 0.0);
    sim.move_nodes([(node.id, target)]).expect("a known node");
    assert_eq!(sim.node(node.id).expect("still there").position, target);
    sim.set_polarity(0, 1.0).expect("cell 0 exists");
    assert_eq!(sim.cell(0).expect("cell 0").polarity, 1.0);
    let area = sim.cells().iter().map(|c| c.area).sum::<f64>();
    sim.remove_cell(3).expect("a corner cell of the cluster");
    assert_eq!(sim.cells().len(), 3);
    let left = sim.cells().iter().map(|c| c.area).sum::<f64>();
    assert!(
        (left / area - 0.75).abs() < 0.05,
        "three quarters of the area are left"
    );
    // A cell drawn beside the cluster, touching nothing, is a second cluster.
    let outline: Vec<DVec2> = (0..20)
        .map(|k| DVec2::new(6.0, 0.0) + DVec2::from_angle(k as f64 * 0.1 * std::f64::consts::PI))
        .collect();
    let new = sim.add_cell(&outline, 0.3).expect("drawn in free space");
    assert_eq!(sim.cells().len(), 4);
    assert_eq!(sim.clusters().len(), 2);
    assert!(sim.cell(new).is_some());
    sim.step().expect("the edited state steps");
}

/// A square outline of half side `half` centred at `c`, counter-clockwise.
fn square(c: DVec2, half: f64) -> Vec<DVec2> {
    [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
        .iter()
        .map(|&(x, y)| c + half * DVec2::new(x, y))
        .collect()
}

/// A cell added over an existing one is refused by the id of that cell and
/// changes nothing, whether one of its nodes falls inside the cell or its
/// segments only cross the cell's; drawn beside the cell, it is added.
#[test]
fn a_cell_added_over_another_is_refused_and_one_beside_it_is_added() {
    let mut sim = default_sim();
    let scene = sim.to_scene();
    let inside = sim.cell(0).expect("cell 0").centroid;
    assert_eq!(
        sim.add_cell(&square(inside, 0.1), 0.1),
        Err(EditError::Refused(DrawRefusal::Overlaps { cell: 0 }))
    );
    assert_eq!(sim.to_scene(), scene, "a refused cell changes nothing");

    // A long thin four-node cell across the middle of a square outline whose
    // nodes (0.5 apart) all fall outside it: only the segments cross.
    let mut scene = default_scene();
    scene.remesh = None;
    scene.geometry = Geometry::Explicit {
        nodes: vec![(0, -3.0, 0.1), (1, 3.0, 0.1), (2, 3.0, 0.2), (3, -3.0, 0.2)],
        cells: vec![ExplicitCell {
            id: 0,
            nodes: vec![0, 1, 2, 3],
        }],
    };
    let mut sim = Simulation::from_scene(&scene).expect("one thin cell");
    let state = sim.to_scene();
    let refused = sim
        .add_cell(&square(DVec2::ZERO, 1.0), 0.5)
        .expect_err("the square crosses the thin cell");
    assert_eq!(
        refused,
        EditError::Refused(DrawRefusal::Overlaps { cell: 0 })
    );
    assert!(refused.to_string().contains("overlaps cell 0"), "{refused}");
    assert_eq!(sim.to_scene(), state, "a refused cell changes nothing");

    let id = sim
        .add_cell(&square(DVec2::new(0.0, 2.0), 1.0), 0.5)
        .expect("drawn beside the thin cell");
    assert_eq!(sim.cells().len(), 2);
    assert!(sim.cell(id).is_some());
    Simulation::from_scene(&sim.to_scene()).expect("the state is a valid scene");
}

/// `to_scene` writes the state down exactly: a simulation built from it has
/// the same nodes, rings and polarities, and the same next step.
#[test]
fn the_state_as_a_scene_continues_the_run() {
    let mut sim = default_sim();
    sim.run_until(0.3, |_| {}).expect("runs");
    let state = sim.to_scene();
    assert_eq!(state.run.start_time, sim.time());
    let mut copy = Simulation::from_scene(&state).expect("the state builds");
    let key = |s: &Simulation| {
        let mut nodes: Vec<(u32, DVec2)> = s.nodes().iter().map(|n| (n.id.0, n.position)).collect();
        nodes.sort_by_key(|n| n.0);
        let cells: Vec<(u32, Vec<NodeId>, f64)> = s
            .cells()
            .into_iter()
            .map(|c| (c.id, c.ring, c.polarity))
            .collect();
        (nodes, cells)
    };
    assert_eq!(key(&copy), key(&sim));
    assert_eq!(copy.time(), sim.time());
    // One more step from each: the copy starts without the node velocities
    // of the last step, which the step does not read, so it lands on the same
    // positions to round-off.
    sim.step().expect("step");
    copy.step().expect("step");
    let (a, b) = (key(&sim).0, key(&copy).0);
    for ((ia, pa), (ib, pb)) in a.iter().zip(&b) {
        assert_eq!(ia, ib);
        assert!(pa.distance(*pb) < 1e-12, "node {ia}: {pa:?} against {pb:?}");
    }
}
