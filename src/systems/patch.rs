//! The packed state brought up to date after a remesh pass by patching it:
//! a pass edits a few cells of a tissue of thousands, and reading the whole
//! world again, as [`rebuild`](super::engine::rebuild) does, costs more than
//! a step.
//!
//! Removed nodes' packed slots are taken by the last nodes and new nodes are
//! appended, so only those nodes get a new [`PackedIndex`]; the untouched
//! cells' rings, segments and triplets stay, and so do the per-segment
//! arrays outside the edited rings ([`Topology::patch`](crate::physics::mesh::Topology::patch)).

use super::engine::Engine;
use crate::model::components::{Cell, PackedIndex, Position, Velocity};
use crate::physics::topology_patch::{REMOVED, SegmentChanges, TopologyChanges};
use bevy_ecs::prelude::*;

/// What one remesh pass changed in the world, in the packed numbering of the
/// topology the pass started from.
#[derive(Clone, Debug, Default)]
pub struct PackedEdits {
    /// Cells whose rings changed.
    pub cells: Vec<u32>,
    /// Each collapse's removed node and the node it merged into (which the
    /// collapse moved to the midpoint).
    pub collapsed: Vec<(u32, u32)>,
    /// Nodes an edit created.
    pub added: Vec<Entity>,
    /// The cells on the two sides of each collapsed shared segment: if they
    /// no longer share any, the clusters are recounted.
    pub unlinked: Vec<(u32, u32)>,
}

impl PackedEdits {
    /// Whether the pass edited nothing.
    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }
}

/// Where a patch put the segments, and those whose nodes it moved or
/// replaced (new indices): the only ones whose lengths it changed.
#[derive(Clone, Debug)]
pub struct Patched {
    /// Where the segments went.
    pub segments: SegmentChanges,
    /// The segments measured again.
    pub measured: Vec<u32>,
}

/// Patches the engine's packed state, index maps and [`PackedIndex`]
/// components with `edits`, which the world already holds. Leaves the same
/// state as a rebuild, up to the numbering of nodes, segments and triplets.
pub fn patch(world: &mut World, mut edits: PackedEdits) -> Patched {
    edits.cells.sort_unstable();
    edits.cells.dedup();
    let mut removed: Vec<u32> = edits.collapsed.iter().map(|c| c.0).collect();
    removed.sort_unstable();
    world.resource_scope(|world, mut engine: Mut<Engine>| {
        let engine = &mut *engine;
        let (node_of, renumbered) = renumber_nodes(world, engine, &removed, &edits.added);
        let mut node_query = world.query::<(&Position, Option<&Velocity>)>();
        for &(_, old) in &edits.collapsed {
            let i = node_of[old as usize] as usize;
            let (p, v) = node_query
                .get(world, engine.node_entities[i])
                .expect("moved node has a position");
            engine.packed.pos[i] = p.0;
            engine.velocity[i] = v.map_or(Default::default(), |v| v.0);
        }
        let mut indices = world.query::<&mut PackedIndex>();
        for &i in &renumbered {
            let e = engine.node_entities[i as usize];
            match indices.get_mut(world, e) {
                Ok(mut index) => index.0 = i,
                Err(_) => {
                    world.entity_mut(e).insert(PackedIndex(i));
                }
            }
        }

        let mut cell_query = world.query::<&Cell>();
        let mut packed_index = world.query::<&PackedIndex>();
        let cells: Vec<&Cell> = edits
            .cells
            .iter()
            .map(|&c| {
                cell_query
                    .get(world, engine.cell_entities[c as usize])
                    .expect("edited cell")
            })
            .collect();
        let replaced: Vec<(usize, Vec<u32>)> = edits
            .cells
            .iter()
            .zip(&cells)
            .map(|(&c, cell)| {
                let ring = cell
                    .nodes
                    .iter()
                    .map(|&n| packed_index.get(world, n).expect("packed node").0)
                    .collect();
                (c as usize, ring)
            })
            .collect();
        let packed = &mut engine.packed;
        let changes = packed
            .topo
            .patch(&node_of, packed.pos.len(), &replaced)
            .expect("remeshing keeps the topology valid, so the patch applies");
        changes.carry(&mut engine.segment_entities, Entity::PLACEHOLDER);
        for (&(c, _), cell) in replaced.iter().zip(&cells) {
            let ring = &packed.topo.ring_segments[packed.topo.ring_range(c)];
            for (&s, &e) in ring.iter().zip(&cell.segments) {
                engine.segment_entities[s as usize] = e;
            }
        }
        let topo = &packed.topo;
        let linked = |(c0, c1): (u32, u32)| {
            let ring = &topo.ring_segments[topo.ring_range(c0 as usize)];
            ring.iter()
                .any(|&s| topo.segment_cells[s as usize].contains(&c1))
        };
        if !edits.unlinked.iter().all(|&cells| linked(cells)) {
            packed.recount_clusters();
        }
        packed.patch_segment_friction(&changes);
        // Keep the geometry valid between a patch and the next step's.
        let merged: Vec<u32> = edits
            .collapsed
            .iter()
            .map(|&(_, a)| node_of[a as usize])
            .collect();
        let measured = packed.patch_geometry(&changes, &merged);
        let mut dirty: Vec<u32> = replaced.into_iter().flat_map(|(_, ring)| ring).collect();
        dirty.sort_unstable();
        dirty.dedup();
        let merged = edits.collapsed.iter().zip(merged);
        engine.stepper.topology_patched(TopologyChanges {
            node_of,
            dirty,
            merged: merged.map(|(&(b, _), a)| (b, a)).collect(),
            segments: vec![changes.clone()],
        });
        engine.topology_generation += 1;
        Patched {
            segments: changes,
            measured,
        }
    })
}

