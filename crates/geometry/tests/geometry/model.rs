//! The mesh model (`TriangleMesh`): its two welds, adjacency and in-plane edge directions.

use polydem_geometry::{
    EdgeRef, GeometryError, HopperParams, MeshData, TriangleMesh, WallMesh, box_mesh, hopper,
    read_stl,
};

fn repo_hopper_stl() -> MeshData {
    read_stl(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/geometry/hopper.stl"),
    )
    .unwrap()
}

/// Every adjacency table of `m` agrees with a brute-force search over its triangles.
fn check_adjacency(m: &TriangleMesh) {
    let tris = m.triangles();
    let edge = |t: [u32; 3], k: usize| {
        let (a, b) = (t[k], t[(k + 1) % 3]);
        [a.min(b), a.max(b)]
    };
    for (i, &t) in tris.iter().enumerate() {
        for k in 0..3 {
            let users: Vec<EdgeRef> = tris
                .iter()
                .enumerate()
                .flat_map(|(j, &u)| (0..3).map(move |l| (j, u, l)))
                .filter(|&(j, u, l)| j != i && edge(u, l) == edge(t, k))
                .map(|(j, _, l)| EdgeRef {
                    triangle: j as u32,
                    edge: l as u8,
                })
                .collect();
            let across = m.across(i as u32, k as u8);
            // Exactly one other user is a neighbour, pointing back; none or several is none.
            assert_eq!(across, (users.len() == 1).then(|| users[0]), "{i} {k}");
            if let Some(e) = across {
                assert_eq!(
                    m.across(e.triangle, e.edge),
                    Some(EdgeRef {
                        triangle: i as u32,
                        edge: k as u8
                    })
                );
            }
        }
    }
    for v in 0..m.num_vertices() as u32 {
        let fan: Vec<u32> = (0..tris.len() as u32)
            .filter(|&i| tris[i as usize].contains(&v))
            .collect();
        assert_eq!(m.triangles_at_vertex(v), fan.as_slice());
        let mut ring: Vec<u32> = tris
            .iter()
            .filter(|t| t.contains(&v))
            .flat_map(|t| t.iter().copied())
            .filter(|&w| w != v)
            .collect();
        ring.sort_unstable();
        ring.dedup();
        assert_eq!(m.vertex_neighbors(v), ring.as_slice());
        assert_eq!(m.vertex_edge_directions(v).count(), ring.len());
    }
    assert!(m.triangles_at_vertex(m.num_vertices() as u32).is_empty());
    assert!(m.vertex_neighbors(m.num_vertices() as u32).is_empty());
}

#[test]
fn adjacency_matches_a_brute_force_search() {
    let mut broken = box_mesh([0.0; 3], [1.0; 3], false);
    broken.triangles.remove(3);
    broken.triangles[5].swap(0, 1);
    // A fin on an existing edge makes it non-manifold.
    broken.vertices.push([0.5, 0.5, 3.0]);
    let fin = [broken.triangles[0][0], broken.triangles[0][1], 8];
    broken.triangles.push(fin);
    for m in [
        box_mesh([0.0; 3], [1.0; 3], true),
        broken,
        hopper(&HopperParams::mfix_tutorial()),
    ] {
        check_adjacency(&TriangleMesh::new(&m).unwrap());
        check_adjacency(&TriangleMesh::with_exact_weld(&m).unwrap());
    }
}

#[test]
fn edge_inward_directions_are_unit_in_plane_and_point_into_the_triangle() {
    let m = TriangleMesh::new(&hopper(&HopperParams::mfix_tutorial())).unwrap();
    for i in 0..m.num_triangles() as u32 {
        let [a, b, c] = m.corners(i);
        let centroid = (a.coords + b.coords + c.coords) / 3.0;
        let n = m.normal(i);
        for k in 0..3u8 {
            let p = [a, b, c];
            let (s, e) = (p[k as usize], p[(k as usize + 1) % 3]);
            let u = m.edge_inward(i, k);
            let along = (e - s).normalize();
            // Unit, perpendicular to the edge and the normal (to rounding: 1e-15 is a few
            // ulps of the unit components), towards the centroid.
            assert!((u.norm() - 1.0).abs() < 1e-15);
            assert!(u.dot(&along).abs() < 1e-15 && u.dot(&n).abs() < 1e-15);
            assert!(u.dot(&(centroid - s.coords)) > 0.0);
        }
    }
}

