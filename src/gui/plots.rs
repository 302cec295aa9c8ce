//! Live plots of the recorded observables (speed of each cell and of the
//! cluster, angular velocity, areas, energy) with the analytic reference speed
//! (Eq. 5 or Eq. 6) where the scene has one, and their export as CSV.
//!
//! Readable at any cell count: axes carry names and units, hovering reads a
//! series' value out, the legend sits beside the plot (collapsible; each
//! series can be hidden there), speeds can be smoothed over a time window the
//! user sets (the raw line stays, faded), above [`AGGREGATE_ABOVE`] cells the
//! cells are drawn as their mean and range (plus the selected cells), and
//! topology events are marked as vertical lines. Undo, redo and reset rewind
//! the series ([`Plots::rewind`]), so time never runs backwards in a plot or
//! in the CSV export.

use super::picture::event_colour;
use crate::analytic::{round_cell_speed, walls_speed};
use crate::observe::events::TopologyEvent;
use crate::observe::recorder::Recorder;
use crate::physics::params::TensionRule;
use crate::scene::Scene;
use egui::Color32;
use egui_plot::{GridMark, HLine, HoverPosition, Line, Plot, PlotPoints, VLine};
use std::borrow::Cow;
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write;
use std::ops::RangeInclusive;

/// Samples kept per series.
const MAX_POINTS: usize = 20_000;

/// Plot width, in points, per bucket of samples drawn as two points (see
/// [`decimate`]): a series draws at most one point per eight pixels however
/// long the run, since a software renderer pays for every line segment (see
/// docs/gui.md, "Stepping and frame rate"). The CSV export has every sample.
const BUCKET_WIDTH: f32 = 16.0;

/// Width of a plotted series: one pixel, which egui draws as a thin line (four
/// triangles per segment instead of six, again for software renderers). The
/// cluster's speed is drawn thicker ([`CLUSTER_LINE_WIDTH`]).
const LINE_WIDTH: f32 = 1.0;

/// Width of the cluster speed line, which stands out from the cells' lines.
const CLUSTER_LINE_WIDTH: f32 = 2.5;

/// Above this many cells the plot draws the cells' mean, minimum and
/// maximum instead of one line per cell (the selected cells keep theirs).
pub const AGGREGATE_ABOVE: usize = 12;

/// Most topology events marked in a plot (the latest ones).
const MAX_EVENT_MARKS: usize = 500;

/// Width of the legend beside the plot.
const LEGEND_WIDTH: f32 = 150.0;

/// Which quantity the plot shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// |V| of each cell and of cluster 0.
    Speed,
    /// Angular velocity of each cluster.
    Omega,
    /// Area of each cell.
    Area,
    /// Potential energy.
    Energy,
}

impl Quantity {
    /// Every quantity.
    pub const ALL: [Quantity; 4] = [
        Quantity::Speed,
        Quantity::Omega,
        Quantity::Area,
        Quantity::Energy,
    ];

    /// Tab label.
    pub fn label(self) -> &'static str {
        match self {
            Quantity::Speed => "speed",
            Quantity::Omega => "omega",
            Quantity::Area => "area",
            Quantity::Energy => "energy",
        }
    }

    /// The y axis: name and unit (model units: length L, time T, force F).
    pub fn axis_label(self) -> &'static str {
        match self {
            Quantity::Speed => "speed |V| (L/T)",
            Quantity::Omega => "angular velocity (rad/T)",
            Quantity::Area => "area (L²)",
            Quantity::Energy => "potential energy (F·L)",
        }
    }

    /// The unit a hover read-out ends with.
    fn unit(self) -> &'static str {
        match self {
            Quantity::Speed => "L/T",
            Quantity::Omega => "rad/T",
            Quantity::Area => "L²",
            Quantity::Energy => "F·L",
        }
    }

    /// Whether the quantity can be smoothed (the rates, which remesh events
    /// make spiky).
    fn smoothable(self) -> bool {
        matches!(self, Quantity::Speed | Quantity::Omega)
    }
}

/// One sample time's statistics over the cells: `[t, mean, min, max]`.
pub type CellStats = [f64; 4];

