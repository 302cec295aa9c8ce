//! Rates of change of cell-level quantities from node velocities.

use super::geometry::SegmentGeometry;
use super::mesh::Topology;
use glam::DVec2;

/// Exact time derivative of the area centroid of cell `c` (the cell velocity),
/// from node positions and velocities.
pub fn centroid_velocity(topo: &Topology, pos: &[DVec2], vel: &[DVec2], c: usize) -> DVec2 {
    let ring = topo.ring(c);
    let n = ring.len();
    let origin = pos[ring[0] as usize];
    let (mut twice_area, mut d_twice_area) = (0.0, 0.0);
    let (mut moment, mut d_moment) = (DVec2::ZERO, DVec2::ZERO);
    for k in 0..n {
        let (i, j) = (ring[k] as usize, ring[(k + 1) % n] as usize);
        let (p, q) = (pos[i] - origin, pos[j] - origin);
        let (vp, vq) = (vel[i], vel[j]);
        let cross = p.perp_dot(q);
        let d_cross = vp.perp_dot(q) + p.perp_dot(vq);
        twice_area += cross;
        d_twice_area += d_cross;
        moment += (p + q) * cross;
        d_moment += (vp + vq) * cross + (p + q) * d_cross;
    }
    // The origin is a fixed numeric shift (its value at this instant), so the
    // relative coordinates change at the node velocities.
    let rel = moment / (3.0 * twice_area);
    (d_moment / 3.0 - rel * d_twice_area) / twice_area
}

/// Rate of change of each segment's length, t . (v_b - v_a).
pub fn length_rates(topo: &Topology, segs: &SegmentGeometry, vel: &[DVec2], out: &mut Vec<f64>) {
    out.clear();
    out.extend(
        topo.segments
            .iter()
            .enumerate()
            .map(|(s, &[a, b])| segs.tangent[s].dot(vel[b as usize] - vel[a as usize])),
    );
}
