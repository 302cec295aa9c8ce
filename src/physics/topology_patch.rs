//! A [`Topology`] patched after a few cells' rings changed (a remesh event
//! splits or collapses a handful of segments in a tissue of thousands): the
//! untouched cells' segments and triplets are carried over, renumbered, and
//! only the changed rings are analysed, instead of every ring as
//! [`Topology::from_rings`] does.

use super::mesh::{NO_CELL, Topology, check_ring};
use std::collections::HashMap;

/// Marks a node or segment that the patch removed.
pub const REMOVED: u32 = u32::MAX;

/// A patched topology and where the old segments went.
#[derive(Clone, Debug)]
pub struct Patched {
    /// The topology after the patch.
    pub topo: Topology,
    /// New index of each old segment, or [`REMOVED`] for the segments of the
    /// replaced rings (which are numbered afresh after the carried ones).
    pub segment_of: Vec<u32>,
}

/// How the nodes of a patched topology relate to the last one's, for
/// structures that patch themselves too (the condensed solver's chains).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct NodeChanges {
    /// New index of each old node, or [`REMOVED`].
    pub node_of: Vec<u32>,
    /// New nodes whose neighbours may have changed: every node of the
    /// replaced rings (the others keep theirs).
    pub dirty: Vec<u32>,
    /// Each removed node that merged into another (a collapse), with the new
    /// index of the node it merged into.
    pub merged: Vec<(u32, u32)>,
}

impl NodeChanges {
    /// The changes of this patch followed by those of `next`; None when
    /// either merged nodes (what merged into what would need the nodes'
    /// history).
    pub fn then(self, next: &NodeChanges) -> Option<NodeChanges> {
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
        Some(NodeChanges {
            node_of: self.node_of.into_iter().map(through).collect(),
            dirty,
            merged: Vec::new(),
        })
    }
}

impl Topology {
    /// The topology after the rings of the cells in `replaced` were replaced
    /// by new ones (cell index, CCW ring in new node numbers), with old node
    /// i renumbered to `node_of[i]` ([`REMOVED`] if gone) among `node_count`
    /// nodes.
    ///
    /// A replaced ring may only share segments with cells it shared them
    /// with before or with other replaced cells, as splits and collapses
    /// guarantee; an untouched ring whose neighbour no longer matches it is an
    /// error. The result equals [`Topology::from_rings`] of the new rings up to
    /// the numbering of segments and triplets.
    pub fn patched(
        &self,
        node_of: &[u32],
        node_count: usize,
        replaced: &[(usize, Vec<u32>)],
    ) -> Result<Patched, String> {
        let mut ring_of = vec![REMOVED; self.cell_count()];
        for (r, (c, ring)) in replaced.iter().enumerate() {
            check_ring(*c, ring, node_count)?;
            ring_of[*c] = r as u32;
        }
        let is_replaced = |c: u32| c != NO_CELL && ring_of[c as usize] != REMOVED;
        let mut topo = Topology {
            node_count,
            ring_start: Vec::with_capacity(self.ring_start.len()),
            ..Default::default()
        };

        // Segments away from the replaced rings carry over (their nodes are
        // in untouched rings, whose check below covers them).
        let mut segment_of = vec![REMOVED; self.segments.len()];
        topo.segments.reserve(self.segments.len() + 8);
        topo.segment_cells.reserve(self.segments.len() + 8);
        for (s, (&[a, b], &cells)) in self.segments.iter().zip(&self.segment_cells).enumerate() {
            if !(is_replaced(cells[0]) || is_replaced(cells[1])) {
                segment_of[s] = topo.segments.len() as u32;
                topo.segments
                    .push([node_of[a as usize], node_of[b as usize]]);
                topo.segment_cells.push(cells);
            }
        }
        // The replaced rings' segments, found by their (lower, higher) node.
        let mut by_pair: HashMap<(u32, u32), u32> = HashMap::new();
        for (c, ring) in replaced {
            for (k, &a) in ring.iter().enumerate() {
                let b = ring[(k + 1) % ring.len()];
                let s = *by_pair.entry((a.min(b), a.max(b))).or_insert_with(|| {
                    topo.segments.push([a, b]);
                    topo.segment_cells.push([NO_CELL; 2]);
                    topo.segments.len() as u32 - 1
                });
                let side = usize::from(topo.segments[s as usize][0] != a);
                topo.add_side(s as usize, side, *c)?;
            }
        }

        // Rings, cell by cell.
        let entries = self.ring_nodes.len() + 8 * replaced.len();
        topo.ring_nodes.reserve(entries);
        topo.ring_segments.reserve(entries);
        topo.ring_forward.reserve(entries);
        topo.ring_start.push(0);
        for (c, &r) in ring_of.iter().enumerate() {
            match r {
                REMOVED => {
                    // Copied in bulk, renumbered; then the entries whose
                    // segment a replaced neighbour made afresh.
                    let old = self.ring_range(c);
                    let first = topo.ring_nodes.len();
                    let renamed = self.ring_nodes[old.clone()]
                        .iter()
                        .map(|&i| node_of[i as usize]);
                    topo.ring_nodes.extend(renamed);
                    let segments = self.ring_segments[old.clone()].iter();
                    topo.ring_segments
                        .extend(segments.map(|&s| segment_of[s as usize]));
                    topo.ring_forward
                        .extend_from_slice(&self.ring_forward[old.clone()]);
                    if topo.ring_nodes[first..].contains(&REMOVED) {
                        return Err(format!(
                            "cell {c} keeps its ring but a node of it was removed"
                        ));
                    }
                    if !topo.ring_segments[first..].contains(&REMOVED) {
                        topo.ring_start.push(topo.ring_nodes.len() as u32);
                        continue;
                    }
                    for (k, old) in (first..).zip(old) {
                        if topo.ring_segments[k] != REMOVED {
                            continue;
                        }
                        let [x, y] = self.segments[self.ring_segments[old] as usize];
                        let (x, y) = (node_of[x as usize], node_of[y as usize]);
                        let s = *by_pair.get(&(x.min(y), x.max(y))).ok_or_else(|| {
                            format!(
                                "cell {c}'s segment {x}-{y} is no longer in its neighbour's ring"
                            )
                        })?;
                        let forward = topo.segments[s as usize][0] == topo.ring_nodes[k];
                        topo.add_side(s as usize, usize::from(!forward), c)?;
                        topo.ring_segments[k] = s;
                        topo.ring_forward[k] = forward;
                    }
                }
                r => {
                    let ring = &replaced[r as usize].1;
                    for (k, &a) in ring.iter().enumerate() {
                        let b = ring[(k + 1) % ring.len()];
                        let s = by_pair[&(a.min(b), a.max(b))];
                        topo.ring_nodes.push(a);
                        topo.ring_segments.push(s);
                        topo.ring_forward.push(topo.segments[s as usize][0] == a);
                    }
                }
            }
            topo.ring_start.push(topo.ring_nodes.len() as u32);
        }
        self.patch_triplets(&mut topo, &ring_of, node_of, replaced);
        Ok(Patched { topo, segment_of })
    }

