//! Cost of one explicit step, per node, for 1, 10, 16, 100 and 1000 cells (and
//! 10 000 on request: `-- --summary --cells 10000`, about 7 minutes).
//!
//! Parts, each timed on its own on the packed arrays (no ECS):
//! - `forces`: geometry + tensions + the force terms the scene uses,
//! - `assembly`: assembling the friction operator,
//! - `factorize`, `solve`: its solver (x and y decoupled for isotropic friction
//!   with mu = 0, as in these scenes: the chains condensed onto the junctions,
//!   `solver::condensed`, and the junction system by sparse LDL^T),
//! - `faer`: factorisation + solve with faer's sparse Cholesky on the coupled
//!   2n system, the reference solver, as the baseline of the solver ratio;
//!
//! and whole steps:
//! - `packed`: the kernels the step schedule's systems run (the evaluation of
//!   the used terms, the integrator, the divergence checks), called in sequence
//!   on the packed arrays without the schedule,
//! - `ecs`: `Simulation::step()` with remeshing off (the same work run as the
//!   schedule's systems), so `ecs / packed` is the measured ECS overhead,
//! - `ecs+rem`: `Simulation::step()` with the scene's remeshing, over a run
//!   from the start long enough for remesh events (per node present at each
//!   step, since remeshing changes their number), and `edit%` its steps whose
//!   remeshing edited the topology,
//! - `+bend+walls`: the force phase of the same cells with bending and walls
//!   switched on, to show what a scene that does not use them does not pay;
//! - `contact`: `Simulation::step()` with contact handling on (the defaults:
//!   repulsion, attachment, detachment, neighbour exchange) against all of it
//!   off, as the ratio on / off - 1; a second table gives the same for the
//!   paper's scenes and for 100 separate round cells (every surface free),
//!   each stepped from its start with its remeshing and never reset (a reset
//!   is an edit that moves every node at once, which no run has).
//!
//! Multi-cell cases are brick-wall tissues (rows of cells offset by half a cell,
//! so junctions are three-way) with the Fig. 4 parameters.
//!
//! Run: `cargo bench --bench step` (the summary table alone: `-- --summary`;
//! some sizes only: `-- --summary --cells 1000`; the contact table alone:
//! `-- --contact`).

use cellflow::model::components::NodeId;
use cellflow::physics::packed::Packed;
use cellflow::physics::params::Walls;
use cellflow::physics::terms::{ForceTerms, Forces};
use cellflow::scene::{ExplicitCell, Geometry, Scene, default_scene, load};
use cellflow::simulation::Simulation;
use cellflow::solver::divergence::DivergenceCheck;
use cellflow::solver::operator::{FrictionOperator, Unknowns};
use cellflow::solver::sparse::FrictionSolver;
use cellflow::solver::stepper::{StepHost, StepParts, Stepper};
use criterion::{Criterion, Throughput};
use glam::DVec2;
use std::collections::HashMap;
use std::hint::black_box;
use std::path::Path;
use std::time::{Duration, Instant};

/// Steps after which the packed step restores its initial positions.
const RESET_EVERY: u64 = 400;

const SIZES: [u32; 5] = [1, 10, 16, 100, 1000];

