//! The packed state of one step: positions, topology, per-cell parameters and
//! what an evaluation measures from them (geometry, tensions). The step
//! schedule's systems fill and read it; force terms read it; tests and
//! benchmarks drive it directly.

use super::contact::ContactPairs;
use super::friction::{self, FrictionBlocks, SegmentFriction};
use super::geometry::{CellGeometry, SegmentGeometry};
use super::kinds::KindTensions;
use super::mesh::{MeshError, NO_CELL, Topology, node_flags};
use super::move_bound::MoveBound;
use super::params::{CellParams, Contact, InnerTension, TensionRule, Walls};
use super::tension::{self, TensionFamily};
use super::topology_patch::SegmentChanges;
use glam::DVec2;

/// Packed arrays of the whole system for one step.
#[derive(Clone, Debug, Default)]
pub struct Packed {
    /// Topology index.
    pub topo: Topology,
    /// Node positions.
    pub pos: Vec<DVec2>,
    /// Parameters of each cell.
    pub params: Vec<CellParams>,
    /// Tension rule of each cell.
    pub rules: Vec<TensionRule>,
    /// Polarity angle of each cell (state; the rotational rule ignores it).
    pub polarity: Vec<f64>,
    /// Convention for shared segments.
    pub inner: InnerTension,
    /// Kind of each cell (0 = the unnamed kind; may be empty: all unnamed).
    pub kind: Vec<u16>,
    /// The inner-boundary tension of kind pairs that have their own
    /// (differential adhesion); empty when the scene gives none.
    pub kind_tensions: KindTensions,
    /// The channel walls, if the scene has them.
    pub walls: Option<Walls>,
    /// How free surfaces interact, if the scene handles contact.
    pub contact: Option<Contact>,
    /// The contact candidates among the free surfaces (kept up to date by
    /// [`Packed::update_geometry`] while `contact` repels).
    pub contacts: ContactPairs,
    /// Cluster (connected group of adhering cells) of each cell.
    pub cluster_of: Vec<u32>,
    /// Segment lengths, tangents and centres.
    pub segs: SegmentGeometry,
    /// Cell areas, perimeters and centroids.
    pub cells: CellGeometry,
    /// Area centroid of each cluster.
    pub cluster_centre: Vec<DVec2>,
    /// Total area of each cluster.
    pub cluster_area: Vec<f64>,
    /// Effective polarity angle of each cell, as the tension rules use it.
    pub phi: Vec<f64>,
    /// Unit vector of each cell's effective polarity.
    pub polarity_dir: Vec<DVec2>,
    /// Tension of each segment.
    pub gamma: Vec<f64>,
    /// Scratch of the `ArcGradient` rule: one ring's segment lengths and
    /// tensions (kept, so that a step allocates nothing).
    arc_lengths: Vec<f64>,
    arc_tensions: Vec<f64>,
    /// Friction coefficients of each segment (change only with topology or parameters).
    pub friction: Vec<SegmentFriction>,
    /// Friction blocks of each segment.
    pub blocks: Vec<FrictionBlocks>,
}

impl Packed {
    /// Builds the packed state from rings of node indices and per-cell data.
    pub fn new(
        pos: Vec<DVec2>,
        rings: &[Vec<u32>],
        params: Vec<CellParams>,
        rules: Vec<TensionRule>,
        polarity: Vec<f64>,
        inner: InnerTension,
    ) -> Result<Self, MeshError> {
        let topo = Topology::from_rings(pos.len(), rings)?;
        let mut packed = Self {
            topo,
            pos,
            params,
            rules,
            polarity,
            inner,
            walls: None,
            contact: None,
            ..Default::default()
        };
        packed.topology_changed();
        Ok(packed)
    }

    /// Recomputes what depends only on topology and parameters: clusters and
    /// segment friction coefficients.
    pub fn topology_changed(&mut self) {
        self.contacts.invalidate();
        self.recount_clusters();
        self.update_segment_friction();
    }

    /// Recounts the clusters, after the cells that share segments changed.
    pub fn recount_clusters(&mut self) {
        self.cluster_of = clusters(&self.topo);
    }

    /// Recomputes the segment friction coefficients, after the segments or
    /// the cell parameters changed.
    pub fn update_segment_friction(&mut self) {
        friction::segment_friction(&self.topo, &self.params, &mut self.friction);
    }

    /// Carries the segment friction coefficients through a topology patch
    /// and recomputes those of the segments it touched.
    pub fn patch_segment_friction(&mut self, changes: &SegmentChanges) {
        let Some(fill) = self.friction.first().copied() else {
            return self.update_segment_friction();
        };
        changes.carry(&mut self.friction, fill);
        for &s in &changes.touched {
            let cells = self.topo.segment_cells[s as usize];
            self.friction[s as usize] = friction::friction_of(cells, &self.params);
        }
    }

