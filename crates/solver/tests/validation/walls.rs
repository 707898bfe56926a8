//! Walls: a triangulated floor against the analytic plane, the hopper's cone/cylinder seam,
//! grazing impacts, and no leaks.

use polydem_core::{MeshData, ParticleTable, Vec3};
use polydem_geometry::{HopperParams, box_mesh, hopper};
use polydem_solver::{
    IntegratorKind, MeshWallConfig, PlaneWall, Solver, SolverConfig, TimeStepRule,
    timestep::stability_limit,
};

use super::common::*;

/// A flat floor z = 0 over [−L, L]², as a grid of quads with alternating diagonals plus one
/// 8-triangle fan around the origin's cell, normals +z.
fn floor_mesh(l: f64, n: usize) -> MeshData {
    let mut m = MeshData::default();
    let h = 2.0 * l / n as f64;
    for j in 0..=n {
        for i in 0..=n {
            m.vertices.push([-l + i as f64 * h, -l + j as f64 * h, 0.0]);
        }
    }
    let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    for j in 0..n {
        for i in 0..n {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            if (i + j) % 2 == 0 {
                m.triangles.push([a, b, c]);
                m.triangles.push([a, c, d]);
            } else {
                m.triangles.push([a, b, d]);
                m.triangles.push([b, c, d]);
            }
        }
    }
    m
}

fn floor_cfg(mesh: bool, mu: f64, e: f64) -> SolverConfig {
    let mut cfg = lsd_config(&[2500.0], 1000.0, e, mu);
    cfg.gravity = Vec3::new(0.0, 0.0, -9.81);
    if mesh {
        cfg.meshes.push(MeshWallConfig {
            mesh: floor_mesh(0.05, 8),
            one_sided: true,
        });
    } else {
        cfg.planes.push(PlaneWall {
            point: Vec3::zeros(),
            normal: Vec3::new(0.0, 0.0, 1.0),
        });
    }
    cfg
}

fn one(d: f64, p: [f64; 3], v: [f64; 3]) -> ParticleTable {
    let mut t = ParticleTable::default();
    t.push_moving(1, 1, d, p, v);
    t
}

#[test]
fn ball_on_a_triangulated_floor_feels_the_analytic_plane() {
    // Start over a face, exactly over a seam (x = 0 is a grid line), over a vertex (the
    // origin, where 8 triangles meet), and rolling across many triangles. The mesh and the
    // plane must give the same trajectory: the contact is the same one, so only rounding in
    // the closest-point arithmetic differs (bound 1e-9 m and 1e-7 m/s over 0.3 s, ~70 000
    // steps, while the ball travels ~5 cm).
    let starts = [
        ([0.003, 0.004, 0.0012], [0.0, 0.0, 0.0]),
        ([0.0, 0.004, 0.0012], [0.0, 0.0, 0.0]),
        ([0.0, 0.0, 0.0012], [0.0, 0.0, 0.0]),
        ([-0.02, -0.013, 0.0015], [0.15, 0.08, -0.1]),
    ];
    for (p, v) in starts {
        let mut a = Solver::new(&floor_cfg(false, 0.5, 0.5), &one(2e-3, p, v)).unwrap();
        let mut b = Solver::new(&floor_cfg(true, 0.5, 0.5), &one(2e-3, p, v)).unwrap();
        assert_eq!(a.dt(), b.dt());
        assert!(a.model_summary().rotation);
        let steps = (0.3 / a.dt()) as usize;
        let mut worst = (0.0f64, 0.0f64);
        for k in 0..steps {
            a.step().unwrap();
            b.step().unwrap();
            if k % 97 == 0 || k + 1 == steps {
                worst.0 = worst.0.max((a.positions()[0] - b.positions()[0]).norm());
                worst.1 = worst.1.max((a.velocities()[0] - b.velocities()[0]).norm());
            }
        }
        eprintln!(
            "walls: mesh vs plane, start {p:?}: largest |Δx| {:.2e} m, |Δv| {:.2e} m/s",
            worst.0, worst.1
        );
        assert!(worst.0 < 1e-9 && worst.1 < 1e-7, "start {p:?}: {worst:?}");
        // It came to rest on the floor (or rolls on it) with exactly one contact carrying
        // the weight: the vertical force balances gravity (rel. 1e-6: what remains of the
        // damped bounce after 0.3 s).
        a.refresh_forces();
        b.refresh_forces();
        let w = mass(2500.0, 2e-3) * 9.81;
        for s in [&a, &b] {
            assert_eq!(s.stats().contacts, 1);
            assert!(s.forces()[0].z.abs() < 1e-6 * w, "{:?}", s.forces()[0]);
        }
    }
}

