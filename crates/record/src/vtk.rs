//! ParaView output: VTK XML PolyData (`.vtp`) per frame and a `.pvd` collection.
//!
//! [`VtkOutput`] writes into a folder:
//! - `walls.vtp`, once: the wall meshes (STL or procedural hopper) and the plane walls, each
//!   plane as the polygon where it cuts the domain box, as polygons with a `wall` cell array
//!   (0, 1, … in the order given);
//! - `particles_00000.vtp`, … one per frame: the particle centres as points (vertex cells)
//!   with point arrays `diameter` and `radius` (m), `phase`, `id`, `velocity` (m/s) and
//!   `angular_velocity` (rad/s; zeros when the run does not integrate rotation), rows in id
//!   order (as the snapshot CSVs);
//! - `particles.pvd`: the collection of the particle files with their simulated times,
//!   rewritten after each frame through a temporary file and a rename, so it always lists
//!   complete frames only;
//! - with walls that move ([`VtkOutput::with_moving_walls`]): `walls.vtp` holds the walls at
//!   rest only, and `walls_00000.vtp`, … the moving ones where each frame finds them (their
//!   `wall` cell array is the solver's wall number), collected in `walls.pvd` as the
//!   particles are. Open it in ParaView (and `walls.vtp` beside it); a Glyph filter
//!   with sphere glyphs scaled by `diameter` draws the particles to scale.
//!
//! Files are little-endian "appended raw" binary (the format ParaView's own writer uses by
//! default, less compression): an XML header with each array's offset, then the arrays'
//! bytes, each after a UInt64 byte count. Floats are written as Float64, bit for bit.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use polydem_core::MeshData;
use polydem_core::csv_schema::push_f64;
use polydem_core::observer::{FrameView, Observer, ObserverError};

use crate::observer::frame_table;

/// One array of a piece: a name, a VTK type, components and its little-endian bytes.
struct Array {
    name: &'static str,
    vtk_type: &'static str,
    components: usize,
    bytes: Vec<u8>,
}

fn f64s(name: &'static str, components: usize, v: impl Iterator<Item = f64>) -> Array {
    Array {
        name,
        vtk_type: "Float64",
        components,
        bytes: v.flat_map(f64::to_le_bytes).collect(),
    }
}

fn i64s(name: &'static str, v: impl Iterator<Item = i64>) -> Array {
    Array {
        name,
        vtk_type: "Int64",
        components: 1,
        bytes: v.flat_map(i64::to_le_bytes).collect(),
    }
}

