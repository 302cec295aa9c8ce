//! The inspector: the selected cells (live numbers, their parameters) and the
//! scene parameters, in collapsible groups. Every change goes through the
//! document (dotted-path `Scene::set` on a copy, then `Scene::validate`), so
//! values are checked exactly as in scene files, and applies to the running
//! simulation from the next step.
//!
//! Safe live editing: a typed value applies on Enter or when the field loses
//! focus, never keystroke by keystroke (dragging applies live); a refused
//! value stays in its field in red with the reason and is not applied; a
//! value that would put a fixed explicit step beyond its stability limit is
//! held back with the choice to apply it anyway, with a stable dt, with the
//! implicit integrator, or not at all.

use super::document::{Document, override_index, with_cell_value, with_value};
use super::param_help;
use crate::physics::params::{CellParams, InnerTension, TensionRule, Walls};
use crate::scene::{Remesh, Scene, SceneError};
use crate::solver::Method;
use egui::{Color32, DragValue, Ui};
use std::collections::{BTreeMap, BTreeSet};

/// Colour of refused values and their reasons.
const REFUSED: Color32 = Color32::from_rgb(190, 0, 0);

/// Colour of values held back for the stability question.
const HELD: Color32 = Color32::from_rgb(190, 110, 0);

/// The fraction of the stability limit offered as the stable dt.
const STABLE_DT_FRACTION: f64 = 0.8;

/// A value the user entered that was not applied.
#[derive(Clone, Debug, PartialEq)]
pub struct Refused {
    /// The value entered.
    pub value: f64,
    /// Why it was refused, as the scene loader words it.
    pub reason: String,
}

/// An accepted value held back because a fixed explicit step would be
/// beyond its stability limit with it.
#[derive(Clone, Debug)]
pub struct HeldBack {
    /// The field (its key in [`Inspector::refused`]).
    pub key: String,
    /// The value entered.
    pub value: f64,
    /// The scene with the value, validated.
    pub candidate: Scene,
    /// The estimated explicit stability limit with it.
    pub limit: f64,
}

/// Inspector state: values refused or held back, by field key.
#[derive(Clone, Debug, Default)]
pub struct Inspector {
    /// The last rejected edit that belongs to no field (a toggle, a kind),
    /// as the scene loader words it.
    pub error: Option<String>,
    /// Refused values by field key (the dotted path; `cells.<field>` for the
    /// selected cells' fields).
    pub refused: BTreeMap<String, Refused>,
    /// A value waiting for the stability question's answer.
    pub held: Option<HeldBack>,
}

/// The label of a parameter: its symbol and, where there is one, its plain
/// name ("K (area stiffness)").
fn label_of(path: &str, symbol: &str) -> String {
    match param_help::help(path) {
        Some(h) if !h.plain.is_empty() && !h.plain.eq_ignore_ascii_case(symbol) => {
            format!("{symbol} ({})", h.plain)
        }
        _ => symbol.to_string(),
    }
}

/// A number field for the parameter at `path` showing `value` (or the value
/// refused or held back there, coloured, with the reason below); returns the
/// value entered when the user commits one (Enter, focus loss, or a drag).
fn number(
    ui: &mut Ui,
    path: &str,
    symbol: &str,
    value: f64,
    speed: f64,
    state: &Inspector,
) -> Option<f64> {
    let refused = state.refused.get(path);
    let held = state.held.as_ref().filter(|h| h.key == path);
    let shown = refused
        .map(|r| r.value)
        .or(held.map(|h| h.value))
        .unwrap_or(value);
    let mut v = shown;
    let changed = ui
        .horizontal(|ui| {
            let name = ui.label(label_of(path, symbol));
            if let Some(tip) = param_help::tooltip(path) {
                name.clone().on_hover_text(tip);
            }
            let tint = if refused.is_some() {
                Some(REFUSED)
            } else {
                held.map(|_| HELD)
            };
            if let Some(c) = tint {
                let vis = ui.visuals_mut();
                vis.override_text_color = Some(c);
                vis.widgets.inactive.bg_stroke = egui::Stroke::new(1.5, c);
            }
            let field = ui.add(
                DragValue::new(&mut v)
                    .speed(speed)
                    .max_decimals(6)
                    .update_while_editing(false),
            );
            let field = field.labelled_by(name.id);
            let field = match param_help::tooltip(path) {
                Some(tip) => field.on_hover_text(tip),
                None => field,
            };
            field.changed()
        })
        .inner;
    if let Some(r) = refused {
        ui.colored_label(REFUSED, format!("not applied: {}", r.reason));
    }
    (changed && v != shown).then_some(v)
}

