//! Merging, adjacency and diagnostics on clean and broken meshes.

use polydem_geometry::{
    GeometryError, HopperParams, MeshData, Orientation, Point3, WallMesh, box_mesh, hopper,
};

use crate::common::{rng, uniform};

fn unit_box() -> MeshData {
    box_mesh([0.0; 3], [1.0; 3], false)
}

#[test]
fn closed_box_has_full_adjacency_and_no_problems() {
    let w = WallMesh::new(&unit_box()).unwrap();
    let d = w.diagnostics();
    assert_eq!(
        (d.num_vertices, d.num_triangles, d.merged_vertices),
        (8, 12, 0)
    );
    assert!(d.is_closed() && d.is_clean());
    assert!(d.boundary_loops.is_empty() && w.cap_triangles().is_empty());
    for i in 0..12u32 {
        let [a, b, c] = w.vertex_index(i);
        for (k, nb) in w.edge_neighbors(i).into_iter().enumerate() {
            let j = nb.expect("closed mesh: every edge has a neighbour");
            // The neighbour shares the edge's two vertices and points back.
            let e = [[a, b], [b, c], [c, a]][k];
            let vj = w.vertex_index(j);
            assert!(vj.contains(&e[0]) && vj.contains(&e[1]));
            assert!(w.edge_neighbors(j).contains(&Some(i)));
        }
        for v in w.vertex_index(i) {
            assert!(w.triangles_at_vertex(v).contains(&i));
        }
        // Unit normals from the winding are the outward axis directions.
        let n = w.normal(i);
        assert!((n.norm() - 1.0).abs() < 1e-15);
        assert_eq!(n.iter().filter(|x| x.abs() == 1.0).count(), 1);
    }
    // Each box corner is used by 4 or 5 triangles (diagonal split), 36 uses in total.
    let uses: usize = (0..8).map(|v| w.triangles_at_vertex(v).len()).sum();
    assert_eq!(uses, 36);
    assert!(w.triangles_at_vertex(8).is_empty());
}

#[test]
fn hopper_has_two_capped_open_loops() {
    let w = WallMesh::new(&hopper(&HopperParams::mfix_tutorial())).unwrap();
    let d = w.diagnostics();
    assert!(d.is_clean(), "{d:?}");
    assert_eq!(d.orientation, Orientation::Inward);
    assert_eq!(d.open_edges.len(), 104);
    assert_eq!(d.boundary_loops.len(), 2);
    let n = 52.0f64;
    let area = |r: f64| 0.5 * n * r * r * (std::f64::consts::TAU / n).sin();
    let mut seen = Vec::new();
    for l in &d.boundary_loops {
        assert_eq!(l.vertices.len(), 52);
        let y = w.mesh_data().vertices[l.vertices[0] as usize][1];
        for &v in &l.vertices {
            assert_eq!(w.mesh_data().vertices[v as usize][1], y);
        }
        // Rings at one exact y: planar to rounding of the centroid.
        assert!(l.max_plane_deviation < 1e-16, "{}", l.max_plane_deviation);
        let r = if y > 0.1 { 0.0625 } else { 0.0125 };
        assert!(
            (l.cap_area - area(r)).abs() < 1e-15,
            "{} vs {}",
            l.cap_area,
            area(r)
        );
        // Inward mesh: caps wound like the mesh, so they face into the volume too.
        assert!((l.cap_normal.y.abs() - 1.0).abs() < 1e-15);
        assert_eq!(l.cap_normal.y > 0.0, y < 0.0);
        seen.push(y);
    }
    seen.sort_by(f64::total_cmp);
    assert_eq!(seen, vec![-0.013, 0.16]);
    assert_eq!(w.cap_triangles().len(), 104);
    // Open edges have no neighbour.
    let open: usize = (0..w.num_triangles() as u32)
        .map(|i| w.edge_neighbors(i).iter().filter(|n| n.is_none()).count())
        .sum();
    assert_eq!(open, 104);
}