    /// The bending triplets of `topo` (the patched topology): those of
    /// untouched cells carry over; those of the replaced rings are found again,
    /// merging with an untouched neighbour's copy of a triplet they share.
    fn patch_triplets(
        &self,
        topo: &mut Topology,
        ring_of: &[u32],
        node_of: &[u32],
        replaced: &[(usize, Vec<u32>)],
    ) {
        let is_replaced = |c: u32| c != NO_CELL && ring_of[c as usize] != REMOVED;
        let key = |[i, j, l]: [u32; 3]| (j, i.min(l), i.max(l));
        // Triplets with a replaced owner, by their middle and end nodes.
        let mut open: HashMap<(u32, u32, u32), u32> = HashMap::new();
        topo.triplets.reserve(self.triplets.len() + 8);
        topo.triplet_cells.reserve(self.triplets.len() + 8);
        for (&t, &cells) in self.triplets.iter().zip(&self.triplet_cells) {
            let [r0, r1] = cells.map(is_replaced);
            let kept = match (r0, r1) {
                (false, false) => cells,
                (true, false) if cells[1] != NO_CELL => [cells[1], NO_CELL],
                (false, true) => [cells[0], NO_CELL],
                _ => continue,
            };
            // Untouched rings keep their nodes, so none was removed.
            let renamed = t.map(|i| node_of[i as usize]);
            if r0 || r1 {
                open.insert(key(renamed), topo.triplets.len() as u32);
            }
            topo.triplets.push(renamed);
            topo.triplet_cells.push(kept);
        }
        for (c, ring) in replaced {
            let n = ring.len();
            for k in 0..n {
                let t = [ring[(k + n - 1) % n], ring[k], ring[(k + 1) % n]];
                match open.get(&key(t)) {
                    Some(&shared) => topo.triplet_cells[shared as usize][1] = *c as u32,
                    None => {
                        open.insert(key(t), topo.triplets.len() as u32);
                        topo.triplets.push(t);
                        topo.triplet_cells.push([*c as u32, NO_CELL]);
                    }
                }
            }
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
    /// the same rings.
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
            let patched = topo
                .patched(&node_of, node_count, &replaced)
                .expect("patch");
            assert_eq!(canonical(&patched.topo), canonical(&fresh));
            for (old, &new) in patched.segment_of.iter().enumerate() {
                if new != REMOVED {
                    let renamed = topo.segments[old].map(|i| node_of[i as usize]);
                    assert_eq!(patched.topo.segments[new as usize], renamed);
                }
            }
            topo = patched.topo;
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
        let topo = Topology::from_rings(nodes, &rings).expect("tissue");
        let node_of: Vec<u32> = (0..nodes as u32).collect();
        // Cell 1's ring without its shared edge's middle node: cell 0 still has it.
        let shared_middle = rings[0][3];
        let ring: Vec<u32> = rings[1]
            .iter()
            .copied()
            .filter(|&i| i != shared_middle)
            .collect();
        let err = topo
            .patched(&node_of, nodes, &[(1, ring)])
            .expect_err("mismatch");
        assert!(err.contains("no longer in its neighbour's ring"), "{err}");
    }
}