/// A brick-wall tissue of `rows` x `cols` cells of area pi, edges discretised
/// once at about `seg` so neighbours share nodes.
fn brick_tissue(rows: usize, cols: usize, seg: f64) -> Geometry {
    let h = 1.4;
    let w = std::f64::consts::PI / h;
    let mut ids: HashMap<(i64, i64), u32> = HashMap::new();
    let mut nodes = Vec::new();
    let mut node = |x: f64, y: f64| -> u32 {
        let key = ((x * 1e6).round() as i64, (y * 1e6).round() as i64);
        *ids.entry(key).or_insert_with(|| {
            nodes.push((nodes.len() as u32, x, y));
            nodes.len() as u32 - 1
        })
    };
    let offset = |r: usize| if r % 2 == 1 { 0.5 * w } else { 0.0 };
    // Breakpoints of line `r` inside [x0, x1]: the vertical boundaries of the
    // rows below and above it.
    let breaks = |line: usize, x0: f64, x1: f64| -> Vec<f64> {
        let mut xs = vec![x0, x1];
        for row in [line.wrapping_sub(1), line] {
            if row < rows {
                for c in 0..=cols {
                    let x = offset(row) + c as f64 * w;
                    if x > x0 + 1e-9 && x < x1 - 1e-9 {
                        xs.push(x);
                    }
                }
            }
        }
        xs.sort_by(f64::total_cmp);
        xs
    };
    let subdivide = |a: f64, b: f64| -> Vec<f64> {
        let k = ((b - a).abs() / seg).ceil().max(1.0) as usize;
        (0..k).map(|i| a + (b - a) * i as f64 / k as f64).collect()
    };
    let mut cells = Vec::new();
    for r in 0..rows {
        for c in 0..cols {
            let (x0, x1) = (offset(r) + c as f64 * w, offset(r) + (c + 1) as f64 * w);
            let (y0, y1) = (r as f64 * h, (r + 1) as f64 * h);
            let mut ring = Vec::new();
            let bottom = breaks(r, x0, x1);
            for pair in bottom.windows(2) {
                ring.extend(subdivide(pair[0], pair[1]).into_iter().map(|x| node(x, y0)));
            }
            ring.extend(subdivide(y0, y1).into_iter().map(|y| node(x1, y)));
            let top = breaks(r + 1, x0, x1);
            for pair in top.windows(2).rev() {
                ring.extend(subdivide(pair[1], pair[0]).into_iter().map(|x| node(x, y1)));
            }
            ring.extend(subdivide(y1, y0).into_iter().map(|y| node(x0, y)));
            cells.push(ExplicitCell {
                id: cells.len() as u32,
                nodes: ring,
            });
        }
    }
    Geometry::Explicit { nodes, cells }
}

/// The Fig. 4 parameters (mu 0, polar rule, K 100, remesh 0.6/0.08, gamma_b 0.5
/// total) on one round cell or a brick tissue.
fn scene(cells: u32) -> Scene {
    let mut s = default_scene();
    s.name = format!("bench_{cells}cells");
    s.expectations.clear();
    s.geometry = match cells {
        1 => Geometry::Circle {
            radius: 1.0,
            segment_length: 0.2,
            center: (0.0, 0.0),
        },
        10 => brick_tissue(2, 5, 0.2),
        16 => brick_tissue(4, 4, 0.2),
        100 => brick_tissue(10, 10, 0.2),
        1000 => brick_tissue(25, 40, 0.2),
        10_000 => brick_tissue(100, 100, 0.2),
        other => panic!("no {other}-cell case: the sizes are {SIZES:?} and 10000"),
    };
    s
}

/// Packed arrays and solvers of one scene, for timing the parts of a step.
struct PackedCase {
    packed: Packed,
    op: FrictionOperator,
    faer: FrictionSolver,
    rhs: Vec<f64>,
    terms: ForceTerms,
    used: Vec<bool>,
    forces: Forces,
    velocity: Vec<DVec2>,
}

impl PackedCase {
    fn new(scene: &Scene) -> Self {
        let sim = Simulation::from_scene(scene).expect("scene builds");
        let packed = sim.packed().state.clone();
        let op = FrictionOperator::new(&packed.topo, Unknowns::for_friction(&packed.friction));
        let faer = FrictionSolver::new(&packed.topo).expect("symbolic factorisation");
        let n = packed.pos.len();
        let terms = ForceTerms::builtin();
        let mut case = Self {
            used: terms.used(&packed),
            terms,
            forces: Forces::default(),
            packed,
            op,
            faer,
            rhs: vec![0.0; 2 * n],
            velocity: vec![DVec2::ZERO; n],
        };
        case.forces();
        case.assembly();
        case.factorize();
        case.solve();
        case.faer();
        case
    }

    fn nodes(&self) -> usize {
        self.packed.pos.len()
    }

    /// Geometry, tensions and the force terms the schedule runs for this scene.
    fn forces(&mut self) {
        self.terms
            .evaluate_used(&mut self.packed, &mut self.forces, &self.used);
    }

    fn assembly(&mut self) {
        self.op.assemble(&self.packed.segs, &self.packed.friction);
    }

    fn factorize(&mut self) {
        self.op.factorize().expect("friction operator is SPD");
    }

    fn solve(&mut self) {
        self.op.solve(&self.forces.node, &mut self.velocity);
    }