#[test]
fn a_hole_is_one_open_loop_and_its_cap_restores_the_volume() {
    let mut m = unit_box();
    let removed = m.triangles.remove(7);
    let w = WallMesh::new(&m).unwrap();
    let d = w.diagnostics();
    assert_eq!(d.open_edges.len(), 3);
    assert_eq!(d.boundary_loops.len(), 1);
    // The loop runs through the removed triangle's corners (compared by position: the wall
    // renumbers vertices in order of first use).
    let mut l: Vec<[f64; 3]> = d.boundary_loops[0]
        .vertices
        .iter()
        .map(|&v| w.mesh_data().vertices[v as usize])
        .collect();
    let mut r: Vec<[f64; 3]> = removed.iter().map(|&v| m.vertices[v as usize]).collect();
    l.sort_by(|a, b| a.partial_cmp(b).unwrap());
    r.sort_by(|a, b| a.partial_cmp(b).unwrap());
    assert_eq!(l, r);
    assert!(d.is_clean() && d.orientation == Orientation::Outward);
    // The cap over the triangular hole is the removed triangle's plane region: volume exact.
    assert!((w.enclosed_volume() - 1.0).abs() < 1e-14);
    assert!(w.is_inside(&Point3::new(0.5, 0.5, 0.5)));
    assert!(!w.is_inside(&Point3::new(1.5, 0.5, 0.5)));
}

#[test]
fn a_flipped_triangle_makes_three_inconsistent_edges() {
    let mut m = unit_box();
    m.triangles[4].swap(1, 2);
    let w = WallMesh::new(&m).unwrap();
    let d = w.diagnostics();
    assert!(d.is_closed());
    assert_eq!(d.inconsistent_edges.len(), 3);
    assert_eq!(d.orientation, Orientation::Inconsistent);
    // Parity does not care about orientation.
    assert!(w.is_inside(&Point3::new(0.3, 0.6, 0.2)));
    assert!(!w.is_inside(&Point3::new(0.3, -0.6, 0.2)));
}

#[test]
fn a_fin_on_an_edge_is_non_manifold() {
    let mut m = unit_box();
    // Triangle 0 has edge (0, 4) on the x = 0 face; hang a fin on it.
    let fin = m.vertices.len() as u32;
    m.vertices.push([-1.0, 0.0, 0.5]);
    let [a, b, _] = m.triangles[0];
    m.triangles.push([a, b, fin]);
    let w = WallMesh::new(&m).unwrap();
    let d = w.diagnostics();
    // Merged ids of the edge (the wall numbers vertices in order of first use).
    let [a, b, _] = w.vertex_index(0);
    assert_eq!(d.non_manifold_edges, vec![[a.min(b), a.max(b)]]);
    assert_eq!(d.orientation, Orientation::Inconsistent);
    // Across a non-manifold edge there is no single neighbour.
    assert_eq!(w.edge_neighbors(0)[0], None);
    // The fin's two free edges are open edges.
    assert_eq!(d.open_edges.len(), 2);
}

#[test]
fn duplicate_triangles_are_reported() {
    let mut m = unit_box();
    let t = m.triangles[3];
    m.triangles.push([t[1], t[2], t[0]]);
    let w = WallMesh::new(&m).unwrap();
    assert_eq!(w.diagnostics().duplicate_triangles, vec![(3, 12)]);
    assert!(!w.diagnostics().is_clean());
}

#[test]
fn triangle_soup_is_merged_within_the_tolerance() {
    // Every triangle with its own three vertices, each jittered by up to 1e-11 m (well below
    // the default 1e-8 × 0.22 m = 2.2e-9 m): merging recovers the indexed hopper.
    let src = hopper(&HopperParams::mfix_tutorial());
    let mut r = rng("soup");
    let mut soup = MeshData::default();
    for t in &src.triangles {
        let base = soup.vertices.len() as u32;
        for &k in t {
            let p = src.vertices[k as usize];
            soup.vertices
                .push(p.map(|x| x + uniform(&mut r, -1e-11, 1e-11)));
        }
        soup.triangles.push([base, base + 1, base + 2]);
    }
    let w = WallMesh::new(&soup).unwrap();
    let d = w.diagnostics();
    assert_eq!(d.num_vertices, src.vertices.len());
    assert_eq!(d.merged_vertices, soup.vertices.len() - src.vertices.len());
    assert!(d.is_clean() && d.boundary_loops.len() == 2);
    let exact = WallMesh::new(&src).unwrap();
    // Jitter of 1e-11 m on 0.1 m-scale facets: volume changes by ~area·1e-11 ≈ 1e-13 m³.
    assert!((w.enclosed_volume() - exact.enclosed_volume()).abs() < 1e-12);
    // Without merging (tolerance 0) the soup falls apart into open triangles.
    let loose = WallMesh::with_merge_tolerance(&soup, 0.0).unwrap();
    assert_eq!(
        loose.diagnostics().open_edges.len(),
        3 * src.triangles.len()
    );
    assert!(matches!(
        WallMesh::with_merge_tolerance(&soup, -1.0),
        Err(GeometryError::InvalidTolerance { .. })
    ));
}

