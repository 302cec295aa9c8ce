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
//! topology changes. A move common to every node changes no distance, so
//! the moves are measured against the move of the first node as well, and
//! the smaller of the two counts: a cell or a cluster migrating as a whole
//! keeps its list. Between builds each evaluation measures only the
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
    /// The contact range at the last build.
    range: f64,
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
    /// Scratch: the free nodes binned at the last build.
    grid: NodeGrid,
    /// Number of builds so far (for tests and benchmarks).
    builds: u64,
    /// The move bound when the nodes were last checked against `built_at`,
    /// how far they had moved then, and how much farther the bound may
    /// grow before they could have moved skin / 2.
    checked: Option<Checked>,
    /// The distance of the closest candidate at the last build.
    nearest: f64,
    /// How far any node may have moved since the last build, after taking
    /// out a move common to all (see [`Drift`]), as of the last update.
    drift: f64,
}

/// How far the nodes moved from their positions at a build, measured two
/// ways: `absolute`, the largest displacement, and `relative`, the largest
/// displacement less that of the first node. Distances between nodes and
/// segments change by at most twice either (the common part cancels), so
/// the smaller one bounds the change; after the nodes moved by at most b
/// more, they are bounded by `absolute` + b and `relative` + 2 b.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Drift {
    absolute: f64,
    relative: f64,
}

impl Drift {
    /// The drift of `pos` from `built_at` (equal lengths).
    fn measure(pos: &[DVec2], built_at: &[DVec2]) -> Self {
        let Some(common) = pos.first().zip(built_at.first()).map(|(p, q)| *p - *q) else {
            return Self::default();
        };
        let (absolute, relative) = pos.iter().zip(built_at).fold((0.0, 0.0), |(a, r), (p, q)| {
            let moved = *p - *q;
            (
                f64::max(a, moved.length_squared()),
                f64::max(r, (moved - common).length_squared()),
            )
        });
        Self {
            absolute: absolute.sqrt(),
            relative: relative.sqrt(),
        }
    }

    /// The bound after a further move of every node by at most `more`.
    fn after(self, more: f64) -> f64 {
        f64::min(self.absolute + more, self.relative + 2.0 * more)
    }

    /// The largest further move that keeps [`Drift::after`] within `limit`.
    fn budget(self, limit: f64) -> f64 {
        f64::max(limit - self.absolute, 0.5 * (limit - self.relative))
    }
}

/// A check of the nodes against their positions at the build.
#[derive(Clone, Copy, Debug)]
struct Checked {
    /// The move bound then.
    mark: MoveBound,
    /// The drift then.
    drift: Drift,
    /// How far the bound may grow from `mark` with the list kept.
    budget: f64,
}

