//! Builds a cluster in code and edits it between steps: parameters by
//! dotted path, a cell's polarity, a node dragged, a cell removed and a new
//! one drawn against the cluster, with the run going on in between.
//!
//! ```sh
//! cargo run --release --example build_and_edit
//! ```

use cellflow::prelude::*;

/// Runs `sim` for `duration` and prints where its cells are.
fn run_for(sim: &mut Simulation, duration: f64, what: &str) -> Result<(), StepError> {
    sim.run_until(sim.time() + duration, |_| {})?;
    let cells: Vec<String> = sim
        .cells()
        .iter()
        .map(|c| format!("{}@({:.2},{:.2})", c.id, c.centroid.x, c.centroid.y))
        .collect();
    println!("t = {:.2} after {what}: {}", sim.time(), cells.join(" "));
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // Six cells of area pi cut from a disc, the Fig. 4 parameters.
    let scene = Scene {
        name: "six_cells".into(),
        params: CellParams {
            k: 100.0,
            ..Default::default()
        },
        tension: TensionRule::Polar {
            gamma0: 1.0,
            a: 0.1,
        },
        inner_tension: InnerTension::Total { gamma_b: 0.5 },
        remesh: Some(Remesh {
            l_long: 0.6,
            l_short: 0.08,
        }),
        geometry: Geometry::Cluster {
            cells: 6,
            segment_length: 0.2,
            center: (0.0, 0.0),
            rotation: 0.0,
            layout: Layout::Rings { inner: 1 },
        },
        ..Default::default()
    };
    let mut sim = Simulation::from_scene(&scene)?;
    run_for(&mut sim, 0.2, "the start")?;

    // Parameters, validated as in scene files; a bad value changes nothing.
    sim.set("params.mu", "0.05")?;
    sim.set("inner_tension.gamma_b", "1.0")?;
    if let Err(e) = sim.set("params.k", "-3") {
        println!("refused: {e}");
    }
    run_for(
        &mut sim,
        0.2,
        "more internal viscosity and tighter inner boundaries",
    )?;

    // Turn the first cell's polarity to +y.
    let first = sim.cells()[0].id;
    sim.set_polarity(first, std::f64::consts::FRAC_PI_2)?;
    run_for(&mut sim, 0.2, "cell 0 turned to +y")?;

    // Drag one node of the first cell outwards (ids survive remeshing).
    let node = sim.cell(first).expect("cell 0").ring[0];
    let at = sim.node(node).expect("its node").position;
    sim.move_nodes([(node, at * 1.05)])?;
    run_for(&mut sim, 0.1, "a node pulled out")?;

    // Remove the last cell and draw a new one against the cluster's right side.
    let last = sim.cells().last().expect("cells").id;
    sim.remove_cell(last)?;
    let right = sim
        .cells()
        .iter()
        .map(|c| c.centroid.x)
        .fold(f64::MIN, f64::max);
    let outline: Vec<DVec2> = (0..24)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 24.0;
            DVec2::new(right + 1.9, 0.0) + DVec2::from_angle(a)
        })
        .collect();
    let new = sim.add_cell(&outline, 0.2)?;
    println!("removed cell {last}, drew cell {new}");
    run_for(&mut sim, 0.2, "the edits")?;

    // The state as a scene file that continues the run.
    let state = sim.to_scene();
    println!(
        "{} cells, {} clusters; the state saves as a scene starting at t = {:.2}",
        sim.cells().len(),
        sim.clusters().len(),
        state.run.start_time
    );
    Ok(())
}
