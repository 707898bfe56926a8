//! Mass inlets: each (MI BC, phase) carrying solids as a scene `[[inlet]]`, on the STL's
//! opening in the BC's plane (its true area) or on the BC rectangle.

use polydem_geometry::WallMesh;
use polydem_scene::schema::{InletSpec, ShapeKw};

use super::Noted;
use super::context::{AXES, Corners, Ctx, in_plane_axes};
use super::domain::DomainBox;
use super::geometry::Walls;
use crate::DeckError;

/// One (mass inlet, phase) that carries solids.
pub(super) struct InletPhase {
    pub(super) bc: u32,
    pub(super) m: u32,
    /// The axis normal to the inlet's face.
    pub(super) axis: usize,
    /// +1 on a low face (into the domain along +axis), −1 on a high face.
    pub(super) sign: f64,
    /// The face's coordinate on `axis`.
    pub(super) at: f64,
    pub(super) box_: Corners,
}

/// The opening of `wall` in the plane `axis = c` inside [lo, hi]: (area, centroid,
/// inscribed radius about the centroid).
fn opening(
    wall: &WallMesh,
    axis: usize,
    c: f64,
    lo: [f64; 3],
    hi: [f64; 3],
    tol: f64,
) -> Option<(f64, [f64; 3], f64)> {
    let verts = &wall.mesh_data().vertices;
    let diag = wall.diagnostics();
    for lp in &diag.boundary_loops {
        let pts: Vec<[f64; 3]> = lp.vertices.iter().map(|&v| verts[v as usize]).collect();
        let in_plane = pts.iter().all(|p| (p[axis] - c).abs() <= tol);
        let in_box = pts
            .iter()
            .all(|p| (0..3).all(|a| a == axis || (p[a] >= lo[a] - tol && p[a] <= hi[a] + tol)));
        if !(in_plane && in_box) || pts.len() < 3 {
            continue;
        }
        let n = pts.len() as f64;
        let mut cen = [0.0; 3];
        for p in &pts {
            for a in 0..3 {
                cen[a] += p[a] / n;
            }
        }
        cen[axis] = c;
        let (u, w) = in_plane_axes(axis);
        let mut r = f64::INFINITY;
        for k in 0..pts.len() {
            let (p, q) = (pts[k], pts[(k + 1) % pts.len()]);
            let (px, py, qx, qy) = (p[u] - cen[u], p[w] - cen[w], q[u] - cen[u], q[w] - cen[w]);
            let (dx, dy) = (qx - px, qy - py);
            let l2 = dx * dx + dy * dy;
            let t = if l2 > 0.0 {
                (-(px * dx + py * dy) / l2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let (ex, ey) = (px + t * dx, py + t * dy);
            r = r.min((ex * ex + ey * ey).sqrt());
        }
        return Some((lp.cap_area, cen, r));
    }
    None
}

/// The scene's `[[inlet]]` of each (mass inlet, phase).
pub(super) fn section(
    cx: &Ctx,
    inlet_phases: &[InletPhase],
    domain: &DomainBox,
    walls: &Walls,
) -> Result<Noted<Vec<InletSpec>>, DeckError> {
    let wall = walls.wall.as_ref();
    let mut notes = Vec::new();
    let mut inlets = Vec::new();
    for ip in inlet_phases {
        let (bc, m) = (ip.bc, ip.m);
        let mut velocity = [0.0; 3];
        for (a, k) in ["bc_u_s", "bc_v_s", "bc_w_s"].iter().enumerate() {
            velocity[a] = cx.real(k, &[bc, m])?.unwrap_or(0.0);
        }
        let un = velocity[ip.axis] * ip.sign;
        let vel_key = ["bc_u_s", "bc_v_s", "bc_w_s"][ip.axis];
        if !(un > 0.0) {
            return Err(cx.invalid(
                vel_key,
                &[bc, m],
                format!(
                    "a mass inlet needs a velocity into the domain ({} {} 0 here; got {})",
                    vel_key,
                    if ip.sign > 0.0 { ">" } else { "<" },
                    velocity[ip.axis]
                ),
            ));
        }
        let mut normal = [0.0; 3];
        normal[ip.axis] = ip.sign;
        let (b_lo, b_hi) = ip.box_;
        let mut spec = InletSpec {
            phase: m,
            shape: ShapeKw::Rectangle,
            center: [0, 1, 2].map(|a| 0.5 * (b_lo[a] + b_hi[a])),
            normal,
            radius: None,
            size: None,
            u_axis: None,
            velocity,
            solids_fraction: None,
            volume_rate: None,
            mass_rate: None,
            start: cx.real("bc_mi_start_time", &[bc])?.unwrap_or(0.0),
            end: cx.real("bc_mi_end_time", &[bc])?,
            area: None,
            attempts: 8,
        };
        let mf = cx.real("bc_massflow_s", &[bc, m])?;
        let vf = cx.real("bc_volflow_s", &[bc, m])?;
        match (mf, vf) {
            (Some(q), _) => spec.mass_rate = Some(q),
            (None, Some(q)) => spec.volume_rate = Some(q),
            (None, None) => spec.solids_fraction = cx.real("bc_ep_s", &[bc, m])?,
        }
        let open = wall.and_then(|w| opening(w, ip.axis, ip.at, b_lo, b_hi, 1e-6 * domain.span));
        match open {
            Some((area, cen, r)) => {
                spec.shape = ShapeKw::Circle;
                spec.center = cen;
                spec.radius = Some(r);
                spec.area = Some(area);
                notes.push(format!(
                    "inlet BC {bc} phase {m}: the STL's opening in the plane {} = {} has area {area:e} m² (MFiX's cut-cell BC_AREA); particles enter on the largest disc about its centroid, radius {r:e} m, so none touches a wall facet",
                    AXES[ip.axis], ip.at
                ));
            }
            None => {
                let (u, w) = in_plane_axes(ip.axis);
                let mut u_axis = [0.0; 3];
                u_axis[u] = 1.0;
                spec.size = Some([b_hi[u] - b_lo[u], b_hi[w] - b_lo[w]]);
                spec.u_axis = Some(u_axis);
                if wall.is_some() {
                    notes.push(format!(
                        "inlet BC {bc}: the STL has no opening in its plane; the whole BC rectangle injects"
                    ));
                }
            }
        }
        inlets.push(spec);
    }
    Ok((inlets, notes))
}
