//! Tests of the whole factorisation: dense matrices with the structures the
//! symbolic phase stores specially (chain rows and runs, supernode panels, a
//! quasi-definite border), factorised and solved.

use super::*;
use crate::solver::ordering::{
    Dissected, Dissection, amd_order, amd_parts_order, chain_first_order,
};
use crate::solver::pattern::SymPattern;

/// Factors of a dense symmetric matrix (given row-major) under the
/// ordering `order` computes from its pattern, with each value written at
/// the slot the factorisation gives it.
fn factor_dense(a: &[Vec<f64>], order: fn(&[u32], &[u32]) -> Vec<u32>) -> Ldl {
    let n = a.len();
    let nonzeros = || {
        (0..n)
            .flat_map(move |i| (0..n).map(move |j| (i, j)))
            .filter(|&(i, j)| a[i][j] != 0.0)
    };
    let pattern = SymPattern::from_pairs(n, nonzeros().map(|(i, j)| (i as u32, j as u32)));
    let perm = order(&pattern.col_ptr, &pattern.row_idx);
    let mut ldl = Ldl::new(&pattern, perm);
    let mut values = vec![0.0; ldl.input_len()];
    for (i, j) in nonzeros() {
        if let Some(q) = ldl.oriented_slot(i as u32, j as u32) {
            values[q as usize] += a[i][j];
        }
    }
    ldl.factorize(&values).unwrap();
    ldl
}

/// A x for a dense row-major A.
fn multiply(a: &[Vec<f64>], x: &[f64]) -> Vec<f64> {
    a.iter()
        .map(|row| row.iter().zip(x).map(|(p, q)| p * q).sum())
        .collect()
}

/// Solves A x = A x_true with `ldl` (one right-hand side) and checks x
/// against x_true entry by entry within `tol`.
fn assert_solves(ldl: &mut Ldl, a: &[Vec<f64>], x_true: &[f64], tol: f64) {
    let mut x = multiply(a, x_true);
    ldl.solve_in_place(&mut x);
    for (got, want) in x.iter().zip(x_true) {
        assert!((got - want).abs() < tol, "{got} vs {want}");
    }
}

#[test]
fn solves_a_cyclic_tridiagonal_and_a_quasi_definite_system() {
    // Cyclic tridiagonal SPD (a ring's friction operator) bordered by one
    // negative diagonal unknown coupled to every node.
    let n = 7;
    let mut a = vec![vec![0.0; n + 1]; n + 1];
    for i in 0..n {
        a[i][i] = 2.0 / 3.0 + 0.1 * i as f64;
        a[i][(i + 1) % n] = 1.0 / 6.0;
        a[(i + 1) % n][i] = 1.0 / 6.0;
        a[i][n] = 0.3 + 0.05 * i as f64;
        a[n][i] = a[i][n];
    }
    a[n][n] = -0.5;
    let mut ldl = factor_dense(&a, amd_order);
    assert!(!ldl.is_positive_definite());
    let x_true: Vec<f64> = (0..=n).map(|i| (i as f64).sin() + 0.5).collect();
    assert_solves(&mut ldl, &a, &x_true, 1e-12);
}

#[test]
fn chains_between_junctions_solve_exactly() {
    // Two junction nodes joined by three chains of 9 nodes (two cells
    // sharing a boundary): the chain rows take the simple path and the
    // junction rows read the chains as runs.
    let (junctions, chain_len) = (2, 9);
    let n = junctions + 3 * chain_len;
    let mut a = vec![vec![0.0; n]; n];
    let mut couple = |i: usize, j: usize, w: f64| {
        a[i][j] += w / 6.0;
        a[j][i] += w / 6.0;
        a[i][i] += w / 3.0;
        a[j][j] += w / 3.0;
    };
    for c in 0..3 {
        let node = |k: usize| junctions + c * chain_len + k;
        couple(0, node(0), 1.0 + 0.1 * c as f64);
        for k in 1..chain_len {
            couple(node(k - 1), node(k), 0.7 + 0.05 * (k + c) as f64);
        }
        couple(node(chain_len - 1), 1, 0.9);
    }
    let mut ldl = factor_dense(&a, chain_first_order);
    assert!(ldl.simple.iter().filter(|&&s| s).count() >= 3 * (chain_len - 2));
    assert!(
        ldl.row_items
            .iter()
            .any(|i| matches!(i, RowItem::Run { len, .. } if *len > 2))
    );
    let x_true: Vec<f64> = (0..n).map(|i| (0.61 * i as f64).sin() - 0.3).collect();
    assert_solves(&mut ldl, &a, &x_true, 1e-12);
}

