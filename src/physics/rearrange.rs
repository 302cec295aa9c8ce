//! Where the cells' adhesion changes and how: attachment of two free
//! surfaces, detachment of a short common boundary, release of a cell that
//! touches others at one node only, and the split of a junction of four or
//! more boundaries (neighbour exchange). Each is found in the packed state
//! and described as a [`Rearrangement`]: new rings for the cells involved,
//! the nodes it makes and the nodes it moves. The topology system applies it
//! to the ECS (docs/model.md section 13 states the rules).

use super::crossing::{segments_cross, self_crossing};
use super::geometry::closest_on_segment;
use super::mesh::{NO_CELL, NodeLists, Topology};
use super::packed::Packed;
use super::tension::rule_tension;
use glam::DVec2;

/// A node of a rearranged ring: one of the packed state's (by index), or
/// one the rearrangement makes (by index into [`Rearrangement::new_nodes`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RingNode {
    /// An existing node.
    Old(u32),
    /// A node the rearrangement makes.
    New(usize),
}

/// A change of some cells' rings, in packed indices.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Rearrangement {
    /// The new counter-clockwise ring of each cell it changes.
    pub rings: Vec<(u32, Vec<RingNode>)>,
    /// Nodes it makes: position, and the node each copies (its velocity).
    pub new_nodes: Vec<(DVec2, u32)>,
    /// Existing nodes it moves, to their new positions.
    pub moves: Vec<(u32, DVec2)>,
    /// Existing nodes it merges, splits or copies (for the event log).
    pub nodes: Vec<u32>,
    /// The two cells it makes neighbours with a new common boundary, if any.
    pub joined: Option<(u32, u32)>,
}

impl Rearrangement {
    /// Where `node` is after the rearrangement.
    pub fn position(&self, pos: &[DVec2], node: RingNode) -> DVec2 {
        match node {
            RingNode::New(k) => self.new_nodes[k].0,
            RingNode::Old(n) => self
                .moves
                .iter()
                .find(|m| m.0 == n)
                .map_or(pos[n as usize], |m| m.1),
        }
    }

    /// The cells it changes, ascending.
    pub fn cells(&self) -> Vec<u32> {
        let mut cells: Vec<u32> = self.rings.iter().map(|r| r.0).collect();
        cells.sort_unstable();
        cells
    }

    /// Whether every new ring is counter-clockwise and free of crossings.
    pub fn keeps_rings_simple(&self, pos: &[DVec2]) -> bool {
        self.rings.iter().all(|(_, ring)| {
            let points: Vec<DVec2> = ring.iter().map(|&n| self.position(pos, n)).collect();
            polygon_area(&points) > 0.0 && !self_crossing(&points)
        })
    }
}

/// Signed area of a closed polygon (positive when counter-clockwise).
fn polygon_area(points: &[DVec2]) -> f64 {
    let n = points.len();
    let o = points[0];
    0.5 * (1..n.saturating_sub(1))
        .map(|k| (points[k] - o).perp_dot(points[k + 1] - o))
        .sum::<f64>()
}

/// The segments at each node of a topology, for the searches below.
#[derive(Clone, Debug, Default)]
pub struct Incidence {
    segments: NodeLists<u32>,
}

impl Incidence {
    /// The incidence of `topo`.
    pub fn new(topo: &Topology) -> Self {
        let pairs: Vec<(u32, u32)> = (0u32..)
            .zip(&topo.segments)
            .flat_map(|(s, &[a, b])| [(a, s), (b, s)])
            .collect();
        Self {
            segments: NodeLists::new(topo.node_count, &pairs),
        }
    }

    /// The segments at `node`.
    pub fn segments_at(&self, node: u32) -> &[u32] {
        self.segments.at(node)
    }

    /// The cell `node` belongs to, if it belongs to one cell only (two free
    /// segments of that cell).
    pub fn only_cell(&self, topo: &Topology, node: u32) -> Option<u32> {
        let at = self.segments_at(node);
        if at.len() != 2 {
            return None;
        }
        let sides = |s: u32| topo.segment_cells[s as usize];
        let (a, b) = (sides(at[0]), sides(at[1]));
        (a[1] == NO_CELL && b[1] == NO_CELL && a[0] == b[0]).then_some(a[0])
    }

