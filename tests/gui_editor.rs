//! The editor driven headless through egui_kittest: pointer clicks on the real
//! canvas, the inspector's document API, files. No GPU is needed (nothing is
//! rendered to pixels here; see gui_snapshots.rs for images).

use cellflow::gui::view::View;
use cellflow::gui::{Document, EditorApp, tools::Tool};
use cellflow::model::components::{Cell, Segment};
use cellflow::model::invariants::check_topology;
use cellflow::scene::{default_scene, load};
use egui::{Event, Modifiers, PointerButton, Pos2};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use glam::DVec2;

fn harness(app: EditorApp) -> Harness<'static, EditorApp> {
    Harness::builder()
        .with_size(egui::vec2(1300.0, 850.0))
        .build_ui_state(|ui, app: &mut EditorApp| app.show(ui), app)
}

fn editor() -> Harness<'static, EditorApp> {
    let mut app = EditorApp::new(Document::new(default_scene(), None).unwrap());
    app.fit = false;
    app.view = View {
        centre: DVec2::new(4.0, 0.0),
        half_width: 6.0,
    };
    let mut h = harness(app);
    h.step();
    h
}

fn press(h: &mut Harness<EditorApp>, pos: Pos2, pressed: bool) {
    h.event(Event::PointerButton {
        pos,
        button: PointerButton::Primary,
        pressed,
        modifiers: Modifiers::NONE,
    });
}

fn click_model(h: &mut Harness<EditorApp>, p: DVec2) {
    let pos = h.state().model_to_screen(p);
    h.hover_at(pos);
    h.step();
    press(h, pos, true);
    h.step();
    press(h, pos, false);
    h.step();
}

/// Draws a square of half side `half` centred at `c` by clicking its corners
/// and then the first corner again.
fn draw_square(h: &mut Harness<EditorApp>, c: DVec2, half: f64) {
    h.state_mut().tools.tool = Tool::DrawPolygon;
    let corners = [
        DVec2::new(-half, -half),
        DVec2::new(half, -half),
        DVec2::new(half, half),
        DVec2::new(-half, half),
        DVec2::new(-half, -half),
    ];
    for d in corners {
        click_model(h, c + d);
    }
}

fn cell_count(app: &mut EditorApp) -> usize {
    let world = app.doc.sim.world_mut();
    world.query::<&Cell>().iter(world).count()
}

/// Segments shared by the cells with ids `a` and `b`.
fn shared_between(app: &mut EditorApp, a: u32, b: u32) -> usize {
    let world = app.doc.sim.world_mut();
    let ids: std::collections::HashMap<_, _> = world
        .query::<(bevy_ecs::entity::Entity, &Cell)>()
        .iter(world)
        .map(|(e, c)| (e, c.id))
        .collect();
    world
        .query::<&Segment>()
        .iter(world)
        .filter(|s| {
            let mut cells: Vec<u32> = s.cells.iter().flatten().map(|e| ids[e]).collect();
            cells.sort();
            cells == [a.min(b), a.max(b)]
        })
        .count()
}

#[test]
fn drawn_cell_with_clicks_is_a_valid_ccw_cell() {
    let mut h = editor();
    let before = cell_count(h.state_mut());
    draw_square(&mut h, DVec2::new(5.0, 0.0), 0.9);
    let app = h.state_mut();
    assert_eq!(
        cell_count(app),
        before + 1,
        "message: {:?}",
        app.tools.message
    );
    check_topology(app.doc.sim.world_mut()).unwrap();
    // The new cell is the one with the highest id; its ring is CCW and resampled.
    let scene = app.doc.scene.clone();
    let built = scene.build().unwrap();
    let c = built.cells.iter().max_by_key(|c| c.id).unwrap();
    let pts: Vec<DVec2> = c.ring.iter().map(|&i| built.nodes[i].pos).collect();
    assert!(cellflow::model::draw::signed_area(&pts) > 3.0);
    let seg = app.doc.segment_length();
    for k in 0..pts.len() {
        let l = pts[k].distance(pts[(k + 1) % pts.len()]);
        assert!((0.5 * seg..1.5 * seg).contains(&l), "segment {k}: {l}");
    }
    assert!(app.doc.dirty);
}

#[test]
fn second_drawn_cell_shares_a_boundary_with_the_first() {
    let mut h = editor();
    draw_square(&mut h, DVec2::new(5.0, 0.0), 0.9);
    // Overlapping the first one slightly on its right side.
    draw_square(&mut h, DVec2::new(6.75, 0.0), 0.9);
    let app = h.state_mut();
    assert_eq!(cell_count(app), 6, "message: {:?}", app.tools.message);
    check_topology(app.doc.sim.world_mut()).unwrap();
    let shared = shared_between(app, 4, 5);
    assert!(shared >= 4, "shared segments: {shared}");
    // The state is a valid scene that builds and runs.
    let state = app.doc.current_state();
    state.validate().unwrap();
    app.doc.sim.step().unwrap();
}

