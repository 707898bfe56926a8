//! Tests of the psd crate against closed forms, quadrature and the KS/chi-square tests.

use std::path::{Path, PathBuf};

use polydem_core::rng;
use polydem_psd::basis::mass_to_number;
use polydem_psd::fit::{Family, fit};
use polydem_psd::mfix::{self, PsdFileName, Region};
use polydem_psd::special::ks_pvalue;
use polydem_psd::{Psd, PsdError, PsdSpec, Shape, Table, lognormal_params};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// KS statistic of `samples` against `psd`'s CDF.
fn ks(psd: &Psd, samples: &mut [f64]) -> (f64, f64) {
    samples.sort_by(f64::total_cmp);
    let n = samples.len() as f64;
    let mut d = 0.0f64;
    for (i, &x) in samples.iter().enumerate() {
        let c = psd.cdf(x);
        d = d.max((i as f64 + 1.0) / n - c).max(c - i as f64 / n);
    }
    (d, ks_pvalue(d, samples.len()))
}

fn draw(psd: &Psd, n: usize, seed: u64) -> Vec<f64> {
    let s = psd.sampler();
    let mut r = rng::stream(seed, "psd");
    (0..n).map(|_| s.sample(&mut r)).collect()
}

/// Composite Simpson integral of f over [a, b] with n (even) panels.
fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    let h = (b - a) / n as f64;
    let mut s = f(a) + f(b);
    for i in 1..n {
        let x = a + h * i as f64;
        s += if i % 2 == 1 { 4.0 } else { 2.0 } * f(x);
    }
    s * h / 3.0
}

fn tutorial_normal() -> Psd {
    Psd::normal(2e-3, 2e-4, Some(1e-3), Some(3e-3)).unwrap()
}

fn tutorial_lognormal() -> Psd {
    Psd::lognormal(4.1e-3, 1e-3, Some(2e-3), Some(8e-3)).unwrap()
}

fn bimodal_shared() -> Option<Psd> {
    let p = repo().join("../shared/mfix/bimodal_psd.txt");
    if !p.exists() {
        return None;
    }
    Some(Psd::tabulated(mfix::read_custom(&p).unwrap().table).unwrap())
}

fn all_continuous() -> Vec<(&'static str, Psd)> {
    let mut v = vec![
        ("normal tutorial [1,3] mm", tutorial_normal()),
        (
            "normal default ±3σ",
            Psd::normal(2e-3, 2e-4, None, None).unwrap(),
        ),
        (
            "normal one-sided",
            Psd::normal(1e-3, 6e-4, Some(2e-4), None).unwrap(),
        ),
        ("lognormal tutorial [2,8] mm", tutorial_lognormal()),
        (
            "lognormal default",
            Psd::lognormal(1e-3, 5e-4, None, None).unwrap(),
        ),
        ("uniform", Psd::uniform(1e-3, 3e-3).unwrap()),
        (
            "custom fixture",
            Psd::tabulated(
                mfix::read_custom(&repo().join("data/psd/bimodal_cdf.txt"))
                    .unwrap()
                    .table,
            )
            .unwrap(),
        ),
        (
            "sieve by mass → number",
            PsdSpec::parse(&format!(
                "custom:file={},basis=mass",
                repo().join("data/psd/sieve_mass_pdf.txt").display()
            ))
            .unwrap()
            .build()
            .unwrap(),
        ),
        (
            "lognormal by mass → number",
            mass_to_number(&Psd::lognormal(2e-3, 5e-4, Some(1e-3), Some(4e-3)).unwrap()).unwrap(),
        ),
        (
            "normal by mass → number",
            mass_to_number(&Psd::normal(2e-3, 4e-4, Some(1e-3), Some(3e-3)).unwrap()).unwrap(),
        ),
        // 0.1 % of the probability: [μ + 3.0902σ, μ + 8σ] holds Q(3.0902) ≈ 1.0e-3.
        (
            "narrow window 0.1%",
            Psd::normal(
                2e-3,
                2e-4,
                Some(2e-3 + 3.0902 * 2e-4),
                Some(2e-3 + 8.0 * 2e-4),
            )
            .unwrap(),
        ),
        (
            "narrow lognormal window",
            Psd::lognormal(1e-3, 5e-4, Some(3.5e-3), Some(5e-3)).unwrap(),
        ),
    ];
    if let Some(b) = bimodal_shared() {
        v.push(("MFiX bimodal_psd.txt", b));
    }
    v
}