/// How the plots are drawn (the user's choices, kept across documents).
#[derive(Clone, Debug, PartialEq)]
pub struct Display {
    /// Shown quantity.
    pub shown: Quantity,
    /// Time window of the trailing moving average of speeds and angular
    /// velocities (0: raw only).
    pub smooth_window: f64,
    /// Draw the raw series (faded) beside the smoothed one.
    pub show_raw: bool,
    /// Draw only the selected cells (and the clusters).
    pub selected_only: bool,
    /// The legend beside the plot is open.
    pub legend_open: bool,
    /// Mark topology events.
    pub events: bool,
    /// Names of the series the user hid in the legend.
    pub hidden: BTreeSet<String>,
}

impl Default for Display {
    /// Speed, smoothed over one time unit with the raw line beside it, the
    /// legend open, events marked.
    fn default() -> Self {
        Self {
            shown: Quantity::Speed,
            smooth_window: 1.0,
            show_raw: true,
            selected_only: false,
            legend_open: true,
            events: true,
            hidden: BTreeSet::new(),
        }
    }
}

/// The plotted time series.
#[derive(Clone, Debug, Default)]
pub struct Plots {
    /// Speed per cell id, `[t, |V|]`.
    pub cell_speed: BTreeMap<u32, Vec<[f64; 2]>>,
    /// Area per cell id.
    pub cell_area: BTreeMap<u32, Vec<[f64; 2]>>,
    /// Mean, minimum and maximum speed over the cells, per sample time.
    pub speed_stats: Vec<CellStats>,
    /// Mean, minimum and maximum area over the cells, per sample time.
    pub area_stats: Vec<CellStats>,
    /// Speed per cluster index.
    pub cluster_speed: BTreeMap<u32, Vec<[f64; 2]>>,
    /// Angular velocity per cluster index.
    pub omega: BTreeMap<u32, Vec<[f64; 2]>>,
    /// Potential energy.
    pub energy: Vec<[f64; 2]>,
    /// How they are drawn.
    pub display: Display,
}

/// At most `2 * buckets` points of `v` to draw: `v` itself when it is short,
/// else the lowest and the highest sample (in time order) of each of `buckets`
/// runs of consecutive samples, so that spikes stay visible.
pub fn decimate(v: &[[f64; 2]], buckets: usize) -> Vec<[f64; 2]> {
    let buckets = buckets.max(1);
    if v.len() <= 2 * buckets {
        return v.to_vec();
    }
    let mut out = Vec::with_capacity(2 * buckets);
    for b in 0..buckets {
        let run = &v[b * v.len() / buckets..(b + 1) * v.len() / buckets];
        let by_value = |i: &usize, j: &usize| run[*i][1].total_cmp(&run[*j][1]);
        let lo = (0..run.len()).min_by(by_value).unwrap_or(0);
        let hi = (0..run.len()).max_by(by_value).unwrap_or(0);
        out.push(run[lo.min(hi)]);
        if lo != hi {
            out.push(run[lo.max(hi)]);
        }
    }
    out
}

/// The trailing moving average of `v` over a time `window`: each sample
/// becomes the mean of the samples in (t - window, t]. Linear in the length
/// (a running sum).
pub fn smooth(v: &[[f64; 2]], window: f64) -> Vec<[f64; 2]> {
    let mut out = Vec::with_capacity(v.len());
    let (mut first, mut sum) = (0, 0.0);
    for (i, p) in v.iter().enumerate() {
        sum += p[1];
        while v[first][0] <= p[0] - window && first < i {
            sum -= v[first][1];
            first += 1;
        }
        out.push([p[0], sum / (i + 1 - first) as f64]);
    }
    out
}

/// Tick labels with as many decimals as the visible `range` needs, so a
/// small quantity never reads as a column of "0.0".
fn tick_label(mark: GridMark, range: &RangeInclusive<f64>) -> String {
    let span = (range.end() - range.start())
        .abs()
        .max(mark.step_size.abs());
    if !(span.is_finite() && span > 0.0) {
        return format!("{}", mark.value);
    }
    if !(1e-4..=1e6).contains(&span) {
        return format!("{:.2e}", mark.value);
    }
    let decimals = (2.0 - span.log10().floor()).clamp(0.0, 8.0) as usize;
    format!("{:.*}", decimals, mark.value)
}

/// A value with four significant digits.
fn significant(v: f64) -> String {
    if v != 0.0 && (v.abs() < 1e-3 || v.abs() >= 1e5) {
        format!("{v:.3e}")
    } else {
        let decimals = (3.0 - v.abs().max(1e-300).log10().floor()).clamp(0.0, 8.0) as usize;
        format!("{v:.decimals$}")
    }
}

