//! The editor application: layout (menu, tools and run controls, inspector,
//! plots, canvas), run control (the stepping thread's speed and pause), the view
//! following the cells, files (native dialogs or the in-app prompt), the
//! unsaved-changes and recovery prompts, and the autosave. `EditorApp::show`
//! is the whole UI, driven by eframe and by the kittest tests alike.
//!
//! Stepping runs on a thread of its own (`live`): each frame tells it to run
//! at the set speed or to pause, takes its samples for the plots and draws
//! its latest picture; edits, undo and saves lock the simulation between two
//! of its steps.

use super::canvas::{Canvas, Overlays};
use super::document::Document;
use super::files::{Answer, Dialogs, NativeDialogs, PathPrompt, PathPurpose, Pending, Recent};
use super::inspector::Inspector;
use super::live::SteppingRate;
use super::plots::Plots;
use super::recovery::{Autosaver, Recovered};
use super::tools::{Preset, Tool, ToolState};
use super::view::View;
use crate::render::{RenderOptions, View as RenderView, save_png};
use crate::scene::default_scene;
use egui::{Key, Modifiers, Rect, Ui};
use glam::DVec2;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Below this window width (points) the side panels and the plots are
/// folded away when the window shrinks to it, so the canvas keeps its room;
/// the menu bar's buttons bring them back.
const COMPACT_WIDTH: f32 = 800.0;

/// Below this window height the panels fold away as below [`COMPACT_WIDTH`].
const COMPACT_HEIGHT: f32 = 500.0;

/// The plots take at most this share of the window height.
const PLOTS_MAX_SHARE: f32 = 0.45;

/// Which panels are shown around the canvas.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Panels {
    /// Run controls, tools, view (left).
    pub tools: bool,
    /// The inspector (right).
    pub inspector: bool,
    /// The plots (bottom).
    pub plots: bool,
}

impl Panels {
    const ALL: Panels = Panels {
        tools: true,
        inspector: true,
        plots: true,
    };
    const NONE: Panels = Panels {
        tools: false,
        inspector: false,
        plots: false,
    };
}

/// Frames-per-second meter over the last second.
#[derive(Clone, Debug, Default)]
pub struct Fps {
    frames: Vec<Instant>,
}

impl Fps {
    /// Records a frame.
    pub fn tick(&mut self) {
        let now = Instant::now();
        self.frames.push(now);
        self.frames
            .retain(|t| now.duration_since(*t) <= Duration::from_secs(1));
    }

    /// Frames in the last second.
    pub fn value(&self) -> usize {
        self.frames.len()
    }
}

/// The editor.
pub struct EditorApp {
    /// The open document.
    pub doc: Document,
    /// Canvas view.
    pub view: View,
    /// Fit the view on the next frame.
    pub fit: bool,
    /// Tools and selection.
    pub tools: ToolState,
    /// Canvas overlays.
    pub overlays: Overlays,
    /// Keep the tracked cells (the selection, else the largest cluster) at
    /// the canvas centre while running; a manual pan or zoom switches it off.
    pub follow: bool,
    /// Whether the simulation runs.
    pub playing: bool,
    /// Simulated time per wall-clock second.
    pub speed: f64,
    /// Live plots.
    pub plots: Plots,
    /// Parameter inspector.
    pub inspector: Inspector,
    /// A file error (load or save), shown until dismissed.
    pub file_error: Option<String>,
    /// The in-app path prompt, when no native file dialog is available.
    pub path_prompt: Option<PathPrompt>,
    /// Recovery files of editors that ended without saving, offered for
    /// restoring at start.
    pub recovery_offer: Vec<Recovered>,
    /// Writes the document to its recovery file every few seconds of changes.
    pub autosaver: Autosaver,
    /// Which panels are shown.
    pub panels: Panels,
    /// Whether the window was compact last frame.
    compact: bool,
    /// The last step error (running stops).
    pub step_error: Option<String>,
    /// An action waiting for the unsaved-changes answer.
    pub pending: Option<Pending>,
    /// Recent files.
    pub recent: Recent,
    /// Where file paths are asked for (the native dialogs; a fake in tests).
    pub file_dialogs: Box<dyn Dialogs>,
    /// Where the canvas was drawn last frame.
    pub canvas_rect: Rect,
    /// Frame rate meter.
    pub fps: Fps,
    /// Steps taken in the background since the frame before, and their wall time.
    pub last_rate: SteppingRate,
    /// Show the frame rate (off in snapshot tests, where it varies).
    pub show_fps: bool,
    /// Paint the canvas background as a rectangle. Off in the window, which
    /// clears to the background colour instead ([`eframe::App::clear_color`]):
    /// a software renderer shades every pixel of a rectangle (about 6 ms a
    /// frame under llvmpipe) but clears for nearly nothing. On for offscreen
    /// renders (snapshot tests), whose clear colour is transparent.
    pub paint_background: bool,
    allow_close: bool,
}

