//! Topology edits of the editor: outlines drawn by hand turned into cells (closed,
//! resampled, counter-clockwise), a drawn cell snapped onto the free boundary of a
//! touching cluster so that the two share one segment chain, and deleting a cell.
//!
//! Every edit ends with [`check_topology`]; an edit that would break it is undone
//! and refused with a reason, leaving the world as it was.

use super::components::{Cell, Mechanics, NodeId, Polarity, Position, Segment, Tension, Velocity};
use super::invariants::check_topology;
use super::resources::IdCounter;
pub use crate::physics::crossing::self_crossing;
pub use crate::physics::geometry::distance_to_segment;
use crate::physics::overlap::first_overlap;
use crate::physics::params::{CellParams, TensionRule};
use bevy_ecs::prelude::*;
use glam::DVec2;
use std::collections::{HashMap, HashSet};

/// Why a drawn outline or an edit was refused; the world is left unchanged.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DrawRefusal {
    /// Fewer than three distinct points.
    #[error("a cell needs at least 3 points")]
    TooFewPoints,
    /// Two edges of the outline cross.
    #[error("the outline crosses itself")]
    SelfCrossing,
    /// The enclosed area is too small for the segment length.
    #[error("the outline is too small (area {area:.3}); draw it larger")]
    TooSmall {
        /// Enclosed area.
        area: f64,
    },
    /// The outline encloses a whole cluster boundary.
    #[error("the outline encloses existing cells; draw beside them")]
    Encloses,
    /// The outline overlaps a cell it does not snap to.
    #[error("the outline overlaps cell {cell}; draw it so that it only touches one free boundary")]
    Overlaps {
        /// Stable id of the overlapped cell.
        cell: u32,
    },
    /// The result would break a topology invariant.
    #[error("{0}")]
    Topology(String),
}

/// Per-cell data of a drawn cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DrawnCell {
    /// Coefficients.
    pub params: CellParams,
    /// Tension rule.
    pub tension: TensionRule,
    /// Polarity angle.
    pub polarity: f64,
}

/// Signed area of a closed polygon (positive when counter-clockwise).
pub fn signed_area(points: &[DVec2]) -> f64 {
    let n = points.len();
    (0..n)
        .map(|k| points[k].perp_dot(points[(k + 1) % n]))
        .sum::<f64>()
        * 0.5
}

/// Whether `p` lies inside the closed polygon `poly` (even-odd rule).
pub fn point_in_polygon(p: DVec2, poly: &[DVec2]) -> bool {
    let n = poly.len();
    let mut inside = false;
    for k in 0..n {
        let (a, b) = (poly[k], poly[(k + 1) % n]);
        if (a.y > p.y) != (b.y > p.y) {
            let x = a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x);
            if p.x < x {
                inside = !inside;
            }
        }
    }
    inside
}

fn distance_to_polyline(p: DVec2, line: &[DVec2], closed: bool) -> f64 {
    let n = line.len();
    let edges = if closed { n } else { n.saturating_sub(1) };
    if n == 1 {
        return p.distance(line[0]);
    }
    (0..edges)
        .map(|k| distance_to_segment(p, line[k], line[(k + 1) % n]))
        .fold(f64::INFINITY, f64::min)
}

/// Points at equal arc length along the open polyline `line`, about `seg_len`
/// apart (at least two segments), keeping both end points.
pub fn resample_open(line: &[DVec2], seg_len: f64) -> Vec<DVec2> {
    let total: f64 = line.windows(2).map(|w| w[0].distance(w[1])).sum();
    let n = ((total / seg_len).round() as usize).max(2);
    let mut out = Vec::with_capacity(n + 1);
    out.push(line[0]);
    let step = total / n as f64;
    let (mut k, mut walked) = (0, 0.0);
    for i in 1..n {
        let target = i as f64 * step;
        while k + 1 < line.len() - 1 && walked + line[k].distance(line[k + 1]) < target {
            walked += line[k].distance(line[k + 1]);
            k += 1;
        }
        let len = line[k].distance(line[k + 1]);
        let t = if len > 0.0 {
            ((target - walked) / len).clamp(0.0, 1.0)
        } else {
            0.0
        };
        out.push(line[k].lerp(line[k + 1], t));
    }
    out.push(line[line.len() - 1]);
    out
}