#[test]
fn a_triangle_collapsing_under_the_merge_tolerance_is_an_error() {
    let m = MeshData {
        vertices: vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 1e-6, 0.0],
        ],
        triangles: vec![[0, 1, 2], [1, 3, 2]],
    };
    assert!(WallMesh::new(&m).is_ok());
    match WallMesh::with_merge_tolerance(&m, 1e-5) {
        Err(GeometryError::DegenerateTriangle { triangle: 1, .. }) => {}
        other => panic!("{other:?}"),
    }
}

#[test]
fn invalid_meshes_are_typed_errors() {
    assert!(matches!(
        WallMesh::new(&MeshData::default()),
        Err(GeometryError::NoTriangles { .. })
    ));
    let mut m = unit_box();
    m.vertices[0][1] = f64::INFINITY;
    assert!(matches!(
        WallMesh::new(&m),
        Err(GeometryError::NonFiniteCoordinate { .. })
    ));
    let mut m = unit_box();
    m.triangles[0][2] = 8;
    assert!(matches!(
        WallMesh::new(&m),
        Err(GeometryError::VertexIndexOutOfRange { .. })
    ));
    let flat = box_mesh([0.0; 3], [1.0, 0.0, 1.0], false);
    assert!(matches!(
        WallMesh::new(&flat),
        Err(GeometryError::DegenerateTriangle { .. })
    ));
}

#[test]
fn parry_trimesh_keeps_our_numbering() {
    let w = WallMesh::new(&hopper(&HopperParams::mfix_tutorial())).unwrap();
    let tm = w.trimesh();
    assert_eq!(tm.indices(), &w.mesh_data().triangles[..]);
    assert_eq!(tm.vertices().len(), w.mesh_data().vertices.len());
    for i in 0..w.num_triangles() as u32 {
        let t = tm.triangle(i);
        assert_eq!([t.a, t.b, t.c], w.triangle(i));
    }
}

#[test]
fn wall_mesh_can_be_shared_between_threads() {
    fn send_sync<T: Send + Sync>() {}
    send_sync::<WallMesh>();
    let w = WallMesh::new(&unit_box()).unwrap();
    let inside = std::thread::scope(|s| {
        let h = s.spawn(|| w.is_inside(&Point3::new(0.5, 0.5, 0.5)));
        h.join().unwrap()
    });
    assert!(inside);
}

#[test]
#[should_panic(expected = "out of range")]
fn cap_triangles_are_not_addressable_as_mesh_triangles() {
    let mut m = unit_box();
    m.triangles.pop();
    let w = WallMesh::new(&m).unwrap();
    assert_eq!(w.cap_triangles().len(), 3);
    let _ = w.triangle(11);
}