#[test]
fn panels_of_a_grid_with_a_dense_border_solve_exactly() {
    // A 12 x 12 grid graph (the fill of a 2D mesh makes wide supernodes)
    // with uneven weights, bordered by a negative unknown coupled to one
    // row of the grid (the implicit area term's structure).
    let side = 12;
    let n = side * side;
    let mut a = vec![vec![0.0; n + 1]; n + 1];
    for i in 0..n {
        let (r, c) = (i / side, i % side);
        for j in [
            (c + 1 < side).then_some(i + 1),
            (r + 1 < side).then_some(i + side),
        ]
        .into_iter()
        .flatten()
        {
            let w = 0.5 + 0.4 * ((i * 7 + j * 3) as f64).sin();
            a[i][j] = -w;
            a[j][i] = -w;
            a[i][i] += w;
            a[j][j] += w;
        }
        a[i][i] += 0.05 + 0.01 * (i % 5) as f64;
        if i < side {
            a[i][n] = 0.2 + 0.03 * i as f64;
            a[n][i] = a[i][n];
        }
    }
    a[n][n] = -0.7;
    let mut ldl = factor_dense(&a, amd_order);
    let widest = ldl.supernodes.iter().map(|s| s.width).max().unwrap_or(0);
    assert!(
        widest >= 6,
        "the grid's separators should form panels, widest {widest}"
    );
    let x_true: Vec<f64> = (0..=n).map(|i| (0.37 * i as f64).cos() + 0.2).collect();
    assert_solves(&mut ldl, &a, &x_true, 1e-10);
    let rhs: Vec<[f64; 2]> = multiply(&a, &x_true)
        .iter()
        .map(|&v| [v, -2.0 * v])
        .collect();
    let mut two = vec![[0.0; 2]; rhs.len()];
    ldl.solve2(&rhs, &mut two);
    for (pair, want) in two.iter().zip(&x_true) {
        assert!((pair[0] - want).abs() < 1e-10 && (pair[1] + 2.0 * want).abs() < 1e-10);
    }
}

/// The pattern of a `side` x `side` grid graph (five-point stencil) and
/// positive definite values for it in `ldl`'s input order (diagonally
/// dominant, varied with the position).
fn grid_system(side: u32) -> (SymPattern, Vec<(u32, u32, f64)>) {
    let id = |x: u32, y: u32| y * side + x;
    let mut entries = Vec::new();
    for y in 0..side {
        for x in 0..side {
            let i = id(x, y);
            entries.push((i, i, 4.5 + ((i * 7919) % 13) as f64 / 13.0));
            if x + 1 < side {
                entries.push((i, id(x + 1, y), -1.0 + 0.01 * (x % 5) as f64));
            }
            if y + 1 < side {
                entries.push((i, id(x, y + 1), -0.9 - 0.01 * (y % 3) as f64));
            }
        }
    }
    let n = (side * side) as usize;
    let pattern = SymPattern::from_pairs(n, entries.iter().map(|&(i, j, _)| (i, j)));
    (pattern, entries)
}

