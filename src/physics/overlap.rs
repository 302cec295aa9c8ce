//! Finding cells that overlap, from node positions and rings of node indices:
//! a segment of one cell crossing a segment of another at a point interior to
//! both, or a point of one cell's boundary (a node, or the midpoint of a
//! segment) strictly inside another cell. Adhering cells share nodes and
//! segments, which never count: segments with a common node are not tested
//! against each other, and a point on a cell's boundary is not inside it.
//!
//! A uniform grid keeps the search near O(n log n), in the binning style of
//! [`super::crossing`]: segments are binned into the grid squares they pass
//! through (squares of about the mean segment length), cells into the squares
//! their bounding boxes touch (squares of about the mean cell size), and only
//! what shares a square is tested.

use super::crossing::segments_cross;
use super::geometry::distance_to_segment;
use glam::DVec2;

/// One entry of a ring: node `k` of cell `cell`, and the segment from it to
/// the ring's next node.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RingEntry {
    /// Index of the cell (of its ring).
    pub cell: usize,
    /// Position in the cell's ring.
    pub k: usize,
}

/// How two different cells overlap.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Overlap {
    /// The segments leaving the two entries cross at a point interior to
    /// both; the second entry's cell has the larger index.
    Crossing([RingEntry; 2]),
    /// The node at `entry` lies strictly inside cell `inside`: one cell drawn
    /// inside another, or a ring entering another cell through a shared node.
    NodeInside {
        /// The node (of the cell `entry.cell`).
        entry: RingEntry,
        /// The cell that contains it.
        inside: usize,
    },
    /// The midpoint of the segment leaving `entry` lies strictly inside cell
    /// `inside` although no segments cross: as when cells overlap along
    /// collinear segments without sharing nodes, every node on the other's
    /// boundary or outside it.
    SegmentInside {
        /// The segment (of the cell `entry.cell`).
        entry: RingEntry,
        /// The cell whose inside it runs through.
        inside: usize,
    },
}

impl Overlap {
    /// The two cells that overlap (indices of their rings).
    pub fn cells(&self) -> [usize; 2] {
        match *self {
            Overlap::Crossing([a, b]) => [a.cell, b.cell],
            Overlap::NodeInside { entry, inside } | Overlap::SegmentInside { entry, inside } => {
                [entry.cell, inside]
            }
        }
    }
}

/// The first overlap between two different cells of `rings` (CCW or not,
/// each a simple polygon with no zero-length segment) of which at least one
/// has index `new_from` or more. With `new_from` 0 every pair is searched;
/// cells listed before `new_from` are taken as already checked among
/// themselves (existing cells, when new ones are added after them).
pub fn first_overlap(pos: &[DVec2], rings: &[Vec<usize>], new_from: usize) -> Option<Overlap> {
    if rings.len() < 2 {
        return None;
    }
    let searched = |a: usize, b: usize| a != b && a.max(b) >= new_from;
    // Points closer than this to a boundary are on it: rounding is no overlap.
    let scale = pos
        .iter()
        .map(|p| p.abs().max_element())
        .fold(1.0, f64::max);
    let tolerance = 1e-9 * scale;
    first_crossing(pos, rings, &searched, tolerance)
        .or_else(|| first_point_inside(pos, rings, &searched, tolerance))
}

/// Square bins of side `side`; a bin is named by one `u64` key.
struct Grid {
    side: f64,
}

impl Grid {
    /// The key of the bin holding `p`.
    fn key(&self, p: DVec2) -> u64 {
        let q = p / self.side;
        Self::key_of(q.x.floor() as i64, q.y.floor() as i64)
    }

    fn key_of(ix: i64, iy: i64) -> u64 {
        ((ix as u64) << 32) ^ (iy as u64 & 0xffff_ffff)
    }

    /// Calls `f` with the key of every bin that the box `lo`..`hi` touches.
    fn cover(&self, lo: DVec2, hi: DVec2, mut f: impl FnMut(u64)) {
        let (lo, hi) = (lo / self.side, hi / self.side);
        for ix in lo.x.floor() as i64..=hi.x.floor() as i64 {
            for iy in lo.y.floor() as i64..=hi.y.floor() as i64 {
                f(Self::key_of(ix, iy));
            }
        }
    }
}

/// The end nodes of the segment leaving `e`.
fn ends(rings: &[Vec<usize>], e: RingEntry) -> [usize; 2] {
    let ring = &rings[e.cell];
    [ring[e.k], ring[(e.k + 1) % ring.len()]]
}

