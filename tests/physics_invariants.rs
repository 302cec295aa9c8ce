//! Physics invariants of the kernels (docs/model.md sections 1-3), measured rather than
//! compared with stored numbers:
//!
//! 1. every force term is minus the gradient of its energy (gamma frozen);
//! 2. the friction operator is per unit length: splitting a rigidly moving segment
//!    leaves the total friction force and torque unchanged;
//! 3. without walls the forces are internal: total force and torque vanish, and so
//!    does the total friction force of the solved motion;
//! 4. with constant tension explicit Euler descends the energy, and dU/dt = -v^T M v;
//! 5. the sparse Cholesky solve of M v = F agrees with a dense Gaussian elimination,
//!    also after the solver is reused on moved nodes.
//!
//! Run with `--nocapture` to see the measured errors.

use cellflow::physics::friction::friction_force;
use cellflow::physics::packed::Packed;
use cellflow::physics::params::{CellParams, InnerTension, TensionRule, Walls};
use cellflow::physics::terms::{ForceTerms, Forces};
use cellflow::solver::explicit::{advance, velocities};
use cellflow::solver::sparse::FrictionSolver;
use glam::DVec2;
use std::f64::consts::PI;

// ---------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------

/// A small deterministic xorshift generator (no rand dependency).
struct Rng(u64);

impl Rng {
    fn new(seed: u64) -> Self {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }

    /// Uniform in [lo, hi).
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        let u = (self.0 >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }

    /// A random unit vector in R^(2n), as n node displacements.
    fn direction(&mut self, n: usize) -> Vec<DVec2> {
        let d: Vec<DVec2> = (0..n)
            .map(|_| DVec2::new(self.uniform(-1.0, 1.0), self.uniform(-1.0, 1.0)))
            .collect();
        let norm = dot(&d, &d).sqrt();
        d.into_iter().map(|x| x / norm).collect()
    }
}

/// Node positions and CCW rings of node indices.
#[derive(Clone, Debug)]
struct Config {
    pos: Vec<DVec2>,
    rings: Vec<Vec<u32>>,
}

impl Config {
    fn shifted(mut self, by: DVec2) -> Self {
        self.pos.iter_mut().for_each(|p| *p += by);
        self
    }
}

/// An irregular star-shaped (hence simple) CCW polygon of `n` nodes around the origin.
fn irregular_cell(n: usize, seed: u64) -> Config {
    let mut rng = Rng::new(seed);
    let pos = (0..n)
        .map(|k| {
            let theta = 2.0 * PI * (k as f64 + rng.uniform(-0.3, 0.3)) / n as f64;
            let r = 1.0 + rng.uniform(-0.25, 0.25);
            DVec2::new(0.2 + 1.3 * r * theta.cos(), -0.1 + 0.8 * r * theta.sin())
        })
        .collect();
    Config {
        pos,
        rings: vec![(0..n as u32).collect()],
    }
}

/// A unit disc cut into `cells` sectors by radial cuts. Node 0 is the centre (shared by
/// every cell, a junction for three or more); each cut has `cut_nodes` interior nodes
/// and a junction node on the rim (shared by two cells); each arc has `arc_nodes`
/// nodes between its junctions. Every node is jittered by up to `jitter`.
fn disc_sectors(
    cells: usize,
    arc_nodes: usize,
    cut_nodes: usize,
    jitter: f64,
    seed: u64,
) -> Config {
    let mut rng = Rng::new(seed);
    let mut pos = vec![DVec2::ZERO];
    let theta0 = 0.5 * PI;
    let wedge = 2.0 * PI / cells as f64;
    // cuts[c]: node indices along cut c from the centre outwards, ending at the rim.
    let mut cuts = Vec::new();
    for c in 0..cells {
        let theta = theta0 + wedge * c as f64;
        let dir = DVec2::from_angle(theta);
        let mut cut = Vec::new();
        for m in 1..=cut_nodes + 1 {
            cut.push(pos.len() as u32);
            pos.push(dir * (m as f64 / (cut_nodes + 1) as f64));
        }
        cuts.push(cut);
    }
    let mut arcs = Vec::new();
    for c in 0..cells {
        let mut arc = Vec::new();
        for k in 1..=arc_nodes {
            let theta = theta0 + wedge * (c as f64 + k as f64 / (arc_nodes + 1) as f64);
            arc.push(pos.len() as u32);
            pos.push(DVec2::from_angle(theta));
        }
        arcs.push(arc);
    }
    for p in pos.iter_mut() {
        *p += DVec2::new(rng.uniform(-jitter, jitter), rng.uniform(-jitter, jitter));
    }
    let rings = (0..cells)
        .map(|c| {
            let next = (c + 1) % cells;
            let mut ring = vec![0u32];
            ring.extend(&cuts[c]);
            ring.extend(&arcs[c]);
            ring.extend(cuts[next].iter().rev());
            ring
        })
        .collect();
    Config { pos, rings }
}