#[test]
fn lognormal_parameters_match_mfix_example() {
    // mfix-semantics §1.2: m = 1e-3, s = 5e-4 → μ = −7.019, σ = 0.472 (3 decimals quoted).
    let (mu, sigma) = lognormal_params(1e-3, 5e-4);
    assert!((mu - (-7.019)).abs() < 5e-4, "mu = {mu}");
    assert!((sigma - 0.472).abs() < 5e-4, "sigma = {sigma}");
    // The tutorial inlet: μ = −5.52566, σ = 0.240387 (§6.3).
    let (mu, sigma) = lognormal_params(4.1e-3, 1e-3);
    assert!((mu + 5.52566).abs() < 5e-6 && (sigma - 0.240387).abs() < 5e-7);
    // Default bounds exp(μ ∓ 3σ) (§1.2): 1.937–8.193 mm for the tutorial parameters.
    let d = Psd::lognormal(4.1e-3, 1e-3, None, None).unwrap();
    assert!((d.min() - 1.937e-3).abs() < 1e-6 && (d.max() - 8.193e-3).abs() < 1e-6);
}

#[test]
fn ks_passes_for_every_distribution_at_alpha_0_001() {
    // 10⁵ samples, fixed seed: the sampled values must be indistinguishable from the exact
    // truncated CDF at α = 0.001 (a correct sampler fails this 1 time in 1000 seeds; the
    // seed is fixed, so the test is deterministic).
    for (name, psd) in all_continuous() {
        let mut s = draw(&psd, 100_000, 1);
        assert!(
            s.iter().all(|&d| d >= psd.min() && d <= psd.max()),
            "{name}: value outside bounds"
        );
        let (d, p) = ks(&psd, &mut s);
        eprintln!("psd KS {name}: D = {d:.2e}, p = {p:.3} (10^5 samples, seed 1)");
        assert!(p > 0.001, "{name}: KS D = {d}, p = {p}");
    }
}

#[test]
fn ks_detects_a_wrong_distribution() {
    // The test above can fail: samples of one distribution against a slightly shifted one.
    let a = tutorial_normal();
    let b = Psd::normal(2.01e-3, 2e-4, Some(1e-3), Some(3e-3)).unwrap();
    let mut s = draw(&b, 100_000, 1);
    let (_, p) = ks(&a, &mut s);
    eprintln!("psd KS wrong distribution (mean 2.01 vs 2 mm): p = {p:.2e}");
    assert!(p < 1e-6, "p = {p}");
}

#[test]
fn exact_moments_match_quadrature_of_the_pdf() {
    // Simpson with 20 000 panels on a smooth pdf: relative error ≪ 1e-10. Tables have kinks
    // at rows, so they are integrated bin by bin via their own CDF instead (see below).
    for (name, psd) in all_continuous() {
        if matches!(psd.shape(), Shape::Tabulated(_)) {
            continue;
        }
        let (a, b) = (psd.min(), psd.max());
        let total = simpson(|d| psd.pdf(d), a, b, 20_000);
        assert!((total - 1.0).abs() < 1e-9, "{name}: ∫pdf = {total}");
        for k in 1..=4u32 {
            let q = simpson(|d| d.powi(k as i32) * psd.pdf(d), a, b, 20_000);
            let e = psd.raw_moment(k);
            assert!(
                ((q - e) / e).abs() < 1e-9,
                "{name}: E[d^{k}] exact {e} vs quadrature {q}"
            );
        }
        // cdf is the integral of the pdf, quantile its inverse.
        for &p in &[0.001, 0.1, 0.5, 0.9, 0.999] {
            let x = psd.quantile(p);
            assert!((psd.cdf(x) - p).abs() < 1e-9, "{name}: cdf(quantile({p}))");
            let c = simpson(|d| psd.pdf(d), a, x, 20_000);
            assert!((c - p).abs() < 1e-8, "{name}: ∫pdf to q({p}) = {c}");
        }
    }
}