    /// The cells at `node`, ascending and without repeats.
    pub fn cells_at(&self, topo: &Topology, node: u32) -> Vec<u32> {
        let mut cells: Vec<u32> = self
            .segments_at(node)
            .iter()
            .flat_map(|&s| topo.segment_cells[s as usize])
            .filter(|&c| c != NO_CELL)
            .collect();
        cells.sort_unstable();
        cells.dedup();
        cells
    }
}

/// The other end of segment `s` from `node`.
fn other_end(topo: &Topology, s: u32, node: u32) -> u32 {
    let [a, b] = topo.segments[s as usize];
    if a == node { b } else { a }
}

/// Whether segment `s` is free (a cell on one side only).
fn is_free(topo: &Topology, s: u32) -> bool {
    topo.segment_cells[s as usize][1] == NO_CELL
}

/// The cell on the side of free segment `s`.
fn free_cell(topo: &Topology, s: u32) -> Option<u32> {
    let [c0, c1] = topo.segment_cells[s as usize];
    (c1 == NO_CELL && c0 != NO_CELL).then_some(c0)
}

/// Distance from `p` to the free surface of cell `c`.
fn distance_to_free_surface(packed: &Packed, c: usize, p: DVec2) -> f64 {
    let topo = &packed.topo;
    let range = topo.ring_range(c);
    topo.ring_segments[range]
        .iter()
        .filter(|&&s| is_free(topo, s))
        .map(|&s| {
            let [a, b] = topo.segments[s as usize];
            p.distance(closest_on_segment(p, packed.pos[a as usize], packed.pos[b as usize]).0)
        })
        .fold(f64::INFINITY, f64::min)
}

/// The closest point to `p` on the polyline `line`, and its arc length
/// along it.
fn closest_on_polyline(line: &[DVec2], p: DVec2) -> (DVec2, f64) {
    let (mut best, mut best_d2, mut best_s, mut arc) = (line[0], f64::INFINITY, 0.0, 0.0);
    for w in line.windows(2) {
        let (q, u) = closest_on_segment(p, w[0], w[1]);
        let d2 = p.distance_squared(q);
        let l = w[0].distance(w[1]);
        if d2 < best_d2 {
            (best, best_d2, best_s) = (q, d2, arc + u * l);
        }
        arc += l;
    }
    (best, best_s)
}

/// A run of consecutive ring positions of one cell, with the ring
/// positions just before and after it.
#[derive(Clone, Debug, PartialEq)]
struct Stretch {
    /// Ring positions of the run, in ring order (may be empty).
    run: Vec<usize>,
    /// Ring position before the run and after it.
    before: usize,
    after: usize,
}

/// The longest run of ring positions of cell `c` around `start` (ring
/// positions `start_before` and `start_after` around an empty start when
/// `start` is None) whose nodes pass `take`, at most `ring_len - 2` long.
fn grow_stretch(
    ring: &[u32],
    start: Option<usize>,
    gap: (usize, usize),
    take: impl Fn(u32) -> bool,
) -> Stretch {
    let n = ring.len();
    let Some(start) = start else {
        return Stretch {
            run: Vec::new(),
            before: gap.0,
            after: gap.1,
        };
    };
    let (mut first, mut last) = (start, start);
    let mut len = 1;
    while len + 2 < n {
        let next = (last + 1) % n;
        if !take(ring[next]) {
            break;
        }
        last = next;
        len += 1;
    }
    while len + 2 < n {
        let prev = (first + n - 1) % n;
        if !take(ring[prev]) {
            break;
        }
        first = prev;
        len += 1;
    }
    Stretch {
        run: (0..len).map(|k| (first + k) % n).collect(),
        before: (first + n - 1) % n,
        after: (last + 1) % n,
    }
}

