//! The physics kernels against independent numbers (`tests/data/vectors/`,
//! described in its README): geometry, per-segment tension, forces per term,
//! the friction matrix and the velocities M^-1 F, to about 1e-10.

use cellflow::physics::friction::friction_force;
use cellflow::physics::packed::Packed;
use cellflow::physics::params::{CellParams, InnerTension, TensionRule, Walls};
use cellflow::physics::terms::{ForceTerms, Forces};
use cellflow::solver::sparse::FrictionSolver;
use glam::DVec2;
use serde_json::Value;
use std::path::PathBuf;

fn vectors_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/vectors")
}

fn pairs(v: &Value) -> Vec<DVec2> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|p| DVec2::new(p[0].as_f64().unwrap(), p[1].as_f64().unwrap()))
        .collect()
}

fn load(name: &str) -> (Value, Packed, Walls) {
    let path = vectors_dir().join(name);
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    let v: Value = serde_json::from_str(&text).unwrap();
    let pos = pairs(&v["nodes"]);
    let rings: Vec<Vec<u32>> = v["cells"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            r.as_array()
                .unwrap()
                .iter()
                .map(|i| i.as_u64().unwrap() as u32)
                .collect()
        })
        .collect();
    let p = &v["params"];
    let f = |k: &str| p[k].as_f64().unwrap();
    let params = (0..rings.len())
        .map(|c| CellParams {
            eta_par: f("eta_par"),
            eta_perp: f("eta_perp"),
            mu: f("mu"),
            k: f("K"),
            a0: p["A0"][c].as_f64().unwrap(),
            kp: f("Kp"),
            l0: p["L0"][c].as_f64().unwrap(),
            kappa: f("kappa"),
        })
        .collect();
    let (mut rules, mut polarity) = (Vec::new(), Vec::new());
    for r in v["tension_rules"].as_array().unwrap() {
        assert_eq!(r["rule"], "polar");
        rules.push(TensionRule::Polar {
            gamma0: r["gamma0"].as_f64().unwrap(),
            a: r["a"].as_f64().unwrap(),
        });
        polarity.push(r["phi"].as_f64().unwrap());
    }
    let inner = match v["inner_tension"].as_str().unwrap() {
        s if s.starts_with("total") => InnerTension::Total {
            gamma_b: s.split_whitespace().nth(1).unwrap().parse().unwrap(),
        },
        _ => InnerTension::SumOfRules,
    };
    let walls = Walls {
        d: f("wall_d"),
        w: f("wall_w"),
    };
    let packed = Packed::new(pos, &rings, params, rules, polarity, inner).unwrap();
    (v, packed, walls)
}

/// Adds one potential term's forces to a packed state.
/// Geometry, tensions, forces and energies of every built-in term.
fn evaluate(packed: &mut Packed) -> Forces {
    let mut forces = Forces::default();
    ForceTerms::builtin().evaluate(packed, &mut forces);
    forces
}

fn assert_close(what: &str, got: f64, want: f64) {
    let tol = 1e-10 * (1.0 + want.abs());
    assert!((got - want).abs() <= tol, "{what}: got {got}, want {want}");
}

fn assert_vectors(what: &str, got: &[DVec2], want: &[DVec2]) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert_close(&format!("{what}[{i}].x"), g.x, w.x);
        assert_close(&format!("{what}[{i}].y"), g.y, w.y);
    }
}

