//! Packed, index-based view of the cell network used by the hot step loop.
//!
//! The ECS is the source of truth for topology; this structure is built from it
//! when the topology changes (and patched after remesh events, see
//! `topology_patch`), so the physics kernels never chase entity ids.

/// Marker for "no cell" in [`Topology::segment_cells`].
pub const NO_CELL: u32 = u32::MAX;

/// End of a list in [`ByNode`].
const END: u32 = u32::MAX;

/// Items (segments, triplets) listed by one node of each, to find an item by
/// its nodes among the few at that node: several times cheaper than hashing
/// every key, for the full builds (scene load, editor edits).
struct ByNode {
    /// First item of each node's list.
    head: Vec<u32>,
    /// The item after each item in its node's list.
    next: Vec<u32>,
}

impl ByNode {
    fn new(nodes: usize, items: usize) -> Self {
        Self {
            head: vec![END; nodes],
            next: Vec::with_capacity(items),
        }
    }

    /// The item listed at `node` for which `is` holds.
    fn find(&self, node: u32, is: impl Fn(usize) -> bool) -> Option<usize> {
        let mut item = self.head[node as usize];
        while item != END {
            if is(item as usize) {
                return Some(item as usize);
            }
            item = self.next[item as usize];
        }
        None
    }

    /// Lists the next item (numbered in the order they are added) at `node`.
    fn add(&mut self, node: u32) {
        self.next.push(self.head[node as usize]);
        self.head[node as usize] = self.next.len() as u32 - 1;
    }
}

/// Items listed by node in one array (compressed rows): no allocation per
/// node, for analyses that every remesh event repeats.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct NodeLists<T> {
    /// Start of each node's items; length nodes + 1.
    start: Vec<u32>,
    items: Vec<T>,
}

impl<T: Copy> NodeLists<T> {
    /// Lists each item of the (node, item) `pairs` at its node, in the pairs' order.
    pub fn new(nodes: usize, pairs: &[(u32, T)]) -> Self {
        let mut start = vec![0u32; nodes + 1];
        for &(n, _) in pairs {
            start[n as usize + 1] += 1;
        }
        for i in 0..nodes {
            start[i + 1] += start[i];
        }
        let mut next = start.clone();
        let mut items = pairs
            .first()
            .map_or(Vec::new(), |&(_, t)| vec![t; pairs.len()]);
        for &(n, t) in pairs {
            items[next[n as usize] as usize] = t;
            next[n as usize] += 1;
        }
        Self { start, items }
    }

    /// The items at `node`.
    pub fn at(&self, node: u32) -> &[T] {
        let i = node as usize;
        &self.items[self.start[i] as usize..self.start[i + 1] as usize]
    }

    /// Number of nodes.
    pub fn nodes(&self) -> usize {
        self.start.len() - 1
    }
}

/// Index-based topology of the cell network: segments, rings and bending triplets.
///
/// Rings are counter-clockwise. `ring_segments[k]` joins `ring_nodes[k]` to the next
/// node of the same ring; `ring_forward[k]` tells whether that ring traverses the
/// segment from its first node to its second.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Topology {
    /// Number of nodes.
    pub node_count: usize,
    /// End nodes of each segment, in the order that defines its tangent.
    pub segments: Vec<[u32; 2]>,
    /// The cells on each side of a segment: `[0]` traverses it forwards
    /// (first node to second) in its CCW ring, `[1]` backwards; [`NO_CELL`] if absent.
    pub segment_cells: Vec<[u32; 2]>,
    /// Start of each cell's ring in `ring_nodes`/`ring_segments`; length `cells + 1`.
    pub ring_start: Vec<u32>,
    /// Node indices of all rings, concatenated.
    pub ring_nodes: Vec<u32>,
    /// Segment indices of all rings, concatenated (segment k leaves node k).
    pub ring_segments: Vec<u32>,
    /// Whether the ring traverses `ring_segments[k]` from its first to its second node.
    pub ring_forward: Vec<bool>,
    /// Bending triplets (i, j, k): consecutive nodes of a ring, each counted once
    /// even when two rings share it.
    pub triplets: Vec<[u32; 3]>,
    /// The one or two cells whose ring contains each triplet ([`NO_CELL`] if one).
    pub triplet_cells: Vec<[u32; 2]>,
}

impl Topology {
    /// Number of cells.
    pub fn cell_count(&self) -> usize {
        self.ring_start.len().saturating_sub(1)
    }