    /// The reference: faer's sparse Cholesky on the coupled system.
    fn faer(&mut self) {
        self.packed.update_friction_blocks();
        self.faer.assemble(&self.packed.blocks);
        self.faer.factorize().expect("SPD");
        for (r, f) in self.rhs.chunks_exact_mut(2).zip(&self.forces.node) {
            r[0] = f.x;
            r[1] = f.y;
        }
        self.faer.solve_in_place(&mut self.rhs);
    }
}

/// The packed state a step works on, as a [`StepHost`] whose evaluation
/// calls the used kernels in sequence.
struct PackedHost {
    packed: Packed,
    forces: Forces,
    terms: ForceTerms,
    used: Vec<bool>,
    velocity: Vec<DVec2>,
}

impl StepHost for PackedHost {
    fn parts(&mut self) -> StepParts<'_> {
        StepParts {
            packed: &mut self.packed,
            forces: &self.forces,
            terms: &self.terms,
            velocity: &mut self.velocity,
        }
    }

    fn evaluate(&mut self) {
        self.terms
            .evaluate_used(&mut self.packed, &mut self.forces, &self.used);
    }
}

/// The whole step on the packed arrays without the ECS: the kernels the
/// schedule's systems run (the evaluation of the used terms, the integrator,
/// the divergence checks), called in sequence.
struct PackedStep {
    host: PackedHost,
    stepper: Stepper,
    divergence: DivergenceCheck,
    generation: u64,
    dt: f64,
    start: Vec<DVec2>,
    steps: u64,
}

impl PackedStep {
    fn new(scene: &Scene) -> Self {
        let sim = Simulation::from_scene(scene).expect("scene builds");
        let packed = sim.packed().state.clone();
        let terms = ForceTerms::builtin();
        let integrator = scene.integrator.resolve(scene);
        Self {
            start: packed.pos.clone(),
            host: PackedHost {
                velocity: vec![DVec2::ZERO; packed.pos.len()],
                used: terms.used(&packed),
                terms,
                forces: Forces::default(),
                packed,
            },
            stepper: Stepper::new(integrator.method, integrator.tolerance),
            divergence: DivergenceCheck::default(),
            generation: 0,
            dt: integrator.dt,
            steps: 0,
        }
    }

    fn step(&mut self) {
        self.host.evaluate();
        let (dt, _) = match self.stepper.step(&mut self.host, self.dt) {
            Ok(taken) => taken,
            Err(failed) => panic!("the benchmark step failed: {failed:?}"),
        };
        let host = &mut self.host;
        let fixed = self.stepper.tolerance.is_none().then_some(dt);
        // The benchmark scenes' polar rule is not a gradient flow: no energy check.
        let failed = self.divergence.check(
            self.generation,
            &mut host.packed,
            &host.velocity,
            None,
            self.steps + 1,
            fixed,
        );
        if let Some(failed) = failed {
            panic!("the benchmark step diverged: {failed:?}");
        }
        self.steps += 1;
        if self.steps.is_multiple_of(RESET_EVERY) {
            host.packed.pos.copy_from_slice(&self.start);
            // Restart the divergence checks, as a rebuild would.
            self.generation += 1;
        }
    }
}

/// The scene without remeshing.
fn without_remeshing(scene: &Scene) -> Scene {
    let mut s = scene.clone();
    s.remesh = None;
    s
}

/// The scene with contact handling (repulsion and every adhesion event) off.
fn without_contact(scene: &Scene) -> Scene {
    let mut s = scene.clone();
    s.contact.range = 0.0;
    s.contact.attach_distance = 0.0;
    s.contact.detach_length = 0.0;
    s.contact.exchange_ratio = 0.0;
    s
}

/// Steps an ECS simulation without remeshing. Positions go back to the start
/// every `RESET_EVERY` steps (as in the packed case), so segments never shrink
/// towards the stability limit; a failed step rebuilds the simulation (and is
/// reported, since it would otherwise be timed as a cheap no-op).
struct EcsCase {
    scene: Scene,
    sim: Simulation,
    start: Vec<(NodeId, DVec2)>,
    steps: u64,
    failures: u64,
    /// Whether the positions go back to the start every `RESET_EVERY` steps.
    resets: bool,
}

impl EcsCase {
    fn new(scene: &Scene) -> Self {
        Self::with(without_remeshing(scene), true)
    }