#[test]
fn bend_angles_sort_ridges_from_valleys() {
    let quarter = std::f64::consts::FRAC_PI_2;
    for (inward, sign) in [(false, 1.0), (true, -1.0)] {
        let w = WallMesh::new(&box_mesh([0.0; 3], [1.0; 3], inward)).unwrap();
        let (mut folds, mut flat) = (0, 0);
        for i in 0..12u32 {
            for k in 0..3u8 {
                let a = w.edge_bend_angle(i, k).unwrap();
                // Box edges are right angles (ridges outside, valleys inside); diagonals are flat.
                // atan2 of exact unit axis normals: exact to an ulp.
                if a.abs() > 1e-12 {
                    assert!((a - sign * quarter).abs() < 1e-15, "{a}");
                    folds += 1;
                } else {
                    flat += 1;
                }
            }
        }
        // 12 box edges × 2 sides, 6 diagonals × 2 sides.
        assert_eq!((folds, flat), (24, 12));
        assert_eq!(w.edge_bend_angle(0, 3), None);
    }
    // The MFiX hopper seen from inside: cylinder neighbours are valleys of 360°/52 = 6.92°
    // (as mfix-semantics §6.2). Both folds turn the wall by the cone's angle from the axis,
    // atan(Δapothem / Δy) = atan(0.05·cos(π/52) / 0.035) = 54.96°: a valley at the cone–cylinder
    // fold, a ridge at the orifice rim. (§6.2 quotes "about 35°" for the upper fold, which is
    // 90° minus this angle: the angle between the walls' directions, not between the normals.)
    let w = WallMesh::new(&hopper(&HopperParams::mfix_tutorial())).unwrap();
    let cone = (0.05 * (std::f64::consts::PI / 52.0).cos() / 0.035f64).atan();
    let mut seen = [0usize; 4];
    for i in 0..w.num_triangles() as u32 {
        for k in 0..3u8 {
            let Some(a) = w.edge_bend_angle(i, k) else {
                continue;
            };
            let [p, q] = [
                w.vertex_index(i)[k as usize],
                w.vertex_index(i)[(k as usize + 1) % 3],
            ];
            let (yp, yq) = (
                w.mesh_data().vertices[p as usize][1],
                w.mesh_data().vertices[q as usize][1],
            );
            if yp == yq && (yp == 0.035) {
                assert!((a + cone).abs() < 1e-12, "fold {a}");
                seen[0] += 1;
            } else if yp == yq && yp == 0.0 {
                assert!((a - cone).abs() < 1e-12, "rim {a}");
                seen[1] += 1;
            } else if yp != yq && yp.min(yq) >= 0.035 {
                // Vertical edges between cylinder quads, or the quads' own diagonals.
                if a.abs() > 1e-12 {
                    assert!(
                        (a + std::f64::consts::TAU / 52.0).abs() < 1e-12,
                        "cylinder {a}"
                    );
                    seen[2] += 1;
                } else {
                    seen[3] += 1;
                }
            }
        }
    }
    // 52 fold and 52 rim edges, each seen from both sides; 8 bands × 52 vertical edges × 2.
    assert_eq!(seen, [104, 104, 832, 832]);
}

#[test]
fn a_hole_across_a_box_edge_is_a_non_planar_loop() {
    // Remove one triangle of the x = 0 face and the triangle of the y = 0 face that shares its
    // edge (0, 4): the hole's rim is a skew quadrilateral.
    let mut m = unit_box();
    let shared = |t: &[u32; 3]| t.contains(&0) && t.contains(&4);
    let removed: Vec<usize> = (0..m.triangles.len())
        .filter(|&i| shared(&m.triangles[i]))
        .collect();
    assert_eq!(removed.len(), 2);
    for &i in removed.iter().rev() {
        m.triangles.remove(i);
    }
    let w = WallMesh::new(&m).unwrap();
    let d = w.diagnostics();
    assert_eq!(d.boundary_loops.len(), 1);
    let l = &d.boundary_loops[0];
    assert_eq!(l.vertices.len(), 4);
    // Corners (0,0,0), (0,0,1) and the two far corners (0,1,·)/(1,0,·) of the removed
    // triangles: not coplanar, so the deviation from the best-fit plane is clearly non-zero.
    assert!(l.max_plane_deviation > 0.1, "{}", l.max_plane_deviation);
    assert!(d.is_clean());
    // The fan cap from the loop centroid c = (0.25, 0.25, 0.75) closes the surface. The
    // capped solid is the box minus the pyramid from c over the two removed faces, each a
    // right triangle of area 1/2 at height 1/4 from c: 2 · (1/2 · 1/4 / 3) = 1/12.
    assert!(w.is_inside(&Point3::new(0.5, 0.5, 0.5)));
    assert!(
        !w.is_inside(&Point3::new(0.05, 0.05, 0.5)),
        "cut off by the cap"
    );
    assert!(
        (w.enclosed_volume() - 11.0 / 12.0).abs() < 1e-15,
        "{}",
        w.enclosed_volume()
    );
}
