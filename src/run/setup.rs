//! Between scenes and simulations: a scene's initial state as a [`Setup`], and a
//! running simulation's state as a scene that loads and continues the run.

use crate::model::components::{Cell, NodeId, Polarity, Position};
use crate::model::edit::CellSpawn;
use crate::model::resources::Remeshing;
use crate::scene::{CellOverride, ExplicitCell, Geometry, Scene, SceneError};
use crate::systems::simulation::{Setup, Simulation};

/// Resolves a scene into the initial state of a simulation.
pub fn setup_from_scene(scene: &Scene) -> Result<Setup, SceneError> {
    let built = scene.build()?;
    let integrator = scene.integrator.resolve(scene);
    Ok(Setup {
        nodes: built.nodes.iter().map(|n| (n.id, n.pos)).collect(),
        cells: built
            .cells
            .iter()
            .map(|c| CellSpawn {
                id: c.id,
                ring: c.ring.clone(),
                params: c.params,
                tension: c.tension,
                polarity: c.polarity,
            })
            .collect(),
        inner: scene.inner_tension,
        walls: scene.walls,
        remesh: scene.remesh.map(|r| Remeshing {
            l_long: r.l_long,
            l_short: r.l_short,
        }),
        dt: integrator.dt,
        method: integrator.method,
        tolerance: integrator.tolerance,
        t0: scene.run.start_time,
        seed: scene.seed,
        sample_interval: scene.run.sample_interval,
    })
}

/// Builds the simulation of a scene.
pub fn simulation_from_scene(scene: &Scene) -> Result<Simulation, SceneError> {
    let setup = setup_from_scene(scene)?;
    Simulation::new(&setup).map_err(|e| SceneError::at("geometry", e.to_string()))
}

/// The current state as a scene: explicit geometry with the current node
/// positions and stable ids, each cell's current polarity, and the start time
/// set to now, so that loading it continues the run.
pub fn state_as_scene(scene: &Scene, sim: &mut Simulation) -> Scene {
    let t = sim.time();
    let world = sim.world_mut();
    let mut nodes: Vec<(u32, f64, f64)> = world
        .query::<(&NodeId, &Position)>()
        .iter(world)
        .map(|(id, p)| (id.0, p.0.x, p.0.y))
        .collect();
    nodes.sort_by_key(|n| n.0);
    let mut cells: Vec<(ExplicitCell, f64)> = world
        .query::<(&Cell, &Polarity)>()
        .iter(world)
        .map(|(c, p)| {
            let ids = c
                .nodes
                .iter()
                .map(|&n| world.get::<NodeId>(n).expect("ring node").0)
                .collect();
            (
                ExplicitCell {
                    id: c.id,
                    nodes: ids,
                },
                p.0,
            )
        })
        .collect();
    cells.sort_by_key(|c| c.0.id);
    let mut out = scene.clone();
    for (cell, polarity) in &cells {
        match out.cells.iter_mut().find(|o| o.id == cell.id) {
            Some(o) => o.polarity = Some(*polarity),
            None => out.cells.push(CellOverride {
                id: cell.id,
                polarity: Some(*polarity),
                ..Default::default()
            }),
        }
    }
    out.cells.sort_by_key(|o| o.id);
    out.geometry = Geometry::Explicit {
        nodes,
        cells: cells.into_iter().map(|c| c.0).collect(),
    };
    out.run.start_time = t;
    out.run.t_end = t + (scene.run.t_end - scene.run.start_time);
    out.run.measure_from = None;
    out
}