fn check_file(name: &str) {
    let (v, mut packed, walls) = load(name);
    packed.walls = Some(walls);
    let forces = evaluate(&mut packed);
    let e = &v["expected"];
    for c in 0..packed.topo.cell_count() {
        assert_close("area", packed.cells.area[c], e["area"][c].as_f64().unwrap());
        assert_close(
            "perimeter",
            packed.cells.perimeter[c],
            e["perimeter"][c].as_f64().unwrap(),
        );
    }
    assert_vectors("centroid", &packed.cells.centroid, &pairs(&e["centroid"]));
    for (k, seg) in e["segments"].as_array().unwrap().iter().enumerate() {
        let (a, b) = (
            seg[0].as_u64().unwrap() as u32,
            seg[1].as_u64().unwrap() as u32,
        );
        let s = packed
            .topo
            .segments
            .iter()
            .position(|&[x, y]| (x, y) == (a, b) || (x, y) == (b, a))
            .unwrap_or_else(|| panic!("segment {a}-{b} missing"));
        assert_close(
            &format!("gamma {a}-{b}"),
            packed.gamma[s],
            e["segment_gamma"][k].as_f64().unwrap(),
        );
    }
    // Each term alone. The vectors cover the paper's potential; the contact
    // repulsion is off in these states (no `contact` set) and adds nothing.
    for term in ForceTerms::builtin().iter() {
        let mut alone = vec![DVec2::ZERO; packed.pos.len()];
        term.add_forces(&packed, &mut alone);
        let name = term.name();
        match e["force_by_term"].get(name) {
            Some(want) => assert_vectors(name, &alone, &pairs(want)),
            None => assert!(
                alone.iter().all(|f| *f == DVec2::ZERO),
                "{name}: not in the vectors, yet it adds forces"
            ),
        }
    }
    assert_vectors("force_total", &forces.node, &pairs(&e["force_total"]));

    // Friction matrix column by column: M e_k = -friction_force(e_k).
    packed.update_friction_blocks();
    let n = packed.pos.len();
    let matrix = e["friction_matrix"].as_array().unwrap();
    let mut unit = vec![DVec2::ZERO; n];
    let mut column = vec![DVec2::ZERO; n];
    for k in 0..2 * n {
        unit.iter_mut().for_each(|u| *u = DVec2::ZERO);
        if k % 2 == 0 {
            unit[k / 2].x = 1.0
        } else {
            unit[k / 2].y = 1.0
        }
        friction_force(&packed.topo, &packed.blocks, &unit, &mut column);
        for (i, m) in column.iter().enumerate() {
            assert_close(
                &format!("M[{},{k}]", 2 * i),
                -m.x,
                matrix[2 * i][k].as_f64().unwrap(),
            );
            assert_close(
                &format!("M[{},{k}]", 2 * i + 1),
                -m.y,
                matrix[2 * i + 1][k].as_f64().unwrap(),
            );
        }
    }

    // Velocities through the sparse solver.
    let mut solver = FrictionSolver::new(&packed.topo).unwrap();
    solver.assemble(&packed.blocks);
    solver.factorize().unwrap();
    let mut rhs: Vec<f64> = forces.node.iter().flat_map(|f| [f.x, f.y]).collect();
    solver.solve_in_place(&mut rhs);
    let v_got: Vec<DVec2> = rhs.chunks(2).map(|c| DVec2::new(c[0], c[1])).collect();
    assert_vectors("velocity", &v_got, &pairs(&e["velocity"]));
}

#[test]
fn one_cell_all_terms() {
    check_file("one_cell_all_terms.json");
}

#[test]
fn two_cells_sum_of_sides() {
    check_file("two_cells_sum_of_sides.json");
}

#[test]
fn two_cells_inner_total() {
    check_file("two_cells_inner_total.json");
}

/// The structured LDL^T operator gives the same velocities as faer's sparse
/// Cholesky, coupled (anisotropic friction, mu > 0) and decoupled (isotropic, mu = 0).
#[test]
fn ldl_operator_matches_faer() {
    use cellflow::solver::operator::{FrictionOperator, Unknowns};
    for name in ["one_cell_all_terms.json", "two_cells_sum_of_sides.json"] {
        for isotropic in [false, true] {
            let (_, mut packed, walls) = load(name);
            if isotropic {
                for p in &mut packed.params {
                    p.eta_perp = p.eta_par;
                    p.mu = 0.0;
                }
                packed.topology_changed();
            }
            packed.walls = Some(walls);
            let forces = evaluate(&mut packed);
            packed.update_friction_blocks();
            let layout = Unknowns::for_friction(&packed.friction);
            assert_eq!(layout == Unknowns::Decoupled, isotropic);
            let mut op = FrictionOperator::new(&packed.topo, layout);
            op.assemble(&packed.segs, &packed.friction);
            op.factorize().unwrap();
            let mut v = vec![DVec2::ZERO; packed.pos.len()];
            op.solve(&forces.node, &mut v);
            let mut solver = FrictionSolver::new(&packed.topo).unwrap();
            solver.assemble(&packed.blocks);
            solver.factorize().unwrap();
            let mut rhs: Vec<f64> = forces.node.iter().flat_map(|f| [f.x, f.y]).collect();
            solver.solve_in_place(&mut rhs);
            for (i, vi) in v.iter().enumerate() {
                assert_close("vx", vi.x, rhs[2 * i]);
                assert_close("vy", vi.y, rhs[2 * i + 1]);
            }
        }
    }
}