#[test]
fn table_moments_match_bin_by_bin_quadrature() {
    for (name, psd) in all_continuous() {
        let Shape::Tabulated(t) = psd.shape() else {
            continue;
        };
        for k in 1..=4u32 {
            let mut q = 0.0;
            for j in 0..t.bins() {
                let (a, b) = (t.x[j], t.x[j + 1]);
                if b > a {
                    q += simpson(|d| d.powi(k as i32) * psd.pdf(d), a + 1e-15, b, 200);
                }
            }
            let e = psd.raw_moment(k);
            assert!(((q - e) / e).abs() < 1e-7, "{name}: E[d^{k}] {e} vs {q}");
        }
    }
}

#[test]
fn tutorial_mean_volumes_match_mfix_semantics() {
    // §6.3: V̄₁ = π/6 (μ³ + 3μσ²) = 4.3145e-9 m³ (truncation at ±5σ negligible);
    // V̄₂ = 4.245e-8 m³ (truncated log-normal; the LIGGGHTS peer quotes 4.244976e-8).
    let v1 = tutorial_normal().mean_volume();
    let closed = std::f64::consts::PI / 6.0 * (8e-9 + 3.0 * 2e-3 * 4e-8);
    assert!(((v1 - closed) / closed).abs() < 1e-6, "v1 {v1} vs {closed}");
    let v2 = tutorial_lognormal().mean_volume();
    assert!(((v2 - 4.244976e-8) / 4.244976e-8).abs() < 1e-6, "v2 = {v2}");
}

#[test]
fn samples_match_exact_mean_and_stdev() {
    for (name, psd) in all_continuous() {
        let s = draw(&psd, 100_000, 3);
        let n = s.len() as f64;
        let mean = s.iter().sum::<f64>() / n;
        let var = s.iter().map(|d| (d - mean) * (d - mean)).sum::<f64>() / (n - 1.0);
        let se = psd.stdev() / n.sqrt();
        // 4 standard errors: a correct sampler fails with probability 6e-5.
        assert!(
            (mean - psd.mean()).abs() < 4.0 * se,
            "{name}: mean {mean} vs {}",
            psd.mean()
        );
        // SE of the variance ≈ σ²√(2/n) for near-normal shapes; use the exact 4th central
        // moment for generality: Var(s²) ≈ (μ₄ − σ⁴)/n.
        let m1 = psd.mean();
        let mu4 = psd.raw_moment(4) - 4.0 * m1 * psd.raw_moment(3)
            + 6.0 * m1 * m1 * psd.raw_moment(2)
            - 3.0 * m1.powi(4);
        let sd2 = psd.stdev().powi(2);
        let se_var = ((mu4 - sd2 * sd2) / n).sqrt();
        eprintln!(
            "psd sample moments {name}: mean off by {:+.2} SE, variance by {:+.2} SE",
            (mean - psd.mean()) / se,
            (var - sd2) / se_var
        );
        assert!(
            (var - sd2).abs() < 4.0 * se_var,
            "{name}: var {var} vs {sd2}"
        );
    }
}

#[test]
fn narrow_window_uses_inverse_cdf() {
    let d = Psd::normal(2e-3, 2e-4, Some(2e-3 + 3.0902 * 2e-4), Some(3.6e-3)).unwrap();
    assert!((d.window_probability() - 1.0e-3).abs() < 1e-6);
    assert!(d.sampler().uses_inverse_cdf());
    assert!(!tutorial_normal().sampler().uses_inverse_cdf());
    // A window 8σ out (P ≈ 6e-16) still samples, and stays inside.
    let far = Psd::normal(2e-3, 2e-4, Some(2e-3 + 8.0 * 2e-4), Some(2e-3 + 8.5 * 2e-4)).unwrap();
    let s = draw(&far, 1000, 1);
    assert!(s.iter().all(|&x| x >= far.min() && x <= far.max()));
    // Its mean: E[Z | 8 < Z < 8.5] by direct quadrature of z·φ(z) (φ's constant cancels).
    let g = |z: f64| (-0.5 * z * z).exp();
    let want = simpson(|z| z * g(z), 8.0, 8.5, 2000) / simpson(g, 8.0, 8.5, 2000);
    let z_mean = (far.mean() - 2e-3) / 2e-4;
    assert!((z_mean - want).abs() < 1e-9, "{z_mean} vs {want}");
}