/// The coefficient editor of both panels, in the order of
/// [`CellParams::COEFFICIENTS`]; `prefix` is `params` or `cells`. Returns the
/// name and new value of an edited one.
fn coefficients_ui(
    ui: &mut Ui,
    prefix: &str,
    p: &CellParams,
    state: &Inspector,
) -> Option<(&'static str, f64)> {
    let mut edit = None;
    for c in CellParams::COEFFICIENTS {
        let path = format!("{prefix}.{}", c.name);
        if let Some(v) = number(ui, &path, c.label, (c.get)(p), c.drag_speed, state) {
            edit = Some((c.name, v));
        }
    }
    edit
}

fn rule_name(rule: &TensionRule) -> &'static str {
    match rule {
        TensionRule::Constant { .. } => "Constant",
        TensionRule::Polar { .. } => "Polar",
        TensionRule::Rotational { .. } => "Rotational",
        TensionRule::LinearGradient { .. } => "LinearGradient",
        TensionRule::ArcGradient { .. } => "ArcGradient",
        TensionRule::Aligning { .. } => "Aligning",
    }
}

/// The rules offered when switching kind, keeping the mean tension.
fn rule_choices(current: &TensionRule) -> [TensionRule; 6] {
    let g = match *current {
        TensionRule::Constant { gamma } => gamma,
        TensionRule::Polar { gamma0, .. }
        | TensionRule::Rotational { gamma0, .. }
        | TensionRule::Aligning { gamma0, .. } => gamma0,
        TensionRule::LinearGradient { front, rear } | TensionRule::ArcGradient { front, rear } => {
            0.5 * (front + rear)
        }
    };
    [
        TensionRule::Constant { gamma: g },
        TensionRule::Polar { gamma0: g, a: 0.1 },
        TensionRule::Rotational { gamma0: g, a: 0.1 },
        TensionRule::LinearGradient {
            front: g - 0.1,
            rear: g + 0.1,
        },
        TensionRule::ArcGradient {
            front: g - 0.1,
            rear: g + 0.1,
        },
        TensionRule::Aligning {
            gamma0: g,
            a: 0.1,
            tau: 1.0,
            noise: 0.0,
        },
    ]
}

/// A tension rule editor (`prefix`: `tension` for the scene, `cells.tension`
/// for the selected cells); returns the new rule kind, or a field edit (the
/// field's path below the rule, e.g. `tension.a`, and its value).
fn rule_ui(
    ui: &mut Ui,
    prefix: &str,
    rule: &TensionRule,
    state: &Inspector,
) -> (Option<TensionRule>, Option<(String, f64)>) {
    let mut kind = None;
    egui::ComboBox::new(prefix, "tension rule")
        .selected_text(rule_name(rule))
        .show_ui(ui, |ui| {
            for choice in rule_choices(rule) {
                if ui
                    .selectable_label(rule_name(&choice) == rule_name(rule), rule_name(&choice))
                    .clicked()
                    && rule_name(&choice) != rule_name(rule)
                {
                    kind = Some(choice);
                }
            }
        })
        .response
        .on_hover_text("How the surface tension varies along the membrane: constant, polar (front lower than rear), rotational, a linear gradient, or polarity that aligns with the velocity.");
    let mut field = None;
    for (f, v) in rule.fields() {
        let path = format!("{prefix}.{}", f.name);
        if let Some(v) = number(ui, &path, f.name, v, 0.01, state) {
            field = Some((format!("tension.{}", f.name), v));
        }
    }
    (kind, field)
}

