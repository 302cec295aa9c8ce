//! The friction operator M of the dissipation function W (Eq. 1, docs/model.md
//! section 2), as 2x2 blocks per segment.

use super::geometry::SegmentGeometry;
use super::mesh::{NO_CELL, Topology};
use super::params::CellParams;
use glam::{DMat2, DVec2};

/// Friction coefficients of one segment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SegmentFriction {
    /// Friction along the segment.
    pub eta_par: f64,
    /// Friction across the segment.
    pub eta_perp: f64,
    /// Internal viscosity.
    pub mu: f64,
}

/// Friction coefficients of every segment (see [`friction_of`]).
pub fn segment_friction(topo: &Topology, params: &[CellParams], out: &mut Vec<SegmentFriction>) {
    out.clear();
    out.extend(
        topo.segment_cells
            .iter()
            .map(|&cells| friction_of(cells, params)),
    );
}

/// Friction coefficients of a segment between `cells`: those of its cell, or
/// the mean of its two cells' for a shared segment.
pub fn friction_of([c0, c1]: [u32; 2], params: &[CellParams]) -> SegmentFriction {
    let p0 = &params[c0 as usize];
    if c1 == NO_CELL {
        SegmentFriction {
            eta_par: p0.eta_par,
            eta_perp: p0.eta_perp,
            mu: p0.mu,
        }
    } else {
        let p1 = &params[c1 as usize];
        SegmentFriction {
            eta_par: 0.5 * (p0.eta_par + p1.eta_par),
            eta_perp: 0.5 * (p0.eta_perp + p1.eta_perp),
            mu: 0.5 * (p0.mu + p1.mu),
        }
    }
}

/// The two distinct blocks a segment adds to M: `diag` to both of its nodes'
/// diagonal blocks, `off` to the block that couples them (symmetric).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrictionBlocks {
    /// l E / 3 + (mu / l) t t^T.
    pub diag: DMat2,
    /// l E / 6 - (mu / l) t t^T.
    pub off: DMat2,
}

/// Friction blocks of a segment of length `l` and unit tangent `t`.
pub fn segment_blocks(l: f64, t: DVec2, f: &SegmentFriction) -> FrictionBlocks {
    let n = t.perp();
    let tt = outer(t, t);
    let e = f.eta_par * tt + f.eta_perp * outer(n, n);
    let visc = (f.mu / l) * tt;
    FrictionBlocks {
        diag: (l / 3.0) * e + visc,
        off: (l / 6.0) * e - visc,
    }
}

/// The blocks of every segment.
pub fn all_blocks(
    segs: &SegmentGeometry,
    friction: &[SegmentFriction],
    out: &mut Vec<FrictionBlocks>,
) {
    out.clear();
    out.extend(
        friction
            .iter()
            .enumerate()
            .map(|(s, f)| segment_blocks(segs.length[s], segs.tangent[s], f)),
    );
}

/// Friction force -M v on every node, for velocities `v` (tests, observables).
pub fn friction_force(topo: &Topology, blocks: &[FrictionBlocks], v: &[DVec2], out: &mut [DVec2]) {
    out.iter_mut().for_each(|f| *f = DVec2::ZERO);
    for (s, &[a, b]) in topo.segments.iter().enumerate() {
        let (a, b) = (a as usize, b as usize);
        let FrictionBlocks { diag, off } = blocks[s];
        out[a] -= diag * v[a] + off * v[b];
        out[b] -= diag * v[b] + off * v[a];
    }
}

fn outer(a: DVec2, b: DVec2) -> DMat2 {
    DMat2::from_cols(a * b.x, a * b.y)
}