/// The colour of series number `k`: a ten-colour qualitative palette.
fn palette(k: usize) -> Color32 {
    const TAB10: [[u8; 3]; 10] = [
        [31, 119, 180],
        [255, 127, 14],
        [44, 160, 44],
        [214, 39, 40],
        [148, 103, 189],
        [140, 86, 75],
        [227, 119, 194],
        [127, 127, 127],
        [188, 189, 34],
        [23, 190, 207],
    ];
    let [r, g, b] = TAB10[k % TAB10.len()];
    Color32::from_rgb(r, g, b)
}

fn push(v: &mut Vec<[f64; 2]>, p: [f64; 2]) {
    if v.len() >= MAX_POINTS {
        v.drain(..MAX_POINTS / 10);
    }
    v.push(p);
}

fn push_stats(v: &mut Vec<CellStats>, s: CellStats) {
    if v.len() >= MAX_POINTS {
        v.drain(..MAX_POINTS / 10);
    }
    v.push(s);
}

/// `[t, mean, min, max]` of `values` sampled at `t`.
fn stats(t: f64, values: &[f64]) -> CellStats {
    let n = values.len().max(1) as f64;
    let mean = values.iter().sum::<f64>() / n;
    let min = values.iter().copied().fold(f64::INFINITY, f64::min);
    let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    [t, mean, min, max]
}

/// Colour of the analytic reference line.
const REFERENCE: Color32 = Color32::from_rgb(200, 60, 0);

/// A short line of `colour`, the legend's sample of a series.
fn swatch(ui: &mut egui::Ui, colour: Color32) {
    let (rect, _) = ui.allocate_exact_size(egui::vec2(14.0, 10.0), egui::Sense::hover());
    ui.painter().hline(
        rect.x_range(),
        rect.center().y,
        egui::Stroke::new(2.5, colour),
    );
}

/// One line to draw: its legend name, colour, points (borrowed from the
/// recorded series, or made for the aggregates) and width.
struct Series<'a> {
    name: String,
    colour: Color32,
    points: Cow<'a, [[f64; 2]]>,
    width: f32,
}

impl<'a> Series<'a> {
    fn new(name: String, colour: Color32, points: Cow<'a, [[f64; 2]]>, width: f32) -> Self {
        Self {
            name,
            colour,
            points,
            width,
        }
    }
}

impl Plots {
    /// Moves the recorder's new samples into the series.
    pub fn ingest(&mut self, recorder: &mut Recorder) {
        let mut batch_t = f64::NAN;
        let (mut speeds, mut areas) = (Vec::new(), Vec::new());
        for s in recorder.cells.drain(..) {
            if s.t != batch_t && !speeds.is_empty() {
                push_stats(&mut self.speed_stats, stats(batch_t, &speeds));
                push_stats(&mut self.area_stats, stats(batch_t, &areas));
                speeds.clear();
                areas.clear();
            }
            batch_t = s.t;
            let speed = s.velocity.length();
            speeds.push(speed);
            areas.push(s.area);
            push(self.cell_speed.entry(s.cell).or_default(), [s.t, speed]);
            push(self.cell_area.entry(s.cell).or_default(), [s.t, s.area]);
        }
        if !speeds.is_empty() {
            push_stats(&mut self.speed_stats, stats(batch_t, &speeds));
            push_stats(&mut self.area_stats, stats(batch_t, &areas));
        }
        for s in recorder.clusters.drain(..) {
            push(
                self.cluster_speed.entry(s.cluster).or_default(),
                [s.t, s.motion.velocity.length()],
            );
            push(
                self.omega.entry(s.cluster).or_default(),
                [s.t, s.motion.omega_fit],
            );
        }
        for s in recorder.system.drain(..) {
            push(&mut self.energy, [s.t, s.energy]);
        }
    }

    /// Forgets every sample (a new document); the display choices stay.
    pub fn clear(&mut self) {
        let display = std::mem::take(&mut self.display);
        *self = Self {
            display,
            ..Self::default()
        };
    }

