//! Live plots of the recorded observables (speed of each cell and of the
//! cluster, angular velocity, areas, energy) with the analytic reference speed
//! (Eq. 5 or Eq. 6) where the scene has one, and their export as CSV.

use crate::analytic::{round_cell_speed, walls_speed};
use crate::observe::recorder::Recorder;
use crate::physics::params::TensionRule;
use crate::scene::Scene;
use egui_plot::{HLine, Legend, Line, Plot, PlotPoints};
use std::collections::BTreeMap;
use std::fmt::Write;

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
}

/// The plotted time series.
#[derive(Clone, Debug, Default)]
pub struct Plots {
    /// Speed per cell id, `[t, |V|]`.
    pub cell_speed: BTreeMap<u32, Vec<[f64; 2]>>,
    /// Area per cell id.
    pub cell_area: BTreeMap<u32, Vec<[f64; 2]>>,
    /// Speed per cluster index.
    pub cluster_speed: BTreeMap<u32, Vec<[f64; 2]>>,
    /// Angular velocity per cluster index.
    pub omega: BTreeMap<u32, Vec<[f64; 2]>>,
    /// Potential energy.
    pub energy: Vec<[f64; 2]>,
    /// Shown quantity.
    pub shown: Option<Quantity>,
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

fn push(v: &mut Vec<[f64; 2]>, p: [f64; 2]) {
    if v.len() >= MAX_POINTS {
        v.drain(..MAX_POINTS / 10);
    }
    v.push(p);
}

impl Plots {
    /// Moves the recorder's new samples into the series.
    pub fn ingest(&mut self, recorder: &mut Recorder) {
        for s in recorder.cells.drain(..) {
            push(
                self.cell_speed.entry(s.cell).or_default(),
                [s.t, s.velocity.length()],
            );
            push(self.cell_area.entry(s.cell).or_default(), [s.t, s.area]);
        }
        for s in recorder.clusters.drain(..) {
            push(
                self.cluster_speed.entry(s.cluster).or_default(),
                [s.t, s.motion.velocity.length()],
            );
            push(
                self.omega.entry(s.cluster).or_default(),
                [s.t, s.motion.omega],
            );
        }
        for s in recorder.system.drain(..) {
            push(&mut self.energy, [s.t, s.energy]);
        }
    }

    /// Forgets every sample.
    pub fn clear(&mut self) {
        let shown = self.shown;
        *self = Self {
            shown,
            ..Self::default()
        };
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

    /// Draws the plot of the chosen quantity.
    pub fn ui(&mut self, ui: &mut egui::Ui, scene: &Scene) {
        let mut shown = self.shown.unwrap_or(Quantity::Speed);
        ui.horizontal(|ui| {
            for q in Quantity::ALL {
                ui.selectable_value(&mut shown, q, q.label());
            }
        });
        self.shown = Some(shown);
        let reference = reference_speed(scene);
        let buckets = (ui.available_width() / BUCKET_WIDTH) as usize;
        // egui_plot's banding is off: it would fill the span between points
        // less than a pixel apart, which a bucket's two extremes often are.
        let line = |name: String, v: &[[f64; 2]]| {
            Line::new(name, PlotPoints::from(decimate(v, buckets)))
                .width(LINE_WIDTH)
                .allow_band(false)
        };
        Plot::new(("plot", shown.label()))
            .legend(Legend::default())
            .x_axis_label("t")
            .y_axis_label(shown.label())
            .show(ui, |p| match shown {
                Quantity::Speed => {
                    for (id, v) in &self.cell_speed {
                        p.line(line(format!("cell {id}"), v));
                    }
                    for (id, v) in &self.cluster_speed {
                        p.line(line(format!("cluster {id}"), v).width(CLUSTER_LINE_WIDTH));
                    }
                    if let Some((name, v)) = reference {
                        p.hline(HLine::new(name, v));
                    }
                }
                Quantity::Omega => {
                    for (id, v) in &self.omega {
                        p.line(line(format!("cluster {id}"), v));
                    }
                }
                Quantity::Area => {
                    for (id, v) in &self.cell_area {
                        p.line(line(format!("cell {id}"), v));
                    }
                }
                Quantity::Energy => {
                    p.line(line("energy".into(), &self.energy));
                }
            });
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
    use super::decimate;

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
