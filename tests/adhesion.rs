//! Cells that meet and part: attachment, detachment and neighbour exchange
//! (docs/model.md section 13). Every event leaves a valid topology and no
//! crossing surfaces; an attachment changes each cell's area by no more than
//! its own geometry allows; detached cells migrate apart; the exchange does
//! not oscillate; random hand-drawn layouts run without stopping; reruns are
//! bit-identical.

mod common;

use cellflow::observe::events::{EventKind, TopologyEvent};
use cellflow::physics::crossing::CrossingFinder;
use cellflow::physics::geometry::distance_to_segment;
use cellflow::physics::params::{InnerTension, TensionRule};
use cellflow::random::SplitMix64;
use cellflow::scene::{CellOverride, Remesh, Scene, load};
use cellflow::simulation::{CellState, Simulation};
use common::round_cells;
use glam::DVec2;
use std::collections::HashMap;
use std::path::Path;

fn scene_file(name: &str) -> Scene {
    let mut scene = load(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenes")
            .join(name),
    )
    .expect("scene file loads");
    scene.expectations.clear();
    scene
}

/// The first pair of crossing segments of the current state, if any.
fn crossing(sim: &Simulation) -> Option<(u32, u32)> {
    let state = &sim.packed().state;
    CrossingFinder::default().first_crossing(&state.topo, &state.pos, 0.5)
}

/// What a cell looked like at the end of the step before an event.
struct Before {
    cells: Vec<CellState>,
    positions: HashMap<u32, DVec2>,
}

impl Before {
    fn of(sim: &Simulation) -> Self {
        Self {
            cells: sim.cells(),
            positions: sim.nodes().iter().map(|n| (n.id.0, n.position)).collect(),
        }
    }

    /// The documented bound on the area change of cell `id` in attachment
    /// `event`: the attachment distance times the length L of the cell's old
    /// outline along the attached nodes, plus pi/4 times the distance
    /// squared. L: the cell's segments with an end among the event's nodes,
    /// or, if none of its nodes attached, its segment closest to them.
    fn attachment_bound(&self, id: u32, event: &TopologyEvent, distance: f64) -> f64 {
        let cell = self.cells.iter().find(|c| c.id == id).expect("cell before");
        let ring: Vec<u32> = cell.ring.iter().map(|n| n.0).collect();
        let n = ring.len();
        let at = |k: usize| self.positions[&ring[k % n]];
        let on_stretch = |k: usize| event.nodes.contains(&ring[k % n]);
        let mut length: f64 = (0..n)
            .filter(|&k| on_stretch(k) || on_stretch(k + 1))
            .map(|k| at(k).distance(at(k + 1)))
            .sum();
        if length == 0.0 {
            let attached: Vec<DVec2> = event
                .nodes
                .iter()
                .filter_map(|id| self.positions.get(id).copied())
                .collect();
            let gap = |k: usize| {
                attached
                    .iter()
                    .map(|&p| distance_to_segment(p, at(k), at(k + 1)))
                    .fold(f64::INFINITY, f64::min)
            };
            let closest = (0..n)
                .min_by(|&i, &j| gap(i).total_cmp(&gap(j)))
                .expect("ring");
            length = at(closest).distance(at(closest + 1));
        }
        distance * length + std::f64::consts::FRAC_PI_4 * distance * distance
    }
}

/// Runs `sim` for `steps` steps (or until `t_end`), checking after every
/// step with new events that the topology is valid and no surfaces cross,
/// and the area bound of every attachment. Returns the events.
fn run_checked(sim: &mut Simulation, steps: u64) -> Vec<TopologyEvent> {
    let distance = sim.scene().contact.attach_distance;
    let mut before = Before::of(sim);
    let mut seen = sim.events().events().len();
    for _ in 0..steps {
        sim.step().unwrap_or_else(|e| panic!("{e}"));
        let count = sim.events().events().len();
        if count > seen {
            let new: Vec<TopologyEvent> = sim.events().events()[seen..].to_vec();
            sim.check_topology()
                .expect("valid topology after the events");
            assert_eq!(crossing(sim), None, "crossing after {new:?}");
            // One event per step isolates its area change from other events.
            if new.len() == 1 && new[0].kind == EventKind::Attachment {
                for &id in &new[0].cells {
                    let area =
                        |cells: &[CellState]| cells.iter().find(|c| c.id == id).expect("cell").area;
                    let change = (area(&sim.cells()) - area(&before.cells)).abs();
                    let bound = before.attachment_bound(id, &new[0], distance);
                    assert!(
                        change <= bound,
                        "cell {id}: area changed by {change:e} > bound {bound:e} in {:?}",
                        new[0]
                    );
                }
            }
            seen = count;
        }
        before = Before::of(sim);
    }
    sim.events().events().to_vec()
}

