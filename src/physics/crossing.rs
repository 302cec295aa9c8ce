//! Finding segments that cross (of two cells, or of one cell folding over
//! itself) with a uniform grid: each segment is binned into the grid cells its
//! bounding box touches, and only segments sharing a bin are tested.

use super::mesh::Topology;
use glam::DVec2;

/// Reusable buffers of the crossing search (no allocation once warmed up).
#[derive(Clone, Debug, Default)]
pub struct CrossingFinder {
    bins: Vec<(u64, u32)>,
}

/// Whether segments pq and rs cross at a point interior to both (touching, or
/// running along each other, is not crossing).
pub fn segments_cross(p: DVec2, q: DVec2, r: DVec2, s: DVec2) -> bool {
    let o = |a: DVec2, b: DVec2, c: DVec2| (b - a).perp_dot(c - a);
    let (d1, d2) = (o(p, q, r), o(p, q, s));
    let (d3, d4) = (o(r, s, p), o(r, s, q));
    d1 * d2 < 0.0 && d3 * d4 < 0.0
}

/// Whether two non-adjacent edges of the closed polygon `points` cross.
pub fn self_crossing(points: &[DVec2]) -> bool {
    let n = points.len();
    for i in 0..n {
        for j in i + 2..n {
            if i == 0 && j == n - 1 {
                continue;
            }
            let (a, b) = (points[i], points[(i + 1) % n]);
            let (c, d) = (points[j], points[(j + 1) % n]);
            if segments_cross(a, b, c, d) {
                return true;
            }
        }
    }
    false
}

impl CrossingFinder {
    /// Reserves the buffers for `topo` (call when the topology changes, so the
    /// searches themselves do not allocate).
    pub fn reserve_for(&mut self, topo: &Topology) {
        self.bins.reserve(4 * topo.segments.len());
    }

    /// The first pair of segments (indices into `topo.segments`) that cross, if
    /// any; segments sharing a node are never a crossing. `bin` should be about
    /// the longest segment length.
    pub fn first_crossing(
        &mut self,
        topo: &Topology,
        pos: &[DVec2],
        bin: f64,
    ) -> Option<(u32, u32)> {
        self.bins.clear();
        // A segment no longer than `bin` touches at most 2 x 2 bins.
        self.reserve_for(topo);
        let key = |ix: i64, iy: i64| ((ix as u64) << 32) ^ (iy as u64 & 0xffff_ffff);
        for (s, &[a, b]) in topo.segments.iter().enumerate() {
            let (p, q) = (pos[a as usize], pos[b as usize]);
            let (lo, hi) = (p.min(q) / bin, p.max(q) / bin);
            for ix in lo.x.floor() as i64..=hi.x.floor() as i64 {
                for iy in lo.y.floor() as i64..=hi.y.floor() as i64 {
                    self.bins.push((key(ix, iy), s as u32));
                }
            }
        }
        self.bins.sort_unstable();
        let mut start = 0;
        while start < self.bins.len() {
            let k = self.bins[start].0;
            let end = start + self.bins[start..].iter().take_while(|e| e.0 == k).count();
            for i in start..end {
                for j in i + 1..end {
                    let (s, t) = (self.bins[i].1, self.bins[j].1);
                    let ([a, b], [c, d]) = (topo.segments[s as usize], topo.segments[t as usize]);
                    if a == c || a == d || b == c || b == d {
                        continue;
                    }
                    if segments_cross(
                        pos[a as usize],
                        pos[b as usize],
                        pos[c as usize],
                        pos[d as usize],
                    ) {
                        return Some((s, t));
                    }
                }
            }
            start = end;
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_a_crossing_between_two_cells_and_none_when_apart() {
        let square = |x: f64, y: f64| {
            vec![
                DVec2::new(x, y),
                DVec2::new(x + 1.0, y),
                DVec2::new(x + 1.0, y + 1.0),
                DVec2::new(x, y + 1.0),
            ]
        };
        let rings = vec![vec![0, 1, 2, 3], vec![4, 5, 6, 7]];
        let mut finder = CrossingFinder::default();
        for (offset, crossing) in [(2.0, false), (0.5, true)] {
            let pos: Vec<DVec2> = square(0.0, 0.0)
                .into_iter()
                .chain(square(offset, 0.3))
                .collect();
            let topo = Topology::from_rings(8, &rings).unwrap();
            assert_eq!(
                finder.first_crossing(&topo, &pos, 1.0).is_some(),
                crossing,
                "offset {offset}"
            );
        }
    }
}
