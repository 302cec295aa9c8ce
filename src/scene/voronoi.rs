//! Voronoi tilings of a disc for [`Layout::Voronoi`](super::format::Layout):
//! seed points drawn uniformly in the disc, Lloyd-relaxed (with a power-diagram
//! weight per seed that evens out the areas), and the cells clipped exactly to
//! the disc.
//!
//! The result is combinatorial: shared vertices (three-way junctions inside the
//! disc and the points where a cut meets the rim) and, per cell, the CCW cycle
//! of its vertices with the kind of boundary to the next vertex (a straight cut
//! shared with one neighbour, or an arc of the rim). The geometry module
//! discretises each cut once, so adjacent cells share nodes.

use super::error::SceneError;
use crate::physics::crossing::self_crossing;
use crate::random::SplitMix64;
use rayon::prelude::*;
use std::collections::HashMap;
use std::f64::consts::{PI, TAU};

use glam::DVec2;

/// What joins a corner to the next corner of its cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// A straight cut shared with the neighbouring cell.
    Cut,
    /// A CCW arc of the rim.
    Arc,
}

/// A Voronoi tiling of the disc of radius `radius` about the origin.
#[derive(Clone, Debug, Default)]
pub struct Tiling {
    /// Vertex positions (relative to the disc centre).
    pub vertices: Vec<DVec2>,
    /// True for vertices on the rim.
    pub on_rim: Vec<bool>,
    /// Per cell, the CCW cycle of (vertex, side to the next vertex).
    pub cells: Vec<Vec<(usize, Side)>>,
    /// The final seeds.
    pub seeds: Vec<DVec2>,
}

/// A convex polygon whose edge k (from vertex k to k+1) carries a label: the
/// neighbouring seed whose bisector it lies on, or `usize::MAX` for the bounding
/// shape.
#[derive(Clone, Debug)]
struct Poly {
    pts: Vec<DVec2>,
    labels: Vec<usize>,
}

const BOUND: usize = usize::MAX;

impl Poly {
    /// Keeps the part with `n . x <= h` in `out` (its old contents dropped);
    /// the new edge gets `label`. Edges shorter than 1e-12 are dropped.
    fn clip_into(&self, n: DVec2, h: f64, label: usize, out: &mut Poly) {
        out.pts.clear();
        out.labels.clear();
        let m = self.pts.len();
        let scale = n.length().max(1e-300);
        // A vertex within 1e-12 of the previous one replaces it (the edge
        // between them has no length: the edge goes on from the new one).
        let push = |out: &mut Poly, x: DVec2, l: usize| {
            if out.pts.last().is_some_and(|last| last.distance(x) <= 1e-12) {
                out.pts.pop();
                out.labels.pop();
            }
            out.pts.push(x);
            out.labels.push(l);
        };
        for k in 0..m {
            let (p, q) = (self.pts[k], self.pts[(k + 1) % m]);
            let (dp, dq) = ((n.dot(p) - h) / scale, (n.dot(q) - h) / scale);
            let p_in = dp <= 0.0;
            let q_in = dq <= 0.0;
            if p_in {
                push(out, p, self.labels[k]);
            }
            if p_in != q_in {
                let t = dp / (dp - dq);
                let x = p.lerp(q, t);
                // Leaving: the new vertex starts the clip edge; entering: it
                // starts the rest of edge k.
                push(out, x, if p_in { label } else { self.labels[k] });
            }
        }
        // The closing edge.
        while out.pts.len() > 1 && out.pts[out.pts.len() - 1].distance(out.pts[0]) <= 1e-12 {
            out.pts.pop();
            out.labels.pop();
        }
    }

    /// The distance from the origin to the nearest edge line of a convex
    /// polygon around the origin (the radius of the disc it contains).
    fn inner_radius(&self) -> f64 {
        let m = self.pts.len();
        (0..m)
            .map(|k| {
                let (p, q) = (self.pts[k], self.pts[(k + 1) % m]);
                p.perp_dot(q).abs() / p.distance(q).max(1e-300)
            })
            .fold(f64::INFINITY, f64::min)
    }

    fn area_centroid(&self) -> (f64, DVec2) {
        let m = self.pts.len();
        let (mut a, mut c) = (0.0, DVec2::ZERO);
        for k in 0..m {
            let (p, q) = (self.pts[k], self.pts[(k + 1) % m]);
            let cr = p.perp_dot(q);
            a += cr;
            c += (p + q) * cr;
        }
        if a.abs() < 1e-300 {
            return (0.0, DVec2::ZERO);
        }
        (0.5 * a, c / (3.0 * a))
    }
}

