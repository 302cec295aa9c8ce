//! Turns a [`Scene`] into nodes and cells with resolved parameters, checking the
//! rings (orientation, simplicity, shared boundaries) and that no two cells
//! overlap on the way.

use std::collections::{HashMap, HashSet};

use glam::DVec2;

use crate::model::edit::CellSpawn;
use crate::physics::mesh::Topology;
use crate::physics::overlap::{Overlap, RingEntry, first_overlap};

use super::error::SceneError;
use super::format::{Expectation, Geometry, Scene};
use super::geometry::{Generated, generate, ring_area};
use super::validate::check_values;

/// One node of a built scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NodeSpec {
    /// Stable node id (the file's id, or the index for generated geometry).
    pub id: u32,
    /// Initial position.
    pub pos: DVec2,
}

/// The initial state a scene describes: nodes and cells, ready for the model.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BuiltScene {
    /// All nodes.
    pub nodes: Vec<NodeSpec>,
    /// All cells.
    pub cells: Vec<CellSpawn>,
}

impl BuiltScene {
    /// Node positions, indexed like [`BuiltScene::nodes`].
    pub fn positions(&self) -> Vec<DVec2> {
        self.nodes.iter().map(|n| n.pos).collect()
    }

    /// Cell rings as `u32` node indices, the input of [`Topology::from_rings`].
    pub fn rings(&self) -> Vec<Vec<u32>> {
        self.cells
            .iter()
            .map(|c| c.ring.iter().map(|&i| i as u32).collect())
            .collect()
    }

    /// The segment topology (shared boundaries become single shared segments).
    pub fn topology(&self) -> Result<Topology, SceneError> {
        Topology::from_rings(self.nodes.len(), &self.rings())
            .map_err(|e| SceneError::at("geometry", e.to_string()))
    }

    /// Signed area of cell `c` (by index; positive for CCW rings).
    pub fn cell_area(&self, c: usize) -> f64 {
        let pos = self.positions();
        ring_area(&pos, &self.cells[c].ring)
    }

    /// Index of the cell with id `id`.
    pub fn cell_index(&self, id: u32) -> Option<usize> {
        self.cells.iter().position(|c| c.id == id)
    }

    /// Index of the node with id `id`.
    pub fn node_index(&self, id: u32) -> Option<usize> {
        self.nodes.iter().position(|n| n.id == id)
    }
}

impl Scene {
    /// Checks every value and the geometry, without building.
    pub fn validate(&self) -> Result<(), SceneError> {
        self.build().map(|_| ())
    }