/// Points at equal arc length around the closed polygon, about `seg_len` apart
/// (at least 3).
pub fn resample_closed(points: &[DVec2], seg_len: f64) -> Vec<DVec2> {
    let mut line = points.to_vec();
    line.push(points[0]);
    let perimeter: f64 = line.windows(2).map(|w| w[0].distance(w[1])).sum();
    let n = ((perimeter / seg_len).round() as usize).max(3);
    let mut out = resample_open(&line, perimeter / n as f64);
    out.pop();
    out
}

/// Turns clicked or stroked points into a cell outline: duplicates dropped,
/// refused if self-crossing or smaller than two segment lengths squared, made
/// counter-clockwise and resampled to `seg_len`.
pub fn prepare_outline(points: &[DVec2], seg_len: f64) -> Result<Vec<DVec2>, DrawRefusal> {
    let mut pts: Vec<DVec2> = Vec::with_capacity(points.len());
    for &p in points {
        if pts.last().is_none_or(|q: &DVec2| q.distance(p) > 1e-9) {
            pts.push(p);
        }
    }
    while pts.len() > 1 && pts[0].distance(pts[pts.len() - 1]) <= 1e-9 {
        pts.pop();
    }
    if pts.len() < 3 {
        return Err(DrawRefusal::TooFewPoints);
    }
    if self_crossing(&pts) {
        return Err(DrawRefusal::SelfCrossing);
    }
    let area = signed_area(&pts);
    if area.abs() < 2.0 * seg_len * seg_len {
        return Err(DrawRefusal::TooSmall { area: area.abs() });
    }
    if area < 0.0 {
        pts.reverse();
    }
    Ok(resample_closed(&pts, seg_len))
}

/// The cell whose polygon contains `p`, if any.
pub fn cell_at(world: &mut World, p: DVec2) -> Option<Entity> {
    let polys = cell_polygons(world);
    polys
        .into_iter()
        .find(|(_, poly)| point_in_polygon(p, poly))
        .map(|(e, _)| e)
}

fn cell_polygons(world: &mut World) -> Vec<(Entity, Vec<DVec2>)> {
    let cells: Vec<(Entity, Vec<Entity>)> = world
        .query::<(Entity, &Cell)>()
        .iter(world)
        .map(|(e, c)| (e, c.nodes.clone()))
        .collect();
    cells
        .into_iter()
        .map(|(e, nodes)| {
            let poly = nodes
                .iter()
                .map(|&n| world.get::<Position>(n).map_or(DVec2::ZERO, |p| p.0))
                .collect();
            (e, poly)
        })
        .collect()
}

/// The cells of the world as node positions and rings of indices into them,
/// with new cells appended after them, to search for overlaps with
/// [`first_overlap`] before the new cells are spawned.
struct CellLayout {
    pos: Vec<DVec2>,
    rings: Vec<Vec<usize>>,
    /// Stable ids of the existing cells, indexed like their rings.
    ids: Vec<u32>,
    /// Index in `pos` of each existing node.
    index: HashMap<Entity, usize>,
}

impl CellLayout {
    /// The existing cells.
    fn of(world: &mut World) -> Self {
        let cells: Vec<(u32, Vec<Entity>)> = world
            .query::<&Cell>()
            .iter(world)
            .map(|c| (c.id, c.nodes.clone()))
            .collect();
        let mut layout = Self {
            pos: Vec::new(),
            rings: Vec::with_capacity(cells.len() + 1),
            ids: Vec::with_capacity(cells.len()),
            index: HashMap::new(),
        };
        for (id, nodes) in cells {
            let ring = nodes
                .iter()
                .map(|&n| {
                    *layout.index.entry(n).or_insert_with(|| {
                        layout
                            .pos
                            .push(world.get::<Position>(n).map_or(DVec2::ZERO, |p| p.0));
                        layout.pos.len() - 1
                    })
                })
                .collect();
            layout.rings.push(ring);
            layout.ids.push(id);
        }
        layout
    }

    /// The index of the existing node `n`.
    fn existing(&self, n: Entity) -> usize {
        self.index[&n]
    }

    /// Adds a new node at `p`; returns its index.
    fn add_node(&mut self, p: DVec2) -> usize {
        self.pos.push(p);
        self.pos.len() - 1
    }