/// The attachment at contact candidate (free node `node`, free segment
/// `segment`) closer than `distance`: the stretch of the node's cell whose
/// nodes are closer than `distance` to the other cell's free surface, and
/// the stretch of the other cell closer to the first's, become one shared
/// boundary. Its nodes are the nodes of both stretches in their order along
/// the boundary, each moved half way to the other surface; a node of the
/// second stretch closer than half the distance to its neighbour on the
/// boundary merges into that neighbour. None when the pair does not attach:
/// the node or the segment's nodes belong to more than one cell, both are of
/// one cell, the boundary would have one node, or a ring would fold.
pub fn attachment(
    packed: &Packed,
    inc: &Incidence,
    node: u32,
    segment: u32,
    distance: f64,
) -> Option<Rearrangement> {
    let topo = &packed.topo;
    let pos = &packed.pos;
    let a = inc.only_cell(topo, node)?;
    let b = free_cell(topo, segment)?;
    if a == b {
        return None;
    }
    let [s0, s1] = topo.segments[segment as usize];
    let ps = closest_on_segment(pos[node as usize], pos[s0 as usize], pos[s1 as usize]).0;
    if pos[node as usize].distance(ps) >= distance {
        return None;
    }
    let near = |cell: u32, other: u32, n: u32| {
        inc.only_cell(topo, n) == Some(cell)
            && distance_to_free_surface(packed, other as usize, pos[n as usize]) < distance
    };
    let ring_a = topo.ring(a as usize);
    let ring_b = topo.ring(b as usize);
    let at_a = ring_a.iter().position(|&n| n == node)?;
    let stretch_a = grow_stretch(ring_a, Some(at_a), (0, 0), |n| near(a, b, n));
    // The segment runs from ring position k to k + 1 of b (b is its cell[0]).
    let k = ring_b.iter().position(|&n| n == s0)?;
    let k1 = (k + 1) % ring_b.len();
    let start_b = if near(b, a, ring_b[k]) {
        Some(k)
    } else if near(b, a, ring_b[k1]) {
        Some(k1)
    } else {
        None
    };
    let stretch_b = grow_stretch(ring_b, start_b, (k, k1), |n| near(b, a, n));
    let line = |ring: &[u32], s: &Stretch| -> Vec<DVec2> {
        std::iter::once(s.before)
            .chain(s.run.iter().copied())
            .chain(std::iter::once(s.after))
            .map(|i| pos[ring[i] as usize])
            .collect()
    };
    let (line_a, line_b) = (line(ring_a, &stretch_a), line(ring_b, &stretch_b));
    // Both stretches in the order of a's ring: b's runs the other way.
    let mut merged: Vec<(f64, RingNode, DVec2, bool)> = Vec::new();
    for &i in &stretch_a.run {
        let p = pos[ring_a[i] as usize];
        let (_, s) = closest_on_polyline(&line_a, p);
        let (q, _) = closest_on_polyline(&line_b, p);
        merged.push((s, RingNode::Old(ring_a[i]), 0.5 * (p + q), true));
    }
    let mut previous = f64::NEG_INFINITY;
    for &i in stretch_b.run.iter().rev() {
        let p = pos[ring_b[i] as usize];
        let (q, s) = closest_on_polyline(&line_a, p);
        if s < previous {
            // The surfaces do not face each other in order.
            return None;
        }
        previous = s;
        merged.push((s, RingNode::Old(ring_b[i]), 0.5 * (p + q), false));
    }
    merged.sort_by(|x, y| x.0.total_cmp(&y.0).then(y.3.cmp(&x.3)));
    let mut path: Vec<(RingNode, DVec2, bool)> = Vec::with_capacity(merged.len());
    for (_, n, p, of_a) in merged {
        if let Some(last) = path.last()
            && last.2 != of_a
            && last.1.distance(p) < 0.5 * distance
        {
            if !of_a {
                continue;
            }
            // The last one is b's: a's node takes its place.
            path.pop();
        }
        path.push((n, p, of_a));
    }
    if path.len() < 2 {
        return None;
    }
    let boundary: Vec<RingNode> = path.iter().map(|p| p.0).collect();
    let ring_with = |ring: &[u32], s: &Stretch, middle: &mut dyn Iterator<Item = RingNode>| {
        let n = ring.len();
        let mut out: Vec<RingNode> = Vec::with_capacity(n + boundary.len());
        let mut i = s.after;
        loop {
            out.push(RingNode::Old(ring[i]));
            if i == s.before {
                break;
            }
            i = (i + 1) % n;
        }
        out.extend(middle);
        out
    };
    let new_a = ring_with(ring_a, &stretch_a, &mut boundary.iter().copied());
    let new_b = ring_with(ring_b, &stretch_b, &mut boundary.iter().rev().copied());
    let moves: Vec<(u32, DVec2)> = path
        .iter()
        .filter_map(|&(n, p, _)| match n {
            RingNode::Old(n) => Some((n, p)),
            RingNode::New(_) => None,
        })
        .collect();
    let mut nodes: Vec<u32> = stretch_a
        .run
        .iter()
        .map(|&i| ring_a[i])
        .chain(stretch_b.run.iter().map(|&i| ring_b[i]))
        .collect();
    nodes.sort_unstable();
    let edit = Rearrangement {
        rings: vec![(a, new_a), (b, new_b)],
        new_nodes: Vec::new(),
        moves,
        nodes,
        joined: Some((a, b)),
    };
    edit.keeps_rings_simple(pos).then_some(edit)
}

