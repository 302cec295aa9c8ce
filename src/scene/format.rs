//! The data types of the versioned RON scene format (`docs/scene-format.md`).
//!
//! These are plain data: deserialising never fails on a bad value, only on bad
//! syntax, types or field names. Values are checked by [`Scene::validate`].

use serde::{Deserialize, Serialize};

use crate::physics::kinds::KindTensions;
pub use crate::physics::params::Remesh;
use crate::physics::params::{
    CellParams, Coefficient, Contact, InnerTension, TensionRule, Walls, cell_coefficients,
};

/// The scene format version this crate reads and writes.
pub const FORMAT_VERSION: u32 = 1;

/// A complete simulation setup: parameters, initial geometry, run settings and the
/// expectations a run is checked against.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Scene {
    /// Format version; must be [`FORMAT_VERSION`]. A file without it reads as 0 and is
    /// rejected, so that old or foreign files never load silently.
    #[serde(default)]
    pub version: u32,
    /// Short name, used in reports and output file names.
    pub name: String,
    /// Free text: what the scene shows.
    pub description: String,
    /// Default coefficients of every cell (overridden per cell by [`Scene::cells`]).
    pub params: CellParams,
    /// Default tension rule of every cell.
    pub tension: TensionRule,
    /// Default polarity angle in radians (0 = +x, CCW positive).
    pub polarity: f64,
    /// Tension convention of segments shared by two cells.
    pub inner_tension: InnerTension,
    /// Named kinds of cells (differential adhesion); a cell takes one by
    /// [`CellOverride::kind`], the others are of the unnamed kind.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub kinds: Vec<CellKind>,
    /// Inner-boundary tensions of pairs of kinds, replacing the convention's
    /// gamma_b on boundaries between cells of those kinds.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub boundary_tensions: Vec<BoundaryTension>,
    /// Channel walls at y = +-d, if any.
    pub walls: Option<Walls>,
    /// Contact between free surfaces (repulsion; defaults on).
    pub contact: Contact,
    /// Remeshing lengths; `None` switches remeshing off.
    pub remesh: Option<Remesh>,
    /// Time stepping.
    pub integrator: Integrator,
    /// Run length and sampling.
    pub run: RunSettings,
    /// Seed of the random number generator (polarity noise).
    pub seed: u64,
    /// The initial nodes and cells.
    pub geometry: Geometry,
    /// Per-cell overrides, addressed by cell id.
    pub cells: Vec<CellOverride>,
    /// What a run of this scene is expected to show.
    pub expectations: Vec<Expectation>,
    /// The state of a run beyond its geometry, written into `final.ron` so
    /// that a run continued from it takes the same steps as one that was
    /// never stopped; `None` in a scene that starts a run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub resume: Option<Resume>,
}

impl Scene {
    /// The first step's dt: the resumed run's, or the integrator's (as its
    /// accuracy target resolves it).
    pub fn first_dt(&self) -> f64 {
        self.resume
            .as_ref()
            .map_or_else(|| self.integrator.resolve(self).dt, |r| r.dt)
    }
}

/// What a run carries from step to step besides the geometry, the
/// polarities and the parameters (node velocities are not part of it: they
/// follow from the positions by the force balance).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Resume {
    /// Steps taken so far (the count goes on in `system.csv`).
    pub steps: u64,
    /// The next step's dt (an adaptive step's current size); replaces the
    /// integrator's dt and accuracy target.
    pub dt: f64,
    /// The round-off of the clock not yet added to `run.start_time`.
    pub clock_carry: f64,
    /// The state of the random number stream of the polarity noise.
    pub random_state: u64,
    /// Time of the next sample.
    pub next_sample: f64,
    /// Next free stable node id.
    pub next_node_id: u32,
    /// Next free stable cell id.
    pub next_cell_id: u32,
    /// Pairs of cells that detached and may not attach again yet.
    pub detached: Vec<(u32, u32)>,
    /// Pairs whose boundary has not yet been long enough to detach.
    pub young: Vec<(u32, u32)>,
    /// Whether the boundaries as drawn were counted into `young`.
    pub young_seeded: bool,
    /// Recent junction splits: the cells at the junction, the cells on the
    /// new segment's sides, and when it was made.
    pub recent_splits: Vec<(Vec<u32>, (u32, u32), f64)>,
}

