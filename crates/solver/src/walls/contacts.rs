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
        let (normal, overlap) = if feature == Feature::Face && mesh.one_sided {
            // Signed: a centre behind the face is pushed back out along the face normal.
            let s = d.dot(&n_face);
            if s <= -r {
                continue;
            }
            (-n_face, r - s)
        } else {
            if dist >= r + margin || dist == 0.0 {
                continue;
            }
            (-d / dist, r - dist)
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
        }));
    }
    let raws = scratch;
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
                    o.0.feature == Feature::Face && {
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
                    o.0.feature == Feature::Face && mesh.tris[o.0.tri as usize].contains(&v)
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