/// The common boundaries that reach the free surface (one of their nodes
/// ends a free segment): only these detach. Of each pair of adhering cells
/// (lower cell first) whose boundary does, the segments the two share,
/// sorted by pair. The list changes only with the topology, so a step sums
/// the lengths of a few boundaries instead of scanning every segment.
pub fn surface_boundaries(packed: &Packed, inc: &Incidence) -> Vec<((u32, u32), Vec<u32>)> {
    let topo = &packed.topo;
    let at_surface = |n: u32| inc.segments_at(n).iter().any(|&t| is_free(topo, t));
    let mut pairs: Vec<(u32, u32)> = topo
        .segment_cells
        .iter()
        .zip(&topo.segments)
        .filter(|&(&[_, c1], ends)| c1 != NO_CELL && ends.iter().any(|&n| at_surface(n)))
        .map(|(&[c0, c1], _)| (c0.min(c1), c0.max(c1)))
        .collect();
    pairs.sort_unstable();
    pairs.dedup();
    pairs
        .into_iter()
        .map(|(a, b)| {
            let range = topo.ring_range(a as usize);
            let shared = topo.ring_segments[range]
                .iter()
                .copied()
                .filter(|&s| topo.segment_cells[s as usize].contains(&b))
                .collect();
            ((a, b), shared)
        })
        .collect()
}

/// The detachment of cells `a` and `b` (their whole common boundary): `b`
/// gets its own copy of every node of the boundary that no third cell
/// holds, and both sides move `gap / 2` apart along the boundary's normal,
/// so that the new free surfaces do not start on top of each other. None
/// when no node could be copied (every node of the boundary is on a third
/// cell: a junction for neighbour exchange, not a detachment).
pub fn detachment(
    packed: &Packed,
    inc: &Incidence,
    a: u32,
    b: u32,
    gap: f64,
) -> Option<Rearrangement> {
    let topo = &packed.topo;
    let pos = &packed.pos;
    let range = topo.ring_range(a as usize);
    let ring_a = &topo.ring_nodes[range.clone()];
    let n = ring_a.len();
    // a's ring positions on the common boundary, and a's direction there.
    let shared_with_b = |k: usize| {
        let s = topo.ring_segments[range.start + k % n] as usize;
        topo.segment_cells[s].contains(&b)
    };
    let mut copies: Vec<(u32, DVec2, DVec2)> = Vec::new();
    for k in 0..n {
        let (before, after) = (shared_with_b(k + n - 1), shared_with_b(k));
        if !before && !after {
            continue;
        }
        let node = ring_a[k];
        if inc.cells_at(topo, node).iter().any(|&c| c != a && c != b) {
            continue;
        }
        let (prev, next) = (ring_a[(k + n - 1) % n], ring_a[(k + 1) % n]);
        let p = pos[node as usize];
        let tangent = match (before, after) {
            (true, true) => pos[next as usize] - pos[prev as usize],
            (true, false) => p - pos[prev as usize],
            _ => pos[next as usize] - p,
        }
        .normalize_or_zero();
        // a's interior is on the left of its direction.
        let inward = tangent.perp();
        copies.push((node, p + 0.5 * gap * inward, p - 0.5 * gap * inward));
    }
    if copies.is_empty() {
        return None;
    }
    let copy_of = |node: u32| copies.iter().position(|c| c.0 == node);
    let new_b: Vec<RingNode> = topo
        .ring(b as usize)
        .iter()
        .map(|&m| copy_of(m).map_or(RingNode::Old(m), RingNode::New))
        .collect();
    let new_a: Vec<RingNode> = ring_a.iter().map(|&m| RingNode::Old(m)).collect();
    let edit = Rearrangement {
        rings: vec![(a, new_a), (b, new_b)],
        new_nodes: copies.iter().map(|c| (c.2, c.0)).collect(),
        moves: copies.iter().map(|c| (c.0, c.1)).collect(),
        nodes: copies.iter().map(|c| c.0).collect(),
        joined: None,
    };
    edit.keeps_rings_simple(pos).then_some(edit)
}