#[test]
fn cells_meeting_head_on_attach_within_the_area_bound_and_stay_attached() {
    let mut sim = Simulation::from_scene(&scene_file("contact_head_on.ron")).unwrap();
    let events = run_checked(&mut sim, 40_000);
    let attachments = events
        .iter()
        .filter(|e| e.kind == EventKind::Attachment)
        .count();
    assert!(attachments >= 1, "{events:?}");
    assert!(
        events.iter().all(|e| e.kind != EventKind::Detachment),
        "{events:?}"
    );
    assert_eq!(sim.clusters().len(), 1);
    // The shared boundary spread: the two cells share more than a segment.
    let cells = sim.cells();
    let shared = cells[0]
        .ring
        .iter()
        .filter(|n| cells[1].ring.contains(n))
        .count();
    assert!(shared >= 4, "{shared} shared nodes");
}

#[test]
fn a_doublet_pulled_apart_detaches_and_both_cells_migrate() {
    let mut sim = Simulation::from_scene(&scene_file("contact_doublet_detach.ron")).unwrap();
    let events = run_checked(&mut sim, 50_000);
    assert!(
        events.iter().any(|e| e.kind == EventKind::Detachment),
        "{events:?}"
    );
    assert_eq!(sim.clusters().len(), 2);
    let cells = sim.cells();
    assert!(cells.iter().all(|c| c.ring.iter().all(|n| {
        !cells
            .iter()
            .filter(|d| d.id != c.id)
            .any(|d| d.ring.contains(n))
    })));
    // Free of each other, they move at the speed of single cells (about 0.3).
    sim.run_until(sim.time() + 0.5, |_| {}).unwrap();
    for c in sim.cells() {
        assert!(c.velocity.length() > 0.2, "cell {}: {}", c.id, c.velocity);
    }
}

#[test]
fn a_detached_pair_does_not_reattach_while_close() {
    let mut sim = Simulation::from_scene(&scene_file("contact_doublet_detach.ron")).unwrap();
    let events = run_checked(&mut sim, 60_000);
    let detached = events
        .iter()
        .position(|e| e.kind == EventKind::Detachment)
        .expect("detaches");
    assert!(
        events[detached..]
            .iter()
            .all(|e| e.kind != EventKind::Attachment),
        "{events:?}"
    );
}

#[test]
fn neighbour_exchange_resolves_the_quadrant_cluster_without_oscillating() {
    let mut sim = Simulation::from_scene(&scene_file("cluster_n4_exchange.ron")).unwrap();
    let events = run_checked(&mut sim, 300_000);
    let exchanges: Vec<&TopologyEvent> = events
        .iter()
        .filter(|e| e.kind == EventKind::NeighbourExchange)
        .collect();
    assert!(!exchanges.is_empty());
    // No junction is split again and again: exchanges among the same cells
    // are at least a time unit apart.
    for pair in exchanges.windows(2) {
        if pair[0].cells == pair[1].cells {
            assert!(pair[1].t - pair[0].t > 1.0, "{exchanges:?}");
        }
    }
    assert!(exchanges.len() <= 4, "{exchanges:?}");
    assert!((sim.time() - 30.0).abs() < 1e-6);
    assert_eq!(sim.clusters().len(), 1);
}

#[test]
fn a_confluent_sheet_rearranges_with_a_valid_topology_and_no_back_and_forth() {
    let mut sim = Simulation::from_scene(&scene_file("sheet_leaders.ron")).unwrap();
    let events = run_checked(&mut sim, 50_000);
    let exchanges: Vec<&TopologyEvent> = events
        .iter()
        .filter(|e| e.kind == EventKind::NeighbourExchange)
        .collect();
    assert!(exchanges.len() >= 3, "{events:?}");
    for (k, e) in exchanges.iter().enumerate() {
        let again = exchanges[k + 1..]
            .iter()
            .find(|f| f.cells == e.cells && f.t - e.t < 1.0);
        assert!(again.is_none(), "{e:?} then {again:?}");
    }
    assert_eq!(sim.clusters().len(), 1);
}

/// The most exchanges among the same cells within one time unit.
fn most_exchanges_per_unit(events: &[TopologyEvent]) -> usize {
    let exchanges: Vec<&TopologyEvent> = events
        .iter()
        .filter(|e| e.kind == EventKind::NeighbourExchange)
        .collect();
    exchanges
        .iter()
        .enumerate()
        .map(|(k, e)| {
            exchanges[k..]
                .iter()
                .filter(|f| f.cells == e.cells && f.t - e.t < 1.0)
                .count()
        })
        .max()
        .unwrap_or(0)
}