/// A PolyData piece: points, point arrays, and vertex or polygon cells.
struct Piece {
    points: Array,
    point_data: Vec<Array>,
    cell_data: Vec<Array>,
    /// `Verts` or `Polys`, with connectivity and offsets.
    cells: (&'static str, Array, Array),
    n_points: usize,
    n_cells: usize,
}

fn write_piece(path: &Path, p: &Piece) -> std::io::Result<()> {
    let mut head = String::new();
    let mut offset = 0usize;
    // Sections in the order VTK's schema lists them; each array's bytes follow in the same order.
    let sections: [(&str, Vec<&Array>); 4] = [
        ("PointData", p.point_data.iter().collect()),
        ("CellData", p.cell_data.iter().collect()),
        ("Points", vec![&p.points]),
        (p.cells.0, vec![&p.cells.1, &p.cells.2]),
    ];
    let (nv, np) = if p.cells.0 == "Verts" {
        (p.n_cells, 0)
    } else {
        (0, p.n_cells)
    };
    head.push_str(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n  <PolyData>\n",
    );
    head.push_str(&format!(
        "    <Piece NumberOfPoints=\"{}\" NumberOfVerts=\"{nv}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"{np}\">\n",
        p.n_points
    ));
    let mut body: Vec<&Array> = Vec::new();
    for (name, arrays) in &sections {
        head.push_str(&format!("      <{name}>\n"));
        for a in arrays {
            head.push_str(&format!(
                "        <DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"appended\" offset=\"{offset}\"/>\n",
                a.vtk_type, a.name, a.components
            ));
            offset += 8 + a.bytes.len();
            body.push(a);
        }
        head.push_str(&format!("      </{name}>\n"));
    }
    head.push_str("    </Piece>\n  </PolyData>\n  <AppendedData encoding=\"raw\">\n   _");
    let mut w = BufWriter::new(File::create(path)?);
    w.write_all(head.as_bytes())?;
    for a in body {
        w.write_all(&(a.bytes.len() as u64).to_le_bytes())?;
        w.write_all(&a.bytes)?;
    }
    w.write_all(b"\n  </AppendedData>\n</VTKFile>\n")?;
    w.flush()
}

/// The polygon where the plane through `point` with normal `normal` cuts the box [lo, hi]
/// (3 to 6 vertices, in order around the normal), as a one-polygon mesh; None when the plane
/// misses the box.
pub fn plane_patch(
    point: [f64; 3],
    normal: [f64; 3],
    lo: [f64; 3],
    hi: [f64; 3],
) -> Option<MeshData> {
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let nn = dot(normal, normal).sqrt();
    if !(nn > 0.0) {
        return None;
    }
    let n = normal.map(|c| c / nn);
    let c = dot(n, point);
    let corner = |k: usize| [0, 1, 2].map(|a| if (k >> a) & 1 == 1 { hi[a] } else { lo[a] });
    let mut pts: Vec<[f64; 3]> = Vec::new();
    // The 12 edges: corners differing in one bit.
    for k in 0..8usize {
        for a in 0..3 {
            if (k >> a) & 1 == 1 {
                continue;
            }
            let (p, q) = (corner(k), corner(k | (1 << a)));
            let (dp, dq) = (dot(n, p) - c, dot(n, q) - c);
            if (dp <= 0.0 && dq >= 0.0) || (dp >= 0.0 && dq <= 0.0) {
                let t = if dp == dq { 0.0 } else { dp / (dp - dq) };
                let x = [0, 1, 2].map(|i| p[i] + t * (q[i] - p[i]));
                if !pts
                    .iter()
                    .any(|y| (0..3).all(|i| (y[i] - x[i]).abs() <= 1e-12 * (1.0 + x[i].abs())))
                {
                    pts.push(x);
                }
            }
        }
    }
    if pts.len() < 3 {
        return None;
    }
    // Order around the centroid in the plane's own axes.
    let m = pts.len() as f64;
    let ctr = [0, 1, 2].map(|i| pts.iter().map(|p| p[i]).sum::<f64>() / m);
    let helper = if n[0].abs() < 0.9 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let u = cross(n, helper);
    let v = cross(n, u);
    pts.sort_by(|a, b| {
        let ang = |p: &[f64; 3]| {
            let d = [0, 1, 2].map(|i| p[i] - ctr[i]);
            dot(d, v).atan2(dot(d, u))
        };
        ang(a).total_cmp(&ang(b))
    });
    let k = pts.len() as u32;
    Some(MeshData {
        vertices: pts,
        triangles: (1..k - 1).map(|j| [0, j, j + 1]).collect(),
    })
}

/// ParaView files of a run (see the module docs).
pub struct VtkOutput {
    dir: PathBuf,
    frames: Vec<(f64, String)>,
    /// The moving walls: the solver's wall number and the mesh at rest.
    moving: Vec<(u32, MeshData)>,
}

impl VtkOutput {
    /// Write into `dir` (created with its parents if missing), with `walls.vtp` holding
    /// `walls` (one `wall` id per mesh) when there are any.
    ///
    /// # Errors
    /// The folder or a file cannot be written.
    pub fn create(dir: &Path, walls: &[MeshData]) -> std::io::Result<Self> {
        std::fs::create_dir_all(dir)?;
        if !walls.is_empty() {
            write_walls(&dir.join("walls.vtp"), walls)?;
        }
        let out = VtkOutput {
            dir: dir.to_owned(),
            frames: Vec::new(),
            moving: Vec::new(),
        };
        out.write_pvd()?;
        Ok(out)
    }