#[test]
fn the_two_welds_give_the_same_surface_numbered_two_ways() {
    // The procedural hopper lists vertices ring by ring; merging numbers them by first use.
    let src = hopper(&HopperParams::mfix_tutorial());
    let merged = TriangleMesh::new(&src).unwrap();
    let exact = TriangleMesh::with_exact_weld(&src).unwrap();
    assert_eq!(exact.vertices(), src.vertices.as_slice());
    assert_eq!(exact.triangles(), src.triangles.as_slice());
    assert_ne!(merged.vertices(), exact.vertices());
    assert_eq!(merged.num_vertices(), exact.num_vertices());
    for i in 0..src.triangles.len() as u32 {
        assert_eq!(merged.corners(i), exact.corners(i));
        assert_eq!(merged.normal(i), exact.normal(i));
    }
    // An STL file already shares bit-identical vertices in order of first use: the welds agree.
    let stl = repo_hopper_stl();
    let (merged, exact) = (
        TriangleMesh::new(&stl).unwrap(),
        TriangleMesh::with_exact_weld(&stl).unwrap(),
    );
    assert_eq!(merged.mesh_data(), exact.mesh_data());
    assert_eq!(merged.normals(), exact.normals());
    assert_eq!((merged.merged_vertices(), exact.merged_vertices()), (0, 0));
    // The wall is built on the merged model.
    let wall = WallMesh::new(&stl).unwrap();
    assert_eq!(wall.triangle_mesh().mesh_data(), merged.mesh_data());
}

#[test]
fn the_exact_weld_keeps_what_merging_would_join_and_drops_zero_area_triangles() {
    let tiny = 1e-12;
    let m = MeshData {
        vertices: vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0 + tiny, 1.0, 0.0],
            [-0.0, 1.0, 0.0],
            [5.0, 5.0, 5.0],
        ],
        triangles: vec![[0, 1, 2], [0, 1, 1], [3, 4, 5]],
    };
    let exact = TriangleMesh::with_exact_weld(&m).unwrap();
    // Vertex 3 repeats vertex 1's bits; −0.0 is not +0.0; the unused vertex stays.
    assert_eq!(exact.num_vertices(), 6);
    assert_eq!(exact.merged_vertices(), 1);
    assert_eq!(exact.triangles(), &[[0, 1, 2], [1, 3, 4]]);
    assert!(
        exact.across(0, 1).is_none(),
        "(1, 2) and (1, 4) are different edges"
    );
    // Merging (tolerance 1e-8 of the diagonal) refuses the zero-area triangle instead.
    assert!(matches!(
        TriangleMesh::new(&m),
        Err(GeometryError::DegenerateTriangle { triangle: 1, .. })
    ));
}

#[test]
fn exact_weld_errors_come_in_order() {
    let m = MeshData {
        vertices: vec![[0.0, 0.0, 0.0], [f64::INFINITY, 0.0, 0.0], [0.0, 1.0, 0.0]],
        triangles: vec![[0, 2, 7]],
    };
    // The non-finite vertex is reported before the missing one.
    let e = TriangleMesh::with_exact_weld(&m).unwrap_err();
    assert!(matches!(
        e,
        GeometryError::NonFiniteVertex { vertex: 1, .. }
    ));
    assert_eq!(
        e.to_string(),
        "<mesh>: vertex 1 has a non-finite coordinate"
    );
    let e = TriangleMesh::with_exact_weld(&MeshData {
        vertices: vec![[0.0; 3], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]],
        triangles: vec![[0, 1, 2]],
    })
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "<mesh>: every triangle is degenerate (zero area; 1 triangles)"
    );
}

#[test]
fn bend_angles_of_the_box_are_right_angles_and_flat_diagonals() {
    // Outward box: every cube edge is a ridge seen from outside (+π/2), every face diagonal
    // is flat (0).
    let m = TriangleMesh::new(&box_mesh([0.0; 3], [1.0; 3], false)).unwrap();
    let mut ridges = 0;
    for i in 0..12u32 {
        for k in 0..3u8 {
            let a = m.edge_bend_angle(i, k).unwrap();
            let n_across = m.normal(m.across(i, k).unwrap().triangle);
            if n_across == m.normal(i) {
                assert!(a.abs() < 1e-15);
            } else {
                assert!((a - std::f64::consts::FRAC_PI_2).abs() < 1e-15, "{a}");
                ridges += 1;
            }
        }
    }
    // 12 cube edges, each seen from both sides.
    assert_eq!(ridges, 24);
    assert_eq!(m.edge_bend_angle(0, 3), None);
}
