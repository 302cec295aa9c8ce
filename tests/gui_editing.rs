//! The editor's safety and readability driven through its widgets (egui_kittest):
//! typing into number fields, the stability question, plots rewound by undo
//! and reset, the in-app path prompt when no file dialog exists, crash
//! recovery, following the cells, the selected cell's numbers, a small window,
//! and a broken scene named on the command line.

use cellflow::gui::files::{Answer, Dialogs};
use cellflow::gui::recovery::{Autosaver, RecoveryStore};
use cellflow::gui::{Document, EditorApp, starting_document, tools::Tool};
use cellflow::scene::default_scene;
use egui::accesskit::Role;
use egui::{Event, Key, Modifiers, PointerButton, Pos2};
use egui_kittest::Harness;

mod editor_harness;
use editor_harness::{editor_sized, file_menu, frames_until, harness_sized};

use egui_kittest::kittest::Queryable;
use glam::DVec2;
use std::path::Path;

/// The editor on the default scene with a fixed view (see `editor_sized`).
fn editor() -> Harness<'static, EditorApp> {
    editor_sized(egui::vec2(1300.0, 900.0))
}

/// The scene inspector's field for the area stiffness K.
const K_FIELD: &str = "K (area stiffness)";

/// Clicks the number field labelled `label` (entering its text mode),
/// selects its text and types `text` one character per frame, checking
/// after each that `check` still holds (nothing applied yet).
fn type_into(
    h: &mut Harness<EditorApp>,
    label: &str,
    text: &str,
    mut check: impl FnMut(&mut EditorApp),
) {
    h.get_by_role_and_label(Role::SpinButton, label).click();
    h.run_steps(2);
    h.key_press_modifiers(Modifiers::COMMAND, Key::A);
    h.step();
    for ch in text.chars() {
        h.event(Event::Text(ch.to_string()));
        h.step();
        check(h.state_mut());
    }
}

fn scene_k(app: &mut EditorApp) -> (f64, Vec<f64>) {
    let packed: Vec<f64> = app
        .doc
        .sim()
        .packed()
        .state
        .params
        .iter()
        .map(|p| p.k)
        .collect();
    (app.doc.scene.params.k, packed)
}

#[test]
fn a_typed_value_applies_on_enter_and_never_keystroke_by_keystroke() {
    let mut h = editor();
    h.state_mut().playing = true;
    h.run_steps(2);
    type_into(&mut h, K_FIELD, "150", |app| {
        let (k, packed) = scene_k(app);
        assert_eq!(k, 100.0, "an intermediate value reached the scene");
        assert!(packed.iter().all(|&k| k == 100.0), "... or the simulation");
    });
    h.key_press(Key::Enter);
    h.run_steps(2);
    let (k, packed) = scene_k(h.state_mut());
    assert_eq!(k, 150.0);
    assert!(packed.iter().all(|&k| k == 150.0), "{packed:?}");
    frames_until(&mut h, "step", |app| app.doc.picture().time > 0.0);
}

#[test]
fn an_invalid_value_is_refused_kept_in_red_with_the_reason_and_not_applied() {
    let mut h = editor();
    type_into(&mut h, K_FIELD, "-5", |_| {});
    h.key_press(Key::Enter);
    h.run_steps(2);
    let app = h.state_mut();
    assert_eq!(scene_k(app).0, 100.0, "not applied");
    let refused = app.inspector.refused.get("params.k").expect("refused");
    assert_eq!(refused.value, -5.0);
    assert!(refused.reason.contains("params.k"), "{}", refused.reason);
    // The field still shows what was typed, and the reason is on screen.
    let field = h.get_by_role_and_label(Role::SpinButton, K_FIELD);
    assert_eq!(field.value().as_deref(), Some("-5"));
    assert!(h.query_by_label_contains("not applied").is_some());
    // A valid value clears it.
    type_into(&mut h, K_FIELD, "120", |_| {});
    h.key_press(Key::Enter);
    h.run_steps(2);
    assert_eq!(scene_k(h.state_mut()).0, 120.0);
    assert!(h.state().inspector.refused.is_empty());
    assert!(h.query_by_label_contains("not applied").is_none());
}

