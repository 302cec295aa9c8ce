//! The packed state of one step: positions, topology, per-cell parameters and the
//! workspaces the kernels fill. The ECS systems fill and read it; tests and
//! benchmarks drive it directly.

use super::friction::{self, FrictionBlocks, SegmentFriction};
use super::geometry::{CellGeometry, SegmentGeometry};
use super::mesh::{NO_CELL, Topology, node_flags};
use super::params::{CellParams, InnerTension, TensionRule, Walls};
use super::potential;
use super::tension::{self, TensionInputs};
use super::topology_patch::SegmentChanges;
use glam::DVec2;

/// Energy of each potential term, for observables and energy-descent checks.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Energy {
    /// K/2 (A - A0)^2 summed over cells.
    pub area: f64,
    /// Kp/2 (L - L0)^2 summed over cells.
    pub perimeter: f64,
    /// sum gamma l with the current tensions.
    pub tension: f64,
    /// Bending energy.
    pub bending: f64,
    /// Wall potential.
    pub walls: f64,
}

impl Energy {
    /// Total potential U.
    pub fn total(&self) -> f64 {
        self.area + self.perimeter + self.tension + self.bending + self.walls
    }
}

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
    pub inner: Option<InnerTension>,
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
    /// Total force on each node.
    pub forces: Vec<DVec2>,
    /// Energy of each term from the last force evaluation.
    pub energy: Energy,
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
    ) -> Result<Self, String> {
        let topo = Topology::from_rings(pos.len(), rings)?;
        let mut packed = Self {
            topo,
            pos,
            params,
            rules,
            polarity,
            inner: Some(inner),
            ..Default::default()
        };
        packed.topology_changed();
        Ok(packed)
    }

    /// Recomputes what depends only on topology and parameters: clusters and
    /// segment friction coefficients.
    pub fn topology_changed(&mut self) {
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

    /// Updates segment and cell geometry and cluster centres from positions.
    pub fn update_geometry(&mut self) {
        self.segs.update(&self.topo, &self.pos);
        self.cells.update(&self.topo, &self.pos, &self.segs);
        self.update_clusters();
    }

    /// [`Packed::update_geometry`] and the area forces (added into the
    /// cleared force accumulator) in one pass over the rings: each cell's
    /// area force is added right after its area is computed.
    pub fn update_geometry_and_area_forces(&mut self) {
        self.segs.update(&self.topo, &self.pos);
        let (topo, pos, params, forces) = (&self.topo, &self.pos, &self.params, &mut self.forces);
        let mut energy = 0.0;
        self.cells.update_then(topo, pos, &self.segs, |c, area| {
            energy += potential::cell_area(topo.ring(c), pos, area, &params[c], forces);
        });
        self.energy.area = energy;
        self.update_clusters();
    }

    /// Brings the geometry up to date after a topology patch (`changes`)
    /// that moved the `moved` nodes (new indices) besides the nodes of the
    /// edited rings: the segments the patch touched and those at `moved`
    /// nodes, and their cells, are measured again; the others keep the
    /// geometry of the last evaluation, as after a step without remeshing.
    /// Returns the segments measured again (all of them when the geometry
    /// was not that of the topology before the patch).
    pub fn patch_geometry(&mut self, changes: &SegmentChanges, moved: &[u32]) -> Vec<u32> {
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

    /// Evaluates the tension rules into `gamma`; geometry must be current.
    pub fn update_tensions(&mut self) {
        self.phi.clear();
        self.polarity_dir.clear();
        for c in 0..self.topo.cell_count() {
            let centre = self.cells.centroid[c];
            let cluster = self.cluster_centre[self.cluster_of[c] as usize];
            let phi =
                tension::effective_polarity(&self.rules[c], self.polarity[c], centre, cluster);
            self.phi.push(phi);
            self.polarity_dir.push(DVec2::from_angle(phi));
        }
        let inputs = TensionInputs {
            rules: &self.rules,
            polarity_dir: &self.polarity_dir,
            inner: self.inner.unwrap_or(InnerTension::SumOfRules),
        };
        tension::segment_tensions(
            &self.topo,
            &self.segs,
            &self.cells,
            &inputs,
            &mut self.gamma,
        );
    }

    /// Clears the force accumulator.
    pub fn clear_forces(&mut self) {
        self.forces.clear();
        self.forces.resize(self.pos.len(), DVec2::ZERO);
    }

    /// Adds the area forces.
    pub fn add_area_forces(&mut self) {
        self.energy.area = potential::area(
            &self.topo,
            &self.pos,
            &self.cells,
            &self.params,
            &mut self.forces,
        );
    }

    /// Adds the perimeter forces.
    pub fn add_perimeter_forces(&mut self) {
        self.energy.perimeter = potential::perimeter(
            &self.topo,
            &self.cells,
            &self.segs,
            &self.params,
            &mut self.forces,
        );
    }

    /// Adds the tension forces with the current (frozen) tensions.
    pub fn add_tension_forces(&mut self) {
        self.energy.tension =
            potential::tension(&self.topo, &self.segs, &self.gamma, &mut self.forces);
    }

    /// Adds the bending forces.
    pub fn add_bending_forces(&mut self) {
        self.energy.bending =
            potential::bending(&self.topo, &self.pos, &self.params, &mut self.forces);
    }

    /// Adds the wall forces.
    pub fn add_wall_forces(&mut self, walls: &Walls) {
        self.energy.walls = potential::walls(&self.pos, walls, &mut self.forces);
    }

    /// Geometry, tensions and every force term in one call (tests, benchmarks,
    /// the GUI's inspector); the step schedule runs the same pieces as systems.
    pub fn evaluate(&mut self, walls: Option<&Walls>) {
        self.update_geometry();
        self.update_tensions();
        self.clear_forces();
        self.energy = Energy::default();
        self.add_area_forces();
        self.add_perimeter_forces();
        self.add_tension_forces();
        self.add_bending_forces();
        if let Some(w) = walls {
            self.add_wall_forces(w);
        }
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
