//! A [`Topology`] patched in place after a few cells' rings changed (a remesh
//! event splits or collapses a handful of segments in a tissue of thousands).
//! Only the changed rings are analysed, and the untouched cells' segments
//! keep their indices, so the per-segment arrays of the packed state need
//! patching only at the few segments that changed ([`SegmentChanges`]).

use super::mesh::{MeshError, NO_CELL, Topology, check_ring, same_direction};

/// Marks a node that the patch removed.
pub const REMOVED: u32 = u32::MAX;

/// Where a patch put the segments, for per-segment arrays to follow it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SegmentChanges {
    /// Number of segments before the patch.
    pub before: usize,
    /// Number of segments before the compaction (old ones and appended ones).
    grown: usize,
    /// Slots the compaction emptied, in order: each took the then last
    /// segment (a swap remove).
    emptied: Vec<u32>,
    /// The segments of the replaced rings (new indices): new ones, and old
    /// ones whose cells may have changed. Every other segment kept its nodes
    /// (renumbered) and cells.
    pub touched: Vec<u32>,
}

impl SegmentChanges {
    /// Moves the entries of a per-segment array (one per old segment) as the
    /// patch moved the segments. Entries of new segments are `fill`; those of
    /// the [`touched`](Self::touched) segments may be stale.
    pub fn carry<T: Clone>(&self, values: &mut Vec<T>, fill: T) {
        values.resize(self.grown, fill);
        for &slot in &self.emptied {
            values.swap_remove(slot as usize);
        }
    }

    /// The segments of `list` (old indices, ascending) that the patch kept
    /// where it put them (ascending); those it emptied are dropped. The
    /// [`touched`](Self::touched) ones may have changed.
    pub fn renumber(&self, list: &mut Vec<u32>) {
        // The compaction swap-removes each emptied slot in turn: the then
        // last segment takes its place. `held` is what the slots it wrote
        // hold (old indices); `dropped` the old segments it removed.
        let mut held: Vec<(u32, u32)> = Vec::with_capacity(self.emptied.len());
        let mut dropped = Vec::with_capacity(self.emptied.len());
        let holder = |held: &[(u32, u32)], slot: u32| {
            held.iter().find(|h| h.0 == slot).map_or(slot, |h| h.1)
        };
        for (k, &slot) in self.emptied.iter().enumerate() {
            let last = (self.grown - 1 - k) as u32;
            dropped.push(holder(&held, slot));
            let moved = holder(&held, last);
            held.retain(|h| h.0 != slot && h.0 != last);
            if slot != last {
                held.push((slot, moved));
            }
        }
        // Only the last segments move, so the list changes at its end and
        // at the few dropped entries.
        let tail = (self.grown - self.emptied.len()) as u32;
        let from_tail = list.split_off(list.partition_point(|&s| s < tail));
        for d in dropped.into_iter().filter(|&d| d < tail) {
            if let Ok(at) = list.binary_search(&d) {
                list.remove(at);
            }
        }
        for old in from_tail {
            if let Some(&(slot, _)) = held.iter().find(|h| h.1 == old) {
                let at = list.partition_point(|&s| s < slot);
                list.insert(at, slot);
            }
        }
    }
}

/// How the nodes and segments of a patched topology relate to the last
/// one's, for structures that patch themselves too (the condensed solver's
/// chains and segment slots).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TopologyChanges {
    /// New index of each old node, or [`REMOVED`].
    pub node_of: Vec<u32>,
    /// New nodes whose neighbours may have changed: every node of the
    /// replaced rings (the others keep theirs).
    pub dirty: Vec<u32>,
    /// Each removed node that merged into another (a collapse), with the new
    /// index of the node it merged into.
    pub merged: Vec<(u32, u32)>,
    /// Where each patch, in order, put the segments.
    pub segments: Vec<SegmentChanges>,
}