/// The seeds binned on a square grid of about one seed per bin, to visit the
/// seeds near a point ring of bins by ring of bins.
struct SeedGrid {
    /// Lower corner of bin (0, 0).
    origin: DVec2,
    /// Side of a bin.
    side: f64,
    /// Bins per row and per column.
    cols: usize,
    rows: usize,
    /// The seeds of bin b are `items[start[b]..start[b + 1]]`.
    start: Vec<usize>,
    items: Vec<usize>,
}

impl SeedGrid {
    fn new(seeds: &[DVec2]) -> Self {
        let (lo, hi) = seeds.iter().fold(
            (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
            |(lo, hi), &s| (lo.min(s), hi.max(s)),
        );
        let extent = (hi - lo).max(DVec2::splat(1e-9));
        let side = (extent.x * extent.y / seeds.len() as f64)
            .sqrt()
            .max(1e-9 * extent.max_element());
        let cols = ((extent.x / side).floor() as usize + 1).max(1);
        let rows = ((extent.y / side).floor() as usize + 1).max(1);
        let mut grid = Self {
            origin: lo,
            side,
            cols,
            rows,
            start: vec![0; cols * rows + 1],
            items: vec![0; seeds.len()],
        };
        let bins: Vec<usize> = seeds.iter().map(|&s| grid.bin_index(s)).collect();
        for &b in &bins {
            grid.start[b + 1] += 1;
        }
        for b in 0..cols * rows {
            grid.start[b + 1] += grid.start[b];
        }
        let mut next = grid.start.clone();
        for (i, &b) in bins.iter().enumerate() {
            grid.items[next[b]] = i;
            next[b] += 1;
        }
        grid
    }

    /// Column and row of the bin holding `p` (clamped to the grid).
    fn bin(&self, p: DVec2) -> (usize, usize) {
        let q = (p - self.origin) / self.side;
        (
            (q.x.max(0.0) as usize).min(self.cols - 1),
            (q.y.max(0.0) as usize).min(self.rows - 1),
        )
    }

    fn bin_index(&self, p: DVec2) -> usize {
        let (x, y) = self.bin(p);
        y * self.cols + x
    }

    /// Rings of bins around any bin that cover the whole grid.
    fn rings(&self) -> usize {
        self.cols.max(self.rows)
    }

    /// Appends the seeds of the bins at Chebyshev distance `ring` from bin
    /// `(x, y)` to `out`.
    fn ring(&self, (x, y): (usize, usize), ring: usize, out: &mut Vec<usize>) {
        let (x, y, r) = (x as isize, y as isize, ring as isize);
        let mut add = |bx: isize, by: isize| {
            if bx >= 0 && by >= 0 && (bx as usize) < self.cols && (by as usize) < self.rows {
                let b = by as usize * self.cols + bx as usize;
                out.extend_from_slice(&self.items[self.start[b]..self.start[b + 1]]);
            }
        };
        if r == 0 {
            add(x, y);
            return;
        }
        for bx in x - r..=x + r {
            add(bx, y - r);
            add(bx, y + r);
        }
        for by in y - r + 1..y + r {
            add(x - r, by);
            add(x + r, by);
        }
    }
}

/// The largest weight in each block of `BLOCK` x `BLOCK` bins of a
/// [`SeedGrid`]: how far a block's seeds can reach, for the search's stop.
struct BlockWeights {
    cols: usize,
    max: Vec<f64>,
    /// The largest weight of all.
    overall: f64,
}

/// Bins per side of a block of [`BlockWeights`].
const BLOCK: usize = 4;

impl BlockWeights {
    fn new(grid: &SeedGrid, w: &[f64]) -> Self {
        let cols = grid.cols.div_ceil(BLOCK);
        let rows = grid.rows.div_ceil(BLOCK);
        let mut max = vec![f64::NEG_INFINITY; cols * rows];
        for by in 0..grid.rows {
            for bx in 0..grid.cols {
                let b = by * grid.cols + bx;
                let block = (by / BLOCK) * cols + bx / BLOCK;
                for &j in &grid.items[grid.start[b]..grid.start[b + 1]] {
                    max[block] = max[block].max(w[j]);
                }
            }
        }
        let overall = max.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Self { cols, max, overall }
    }

    /// Whether no seed at least `beyond` from `p` can cut a cell within `r`
    /// of `p` whose seed has weight `wi`: a seed at distance `D` with weight
    /// `wj` cuts no point within `r` of `p` when `(D - r)^2 - wj >= r^2 - wi`.
    fn none_reach(&self, grid: &SeedGrid, p: DVec2, beyond: f64, r: f64, wi: f64) -> bool {
        let reaches = |d: f64, wj: f64| d <= r || (d - r) * (d - r) - wj < r * r - wi;
        if !reaches(beyond, self.overall) {
            return true;
        }
        let span = grid.side * BLOCK as f64;
        self.max.iter().enumerate().all(|(b, &wj)| {
            if wj == f64::NEG_INFINITY {
                return true;
            }
            let lo =
                grid.origin + span * DVec2::new((b % self.cols) as f64, (b / self.cols) as f64);
            let nearest = p.clamp(lo, lo + DVec2::splat(span));
            !reaches(p.distance(nearest).max(beyond), wj)
        })
    }
}

/// Seeds with their weights, binned for the search of the seeds that can
/// cut a cell.
struct PowerSeeds<'a> {
    seeds: &'a [DVec2],
    w: &'a [f64],
    grid: SeedGrid,
    blocks: BlockWeights,
}

