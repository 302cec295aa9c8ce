//! Cost of one explicit step, per node, for clusters of 1, 4, 10 and 100 cells.
//!
//! Parts, each timed on its own on the packed arrays (no ECS):
//! - `forces`: geometry + tensions + every force term the scene uses,
//! - `assembly`: friction blocks + `FrictionSolver::assemble`,
//! - `factorize`: numeric sparse Cholesky (symbolic factorisation reused),
//! - `solve`: `solve_in_place` with the current factor,
//!
//! and whole steps:
//! - `packed_step`: the same parts plus the Euler update, run directly on a
//!   `Packed` + `FrictionSolver` (what the schedule does, without the ECS),
//! - `ecs_step`: `Simulation::step()` with remeshing off (same work as
//!   `packed_step`, plus pack/unpack through the ECS and schedule overhead),
//! - `ecs_step_remesh`: `Simulation::step()` with the scene's remeshing on.
//!
//! Criterion reports per-node rates (`Throughput::Elements(node_count)`); a
//! final table from a manual `Instant` loop prints ns per node-step and the
//! ratio ecs_step / packed_step, measured in the same process.
//!
//! Run: `cargo bench --bench step`

use cellflow::physics::packed::{Energy, Packed};
use cellflow::physics::params::Walls;
use cellflow::run::setup::{setup_from_scene, simulation_from_scene};
use cellflow::scene::{Geometry, Layout, Scene, default_scene};
use cellflow::solver::explicit;
use cellflow::solver::sparse::FrictionSolver;
use cellflow::systems::engine::{Terms, terms_of};
use cellflow::systems::simulation::Simulation;
use criterion::{Criterion, Throughput};
use glam::DVec2;
use std::hint::black_box;
use std::time::{Duration, Instant};

/// Steps after which the packed step restores its initial positions, so that a
/// long criterion run never drifts far from the benchmarked shape.
const RESET_EVERY: u64 = 2000;
/// Steps of the manual timing loop of the summary table.
const MANUAL_STEPS: u32 = 2000;

/// The benchmarked scenes: the Fig. 4 parameters (mu 0, polar rule, K 100,
/// remesh 0.6/0.08, gamma_b 0.5 total) with a cluster geometry.
fn scene(cells: u32) -> Scene {
    let mut s = default_scene();
    let layout = match cells {
        1 | 4 => Layout::Sectors,
        10 => Layout::Rings { inner: 3 },
        // A central disc of 30 sectors inside an annulus of 70 cells: the
        // generator accepts it (cells up to 10^4); the annulus cells are
        // elongated (about 4.5 x 0.7), which does not matter for the cost.
        _ => Layout::Rings { inner: 30 },
    };
    s.name = format!("bench_cluster_n{cells}");
    s.geometry = Geometry::Cluster {
        cells,
        segment_length: 0.2,
        center: (0.0, 0.0),
        rotation: 0.0,
        layout,
    };
    s
}

/// Packed arrays and solver of one scene, stepped without the ECS.
struct PackedCase {
    packed: Packed,
    solver: FrictionSolver,
    terms: Terms,
    walls: Option<Walls>,
    dt: f64,
    rhs: Vec<f64>,
    velocity: Vec<DVec2>,
    start: Vec<DVec2>,
    steps: u64,
}

impl PackedCase {
    fn new(scene: &Scene) -> Self {
        let setup = setup_from_scene(scene).expect("scene builds");
        let sim = Simulation::new(&setup).expect("valid topology");
        let packed = sim.engine().packed.clone();
        let solver = FrictionSolver::new(&packed.topo).expect("symbolic factorisation");
        let n = packed.pos.len();
        let mut case = Self {
            terms: terms_of(&packed),
            start: packed.pos.clone(),
            packed,
            solver,
            walls: setup.walls,
            dt: setup.dt,
            rhs: Vec::with_capacity(2 * n),
            velocity: vec![DVec2::ZERO; n],
            steps: 0,
        };
        // Leave every workspace filled, so each part can be timed on its own.
        case.forces();
        case.assembly();
        case.factorize();
        case.load_rhs();
        case.solver.solve_in_place(&mut case.rhs);
        case
    }

    fn nodes(&self) -> usize {
        self.packed.pos.len()
    }

