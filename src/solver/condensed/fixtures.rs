//! Test matrices for the condensed solver's tests: grid tissues with
//! junctions of three and four segments, random positive definite entries
//! per segment, and the residual of a solve against the assembled matrix.

use super::{CondensedSolver, NONE};
use crate::physics::mesh::Topology;
use crate::random::SplitMix64;

/// A rows x cols grid of square cells whose sides are cut into `k`
/// segments: junctions of three and four segments, chains between them
/// (k > 1) or segments joining junctions directly (k = 1).
pub(super) fn grid(rows: u32, cols: u32, k: u32) -> Topology {
    let width = cols * k + 1;
    let id = |x: u32, y: u32| y * width + x;
    let rings: Vec<Vec<u32>> = (0..rows)
        .flat_map(|r| (0..cols).map(move |c| (r, c)))
        .map(|(r, c)| {
            let (x0, y0) = (c * k, r * k);
            let bottom = (0..k).map(|i| id(x0 + i, y0));
            let right = (0..k).map(|i| id(x0 + k, y0 + i));
            let top = (0..k).map(|i| id(x0 + k - i, y0 + k));
            let left = (0..k).map(|i| id(x0, y0 + k - i));
            bottom.chain(right).chain(top).chain(left).collect()
        })
        .collect();
    // Node ids are lattice points; those off every ring stay isolated
    // and are left out by renumbering.
    let mut number = vec![NONE; (width * (rows * k + 1)) as usize];
    let mut count = 0;
    let rings: Vec<Vec<u32>> = rings
        .into_iter()
        .map(|ring| {
            ring.into_iter()
                .map(|i| {
                    if number[i as usize] == NONE {
                        number[i as usize] = count;
                        count += 1;
                    }
                    number[i as usize]
                })
                .collect()
        })
        .collect();
    Topology::from_rings(count as usize, &rings).expect("valid grid")
}

/// Random positive entries per segment with the diagonal above the
/// coupling, so the assembled matrix is positive definite (as the friction
/// operator's l eta / 3 and l eta / 6 are).
pub(super) fn entries(topo: &Topology, seed: u64) -> Vec<(f64, f64)> {
    let mut rng = SplitMix64(seed);
    (0..topo.segments.len())
        .map(|_| {
            let diag = 0.1 + rng.uniform();
            (diag, diag * (0.2 + 0.7 * rng.uniform()))
        })
        .collect()
}

/// Largest |A x - b| over both right-hand sides, relative to max |b|.
fn residual(topo: &Topology, entries: &[(f64, f64)], x: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
    let mut ax = vec![[0.0; 2]; b.len()];
    for (&[i, j], &(diag, off)) in topo.segments.iter().zip(entries) {
        let (i, j) = (i as usize, j as usize);
        for r in 0..2 {
            ax[i][r] += diag * x[i][r] + off * x[j][r];
            ax[j][r] += diag * x[j][r] + off * x[i][r];
        }
    }
    let scale = b.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    let worst = ax.iter().flatten().zip(b.iter().flatten());
    worst.fold(0.0f64, |m, (p, q)| m.max((p - q).abs())) / scale
}

/// The residual of `solver` on `topo`'s matrix, and the solution.
pub(super) fn solve_with(
    topo: &Topology,
    mut solver: CondensedSolver,
    seed: u64,
) -> (f64, Vec<[f64; 2]>) {
    let values = entries(topo, seed);
    solver.assemble(values.iter().copied());
    solver.factorize().expect("positive definite");
    let mut rng = SplitMix64(seed + 1);
    let b: Vec<[f64; 2]> = (0..topo.node_count)
        .map(|_| [rng.uniform() - 0.5, rng.uniform() - 0.5])
        .collect();
    let mut x = vec![[0.0; 2]; b.len()];
    solver.solve2(&b, &mut x);
    (residual(topo, &values, &x, &b), x)
}
