//! The contacts of a sphere with a mesh wall among its candidate triangles, one per touching
//! surface patch (the rules are in the module docs of `walls`): the per-step wall contact
//! code.

use polydem_core::Vec3;

use super::{Feature, TriMesh, VORONOI_EPS, WallContact, closest_point_on_triangle};

#[derive(Debug, Clone, Copy)]
struct Raw {
    tri: u32,
    feature: Feature,
    point: Vec3,
    normal: Vec3,
    overlap: f64,
    valid: bool,
    /// A one-sided face contact with the centre behind the face (pushed back out).
    behind: bool,
}

/// Contacts of a sphere (centre `p`, radius `r`) with mesh `mesh` (object id `obj`) among the
/// candidate triangles `cands`, one per patch, appended to `out`. Contacts up to `margin`
/// apart are included (negative overlap; for the dashpot fraction). `scratch` is reused.
#[allow(clippy::too_many_arguments)]
pub(crate) fn mesh_contacts(
    mesh: &TriMesh,
    obj: u32,
    p: &Vec3,
    r: f64,
    margin: f64,
    cands: &[u32],
    scratch: &mut Vec<RawBuf>,
    out: &mut Vec<WallContact>,
) {
    scratch.clear();
    for &t in cands {
        let (a, b, c) = mesh.corners(t);
        let n_face = mesh.normals[t as usize];
        // Cheap cull on the triangle's plane before the closest-point search.
        let s_plane = (p - a).dot(&n_face);
        if s_plane.abs() >= r + margin || (mesh.one_sided && s_plane <= -r) {
            continue;
        }
        let (q, feature) = closest_point_on_triangle(p, &a, &b, &c);
        let d = p - q;
        let dist = d.norm();
        let (normal, overlap, behind) = if feature == Feature::Face && mesh.one_sided {
            // Signed: a centre behind the face is pushed back out along the face normal.
            let s = d.dot(&n_face);
            if s <= -r {
                continue;
            }
            (-n_face, r - s, s < 0.0)
        } else {
            if dist >= r + margin || dist == 0.0 {
                continue;
            }
            (-d / dist, r - dist, false)
        };
        if overlap <= -margin {
            continue;
        }
        scratch.push(RawBuf(Raw {
            tri: t,
            feature,
            point: q,
            normal,
            overlap,
            valid: true,
            behind,
        }));
    }
    let raws = scratch;
    // Rule 4 (one-sided meshes): a face contact from behind counts only where the centre is
    // in the solid. It is not when the centre is in front of another touching triangle that
    // lies wholly on this face's back side: beside an acute convex wedge (a chute's slope
    // meeting a ceiling under it) the centre is in the open space over the other face.
    if mesh.one_sided {
        for k in 0..raws.len() {
            if !raws[k].0.behind {
                continue;
            }
            let tb = raws[k].0.tri;
            let (ab, _, _) = mesh.corners(tb);
            let nb = mesh.normals[tb as usize];
            let tol = 1e-9 * r;
            let beside = raws.iter().any(|o| {
                let t = o.0.tri;
                t != tb && {
                    let (a, b, c) = mesh.corners(t);
                    [a, b, c].iter().all(|v| (v - ab).dot(&nb) <= tol)
                        && (p - a).dot(&mesh.normals[t as usize]) > 0.0
                }
            });
            if beside {
                raws[k].0.valid = false;
            }
        }
    }
    // Rule 2 and 3 Voronoi tests.
    for k in 0..raws.len() {
        let rw = raws[k].0;
        let dhat = -rw.normal; // from the wall point to the centre
        let tv = mesh.tris[rw.tri as usize];
        match rw.feature {
            Feature::Face => {}
            Feature::Edge(e) => {
                let e = e as usize;
                let mut ok = dhat.dot(&mesh.edge_inward[rw.tri as usize][e]) <= VORONOI_EPS;
                if let Some(u) = mesh.edge_nb_inward[rw.tri as usize][e] {
                    ok &= dhat.dot(&u) <= VORONOI_EPS;
                }
                if mesh.one_sided {
                    // Only the front side of the surface near this edge is solid.
                    let front = dhat.dot(&mesh.normals[rw.tri as usize]) >= -VORONOI_EPS;
                    ok &= front;
                }
                let (va, vb) = (tv[e], tv[(e + 1) % 3]);
                // An adjacent face with a face contact owns this seam.
                ok &= !raws.iter().any(|o| {
                    o.0.feature == Feature::Face && o.0.valid && {
                        let ov = mesh.tris[o.0.tri as usize];
                        ov.contains(&va) && ov.contains(&vb)
                    }
                });
                raws[k].0.valid = ok;
            }
            Feature::Vertex(vk) => {
                let v = tv[vk as usize];
                let s = mesh.vert_dir_start[v as usize] as usize;
                let e = mesh.vert_dir_start[v as usize + 1] as usize;
                let mut ok = mesh.vert_dirs[s..e]
                    .iter()
                    .all(|dir| dhat.dot(dir) <= VORONOI_EPS);
                if mesh.one_sided {
                    ok &= dhat.dot(&mesh.normals[rw.tri as usize]) >= -VORONOI_EPS;
                }
                ok &= !raws.iter().any(|o| {
                    o.0.feature == Feature::Face
                        && o.0.valid
                        && mesh.tris[o.0.tri as usize].contains(&v)
                });
                raws[k].0.valid = ok;
            }
        }
    }
    // Dedup: an edge seen from both triangles, a vertex from several; an edge contact also
    // removes a vertex contact at its ends.
    for k in 0..raws.len() {
        if !raws[k].0.valid {
            continue;
        }
        let rw = raws[k].0;
        let tv = mesh.tris[rw.tri as usize];
        let key = feature_key(rw.tri, &tv, rw.feature);
        let dup = raws[..k].iter().any(|o| {
            o.0.valid && feature_key(o.0.tri, &mesh.tris[o.0.tri as usize], o.0.feature) == key
        });
        let mut drop = dup;
        if let Feature::Vertex(vk) = rw.feature {
            let v = tv[vk as usize];
            drop |= raws.iter().any(|o| {
                o.0.valid && matches!(o.0.feature, Feature::Edge(_)) && {
                    let (a, b) = edge_of(&mesh.tris[o.0.tri as usize], o.0.feature);
                    a == v || b == v
                }
            });
        }
        if drop {
            raws[k].0.valid = false;
        }
    }
    for rw in raws.iter().filter(|r| r.0.valid) {
        out.push(WallContact::at_rest(
            obj,
            rw.0.normal,
            rw.0.overlap,
            rw.0.point,
        ));
    }
}