/// A collapsible group of the inspector, open at first.
fn group(ui: &mut Ui, title: &str, body: impl FnOnce(&mut Ui)) {
    egui::CollapsingHeader::new(title)
        .default_open(true)
        .show(ui, body);
}

impl Inspector {
    /// Records the outcome of an edit that belongs to no single field.
    fn report(&mut self, r: Result<(), SceneError>) {
        match r {
            Ok(()) => self.error = None,
            Err(e) => self.error = Some(e.to_string()),
        }
    }

    /// Submits `value` for the field `key`: refused (kept red with the
    /// reason) when `candidate` failed validation, held back when it would
    /// make the fixed explicit step unstable, else applied to the document
    /// (under `key`, which groups the changes of one drag into one undo step).
    fn submit(
        &mut self,
        doc: &mut Document,
        key: &str,
        value: f64,
        candidate: Result<Scene, SceneError>,
    ) {
        let candidate = match candidate {
            Ok(c) => c,
            Err(e) => {
                self.refuse(key, value, e);
                return;
            }
        };
        if let Some(limit) = doc.unstable_with(&candidate) {
            self.refused.remove(key);
            self.held = Some(HeldBack {
                key: key.to_string(),
                value,
                candidate,
                limit,
            });
            return;
        }
        self.apply(doc, key, value, candidate);
    }

    fn refuse(&mut self, key: &str, value: f64, e: SceneError) {
        let reason = e.to_string();
        let reason = reason.lines().next().unwrap_or_default().to_string();
        self.refused
            .insert(key.to_string(), Refused { value, reason });
    }

    fn apply(&mut self, doc: &mut Document, key: &str, value: f64, candidate: Scene) {
        match doc.apply_params(candidate, key) {
            Ok(()) => {
                self.refused.remove(key);
            }
            Err(e) => self.refuse(key, value, e),
        }
    }

    /// The stability question for a held-back value: apply anyway, apply
    /// with a stable dt, switch to the implicit integrator, or cancel.
    pub fn held_ui(&mut self, ui: &mut Ui, doc: &mut Document) {
        let Some(h) = self.held.clone() else {
            return;
        };
        egui::Frame::group(ui.style())
            .stroke(egui::Stroke::new(1.5, HELD))
            .show(ui, |ui| {
                ui.colored_label(
                    HELD,
                    format!(
                        "{} = {} is not applied yet: with it the explicit step dt = {:.3e} is above the stability limit, about {:.3e}, and the run would blow up.",
                        h.key, h.value, h.candidate.integrator.dt, h.limit
                    ),
                );
                ui.horizontal_wrapped(|ui| {
                    let stable_dt = STABLE_DT_FRACTION * h.limit;
                    if ui.button(format!("Apply with dt = {stable_dt:.2e}")).clicked() {
                        let mut c = h.candidate.clone();
                        c.integrator.dt = stable_dt;
                        self.held = None;
                        self.apply(doc, &h.key, h.value, c);
                    }
                    if ui.button("Apply with the implicit integrator").clicked() {
                        let mut c = h.candidate.clone();
                        c.integrator.method = Method::Implicit;
                        self.held = None;
                        self.apply(doc, &h.key, h.value, c);
                    }
                    if ui.button("Apply anyway").clicked() {
                        self.held = None;
                        self.apply(doc, &h.key, h.value, h.candidate.clone());
                    }
                    if ui.button("Cancel").clicked() {
                        self.held = None;
                    }
                });
            });
    }

    /// Submits a scene value at dotted `path`.
    fn submit_value(&mut self, doc: &mut Document, path: &str, value: f64) {
        let candidate = with_value(doc.scene.clone(), path, &value.to_string());
        self.submit(doc, path, value, candidate);
    }