/// Splits the segment a-b at its midpoint: appends a node and inserts it into every
/// ring that contains the segment (one ring for an outer, two for a shared segment).
fn split_segment(cfg: &Config, a: u32, b: u32) -> Config {
    let mut out = cfg.clone();
    let m = out.pos.len() as u32;
    out.pos
        .push(0.5 * (cfg.pos[a as usize] + cfg.pos[b as usize]));
    let mut found = 0;
    for ring in out.rings.iter_mut() {
        let n = ring.len();
        if let Some(k) = (0..n).find(|&k| {
            let (x, y) = (ring[k], ring[(k + 1) % n]);
            (x, y) == (a, b) || (x, y) == (b, a)
        }) {
            ring.insert(k + 1, m);
            found += 1;
        }
    }
    assert!(found > 0, "segment {a}-{b} is in no ring");
    out
}

/// Per-cell parameters that differ from cell to cell.
fn varied_params(cells: usize, anisotropic: bool) -> Vec<CellParams> {
    (0..cells)
        .map(|c| {
            let c = c as f64;
            CellParams {
                eta_par: if anisotropic { 1.4 + 0.3 * c } else { 1.0 },
                eta_perp: if anisotropic { 0.6 + 0.1 * c } else { 1.0 },
                mu: 0.15 + 0.05 * c,
                k: 3.0 + 1.5 * c,
                a0: 0.9 + 0.2 * c,
                kp: 0.7 + 0.4 * c,
                l0: 3.2 + 0.3 * c,
                kappa: 0.2 + 0.15 * c,
            }
        })
        .collect()
}

/// Polar rules with different gamma0, a and polarity per cell.
fn polar_rules(cells: usize) -> (Vec<TensionRule>, Vec<f64>) {
    let rules = (0..cells)
        .map(|c| TensionRule::Polar {
            gamma0: 1.0 + 0.2 * c as f64,
            a: 0.3 + 0.1 * c as f64,
        })
        .collect();
    let polarity = (0..cells).map(|c| 0.4 + 2.1 * c as f64).collect();
    (rules, polarity)
}

fn packed_polar(cfg: &Config, anisotropic: bool) -> Packed {
    let cells = cfg.rings.len();
    let (rules, polarity) = polar_rules(cells);
    Packed::new(
        cfg.pos.clone(),
        &cfg.rings,
        varied_params(cells, anisotropic),
        rules,
        polarity,
        InnerTension::SumOfRules,
    )
    .unwrap()
}

fn dot(a: &[DVec2], b: &[DVec2]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x.dot(*y)).sum()
}

fn axpy(r: &[DVec2], h: f64, d: &[DVec2]) -> Vec<DVec2> {
    r.iter().zip(d).map(|(p, q)| *p + h * *q).collect()
}

