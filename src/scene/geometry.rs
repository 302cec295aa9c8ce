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

/// Most nodes a generator makes (a 10 000-cell cluster has about 190 000):
/// beyond this a scene would take the machine's memory before it runs.
pub const MAX_GENERATED_NODES: usize = 2_000_000;

/// The most Lloyd relaxation a Voronoi layout computes, as cells × relax:
/// one Lloyd step costs about 1e-5 s per cell on a 2-core development
/// machine (0.1 s at 10 000 cells), so this bounds the relaxation to about a
/// minute. Larger requests are refused at `geometry.layout.relax` instead of
/// running for hours.
pub const MAX_LLOYD_WORK: f64 = 5e6;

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
            // At most each cell's round perimeter in nodes (shared
            // boundaries make it fewer).
            let perimeters = f64::from(cells) * 2.0 * (PI * a0).sqrt();
            let nodes = perimeters / segment_length;
            if nodes > MAX_GENERATED_NODES as f64 {
                return Err(SceneError::at(
                    "geometry.segment_length",
                    format!(
                        "segment_length {segment_length:e} gives up to {nodes:.3e} nodes for {cells} cells, more than a generator makes ({MAX_GENERATED_NODES})"
                    ),
                )
                .help(format!(
                    "use a segment_length of at least {:.3e}, or fewer cells",
                    perimeters / MAX_GENERATED_NODES as f64
                )));
            }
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

/// What every cluster layout is given: the disc to fill and the node spacing.
#[derive(Clone, Copy)]
struct Disc {
    /// Number of cells.
    cells: usize,
    /// Centre of the disc.
    centre: DVec2,
    /// Radius of the disc whose area is `cells * a0`.
    radius: f64,
    /// The scene's rotation of the layout.
    rotation: f64,
    /// Preferred cell area.
    a0: f64,
    /// Target segment length.
    sl: f64,
}

impl Disc {
    /// Angle of the first cut: +y, turned by the rotation.
    fn first_cut(&self) -> f64 {
        self.rotation + FRAC_PI_2
    }
}

/// The error for a segment length above `limit`, the size of the smallest part
/// of the layout (described by `what`, which includes the value).
fn segment_at_most(sl: f64, limit: f64, what: &str) -> Result<(), SceneError> {
    if sl > limit {
        return Err(SceneError::at(
            "geometry.segment_length",
            format!("segment_length {sl} is larger than {what}"),
        )
        .help(format!("use a segment_length below {limit:.4}")));
    }
    Ok(())
}

/// Angle of vertex `k` of `m` equally spaced ones, the first at `start`.
fn spaced_angle(start: f64, k: usize, m: usize) -> f64 {
    start + TAU * k as f64 / m as f64
}

impl Graph {
    /// `m` vertices equally spaced on the circle (centre, radius), the first at
    /// angle `start`.
    fn rim(&mut self, centre: DVec2, radius: f64, start: f64, m: usize) -> Vec<usize> {
        (0..m)
            .map(|k| self.vertex(centre + radius * DVec2::from_angle(spaced_angle(start, k, m))))
            .collect()
    }

    /// The CCW arcs joining consecutive vertices of a [`Graph::rim`] made with the
    /// same circle and `start`: arc k runs from `rim[k]` to `rim[k + 1]`.
    fn rim_arcs(
        &mut self,
        rim: &[usize],
        centre: DVec2,
        radius: f64,
        start: f64,
        sl: f64,
    ) -> Vec<usize> {
        let m = rim.len();
        (0..m)
            .map(|k| {
                let t0 = spaced_angle(start, k, m);
                self.arc(
                    rim[k],
                    rim[(k + 1) % m],
                    centre,
                    radius,
                    t0,
                    t0 + TAU / m as f64,
                    sl,
                    1,
                )
            })
            .collect()
    }
}

/// The edges of wedge `k`, bounded by two spokes and an arc: out along
/// `spokes[k]`, along `arcs[k]`, back along `spokes[k + 1]`.
fn wedge(spokes: &[usize], arcs: &[usize], k: usize) -> Vec<(usize, bool)> {
    vec![
        (spokes[k], true),
        (arcs[k], true),
        (spokes[(k + 1) % spokes.len()], false),
    ]
}

