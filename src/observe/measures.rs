//! Instantaneous observables computed from the packed state and node velocities.

use crate::physics::kinematics::{centroid_velocity, length_rates};
use crate::physics::mesh::NO_CELL;
use crate::physics::packed::Packed;
use glam::DVec2;

/// Velocity of every cell's area centroid.
pub fn cell_velocities(packed: &Packed, vel: &[DVec2]) -> Vec<DVec2> {
    (0..packed.topo.cell_count())
        .map(|c| centroid_velocity(&packed.topo, &packed.pos, vel, c))
        .collect()
}

/// Cell velocity predicted from the surface turnover, Eq. 11: with J = rho0
/// ldot / l on each segment, V = sum R_ij ldot_ij / L over the cell's ring.
pub fn turnover_velocities(packed: &Packed, vel: &[DVec2]) -> Vec<DVec2> {
    let mut rates = Vec::new();
    length_rates(&packed.topo, &packed.segs, vel, &mut rates);
    (0..packed.topo.cell_count())
        .map(|c| {
            let range = packed.topo.ring_range(c);
            let sum: DVec2 = packed.topo.ring_segments[range]
                .iter()
                .map(|&s| packed.segs.centre[s as usize] * rates[s as usize])
                .sum();
            sum / packed.cells.perimeter[c]
        })
        .collect()
}

/// Per-cluster motion: centre, velocity, angular velocity and the torque balance
/// terms of Sec. 3.7.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ClusterMotion {
    /// Area centroid of the cluster.
    pub centre: DVec2,
    /// Area-weighted mean of the cell velocities.
    pub velocity: DVec2,
    /// Instantaneous angular velocity: the area-weighted least-squares rigid
    /// rotation of the cells' centroid velocities about the centre (CCW
    /// positive; 0 for a single cell). It sees only the motion of the nodes,
    /// not the small jumps of the centroids when remeshing moves nodes, which
    /// add up to a few per cent of the rotation; the steady angular velocity
    /// of a run (`ClusterSummary::omega`) is the slope of the centroids'
    /// angles instead.
    pub omega_fit: f64,
    /// Torque of the outer surface flow, N_z = -eta sum_outer ((R - r_c) x (Rdot - rdot_c)) l.
    pub n_z: f64,
    /// Rotational friction of the inner boundaries, zeta = eta sum_inner |R - r_c|^2 l.
    pub zeta: f64,
    /// Number of cells.
    pub cells: usize,
}

/// Motion of every cluster, given the cell velocities.
pub fn cluster_motion(packed: &Packed, vel: &[DVec2], cell_vel: &[DVec2]) -> Vec<ClusterMotion> {
    let n = packed.cluster_count();
    let mut out = vec![ClusterMotion::default(); n];
    let mut mass = vec![0.0; n];
    for (c, &k) in packed.cluster_of.iter().enumerate() {
        let a = packed.cells.area[c];
        out[k as usize].velocity += a * cell_vel[c];
        out[k as usize].cells += 1;
        mass[k as usize] += a;
    }
    for (k, m) in out.iter_mut().enumerate() {
        m.centre = packed.cluster_centre[k];
        m.velocity /= mass[k];
    }
    let mut moment = vec![(0.0, 0.0); n];
    for (c, &k) in packed.cluster_of.iter().enumerate() {
        let m = &out[k as usize];
        let r = packed.cells.centroid[c] - m.centre;
        let a = packed.cells.area[c];
        moment[k as usize].0 += a * r.perp_dot(cell_vel[c] - m.velocity);
        moment[k as usize].1 += a * r.length_squared();
    }
    for (s, &[a, b]) in packed.topo.segments.iter().enumerate() {
        let [c0, c1] = packed.topo.segment_cells[s];
        let k = packed.cluster_of[c0 as usize] as usize;
        let m = &mut out[k];
        let f = &packed.friction[s];
        let eta = 0.5 * (f.eta_par + f.eta_perp);
        let r = packed.segs.centre[s] - m.centre;
        let l = packed.segs.length[s];
        if c1 == NO_CELL {
            let rdot = 0.5 * (vel[a as usize] + vel[b as usize]) - m.velocity;
            m.n_z -= eta * r.perp_dot(rdot) * l;
        } else {
            m.zeta += eta * r.length_squared() * l;
        }
    }
    for (m, (num, den)) in out.iter_mut().zip(moment) {
        m.omega_fit = if m.cells > 1 && den > 0.0 {
            num / den
        } else {
            0.0
        };
    }
    out
}

/// The length of the inner boundaries between cells of different kinds over
/// the length of all inner boundaries (0 without inner boundaries): about a
/// half for two kinds mixed at random, lower as the kinds sort out
/// (differential adhesion).
pub fn heterotypic_share(packed: &Packed) -> f64 {
    let kind_of = |c: u32| packed.kind.get(c as usize).copied().unwrap_or(0);
    let (mut hetero, mut inner) = (0.0, 0.0);
    for (&[c0, c1], &l) in packed.topo.segment_cells.iter().zip(&packed.segs.length) {
        if c0 != NO_CELL && c1 != NO_CELL {
            inner += l;
            if kind_of(c0) != kind_of(c1) {
                hetero += l;
            }
        }
    }
    if inner > 0.0 { hetero / inner } else { 0.0 }
}