impl Default for Scene {
    /// A valid neutral scene: one round cell of radius 1 with the paper's default
    /// polar rule, no walls, no remeshing.
    fn default() -> Self {
        Self {
            version: FORMAT_VERSION,
            name: String::new(),
            description: String::new(),
            params: CellParams::default(),
            tension: default_tension(),
            polarity: 0.0,
            inner_tension: InnerTension::SumOfRules,
            kinds: Vec::new(),
            boundary_tensions: Vec::new(),
            walls: None,
            contact: Contact::default(),
            remesh: None,
            integrator: Integrator::default(),
            run: RunSettings::default(),
            seed: 0,
            geometry: Geometry::default(),
            cells: Vec::new(),
            expectations: Vec::new(),
            resume: None,
        }
    }
}

/// A named kind of cells: what its cells have in common beside their
/// boundary tensions.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CellKind {
    /// Name, used by [`CellOverride::kind`] and [`BoundaryTension::kinds`].
    pub name: String,
    /// Tension rule of the kind's cells (their free surfaces, and their
    /// share of inner boundaries under `SumOfRules`), replacing the scene's
    /// `tension`; a cell's own override still wins.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tension: Option<TensionRule>,
}

/// The inner-boundary tension of the boundaries between cells of two kinds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoundaryTension {
    /// The two kinds (either order; the same twice for boundaries within a kind).
    pub kinds: (String, String),
    /// gamma_b of these boundaries, read by the scene's `inner_tension`
    /// convention (`Total`: the segment tension, `PerSide`: half of it).
    pub gamma_b: f64,
}

impl Scene {
    /// The kind index of a cell with override `o`: 0 for the unnamed kind,
    /// `k + 1` for `kinds[k]` (an unknown name, refused by validation, reads as 0).
    pub fn kind_index(&self, o: Option<&CellOverride>) -> u16 {
        o.and_then(|o| o.kind.as_deref())
            .and_then(|name| self.kind_named(name))
            .map_or(0, |k| k as u16 + 1)
    }

    /// The position of the kind called `name` in [`Scene::kinds`].
    pub fn kind_named(&self, name: &str) -> Option<usize> {
        self.kinds.iter().position(|k| k.name == name)
    }

    /// The tension rule of a cell with override `o`: its own, else its
    /// kind's, else the scene's.
    pub fn cell_rule(&self, o: Option<&CellOverride>) -> TensionRule {
        let kind = self.kind_index(o) as usize;
        o.and_then(|o| o.tension)
            .or_else(|| kind.checked_sub(1).and_then(|k| self.kinds[k].tension))
            .unwrap_or(self.tension)
    }

    /// The boundary tensions as a table over kind indices (names that do not
    /// resolve, refused by validation, are left out).
    pub fn kind_tensions(&self) -> KindTensions {
        let mut table = KindTensions::new(self.kinds.len());
        for b in &self.boundary_tensions {
            if let (Some(a), Some(c)) = (self.kind_named(&b.kinds.0), self.kind_named(&b.kinds.1)) {
                table.set(a as u16 + 1, c as u16 + 1, b.gamma_b);
            }
        }
        table
    }
}

/// The default tension rule: `Polar(gamma0: 1, a: 0.1)`.
pub fn default_tension() -> TensionRule {
    TensionRule::Polar {
        gamma0: 1.0,
        a: 0.1,
    }
}

/// Time stepping settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Integrator {
    /// Time step (default 1e-4); with `tolerance`, the first step of the controller.
    pub dt: f64,
    /// Integration method.
    pub method: Method,
    /// Adaptive stepping by step doubling: the largest allowed local error per
    /// step, in length units (None = fixed dt).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tolerance: Option<f64>,
    /// An accuracy target instead of a dt: the relative error the time
    /// stepping may add to the scene's observables, in (0, 1). It replaces
    /// `dt`, `method` and `tolerance` by the cheapest measured setting
    /// ([`Integrator::resolve`], docs/performance.md).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub accuracy: Option<f64>,
}