    /// A number field for the scene value at `path`, submitted when edited.
    fn scene_number(
        &mut self,
        ui: &mut Ui,
        doc: &mut Document,
        path: &str,
        symbol: &str,
        value: f64,
        speed: f64,
    ) {
        if let Some(v) = number(ui, path, symbol, value, speed, self) {
            self.submit_value(doc, path, v);
        }
    }

    /// Shows the scene parameters.
    pub fn scene_ui(&mut self, ui: &mut Ui, doc: &mut Document) {
        let s = doc.scene.clone();
        ui.heading("Scene");
        group(ui, "Mechanics and friction", |ui| {
            if let Some((name, v)) = coefficients_ui(ui, "params", &s.params, self) {
                self.submit_value(doc, &format!("params.{name}"), v);
            }
        });
        group(ui, "Surface tension", |ui| self.tension_ui(ui, doc, &s));
        group(ui, "Walls and remeshing", |ui| {
            self.walls_remesh_ui(ui, doc, &s)
        });
        group(ui, "Contact", |ui| {
            ui.label("0 switches each off");
            let c = s.contact;
            for (key, v, speed) in [
                ("range", c.range, 0.005),
                ("stiffness", c.stiffness, 0.1),
                ("attach_distance", c.attach_distance, 0.005),
                ("detach_length", c.detach_length, 0.005),
                ("exchange_ratio", c.exchange_ratio, 0.05),
            ] {
                self.scene_number(ui, doc, &format!("contact.{key}"), key, v, speed);
            }
        });
        group(ui, "Integrator and sampling", |ui| {
            self.integrator_ui(ui, doc, &s)
        });
    }

    fn tension_ui(&mut self, ui: &mut Ui, doc: &mut Document, s: &Scene) {
        let (kind, field) = rule_ui(ui, "tension", &s.tension, self);
        if let Some(rule) = kind {
            let r = doc.edit_scene("tension", |s| s.tension = rule);
            self.report(r);
        }
        if let Some((path, v)) = field {
            self.submit_value(doc, &path, v);
        }
        ui.label("inner tension").on_hover_text(
            "Tension of the boundaries between adhering cells: the sum of both cells' rules, or gamma_b as the total or per side.",
        );
        let (mut total, gamma_b) = match s.inner_tension {
            InnerTension::SumOfRules => (0, 0.5),
            InnerTension::Total { gamma_b } => (1, gamma_b),
            InnerTension::PerSide { gamma_b } => (2, gamma_b),
        };
        let before = total;
        ui.horizontal(|ui| {
            ui.radio_value(&mut total, 0, "sum");
            ui.radio_value(&mut total, 1, "total");
            ui.radio_value(&mut total, 2, "per side");
        });
        if total != before {
            let it = match total {
                0 => InnerTension::SumOfRules,
                1 => InnerTension::Total { gamma_b },
                _ => InnerTension::PerSide { gamma_b },
            };
            let r = doc.edit_scene("inner_tension", |s| s.inner_tension = it);
            self.report(r);
        }
        if total != 0 {
            self.scene_number(ui, doc, "inner_tension.gamma_b", "gamma_b", gamma_b, 0.01);
        }
        for (i, b) in s.boundary_tensions.iter().enumerate() {
            let symbol = format!("gamma_b {}-{}", b.kinds.0, b.kinds.1);
            let path = format!("boundary_tensions[{i}].gamma_b");
            self.scene_number(ui, doc, &path, &symbol, b.gamma_b, 0.01);
        }
    }