/// Total force, total torque about the origin, and the scales they are judged by
/// (sum of |F_i| and sum of |r_i||F_i|).
fn force_torque(pos: &[DVec2], f: &[DVec2]) -> (DVec2, f64, f64, f64) {
    let total = f.iter().copied().sum();
    let torque = pos.iter().zip(f).map(|(r, f)| r.perp_dot(*f)).sum();
    let scale_f = f.iter().map(|f| f.length()).sum();
    let scale_t = pos
        .iter()
        .zip(f)
        .map(|(r, f)| r.length() * f.length())
        .sum();
    (total, torque, scale_f, scale_t)
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Term {
    Area,
    Perimeter,
    Tension,
    Bending,
    Walls,
    All,
}

const TERMS: [Term; 6] = [
    Term::Area,
    Term::Perimeter,
    Term::Tension,
    Term::Bending,
    Term::Walls,
    Term::All,
];

impl Term {
    /// The registered name of the term (None for all of them).
    fn name(self) -> Option<&'static str> {
        match self {
            Term::Area => Some("area"),
            Term::Perimeter => Some("perimeter"),
            Term::Tension => Some("tension"),
            Term::Bending => Some("bending"),
            Term::Walls => Some("walls"),
            Term::All => None,
        }
    }
}

/// Energy and forces of one term (or all) at the packed positions, with the tension
/// vector `gamma` held fixed (Eq. 3's frozen gamma-hat).
fn eval_term(
    p: &mut Packed,
    term: Term,
    gamma: &[f64],
    walls: Option<&Walls>,
) -> (f64, Vec<DVec2>) {
    p.update_geometry();
    p.gamma.clear();
    p.gamma.extend_from_slice(gamma);
    p.walls = walls.copied();
    let mut forces = vec![DVec2::ZERO; p.pos.len()];
    let energy = ForceTerms::builtin()
        .iter()
        .filter(|t| term.name().is_none_or(|name| t.name() == name))
        .map(|t| t.add_forces(p, &mut forces))
        .sum();
    (energy, forces)
}

/// Geometry, tensions, forces and energies of every built-in term at the
/// packed positions.
fn evaluate(p: &mut Packed) -> Forces {
    let mut forces = Forces::default();
    ForceTerms::builtin().evaluate(p, &mut forces);
    forces
}

/// Wall positions y = +-d with some nodes beyond a wall and every node at least
/// `margin` from the kink of the wall potential.
fn walls_clear_of_nodes(pos: &[DVec2], start: f64, margin: f64) -> Walls {
    let mut d = start;
    loop {
        let clear = pos.iter().all(|p| (p.y.abs() - d).abs() > margin);
        let beyond = pos.iter().filter(|p| p.y.abs() > d).count();
        if clear && beyond >= 2 {
            return Walls { d, w: 1.3 };
        }
        d += 0.005;
        assert!(d < 2.0, "no wall position clear of the nodes");
    }
}

/// Taylor test of F = -dU/dr along random directions for every term and their sum.
/// Returns nothing; asserts and prints the remainder ratio and central-difference error.
fn check_gradients(label: &str, p: &mut Packed, seed: u64) {
    let mut rng = Rng::new(seed);
    let base = p.pos.clone();
    let h_taylor = 1e-4;
    let h_central = 1e-5;
    let walls = walls_clear_of_nodes(&base, 0.45, 10.0 * h_taylor);
    p.walls = Some(walls);
    evaluate(p);
    let gamma = p.gamma.clone();
    assert!(
        gamma.windows(2).any(|w| (w[0] - w[1]).abs() > 1e-3),
        "the polar rule should give varied tensions"
    );
    for term in TERMS {
        for _ in 0..3 {
            let d = rng.direction(base.len());
            p.pos.clone_from(&base);
            let (u0, f0) = eval_term(p, term, &gamma, Some(&walls));
            let slope = -dot(&f0, &d);
            let fnorm = dot(&f0, &f0).sqrt();
            assert!(
                fnorm > 1e-3,
                "{label} {term:?}: the term should exert a force"
            );
            let mut energy_at = |h: f64| {
                p.pos = axpy(&base, h, &d);
                eval_term(p, term, &gamma, Some(&walls)).0
            };
            let rem = |u: f64, h: f64| u - u0 - h * slope;
            let r1 = rem(energy_at(h_taylor), h_taylor);
            let r2 = rem(energy_at(0.5 * h_taylor), 0.5 * h_taylor);
            let central = (energy_at(h_central) - energy_at(-h_central)) / (2.0 * h_central);
            let central_err = (central - slope).abs() / fnorm;
            if term == Term::Walls {
                // Linear away from the kink: the remainder is pure rounding.
                println!(
                    "{label:>8} {term:>9?}: remainder {r1:.2e} (linear term), central rel err {central_err:.2e}"
                );
                assert!(
                    r1.abs() < 1e-12 * (1.0 + u0.abs()),
                    "{label} walls: remainder {r1}"
                );
            } else {
                let ratio = r1 / r2;
                println!(
                    "{label:>8} {term:>9?}: remainder {r1:.3e}, ratio r(h)/r(h/2) {ratio:.5}, central rel err {central_err:.2e}"
                );
                assert!(
                    (ratio - 4.0).abs() < 0.05,
                    "{label} {term:?}: Taylor ratio {ratio}"
                );
            }
            assert!(
                central_err < 1e-7,
                "{label} {term:?}: central difference error {central_err}"
            );
        }
    }
    p.pos = base;
}

