//! Every chart of `docs/validation/`: Chung & Ooi tests 1–8 (computed here, a few seconds),
//! the Beverloo series, the silo and the rotating drum beside LIGGGHTS (from their committed
//! CSVs).

use std::path::{Path, PathBuf};

use super::chung_ooi::{self as co, Material};
use super::chung_ooi_data as data;
use super::xy::{Panel, Series, Shape, Style, figure};
use super::{ValidationError, beverloo, drum, peer};
use crate::chart::{PALETTE, Rgb, Titles};

const BLACK: Rgb = [20, 20, 20];
const GREY: Rgb = [120, 120, 120];

fn titles(title: &str, sub: &[&str]) -> Titles {
    Titles {
        title: title.into(),
        subtitle: sub.iter().map(|s| (*s).to_owned()).collect(),
    }
}

fn reference(d: &data::Digitised, colour: Rgb, shape: Shape) -> Series {
    Series::new(d.label, colour, Style::Points(shape), d.points.to_vec())
}

fn write(img: &crate::chart::Image, dir: &Path, name: &str) -> Result<PathBuf, ValidationError> {
    let p = dir.join(name);
    img.write_png(&p)?;
    Ok(p)
}

/// Points spaced evenly in log between `a` and `b`.
fn logspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| (a.ln() + (b / a).ln() * i as f64 / (n - 1) as f64).exp())
        .collect()
}