impl TopologyChanges {
    /// Where each old node went: its new index, the new index of the node it
    /// merged into for a collapsed one, or [`REMOVED`].
    pub fn node_moves(&self) -> Vec<u32> {
        let mut moved = self.node_of.clone();
        for &(removed, kept) in &self.merged {
            moved[removed as usize] = kept;
        }
        moved
    }

    /// The changes of this patch followed by those of `next`; None when
    /// either merged nodes (what merged into what would need the nodes'
    /// history).
    pub fn then(self, next: &TopologyChanges) -> Option<TopologyChanges> {
        if !(self.merged.is_empty() && next.merged.is_empty()) {
            return None;
        }
        let through = |i: u32| match i {
            REMOVED => REMOVED,
            i => next.node_of[i as usize],
        };
        let mut dirty: Vec<u32> = self
            .dirty
            .iter()
            .map(|&i| through(i))
            .filter(|&i| i != REMOVED)
            .chain(next.dirty.iter().copied())
            .collect();
        dirty.sort_unstable();
        dirty.dedup();
        Some(TopologyChanges {
            node_of: self.node_of.into_iter().map(through).collect(),
            dirty,
            merged: Vec::new(),
            segments: self
                .segments
                .into_iter()
                .chain(next.segments.iter().cloned())
                .collect(),
        })
    }
}

/// A segment of the replaced rings after the patch.
#[derive(Clone, Copy, Debug)]
struct RingSegment {
    /// Its (lower, higher) end node.
    key: (u32, u32),
    /// End nodes in the order that defines its tangent.
    nodes: [u32; 2],
    cells: [u32; 2],
    /// Its index: an old segment's own, or [`REMOVED`] until a new one gets a slot.
    index: u32,
}

/// Which cells a patch replaces, by cell index.
struct Replaced {
    /// Position of each cell's new ring in the patch's list, or [`REMOVED`];
    /// one more entry than cells, standing for [`NO_CELL`].
    ring_of: Vec<u32>,
}

impl Replaced {
    fn new(cells: usize, replaced: &[(usize, Vec<u32>)]) -> Self {
        let mut ring_of = vec![REMOVED; cells + 1];
        for (r, &(c, _)) in replaced.iter().enumerate() {
            ring_of[c] = r as u32;
        }
        Self { ring_of }
    }

    /// Whether cell `c` (or [`NO_CELL`]) has a new ring.
    fn has(&self, c: u32) -> bool {
        self.ring_of[(c as usize).min(self.ring_of.len() - 1)] != REMOVED
    }

    /// Whether `c` is a cell that keeps its ring.
    fn keeps(&self, c: u32) -> bool {
        c != NO_CELL && !self.has(c)
    }
}

/// Renumbers the node indices in `ids` that `node_of` changes: those from
/// `first` up (below it only removed nodes change, and `ids` has none). A
/// branch-free test per block skips the blocks without any.
fn renumber(ids: &mut [u32], node_of: &[u32], first: u32) {
    for block in ids.chunks_mut(32) {
        if block.iter().fold(false, |any, &i| any | (i >= first)) {
            for i in block.iter_mut().filter(|i| **i >= first) {
                *i = node_of[*i as usize];
            }
        }
    }
}