/// The dense friction matrix, column k = -friction_force(e_k) (dof order x0, y0, x1, ...).
fn dense_friction_matrix(p: &Packed) -> Vec<Vec<f64>> {
    let n = p.pos.len();
    let mut m = vec![vec![0.0; 2 * n]; 2 * n];
    let mut unit = vec![DVec2::ZERO; n];
    let mut col = vec![DVec2::ZERO; n];
    for k in 0..2 * n {
        unit.iter_mut().for_each(|u| *u = DVec2::ZERO);
        unit[k / 2] = if k % 2 == 0 { DVec2::X } else { DVec2::Y };
        friction_force(&p.topo, &p.blocks, &unit, &mut col);
        for (i, c) in col.iter().enumerate() {
            m[2 * i][k] = -c.x;
            m[2 * i + 1][k] = -c.y;
        }
    }
    m
}

/// Gaussian elimination with partial pivoting.
fn gauss_solve(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Vec<f64> {
    let n = b.len();
    for col in 0..n {
        let piv = (col..n)
            .max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))
            .unwrap();
        a.swap(col, piv);
        b.swap(col, piv);
        for row in col + 1..n {
            let factor = a[row][col] / a[col][col];
            if factor != 0.0 {
                let pivot_row = a[col].clone();
                for (x, p) in a[row][col..n].iter_mut().zip(&pivot_row[col..n]) {
                    *x -= factor * p;
                }
                b[row] -= factor * b[col];
            }
        }
    }
    let mut x = vec![0.0; n];
    for row in (0..n).rev() {
        let s: f64 = (row + 1..n).map(|k| a[row][k] * x[k]).sum();
        x[row] = (b[row] - s) / a[row][row];
    }
    x
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn max_abs(a: &[f64]) -> f64 {
    a.iter().map(|x| x.abs()).fold(0.0, f64::max)
}

/// Velocities M^-1 F through the crate's explicit-Euler path.
fn solve_velocities(p: &mut Packed, forces: &Forces, solver: &mut FrictionSolver) -> Vec<DVec2> {
    p.update_friction_blocks();
    let (mut rhs, mut v) = (Vec::new(), Vec::new());
    velocities(p, &forces.node, solver, &mut rhs, &mut v).unwrap();
    v
}

// ---------------------------------------------------------------------------
// 1. Forces are minus the energy gradient
// ---------------------------------------------------------------------------

/// Every force term (area, perimeter, tension with gamma frozen, bending, walls away
/// from the kink) and their sum is -dU/dr on an irregular single cell: the Taylor
/// remainder U(r + h d) - U(r) + h F.d falls like h^2 and the central difference
/// matches -F.d.
#[test]
fn forces_are_minus_energy_gradient_single_cell() {
    let mut p = packed_polar(&irregular_cell(13, 7), true);
    check_gradients("1 cell", &mut p, 11);
}

/// The same on a disc cut into three sectors (shared cuts, two-cell rim junctions and
/// a three-cell centre junction) with per-cell K, A0, Kp, L0, kappa and the polar rule
/// summed over both sides of every shared segment.
#[test]
fn forces_are_minus_energy_gradient_three_cell_cluster() {
    let cfg = disc_sectors(3, 5, 2, 0.05, 3);
    let mut p = packed_polar(&cfg, true);
    let shared = (0..p.topo.segments.len())
        .filter(|&s| p.topo.is_shared(s))
        .count();
    assert_eq!(shared, 9, "three cuts of three segments each");
    assert!(
        p.topo.triplet_cells.iter().any(|t| t[1] != u32::MAX),
        "shared bending triplets"
    );
    check_gradients("3 cells", &mut p, 12);
}