    /// Number of clusters.
    pub fn cluster_count(&self) -> usize {
        self.cluster_of
            .iter()
            .map(|&c| c as usize + 1)
            .max()
            .unwrap_or(0)
    }

    /// Updates segment and cell geometry, cluster centres and the contact
    /// candidates from positions.
    pub fn update_geometry(&mut self) {
        self.update_geometry_moved(None);
    }

    /// [`Packed::update_geometry`] with `moved`, the running bound on how far
    /// the nodes moved (see [`ContactPairs::update`]).
    pub fn update_geometry_moved(&mut self, moved: Option<MoveBound>) {
        self.segs.update(&self.topo, &self.pos);
        self.cells.update(&self.topo, &self.pos, &self.segs);
        self.update_clusters();
        self.update_contacts(moved);
    }

    /// Brings the contact candidates up to date (nothing without repulsion
    /// or attachment), with `moved` as in [`ContactPairs::update`].
    pub fn update_contacts(&mut self, moved: Option<MoveBound>) {
        if let Some(contact) = &self.contact
            && contact.finds_pairs()
        {
            self.contacts
                .update(&self.topo, &self.pos, contact.range, moved);
        }
    }

    /// Brings the geometry up to date after a topology patch (`changes`)
    /// that moved the `moved` nodes (new indices) besides the nodes of the
    /// edited rings: the segments the patch touched and those at `moved`
    /// nodes, and their cells, are measured again; the others keep the
    /// geometry of the last evaluation, as after a step without remeshing.
    /// Returns the segments measured again (all of them when the geometry
    /// was not that of the topology before the patch). The contact
    /// candidates are found again at the next evaluation.
    pub fn patch_geometry(&mut self, changes: &SegmentChanges, moved: &[u32]) -> Vec<u32> {
        // The contact list holds indices of the topology before the patch.
        self.contacts.invalidate();
        if self.segs.length.len() != changes.before
            || self.cells.area.len() != self.topo.cell_count()
        {
            self.update_geometry();
            return (0..self.topo.segments.len() as u32).collect();
        }
        let at_moved = node_flags(self.pos.len(), moved);
        let at = self.topo.segments_at(&at_moved).map(|(_, s)| s);
        let mut segments: Vec<u32> = changes.touched.iter().copied().chain(at).collect();
        // A segment with both ends moved comes twice.
        segments.dedup();
        let mut cells: Vec<u32> = segments
            .iter()
            .flat_map(|&s| self.topo.segment_cells[s as usize])
            .filter(|&c| c != NO_CELL)
            .collect();
        cells.sort_unstable();
        cells.dedup();
        self.segs.patch(changes, &self.topo, &self.pos, &segments);
        self.cells
            .update_cells(&cells, &self.topo, &self.pos, &self.segs);
        self.update_clusters();
        segments
    }

    /// Cluster centres and areas from the cell geometry.
    fn update_clusters(&mut self) {
        let n = self.cluster_count();
        self.cluster_centre.clear();
        self.cluster_centre.resize(n, DVec2::ZERO);
        self.cluster_area.clear();
        self.cluster_area.resize(n, 0.0);
        for (c, &k) in self.cluster_of.iter().enumerate() {
            let a = self.cells.area[c];
            self.cluster_centre[k as usize] += a * self.cells.centroid[c];
            self.cluster_area[k as usize] += a;
        }
        for (centre, m) in self.cluster_centre.iter_mut().zip(&self.cluster_area) {
            *centre /= *m;
        }
    }

    /// Evaluates the tension rules into `gamma` (every family, then the
    /// inner-boundary convention); geometry must be current. The step
    /// schedule runs the same pieces as one system each.
    pub fn update_tensions(&mut self) {
        self.reset_tensions();
        for family in TensionFamily::ALL {
            self.add_family_tensions(family);
        }
        self.apply_inner_tension();
    }

    /// Zeroes the tensions and sizes the per-cell polarity arrays, before the
    /// rule families add what their cells contribute.
    pub fn reset_tensions(&mut self) {
        self.gamma.clear();
        self.gamma.resize(self.topo.segments.len(), 0.0);
        let cells = self.topo.cell_count();
        self.phi.resize(cells, 0.0);
        self.polarity_dir.resize(cells, DVec2::X);
    }

    /// Whether some cell's rule belongs to `family`.
    pub fn uses_family(&self, family: TensionFamily) -> bool {
        self.rules.iter().any(|r| TensionFamily::of(r) == family)
    }