/// Factorises and solves a grid system under the ordering in parts in the
/// current thread context; returns the solution and the residual.
fn dissected_solve(pattern: &SymPattern, entries: &[(u32, u32, f64)]) -> (Vec<[f64; 2]>, f64) {
    let n = pattern.dim();
    let ordering = amd_parts_order(&pattern.col_ptr, &pattern.row_idx);
    let mut ldl = Ldl::dissected(pattern, ordering);
    let mut values = vec![0.0; ldl.input_len()];
    for &(i, j, v) in entries {
        values[ldl.slot(i, j) as usize] += v;
    }
    ldl.factorize_positive_definite(&values).unwrap();
    let b: Vec<[f64; 2]> = (0..n)
        .map(|i| [(i as f64 * 0.37).sin(), (i as f64 * 0.11).cos()])
        .collect();
    let mut x = vec![[0.0; 2]; n];
    ldl.solve2(&b, &mut x);
    // A x - b, with A from the entries (each symmetric entry once).
    let mut r = b.iter().map(|v| [-v[0], -v[1]]).collect::<Vec<_>>();
    for &(i, j, v) in entries {
        for q in 0..2 {
            r[i as usize][q] += v * x[j as usize][q];
            if i != j {
                r[j as usize][q] += v * x[i as usize][q];
            }
        }
    }
    let residual = r.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    (x, residual)
}

/// A factorisation in parts solves to round-off, and gives the same
/// bits on the calling thread and in pools of one, two and three threads
/// (where its parts run in parallel).
#[test]
fn dissected_factors_solve_alike_on_any_number_of_threads() {
    let (pattern, entries) = grid_system(64);
    let ordering = amd_parts_order(&pattern.col_ptr, &pattern.row_idx);
    assert!(
        ordering.tree.leaves() >= 4,
        "{} parts",
        ordering.tree.leaves()
    );
    let (serial, residual) = dissected_solve(&pattern, &entries);
    assert!(residual < 1e-12, "residual {residual:e}");
    for threads in 1..=3 {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let (x, _) = pool.install(|| dissected_solve(&pattern, &entries));
        assert!(
            x == serial,
            "{threads} threads differ from the calling thread"
        );
    }
}

/// The ordering in parts orders every unknown once, its parts tile their parent
/// (children, then separator), and no entry of the matrix joins a part's two
/// children; a small pattern is one part ordered by minimum degree.
#[test]
fn the_ordering_splits_into_independent_parts() {
    let (pattern, _) = grid_system(50);
    let n = pattern.dim();
    let Dissected { perm, tree } = amd_parts_order(&pattern.col_ptr, &pattern.row_idx);
    let mut seen = vec![false; n];
    perm.iter().for_each(|&p| seen[p as usize] = true);
    assert!(seen.iter().all(|&s| s), "not a permutation");
    let mut pinv = vec![0u32; n];
    for (k, &p) in perm.iter().enumerate() {
        pinv[p as usize] = k as u32;
    }
    let root = tree.root();
    assert_eq!((root.lo, root.hi), (0, n as u32));
    let mut stack = vec![*root];
    let mut splits = 0;
    while let Some(part) = stack.pop() {
        let Some(s) = part.split else { continue };
        splits += 1;
        let (first, second) = (*tree.part(s.first), *tree.part(s.second));
        assert_eq!(
            (first.lo, first.hi, second.lo, second.hi),
            (part.lo, s.mid, s.mid, s.sep)
        );
        assert!(s.sep <= part.hi);
        for k in part.lo..s.mid {
            let old = perm[k as usize] as usize;
            let column = pattern.col_ptr[old] as usize..pattern.col_ptr[old + 1] as usize;
            for &r in &pattern.row_idx[column] {
                let j = pinv[r as usize];
                assert!(
                    !(s.mid..s.sep).contains(&j),
                    "entry joins the children of a part"
                );
            }
        }
        stack.extend([first, second]);
    }
    assert!(splits >= 1);
    let (small, _) = grid_system(20);
    let ordering = amd_parts_order(&small.col_ptr, &small.row_idx);
    assert_eq!(ordering.tree, Dissection::whole(small.dim()));
    assert_eq!(ordering.perm, amd_order(&small.col_ptr, &small.row_idx));
}