#[test]
fn self_crossing_outline_is_refused_with_a_message() {
    let mut h = editor();
    h.state_mut().tools.tool = Tool::DrawPolygon;
    let c = DVec2::new(5.0, 0.0);
    for d in [
        (-1.0, -1.0),
        (1.0, 1.0),
        (1.0, -1.0),
        (-1.0, 1.0),
        (-1.0, -1.0),
    ] {
        click_model(&mut h, c + DVec2::new(d.0, d.1));
    }
    let app = h.state_mut();
    assert_eq!(cell_count(app), 4);
    let msg = app
        .tools
        .message
        .as_ref()
        .map(|m| m.0.clone())
        .unwrap_or_default();
    assert!(msg.contains("crosses itself"), "message: {msg}");
}

#[test]
fn changing_mu_while_running_applies_to_the_next_steps() {
    let mut h = editor();
    h.state_mut().playing = true;
    h.run_steps(2);
    let t0 = h.state().doc.sim.time();
    assert!(t0 > 0.0);
    h.state_mut().doc.set_param("params.mu", "0.25").unwrap();
    h.run_steps(2);
    let app = h.state_mut();
    let t1 = app.doc.sim.time();
    assert!(t1 > t0, "kept running without a restart: {t0} -> {t1}");
    let packed = &app.doc.sim.engine().packed;
    assert!(packed.params.iter().all(|p| p.mu == 0.25));
    // An invalid value is refused with the scene's message, nothing changes.
    let err = app.doc.set_param("params.mu", "-1").unwrap_err();
    assert!(err.to_string().contains("params.mu"), "{err}");
    assert_eq!(app.doc.scene.params.mu, 0.25);
}

#[test]
fn undo_and_redo_restore_exact_states() {
    let mut h = editor();
    let a = h.state_mut().doc.current_state();
    draw_square(&mut h, DVec2::new(5.0, 0.0), 0.9);
    let b = h.state_mut().doc.current_state();
    h.state_mut().doc.set_param("params.k", "50").unwrap();
    let c = h.state_mut().doc.current_state();
    assert_ne!(a, b);
    assert_ne!(b, c);
    // Ctrl+Z twice through the keyboard.
    h.key_press_modifiers(Modifiers::COMMAND, egui::Key::Z);
    h.step();
    assert_eq!(h.state_mut().doc.current_state(), b);
    h.key_press_modifiers(Modifiers::COMMAND, egui::Key::Z);
    h.step();
    assert_eq!(h.state_mut().doc.current_state(), a);
    h.key_press_modifiers(Modifiers::COMMAND | Modifiers::SHIFT, egui::Key::Z);
    h.step();
    assert_eq!(h.state_mut().doc.current_state(), b);
    h.key_press_modifiers(Modifiers::COMMAND | Modifiers::SHIFT, egui::Key::Z);
    h.step();
    assert_eq!(h.state_mut().doc.current_state(), c);
}

#[test]
fn save_then_load_gives_an_identical_scene() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("drawn.ron");
    let mut h = editor();
    draw_square(&mut h, DVec2::new(5.0, 0.0), 0.9);
    let app = h.state_mut();
    assert!(app.save_to(&path));
    assert!(!app.doc.dirty);
    let saved = app.doc.current_state();
    let loaded = load(&path).unwrap();
    assert_eq!(loaded, saved);
    // And it opens in the editor to the same state.
    assert!(app.open_path(&path));
    assert_eq!(app.doc.current_state(), saved);
}

#[test]
fn loading_a_bad_file_leaves_the_scene_and_shows_the_located_error() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.ron");
    std::fs::write(&path, "(\n    version: 1,\n    params: (mu: -1.0),\n)\n").unwrap();
    let mut h = editor();
    let before = h.state_mut().doc.current_state();
    assert!(!h.state_mut().open_path(&path));
    h.run_steps(3);
    let app = h.state_mut();
    assert_eq!(app.doc.current_state(), before);
    let shown = app.file_error.clone().unwrap();
    assert!(shown.contains("bad.ron:3:"), "{shown}");
    assert!(shown.contains("params.mu"), "{shown}");
    assert!(h.query_by_label_contains("params.mu").is_some());
}

#[test]
fn unsaved_changes_ask_before_opening() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("other.ron");
    cellflow::scene::save_atomic(&default_scene(), &path).unwrap();
    let mut h = editor();
    h.state_mut().doc.set_param("params.k", "50").unwrap();
    h.state_mut()
        .request(cellflow::gui::files::Pending::Open(Some(path)));
    h.run_steps(3);
    assert!(h.state().pending.is_some());
    assert_eq!(h.state().doc.scene.params.k, 50.0);
    h.get_by_label("Discard").click();
    h.step();
    h.step();
    assert!(h.state().pending.is_none());
    assert_eq!(h.state().doc.scene.params.k, 100.0);
}
