//! Which parts of the free surfaces are in contact: the (node, segment)
//! pairs of free surfaces closer than the contact range.
//!
//! **What counts as a contact.** A free segment is one with a cell on one
//! side only; a free node is an end of a free segment. A pair (free node n,
//! free segment s = ab) is a contact candidate unless n lies within
//! [`EXCLUDED_HOPS`] segments of a or b along the network (through any
//! segments, shared or free). That excludes a node and the segments of its
//! own surface next to it (which are always close: they are joined to it),
//! and the segments of a neighbouring cell's free surface that meet it at a
//! junction. Everything else (the far side of the same cell folding back,
//! another cell's surface, a surface of the same cluster across a gap) is a
//! candidate, whichever cells the node and segment belong to.
//!
//! **Broad phase.** Candidates closer than range + skin are kept in a list
//! (a Verlet list) built with a uniform grid over the free segments; the
//! list stays valid until a node has moved skin / 2 from where it was at the
//! build (two surfaces then approach by at most skin), or until the
//! topology changes. Between builds each evaluation measures only the
//! listed pairs; a build costs one sort of the binned free segments and
//! nodes. No allocation once the buffers have grown.

use super::mesh::{NO_CELL, NodeLists, Topology};
use glam::DVec2;

/// Pairs whose node lies within this many segments of the segment's nearer
/// end are not contacts (see the module documentation).
pub const EXCLUDED_HOPS: usize = 2;

/// The skin of the Verlet list as a multiple of the contact range.
const SKIN_PER_RANGE: f64 = 1.0;

/// A (node, segment) pair of free surfaces within the list's reach.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct ContactPair {
    /// The free node (packed index).
    pub node: u32,
    /// The free segment (index into `Topology::segments`).
    pub segment: u32,
}

/// The contact candidates of the current topology and where the nodes were
/// when they were found.
#[derive(Clone, Debug, Default)]
pub struct ContactPairs {
    /// Candidates closer than `reach` at the last build, sorted.
    pairs: Vec<ContactPair>,
    /// range + skin at the last build.
    reach: f64,
    /// The skin at the last build.
    skin: f64,
    /// Whether `pairs` belongs to the current topology.
    valid: bool,
    /// Positions of every node at the last build.
    built_at: Vec<DVec2>,
    /// Free nodes of the topology the list was built for.
    free_nodes: Vec<u32>,
    /// Free segments of that topology.
    free_segments: Vec<u32>,
    /// Neighbours of every node (through any segment).
    neighbours: NodeLists<u32>,
    /// Scratch: (bin key, item) of the build, nodes tagged by the top bit.
    bins: Vec<(u64, u32)>,
    /// Number of builds so far (for tests and benchmarks).
    builds: u64,
}

/// Marks node items in the bins (segments are untagged).
const NODE_TAG: u32 = 1 << 31;

impl ContactPairs {
    /// Forgets the list: the topology changed (indices moved).
    pub fn invalidate(&mut self) {
        self.valid = false;
    }

    /// The candidates (node, segment) closer than range + skin at the last
    /// build; a contact is a candidate closer than the range now.
    pub fn pairs(&self) -> &[ContactPair] {
        &self.pairs
    }

    /// Number of list builds so far.
    pub fn builds(&self) -> u64 {
        self.builds
    }

    /// Brings the list up to date for positions `pos` of `topo` and contact
    /// `range` (> 0): rebuilds it if the topology changed, the range did, or
    /// a node moved more than skin / 2 since the last build.
    pub fn update(&mut self, topo: &Topology, pos: &[DVec2], range: f64) {
        let skin = SKIN_PER_RANGE * range;
        let reach = range + skin;
        if self.valid && self.reach == reach && self.built_at.len() == pos.len() {
            let limit = 0.25 * self.skin * self.skin;
            let moved_far = self
                .free_nodes
                .iter()
                .any(|&n| pos[n as usize].distance_squared(self.built_at[n as usize]) > limit);
            if !moved_far {
                return;
            }
        } else {
            self.index_topology(topo);
        }
        self.reach = reach;
        self.skin = skin;
        self.build(topo, pos);
        self.valid = true;
    }

