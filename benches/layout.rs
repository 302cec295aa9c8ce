//! Cost of building a Voronoi cluster layout (Lloyd steps, the Newton area
//! evening, the exact clipping to the disc, the discretisation) for 100 to
//! 10 000 cells, per cell and as a ratio to the per-cell cost at 100 cells in
//! the same process: a ratio near 1 means the build grows linearly with the
//! cells.
//!
//! `cargo bench --bench layout` (`-- --cells N` for some sizes).

use cellflow::prelude::*;
use std::time::Instant;

/// The Fig. 4 scene's cells (area pi, segment length 0.2) as a Voronoi
/// cluster of `cells` after five Lloyd steps.
fn scene(cells: u32) -> Scene {
    let mut s = default_scene();
    s.geometry = Geometry::Cluster {
        cells,
        segment_length: 0.2,
        center: (0.0, 0.0),
        rotation: 0.0,
        layout: Layout::Voronoi { seed: 1, relax: 5 },
    };
    s
}

/// The fastest of `runs` builds of `scene`, in seconds, and its node count.
fn build_time(scene: &Scene, runs: usize) -> (f64, usize) {
    (0..runs)
        .map(|_| {
            let started = Instant::now();
            let built = scene.build().expect("the layout builds");
            (started.elapsed().as_secs_f64(), built.nodes.len())
        })
        .fold(
            (f64::INFINITY, 0),
            |best, t| if t.0 < best.0 { t } else { best },
        )
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let sizes: Vec<u32> = match args.iter().position(|a| a == "--cells") {
        Some(k) => args[k + 1..].iter().map_while(|a| a.parse().ok()).collect(),
        None => vec![100, 1000, 10_000],
    };
    let (base, _) = build_time(&scene(100), 5);
    let base_per_cell = base / 100.0;
    println!("| cells | nodes | build (s) | per cell (us) | per cell / at 100 cells |");
    println!("|---|---|---|---|---|");
    for cells in sizes {
        let runs = if cells <= 1000 { 5 } else { 2 };
        let (t, nodes) = build_time(&scene(cells), runs);
        let per_cell = t / f64::from(cells);
        println!(
            "| {cells} | {nodes} | {t:.3} | {:.1} | {:.2} |",
            1e6 * per_cell,
            per_cell / base_per_cell
        );
    }
}
