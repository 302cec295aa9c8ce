//! Generators of initial geometry: single cells (polygon, circle, ellipse,
//! stadium) and clusters tiling a disc.
//!
//! Clusters are built as a planar graph whose edges (arcs and radial lines) are
//! discretised once; every cell ring is the concatenation of its edges' node
//! sequences, so adjacent cells share exactly the same nodes.

use std::collections::HashMap;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

use glam::DVec2;

use super::error::SceneError;
use super::format::{Geometry, Layout, Point};
use super::voronoi;

/// Nodes and CCW rings (indices into `nodes`) made by a generator; node and cell
/// ids are the indices.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Generated {
    /// Node positions.
    pub nodes: Vec<DVec2>,
    /// Cell rings, counter-clockwise.
    pub rings: Vec<Vec<usize>>,
}

/// Signed area of a ring (positive when counter-clockwise).
pub fn ring_area(nodes: &[DVec2], ring: &[usize]) -> f64 {
    let n = ring.len();
    let mut a = 0.0;
    for k in 0..n {
        let p = nodes[ring[k]];
        let q = nodes[ring[(k + 1) % n]];
        a += p.perp_dot(q);
    }
    0.5 * a
}

fn pt(p: Point) -> DVec2 {
    DVec2::new(p.0, p.1)
}

fn finite(path: &str, v: f64) -> Result<(), SceneError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(
            SceneError::at(path, format!("must be a finite number, found {v}"))
                .help("write a plain number such as `0.0`"),
        )
    }
}

fn positive(path: &str, v: f64, example: &str) -> Result<(), SceneError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(
            SceneError::at(path, format!("must be a finite number > 0, found {v}"))
                .help(format!("write a positive value, e.g. `{example}`")),
        )
    }
}

fn check_center(c: Point) -> Result<(), SceneError> {
    finite("geometry.center", c.0)?;
    finite("geometry.center", c.1)
}

/// How many segments of about `sl` fit on a perimeter of length `perimeter`;
/// an error at `geometry.segment_length` if fewer than 3.
fn closed_count(perimeter: f64, sl: f64) -> Result<usize, SceneError> {
    positive("geometry.segment_length", sl, "0.2")?;
    let n = (perimeter / sl).round();
    if n < 3.0 {
        return Err(SceneError::at(
            "geometry.segment_length",
            format!(
                "segment_length {sl} is too large for a perimeter of {perimeter:.4}: it gives {n} nodes, and a cell needs at least 3"
            ),
        )
        .help(format!("use a segment_length below {:.4}", perimeter / 3.0)));
    }
    if n > 1.0e6 {
        return Err(SceneError::at(
            "geometry.segment_length",
            format!("segment_length {sl} gives {n} nodes on one cell, more than 10^6"),
        )
        .help("use a larger segment_length"));
    }
    Ok(n as usize)
}