    /// Adds a new cell with the CCW ring `ring` of node indices.
    fn add_ring(&mut self, ring: Vec<usize>) {
        self.rings.push(ring);
    }

    /// Refuses new cells that overlap an existing cell or each other.
    fn check_new_cells(&self) -> Result<(), DrawRefusal> {
        let existing = self.ids.len();
        let Some(overlap) = first_overlap(&self.pos, &self.rings, existing) else {
            return Ok(());
        };
        match overlap.cells().into_iter().find(|&c| c < existing) {
            Some(c) => Err(DrawRefusal::Overlaps { cell: self.ids[c] }),
            None => Err(DrawRefusal::Topology(
                "the new cells overlap each other".into(),
            )),
        }
    }
}

/// Undo information of a drawn cell.
struct Spawned {
    cell: Entity,
    nodes: Vec<Entity>,
    segments: Vec<Entity>,
    adopted: Vec<Entity>,
    ids: IdCounter,
}

fn roll_back(world: &mut World, s: Spawned) {
    for seg in &s.adopted {
        if let Some(mut seg) = world.get_mut::<Segment>(*seg) {
            seg.cells[1] = None;
        }
    }
    for e in s.segments.iter().chain(&s.nodes).chain([&s.cell]) {
        world.despawn(*e);
    }
    world.insert_resource(s.ids);
}

/// Adds a cell with the CCW outline `outline` (see [`prepare_outline`]). Free
/// boundary nodes of existing cells that lie inside the outline or within
/// half of `seg_len` of it snap: the longest run of them along one free boundary becomes
/// a segment chain shared by the new cell and its neighbours, and the rest of the
/// new ring follows the outline outside them, resampled to `seg_len`. Refused
/// if the new ring, so snapped, overlaps an existing cell (see
/// [`first_overlap`]: segments crossing, or a node or segment inside the
/// other cell). Returns the new cell entity.
pub fn add_cell(
    world: &mut World,
    outline: &[DVec2],
    seg_len: f64,
    cell: DrawnCell,
) -> Result<Entity, DrawRefusal> {
    // Nodes within half a segment of the outline snap; farther ones keep clear.
    let snap = 0.5 * seg_len;
    let polys = cell_polygons(world);
    let pos: HashMap<Entity, DVec2> = world
        .query::<(Entity, &Position)>()
        .iter(world)
        .map(|(e, p)| (e, p.0))
        .collect();
    // Free boundary: each unshared segment, in its cell's CCW direction.
    let next: HashMap<Entity, (Entity, Entity)> = world
        .query::<(Entity, &Segment)>()
        .iter(world)
        .filter(|(_, s)| !s.is_shared())
        .map(|(e, s)| (s.nodes[0], (s.nodes[1], e)))
        .collect();
    let near: HashSet<Entity> = next
        .keys()
        .filter(|n| {
            let p = pos[*n];
            point_in_polygon(p, outline) || distance_to_polyline(p, outline, true) <= snap
        })
        .copied()
        .collect();
    let chain = best_chain(&next, &near)?;
    let ids_before = world
        .get_resource::<IdCounter>()
        .copied()
        .unwrap_or_default();

    let (ring_pos, shared): (Vec<DVec2>, Vec<Entity>) = match &chain {
        None => (outline.to_vec(), Vec::new()),
        Some(chain) => {
            let chain_pos: Vec<DVec2> = chain.iter().map(|n| pos[n]).collect();
            let n = outline.len();
            let free: Vec<bool> = outline
                .iter()
                .map(|&p| {
                    distance_to_polyline(p, &chain_pos, false) > snap
                        && !polys.iter().any(|(_, poly)| point_in_polygon(p, poly))
                })
                .collect();
            let run = longest_cyclic_run(&free, |b| *b).ok_or_else(|| {
                DrawRefusal::Topology(
                    "the outline only grazes the neighbouring boundary; overlap it slightly".into(),
                )
            })?;
            let arc: Vec<DVec2> = (0..run.1).map(|k| outline[(run.0 + k) % n]).collect();
            let (first, last) = (chain_pos[0], chain_pos[chain_pos.len() - 1]);
            let mut line = vec![first];
            line.extend(arc);
            line.push(last);
            let resampled = resample_open(&line, seg_len);
            let mut ring: Vec<DVec2> = chain_pos.iter().rev().copied().collect();
            ring.extend(&resampled[1..resampled.len() - 1]);
            (ring, chain.iter().rev().copied().collect())
        }
    };
    let new_points = &ring_pos[shared.len()..];
    if signed_area(&ring_pos) <= 0.0 || self_crossing(&ring_pos) {
        return Err(DrawRefusal::Topology(
            "the outline does not meet the neighbouring boundary cleanly; draw it again".into(),
        ));
    }
    let mut layout = CellLayout::of(world);
    let mut ring: Vec<usize> = shared.iter().map(|&n| layout.existing(n)).collect();
    ring.extend(new_points.iter().map(|&p| layout.add_node(p)));
    layout.add_ring(ring);
    layout.check_new_cells()?;

    // Spawn.
    let mut ids = ids_before;
    let cell_entity = world
        .spawn((
            Mechanics(cell.params),
            Tension(cell.tension),
            Polarity(cell.polarity),
        ))
        .id();
    let mut nodes: Vec<Entity> = shared.clone();
    let mut new_nodes = Vec::new();
    for &p in new_points {
        let e = world
            .spawn((NodeId(ids.next_node), Position(p), Velocity::default()))
            .id();
        ids.next_node += 1;
        nodes.push(e);
        new_nodes.push(e);
    }
    let mut segments = Vec::with_capacity(nodes.len());
    let mut new_segments = Vec::new();
    let mut adopted = Vec::new();
    for k in 0..nodes.len() {
        let (a, b) = (nodes[k], nodes[(k + 1) % nodes.len()]);
        // Shared chain: the neighbour's segment runs b -> a.
        let existing = (k + 1 < shared.len())
            .then(|| next.get(&b).filter(|(to, _)| *to == a).map(|(_, s)| *s))
            .flatten();
        let seg = match existing {
            Some(s) => {
                world.get_mut::<Segment>(s).expect("free segment").cells[1] = Some(cell_entity);
                adopted.push(s);
                s
            }
            None => {
                let s = world
                    .spawn(Segment {
                        nodes: [a, b],
                        cells: [Some(cell_entity), None],
                    })
                    .id();
                new_segments.push(s);
                s
            }
        };
        segments.push(seg);
    }
    let id = ids.next_cell;
    ids.next_cell += 1;
    world.entity_mut(cell_entity).insert(Cell {
        id,
        nodes,
        segments,
    });
    world.insert_resource(ids);
    if let Err(e) = check_topology(world) {
        roll_back(
            world,
            Spawned {
                cell: cell_entity,
                nodes: new_nodes,
                segments: new_segments,
                adopted,
                ids: ids_before,
            },
        );
        return Err(DrawRefusal::Topology(e.0));
    }
    Ok(cell_entity)
}