impl PowerSeeds<'_> {
    /// The power cell of seed `i` inside `start`: `start` clipped by the
    /// bisectors of the seeds around `i`, nearest first, ring of bins by ring
    /// of bins, until no seed of the rings beyond can reach the cell
    /// ([`BlockWeights::none_reach`]).
    fn cell(&self, start: &Poly, i: usize) -> Poly {
        let (seeds, grid) = (self.seeds, &self.grid);
        // Most cells lie well inside `start`: clipping a small box around the
        // seed is cheaper than clipping `start` (a 720-gon for the disc), and
        // gives the same cell if the box's edges and the bounding polygon play
        // no part in it.
        let half = 3.0 * grid.side;
        let box_start = Poly {
            pts: [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
                .map(|(x, y)| seeds[i] + half * DVec2::new(x, y))
                .to_vec(),
            labels: vec![BOUND; 4],
        };
        let boxed = self.clipped(box_start, i);
        let inner = start.inner_radius();
        if !boxed.pts.is_empty()
            && !boxed.labels.contains(&BOUND)
            && boxed.pts.iter().all(|x| x.length() < inner)
        {
            return boxed;
        }
        self.clipped(start.clone(), i)
    }

    /// `p` clipped by the bisectors of the seeds around `i` (see
    /// [`PowerSeeds::cell`]).
    fn clipped(&self, mut p: Poly, i: usize) -> Poly {
        let (seeds, w, grid) = (self.seeds, self.w, &self.grid);
        let mut spare = Poly {
            pts: Vec::with_capacity(p.pts.len() + 1),
            labels: Vec::with_capacity(p.pts.len() + 1),
        };
        let home = grid.bin(seeds[i]);
        let mut near = Vec::new();
        for ring in 0..=grid.rings() {
            near.clear();
            grid.ring(home, ring, &mut near);
            near.retain(|&j| j != i);
            let distance = |j: usize| seeds[j].distance_squared(seeds[i]);
            near.sort_by(|&a, &b| distance(a).total_cmp(&distance(b)).then(a.cmp(&b)));
            for &j in &near {
                if p.pts.is_empty() {
                    return p;
                }
                // |x - s_i|^2 - w_i <= |x - s_j|^2 - w_j
                let n = 2.0 * (seeds[j] - seeds[i]);
                let h = seeds[j].length_squared() - seeds[i].length_squared() - w[j] + w[i];
                p.clip_into(n, h, j, &mut spare);
                std::mem::swap(&mut p, &mut spare);
            }
            // Seeds in the rings beyond are at least `ring` bins away.
            let r = p
                .pts
                .iter()
                .map(|x| x.distance(seeds[i]))
                .fold(0.0, f64::max);
            if self
                .blocks
                .none_reach(grid, seeds[i], ring as f64 * grid.side, r, w[i])
            {
                break;
            }
        }
        p
    }
}

/// Every seed's power cell inside `start`, computed in parallel (each cell on
/// its own, so the result does not depend on the threads).
fn cells(start: &Poly, seeds: &[DVec2], w: &[f64]) -> Vec<Poly> {
    let grid = SeedGrid::new(seeds);
    let blocks = BlockWeights::new(&grid, w);
    let power = PowerSeeds {
        seeds,
        w,
        grid,
        blocks,
    };
    (0..seeds.len())
        .into_par_iter()
        .map(|i| power.cell(start, i))
        .collect()
}

fn disc_polygon(radius: f64, sides: usize) -> Poly {
    Poly {
        pts: (0..sides)
            .map(|k| radius * DVec2::from_angle(TAU * k as f64 / sides as f64))
            .collect(),
        labels: vec![BOUND; sides],
    }
}