impl EditorApp {
    /// An editor on `doc`, with no recent-files store (tests).
    pub fn new(doc: Document) -> Self {
        Self {
            doc,
            view: View::default(),
            fit: true,
            follow: true,
            tools: ToolState::default(),
            overlays: Overlays::default(),
            playing: false,
            speed: 1.0,
            plots: Plots::default(),
            inspector: Inspector::default(),
            file_error: None,
            path_prompt: None,
            recovery_offer: Vec::new(),
            autosaver: Autosaver::new(None),
            panels: Panels::ALL,
            compact: false,
            step_error: None,
            pending: None,
            recent: Recent::default(),
            file_dialogs: Box::new(NativeDialogs::default()),
            canvas_rect: Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(1.0, 1.0)),
            fps: Fps::default(),
            last_rate: SteppingRate::default(),
            show_fps: true,
            paint_background: false,
            allow_close: false,
        }
    }

    /// Screen position of a model point on the canvas (as of the last frame).
    pub fn model_to_screen(&self, p: DVec2) -> egui::Pos2 {
        self.view.to_screen(self.canvas_rect, p)
    }

    /// Opens `path`; on error the current document stays and the located error
    /// is shown. Returns whether it opened.
    pub fn open_path(&mut self, path: &Path) -> bool {
        match Document::load(path) {
            Ok(doc) => {
                self.replace(doc);
                self.recent.add(path);
                true
            }
            Err(e) => {
                self.file_error = Some(format!("cannot open {}:\n{e}", path.display()));
                false
            }
        }
    }

    fn replace(&mut self, doc: Document) {
        self.autosaver.forget();
        self.doc = doc;
        self.plots.clear();
        self.tools = ToolState {
            tool: self.tools.tool,
            preset: self.tools.preset,
            ..ToolState::default()
        };
        self.playing = false;
        self.step_error = None;
        self.file_error = None;
        self.fit = true;
    }

    /// Saves to `path` (atomically); errors are shown.
    pub fn save_to(&mut self, path: &Path) -> bool {
        match self.doc.save(path) {
            Ok(()) => {
                self.recent.add(path);
                true
            }
            Err(e) => {
                self.file_error = Some(format!("cannot save:\n{e}"));
                false
            }
        }
    }

    /// Saves to the document's file, or asks for one (`then` goes on after a
    /// save the in-app prompt asks for). Returns whether it saved now.
    fn save(&mut self, then: Option<Pending>) -> bool {
        match self.doc.path.clone() {
            Some(p) => self.save_to(&p),
            None => {
                self.save_as(then);
                false
            }
        }
    }

    fn save_as(&mut self, then: Option<Pending>) {
        let name = format!("{}.ron", self.doc.scene.name_or("scene"));
        let answer = self.file_dialogs.pick_save(&name, "ron", "cellflow scene");
        self.answered(PathPurpose::SaveScene(then), &name, answer);
    }

    /// Acts on a file dialog's `answer` for `purpose`: uses the path, or
    /// opens the in-app prompt (suggesting `name`) when there was no dialog.
    fn answered(&mut self, purpose: PathPurpose, name: &str, answer: Answer) {
        match answer {
            Answer::Picked(p) => self.use_path(purpose, &p),
            Answer::Cancelled => {}
            Answer::Unavailable(why) => {
                self.path_prompt = Some(PathPrompt::new(purpose, name, why));
            }
        }
    }

    /// Does what `purpose` asked a path for, with `path`.
    fn use_path(&mut self, purpose: PathPurpose, path: &Path) {
        match purpose {
            PathPurpose::Open => {
                self.open_path(path);
            }
            PathPurpose::SaveScene(then) => {
                if self.save_to(path)
                    && let Some(action) = then
                {
                    self.perform(action);
                }
            }
            PathPurpose::ExportPng => self.export_png_to(path),
            PathPurpose::ExportCsv => self.export_csv_to(path),
        }
    }

    /// Runs `action` now, or asks first if there are unsaved changes.
    pub fn request(&mut self, action: Pending) {
        if self.doc.dirty() {
            self.pending = Some(action);
        } else {
            self.perform(action);
        }
    }

    fn perform(&mut self, action: Pending) {
        match action {
            Pending::New => {
                if let Ok(doc) = Document::new(default_scene(), None) {
                    self.replace(doc);
                }
            }
            Pending::Open(Some(p)) => {
                self.open_path(&p);
            }
            Pending::Open(None) => {
                let answer = self.file_dialogs.pick_open();
                self.answered(PathPurpose::Open, "", answer);
            }
            Pending::Close => {
                self.autosaver.forget();
                self.allow_close = true;
            }
        }
    }

    /// Puts the simulation back to the last edited state; the plots rewind.
    fn reset(&mut self) {
        self.doc.reset();
        self.plots.rewind(self.doc.sim().time());
        self.step_error = None;
    }

    /// Undoes the last edit; the plots rewind to the state's time.
    pub fn undo(&mut self) {
        if self.doc.undo() {
            self.plots.rewind(self.doc.sim().time());
        }
    }

    /// Redoes the last undone edit; the plots rewind to the state's time.
    pub fn redo(&mut self) {
        if self.doc.redo() {
            self.plots.rewind(self.doc.sim().time());
        }
    }

    fn export_png(&mut self) {
        let answer = self
            .file_dialogs
            .pick_save("canvas.png", "png", "PNG image");
        self.answered(PathPurpose::ExportPng, "canvas.png", answer);
    }

    fn export_png_to(&mut self, path: &Path) {
        let rect = self.canvas_rect;
        let opts = RenderOptions {
            width: rect.width().max(1.0) as u32,
            height: rect.height().max(1.0) as u32,
            view: RenderView::Fixed {
                centre: self.view.centre,
                half_width: self.view.half_width,
            },
            show_nodes: self.overlays.nodes,
            show_polarity: self.overlays.polarity,
            tension_range: None,
        };
        let walls = self.doc.scene.walls;
        let saved = save_png(path, self.doc.sim().packed().state, walls.as_ref(), &opts);
        if let Err(e) = saved {
            self.file_error = Some(format!("cannot export the canvas:\n{e}"));
        }
    }

    fn export_csv(&mut self) {
        let answer = self.file_dialogs.pick_save("series.csv", "csv", "CSV");
        self.answered(PathPurpose::ExportCsv, "series.csv", answer);
    }

    fn export_csv_to(&mut self, path: &Path) {
        if let Err(e) = crate::atomic_file::write_atomic(path, self.plots.to_csv().as_bytes()) {
            self.file_error = Some(format!("cannot write {}: {e}", path.display()));
        }
    }

    /// Where the view follows: the selected cells' mean centroid, else the
    /// centre of the cluster with the most cells (the last of equals).
    fn follow_target(&self) -> Option<DVec2> {
        let pic = self.doc.picture();
        let picked: Vec<DVec2> = pic
            .cells
            .iter()
            .filter(|c| self.tools.cells.contains(&c.id))
            .map(|c| c.centroid)
            .collect();
        if !picked.is_empty() {
            return Some(picked.iter().sum::<DVec2>() / picked.len() as f64);
        }
        let mut sizes = vec![0usize; pic.clusters.len()];
        for c in &pic.cells {
            sizes[c.cluster as usize] += 1;
        }
        let largest = (0..sizes.len()).max_by_key(|&k| sizes[k])?;
        Some(pic.clusters[largest].0)
    }

    /// Tells the stepper to run at the set speed while playing (and no drag
    /// is in progress) or to pause, and takes what it did since the last
    /// frame: its samples for the plots, its rate, and a step error, which
    /// stops playing.
    pub fn run_frame(&mut self, ctx: &egui::Context) {
        if let Some(e) = self.doc.take_failure() {
            self.playing = false;
            self.step_error = Some(e.to_string());
        }
        let run = self.playing && !self.doc.dragging();
        if let Err(e) = self.doc.run(run.then_some(self.speed), ctx) {
            self.playing = false;
            self.step_error = Some(format!("cannot start stepping: {e}"));
        }
        self.last_rate = self.doc.take_rate();
        self.plots.ingest(&mut self.doc.take_samples());
    }

    fn shortcuts(&mut self, ui: &Ui) {
        if ui.ctx().egui_wants_keyboard_input() {
            return;
        }
        let cmd_shift = Modifiers::COMMAND | Modifiers::SHIFT;
        let (redo, undo, save_as, save, open, new) = ui.input_mut(|i| {
            (
                i.consume_key(cmd_shift, Key::Z),
                i.consume_key(Modifiers::COMMAND, Key::Z),
                i.consume_key(cmd_shift, Key::S),
                i.consume_key(Modifiers::COMMAND, Key::S),
                i.consume_key(Modifiers::COMMAND, Key::O),
                i.consume_key(Modifiers::COMMAND, Key::N),
            )
        });
        if redo {
            self.redo();
        } else if undo {
            self.undo();
        }
        if save_as {
            self.save_as(None);
        } else if save {
            self.save(None);
        }
        if open {
            self.request(Pending::Open(None));
        }
        if new {
            self.request(Pending::New);
        }
    }

    fn menu(&mut self, ui: &mut Ui) {
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button("File", |ui| self.file_menu(ui));
            ui.menu_button("Edit", |ui| {
                let undo = egui::Button::new("Undo").shortcut_text("Ctrl+Z");
                if ui.add_enabled(self.doc.history.can_undo(), undo).clicked() {
                    self.undo();
                }
                let redo = egui::Button::new("Redo").shortcut_text("Ctrl+Shift+Z");
                if ui.add_enabled(self.doc.history.can_redo(), redo).clicked() {
                    self.redo();
                }
            });
            ui.menu_button("View", |ui| {
                let p = &mut self.panels;
                ui.checkbox(&mut p.tools, "Run controls and tools");
                ui.checkbox(&mut p.inspector, "Inspector");
                ui.checkbox(&mut p.plots, "Plots");
            });
            ui.separator();
            let label = if self.playing { "Pause" } else { "Play" };
            if ui.button(label).clicked() {
                self.toggle_play();
            }
            let title = self
                .doc
                .path
                .as_ref()
                .map_or("(unsaved scene)".to_string(), |p| p.display().to_string());
            ui.label(format!(
                "{title}{}",
                if self.doc.dirty() { " *" } else { "" }
            ));
            if let Some(e) = &self.autosaver.error {
                ui.colored_label(egui::Color32::from_rgb(190, 0, 0), "autosave failed")
                    .on_hover_text(e.clone());
            }
        });
    }

    fn file_menu(&mut self, ui: &mut Ui) {
        let item =
            |text: &'static str, keys: &'static str| egui::Button::new(text).shortcut_text(keys);
        if ui.add(item("New", "Ctrl+N")).clicked() {
            self.request(Pending::New);
        }
        if ui.add(item("Open...", "Ctrl+O")).clicked() {
            self.request(Pending::Open(None));
        }
        ui.menu_button("Open recent", |ui| {
            if self.recent.files.is_empty() {
                ui.label("(none)");
            }
            for p in self.recent.files.clone() {
                if ui.button(p.display().to_string()).clicked() {
                    self.request(Pending::Open(Some(p)));
                }
            }
        });
        if ui.add(item("Save", "Ctrl+S")).clicked() {
            self.save(None);
        }
        if ui.add(item("Save As...", "Ctrl+Shift+S")).clicked() {
            self.save_as(None);
        }
        ui.separator();
        if ui.button("Export canvas as PNG...").clicked() {
            self.export_png();
        }
        if ui.button("Export plotted series as CSV...").clicked() {
            self.export_csv();
        }
    }

    fn toggle_play(&mut self) {
        self.playing = !self.playing;
        self.step_error = None;
    }

    fn controls(&mut self, ui: &mut Ui) {
        ui.heading("Run");
        ui.horizontal(|ui| {
            let label = if self.playing { "Pause" } else { "Play" };
            if ui.button(label).clicked() {
                self.toggle_play();
            }
            if ui.button("Step").clicked() {
                match self.doc.step() {
                    Ok(()) => self.plots.ingest(&mut self.doc.take_samples()),
                    Err(e) => self.step_error = Some(e.to_string()),
                }
            }
            if ui.button("Reset").clicked() {
                self.reset();
            }
        });
        ui.horizontal(|ui| {
            let name = ui.label("speed");
            ui.add(
                egui::DragValue::new(&mut self.speed)
                    .range(0.001..=100.0)
                    .speed(0.05)
                    .suffix(" T/s")
                    .update_while_editing(false),
            )
            .labelled_by(name.id)
            .on_hover_text("Simulated time per second of wall time (a scene whose steps take longer runs as fast as they go).");
        });
        let pic = self.doc.picture();
        ui.label(format!("t = {:.4}   steps {}", pic.time, pic.steps));
        if self.show_fps {
            if self.playing {
                ui.label(format!(
                    "{} fps, {} steps/frame",
                    self.fps.value(),
                    self.last_rate.steps
                ));
                ui.label(format!(
                    "stepping {:.1} ms/frame",
                    self.last_rate.busy.as_secs_f64() * 1e3
                ));
            } else {
                ui.label("paused");
            }
        }
        if let Some(e) = &self.step_error {
            ui.colored_label(egui::Color32::from_rgb(190, 0, 0), e);
        }
        ui.separator();
        ui.heading("Tools");
        for t in Tool::ALL {
            ui.selectable_value(&mut self.tools.tool, t, t.label());
        }
        if self.tools.tool == Tool::Stamp {
            egui::ComboBox::from_label("preset")
                .selected_text(self.tools.preset.label())
                .show_ui(ui, |ui| {
                    for p in [
                        Preset::Round,
                        Preset::Ellipse,
                        Preset::Cluster(2),
                        Preset::Cluster(3),
                        Preset::Cluster(4),
                        Preset::Cluster(7),
                    ] {
                        ui.selectable_value(&mut self.tools.preset, p, p.label());
                    }
                });
        }
        if matches!(self.tools.tool, Tool::DrawPolygon) {
            ui.label("Click vertices; click the first one or press Enter to close.");
        }
        ui.separator();
        ui.heading("View");
        ui.checkbox(&mut self.follow, "follow the cells").on_hover_text(
            "While running, keep the selected cells (or the largest cluster) at the centre. Panning or zooming switches it off.",
        );
        if ui.button("Fit to view").clicked() {
            self.fit = true;
        }
        let o = &mut self.overlays;
        ui.checkbox(&mut o.nodes, "nodes");
        ui.checkbox(&mut o.node_velocities, "node velocities");
        ui.checkbox(&mut o.cell_velocities, "cell velocities");
        ui.checkbox(&mut o.events, "topology events");
        ui.checkbox(&mut o.polarity, "polarity");
        ui.checkbox(&mut o.cluster, "cluster centre, rotation");
    }

    /// The modal windows, centred and blocking the rest of the window: a
    /// file error, the unsaved-changes question, the in-app path prompt and
    /// the recovery offer.
    fn dialogs(&mut self, ui: &Ui) {
        let ctx = ui.ctx().clone();
        if let Some(e) = self.file_error.clone() {
            egui::Modal::new(egui::Id::unique("file_error")).show(&ctx, |ui| {
                ui.heading("File error");
                ui.label(egui::RichText::new(e).monospace());
                if ui.button("OK").clicked() {
                    self.file_error = None;
                }
            });
        } else if let Some(action) = self.pending.clone() {
            egui::Modal::new(egui::Id::unique("unsaved")).show(&ctx, |ui| {
                ui.heading("Unsaved changes");
                ui.label("The scene has unsaved changes.");
                ui.horizontal(|ui| {
                    if ui.button("Save").clicked() {
                        self.pending = None;
                        if self.save(Some(action.clone())) {
                            self.perform(action.clone());
                        }
                    }
                    if ui.button("Discard").clicked() {
                        self.pending = None;
                        self.perform(action.clone());
                    }
                    if ui.button("Cancel").clicked() {
                        self.pending = None;
                    }
                });
            });
        } else if self.path_prompt.is_some() {
            self.path_prompt_ui(&ctx);
        } else if !self.recovery_offer.is_empty() {
            self.recovery_ui(&ctx);
        }
    }

    /// The in-app path prompt: why the native dialog was not used, the path,
    /// the recent files, OK and Cancel.
    fn path_prompt_ui(&mut self, ctx: &egui::Context) {
        let Some(mut prompt) = self.path_prompt.take() else {
            return;
        };
        let mut done = None;
        egui::Modal::new(egui::Id::unique("path_prompt")).show(ctx, |ui| {
            ui.heading(prompt.purpose.title());
            ui.weak(format!("{}; type the path here instead.", prompt.why));
            let field = ui.add(
                egui::TextEdit::singleline(&mut prompt.text)
                    .desired_width(420.0)
                    .hint_text("path/to/file"),
            );
            let problem = prompt.problem();
            if let Some(p) = &problem {
                ui.colored_label(egui::Color32::from_rgb(190, 0, 0), p);
            } else if !matches!(prompt.purpose, PathPurpose::Open)
                && Path::new(prompt.text.trim()).exists()
            {
                ui.label("The file exists and will be replaced.");
            }
            if !self.recent.files.is_empty() {
                ui.label("Recent files:");
                for f in &self.recent.files {
                    if ui.link(f.display().to_string()).clicked() {
                        prompt.text = f.display().to_string();
                    }
                }
            }
            let enter = field.lost_focus() && ui.input(|i| i.key_pressed(Key::Enter));
            ui.horizontal(|ui| {
                let ok = ui
                    .add_enabled(problem.is_none(), egui::Button::new("OK"))
                    .clicked();
                if (ok || enter) && problem.is_none() {
                    done = Some(true);
                }
                if ui.button("Cancel").clicked() {
                    done = Some(false);
                }
            });
        });
        match done {
            Some(true) => {
                let path = PathBuf::from(prompt.text.trim());
                self.use_path(prompt.purpose, &path);
            }
            Some(false) => {}
            None => self.path_prompt = Some(prompt),
        }
    }

    /// The offer to restore what editors that ended without saving had.
    fn recovery_ui(&mut self, ctx: &egui::Context) {
        let mut chosen = None;
        egui::Modal::new(egui::Id::unique("recovery")).show(ctx, |ui| {
            ui.heading("Recover unsaved work");
            ui.label("An editor ended without saving these changes:");
            for (k, r) in self.recovery_offer.iter().enumerate() {
                ui.horizontal(|ui| {
                    ui.label(r.describe());
                    if ui.button("Restore").clicked() {
                        chosen = Some((k, true));
                    }
                    if ui.button("Discard").clicked() {
                        chosen = Some((k, false));
                    }
                });
            }
            if ui
                .button("Later")
                .on_hover_text("Keep the files and ask again at the next start.")
                .clicked()
            {
                self.recovery_offer.clear();
            }
        });
        if let Some((k, restore)) = chosen {
            let r = self.recovery_offer.remove(k);
            if restore {
                self.restore(&r);
            } else {
                r.discard();
            }
        }
    }

    /// Opens recovered work as the document (unsaved, with the path it had);
    /// the recovery file goes once the document is open, since the autosave
    /// now keeps its own.
    pub fn restore(&mut self, recovered: &Recovered) {
        let doc = recovered
            .load()
            .and_then(|scene| Document::new(scene, recovered.document.clone()));
        match doc {
            Ok(mut doc) => {
                doc.mark_unsaved();
                self.replace(doc);
                recovered.discard();
            }
            Err(e) => {
                self.file_error = Some(format!("cannot restore {}:\n{e}", recovered.file.display()))
            }
        }
    }

    /// Folds the panels away when the window becomes compact and brings them
    /// back when it grows again.
    fn fit_panels(&mut self, screen: Rect) {
        let compact = screen.width() < COMPACT_WIDTH || screen.height() < COMPACT_HEIGHT;
        if compact != self.compact {
            self.panels = if compact { Panels::NONE } else { Panels::ALL };
            self.compact = compact;
        }
    }

    /// Moves the view with the tracked cells while running (when following).
    fn follow_cells(&mut self) {
        if self.follow
            && self.playing
            && let Some(target) = self.follow_target()
        {
            self.view.centre = target;
        }
    }

    /// The whole UI for one frame.
    pub fn show(&mut self, ui: &mut Ui) {
        self.fps.tick();
        let ctx = ui.ctx().clone();
        if ctx.input(|i| i.viewport().close_requested()) {
            if self.doc.dirty() && !self.allow_close {
                ctx.send_viewport_cmd(egui::ViewportCommand::CancelClose);
                self.pending = Some(Pending::Close);
            }
        } else if self.allow_close {
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
        }
        let dropped: Vec<PathBuf> = ctx.input(|i| {
            i.raw
                .dropped_files
                .iter()
                .map(|f| f.path().to_path_buf())
                .filter(|p| !p.as_os_str().is_empty())
                .collect()
        });
        if let Some(p) = dropped.into_iter().next() {
            self.request(Pending::Open(Some(p)));
        }
        self.shortcuts(ui);
        self.run_frame(&ctx);
        self.follow_cells();
        let (doc, now) = (&self.doc, Instant::now());
        self.autosaver.tick(
            now,
            doc.revision(),
            doc.dirty(),
            doc.path.as_deref(),
            &doc.scene,
        );
        if let Some(wait) = self
            .autosaver
            .next_write_in(now, doc.revision(), doc.dirty())
        {
            ctx.request_repaint_after(wait);
        }
        self.fit_panels(ctx.content_rect());

        egui::Panel::top("menu").show(ui, |ui| self.menu(ui));
        if self.panels.tools {
            egui::Panel::left("tools")
                .default_size(190.0)
                .max_size(0.3 * ctx.content_rect().width())
                .show(ui, |ui| {
                    egui::ScrollArea::vertical().show(ui, |ui| self.controls(ui));
                });
        }
        if self.panels.inspector {
            egui::Panel::right("inspector")
                .default_size(250.0)
                .max_size(0.35 * ctx.content_rect().width())
                .show(ui, |ui| {
                    egui::ScrollArea::vertical().show(ui, |ui| {
                        self.inspector.error_ui(ui);
                        self.inspector.held_ui(ui, &mut self.doc);
                        let selected = self.tools.cells.clone();
                        self.inspector.cells_ui(ui, &mut self.doc, &selected);
                        ui.separator();
                        self.inspector.scene_ui(ui, &mut self.doc);
                    });
                });
        }
        if self.panels.plots {
            let pic = self.doc.picture();
            egui::Panel::bottom("plots")
                .resizable(true)
                .default_size(220.0)
                .max_size(PLOTS_MAX_SHARE * ctx.content_rect().height())
                .show(ui, |ui| {
                    self.plots
                        .ui(ui, &self.doc.scene, &self.tools.cells, &pic.log)
                });
        }
        let mut view_moved = false;
        egui::CentralPanel::no_frame().show(ui, |ui| {
            let canvas = Canvas {
                doc: &mut self.doc,
                view: &mut self.view,
                tools: &mut self.tools,
                overlays: &self.overlays,
                paint_background: self.paint_background,
                view_moved: &mut view_moved,
            };
            self.canvas_rect = canvas.show(ui, &mut self.fit);
        });
        if view_moved {
            self.follow = false;
        }
        self.dialogs(ui);
        // While playing, the stepper asks for a frame with each new picture.
        if self.tools.message.is_some() {
            ctx.request_repaint();
        }
    }
}

impl eframe::App for EditorApp {
    fn ui(&mut self, ui: &mut Ui, _frame: &mut eframe::Frame) {
        self.show(ui);
    }

    /// The canvas background: the only part of the window no panel covers.
    fn clear_color(&self, _visuals: &egui::Visuals) -> [f32; 4] {
        let [r, g, b] = crate::render::colour::BACKGROUND;
        egui::Color32::from_rgb(r, g, b).to_normalized_gamma_f32()
    }
}

/// Scene name helper.
trait NameOr {
    fn name_or(&self, fallback: &str) -> String;
}

impl NameOr for crate::scene::Scene {
    fn name_or(&self, fallback: &str) -> String {
        if self.name.is_empty() {
            fallback.to_string()
        } else {
            self.name.clone()
        }
    }
}
