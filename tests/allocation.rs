//! The step allocates nothing in steady state (no heap allocation per step
//! outside remesh events and sample recording), for every integrator.

use cellflow::scene::load;
use cellflow::simulation::Simulation;
use cellflow::solver::Method;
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

fn allocations_per_step(scene_file: &str, method: Method, tolerance: Option<f64>) -> (u64, u64) {
    let mut scene = load(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenes")
            .join(scene_file),
    )
    .unwrap();
    scene.remesh = None;
    scene.expectations.clear();
    scene.run.sample_interval = 1e9;
    scene.integrator.method = method;
    scene.integrator.tolerance = tolerance;
    if method == Method::Implicit {
        scene.integrator.dt = 1e-3;
    }
    let mut sim = Simulation::from_scene(&scene).unwrap();
    for _ in 0..50 {
        sim.step().unwrap();
    }
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    let steps = 500;
    for _ in 0..steps {
        sim.step().unwrap();
    }
    (ALLOCATIONS.load(Ordering::Relaxed) - before, steps)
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
}