    /// Checks the scene and builds its nodes and cells. Errors carry the dotted
    /// path of the offending field but no position; use
    /// [`SceneError::located_in`] (or [`super::parse`]) to add one.
    pub fn build(&self) -> Result<BuiltScene, SceneError> {
        check_values(self)?;
        let (nodes, ids, rings) = match &self.geometry {
            Geometry::Explicit { nodes, cells } => {
                let (positions, rings) = explicit_table(nodes, cells)?;
                let node_ids: Vec<u32> = nodes.iter().map(|n| n.0).collect();
                let cell_ids: Vec<u32> = cells.iter().map(|c| c.id).collect();
                let path = |c: usize, k: Option<usize>| match k {
                    Some(k) => format!("geometry.cells[{c}].nodes[{k}]"),
                    None => format!("geometry.cells[{c}].nodes"),
                };
                check_rings(&positions, &rings, &path, &node_ids)?;
                check_overlaps(&positions, &rings, &path, &node_ids, &cell_ids)?;
                let specs = positions
                    .iter()
                    .zip(&node_ids)
                    .map(|(&pos, &id)| NodeSpec { id, pos })
                    .collect::<Vec<_>>();
                (specs, cell_ids, rings)
            }
            g => {
                let Generated { nodes, rings } = generate(g, self.params.a0)?;
                let node_ids: Vec<u32> = (0..nodes.len() as u32).collect();
                let cell_ids: Vec<u32> = (0..rings.len() as u32).collect();
                let path = |_: usize, _: Option<usize>| "geometry".to_string();
                check_rings(&nodes, &rings, &path, &node_ids)?;
                check_overlaps(&nodes, &rings, &path, &node_ids, &cell_ids)?;
                let specs = nodes
                    .iter()
                    .enumerate()
                    .map(|(i, &pos)| NodeSpec { id: i as u32, pos })
                    .collect::<Vec<_>>();
                (specs, cell_ids, rings)
            }
        };
        check_contact_resolution(self, &nodes, &rings)?;
        let rings32: Vec<Vec<u32>> = rings
            .iter()
            .map(|r| r.iter().map(|&i| i as u32).collect())
            .collect();
        Topology::from_rings(nodes.len(), &rings32)
            .map_err(|e| SceneError::at("geometry", e.to_string()))?;

        // Overrides.
        let id_list = || {
            ids.iter()
                .map(|i| i.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        };
        let mut by_id: HashMap<u32, usize> = HashMap::new();
        for (i, o) in self.cells.iter().enumerate() {
            if !ids.contains(&o.id) {
                return Err(SceneError::at(
                    format!("cells[{i}].id"),
                    format!("there is no cell with id {}", o.id),
                )
                .help(format!("cell ids in this scene: {}", id_list())));
            }
            if let Some(prev) = by_id.insert(o.id, i) {
                return Err(SceneError::at(
                    format!("cells[{i}].id"),
                    format!("cell {} is already overridden by cells[{prev}]", o.id),
                )
                .help(format!("merge the two entries into cells[{prev}]")));
            }
        }
        for (i, e) in self.expectations.iter().enumerate() {
            if let Expectation::Speed { cell: Some(c), .. }
            | Expectation::VelocityX { cell: Some(c), .. } = e
                && !ids.contains(c)
            {
                return Err(SceneError::at(
                    format!("expectations[{i}].cell"),
                    format!("there is no cell with id {c}"),
                )
                .help(format!(
                    "write one of {}, or `None` for the whole cluster",
                    id_list()
                )));
            }
        }
        let cells = ids
            .iter()
            .zip(rings)
            .map(|(&id, ring)| {
                let o = by_id.get(&id).map(|&i| &self.cells[i]);
                CellSpawn {
                    id,
                    ring,
                    params: o.map_or(self.params, |o| o.apply(self.params)),
                    tension: self.cell_rule(o),
                    polarity: o.and_then(|o| o.polarity).unwrap_or(self.polarity),
                    kind: self.kind_index(o),
                }
            })
            .collect();
        Ok(BuiltScene { nodes, cells })
    }
}

type Table = (Vec<DVec2>, Vec<Vec<usize>>);

/// Reads an explicit node/cell table into positions and index rings.
fn explicit_table(
    nodes: &[(u32, f64, f64)],
    cells: &[super::format::ExplicitCell],
) -> Result<Table, SceneError> {
    let mut index: HashMap<u32, usize> = HashMap::new();
    let mut positions = Vec::with_capacity(nodes.len());
    for (k, &(id, x, y)) in nodes.iter().enumerate() {
        if !(x.is_finite() && y.is_finite()) {
            return Err(SceneError::at(
                format!("geometry.nodes[{k}]"),
                format!("node {id} has a non-finite coordinate ({x}, {y})"),
            )
            .help("write finite numbers, e.g. `(0, 1.0, 0.0)`"));
        }
        if let Some(prev) = index.insert(id, k) {
            return Err(SceneError::at(
                format!("geometry.nodes[{k}]"),
                format!("node id {id} is already used by geometry.nodes[{prev}]"),
            )
            .help("give every node its own id"));
        }
        positions.push(DVec2::new(x, y));
    }
    if cells.is_empty() {
        return Err(
            SceneError::at("geometry.cells", "the geometry has no cells")
                .help("add a cell, e.g. `cells: [(id: 0, nodes: [0, 1, 2])]`"),
        );
    }
    let mut cell_ids: HashMap<u32, usize> = HashMap::new();
    let mut used = vec![false; nodes.len()];
    let mut rings = Vec::with_capacity(cells.len());
    for (c, cell) in cells.iter().enumerate() {
        if let Some(prev) = cell_ids.insert(cell.id, c) {
            return Err(SceneError::at(
                format!("geometry.cells[{c}].id"),
                format!(
                    "cell id {} is already used by geometry.cells[{prev}]",
                    cell.id
                ),
            )
            .help("give every cell its own id"));
        }
        if cell.nodes.len() < 3 {
            return Err(SceneError::at(
                format!("geometry.cells[{c}].nodes"),
                format!(
                    "cell {} has {} nodes; a cell needs at least 3",
                    cell.id,
                    cell.nodes.len()
                ),
            )
            .help("list at least 3 node ids, counter-clockwise"));
        }
        let mut ring = Vec::with_capacity(cell.nodes.len());
        for (k, nid) in cell.nodes.iter().enumerate() {
            match index.get(nid) {
                Some(&i) => {
                    used[i] = true;
                    ring.push(i);
                }
                None => {
                    let mut known: Vec<u32> = index.keys().copied().collect();
                    known.sort_unstable();
                    let shown: Vec<String> = known.iter().take(20).map(|i| i.to_string()).collect();
                    return Err(SceneError::at(
                        format!("geometry.cells[{c}].nodes[{k}]"),
                        format!(
                            "cell {} refers to node {nid}, which is not in `nodes`",
                            cell.id
                        ),
                    )
                    .help(format!(
                        "add `({nid}, x, y)` to `nodes` or use a known id: {}{}",
                        shown.join(", "),
                        if known.len() > 20 { ", ..." } else { "" }
                    )));
                }
            }
        }
        rings.push(ring);
    }
    if let Some(k) = used.iter().position(|u| !u) {
        return Err(SceneError::at(
            format!("geometry.nodes[{k}]"),
            format!("node {} belongs to no cell", nodes[k].0),
        )
        .help("remove it, or add it to a cell's `nodes`"));
    }
    Ok((positions, rings))
}

/// The most times the contact range may exceed the mean segment length.
/// Contact compares every node with the segments within its reach and
/// excludes those joined to it along the boundary, a cost that grows with
/// the square of this ratio: at 250 (range 0.1 over segments of 4e-4) a
/// 2-cell cluster of 18 000 nodes takes 90 s for its first contact search.
/// The bundled scenes have ratios below 1.
pub const MAX_RANGE_PER_SEGMENT: f64 = 50.0;

/// Refuses a mesh much finer than the contact range (see
/// [`MAX_RANGE_PER_SEGMENT`]), unless contact is off.
fn check_contact_resolution(
    scene: &Scene,
    nodes: &[NodeSpec],
    rings: &[Vec<usize>],
) -> Result<(), SceneError> {
    let range = scene.contact.range;
    let (mut length, mut segments) = (0.0, 0usize);
    for ring in rings {
        for k in 0..ring.len() {
            let (a, b) = (ring[k], ring[(k + 1) % ring.len()]);
            length += nodes[a].pos.distance(nodes[b].pos);
            segments += 1;
        }
    }
    let mean = length / segments.max(1) as f64;
    if range > 0.0 && range > MAX_RANGE_PER_SEGMENT * mean {
        let path = match scene.geometry {
            Geometry::Explicit { .. } => "geometry.nodes",
            Geometry::Polygon { .. } => "geometry.n",
            _ => "geometry.segment_length",
        };
        return Err(SceneError::at(
            path,
            format!(
                "the mean segment ({mean:.3e}) is more than {MAX_RANGE_PER_SEGMENT} times finer than contact.range ({range}): finding contacts would take minutes per step"
            ),
        )
        .help(format!(
            "use segments of at least {:.1e}, a smaller contact.range, or contact.range = 0 to switch contact off",
            range / MAX_RANGE_PER_SEGMENT
        )));
    }
    Ok(())
}

/// Whether segments p0-p1 and q0-q1 intersect (including touching).
fn segments_intersect(p0: DVec2, p1: DVec2, q0: DVec2, q1: DVec2) -> bool {
    let d1 = (p1 - p0).perp_dot(q0 - p0);
    let d2 = (p1 - p0).perp_dot(q1 - p0);
    let d3 = (q1 - q0).perp_dot(p0 - q0);
    let d4 = (q1 - q0).perp_dot(p1 - q0);
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    let on = |a: DVec2, b: DVec2, p: DVec2, d: f64| {
        d == 0.0
            && p.x >= a.x.min(b.x)
            && p.x <= a.x.max(b.x)
            && p.y >= a.y.min(b.y)
            && p.y <= a.y.max(b.y)
    };
    on(p0, p1, q0, d1) || on(p0, p1, q1, d2) || on(q0, q1, p0, d3) || on(q0, q1, p1, d4)
}

/// The first pair (k, j), k < j, of non-adjacent segments of `ring` (segment
/// k runs from entry k to entry k + 1) that intersect. Segments are binned in
/// a grid of about the mean segment length, and only segments sharing a bin
/// are compared, so a ring of a million nodes is checked in about a second
/// (all pairs would take hours).
fn first_self_crossing(nodes: &[DVec2], ring: &[usize]) -> Option<(usize, usize)> {
    let n = ring.len();
    let segment = |k: usize| (nodes[ring[k]], nodes[ring[(k + 1) % n]]);
    let adjacent = |k: usize, j: usize| j == k + 1 || (k == 0 && j == n - 1);
    let crossing = |k: usize, j: usize| {
        let ((a, b), (p, q)) = (segment(k), segment(j));
        !adjacent(k, j) && segments_intersect(a, b, p, q)
    };
    if n <= 64 {
        return (0..n).find_map(|k| (k + 2..n).find(|&j| crossing(k, j)).map(|j| (k, j)));
    }
    let (lo, hi) = ring.iter().fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(lo, hi), &i| (lo.min(nodes[i]), hi.max(nodes[i])),
    );
    let length: f64 = (0..n).map(|k| segment(k).0.distance(segment(k).1)).sum();
    // Bins of the mean segment length, but no more than about 4n of them
    // along the box's longer side.
    let h = (length / n as f64).max((hi - lo).max_element() / (4 * n) as f64);
    if !(h.is_finite() && h > 0.0) {
        return None;
    }
    let bin = |p: DVec2| {
        let c = ((p - lo) / h).floor();
        (c.x as i64, c.y as i64)
    };
    let mut bins: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
    for k in 0..n {
        let (a, b) = segment(k);
        let (c0, c1) = (bin(a.min(b)), bin(a.max(b)));
        for x in c0.0..=c1.0 {
            for y in c0.1..=c1.1 {
                bins.entry((x, y)).or_default().push(k);
            }
        }
    }
    let mut first: Option<(usize, usize)> = None;
    for members in bins.values() {
        for (i, &k) in members.iter().enumerate() {
            for &j in &members[i + 1..] {
                let pair = (k.min(j), k.max(j));
                if first.is_none_or(|f| pair < f) && crossing(pair.0, pair.1) {
                    first = Some(pair);
                }
            }
        }
    }
    first
}

