//! Integration tests of polydem-seed: packing fractions against closed forms, no overlap over
//! randomised cases, exact quantities, determinism, the MFiX hopper tutorial bed, errors.

use std::collections::HashMap;
use std::path::PathBuf;

use polydem_core::ParticleTable;
use polydem_core::csv_schema::CsvError;
use polydem_core::rng::{StreamRng, stream};
use polydem_geometry::{HopperParams, Point3, WallMesh, hopper, read_stl};
use polydem_psd::Psd;
use polydem_seed::*;
use rand::RngExt as _;

fn jit(seed: u64) -> StreamRng {
    stream(seed, "seed/jitter/1")
}

fn mfix_stl() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/mfix/hopper.stl")
}

/// Seed from a list of given diameters.
fn seed_given(
    seeder: &mut Seeder,
    spec: &PhaseSpec,
    region: &Region<'_>,
    ds: &[f64],
    d_max: Option<f64>,
    seed: u64,
) -> Result<SeedReport, SeedError> {
    let mut it = ds.iter().map(|&d| Ok::<f64, CsvError>(d));
    seeder.seed(
        spec,
        region,
        Diameters::Stream {
            iter: &mut it,
            d_max,
        },
        &mut jit(seed),
    )
}

/// Smallest `|x_i − x_j| − (d_i + d_j)/2` over all pairs closer than the largest diameter
/// (a cell grid with cells of the largest diameter; the 27 neighbouring cells hold every
/// pair that could touch). Returns +inf when no pair is that close.
fn min_gap(t: &ParticleTable) -> f64 {
    let dm = t.d.iter().fold(0.0f64, |a, &d| a.max(d));
    let key = |i: usize| [t.x[i], t.y[i], t.z[i]].map(|v| (v / dm).floor() as i64);
    let mut cells: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
    for i in 0..t.len() {
        cells.entry(key(i)).or_default().push(i);
    }
    let mut best = f64::INFINITY;
    for i in 0..t.len() {
        let c = key(i);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(v) = cells.get(&[c[0] + dx, c[1] + dy, c[2] + dz]) {
                        for &j in v {
                            if j <= i {
                                continue;
                            }
                            let e = [t.x[i] - t.x[j], t.y[i] - t.y[j], t.z[i] - t.z[j]];
                            let dist = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();
                            best = best.min(dist - 0.5 * (t.d[i] + t.d[j]));
                        }
                    }
                }
            }
        }
    }
    best
}

/// The same check by brute force, for small tables (validates the grid check itself).
fn min_gap_brute(t: &ParticleTable) -> f64 {
    let mut best = f64::INFINITY;
    for i in 0..t.len() {
        for j in i + 1..t.len() {
            let e = [t.x[i] - t.x[j], t.y[i] - t.y[j], t.z[i] - t.z[j]];
            let dist = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();
            best = best.min(dist - 0.5 * (t.d[i] + t.d[j]));
        }
    }
    best
}

fn sphere_volume(d: f64) -> f64 {
    std::f64::consts::FRAC_PI_6 * d * d * d
}

// ---------------------------------------------------------------------------------------
// Packing fractions

/// Zero clearance, monodisperse, cubic: a box of exactly `n_k` pitches per axis holds
/// `n_a n_h n_b` particles and packs π/6 of its volume. The box is made `1 + 1e-9` larger so
/// that round-off cannot decide whether the last row fits, which lowers φ by the factor
/// `(1 + 1e-9)^-3`; the tolerance 1e-12 is round-off on a sum of 10⁴ volumes.
#[test]
fn cubic_zero_clearance_packs_pi_over_six() {
    let d = 1e-3;
    let n = [30u64, 40, 20];
    let hi = [0, 1, 2].map(|k| n[k] as f64 * d * (1.0 + 1e-9));
    let region = Region::new_box([0.0; 3], hi).unwrap();
    let lat = LatticeParams::new(LatticeKind::Cubic, 0.0, [1.0; 3], 0.0, [1.0; 3]).unwrap();
    let total = n[0] * n[1] * n[2];
    let mut spec = PhaseSpec::new(1, lat, Quantity::Count(total));
    spec.wall_clearance = Some(0.5 * d);
    let ds = vec![d; total as usize];
    let mut s = Seeder::new();
    let rep = seed_given(&mut s, &spec, &region, &ds, None, 1).unwrap();
    let exact = CUBIC_FRACTION / (1.0f64 + 1e-9).powi(3);
    assert!(
        (rep.solids_fraction / exact - 1.0).abs() < 1e-12,
        "{}",
        rep.solids_fraction
    );
    assert_eq!(format!("{CUBIC_FRACTION:.4}"), "0.5236");
    assert_eq!(rep.layout_dims, [30, 40, 20]);
    // One more does not fit, and the error says the exact capacity.
    spec.quantity = Quantity::Count(total + 1);
    let e = seed_given(
        &mut Seeder::new(),
        &spec,
        &region,
        &vec![d; total as usize + 1],
        None,
        1,
    )
    .unwrap_err();
    assert!(
        matches!(e, SeedError::RegionTooSmall { capacity, .. } if capacity == total),
        "{e}"
    );
    // Touching spheres: gaps are 0 up to round-off (1e-15 m on 1e-3 m pitches).
    assert!(min_gap(s.particles()).abs() < 1e-15);
}