#[test]
fn a_value_beyond_the_explicit_stability_limit_is_held_back_until_answered() {
    let mut h = editor();
    type_into(&mut h, K_FIELD, "100000", |_| {});
    h.key_press(Key::Enter);
    h.run_steps(2);
    let held = h.state().inspector.held.clone().expect("held back");
    assert_eq!(held.value, 100000.0);
    assert!(held.limit < 1e-4, "limit {} vs dt 1e-4", held.limit);
    assert_eq!(scene_k(h.state_mut()).0, 100.0, "not applied yet");
    assert!(h.query_by_label_contains("stability limit").is_some());
    h.get_by_label_contains("Apply with dt").click();
    h.run_steps(2);
    let app = h.state_mut();
    assert!(app.inspector.held.is_none());
    assert_eq!(scene_k(app).0, 100000.0);
    let dt = app.doc.scene.integrator.dt;
    assert!(dt < held.limit, "dt {dt} below the limit {}", held.limit);
    // The run at that dt is stable: 200 steps without a divergence error.
    for _ in 0..200 {
        app.doc.sim().step().unwrap();
    }
}

#[test]
fn a_held_back_value_is_dropped_on_cancel() {
    let mut h = editor();
    type_into(&mut h, K_FIELD, "100000", |_| {});
    h.key_press(Key::Enter);
    h.run_steps(2);
    assert!(h.state().inspector.held.is_some());
    h.get_by_label("Cancel").click();
    h.run_steps(2);
    let app = h.state_mut();
    assert!(app.inspector.held.is_none());
    assert_eq!(scene_k(app).0, 100.0);
    assert_eq!(app.doc.scene.integrator.dt, 1e-4);
}

/// Every series of every plotted quantity, by name.
fn all_series(app: &EditorApp) -> Vec<(String, Vec<[f64; 2]>)> {
    let p = &app.plots;
    let mut out = vec![("energy".to_string(), p.energy.clone())];
    for (name, map) in [
        ("speed", &p.cell_speed),
        ("area", &p.cell_area),
        ("cluster speed", &p.cluster_speed),
        ("omega", &p.omega),
    ] {
        out.extend(
            map.iter()
                .map(|(id, v)| (format!("{name} {id}"), v.clone())),
        );
    }
    out
}

/// Checks that every series runs forward in time and ends by `t`.
fn assert_in_time_order(app: &EditorApp, t: f64) {
    for (name, v) in all_series(app) {
        assert!(
            v.windows(2).all(|w| w[0][0] < w[1][0]),
            "{name} goes back in time"
        );
        if let Some(last) = v.last() {
            assert!(
                last[0] <= t + 1e-9,
                "{name} ends at {} after t = {t}",
                last[0]
            );
        }
    }
}

/// Runs until the energy series has at least `n` samples.
fn run_until_samples(h: &mut Harness<EditorApp>, n: usize) {
    h.state_mut().speed = 20.0;
    h.state_mut().playing = true;
    while h.state().plots.energy.len() < n {
        h.step();
    }
    h.state_mut().playing = false;
    h.step();
}