#[test]
fn hopper_seam_gets_the_force_of_the_two_analytic_faces() {
    // The MFiX tutorial hopper: a sphere pressed into the concave seam between a cylinder
    // facet and the cone facet below it, at the facet's mid-azimuth, must get exactly the
    // force of those two facets' planes (two contacts, no extra seam-edge contact, nothing
    // lost); a sphere touching only the cylinder just above the seam gets one contact.
    let hp = HopperParams::mfix_tutorial();
    let spec = hp.spec().clone();
    let mesh = hopper(&hp);
    let n = f64::from(spec.segments);
    let j = 7.0;
    let theta = spec.angle_offset + 2.0 * std::f64::consts::PI * (j + 0.5) / n;
    let cos_half = (std::f64::consts::PI / n).cos();
    let (rc, ro) = (
        spec.cylinder_radius * cos_half,
        spec.orifice_radius * cos_half,
    );
    let band = (spec.y_cone_top - spec.y_cone_bottom) / f64::from(spec.cone_bands);
    let r1 = rc + (ro - rc) / f64::from(spec.cone_bands); // lower edge of the top cone band
    // Meridional plane: radial coordinate ρ, height y. Cylinder facet: ρ = rc. Cone facet
    // line from (rc, y_ct) to (r1, y_ct − band); inward normals.
    let y_ct = spec.y_cone_top;
    let cone_dir = Vec3::new(r1 - rc, -band, 0.0).normalize(); // (ρ, y)
    let cone_n = Vec3::new(-cone_dir.y, cone_dir.x, 0.0); // rotate +90°: points inward/up
    let cone_n = if cone_n.x < 0.0 { cone_n } else { -cone_n };
    let radial = Vec3::new(theta.cos(), 0.0, theta.sin());
    let to3 = |rho: f64, y: f64| {
        Vec3::new(
            spec.axis_x + rho * theta.cos(),
            y,
            spec.axis_z + rho * theta.sin(),
        )
    };
    let dir3 = |v: Vec3| radial * v.x + Vec3::new(0.0, v.y, 0.0);
    let r = 1e-3;
    let gap = r - 2e-5; // centre-to-plane distance: 20 µm overlap with each face
    // Centre: ρ = rc − gap, and distance gap from the cone line.
    let rho = rc - gap;
    // Point on the cone line at y: ρ_line(y) = rc + (y − y_ct)·(r1 − rc)/(−band); solve
    // (c − p0)·n = gap for y.
    let y = {
        let p0 = Vec3::new(rc, y_ct, 0.0);
        // (rho − rc)·n.x + (y − y_ct)·n.y = gap
        y_ct + (gap - (rho - p0.x) * cone_n.x) / cone_n.y
    };
    let centre = to3(rho, y);
    let planes = vec![
        PlaneWall {
            point: to3(rc, y_ct),
            normal: -radial,
        },
        PlaneWall {
            point: to3(rc, y_ct),
            normal: dir3(cone_n),
        },
    ];
    let mut cfg_mesh = lsd_config(&[2500.0], 1000.0, 0.5, 0.5);
    cfg_mesh.meshes.push(MeshWallConfig {
        mesh: mesh.clone(),
        one_sided: true,
    });
    let mut cfg_planes = lsd_config(&[2500.0], 1000.0, 0.5, 0.5);
    cfg_planes.planes = planes;
    let p = one(2.0 * r, [centre.x, centre.y, centre.z], [0.0, 0.0, 0.0]);
    let mut a = Solver::new(&cfg_mesh, &p).unwrap();
    let mut b = Solver::new(&cfg_planes, &p).unwrap();
    a.refresh_forces();
    b.refresh_forces();
    assert_eq!(a.stats().contacts, 2);
    assert_eq!(b.stats().contacts, 2);
    let (fa, fb) = (a.forces()[0], b.forces()[0]);
    eprintln!(
        "walls: hopper seam, |F_mesh - F_planes|/|F_planes| = {:.2e}",
        (fa - fb).norm() / fb.norm()
    );
    // Same contacts up to the rounding of the STL-free procedural vertices (1e-9 relative).
    assert!(
        (fa - fb).norm() < 1e-9 * fb.norm(),
        "mesh {fa:?} vs planes {fb:?}"
    );
    // Expected magnitude: two springs of kn·20 µm.
    assert!(
        (fb.norm() - 1000.0 * 2e-5 * (2.0 + 2.0 * cone_n.dot(&Vec3::new(-1.0, 0.0, 0.0))).sqrt())
            .abs()
            < 1e-9
    );
    // Just above the seam, touching only the cylinder: one contact, the plane's force.
    let c2 = to3(rc - gap, y_ct + 0.6 * r);
    let p2 = one(2.0 * r, [c2.x, c2.y, c2.z], [0.0, 0.0, 0.0]);
    let mut a2 = Solver::new(&cfg_mesh, &p2).unwrap();
    a2.refresh_forces();
    assert_eq!(a2.stats().contacts, 1);
    let f2 = a2.forces()[0];
    assert!((f2 - (-radial) * (1000.0 * 2e-5)).norm() < 1e-9, "{f2:?}");
}