/// HCP with zero clearance: in a box `L_a = (2n_a + 1)R`, `L_b = (√3(n_b − 1) + √3/3 + 2)R`,
/// `L_h = (2√(2/3)(n_h − 1) + 2)R` every row holds `n_a` sites (odd rows shifted by R),
/// every layer `n_b` rows (B layers shifted by √3R/3), and there are `n_h` layers. So
///
/// `φ_box = N (π/6) d³ / V = π/(3√2) · Π_k n_k p_k / L_k`,
///
/// with periods `p = (2R, 2√(2/3)R, √3R)` whose product `4√2 R³` is the volume per HCP
/// site. The product is the finite-size correction: `1 − O(R/L)` per axis
/// (`2n_a/(2n_a+1)`, …), → 1 for a large box. Checked to 1e-12 (round-off), and the 5 %
/// default clearance lowers φ by exactly (1.05)⁻³ at equal counts.
#[test]
fn hcp_packs_pi_over_three_root_two_with_finite_size_correction() {
    let d = 1e-3;
    let n = [24u64, 30, 20]; // a, h (layers), b (rows)
    let s3 = 3f64.sqrt();
    let lay = 2.0 * (2.0f64 / 3.0).sqrt();
    let mut phis = Vec::new();
    for spacing in [0.0, 0.05] {
        let r = 0.5 * d * (1.0 + spacing);
        let la = (2.0 * n[0] as f64 + 1.0) * r;
        let lh = (lay * (n[1] as f64 - 1.0) + 2.0) * r;
        let lb = (s3 * (n[2] as f64 - 1.0) + s3 / 3.0 + 2.0) * r;
        let hi = [la, lh, lb].map(|l| l * (1.0 + 1e-9));
        let region = Region::new_box([0.0; 3], hi).unwrap();
        let lat = LatticeParams::new(LatticeKind::Hex, spacing, [1.0; 3], 0.0, [1.0; 3]).unwrap();
        let total = n[0] * n[1] * n[2];
        let mut spec = PhaseSpec::new(1, lat, Quantity::Count(total));
        spec.wall_clearance = Some(r); // default 1.05·d/2 equals R at 5 %
        let mut s = Seeder::new();
        let rep = seed_given(&mut s, &spec, &region, &vec![d; total as usize], None, 1).unwrap();
        let p = [2.0 * r, lay * r, s3 * r];
        let l = [la, lh, lb].map(|l| l * (1.0 + 1e-9));
        let corr: f64 = (0..3).map(|k| n[k] as f64 * p[k] / l[k]).product();
        let closed = HCP_FRACTION / (1.0 + spacing).powi(3) * corr;
        assert!(
            (rep.solids_fraction / closed - 1.0).abs() < 1e-12,
            "{} vs {closed}",
            rep.solids_fraction
        );
        // Per site: volume of a sphere over 4√2 R³ is exactly the lattice fraction.
        let per_site = sphere_volume(d) / (p[0] * p[1] * p[2]);
        assert!((per_site / (HCP_FRACTION / (1.0 + spacing).powi(3)) - 1.0).abs() < 1e-14);
        assert_eq!(format!("{HCP_FRACTION:.4}"), "0.7405");
        assert!((HCP_FRACTION - std::f64::consts::PI / (3.0 * 2f64.sqrt())).abs() < 1e-15);
        // Region too small by one: the capacity is exact.
        spec.quantity = Quantity::Count(total + 1);
        let e = seed_given(
            &mut Seeder::new(),
            &spec,
            &region,
            &vec![d; total as usize + 1],
            None,
            1,
        )
        .unwrap_err();
        assert!(
            matches!(e, SeedError::RegionTooSmall { capacity, .. } if capacity == total),
            "{e}"
        );
        if spacing == 0.0 {
            assert!(min_gap(s.particles()).abs() < 1e-15);
            // The correction for this box: 48/49 · 0.9926 · 0.9762 (a, h, b) = 0.9492.
            assert!((corr - 0.9492).abs() < 5e-4, "{corr}");
        } else {
            assert!((min_gap(s.particles()) - 0.05 * d).abs() < 1e-15);
        }
        phis.push(rep.solids_fraction);
    }
    assert!((phis[1] / phis[0] - 1.05f64.powi(-3)).abs() < 1e-12);
}

