//! ParaView output: one VTK XML PolyData file (`.vtp`) per sample, with the
//! cells as polygons, per-segment tension and per-node velocity, and a `.pvd`
//! collection indexing them by time (ParaView opens it as an animation).

use crate::physics::packed::Packed;
use glam::DVec2;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The `.vtp` text of one state. Points are the nodes (z = 0); `Polys` holds
/// one polygon per cell (its CCW ring) with `cell_id` and `area` cell data;
/// `Lines` holds one line per segment with `tension` and `shared` cell data;
/// `velocity` is point data (zero when `vel` is shorter than the node list).
pub fn vtp(packed: &Packed, vel: &[DVec2], cell_ids: &[u32]) -> String {
    let n = packed.pos.len();
    let cells = packed.topo.cell_count();
    let segs = packed.topo.segments.len();
    let mut s = String::new();
    s += "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\">\n<PolyData>\n";
    let _ = writeln!(
        s,
        "<Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"0\" NumberOfLines=\"{segs}\" NumberOfStrips=\"0\" NumberOfPolys=\"{cells}\">"
    );
    s += "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for p in &packed.pos {
        let _ = writeln!(s, "{} {} 0", p.x, p.y);
    }
    s += "</DataArray>\n</Points>\n";
    s += "<PointData Vectors=\"velocity\">\n<DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for i in 0..n {
        let v = vel.get(i).copied().unwrap_or(DVec2::ZERO);
        let _ = writeln!(s, "{} {} 0", v.x, v.y);
    }
    s += "</DataArray>\n</PointData>\n";
    // VTK orders cell data as verts, lines, polys, strips: lines first.
    s += "<CellData Scalars=\"tension\">\n";
    s += "<DataArray type=\"Float64\" Name=\"tension\" format=\"ascii\">\n";
    for k in 0..segs {
        let _ = writeln!(s, "{}", packed.gamma.get(k).copied().unwrap_or(f64::NAN));
    }
    for _ in 0..cells {
        s += "NaN\n";
    }
    s += "</DataArray>\n<DataArray type=\"Int32\" Name=\"cell_id\" format=\"ascii\">\n";
    for _ in 0..segs {
        s += "-1\n";
    }
    for c in 0..cells {
        let _ = writeln!(s, "{}", cell_ids.get(c).copied().unwrap_or(c as u32));
    }
    s += "</DataArray>\n<DataArray type=\"Int32\" Name=\"shared\" format=\"ascii\">\n";
    for k in 0..segs {
        let _ = writeln!(s, "{}", i32::from(packed.topo.is_shared(k)));
    }
    for _ in 0..cells {
        s += "-1\n";
    }
    s += "</DataArray>\n</CellData>\n";
    s += "<Lines>\n<DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">\n";
    for [a, b] in &packed.topo.segments {
        let _ = writeln!(s, "{a} {b}");
    }
    s += "</DataArray>\n<DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">\n";
    for k in 0..segs {
        let _ = writeln!(s, "{}", 2 * (k + 1));
    }
    s += "</DataArray>\n</Lines>\n";
    s += "<Polys>\n<DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">\n";
    for c in 0..cells {
        let ring: Vec<String> = packed.topo.ring(c).iter().map(|i| i.to_string()).collect();
        s += &ring.join(" ");
        s += "\n";
    }
    s += "</DataArray>\n<DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">\n";
    let mut off = 0;
    for c in 0..cells {
        off += packed.topo.ring(c).len();
        let _ = writeln!(s, "{off}");
    }
    s += "</DataArray>\n</Polys>\n</Piece>\n</PolyData>\n</VTKFile>\n";
    s
}

/// The `.pvd` collection of `(time, file name)` entries.
pub fn pvd(entries: &[(f64, String)]) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n<Collection>\n",
    );
    for (t, file) in entries {
        let _ = writeln!(
            s,
            "<DataSet timestep=\"{t}\" group=\"\" part=\"0\" file=\"{file}\"/>"
        );
    }
    s += "</Collection>\n</VTKFile>\n";
    s
}

/// Writes `state_NNNNN.vtp` per sample into a folder and keeps `states.pvd`
/// up to date.
pub struct VtkWriter {
    dir: PathBuf,
    entries: Vec<(f64, String)>,
}

impl VtkWriter {
    /// A writer into `dir` (created).
    pub fn create(dir: &Path) -> std::io::Result<Self> {
        std::fs::create_dir_all(dir)?;
        Ok(Self {
            dir: dir.to_path_buf(),
            entries: vec![],
        })
    }

    /// Number of samples written.
    pub fn written(&self) -> usize {
        self.entries.len()
    }

    /// Writes one sample at time `t` and rewrites the index.
    pub fn write(
        &mut self,
        t: f64,
        packed: &Packed,
        vel: &[DVec2],
        cell_ids: &[u32],
    ) -> std::io::Result<()> {
        let name = format!("state_{:05}.vtp", self.entries.len());
        std::fs::write(self.dir.join(&name), vtp(packed, vel, cell_ids))?;
        self.entries.push((t, name));
        std::fs::write(self.dir.join("states.pvd"), pvd(&self.entries))
    }
}