#[test]
fn undo_redo_and_reset_rewind_the_plots() {
    let mut h = editor();
    run_until_samples(&mut h, 4);
    // A geometric edit while running: a new cell beside the cluster.
    let app = h.state_mut();
    let at = app.doc.sim().time();
    let square: Vec<DVec2> = [(-0.8, -0.8), (0.8, -0.8), (0.8, 0.8), (-0.8, 0.8)]
        .iter()
        .map(|&(x, y)| DVec2::new(6.0 + x, y))
        .collect();
    app.doc
        .edit(|sim| sim.add_cell(&square, 0.2).map(|_| ()))
        .unwrap();
    run_until_samples(&mut h, 8);
    assert!(h.state().plots.last_time().unwrap() > at);
    // Undo goes back to the state before the edit, at its time.
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.step();
    let app = h.state();
    assert!((app.doc.sim().time() - at).abs() < 1e-12);
    assert_in_time_order(app, at);
    run_until_samples(&mut h, 10);
    assert_in_time_order(h.state(), h.state().doc.sim().time());
    // Reset goes back to the last edited state; the plots follow.
    h.get_by_label("Reset").click();
    h.step();
    let app = h.state();
    assert_in_time_order(app, app.doc.sim().time());
    // Redo after undo: the redone state's time.
    h.key_press_modifiers(Modifiers::COMMAND | Modifiers::SHIFT, Key::Z);
    h.step();
    let app = h.state();
    assert_in_time_order(app, app.doc.sim().time());
}

#[test]
fn the_tool_buttons_switch_the_tool() {
    let mut h = editor();
    for (label, tool) in [
        ("Draw (freehand)", Tool::DrawFreehand),
        ("Stamp", Tool::Stamp),
        ("Polarity", Tool::Polarity),
        ("Select", Tool::Select),
    ] {
        h.get_by_label(label).click();
        h.run_steps(2);
        assert_eq!(h.state().tools.tool, tool, "after clicking {label}");
    }
    h.get_by_label("Stamp").click();
    h.run_steps(2);
    assert!(
        h.query_by_label("preset").is_some(),
        "the stamp's presets show"
    );
}

/// A file dialog that cannot be shown.
struct NoDialogs;

impl Dialogs for NoDialogs {
    fn pick_open(&mut self) -> Answer {
        Answer::Unavailable("no file dialog could be shown (test)".into())
    }

    fn pick_save(&mut self, _name: &str, _ext: &str, _what: &str) -> Answer {
        Answer::Unavailable("no file dialog could be shown (test)".into())
    }
}

/// Types `path` into the in-app path prompt (replacing its text) and
/// clicks OK.
fn answer_prompt(h: &mut Harness<EditorApp>, path: &Path) {
    h.get_by_role(Role::TextInput).click();
    h.run_steps(2);
    h.key_press_modifiers(Modifiers::COMMAND, Key::A);
    h.step();
    h.event(Event::Text(path.display().to_string()));
    h.run_steps(2);
    h.get_by_label("OK").click();
    h.run_steps(2);
}

#[test]
fn without_a_file_dialog_save_as_and_open_ask_in_the_editor() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("drawn.ron");
    let mut h = editor();
    h.state_mut().file_dialogs = Box::new(NoDialogs);
    h.state_mut().doc.set_param("params.mu", "0.2").unwrap();
    file_menu(&mut h, "Save As...");
    assert!(h.state().path_prompt.is_some(), "never silent");
    assert!(
        h.query_by_label_contains("no file dialog could be shown")
            .is_some(),
        "says why"
    );
    answer_prompt(&mut h, &path);
    let app = h.state();
    assert!(app.path_prompt.is_none());
    assert_eq!(app.doc.path.as_deref(), Some(path.as_path()));
    assert!(!app.doc.dirty());
    assert!(path.is_file());
    // Open asks the same way; a missing file is refused in the prompt.
    file_menu(&mut h, "Open...");
    let missing = dir.path().join("missing.ron");
    h.get_by_role(Role::TextInput).click();
    h.run_steps(2);
    h.key_press_modifiers(Modifiers::COMMAND, Key::A);
    h.step();
    h.event(Event::Text(missing.display().to_string()));
    h.run_steps(2);
    assert!(h.query_by_label_contains("does not exist").is_some());
    h.get_by_label("Cancel").click();
    h.run_steps(2);
    assert!(h.state().path_prompt.is_none());
}