/// A cell at `node` whose two segments there are both free while other
/// cells hold the node too: it touches them at that node only. The first
/// such cell, if any.
pub fn pinched_cell(topo: &Topology, inc: &Incidence, node: u32) -> Option<u32> {
    let at = inc.segments_at(node);
    if at.len() < 4 {
        return None;
    }
    let cells = inc.cells_at(topo, node);
    cells.into_iter().find(|&c| {
        at.iter()
            .filter(|&&s| topo.segment_cells[s as usize].contains(&c))
            .all(|&s| is_free(topo, s))
    })
}

/// The release of cell `c` pinched at `node` (see [`pinched_cell`]): `c`
/// gets its own copy of the node, a quarter of its shorter segment there
/// into its interior.
pub fn pinch_release(packed: &Packed, c: u32, node: u32) -> Option<Rearrangement> {
    let topo = &packed.topo;
    let pos = &packed.pos;
    let ring = topo.ring(c as usize);
    let n = ring.len();
    let k = ring.iter().position(|&m| m == node)?;
    let p = pos[node as usize];
    let (to_prev, to_next) = (
        pos[ring[(k + n - 1) % n] as usize] - p,
        pos[ring[(k + 1) % n] as usize] - p,
    );
    // The interior turns counter-clockwise from the next node to the previous one.
    let angle = to_next.angle_to(to_prev).rem_euclid(std::f64::consts::TAU);
    let inward = DVec2::from_angle(0.5 * angle).rotate(to_next.normalize_or_zero());
    let depth = 0.25 * to_prev.length().min(to_next.length());
    let new_ring = ring
        .iter()
        .map(|&m| {
            if m == node {
                RingNode::New(0)
            } else {
                RingNode::Old(m)
            }
        })
        .collect();
    let edit = Rearrangement {
        rings: vec![(c, new_ring)],
        new_nodes: vec![(p + depth * inward, node)],
        moves: Vec::new(),
        nodes: vec![node],
        joined: None,
    };
    edit.keeps_rings_simple(pos).then_some(edit)
}

/// The tension a new segment between the cells on its two sides would
/// carry: what the inner-tension convention fixes for a boundary, else (and
/// for a free segment) the cells' rules at their side (relative direction
/// cos 0), an estimate of what the rules will give it.
fn new_segment_tension(packed: &Packed, sides: Sides) -> f64 {
    let side = |c: u32| rule_tension(&packed.rules[c as usize], 0.0);
    match sides {
        (Some(x), Some(y)) => packed
            .fixed_boundary_tension(x, y)
            .unwrap_or_else(|| side(x) + side(y)),
        (Some(x), None) | (None, Some(x)) => side(x),
        (None, None) => 0.0,
    }
}

/// A candidate split of a junction: how hard its runs pull apart less the
/// new segment's pull back, the first segment and length of the first run
/// (in the order around the node), the pull's difference, and the cells on
/// the new segment's two sides (`None`: the outside).
type Split = (f64, usize, usize, DVec2, Sides);