/// Runs the generator of `geometry` (not [`Geometry::Explicit`], which is read
/// as a table by the builder). `a0` is the preferred cell area used by clusters.
pub fn generate(geometry: &Geometry, a0: f64) -> Result<Generated, SceneError> {
    match *geometry {
        Geometry::Polygon { n, radius, center } => {
            if n < 3 {
                return Err(SceneError::at(
                    "geometry.n",
                    format!("a polygon needs at least 3 vertices, found n = {n}"),
                )
                .help("write `n: 3` or more"));
            }
            if n > 1_000_000 {
                return Err(SceneError::at(
                    "geometry.n",
                    format!("n = {n} is more than 10^6 vertices"),
                )
                .help("use a smaller n"));
            }
            positive("geometry.radius", radius, "1.0")?;
            check_center(center)?;
            Ok(regular(n as usize, radius, pt(center)))
        }
        Geometry::Circle {
            radius,
            segment_length,
            center,
        } => {
            positive("geometry.radius", radius, "1.0")?;
            check_center(center)?;
            let n = closed_count(TAU * radius, segment_length)?;
            Ok(regular(n, radius, pt(center)))
        }
        Geometry::Ellipse {
            semi_x,
            semi_y,
            segment_length,
            center,
            angle,
        } => {
            positive("geometry.semi_x", semi_x, "1.0")?;
            positive("geometry.semi_y", semi_y, "1.0")?;
            check_center(center)?;
            finite("geometry.angle", angle)?;
            ellipse(semi_x, semi_y, segment_length, pt(center), angle)
        }
        Geometry::Stadium {
            half_length,
            radius,
            segment_length,
            center,
        } => {
            if !(half_length.is_finite() && half_length >= 0.0) {
                return Err(SceneError::at(
                    "geometry.half_length",
                    format!("must be a finite number >= 0, found {half_length}"),
                )
                .help("write `half_length: 0.0` for a circle, or a positive length"));
            }
            positive("geometry.radius", radius, "0.7")?;
            check_center(center)?;
            positive("geometry.segment_length", segment_length, "0.2")?;
            closed_count(4.0 * half_length + TAU * radius, segment_length)?;
            if segment_length > radius * PI / 2.0 {
                return Err(SceneError::at(
                    "geometry.segment_length",
                    format!(
                        "segment_length {segment_length} is too large for caps of radius {radius}"
                    ),
                )
                .help(format!(
                    "use a segment_length below {:.4}",
                    radius * PI / 2.0
                )));
            }
            Ok(stadium(half_length, radius, segment_length, pt(center)))
        }
        Geometry::Cluster {
            cells,
            segment_length,
            center,
            rotation,
            layout,
        } => {
            if cells == 0 {
                return Err(
                    SceneError::at("geometry.cells", "a cluster needs at least one cell")
                        .help("write `cells: 1` or more"),
                );
            }
            if cells > 10_000 {
                return Err(SceneError::at(
                    "geometry.cells",
                    format!("{cells} cells is more than this generator supports (10000)"),
                )
                .help("use fewer cells, or an Explicit geometry"));
            }
            positive("geometry.segment_length", segment_length, "0.2")?;
            check_center(center)?;
            finite("geometry.rotation", rotation)?;
            positive("params.a0", a0, "3.141592653589793")?;
            cluster(cells, segment_length, pt(center), rotation, layout, a0)
        }
        Geometry::Explicit { .. } => Err(SceneError::at(
            "geometry",
            "an Explicit geometry is a table, not a generator",
        )),
    }
}

fn regular(n: usize, radius: f64, c: DVec2) -> Generated {
    let nodes = (0..n)
        .map(|k| c + radius * DVec2::from_angle(TAU * k as f64 / n as f64))
        .collect();
    Generated {
        nodes,
        rings: vec![(0..n).collect()],
    }
}

fn ellipse(a: f64, b: f64, sl: f64, c: DVec2, angle: f64) -> Result<Generated, SceneError> {
    const SAMPLES: usize = 8192;
    let at = |t: f64| DVec2::new(a * t.cos(), b * t.sin());
    let mut cum = Vec::with_capacity(SAMPLES + 1);
    cum.push(0.0);
    let mut prev = at(0.0);
    for k in 1..=SAMPLES {
        let p = at(TAU * k as f64 / SAMPLES as f64);
        cum.push(cum[k - 1] + p.distance(prev));
        prev = p;
    }
    let perimeter = cum[SAMPLES];
    let n = closed_count(perimeter, sl)?;
    let rot = DVec2::from_angle(angle);
    let mut nodes = Vec::with_capacity(n);
    let mut j = 0;
    for k in 0..n {
        let s = perimeter * k as f64 / n as f64;
        while j + 1 < SAMPLES && cum[j + 1] < s {
            j += 1;
        }
        let span = cum[j + 1] - cum[j];
        let f = if span > 0.0 { (s - cum[j]) / span } else { 0.0 };
        let t = TAU * (j as f64 + f) / SAMPLES as f64;
        nodes.push(c + rot.rotate(at(t)));
    }
    Ok(Generated {
        nodes,
        rings: vec![(0..n).collect()],
    })
}

/// A planar graph whose edges are discretised once into node paths.
#[derive(Default)]
struct Graph {
    nodes: Vec<DVec2>,
    /// Full node path of each edge, from its first vertex to its last.
    edges: Vec<Vec<usize>>,
}

impl Graph {
    fn vertex(&mut self, p: DVec2) -> usize {
        self.nodes.push(p);
        self.nodes.len() - 1
    }

    /// A straight edge a -> b with about `sl` long segments.
    fn line(&mut self, a: usize, b: usize, sl: f64) -> usize {
        let (pa, pb) = (self.nodes[a], self.nodes[b]);
        let m = ((pa.distance(pb) / sl).round() as usize).max(1);
        let mut path = vec![a];
        for k in 1..m {
            path.push(self.vertex(pa.lerp(pb, k as f64 / m as f64)));
        }
        path.push(b);
        self.edges.push(path);
        self.edges.len() - 1
    }