// ---------------------------------------------------------------------------
// 2. Friction per unit length
// ---------------------------------------------------------------------------

fn rigid_velocity(pos: &[DVec2], v0: DVec2, omega: f64, pivot: DVec2) -> Vec<DVec2> {
    pos.iter()
        .map(|r| v0 + omega * (*r - pivot).perp())
        .collect()
}

/// Total friction force and torque (about the origin) of the given node velocities.
fn friction_totals(p: &mut Packed, v: &[DVec2]) -> (DVec2, f64) {
    p.update_geometry();
    p.update_friction_blocks();
    let mut f = vec![DVec2::ZERO; v.len()];
    friction_force(&p.topo, &p.blocks, v, &mut f);
    let (total, torque, _, _) = force_torque(&p.pos, &f);
    (total, torque)
}

/// Splitting a rigidly moving segment at its midpoint (the new node moving with the
/// rigid velocity there) leaves the total friction force and torque unchanged, with
/// anisotropic friction and mu > 0: the friction of Eq. 1 is per unit length. Checked
/// for every segment of a single cell and for outer and shared segments of a cluster.
#[test]
fn splitting_a_rigid_segment_keeps_total_friction() {
    let (v0, omega, pivot) = (DVec2::new(0.7, -0.3), 1.9, DVec2::new(0.4, 1.1));
    let mut worst: f64 = 0.0;
    let cases = [
        (irregular_cell(11, 5), None),
        (disc_sectors(3, 4, 2, 0.05, 9), Some(true)),
        (disc_sectors(3, 4, 2, 0.05, 9), Some(false)),
    ];
    for (cfg, shared_only) in cases {
        let mut p = packed_polar(&cfg, true);
        assert!(
            p.params
                .iter()
                .all(|c| c.eta_par != c.eta_perp && c.mu > 0.0)
        );
        let (f_ref, t_ref) = friction_totals(&mut p, &rigid_velocity(&cfg.pos, v0, omega, pivot));
        let segments = p.topo.segments.clone();
        for (s, &[a, b]) in segments.iter().enumerate() {
            if let Some(want_shared) = shared_only
                && p.topo.is_shared(s) != want_shared
            {
                continue;
            }
            let split = split_segment(&cfg, a, b);
            let mut q = packed_polar(&split, true);
            assert_eq!(q.topo.segments.len(), segments.len() + 1);
            let (f, t) = friction_totals(&mut q, &rigid_velocity(&split.pos, v0, omega, pivot));
            let ef = (f - f_ref).length() / f_ref.length();
            let et = (t - t_ref).abs() / t_ref.abs();
            worst = worst.max(ef).max(et);
            assert!(
                ef < 1e-12 && et < 1e-12,
                "split {a}-{b}: force err {ef:.2e}, torque err {et:.2e}"
            );
        }
    }
    println!(
        "split rigid segment: worst relative change of total friction force/torque {worst:.2e}"
    );

    // A non-rigid (stretching) motion with mu > 0 is NOT invariant: the check above
    // is not vacuous.
    let cfg = irregular_cell(11, 5);
    let stretch = |pos: &[DVec2]| -> Vec<DVec2> {
        pos.iter()
            .map(|r| DVec2::new(r.x * r.x, 0.3 * r.y))
            .collect()
    };
    let mut p = packed_polar(&cfg, true);
    let (f_ref, _) = friction_totals(&mut p, &stretch(&cfg.pos));
    let split = split_segment(&cfg, 0, 1);
    let mut q = packed_polar(&split, true);
    let (f, _) = friction_totals(&mut q, &stretch(&split.pos));
    let change = (f - f_ref).length() / f_ref.length();
    println!("split under a quadratic (non-rigid) velocity field: relative change {change:.2e}");
    assert!(change > 1e-6);
}

