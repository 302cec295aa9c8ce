//! The editor application: layout (menu, tools and run controls, inspector,
//! plots, canvas), run control with a wall-time budget per frame, files and the
//! unsaved-changes prompt. `EditorApp::show` is the whole UI, driven by eframe
//! and by the kittest tests alike.

use super::canvas::{Canvas, Overlays};
use super::document::Document;
use super::files::{Dialogs, NativeDialogs, Pending, Recent};
use super::inspector::Inspector;
use super::plots::Plots;
use super::tools::{Preset, Tool, ToolState};
use super::view::View;
use crate::render::{RenderOptions, View as RenderView, save_png};
use crate::scene::default_scene;
use egui::{Key, Modifiers, Rect, Ui};
use glam::DVec2;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Frame time the stepping budget aims at: 60 frames per second.
const FRAME_TARGET: Duration = Duration::from_micros(16_667);

/// Least stepping time per frame, so that the run still advances when drawing
/// alone takes longer than [`FRAME_TARGET`] (e.g. on a busy machine): enough
/// for the 10-cell cluster to keep real time at speed 1 at 40 frames per
/// second, where 60 are out of reach anyway.
const MIN_BUDGET: Duration = Duration::from_millis(4);

/// This frame's stepping budget: what the last frame (`last_frame` of wall
/// time, `last_stepping` of it stepping) left of [`FRAME_TARGET`] for stepping,
/// at least [`MIN_BUDGET`] and at most `max`. Drawing costs what it costs; the
/// stepping gives way so that the frame still fits.
pub fn stepping_budget(last_frame: Duration, last_stepping: Duration, max: Duration) -> Duration {
    let drawing = last_frame.saturating_sub(last_stepping);
    FRAME_TARGET
        .saturating_sub(drawing)
        .clamp(MIN_BUDGET, max.max(MIN_BUDGET))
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
    /// Whether the simulation runs.
    pub playing: bool,
    /// Simulated time per wall-clock second.
    pub speed: f64,
    /// Wall time per frame spent stepping at most; less when drawing needs the
    /// time ([`stepping_budget`]).
    pub budget: Duration,
    /// Live plots.
    pub plots: Plots,
    /// Parameter inspector.
    pub inspector: Inspector,
    /// A file error (load or save), shown until dismissed.
    pub file_error: Option<String>,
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
    /// Steps taken in the last frame.
    pub last_steps: usize,
    /// Wall time spent stepping in the last frame.
    pub last_stepping: Duration,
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
            tools: ToolState::default(),
            overlays: Overlays::default(),
            playing: false,
            speed: 1.0,
            budget: Duration::from_millis(8),
            plots: Plots::default(),
            inspector: Inspector::default(),
            file_error: None,
            step_error: None,
            pending: None,
            recent: Recent::default(),
            file_dialogs: Box::new(NativeDialogs),
            canvas_rect: Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(1.0, 1.0)),
            fps: Fps::default(),
            last_steps: 0,
            last_stepping: Duration::ZERO,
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

    fn save(&mut self) -> bool {
        match self.doc.path.clone() {
            Some(p) => self.save_to(&p),
            None => self.save_as(),
        }
    }

    fn save_as(&mut self) -> bool {
        let name = format!("{}.ron", self.doc.scene.name_or("scene"));
        match self.file_dialogs.pick_save(&name, "ron", "cellflow scene") {
            Some(p) => self.save_to(&p),
            None => false,
        }
    }

    /// Runs `action` now, or asks first if there are unsaved changes.
    pub fn request(&mut self, action: Pending) {
        if self.doc.dirty {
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
            Pending::Open(path) => {
                if let Some(p) = path.or_else(|| self.file_dialogs.pick_open()) {
                    self.open_path(&p);
                }
            }
            Pending::Close => {
                self.allow_close = true;
                self.doc.dirty = false;
            }
        }
    }

    fn reset(&mut self) {
        self.doc.reset();
        self.plots.clear();
        self.step_error = None;
    }

    fn export_png(&mut self) {
        let Some(path) = self
            .file_dialogs
            .pick_save("canvas.png", "png", "PNG image")
        else {
            return;
        };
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
        if let Err(e) = save_png(&path, self.doc.sim.packed().state, walls.as_ref(), &opts) {
            self.file_error = Some(format!("cannot export the canvas:\n{e}"));
        }
    }

    fn export_csv(&mut self) {
        let Some(path) = self.file_dialogs.pick_save("series.csv", "csv", "CSV") else {
            return;
        };
        if let Err(e) = std::fs::write(&path, self.plots.to_csv()) {
            self.file_error = Some(format!("cannot write {}: {e}", path.display()));
        }
    }

    /// Advances the simulation for one frame (the last one took `frame_dt`
    /// seconds) if it is playing.
    pub fn run_frame(&mut self, frame_dt: f64) {
        let last_frame = Duration::try_from_secs_f64(frame_dt).unwrap_or_default();
        let budget = stepping_budget(last_frame, self.last_stepping, self.budget);
        self.last_steps = 0;
        self.last_stepping = Duration::ZERO;
        if !self.playing || self.doc.dragging() {
            return;
        }
        let start = Instant::now();
        let advanced = self.doc.advance(self.speed * frame_dt.min(0.1), budget);
        self.last_stepping = start.elapsed();
        match advanced {
            Ok(n) => self.last_steps = n,
            Err(e) => {
                self.playing = false;
                self.step_error = Some(e.to_string());
            }
        }
        let mut rec = self.doc.sim.recorder_mut();
        self.plots.ingest(&mut rec);
    }

    fn shortcuts(&mut self, ui: &Ui) {
        if ui.ctx().egui_wants_keyboard_input() {
            return;
        }
        let cmd_shift = Modifiers::COMMAND | Modifiers::SHIFT;
        let (redo, undo, save, open) = ui.input_mut(|i| {
            (
                i.consume_key(cmd_shift, Key::Z),
                i.consume_key(Modifiers::COMMAND, Key::Z),
                i.consume_key(Modifiers::COMMAND, Key::S),
                i.consume_key(Modifiers::COMMAND, Key::O),
            )
        });
        if redo {
            self.doc.redo();
        } else if undo {
            self.doc.undo();
        }
        if save {
            self.save();
        }
        if open {
            self.request(Pending::Open(None));
        }
    }

    fn menu(&mut self, ui: &mut Ui) {
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button("File", |ui| {
                if ui.button("New").clicked() {
                    self.request(Pending::New);
                }
                if ui.button("Open...").clicked() {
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
                if ui.button("Save").clicked() {
                    self.save();
                }
                if ui.button("Save As...").clicked() {
                    self.save_as();
                }
                ui.separator();
                if ui.button("Export canvas as PNG...").clicked() {
                    self.export_png();
                }
                if ui.button("Export plotted series as CSV...").clicked() {
                    self.export_csv();
                }
            });
            ui.menu_button("Edit", |ui| {
                if ui
                    .add_enabled(
                        self.doc.history.can_undo(),
                        egui::Button::new("Undo (Ctrl+Z)"),
                    )
                    .clicked()
                {
                    self.doc.undo();
                }
                if ui
                    .add_enabled(
                        self.doc.history.can_redo(),
                        egui::Button::new("Redo (Ctrl+Shift+Z)"),
                    )
                    .clicked()
                {
                    self.doc.redo();
                }
            });
            let title = self
                .doc
                .path
                .as_ref()
                .map_or("(unsaved scene)".to_string(), |p| p.display().to_string());
            ui.label(format!("{title}{}", if self.doc.dirty { " *" } else { "" }));
        });
    }

    fn controls(&mut self, ui: &mut Ui) {
        ui.heading("Run");
        ui.horizontal(|ui| {
            let label = if self.playing { "Pause" } else { "Play" };
            if ui.button(label).clicked() {
                self.playing = !self.playing;
                self.step_error = None;
            }
            if ui.button("Step").clicked() {
                match self.doc.sim.step() {
                    Ok(()) => {
                        let mut rec = self.doc.sim.recorder_mut();
                        self.plots.ingest(&mut rec);
                    }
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
                    .suffix(" t/s"),
            )
            .labelled_by(name.id);
        });
        ui.label(format!(
            "t = {:.4}   steps {}",
            self.doc.sim.time(),
            self.doc.sim.steps()
        ));
        if self.show_fps {
            ui.label(format!(
                "{} fps, {} steps/frame",
                self.fps.value(),
                self.last_steps
            ));
            ui.label(format!(
                "stepping {:.1} ms/frame",
                self.last_stepping.as_secs_f64() * 1e3
            ));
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

    fn dialogs(&mut self, ui: &Ui) {
        let ctx = ui.ctx().clone();
        if let Some(e) = self.file_error.clone() {
            egui::Window::new("File error")
                .collapsible(false)
                .show(&ctx, |ui| {
                    ui.label(egui::RichText::new(e).monospace());
                    if ui.button("OK").clicked() {
                        self.file_error = None;
                    }
                });
        }
        if let Some(action) = self.pending.clone() {
            egui::Window::new("Unsaved changes")
                .collapsible(false)
                .show(&ctx, |ui| {
                    ui.label("The scene has unsaved changes.");
                    ui.horizontal(|ui| {
                        if ui.button("Save").clicked() && self.save() {
                            self.pending = None;
                            self.perform(action.clone());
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
        }
    }

    /// The whole UI for one frame.
    pub fn show(&mut self, ui: &mut Ui) {
        self.fps.tick();
        let ctx = ui.ctx().clone();
        if ctx.input(|i| i.viewport().close_requested()) {
            if self.doc.dirty && !self.allow_close {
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
        let frame_dt = ctx.input(|i| i.stable_dt) as f64;
        self.run_frame(frame_dt);

        egui::Panel::top("menu").show(ui, |ui| self.menu(ui));
        egui::Panel::left("tools")
            .default_size(190.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| self.controls(ui));
            });
        egui::Panel::right("inspector")
            .default_size(230.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| {
                    self.inspector.error_ui(ui);
                    let selected = self.tools.cells.clone();
                    self.inspector.cells_ui(ui, &mut self.doc, &selected);
                    ui.separator();
                    self.inspector.scene_ui(ui, &mut self.doc);
                });
            });
        egui::Panel::bottom("plots")
            .resizable(true)
            .default_size(200.0)
            .show(ui, |ui| self.plots.ui(ui, &self.doc.scene));
        egui::CentralPanel::no_frame().show(ui, |ui| {
            let canvas = Canvas {
                doc: &mut self.doc,
                view: &mut self.view,
                tools: &mut self.tools,
                overlays: &self.overlays,
                paint_background: self.paint_background,
            };
            self.canvas_rect = canvas.show(ui, &mut self.fit);
        });
        self.dialogs(ui);
        if self.playing || self.tools.message.is_some() {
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

#[cfg(test)]
mod tests {
    use super::{FRAME_TARGET, MIN_BUDGET, stepping_budget};
    use std::time::Duration;

    const MAX: Duration = Duration::from_millis(8);

    #[test]
    fn stepping_gets_what_drawing_leaves_of_the_frame() {
        let ms = Duration::from_millis;
        // 12 ms of drawing last frame leaves about 4.7 ms.
        let b = stepping_budget(ms(15), ms(3), MAX);
        assert_eq!(b, FRAME_TARGET - ms(12));
        // Fast drawing: the maximum; slow drawing: the minimum.
        assert_eq!(stepping_budget(ms(5), ms(3), MAX), MAX);
        assert_eq!(stepping_budget(ms(40), ms(1), MAX), MIN_BUDGET);
        // The first frame (no time measured) gets the maximum.
        assert_eq!(stepping_budget(Duration::ZERO, Duration::ZERO, MAX), MAX);
    }
}