    /// Drops every sample later than `t` (the simulation went back to time `t`
    /// by undo, redo or reset), so that the series stay in time order and the
    /// new samples continue them.
    pub fn rewind(&mut self, t: f64) {
        let keep = t + 1e-9 * (1.0 + t.abs());
        let series = self
            .cell_speed
            .values_mut()
            .chain(self.cell_area.values_mut())
            .chain(self.cluster_speed.values_mut())
            .chain(self.omega.values_mut())
            .chain(std::iter::once(&mut self.energy));
        for v in series {
            v.retain(|p| p[0] <= keep);
        }
        for v in [&mut self.speed_stats, &mut self.area_stats] {
            v.retain(|s| s[0] <= keep);
        }
        for map in [
            &mut self.cell_speed,
            &mut self.cell_area,
            &mut self.cluster_speed,
            &mut self.omega,
        ] {
            map.retain(|_, v| !v.is_empty());
        }
    }

    /// The latest sample time of any series.
    pub fn last_time(&self) -> Option<f64> {
        self.energy
            .last()
            .map(|p| p[0])
            .or_else(|| self.speed_stats.last().map(|s| s[0]))
    }

    /// Every series as long-form CSV: `series,id,t,value`.
    pub fn to_csv(&self) -> String {
        let mut out = String::from("series,id,t,value\n");
        let mut write = |name: &str, id: &str, v: &[[f64; 2]]| {
            for p in v {
                let _ = writeln!(out, "{name},{id},{},{}", p[0], p[1]);
            }
        };
        for (id, v) in &self.cell_speed {
            write("cell_speed", &id.to_string(), v);
        }
        for (id, v) in &self.cell_area {
            write("cell_area", &id.to_string(), v);
        }
        for (id, v) in &self.cluster_speed {
            write("cluster_speed", &id.to_string(), v);
        }
        for (id, v) in &self.omega {
            write("cluster_omega", &id.to_string(), v);
        }
        write("energy", "", &self.energy);
        out
    }