    /// Geometry, tensions and the force terms the schedule runs for this scene.
    fn forces(&mut self) {
        let p = &mut self.packed;
        p.update_geometry();
        p.clear_forces();
        p.energy = Energy::default();
        p.update_tensions();
        p.add_tension_forces();
        if self.terms.area {
            p.add_area_forces();
        }
        if self.terms.perimeter {
            p.add_perimeter_forces();
        }
        if self.terms.bending {
            p.add_bending_forces();
        }
        if let Some(w) = &self.walls {
            p.add_wall_forces(w);
        }
    }

    fn assembly(&mut self) {
        self.packed.update_friction_blocks();
        self.solver.assemble(&self.packed.blocks);
    }

    fn factorize(&mut self) {
        self.solver.factorize().expect("friction operator is SPD");
    }

    fn load_rhs(&mut self) {
        self.rhs.clear();
        self.rhs
            .extend(self.packed.forces.iter().flat_map(|f| [f.x, f.y]));
    }

    /// One full explicit step on the packed arrays, as the schedule runs it.
    fn step(&mut self) {
        self.forces();
        self.assembly();
        self.factorize();
        self.load_rhs();
        self.solver.solve_in_place(&mut self.rhs);
        for (v, c) in self.velocity.iter_mut().zip(self.rhs.chunks_exact(2)) {
            v.x = c[0];
            v.y = c[1];
        }
        explicit::advance(&mut self.packed.pos, &self.velocity, self.dt);
        self.steps += 1;
        if self.steps.is_multiple_of(RESET_EVERY) {
            self.packed.pos.copy_from_slice(&self.start);
        }
    }
}

fn simulation(scene: &Scene, remesh: bool) -> Simulation {
    let mut s = scene.clone();
    if !remesh {
        s.remesh = None;
    }
    simulation_from_scene(&s).expect("scene builds")
}

/// Steps an ECS simulation, rebuilding it if a step ever fails (a failed step
/// would otherwise be timed as a cheap no-op).
struct EcsCase {
    scene: Scene,
    remesh: bool,
    sim: Simulation,
    steps: u64,
    failures: u64,
}

impl EcsCase {
    fn new(scene: &Scene, remesh: bool) -> Self {
        Self {
            scene: scene.clone(),
            remesh,
            sim: simulation(scene, remesh),
            steps: 0,
            failures: 0,
        }
    }

    fn step(&mut self) {
        self.steps += 1;
        if self.sim.step().is_err() {
            self.failures += 1;
            self.sim = simulation(&self.scene, self.remesh);
        }
    }
}

const SIZES: [u32; 4] = [1, 4, 10, 100];

fn benches(c: &mut Criterion) {
    for &cells in &SIZES {
        let scene = scene(cells);
        let mut case = PackedCase::new(&scene);
        let n = case.nodes() as u64;
        let mut g = c.benchmark_group(format!("step/{cells}cells_{n}nodes"));
        g.throughput(Throughput::Elements(n));
        if cells == 100 {
            g.sample_size(10);
        }
        g.bench_function("forces", |b| b.iter(|| black_box(&mut case).forces()));
        g.bench_function("assembly", |b| b.iter(|| black_box(&mut case).assembly()));
        g.bench_function("factorize", |b| b.iter(|| black_box(&mut case).factorize()));
        // Solve from the same right-hand side each time (refilling it is part of the
        // measured cost, as in the step: one copy of 2n doubles).
        g.bench_function("solve", |b| {
            b.iter(|| {
                case.load_rhs();
                case.solver.solve_in_place(black_box(&mut case.rhs));
            })
        });
        let mut stepper = PackedCase::new(&scene);
        g.bench_function("packed_step", |b| b.iter(|| black_box(&mut stepper).step()));
        let mut ecs = EcsCase::new(&scene, false);
        g.bench_function("ecs_step", |b| b.iter(|| black_box(&mut ecs).step()));
        let mut ecs_r = EcsCase::new(&scene, true);
        g.bench_function("ecs_step_remesh", |b| {
            b.iter(|| black_box(&mut ecs_r).step())
        });
        g.finish();
        println!(
            "  after criterion: ecs_step {} nodes, ecs_step_remesh {} nodes ({} steps, {:?}); throughput uses the initial {n}",
            ecs.sim.engine().packed.pos.len(),
            ecs_r.sim.engine().packed.pos.len(),
            ecs_r.sim.steps(),
            ecs_r.sim.remesh_stats()
        );
        for (name, e) in [("ecs_step", &ecs), ("ecs_step_remesh", &ecs_r)] {
            if e.failures > 0 {
                println!(
                    "WARNING: {cells} cells, {name}: {} of {} steps failed (simulation rebuilt)",
                    e.failures, e.steps
                );
            }
        }
    }
}