impl Default for Integrator {
    /// The paper's explicit Euler with dt = 1e-4.
    fn default() -> Self {
        Self {
            dt: 1e-4,
            method: Method::Explicit,
            tolerance: None,
            accuracy: None,
        }
    }
}

pub use crate::solver::Method;

/// How long to run and how often to sample.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RunSettings {
    /// Time at which the run stops, on the same clock as `start_time` (default 10).
    pub t_end: f64,
    /// Time between recorded samples (default 0.1).
    pub sample_interval: f64,
    /// Time of the initial state (default 0; a saved final state continues from here).
    pub start_time: f64,
    /// Start of the window over which steady observables are measured;
    /// `None` = half way between `start_time` and `t_end`.
    pub measure_from: Option<f64>,
}

impl Default for RunSettings {
    /// t_end 10, samples every 0.1, from t = 0, measured over the second half.
    fn default() -> Self {
        Self {
            t_end: 10.0,
            sample_interval: 0.1,
            start_time: 0.0,
            measure_from: None,
        }
    }
}

impl RunSettings {
    /// The start of the measuring window, resolving `None` to half way.
    pub fn measure_start(&self) -> f64 {
        self.measure_from
            .unwrap_or(0.5 * (self.start_time + self.t_end))
    }
}

/// A point written as `(x, y)`.
pub type Point = (f64, f64);

fn origin() -> Point {
    (0.0, 0.0)
}

/// The initial geometry: a generator or an explicit node/cell table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Geometry {
    /// A regular n-gon with one vertex on the +x axis through `center`.
    Polygon {
        /// Number of vertices (>= 3).
        n: u32,
        /// Distance of the vertices from the centre.
        radius: f64,
        /// Centre.
        #[serde(default = "origin")]
        center: Point,
    },
    /// A regular polygon with n = round(2 pi radius / segment_length) vertices.
    Circle {
        /// Distance of the vertices from the centre.
        radius: f64,
        /// Target segment length.
        segment_length: f64,
        /// Centre.
        #[serde(default = "origin")]
        center: Point,
    },
    /// An ellipse with nodes at (approximately) equal arc length.
    Ellipse {
        /// Semi-axis along x before rotation.
        semi_x: f64,
        /// Semi-axis along y before rotation.
        semi_y: f64,
        /// Target segment length.
        segment_length: f64,
        /// Centre.
        #[serde(default = "origin")]
        center: Point,
        /// Rotation of the axes, radians CCW.
        #[serde(default)]
        angle: f64,
    },
    /// A stadium: a straight part of length `2 half_length` along x capped by two
    /// semicircles of `radius`.
    Stadium {
        /// Half length of the straight part (0 gives a circle).
        half_length: f64,
        /// Radius of the caps (half the width).
        radius: f64,
        /// Target segment length.
        segment_length: f64,
        /// Centre.
        #[serde(default = "origin")]
        center: Point,
    },
    /// `cells` cells of area `params.a0` tiling a disc of total area `cells * a0`,
    /// sharing the nodes of their common boundaries.
    Cluster {
        /// Number of cells (>= 1).
        cells: u32,
        /// Target segment length.
        segment_length: f64,
        /// Centre of the disc.
        #[serde(default = "origin")]
        center: Point,
        /// Rotation of the cut lines, radians CCW.
        #[serde(default)]
        rotation: f64,
        /// How the disc is cut.
        #[serde(default)]
        layout: Layout,
    },
    /// A node table plus cells as CCW lists of node ids.
    Explicit {
        /// Nodes as `(id, x, y)`.
        nodes: Vec<(u32, f64, f64)>,
        /// Cells as lists of node ids.
        cells: Vec<ExplicitCell>,
    },
}

impl Default for Geometry {
    /// A round cell of radius 1 with segments of about 0.2.
    fn default() -> Self {
        Geometry::Circle {
            radius: 1.0,
            segment_length: 0.2,
            center: origin(),
        }
    }
}