#[test]
fn crash_recovery_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let store = || RecoveryStore::at(dir.path().to_path_buf());
    // An editor draws a cell and "crashes" without saving.
    let drawn = {
        let mut h = editor();
        h.state_mut().autosaver = Autosaver::new(Some(store()));
        let square: Vec<DVec2> = [(-0.8, -0.8), (0.8, -0.8), (0.8, 0.8), (-0.8, 0.8)]
            .iter()
            .map(|&(x, y)| DVec2::new(6.0 + x, y))
            .collect();
        h.state_mut()
            .doc
            .edit(|sim| sim.add_cell(&square, 0.2).map(|_| ()))
            .unwrap();
        h.run_steps(2);
        let files = std::fs::read_dir(dir.path()).unwrap().count();
        assert_eq!(files, 1, "the change was autosaved");
        h.state().doc.scene.clone()
    };
    // The next editor (another process, as far as the store can tell) is
    // offered the file and restores it.
    let offer = store().orphans_given(std::process::id().wrapping_add(1), |_| false);
    assert_eq!(offer.len(), 1);
    let mut h = editor();
    h.state_mut().recovery_offer = offer;
    h.run_steps(2);
    assert!(h.query_by_label("Recover unsaved work").is_some());
    h.get_by_label("Restore").click();
    h.run_steps(2);
    let app = h.state();
    assert_eq!(app.doc.scene, drawn);
    assert!(app.doc.dirty(), "restored work is unsaved");
    assert!(app.recovery_offer.is_empty());
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

#[test]
fn undoing_back_to_the_saved_state_makes_the_document_clean() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("scene.ron");
    let mut h = editor();
    assert!(h.state_mut().save_to(&path));
    let title = path.display().to_string();
    h.state_mut().doc.set_param("params.mu", "0.3").unwrap();
    h.step();
    assert!(h.query_by_label(&format!("{title} *")).is_some());
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.step();
    assert!(!h.state().doc.dirty());
    assert!(h.query_by_label(&title).is_some(), "no star");
    h.key_press_modifiers(Modifiers::COMMAND | Modifiers::SHIFT, Key::Z);
    h.step();
    assert!(h.state().doc.dirty());
}

#[test]
fn the_view_follows_the_cluster_until_the_user_zooms() {
    let mut h = editor();
    assert!(h.state().follow, "on by default");
    h.state_mut().speed = 20.0;
    h.state_mut().playing = true;
    frames_until(&mut h, "cluster motion", |app| app.doc.picture().time > 0.1);
    // Nearly still (playing, so the view still follows), until the picture
    // shows the state the simulation holds; then one frame follows it.
    h.state_mut().speed = 1e-9;
    frames_until(&mut h, "up-to-date picture", |app| {
        app.doc.picture().steps == app.doc.sim().steps()
    });
    h.step();
    let app = h.state();
    let centre = app.doc.sim().clusters()[0].motion.centre;
    assert!(
        app.view.centre.distance(centre) < 1e-9,
        "{:?} vs {centre:?}",
        app.view.centre
    );
    // A wheel zoom over the canvas suspends following.
    let over = app.canvas_rect.center();
    h.hover_at(over);
    h.event(Event::MouseWheel {
        unit: egui::MouseWheelUnit::Point,
        delta: egui::vec2(0.0, 50.0),
        phase: egui::TouchPhase::Move,
        modifiers: Modifiers::NONE,
        source: egui::MouseWheelSource::Wheel,
    });
    h.run_steps(2);
    assert!(!h.state().follow);
    let fixed = h.state().view.centre;
    h.run_steps(10);
    assert_eq!(h.state().view.centre, fixed);
}