/// Under a uniform translation v the total friction force is -sum_segments l E v
/// (each shared segment once); for isotropic eta that is -eta * (total length) * v,
/// the perimeter for one cell.
#[test]
fn uniform_translation_friction_is_length_integral() {
    let v = DVec2::new(0.8, -1.3);
    // Isotropic single cell: -eta * perimeter * v.
    let cfg = irregular_cell(12, 21);
    let mut p = packed_polar(&cfg, false);
    let eta = 1.7;
    for c in p.params.iter_mut() {
        (c.eta_par, c.eta_perp) = (eta, eta);
    }
    p.topology_changed();
    let (f, _) = friction_totals(&mut p, &vec![v; cfg.pos.len()]);
    let want = -eta * p.cells.perimeter[0] * v;
    let e1 = (f - want).length() / want.length();
    assert!(e1 < 1e-13, "isotropic single cell: {e1:.2e}");

    // Isotropic cluster: the shared boundaries count once.
    let cfg = disc_sectors(3, 5, 2, 0.05, 4);
    let mut p = packed_polar(&cfg, false);
    let (f, _) = friction_totals(&mut p, &vec![v; cfg.pos.len()]);
    let perimeters: f64 = p.cells.perimeter.iter().sum();
    let inner: f64 = (0..p.topo.segments.len())
        .filter(|&s| p.topo.is_shared(s))
        .map(|s| p.segs.length[s])
        .sum();
    let want = -(perimeters - inner) * v;
    let e2 = (f - want).length() / want.length();
    assert!(e2 < 1e-13, "isotropic cluster: {e2:.2e}");

    // Anisotropic cluster: -sum l (eta_par t t + eta_perp n n) v, with the mean of the two
    // cells' coefficients on a shared segment, computed here from the geometry.
    let mut p = packed_polar(&cfg, true);
    let (f, _) = friction_totals(&mut p, &vec![v; cfg.pos.len()]);
    let mut want = DVec2::ZERO;
    for (s, &[a, b]) in p.topo.segments.iter().enumerate() {
        let d = cfg.pos[b as usize] - cfg.pos[a as usize];
        let (l, t) = (d.length(), d.normalize());
        let cells: Vec<&CellParams> = p.topo.segment_cells[s]
            .iter()
            .filter(|&&c| c != u32::MAX)
            .map(|&c| &p.params[c as usize])
            .collect();
        let mean = |g: fn(&CellParams) -> f64| {
            cells.iter().map(|c| g(c)).sum::<f64>() / cells.len() as f64
        };
        let (ep, en) = (mean(|c| c.eta_par), mean(|c| c.eta_perp));
        want -= l * (ep * t * t.dot(v) + en * t.perp() * t.perp().dot(v));
    }
    let e3 = (f - want).length() / want.length();
    assert!(e3 < 1e-13, "anisotropic cluster: {e3:.2e}");
    println!(
        "uniform translation: rel err isotropic cell {e1:.2e}, isotropic cluster {e2:.2e}, anisotropic cluster {e3:.2e}"
    );
}

// ---------------------------------------------------------------------------
// 3. Force-free and torque-free
// ---------------------------------------------------------------------------