    fn walls_remesh_ui(&mut self, ui: &mut Ui, doc: &mut Document, s: &Scene) {
        let mut walls = s.walls.is_some();
        if ui.checkbox(&mut walls, "walls").changed() {
            let w = walls.then_some(Walls { d: 1.0, w: 1.0 });
            let r = doc.edit_scene("walls", |s| s.walls = w);
            self.report(r);
        }
        if let Some(w) = s.walls {
            for (key, v) in [("d", w.d), ("w", w.w)] {
                self.scene_number(ui, doc, &format!("walls.{key}"), key, v, 0.01);
            }
        }
        let mut remesh = s.remesh.is_some();
        if ui.checkbox(&mut remesh, "remeshing").changed() {
            let rm = remesh.then_some(Remesh {
                l_long: 0.6,
                l_short: 0.08,
            });
            let r = doc.edit_scene("remesh", |s| s.remesh = rm);
            self.report(r);
        }
        if let Some(rm) = s.remesh {
            for (key, v) in [("l_long", rm.l_long), ("l_short", rm.l_short)] {
                self.scene_number(ui, doc, &format!("remesh.{key}"), key, v, 0.005);
            }
        }
    }

    fn integrator_ui(&mut self, ui: &mut Ui, doc: &mut Document, s: &Scene) {
        let mut method = s.integrator.method;
        ui.horizontal(|ui| {
            ui.label("integrator");
            ui.radio_value(&mut method, Method::Explicit, "explicit")
                .on_hover_text("Forward Euler: cheap steps, dt below the stability limit.");
            ui.radio_value(&mut method, Method::Implicit, "implicit")
                .on_hover_text("Linearly implicit Euler: stable at large dt, costlier steps.");
        });
        if method != s.integrator.method {
            let r = doc.edit_scene("integrator.method", |s| s.integrator.method = method);
            self.report(r);
        }
        let mut adaptive = s.integrator.tolerance.is_some();
        if ui
            .checkbox(&mut adaptive, "adaptive")
            .on_hover_text("Choose dt by an error estimate (tolerance) instead of a fixed step.")
            .changed()
        {
            let r = doc.edit_scene("integrator.tolerance", |s| {
                s.integrator.tolerance = adaptive.then_some(1e-4)
            });
            self.report(r);
        }
        if let Some(tol) = s.integrator.tolerance {
            self.scene_number(ui, doc, "integrator.tolerance", "tolerance", tol, 1e-5);
        }
        self.scene_number(ui, doc, "integrator.dt", "dt", s.integrator.dt, 1e-5);
        self.scene_number(
            ui,
            doc,
            "run.sample_interval",
            "sample every",
            s.run.sample_interval,
            0.01,
        );
    }

    /// Shows the selected cells: live numbers of the first one, then the
    /// parameters (the first one's values; an edit applies to all of them).
    pub fn cells_ui(&mut self, ui: &mut Ui, doc: &mut Document, selected: &BTreeSet<u32>) {
        let Some(&first) = selected.iter().next() else {
            ui.label("Select a cell to see its numbers and edit its parameters.");
            return;
        };
        ui.heading(if selected.len() == 1 {
            format!("Cell {first}")
        } else {
            format!("{} cells (numbers of cell {first})", selected.len())
        });
        group(ui, "Now", |ui| live_numbers_ui(ui, doc, first));
        let s = doc.scene.clone();
        let o = s.cells.iter().find(|o| o.id == first);
        let p = o.map_or(s.params, |o| o.apply(s.params));
        let rule = s.cell_rule(o);
        group(ui, "Cell parameters", |ui| {
            if !s.kinds.is_empty() {
                let kind = o.and_then(|o| o.kind.clone());
                if let Some(picked) = kind_ui(ui, &s, kind.as_deref()) {
                    for &id in selected {
                        let r = doc.edit_scene("cell kind", |s| {
                            let i = override_index(s, id);
                            s.cells[i].kind = picked.clone();
                        });
                        self.report(r);
                    }
                }
            }
            if let Some((name, v)) = coefficients_ui(ui, "cells", &p, self) {
                self.submit_cells(doc, selected, &format!("cells.{name}"), name, v);
            }
            let (kind, field) = rule_ui(ui, "cells.tension", &rule, self);
            if let Some(rule) = kind {
                for &id in selected {
                    let r = doc.edit_scene("cell tension", |s| {
                        let i = override_index(s, id);
                        s.cells[i].tension = Some(rule);
                    });
                    self.report(r);
                }
            }
            if let Some((field, v)) = field {
                self.submit_cells(doc, selected, &format!("cells.{field}"), &field, v);
            }
            let pic = doc.picture();
            let phi = pic.cells.iter().find(|c| c.id == first);
            let phi = phi.map_or(0.0, |c| c.polarity);
            if let Some(v) = number(ui, "polarity", "polarity", phi, 0.02, self) {
                let r = doc.edit(|sim| selected.iter().try_for_each(|&id| sim.set_polarity(id, v)));
                self.error = r.err().map(|e| e.to_string());
            }
        });
    }