/// Scratch entry (opaque outside this module).
#[derive(Debug, Clone, Copy)]
pub(crate) struct RawBuf(Raw);

fn edge_of(tv: &[u32; 3], f: Feature) -> (u32, u32) {
    match f {
        Feature::Edge(e) => {
            let (a, b) = (tv[e as usize], tv[(e as usize + 1) % 3]);
            (a.min(b), a.max(b))
        }
        _ => (u32::MAX, u32::MAX),
    }
}

fn feature_key(tri: u32, tv: &[u32; 3], f: Feature) -> (u8, u32, u32) {
    match f {
        Feature::Face => (0, tri, 0),
        Feature::Edge(_) => {
            let (a, b) = edge_of(tv, f);
            (1, a, b)
        }
        Feature::Vertex(v) => (2, tv[v as usize], 0),
    }
}

#[cfg(test)]
mod tests {
    use polydem_core::{MeshData, Vec3};

    use super::mesh_contacts;
    use crate::config::MeshWallConfig;
    use crate::walls::TriMesh;

    /// A one-sided mesh of quads (two triangles each, wound so the normals are `normals`).
    fn quads(quads: &[[[f64; 3]; 4]], normals: &[[f64; 3]]) -> TriMesh {
        let mut m = MeshData::default();
        for q in quads {
            let base = m.vertices.len() as u32;
            m.vertices.extend_from_slice(q);
            m.triangles.push([base, base + 1, base + 2]);
            m.triangles.push([base, base + 2, base + 3]);
        }
        let w = TriMesh::new(&MeshWallConfig {
            mesh: m,
            one_sided: true,
        })
        .unwrap();
        for (t, n) in w.normals.iter().enumerate() {
            let want = Vec3::from(normals[t / 2]).normalize();
            assert!((n - want).norm() < 1e-12, "triangle {t}: {n:?} vs {want:?}");
        }
        w
    }