    /// The lines of the shown quantity, before smoothing and hiding: the
    /// cells (one each, or their mean and range above [`AGGREGATE_ABOVE`]
    /// cells; only the `selected` ones when asked), then the clusters, drawn
    /// in `ink` (the theme's strong text colour) where not in the palette.
    fn series(&self, selected: &BTreeSet<u32>, ink: Color32) -> Vec<Series<'_>> {
        let d = &self.display;
        let mut out = Vec::new();
        let line = Series::new;
        let (cells, stats) = match d.shown {
            Quantity::Speed => (Some(&self.cell_speed), Some(&self.speed_stats)),
            Quantity::Area => (Some(&self.cell_area), Some(&self.area_stats)),
            _ => (None, None),
        };
        if let (Some(cells), Some(stats)) = (cells, stats) {
            let aggregate = cells.len() > AGGREGATE_ABOVE && !d.selected_only;
            if aggregate {
                let grey = ink.gamma_multiply(0.6);
                for (k, name, width) in [
                    (1, "cells mean", 2.0),
                    (2, "cells min", 1.0),
                    (3, "cells max", 1.0),
                ] {
                    let pts: Vec<[f64; 2]> = stats.iter().map(|s| [s[0], s[k]]).collect();
                    out.push(line(name.into(), grey, Cow::Owned(pts), width));
                }
            }
            for (k, (id, v)) in cells.iter().enumerate() {
                let wanted = if aggregate || d.selected_only {
                    selected.contains(id)
                } else {
                    true
                };
                if wanted {
                    out.push(line(
                        format!("cell {id}"),
                        palette(k),
                        Cow::Borrowed(v),
                        LINE_WIDTH,
                    ));
                }
            }
        }
        match d.shown {
            Quantity::Speed => {
                for (id, v) in &self.cluster_speed {
                    out.push(line(
                        format!("cluster {id}"),
                        ink,
                        Cow::Borrowed(v),
                        CLUSTER_LINE_WIDTH,
                    ));
                }
            }
            Quantity::Omega => {
                for (k, (id, v)) in self.omega.iter().enumerate() {
                    out.push(line(
                        format!("cluster {id}"),
                        palette(k),
                        Cow::Borrowed(v),
                        CLUSTER_LINE_WIDTH,
                    ));
                }
            }
            Quantity::Energy => out.push(line(
                "energy".into(),
                ink,
                Cow::Borrowed(&self.energy),
                CLUSTER_LINE_WIDTH,
            )),
            Quantity::Area => {}
        }
        out
    }

    /// The controls above the plot: quantity tabs, smoothing, filters.
    fn controls_ui(&mut self, ui: &mut egui::Ui, cells: usize) {
        let d = &mut self.display;
        ui.horizontal_wrapped(|ui| {
            for q in Quantity::ALL {
                ui.selectable_value(&mut d.shown, q, q.label());
            }
            ui.separator();
            if d.shown.smoothable() {
                let name = ui.label("smooth over");
                ui.add(
                    egui::DragValue::new(&mut d.smooth_window)
                        .range(0.0..=1000.0)
                        .speed(0.05)
                        .suffix(" T")
                        .update_while_editing(false),
                )
                .labelled_by(name.id)
                .on_hover_text("Trailing moving average of the speeds and angular velocities over this much simulated time; 0 shows the raw samples only.");
                ui.checkbox(&mut d.show_raw, "raw");
            }
            ui.checkbox(&mut d.selected_only, "selected cells only")
                .on_hover_text(format!(
                    "Draw only the cells selected on the canvas. With more than {AGGREGATE_ABOVE} cells the others are drawn as their mean and range."
                ));
            if cells > AGGREGATE_ABOVE && !d.selected_only {
                ui.weak(format!("{cells} cells: mean and range"));
            }
            ui.checkbox(&mut d.events, "events")
                .on_hover_text("Vertical lines at topology events: green attachment, red detachment, violet neighbour exchange.");
            let legend = if d.legend_open { "hide legend" } else { "legend" };
            if ui.small_button(legend).clicked() {
                d.legend_open = !d.legend_open;
            }
        });
    }

    /// The legend beside the plot: each series' colour and a box to show or
    /// hide it.
    fn legend_ui(ui: &mut egui::Ui, series: &[Series<'_>], hidden: &mut BTreeSet<String>) {
        egui::ScrollArea::vertical()
            .id_salt("plot_legend")
            .show(ui, |ui| {
                for s in series {
                    let mut shown = !hidden.contains(&s.name);
                    let text = egui::RichText::new(&s.name).color(s.colour);
                    let changed = ui
                        .horizontal(|ui| {
                            swatch(ui, s.colour);
                            ui.checkbox(&mut shown, text).changed()
                        })
                        .inner;
                    if changed {
                        if shown {
                            hidden.remove(&s.name);
                        } else {
                            hidden.insert(s.name.clone());
                        }
                    }
                }
            });
    }

    /// Draws the plot of the chosen quantity: `selected` cells stand out,
    /// `events` are marked.
    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        scene: &Scene,
        selected: &BTreeSet<u32>,
        events: &[TopologyEvent],
    ) {
        self.controls_ui(ui, self.cell_speed.len());
        let d = self.display.clone();
        let series = self.series(selected, ui.visuals().strong_text_color());
        if series.iter().all(|s| s.points.is_empty()) {
            ui.weak("No samples yet: press Play or Step (one sample every run.sample_interval).");
        }
        let reference = reference_speed(scene).filter(|_| d.shown == Quantity::Speed);
        let legend_width = if d.legend_open { LEGEND_WIDTH } else { 0.0 };
        let plot_width = (ui.available_width() - legend_width).max(50.0);
        let buckets = (plot_width / BUCKET_WIDTH) as usize;
        let smoothing = d.shown.smoothable() && d.smooth_window > 0.0;
        let unit = d.shown.unit();
        let mut hidden = d.hidden.clone();
        ui.horizontal_top(|ui| {
            let height = ui.available_height();
            ui.allocate_ui(egui::vec2(plot_width, height), |ui| {
                Plot::new(("plot", d.shown.label()))
                    .x_axis_label("time t (T)")
                    .y_axis_label(d.shown.axis_label())
                    .y_axis_formatter(tick_label)
                    .y_axis_min_width(48.0)
                    .label_formatter(move |pos| match pos {
                        HoverPosition::NearDataPoint {
                            plot_name,
                            position,
                            ..
                        } => Some(format!(
                            "{plot_name}\nt = {}\n{} {unit}",
                            significant(position.x),
                            significant(position.y)
                        )),
                        HoverPosition::Elsewhere { .. } => None,
                    })
                    .show(ui, |p| {
                        for s in series.iter().filter(|s| !d.hidden.contains(&s.name)) {
                            // egui_plot's banding is off: it would fill the span between
                            // points less than a pixel apart, which a bucket's two
                            // extremes often are.
                            let draw = |name: String, pts: &[[f64; 2]], buckets, colour, width| {
                                Line::new(name, PlotPoints::from(decimate(pts, buckets)))
                                    .color(colour)
                                    .width(width)
                                    .allow_band(false)
                            };
                            if smoothing {
                                if d.show_raw {
                                    let faded = s.colour.gamma_multiply(0.35);
                                    // Half the buckets: the faded line is context,
                                    // and its spikes stay (each bucket's extremes).
                                    p.line(draw(
                                        format!("{} (raw)", s.name),
                                        &s.points,
                                        buckets / 2,
                                        faded,
                                        LINE_WIDTH,
                                    ));
                                }
                                let smoothed = smooth(&s.points, d.smooth_window);
                                p.line(draw(s.name.clone(), &smoothed, buckets, s.colour, s.width));
                            } else {
                                p.line(draw(s.name.clone(), &s.points, buckets, s.colour, s.width));
                            }
                        }
                        if let Some((name, v)) = &reference {
                            p.hline(HLine::new(name.clone(), *v).color(REFERENCE));
                        }
                        if d.events {
                            let from = events.len().saturating_sub(MAX_EVENT_MARKS);
                            for e in &events[from..] {
                                let [r, g, b] = event_colour(e.kind);
                                let colour = Color32::from_rgba_unmultiplied(r, g, b, 140);
                                p.vline(VLine::new(e.kind.name(), e.t).color(colour).width(1.0));
                            }
                        }
                    });
            });
            if d.legend_open {
                ui.vertical(|ui| {
                    ui.set_width(LEGEND_WIDTH - 8.0);
                    if let Some((name, v)) = &reference {
                        ui.horizontal(|ui| {
                            swatch(ui, REFERENCE);
                            ui.colored_label(REFERENCE, format!("{name} = {}", significant(*v)));
                        });
                    }
                    Self::legend_ui(ui, &series, &mut hidden);
                });
            }
        });
        self.display.hidden = hidden;
    }
}