/// Builds a cluster of `cells` cells of preferred area `a0` filling a disc
/// centred at `c`, cut as `layout` says, scaled so that the total area is
/// exactly `cells * a0`.
fn cluster(
    cells: u32,
    sl: f64,
    c: DVec2,
    rotation: f64,
    layout: Layout,
    a0: f64,
) -> Result<Generated, SceneError> {
    let n = cells as usize;
    let disc = Disc {
        cells: n,
        centre: c,
        radius: (n as f64 * a0 / PI).sqrt(),
        rotation,
        a0,
        sl,
    };
    let mut g = Graph::default();
    let rings = match layout {
        Layout::Sectors => sectors_layout(&mut g, &disc)?,
        Layout::Row => row_layout(&mut g, &disc)?,
        Layout::Rings { inner } => rings_layout(&mut g, &disc, inner as usize)?,
        Layout::Voronoi { seed, relax } => voronoi_layout(&mut g, &disc, seed, relax)?,
    };
    scale_to_area(&mut g.nodes, &rings, c, n as f64 * a0);
    Ok(Generated {
        nodes: g.nodes,
        rings,
    })
}

/// Scales `nodes` about `c` so that the rings' total area is exactly `target`
/// (the discretised arcs cut a little off the disc).
fn scale_to_area(nodes: &mut [DVec2], rings: &[Vec<usize>], c: DVec2, target: f64) {
    let total: f64 = rings.iter().map(|r| ring_area(nodes, r)).sum();
    if total > 0.0 {
        let s = (target / total).sqrt();
        for p in nodes {
            *p = c + (*p - c) * s;
        }
    }
}

/// [`Layout::Sectors`]: equal sectors meeting at the centre (one round cell when
/// there is a single cell).
fn sectors_layout(g: &mut Graph, d: &Disc) -> Result<Vec<Vec<usize>>, SceneError> {
    let (c, radius, sl, n) = (d.centre, d.radius, d.sl, d.cells);
    segment_at_most(sl, radius, &format!("the cluster radius {radius:.4}"))?;
    let base = d.first_cut();
    if n == 1 {
        let p = g.vertex(c + radius * DVec2::from_angle(base));
        let e = g.arc(p, p, c, radius, base, base + TAU, sl, 3);
        return Ok(vec![g.ring(&[(e, true)])]);
    }
    let centre = g.vertex(c);
    let rim = g.rim(c, radius, base, n);
    let spokes: Vec<usize> = rim.iter().map(|&p| g.line(centre, p, sl)).collect();
    let arcs = g.rim_arcs(&rim, c, radius, base, sl);
    Ok((0..n).map(|k| g.ring(&wedge(&spokes, &arcs, k))).collect())
}

/// The signed distance from the centre of a chord that cuts off `share` of a
/// circle's area on its left (share in [0, 1]); by bisection, the segment
/// area being monotonic in the chord's position.
fn chord_offset(radius: f64, share: f64) -> f64 {
    let left_area = |h: f64| {
        let h = h.clamp(-radius, radius);
        radius * radius * (-h / radius).acos() + h * (radius * radius - h * h).sqrt()
    };
    let target = share * PI * radius * radius;
    let (mut lo, mut hi) = (-radius, radius);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if left_area(mid) < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// [`Layout::Row`]: `n` stripes of equal area between `n - 1` straight cuts
/// parallel to the layout's y axis, ordered along its x axis.
fn row_layout(g: &mut Graph, d: &Disc) -> Result<Vec<Vec<usize>>, SceneError> {
    let (c, radius, sl, n) = (d.centre, d.radius, d.sl, d.cells);
    if n == 1 {
        return sectors_layout(g, d);
    }
    let offsets: Vec<f64> = (1..n)
        .map(|k| chord_offset(radius, k as f64 / n as f64))
        .collect();
    // The narrowest stripe is the middle one, the shortest cut the first.
    let narrowest = offsets
        .windows(2)
        .map(|w| w[1] - w[0])
        .fold(radius + offsets[0], f64::min);
    let shortest_cut = 2.0 * (radius * radius - offsets[0] * offsets[0]).sqrt();
    let smallest = narrowest.min(shortest_cut);
    segment_at_most(
        sl,
        smallest,
        &format!("the narrowest stripe or the shortest cut ({smallest:.4})"),
    )?;
    // Cut k meets the rim at angle +-alpha_k from the layout's +x axis.
    let alpha: Vec<f64> = offsets.iter().map(|&h| (h / radius).acos()).collect();
    let at = |angle: f64| c + radius * DVec2::from_angle(d.rotation + angle);
    let top: Vec<usize> = alpha.iter().map(|&a| g.vertex(at(a))).collect();
    let bottom: Vec<usize> = alpha.iter().map(|&a| g.vertex(at(-a))).collect();
    let cuts: Vec<usize> = (0..n - 1).map(|k| g.line(bottom[k], top[k], sl)).collect();
    let rot = d.rotation;
    let arc = |g: &mut Graph, a: usize, b: usize, t0: f64, t1: f64| {
        g.arc(a, b, c, radius, rot + t0, rot + t1, sl, 1)
    };
    let mut rings = Vec::with_capacity(n);
    // The first stripe: round the back of the disc from the top of cut 0 to
    // its bottom, then up the cut.
    let back = arc(g, top[0], bottom[0], alpha[0], TAU - alpha[0]);
    rings.push(g.ring(&[(back, true), (cuts[0], true)]));
    for k in 1..n - 1 {
        let below = arc(g, bottom[k - 1], bottom[k], -alpha[k - 1], -alpha[k]);
        let above = arc(g, top[k], top[k - 1], alpha[k], alpha[k - 1]);
        rings.push(g.ring(&[
            (below, true),
            (cuts[k], true),
            (above, true),
            (cuts[k - 1], false),
        ]));
    }
    let last = n - 2;
    let front = arc(g, bottom[last], top[last], -alpha[last], alpha[last]);
    rings.push(g.ring(&[(front, true), (cuts[last], false)]));
    Ok(rings)
}

/// Which cut of a [`Layout::Rings`] cluster meets the inner circle at a vertex.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Cut {
    /// The cut between central cells k - 1 and k.
    Central(usize),
    /// The cut between annulus cells j - 1 and j.
    Annulus(usize),
}

