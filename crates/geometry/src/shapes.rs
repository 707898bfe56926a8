//! Procedural shapes: an axis-aligned box and an MFiX-style hopper.

use crate::{GeometryError, MeshData};

/// An axis-aligned box as 12 triangles over 8 shared vertices.
///
/// The corners may be given in any order per axis (the box spans `min..max` of `lo` and `hi`
/// per component). With `inward_normals` the normals point into the box (a container, the MFiX
/// convention for walls: normals into the fluid); otherwise out of it (a solid obstacle).
/// A box with zero extent along an axis gives degenerate triangles, which
/// [`WallMesh::new`](crate::WallMesh::new) rejects.
pub fn box_mesh(lo: [f64; 3], hi: [f64; 3], inward_normals: bool) -> MeshData {
    let l = [lo[0].min(hi[0]), lo[1].min(hi[1]), lo[2].min(hi[2])];
    let h = [lo[0].max(hi[0]), lo[1].max(hi[1]), lo[2].max(hi[2])];
    // Vertex k has x = h if bit 0, y = h if bit 1, z = h if bit 2.
    let vertices = (0..8u32)
        .map(|k| {
            [
                if k & 1 == 0 { l[0] } else { h[0] },
                if k & 2 == 0 { l[1] } else { h[1] },
                if k & 4 == 0 { l[2] } else { h[2] },
            ]
        })
        .collect();
    // Outward-wound quads (counter-clockwise seen from outside), split along one diagonal.
    let quads: [[u32; 4]; 6] = [
        [0, 4, 6, 2], // x = lo
        [1, 3, 7, 5], // x = hi
        [0, 1, 5, 4], // y = lo
        [2, 6, 7, 3], // y = hi
        [0, 2, 3, 1], // z = lo
        [4, 5, 7, 6], // z = hi
    ];
    let mut triangles = Vec::with_capacity(12);
    for q in quads {
        for t in [[q[0], q[1], q[2]], [q[0], q[2], q[3]]] {
            triangles.push(if inward_normals {
                [t[0], t[2], t[1]]
            } else {
                t
            });
        }
    }
    MeshData {
        vertices,
        triangles,
    }
}

/// A closed drum: a cylinder of `radius` and `length` about the axis parallel to y through
/// `center`, its curved shell a regular `segments`-gon (circumradius `radius`), both ends
/// capped by fans, normals inward (particles live inside). Shell quads are split along one
/// diagonal; the caps' centres are vertices.
pub fn drum(center: [f64; 3], radius: f64, length: f64, segments: u32) -> MeshData {
    let n = segments.max(3);
    let (y0, y1) = (center[1] - 0.5 * length, center[1] + 0.5 * length);
    let mut vertices = Vec::with_capacity(2 * n as usize + 2);
    for y in [y0, y1] {
        for k in 0..n {
            let a = std::f64::consts::TAU * f64::from(k) / f64::from(n);
            vertices.push([
                center[0] + radius * a.cos(),
                y,
                center[2] + radius * a.sin(),
            ]);
        }
    }
    let (c0, c1) = (2 * n, 2 * n + 1);
    vertices.push([center[0], y0, center[2]]);
    vertices.push([center[0], y1, center[2]]);
    let mut triangles = Vec::with_capacity(4 * n as usize);
    for k in 0..n {
        let k1 = (k + 1) % n;
        let (a0, b0, a1, b1) = (k, k1, n + k, n + k1);
        // Shell (inward: (b0 − a0) × (b1 − a0) points to the axis), then the caps: +y at
        // the low end, −y at the high end.
        triangles.push([a0, b0, b1]);
        triangles.push([a0, b1, a1]);
        triangles.push([c0, b0, a0]);
        triangles.push([c1, a1, b1]);
    }
    MeshData {
        vertices,
        triangles,
    }
}

/// The drum of `data/scenes/rotating_drum.toml` (`data/geometry/drum.stl`, see
/// `examples/gen_drum.rs`): centre, radius, length (m) and shell segments.
pub const POLYDEM_DRUM: ([f64; 3], f64, f64, u32) = ([0.0, 0.0, 0.0], 0.05, 0.03, 60);

/// Solid name written into `data/geometry/drum.stl`.
pub const POLYDEM_DRUM_STL_NAME: &str =
    "polydem drum, radius 50 mm, length 30 mm, axis y through the origin, 60-gon, inward normals";