/// Without walls every force term is internal (tension pairwise along segments with
/// gamma frozen; area, perimeter and bending translation and rotation invariant):
/// sum F = 0 and sum r x F = 0 term by term and in total, away from the origin. The
/// solved motion M v = F is then force-free: the friction forces on the substrate sum
/// to zero and exert no torque.
#[test]
fn forces_and_torques_vanish_without_walls() {
    let cases = [
        (
            "3 cells",
            disc_sectors(3, 5, 2, 0.05, 3).shifted(DVec2::new(2.5, -1.5)),
        ),
        (
            "2 cells",
            disc_sectors(2, 6, 3, 0.05, 8).shifted(DVec2::new(-3.0, 4.0)),
        ),
    ];
    for (label, cfg) in cases {
        let mut p = packed_polar(&cfg, true);
        evaluate(&mut p);
        let gamma = p.gamma.clone();
        for term in TERMS.into_iter().filter(|&t| t != Term::Walls) {
            let (_, f) = eval_term(&mut p, term, &gamma, None);
            let (total, torque, sf, st) = force_torque(&p.pos, &f);
            let (ef, et) = (total.length() / sf, torque.abs() / st);
            println!("{label} {term:>9?}: |sum F|/sum|F| {ef:.2e}, |sum r x F|/sum|r||F| {et:.2e}");
            assert!(sf > 1e-3, "{label} {term:?} should exert forces");
            assert!(
                ef < 1e-12 && et < 1e-12,
                "{label} {term:?}: {ef:.2e} {et:.2e}"
            );
        }
        // Solved velocities: friction forces -M v = -F sum to zero, no torque.
        let (_, forces) = eval_term(&mut p, Term::All, &gamma, None);
        let mut solver = FrictionSolver::new(&p.topo).unwrap();
        let evaluated = Forces {
            node: forces.clone(),
            energy: Vec::new(),
        };
        let v = solve_velocities(&mut p, &evaluated, &mut solver);
        let mut fr = vec![DVec2::ZERO; v.len()];
        friction_force(&p.topo, &p.blocks, &v, &mut fr);
        let balance = fr
            .iter()
            .zip(&forces)
            .map(|(a, b)| (*a + *b).length())
            .fold(0.0, f64::max);
        let fmax = forces.iter().map(|f| f.length()).fold(0.0, f64::max);
        let (total, torque, sf, st) = force_torque(&p.pos, &fr);
        let (ef, et) = (total.length() / sf, torque.abs() / st);
        let vc: DVec2 = v.iter().copied().sum::<DVec2>() / v.len() as f64;
        println!(
            "{label} friction of solved motion: |sum|/sum|.| {ef:.2e}, torque {et:.2e}, max|M v - F|/max|F| {:.2e} (mean node velocity {vc:.3})",
            balance / fmax
        );
        assert!(balance < 1e-10 * fmax, "{label}: M v != F");
        assert!(
            ef < 1e-12 && et < 1e-12,
            "{label}: friction total {ef:.2e}, torque {et:.2e}"
        );
        assert!(
            vc.length() > 1e-3,
            "{label}: the polar cluster should actually migrate"
        );
    }
}

// ---------------------------------------------------------------------------
// 4. Energy descent and dissipation
// ---------------------------------------------------------------------------

/// With constant tension (no polarity) U is a Lyapunov function: it falls at every
/// explicit Euler step, and at a step dU/dt = -F.v = -v^T M v <= 0 (checked also
/// against a central difference of U along v).
fn check_descent(label: &str, mut p: Packed, dt: f64, steps: usize) {
    let mut solver = FrictionSolver::new(&p.topo).unwrap();
    let mut forces = evaluate(&mut p);
    let u_start = forces.total_energy();
    let mut u_prev = u_start;
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for step in 0..steps {
        let v = solve_velocities(&mut p, &forces, &mut solver);
        let power = dot(&forces.node, &v); // = -dU/dt
        let mut fr = vec![DVec2::ZERO; v.len()];
        friction_force(&p.topo, &p.blocks, &v, &mut fr);
        let dissipation = -dot(&v, &fr); // v^T M v
        assert!(dissipation > 0.0);
        let e = (power - dissipation).abs() / dissipation;
        assert!(
            e < 1e-10,
            "{label} step {step}: F.v {power} vs v^T M v {dissipation}"
        );
        if step == 0 {
            let base = p.pos.clone();
            let eps = 1e-6;
            let mut u_at = |h: f64| {
                p.pos = axpy(&base, h, &v);
                evaluate(&mut p).total_energy()
            };
            let dudt = (u_at(eps) - u_at(-eps)) / (2.0 * eps);
            p.pos = base;
            evaluate(&mut p);
            let ed = (dudt + dissipation).abs() / dissipation;
            println!(
                "{label}: dU/dt (central diff) {dudt:.8e}, -F.v {:.8e}, -v^T M v {:.8e}; rel err {ed:.2e}, {e:.2e}",
                -power, -dissipation
            );
            assert!(ed < 1e-7, "{label}: dU/dt {dudt} vs {}", -dissipation);
        }
        advance(&mut p.pos, &v, dt);
        forces = evaluate(&mut p);
        let u = forces.total_energy();
        // The first-order decrease is dt * v^T M v; the step must realise most of it.
        let realised = (u_prev - u) / (dt * dissipation);
        (lo, hi) = (lo.min(realised), hi.max(realised));
        assert!(
            u < u_prev,
            "{label} step {step}: U rose from {u_prev} to {u}"
        );
        u_prev = u;
    }
    println!(
        "{label}: U {u_start:.6} -> {u_prev:.6} over {steps} steps of dt {dt}, falling every step; \
         realised / first-order decrease in [{lo:.6}, {hi:.6}]"
    );
}