/// The circle between the central disc and the annulus of a [`Layout::Rings`]
/// cluster: the vertices where cuts meet it, sorted by angle, and the arcs
/// between consecutive ones (arc i leaves vertex i).
struct InnerCircle {
    /// The cut at each vertex.
    cuts: Vec<Cut>,
    /// Graph vertex of each.
    verts: Vec<usize>,
    /// Graph edge of each arc.
    arcs: Vec<usize>,
}

impl InnerCircle {
    /// Puts the vertices and arcs of the circle of radius `r1` into `g`: the
    /// `inner` central cuts (none for a single central cell) and the `m` annulus
    /// cuts turned by `offset`.
    fn new(g: &mut Graph, d: &Disc, r1: f64, inner: usize, m: usize, offset: f64) -> Self {
        let base = d.first_cut();
        // (angle from the first cut, cut)
        let mut on_circle: Vec<(f64, Cut)> = Vec::new();
        if inner > 1 {
            for k in 0..inner {
                on_circle.push((spaced_angle(0.0, k, inner), Cut::Central(k)));
            }
        }
        for j in 0..m {
            on_circle.push((spaced_angle(offset, j, m), Cut::Annulus(j)));
        }
        on_circle.sort_by(|a, b| a.0.total_cmp(&b.0));
        let verts: Vec<usize> = on_circle
            .iter()
            .map(|&(t, _)| g.vertex(d.centre + r1 * DVec2::from_angle(base + t)))
            .collect();
        let q = on_circle.len();
        let arcs = (0..q)
            .map(|i| {
                let t0 = on_circle[i].0;
                let mut t1 = on_circle[(i + 1) % q].0;
                if t1 <= t0 {
                    t1 += TAU;
                }
                g.arc(
                    verts[i],
                    verts[(i + 1) % q],
                    d.centre,
                    r1,
                    base + t0,
                    base + t1,
                    d.sl,
                    if q == 1 { 3 } else { 1 },
                )
            })
            .collect();
        Self {
            cuts: on_circle.into_iter().map(|(_, cut)| cut).collect(),
            verts,
            arcs,
        }
    }

    /// Index of the vertex where `cut` meets the circle.
    fn slot(&self, cut: Cut) -> usize {
        self.cuts.iter().position(|&c| c == cut).unwrap_or(0)
    }

    /// The graph vertex where `cut` meets the circle.
    fn vertex(&self, cut: Cut) -> usize {
        self.verts[self.slot(cut)]
    }

    /// The arcs CCW from the vertex of `from` to that of `to`, taken forwards.
    fn ccw(&self, from: Cut, to: Cut) -> Vec<(usize, bool)> {
        let (mut i, end) = (self.slot(from), self.slot(to));
        let mut parts = Vec::new();
        while i != end {
            parts.push((self.arcs[i], true));
            i = (i + 1) % self.arcs.len();
        }
        parts
    }