#[test]
fn grazing_impacts_gain_no_energy() {
    // LAMMPS' wall/gran hooke/history gained up to 34 % kinetic energy at μ = 0.5 and ~76°
    // (validation.md §3.9). Impacts at 5°…85° from the normal, μ = 0.5, on the plane, on mesh
    // faces and exactly on a mesh seam: with e = 0.5 the energy after the impact (translation
    // + rotation) must be below the energy before; with e = 1 (no dashpot at all) friction
    // can only dissipate, so it may exceed it only by the integrator's error (0.5 %, measured
    // ≤ 0.1 %).
    for e in [0.5, 1.0] {
        for (mesh, x0) in [(false, 0.003), (true, 0.003), (true, 0.0)] {
            for deg in [5.0f64, 20.0, 45.0, 60.0, 76.0, 85.0] {
                let mut cfg = floor_cfg(mesh, 0.5, e);
                cfg.gravity = Vec3::zeros();
                let sp = 1.0;
                let (s_, c_) = deg.to_radians().sin_cos();
                let p = one(
                    2e-3,
                    [x0, -0.004 * s_ / c_.max(0.05) * 0.0, 0.00105],
                    [0.0, sp * s_, -sp * c_],
                );
                let mut s = Solver::new(&cfg, &p).unwrap();
                let e0 = s.kinetic_energy();
                let mut touched = false;
                for _ in 0..200_000 {
                    s.step().unwrap();
                    let z = s.positions()[0].z;
                    if z < 1e-3 {
                        touched = true;
                    } else if touched && z > 1.002e-3 {
                        break;
                    }
                }
                assert!(touched);
                let e1 = s.kinetic_energy();
                let bound = if e < 1.0 { 1.0 } else { 1.005 };
                eprintln!(
                    "walls: grazing e {e} mesh {mesh} x0 {x0} θ {deg}: E_after/E_before = {:.5}",
                    e1 / e0
                );
                assert!(
                    e1 < bound * e0,
                    "e {e} mesh {mesh} x0 {x0} angle {deg}: {e1} vs {e0}"
                );
            }
        }
    }
}