/// How a [`Geometry::Cluster`] disc is cut into cells.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Layout {
    /// Equal sectors meeting at the centre; the first cut runs along +y (rotated by
    /// `rotation`), so two cells sit one behind the other in x.
    #[default]
    Sectors,
    /// Cells in a row along x (turned by `rotation`): the disc cut into
    /// stripes of equal area by straight cuts parallel to y, so the cells sit
    /// one behind the other in the direction of motion, the inner ones
    /// elongated in y; only three-way junctions on the rim.
    Row,
    /// A central disc of `inner` sectors surrounded by an annulus of the other
    /// cells, with the annulus cuts offset so that no four-way junction appears.
    Rings {
        /// Number of cells in the central disc (1 <= inner <= cells - 2).
        inner: u32,
    },
    /// Voronoi regions of `cells` seed points drawn uniformly in the disc from
    /// `seed`, Lloyd-relaxed `relax` times (with power weights that even out the
    /// areas), clipped to the disc; only three-way junctions.
    Voronoi {
        /// Seed of the (platform-independent) random seed points.
        seed: u64,
        /// Number of Lloyd relaxation steps (0 = the raw Voronoi diagram).
        relax: u32,
    },
}

/// One cell of a [`Geometry::Explicit`] table.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExplicitCell {
    /// Cell id (unique).
    pub id: u32,
    /// Node ids, counter-clockwise.
    pub nodes: Vec<u32>,
}

