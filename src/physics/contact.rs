//! Which parts of the free surfaces are in contact: the (node, segment)
//! pairs of free surfaces closer than the contact range.
//!
//! **What counts as a contact.** A free segment is one with a cell on one
//! side only; a free node is an end of a free segment. A pair (free node n,
//! free segment s = ab) is a contact candidate unless n is joined to a or b
//! by a path along the network (through any segments, shared or free) of
//! one segment, or of length at most [`EXCLUDED_ARC`] times the contact
//! range. Parts of one surface that close along it are always close in
//! space (on a straight surface the distance is the path length), so they
//! are no contact; the same holds for the free surface of a neighbouring
//! cell that leaves the same junction. Everything else (the far side of the
//! same cell folding back, another cell's surface, a surface of the same
//! cluster across a gap) is a candidate, whichever cells the node and
//! segment belong to. Measuring the exclusion along the path rather than in
//! segments keeps it independent of the mesh: nodes bunched up on a surface
//! do not become contacts of each other.
//!
//! **Broad phase.** Candidates closer than range + skin are kept in a list
//! (a Verlet list) built with a uniform grid over the free segments; the
//! list stays valid until a node has moved skin / 2 from where it was at the
//! build (two surfaces then approach by at most skin), or until the
//! topology changes. Between builds each evaluation measures only the
//! listed pairs; a build costs one sort of the binned free segments and
//! nodes. No allocation once the buffers have grown.

use super::geometry::closest_on_segment;
use super::mesh::{NO_CELL, Topology};
use super::move_bound::MoveBound;
use glam::DVec2;

/// Pairs whose node is joined to an end of the segment by a path no longer
/// than this many contact ranges are not contacts (see the module
/// documentation).
pub const EXCLUDED_ARC: f64 = 2.0;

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

impl ContactPair {
    /// The distance from the node to the segment at positions `pos`.
    pub fn distance(&self, topo: &Topology, pos: &[DVec2]) -> f64 {
        let [a, b] = topo.segments[self.segment as usize];
        let p = pos[self.node as usize];
        distance_squared_to_segment(p, pos[a as usize], pos[b as usize]).sqrt()
    }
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
    neighbours: Neighbours,
    /// Scratch: whether each node is free.
    is_free: Vec<bool>,
    /// Scratch: (bin key, item) of the build, nodes tagged by the top bit.
    bins: Vec<(u64, u32)>,
    /// Number of builds so far (for tests and benchmarks).
    builds: u64,
    /// The move bound when the nodes were last checked against `built_at`,
    /// and the farthest any node was then from its position there.
    checked: Option<(MoveBound, f64)>,
    /// The distance of the closest candidate at the last build.
    nearest: f64,
    /// How far any node may have moved since the last build, as of the last
    /// update.
    drift: f64,
}

/// Marks node items in the bins (segments are untagged).
const NODE_TAG: u32 = 1 << 31;

impl ContactPairs {
    /// Forgets the list: the topology changed (indices moved).
    pub fn invalidate(&mut self) {
        self.valid = false;
    }

    /// The candidates (node, segment) closer than range + skin at the last
    /// build; a contact is a candidate closer than the range now. None
    /// after a topology change until the next update.
    pub fn pairs(&self) -> &[ContactPair] {
        if self.valid { &self.pairs } else { &[] }
    }

    /// Whether the list belongs to the current topology (it is found again
    /// at the next update after a change).
    pub fn is_current(&self) -> bool {
        self.valid
    }

    /// Number of list builds so far.
    pub fn builds(&self) -> u64 {
        self.builds
    }

    /// Brings the list up to date for positions `pos` of `topo` and contact
    /// `range` (> 0): rebuilds it if the topology changed, the range did, or
    /// a node moved more than skin / 2 since the last build. With `moved`,
    /// the running bound on how far the nodes moved (`None`: not known), the
    /// nodes are compared with their positions at the build only when the
    /// bound no longer keeps them within skin / 2.
    pub fn update(&mut self, topo: &Topology, pos: &[DVec2], range: f64, moved: Option<MoveBound>) {
        let skin = SKIN_PER_RANGE * range;
        let reach = range + skin;
        if self.valid && self.reach == reach && self.built_at.len() == pos.len() {
            let bounded = |(mark, farthest): (MoveBound, f64)| {
                moved.is_some_and(|now| farthest + now.since(mark) <= 0.5 * self.skin)
            };
            if let Some((mark, farthest)) = self.checked.filter(|&c| bounded(c)) {
                self.drift = farthest + moved.map_or(f64::INFINITY, |now| now.since(mark));
                return;
            }
            // Every node, free or not: one branch-free pass over two
            // contiguous arrays is cheaper than gathering the free ones.
            let farthest = pos
                .iter()
                .zip(&self.built_at)
                .map(|(p, q)| p.distance_squared(*q))
                .fold(0.0, f64::max);
            if farthest <= 0.25 * self.skin * self.skin {
                self.drift = farthest.sqrt();
                self.checked = moved.map(|now| (now, self.drift));
                return;
            }
        } else {
            self.index_topology(topo);
        }
        self.reach = reach;
        self.skin = skin;
        self.build(topo, pos);
        self.drift = 0.0;
        self.checked = moved.map(|now| (now, 0.0));
        self.valid = true;
    }

