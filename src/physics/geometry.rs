//! Lengths, areas, perimeters and centroids of the cell polygons, and the
//! distance of a point to a segment.

use super::mesh::Topology;
use super::topology_patch::SegmentChanges;
use glam::{DMat2, DVec2};

/// Per-segment length and unit tangent (from the segment's first node to its second).
#[derive(Clone, Debug, Default)]
pub struct SegmentGeometry {
    /// Length of each segment.
    pub length: Vec<f64>,
    /// Unit tangent of each segment.
    pub tangent: Vec<DVec2>,
    /// Centre of each segment.
    pub centre: Vec<DVec2>,
}

impl SegmentGeometry {
    /// Recomputes the geometry of every segment from node positions.
    pub fn update(&mut self, topo: &Topology, pos: &[DVec2]) {
        let n = topo.segments.len();
        self.length.resize(n, 0.0);
        self.tangent.resize(n, DVec2::ZERO);
        self.centre.resize(n, DVec2::ZERO);
        for (s, &ends) in topo.segments.iter().enumerate() {
            self.measure(s, ends, pos);
        }
    }

    /// Carries the geometry through a topology patch (`changes`) and
    /// recomputes that of `segments`; the others keep theirs.
    pub fn patch(
        &mut self,
        changes: &SegmentChanges,
        topo: &Topology,
        pos: &[DVec2],
        segments: &[u32],
    ) {
        changes.carry(&mut self.length, 0.0);
        changes.carry(&mut self.tangent, DVec2::ZERO);
        changes.carry(&mut self.centre, DVec2::ZERO);
        for &s in segments {
            self.measure(s as usize, topo.segments[s as usize], pos);
        }
    }

    #[inline(always)]
    fn measure(&mut self, s: usize, [a, b]: [u32; 2], pos: &[DVec2]) {
        let (pa, pb) = (pos[a as usize], pos[b as usize]);
        let d = pb - pa;
        let l = d.length();
        self.length[s] = l;
        self.tangent[s] = d * l.recip();
        self.centre[s] = 0.5 * (pa + pb);
    }
}

/// Area, perimeter and area centroid of each cell.
#[derive(Clone, Debug, Default)]
pub struct CellGeometry {
    /// Signed area (positive for a CCW ring).
    pub area: Vec<f64>,
    /// Perimeter.
    pub perimeter: Vec<f64>,
    /// Area centroid, the cell centre of the tension rules.
    pub centroid: Vec<DVec2>,
}

impl CellGeometry {
    /// Recomputes the geometry of every cell; segment lengths must be current.
    pub fn update(&mut self, topo: &Topology, pos: &[DVec2], segs: &SegmentGeometry) {
        self.update_then(topo, pos, segs, |_, _| {});
    }

    /// [`CellGeometry::update`], calling `then(c, area)` after each cell,
    /// while its ring's positions are still in cache.
    pub fn update_then(
        &mut self,
        topo: &Topology,
        pos: &[DVec2],
        segs: &SegmentGeometry,
        mut then: impl FnMut(usize, f64),
    ) {
        let n = topo.cell_count();
        self.area.resize(n, 0.0);
        self.perimeter.resize(n, 0.0);
        self.centroid.resize(n, DVec2::ZERO);
        for c in 0..n {
            let area = self.measure(c, topo, pos, segs);
            then(c, area);
        }
    }

    /// Recomputes the geometry of `cells` (after a topology patch that kept
    /// the number of cells); segment lengths must be current.
    pub fn update_cells(
        &mut self,
        cells: &[u32],
        topo: &Topology,
        pos: &[DVec2],
        segs: &SegmentGeometry,
    ) {
        for &c in cells {
            self.measure(c as usize, topo, pos, segs);
        }
    }

    /// Measures cell `c`; returns its area.
    #[inline(always)]
    fn measure(&mut self, c: usize, topo: &Topology, pos: &[DVec2], segs: &SegmentGeometry) -> f64 {
        let range = topo.ring_range(c);
        let ring = &topo.ring_nodes[range.clone()];
        let (area, centroid) = polygon_area_centroid(ring.iter().map(|&i| pos[i as usize]));
        self.area[c] = area;
        self.centroid[c] = centroid;
        self.perimeter[c] = topo.ring_segments[range]
            .iter()
            .map(|&s| segs.length[s as usize])
            .sum();
        area
    }
}

/// Calls `f(k, dA/dr_k)` for each node k of a closed ring: the gradient of
/// the ring's signed area, half the perpendicular of next - previous. The area
/// force, the implicit area coupling and tests share it.
#[inline]
pub fn area_gradients(ring: &[u32], pos: &[DVec2], mut f: impl FnMut(usize, DVec2)) {
    let Some(&last) = ring.last() else { return };
    // Roll the neighbours along the ring instead of indexing modulo its length.
    let (mut prev, mut cur) = (pos[last as usize], pos[ring[0] as usize]);
    for k in 0..ring.len() {
        let next = pos[ring[if k + 1 == ring.len() { 0 } else { k + 1 }] as usize];
        f(k, 0.5 * DVec2::new(next.y - prev.y, prev.x - next.x));
        (prev, cur) = (cur, next);
    }
}

/// Signed area and area centroid of a closed polygon (shoelace formula).
///
/// The centroid is taken about the first vertex, which keeps it accurate for
/// polygons far from the origin.
pub fn polygon_area_centroid(mut points: impl Iterator<Item = DVec2>) -> (f64, DVec2) {
    let Some(origin) = points.next() else {
        return (0.0, DVec2::ZERO);
    };
    let mut twice_area = 0.0;
    let mut moment = DVec2::ZERO;
    // Relative to the first vertex, the edges from and back to it have zero
    // cross product, so one pass over the other vertices is the whole sum.
    let mut prev = DVec2::ZERO;
    for p in points {
        let q = p - origin;
        let cross = prev.perp_dot(q);
        twice_area += cross;
        moment += (prev + q) * cross;
        prev = q;
    }
    let area = 0.5 * twice_area;
    let centroid = if twice_area.abs() > 0.0 {
        origin + moment / (3.0 * twice_area)
    } else {
        origin
    };
    (area, centroid)
}

/// Signed area of the ring of node indices `ring` (positive when CCW).
pub fn signed_area(ring: &[u32], pos: &[DVec2]) -> f64 {
    let origin = pos[ring[0] as usize];
    let mut twice = 0.0;
    for pair in ring[1..].windows(2) {
        let (a, b) = (
            pos[pair[0] as usize] - origin,
            pos[pair[1] as usize] - origin,
        );
        twice += a.perp_dot(b);
    }
    0.5 * twice
}

/// Distance from `p` to the segment `a`-`b`.
pub fn distance_to_segment(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    p.distance(closest_on_segment(p, a, b).0)
}

/// The point of segment ab closest to `p`, and its parameter u in [0, 1]
/// (a + u (b - a)).
pub fn closest_on_segment(p: DVec2, a: DVec2, b: DVec2) -> (DVec2, f64) {
    let d = b - a;
    let l2 = d.length_squared();
    let u = if l2 > 0.0 {
        ((p - a).dot(d) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + u * d, u)
}

/// The projector I - t t^T onto the normal of the unit vector `t`.
pub fn normal_projector(t: DVec2) -> DMat2 {
    DMat2::IDENTITY - DMat2::from_cols(t * t.x, t * t.y)
}