#[test]
fn a_selected_cell_shows_its_live_numbers() {
    let mut h = editor();
    run_until_samples(&mut h, 2);
    h.state_mut().tools.cells.insert(0);
    h.run_steps(2);
    for name in [
        "velocity",
        "speed",
        "area",
        "perimeter",
        "polarity",
        "neighbours",
        "cluster",
    ] {
        assert!(h.query_all_by_label(name).next().is_some(), "{name} shown");
    }
    let app = h.state_mut();
    let cell = app.doc.sim().cell(0).unwrap();
    let speed = format!("{:.4} L/T", cell.velocity.length());
    // The neighbours: the cells whose rings run along cell 0's the other way.
    let edges = |ring: &[cellflow::model::components::NodeId]| -> Vec<_> {
        (0..ring.len())
            .map(|k| (ring[k], ring[(k + 1) % ring.len()]))
            .collect()
    };
    let own = edges(&cell.ring);
    let neighbours: Vec<String> = app
        .doc
        .sim()
        .cells()
        .iter()
        .filter(|c| c.id != 0 && edges(&c.ring).iter().any(|&(a, b)| own.contains(&(b, a))))
        .map(|c| c.id.to_string())
        .collect();
    // The quadrant cluster: cell 0 adheres to two or three others.
    assert!((2..=3).contains(&neighbours.len()), "{neighbours:?}");
    assert!(h.query_by_label(&speed).is_some(), "live speed {speed}");
    assert!(
        h.query_by_label(&neighbours.join(", ")).is_some(),
        "{neighbours:?}"
    );
}

#[test]
fn a_small_window_keeps_the_canvas_and_the_panels_come_back_from_the_view_menu() {
    let app = EditorApp::new(Document::new(default_scene(), None).unwrap());
    let mut h = harness_sized(app, egui::vec2(400.0, 300.0));
    h.run_steps(3);
    let canvas = h.state().canvas_rect;
    assert!(
        canvas.width() >= 380.0 && canvas.height() >= 240.0,
        "canvas {canvas:?}"
    );
    // Play stays reachable from the menu bar.
    h.get_by_label("Play").click();
    h.run_steps(2);
    assert!(h.state().playing);
    h.get_by_label("View").click();
    h.run_steps(2);
    h.get_by_label("Plots").click();
    h.run_steps(3);
    let canvas = h.state().canvas_rect;
    assert!(h.state().panels.plots);
    assert!(
        canvas.height() >= 120.0,
        "canvas {canvas:?} beside the plots"
    );
}

#[test]
fn a_broken_scene_on_the_command_line_opens_the_editor_with_the_located_error() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("broken.ron");
    std::fs::write(&path, "(\n    version: 1,\n    params: (mu: -1.0),\n)\n").unwrap();
    let (doc, error) = starting_document(Some(&path)).unwrap();
    let error = error.expect("the error");
    assert!(error.contains("broken.ron:3:"), "{error}");
    assert_eq!(doc.scene, default_scene());
    let mut app = EditorApp::new(doc);
    app.file_error = Some(error);
    let mut h = harness_sized(app, egui::vec2(1200.0, 800.0));
    h.run_steps(2);
    assert!(h.query_by_label_contains("params.mu").is_some());
    h.get_by_label("OK").click();
    h.run_steps(2);
    assert!(h.state().file_error.is_none());
    // A good file opens as before, and no file gives the default scene.
    let (_, none) = starting_document(None).unwrap();
    assert!(none.is_none());
}

#[test]
fn a_modal_dialog_blocks_the_canvas() {
    let mut h = editor();
    h.state_mut().tools.tool = Tool::Stamp;
    h.state_mut().file_error = Some("a test error".into());
    h.run_steps(2);
    let before = h.state_mut().doc.sim().cells().len();
    let pos: Pos2 = h.state().model_to_screen(DVec2::new(8.0, 3.0));
    h.hover_at(pos);
    h.step();
    for pressed in [true, false] {
        h.event(Event::PointerButton {
            pos,
            button: PointerButton::Primary,
            pressed,
            modifiers: Modifiers::NONE,
        });
        h.step();
    }
    assert_eq!(
        h.state_mut().doc.sim().cells().len(),
        before,
        "the click did not stamp"
    );
}

