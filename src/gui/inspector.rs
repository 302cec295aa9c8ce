//! The inspector: scene parameters and those of the selected cells. Every
//! change goes through the document (dotted-path `Scene::set` on a copy, then
//! `Scene::validate`), so values are checked exactly as in scene files, and
//! applies to the running simulation from the next step.

use super::document::Document;
use crate::physics::params::{CellParams, InnerTension, TensionRule, Walls};
use crate::scene::{Remesh, SceneError};
use crate::solver::Method;
use egui::{DragValue, Ui};
use std::collections::BTreeSet;

/// Inspector state: the last validation error.
#[derive(Clone, Debug, Default)]
pub struct Inspector {
    /// The last rejected edit, as the scene loader words it.
    pub error: Option<String>,
}

/// A number field; returns the new value when edited.
fn number(ui: &mut Ui, label: &str, value: f64, speed: f64) -> Option<f64> {
    let mut v = value;
    let changed = ui
        .horizontal(|ui| {
            let name = ui.label(label);
            ui.add(DragValue::new(&mut v).speed(speed).max_decimals(6))
                .labelled_by(name.id)
                .changed()
        })
        .inner;
    (changed && v != value).then_some(v)
}

/// The coefficient editor of both panels, in the order of
/// [`CellParams::COEFFICIENTS`]; returns the name and new value of an edited one.
fn coefficients_ui(ui: &mut Ui, p: &CellParams) -> Option<(&'static str, f64)> {
    let mut edit = None;
    for c in CellParams::COEFFICIENTS {
        if let Some(v) = number(ui, c.label, (c.get)(p), c.drag_speed) {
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
        TensionRule::Aligning { .. } => "Aligning",
    }
}

/// The rules offered when switching kind, keeping the mean tension.
fn rule_choices(current: &TensionRule) -> [TensionRule; 5] {
    let g = match *current {
        TensionRule::Constant { gamma } => gamma,
        TensionRule::Polar { gamma0, .. }
        | TensionRule::Rotational { gamma0, .. }
        | TensionRule::Aligning { gamma0, .. } => gamma0,
        TensionRule::LinearGradient { front, rear } => 0.5 * (front + rear),
    };
    [
        TensionRule::Constant { gamma: g },
        TensionRule::Polar { gamma0: g, a: 0.1 },
        TensionRule::Rotational { gamma0: g, a: 0.1 },
        TensionRule::LinearGradient {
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

/// A tension rule editor; returns the new rule kind, or a field edit.
fn rule_ui(
    ui: &mut Ui,
    id: &str,
    rule: &TensionRule,
) -> (Option<TensionRule>, Option<(String, f64)>) {
    let mut kind = None;
    egui::ComboBox::new(id, "tension rule")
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
        });
    let mut field = None;
    for (f, v) in rule.fields() {
        if let Some(v) = number(ui, f.name, v, 0.01) {
            field = Some((format!("tension.{}", f.name), v));
        }
    }
    (kind, field)
}

impl Inspector {
    fn report(&mut self, r: Result<(), SceneError>) {
        match r {
            Ok(()) => self.error = None,
            Err(e) => self.error = Some(e.to_string()),
        }
    }

    /// Shows the scene parameters.
    pub fn scene_ui(&mut self, ui: &mut Ui, doc: &mut Document) {
        let s = doc.scene.clone();
        ui.heading("Scene");
        if let Some((name, v)) = coefficients_ui(ui, &s.params) {
            let r = doc.set_param(&format!("params.{name}"), &v.to_string());
            self.report(r);
        }
        let (kind, field) = rule_ui(ui, "scene_rule", &s.tension);
        if let Some(rule) = kind {
            let r = doc.edit_scene("tension", |s| s.tension = rule);
            self.report(r);
        }
        if let Some((path, v)) = field {
            let r = doc.set_param(&path, &v.to_string());
            self.report(r);
        }
        ui.label("inner tension");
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
        if total != 0
            && let Some(v) = number(ui, "gamma_b", gamma_b, 0.01)
        {
            let r = doc.set_param("inner_tension.gamma_b", &v.to_string());
            self.report(r);
        }
        for (i, b) in s.boundary_tensions.iter().enumerate() {
            let label = format!("gamma_b {}-{}", b.kinds.0, b.kinds.1);
            if let Some(v) = number(ui, &label, b.gamma_b, 0.01) {
                let r = doc.set_param(&format!("boundary_tensions[{i}].gamma_b"), &v.to_string());
                self.report(r);
            }
        }
        let mut walls = s.walls.is_some();
        if ui.checkbox(&mut walls, "walls").changed() {
            let w = walls.then_some(Walls { d: 1.0, w: 1.0 });
            let r = doc.edit_scene("walls", |s| s.walls = w);
            self.report(r);
        }
        if let Some(w) = s.walls {
            for (key, v) in [("d", w.d), ("w", w.w)] {
                if let Some(v) = number(ui, key, v, 0.01) {
                    let r = doc.set_param(&format!("walls.{key}"), &v.to_string());
                    self.report(r);
                }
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
                if let Some(v) = number(ui, key, v, 0.005) {
                    let r = doc.set_param(&format!("remesh.{key}"), &v.to_string());
                    self.report(r);
                }
            }
        }
        ui.label("contact (0 switches each off)");
        let c = s.contact;
        for (key, v, speed) in [
            ("range", c.range, 0.005),
            ("stiffness", c.stiffness, 0.1),
            ("attach_distance", c.attach_distance, 0.005),
            ("detach_length", c.detach_length, 0.005),
            ("exchange_ratio", c.exchange_ratio, 0.05),
        ] {
            if let Some(v) = number(ui, key, v, speed) {
                let r = doc.set_param(&format!("contact.{key}"), &v.to_string());
                self.report(r);
            }
        }
        let mut method = s.integrator.method;
        ui.horizontal(|ui| {
            ui.label("integrator");
            ui.radio_value(&mut method, Method::Explicit, "explicit");
            ui.radio_value(&mut method, Method::Implicit, "implicit");
        });
        if method != s.integrator.method {
            let r = doc.edit_scene("integrator.method", |s| s.integrator.method = method);
            self.report(r);
        }
        let mut adaptive = s.integrator.tolerance.is_some();
        if ui.checkbox(&mut adaptive, "adaptive").changed() {
            let r = doc.edit_scene("integrator.tolerance", |s| {
                s.integrator.tolerance = adaptive.then_some(1e-4)
            });
            self.report(r);
        }
        if let Some(tol) = s.integrator.tolerance
            && let Some(v) = number(ui, "tolerance", tol, 1e-5)
        {
            let r = doc.set_param("integrator.tolerance", &v.to_string());
            self.report(r);
        }
        if let Some(v) = number(ui, "dt", s.integrator.dt, 1e-5) {
            let r = doc.set_param("integrator.dt", &v.to_string());
            self.report(r);
        }
        if let Some(v) = number(ui, "sample every", s.run.sample_interval, 0.01) {
            let r = doc.set_param("run.sample_interval", &v.to_string());
            self.report(r);
        }
    }

    /// Shows the parameters of the selected cells (the first one's values;
    /// an edit applies to all of them).
    pub fn cells_ui(&mut self, ui: &mut Ui, doc: &mut Document, selected: &BTreeSet<u32>) {
        let Some(&first) = selected.iter().next() else {
            ui.label("Select a cell to edit its parameters.");
            return;
        };
        ui.heading(if selected.len() == 1 {
            format!("Cell {first}")
        } else {
            format!("{} cells", selected.len())
        });
        let s = doc.scene.clone();
        let o = s.cells.iter().find(|o| o.id == first);
        let p = o.map_or(s.params, |o| o.apply(s.params));
        let rule = s.cell_rule(o);
        if !s.kinds.is_empty() {
            let kind = o.and_then(|o| o.kind.clone());
            if let Some(picked) = kind_ui(ui, &s, kind.as_deref()) {
                for &id in selected {
                    let r = doc.edit_scene("cell kind", |s| {
                        match s.cells.iter_mut().find(|o| o.id == id) {
                            Some(o) => o.kind = picked.clone(),
                            None => s.cells.push(crate::scene::CellOverride {
                                id,
                                kind: picked.clone(),
                                ..Default::default()
                            }),
                        }
                    });
                    self.report(r);
                }
            }
        }
        if let Some((name, v)) = coefficients_ui(ui, &p) {
            for &id in selected {
                let r = doc.set_cell_param(id, name, &v.to_string());
                self.report(r);
            }
        }
        let (kind, field) = rule_ui(ui, "cell_rule", &rule);
        if let Some(rule) = kind {
            for &id in selected {
                let r = doc.edit_scene("cell tension", |s| {
                    match s.cells.iter_mut().find(|o| o.id == id) {
                        Some(o) => o.tension = Some(rule),
                        None => s.cells.push(crate::scene::CellOverride {
                            id,
                            tension: Some(rule),
                            ..Default::default()
                        }),
                    }
                });
                self.report(r);
            }
        }
        if let Some((path, v)) = field {
            for &id in selected {
                let r = doc.set_cell_param(id, &path, &v.to_string());
                self.report(r);
            }
        }
        let phi = doc.sim.cell(first).map_or(0.0, |c| c.polarity);
        if let Some(v) = number(ui, "polarity", phi, 0.02) {
            let r = doc.edit(|sim| selected.iter().try_for_each(|&id| sim.set_polarity(id, v)));
            self.error = r.err().map(|e| e.to_string());
        }
    }

    /// Shows the last error, if any.
    pub fn error_ui(&self, ui: &mut Ui) {
        if let Some(e) = &self.error {
            ui.colored_label(egui::Color32::from_rgb(190, 0, 0), e);
        }
    }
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