impl Topology {
    /// Replaces the rings of the cells in `replaced` (cell index, CCW ring in
    /// new node numbers), with old node i renumbered to `node_of[i]`
    /// ([`REMOVED`] if gone) among `node_count` nodes.
    ///
    /// A replaced ring may only share segments with cells it shared them
    /// with before or with other replaced cells, as splits and collapses
    /// guarantee; an untouched ring whose neighbour no longer matches it is
    /// an error (and so, in debug builds and with the `cross-checks` feature, is one that holds a removed node),
    /// and leaves the topology as it was. The result equals [`Topology::from_rings`] of the new rings up to
    /// the numbering of segments and triplets.
    pub fn patch(
        &mut self,
        node_of: &[u32],
        node_count: usize,
        replaced: &[(usize, Vec<u32>)],
    ) -> Result<SegmentChanges, MeshError> {
        for (c, ring) in replaced {
            check_ring(*c, ring, node_count)?;
        }
        let cells = Replaced::new(self.cell_count(), replaced);
        // Splits and collapses replace every ring at a removed node; reading
        // every ring to check that costs as much as the rest of the patch.
        #[cfg(any(debug_assertions, feature = "cross-checks"))]
        for c in (0..self.cell_count()).filter(|&c| cells.keeps(c as u32)) {
            if self.ring(c).iter().any(|&i| node_of[i as usize] == REMOVED) {
                return Err(MeshError::RemovedNodeKept { cell: c });
            }
        }
        let (mut ring_segments, freed) = self.ring_segments_after(&cells, node_of, replaced)?;
        let before = self.segments.len();
        let first = (0..node_of.len())
            .find(|&i| !matches!(node_of[i], REMOVED) && node_of[i] as usize != i)
            .map_or(u32::MAX, |i| i as u32);

        // Segments: new ones take the freed slots, then go at the end; the
        // untouched ones are renumbered, then the replaced rings' written.
        let mut free = freed.iter().copied();
        for s in ring_segments.iter_mut().filter(|s| s.index == REMOVED) {
            s.index = free.next().unwrap_or_else(|| {
                self.segments.push([0; 2]);
                self.segment_cells.push([NO_CELL; 2]);
                self.segments.len() as u32 - 1
            });
        }
        let grown = self.segments.len();
        renumber(self.segments.as_flattened_mut(), node_of, first);
        for s in &ring_segments {
            self.segments[s.index as usize] = s.nodes;
            self.segment_cells[s.index as usize] = s.cells;
        }
        // The slots left free take the last segments, the highest first.
        let emptied: Vec<u32> = free.rev().collect();
        let mut moves = Vec::with_capacity(emptied.len());
        for &slot in &emptied {
            let last = self.segments.len() as u32 - 1;
            self.segments.swap_remove(slot as usize);
            self.segment_cells.swap_remove(slot as usize);
            if last != slot {
                moves.push((last, slot, self.segment_cells[slot as usize]));
                if let Some(s) = ring_segments.iter_mut().find(|s| s.index == last) {
                    s.index = slot;
                }
            }
        }
        ring_segments.sort_unstable_by_key(|s| s.key);

        self.patch_rings(&cells, node_of, first, replaced, &ring_segments);
        // The untouched rings' entries of the moved segments, in the order
        // of the moves (a segment may move twice).
        for &(from, to, owners) in &moves {
            for c in owners {
                if cells.keeps(c) {
                    let range = self.ring_range(c as usize);
                    let entries = &mut self.ring_segments[range];
                    entries
                        .iter_mut()
                        .filter(|s| **s == from)
                        .for_each(|s| *s = to);
                }
            }
        }
        self.patch_triplets(&cells, node_of, first, replaced);
        self.node_count = node_count;
        Ok(SegmentChanges {
            before,
            grown,
            emptied,
            touched: ring_segments.iter().map(|s| s.index).collect(),
        })
    }