#[test]
fn a_rim_junction_that_remeshing_merges_again_is_not_split_the_same_way() {
    // The shedding cluster with a cheaper loner contact (0.9 per side): its
    // rim junction of three cells used to split into the same free segment,
    // which remeshing merged back, 322 times in 20 time units. Each way of
    // splitting it is now tried once; a junction that takes both back stays.
    let mut scene = scene_file("cluster_n4_shedding.ron");
    scene
        .set("boundary_tensions[0].gamma_b", "0.9")
        .expect("set");
    let mut sim = Simulation::from_scene(&scene).unwrap();
    let events = run_checked(&mut sim, 200_000);
    let exchanges = events
        .iter()
        .filter(|e| e.kind == EventKind::NeighbourExchange)
        .count();
    assert!(exchanges <= 12, "{exchanges} exchanges: {events:?}");
    // Split one way, merged back, split the other way; then left as it is.
    assert!(most_exchanges_per_unit(&events) <= 2, "{events:?}");
}

#[test]
fn a_shed_cell_goes_on_the_way_it_was_going() {
    let mut sim = Simulation::from_scene(&scene_file("cluster_n4_shedding.ron")).unwrap();
    let events = run_checked(&mut sim, 30_000);
    assert!(
        events.iter().any(|e| e.kind == EventKind::Detachment),
        "{events:?}"
    );
    let loner = |sim: &Simulation| sim.cells().into_iter().find(|c| c.id == 0).unwrap();
    let alone = |sim: &Simulation| {
        sim.clusters()
            .iter()
            .any(|c| c.cells.len() == 1 && c.cells[0] == 0)
    };
    assert!(alone(&sim), "cell 0 is shed: {:?}", sim.clusters());
    // A cell alone has no cluster centre to turn about: it keeps the
    // polarity it last had and, once round again, migrates along it.
    let kept = loner(&sim).effective_polarity;
    sim.run_until(sim.time() + 5.0, |_| {}).unwrap();
    let cell = loner(&sim);
    assert!(alone(&sim));
    assert_eq!(cell.effective_polarity, kept);
    let v = cell.velocity;
    let off = DVec2::from_angle(kept).angle_to(v).abs();
    assert!(
        off < 0.05,
        "velocity {v} is off the polarity {kept} by {off}"
    );
    assert!(v.length() > 0.15, "it migrates: {v}");
}

#[test]
fn a_lone_cell_with_the_rotational_rule_migrates_along_its_polarity() {
    let scene = Scene {
        params: cellflow::physics::params::CellParams {
            k: 100.0,
            a0: std::f64::consts::PI,
            ..Default::default()
        },
        tension: TensionRule::Rotational {
            gamma0: 1.0,
            a: 0.2,
        },
        polarity: 1.0,
        ..Default::default()
    };
    let mut sim = Simulation::from_scene(&scene).unwrap();
    sim.run_until(2.0, |_| {}).expect("runs without reversing");
    let v = sim.cells()[0].velocity;
    assert!(
        (v.y.atan2(v.x) - 1.0).abs() < 0.02,
        "along polarity 1.0: {v}"
    );
    // Eq. 5 with R = 1, mu = 0: a / eta.
    assert!((v.length() - 0.2).abs() < 0.02, "{v}");
}

#[test]
fn a_detachment_length_set_while_running_applies_at_the_next_step() {
    // Two halves of a disc of radius sqrt 2: a common boundary of about 2.8.
    let scene = Scene {
        inner_tension: InnerTension::Total { gamma_b: 0.5 },
        remesh: Some(Remesh {
            l_long: 0.6,
            l_short: 0.08,
        }),
        geometry: cellflow::scene::Geometry::Cluster {
            cells: 2,
            segment_length: 0.2,
            center: (0.0, 0.0),
            rotation: 0.0,
            layout: Default::default(),
        },
        ..Default::default()
    };
    let mut sim = Simulation::from_scene(&scene).unwrap();
    for _ in 0..100 {
        sim.step().unwrap();
    }
    assert_eq!(sim.events().counts().detachments, 0);
    // The event search had found nothing due for a while; the new length
    // ends that at once.
    sim.set("contact.detach_length", "3.0").unwrap();
    sim.step().unwrap();
    assert_eq!(
        sim.events().counts().detachments,
        1,
        "{:?}",
        sim.events().events()
    );
    assert_eq!(sim.clusters().len(), 2);
}