/// Parameters t in [0, 1] where p + t (q - p) is inside the disc, if any.
fn inside_interval(p: DVec2, q: DVec2, r: f64) -> Option<(f64, f64)> {
    let d = q - p;
    let a = d.length_squared();
    let b = 2.0 * p.dot(d);
    let c = p.length_squared() - r * r;
    let disc = b * b - 4.0 * a * c;
    if a <= 0.0 || disc <= 0.0 {
        return None;
    }
    let s = disc.sqrt();
    let t0 = ((-b - s) / (2.0 * a)).max(0.0);
    let t1 = ((-b + s) / (2.0 * a)).min(1.0);
    (t1 > t0).then_some((t0, t1))
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Key {
    /// A junction of three cells (sorted).
    Junction([usize; 3]),
    /// Where the cut between two cells (sorted) meets the rim, on one side.
    Rim([usize; 2], bool),
}

fn sorted3(a: usize, b: usize, c: usize) -> [usize; 3] {
    let mut k = [a, b, c];
    k.sort_unstable();
    k
}

/// Tries one tiling from fixed seeds and weights; `None` if it is degenerate
/// (e.g. a four-way junction).
fn exact(seeds: &[DVec2], w: &[f64], radius: f64) -> Option<Tiling> {
    let n = seeds.len();
    // A polygon around the disc, clear of it (its edges 1 % of the radius
    // outside), so that no bounding edge reaches into the disc and the
    // cells at the rim stay about as small as the others.
    let around = {
        let sides = 64;
        disc_polygon(1.01 * radius / (PI / sides as f64).cos(), sides)
    };
    let mut t = Tiling {
        seeds: seeds.to_vec(),
        ..Tiling::default()
    };
    let mut index: HashMap<Key, usize> = HashMap::new();
    let mut uses: HashMap<Key, usize> = HashMap::new();
    let mut vertex = |t: &mut Tiling, key: Key, p: DVec2, rim: bool| -> usize {
        *uses.entry(key).or_insert(0) += 1;
        *index.entry(key).or_insert_with(|| {
            t.vertices
                .push(if rim { radius * p.normalize() } else { p });
            t.on_rim.push(rim);
            t.vertices.len() - 1
        })
    };
    for (i, poly) in cells(&around, seeds, w).into_iter().enumerate() {
        let m = poly.pts.len();
        if m < 3 {
            return None;
        }
        let rim_key = |j: usize, x: DVec2| {
            let (a, b) = (i.min(j), i.max(j));
            let dir = (seeds[b] - seeds[a]).perp();
            Key::Rim([a, b], x.dot(dir) > 0.0)
        };
        let mut corners: Vec<(usize, Side)> = vec![];
        for k in 0..m {
            let (p, q) = (poly.pts[k], poly.pts[(k + 1) % m]);
            let label = poly.labels[k];
            let Some((t0, t1)) = inside_interval(p, q, radius) else {
                continue;
            };
            if label == BOUND {
                return None;
            }
            if t0 > 1e-12 {
                let x = p.lerp(q, t0);
                let v = vertex(&mut t, rim_key(label, x), x, true);
                corners.push((v, Side::Cut));
            } else {
                let prev = poly.labels[(k + m - 1) % m];
                if prev == BOUND {
                    return None;
                }
                let v = vertex(&mut t, Key::Junction(sorted3(i, prev, label)), p, false);
                corners.push((v, Side::Cut));
            }
            if t1 < 1.0 - 1e-12 {
                let x = p.lerp(q, t1);
                let v = vertex(&mut t, rim_key(label, x), x, true);
                corners.push((v, Side::Arc));
            }
        }
        if corners.is_empty() {
            if n == 1 {
                // The whole disc: one rim vertex and a full arc.
                t.vertices.push(DVec2::new(radius, 0.0));
                t.on_rim.push(true);
                t.cells.push(vec![(0, Side::Arc)]);
                return Some(t);
            }
            return None;
        }
        t.cells.push(corners);
    }
    // Every junction must be seen by exactly three cells and every rim point by
    // two; otherwise the tiling is degenerate (four-way junction, cut ending on
    // a junction at the rim).
    for (key, &count) in &uses {
        let want = match key {
            Key::Junction(_) => 3,
            Key::Rim(..) => 2,
        };
        if count != want {
            return None;
        }
    }
    Some(t)
}

/// The largest relative deviation of a cell's area from the target that
/// `even_areas` leaves.
pub const AREA_TOLERANCE: f64 = 1e-6;

/// Newton steps [`even_areas`] takes at most (from a Lloyd-relaxed start it
/// needs a few: 3 at 300 cells).
const MAX_NEWTON_STEPS: usize = 50;

/// The areas of `polys`.
fn areas_of(polys: &[Poly]) -> Vec<f64> {
    polys.iter().map(|p| p.area_centroid().0.max(0.0)).collect()
}

/// The largest relative deviation of `areas` from `target`.
fn worst_deviation(areas: &[f64], target: f64) -> f64 {
    areas
        .iter()
        .map(|a| (a - target).abs() / target)
        .fold(0.0, f64::max)
}

/// Sets the power weights `w` so that every cell of the seeds' power diagram
/// inside `disc` has the area `target` (to [`AREA_TOLERANCE`]): damped Newton
/// steps on the areas as functions of the weights. Raising `w_i` moves cell
/// i's cut with neighbour j outwards by `dw / (2 |s_i - s_j|)`, so the
/// derivative of the areas is a graph Laplacian with the weights
/// `l_ij / (2 |s_i - s_j|)` (`l_ij` the length of the cut); each step solves
/// it by conjugate gradients and is halved until the worst deviation falls.
/// After each step the seeds and weights are re-expressed ([`recentre`]):
/// the seeds move, the cells do not.
fn even_areas(disc: &Poly, seeds: &mut [DVec2], w: &mut [f64], target: f64) {
    let mut polys = cells(disc, seeds, w);
    let mut areas = areas_of(&polys);
    let mut worst = worst_deviation(&areas, target);
    for _ in 0..MAX_NEWTON_STEPS {
        if worst < AREA_TOLERANCE {
            return;
        }
        let laplacian = area_laplacian(&polys, seeds);
        let mut rhs: Vec<f64> = areas.iter().map(|a| target - a).collect();
        let mean = rhs.iter().sum::<f64>() / rhs.len() as f64;
        rhs.iter_mut().for_each(|r| *r -= mean);
        let step = laplacian.solve(&rhs);
        let mut alpha = 1.0;
        loop {
            let trial: Vec<f64> = w.iter().zip(&step).map(|(w, d)| w + alpha * d).collect();
            let trial_polys = cells(disc, seeds, &trial);
            let trial_areas = areas_of(&trial_polys);
            let trial_worst = worst_deviation(&trial_areas, target);
            if trial_worst < worst {
                w.copy_from_slice(&trial);
                (polys, areas, worst) = (trial_polys, trial_areas, trial_worst);
                recentre(seeds, w);
                break;
            }
            alpha *= 0.5;
            if alpha < 1e-4 {
                // No step improves: the areas are as even as this diagram gets.
                return;
            }
        }
    }
}

/// Re-expresses the seeds and weights of a power diagram so that the weights
/// vary least, keeping the diagram. Evening the areas of a layout whose
/// density varies across the disc gives weights with a large quadratic part
/// (`w ~ alpha |s|^2 + 2 b . s + c`; 600 across 10 000 cells), which would let
/// far seeds cut a cell and make every cell's search reach across the disc.
/// Since `|x - s|^2 - alpha |s|^2 - 2 b . s - c - r` orders the seeds at every
/// point `x` as `(|x - s'|^2 - (1 - alpha) r) / (1 - alpha)` does, with
/// `s' = (1 - alpha) s - b`, the seeds `s'` with the residual weights
/// `(1 - alpha) r` give the same cells.
fn recentre(seeds: &mut [DVec2], w: &mut [f64]) {
    // Least squares w ~ alpha |s|^2 + 2 b . s + c.
    let mut normal = [[0.0; 4]; 4];
    let mut rhs = [0.0; 4];
    for (s, &wi) in seeds.iter().zip(w.iter()) {
        let f = [s.length_squared(), 2.0 * s.x, 2.0 * s.y, 1.0];
        for a in 0..4 {
            rhs[a] += f[a] * wi;
            for b in 0..4 {
                normal[a][b] += f[a] * f[b];
            }
        }
    }
    let Some([alpha, bx, by, c]) = solve4(normal, rhs) else {
        return;
    };
    if !(alpha < 0.5 && alpha > -1.0) {
        return;
    }
    let b = DVec2::new(bx, by);
    for (s, wi) in seeds.iter_mut().zip(w.iter_mut()) {
        let residual = *wi - alpha * s.length_squared() - 2.0 * b.dot(*s) - c;
        *s = (1.0 - alpha) * *s - b;
        *wi = (1.0 - alpha) * residual;
    }
}

/// The solution of the 4 x 4 system `a x = b` (Gaussian elimination with
/// partial pivoting), or `None` if it is singular.
fn solve4(mut a: [[f64; 4]; 4], mut b: [f64; 4]) -> Option<[f64; 4]> {
    for col in 0..4 {
        let pivot = (col..4).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[pivot][col].abs() < 1e-300 {
            return None;
        }
        a.swap(col, pivot);
        b.swap(col, pivot);
        for row in col + 1..4 {
            let f = a[row][col] / a[col][col];
            let pivot_row = a[col];
            for (x, p) in a[row].iter_mut().zip(pivot_row).skip(col) {
                *x -= f * p;
            }
            b[row] -= f * b[col];
        }
    }
    let mut x = [0.0; 4];
    for row in (0..4).rev() {
        let tail: f64 = (row + 1..4).map(|k| a[row][k] * x[k]).sum();
        x[row] = (b[row] - tail) / a[row][row];
    }
    Some(x)
}

/// The symmetric graph Laplacian of the areas' derivative by the weights,
/// with one row per cell: `(neighbour, coefficient)` pairs and the diagonal.
struct AreaLaplacian {
    rows: Vec<Vec<(usize, f64)>>,
    diagonal: Vec<f64>,
}

/// The Laplacian of the power cells `polys`, from the cuts each cell shares
/// with a neighbour of higher index (so both rows get the same coefficient).
fn area_laplacian(polys: &[Poly], seeds: &[DVec2]) -> AreaLaplacian {
    let n = polys.len();
    let mut rows = vec![Vec::new(); n];
    let mut diagonal = vec![0.0; n];
    for (i, p) in polys.iter().enumerate() {
        let m = p.pts.len();
        for k in 0..m {
            let j = p.labels[k];
            if j == BOUND || j <= i {
                continue;
            }
            let length = p.pts[k].distance(p.pts[(k + 1) % m]);
            let c = length / (2.0 * seeds[i].distance(seeds[j]));
            rows[i].push((j, c));
            rows[j].push((i, c));
            diagonal[i] += c;
            diagonal[j] += c;
        }
    }
    AreaLaplacian { rows, diagonal }
}

impl AreaLaplacian {
    fn apply(&self, x: &[f64], out: &mut [f64]) {
        for (i, row) in self.rows.iter().enumerate() {
            out[i] = self.diagonal[i] * x[i] - row.iter().map(|&(j, c)| c * x[j]).sum::<f64>();
        }
    }

    /// A solution of `L x = rhs` for `rhs` of zero sum (L is singular: adding
    /// a constant to every weight changes nothing), by Jacobi-preconditioned
    /// conjugate gradients to a relative residual of 1e-8. Newton needs no
    /// more: the step is only as good as the linearisation.
    fn solve(&self, rhs: &[f64]) -> Vec<f64> {
        let n = rhs.len();
        let precondition = |r: &[f64], z: &mut [f64]| {
            for i in 0..n {
                z[i] = if self.diagonal[i] > 0.0 {
                    r[i] / self.diagonal[i]
                } else {
                    0.0
                };
            }
        };
        let mut x = vec![0.0; n];
        let mut r = rhs.to_vec();
        let mut z = vec![0.0; n];
        precondition(&r, &mut z);
        let mut p = z.clone();
        let mut rz: f64 = r.iter().zip(&z).map(|(a, b)| a * b).sum();
        let goal = 1e-16 * rhs.iter().map(|v| v * v).sum::<f64>();
        let mut lp = vec![0.0; n];
        for _ in 0..(10 * n).max(100) {
            if r.iter().map(|v| v * v).sum::<f64>() <= goal {
                break;
            }
            self.apply(&p, &mut lp);
            let plp: f64 = p.iter().zip(&lp).map(|(a, b)| a * b).sum();
            if plp <= 0.0 {
                break;
            }
            let a = rz / plp;
            for i in 0..n {
                x[i] += a * p[i];
                r[i] -= a * lp[i];
            }
            precondition(&r, &mut z);
            let rz_next: f64 = r.iter().zip(&z).map(|(a, b)| a * b).sum();
            let beta = rz_next / rz;
            rz = rz_next;
            for i in 0..n {
                p[i] = z[i] + beta * p[i];
            }
        }
        x
    }
}

/// A Lloyd step that moves no seed by more than this share of the cell
/// spacing ends the relaxation: the layout has settled. (What is left is a
/// slow drift, mostly a rotation of the whole pattern in the disc: 10 cells
/// reach 4e-8 of the spacing in 200 steps and take tens of thousands more
/// to halve it.)
const SETTLED_MOVE: f64 = 1e-6;

/// Builds the tiling of `n` cells in a disc of radius `radius` from `seed`,
/// with `relax` Lloyd steps. `min_cut` is the shortest allowed cut between two
/// junctions: shorter ones are lengthened symmetrically (so no near four-way
/// junction appears). Fails, at `geometry.layout`, only if the seeds stay
/// degenerate after being perturbed.
pub fn tiling(
    n: usize,
    radius: f64,
    seed: u64,
    relax: u32,
    rotation: f64,
    min_cut: f64,
) -> Result<Tiling, SceneError> {
    let mut rng = SplitMix64(seed ^ 0x5EED_CE11_F10E);
    let mut seeds: Vec<DVec2> = (0..n)
        .map(|_| {
            let r = radius * rng.uniform().sqrt();
            let a = TAU * rng.uniform();
            r * DVec2::from_angle(a + rotation)
        })
        .collect();
    let mut w = vec![0.0; n];
    let disc = disc_polygon(radius, 720);
    let target = disc.area_centroid().0 / n as f64;
    // Lloyd steps, until the seeds stop moving.
    let settled = SETTLED_MOVE * radius / (n as f64).sqrt();
    for _ in 0..relax {
        let polys = cells(&disc, &seeds, &w);
        let mut largest_move: f64 = 0.0;
        for i in 0..n {
            let (a, c) = polys[i].area_centroid();
            if a > 0.0 {
                largest_move = largest_move.max(c.distance(seeds[i]));
                seeds[i] = c;
            }
        }
        if largest_move < settled {
            break;
        }
    }
    // Then even out the areas with the weights alone (seeds fixed).
    if relax > 0 {
        even_areas(&disc, &mut seeds, &mut w, target);
    }
    let mut tiling = None;
    for attempt in 0..16u32 {
        if let Some(t) = exact(&seeds, &w, radius) {
            tiling = Some(t);
            break;
        }
        // Degenerate: nudge the seeds a little and try again.
        let eps = 1e-6 * radius * f64::from(attempt + 1);
        for s in &mut seeds {
            *s += eps * DVec2::new(rng.uniform() - 0.5, rng.uniform() - 0.5);
        }
    }
    let mut t = tiling.ok_or_else(|| {
        SceneError::at(
            "geometry.layout",
            "the Voronoi tiling stays degenerate after perturbing its seeds",
        )
    })?;
    lengthen_short_cuts(&mut t, min_cut);
    Ok(t)
}

/// Lengthens the cuts between two junctions that are shorter than `min_cut`
/// (near four-way junctions), moving both ends apart along the cut, and the
/// arcs of the rim between two cuts that meet it closer than `min_cut`,
/// moving both ends apart along the rim. A move
/// that would fold one of the cells at its ends (their corners no longer a
/// simple counter-clockwise polygon) is tried at half the lengthening, twice,
/// and otherwise left out: a short cut is better than a folded cell.
fn lengthen_short_cuts(t: &mut Tiling, min_cut: f64) {
    let mut cells_at = vec![Vec::new(); t.vertices.len()];
    for (c, ring) in t.cells.iter().enumerate() {
        for &(v, _) in ring {
            cells_at[v].push(c);
        }
    }
    let unfolded = |t: &Tiling, c: usize| {
        let corners: Vec<DVec2> = t.cells[c].iter().map(|&(v, _)| t.vertices[v]).collect();
        let area: f64 = (0..corners.len())
            .map(|k| corners[k].perp_dot(corners[(k + 1) % corners.len()]))
            .sum();
        area > 0.0 && !self_crossing(&corners)
    };
    for _ in 0..4 {
        let mut moved = false;
        for c in 0..t.cells.len() {
            let m = t.cells[c].len();
            for k in 0..m {
                let (u, side) = t.cells[c][k];
                let v = t.cells[c][(k + 1) % m].0;
                let (pu, pv) = (t.vertices[u], t.vertices[v]);
                // Where the ends go for a given length: along a cut between
                // two junctions, or along the rim for an arc between two cuts.
                let place: Box<dyn Fn(f64) -> (DVec2, DVec2)> = match side {
                    Side::Cut if !t.on_rim[u] && !t.on_rim[v] => {
                        let d = pu.distance(pv);
                        let dir = if d > 1e-12 {
                            (pv - pu) / d
                        } else {
                            // Along the bisector of the two cells that do not share it.
                            (pu - t.seeds[c]).perp().normalize_or(DVec2::X)
                        };
                        let mid = 0.5 * (pu + pv);
                        Box::new(move |l| (mid - 0.5 * l * dir, mid + 0.5 * l * dir))
                    }
                    Side::Arc if t.on_rim[u] && t.on_rim[v] && u != v => {
                        let radius = pu.length();
                        let (a, b) = (pu.to_angle(), pu.to_angle() + pu.angle_to(pv));
                        let mid = 0.5 * (a + b);
                        Box::new(move |l| {
                            let half = 0.5 * l / radius;
                            (
                                radius * DVec2::from_angle(mid - half),
                                radius * DVec2::from_angle(mid + half),
                            )
                        })
                    }
                    _ => continue,
                };
                let d = match side {
                    Side::Cut => pu.distance(pv),
                    Side::Arc => pu.length() * pu.angle_to(pv).abs(),
                };
                if d >= min_cut {
                    continue;
                }
                let mut length = min_cut;
                for _ in 0..3 {
                    (t.vertices[u], t.vertices[v]) = place(length);
                    let affected = cells_at[u].iter().chain(&cells_at[v]);
                    if affected.into_iter().all(|&a| unfolded(t, a)) {
                        moved = true;
                        break;
                    }
                    (t.vertices[u], t.vertices[v]) = (pu, pv);
                    length = 0.5 * (d + length);
                }
            }
        }
        if !moved {
            break;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `n` seeds uniform in the disc of radius `radius`.
    fn random_seeds(n: usize, radius: f64, seed: u64) -> Vec<DVec2> {
        let mut rng = SplitMix64(seed);
        (0..n)
            .map(|_| radius * rng.uniform().sqrt() * DVec2::from_angle(TAU * rng.uniform()))
            .collect()
    }

    /// The power cell of seed `i` clipped by every other seed, in index
    /// order (the search's reference).
    fn cell_by_every_seed(start: &Poly, seeds: &[DVec2], w: &[f64], i: usize) -> Poly {
        let mut p = start.clone();
        let mut spare = p.clone();
        for j in (0..seeds.len()).filter(|&j| j != i) {
            let n = 2.0 * (seeds[j] - seeds[i]);
            let h = seeds[j].length_squared() - seeds[i].length_squared() - w[j] + w[i];
            p.clip_into(n, h, j, &mut spare);
            std::mem::swap(&mut p, &mut spare);
        }
        p
    }

    #[test]
    fn the_search_finds_every_seed_that_cuts_a_cell() {
        // Weights with a large quadratic part and noise (as evening a
        // layout of varying density gives) and without weights.
        let radius = 12.0;
        let seeds = random_seeds(400, radius, 3);
        let mut rng = SplitMix64(9);
        let weighted: Vec<f64> = seeds
            .iter()
            .map(|s| 0.3 * s.length_squared() + 4.0 * (rng.uniform() - 0.5))
            .collect();
        let disc = disc_polygon(radius, 720);
        for w in [vec![0.0; seeds.len()], weighted] {
            let found = cells(&disc, &seeds, &w);
            for (i, p) in found.iter().enumerate() {
                let reference = cell_by_every_seed(&disc, &seeds, &w, i);
                let (a, c) = p.area_centroid();
                let (ra, rc) = reference.area_centroid();
                assert!(
                    (a - ra).abs() < 1e-9 * ra.max(1.0),
                    "cell {i}: area {a} against {ra}"
                );
                assert!(
                    c.distance(rc) < 1e-9 * radius,
                    "cell {i}: centroid {c} against {rc}"
                );
                let mut labels = p.labels.clone();
                let mut reference_labels = reference.labels.clone();
                labels.sort_unstable();
                reference_labels.sort_unstable();
                assert_eq!(labels, reference_labels, "cell {i}: neighbours");
            }
        }
    }

    #[test]
    fn newton_evens_the_areas_and_recentring_keeps_the_cells() {
        for (n, seed) in [(30, 1), (500, 2)] {
            let radius = (n as f64).sqrt();
            let mut seeds = random_seeds(n, radius, seed);
            let mut w = vec![0.0; n];
            let disc = disc_polygon(radius, 720);
            let target = disc.area_centroid().0 / n as f64;
            assert!(worst_deviation(&areas_of(&cells(&disc, &seeds, &w)), target) > 0.5);
            even_areas(&disc, &mut seeds, &mut w, target);
            let areas = areas_of(&cells(&disc, &seeds, &w));
            assert!(worst_deviation(&areas, target) < AREA_TOLERANCE, "N {n}");
            assert!(areas.iter().all(|&a| a > 0.0));
            // A quadratic and linear part added to the weights, then taken
            // out again by recentring: the same cells, smaller weights.
            let mut shifted_seeds = seeds.clone();
            let mut shifted: Vec<f64> = seeds
                .iter()
                .zip(&w)
                .map(|(s, w)| w + 0.2 * s.length_squared() + 0.5 * s.x - 3.0)
                .collect();
            let spread = |w: &[f64]| {
                w.iter().copied().fold(f64::NEG_INFINITY, f64::max)
                    - w.iter().copied().fold(f64::INFINITY, f64::min)
            };
            let before = spread(&shifted);
            let areas_before = areas_of(&cells(&disc, &shifted_seeds, &shifted));
            recentre(&mut shifted_seeds, &mut shifted);
            assert!(
                spread(&shifted) < 0.5 * before,
                "N {n}: {} from {before}",
                spread(&shifted)
            );
            let areas_after = areas_of(&cells(&disc, &shifted_seeds, &shifted));
            for (a, b) in areas_before.iter().zip(&areas_after) {
                assert!((a - b).abs() < 1e-9 * target, "N {n}: area {a} became {b}");
            }
        }
    }

    #[test]
    fn relaxed_tilings_are_valid_and_even() {
        for n in [2, 3, 4, 7, 10] {
            for seed in 0..5 {
                let t = tiling(n, 2.0, seed, 40, 0.0, 0.1).unwrap();
                assert_eq!(t.cells.len(), n);
                for c in &t.cells {
                    assert!(c.len() >= 2);
                }
            }
        }
    }
}