    /// Continue in `dir` after the frames `frames` (time, file name), as
    /// [`VtkOutput::frame_list`] gave them; later frames are written anew.
    ///
    /// # Errors
    /// The collection cannot be rewritten.
    pub fn resume(dir: &Path, frames: Vec<(f64, String)>) -> std::io::Result<Self> {
        let out = VtkOutput {
            dir: dir.to_owned(),
            frames,
            moving: Vec::new(),
        };
        out.write_pvd()?;
        Ok(out)
    }

    /// Write the walls `moving` (the solver's wall number and the mesh at rest) per frame,
    /// where the frame finds them, into `walls_NNNNN.vtp` and `walls.pvd` (the frames so far
    /// are listed there too: a resumed run's earlier files were written by the same rule).
    ///
    /// # Errors
    /// The collection cannot be written.
    pub fn with_moving_walls(mut self, moving: Vec<(u32, MeshData)>) -> std::io::Result<Self> {
        self.moving = moving;
        if !self.moving.is_empty() {
            self.write_walls_pvd()?;
        }
        Ok(self)
    }

    fn write_walls_pvd(&self) -> std::io::Result<()> {
        let files: Vec<(f64, String)> = self
            .frames
            .iter()
            .enumerate()
            .map(|(k, (t, _))| (*t, wall_file(k)))
            .collect();
        write_collection(&self.dir, "walls.pvd", &files)
    }

    /// Frames written so far.
    pub fn frames(&self) -> usize {
        self.frames.len()
    }

    /// The frames written so far: time and file name.
    pub fn frame_list(&self) -> &[(f64, String)] {
        &self.frames
    }

    fn write_pvd(&self) -> std::io::Result<()> {
        write_collection(&self.dir, "particles.pvd", &self.frames)
    }
}

/// The moving walls' file of frame `k`.
fn wall_file(k: usize) -> String {
    format!("walls_{k:05}.vtp")
}

/// A `.pvd` collection `name` in `dir` of `frames` (time, file), through a temporary file
/// and a rename.
fn write_collection(dir: &Path, name: &str, frames: &[(f64, String)]) -> std::io::Result<()> {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n  <Collection>\n",
    );
    for (t, f) in frames {
        let mut ts = Vec::new();
        push_f64(&mut ts, *t);
        s.push_str(&format!(
            "    <DataSet timestep=\"{}\" group=\"\" part=\"0\" file=\"{f}\"/>\n",
            String::from_utf8_lossy(&ts)
        ));
    }
    s.push_str("  </Collection>\n</VTKFile>\n");
    let tmp = dir.join(format!("{name}.tmp"));
    std::fs::write(&tmp, s)?;
    std::fs::rename(&tmp, dir.join(name))
}

fn write_walls(path: &Path, walls: &[MeshData]) -> std::io::Result<()> {
    let numbered: Vec<(i64, &MeshData)> = walls
        .iter()
        .enumerate()
        .map(|(w, m)| (w as i64, m))
        .collect();
    write_numbered_walls(path, &numbered)
}

fn write_numbered_walls(path: &Path, walls: &[(i64, &MeshData)]) -> std::io::Result<()> {
    let mut pts = Vec::new();
    let mut conn = Vec::new();
    let mut offs = Vec::new();
    let mut wall = Vec::new();
    for (w, m) in walls {
        let base = (pts.len() / 3) as i64;
        for v in &m.vertices {
            pts.extend_from_slice(v);
        }
        for t in &m.triangles {
            conn.extend(t.iter().map(|&k| base + i64::from(k)));
            offs.push(conn.len() as i64);
            wall.push(*w);
        }
    }
    let n_points = pts.len() / 3;
    let n_cells = offs.len();
    write_piece(
        path,
        &Piece {
            points: f64s("Points", 3, pts.into_iter()),
            point_data: Vec::new(),
            cell_data: vec![i64s("wall", wall.into_iter())],
            cells: (
                "Polys",
                i64s("connectivity", conn.into_iter()),
                i64s("offsets", offs.into_iter()),
            ),
            n_points,
            n_cells,
        },
    )
}