/// The first two segments of different (searched) cells that cross.
fn first_crossing(
    pos: &[DVec2],
    rings: &[Vec<usize>],
    searched: &dyn Fn(usize, usize) -> bool,
    pad: f64,
) -> Option<Overlap> {
    let entries: Vec<RingEntry> = rings
        .iter()
        .enumerate()
        .flat_map(|(cell, ring)| (0..ring.len()).map(move |k| RingEntry { cell, k }))
        .collect();
    let length = |e: RingEntry| {
        let [a, b] = ends(rings, e);
        pos[a].distance(pos[b])
    };
    let mean = entries.iter().map(|&e| length(e)).sum::<f64>() / entries.len() as f64;
    let grid = Grid {
        side: mean.max(pad),
    };
    // A segment goes into the bins of its pieces of at most one bin side, so
    // that a long one touches a number of bins that grows with its length
    // (not with the area of its bounding box).
    let mut bins: Vec<(u64, u32)> = Vec::with_capacity(8 * entries.len());
    for (s, &e) in entries.iter().enumerate() {
        let [a, b] = ends(rings, e);
        let (p, q) = (pos[a], pos[b]);
        let pieces = (length(e) / grid.side).ceil().max(1.0) as usize;
        for j in 0..pieces {
            let u = p.lerp(q, j as f64 / pieces as f64);
            let v = p.lerp(q, (j + 1) as f64 / pieces as f64);
            grid.cover(u.min(v) - pad, u.max(v) + pad, |key| {
                bins.push((key, s as u32));
            });
        }
    }
    bins.sort_unstable();
    bins.dedup();
    for bin in bins.chunk_by(|x, y| x.0 == y.0) {
        for (i, &(_, s)) in bin.iter().enumerate() {
            for &(_, t) in &bin[i + 1..] {
                let (es, et) = (entries[s as usize], entries[t as usize]);
                if !searched(es.cell, et.cell) {
                    continue;
                }
                let ([a, b], [c, d]) = (ends(rings, es), ends(rings, et));
                if a == c || a == d || b == c || b == d {
                    continue;
                }
                if segments_cross(pos[a], pos[b], pos[c], pos[d]) {
                    let pair = if es.cell < et.cell {
                        [es, et]
                    } else {
                        [et, es]
                    };
                    return Some(Overlap::Crossing(pair));
                }
            }
        }
    }
    None
}

/// The first node or segment midpoint of a cell strictly inside another
/// (searched) cell.
fn first_point_inside(
    pos: &[DVec2],
    rings: &[Vec<usize>],
    searched: &dyn Fn(usize, usize) -> bool,
    tolerance: f64,
) -> Option<Overlap> {
    let boxes: Vec<(DVec2, DVec2)> = rings
        .iter()
        .map(|ring| {
            ring.iter().fold(
                (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
                |(lo, hi), &i| (lo.min(pos[i]), hi.max(pos[i])),
            )
        })
        .collect();
    let mean = boxes
        .iter()
        .map(|(lo, hi)| (*hi - *lo).max_element())
        .sum::<f64>()
        / boxes.len() as f64;
    let (lo, hi) = boxes.iter().fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(lo, hi), b| (lo.min(b.0), hi.max(b.1)),
    );
    // At most about 8 bins per cell over the whole extent, so that a few
    // large cells among many small ones do not cover a bin count that grows
    // with the square of the cell count.
    let coarsest = (hi - lo).max_element() / (8.0 * rings.len() as f64).sqrt();
    let grid = Grid {
        side: mean.max(coarsest).max(tolerance),
    };
    let mut bins: Vec<(u64, u32)> = Vec::new();
    for (c, &(lo, hi)) in boxes.iter().enumerate() {
        grid.cover(lo - tolerance, hi + tolerance, |key| {
            bins.push((key, c as u32));
        });
    }
    bins.sort_unstable();
    // The first searched cell other than `of` that strictly contains `p`, a
    // point of the boundary of `of` that is not on `shares`' boundaries.
    let containing = |p: DVec2, of: usize, shares: &dyn Fn(&[usize]) -> bool| {
        let key = grid.key(p);
        let start = bins.partition_point(|e| e.0 < key);
        bins[start..]
            .iter()
            .take_while(|e| e.0 == key)
            .map(|e| e.1 as usize)
            .find(|&other| {
                let (lo, hi) = boxes[other];
                searched(of, other)
                    && p.cmpge(lo).all()
                    && p.cmple(hi).all()
                    && !shares(&rings[other])
                    && strictly_inside(p, &rings[other], pos, tolerance)
            })
    };
    for (cell, ring) in rings.iter().enumerate() {
        for k in 0..ring.len() {
            let entry = RingEntry { cell, k };
            let [a, b] = ends(rings, entry);
            if let Some(inside) = containing(pos[a], cell, &|other| other.contains(&a)) {
                return Some(Overlap::NodeInside { entry, inside });
            }
            let has_segment = |other: &[usize]| has_segment(other, a, b);
            if let Some(inside) = containing(pos[a].midpoint(pos[b]), cell, &has_segment) {
                return Some(Overlap::SegmentInside { entry, inside });
            }
        }
    }
    None
}

/// Whether the ring has a segment between nodes `a` and `b` (either way).
fn has_segment(ring: &[usize], a: usize, b: usize) -> bool {
    let n = ring.len();
    ring.iter()
        .position(|&i| i == a)
        .is_some_and(|k| ring[(k + 1) % n] == b || ring[(k + n - 1) % n] == b)
}