#[test]
fn bad_parameters_are_typed_errors() {
    assert!(matches!(
        Psd::normal(2e-3, 0.0, None, None),
        Err(PsdError::NotPositive { .. })
    ));
    assert!(matches!(
        Psd::normal(2e-3, -1.0, None, None),
        Err(PsdError::NotPositive { .. })
    ));
    assert!(matches!(
        Psd::normal(f64::NAN, 1e-4, None, None),
        Err(PsdError::NotFinite { .. })
    ));
    assert!(matches!(
        Psd::normal(2e-3, 1e-4, Some(f64::NAN), None),
        Err(PsdError::NotFinite { .. })
    ));
    // mean − 3σ ≤ 0 and no min given: MFiX Error 1500.
    let e = Psd::normal(1e-3, 5e-4, None, None).unwrap_err();
    assert!(matches!(e, PsdError::MinNotPositive { .. }));
    assert!(e.to_string().contains("defaulted to mean − 3·stdev"), "{e}");
    assert!(matches!(
        Psd::normal(2e-3, 1e-4, Some(3e-3), Some(1e-3)),
        Err(PsdError::EmptyRange { .. })
    ));
    assert!(matches!(
        Psd::uniform(1e-3, 1e-3),
        Err(PsdError::EmptyRange { .. })
    ));
    assert!(matches!(
        Psd::lognormal(-1.0, 1e-3, None, None),
        Err(PsdError::NotPositive { .. })
    ));
    assert!(matches!(Psd::mono(0.0), Err(PsdError::NotPositive { .. })));
    // Window with no probability at all (40σ out).
    assert!(matches!(
        Psd::normal(2e-3, 1e-5, Some(2.4e-3), Some(2.5e-3)),
        Err(PsdError::NoProbability { .. })
    ));
}

#[test]
fn no_nan_anywhere_in_valid_distributions() {
    for (name, psd) in all_continuous() {
        for i in 0..=1000 {
            let p = i as f64 / 1000.0;
            let q = psd.quantile(p);
            assert!(
                q.is_finite() && q >= psd.min() && q <= psd.max(),
                "{name}: quantile({p}) = {q}"
            );
            let x = psd.min() + (psd.max() - psd.min()) * p;
            assert!(
                psd.cdf(x).is_finite() && psd.pdf(x).is_finite(),
                "{name} at {x}"
            );
        }
        for v in [
            psd.mean(),
            psd.stdev(),
            psd.mean_volume(),
            psd.d32(),
            psd.d43(),
        ] {
            assert!(v.is_finite() && v > 0.0, "{name}");
        }
    }
}