    /// Range of ring entries of cell `c` in `ring_nodes`/`ring_segments`.
    pub fn ring_range(&self, c: usize) -> std::ops::Range<usize> {
        self.ring_start[c] as usize..self.ring_start[c + 1] as usize
    }

    /// Node indices of the ring of cell `c`, counter-clockwise.
    pub fn ring(&self, c: usize) -> &[u32] {
        &self.ring_nodes[self.ring_range(c)]
    }

    /// Each (node, segment) pair of the segments at the nodes flagged in `at`
    /// (one flag per node; see [`node_flags`]), in segment order. Every cell
    /// at a node has its two segments there, so their sides give the cells
    /// too, without reading the rings.
    pub fn segments_at<'a>(&'a self, at: &'a [bool]) -> impl Iterator<Item = (u32, u32)> + 'a {
        (0u32..)
            .zip(self.segments.iter().copied())
            .flat_map(move |(s, ends)| {
                ends.into_iter()
                    .filter(|&n| at[n as usize])
                    .map(move |n| (n, s))
            })
    }

    /// Whether segment `s` is shared by two cells (an inner boundary).
    pub fn is_shared(&self, s: usize) -> bool {
        self.segment_cells[s][0] != NO_CELL && self.segment_cells[s][1] != NO_CELL
    }

    /// Builds the topology from CCW rings of node indices: segments follow from
    /// consecutive node pairs, so a pair that appears in two rings (in opposite
    /// directions) becomes one shared segment.
    ///
    /// Returns an error naming the problem if a directed pair appears twice or a
    /// pair is used by more than two rings.
    pub fn from_rings(node_count: usize, rings: &[Vec<u32>]) -> Result<Self, MeshError> {
        let entries: usize = rings.iter().map(Vec::len).sum();
        // Segments number between half the ring entries (all shared) and all.
        let mut topo = Topology {
            node_count,
            segments: Vec::with_capacity(entries),
            segment_cells: Vec::with_capacity(entries),
            ring_start: Vec::with_capacity(rings.len() + 1),
            ring_nodes: Vec::with_capacity(entries),
            ring_segments: Vec::with_capacity(entries),
            ring_forward: Vec::with_capacity(entries),
            triplets: Vec::with_capacity(entries),
            triplet_cells: Vec::with_capacity(entries),
        };
        // Segments by their lower node.
        let mut by_low = ByNode::new(node_count, entries);
        topo.ring_start.push(0);
        for (c, ring) in rings.iter().enumerate() {
            check_ring(c, ring, node_count)?;
            for (k, &a) in ring.iter().enumerate() {
                let b = ring[(k + 1) % ring.len()];
                let (low, high) = (a.min(b), a.max(b));
                let found = by_low.find(low, |s| topo.segments[s].contains(&high));
                let (seg, forward) = match found {
                    Some(s_us) => {
                        let forward = topo.segments[s_us][0] == a;
                        let side = if forward { 0 } else { 1 };
                        topo.add_side(s_us, side, c)?;
                        (s_us as u32, forward)
                    }
                    None => {
                        let s = topo.segments.len() as u32;
                        topo.segments.push([a, b]);
                        topo.segment_cells.push([c as u32, NO_CELL]);
                        by_low.add(low);
                        (s, true)
                    }
                };
                topo.ring_nodes.push(a);
                topo.ring_segments.push(seg);
                topo.ring_forward.push(forward);
            }
            topo.ring_start.push(topo.ring_nodes.len() as u32);
        }
        topo.build_triplets();
        Ok(topo)
    }

    /// Records cell `c` on `side` of segment `s`, which must be free there.
    pub(super) fn add_side(&mut self, s: usize, side: usize, c: usize) -> Result<(), MeshError> {
        let other = self.segment_cells[s][side];
        if other != NO_CELL {
            return Err(same_direction(self.segments[s], side, other, c as u32));
        }
        self.segment_cells[s][side] = c as u32;
        Ok(())
    }