/// Checks every ring: no repeated node, no zero-length segment, simple, nonzero
/// area, counter-clockwise; and that no two rings traverse a pair in the same
/// direction. `path(c, k)` names ring `c` (entry `k`) in the file; `ids` maps node
/// indices to ids for the messages.
fn check_rings(
    nodes: &[DVec2],
    rings: &[Vec<usize>],
    path: &dyn Fn(usize, Option<usize>) -> String,
    ids: &[u32],
) -> Result<(), SceneError> {
    let mut directed: HashMap<(usize, usize), usize> = HashMap::new();
    for (c, ring) in rings.iter().enumerate() {
        let n = ring.len();
        if n < 3 {
            return Err(SceneError::at(
                path(c, None),
                format!("cell {c} has {n} nodes; a cell needs at least 3"),
            ));
        }
        let mut seen = HashSet::new();
        for (k, &i) in ring.iter().enumerate() {
            if !seen.insert(i) {
                return Err(SceneError::at(
                    path(c, Some(k)),
                    format!("node {} appears twice in the same cell", ids[i]),
                )
                .help("a cell is a simple closed ring: list each node once"));
            }
        }
        let scale = ring
            .iter()
            .map(|&i| nodes[i].abs().max_element())
            .fold(1.0f64, f64::max);
        for k in 0..n {
            let (a, b) = (ring[k], ring[(k + 1) % n]);
            if nodes[a].distance(nodes[b]) <= 1e-12 * scale {
                return Err(SceneError::at(
                    path(c, Some((k + 1) % n)),
                    format!(
                        "nodes {} and {} are at the same position, which makes a segment of zero length",
                        ids[a], ids[b]
                    ),
                )
                .help("move one of the nodes, or drop it from the ring"));
            }
        }
        if let Some((k, j)) = first_self_crossing(nodes, ring) {
            let (a, b) = (ring[k], ring[(k + 1) % n]);
            let (p, q) = (ring[j], ring[(j + 1) % n]);
            return Err(SceneError::at(
                path(c, None),
                format!(
                    "the ring crosses itself: segment {}-{} meets segment {}-{}",
                    ids[a], ids[b], ids[p], ids[q]
                ),
            )
            .help("order the nodes along the cell boundary, counter-clockwise"));
        }
        let area = ring_area(nodes, ring);
        if area.abs() <= 1e-12 * scale * scale {
            return Err(SceneError::at(path(c, None), "the cell has zero area")
                .help("the nodes must enclose a region; check for collinear nodes"));
        }
        if area < 0.0 {
            let rev: Vec<String> = ring.iter().rev().map(|&i| ids[i].to_string()).collect();
            return Err(SceneError::at(
                path(c, None),
                format!("the ring is clockwise (signed area {area:.6})"),
            )
            .help(format!(
                "list the nodes counter-clockwise, e.g. reverse the list: [{}]",
                rev.join(", ")
            )));
        }
        for k in 0..n {
            let pair = (ring[k], ring[(k + 1) % n]);
            if let Some(other) = directed.insert(pair, c) {
                return Err(SceneError::at(
                    path(c, Some(k)),
                    format!(
                        "cells {other} and {c} both go from node {} to node {}: two cells traverse their shared boundary in the same direction, so they overlap",
                        ids[pair.0], ids[pair.1]
                    ),
                )
                .help("adhering cells run along a shared boundary in opposite directions; list both counter-clockwise"));
            }
        }
    }
    Ok(())
}