    /// A run of `scene` as it is (with its remeshing) from its start, never
    /// reset: what contact handling costs in a run. A reset is an edit that
    /// moves every node back at once, which ends the engine's move bound and
    /// leaves the contact list built where the nodes no longer are: costs a
    /// run does not have.
    fn from_start(scene: &Scene) -> Self {
        Self::with(scene.clone(), false)
    }

    /// On the calling thread (a pool around its steps splits them).
    fn with(scene: Scene, resets: bool) -> Self {
        let sim = Simulation::from_scene(&scene)
            .expect("scene builds")
            .with_threads(1)
            .expect("threads start");
        let start = sim.nodes().iter().map(|n| (n.id, n.position)).collect();
        Self {
            scene,
            sim,
            start,
            steps: 0,
            failures: 0,
            resets,
        }
    }

    fn step(&mut self) {
        self.steps += 1;
        if self.resets && self.steps.is_multiple_of(RESET_EVERY) {
            let start = self.start.iter().copied();
            self.sim
                .move_nodes(start)
                .expect("the nodes are those of the start");
        }
        if let Err(e) = self.sim.step() {
            if self.failures == 0 {
                eprintln!("{}: step failed: {e}", self.scene.name);
            }
            self.failures += 1;
            self.sim = Simulation::from_scene(&self.scene)
                .expect("scene builds")
                .with_threads(1)
                .expect("threads start");
        }
    }
}

/// Steps of a remeshing run: enough for the tissues' short junction segments
/// to reach l_short and collapse, which starts after a few hundred steps.
const REMESH_RUN_STEPS: u32 = 2000;

/// What a remeshing run measured.
struct RemeshRun {
    /// ns per node-step, counting the nodes present at each step.
    ns_per_node_step: f64,
    /// Steps whose remeshing edited the topology.
    edited_steps: u64,
    /// Steps of the run.
    steps: u32,
}

/// The scene with its remeshing, run from its start for at least
/// `REMESH_RUN_STEPS` steps and about 2e6 node-steps, with every remesh event
/// in its time. Each run repeats the same work (the step is deterministic), so
/// the fastest of three is fair.
fn remeshing_run(scene: &Scene, pool: Option<&rayon::ThreadPool>) -> RemeshRun {
    let mut fastest: Option<RemeshRun> = None;
    for _ in 0..3 {
        let mut sim = Simulation::from_scene(scene)
            .expect("scene builds")
            .with_threads(1)
            .expect("threads start");
        let steps = steps_for(sim.packed().state.pos.len()).max(REMESH_RUN_STEPS);
        let mut node_steps = 0;
        let t = Instant::now();
        for _ in 0..steps {
            node_steps += sim.packed().state.pos.len();
            let stepped = match pool {
                Some(pool) => pool.install(|| sim.step()),
                None => sim.step(),
            };
            if let Err(e) = stepped {
                println!("WARNING: {}, remeshing run: step failed: {e}", scene.name);
                break;
            }
        }
        let run = RemeshRun {
            ns_per_node_step: t.elapsed().as_nanos() as f64 / node_steps as f64,
            edited_steps: sim.remesh_stats().edited_steps,
            steps,
        };
        if fastest
            .as_ref()
            .is_none_or(|f| run.ns_per_node_step < f.ns_per_node_step)
        {
            fastest = Some(run);
        }
    }
    fastest.expect("three runs")
}

fn benches(c: &mut Criterion) {
    for &cells in &SIZES {
        let scene = scene(cells);
        let mut case = PackedCase::new(&scene);
        let n = case.nodes() as u64;
        let mut g = c.benchmark_group(format!("step/{cells}cells_{n}nodes"));
        g.throughput(Throughput::Elements(n));
        g.sample_size(10);
        g.bench_function("forces", |b| b.iter(|| black_box(&mut case).forces()));
        g.bench_function("assembly", |b| b.iter(|| black_box(&mut case).assembly()));
        g.bench_function("factorize", |b| b.iter(|| black_box(&mut case).factorize()));
        g.bench_function("solve", |b| b.iter(|| black_box(&mut case).solve()));
        g.bench_function("faer_reference", |b| b.iter(|| black_box(&mut case).faer()));
        let mut ecs = EcsCase::new(&scene);
        g.bench_function("ecs_step", |b| b.iter(|| black_box(&mut ecs).step()));
        g.finish();
    }
}