// ---------------------------------------------------------------------------------------
// No overlap, inside, clear of walls: randomised cases

/// Seeded loop over lattices, clearances, space and randomness factors, gravity (axis and
/// tilted), fill modes, box and hopper regions, diameter ratios up to 10, one or two phases.
/// Every case checks: no two particles overlap (gap ≥ −1e-15 m, round-off on touching
/// spheres at zero clearance; strictly ≥ 0 otherwise is implied by the lattice bound), every
/// centre inside the region and at least the wall clearance from box faces and mesh
/// facets (same round-off), and the count exactly as requested (when the region is too
/// small, the reported capacity is then seeded exactly).
#[test]
fn property_no_overlap_inside_clear_of_walls() {
    let mut rng = stream(2024, "test/property");
    let wall = WallMesh::new(&hopper(&HopperParams::mfix_tutorial())).unwrap();
    let mut cases = 0;
    let mut too_small = 0;
    for case in 0..80 {
        let kind = if rng.random::<f64>() < 0.5 {
            LatticeKind::Cubic
        } else {
            LatticeKind::Hex
        };
        let spacing = if rng.random::<f64>() < 0.2 {
            0.0
        } else {
            0.5 * rng.random::<f64>()
        };
        let tilted = rng.random::<f64>() < 0.25;
        let f = |r: &mut StreamRng| {
            if r.random::<f64>() < 0.15 {
                0.0
            } else {
                2.0 * r.random::<f64>()
            }
        };
        let g = |r: &mut StreamRng| r.random::<f64>();
        let (space, randf, gravity) = if tilted {
            let (a, b) = (f(&mut rng), g(&mut rng));
            let gv = [rng.random::<f64>() - 0.5, -1.0, rng.random::<f64>() - 0.5];
            ([a; 3], [b; 3], gv)
        } else {
            let axis = rng.random_range(0..3usize);
            let mut gv = [0.0; 3];
            gv[axis] = if rng.random::<f64>() < 0.5 { -9.8 } else { 9.8 };
            (
                [f(&mut rng), f(&mut rng), f(&mut rng)],
                [g(&mut rng), g(&mut rng), g(&mut rng)],
                gv,
            )
        };
        let randomness = if rng.random::<f64>() < 0.2 {
            0.0
        } else {
            rng.random::<f64>()
        };
        let lat = LatticeParams::new(kind, spacing, space, randomness, randf).unwrap();
        let d_max = 1e-3 * (1.0 + 3.0 * rng.random::<f64>());
        let ratio = 1.0 + 9.0 * rng.random::<f64>(); // up to 10
        let use_wall = rng.random::<f64>() < 0.3;
        let (lo, hi) = if use_wall {
            (
                [0.0, -0.013, 0.0],
                [0.125, 0.03 + 0.05 * rng.random::<f64>(), 0.125],
            )
        } else {
            let lo = [rng.random::<f64>() - 0.5, 0.1 * rng.random::<f64>(), -0.2];
            let hi = [0, 1, 2].map(|k| lo[k] + d_max * (4.0 + 16.0 * rng.random::<f64>()));
            (lo, hi)
        };
        let region = if use_wall {
            Region::in_wall(lo, hi, &wall).unwrap()
        } else {
            Region::new_box(lo, hi).unwrap()
        };
        let n = rng.random_range(1..1500u64);
        let ds: Vec<f64> = (0..n)
            .map(|_| d_max / ratio + (d_max - d_max / ratio) * rng.random::<f64>())
            .collect();
        let mut spec = PhaseSpec::new(1, lat, Quantity::Count(n));
        spec.gravity = gravity;
        spec.fill = if rng.random::<f64>() < 0.3 {
            Fill::Spread
        } else {
            Fill::BottomUp
        };
        if rng.random::<f64>() < 0.3 {
            spec.wall_clearance = Some(0.5 * d_max * (1.0 + rng.random::<f64>()));
        }
        let mut seeder = Seeder::new();
        let mut reports = Vec::new();
        match seed_given(&mut seeder, &spec, &region, &ds, Some(d_max), case) {
            Ok(r) => reports.push(r),
            Err(SeedError::RegionTooSmall {
                capacity,
                requested,
                ..
            }) => {
                assert_eq!(requested, n);
                assert!(capacity < n);
                too_small += 1;
                assert_eq!(seeder.particles().len(), 0, "a failed seed changes nothing");
                spec.quantity = Quantity::Count(capacity);
                let r = seed_given(
                    &mut seeder,
                    &spec,
                    &region,
                    &ds[..capacity as usize],
                    Some(d_max),
                    case,
                )
                .unwrap();
                reports.push(r);
            }
            Err(e) => panic!("case {case}: {e}"),
        }
        // Sometimes a second phase of another size on top, in the same region.
        if rng.random::<f64>() < 0.4 {
            let d2 = 1e-3 * (1.0 + 3.0 * rng.random::<f64>());
            let n2 = rng.random_range(1..400u64);
            let ds2: Vec<f64> = (0..n2)
                .map(|_| d2 * (0.5 + 0.5 * rng.random::<f64>()))
                .collect();
            let mut spec2 = spec;
            spec2.phase = 2;
            spec2.quantity = Quantity::Count(n2);
            spec2.wall_clearance = None;
            let before = seeder.particles().len();
            match seed_given(&mut seeder, &spec2, &region, &ds2, Some(d2), case + 1000) {
                Ok(r) => reports.push(r),
                Err(SeedError::RegionTooSmall { .. }) => {
                    assert_eq!(seeder.particles().len(), before)
                }
                Err(e) => panic!("case {case} phase 2: {e}"),
            }
        }
        let t = seeder.particles();
        let gap = min_gap(t);
        assert!(gap >= -1e-15, "case {case}: overlap {gap} ({spec:?})");
        if t.len() < 600 {
            assert!(
                min_gap_brute(t) >= -1e-15,
                "case {case}: brute-force check finds an overlap"
            );
        }
        for r in &reports {
            let c = r.wall_clearance;
            assert!(c >= 0.5 * r.d_max);
            for i in r.first_index..r.first_index + r.count as usize {
                let p = t.pos(i);
                assert!(t.d[i] <= r.d_max);
                for k in 0..3 {
                    assert!(
                        p[k] >= lo[k] + c - 1e-15 && p[k] <= hi[k] - c + 1e-15,
                        "case {case}: outside box"
                    );
                }
                if use_wall {
                    let q = Point3::from(p);
                    assert!(wall.is_inside(&q), "case {case}: outside the hopper");
                    assert!(
                        wall.distance(&q) >= c - 1e-15,
                        "case {case}: within clearance of a facet"
                    );
                }
            }
        }
        let requested: u64 = reports.iter().map(|r| r.count).sum();
        assert_eq!(t.len() as u64, requested);
        cases += 1;
    }
    assert_eq!(cases, 80);
    // The loop exercises both outcomes.
    assert!(too_small > 5 && too_small < 75, "{too_small}");
}