/// Spawns a whole cluster (nodes and CCW rings, e.g. from a scene generator)
/// with fresh ids; refused if one of its cells overlaps an existing cell or
/// another of its cells (see [`first_overlap`]).
pub fn spawn_cluster(
    world: &mut World,
    nodes: &[DVec2],
    rings: &[Vec<usize>],
    cell: DrawnCell,
) -> Result<Vec<Entity>, DrawRefusal> {
    let mut layout = CellLayout::of(world);
    let first = layout.pos.len();
    for &p in nodes {
        layout.add_node(p);
    }
    for ring in rings {
        layout.add_ring(ring.iter().map(|&i| first + i).collect());
    }
    layout.check_new_cells()?;
    let ids = world
        .get_resource::<IdCounter>()
        .copied()
        .unwrap_or_default();
    let node_list: Vec<(u32, DVec2)> = nodes
        .iter()
        .enumerate()
        .map(|(i, &p)| (ids.next_node + i as u32, p))
        .collect();
    let spawns: Vec<super::edit::CellSpawn> = rings
        .iter()
        .enumerate()
        .map(|(k, r)| super::edit::CellSpawn {
            id: ids.next_cell + k as u32,
            ring: r.clone(),
            params: cell.params,
            tension: cell.tension,
            polarity: cell.polarity,
            kind: 0,
        })
        .collect();
    let cells = super::edit::spawn_network(world, &node_list, &spawns);
    if let Err(e) = check_topology(world) {
        for &c in &cells {
            let segs = world.get::<Cell>(c).map(|c| c.segments.clone());
            for s in segs.unwrap_or_default() {
                if world.get_entity(s).is_ok() {
                    world.despawn(s);
                }
            }
        }
        let new_nodes: Vec<Entity> = world
            .query::<(Entity, &NodeId)>()
            .iter(world)
            .filter(|(_, id)| id.0 >= ids.next_node)
            .map(|(e, _)| e)
            .collect();
        for e in new_nodes.into_iter().chain(cells) {
            world.despawn(e);
        }
        world.insert_resource(ids);
        return Err(DrawRefusal::Topology(e.0));
    }
    Ok(cells)
}