/// Steps of the manual timing loop for `nodes` nodes (about 2e6 node-steps).
fn steps_for(nodes: usize) -> u32 {
    (2_000_000 / nodes).clamp(200, 20_000) as u32
}

/// ns per node-step of `f`, after a short warm-up.
fn time_per_node(nodes: usize, mut f: impl FnMut()) -> f64 {
    let steps = steps_for(nodes);
    for _ in 0..steps / 10 {
        f();
    }
    let t = Instant::now();
    for _ in 0..steps {
        f();
    }
    t.elapsed().as_nanos() as f64 / (steps as f64 * nodes as f64)
}

/// Fastest of five runs: interference on a shared machine only adds time.
fn best(mut f: impl FnMut() -> f64) -> f64 {
    (0..5).map(|_| f()).fold(f64::INFINITY, f64::min)
}

/// [`best`] of each case, the runs of the cases taking turns, so that a slow
/// spell of a shared machine hits them alike and their ratios stay fair.
fn best_interleaved<const K: usize>(nodes: usize, mut cases: [&mut dyn FnMut(); K]) -> [f64; K] {
    let mut fastest = [f64::INFINITY; K];
    for _ in 0..5 {
        for (case, t) in cases.iter_mut().zip(&mut fastest) {
            *t = t.min(time_per_node(nodes, case));
        }
    }
    fastest
}

/// Steps `scene` for a second before anything is timed: the first size's
/// parts otherwise came out up to 1.8 times slower than in a later run (the
/// virtual CPU takes a while to reach its full speed).
fn warm_up(scene: &Scene) {
    let mut step = PackedStep::new(scene);
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(1) {
        step.step();
    }
}

/// The summary table from plain `Instant` loops, for `sizes` in this process.
fn summary(sizes: &[u32]) {
    println!(
        "\nns per node-step (fastest of 5 runs of about 2e6 node-steps each; the packed and ECS runs take turns)"
    );
    println!(
        "{:>5} {:>6} {:>5} {:>5} | {:>6} {:>6} {:>6} {:>6} | {:>6} {:>9} | {:>6} {:>6} {:>7} | {:>7} {:>7} {:>6} | {:>11} | {:>8}",
        "cells",
        "nodes",
        "L/n",
        "W/n",
        "forces",
        "assem",
        "factor",
        "solve",
        "faer",
        "faer/ours",
        "packed",
        "ecs",
        "ecs+rem",
        "ecs/pkd",
        "rem/ecs",
        "edit%",
        "+bend+walls",
        "contact"
    );
    warm_up(&scene(sizes[0]));
    for &cells in sizes {
        let scene = scene(cells);
        let mut case = PackedCase::new(&scene);
        let n = case.nodes();
        let forces = best(|| time_per_node(n, || case.forces()));
        let assembly = best(|| time_per_node(n, || case.assembly()));
        let factorize = best(|| time_per_node(n, || case.factorize()));
        let solve = best(|| time_per_node(n, || case.solve()));
        let faer = best(|| time_per_node(n, || case.faer()));
        let mut whole = PackedStep::new(&scene);
        let mut ecs = EcsCase::new(&scene);
        let mut ecs_off = EcsCase::new(&without_contact(&scene));
        let [packed, ecs_t, off_t] = best_interleaved(
            n,
            [&mut || whole.step(), &mut || ecs.step(), &mut || {
                ecs_off.step()
            }],
        );
        let remeshing = remeshing_run(&scene, None);
        let mut heavy_scene = scene.clone();
        heavy_scene.params.kappa = 0.1;
        heavy_scene.walls = Some(Walls { d: 100.0, w: 1.0 });
        let mut heavy = PackedCase::new(&heavy_scene);
        let heavy_forces = best(|| time_per_node(n, || heavy.forces()));
        if ecs.failures > 0 {
            println!(
                "WARNING: {cells} cells, ecs: {} failed steps (rebuilt)",
                ecs.failures
            );
        }
        println!(
            "{:>5} {:>6} {:>5.2} {:>5.1} | {:>6.1} {:>6.1} {:>6.1} {:>6.1} | {:>6.1} {:>9.2} | {:>6.1} {:>6.1} {:>7.1} | {:>7.2} {:>7.2} {:>6.1} | {:>11.1} | {:>+7.1}%",
            cells,
            n,
            case.op.factor_nnz() as f64 / n as f64,
            case.op.factor_work() as f64 / n as f64,
            forces,
            assembly,
            factorize,
            solve,
            faer,
            faer / (factorize + solve),
            packed,
            ecs_t,
            remeshing.ns_per_node_step,
            ecs_t / packed,
            remeshing.ns_per_node_step / ecs_t,
            100.0 * remeshing.edited_steps as f64 / remeshing.steps as f64,
            heavy_forces,
            100.0 * (ecs_t / off_t - 1.0)
        );
    }
    println!(
        "L/n = non-zeros of the factors per node (a multiplier per chain node, three corners per"
    );
    println!(
        "chain, the junction factor L with its fill); W/n = multiply-adds of the factorisation per"
    );
    println!(
        "node (four per chain node, six per chain, and the sum of the squared column counts of L);"
    );
    println!(
        "faer = faer's sparse Cholesky factorisation + solve of the coupled system (the reference);"
    );
    println!("faer/ours = faer / (factor + solve); packed = a whole step on packed arrays; ecs =");
    println!(
        "Simulation::step() without remeshing; ecs+rem = with the scene's remeshing (0.6/0.08),"
    );
    println!(
        "a run from the start of at least 2000 steps, per node present at each step; edit% = its"
    );
    println!(
        "steps whose remeshing edited the topology (each patches the packed state and re-analyses the solver);"
    );
    println!(
        "+bend+walls = the forces column with kappa 0.1 and walls on (what the scene does not pay);"
    );
    println!("contact = ecs with contact handling on (the defaults) against off, minus 1.");
}