    /// Adds what the cells whose rules belong to `family` contribute to the
    /// tensions of their segments, and records their effective polarity. A
    /// segment shared by two cells gets the sum of both sides, unless the
    /// inner-boundary convention fixes it ([`Packed::apply_inner_tension`]).
    pub fn add_family_tensions(&mut self, family: TensionFamily) {
        let fixed_inner = self.inner != InnerTension::SumOfRules;
        let topo = &self.topo;
        for c in 0..topo.cell_count() {
            let rule = &self.rules[c];
            if TensionFamily::of(rule) != family {
                continue;
            }
            let centre = self.cells.centroid[c];
            let cluster = self.cluster_centre[self.cluster_of[c] as usize];
            let phi = tension::effective_polarity(rule, self.polarity[c], centre, cluster);
            let dir = DVec2::from_angle(phi);
            self.phi[c] = phi;
            self.polarity_dir[c] = dir;
            if let TensionRule::ArcGradient { front, rear } = *rule {
                let ring = topo.ring(c);
                let segments = &topo.ring_segments[topo.ring_range(c)];
                let lengths = &mut self.arc_lengths;
                lengths.clear();
                lengths.extend(segments.iter().map(|&s| self.segs.length[s as usize]));
                let pos = &self.pos;
                tension::arc_gradient_tensions(
                    front,
                    rear,
                    centre,
                    dir,
                    |k| pos[ring[k] as usize],
                    lengths,
                    &mut self.arc_tensions,
                );
                for (&s, &g) in segments.iter().zip(&self.arc_tensions) {
                    if !(fixed_inner && topo.is_shared(s as usize)) {
                        self.gamma[s as usize] += g;
                    }
                }
                continue;
            }
            for &s in &topo.ring_segments[topo.ring_range(c)] {
                let s = s as usize;
                if fixed_inner && topo.is_shared(s) {
                    continue;
                }
                let d = self.segs.centre[s] - centre;
                let cos_rel = d.dot(dir) / d.length();
                self.gamma[s] += tension::rule_tension(rule, cos_rel);
            }
        }
    }

    /// Gives every shared segment the tension the inner-boundary convention
    /// fixes ([`Packed::fixed_boundary_tension`]); nothing for `SumOfRules`.
    pub fn apply_inner_tension(&mut self) {
        let Some((gamma_b, sides)) = self.inner.fixed() else {
            return;
        };
        let shared = |[c0, c1]: [u32; 2]| c0 != NO_CELL && c1 != NO_CELL;
        if self.kind_tensions.is_empty() {
            let cells = &self.topo.segment_cells;
            for (g, _) in self
                .gamma
                .iter_mut()
                .zip(cells)
                .filter(|(_, c)| shared(**c))
            {
                *g = sides * gamma_b;
            }
            return;
        }
        for s in 0..self.gamma.len() {
            let [c0, c1] = self.topo.segment_cells[s];
            if shared([c0, c1]) {
                self.gamma[s] = self.fixed_boundary_tension(c0, c1).unwrap_or(0.0);
            }
        }
    }

    /// The tension the inner-boundary convention fixes for a boundary
    /// between cells `c0` and `c1` (`Total`: gamma_b, `PerSide`: 2 gamma_b,
    /// with gamma_b the cells' kind pair's where it has its own); None for
    /// `SumOfRules`.
    pub fn fixed_boundary_tension(&self, c0: u32, c1: u32) -> Option<f64> {
        let (gamma_b, sides) = self.inner.fixed()?;
        if self.kind_tensions.is_empty() {
            return Some(sides * gamma_b);
        }
        let kind_of = |c: u32| self.kind.get(c as usize).copied().unwrap_or(0);
        let pair = self.kind_tensions.get(kind_of(c0), kind_of(c1));
        Some(sides * pair.unwrap_or(gamma_b))
    }

    /// Friction blocks from the current geometry.
    pub fn update_friction_blocks(&mut self) {
        friction::all_blocks(&self.segs, &self.friction, &mut self.blocks);
    }
}

/// Connected components of cells that share at least one segment, numbered in
/// order of their lowest cell.
pub fn clusters(topo: &Topology) -> Vec<u32> {
    let n = topo.cell_count();
    let mut parent: Vec<usize> = (0..n).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for &[c0, c1] in &topo.segment_cells {
        if c0 != NO_CELL && c1 != NO_CELL {
            let (r0, r1) = (
                root(&mut parent, c0 as usize),
                root(&mut parent, c1 as usize),
            );
            parent[r0.max(r1)] = r0.min(r1);
        }
    }
    let mut label = vec![u32::MAX; n];
    let mut next = 0;
    (0..n)
        .map(|c| {
            let r = root(&mut parent, c);
            if label[r] == u32::MAX {
                label[r] = next;
                next += 1;
            }
            label[r]
        })
        .collect()
}