impl Checked {
    /// A check at `mark` that found `drift`, for a list kept while the drift
    /// stays within `limit`.
    fn new(mark: MoveBound, drift: Drift, limit: f64) -> Self {
        let budget = drift.budget(limit);
        Self {
            mark,
            drift,
            budget,
        }
    }
}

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

    /// Whether the list is current and holds a candidate (a pair closer than
    /// range + skin at the last build).
    pub fn has_candidates(&self) -> bool {
        self.valid && !self.pairs.is_empty()
    }

    /// Brings the list up to date for positions `pos` of `topo` and contact
    /// `range` (> 0): rebuilds it if the topology changed, the range did, or
    /// the nodes moved more than skin / 2 since the last build (after taking
    /// out a common move, see `Drift`). With `moved`, the running bound on
    /// how far the nodes moved (`None`: not known), the nodes are compared
    /// with their positions at the build only when the bound no longer keeps
    /// them within skin / 2.
    ///
    /// The bound's case is the common one, a few comparisons inline; the
    /// node check and the build are out of line.
    #[inline]
    pub fn update(&mut self, topo: &Topology, pos: &[DVec2], range: f64, moved: Option<MoveBound>) {
        if let (Some(now), Some(checked)) = (moved, &self.checked)
            && let Some(more) = now.within(checked.mark, checked.budget)
            && self.valid
            && self.range == range
            && self.built_at.len() == pos.len()
        {
            self.drift = checked.drift.after(more);
            return;
        }
        self.check_or_build(topo, pos, range, moved);
    }

    /// The part of [`ContactPairs::update`] that looks at the nodes: compares
    /// them with their positions at the build, and rebuilds the list if they
    /// moved too far or anything else changed.
    #[inline(never)]
    fn check_or_build(
        &mut self,
        topo: &Topology,
        pos: &[DVec2],
        range: f64,
        moved: Option<MoveBound>,
    ) {
        let skin = SKIN_PER_RANGE * range;
        if self.valid && self.range == range && self.built_at.len() == pos.len() {
            // With a move bound, a check that leaves the bound less than a
            // quarter of its slack rebuilds: the slack would shrink with
            // every check (the bound grows as fast as the nodes move), and
            // the checks come ever more often.
            let drift = Drift::measure(pos, &self.built_at);
            let keep = if moved.is_some() { 0.375 } else { 0.5 };
            if drift.after(0.0) <= keep * skin {
                self.drift = drift.after(0.0);
                self.checked = moved.map(|now| Checked::new(now, drift, 0.5 * skin));
                return;
            }
        } else {
            self.index_topology(topo);
        }
        self.range = range;
        self.reach = range + skin;
        self.skin = skin;
        self.build(topo, pos);
        self.drift = 0.0;
        self.checked = moved.map(|now| Checked::new(now, Drift::default(), 0.5 * skin));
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
        // changes do not allocate (a node rarely faces more than a few
        // segments).
        self.grid.reserve(self.free_nodes.len());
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
        let mut nearest_squared = f64::INFINITY;
        let longest = self
            .free_segments
            .iter()
            .map(|&s| {
                let [a, b] = topo.segments[s as usize];
                pos[a as usize].distance(pos[b as usize])
            })
            .fold(0.0, f64::max);
        // Bins at least as wide as reach + the longest segment: a segment's
        // box grown by the reach spans at most 3 x 3 of them.
        self.grid.build(&self.free_nodes, pos, self.reach + longest);
        let reach = DVec2::splat(self.reach);
        let reach_squared = self.reach * self.reach;
        for &segment in &self.free_segments {
            let [a, b] = topo.segments[segment as usize];
            let (pa, pb) = (pos[a as usize], pos[b as usize]);
            // A diverged state (non-finite positions) has no contacts: the
            // divergence checks stop it.
            if !(pa.is_finite() && pb.is_finite()) {
                continue;
            }
            let (xs, ys) = self.grid.spanned(pa.min(pb) - reach, pa.max(pb) + reach);
            for iy in ys {
                for ix in xs.clone() {
                    for &node in self.grid.at(ix, iy) {
                        if node == a || node == b {
                            continue;
                        }
                        let d2 = distance_squared_to_segment(pos[node as usize], pa, pb);
                        if d2 < reach_squared && !self.excluded(topo, pos, node, segment) {
                            self.pairs.push(ContactPair { node, segment });
                            nearest_squared = nearest_squared.min(d2);
                        }
                    }
                }
            }
        }
        // A node is in one bin and a segment visits a bin once, so each pair
        // was found once; sorted for a fixed order of the force sums.
        self.pairs.sort_unstable();
        self.nearest = nearest_squared.sqrt();
    }
}

/// Nodes binned on a uniform grid over their bounding box, in compressed
/// rows filled by a counting sort: a build costs two passes over the nodes
/// and one over the bins, with no comparison sort and no hashing. The
/// number of bins is capped by the number of nodes (bins grow wider when a
/// layout is sparse), so the buffers stay proportional to the nodes.
#[derive(Clone, Debug, Default)]
struct NodeGrid {
    /// The lower corner of the bounding box.
    origin: DVec2,
    /// The width of a bin.
    width: f64,
    /// Bins along x and y.
    nx: usize,
    ny: usize,
    /// Start of each bin's nodes in `nodes` (row-major, y outer); length
    /// nx ny + 1.
    start: Vec<u32>,
    /// The binned nodes, bin by bin.
    nodes: Vec<u32>,
    /// Scratch: (bin, node) of each binned node.
    binned: Vec<(u32, u32)>,
}

impl NodeGrid {
    /// Bins per node at most (and a few more for small layouts).
    const BINS_PER_NODE: usize = 4;

    /// The largest number of bins for `nodes` nodes.
    fn max_bins(nodes: usize) -> usize {
        Self::BINS_PER_NODE * nodes + 16
    }

    /// Makes room for grids of up to `nodes` nodes.
    fn reserve(&mut self, nodes: usize) {
        let bins = Self::max_bins(nodes) + 1;
        self.start.reserve(bins.saturating_sub(self.start.len()));
        self.nodes.reserve(nodes.saturating_sub(self.nodes.len()));
        self.binned.reserve(nodes.saturating_sub(self.binned.len()));
    }