#[test]
fn energy_descends_single_cell_constant_tension() {
    let cfg = irregular_cell(14, 33);
    let mut params = varied_params(1, true);
    params[0].a0 = PI;
    params[0].l0 = 5.0;
    let p = Packed::new(
        cfg.pos,
        &cfg.rings,
        params,
        vec![TensionRule::Constant { gamma: 0.8 }],
        vec![0.0],
        InnerTension::SumOfRules,
    )
    .unwrap();
    assert!(p.params[0].k > 0.0 && p.params[0].kp > 0.0 && p.params[0].kappa > 0.0);
    check_descent("1 cell", p, 1e-4, 400);
}

#[test]
fn energy_descends_three_cells_inner_total() {
    let cfg = disc_sectors(3, 5, 2, 0.05, 3);
    let rules = (0..3)
        .map(|c| TensionRule::Constant {
            gamma: 0.9 + 0.2 * c as f64,
        })
        .collect();
    let p = Packed::new(
        cfg.pos,
        &cfg.rings,
        varied_params(3, true),
        rules,
        vec![0.0; 3],
        InnerTension::Total { gamma_b: 0.4 },
    )
    .unwrap();
    check_descent("3 cells", p, 1e-4, 400);
}

// ---------------------------------------------------------------------------
// 5. Sparse vs dense solve
// ---------------------------------------------------------------------------

/// The sparse Cholesky solve of M v = F agrees with Gaussian elimination on the dense
/// M (assembled from friction_force on unit vectors) on the three-cell cluster, and
/// still does after the same solver is re-assembled and re-factorised on moved nodes.
#[test]
fn sparse_solve_matches_dense() {
    let cfg = disc_sectors(3, 5, 2, 0.05, 3);
    let mut p = packed_polar(&cfg, true);
    let mut solver = FrictionSolver::new(&p.topo).unwrap();
    assert_eq!(solver.dofs(), 2 * p.pos.len());
    let mut rng = Rng::new(77);
    let mut previous: Option<Vec<f64>> = None;
    for round in 0..3 {
        let forces = evaluate(&mut p);
        let v = solve_velocities(&mut p, &forces, &mut solver);
        let sparse: Vec<f64> = v.iter().flat_map(|v| [v.x, v.y]).collect();
        let m = dense_friction_matrix(&p);
        let asym = (0..m.len())
            .flat_map(|i| (0..m.len()).map(move |j| (i, j)))
            .map(|(i, j)| (m[i][j] - m[j][i]).abs())
            .fold(0.0, f64::max);
        assert!(asym < 1e-14, "M is not symmetric: {asym}");
        let rhs: Vec<f64> = forces.node.iter().flat_map(|f| [f.x, f.y]).collect();
        let dense = gauss_solve(m, rhs);
        let err = max_abs_diff(&sparse, &dense) / max_abs(&dense);
        println!("round {round}: max|v_sparse - v_dense|/max|v| {err:.2e}");
        assert!(err < 1e-10, "round {round}: sparse vs dense {err:.2e}");
        if let Some(prev) = previous {
            // The reused solver really solved the new system.
            assert!(max_abs_diff(&prev, &sparse) > 1e-3 * max_abs(&sparse));
        }
        previous = Some(sparse);
        // Move the nodes (same topology) before the next round.
        for q in p.pos.iter_mut() {
            *q += DVec2::new(rng.uniform(-0.03, 0.03), rng.uniform(-0.03, 0.03));
        }
    }
}