    /// Whether some candidate may now be closer than `distance`: false when
    /// the closest one at the last build was farther than `distance` by more
    /// than twice the drift since (a node and a segment's ends each moved at
    /// most that far), so that terms can skip measuring the candidates.
    pub fn may_be_within(&self, distance: f64) -> bool {
        self.valid && self.nearest - 2.0 * self.drift < distance
    }

    /// The free nodes and segments and the node neighbours of `topo`.
    fn index_topology(&mut self, topo: &Topology) {
        self.free_segments.clear();
        self.free_nodes.clear();
        self.is_free.clear();
        self.is_free.resize(topo.node_count, false);
        for (s, cells) in topo.segment_cells.iter().enumerate() {
            if cells[0] == NO_CELL || cells[1] == NO_CELL {
                self.free_segments.push(s as u32);
                for n in topo.segments[s] {
                    self.is_free[n as usize] = true;
                }
            }
        }
        let is_free = &self.is_free;
        self.free_nodes
            .extend((0..topo.node_count as u32).filter(|&n| is_free[n as usize]));
        self.neighbours.rebuild(topo);
        // Room for what a build can need, so that builds between topology
        // changes do not allocate: a segment's box grown by the reach spans
        // at most 3 x 3 bins, each node one bin; a node rarely faces more
        // than a few segments.
        let bins = 9 * self.free_segments.len() + self.free_nodes.len();
        self.bins.reserve(bins.saturating_sub(self.bins.len()));
        let pairs = 4 * self.free_nodes.len();
        self.pairs.reserve(pairs.saturating_sub(self.pairs.len()));
        self.built_at
            .reserve(topo.node_count.saturating_sub(self.built_at.len()));
    }

    /// Whether `node` is joined to an end of `segment` by one segment or a
    /// path no longer than [`EXCLUDED_ARC`] ranges at positions `pos`: such
    /// a pair is never a contact.
    pub fn excluded(&self, topo: &Topology, pos: &[DVec2], node: u32, segment: u32) -> bool {
        let [a, b] = topo.segments[segment as usize];
        let arc = EXCLUDED_ARC * (self.reach - self.skin);
        let joined = |end: u32| {
            self.neighbours.at(node).contains(&end)
                || within_path(&self.neighbours, pos, node, u32::MAX, end, arc)
        };
        joined(a) || joined(b)
    }

    fn build(&mut self, topo: &Topology, pos: &[DVec2]) {
        self.builds += 1;
        self.built_at.clear();
        self.built_at.extend_from_slice(pos);
        self.pairs.clear();
        self.bins.clear();
        let mut nearest_squared = f64::INFINITY;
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
        // A diverged state (non-finite positions) has no contacts: the
        // divergence checks stop it; binning it would span unbounded ranges.
        for &s in &self.free_segments {
            let [a, b] = topo.segments[s as usize];
            let (p, q) = (pos[a as usize], pos[b as usize]);
            if !(p.is_finite() && q.is_finite()) {
                continue;
            }
            let lo = cell_of(p.min(q) - DVec2::splat(self.reach));
            let hi = cell_of(p.max(q) + DVec2::splat(self.reach));
            for ix in lo.0..=hi.0 {
                for iy in lo.1..=hi.1 {
                    self.bins.push((key(ix, iy), s));
                }
            }
        }
        for &n in self
            .free_nodes
            .iter()
            .filter(|&&n| pos[n as usize].is_finite())
        {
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
                    let d2 = distance_squared_to_segment(p, pa, pb);
                    if d2 < reach_squared && !self.excluded(topo, pos, node, segment) {
                        self.pairs.push(ContactPair { node, segment });
                        nearest_squared = nearest_squared.min(d2);
                    }
                }
            }
            start = end;
        }
        // A node is in one bin, so each pair was found once; sorted for a
        // fixed order of the force sums.
        self.pairs.sort_unstable();
        self.nearest = nearest_squared.sqrt();
    }
}

/// The neighbours of every node through any segment, in compressed rows
/// whose buffers are reused from one topology to the next.
#[derive(Clone, Debug, Default)]
struct Neighbours {
    /// Start of each node's neighbours in `items`; length nodes + 1.
    start: Vec<u32>,
    items: Vec<u32>,
}