    /// The arcs clockwise from the vertex of `from` to that of `to`, taken
    /// backwards.
    fn cw(&self, from: Cut, to: Cut) -> Vec<(usize, bool)> {
        let q = self.arcs.len();
        let (mut i, end) = (self.slot(from), self.slot(to));
        let mut parts = Vec::new();
        while i != end {
            let prev = (i + q - 1) % q;
            parts.push((self.arcs[prev], false));
            i = prev;
        }
        parts
    }
}

/// [`Layout::Rings`]: a central disc of `inner` sectors and an annulus of the
/// other cells, its cuts turned by [`annulus_offset`] away from the central ones.
fn rings_layout(g: &mut Graph, d: &Disc, inner: usize) -> Result<Vec<Vec<usize>>, SceneError> {
    let (c, radius, sl, n) = (d.centre, d.radius, d.sl, d.cells);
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
    let r1 = (inner as f64 * d.a0 / PI).sqrt();
    let min_size = r1.min(radius - r1);
    segment_at_most(
        sl,
        min_size,
        &format!("the central disc radius or the annulus width ({min_size:.4})"),
    )?;
    let offset = annulus_offset(inner, m);
    let circle = InnerCircle::new(g, d, r1, inner, m, offset);
    let mut rings = Vec::with_capacity(n);
    // Central cells.
    if inner == 1 {
        let all: Vec<(usize, bool)> = circle.arcs.iter().map(|&e| (e, true)).collect();
        rings.push(g.ring(&all));
    } else {
        let centre = g.vertex(c);
        let spokes: Vec<usize> = (0..inner)
            .map(|k| g.line(centre, circle.vertex(Cut::Central(k)), sl))
            .collect();
        for k in 0..inner {
            let next = (k + 1) % inner;
            let mut parts = vec![(spokes[k], true)];
            parts.extend(circle.ccw(Cut::Central(k), Cut::Central(next)));
            parts.push((spokes[next], false));
            rings.push(g.ring(&parts));
        }
    }
    // Annulus cells.
    let start = d.first_cut() + offset;
    let outer = g.rim(c, radius, start, m);
    let radial: Vec<usize> = (0..m)
        .map(|j| g.line(circle.vertex(Cut::Annulus(j)), outer[j], sl))
        .collect();
    let outer_arcs = g.rim_arcs(&outer, c, radius, start, sl);
    for j in 0..m {
        let mut parts = wedge(&radial, &outer_arcs, j);
        // Back along the inner circle, clockwise from cut j + 1 to cut j.
        parts.extend(circle.cw(Cut::Annulus((j + 1) % m), Cut::Annulus(j)));
        rings.push(g.ring(&parts));
    }
    Ok(rings)
}

/// [`Layout::Voronoi`]: the (relaxed) Voronoi regions of random seed points,
/// clipped to the disc; cells sharing a cut share its nodes.
fn voronoi_layout(
    g: &mut Graph,
    d: &Disc,
    seed: u64,
    relax: u32,
) -> Result<Vec<Vec<usize>>, SceneError> {
    let (c, radius, sl, n) = (d.centre, d.radius, d.sl, d.cells);
    let per_step = n as f64;
    if per_step * f64::from(relax) > MAX_LLOYD_WORK {
        let most = (MAX_LLOYD_WORK / per_step).floor();
        return Err(SceneError::at(
            "geometry.layout.relax",
            format!(
                "{relax} Lloyd steps for {n} cells is more than the layout computes (cells \u{d7} relax at most {MAX_LLOYD_WORK:.0e}, about a minute)"
            ),
        )
        .help(format!(
            "use relax {most} or fewer: the relaxation stops by itself once the layout has settled"
        )));
    }
    let cell_r = (d.a0 / PI).sqrt();
    segment_at_most(
        sl,
        cell_r,
        &format!("the radius of one cell's area ({cell_r:.4})"),
    )?;
    let t = voronoi::tiling(n, radius, seed, relax, d.rotation, sl)?;
    let verts: Vec<usize> = t.vertices.iter().map(|&v| g.vertex(c + v)).collect();
    // The edge of each cut, by its (smaller, larger) vertex pair, made once.
    let mut cuts: HashMap<(usize, usize), usize> = HashMap::new();
    let mut rings = Vec::with_capacity(t.cells.len());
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
    Ok(rings)
}