/// A random hand-drawn layout: `n` round cells of radii 0.5-0.8 on a loose
/// grid with random gaps, random polarities and polar strengths.
fn random_layout(seed: u64) -> Scene {
    let mut rng = SplitMix64(seed);
    let n = 2 + (rng.uniform() * 9.0) as usize;
    let (mut rounds, mut overrides) = (Vec::new(), Vec::new());
    let columns = (n as f64).sqrt().ceil() as usize;
    for c in 0..n {
        let r = 0.5 + 0.3 * rng.uniform();
        let pitch = 1.9;
        let centre = DVec2::new(
            (c % columns) as f64 * pitch + 0.1 * rng.uniform(),
            (c / columns) as f64 * pitch + 0.1 * rng.uniform(),
        );
        let count = ((std::f64::consts::TAU * r / 0.2).round() as u32).max(12);
        rounds.push((centre, r, count));
        overrides.push(CellOverride {
            id: c as u32,
            a0: Some(std::f64::consts::PI * r * r),
            polarity: Some(std::f64::consts::TAU * rng.uniform()),
            tension: Some(TensionRule::Polar {
                gamma0: 1.0,
                a: 0.1 + 0.2 * rng.uniform(),
            }),
            ..Default::default()
        });
    }
    let mut scene = Scene {
        name: format!("random_layout_{seed}"),
        tension: TensionRule::Polar {
            gamma0: 1.0,
            a: 0.2,
        },
        inner_tension: InnerTension::Total { gamma_b: 0.5 },
        geometry: round_cells(&rounds),
        remesh: Some(Remesh {
            l_long: 0.31,
            l_short: 0.12,
        }),
        cells: overrides,
        ..Default::default()
    };
    scene.params.k = 100.0;
    scene
}

/// Random layouts of 2-10 separate cells run 2 x 10^4 steps each without a
/// crossing stop, with a valid topology after every event. More layouts
/// with `CELLFLOW_LAYOUTS=N`.
#[test]
fn random_layouts_meet_and_part_without_crossing() {
    let layouts: u64 = std::env::var("CELLFLOW_LAYOUTS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(50);
    let mut attachments = 0;
    for seed in 0..layouts {
        let scene = random_layout(seed);
        let mut sim =
            Simulation::from_scene(&scene).unwrap_or_else(|e| panic!("layout {seed}: {e}"));
        let events = run_checked(&mut sim, 20_000);
        attachments += events
            .iter()
            .filter(|e| e.kind == EventKind::Attachment)
            .count();
        sim.check_topology().unwrap();
    }
    // The layouts are tight enough that cells meet.
    assert!(
        attachments >= layouts as usize / 5,
        "{attachments} attachments"
    );
}

#[test]
fn reruns_with_events_are_bit_identical() {
    let run = || {
        let mut sim = Simulation::from_scene(&scene_file("contact_catch_up.ron")).unwrap();
        sim.run_until(4.0, |_| {}).unwrap();
        let nodes: Vec<(u32, u64, u64)> = sim
            .nodes()
            .iter()
            .map(|n| (n.id.0, n.position.x.to_bits(), n.position.y.to_bits()))
            .collect();
        (nodes, sim.events().events().to_vec())
    };
    let (first, second) = (run(), run());
    assert!(!first.1.is_empty(), "the cells attach by t = 4");
    assert_eq!(first, second);
}

/// The energy across the first attachment of the head-on cells with inner
/// tension `gamma_b` (total), against the energy one step before.
fn energy_jump_at_first_attachment(gamma_b: f64) -> f64 {
    let mut scene = scene_file("contact_head_on.ron");
    scene.inner_tension = InnerTension::Total { gamma_b };
    let mut sim = Simulation::from_scene(&scene).unwrap();
    sim.run_until(1.0, |_| {}).unwrap();
    let mut before = sim.energy();
    while sim.time() < 3.0 {
        sim.step().unwrap();
        let now = sim.energy();
        if sim.events().counts().attachments > 0 {
            return now - before;
        }
        before = now;
    }
    panic!("no attachment by t = 3 at gamma_b {gamma_b}");
}

/// An attachment replaces two free surfaces (tension 1 +- 0.2 each) by one
/// shared boundary: the energy falls where the inner tension is below their
/// sum and rises where it is above (docs/model.md section 13), by about
/// the line-energy difference, far more than one step's motion changes it.
#[test]
fn the_energy_across_an_attachment_follows_the_line_energy() {
    let adhesive = energy_jump_at_first_attachment(0.5);
    let costly = energy_jump_at_first_attachment(3.0);
    assert!(adhesive < -1e-3, "gamma_b 0.5: {adhesive}");
    assert!(costly > 1e-3, "gamma_b 3.0: {costly}");
}