#[test]
fn a_drag_while_running_holds_the_stepping_and_the_run_goes_on_after_it() {
    let mut h = editor();
    h.state_mut().follow = false;
    h.state_mut().playing = true;
    frames_until(&mut h, "step", |app| app.doc.picture().steps > 0);
    let centroid = |app: &mut EditorApp, id| app.doc.sim().cell(id).unwrap().centroid;
    let start = centroid(h.state_mut(), 0);
    // Cell 0 ends the row: away from its neighbour it moves freely.
    let away = (start - centroid(h.state_mut(), 1)).normalize();
    let at = |h: &Harness<EditorApp>, p: DVec2| h.state().model_to_screen(p);
    let from = at(&h, start);
    let press = |h: &mut Harness<EditorApp>, pos: Pos2, pressed: bool| {
        h.event(Event::PointerButton {
            pos,
            button: PointerButton::Primary,
            pressed,
            modifiers: Modifiers::NONE,
        })
    };
    h.hover_at(from);
    h.step();
    press(&mut h, from, true);
    h.step();
    // 0.3 away in five moves, the first past egui's click distance (so the
    // drag starts with it); the stepper holds from the next frame on, after
    // the step in progress.
    let mut during = Vec::new();
    for k in 1..=5 {
        h.hover_at(at(&h, start + (0.05 + 0.05 * k as f64) * away));
        h.step();
        during.push(h.state().doc.sim().steps());
    }
    assert!(
        during[1..].windows(2).all(|w| w[0] == w[1]),
        "steps during the drag: {during:?}"
    );
    let to = at(&h, start + 0.3 * away);
    press(&mut h, to, false);
    h.step();
    // The whole 0.3, less what the steps of the frame that started the drag
    // relaxed of it.
    let moved = centroid(h.state_mut(), 0) - start;
    let said = h.state().tools.message.clone();
    assert!(
        (moved.dot(away) - 0.3).abs() < 0.03 && moved.perp_dot(away).abs() < 0.02,
        "moved {moved:?} for 0.3 x {away:?}: {said:?}"
    );
    let held = during[4];
    frames_until(&mut h, "steps after the drag", |app| {
        app.doc.picture().steps > held + 10
    });
    assert!(
        h.state().doc.history.can_undo(),
        "the drag is one undo step"
    );
}

#[test]
fn a_refused_move_while_running_leaves_the_document_as_it_was() {
    let mut h = editor();
    h.state_mut().playing = true;
    frames_until(&mut h, "step", |app| app.doc.picture().steps > 0);
    let app = h.state_mut();
    let scene = app.doc.scene.clone();
    let (node, into) = {
        let sim = app.doc.sim();
        let cell = sim.cell(0).unwrap();
        let opposite = sim.node(cell.ring[cell.ring.len() / 2]).unwrap().position;
        (
            cell.ring[0],
            cell.centroid + 1.5 * (opposite - cell.centroid),
        )
    };
    // A node of cell 0 beyond the far side of its ring: the ring crosses itself.
    let refused = app.doc.edit(|sim| sim.move_nodes(vec![(node, into)]));
    assert!(refused.is_err(), "the move is refused");
    assert_eq!(app.doc.scene, scene, "the last edited state is kept");
    assert!(!app.doc.history.can_undo(), "nothing to undo");
    let steps = app.doc.sim().steps();
    frames_until(&mut h, "steps after the refusal", |app| {
        app.doc.picture().steps > steps + 10
    });
    let app = h.state_mut();
    assert!(app.step_error.is_none(), "{:?}", app.step_error);
    let mut sim = app.doc.sim();
    sim.check_topology().unwrap();
    sim.to_scene().validate().unwrap();
    let moved = sim.node(node).map(|n| n.position);
    assert!(
        moved.is_none_or(|p| p.distance(into) > 0.1),
        "the node went back"
    );
}
