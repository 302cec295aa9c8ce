//! The editor driven headless through egui_kittest: pointer clicks on the real
//! canvas, the inspector's document API, files (the File menu with fake file
//! dialogs, dropped files, exports). No GPU is needed (nothing is rendered to
//! pixels here; see gui_snapshots.rs for images).

use cellflow::gui::files::{Answer, Dialogs};
use cellflow::gui::picture::Picture;
use cellflow::gui::{EditorApp, tools::Tool};
use cellflow::model::components::NodeId;
use cellflow::scene::{default_scene, load};
use egui::{Event, Modifiers, PointerButton, Pos2};
use egui_kittest::Harness;

mod editor_harness;
use editor_harness::{editor_sized, file_menu, frames_until};

use egui_kittest::kittest::Queryable;
use glam::DVec2;
use std::cell::RefCell;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::sync::Arc;

fn editor() -> Harness<'static, EditorApp> {
    editor_sized(egui::vec2(1300.0, 850.0))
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
    app.doc.sim().cells().len()
}

/// The message the tools show, or "" without one.
fn tool_message(app: &EditorApp) -> String {
    app.tools
        .message
        .as_ref()
        .map(|m| m.0.clone())
        .unwrap_or_default()
}

/// Segments shared by the cells with ids `a` and `b`: the edges of one ring
/// that the other traverses the other way.
fn shared_between(app: &mut EditorApp, a: u32, b: u32) -> usize {
    let edges = |id: u32| -> Vec<(NodeId, NodeId)> {
        let ring = app.doc.sim().cell(id).expect("cell").ring;
        (0..ring.len())
            .map(|k| (ring[k], ring[(k + 1) % ring.len()]))
            .collect()
    };
    let of_a = edges(a);
    edges(b)
        .into_iter()
        .filter(|&(u, v)| of_a.contains(&(v, u)))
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
    app.doc.sim().check_topology().unwrap();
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
    assert!(app.doc.dirty());
}

#[test]
fn second_drawn_cell_shares_a_boundary_with_the_first() {
    let mut h = editor();
    draw_square(&mut h, DVec2::new(5.0, 0.0), 0.9);
    // Overlapping the first one slightly on its right side.
    draw_square(&mut h, DVec2::new(6.75, 0.0), 0.9);
    let app = h.state_mut();
    assert_eq!(cell_count(app), 6, "message: {:?}", app.tools.message);
    app.doc.sim().check_topology().unwrap();
    let shared = shared_between(app, 4, 5);
    assert!(shared >= 4, "shared segments: {shared}");
    // The state is a valid scene that builds and runs.
    let state = app.doc.current_state();
    state.validate().unwrap();
    app.doc.sim().step().unwrap();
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
    let msg = tool_message(app);
    assert!(msg.contains("crosses itself"), "message: {msg}");
}

#[test]
fn outline_over_a_cell_is_refused_with_a_message() {
    let mut h = editor();
    let inside = h.state_mut().doc.sim().cell(0).expect("cell 0").centroid;
    draw_square(&mut h, inside, 0.3);
    let app = h.state_mut();
    assert_eq!(cell_count(app), 4);
    let msg = tool_message(app);
    assert!(msg.contains("overlaps cell 0"), "message: {msg}");
}