/// `part` of `case` run on `pool`.
fn on_pool<'a>(
    pool: &'a rayon::ThreadPool,
    case: &'a std::sync::Mutex<PackedCase>,
    part: fn(&mut PackedCase),
) -> impl FnMut() + 'a {
    move || pool.install(|| part(&mut case.lock().expect("one user")))
}

/// A part of a step, timed on its own.
type StepPart = (&'static str, fn(&mut PackedCase));

/// The step on one and two threads for `sizes` (those whose junction
/// system splits into parts): the parts (forces, factorisation, solve) and
/// the whole step without and with remeshing, each step handed to a pool of
/// one or two threads (as a simulation on several threads does from
/// `PARALLEL_MIN_NODES` nodes on), each with the ratio of one thread to two.
fn threads_summary(sizes: &[u32]) {
    println!(
        "\nns per node-step on 1 and 2 threads (fastest of 5 runs; the thread counts take turns)"
    );
    println!(
        "{:>5} {:>6} {:>5} | {:>17} | {:>17} | {:>17} | {:>17} | {:>17}",
        "cells",
        "nodes",
        "parts",
        "forces 1/2 ratio",
        "factor 1/2 ratio",
        "solve 1/2 ratio",
        "ecs 1/2 ratio",
        "ecs+rem 1/2 ratio"
    );
    let pools = [1, 2].map(|t| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build()
            .expect("threads start")
    });
    let cell = |t1: f64, t2: f64| format!("{t1:>5.1} {t2:>5.1} {:>5.2}", t1 / t2);
    for &cells in sizes {
        let scene = scene(cells);
        let case = PackedCase::new(&scene);
        let n = case.nodes();
        if case.op.parts() == 1 {
            continue;
        }
        let parts_count = case.op.parts();
        let [one, two] = &pools;
        // The same arrays on both thread counts, so that both find them
        // equally (un)cached.
        let case = std::sync::Mutex::new(case);
        let parts: [StepPart; 3] = [
            ("forces", PackedCase::forces),
            ("factor", PackedCase::factorize),
            ("solve", PackedCase::solve),
        ];
        let timed = parts.map(|(_, part)| {
            let [t1, t2] = best_interleaved(
                n,
                [
                    &mut on_pool(one, &case, part),
                    &mut on_pool(two, &case, part),
                ],
            );
            cell(t1, t2)
        });
        let mut ecs1 = EcsCase::new(&scene);
        let mut ecs2 = EcsCase::new(&scene);
        let [e1, e2] = best_interleaved(
            n,
            [&mut || one.install(|| ecs1.step()), &mut || {
                two.install(|| ecs2.step())
            }],
        );
        let (r1, r2) = (
            remeshing_run(&scene, Some(one)),
            remeshing_run(&scene, Some(two)),
        );
        println!(
            "{:>5} {:>6} {:>5} | {} | {} | {} | {} | {}",
            cells,
            n,
            parts_count,
            timed[0],
            timed[1],
            timed[2],
            cell(e1, e2),
            cell(r1.ns_per_node_step, r2.ns_per_node_step)
        );
    }
    println!("parts = independent parts of the junction system's ordering; forces, factor,");
    println!(
        "solve = the parts of the step as in the table above, run in a pool of 1 and of 2 threads;"
    );
    println!(
        "ecs = Simulation::step() without remeshing; ecs+rem = with the scene's remeshing, a run"
    );
    println!("from the start; ratio = 1 thread / 2 threads.");
}