    /// The free nodes and segments and the node neighbours of `topo`.
    fn index_topology(&mut self, topo: &Topology) {
        self.free_segments.clear();
        self.free_nodes.clear();
        let mut is_free = vec![false; topo.node_count];
        for (s, cells) in topo.segment_cells.iter().enumerate() {
            if cells[0] == NO_CELL || cells[1] == NO_CELL {
                self.free_segments.push(s as u32);
                for n in topo.segments[s] {
                    is_free[n as usize] = true;
                }
            }
        }
        self.free_nodes
            .extend((0..topo.node_count as u32).filter(|&n| is_free[n as usize]));
        let mut links = Vec::with_capacity(2 * topo.segments.len());
        for &[a, b] in &topo.segments {
            links.push((a, b));
            links.push((b, a));
        }
        self.neighbours = NodeLists::new(topo.node_count, &links);
    }

    /// Whether `node` lies within [`EXCLUDED_HOPS`] segments of an end of
    /// `segment`: such a pair is never a contact.
    pub fn excluded(&self, topo: &Topology, node: u32, segment: u32) -> bool {
        let [a, b] = topo.segments[segment as usize];
        within_hops(&self.neighbours, node, [a, b], EXCLUDED_HOPS)
    }

    fn build(&mut self, topo: &Topology, pos: &[DVec2]) {
        self.builds += 1;
        self.built_at.clear();
        self.built_at.extend_from_slice(pos);
        self.pairs.clear();
        self.bins.clear();
        let longest = self
            .free_segments
            .iter()
            .map(|&s| {
                let [a, b] = topo.segments[s as usize];
                pos[a as usize].distance(pos[b as usize])
            })
            .fold(0.0, f64::max);
        // A bin at least as wide as reach + the longest segment: a segment's
        // box grown by reach touches at most 3 x 3 bins, a node one.
        let bin = (self.reach + longest).max(1e-12);
        let key = |ix: i64, iy: i64| ((ix as u64) << 32) ^ (iy as u64 & 0xffff_ffff);
        let cell_of = |p: DVec2| ((p.x / bin).floor() as i64, (p.y / bin).floor() as i64);
        for &s in &self.free_segments {
            let [a, b] = topo.segments[s as usize];
            let (p, q) = (pos[a as usize], pos[b as usize]);
            let lo = cell_of(p.min(q) - DVec2::splat(self.reach));
            let hi = cell_of(p.max(q) + DVec2::splat(self.reach));
            for ix in lo.0..=hi.0 {
                for iy in lo.1..=hi.1 {
                    self.bins.push((key(ix, iy), s));
                }
            }
        }
        for &n in &self.free_nodes {
            let (ix, iy) = cell_of(pos[n as usize]);
            self.bins.push((key(ix, iy), n | NODE_TAG));
        }
        self.bins.sort_unstable();
        let reach_squared = self.reach * self.reach;
        let mut start = 0;
        while start < self.bins.len() {
            let k = self.bins[start].0;
            let end = start + self.bins[start..].iter().take_while(|e| e.0 == k).count();
            // Untagged segments sort before tagged nodes within a bin.
            let split = start + self.bins[start..end].partition_point(|e| e.1 & NODE_TAG == 0);
            for i in split..end {
                let node = self.bins[i].1 & !NODE_TAG;
                let p = pos[node as usize];
                for j in start..split {
                    let segment = self.bins[j].1;
                    let [a, b] = topo.segments[segment as usize];
                    if node == a || node == b {
                        continue;
                    }
                    let (pa, pb) = (pos[a as usize], pos[b as usize]);
                    if distance_squared_to_segment(p, pa, pb) < reach_squared
                        && !self.excluded(topo, node, segment)
                    {
                        self.pairs.push(ContactPair { node, segment });
                    }
                }
            }
            start = end;
        }
        // A node is in one bin, so each pair was found once; sorted for a
        // fixed order of the force sums.
        self.pairs.sort_unstable();
    }
}