    /// Submits field `field` of every selected cell's override as one edit.
    fn submit_cells(
        &mut self,
        doc: &mut Document,
        selected: &BTreeSet<u32>,
        key: &str,
        field: &str,
        value: f64,
    ) {
        let text = value.to_string();
        let candidate = selected.iter().try_fold(doc.scene.clone(), |scene, &id| {
            with_cell_value(scene, id, field, &text)
        });
        self.submit(doc, key, value, candidate);
    }

    /// Shows the last error that belongs to no field, if any.
    pub fn error_ui(&self, ui: &mut Ui) {
        if let Some(e) = &self.error {
            ui.colored_label(REFUSED, e);
        }
    }
}

/// Cell `id` now: velocity, speed, area, perimeter, polarity, neighbours
/// (the cells it shares a boundary segment with) and cluster.
fn live_numbers_ui(ui: &mut Ui, doc: &Document, id: u32) {
    let pic = doc.picture();
    let Some(cell) = pic.cells.iter().find(|c| c.id == id) else {
        ui.label("(no longer exists)");
        return;
    };
    let edges: BTreeSet<_> = ring_edges(&cell.ring).collect();
    let neighbours: Vec<String> = pic
        .cells
        .iter()
        .filter(|c| c.id != id && ring_edges(&c.ring).any(|(a, b)| edges.contains(&(b, a))))
        .map(|c| c.id.to_string())
        .collect();
    let v = cell.velocity;
    let rows = [
        ("velocity", format!("({:+.4}, {:+.4}) L/T", v.x, v.y)),
        ("speed", format!("{:.4} L/T", v.length())),
        ("area", format!("{:.4} L²", cell.area)),
        ("perimeter", format!("{:.4} L", cell.perimeter)),
        ("polarity", format!("{:.1}°", cell.phi.to_degrees())),
        (
            "neighbours",
            if neighbours.is_empty() {
                "none".to_string()
            } else {
                neighbours.join(", ")
            },
        ),
        ("cluster", cell.cluster.to_string()),
    ];
    egui::Grid::new("cell_numbers")
        .num_columns(2)
        .show(ui, |ui| {
            for (name, value) in rows {
                ui.label(name);
                ui.monospace(value);
                ui.end_row();
            }
        });
}

/// The directed edges of a ring (shared segments run the other way in the
/// neighbour's ring).
fn ring_edges<T: Copy>(ring: &[T]) -> impl Iterator<Item = (T, T)> + '_ {
    (0..ring.len()).map(move |k| (ring[k], ring[(k + 1) % ring.len()]))
}

/// A combo box of the scene's kinds (and none) showing `current`; the kind
/// picked, if the user changed it (`Some(None)`: no kind).
fn kind_ui(
    ui: &mut Ui,
    scene: &crate::scene::Scene,
    current: Option<&str>,
) -> Option<Option<String>> {
    let mut picked = None;
    egui::ComboBox::new("cell_kind", "kind")
        .selected_text(current.unwrap_or("(none)"))
        .show_ui(ui, |ui| {
            if ui.selectable_label(current.is_none(), "(none)").clicked() && current.is_some() {
                picked = Some(None);
            }
            for k in &scene.kinds {
                let here = current == Some(k.name.as_str());
                if ui.selectable_label(here, &k.name).clicked() && !here {
                    picked = Some(Some(k.name.clone()));
                }
            }
        });
    picked
}