/// Solid name written into `data/geometry/hopper.stl` (see `examples/gen_hopper.rs`).
pub const MFIX_HOPPER_STL_NAME: &str =
    "polydem hopper, MFiX hopper_massinflow_psd dimensions, 52-gon, inward normals";

/// The plain parameters of a hopper: a vertical cylinder on top of a cone (frustum) on top of an
/// outlet tube, all coaxial along `y`, each a prism or frustum of the same regular polygon.
/// Units: metres and radians. Check and freeze them with [`HopperParams::new`].
///
/// ```text
///   y_top          ┌──────────┐   cylinder_radius
///                  │          │
///   y_cone_top     └┐        ┌┘
///                    \      /     cone
///   y_cone_bottom     └┐  ┌┘      orifice_radius
///   y_outlet_bottom    └──┘       outlet tube (absent when y_outlet_bottom == y_cone_bottom)
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct HopperSpec {
    /// x of the vertical axis.
    pub axis_x: f64,
    /// z of the vertical axis.
    pub axis_z: f64,
    /// Circumradius of the cylinder's polygon (vertices lie on this circle).
    pub cylinder_radius: f64,
    /// Circumradius of the orifice (bottom of the cone, and the outlet tube).
    pub orifice_radius: f64,
    /// Bottom of the outlet tube; equal to `y_cone_bottom` for no tube.
    pub y_outlet_bottom: f64,
    /// Bottom of the cone (the orifice plane).
    pub y_cone_bottom: f64,
    /// Top of the cone = bottom of the cylinder.
    pub y_cone_top: f64,
    /// Top of the cylinder.
    pub y_top: f64,
    /// Sides of the regular polygon used for every ring (≥ 3).
    pub segments: u32,
    /// Angle of vertex 0 from the +x axis, turning towards +z (rad).
    pub angle_offset: f64,
    /// Rings of quads the cylinder is split into along `y` (≥ 1); only the triangle count changes.
    pub cylinder_bands: u32,
    /// Rings of quads the cone is split into (≥ 1).
    pub cone_bands: u32,
    /// Rings of quads the outlet tube is split into (≥ 1; unused without a tube).
    pub outlet_bands: u32,
    /// Leave the top open (no lid), as MFiX's hopper.stl.
    pub open_top: bool,
    /// Leave the bottom open (no floor), as MFiX's hopper.stl.
    pub open_bottom: bool,
    /// Normals point into the hopper (MFiX's convention: into the fluid).
    pub inward_normals: bool,
}

impl HopperSpec {
    /// The MFiX `hopper_massinflow_psd` tutorial's hopper (mfix-semantics §6.2): axis at
    /// x = z = 0.0625 m, cylinder R = 62.5 mm from y = 0.035 to 0.16 m, cone down to the
    /// R = 12.5 mm orifice at y = 0, tube to y = −0.013 m; open top and bottom; inward normals.
    ///
    /// Polygons: one regular **52-gon** throughout, vertex 0 on +x, so the cylinder touches the
    /// bounding box [0, 0.125]² along vertex lines exactly like MFiX's. MFiX's file uses the
    /// 52-gon for the cylinder and cone but a 10-gon for the tube (with a 52→10 fan band in the
    /// cone); we keep one polygon so that every part is an exact prism or frustum of a regular
    /// n-gon (closed-form volume, planar quads). The tube's cross-section is then 6.6 % larger
    /// than MFiX's (area factor 0.9976 vs 0.9355 of the circle; +4.0e-7 m³), and with MFiX's fan
    /// band that makes our capped volume 1.71372e-3 m³, 0.031 % above MFiX's 1.71319e-3 m³.
    /// Bands: 8 on the cylinder and 4 on the cone (MFiX's ring heights), 1 on the tube.
    pub fn mfix_tutorial() -> Self {
        Self {
            axis_x: 0.0625,
            axis_z: 0.0625,
            cylinder_radius: 0.0625,
            orifice_radius: 0.0125,
            y_outlet_bottom: -0.013,
            y_cone_bottom: 0.0,
            y_cone_top: 0.035,
            y_top: 0.16,
            segments: 52,
            angle_offset: 0.0,
            cylinder_bands: 8,
            cone_bands: 4,
            outlet_bands: 1,
            open_top: true,
            open_bottom: true,
            inward_normals: true,
        }
    }
}