#[test]
fn changing_mu_while_running_applies_to_the_next_steps() {
    let mut h = editor();
    h.state_mut().playing = true;
    frames_until(&mut h, "step", |app| app.doc.picture().time > 0.0);
    let t0 = h.state().doc.sim().time();
    h.state_mut().doc.set_param("params.mu", "0.25").unwrap();
    let steps = h.state().doc.sim().steps();
    frames_until(&mut h, "step after the edit", |app| {
        app.doc.picture().steps > steps
    });
    let app = h.state_mut();
    let t1 = app.doc.sim().time();
    assert!(t1 > t0, "kept running without a restart: {t0} -> {t1}");
    let sim = app.doc.sim();
    assert!(sim.packed().state.params.iter().all(|p| p.mu == 0.25));
    drop(sim);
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
    assert!(!app.doc.dirty());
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

/// File dialogs that answer every question with one path and note what was
/// asked: `open`, or the extension of the file to save.
struct FakeDialogs {
    answer: PathBuf,
    asked: Rc<RefCell<Vec<String>>>,
}

impl Dialogs for FakeDialogs {
    fn pick_open(&mut self) -> Answer {
        self.asked.borrow_mut().push("open".into());
        Answer::Picked(self.answer.clone())
    }

    fn pick_save(&mut self, _name: &str, ext: &str, _what: &str) -> Answer {
        self.asked.borrow_mut().push(ext.into());
        Answer::Picked(self.answer.clone())
    }
}

/// Makes the editor's file dialogs answer `path`; returns the log of questions.
fn dialogs_answer(h: &mut Harness<EditorApp>, path: &Path) -> Rc<RefCell<Vec<String>>> {
    let asked = Rc::new(RefCell::new(Vec::new()));
    h.state_mut().file_dialogs = Box::new(FakeDialogs {
        answer: path.to_path_buf(),
        asked: asked.clone(),
    });
    asked
}

/// A file dropped onto the window, as the windowing integration hands it over.
#[derive(Debug)]
struct Dropped(PathBuf);

impl egui::DroppedFile for Dropped {
    fn path(&self) -> &Path {
        &self.0
    }

    fn bytes(&self) -> Result<Vec<u8>, String> {
        std::fs::read(&self.0).map_err(|e| e.to_string())
    }
}

fn drop_file(h: &mut Harness<EditorApp>, path: &Path) {
    h.input_mut()
        .dropped_files
        .push(Arc::new(Dropped(path.to_path_buf())));
    h.run_steps(2);
}

const BAD_SCENE: &str = "(\n    version: 1,\n    params: (mu: -1.0),\n)\n";

#[test]
fn a_dropped_scene_file_opens() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/fig4_cluster_n10.ron");
    let mut h = editor();
    drop_file(&mut h, &path);
    let app = h.state_mut();
    assert_eq!(app.file_error, None);
    assert_eq!(app.doc.path.as_deref(), Some(path.as_path()));
    assert_eq!(app.doc.scene, load(&path).unwrap());
    assert_eq!(cell_count(app), 10);
}

#[test]
fn a_dropped_bad_file_leaves_the_scene_and_shows_the_located_error() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.ron");
    std::fs::write(&path, BAD_SCENE).unwrap();
    let mut h = editor();
    let before = h.state_mut().doc.current_state();
    drop_file(&mut h, &path);
    let app = h.state_mut();
    assert_eq!(app.doc.current_state(), before);
    assert_eq!(app.doc.path, None);
    let shown = app.file_error.clone().unwrap();
    assert!(shown.contains("bad.ron:3:"), "{shown}");
    assert!(h.query_by_label_contains("params.mu").is_some());
}

#[test]
fn open_from_the_menu_asks_the_dialog_and_opens_its_answer() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/fig4_cluster_n10.ron");
    let mut h = editor();
    let asked = dialogs_answer(&mut h, &path);
    file_menu(&mut h, "Open...");
    assert_eq!(*asked.borrow(), ["open"]);
    let app = h.state_mut();
    assert_eq!(app.doc.path.as_deref(), Some(path.as_path()));
    assert_eq!(cell_count(app), 10);
}

#[test]
fn save_as_from_the_menu_writes_the_chosen_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("chosen.ron");
    let mut h = editor();
    draw_square(&mut h, DVec2::new(5.0, 0.0), 0.9);
    assert!(h.state().doc.dirty());
    let asked = dialogs_answer(&mut h, &path);
    file_menu(&mut h, "Save As...");
    assert_eq!(*asked.borrow(), ["ron"]);
    let app = h.state_mut();
    assert!(!app.doc.dirty());
    assert_eq!(app.doc.path.as_deref(), Some(path.as_path()));
    assert_eq!(load(&path).unwrap(), app.doc.current_state());
}

