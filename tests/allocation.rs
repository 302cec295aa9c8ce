//! The step allocates nothing in steady state (no heap allocation per step
//! outside remesh events and sample recording), for every integrator.

use cellflow::physics::terms::{ContactRepulsion, ForceTerm};
use cellflow::scene::load;
use cellflow::simulation::Simulation;
use cellflow::solver::Method;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};

/// Counts the allocations made through the global allocator on the threads
/// that count ([`counting`]): the test's own and its pool's workers. Other
/// threads of the process allocate meanwhile (libtest's main thread prints a
/// finished test's result while the next one runs), and must not count.
struct Counting;

static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

thread_local! {
    /// Whether this thread's allocations count.
    static COUNTED: Cell<bool> = const { Cell::new(false) };
}

/// Makes this thread's allocations count from now on.
fn counting() {
    COUNTED.with(|c| c.set(true));
}

/// Counts one allocation if this thread counts.
fn count() {
    if COUNTED.try_with(Cell::get).unwrap_or(false) {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Held by each test while it counts: the count is one for all threads that
/// count, so the tests take turns.
static COUNTING: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// One step's allocations, and whether the contact repulsion was in use
/// after it (the one force term whose use follows the contact candidates,
/// which changes the step schedule).
struct StepAllocations {
    allocations: u64,
    repels: bool,
}

/// The allocations of `steps` steps of `scene_file` after a warm-up of 50,
/// without remeshing or sampling, and the repulsion's use after the warm-up.
fn allocations_per_step(
    scene_file: &str,
    method: Method,
    tolerance: Option<f64>,
    steps: usize,
) -> (bool, Vec<StepAllocations>) {
    let mut scene = load(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenes")
            .join(scene_file),
    )
    .unwrap();
    scene.remesh = None;
    scene.expectations.clear();
    if scene_file.starts_with("fig4_cluster") {
        // Quadrants, as this test was written for: without remeshing the
        // scene's row layout stops the implicit run (velocities reversing,
        // step 636 at dt 1e-3) before the 650 steps are done.
        scene.set("geometry.layout", "Sectors").unwrap();
    }
    scene.run.sample_interval = 1e9;
    scene.integrator.method = method;
    scene.integrator.tolerance = tolerance;
    if method == Method::Implicit {
        scene.integrator.dt = 1e-3;
    }
    counting();
    let mut sim = Simulation::from_scene(&scene).unwrap();
    for _ in 0..50 {
        sim.step().unwrap();
    }
    let repels = |sim: &Simulation| ContactRepulsion.is_used(sim.packed().state);
    let at_start = repels(&sim);
    let mut log = Vec::with_capacity(steps);
    for _ in 0..steps {
        let before = ALLOCATIONS.load(Ordering::Relaxed);
        sim.step().unwrap();
        let allocations = ALLOCATIONS.load(Ordering::Relaxed) - before;
        let repels = repels(&sim);
        log.push(StepAllocations {
            allocations,
            repels,
        });
    }
    (at_start, log)
}

/// No step allocates but one after which the repulsion joins or leaves the
/// schedule for the first time in the run (its schedule is built then, and
/// kept): a lone cell without remeshing bunches its nodes at the rear until
/// its surface comes within the contact range of itself and the repulsion
/// joins, and when it leaves again the schedule before is taken back.
#[test]
fn steps_allocate_nothing_in_steady_state() {
    let _turn = COUNTING.lock().unwrap_or_else(|e| e.into_inner());
    let mut switches = 0;
    for (scene, method, tolerance) in [
        ("fig4_cluster_n4.ron", Method::Explicit, None),
        ("fig4_cluster_n4.ron", Method::Implicit, None),
        ("fig2a_round_cell.ron", Method::Explicit, Some(1e-4)),
        ("fig2d_elongated_cell.ron", Method::Explicit, None),
        ("fig2a_round_cell.ron", Method::Implicit, Some(1e-4)),
        ("fig3a_walls.ron", Method::Explicit, None),
    ] {
        let (at_start, log) = allocations_per_step(scene, method, tolerance, 600);
        let mut seen = [false; 2];
        seen[usize::from(at_start)] = true;
        let mut repels = at_start;
        for (k, step) in log.iter().enumerate() {
            let first_time = step.repels != repels && !seen[usize::from(step.repels)];
            switches += usize::from(step.repels != repels);
            if step.allocations > 0 {
                assert!(
                    first_time,
                    "{scene} {method:?} tolerance {tolerance:?}: {} allocations in step {k} \
                     of 600 (repulsion in use before {repels}, after {})",
                    step.allocations, step.repels
                );
            }
            seen[usize::from(step.repels)] = true;
            repels = step.repels;
        }
    }
    // The adaptive round cells each let the repulsion join and leave once.
    assert!(switches >= 2, "the schedule switches were not exercised");
}

/// A tissue whose solve splits into parallel pieces (a Voronoi cluster of
/// 700 cells) allocates nothing in its steps on the calling thread, and
/// with each step handed to a pool of two threads (as a simulation on
/// several threads hands its steps) nothing but rayon's queue of jobs
/// handed to the pool, which takes a new block of slots every 63 jobs: at
/// most one allocation per 50 steps.
#[test]
fn a_parallel_step_allocates_nothing_but_the_pool_queue() {
    let _turn = COUNTING.lock().unwrap_or_else(|e| e.into_inner());
    let mut scene =
        load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/fig4_cluster_n10.ron")).unwrap();
    scene.geometry = cellflow::scene::Geometry::Cluster {
        cells: 700,
        segment_length: 0.2,
        center: (0.0, 0.0),
        rotation: 0.0,
        layout: cellflow::scene::Layout::Voronoi { seed: 3, relax: 5 },
    };
    scene.remesh = None;
    scene.expectations.clear();
    scene.run.sample_interval = 1e9;
    counting();
    let steps: u64 = 300;
    // Never dropped: a pool's threads wind down after it is dropped, and
    // what they free and allocate then would count in the other test.
    static POOL: std::sync::OnceLock<rayon::ThreadPool> = std::sync::OnceLock::new();
    let pool = POOL.get_or_init(|| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .start_handler(|_| counting())
            .build()
            .unwrap()
    });
    for threads in [1, 2] {
        let mut sim = Simulation::from_scene(&scene).unwrap();
        let mut step = || {
            if threads == 1 {
                sim.step().unwrap()
            } else {
                pool.install(|| sim.step().unwrap())
            }
        };
        for _ in 0..20 {
            step();
        }
        let before = ALLOCATIONS.load(Ordering::Relaxed);
        for _ in 0..steps {
            step();
        }
        let allocations = ALLOCATIONS.load(Ordering::Relaxed) - before;
        let allowed = if threads == 1 { 0 } else { steps.div_ceil(50) };
        assert!(
            allocations <= allowed,
            "{threads} threads: {allocations} allocations in {steps} steps (allowed {allowed})"
        );
    }
}