    /// A CCW arc of the circle (centre, radius) from angle `t0` (vertex a) to `t1`
    /// (vertex b), `t1 > t0`, with about `sl` long segments (at least `min_m`).
    #[allow(clippy::too_many_arguments)]
    fn arc(
        &mut self,
        a: usize,
        b: usize,
        centre: DVec2,
        radius: f64,
        t0: f64,
        t1: f64,
        sl: f64,
        min_m: usize,
    ) -> usize {
        let m = ((radius * (t1 - t0) / sl).round() as usize).max(min_m);
        let mut path = vec![a];
        for k in 1..m {
            let t = t0 + (t1 - t0) * k as f64 / m as f64;
            path.push(self.vertex(centre + radius * DVec2::from_angle(t)));
        }
        path.push(b);
        self.edges.push(path);
        self.edges.len() - 1
    }

    /// A ring from edges (edge, forwards?): each edge's nodes except its last.
    fn ring(&self, parts: &[(usize, bool)]) -> Vec<usize> {
        let mut ring = Vec::new();
        for &(e, fwd) in parts {
            let path = &self.edges[e];
            if fwd {
                ring.extend_from_slice(&path[..path.len() - 1]);
            } else {
                ring.extend(path[1..].iter().rev());
            }
        }
        ring
    }
}

fn stadium(half: f64, r: f64, sl: f64, c: DVec2) -> Generated {
    let mut g = Graph::default();
    let mut rings = Vec::new();
    if half * 2.0 < sl * 0.5 {
        // Too short for a straight part: two caps meeting at the tangent points.
        let bottom = g.vertex(c + DVec2::new(0.0, -r));
        let top = g.vertex(c + DVec2::new(0.0, r));
        let right = g.arc(bottom, top, c, r, -FRAC_PI_2, FRAC_PI_2, sl, 2);
        let left = g.arc(top, bottom, c, r, FRAC_PI_2, 3.0 * FRAC_PI_2, sl, 2);
        rings.push(g.ring(&[(right, true), (left, true)]));
    } else {
        let (cr, cl) = (c + DVec2::new(half, 0.0), c + DVec2::new(-half, 0.0));
        let bl = g.vertex(cl + DVec2::new(0.0, -r));
        let br = g.vertex(cr + DVec2::new(0.0, -r));
        let tr = g.vertex(cr + DVec2::new(0.0, r));
        let tl = g.vertex(cl + DVec2::new(0.0, r));
        let bottom = g.line(bl, br, sl);
        let right = g.arc(br, tr, cr, r, -FRAC_PI_2, FRAC_PI_2, sl, 2);
        let top = g.line(tr, tl, sl);
        let left = g.arc(tl, bl, cl, r, FRAC_PI_2, 3.0 * FRAC_PI_2, sl, 2);
        rings.push(g.ring(&[(bottom, true), (right, true), (top, true), (left, true)]));
    }
    Generated {
        nodes: g.nodes,
        rings,
    }
}

/// Wraps an angle into [0, 2 pi).
fn wrap(t: f64) -> f64 {
    t.rem_euclid(TAU)
}

/// Distance between two angles on the circle.
fn angle_gap(a: f64, b: f64) -> f64 {
    let d = wrap(a - b);
    d.min(TAU - d)
}

/// The offset (in [0, 2 pi / m)) of m equally spaced annulus cuts that keeps
/// them farthest from the `inner` equally spaced cuts at angles `base + 2 pi k / inner`.
fn annulus_offset(inner: usize, m: usize) -> f64 {
    const TRIES: usize = 720;
    let mut best = (f64::NEG_INFINITY, 0.0);
    for t in 0..TRIES {
        let off = TAU / m as f64 * t as f64 / TRIES as f64;
        let mut gap = f64::INFINITY;
        for j in 0..m {
            let psi = off + TAU * j as f64 / m as f64;
            for k in 0..inner.max(1) {
                gap = gap.min(angle_gap(psi, TAU * k as f64 / inner.max(1) as f64));
            }
        }
        if inner == 1 {
            // A single central cell has no cuts; any offset will do.
            gap = 1.0;
        }
        if gap > best.0 + 1e-12 {
            best = (gap, off);
        }
    }
    best.1
}