    /// Bins the nodes of `nodes` with finite positions in `pos`, in bins at
    /// least `width` wide.
    fn build(&mut self, nodes: &[u32], pos: &[DVec2], width: f64) {
        let (mut lo, mut hi) = (DVec2::INFINITY, DVec2::NEG_INFINITY);
        for p in nodes
            .iter()
            .map(|&n| pos[n as usize])
            .filter(|p| p.is_finite())
        {
            lo = lo.min(p);
            hi = hi.max(p);
        }
        self.start.clear();
        self.nodes.clear();
        self.binned.clear();
        if lo.x > hi.x {
            (self.nx, self.ny) = (0, 0);
            self.start.push(0);
            return;
        }
        let extent = hi - lo;
        let max_bins = Self::max_bins(nodes.len());
        // Wide enough that each axis has at most max_bins bins, then doubled
        // until both together do.
        let mut width = width.max(extent.max_element() / max_bins as f64).max(1e-12);
        let bins_along = |length: f64, width: f64| (length / width) as usize + 1;
        while bins_along(extent.x, width).saturating_mul(bins_along(extent.y, width)) > max_bins {
            width *= 2.0;
        }
        (self.origin, self.width) = (lo, width);
        (self.nx, self.ny) = (bins_along(extent.x, width), bins_along(extent.y, width));
        self.start.resize(self.nx * self.ny + 1, 0);
        for &n in nodes {
            let p = pos[n as usize];
            if p.is_finite() {
                let (ix, iy) = (self.column(p.x), self.row(p.y));
                let bin = (iy * self.nx + ix) as u32;
                self.binned.push((bin, n));
                self.start[bin as usize + 1] += 1;
            }
        }
        for i in 0..self.nx * self.ny {
            self.start[i + 1] += self.start[i];
        }
        // Fill each bin from its end, counting its end back down to its start.
        self.nodes.resize(self.binned.len(), 0);
        for &(bin, n) in &self.binned {
            let end = &mut self.start[bin as usize + 1];
            *end -= 1;
            self.nodes[*end as usize] = n;
        }
        // Bin b's end, start[b + 1], was counted down to bin b's start.
        self.start.rotate_left(1);
        *self.start.last_mut().expect("one more than the bins") = self.nodes.len() as u32;
    }

    /// The column of x (clamped to the grid).
    fn column(&self, x: f64) -> usize {
        (((x - self.origin.x) / self.width).max(0.0) as usize).min(self.nx - 1)
    }

    /// The row of y (clamped to the grid).
    fn row(&self, y: f64) -> usize {
        (((y - self.origin.y) / self.width).max(0.0) as usize).min(self.ny - 1)
    }

    /// The columns and rows of the bins the box [lo, hi] overlaps (clamped
    /// to the grid: no node is outside it); empty for an empty grid.
    fn spanned(
        &self,
        lo: DVec2,
        hi: DVec2,
    ) -> (
        std::ops::RangeInclusive<usize>,
        std::ops::RangeInclusive<usize>,
    ) {
        if self.nx == 0 {
            #[allow(clippy::reversed_empty_ranges)]
            return (1..=0, 1..=0);
        }
        (
            self.column(lo.x)..=self.column(hi.x),
            self.row(lo.y)..=self.row(hi.y),
        )
    }

    /// The nodes in bin (ix, iy).
    fn at(&self, ix: usize, iy: usize) -> &[u32] {
        let bin = iy * self.nx + ix;
        &self.nodes[self.start[bin] as usize..self.start[bin + 1] as usize]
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
    fn a_sparse_layout_caps_the_bins_and_finds_the_same_pairs() {
        // Two close pairs of cells a million ranges apart: the grid over
        // their bounding box would need 10^11 bins of the reach.
        let (mut pos, _) = two_round_cells_apart(0.03);
        let far = DVec2::new(1e5, -3e4);
        let (pos2, _) = two_round_cells_apart(0.04);
        pos.extend(pos2.iter().map(|p| *p + far));
        let rings: Vec<Vec<u32>> = (0..4).map(|c| (32 * c..32 * (c + 1)).collect()).collect();
        let topo = Topology::from_rings(pos.len(), &rings).unwrap();
        let mut pairs = ContactPairs::default();
        pairs.update(&topo, &pos, 0.05, None);
        assert!(pairs.grid.nx * pairs.grid.ny <= NodeGrid::max_bins(pos.len()));
        let expected = brute_force(&pairs, &topo, &pos, 0.1);
        assert!(expected.iter().any(|p| p.node < 64) && expected.iter().any(|p| p.node >= 64));
        assert_eq!(pairs.pairs(), expected.as_slice());
    }

    #[test]
    fn a_move_common_to_every_node_keeps_the_list() {
        let (mut pos, topo) = two_round_cells_apart(0.03);
        let mut pairs = ContactPairs::default();
        let mut moved = MoveBound::default();
        pairs.update(&topo, &pos, 0.05, Some(moved));
        let found = pairs.pairs().to_vec();
        // Both cells migrate together by ten skins, in steps of 0.004.
        for _ in 0..250 {
            for p in &mut pos {
                *p += DVec2::new(0.004, 0.0);
            }
            moved.add(Some(0.004));
            pairs.update(&topo, &pos, 0.05, Some(moved));
        }
        assert_eq!(pairs.builds(), 1, "a common move changes no distance");
        assert_eq!(pairs.pairs(), found.as_slice());
        assert!(pairs.drift < 0.025 && pairs.may_be_within(0.05));
        // One cell moving alone is a relative move: past half the skin the
        // list is built again.
        for p in &mut pos[32..] {
            p.x += 0.03;
        }
        moved.add(Some(0.03));
        pairs.update(&topo, &pos, 0.05, Some(moved));
        assert_eq!(pairs.builds(), 2);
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