#[test]
fn mass_to_number_is_f_m_over_d_cubed() {
    // For every kind: pdf_n(d)·d³/pdf_m(d) is the same constant across the support.
    let cases = [
        Psd::lognormal(2e-3, 5e-4, Some(1e-3), Some(4e-3)).unwrap(),
        Psd::uniform(1e-3, 3e-3).unwrap(),
        Psd::normal(2e-3, 4e-4, Some(1e-3), Some(3e-3)).unwrap(),
        Psd::tabulated(
            mfix::read_custom(&repo().join("data/psd/bimodal_cdf.txt"))
                .unwrap()
                .table,
        )
        .unwrap(),
    ];
    for m in &cases {
        let n = mass_to_number(m).unwrap();
        assert_eq!((n.min(), n.max()), (m.min(), m.max()));
        let ratio = |d: f64| n.pdf(d) * d * d * d / m.pdf(d);
        let r0 = ratio(0.5 * (m.min() + m.max()) + 1.234e-7);
        // Exact families to 1e-9. The normal is tabulated (4096 bins) with the mass taken
        // uniform within each bin, so pointwise the ratio is off by h·|f'/f| ≤ 3e-3 at the
        // window's edge (h = 0.49 µm, |f'/f| = |d − m|/s² ≤ 6.3e3 /m); its moments, checked
        // below, are O(h²).
        // Tables store a CDF, so a bin's probability is a difference of O(1) numbers
        // (absolute error ~1e-15); the last bins hold ~1e-6 of the number, hence 1e-7.
        let tol = match m.shape() {
            Shape::Normal { .. } => 4e-3,
            Shape::Tabulated(_) => 1e-7,
            _ => 1e-9,
        };
        for i in 1..50 {
            let d = m.min() + (m.max() - m.min()) * (i as f64 + 0.37) / 50.0;
            if m.pdf(d) > 0.0 {
                assert!(((ratio(d) - r0) / r0).abs() < tol, "{:?} at {d}", m.shape());
            }
        }
        // Mean number-basis volume: 1/E_m[1/V] (harmonic mean of the mass distribution).
        let inv = simpson(|d| m.pdf(d) / d.powi(3), m.min(), m.max(), 20_000);
        if !matches!(m.shape(), Shape::Tabulated(_)) {
            let e3 = 1.0 / inv;
            assert!(
                ((n.raw_moment(3) - e3) / e3).abs() < 1e-6,
                "{:?}",
                m.shape()
            );
        }
    }
}

#[test]
fn mfix_bimodal_file_parses_and_samples() {
    let Some(psd) = bimodal_shared() else {
        panic!("../shared/mfix/bimodal_psd.txt is missing: CI must have ../shared");
    };
    // mfix-semantics §6.5: 51 rows, CDF from 0 to 1, range 0.29156–3.3356 mm, and the
    // piecewise-linear CDF gives ⟨d³⟩ = 5.0283e-9 m³.
    let Shape::Tabulated(t) = psd.shape() else {
        unreachable!()
    };
    assert_eq!(t.x.len(), 51);
    assert!((psd.min() - 0.29156e-3).abs() < 1e-8 && (psd.max() - 3.3356e-3).abs() < 1e-7);
    // (⟨d³⟩ quoted as the MFiX V̄ = 2.6328e-9 m³ = π/6·⟨d³⟩ → ⟨d³⟩ = 5.0283e-9.)
    assert!(
        ((psd.raw_moment(3) - 5.0283e-9) / 5.0283e-9).abs() < 1e-4,
        "{}",
        psd.raw_moment(3)
    );
    let s = draw(&psd, 200_000, 9);
    assert!(s.iter().all(|&d| d >= t.x[0] && d <= t.x[50]));
}

#[test]
fn custom_table_round_trip_is_exact() {
    for f in ["data/psd/bimodal_cdf.txt", "data/psd/sieve_mass_pdf.txt"] {
        let a = mfix::read_custom(&repo().join(f)).unwrap();
        let text = mfix::write_custom(&a.table, &a.header);
        let b = mfix::parse_custom(&text, "written").unwrap();
        assert_eq!(a.table, b.table, "{f}");
        // And writing again gives the same bytes.
        assert_eq!(mfix::write_custom(&b.table, &b.header), text);
        assert!(text.starts_with(&format!("{}, 1\nCDF\n", a.table.x.len())));
    }
}

#[test]
fn pdf_rows_are_bin_probabilities_ending_at_the_row() {
    // Non-uniform spacing: MFiX's solver gives each row's value to the bin ending there,
    // regardless of width (its GUI's ∫y dx would differ).
    let text = "3, 1\nPDF\nd p\n0.001 0\n0.002 3\n0.005 1\n";
    let f = mfix::parse_custom(text, "t").unwrap();
    assert_eq!(f.table.cdf, vec![0.0, 0.75, 1.0]);
    let psd = Psd::tabulated(f.table).unwrap();
    assert!((psd.cdf(0.0015) - 0.375).abs() < 1e-15);
    assert!((psd.cdf(0.0035) - 0.875).abs() < 1e-15);
}