/// The cells on the two sides of a segment (`None`: the outside).
pub type Sides = (Option<u32>, Option<u32>);

/// The split of `node`, a junction of four or more segments, into two
/// junctions of at least three joined by a new segment of length `length`
/// (neighbour exchange). Among the splits of the segments, in their order
/// around the node, into two runs of at least two, it takes the one whose
/// runs' tensions pull apart the hardest (the difference of the sums of
/// tension times unit direction over each run), along that difference.
/// A split whose new segment would border cells for which `forbidden`
/// holds (the two cells, or one cell and `None` for the outside of a free
/// segment), or no cell at all, is not taken; None when none is left or the
/// rings would fold. Returns the rearrangement and the new segment's sides.
pub fn junction_split(
    packed: &Packed,
    inc: &Incidence,
    node: u32,
    length: f64,
    forbidden: impl Fn(Option<u32>, Option<u32>) -> bool,
) -> Option<(Rearrangement, Sides)> {
    let topo = &packed.topo;
    let pos = &packed.pos;
    let p = pos[node as usize];
    let mut around: Vec<(f64, u32, DVec2)> = inc
        .segments_at(node)
        .iter()
        .map(|&s| {
            let d = (pos[other_end(topo, s, node) as usize] - p).normalize_or_zero();
            (d.y.atan2(d.x), s, d)
        })
        .collect();
    let m = around.len();
    if m < 4 {
        return None;
    }
    around.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
    // Each cell at the node enters by one segment and leaves by another.
    let cells = inc.cells_at(topo, node);
    let passes: Vec<(u32, u32, u32)> = cells
        .iter()
        .filter_map(|&c| {
            let range = topo.ring_range(c as usize);
            let ring = &topo.ring_nodes[range.clone()];
            let k = ring.iter().position(|&x| x == node)?;
            let n = ring.len();
            let out = topo.ring_segments[range.start + k];
            let into = topo.ring_segments[range.start + (k + n - 1) % n];
            Some((c, into, out))
        })
        .collect();
    // The cell in the wedge turning counter-clockwise from segment s to t.
    let wedge = |s: u32, t: u32| passes.iter().find(|w| w.2 == s && w.1 == t).map(|w| w.0);
    let pull = |run: &mut dyn Iterator<Item = usize>| -> DVec2 {
        run.map(|i| packed.gamma[around[i].1 as usize] * around[i].2)
            .sum()
    };
    let mut best: Option<Split> = None;
    for first in 0..m {
        for len in 2..=m - 2 {
            let last = (first + len - 1) % m;
            let (after, before) = ((last + 1) % m, (first + m - 1) % m);
            let sides = (
                wedge(around[last].1, around[after].1),
                wedge(around[before].1, around[first].1),
            );
            if sides == (None, None) || forbidden(sides.0, sides.1) {
                continue;
            }
            let one = pull(&mut (0..len).map(|k| (first + k) % m));
            let other = pull(&mut (len..m).map(|k| (first + k) % m));
            let apart = one - other;
            // The new segment's own tension pulls its two ends together.
            let strength = apart.length() - 2.0 * new_segment_tension(packed, sides);
            if best.is_none_or(|b| strength > b.0 + 1e-12) {
                best = Some((strength, first, len, apart, sides));
            }
        }
    }
    let (_, first, len, apart, sides) = best?;
    let joined = match sides {
        (Some(x), Some(y)) => Some((x, y)),
        _ => None,
    };
    let in_one = |s: u32| (0..len).any(|k| around[(first + k) % m].1 == s);
    let direction = if apart.length() > 1e-12 {
        apart.normalize()
    } else {
        let mean =
            |run: &mut dyn Iterator<Item = usize>| -> DVec2 { run.map(|i| around[i].2).sum() };
        (mean(&mut (0..len).map(|k| (first + k) % m))
            - mean(&mut (len..m).map(|k| (first + k) % m)))
        .normalize_or_zero()
    };
    let (p1, p2) = (p + 0.5 * length * direction, p - 0.5 * length * direction);
    let (one, two) = (RingNode::Old(node), RingNode::New(0));
    let rings = passes
        .iter()
        .map(|&(c, into, out)| {
            let here: Vec<RingNode> = match (in_one(into), in_one(out)) {
                (true, true) => vec![one],
                (false, false) => vec![two],
                (true, false) => vec![one, two],
                (false, true) => vec![two, one],
            };
            let ring = topo
                .ring(c as usize)
                .iter()
                .flat_map(|&x| {
                    if x == node {
                        here.clone()
                    } else {
                        vec![RingNode::Old(x)]
                    }
                })
                .collect();
            (c, ring)
        })
        .collect();
    let edit = Rearrangement {
        rings,
        new_nodes: vec![(p2, node)],
        moves: vec![(node, p1)],
        nodes: vec![node],
        joined,
    };
    // The segments at the two new junctions must not cross each other.
    let ends: Vec<(DVec2, DVec2)> = around
        .iter()
        .map(|&(_, s, _)| {
            let q = pos[other_end(topo, s, node) as usize];
            (if in_one(s) { p1 } else { p2 }, q)
        })
        .chain(std::iter::once((p1, p2)))
        .collect();
    let crossing = ends.iter().enumerate().any(|(i, &(a, b))| {
        ends[i + 1..]
            .iter()
            .any(|&(c, d)| segments_cross(a, b, c, d))
    });
    (!crossing && edit.keeps_rings_simple(pos)).then_some((edit, sides))
}