/// Checks that no two cells overlap: no segment of one crosses a segment of
/// another, and no node or segment midpoint of one lies strictly inside
/// another (see [`first_overlap`]; shared nodes and segments do not count).
/// The rings must have passed [`check_rings`]. `path` and `ids` are as there;
/// `cell_ids` maps ring indices to cell ids for the messages.
fn check_overlaps(
    nodes: &[DVec2],
    rings: &[Vec<usize>],
    path: &dyn Fn(usize, Option<usize>) -> String,
    ids: &[u32],
    cell_ids: &[u32],
) -> Result<(), SceneError> {
    let Some(overlap) = first_overlap(nodes, rings, 0) else {
        return Ok(());
    };
    let node = |e: RingEntry| ids[rings[e.cell][e.k]];
    let segment = |e: RingEntry| {
        let ring = &rings[e.cell];
        format!("{}-{}", node(e), ids[ring[(e.k + 1) % ring.len()]])
    };
    let (at, what) = match overlap {
        Overlap::Crossing([a, b]) => (
            b,
            format!(
                "segment {} of cell {} crosses segment {} of cell {}",
                segment(b),
                cell_ids[b.cell],
                segment(a),
                cell_ids[a.cell]
            ),
        ),
        Overlap::NodeInside { entry, inside } => (
            entry,
            format!(
                "node {} of cell {} lies inside cell {}",
                node(entry),
                cell_ids[entry.cell],
                cell_ids[inside]
            ),
        ),
        Overlap::SegmentInside { entry, inside } => (
            entry,
            format!(
                "segment {} of cell {} runs through the inside of cell {}",
                segment(entry),
                cell_ids[entry.cell],
                cell_ids[inside]
            ),
        ),
    };
    let [a, b] = overlap.cells();
    let (first, second) = (a.min(b), a.max(b));
    Err(SceneError::at(
        path(at.cell, Some(at.k)),
        format!(
            "cells {} and {} overlap: {what}",
            cell_ids[first], cell_ids[second]
        ),
    )
    .help("move the cells apart, or let them share the boundary: list the common nodes in both rings, in opposite directions"))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A regular `n`-gon of radius 1 and its ring.
    fn circle(n: usize) -> (Vec<DVec2>, Vec<usize>) {
        let nodes = (0..n)
            .map(|k| DVec2::from_angle(std::f64::consts::TAU * k as f64 / n as f64))
            .collect();
        (nodes, (0..n).collect())
    }

    /// All pairs, the reference for the grid.
    fn brute_force(nodes: &[DVec2], ring: &[usize]) -> Option<(usize, usize)> {
        let n = ring.len();
        let seg = |k: usize| (nodes[ring[k]], nodes[ring[(k + 1) % n]]);
        (0..n).find_map(|k| {
            (k + 2..n)
                .filter(|&j| !(k == 0 && j == n - 1))
                .find(|&j| segments_intersect(seg(k).0, seg(k).1, seg(j).0, seg(j).1))
                .map(|j| (k, j))
        })
    }

    #[test]
    fn the_grid_finds_the_crossings_all_pairs_find() {
        for n in [5, 64, 65, 300] {
            let (mut nodes, ring) = circle(n);
            assert_eq!(first_self_crossing(&nodes, &ring), None, "{n}-gon");
            // Two nodes swapped: the ring crosses itself there.
            nodes.swap(n / 3, n / 3 + 1);
            let found = first_self_crossing(&nodes, &ring);
            assert!(found.is_some(), "{n}-gon");
            assert_eq!(found, brute_force(&nodes, &ring), "{n}-gon");
            // A node thrown across the whole ring crosses many segments.
            nodes.swap(n / 3, n / 3 + 1);
            nodes[n / 2] = DVec2::new(3.0, 0.1);
            assert_eq!(
                first_self_crossing(&nodes, &ring),
                brute_force(&nodes, &ring)
            );
        }
    }

    #[test]
    fn a_ring_of_a_million_nodes_is_checked_quickly() {
        let (nodes, ring) = circle(1_000_000);
        let started = std::time::Instant::now();
        assert_eq!(first_self_crossing(&nodes, &ring), None);
        assert!(started.elapsed() < std::time::Duration::from_secs(20));
    }
}