#[test]
fn plateaus_are_never_sampled_and_point_masses_are() {
    // A flat CDF step between 2 and 3 mm, and a jump at equal diameters (point mass 3 mm).
    let text = "5\ncdf\nh\n0.001 0\n0.002 0.5\n0.003 0.5\n0.003 0.8\n0.004 1\n";
    let f = mfix::parse_custom(text, "t").unwrap();
    let psd = Psd::tabulated(f.table).unwrap();
    let s = draw(&psd, 20_000, 2);
    assert!(
        !s.iter().any(|&d| d > 0.002 && d < 0.003),
        "plateau sampled"
    );
    let at3 = s.iter().filter(|&&d| d == 0.003).count() as f64 / s.len() as f64;
    assert!(
        (at3 - 0.3).abs() < 4.0 * (0.3f64 * 0.7 / 20_000.0).sqrt(),
        "{at3}"
    );
    assert!((psd.raw_moment(1) - (0.5 * 0.0015 + 0.3 * 0.003 + 0.2 * 0.0035)).abs() < 1e-15);
}

#[test]
fn every_file_rule_has_a_clear_error() {
    // (fixture, line, text the message must contain)
    let cases: &[(&str, usize, &str)] = &[
        ("empty.txt", 0, "empty file"),
        ("bad_first_line.txt", 1, "row count"),
        ("nvar_not_one.txt", 1, "nvar must be 1"),
        ("bad_type.txt", 2, "must be PDF or CDF"),
        ("missing_header.txt", 3, "header"),
        (
            "too_few_rows.txt",
            7,
            "declares 5 data rows but the file holds 4",
        ),
        ("too_many_rows.txt", 7, "more data rows than the 3"),
        ("extra_column.txt", 4, "exactly 2 numbers"),
        ("non_numeric.txt", 5, "\"half\" is not a number"),
        ("nan_value.txt", 5, "not finite"),
        ("inf_diameter.txt", 5, "not finite"),
        ("first_not_zero.txt", 4, "first PDF/CDF value must be 0"),
        ("descending_diameter.txt", 5, "increasing order"),
        ("negative_value.txt", 5, "cannot be negative"),
        ("negative_diameter.txt", 4, "negative"),
        ("decreasing_cdf.txt", 6, "cannot decrease"),
        ("cdf_not_one.txt", 6, "last CDF value must be 1"),
        ("pdf_all_zero.txt", 6, "sum to 0"),
    ];
    for (name, line, text) in cases {
        let path = repo().join("data/psd/invalid").join(name);
        let err = mfix::read_custom(&path).unwrap_err();
        let PsdError::File {
            file,
            line: l,
            rule,
        } = &err
        else {
            panic!("{name}: {err:?}")
        };
        assert!(file.ends_with(name), "{name}: file {file}");
        assert_eq!(*l, *line, "{name}: {err}");
        assert!(rule.contains(text), "{name}: {err}");
    }
    let missing = mfix::read_custom(Path::new("/nonexistent/IC_PSD_0001_0001.txt")).unwrap_err();
    assert!(missing.to_string().contains("cannot read"), "{missing}");
}

#[test]
fn first_line_forms() {
    for first in [
        "3",
        "3, 1",
        "3 1",
        "nrows=3, nvar=1",
        "NROWS=3,NVAR=1",
        "nrows=3",
    ] {
        let text = format!("{first}\nCDF\nh\n0.001 0\n0.002,0.5\n0.003 , 1\n");
        assert!(mfix::parse_custom(&text, "t").is_ok(), "{first}");
    }
}