/// The longest run of `near` nodes along one free boundary loop, in the loop's
/// (CCW) order; `None` when fewer than two nodes snap.
fn best_chain(
    next: &HashMap<Entity, (Entity, Entity)>,
    near: &HashSet<Entity>,
) -> Result<Option<Vec<Entity>>, DrawRefusal> {
    let mut seen = HashSet::new();
    let mut best: Option<Vec<Entity>> = None;
    let mut starts: Vec<&Entity> = near.iter().collect();
    starts.sort();
    for &start in starts {
        if seen.contains(&start) {
            continue;
        }
        let mut ring = vec![start];
        seen.insert(start);
        let mut cur = start;
        while let Some(&(to, _)) = next.get(&cur) {
            if to == start || ring.len() > next.len() {
                break;
            }
            if !seen.insert(to) {
                break;
            }
            ring.push(to);
            cur = to;
        }
        let flags: Vec<bool> = ring.iter().map(|n| near.contains(n)).collect();
        if flags.iter().all(|f| *f) {
            return Err(DrawRefusal::Encloses);
        }
        if let Some((s, len)) = longest_cyclic_run(&flags, |b| *b)
            && len >= 2
            && best.as_ref().is_none_or(|b| b.len() < len)
        {
            best = Some((0..len).map(|k| ring[(s + k) % ring.len()]).collect());
        }
    }
    Ok(best)
}

/// Start and length of the longest cyclic run of items satisfying `pred`
/// (`None` if none does, or all do).
fn longest_cyclic_run<T>(items: &[T], pred: impl Fn(&T) -> bool) -> Option<(usize, usize)> {
    let n = items.len();
    let gap = (0..n).find(|&k| !pred(&items[k]))?;
    let mut best: Option<(usize, usize)> = None;
    let mut k = 1;
    while k <= n {
        let i = (gap + k) % n;
        if pred(&items[i]) {
            let start = i;
            let mut len = 0;
            while k <= n && pred(&items[(gap + k) % n]) {
                len += 1;
                k += 1;
            }
            if best.is_none_or(|b| b.1 < len) {
                best = Some((start, len));
            }
        } else {
            k += 1;
        }
    }
    best
}