/// Tests 1 and 3: Hertz's force–overlap curve and the restitution recovered.
fn chung_ooi_1_3(dir: &Path) -> Result<PathBuf, ValidationError> {
    let mut a = Vec::new();
    for (k, m) in [co::GLASS, co::LIMESTONE].iter().enumerate() {
        let (tr, e_star, r_star) = co::test1(m)?;
        let col = PALETTE[k];
        // Loading branch only (e = 1: unloading retraces it); overlap in µm, force in kN.
        let peak = tr
            .force_overlap
            .iter()
            .position(|p| p.0 >= tr.max_overlap)
            .unwrap_or(tr.force_overlap.len());
        let pts: Vec<(f64, f64)> = tr.force_overlap[..peak]
            .iter()
            .step_by(3)
            .map(|&(d, f)| (d * 1e6, f * 1e-3))
            .collect();
        a.push(Series::new(
            format!("polydem, {}", m.name),
            col,
            Style::Points(Shape::Disc),
            pts,
        ));
        let hertz: Vec<(f64, f64)> = (0..=60)
            .map(|i| {
                let d = tr.max_overlap * f64::from(i) / 60.0;
                (
                    d * 1e6,
                    4.0 / 3.0 * e_star * r_star.sqrt() * d.powf(1.5) * 1e-3,
                )
            })
            .collect();
        a.push(Series::new(
            format!("Hertz F = 4/3 E*√R* δ^{{1.5}}, {}", m.name),
            col,
            Style::Line,
            hertz,
        ));
    }
    let mut b = Vec::new();
    for (k, m) in [co::AL_OXIDE, co::CAST_IRON].iter().enumerate() {
        let pts = (0..=10)
            .map(|i| {
                let e_in = (0.1 * f64::from(i)).max(1e-3);
                co::test3(m, e_in).map(|e| (e_in, e))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let shape = if k == 0 { Shape::Disc } else { Shape::Ring };
        b.push(Series::new(
            format!("polydem, {}", m.name),
            PALETTE[k],
            Style::Points(shape),
            pts,
        ));
    }
    b.push(Series::new(
        "e_{out} = e_{in}",
        BLACK,
        Style::Dashed,
        vec![(0.0, 0.0), (1.0, 1.0)],
    ));
    let img = figure(
        &titles(
            "Chung & Ooi (2011) tests 1 and 3",
            &[
                "1: two identical spheres, R = 10 mm, ±10 m/s, elastic. 3: a sphere (R = 2.5 mm) on a rigid plane at 3.9 m/s, e requested from 0 to 1",
                "Hertz–Mindlin, Tsuji damping mapped to e, dt = t_c/50 (tests: crates/solver/tests/validation/hertz.rs)",
            ],
        ),
        &[
            Panel {
                heading: "Test 1: normal force against overlap (loading)".into(),
                x_label: "overlap δ (µm)".into(),
                y_label: "normal force (kN)".into(),
                x_range: (0.0, 400.0),
                y_range: (0.0, 12.0),
                series: a,
            },
            Panel {
                heading: "Test 3: restitution recovered".into(),
                x_label: "requested e".into(),
                y_label: "measured e".into(),
                x_range: (0.0, 1.0),
                y_range: (0.0, 1.0),
                series: b,
            },
        ],
    )?;
    write(&img, dir, "chung_ooi_1_3.png")
}

/// Test 4: oblique impacts against the rigid-body sliding solution.
fn chung_ooi_4(dir: &Path) -> Result<PathBuf, ValidationError> {
    let angles: Vec<f64> = (1..=17).map(|i| 5.0 * f64::from(i)).collect();
    let mut panels: Vec<Panel> = [
        ("tangential restitution v′t / vt", (0.0, 1.1)),
        ("final spin ω' (rad/s)", (-750.0, 0.0)),
        ("rebound angle of the contact point (°)", (-30.0, 90.0)),
    ]
    .iter()
    .map(|(y, r)| Panel {
        heading: String::new(),
        x_label: "incidence from the normal (°)".into(),
        y_label: (*y).into(),
        x_range: (0.0, 90.0),
        y_range: *r,
        series: Vec::new(),
    })
    .collect();
    for (k, m) in [co::AL_OXIDE, co::AL_ALLOY].iter().enumerate() {
        let pts = angles
            .iter()
            .map(|&a| co::test4(m, a))
            .collect::<Result<Vec<_>, _>>()?;
        let shape = if k == 0 { Shape::Disc } else { Shape::Ring };
        let get = [
            |p: &co::Test4| p.e_t,
            |p: &co::Test4| p.omega,
            |p: &co::Test4| p.rebound_deg,
        ];
        for (panel, f) in panels.iter_mut().zip(get) {
            panel.series.push(Series::new(
                format!("polydem, {}", m.name),
                PALETTE[k],
                Style::LinePoints(shape),
                pts.iter().map(|p| (p.angle_deg, f(p))).collect(),
            ));
        }
    }
    let start = (3.5f64 * 0.092 * 1.98).atan().to_degrees();
    let sl: Vec<(f64, (f64, f64, f64))> = (0..=40)
        .map(|i| {
            let a = start + (89.0 - start) * f64::from(i) / 40.0;
            (a, co::test4_sliding(a))
        })
        .collect();
    let get = [
        |v: &(f64, f64, f64)| v.0,
        |v: &(f64, f64, f64)| v.1,
        |v: &(f64, f64, f64)| v.2,
    ];
    for (panel, f) in panels.iter_mut().zip(get) {
        panel.series.push(Series::new(
            "rigid body, sliding (both materials)",
            BLACK,
            Style::Dashed,
            sl.iter().map(|(a, v)| (*a, f(v))).collect(),
        ));
    }
    let img = figure(
        &titles(
            "Chung & Ooi (2011) test 4: oblique impact on a rigid plane at 3.9 m/s",
            &[
                "R = 2.5 mm, μ = 0.092, e = 0.98; sliding (closed form) above atan(7/2 μ (1+e)) = 32.5°; below, sticking with tangential compliance",
            ],
        ),
        &panels,
    )?;
    write(&img, dir, "chung_ooi_4.png")
}

/// Test 5: recoil and spin against Ψ.
fn chung_ooi_5(dir: &Path) -> Result<PathBuf, ValidationError> {
    let psis: Vec<f64> = (1..=56).map(|i| 0.25 * f64::from(i)).collect();
    let mut rec = Vec::new();
    let mut spin = Vec::new();
    for (k, (m, r_ref, s_ref)) in [
        (co::STEEL, data::T5_RECOIL_STEEL, data::T5_SPIN_STEEL),
        (co::POLYETHYLENE, data::T5_RECOIL_PE, data::T5_SPIN_PE),
    ]
    .iter()
    .enumerate()
    {
        let pts = psis
            .iter()
            .map(|&p| co::test5(m, p))
            .collect::<Result<Vec<_>, _>>()?;
        let col = PALETTE[k];
        rec.push(Series::new(
            format!("polydem, {}", m.name),
            col,
            Style::Line,
            pts.iter().map(|p| (p.psi, p.recoil)).collect(),
        ));
        spin.push(Series::new(
            format!("polydem, {}", m.name),
            col,
            Style::Line,
            pts.iter().map(|p| (p.psi, p.spin)).collect(),
        ));
        let shape = if k == 0 { Shape::Ring } else { Shape::Triangle };
        rec.push(reference(r_ref, col, shape));
        spin.push(reference(s_ref, col, shape));
    }
    spin.push(reference(&data::T5_SPIN_FEM, GREY, Shape::Cross));
    let sl: Vec<f64> = (0..=14).map(|i| 7.0 + 0.5 * f64::from(i)).collect();
    rec.push(Series::new(
        "rigid body, sliding: Ψ − 7",
        BLACK,
        Style::Dashed,
        sl.iter()
            .map(|&p| (p, co::test5_sliding(p, 1.0).0))
            .collect(),
    ));
    spin.push(Series::new(
        "rigid body, sliding: −5",
        BLACK,
        Style::Dashed,
        sl.iter()
            .map(|&p| (p, co::test5_sliding(p, 1.0).1))
            .collect(),
    ));
    let img = figure(
        &titles(
            "Chung & Ooi (2011) test 5: oblique impact on a rigid plane, V_{cn} = 5 m/s, tangential speed varied",
            &[
                "R = 10 µm, μ = 0.3, e = 1, Ψ = V_{st}/(μ V_{cn}); steel (E 208 GPa, ν 0.3) and polyethylene (E 1 GPa, ν 0.4)",
                "paper: points digitised by PySPH (recoil) and Kratos (spin, with the paper's FEM)",
            ],
        ),
        &[
            Panel {
                heading: "recoil of the contact point".into(),
                x_label: "Ψ = Vst / (μ Vcn)".into(),
                y_label: "V′st / (μ V′cn)".into(),
                x_range: (0.0, 14.0),
                y_range: (-4.0, 7.0),
                series: rec,
            },
            Panel {
                heading: "spin after the impact".into(),
                x_label: "Ψ = Vst / (μ Vcn)".into(),
                y_label: "R ω′ / (μ Vcn)".into(),
                x_range: (0.0, 14.0),
                y_range: (-6.0, 0.0),
                series: spin,
            },
        ],
    )?;
    write(&img, dir, "chung_ooi_5.png")
}

/// The tan θ values the test 6/8 curves are computed at: χ from 0.15 to 25 (log).
fn oblique_grid() -> Vec<f64> {
    logspace(0.15, 25.0, 44)
        .into_iter()
        .map(|c| 2.1 / c)
        .collect()
}

fn oblique_panels(
    curves: Vec<(String, Rgb, Vec<co::Oblique>)>,
    beta_refs: Vec<Series>,
    recoil_refs: Vec<Series>,
) -> [Panel; 2] {
    let mut beta = Vec::new();
    let mut rec = Vec::new();
    for (name, col, pts) in curves {
        beta.push(Series::new(
            name.clone(),
            col,
            Style::Line,
            pts.iter().map(|p| (p.chi, p.beta)).collect(),
        ));
        rec.push(Series::new(
            name,
            col,
            Style::Line,
            pts.iter()
                .map(|p| (p.tan_incidence, p.tan_recoil))
                .collect(),
        ));
    }
    beta.extend(beta_refs);
    rec.extend(recoil_refs);
    beta.push(Series::new(
        "rigid body, sliding: β = χ − 1",
        BLACK,
        Style::Dashed,
        vec![(0.0, -1.0), (1.0, 0.0)],
    ));
    rec.push(Series::new(
        "rigid body, sliding: (tan θ − 2.1)/e",
        BLACK,
        Style::Dashed,
        vec![(2.1, 0.0), (7.1, 10.0)],
    ));
    [
        Panel {
            heading: "tangential restitution of the contact point".into(),
            x_label: "χ = 7/2 μ (1+e) / tan θ".into(),
            y_label: "β = −V′st / Vst".into(),
            x_range: (0.0, 25.0),
            y_range: (-1.0, 0.6),
            series: beta,
        },
        Panel {
            heading: "recoil against incidence".into(),
            x_label: "tan θ = Vst / Vcn".into(),
            y_label: "tan recoil = V′st / V′cn".into(),
            x_range: (0.0, 8.0),
            y_range: (-2.0, 10.0),
            series: rec,
        },
    ]
}

fn curve(
    f: fn(&Material, f64) -> Result<co::Oblique, ValidationError>,
    m: &Material,
) -> Result<Vec<co::Oblique>, ValidationError> {
    oblique_grid().iter().map(|&t| f(m, t)).collect()
}

/// Test 6: a spinning sphere on a rigid plane.
fn chung_ooi_6(dir: &Path) -> Result<PathBuf, ValidationError> {
    let curves = vec![
        (
            "polydem, Al alloy".to_owned(),
            PALETTE[0],
            curve(co::test6, &co::AL_ALLOY)?,
        ),
        (
            "polydem, nylon".to_owned(),
            PALETTE[1],
            curve(co::test6, &co::NYLON)?,
        ),
    ];
    let panels = oblique_panels(
        curves,
        vec![
            reference(&data::T6_BETA_AL, PALETTE[0], Shape::Ring),
            reference(&data::T6_BETA_NYLON, PALETTE[1], Shape::Triangle),
        ],
        vec![
            reference(&data::T6_RECOIL_A, GREY, Shape::Ring),
            reference(&data::T6_RECOIL_B, GREY, Shape::Triangle),
        ],
    );
    let img = figure(
        &titles(
            "Chung & Ooi (2011) test 6: a spinning sphere on a rigid plane, V_{cn} = 0.2 m/s, spin varied",
            &[
                "R = 0.1 m, μ = 0.4, e = 0.5; Al alloy (E 70 GPa, ν 0.33) and nylon (E 2.5 GPa, ν 0.4); gross sliding for tan θ ≥ 2.1 (χ ≤ 1)",
                "paper: β and tan recoil as Kratos digitised them (two digitisings of the recoil, material unnamed)",
            ],
        ),
        &panels,
    )?;
    write(&img, dir, "chung_ooi_6.png")
}

/// Test 7: counter-rotating identical spheres.
fn chung_ooi_7(dir: &Path) -> Result<PathBuf, ValidationError> {
    let w0: Vec<f64> = (1..=17)
        .map(|i| 2.0 * (5.0 * f64::from(i)).to_radians().tan())
        .collect();
    let mut vt = Vec::new();
    let mut om = Vec::new();
    for (k, m) in [co::AL_ALLOY, co::COPPER].iter().enumerate() {
        let pts = w0
            .iter()
            .map(|&w| co::test7(m, w))
            .collect::<Result<Vec<_>, _>>()?;
        let shape = if k == 0 { Shape::Disc } else { Shape::Ring };
        vt.push(Series::new(
            format!("polydem, {}", m.name),
            PALETTE[k],
            Style::Points(shape),
            pts.iter().map(|p| (p.omega0, p.v_t)).collect(),
        ));
        om.push(Series::new(
            format!("polydem, {}", m.name),
            PALETTE[k],
            Style::Points(shape),
            pts.iter().map(|p| (p.omega0, p.omega)).collect(),
        ));
    }
    vt.push(reference(&data::T7_VT_COPPER, GREY, Shape::Cross));
    vt.push(Series::new(
        "no slip: V′_{ct} = 0",
        BLACK,
        Style::Dashed,
        vec![(0.0, 0.0), (25.0, 0.0)],
    ));
    om.push(Series::new(
        "no slip: ω′ = ω₀",
        BLACK,
        Style::Dashed,
        vec![(0.0, 0.0), (25.0, 25.0)],
    ));
    let img = figure(
        &titles(
            "Chung & Ooi (2011) test 7: two identical spheres at ±0.2 m/s spinning at +ω₀ and −ω₀",
            &[
                "R = 0.1 m, μ = 0.4, e = 0.5; Al alloy and copper (E 120 GPa, ν 0.35, ρ 8900); the contact points move together: no slip, no tangential force",
            ],
        ),
        &[
            Panel {
                heading: "final tangential velocity of the centre".into(),
                x_label: "ω₀ (rad/s)".into(),
                y_label: "V′ct (m/s)".into(),
                x_range: (0.0, 25.0),
                y_range: (-1.0, 1.0),
                series: vt,
            },
            Panel {
                heading: "final spin".into(),
                x_label: "ω₀ (rad/s)".into(),
                y_label: "ω′ (rad/s)".into(),
                x_range: (0.0, 25.0),
                y_range: (0.0, 25.0),
                series: om,
            },
        ],
    )?;
    write(&img, dir, "chung_ooi_7.png")
}

/// Test 8: a spinning sphere on a resting larger one.
fn chung_ooi_8(dir: &Path) -> Result<PathBuf, ValidationError> {
    let t6 = curve(co::test6, &co::AL_ALLOY)?;
    let curves = vec![
        (
            "polydem, Al alloy".to_owned(),
            PALETTE[0],
            curve(co::test8, &co::AL_ALLOY)?,
        ),
        (
            "polydem, nylon".to_owned(),
            PALETTE[1],
            curve(co::test8, &co::NYLON)?,
        ),
        (
            "polydem, test 6 (Al alloy on a plane)".to_owned(),
            PALETTE[2],
            t6,
        ),
    ];
    let case_a = data::Digitised {
        label: "paper, case A",
        ..data::T6_RECOIL_A
    };
    let panels = oblique_panels(
        curves,
        vec![
            reference(&data::T8_BETA_A, GREY, Shape::Ring),
            reference(&data::T8_BETA_B, GREY, Shape::Triangle),
        ],
        vec![
            reference(&case_a, GREY, Shape::Ring),
            reference(&data::T8_RECOIL_B, GREY, Shape::Triangle),
        ],
    );
    let img = figure(
        &titles(
            "Chung & Ooi (2011) test 8: a spinning sphere (R 0.1 m) on a resting free sphere (R 0.5 m), relative velocities",
            &[
                "same material and density (m₂ = 125 m₁), 0.2 m/s, μ = 0.4, e = 0.5; the normalised impact of any two spheres of one material is test 6's",
                "paper: β as PySPH digitised it (cases A and B, Al alloy), tan recoil as Kratos did",
            ],
        ),
        &panels,
    )?;
    write(&img, dir, "chung_ooi_8.png")
}

/// Chung & Ooi tests 1–8 (computed here): `chung_ooi_1_3.png`, `chung_ooi_4.png` …
/// `chung_ooi_8.png`.
///
/// # Errors
/// [`ValidationError`] when an impact fails or a file cannot be written.
pub fn chung_ooi(dir: &Path) -> Result<Vec<PathBuf>, ValidationError> {
    Ok(vec![
        chung_ooi_1_3(dir)?,
        chung_ooi_4(dir)?,
        chung_ooi_5(dir)?,
        chung_ooi_6(dir)?,
        chung_ooi_7(dir)?,
        chung_ooi_8(dir)?,
    ])
}

/// The codes of a comparison beside a peer: (code in the CSV, legend name, colour). The third
/// is polydem's own scene for the case (its per-pair damping), named `own`.
fn peer_codes(own: &'static str) -> [(&'static str, &'static str, Rgb); 3] {
    [
        (
            "polydem",
            "polydem (MFiX damping, velocity Verlet)",
            PALETTE[0],
        ),
        ("liggghts", "LIGGGHTS 3.8 (the same equations)", PALETTE[1]),
        ("polydem_restitution", own, PALETTE[2]),
    ]
}

/// One run of a peer comparison, in the codes' order.
struct PeerRun {
    code: &'static str,
    seed: u64,
    name: &'static str,
    colour: Rgb,
    /// The code's first run: only it is named in the legend.
    first: bool,
}

impl PeerRun {
    /// The legend text of this run's line: `text` for a code's first run, else none.
    fn legend(&self, text: impl Into<String>) -> String {
        if self.first {
            text.into()
        } else {
            String::new()
        }
    }
}

/// Every run (code, seed) of `runs` whose code is in `codes`, grouped by code in `codes`' order.
fn peer_runs(codes: &[(&'static str, &'static str, Rgb)], runs: &[(String, u64)]) -> Vec<PeerRun> {
    let mut out = Vec::new();
    for &(code, name, colour) in codes {
        let mut first = true;
        for (_, seed) in runs.iter().filter(|(c, _)| c == code) {
            out.push(PeerRun {
                code,
                seed: *seed,
                name,
                colour,
                first,
            });
            first = false;
        }
    }
    out
}

/// The smallest and largest y over `series`.
fn y_extent(series: &[Series]) -> (f64, f64) {
    series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| {
            (a.min(y), b.max(y))
        })
}

/// The Beverloo series from `beverloo_runs.csv`: `beverloo.png`.
///
/// # Errors
/// [`ValidationError`] when the CSV cannot be read or fitted, or the file written.
pub fn beverloo_chart(csv: &Path, dir: &Path) -> Result<PathBuf, ValidationError> {
    let samples = beverloo::read_csv(csv)?;
    let rates = beverloo::rates(&samples)?;
    let fit = beverloo::fit(&rates)?;
    let d = rates.iter().map(|r| r.particle).sum::<f64>() / rates.len() as f64;
    let rho = rates.iter().map(|r| r.bulk_density).sum::<f64>() / rates.len() as f64;
    let q_max = rates
        .iter()
        .map(|r| r.orifice / d)
        .fold(0.0, f64::max)
        .ceil()
        + 1.0;
    let w_max = rates.iter().map(|r| r.rate).fold(0.0, f64::max) * 1.25;
    let curve = |c: f64, k: f64| -> Vec<(f64, f64)> {
        (0..=80)
            .map(|i| {
                let q = k + (q_max - k) * f64::from(i) / 80.0;
                (q, beverloo::beverloo(c, k, rho, q * d, d))
            })
            .collect()
    };
    let w = vec![
        Series::new(
            "polydem runs",
            PALETTE[0],
            Style::Points(Shape::Disc),
            rates.iter().map(|r| (r.orifice / d, r.rate)).collect(),
        ),
        Series::new(
            format!("fit: C = {:.3}, k = {:.2}", fit.c, fit.k),
            PALETTE[0],
            Style::Line,
            curve(fit.c, fit.k),
        ),
        Series::new(
            "Beverloo C = 0.58, k = 1.4",
            BLACK,
            Style::Dashed,
            curve(0.58, 1.4),
        ),
        Series::new(
            "C = 0.55, k = 1.4 / C = 0.65, k = 1.4",
            GREY,
            Style::Dashed,
            curve(0.55, 1.4),
        ),
        Series::new("", GREY, Style::Dashed, curve(0.65, 1.4)),
    ];
    let lin_pts: Vec<(f64, f64)> = rates
        .iter()
        .map(|r| {
            (
                r.orifice / d,
                (r.rate / (r.bulk_density * beverloo::G.sqrt())).powf(0.4) / d,
            )
        })
        .collect();
    let y_max = lin_pts.iter().map(|p| p.1).fold(0.0, f64::max) * 1.15;
    let lin = vec![
        Series::new(
            "polydem runs",
            PALETTE[0],
            Style::Points(Shape::Disc),
            lin_pts,
        ),
        Series::new(
            format!(
                "fit: slope C^{{2/5}} = {:.3}, zero at D = {:.2} d",
                fit.c.powf(0.4),
                fit.k
            ),
            PALETTE[0],
            Style::Line,
            vec![(fit.k, 0.0), (q_max, fit.c.powf(0.4) * (q_max - fit.k))],
        ),
        Series::new(
            "C = 0.58, k = 1.4",
            BLACK,
            Style::Dashed,
            vec![(1.4, 0.0), (q_max, 0.58f64.powf(0.4) * (q_max - 1.4))],
        ),
    ];
    let img = figure(
        &titles(
            "Beverloo: discharge of flat-bottomed silos through circular orifices",
            &[
                &format!(
                    "d = {:.1} mm ± 5 %, ρ_p = 2500 kg/m³, μ = 0.5, e = 0.5; {} runs, ρ_b = {:.0} kg/m³ (mean); rms deviation from the fit {:.1} %",
                    d * 1e3,
                    rates.len(),
                    rho,
                    100.0 * fit.rms_rel
                ),
                "published: C 0.55–0.65 (0.58), k 1–3 (1.4; 1.5 typical for spheres)",
            ],
        ),
        &[
            Panel {
                heading: "discharge rate".into(),
                x_label: "orifice diameter D / d".into(),
                y_label: "W (kg/s)".into(),
                x_range: (0.0, q_max),
                y_range: (0.0, w_max),
                series: w,
            },
            Panel {
                heading: "linearised: (W / ρ_b √g)^{2/5} = C^{2/5} (D − k d)".into(),
                x_label: "orifice diameter D / d".into(),
                y_label: "(W / ρb √g)^(2/5) / d".into(),
                x_range: (0.0, q_max),
                y_range: (0.0, y_max),
                series: lin,
            },
        ],
    )?;
    write(&img, dir, "beverloo.png")
}

/// The silo beside LIGGGHTS from `silo_peer.csv`: `silo_peer.png`.
///
/// # Errors
/// [`ValidationError`] when the CSV cannot be read or the file written.
pub fn peer_chart(csv: &Path, dir: &Path) -> Result<PathBuf, ValidationError> {
    let samples = peer::read_csv(csv)?;
    let codes = peer_codes("polydem, silo\\_discharge.toml (per-pair damping)");
    let runs = peer::runs(&samples);
    let mass: Vec<Series> = peer_runs(&codes, &runs)
        .iter()
        .map(|r| {
            let pts = peer::curve(&samples, r.code, r.seed)
                .iter()
                .map(|&(t, m)| (t, m * 1e3))
                .collect();
            Series::new(r.legend(r.name), r.colour, Style::Line, pts)
        })
        .collect();
    let m_max = y_extent(&mass).1.max(0.0);
    let rates = peer::rates_by_code(&samples);
    let mut rate = Vec::new();
    for (k, (code, name, col)) in codes.iter().enumerate() {
        if let Some((_, v)) = rates.iter().find(|(c, _)| c == code) {
            let shift = 0.12 * (k as f64 - 1.0);
            let (m, sd) = peer::mean_sd(&v.iter().map(|x| x.1).collect::<Vec<_>>());
            rate.push(Series::new(
                format!("{name}: {:.2} ± {:.2} g/s", m * 1e3, sd * 1e3),
                *col,
                Style::Points(Shape::Disc),
                v.iter()
                    .map(|&(s, r)| (s as f64 + shift, r * 1e3))
                    .collect(),
            ));
        }
    }
    let seeds = runs.iter().map(|r| r.1).max().unwrap_or(1) as f64;
    let (lo, hi) = y_extent(&rate);
    let img = figure(
        &titles(
            "The silo of data/scenes/silo\\_discharge.toml beside LIGGGHTS 3.8, from the same initial particles",
            &[
                &format!(
                    "4 500 spheres d = 3 mm ± 5 %, orifice 6.6 d; LSD kn 2000 N/m, e 0.5 (MFiX damping), μ 0.5; steady rate: slope over {}–{} s",
                    peer::WINDOW.0,
                    peer::WINDOW.1
                ),
                "one line per seed (scripts/validate\\_silo\\_vs\\_liggghts.sh); rates: mean ± sample sd over the seeds",
            ],
        ),
        &[
            Panel {
                heading: "mass discharged (below y = −30 mm)".into(),
                x_label: "time (s)".into(),
                y_label: "discharged mass (g)".into(),
                x_range: (0.0, 0.45),
                y_range: (0.0, (m_max * 1.1).max(1.0)),
                series: mass,
            },
            Panel {
                heading: "steady discharge rate per seed".into(),
                x_label: "seed".into(),
                y_label: "W (g/s)".into(),
                x_range: (0.5, seeds + 0.5),
                y_range: (lo - 0.25 * (hi - lo + 1.0), hi + 0.25 * (hi - lo + 1.0)),
                series: rate,
            },
        ],
    )?;
    write(&img, dir, "silo_peer.png")
}

/// The rotating drum beside LIGGGHTS from `drum.csv`: `drum.png`, the free surface's angle and
/// the radial segregation index against time, one line per run.
///
/// # Errors
/// [`ValidationError`] when the CSV cannot be read or the file written.
pub fn drum_chart(csv: &Path, dir: &Path) -> Result<PathBuf, ValidationError> {
    let frames = drum::read_csv(csv)?;
    let codes = peer_codes("polydem, the drum scene (per-pair damping)");
    let (mut angle, mut seg) = (Vec::new(), Vec::new());
    let mut t_max = 0.0f64;
    for r in peer_runs(&codes, &drum::runs(&frames)) {
        let run = drum::run(&frames, r.code, r.seed);
        let a: Vec<(f64, f64)> = run
            .iter()
            .filter(|f| f.angle_deg.is_finite())
            .map(|f| (f.time, f.angle_deg.abs()))
            .collect();
        let s: Vec<(f64, f64)> = run.iter().map(|f| (f.time, f.segregation)).collect();
        t_max = run.iter().map(|f| f.time).fold(t_max, f64::max);
        let label = r.legend(match drum::steady_angle(&frames, r.code, r.seed) {
            Some((m, sd, _)) => format!("{}: {m:.1}° ± {sd:.1}° (seed {})", r.name, r.seed),
            None => r.name.to_owned(),
        });
        angle.push(Series::new(label, r.colour, Style::Line, a));
        seg.push(Series::new(r.legend(r.name), r.colour, Style::Line, s));
    }
    let a_hi = y_extent(&angle).1.max(0.0);
    let (s_lo, s_hi) = y_extent(&seg);
    let (s_lo, s_hi) = (s_lo.min(0.0), s_hi.max(0.0));
    angle.push(Series::new(
        format!("steady frames: t ≥ {} s", drum::STEADY_FROM),
        GREY,
        Style::Line,
        vec![
            (drum::STEADY_FROM, 0.0),
            (drum::STEADY_FROM, a_hi * 1.15 + 1.0),
        ],
    ));
    let pad = 0.1 * (s_hi - s_lo).max(0.01);
    let img = figure(
        &titles(
            "polydem's rotating drum beside LIGGGHTS 3.8, from the same initial particles",
            &[
                "drum R 50 mm, L 30 mm, 2 rad/s about y (Fr 0.02); 2 161 spheres of 3 mm and 648 of 4.5 mm; LSD kn 5000 N/m, e 0.6, μ 0.4",
                "angle: a line fitted to the highest particle per 4.5 mm x bin in the mid-plane slab |y| ≤ 7.5 mm, |x| ≤ 30 mm",
                "S = 1 − (mean distance of the small ones) / (mean distance of the large ones), distances in x–z from the charge's centre",
            ],
        ),
        &[
            Panel {
                heading: "dynamic angle of repose (free surface in the mid-plane)".into(),
                x_label: "time (s)".into(),
                y_label: "angle (°)".into(),
                x_range: (0.0, t_max),
                y_range: (0.0, a_hi * 1.15 + 1.0),
                series: angle,
            },
            Panel {
                heading: "radial segregation index S (> 0: the small ones form the core)".into(),
                x_label: "time (s)".into(),
                y_label: "S".into(),
                x_range: (0.0, t_max),
                y_range: (s_lo - pad, s_hi + pad),
                series: seg,
            },
        ],
    )?;
    write(&img, dir, "drum.png")
}