/// The analytic steady speed of a single cell with the polar rule and
/// isotropic friction: Eq. 6 between walls, Eq. 5 otherwise.
pub fn reference_speed(scene: &Scene) -> Option<(String, f64)> {
    let p = scene.params;
    let TensionRule::Polar { a, .. } = scene.tension else {
        return None;
    };
    if p.eta_par != p.eta_perp || !single_cell(scene) {
        return None;
    }
    Some(match scene.walls {
        Some(w) => ("Eq. 6".into(), walls_speed(w.d, a, p.eta_par, p.a0)),
        None => {
            let r = (p.a0 / std::f64::consts::PI).sqrt();
            ("Eq. 5".into(), round_cell_speed(a, r, p.eta_par, p.mu))
        }
    })
}

fn single_cell(scene: &Scene) -> bool {
    use crate::scene::Geometry;
    match &scene.geometry {
        Geometry::Cluster { cells, .. } => *cells == 1,
        Geometry::Explicit { cells, .. } => cells.len() == 1,
        _ => scene.cells.iter().all(|o| o.tension.is_none()),
    }
}

#[cfg(test)]
mod tests {
    use super::{decimate, smooth};

    #[test]
    fn smoothing_averages_the_trailing_window() {
        let v: Vec<[f64; 2]> = (0..10)
            .map(|k| [k as f64, if k == 5 { 10.0 } else { 1.0 }])
            .collect();
        let s = smooth(&v, 2.0);
        // (3, 4], (4, 5]... each mean is over two samples: t - 2 < t' <= t.
        assert_eq!(s[0], [0.0, 1.0]);
        assert_eq!(s[5], [5.0, 5.5]);
        assert_eq!(s[6], [6.0, 5.5]);
        assert_eq!(s[7], [7.0, 1.0]);
        // A zero window gives the raw samples back.
        assert_eq!(smooth(&v, 0.0), v);
    }

    #[test]
    fn short_series_are_drawn_whole() {
        let v: Vec<[f64; 2]> = (0..10).map(|k| [k as f64, (k * k) as f64]).collect();
        assert_eq!(decimate(&v, 5), v);
    }

    #[test]
    fn long_series_keep_each_runs_extremes_in_time_order() {
        let mut v: Vec<[f64; 2]> = (0..1000).map(|k| [k as f64, 0.0]).collect();
        v[123][1] = 5.0;
        v[456][1] = -3.0;
        let d = decimate(&v, 10);
        assert!(d.len() <= 20);
        assert!(d.contains(&[123.0, 5.0]) && d.contains(&[456.0, -3.0]));
        assert!(d.windows(2).all(|w| w[0][0] < w[1][0]));
    }
}