fn cluster(
    cells: u32,
    sl: f64,
    c: DVec2,
    rotation: f64,
    layout: Layout,
    a0: f64,
) -> Result<Generated, SceneError> {
    let n = cells as usize;
    let radius = (n as f64 * a0 / PI).sqrt();
    let base = rotation + FRAC_PI_2;
    let mut g = Graph::default();
    let mut rings = Vec::new();
    match layout {
        Layout::Sectors => {
            if sl > radius {
                return Err(SceneError::at(
                    "geometry.segment_length",
                    format!("segment_length {sl} is larger than the cluster radius {radius:.4}"),
                )
                .help(format!("use a segment_length below {radius:.4}")));
            }
            if n == 1 {
                let p = g.vertex(c + radius * DVec2::from_angle(base));
                let e = g.arc(p, p, c, radius, base, base + TAU, sl, 3);
                rings.push(g.ring(&[(e, true)]));
            } else {
                let centre = g.vertex(c);
                let angles: Vec<f64> = (0..n).map(|k| base + TAU * k as f64 / n as f64).collect();
                let rim: Vec<usize> = angles
                    .iter()
                    .map(|&t| g.vertex(c + radius * DVec2::from_angle(t)))
                    .collect();
                let radial: Vec<usize> = rim.iter().map(|&p| g.line(centre, p, sl)).collect();
                let arcs: Vec<usize> = (0..n)
                    .map(|k| {
                        let t0 = angles[k];
                        g.arc(
                            rim[k],
                            rim[(k + 1) % n],
                            c,
                            radius,
                            t0,
                            t0 + TAU / n as f64,
                            sl,
                            1,
                        )
                    })
                    .collect();
                for k in 0..n {
                    rings.push(g.ring(&[
                        (radial[k], true),
                        (arcs[k], true),
                        (radial[(k + 1) % n], false),
                    ]));
                }
            }
        }
        Layout::Rings { inner } => {
            let inner = inner as usize;
            if inner == 0 || inner + 2 > n {
                return Err(SceneError::at(
                    "geometry.layout.inner",
                    format!(
                        "inner = {inner} with cells = {n}: the central disc needs at least one cell and the annulus at least two"
                    ),
                )
                .help(format!(
                    "write an inner between 1 and {}",
                    n.saturating_sub(2).max(1)
                )));
            }
            let m = n - inner;
            let r1 = (inner as f64 * a0 / PI).sqrt();
            let min_size = r1.min(radius - r1);
            if sl > min_size {
                return Err(SceneError::at(
                    "geometry.segment_length",
                    format!(
                        "segment_length {sl} is larger than the central disc radius or the annulus width ({min_size:.4})"
                    ),
                )
                .help(format!("use a segment_length below {min_size:.4}")));
            }
            let offset = annulus_offset(inner, m);
            // Vertices on the inner circle: central cuts (kind 0) and annulus cuts (kind 1).
            let mut on_inner: Vec<(f64, usize, usize)> = Vec::new(); // (angle - base, kind, index)
            if inner > 1 {
                for k in 0..inner {
                    on_inner.push((TAU * k as f64 / inner as f64, 0, k));
                }
            }
            for j in 0..m {
                on_inner.push((offset + TAU * j as f64 / m as f64, 1, j));
            }
            on_inner.sort_by(|a, b| a.0.total_cmp(&b.0));
            let verts: Vec<usize> = on_inner
                .iter()
                .map(|&(t, _, _)| g.vertex(c + r1 * DVec2::from_angle(base + t)))
                .collect();
            let q = on_inner.len();
            // Inner-circle arcs between consecutive vertices (arc i leaves vertex i).
            let inner_arcs: Vec<usize> = (0..q)
                .map(|i| {
                    let t0 = on_inner[i].0;
                    let mut t1 = on_inner[(i + 1) % q].0;
                    if t1 <= t0 {
                        t1 += TAU;
                    }
                    g.arc(
                        verts[i],
                        verts[(i + 1) % q],
                        c,
                        r1,
                        base + t0,
                        base + t1,
                        sl,
                        if q == 1 { 3 } else { 1 },
                    )
                })
                .collect();
            let slot = |kind: usize, idx: usize| {
                on_inner
                    .iter()
                    .position(|&(_, k, i)| k == kind && i == idx)
                    .unwrap_or(0)
            };
            // Central cells.
            if inner == 1 {
                rings.push(g.ring(&inner_arcs.iter().map(|&e| (e, true)).collect::<Vec<_>>()));
            } else {
                let centre = g.vertex(c);
                let spokes: Vec<usize> = (0..inner)
                    .map(|k| g.line(centre, verts[slot(0, k)], sl))
                    .collect();
                for k in 0..inner {
                    let (s0, s1) = (slot(0, k), slot(0, (k + 1) % inner));
                    let mut parts = vec![(spokes[k], true)];
                    let mut i = s0;
                    while i != s1 {
                        parts.push((inner_arcs[i], true));
                        i = (i + 1) % q;
                    }
                    parts.push((spokes[(k + 1) % inner], false));
                    rings.push(g.ring(&parts));
                }
            }
            // Annulus cells.
            let outer: Vec<usize> = (0..m)
                .map(|j| {
                    let t = base + offset + TAU * j as f64 / m as f64;
                    g.vertex(c + radius * DVec2::from_angle(t))
                })
                .collect();
            let radial: Vec<usize> = (0..m)
                .map(|j| g.line(verts[slot(1, j)], outer[j], sl))
                .collect();
            let outer_arcs: Vec<usize> = (0..m)
                .map(|j| {
                    let t0 = base + offset + TAU * j as f64 / m as f64;
                    g.arc(
                        outer[j],
                        outer[(j + 1) % m],
                        c,
                        radius,
                        t0,
                        t0 + TAU / m as f64,
                        sl,
                        1,
                    )
                })
                .collect();
            for j in 0..m {
                let (s0, s1) = (slot(1, j), slot(1, (j + 1) % m));
                let mut parts = vec![
                    (radial[j], true),
                    (outer_arcs[j], true),
                    (radial[(j + 1) % m], false),
                ];
                // Back along the inner circle, clockwise from s1 to s0.
                let mut i = s1;
                while i != s0 {
                    let prev = (i + q - 1) % q;
                    parts.push((inner_arcs[prev], false));
                    i = prev;
                }
                rings.push(g.ring(&parts));
            }
        }
        Layout::Voronoi { seed, relax } => {
            if n > 1000 {
                return Err(SceneError::at(
                    "geometry.cells",
                    format!("{n} cells is more than the Voronoi layout supports (1000)"),
                )
                .help("use fewer cells, or an Explicit geometry"));
            }
            let cell_r = (a0 / PI).sqrt();
            if sl > cell_r {
                return Err(SceneError::at(
                    "geometry.segment_length",
                    format!(
                        "segment_length {sl} is larger than the radius of one cell's area ({cell_r:.4})"
                    ),
                )
                .help(format!("use a segment_length below {cell_r:.4}")));
            }
            let t = voronoi::tiling(n, radius, seed, relax, rotation, sl)
                .map_err(|e| SceneError::at("geometry.layout", e))?;
            let verts: Vec<usize> = t.vertices.iter().map(|&v| g.vertex(c + v)).collect();
            let mut cuts: HashMap<(usize, usize), usize> = HashMap::new();
            for corners in &t.cells {
                let m = corners.len();
                let mut parts = Vec::with_capacity(m);
                for k in 0..m {
                    let (u, side) = corners[k];
                    let v = corners[(k + 1) % m].0;
                    match side {
                        voronoi::Side::Cut => {
                            let key = (u.min(v), u.max(v));
                            let e = *cuts
                                .entry(key)
                                .or_insert_with(|| g.line(verts[key.0], verts[key.1], sl));
                            parts.push((e, u == key.0));
                        }
                        voronoi::Side::Arc => {
                            let t0 = t.vertices[u].to_angle();
                            let mut t1 = t.vertices[v].to_angle();
                            if t1 <= t0 + 1e-12 {
                                t1 += TAU;
                            }
                            parts.push((g.arc(verts[u], verts[v], c, radius, t0, t1, sl, 2), true));
                        }
                    }
                }
                let ring = g.ring(&parts);
                if ring.len() < 3 {
                    return Err(SceneError::at(
                        "geometry.segment_length",
                        format!(
                            "a Voronoi cell gets only {} nodes at segment_length {sl}",
                            ring.len()
                        ),
                    )
                    .help("use a smaller segment_length"));
                }
                rings.push(ring);
            }
        }
    }
    // Rescale about the centre so the polygons' total area is exactly n a0.
    let total: f64 = rings.iter().map(|r| ring_area(&g.nodes, r)).sum();
    if total > 0.0 {
        let s = (n as f64 * a0 / total).sqrt();
        for p in &mut g.nodes {
            *p = c + (*p - c) * s;
        }
    }
    Ok(Generated {
        nodes: g.nodes,
        rings,
    })
}
