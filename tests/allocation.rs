//! The step allocates nothing in steady state (no heap allocation per step
//! outside remesh events and sample recording), for every integrator.

use cellflow::run::setup::simulation_from_scene;
use cellflow::scene::{Geometry, Layout as CellLayout, Scene, load};
use cellflow::solver::Method;
use cellflow::solver::operator::{FrictionOperator, Layout as OperatorLayout};
use std::alloc::{GlobalAlloc, Layout, System};
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};

/// Counts every allocation made through the global allocator.
struct Counting;

static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn scene_file(name: &str) -> Scene {
    load(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenes")
            .join(name),
    )
    .unwrap()
}

fn allocations_per_step(
    scene_file_name: &str,
    method: Method,
    tolerance: Option<f64>,
) -> (u64, u64) {
    allocations_per_step_of(scene_file(scene_file_name), method, tolerance)
}

fn allocations_per_step_of(mut scene: Scene, method: Method, tolerance: Option<f64>) -> (u64, u64) {
    scene.remesh = None;
    scene.expectations.clear();
    scene.run.sample_interval = 1e9;
    scene.integrator.method = method;
    scene.integrator.tolerance = tolerance;
    if method == Method::Implicit {
        scene.integrator.dt = 1e-3;
    }
    let mut sim = simulation_from_scene(&scene).unwrap();
    // On a rayon worker thread, as `run_until` steps (so large systems
    // factorise on two threads), with every worker started first (a starting
    // thread allocates).
    rayon::broadcast(|_| ());
    rayon::scope(|_| {
        for _ in 0..50 {
            sim.step().unwrap();
        }
        let before = ALLOCATIONS.load(Ordering::Relaxed);
        let steps = 500;
        for _ in 0..steps {
            sim.step().unwrap();
        }
        (ALLOCATIONS.load(Ordering::Relaxed) - before, steps)
    })
}

#[test]
fn steps_allocate_nothing_in_steady_state() {
    for (scene, method, tolerance) in [
        ("fig4_cluster_n4.ron", Method::Explicit, None),
        ("fig4_cluster_n4.ron", Method::Implicit, None),
        ("fig2a_round_cell.ron", Method::Explicit, Some(1e-4)),
        ("fig2d_elongated_cell.ron", Method::Explicit, None),
        ("fig2a_round_cell.ron", Method::Implicit, Some(1e-4)),
        ("fig3a_walls.ron", Method::Explicit, None),
    ] {
        let (allocs, steps) = allocations_per_step(scene, method, tolerance);
        assert_eq!(
            allocs, 0,
            "{scene} {method:?} tolerance {tolerance:?}: {allocs} allocations in {steps} steps"
        );
    }
    // In the same test: the counter sees every thread's allocations.
    let (allocs, steps) = allocations_per_step_of(large_cluster(), Method::Explicit, None);
    assert_eq!(
        allocs, 0,
        "300 cells, two-thread factorisation: {allocs} allocations in {steps} steps"
    );
}

/// A 300-cell cluster: its friction operator's elimination is split across
/// two threads.
fn large_cluster() -> Scene {
    let mut scene = scene_file("fig4_cluster_n4.ron");
    scene.geometry = Geometry::Cluster {
        cells: 300,
        segment_length: 0.2,
        center: (0.0, 0.0),
        rotation: 0.0,
        layout: CellLayout::Voronoi { seed: 1, relax: 10 },
    };
    let sim = simulation_from_scene(&scene).unwrap();
    let packed = &sim.engine().packed;
    let op = FrictionOperator::new(&packed.topo, OperatorLayout::for_friction(&packed.friction));
    assert!(
        op.is_split(),
        "the test needs a split elimination (work {}, nodes {})",
        op.factor_work(),
        packed.pos.len()
    );
    scene
}