/// Moves the last nodes into the `removed` nodes' slots (sorted) and appends
/// the `added` nodes, with their positions and velocities. Returns the new
/// index of each old node ([`REMOVED`] if removed) and the new indices whose
/// entity changed.
fn renumber_nodes(
    world: &mut World,
    engine: &mut Engine,
    removed: &[u32],
    added: &[Entity],
) -> (Vec<u32>, Vec<u32>) {
    let old_count = engine.node_entities.len();
    let kept = old_count - removed.len();
    let mut node_of: Vec<u32> = (0..old_count as u32).collect();
    for &r in removed {
        node_of[r as usize] = REMOVED;
    }
    // The removed slots below `kept` take the kept nodes above it, in order.
    let holes = removed.iter().copied().filter(|&r| (r as usize) < kept);
    let movers: Vec<u32> = (kept as u32..old_count as u32)
        .filter(|&i| node_of[i as usize] != REMOVED)
        .collect();
    let mut renumbered = Vec::with_capacity(removed.len() + added.len());
    for (hole, mover) in holes.zip(movers) {
        let (h, m) = (hole as usize, mover as usize);
        node_of[m] = hole;
        engine.node_entities[h] = engine.node_entities[m];
        engine.packed.pos[h] = engine.packed.pos[m];
        engine.velocity[h] = engine.velocity[m];
        renumbered.push(hole);
    }
    engine.node_entities.truncate(kept);
    engine.packed.pos.truncate(kept);
    engine.velocity.truncate(kept);
    let mut node_query = world.query::<(&Position, Option<&Velocity>)>();
    for &e in added {
        let (p, v) = node_query.get(world, e).expect("new node has a position");
        renumbered.push(engine.node_entities.len() as u32);
        engine.node_entities.push(e);
        engine.packed.pos.push(p.0);
        engine.velocity.push(v.map_or(Default::default(), |v| v.0));
    }
    (node_of, renumbered)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::model::components::{PackedCell, Segment};
    use crate::model::edit::{CollapseSite, collapse_segment_at, split_segment};
    use crate::physics::friction::segment_friction;
    use crate::physics::mesh::Topology;
    use crate::physics::packed::clusters;
    use crate::physics::topology_patch::canonical;
    use crate::scene::default_scene;
    use crate::simulation::Simulation;

    /// Asserts that the engine's packed state is the one the world holds, as
    /// a rebuild would read it: every node's index, position and velocity,
    /// the rings, the segments' entities and the topology up to numbering.
    /// The world's positions must be current (synced).
    pub(crate) fn assert_packed_matches_world(world: &mut World) {
        let mut nodes = world.query::<(Entity, &PackedIndex, &Position, &Velocity)>();
        let mut cells = world.query::<(&Cell, &PackedCell)>();
        let mut segments = world.query::<&Segment>();
        let engine = world.resource::<Engine>();
        let packed = &engine.packed;
        assert_eq!(nodes.iter(world).count(), packed.pos.len(), "node count");
        for (e, i, p, v) in nodes.iter(world) {
            let i = i.0 as usize;
            assert_eq!(engine.node_entities[i], e, "entity of packed node {i}");
            assert_eq!(packed.pos[i], p.0, "position of packed node {i}");
            assert_eq!(engine.velocity[i], v.0, "velocity of packed node {i}");
        }
        let mut rings = vec![Vec::new(); packed.topo.cell_count()];
        for (cell, c) in cells.iter(world) {
            let c = c.0 as usize;
            let range = packed.topo.ring_range(c);
            let ring_entities: Vec<Entity> = packed.topo.ring_nodes[range.clone()]
                .iter()
                .map(|&i| engine.node_entities[i as usize])
                .collect();
            assert_eq!(ring_entities, cell.nodes, "ring of cell {}", cell.id);
            for (&s, &e) in packed.topo.ring_segments[range].iter().zip(&cell.segments) {
                assert_eq!(engine.segment_entities[s as usize], e, "segment entity");
                let ends =
                    packed.topo.segments[s as usize].map(|i| engine.node_entities[i as usize]);
                let nodes = segments.get(world, e).expect("segment").nodes;
                assert!(
                    ends == nodes || ends == [nodes[1], nodes[0]],
                    "segment ends"
                );
            }
            rings[c] = packed.topo.ring(c).to_vec();
        }
        let fresh = Topology::from_rings(packed.pos.len(), &rings).expect("world rings");
        assert_eq!(
            canonical(&packed.topo),
            canonical(&fresh),
            "patched topology"
        );
        assert_eq!(packed.cluster_of, clusters(&packed.topo), "clusters");
        let mut friction = Vec::new();
        segment_friction(&packed.topo, &packed.params, &mut friction);
        assert_eq!(packed.friction, friction, "segment friction");
        let segments = packed.topo.segments.len();
        assert_eq!(packed.segs.length.len(), segments, "segment geometry");
        assert_eq!(
            packed.cluster_centre.len(),
            packed.cluster_count(),
            "cluster centres"
        );
    }

    /// One pass that splits a segment and collapses another, patched: the
    /// new node and the merged one are where the edits put them, the packed
    /// state is the world's, and its geometry is that of the positions.
    #[test]
    fn a_patched_pass_leaves_the_state_a_rebuild_reads() {
        let mut sim = Simulation::from_scene(&default_scene()).expect("default scene builds");
        for _ in 0..5 {
            sim.step().expect("step");
        }
        let world = sim.synced_world();
        // The geometry of the current positions, which the patch must keep
        // as a full measurement would leave it.
        world.resource_mut::<Engine>().packed.update_geometry();
        let engine = world.resource::<Engine>();
        let topo = &engine.packed.topo;
        let entity_of = |s: usize| engine.segment_entities[s];
        // An outer segment collapses whose kept node a is in a cell X
        // without the removed node b: X's outer segment at a changes length
        // though no edit touches X. The first segment away from both splits.
        let in_ring = |c: usize, i: u32| topo.ring(c).contains(&i);
        let index = |n: Entity| world.get::<PackedIndex>(n).expect("node").0;
        let ends = |s: usize| {
            world
                .get::<Segment>(entity_of(s))
                .expect("segment")
                .nodes
                .map(index)
        };
        let (collapse, reshaped) = (0..topo.segments.len())
            .filter(|&s| !topo.is_shared(s))
            .find_map(|s| {
                let [a, b] = ends(s);
                let x = (0..topo.cell_count()).find(|&c| in_ring(c, a) && !in_ring(c, b));
                x.map(|x| (s, x as u32))
            })
            .expect("an outer segment at a junction");
        let split = (0..topo.segments.len())
            .find(|&s| {
                let away = !topo.segments[s].iter().any(|i| ends(collapse).contains(i));
                away && !topo.segment_cells[s].contains(&reshaped)
            })
            .expect("a segment away from the collapse");
        let (split, collapse) = (entity_of(split), entity_of(collapse));
        let packed_cell = |world: &World, c: Entity| world.get::<PackedCell>(c).expect("cell").0;
        let packed_index = |world: &World, n: Entity| world.get::<PackedIndex>(n).expect("node").0;
        let mut edits = PackedEdits::default();

        let cells = world.get::<Segment>(split).expect("segment").cells;
        edits
            .cells
            .extend(cells.into_iter().flatten().map(|c| packed_cell(world, c)));
        let m = split_segment(world, split);
        edits.added.push(m);
        let [a, b] = world.get::<Segment>(collapse).expect("segment").nodes;
        let (pa, pb) = (packed_index(world, a), packed_index(world, b));
        let site = CollapseSite::scan(world, collapse);
        if let [Some(c0), Some(c1)] = world.get::<Segment>(collapse).expect("segment").cells {
            edits
                .unlinked
                .push((packed_cell(world, c0), packed_cell(world, c1)));
        }
        collapse_segment_at(world, collapse, &site).expect("collapse");
        edits
            .cells
            .extend(site.cells_of_b.iter().map(|&c| packed_cell(world, c)));
        edits.collapsed.push((pb, pa));
        let before = world.resource::<Engine>().packed.pos.len();
        patch(world, edits);

        assert_eq!(world.resource::<Engine>().packed.pos.len(), before);
        assert_packed_matches_world(world);
        let packed = &world.resource::<Engine>().packed;
        let mut measured = packed.clone();
        measured.update_geometry();
        assert_eq!(packed.segs.length, measured.segs.length, "segment lengths");
        assert_eq!(packed.segs.tangent, measured.segs.tangent, "tangents");
        assert_eq!(packed.segs.centre, measured.segs.centre, "segment centres");
        assert_eq!(packed.cells.area, measured.cells.area, "cell areas");
        assert_eq!(
            packed.cells.perimeter, measured.cells.perimeter,
            "perimeters"
        );
        assert_eq!(packed.cells.centroid, measured.cells.centroid, "centroids");
        assert_eq!(
            packed.cluster_centre, measured.cluster_centre,
            "cluster centres"
        );
    }
}