/// 100 round cells of radius 1 (32 nodes each) on a 10 x 10 grid, 0.3
/// apart: every surface free, with the Fig. 2 remesh lengths.
fn separate_cells() -> Scene {
    let mut nodes = Vec::new();
    let mut cells = Vec::new();
    for c in 0..100u32 {
        let centre = DVec2::new(f64::from(c % 10) * 2.3, f64::from(c / 10) * 2.3);
        let first = 32 * c;
        for k in 0..32 {
            let p = centre + DVec2::from_angle(std::f64::consts::TAU * f64::from(k) / 32.0);
            nodes.push((first + k, p.x, p.y));
        }
        cells.push(ExplicitCell {
            id: c,
            nodes: (first..first + 32).collect(),
        });
    }
    let mut scene =
        load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/fig2a_round_cell.ron"))
            .expect("the round cell scene loads");
    scene.geometry = Geometry::Explicit { nodes, cells };
    scene.expectations.clear();
    scene
}

/// Contact on against off on the paper's scenes and on 100 separate cells,
/// each run from its start with its remeshing.
fn contact_summary() {
    println!(
        "\ncontact handling on against off, ns per node-step of Simulation::step() on runs from the start with the scene's remeshing (fastest of 5, taking turns)"
    );
    println!(
        "{:<34} {:>6} {:>8} {:>8} {:>8}",
        "scene", "nodes", "on", "off", "cost"
    );
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut scenes: Vec<(String, Scene)> = [
        "fig2a_round_cell.ron",
        "fig3a_walls.ron",
        "fig4_cluster_n4.ron",
        "fig4_cluster_n10.ron",
        "fig5_rotation_gb02.ron",
    ]
    .iter()
    .map(|f| (f.to_string(), load(&dir.join(f)).expect("scene file loads")))
    .collect();
    scenes.push(("100 separate round cells".to_string(), separate_cells()));
    warm_up(&scenes[0].1);
    for (name, scene) in scenes {
        let mut on = EcsCase::from_start(&scene);
        let mut off = EcsCase::from_start(&without_contact(&scene));
        let n = on.sim.nodes().len();
        let [t_on, t_off] = best_interleaved(n, [&mut || on.step(), &mut || off.step()]);
        println!(
            "{name:<34} {n:>6} {t_on:>8.1} {t_off:>8.1} {:>+7.1}%",
            100.0 * (t_on / t_off - 1.0)
        );
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let summary_only = args.iter().any(|a| a == "--summary");
    // `--contact`: the contact on/off table alone.
    if args.iter().any(|a| a == "--contact") {
        contact_summary();
        return;
    }
    // `--cells N` (repeatable) limits the summary to those sizes.
    let threads_only = args.iter().any(|a| a == "--threads");
    let sizes: Vec<u32> = args
        .windows(2)
        .filter(|w| w[0] == "--cells")
        .map(|w| w[1].parse().expect("--cells takes a number of cells"))
        .collect();
    let sizes = if sizes.is_empty() {
        SIZES.to_vec()
    } else {
        sizes
    };
    if threads_only {
        threads_summary(&sizes);
        return;
    }
    if !summary_only {
        let mut c = Criterion::default()
            .warm_up_time(Duration::from_millis(300))
            .measurement_time(Duration::from_secs(1))
            .sample_size(10)
            .configure_from_args();
        benches(&mut c);
        c.final_summary();
    }
    summary(&sizes);
    threads_summary(&sizes);
    if !args.iter().any(|a| a == "--cells") {
        contact_summary();
    }
}