#[test]
fn file_names() {
    let n = PsdFileName::parse("IC_PSD_0002_0001.txt").unwrap();
    assert_eq!((n.region, n.id, n.phase), (Region::Ic, 2, 1));
    assert_eq!(n.to_string(), "IC_PSD_0002_0001.txt");
    assert_eq!(
        PsdFileName::new(Region::Bc, 5, 3).unwrap().to_string(),
        "BC_PSD_0005_0003.txt"
    );
    for bad in [
        "IC_PSD_2_1.txt",
        "XX_PSD_0002_0001.txt",
        "IC_PSD_0002_0001.dat",
        "IC_PSD_00020001.txt",
        "IC_PSD_0000_0001.txt",
        "IC_PSD_00a2_0001.txt",
    ] {
        assert!(PsdFileName::parse(bad).is_err(), "{bad}");
    }
    assert!(PsdFileName::new(Region::Ic, 10_000, 1).is_err());
}

#[test]
fn export_to_mfix_table_samples_like_the_source() {
    // A parametric PSD exported as a ≤100-row CDF table: the table is exact at its rows and
    // linear between them; its mean is within 0.1 % and KS distance tiny.
    for psd in [tutorial_normal(), tutorial_lognormal()] {
        let t = mfix::to_mfix_table(&psd, 100).unwrap();
        assert!(t.x.len() <= 100);
        let tp = Psd::tabulated(t.clone()).unwrap();
        assert!(((tp.mean() - psd.mean()) / psd.mean()).abs() < 1e-3);
        for (x, c) in t.x.iter().zip(&t.cdf) {
            assert!((psd.cdf(*x) - c).abs() < 1e-12);
        }
        let back = mfix::parse_custom(&mfix::write_custom(&t, ""), "x").unwrap();
        assert_eq!(back.table, t);
    }
}

#[test]
fn fits_recover_known_parameters_within_3_se() {
    // Normal truncated to [1, 3] mm (the tutorial): fit with the bounds known.
    let truth = tutorial_normal();
    let s = draw(&truth, 20_000, 11);
    let f = fit(&s, Family::Normal, Some((1e-3, 3e-3))).unwrap();
    eprintln!(
        "psd fit normal [1, 3] mm: mean off by {:+.2} SE, stdev by {:+.2} SE, KS p {:.3}",
        (f.params[0].value - 2e-3) / f.params[0].se,
        (f.params[1].value - 2e-4) / f.params[1].se,
        f.ks_p
    );
    assert!(
        (f.params[0].value - 2e-3).abs() < 3.0 * f.params[0].se,
        "{f:?}"
    );
    assert!(
        (f.params[1].value - 2e-4).abs() < 3.0 * f.params[1].se,
        "{f:?}"
    );
    assert!(f.ks_p > 0.001);
    // Heavily truncated: naive moments are biased, the MLE is not. Window [2.1, 3] mm.
    let cut = Psd::normal(2e-3, 4e-4, Some(2.1e-3), Some(3e-3)).unwrap();
    let s = draw(&cut, 20_000, 12);
    let f = fit(&s, Family::Normal, Some((2.1e-3, 3e-3))).unwrap();
    eprintln!(
        "psd fit normal cut to [2.1, 3] mm: mean off by {:+.2} SE, stdev by {:+.2} SE; naive mean off by {:.1} SE",
        (f.params[0].value - 2e-3) / f.params[0].se,
        (f.params[1].value - 4e-4) / f.params[1].se,
        (s.iter().sum::<f64>() / s.len() as f64 - 2e-3) / f.params[0].se
    );
    assert!(
        (f.params[0].value - 2e-3).abs() < 3.0 * f.params[0].se,
        "{f:?}"
    );
    assert!(
        (f.params[1].value - 4e-4).abs() < 3.0 * f.params[1].se,
        "{f:?}"
    );
    let naive = s.iter().sum::<f64>() / s.len() as f64;
    assert!(
        (naive - 2e-3).abs() > 10.0 * f.params[0].se,
        "the test must discriminate: {naive} vs {f:?}"
    );
    // Log-normal, tutorial inlet, bounds known.
    let truth = tutorial_lognormal();
    let s = draw(&truth, 20_000, 13);
    let f = fit(&s, Family::LogNormal, Some((2e-3, 8e-3))).unwrap();
    let (mu, sigma) = lognormal_params(4.1e-3, 1e-3);
    assert!(
        (f.params[0].value - mu).abs() < 3.0 * f.params[0].se,
        "{f:?}"
    );
    assert!(
        (f.params[1].value - sigma).abs() < 3.0 * f.params[1].se,
        "{f:?}"
    );
    let phys = f.physical.as_ref().unwrap();
    eprintln!(
        "psd fit log-normal [2, 8] mm: physical mean off by {:+.2} SE, stdev by {:+.2} SE, KS p {:.3}",
        (phys[0].value - 4.1e-3) / phys[0].se,
        (phys[1].value - 1e-3) / phys[1].se,
        f.ks_p
    );
    assert!(
        (phys[0].value - 4.1e-3).abs() < 3.0 * phys[0].se,
        "{phys:?}"
    );
    assert!((phys[1].value - 1e-3).abs() < 3.0 * phys[1].se, "{phys:?}");
    // Model choice: AIC prefers the right family.
    let fn_ = fit(&s, Family::Normal, Some((2e-3, 8e-3))).unwrap();
    assert!(f.aic < fn_.aic);
    // The spec of the fit rebuilds a distribution.
    assert!(f.spec.build().is_ok());
}