/// Whether merging the two three-way junctions at the ends of shared segment
/// `s` would be resolved straight back by [`junction_split`]: at the merged
/// node (the segment's midpoint) the runs of the segments as they were (those
/// of each end) pull apart harder than the runs that exchange neighbours,
/// each less twice the tension of the segment that would join them (`s`'s
/// own, or the exchanged segment's).
/// Remeshing then keeps the short segment instead of collapsing it, so that
/// a junction is not merged and split again and again (a T1 transition
/// taken back at once). False when an end is not a three-way junction.
pub fn merge_reverts(packed: &Packed, inc: &Incidence, s: u32) -> bool {
    let topo = &packed.topo;
    let [a, b] = topo.segments[s as usize];
    let others = |n: u32| -> Vec<u32> {
        inc.segments_at(n)
            .iter()
            .copied()
            .filter(|&t| t != s)
            .collect()
    };
    let (at_a, at_b) = (others(a), others(b));
    if at_a.len() != 2 || at_b.len() != 2 || packed.gamma.len() != topo.segments.len() {
        return false;
    }
    let m = 0.5 * (packed.pos[a as usize] + packed.pos[b as usize]);
    let pull = |t: u32, from: u32| {
        let d = (packed.pos[other_end(topo, t, from) as usize] - m).normalize_or_zero();
        (d.y.atan2(d.x), packed.gamma[t as usize] * d, from == a)
    };
    let mut around: Vec<(f64, DVec2, bool)> = at_a
        .iter()
        .map(|&t| pull(t, a))
        .chain(at_b.iter().map(|&t| pull(t, b)))
        .collect();
    around.sort_by(|x, y| x.0.total_cmp(&y.0));
    let pair = |i: usize, j: usize| around[i].1 + around[j].1;
    // In order around the node, each end's two segments are neighbours.
    let (kept, exchanged) = if around[0].2 == around[1].2 {
        (pair(0, 1) - pair(2, 3), pair(1, 2) - pair(3, 0))
    } else if around[1].2 == around[2].2 {
        (pair(1, 2) - pair(3, 0), pair(0, 1) - pair(2, 3))
    } else {
        return false;
    };
    // The cells the exchanged segment would join: at each end, the one not
    // beside `s` (none where the end lies on the free surface).
    let beside = topo.segment_cells[s as usize];
    let far = |n: u32| {
        inc.cells_at(topo, n)
            .into_iter()
            .find(|c| !beside.contains(c))
    };
    let exchanged_tension = new_segment_tension(packed, (far(a), far(b)));
    kept.length() - 2.0 * packed.gamma[s as usize] > exchanged.length() - 2.0 * exchanged_tension
}