/// Generates [`CellOverride`] from the `cell_coefficients` table: one optional
/// field per coefficient, between `id` and the tension and polarity overrides.
macro_rules! define_cell_override {
    ($($(#[doc = $doc:literal])+ $name:ident { $($description:tt)* }),+ $(,)?) => {
        /// Per-cell overrides of the scene defaults; `None` keeps the default.
        #[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
        #[serde(default, deny_unknown_fields)]
        pub struct CellOverride {
            /// Id of the cell to override.
            pub id: u32,
            $(
                #[doc = concat!("Override of [`CellParams::", stringify!($name), "`].")]
                #[serde(skip_serializing_if = "Option::is_none")]
                pub $name: Option<f64>,
            )+
            /// Override of the tension rule.
            #[serde(skip_serializing_if = "Option::is_none")]
            pub tension: Option<TensionRule>,
            /// Override of the initial polarity angle (radians).
            #[serde(skip_serializing_if = "Option::is_none")]
            pub polarity: Option<f64>,
            /// Name of the cell's kind (one of the scene's `kinds`).
            #[serde(skip_serializing_if = "Option::is_none")]
            pub kind: Option<String>,
        }

        impl CellOverride {
            /// Applies the coefficient overrides to `base`.
            pub fn apply(&self, base: CellParams) -> CellParams {
                CellParams {
                    $($name: self.$name.unwrap_or(base.$name),)+
                }
            }

            /// The coefficients this override sets, with their values, in the
            /// order of [`CellParams::COEFFICIENTS`].
            pub fn coefficient_overrides(
                &self,
            ) -> impl Iterator<Item = (&'static Coefficient, f64)> + use<> {
                CellParams::COEFFICIENTS
                    .iter()
                    .zip([$(self.$name),+])
                    .filter_map(|(c, v)| v.map(|v| (c, v)))
            }
        }
    };
}
cell_coefficients!(define_cell_override);

fn neg_inf() -> f64 {
    f64::NEG_INFINITY
}

fn pos_inf() -> f64 {
    f64::INFINITY
}

fn is_neg_inf(v: &f64) -> bool {
    *v == f64::NEG_INFINITY
}

fn is_pos_inf(v: &f64) -> bool {
    *v == f64::INFINITY
}

/// A claim a run of the scene should satisfy (evaluated by the runner).
/// Omitted bounds are open (`min` = -inf, `max` = +inf).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Expectation {
    /// Steady speed |V| of one cell, or of the whole cluster when `cell` is `None`.
    Speed {
        /// Cell id, or `None` for the cluster (all cells).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        cell: Option<u32>,
        /// Lower bound.
        #[serde(default = "neg_inf", skip_serializing_if = "is_neg_inf")]
        min: f64,
        /// Upper bound.
        #[serde(default = "pos_inf", skip_serializing_if = "is_pos_inf")]
        max: f64,
    },
    /// Steady x velocity of one cell, or of the cluster when `cell` is `None`.
    VelocityX {
        /// Cell id, or `None` for the cluster (all cells).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        cell: Option<u32>,
        /// Lower bound.
        #[serde(default = "neg_inf", skip_serializing_if = "is_neg_inf")]
        min: f64,
        /// Upper bound.
        #[serde(default = "pos_inf", skip_serializing_if = "is_pos_inf")]
        max: f64,
    },
    /// Steady angular velocity of the cluster about its centre, CCW positive.
    AngularVelocity {
        /// Lower bound.
        #[serde(default = "neg_inf", skip_serializing_if = "is_neg_inf")]
        min: f64,
        /// Upper bound.
        #[serde(default = "pos_inf", skip_serializing_if = "is_pos_inf")]
        max: f64,
    },
    /// The cells stay one adhering cluster (every cell connected through shared
    /// segments) for the whole run.
    StaysAttached,
    /// The measured quantity agrees with an analytical result within a relative
    /// tolerance.
    Analytic {
        /// Which analytical result.
        reference: Reference,
        /// Relative tolerance (> 0).
        tolerance: f64,
    },
    /// Every segment length lies in [l_short, l_long] after each remesh.
    SegmentLengths,
    /// The cells end as one adhering cluster (whether or not they started as one).
    EndsAttached,
    /// The cells end as two or more clusters (some cell left, or they never met).
    EndsApart,
    /// At least one attachment of two free surfaces happens.
    Attaches,
    /// At least one detachment of a shared boundary happens.
    Detaches,
    /// At least `min` neighbour exchanges happen.
    Rearranges {
        /// Fewest neighbour exchanges (>= 1).
        min: u64,
    },
    /// The kinds sort out: the share of the inner-boundary length between
    /// cells of different kinds falls by at least the fraction `min_drop`
    /// from the first sample to the last.
    Sorts {
        /// Smallest relative fall, in (0, 1).
        min_drop: f64,
    },
    /// The run reproduces the scene's regression record (written by
    /// `cellflow check --record`): every recorded value within its absolute
    /// tolerance; the check names the first value that is not.
    MatchesRecord {
        /// The record file, relative to the scene's directory; `None`:
        /// `<scene file stem>.record.csv` beside the scene.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        file: Option<String>,
        /// Largest absolute difference of every quantity not listed in
        /// `quantities` (> 0).
        #[serde(default = "default_record_tolerance")]
        tolerance: f64,
        /// Tolerances of single quantities, as `(name, tolerance)`.
        #[serde(default, skip_serializing_if = "Vec::is_empty")]
        quantities: Vec<(String, f64)>,
        /// Quantities not compared: those that round-off alone moves in
        /// this scene.
        #[serde(default, skip_serializing_if = "Vec::is_empty")]
        exclude: Vec<String>,
        /// Values recorded after this time are not compared.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        until: Option<f64>,
    },
}

/// The default absolute tolerance of a `MatchesRecord` expectation: far
/// above the round-off of one machine's run, far below any change of the
/// physics.
pub const DEFAULT_RECORD_TOLERANCE: f64 = 1e-6;

fn default_record_tolerance() -> f64 {
    DEFAULT_RECORD_TOLERANCE
}

/// Analytical results of docs/model.md section 6.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Reference {
    /// r(t) of a shrinking circle with constant tension (Sec. 3.1, Fig. 1C).
    ShrinkingCircle,
    /// Speed of a round polar cell (Eq. 5).
    Eq5,
    /// Speed of a cell between walls (Eq. 6).
    Eq6,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_override_of_each_coefficient_reads_applies_and_writes_back() {
        let base = CellParams::default();
        for c in CellParams::COEFFICIENTS {
            let text = format!("(id: 3, {}: Some(7.5))", c.name);
            let o: CellOverride = ron::from_str(&text).unwrap();
            let set: Vec<_> = o
                .coefficient_overrides()
                .map(|(c, v)| (c.name, v))
                .collect();
            assert_eq!(set, [(c.name, 7.5)]);
            let p = o.apply(base);
            for other in CellParams::COEFFICIENTS {
                let want = if other.name == c.name {
                    7.5
                } else {
                    (other.get)(&base)
                };
                assert_eq!(
                    (other.get)(&p),
                    want,
                    "{} after overriding {}",
                    other.name,
                    c.name
                );
            }
            let written = ron::to_string(&o).unwrap();
            assert_eq!(written, text.replace(' ', ""));
        }
    }
}