impl Observer for VtkOutput {
    fn on_frame(&mut self, frame: &FrameView<'_>) -> Result<(), ObserverError> {
        let t = frame_table(frame);
        let n = t.len();
        let name = format!("particles_{:05}.vtp", self.frames.len());
        let xyz = |a: &[f64], b: &[f64], c: &[f64]| {
            (0..n)
                .flat_map(move |k| [a[k], b[k], c[k]])
                .collect::<Vec<f64>>()
        };
        let spin = match &t.spin {
            Some(w) => xyz(&w[0], &w[1], &w[2]),
            None => vec![0.0; 3 * n],
        };
        let piece = Piece {
            points: f64s("Points", 3, xyz(&t.x, &t.y, &t.z).into_iter()),
            point_data: vec![
                f64s("diameter", 1, t.d.iter().copied()),
                f64s("radius", 1, t.d.iter().map(|d| 0.5 * d)),
                i64s("phase", t.phase.iter().map(|&p| i64::from(p))),
                i64s("id", t.id.iter().map(|&i| i as i64)),
                f64s("velocity", 3, xyz(&t.vx, &t.vy, &t.vz).into_iter()),
                f64s("angular_velocity", 3, spin.into_iter()),
            ],
            cell_data: Vec::new(),
            cells: (
                "Verts",
                i64s("connectivity", 0..n as i64),
                i64s("offsets", 1..=n as i64),
            ),
            n_points: n,
            n_cells: n,
        };
        write_piece(&self.dir.join(&name), &piece)?;
        if !self.moving.is_empty() {
            // The moving walls where this frame finds them (at rest when it names none).
            let placed: Vec<(i64, MeshData)> = self
                .moving
                .iter()
                .map(|(w, m)| {
                    let mut m = m.clone();
                    if let Some(f) = frame.walls.iter().find(|f| f.wall == *w) {
                        for v in &mut m.vertices {
                            *v = f.apply(*v);
                        }
                    }
                    (i64::from(*w), m)
                })
                .collect();
            let refs: Vec<(i64, &MeshData)> = placed.iter().map(|(w, m)| (*w, m)).collect();
            write_numbered_walls(&self.dir.join(wall_file(self.frames.len())), &refs)?;
        }
        self.frames.push((frame.time, name));
        self.write_pvd()?;
        if !self.moving.is_empty() {
            self.write_walls_pvd()?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_horizontal_plane_cuts_the_box_in_its_four_corners() {
        let m = plane_patch([0.0, 0.0, 0.5], [0.0, 0.0, 1.0], [0.0; 3], [1.0, 2.0, 3.0]).unwrap();
        assert_eq!(m.vertices.len(), 4);
        assert!(m.vertices.iter().all(|v| v[2] == 0.5));
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3]]);
        // Area of the fan = 1 × 2.
        let area: f64 = m
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|k| m.vertices[k as usize]);
                0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])).abs()
            })
            .sum();
        assert!((area - 2.0).abs() < 1e-12, "{area}");
        // A plane through the box's diagonal corner region: a triangle; one outside: none.
        let tri = plane_patch([1.0, 0.0, 0.0], [1.0, 1.0, 1.0], [0.0; 3], [1.0; 3]).unwrap();
        assert_eq!(tri.vertices.len(), 3);
        assert!(plane_patch([0.0, 0.0, 5.0], [0.0, 0.0, 1.0], [0.0; 3], [1.0; 3]).is_none());
    }
}