#[test]
fn fit_rejects_bad_data() {
    assert!(fit(&[1e-3, 1e-3], Family::Normal, None).is_err());
    assert!(fit(&[1e-3, 1e-3, 1e-3], Family::Normal, None).is_err());
    assert!(fit(&[1e-3, -1.0, 2e-3], Family::LogNormal, None).is_err());
    assert!(fit(&[1e-3, 2e-3, 5e-3], Family::Normal, Some((1e-3, 3e-3))).is_err());
}

#[test]
fn spec_round_trip_and_errors() {
    for s in [
        "normal:mean=0.002,stdev=0.0002,min=0.001,max=0.003",
        "lognormal:mean=0.0041,stdev=0.001",
        "mono:d=0.002",
        "uniform:min=0.001,max=0.003",
        "lognormal:mean=0.002,stdev=0.0005,basis=mass",
    ] {
        let p = PsdSpec::parse(s).unwrap();
        assert_eq!(p.to_string(), s);
        assert!(p.build().is_ok(), "{s}");
    }
    for bad in [
        "gamma:k=1",
        "normal:mean=1e-3",
        "normal:mean=x,stdev=1",
        "normal:mean=1,stdev=1,foo=2",
        "mono:d=1,d=2",
    ] {
        assert!(PsdSpec::parse(bad).is_err(), "{bad}");
    }
    let kw = PsdSpec::parse("lognormal:mean=0.0041,stdev=0.001,min=0.002,max=0.008")
        .unwrap()
        .mfix_keywords("BC", 2, 2);
    assert_eq!(kw[0], "BC_PSD_TYPE(2,2) = 'LOG_NORMAL'");
    assert_eq!(kw[1], "BC_PSD_MEAN_DP(2,2) = 0.0041");
}

#[test]
fn same_seed_same_samples_different_seed_different() {
    let p = tutorial_lognormal();
    assert_eq!(draw(&p, 1000, 5), draw(&p, 1000, 5));
    assert_ne!(draw(&p, 1000, 5), draw(&p, 1000, 6));
}

#[test]
fn uniform_and_mono_closed_forms() {
    let u = Psd::uniform(1e-3, 3e-3).unwrap();
    assert!((u.mean() - 2e-3).abs() < 1e-18);
    assert!((u.stdev() - 2e-3 / 12f64.sqrt()).abs() < 1e-15);
    assert!((u.raw_moment(3) - (81e-12 - 1e-12) / (4.0 * 2e-3)).abs() < 1e-20);
    let m = Psd::mono(2e-3).unwrap();
    assert_eq!(m.sampler().sample(&mut rng::stream(0, "x")), 2e-3);
    assert_eq!(m.d32(), 2e-3);
    assert_eq!(m.stdev(), 0.0);
    let t = Table::new(vec![1e-3, 2e-3], vec![0.0, 1.0], 0).unwrap();
    let tp = Psd::tabulated(t).unwrap();
    assert!((tp.mean() - u.quantile(0.25)).abs() < 1e-18);
}