impl Neighbours {
    fn rebuild(&mut self, topo: &Topology) {
        self.start.clear();
        self.start.resize(topo.node_count + 1, 0);
        for &[a, b] in &topo.segments {
            self.start[a as usize + 1] += 1;
            self.start[b as usize + 1] += 1;
        }
        for i in 0..topo.node_count {
            self.start[i + 1] += self.start[i];
        }
        self.items.clear();
        self.items.resize(2 * topo.segments.len(), 0);
        // Fill each row from its end, counting the row's start back down.
        for &[a, b] in &topo.segments {
            for (from, to) in [(a, b), (b, a)] {
                let end = &mut self.start[from as usize + 1];
                *end -= 1;
                self.items[*end as usize] = to;
            }
        }
        // Row i's end, start[i + 1], was counted down to row i's start:
        // shift the starts down by one and close the last row.
        self.start.rotate_left(1);
        let last = self.start.len() - 1;
        self.start[last] = self.items.len() as u32;
    }

    fn at(&self, node: u32) -> &[u32] {
        let i = node as usize;
        &self.items[self.start[i] as usize..self.start[i + 1] as usize]
    }
}

/// Whether a path from `from` (not going back to `previous`) reaches
/// `target` within length `budget`. Depth-first without allocation: a path
/// branches only at junctions, and the budget is a few segment lengths.
fn within_path(
    neighbours: &Neighbours,
    pos: &[DVec2],
    from: u32,
    previous: u32,
    target: u32,
    budget: f64,
) -> bool {
    if from == target {
        return true;
    }
    neighbours.at(from).iter().any(|&next| {
        if next == previous {
            return false;
        }
        let step = pos[from as usize].distance(pos[next as usize]);
        step <= budget && within_path(neighbours, pos, next, from, target, budget - step)
    })
}