impl HopperSpec {
    /// polydem's flat-bottomed silo (`data/geometry/silo.stl`, the Beverloo discharge scene
    /// `data/scenes/silo_discharge.toml`): axis along y at x = z = 0.025 m, a regular 32-gon of
    /// circumradius 25 mm up to y = 0.09 m, a floor at y = 0 (a "cone" 0.1 mm high, 0.4°)
    /// around a central orifice of circumradius 10 mm (equal-area diameter 19.936 mm), no
    /// outlet tube; open top and bottom; inward normals.
    pub fn polydem_silo() -> Self {
        Self {
            axis_x: 0.025,
            axis_z: 0.025,
            cylinder_radius: 0.025,
            orifice_radius: 0.01,
            y_outlet_bottom: 0.0,
            y_cone_bottom: 0.0,
            y_cone_top: 1e-4,
            y_top: 0.09,
            segments: 32,
            angle_offset: 0.0,
            cylinder_bands: 4,
            cone_bands: 1,
            outlet_bands: 1,
            open_top: true,
            open_bottom: true,
            inward_normals: true,
        }
    }
}

/// Validated hopper parameters (see [`HopperSpec`] for their meaning); build with
/// [`HopperParams::new`] or [`HopperParams::mfix_tutorial`], mesh with [`hopper`].
#[derive(Debug, Clone, PartialEq)]
pub struct HopperParams {
    spec: HopperSpec,
}

impl HopperParams {
    /// Check a spec: all lengths finite; `0 < orifice_radius ≤ cylinder_radius`;
    /// `y_outlet_bottom ≤ y_cone_bottom < y_cone_top < y_top`; `segments ≥ 3`; bands ≥ 1.
    ///
    /// # Errors
    /// [`GeometryError::InvalidParameter`] naming the first field that breaks a rule.
    pub fn new(spec: HopperSpec) -> Result<Self, GeometryError> {
        let bad = |name: &'static str, value: f64, reason: &'static str| {
            Err(GeometryError::InvalidParameter {
                name,
                value,
                reason,
            })
        };
        let s = &spec;
        for (name, v) in [
            ("axis_x", s.axis_x),
            ("axis_z", s.axis_z),
            ("cylinder_radius", s.cylinder_radius),
            ("orifice_radius", s.orifice_radius),
            ("y_outlet_bottom", s.y_outlet_bottom),
            ("y_cone_bottom", s.y_cone_bottom),
            ("y_cone_top", s.y_cone_top),
            ("y_top", s.y_top),
            ("angle_offset", s.angle_offset),
        ] {
            if !v.is_finite() {
                return bad(name, v, "must be finite");
            }
        }
        if s.orifice_radius <= 0.0 {
            return bad("orifice_radius", s.orifice_radius, "must be > 0");
        }
        if s.cylinder_radius < s.orifice_radius {
            return bad(
                "cylinder_radius",
                s.cylinder_radius,
                "must be >= orifice_radius",
            );
        }
        if s.y_outlet_bottom > s.y_cone_bottom {
            return bad(
                "y_outlet_bottom",
                s.y_outlet_bottom,
                "must be <= y_cone_bottom",
            );
        }
        if s.y_cone_top <= s.y_cone_bottom {
            return bad("y_cone_top", s.y_cone_top, "must be > y_cone_bottom");
        }
        if s.y_top <= s.y_cone_top {
            return bad("y_top", s.y_top, "must be > y_cone_top");
        }
        if s.segments < 3 {
            return bad("segments", f64::from(s.segments), "must be >= 3");
        }
        for (name, v) in [
            ("cylinder_bands", s.cylinder_bands),
            ("cone_bands", s.cone_bands),
            ("outlet_bands", s.outlet_bands),
        ] {
            if v == 0 {
                return bad(name, 0.0, "must be >= 1");
            }
        }
        // Keep vertex and triangle counts within u32 (2·n·bands + 2·n + 2 each).
        let rings =
            u64::from(s.cylinder_bands) + u64::from(s.cone_bands) + u64::from(s.outlet_bands) + 1;
        if u64::from(s.segments) * (2 * rings + 2) > u64::from(u32::MAX) {
            return bad(
                "segments",
                f64::from(s.segments),
                "too many triangles for 32-bit indices",
            );
        }
        Ok(Self { spec })
    }

    /// [`HopperSpec::mfix_tutorial`], validated.
    pub fn mfix_tutorial() -> Self {
        Self {
            spec: HopperSpec::mfix_tutorial(),
        }
    }

    /// The parameters.
    pub fn spec(&self) -> &HopperSpec {
        &self.spec
    }