/// ns per node-step of `f` run `steps` times after a short warm-up.
fn time_per_node(nodes: usize, steps: u32, mut f: impl FnMut()) -> f64 {
    for _ in 0..steps / 10 {
        f();
    }
    let t = Instant::now();
    for _ in 0..steps {
        f();
    }
    t.elapsed().as_nanos() as f64 / (steps as f64 * nodes as f64)
}

/// Fastest of five runs: the machine is shared (2 cores, concurrent builds), and
/// interference only ever adds time.
fn best(mut f: impl FnMut() -> f64) -> f64 {
    (0..5).map(|_| f()).fold(f64::INFINITY, f64::min)
}

/// The summary table from a plain `Instant` loop, all sizes in this process.
fn summary() {
    println!();
    println!("ns per node-step, manual Instant loop over {MANUAL_STEPS} steps (fastest of 5 runs)");
    println!(
        "{:>5} {:>6} | {:>8} {:>8} {:>9} {:>8} {:>8} | {:>8} {:>9} {:>9} | {:>9} {:>10}",
        "cells",
        "nodes",
        "forces",
        "assembly",
        "factorize",
        "solve",
        "sum",
        "packed",
        "ecs",
        "ecs+rem",
        "ecs/packd",
        "rem/ecs"
    );
    let mut remesh_notes = Vec::new();
    for &cells in &SIZES {
        let scene = scene(cells);
        let mut case = PackedCase::new(&scene);
        let n = case.nodes();
        let forces = best(|| time_per_node(n, MANUAL_STEPS, || case.forces()));
        let assembly = best(|| time_per_node(n, MANUAL_STEPS, || case.assembly()));
        let factorize = best(|| time_per_node(n, MANUAL_STEPS, || case.factorize()));
        let solve = best(|| {
            time_per_node(n, MANUAL_STEPS, || {
                case.load_rhs();
                case.solver.solve_in_place(&mut case.rhs);
            })
        });
        let mut stepper = PackedCase::new(&scene);
        let packed = best(|| time_per_node(n, MANUAL_STEPS, || stepper.step()));
        let mut ecs = EcsCase::new(&scene, false);
        let ecs_t = best(|| time_per_node(n, MANUAL_STEPS, || ecs.step()));
        let mut ecs_r = EcsCase::new(&scene, true);
        let ecs_rt = best(|| time_per_node(n, MANUAL_STEPS, || ecs_r.step()));
        let r = ecs_r.sim.remesh_stats();
        remesh_notes.push(format!(
            "  {cells} cells: {} steps with remeshing, {} splits, {} collapses, {} nodes now",
            ecs_r.sim.steps(),
            r.splits,
            r.collapses,
            ecs_r.sim.engine().packed.pos.len()
        ));
        for (name, e) in [("ecs", &ecs), ("ecs+rem", &ecs_r)] {
            if e.failures > 0 {
                println!(
                    "WARNING: {cells} cells, {name}: {} of {} steps failed (simulation rebuilt)",
                    e.failures, e.steps
                );
            }
        }
        println!(
            "{:>5} {:>6} | {:>8.1} {:>8.1} {:>9.1} {:>8.1} {:>8.1} | {:>8.1} {:>9.1} {:>9.1} | {:>9.2} {:>10.2}",
            cells,
            n,
            forces,
            assembly,
            factorize,
            solve,
            forces + assembly + factorize + solve,
            packed,
            ecs_t,
            ecs_rt,
            ecs_t / packed,
            ecs_rt / ecs_t
        );
    }
    println!("packed = parts + Euler update on the packed arrays; ecs = Simulation::step() with");
    println!("remeshing off; ecs+rem = Simulation::step() with the scene's remeshing (0.6/0.08).");
    println!("remesh events during the ecs+rem loop:");
    for note in remesh_notes {
        println!("{note}");
    }
}

fn main() {
    let mut c = Criterion::default()
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
        .sample_size(20)
        .configure_from_args();
    benches(&mut c);
    c.final_summary();
    summary();
}