#[test]
fn fast_particles_do_not_leak_through_faces_edges_or_vertices() {
    // A closed 12-triangle box (inward normals). One sphere at a time is shot from the centre
    // at a face centre, an edge midpoint or a corner, so fast that its deepest overlap is
    // 15 % of its diameter (v = 0.15 d √(k/m), 2.9 m/s), at the largest user dt the
    // stability check accepts. It must come back: its centre stays inside the box, at least
    // r·(1 − 2·0.2) from every face (the guard's overlap limit, counted for two faces at an
    // edge), and it ends inside.
    let l = 0.02;
    let d = 2e-3;
    let r = 0.5 * d;
    let m = mass(2500.0, d);
    let v = 0.15 * d * (1000.0 / m).sqrt();
    let mut targets = Vec::new();
    for a in 0..3 {
        for s in [-1.0, 1.0] {
            let mut t = Vec3::zeros();
            t[a] = s;
            targets.push(t); // faces
        }
    }
    for a in 0..3 {
        for s1 in [-1.0, 1.0] {
            for s2 in [-1.0, 1.0] {
                let mut t = Vec3::zeros();
                t[(a + 1) % 3] = s1;
                t[(a + 2) % 3] = s2;
                targets.push(t); // edges
            }
        }
    }
    for sx in [-1.0, 1.0] {
        for sy in [-1.0, 1.0] {
            for sz in [-1.0, 1.0] {
                targets.push(Vec3::new(sx, sy, sz)); // corners
            }
        }
    }
    for integ in [
        IntegratorKind::SymplecticEuler,
        IntegratorKind::VelocityVerlet,
    ] {
        let mut cfg = lsd_config(&[2500.0], 1000.0, 1.0, 0.5);
        cfg.integrator = integ;
        cfg.meshes.push(MeshWallConfig {
            mesh: box_mesh([0.0; 3], [l; 3], true),
            one_sided: true,
        });
        // Largest accepted user dt.
        let probe = Solver::new(&cfg, &one(d, [0.5 * l; 3], [0.0; 3])).unwrap();
        let dt = 0.999 * stability_limit(integ) * probe.collision_time();
        cfg.time_step = TimeStepRule::Fixed { dt, force: false };
        for t in &targets {
            let dir = t.normalize();
            let p = one(d, [0.5 * l; 3], [v * dir.x, v * dir.y, v * dir.z]);
            let mut s = Solver::new(&cfg, &p).unwrap();
            let mut min_clear = f64::INFINITY;
            for _ in 0..(0.02 / v / dt) as usize {
                s.step().unwrap();
                let x = s.positions()[0];
                for k in 0..3 {
                    min_clear = min_clear.min(x[k]).min(l - x[k]);
                }
            }
            eprintln!(
                "walls: leak {integ:?} target {t:?}: closest centre-to-face {:.3} r",
                min_clear / r
            );
            assert!(
                min_clear > r * (1.0 - 2.0 * 0.2),
                "{integ:?} target {t:?}: clearance {min_clear}"
            );
            let x = s.positions()[0];
            assert!(
                x.iter().all(|c| *c > r && *c < l - r),
                "{integ:?} target {t:?}: ended at {x:?}"
            );
        }
    }
}

#[test]
fn only_particles_near_a_wall_query_it() {
    // Candidates (triangles or planes within r + skin) are found at each rebuild; a sphere
    // 10 mm above the triangulated floor has none, one resting on it has the triangles under it.
    let mut t = ParticleTable::default();
    t.push(1, 1, 2e-3, [0.003, 0.004, 0.01]);
    t.push(2, 1, 2e-3, [0.013, 0.004, 0.00099]);
    let s = Solver::new(&floor_cfg(true, 0.5, 0.5), &t).unwrap();
    assert_eq!(s.wall_candidates(0), 0);
    assert!(
        (1..=8).contains(&s.wall_candidates(1)),
        "{}",
        s.wall_candidates(1)
    );
}