// ---------------------------------------------------------------------------------------
// Quantities

fn tutorial_psd() -> Psd {
    Psd::normal(2e-3, 2e-4, Some(1e-3), Some(3e-3)).unwrap()
}

/// Count from the exact mean volume (MFiX's formula with V̄ exact): N = ⌊φV/V̄⌋ and
/// N = ⌊M/(ρV̄)⌋ exactly; counts exact; same seed → bit-identical tables.
#[test]
fn sampled_quantities_are_exact_and_deterministic() {
    let psd = tutorial_psd();
    let sampler = psd.sampler();
    let region = Region::new_box([0.0; 3], [0.05, 0.08, 0.05]).unwrap();
    let vbar = psd.mean_volume();
    let lat = LatticeParams::new(LatticeKind::Hex, 0.05, [1.0; 3], 0.7, [1.0; 3]).unwrap();
    let run = |q: Quantity, seed: u64| {
        let spec = PhaseSpec::new(1, lat, q);
        let mut s = Seeder::new();
        let mut prng = stream(seed, "seed/psd/1");
        let rep = s
            .seed(
                &spec,
                &region,
                Diameters::Sampled {
                    dist: &sampler,
                    rng: &mut prng,
                },
                &mut jit(seed),
            )
            .unwrap();
        (rep, s.into_particles())
    };
    let (r, t) = run(Quantity::SolidsFraction(0.1), 7);
    assert_eq!(r.count, (0.1 * region.volume() / vbar).floor() as u64);
    assert_eq!(t.len() as u64, r.count);
    let (r, _) = run(
        Quantity::Mass {
            total: 0.05,
            density: 2500.0,
        },
        7,
    );
    assert_eq!(r.count, (0.05 / (2500.0 * vbar)).floor() as u64);
    assert!((r.mass.unwrap() - 2500.0 * r.particle_volume).abs() < 1e-18);
    let (r, _) = run(Quantity::Count(1234), 7);
    assert_eq!(r.count, 1234);
    // Determinism.
    let (_, a) = run(Quantity::SolidsFraction(0.1), 7);
    let (_, b) = run(Quantity::SolidsFraction(0.1), 7);
    let (_, c) = run(Quantity::SolidsFraction(0.1), 8);
    let bits = |t: &ParticleTable| -> Vec<u64> {
        t.x.iter()
            .chain(&t.y)
            .chain(&t.z)
            .chain(&t.d)
            .map(|v| v.to_bits())
            .collect()
    };
    assert_eq!(bits(&a), bits(&b));
    assert_ne!(bits(&a), bits(&c));
    assert!(a.d.iter().all(|&d| (1e-3..=3e-3).contains(&d)));
}