/// Squared distance from `p` to the segment ab.
fn distance_squared_to_segment(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    p.distance_squared(closest_on_segment(p, a, b).0)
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
                if d2 < reach * reach && !pairs.excluded(topo, pos, node, segment) {
                    out.push(ContactPair { node, segment });
                }
            }
        }
        out.sort_unstable();
        out
    }

    /// Two round cells of radius 1 (32 nodes each) `gap` apart along x.
    fn two_round_cells_apart(gap: f64) -> (Vec<DVec2>, Topology) {
        let (mut pos, ring0) = polygon(32, 1.0, DVec2::ZERO, 0);
        let (pos1, ring1) = polygon(32, 1.0, DVec2::new(2.0 + gap, 0.0), 32);
        pos.extend(pos1);
        let topo = Topology::from_rings(pos.len(), &[ring0, ring1]).unwrap();
        (pos, topo)
    }

    #[test]
    fn two_round_cells_apart_have_no_contacts_and_close_ones_have_facing_pairs() {
        let (mut pos, topo) = two_round_cells_apart(0.03);
        let mut pairs = ContactPairs::default();
        pairs.update(&topo, &pos, 0.05, None);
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
        pairs.update(&topo, &pos, 0.05, None);
        assert!(pairs.pairs().is_empty());
    }

    #[test]
    fn the_list_is_rebuilt_only_when_a_node_moved_half_the_skin() {
        let (mut pos, topo) = two_round_cells_apart(0.03);
        let mut pairs = ContactPairs::default();
        pairs.update(&topo, &pos, 0.05, None);
        assert_eq!(pairs.builds(), 1);
        pos[40].y += 0.02; // less than skin / 2 = 0.025
        pairs.update(&topo, &pos, 0.05, None);
        assert_eq!(pairs.builds(), 1);
        pos[40].y += 0.01;
        pairs.update(&topo, &pos, 0.05, None);
        assert_eq!(pairs.builds(), 2);
        pairs.invalidate();
        pairs.update(&topo, &pos, 0.05, None);
        assert_eq!(pairs.builds(), 3);
    }

    #[test]
    fn a_move_bound_within_half_the_skin_spares_the_node_check() {
        let (mut pos, topo) = two_round_cells_apart(0.03);
        let mut pairs = ContactPairs::default();
        let mut moved = MoveBound::default();
        pairs.update(&topo, &pos, 0.05, Some(moved));
        let (builds, nearest) = (pairs.builds(), pairs.nearest);
        assert!(pairs.may_be_within(0.05), "the cells are 0.03 apart");
        // Steps that moved no node more than 0.02 in all: the list stands
        // without comparing the nodes (so a node moved against the bound's
        // word is not seen, which shows the check was skipped).
        pos[40].y += 0.5;
        moved.add(Some(0.02));
        pairs.update(&topo, &pos, 0.05, Some(moved));
        assert_eq!(pairs.builds(), builds);
        assert_eq!(pairs.drift, 0.02);
        // Past skin / 2 = 0.025 the nodes are compared, and the list rebuilt.
        moved.add(Some(0.01));
        pairs.update(&topo, &pos, 0.05, Some(moved));
        assert_eq!(pairs.builds(), builds + 1);
        // A move of unknown size always compares them.
        pos[40].y -= 0.5;
        moved.add(None);
        pairs.update(&topo, &pos, 0.05, Some(moved));
        assert_eq!(pairs.builds(), builds + 2);
        assert_eq!(pairs.nearest, nearest);
        // Far apart, no candidate can be in range until they drift back.
        for p in &mut pos[32..] {
            p.x += 0.04;
        }
        pairs.update(&topo, &pos, 0.05, None);
        assert!(!pairs.pairs().is_empty(), "0.07 apart: within reach 0.1");
        assert!(!pairs.may_be_within(0.05), "but none within the range");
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
        // Range 0.25: paths up to 0.5 are excluded.
        pairs.update(&topo, &pos, 0.25, None);
        // Along the bottom: node 1 and the segment 2-3 (path 0.25), 3-4
        // (0.5), but not 4-5 (0.75).
        assert!(pairs.excluded(&topo, &pos, 1, seg(2, 3)));
        assert!(pairs.excluded(&topo, &pos, 1, seg(3, 4)));
        assert!(!pairs.excluded(&topo, &pos, 1, seg(4, 5)));
        // Across the junction at node 4: the right cell's free segment 5-6
        // is 0.25 along the bottom from node 3 of the left cell, the top
        // segment 13-14 is joined to node 3 through the shared edge (path
        // 0.25 + 1.0) but not closely.
        assert!(pairs.excluded(&topo, &pos, 3, seg(5, 6)));
        assert!(!pairs.excluded(&topo, &pos, 3, seg(13, 14)));
        // A node is always excluded from the segments one segment away,
        // however long: at range 0.05 node 1 and 2-3 (path 0.25 > 0.1).
        pairs.update(&topo, &pos, 0.05, None);
        assert!(pairs.excluded(&topo, &pos, 1, seg(2, 3)));
        assert!(!pairs.excluded(&topo, &pos, 1, seg(3, 4)));
        // Nothing is closer than 0.4 except joined neighbours.
        pairs.update(&topo, &pos, 0.1, None);
        assert!(pairs.pairs().is_empty(), "{:?}", pairs.pairs());
    }

    #[test]
    fn nodes_bunched_up_on_one_surface_are_not_contacts() {
        // A round cell whose nodes crowd on one side, 0.01 apart: none of
        // them faces another within the range along the surface.
        let mut pos: Vec<DVec2> = (0..40)
            .map(|k| {
                let a = -0.2 + 0.4 * k as f64 / 40.0;
                DVec2::new(a.cos(), a.sin())
            })
            .collect();
        pos.extend((0..12).map(|k| {
            let a = 0.2 + (std::f64::consts::TAU - 0.4) * (k as f64 + 0.5) / 12.0;
            DVec2::new(a.cos(), a.sin())
        }));
        let ring: Vec<u32> = (0..pos.len() as u32).collect();
        let topo = Topology::from_rings(pos.len(), &[ring]).unwrap();
        let mut pairs = ContactPairs::default();
        pairs.update(&topo, &pos, 0.1, None);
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
        pairs.update(&topo, &pos, 0.05, None);
        let expected = brute_force(&pairs, &topo, &pos, 0.1);
        assert!(expected.len() > 10);
        assert_eq!(pairs.pairs(), expected.as_slice());
    }

    #[test]
    fn neighbours_list_every_segment_from_both_ends() {
        let (pos, ring) = polygon(5, 1.0, DVec2::ZERO, 0);
        let topo = Topology::from_rings(pos.len(), &[ring]).unwrap();
        let mut neighbours = Neighbours::default();
        neighbours.rebuild(&topo);
        for n in 0..5u32 {
            let mut at = neighbours.at(n).to_vec();
            at.sort_unstable();
            let mut expected = vec![(n + 1) % 5, (n + 4) % 5];
            expected.sort_unstable();
            assert_eq!(at, expected, "node {n}");
        }
    }

    #[test]
    fn a_diverged_state_has_no_contacts() {
        let (mut pos, topo) = two_round_cells_apart(0.03);
        pos[3] = DVec2::new(f64::INFINITY, -f64::INFINITY);
        pos[40] = DVec2::NAN;
        let mut pairs = ContactPairs::default();
        pairs.update(&topo, &pos, 0.05, None);
        assert!(pairs.pairs().iter().all(|p| p.node != 3 && p.node != 40));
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