    /// Exact volume (m³) of the polygonal solid [`hopper`] meshes (caps included): prisms
    /// `A(r)·h` and a frustum `h/3·(A₁ + A₂ + √(A₁A₂))` with the regular n-gon area
    /// `A(r) = n/2·r²·sin(2π/n)`.
    pub fn polygonal_volume(&self) -> f64 {
        let s = &self.spec;
        let n = f64::from(s.segments);
        let area = |r: f64| 0.5 * n * r * r * libm::sin(std::f64::consts::TAU / n);
        let a1 = area(s.orifice_radius);
        let a2 = area(s.cylinder_radius);
        a1 * (s.y_cone_bottom - s.y_outlet_bottom)
            + (s.y_cone_top - s.y_cone_bottom) / 3.0 * (a1 + a2 + (a1 * a2).sqrt())
            + a2 * (s.y_top - s.y_cone_top)
    }
}

/// Mesh a hopper (see [`HopperSpec`]).
///
/// Layout: rings of `segments` vertices from the bottom up (tube bottom, tube band rings, orifice,
/// cone band rings, cone top, cylinder band rings, top), then the centre vertices of closed
/// ends. Ring vertex `j` sits at angle `angle_offset + 2πj/n` (from +x towards +z) on the ring's
/// circumcircle. Each band of quads is split along the diagonal from `(ring i, j)` to
/// `(ring i+1, j+1)`; closed ends are fans from the centre. Sines and cosines come from `libm`,
/// so the vertices (and the STL files written from them) are identical on every platform.
pub fn hopper(p: &HopperParams) -> MeshData {
    let s = &p.spec;
    let n = s.segments;
    let r_at = |y: f64| {
        if y <= s.y_cone_bottom {
            s.orifice_radius
        } else if y >= s.y_cone_top {
            s.cylinder_radius
        } else {
            let f = (y - s.y_cone_bottom) / (s.y_cone_top - s.y_cone_bottom);
            s.orifice_radius + f * (s.cylinder_radius - s.orifice_radius)
        }
    };
    // Ring heights, bottom up, with exact end points.
    let mut ys = Vec::new();
    let mut push_span = |y0: f64, y1: f64, bands: u32, include_start: bool| {
        for k in u32::from(!include_start)..=bands {
            let y = if k == bands {
                y1
            } else {
                y0 + (y1 - y0) * f64::from(k) / f64::from(bands)
            };
            ys.push(y);
        }
    };
    let has_tube = s.y_outlet_bottom < s.y_cone_bottom;
    if has_tube {
        push_span(s.y_outlet_bottom, s.y_cone_bottom, s.outlet_bands, true);
    }
    push_span(s.y_cone_bottom, s.y_cone_top, s.cone_bands, !has_tube);
    push_span(s.y_cone_top, s.y_top, s.cylinder_bands, false);

    let (cosines, sines): (Vec<f64>, Vec<f64>) = (0..n)
        .map(|j| {
            let a = s.angle_offset + std::f64::consts::TAU * f64::from(j) / f64::from(n);
            (libm::cos(a), libm::sin(a))
        })
        .unzip();
    let mut vertices = Vec::with_capacity(ys.len() * n as usize + 2);
    for &y in &ys {
        let r = r_at(y);
        for j in 0..n as usize {
            vertices.push([s.axis_x + r * cosines[j], y, s.axis_z + r * sines[j]]);
        }
    }
    let id = |ring: usize, j: u32| ring as u32 * n + (j % n);
    let mut triangles = Vec::new();
    // With angles increasing from +x towards +z, (a_j, a_j+1, b_j+1) has an inward normal.
    for ring in 0..ys.len() - 1 {
        for j in 0..n {
            let (a0, a1) = (id(ring, j), id(ring, j + 1));
            let (b0, b1) = (id(ring + 1, j), id(ring + 1, j + 1));
            triangles.push([a0, a1, b1]);
            triangles.push([a0, b1, b0]);
        }
    }
    let last = ys.len() - 1;
    if !s.open_bottom {
        let c = vertices.len() as u32;
        vertices.push([s.axis_x, ys[0], s.axis_z]);
        for j in 0..n {
            // Inward = +y at the bottom.
            triangles.push([c, id(0, j + 1), id(0, j)]);
        }
    }
    if !s.open_top {
        let c = vertices.len() as u32;
        vertices.push([s.axis_x, ys[last], s.axis_z]);
        for j in 0..n {
            triangles.push([c, id(last, j), id(last, j + 1)]);
        }
    }
    if !s.inward_normals {
        for t in &mut triangles {
            t.swap(1, 2);
        }
    }
    MeshData {
        vertices,
        triangles,
    }
}