/// Streams: the smallest prefix whose volume (mass) reaches the target — exact to one
/// particle: Σ_{i<N} v_i ≥ target > Σ_{i<N−1} v_i. Running out says how many more.
#[test]
fn stream_quantities_are_exact_to_one_particle() {
    let psd = tutorial_psd();
    let sampler = psd.sampler();
    let mut prng = stream(3, "psd");
    let ds: Vec<f64> = (0..20000).map(|_| sampler.sample(&mut prng)).collect();
    let region = Region::new_box([0.0; 3], [0.05, 0.1, 0.05]).unwrap();
    let lat = LatticeParams::default();
    for q in [
        Quantity::SolidsFraction(0.1),
        Quantity::Mass {
            total: 0.05,
            density: 2500.0,
        },
    ] {
        let spec = PhaseSpec::new(1, lat, q);
        for d_max in [None, Some(3e-3)] {
            let r = seed_given(&mut Seeder::new(), &spec, &region, &ds, d_max, 1).unwrap();
            let n = r.count as usize;
            let (target, per) = match q {
                Quantity::SolidsFraction(f) => (f * region.volume(), 1.0),
                Quantity::Mass { total, density } => (total, density),
                Quantity::Count(_) => unreachable!(),
            };
            let acc = |m: usize| ds[..m].iter().map(|&d| per * sphere_volume(d)).sum::<f64>();
            assert!(acc(n) >= target && acc(n - 1) < target, "{q}: {n}");
            match d_max {
                Some(m) => assert_eq!(r.d_max, m),
                None => assert_eq!(r.d_max, ds[..n].iter().fold(0.0f64, |a, &d| a.max(d))),
            }
        }
        // Too short a stream: the error says how much more is needed.
        let spec = PhaseSpec::new(1, lat, q);
        let short = &ds[..100];
        let e = seed_given(&mut Seeder::new(), &spec, &region, short, None, 1).unwrap_err();
        match e {
            SeedError::StreamExhausted {
                taken,
                more_diameters,
                more_amount,
                ..
            } => {
                assert_eq!(taken, 100);
                let per = if matches!(q, Quantity::Mass { .. }) {
                    2500.0
                } else {
                    1.0
                };
                let target = if per == 1.0 {
                    0.1 * region.volume()
                } else {
                    0.05
                };
                let have: f64 = short.iter().map(|&d| per * sphere_volume(d)).sum();
                assert!((more_amount - (target - have)).abs() < 1e-12 * target);
                let est = ((target - have) / (have / 100.0)).ceil() as u64;
                assert_eq!(more_diameters, est);
                assert!(e.to_string().contains("more"), "{e}");
            }
            e => panic!("{e}"),
        }
    }
    // Count: exactly how many more diameters.
    let spec = PhaseSpec::new(1, lat, Quantity::Count(150));
    let e = seed_given(&mut Seeder::new(), &spec, &region, &ds[..100], None, 1).unwrap_err();
    assert!(
        matches!(
            e,
            SeedError::StreamExhausted {
                taken: 100,
                more_diameters: 50,
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("50 more"), "{e}");
    // An endless stream for a fraction the region cannot hold: reading stops as soon as
    // the stream holds more diameters than the region has sites, and the error says so.
    let small = Region::new_box([0.0; 3], [0.01; 3]).unwrap();
    let spec = PhaseSpec::new(1, lat, Quantity::SolidsFraction(0.6));
    let mut read = 0u64;
    let mut endless = std::iter::repeat_with(|| {
        read += 1;
        Ok::<f64, CsvError>(2e-3)
    });
    let e = Seeder::new()
        .seed(
            &spec,
            &small,
            Diameters::Stream {
                iter: &mut endless,
                d_max: None,
            },
            &mut jit(1),
        )
        .unwrap_err();
    match e {
        SeedError::RegionTooSmall {
            at_least: true,
            requested,
            capacity,
            ..
        } => {
            assert!(
                capacity < requested && requested <= 1000,
                "{capacity} {requested}"
            );
        }
        e => panic!("{e}"),
    }
    assert!(read <= 1000, "{read}");
    // A diameter above the given maximum is an error naming it.
    let e = seed_given(&mut Seeder::new(), &spec, &region, &ds, Some(2e-3), 1).unwrap_err();
    assert!(matches!(e, SeedError::DiameterAboveMax { .. }), "{e}");
}

// ---------------------------------------------------------------------------------------
// Phases, gravity

/// Two phases in one box stack without overlap: every phase-2 centre lies at least
/// `R₂ + d₁/2` above every phase-1 top (the layout starts there), and the pairwise check
/// over both holds.
#[test]
fn phases_stack_without_overlap() {
    let region = Region::new_box([0.0; 3], [0.03, 0.06, 0.03]).unwrap();
    let mut s = Seeder::new();
    let spec1 = PhaseSpec::new(1, LatticeParams::default(), Quantity::Count(1000));
    let ds1: Vec<f64> = (0..1000)
        .map(|i| 1e-3 + 1e-3 * (i % 7) as f64 / 7.0)
        .collect();
    let r1 = seed_given(&mut s, &spec1, &region, &ds1, Some(2e-3), 1).unwrap();
    let spec2 = PhaseSpec::new(
        2,
        LatticeParams::of_kind(LatticeKind::Cubic),
        Quantity::Count(200),
    );
    let r2 = seed_given(&mut s, &spec2, &region, &vec![4e-3; 200], None, 2).unwrap();
    let t = s.particles();
    let top1 = (0..1000)
        .map(|i| t.y[i] + 0.5 * t.d[i])
        .fold(f64::MIN, f64::max);
    let low2 = (1000..1200).map(|i| t.y[i]).fold(f64::MAX, f64::min);
    assert!(low2 >= top1 + 0.5 * 4e-3, "{low2} vs {top1}");
    assert!(min_gap(t) > 0.0);
    assert_eq!(t.phase[999], 1);
    assert_eq!(t.phase[1000], 2);
    assert_eq!(t.id, (0..1200).collect::<Vec<u64>>());
    assert_eq!(r1.count + r2.count, 1200);
    // A third phase that no longer fits: the error, and nothing changes.
    let spec3 = PhaseSpec::new(3, LatticeParams::default(), Quantity::Count(5000));
    let e = seed_given(&mut s, &spec3, &region, &vec![2e-3; 5000], None, 3).unwrap_err();
    assert!(matches!(e, SeedError::RegionTooSmall { .. }));
    assert_eq!(s.particles().len(), 1200);
    assert!(e.to_string().starts_with("region holds at most"), "{e}");
    // Restarting from the written particles stacks exactly as continuing would.
    let mut again = Seeder::from_particles(s.particles().clone());
    let spec4 = PhaseSpec::new(4, LatticeParams::default(), Quantity::Count(50));
    seed_given(&mut again, &spec4, &region, &vec![2e-3; 50], None, 4).unwrap();
    seed_given(&mut s, &spec4, &region, &vec![2e-3; 50], None, 4).unwrap();
    assert_eq!(again.particles(), s.particles());
    assert_eq!(s.particles().id[1249], 1249);
}

/// Bottom-up means against gravity: with gravity +x a partial fill occupies the high-x end.
#[test]
fn bottom_up_is_against_gravity() {
    let region = Region::new_box([0.0; 3], [0.05, 0.02, 0.02]).unwrap();
    for (g, axis, high) in [
        ([9.8, 0.0, 0.0], 0, true),
        ([0.0, -9.8, 0.0], 1, false),
        ([0.0, 0.0, -1.0], 2, false),
    ] {
        let mut spec = PhaseSpec::new(1, LatticeParams::default(), Quantity::Count(500));
        spec.gravity = g;
        let mut s = Seeder::new();
        seed_given(&mut s, &spec, &region, &vec![1e-3; 500], None, 1).unwrap();
        let t = s.particles();
        let c: Vec<f64> = (0..t.len()).map(|i| t.pos(i)[axis]).collect();
        let (mn, mx) = c
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
        let (lo, hi) = region.bounds();
        if high {
            assert!(mx > hi[axis] - 2e-3 && mn > lo[axis] + 0.5 * (hi[axis] - lo[axis]));
        } else {
            assert!(mn < lo[axis] + 2e-3 && mx < hi[axis] - 0.5 * (hi[axis] - lo[axis]));
        }
    }
}

/// Spread fill uses the whole region: the N centres reach both ends of the box.
#[test]
fn spread_covers_the_region() {
    let region = Region::new_box([0.0; 3], [0.02, 0.04, 0.02]).unwrap();
    let mut spec = PhaseSpec::new(1, LatticeParams::default(), Quantity::Count(300));
    spec.fill = Fill::Spread;
    let mut s = Seeder::new();
    let r = seed_given(&mut s, &spec, &region, &vec![1e-3; 300], None, 1).unwrap();
    assert!(r.capacity.unwrap() > 300);
    assert!(r.centre_lo[1] < 2e-3 && r.centre_hi[1] > 0.04 - 2e-3, "{r}");
}

// ---------------------------------------------------------------------------------------
// The MFiX tutorial's initial bed

/// MFiX's hopper STL, normal 2 ± 0.2 mm on [1, 3] mm, solids fraction 0.01, HEXA, MFiX's
/// wall exclusion 1.05 · 4 mm (its MAX_RADIUS includes the inlet PSD's 8 mm).
///
/// The region is the domain box ∩ the capped STL, whose exact volume is 1.713190e-3 m³
/// (the LIGGGHTS peer's figure), so N = ⌊0.01 · 1.71319e-3 / 4.3145e-9⌋ = 3970 as the peer
/// used; with MFiX's cut-cell IC_VOL ≈ 1.7178e-3 (mfix-semantics §6.3) the count is 3981.
/// We use the STL volume: it is the volume we seed into, computed exactly, while MFiX's
/// figure depends on its cut-cell grid.
#[test]
fn mfix_tutorial_initial_bed() {
    let wall = WallMesh::new(&read_stl(&mfix_stl()).unwrap()).unwrap();
    let (lo, hi) = ([0.0, -0.013, 0.0], [0.125, 0.16, 0.125]);
    let region = Region::in_wall(lo, hi, &wall).unwrap();
    // Box ⊇ mesh: the clipped volume equals the enclosed volume (round-off, 1e-12).
    assert!((region.volume() / wall.enclosed_volume() - 1.0).abs() < 1e-12);
    assert!(
        (region.volume() - 1.713190e-3).abs() < 1e-9,
        "{}",
        region.volume()
    );
    let psd = tutorial_psd();
    let vbar = psd.mean_volume();
    assert!((vbar / 4.3145e-9 - 1.0).abs() < 1e-4, "{vbar}");
    let sampler = psd.sampler();
    let mut spec = PhaseSpec::new(1, LatticeParams::default(), Quantity::SolidsFraction(0.01));
    spec.wall_clearance = Some(1.05 * 4e-3);
    spec.density = Some(2500.0);
    let mut s = Seeder::new();
    let mut prng = stream(7, "seed/psd/1");
    let r = s
        .seed(
            &spec,
            &region,
            Diameters::Sampled {
                dist: &sampler,
                rng: &mut prng,
            },
            &mut jit(7),
        )
        .unwrap();
    assert_eq!(r.count, 3970);
    let t = s.particles();
    for i in 0..t.len() {
        let p = Point3::from(t.pos(i));
        assert!(wall.is_inside(&p));
        assert!(wall.distance(&p) >= 4.2e-3);
        assert!(t.y[i] >= -0.013 + 4.2e-3);
    }
    assert!(min_gap(t) >= 0.05 * 3e-3 - 1e-15);
    // The bed rests in the tube and the cone: bulk volume ≈ N · 4√2 R³ = 8.8e-5 m³ of
    // lattice plus the 4.2 mm wall shell, far below the cone's 1.8e-4 m³, so no centre
    // reaches the cone top at y = 0.035 (measured: 0.0298; the sites do not depend on the
    // drawn diameters, so this is deterministic). All 16 layers are used.
    let ymax = t.y.iter().fold(f64::MIN, |a, &b| a.max(b));
    assert!(ymax > 0.02 && ymax < 0.035, "ymax {ymax}");
    assert_eq!(r.layers_used, 16);
    assert!(
        (r.solids_fraction - 0.01).abs() < 3e-5,
        "{}",
        r.solids_fraction
    );
    // MFiX's IC_VOL instead gives its 3981.
    let r2 = Seeder::new()
        .seed(
            &spec,
            &region.with_volume(1.7178e-3).unwrap(),
            Diameters::Sampled {
                dist: &sampler,
                rng: &mut stream(7, "seed/psd/1"),
            },
            &mut jit(7),
        )
        .unwrap();
    assert_eq!(r2.count, 3981);
    eprintln!("{r}\nymax = {ymax}");
}

// ---------------------------------------------------------------------------------------
// Errors

#[test]
fn bad_input_is_a_typed_error() {
    assert!(matches!(
        "fcc".parse::<LatticeKind>(),
        Err(SeedError::UnknownLattice { .. })
    ));
    assert!(matches!(
        LatticeParams::new(LatticeKind::Hex, -0.1, [1.0; 3], 0.0, [1.0; 3]),
        Err(SeedError::SpacingOutOfRange { .. })
    ));
    assert!(matches!(
        LatticeParams::new(LatticeKind::Hex, 0.05, [1.0; 3], 1.5, [1.0; 3]),
        Err(SeedError::RandomnessOutOfRange { .. })
    ));
    assert!(matches!(
        LatticeParams::new(LatticeKind::Hex, 0.05, [1.0; 3], 0.5, [1.0, -0.1, 1.0]),
        Err(SeedError::RandFactorOutOfRange { axis: 'y', .. })
    ));
    assert!(matches!(
        LatticeParams::new(LatticeKind::Hex, 0.05, [1.0, 1.0, f64::NAN], 0.5, [1.0; 3]),
        Err(SeedError::SpaceFactorOutOfRange { axis: 'z', .. })
    ));
    assert!(matches!(
        Quantity::from_options(Some(0.1), None, Some(1.0), Some(2500.0)),
        Err(SeedError::SeveralQuantities { .. })
    ));
    assert!(matches!(
        Region::new_box([0.0; 3], [1.0, 0.0, 1.0]),
        Err(SeedError::BadBox { .. })
    ));
    let region = Region::new_box([0.0; 3], [0.01; 3]).unwrap();
    let mut spec = PhaseSpec::new(1, LatticeParams::default(), Quantity::Count(1));
    spec.wall_clearance = Some(1e-4);
    assert!(matches!(
        seed_given(&mut Seeder::new(), &spec, &region, &[1e-3], None, 1),
        Err(SeedError::WallClearanceTooSmall { .. })
    ));
    spec.wall_clearance = None;
    spec.gravity = [0.0; 3];
    assert!(matches!(
        seed_given(&mut Seeder::new(), &spec, &region, &[1e-3], None, 1),
        Err(SeedError::BadGravity { .. })
    ));
    spec.gravity = [1.0, -1.0, 0.0];
    spec.lattice =
        LatticeParams::new(LatticeKind::Hex, 0.05, [1.0, 2.0, 1.0], 0.0, [1.0; 3]).unwrap();
    assert!(matches!(
        seed_given(&mut Seeder::new(), &spec, &region, &[1e-3], None, 1),
        Err(SeedError::AnisotropicFactorsWithTiltedGravity { .. })
    ));
    let spec = PhaseSpec::new(1, LatticeParams::default(), Quantity::Count(2));
    assert!(matches!(
        seed_given(&mut Seeder::new(), &spec, &region, &[1e-3, -1.0], None, 1),
        Err(SeedError::BadDiameter { index: 1, .. })
    ));
}

/// A hole torn across the cone–cylinder fold of the MFiX STL cannot be capped by a plane:
/// seeding inside it is an error (inside/outside and the volume would be undefined).
#[test]
fn stl_with_a_hole_is_rejected_where_closure_matters() {
    let mut mesh = read_stl(&mfix_stl()).unwrap();
    let before = mesh.triangles.len();
    let c = [0.125, 0.035, 0.0625];
    mesh.triangles.retain(|t| {
        let m =
            [0, 1, 2].map(|k| t.iter().map(|&v| mesh.vertices[v as usize][k]).sum::<f64>() / 3.0);
        ((m[0] - c[0]).powi(2) + (m[1] - c[1]).powi(2) + (m[2] - c[2]).powi(2)).sqrt() > 0.012
    });
    assert!(mesh.triangles.len() < before);
    let wall = WallMesh::new(&mesh).unwrap();
    let e = Region::in_wall([0.0, -0.013, 0.0], [0.125, 0.16, 0.125], &wall).unwrap_err();
    assert!(matches!(e, SeedError::UnclosableHole { .. }), "{e}");
    // The intact file closes with its two planar rims.
    let wall = WallMesh::new(&read_stl(&mfix_stl()).unwrap()).unwrap();
    assert!(check_closable(&wall).is_ok());
}