/// Whether `p` is inside the polygon `ring` (even-odd rule) and farther than
/// `tolerance` from its boundary.
fn strictly_inside(p: DVec2, ring: &[usize], pos: &[DVec2], tolerance: f64) -> bool {
    let n = ring.len();
    let segment = |k: usize| (pos[ring[k]], pos[ring[(k + 1) % n]]);
    let mut inside = false;
    for (a, b) in (0..n).map(segment) {
        if (a.y > p.y) != (b.y > p.y) {
            let x = a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x);
            if p.x < x {
                inside = !inside;
            }
        }
    }
    inside
        && (0..n)
            .map(segment)
            .all(|(a, b)| distance_to_segment(p, a, b) > tolerance)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Positions of the unit square at `(x, y)`, CCW.
    fn square(x: f64, y: f64, side: f64) -> Vec<DVec2> {
        [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
            .iter()
            .map(|&(u, v)| DVec2::new(x + side * u, y + side * v))
            .collect()
    }

    /// Two squares with nodes 0-3 and 4-7.
    fn two(a: Vec<DVec2>, b: Vec<DVec2>) -> (Vec<DVec2>, Vec<Vec<usize>>) {
        let pos = a.into_iter().chain(b).collect();
        (pos, vec![vec![0, 1, 2, 3], vec![4, 5, 6, 7]])
    }

    #[test]
    fn crossing_squares_overlap_at_two_segments() {
        let (pos, rings) = two(square(0.0, 0.0, 1.0), square(0.5, 0.5, 1.0));
        let Some(Overlap::Crossing([s, t])) = first_overlap(&pos, &rings, 0) else {
            panic!("no crossing found");
        };
        assert_eq!((s.cell, t.cell), (0, 1));
        let ([a, b], [c, d]) = (ends(&rings, s), ends(&rings, t));
        assert!(segments_cross(pos[a], pos[b], pos[c], pos[d]));
    }

    #[test]
    fn a_square_inside_another_overlaps_at_a_node() {
        let (pos, rings) = two(square(0.0, 0.0, 3.0), square(1.0, 1.0, 1.0));
        assert_eq!(
            first_overlap(&pos, &rings, 0),
            Some(Overlap::NodeInside {
                entry: RingEntry { cell: 1, k: 0 },
                inside: 0
            })
        );
    }

    #[test]
    fn squares_running_along_each_other_overlap_at_a_segment() {
        // Offset by half a side along x: every node of one lies on the other's
        // boundary, and no two segments cross at interior points.
        let (pos, rings) = two(square(0.0, 0.0, 1.0), square(0.5, 0.0, 1.0));
        let found = first_overlap(&pos, &rings, 0).expect("an overlap");
        assert!(matches!(found, Overlap::SegmentInside { .. }), "{found:?}");
        let mut cells = found.cells();
        cells.sort_unstable();
        assert_eq!(cells, [0, 1]);
    }

    #[test]
    fn adhering_touching_and_separate_squares_do_not_overlap() {
        // Sharing the edge 1-2 (listed 1, 2 in one ring and 2, 1 in the other).
        let pos = [
            square(0.0, 0.0, 1.0),
            vec![DVec2::new(2.0, 0.0), DVec2::new(2.0, 1.0)],
        ]
        .concat();
        let rings = vec![vec![0, 1, 2, 3], vec![1, 4, 5, 2]];
        assert_eq!(first_overlap(&pos, &rings, 0), None);
        // Touching at corner 2 only.
        let pos = [square(0.0, 0.0, 1.0), square(1.0, 1.0, 1.0)[1..].to_vec()].concat();
        let rings = vec![vec![0, 1, 2, 3], vec![2, 4, 5, 6]];
        assert_eq!(first_overlap(&pos, &rings, 0), None);
        let (pos, rings) = two(square(0.0, 0.0, 1.0), square(3.0, 0.0, 1.0));
        assert_eq!(first_overlap(&pos, &rings, 0), None);
    }

    #[test]
    fn only_pairs_with_a_new_cell_are_searched() {
        // Cells 0 and 1 cross; cell 2 is apart from both.
        let pos = [
            square(0.0, 0.0, 1.0),
            square(0.5, 0.5, 1.0),
            square(5.0, 0.0, 1.0),
        ]
        .concat();
        let rings = vec![vec![0, 1, 2, 3], vec![4, 5, 6, 7], vec![8, 9, 10, 11]];
        assert!(first_overlap(&pos, &rings, 1).is_some());
        assert_eq!(first_overlap(&pos, &rings, 2), None);
    }

    #[test]
    fn a_long_segment_among_short_ones_is_found() {
        // A long thin triangle whose one long edge crosses a small square far
        // from its ends, among many small separate squares.
        let mut pos: Vec<DVec2> = Vec::new();
        let mut rings = Vec::new();
        for i in 0..200 {
            let start = pos.len();
            pos.extend(square(0.2 * i as f64, 2.0, 0.1));
            rings.push((start..start + 4).collect());
        }
        let start = pos.len();
        pos.extend([
            DVec2::new(-1.0, 2.05),
            DVec2::new(25.0, 2.05),
            DVec2::new(25.0, 2.07),
        ]);
        rings.push((start..start + 3).collect());
        let found = first_overlap(&pos, &rings, 0).expect("an overlap");
        assert_eq!(found.cells()[1], 200, "{found:?}");
    }
}