    /// The segments of the replaced rings (sorted by key): the old ones that
    /// remain keep their index, orientation and untouched cells; and the old
    /// segments of those rings that are gone (ascending). Only reads.
    fn ring_segments_after(
        &self,
        cells: &Replaced,
        node_of: &[u32],
        replaced: &[(usize, Vec<u32>)],
    ) -> Result<(Vec<RingSegment>, Vec<u32>), MeshError> {
        // Every directed entry of the new rings, by its (lower, higher) node.
        let mut entries: Vec<((u32, u32), u32, u32)> = Vec::new();
        for (c, ring) in replaced {
            for (k, &a) in ring.iter().enumerate() {
                let b = ring[(k + 1) % ring.len()];
                entries.push(((a.min(b), a.max(b)), a, *c as u32));
            }
        }
        entries.sort_unstable();
        let mut segments: Vec<RingSegment> = Vec::with_capacity(entries.len());
        for &(key, a, _) in &entries {
            if segments.last().is_none_or(|s| s.key != key) {
                let b = if a == key.0 { key.1 } else { key.0 };
                segments.push(RingSegment {
                    key,
                    nodes: [a, b],
                    cells: [NO_CELL; 2],
                    index: REMOVED,
                });
            }
        }
        // The old segments of the replaced rings: kept if their nodes still
        // form a segment there, else freed (and then no untouched cell may
        // hold them).
        let mut old: Vec<u32> = replaced
            .iter()
            .flat_map(|&(c, _)| self.ring_segments[self.ring_range(c)].iter().copied())
            .collect();
        old.sort_unstable();
        old.dedup();
        let mut freed = Vec::new();
        for s in old {
            let [x, y] = self.segments[s as usize].map(|i| node_of[i as usize]);
            let kept = (x != REMOVED && y != REMOVED)
                .then(|| {
                    segments
                        .binary_search_by_key(&(x.min(y), x.max(y)), |s| s.key)
                        .ok()
                })
                .flatten();
            let old_cells = self.segment_cells[s as usize];
            match kept {
                Some(k) if segments[k].index != REMOVED => {
                    return Err(MeshError::SegmentsMerge {
                        first: segments[k].index,
                        second: s,
                        nodes: [x, y],
                    });
                }
                Some(k) => {
                    let segment = &mut segments[k];
                    (segment.nodes, segment.index) = ([x, y], s);
                    segment.cells = old_cells.map(|c| if cells.keeps(c) { c } else { NO_CELL });
                }
                None => {
                    if let Some(&c) = old_cells.iter().find(|&&c| cells.keeps(c)) {
                        return Err(MeshError::LostFromNeighbour {
                            cell: c,
                            nodes: [x, y],
                        });
                    }
                    freed.push(s);
                }
            }
        }
        for &(key, a, c) in &entries {
            let k = segments
                .binary_search_by_key(&key, |s| s.key)
                .expect("every entry has its segment");
            let segment = &mut segments[k];
            let side = usize::from(segment.nodes[0] != a);
            match segment.cells[side] {
                NO_CELL => segment.cells[side] = c,
                other => return Err(same_direction(segment.nodes, side, other, c)),
            }
        }
        Ok((segments, freed))
    }

    /// The rings after the patch: the untouched ones copied in runs and
    /// renumbered, the replaced ones from `segments` (the replaced rings'
    /// segments, sorted by key, with their final indices).
    fn patch_rings(
        &mut self,
        cells: &Replaced,
        node_of: &[u32],
        first: u32,
        replaced: &[(usize, Vec<u32>)],
        segments: &[RingSegment],
    ) {
        let entries = self.ring_nodes.len() + replaced.iter().map(|(_, r)| r.len()).sum::<usize>();
        let mut ring_start = Vec::with_capacity(self.ring_start.len());
        let mut ring_nodes = Vec::with_capacity(entries);
        let mut ring_segments = Vec::with_capacity(entries);
        let mut ring_forward = Vec::with_capacity(entries);
        ring_start.push(0);
        let mut c = 0;
        while c < self.cell_count() {
            let r = cells.ring_of[c];
            if r != REMOVED {
                let ring = &replaced[r as usize].1;
                for (k, &a) in ring.iter().enumerate() {
                    let b = ring[(k + 1) % ring.len()];
                    let key = (a.min(b), a.max(b));
                    let s = segments[segments
                        .binary_search_by_key(&key, |s| s.key)
                        .expect("every entry has its segment")];
                    ring_nodes.push(a);
                    ring_segments.push(s.index);
                    ring_forward.push(s.nodes[0] == a);
                }
                ring_start.push(ring_nodes.len() as u32);
                c += 1;
                continue;
            }
            // A run of untouched rings, copied at once.
            let end = (c..self.cell_count())
                .find(|&d| cells.has(d as u32))
                .unwrap_or(self.cell_count());
            let (from, to) = (self.ring_start[c] as usize, self.ring_start[end] as usize);
            let (at, shift) = (ring_nodes.len(), ring_nodes.len() as i64 - from as i64);
            ring_nodes.extend_from_slice(&self.ring_nodes[from..to]);
            renumber(&mut ring_nodes[at..], node_of, first);
            ring_segments.extend_from_slice(&self.ring_segments[from..to]);
            ring_forward.extend_from_slice(&self.ring_forward[from..to]);
            let starts = self.ring_start[c + 1..=end].iter();
            ring_start.extend(starts.map(|&s| (s as i64 + shift) as u32));
            c = end;
        }
        self.ring_start = ring_start;
        self.ring_nodes = ring_nodes;
        self.ring_segments = ring_segments;
        self.ring_forward = ring_forward;
    }