/// Whether `node` is within `hops` segments of one of `ends`.
fn within_hops(neighbours: &NodeLists<u32>, node: u32, ends: [u32; 2], hops: usize) -> bool {
    // Breadth-first over at most `hops` rings of neighbours, without
    // allocating: hops is small and junctions have few neighbours.
    fn reach(neighbours: &NodeLists<u32>, from: u32, target: u32, hops: usize) -> bool {
        if from == target {
            return true;
        }
        hops > 0
            && neighbours
                .at(from)
                .iter()
                .any(|&next| reach(neighbours, next, target, hops - 1))
    }
    ends.iter().any(|&e| reach(neighbours, node, e, hops))
}

/// Squared distance from `p` to the segment ab.
pub fn distance_squared_to_segment(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    p.distance_squared(closest_on_segment(p, a, b).0)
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A regular n-gon of radius r about `centre`, as positions and a CCW ring.
    fn polygon(n: usize, r: f64, centre: DVec2, first: u32) -> (Vec<DVec2>, Vec<u32>) {
        let pos = (0..n)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / n as f64;
                centre + r * DVec2::new(a.cos(), a.sin())
            })
            .collect();
        (pos, (first..first + n as u32).collect())
    }

    /// Every (free node, free segment) pair closer than `reach` and not
    /// excluded, by brute force.
    fn brute_force(
        pairs: &ContactPairs,
        topo: &Topology,
        pos: &[DVec2],
        reach: f64,
    ) -> Vec<ContactPair> {
        let mut out = Vec::new();
        for &node in &pairs.free_nodes {
            for &segment in &pairs.free_segments {
                let [a, b] = topo.segments[segment as usize];
                if node == a || node == b {
                    continue;
                }
                let d2 = distance_squared_to_segment(
                    pos[node as usize],
                    pos[a as usize],
                    pos[b as usize],
                );
                if d2 < reach * reach && !pairs.excluded(topo, node, segment) {
                    out.push(ContactPair { node, segment });
                }
            }
        }
        out.sort_unstable();
        out
    }

    #[test]
    fn two_round_cells_apart_have_no_contacts_and_close_ones_have_facing_pairs() {
        let (mut pos, ring0) = polygon(32, 1.0, DVec2::ZERO, 0);
        let (pos1, ring1) = polygon(32, 1.0, DVec2::new(2.03, 0.0), 32);
        pos.extend(pos1);
        let topo = Topology::from_rings(pos.len(), &[ring0, ring1]).unwrap();
        let mut pairs = ContactPairs::default();
        pairs.update(&topo, &pos, 0.05);
        // 0.03 apart at the facing nodes, within reach 0.1: only facing parts.
        assert!(!pairs.pairs().is_empty());
        for p in pairs.pairs() {
            let [a, _] = topo.segments[p.segment as usize];
            let node_cell = (p.node >= 32) as u32;
            let segment_cell = (a >= 32) as u32;
            assert_ne!(
                node_cell, segment_cell,
                "a round cell has no contact with itself"
            );
            assert!(pos[p.node as usize].x > 0.9 && pos[p.node as usize].x < 1.15);
        }
        assert_eq!(
            pairs.pairs(),
            brute_force(&pairs, &topo, &pos, 0.1).as_slice()
        );
        // Moved apart by 0.5: nothing within reach after the rebuild.
        for p in &mut pos[32..] {
            p.x += 0.5;
        }
        pairs.update(&topo, &pos, 0.05);
        assert!(pairs.pairs().is_empty());
    }

    #[test]
    fn the_list_is_rebuilt_only_when_a_node_moved_half_the_skin() {
        let (mut pos, ring0) = polygon(32, 1.0, DVec2::ZERO, 0);
        let (pos1, ring1) = polygon(32, 1.0, DVec2::new(2.03, 0.0), 32);
        pos.extend(pos1);
        let topo = Topology::from_rings(pos.len(), &[ring0, ring1]).unwrap();
        let mut pairs = ContactPairs::default();
        pairs.update(&topo, &pos, 0.05);
        assert_eq!(pairs.builds(), 1);
        pos[40].y += 0.02; // less than skin / 2 = 0.025
        pairs.update(&topo, &pos, 0.05);
        assert_eq!(pairs.builds(), 1);
        pos[40].y += 0.01;
        pairs.update(&topo, &pos, 0.05);
        assert_eq!(pairs.builds(), 2);
        pairs.invalidate();
        pairs.update(&topo, &pos, 0.05);
        assert_eq!(pairs.builds(), 3);
    }

    #[test]
    fn neighbours_along_a_ring_and_across_a_junction_are_not_contacts() {
        // Two unit squares sharing the edge x = 1, their nodes 0.25 apart:
        // a sharp fold would bring far parts close, a straight side never.
        let mut pos = Vec::new();
        for k in 0..=8 {
            pos.push(DVec2::new(0.25 * k as f64, 0.0)); // 0..=8 bottom
        }
        for k in 0..=8 {
            pos.push(DVec2::new(0.25 * k as f64, 1.0)); // 9..=17 top
        }
        for x in [0.0, 1.0, 2.0] {
            for k in 1..4 {
                // 18..=20 left, 21..=23 middle, 24..=26 right, upwards
                pos.push(DVec2::new(x, 0.25 * k as f64));
            }
        }
        let left = vec![0, 1, 2, 3, 4, 21, 22, 23, 13, 12, 11, 10, 9, 20, 19, 18];
        let right = vec![4, 5, 6, 7, 8, 24, 25, 26, 17, 16, 15, 14, 13, 23, 22, 21];
        let topo = Topology::from_rings(pos.len(), &[left, right]).unwrap();
        let mut pairs = ContactPairs::default();
        let seg = |a: u32, b: u32| {
            topo.segments
                .iter()
                .position(|&s| s == [a, b] || s == [b, a])
                .unwrap() as u32
        };
        pairs.update(&topo, &pos, 0.2);
        // Along the bottom: node 1 and the segment 2-3 (one hop), 3-4 (two).
        assert!(pairs.excluded(&topo, 1, seg(2, 3)));
        assert!(pairs.excluded(&topo, 1, seg(3, 4)));
        assert!(!pairs.excluded(&topo, 1, seg(4, 5)));
        // Across the junction at node 4: the right cell's free segment 5-6
        // is two hops from node 3 of the left cell.
        assert!(pairs.excluded(&topo, 3, seg(5, 6)));
        // Nothing is closer than 0.4 except joined neighbours.
        pairs.update(&topo, &pos, 0.1);
        assert!(pairs.pairs().is_empty(), "{:?}", pairs.pairs());
    }

    #[test]
    fn the_grid_finds_what_brute_force_finds_on_a_crowded_layout() {
        // Nine cells of radius 0.5 on a grid 1.06 apart, jittered.
        let mut pos = Vec::new();
        let mut rings = Vec::new();
        let mut jitter = crate::random::SplitMix64(7);
        for i in 0..3 {
            for j in 0..3 {
                let centre = DVec2::new(1.06 * i as f64, 1.06 * j as f64);
                let (p, ring) = polygon(20, 0.5, centre, pos.len() as u32);
                pos.extend(p.into_iter().map(|p| {
                    p + 0.02 * DVec2::new(jitter.uniform() - 0.5, jitter.uniform() - 0.5)
                }));
                rings.push(ring);
            }
        }
        let topo = Topology::from_rings(pos.len(), &rings).unwrap();
        let mut pairs = ContactPairs::default();
        pairs.update(&topo, &pos, 0.05);
        let expected = brute_force(&pairs, &topo, &pos, 0.1);
        assert!(expected.len() > 10);
        assert_eq!(pairs.pairs(), expected.as_slice());
    }

    #[test]
    fn closest_point_is_clamped_to_the_segment() {
        let (a, b) = (DVec2::ZERO, DVec2::new(2.0, 0.0));
        assert_eq!(
            closest_on_segment(DVec2::new(1.0, 1.0), a, b),
            (DVec2::new(1.0, 0.0), 0.5)
        );
        assert_eq!(closest_on_segment(DVec2::new(-1.0, 1.0), a, b), (a, 0.0));
        assert_eq!(closest_on_segment(DVec2::new(3.0, -1.0), a, b), (b, 1.0));
        assert_eq!(
            distance_squared_to_segment(DVec2::new(3.0, -1.0), a, b),
            2.0
        );
    }
}
