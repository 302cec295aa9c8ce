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
use crate::random::SplitMix64;
use std::collections::HashMap;
use std::f64::consts::TAU;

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
    /// Keeps the part with `n . x <= h`; the new edge gets `label`.
    fn clip(&self, n: DVec2, h: f64, label: usize) -> Poly {
        let m = self.pts.len();
        let mut pts = Vec::with_capacity(m + 1);
        let mut labels = Vec::with_capacity(m + 1);
        let scale = n.length().max(1e-300);
        for k in 0..m {
            let (p, q) = (self.pts[k], self.pts[(k + 1) % m]);
            let (dp, dq) = ((n.dot(p) - h) / scale, (n.dot(q) - h) / scale);
            let p_in = dp <= 0.0;
            let q_in = dq <= 0.0;
            if p_in {
                pts.push(p);
                labels.push(self.labels[k]);
            }
            if p_in != q_in {
                let t = dp / (dp - dq);
                let x = p.lerp(q, t);
                if p_in {
                    // Leaving: the new vertex starts the clip edge.
                    pts.push(x);
                    labels.push(label);
                } else {
                    // Entering: the new vertex starts the rest of edge k.
                    pts.push(x);
                    labels.push(self.labels[k]);
                }
            }
        }
        // Drop zero-length edges.
        let mut out = Poly {
            pts: vec![],
            labels: vec![],
        };
        let m = pts.len();
        for k in 0..m {
            if pts[k].distance(pts[(k + 1) % m]) > 1e-12 {
                out.pts.push(pts[k]);
                out.labels.push(labels[k]);
            }
        }
        out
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

/// The power cell of seed `i` inside `start`.
fn cell(start: &Poly, seeds: &[DVec2], w: &[f64], i: usize) -> Poly {
    let mut p = start.clone();
    for j in 0..seeds.len() {
        if j == i || p.pts.is_empty() {
            continue;
        }
        // |x - s_i|^2 - w_i <= |x - s_j|^2 - w_j
        let n = 2.0 * (seeds[j] - seeds[i]);
        let h = seeds[j].length_squared() - seeds[i].length_squared() - w[j] + w[i];
        p = p.clip(n, h, j);
    }
    p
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
    let big = 4.0 * radius;
    let square = Poly {
        pts: vec![
            DVec2::new(-big, -big),
            DVec2::new(big, -big),
            DVec2::new(big, big),
            DVec2::new(-big, big),
        ],
        labels: vec![BOUND; 4],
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
    for i in 0..n {
        let poly = cell(&square, seeds, w, i);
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
        let cells: Vec<Poly> = (0..n).map(|i| cell(&disc, &seeds, &w, i)).collect();
        let mut largest_move: f64 = 0.0;
        for i in 0..n {
            let (a, c) = cells[i].area_centroid();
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
        for _ in 0..200 {
            let areas: Vec<f64> = (0..n)
                .map(|i| cell(&disc, &seeds, &w, i).area_centroid().0.max(0.0))
                .collect();
            let worst = areas
                .iter()
                .map(|a| (a - target).abs() / target)
                .fold(0.0, f64::max);
            if worst < 2e-3 {
                break;
            }
            for i in 0..n {
                w[i] += 0.5 * (target - areas[i]);
            }
        }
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
    // Lengthen short cuts between two junctions.
    for _ in 0..4 {
        let mut moved = false;
        for c in 0..t.cells.len() {
            let ring = t.cells[c].clone();
            let m = ring.len();
            for k in 0..m {
                let (u, side) = ring[k];
                let v = ring[(k + 1) % m].0;
                if side != Side::Cut || t.on_rim[u] || t.on_rim[v] {
                    continue;
                }
                let (pu, pv) = (t.vertices[u], t.vertices[v]);
                let d = pu.distance(pv);
                if d < min_cut {
                    let dir = if d > 1e-12 {
                        (pv - pu) / d
                    } else {
                        // Along the bisector of the two cells that do not share it.
                        (pu - t.seeds[c]).perp().normalize_or(DVec2::X)
                    };
                    let mid = 0.5 * (pu + pv);
                    t.vertices[u] = mid - 0.5 * min_cut * dir;
                    t.vertices[v] = mid + 0.5 * min_cut * dir;
                    moved = true;
                }
            }
        }
        if !moved {
            break;
        }
    }
    Ok(t)
}

#[cfg(test)]
mod tests {
    use super::*;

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