    /// The bending triplets after the patch: those of untouched cells stay
    /// (renumbered); those of the replaced rings are found again, merging
    /// with an untouched neighbour's copy of a triplet they share.
    fn patch_triplets(
        &mut self,
        cells: &Replaced,
        node_of: &[u32],
        first: u32,
        replaced: &[(usize, Vec<u32>)],
    ) {
        let key = |[i, j, l]: [u32; 3]| (j, i.min(l), i.max(l));
        renumber(self.triplets.as_flattened_mut(), node_of, first);
        // Triplets that lose a replaced owner: kept, by key, if an untouched
        // one remains; freed otherwise.
        let (mut open, mut freed) = (Vec::new(), Vec::new());
        for (t, owners) in self.triplet_cells.iter_mut().enumerate() {
            let [r0, r1] = owners.map(|c| cells.has(c));
            if !(r0 | r1) {
                continue;
            }
            *owners = match (r0, r1) {
                (true, false) if owners[1] != NO_CELL => [owners[1], NO_CELL],
                (false, true) => [owners[0], NO_CELL],
                _ => {
                    freed.push(t as u32);
                    continue;
                }
            };
            open.push((key(self.triplets[t]), t as u32));
        }
        open.sort_unstable();
        let mut free = freed.into_iter();
        for (c, ring) in replaced {
            let n = ring.len();
            for k in 0..n {
                let t = [ring[(k + n - 1) % n], ring[k], ring[(k + 1) % n]];
                match open.binary_search_by_key(&key(t), |o| o.0) {
                    Ok(o) => self.triplet_cells[open[o].1 as usize][1] = *c as u32,
                    Err(at) => {
                        let slot = free.next().unwrap_or_else(|| {
                            self.triplets.push(t);
                            self.triplet_cells.push([NO_CELL; 2]);
                            self.triplets.len() as u32 - 1
                        });
                        self.triplets[slot as usize] = t;
                        self.triplet_cells[slot as usize] = [*c as u32, NO_CELL];
                        open.insert(at, (key(t), slot));
                    }
                }
            }
        }
        for slot in free.rev() {
            self.triplets.swap_remove(slot as usize);
            self.triplet_cells.swap_remove(slot as usize);
        }
    }
}

/// What two topologies of the same rings must agree on, whatever their
/// segment and triplet numbering and orientation: the rings, each ring
/// entry's segment as the node pair it is traversed along, every segment's
/// cells by side, and the triplets with their owners.
#[cfg(test)]
pub(crate) type Canonical = (
    Vec<u32>,
    Vec<u32>,
    Vec<[u32; 2]>,
    Vec<([u32; 2], [u32; 2])>,
    Vec<((u32, u32, u32), [u32; 2])>,
);