    /// Collects the bending triplets of all rings, merging the two copies of a
    /// triplet that lies along a shared boundary.
    fn build_triplets(&mut self) {
        // Triplets by their middle node.
        let mut by_middle = ByNode::new(self.node_count, self.ring_nodes.len());
        self.triplets.clear();
        self.triplet_cells.clear();
        for c in 0..self.cell_count() {
            let ring =
                &self.ring_nodes[self.ring_start[c] as usize..self.ring_start[c + 1] as usize];
            let n = ring.len();
            for k in 0..n {
                let (i, j, l) = (ring[(k + n - 1) % n], ring[k], ring[(k + 1) % n]);
                let triplets = &self.triplets;
                let same = |t: usize| {
                    let [ti, _, tl] = triplets[t];
                    (ti, tl) == (i, l) || (ti, tl) == (l, i)
                };
                match by_middle.find(j, same) {
                    Some(t) => self.triplet_cells[t][1] = c as u32,
                    None => {
                        by_middle.add(j);
                        self.triplets.push([i, j, l]);
                        self.triplet_cells.push([c as u32, NO_CELL]);
                    }
                }
            }
        }
    }
}

/// Why rings of packed node indices do not make a valid topology.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum MeshError {
    /// A ring has fewer than three nodes.
    #[error("cell {cell} has {nodes} nodes; a cell needs at least 3")]
    TooFewNodes {
        /// Packed cell index.
        cell: usize,
        /// Nodes of its ring.
        nodes: usize,
    },
    /// A ring refers to a node index beyond the node count.
    #[error("cell {cell} refers to node index {node} beyond {nodes} nodes")]
    NodeOutOfRange {
        /// Packed cell index.
        cell: usize,
        /// The node index.
        node: u32,
        /// Number of nodes.
        nodes: usize,
    },
    /// A ring repeats a node consecutively.
    #[error("cell {cell} repeats node {node} consecutively")]
    RepeatedNode {
        /// Packed cell index.
        cell: usize,
        /// The node index.
        node: u32,
    },
    /// Two rings traverse a segment in the same direction.
    #[error(
        "segment {}-{} is traversed in the same direction by cells {} and {}; \
         adhering cells must traverse a shared boundary in opposite directions (both CCW)",
        nodes[0], nodes[1], cells[0], cells[1]
    )]
    SameDirection {
        /// The segment's end nodes in the direction both traverse it.
        nodes: [u32; 2],
        /// The two cells.
        cells: [u32; 2],
    },
    /// A patch kept a cell's ring although one of its nodes was removed.
    #[error("cell {cell} keeps its ring but a node of it was removed")]
    RemovedNodeKept {
        /// Packed cell index.
        cell: usize,
    },
    /// A patch would make two segments one.
    #[error("segments {first} and {second} both become segment {}-{}", nodes[0], nodes[1])]
    SegmentsMerge {
        /// The two old segments.
        first: u32,
        /// The second of them.
        second: u32,
        /// The end nodes of the segment both would become.
        nodes: [u32; 2],
    },
    /// A patch removed a segment that a kept ring still uses.
    #[error("cell {cell}'s segment {}-{} is no longer in its neighbour's ring", nodes[0], nodes[1])]
    LostFromNeighbour {
        /// The kept cell.
        cell: u32,
        /// The segment's end nodes.
        nodes: [u32; 2],
    },
}

/// The error for cells `other` and `c` on the same `side` of the segment with
/// end nodes `nodes`.
pub(super) fn same_direction(nodes: [u32; 2], side: usize, other: u32, c: u32) -> MeshError {
    let nodes = if side == 0 {
        nodes
    } else {
        [nodes[1], nodes[0]]
    };
    MeshError::SameDirection {
        nodes,
        cells: [other, c],
    }
}

/// One flag per node of `count`, set for `nodes`.
pub fn node_flags(count: usize, nodes: &[u32]) -> Vec<bool> {
    let mut flags = vec![false; count];
    for &i in nodes {
        flags[i as usize] = true;
    }
    flags
}

/// Checks that ring `ring` of cell `c` is a ring of at least 3 of `node_count` nodes.
pub(super) fn check_ring(c: usize, ring: &[u32], node_count: usize) -> Result<(), MeshError> {
    if ring.len() < 3 {
        return Err(MeshError::TooFewNodes {
            cell: c,
            nodes: ring.len(),
        });
    }
    for (k, &a) in ring.iter().enumerate() {
        let b = ring[(k + 1) % ring.len()];
        if a as usize >= node_count {
            return Err(MeshError::NodeOutOfRange {
                cell: c,
                node: a,
                nodes: node_count,
            });
        }
        if a == b {
            return Err(MeshError::RepeatedNode { cell: c, node: a });
        }
    }
    Ok(())
}