/// Deletes a cell: its own segments and nodes go, the segments it shared stay
/// with the neighbour. Refused (world unchanged) if the rest would break the
/// topology check.
pub fn delete_cell(world: &mut World, cell_entity: Entity) -> Result<(), DrawRefusal> {
    let Some(cell) = world.get::<Cell>(cell_entity).cloned() else {
        return Err(DrawRefusal::Topology("no such cell".into()));
    };
    let mut saved_segments = Vec::new();
    for &s in &cell.segments {
        let seg = *world.get::<Segment>(s).expect("ring segment");
        saved_segments.push((s, seg));
    }
    let others: HashSet<Entity> = world
        .query::<(Entity, &Cell)>()
        .iter(world)
        .filter(|(e, _)| *e != cell_entity)
        .flat_map(|(_, c)| c.nodes.clone())
        .collect();
    let components = world
        .get::<Mechanics>(cell_entity)
        .copied()
        .zip(world.get::<Tension>(cell_entity).copied())
        .zip(world.get::<Polarity>(cell_entity).copied());
    let mut removed_nodes = Vec::new();
    for &n in &cell.nodes {
        if !others.contains(&n) {
            removed_nodes.push((
                n,
                *world.get::<NodeId>(n).expect("node"),
                *world.get::<Position>(n).expect("node"),
                world.get::<Velocity>(n).copied().unwrap_or_default(),
            ));
        }
    }
    for &(s, seg) in &saved_segments {
        if !seg.is_shared() {
            world.despawn(s);
        } else {
            let mut m = world.get_mut::<Segment>(s).expect("ring segment");
            if seg.cells[0] == Some(cell_entity) {
                m.nodes = [seg.nodes[1], seg.nodes[0]];
                m.cells = [seg.cells[1], None];
            } else {
                m.cells[1] = None;
            }
        }
    }
    for (n, ..) in &removed_nodes {
        world.despawn(*n);
    }
    world.despawn(cell_entity);
    if let Err(e) = check_topology(world) {
        // Restore the cell as it was (with new entities for what was despawned).
        let mut map: HashMap<Entity, Entity> = HashMap::new();
        for (n, id, p, v) in removed_nodes {
            map.insert(n, world.spawn((id, p, v)).id());
        }
        let remap = |e: Entity, map: &HashMap<Entity, Entity>| *map.get(&e).unwrap_or(&e);
        let new_cell = world.spawn_empty().id();
        if let Some(((m, t), p)) = components {
            world.entity_mut(new_cell).insert((m, t, p));
        }
        let mut segs = Vec::new();
        for (s, mut seg) in saved_segments {
            seg.nodes = [remap(seg.nodes[0], &map), remap(seg.nodes[1], &map)];
            for c in seg.cells.iter_mut().flatten() {
                if *c == cell_entity {
                    *c = new_cell;
                }
            }
            if world.get::<Segment>(s).is_some() {
                world.entity_mut(s).insert(seg);
                segs.push(s);
            } else {
                segs.push(world.spawn(seg).id());
            }
        }
        world.entity_mut(new_cell).insert(Cell {
            id: cell.id,
            nodes: cell.nodes.iter().map(|&n| remap(n, &map)).collect(),
            segments: segs,
        });
        return Err(DrawRefusal::Topology(e.0));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::edit::spawn_network;

    fn square(c: DVec2, h: f64) -> Vec<DVec2> {
        vec![
            c + DVec2::new(-h, -h),
            c + DVec2::new(h, -h),
            c + DVec2::new(h, h),
            c + DVec2::new(-h, h),
        ]
    }

    fn drawn() -> DrawnCell {
        DrawnCell {
            params: CellParams::default(),
            tension: TensionRule::Constant { gamma: 1.0 },
            polarity: 0.0,
        }
    }

    #[test]
    fn outline_is_ccw_and_resampled() {
        let mut pts = square(DVec2::ZERO, 1.0);
        pts.reverse();
        let out = prepare_outline(&pts, 0.2).unwrap();
        assert!(signed_area(&out) > 0.0);
        assert_eq!(out.len(), 40);
    }

    #[test]
    fn crossing_and_tiny_outlines_are_refused() {
        let bow = [
            DVec2::new(0.0, 0.0),
            DVec2::new(1.0, 1.0),
            DVec2::new(1.0, 0.0),
            DVec2::new(0.0, 1.0),
        ];
        assert_eq!(prepare_outline(&bow, 0.2), Err(DrawRefusal::SelfCrossing));
        let tiny = square(DVec2::ZERO, 0.05);
        assert!(matches!(
            prepare_outline(&tiny, 0.2),
            Err(DrawRefusal::TooSmall { .. })
        ));
    }

    #[test]
    fn second_cell_shares_a_chain_and_delete_restores_one_cell() {
        let mut world = World::new();
        spawn_network(&mut world, &[], &[]);
        let a = prepare_outline(&square(DVec2::ZERO, 1.0), 0.2).unwrap();
        add_cell(&mut world, &a, 0.2, drawn()).unwrap();
        let b = prepare_outline(&square(DVec2::new(2.05, 0.0), 1.0), 0.2).unwrap();
        let e = add_cell(&mut world, &b, 0.2, drawn()).unwrap();
        check_topology(&mut world).unwrap();
        let shared = world
            .query::<&Segment>()
            .iter(&world)
            .filter(|s| s.is_shared())
            .count();
        assert!(shared >= 8, "shared segments: {shared}");
        delete_cell(&mut world, e).unwrap();
        assert_eq!(world.query::<&Cell>().iter(&world).count(), 1);
    }
}