#[test]
fn export_canvas_as_png_from_the_menu() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("canvas.png");
    let mut h = editor();
    let asked = dialogs_answer(&mut h, &path);
    file_menu(&mut h, "Export canvas as PNG...");
    assert_eq!(*asked.borrow(), ["png"]);
    let app = h.state();
    assert_eq!(app.file_error, None);
    let png = tiny_skia::Pixmap::load_png(&path).unwrap();
    let rect = app.canvas_rect;
    assert_eq!(
        (png.width(), png.height()),
        (rect.width() as u32, rect.height() as u32)
    );
    let rgb = |p: &tiny_skia::PremultipliedColorU8| [p.red(), p.green(), p.blue()];
    let background = cellflow::render::colour::BACKGROUND;
    let drawn = png.pixels().iter().filter(|p| rgb(p) != background).count();
    assert!(drawn > png.pixels().len() / 20, "{drawn} drawn pixels");
    // Each cell in the renderer's colour, where the canvas shows it (a point
    // below the centroid, clear of the polarity arrow).
    let pic = Picture::of(&h.state().doc.sim(), None);
    assert_eq!(pic.cells.len(), 4);
    for (c, cell) in pic.cells.iter().enumerate() {
        let at = h
            .state()
            .model_to_screen(cell.centroid - DVec2::new(0.0, 0.3))
            - rect.min;
        let pixel = png.pixel(at.x as u32, at.y as u32).unwrap();
        let colour = cellflow::render::colour::cell_colour(c);
        assert_eq!(rgb(&pixel), colour, "cell {c} at {at:?}");
    }
}

#[test]
fn export_series_as_csv_from_the_menu_writes_every_recorded_sample() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("series.csv");
    let mut h = editor();
    h.state_mut().speed = 20.0;
    h.state_mut().playing = true;
    while h.state().plots.energy.len() < 3 {
        h.step();
    }
    h.state_mut().playing = false;
    h.step();
    let asked = dialogs_answer(&mut h, &path);
    file_menu(&mut h, "Export plotted series as CSV...");
    assert_eq!(*asked.borrow(), ["csv"]);
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("series,id,t,value"));
    let mut read: BTreeMap<(String, String), Vec<[f64; 2]>> = BTreeMap::new();
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f.len(), 4, "{line}");
        let t = f[2].parse().unwrap();
        let v = f[3].parse().unwrap();
        read.entry((f[0].into(), f[1].into()))
            .or_default()
            .push([t, v]);
    }
    let plots = &h.state().plots;
    let mut expected: BTreeMap<(String, String), Vec<[f64; 2]>> = BTreeMap::new();
    let series = [
        ("cell_speed", &plots.cell_speed),
        ("cell_area", &plots.cell_area),
        ("cluster_speed", &plots.cluster_speed),
        ("cluster_omega", &plots.omega),
    ];
    for (name, map) in series {
        for (id, v) in map {
            expected.insert((name.into(), id.to_string()), v.clone());
        }
    }
    expected.insert(("energy".into(), String::new()), plots.energy.clone());
    assert_eq!(plots.cell_speed.len(), 4);
    assert_eq!(read, expected);
}

#[test]
fn the_inspector_gives_selected_cells_a_kind() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/two_kinds_sorting.ron");
    let mut h = editor();
    drop_file(&mut h, &path);
    h.state_mut().tools.cells = [0].into_iter().collect();
    h.run_steps(2);
    let kind_of_cell_0 = |app: &mut EditorApp| {
        let sim = app.doc.sim();
        let view = sim.packed();
        let c = view
            .cell_ids
            .iter()
            .position(|&id| id == 0)
            .expect("cell 0");
        view.state.kind[c]
    };
    assert_eq!(kind_of_cell_0(h.state_mut()), 1, "cell 0 starts light");
    assert!(
        h.query_all_by_label_contains("gamma_b light-dark")
            .next()
            .is_some(),
        "the inspector shows the pair's boundary tension"
    );
    h.get_by_label("kind").click();
    h.run_steps(2);
    h.get_by_label("dark").click();
    h.run_steps(2);
    let app = h.state_mut();
    let o = app
        .doc
        .scene
        .cells
        .iter()
        .find(|o| o.id == 0)
        .expect("override");
    assert_eq!(o.kind.as_deref(), Some("dark"));
    assert_eq!(kind_of_cell_0(app), 2, "the simulation took the new kind");
}