    fn contacts(w: &TriMesh, p: Vec3, r: f64) -> Vec<(Vec3, f64)> {
        let cands: Vec<u32> = (0..w.tris.len() as u32).collect();
        let (mut scratch, mut out) = (Vec::new(), Vec::new());
        mesh_contacts(w, 0, &p, r, 0.0, &cands, &mut scratch, &mut out);
        out.iter().map(|c| (c.normal, c.overlap)).collect()
    }

    #[test]
    fn beside_an_acute_wedge_a_centre_behind_the_ceiling_touches_only_the_slope() {
        // MFiX 25's conveyor vessel: a 45° slope (fluid above-left) meets a ceiling (fluid
        // below) along z at the origin; the solid is the wedge 0 < y < x between them. A sphere
        // resting on the slope near the edge has its centre above the ceiling's plane (behind
        // it) with its projection inside the ceiling: it touches the slope alone, by
        // r − (centre's distance to the slope), along the slope's normal.
        let w = quads(
            &[
                [
                    [0.0, 0.0, -1.0],
                    [0.0, 0.0, 1.0],
                    [1.0, 1.0, 1.0],
                    [1.0, 1.0, -1.0],
                ],
                [
                    [0.0, 0.0, -1.0],
                    [2.0, 0.0, -1.0],
                    [2.0, 0.0, 1.0],
                    [0.0, 0.0, 1.0],
                ],
            ],
            &[[-1.0, 1.0, 0.0], [0.0, -1.0, 0.0]],
        );
        let (r, p) = (0.05, Vec3::new(0.02, 0.045, 0.0));
        let to_slope = (0.045 - 0.02) / 2f64.sqrt();
        let c = contacts(&w, p, r);
        assert_eq!(c.len(), 1, "{c:?}");
        assert!((c[0].1 - (r - to_slope)).abs() < 1e-15, "{c:?}");
        assert!((c[0].0 - Vec3::new(1.0, -1.0, 0.0).normalize()).norm() < 1e-12);
    }

    #[test]
    fn a_centre_pushed_into_a_floor_at_a_concave_corner_is_still_pushed_back() {
        // A floor (fluid above, y > 0) and a wall (fluid at x > 0) meeting at a concave
        // corner: a centre 0.02 below the floor and 0.03 from the wall's plane is in the
        // solid, and the floor pushes it back up by r + 0.02 (rule 4 keeps it: the wall is not
        // on the floor's back side). Its nearest point on the wall is their shared edge, which
        // the floor's face contact owns (rule 2): one contact.
        let w = quads(
            &[
                [
                    [0.0, 0.0, -1.0],
                    [0.0, 0.0, 1.0],
                    [1.0, 0.0, 1.0],
                    [1.0, 0.0, -1.0],
                ],
                [
                    [0.0, 0.0, -1.0],
                    [0.0, 1.0, -1.0],
                    [0.0, 1.0, 1.0],
                    [0.0, 0.0, 1.0],
                ],
            ],
            &[[0.0, 1.0, 0.0], [1.0, 0.0, 0.0]],
        );
        let r = 0.05;
        let c = contacts(&w, Vec3::new(0.03, -0.02, 0.0), r);
        assert_eq!(c.len(), 1, "{c:?}");
        assert!(
            (c[0].1 - (r + 0.02)).abs() < 1e-15 && c[0].0.y == -1.0,
            "{c:?}"
        );
    }
}