/// The [`Canonical`] form of `t`.
#[cfg(test)]
pub(crate) fn canonical(t: &Topology) -> Canonical {
    let entries = t
        .ring_segments
        .iter()
        .zip(&t.ring_forward)
        .map(|(&s, &forward)| {
            let [a, b] = t.segments[s as usize];
            if forward { [a, b] } else { [b, a] }
        })
        .collect();
    let mut segments: Vec<_> = t
        .segments
        .iter()
        .zip(&t.segment_cells)
        .map(|(&[a, b], &cells)| {
            if a < b {
                ([a, b], cells)
            } else {
                ([b, a], [cells[1], cells[0]])
            }
        })
        .collect();
    let mut triplets: Vec<_> = t
        .triplets
        .iter()
        .zip(&t.triplet_cells)
        .map(|(&[i, j, l], &[c0, c1])| ((j, i.min(l), i.max(l)), [c0.min(c1), c0.max(c1)]))
        .collect();
    segments.sort_unstable();
    triplets.sort_unstable();
    (
        t.ring_start.clone(),
        t.ring_nodes.clone(),
        entries,
        segments,
        triplets,
    )
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::random::SplitMix64;

    /// Rings of a `rows` x `cols` tissue of square cells with `k` nodes inside
    /// each edge, on the lattice of (cols (k + 1) + 1)^2 points.
    fn tissue(rows: u32, cols: u32, k: u32) -> (usize, Vec<Vec<u32>>) {
        let m = k + 1;
        let width = cols * m + 1;
        let at = |x: u32, y: u32| y * width + x;
        let rings = (0..rows * cols)
            .map(|i| {
                let (x0, y0) = ((i % cols) * m, (i / cols) * m);
                let bottom = (0..m).map(|t| at(x0 + t, y0));
                let right = (0..m).map(|t| at(x0 + m, y0 + t));
                let top = (0..m).map(|t| at(x0 + m - t, y0 + m));
                let left = (0..m).map(|t| at(x0, y0 + m - t));
                bottom.chain(right).chain(top).chain(left).collect()
            })
            .collect();
        ((width * (rows * m + 1)) as usize, rings)
    }

    /// A split or collapse of one segment, as rings.
    pub(crate) struct Edit {
        /// The new rings.
        pub rings: Vec<Vec<u32>>,
        /// New index of each old node.
        pub node_of: Vec<u32>,
        /// Number of nodes after the edit.
        pub node_count: usize,
        /// The cells whose rings changed.
        pub cells: Vec<usize>,
        /// A collapse's removed node and the new index of the one it merged into.
        pub merged: Vec<(u32, u32)>,
    }

    /// One random split or collapse of a segment of `topo`.
    pub(crate) fn random_edit(topo: &Topology, rng: &mut SplitMix64) -> Edit {
        let n = topo.node_count;
        let s = (rng.uniform() * topo.segments.len() as f64) as usize;
        let [a, b] = topo.segments[s];
        let mut rings: Vec<Vec<u32>> = (0..topo.cell_count())
            .map(|c| topo.ring(c).to_vec())
            .collect();
        let mut node_of: Vec<u32> = (0..n as u32).collect();
        if rng.uniform() < 0.5 {
            // Split: the new node goes between a and b in both rings.
            let m = n as u32;
            let cells: Vec<usize> = topo.segment_cells[s]
                .into_iter()
                .filter(|&c| c != NO_CELL)
                .map(|c| c as usize)
                .collect();
            for &c in &cells {
                let ring = &mut rings[c];
                let k = (0..ring.len())
                    .find(|&k| {
                        let next = ring[(k + 1) % ring.len()];
                        (ring[k], next) == (a, b) || (ring[k], next) == (b, a)
                    })
                    .expect("the segment's cell holds it");
                ring.insert(k + 1, m);
            }
            return Edit {
                rings,
                node_of,
                node_count: n + 1,
                cells,
                merged: Vec::new(),
            };
        }
        // Collapse: b becomes a, and the last node takes b's number.
        let cells: Vec<usize> = (0..rings.len())
            .filter(|&c| rings[c].contains(&b))
            .collect();
        let last = n as u32 - 1;
        node_of[b as usize] = REMOVED;
        if b != last {
            node_of[last as usize] = b;
        }
        for ring in &mut rings {
            for i in ring.iter_mut() {
                if *i == b {
                    *i = a;
                }
            }
            ring.dedup();
            if ring.len() > 1 && ring.first() == ring.last() {
                ring.pop();
            }
            for i in ring.iter_mut() {
                *i = node_of[*i as usize];
            }
        }
        let merged = vec![(b, node_of[a as usize])];
        Edit {
            rings,
            node_of,
            node_count: n - 1,
            cells,
            merged,
        }
    }

    /// Chains of random splits and collapses, each patched onto the last
    /// patched topology: every result equals the topology built afresh from
    /// the same rings, and every segment outside the replaced rings is where
    /// [`SegmentChanges::carry`] puts it.
    #[test]
    fn patching_matches_a_build_from_the_rings() {
        let mut rng = SplitMix64(7);
        let (nodes, rings) = tissue(3, 4, 2);
        let mut topo = Topology::from_rings(nodes, &rings).expect("tissue");
        let (mut splits, mut collapses) = (0, 0);
        while splits + collapses < 200 {
            let Edit {
                rings,
                node_of,
                node_count,
                cells,
                ..
            } = random_edit(&topo, &mut rng);
            let Ok(fresh) = Topology::from_rings(node_count, &rings) else {
                continue; // a collapse that would break the topology
            };
            if node_count > topo.node_count {
                splits += 1;
            } else {
                collapses += 1;
            }
            let replaced: Vec<(usize, Vec<u32>)> =
                cells.iter().map(|&c| (c, rings[c].clone())).collect();
            // What per-segment arrays carry: each old segment's nodes
            // (renumbered) and cells.
            let mut carried: Vec<Option<([u32; 2], [u32; 2])>> = topo
                .segments
                .iter()
                .zip(&topo.segment_cells)
                .map(|(s, &cells)| Some((s.map(|i| node_of[i as usize]), cells)))
                .collect();
            let changes = topo.patch(&node_of, node_count, &replaced).expect("patch");
            assert_eq!(canonical(&topo), canonical(&fresh));
            // Every other old segment, renumbered, and carried by index.
            let mut every_other: Vec<u32> = (0..topo.segments.len() as u32).step_by(2).collect();
            let mut old_index: Vec<Option<u32>> =
                (0..topo.segments.len() as u32).map(Some).collect();
            changes.renumber(&mut every_other);
            changes.carry(&mut old_index, None);
            changes.carry(&mut carried, None);
            assert_eq!(carried.len(), topo.segments.len());
            let where_carried: Vec<u32> = (0u32..)
                .zip(&old_index)
                .filter(|(_, old)| old.is_some_and(|o| o % 2 == 0))
                .map(|(s, _)| s)
                .collect();
            assert_eq!(every_other, where_carried, "renumbered list");
            for (s, carried) in carried.iter().enumerate() {
                if !changes.touched.contains(&(s as u32)) {
                    let now = (topo.segments[s], topo.segment_cells[s]);
                    assert_eq!(*carried, Some(now), "segment {s}");
                }
            }
        }
        assert!(
            splits > 50 && collapses > 50,
            "{splits} splits, {collapses} collapses"
        );
    }

    /// An untouched ring that no longer matches its replaced neighbour is an
    /// error, not a broken topology.
    #[test]
    fn refuses_a_ring_its_neighbour_no_longer_matches() {
        let (nodes, rings) = tissue(1, 2, 1);
        let mut topo = Topology::from_rings(nodes, &rings).expect("tissue");
        let before = topo.clone();
        let node_of: Vec<u32> = (0..nodes as u32).collect();
        // Cell 1's ring without its shared edge's middle node: cell 0 still has it.
        let shared_middle = rings[0][3];
        let ring: Vec<u32> = rings[1]
            .iter()
            .copied()
            .filter(|&i| i != shared_middle)
            .collect();
        let err = topo
            .patch(&node_of, nodes, &[(1, ring)])
            .expect_err("mismatch");
        assert!(
            matches!(err, MeshError::LostFromNeighbour { cell: 0, .. }),
            "{err}"
        );
        assert_eq!(topo, before, "a refused patch changes nothing");
    }
}
