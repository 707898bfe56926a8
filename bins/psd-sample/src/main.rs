//! `psd-sample`: sample, describe, convert and fit particle size distributions.
//!
//! ```text
//! psd-sample normal --mean 2e-3 --stdev 2e-4 --min 1e-3 --max 3e-3 --count 10000 --seed 7 > d.csv
//! psd-sample lognormal --mean 4.1e-3 --stdev 1e-3 --min 2e-3 --max 8e-3 --count 0 | head
//! psd-sample stats lognormal --mean 4.1e-3 --stdev 1e-3 --min 2e-3 --max 8e-3
//! psd-sample convert normal --mean 2e-3 --stdev 2e-4 --ic 2 --phase 1   # → IC_PSD_0002_0001.txt
//! psd-sample fit --input d.csv --min 1e-3 --max 3e-3
//! psd-sample demo --out-dir out/demo
//! ```
//! Diameters go to stdout as CSV (column `d`, metres); everything else to files named by
//! flags, and messages to stderr. Exit codes: 0 ok (also when the reader closes the pipe),
//! 1 runtime or data error, 2 usage error.

use std::fs::File;
use std::io::{BufRead, BufReader, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context as _, Result, bail};
use clap::{Args, Parser, Subcommand};
use polydem_cli::{DistKind, PsdArgs, main_with, usage};
use polydem_core::csv_schema::{DiameterReader, push_f64};
use polydem_core::{Histogram, rng};
use polydem_psd::fit::{Family, fit};
use polydem_psd::mfix::{self, PsdFileName, Region};
use polydem_psd::{Psd, PsdSpec};
use polydem_record::Recording;
use polydem_record::entity;
use polydem_record::layout::Layout;

#[derive(Parser)]
#[command(
    name = "psd-sample",
    version,
    about = "Sample, describe, convert and fit particle size distributions (MFiX semantics)",
    max_term_width = 100
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Sample a normal distribution (truncated to [min, max], default mean ∓ 3·stdev).
    Normal(Sample),
    /// Sample a log-normal given by its physical mean and stdev (default bounds exp(μ ∓ 3σ)).
    Lognormal(Sample),
    /// Sample a monodisperse "distribution" (--d).
    Mono(Sample),
    /// Sample uniformly in diameter on [min, max].
    Uniform(Sample),
    /// Sample an MFiX custom PSD file (--file).
    Custom(Sample),
    /// Exact properties of a distribution and the MFiX keywords that express it.
    Stats(Describe),
    /// Write a distribution as an MFiX custom PSD file (CDF table, ≤ 100 rows).
    Convert(Convert),
    /// Fit normal and log-normal distributions to measured diameters (CSV column `d`).
    Fit(FitArgs),
    /// The MFiX hopper tutorial's two distributions: diameters, histogram CSV and .rrd.
    Demo(Demo),
}

#[derive(Args)]
struct Sample {
    #[command(flatten)]
    psd: PsdArgs,
    #[command(flatten)]
    out: SampleOut,
}

#[derive(Args)]
struct SampleOut {
    /// Number of diameters; 0 streams until the reader closes the pipe.
    #[arg(long, conflicts_with_all = ["volume", "mass"])]
    count: Option<u64>,
    /// Stop once the particles' total volume (m³) reaches this value.
    #[arg(long, conflicts_with = "mass")]
    volume: Option<f64>,
    /// Stop once the particles' total mass (kg) reaches this value (needs --density).
    #[arg(long, requires = "density")]
    mass: Option<f64>,
    /// Particle density, kg/m³ (for --mass).
    #[arg(long)]
    density: Option<f64>,
    /// Seed of the random stream.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Write the diameters to this file instead of stdout.
    #[arg(long, short = 'o')]
    output: Option<PathBuf>,
    /// Write a histogram CSV (design.md §5) with the exact expected count per bin.
    #[arg(long)]
    hist: Option<PathBuf>,
    /// Number of histogram bins over [min, max].
    #[arg(long, default_value_t = 40)]
    bins: usize,
    /// Phase number written in the histogram.
    #[arg(long, default_value_t = 1)]
    phase: u32,
    /// Record the histogram and the exact pdf in a Rerun .rrd file.
    #[arg(long)]
    rrd: Option<PathBuf>,
}

#[derive(Args)]
struct Describe {
    /// Distribution family.
    #[arg(value_enum)]
    kind: DistKind,
    #[command(flatten)]
    psd: PsdArgs,
    /// IC or BC number used in the printed MFiX keywords.
    #[arg(long, default_value_t = 1)]
    id: u32,
    /// Phase number used in the printed MFiX keywords.
    #[arg(long, default_value_t = 1)]
    phase: u32,
    /// Print the keywords for a mass inlet (BC_…) instead of an initial condition (IC_…).
    #[arg(long)]
    bc: bool,
}

#[derive(Args)]
struct Convert {
    /// Distribution family.
    #[arg(value_enum)]
    kind: DistKind,
    #[command(flatten)]
    psd: PsdArgs,
    /// Output file.
    #[arg(long, short = 'o', conflicts_with_all = ["ic", "bc"])]
    output: Option<PathBuf>,
    /// Name the file for this initial-condition region: IC_PSD_<ic>_<phase>.txt.
    #[arg(long, conflicts_with = "bc", requires = "phase")]
    ic: Option<u32>,
    /// Name the file for this mass-inlet boundary: BC_PSD_<bc>_<phase>.txt.
    #[arg(long, requires = "phase")]
    bc: Option<u32>,
    /// Phase number for the conventional name.
    #[arg(long)]
    phase: Option<u32>,
    /// Directory for the conventional name.
    #[arg(long, default_value = ".")]
    dir: PathBuf,
    /// Rows of the table (MFiX reads at most 100).
    #[arg(long, default_value_t = 100)]
    rows: usize,
}

#[derive(Args)]
struct FitArgs {
    /// CSV with a `d` column (metres); `-` reads stdin.
    #[arg(long, short = 'i', default_value = "-")]
    input: String,
    /// Family to fit; both by default, and the lower AIC wins.
    #[arg(long, value_parser = ["normal", "lognormal", "both"], default_value = "both")]
    family: String,
    /// Known lower truncation bound, m (the likelihood honours it).
    #[arg(long, requires = "max")]
    min: Option<f64>,
    /// Known upper truncation bound, m.
    #[arg(long, requires = "min")]
    max: Option<f64>,
    /// Write the best fit as an MFiX custom PSD file.
    #[arg(long)]
    out_table: Option<PathBuf>,
}

#[derive(Args)]
struct Demo {
    /// Directory for the outputs (created).
    #[arg(long, default_value = "out/psd-demo")]
    out_dir: PathBuf,
    /// Diameters drawn per distribution.
    #[arg(long, default_value_t = 100_000)]
    count: u64,
    /// Seed.
    #[arg(long, default_value_t = 7)]
    seed: u64,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    main_with("psd-sample", || run(cli))
}

fn run(cli: Cli) -> Result<()> {
    match cli.cmd {
        Cmd::Normal(s) => sample_cmd(DistKind::Normal, s),
        Cmd::Lognormal(s) => sample_cmd(DistKind::Lognormal, s),
        Cmd::Mono(s) => sample_cmd(DistKind::Mono, s),
        Cmd::Uniform(s) => sample_cmd(DistKind::Uniform, s),
        Cmd::Custom(s) => sample_cmd(DistKind::Custom, s),
        Cmd::Stats(d) => stats_cmd(d),
        Cmd::Convert(c) => convert_cmd(c),
        Cmd::Fit(f) => fit_cmd(f),
        Cmd::Demo(d) => demo_cmd(d),
    }
}

fn build(kind: DistKind, args: &PsdArgs) -> Result<(PsdSpec, Psd)> {
    let spec = args.spec(kind)?;
    let psd = spec
        .build()
        .with_context(|| format!("distribution {spec}"))?;
    Ok((spec, psd))
}

/// When to stop drawing.
#[derive(Clone, Copy)]
enum Stop {
    Count(u64),
    Forever,
    Volume(f64),
}

fn stop_rule(o: &SampleOut) -> Result<Stop> {
    if let Some(v) = o.volume {
        if !(v > 0.0) || !v.is_finite() {
            return Err(usage(format!(
                "--volume must be a positive number of m³ (got {v})"
            )));
        }
        return Ok(Stop::Volume(v));
    }
    if let Some(m) = o.mass {
        let rho = o.density.unwrap_or(f64::NAN);
        if !(m > 0.0) || !m.is_finite() || !(rho > 0.0) || !rho.is_finite() {
            return Err(usage(format!(
                "--mass and --density must be positive (got {m} kg, {rho} kg/m³)"
            )));
        }
        return Ok(Stop::Volume(m / rho));
    }
    match o.count {
        Some(0) => Ok(Stop::Forever),
        Some(n) => Ok(Stop::Count(n)),
        None => Err(usage(
            "give one of --count N (0 = stream), --volume V or --mass M --density RHO",
        )),
    }
}

/// Draw diameters, writing CSV to `w` and filling `hist`. Returns the number drawn.
fn draw(
    psd: &Psd,
    stop: Stop,
    seed: u64,
    mut w: impl Write,
    mut hist: Option<&mut Histogram>,
) -> Result<u64> {
    let sampler = psd.sampler();
    let mut r = rng::stream(seed, "psd-sample");
    let mut buf = Vec::with_capacity(1 << 20);
    buf.extend_from_slice(b"d\n");
    let mut n = 0u64;
    let mut vol = 0.0f64;
    let sixth_pi = std::f64::consts::PI / 6.0;
    loop {
        let done = match stop {
            Stop::Count(c) => n >= c,
            Stop::Forever => false,
            Stop::Volume(v) => vol >= v,
        };
        if done {
            break;
        }
        let d = sampler.sample(&mut r);
        n += 1;
        if let Stop::Volume(_) = stop {
            vol += sixth_pi * d * d * d;
        }
        push_f64(&mut buf, d);
        buf.push(b'\n');
        if let Some(h) = hist.as_deref_mut() {
            h.add(d);
        }
        if buf.len() >= (1 << 20) - 64 {
            w.write_all(&buf).context("writing diameters")?;
            buf.clear();
        }
    }
    w.write_all(&buf).context("writing diameters")?;
    w.flush().context("writing diameters")?;
    Ok(n)
}

fn expected_fn(psd: &Psd, n: u64) -> impl Fn(f64, f64) -> f64 + '_ {
    move |lo, hi| n as f64 * psd.prob(lo, hi)
}

fn write_hist(path: &Path, h: &Histogram, psd: &Psd, phase: u32) -> Result<()> {
    let f = File::create(path).with_context(|| format!("creating {}", path.display()))?;
    let ex = expected_fn(psd, h.total());
    h.write_csv(BufWriter::new(f), None, phase, Some(&ex))
        .with_context(|| format!("writing {}", path.display()))
}

fn record_psd(rec: &Recording, name: &str, spec: &PsdSpec, psd: &Psd, h: &Histogram) -> Result<()> {
    let n = h.total();
    rec.set_time(0, None);
    rec.log_histogram(&entity::psd::histogram(name), h)?;
    let expected: Vec<f64> = (0..h.bins())
        .map(|j| {
            let (a, b) = h.edges(j);
            n as f64 * psd.prob(a, b)
        })
        .collect();
    rec.log_bars(
        &entity::psd::expected(name),
        h,
        &expected,
        [230, 120, 40, 160],
    )?;
    // Exact pdf scaled to counts per bin: N·f(d)·Δ, d in mm.
    let width = (h.hi - h.lo) / h.bins() as f64;
    let pts: Vec<[f64; 2]> = (0..=400)
        .map(|i| {
            let d = psd.min() + (psd.max() - psd.min()) * f64::from(i) / 400.0;
            [d * 1e3, n as f64 * psd.pdf(d) * width]
        })
        .collect();
    rec.log_curve(&entity::psd::pdf(name), &pts, [200, 30, 30, 255])?;
    rec.log_text(&entity::psd::summary(name), &summary_markdown(spec, psd, n))?;
    rec.flush()?;
    Ok(())
}

fn summary_markdown(spec: &PsdSpec, psd: &Psd, n: u64) -> String {
    let [d10, d50, d90] = psd.d10_d50_d90();
    format!(
        "# {spec}\n\n| property | value |\n|---|---|\n| samples | {n} |\n| min / max (m) | {} / {} |\n| mean (m) | {} |\n| stdev (m) | {} |\n| mean volume (m³) | {} |\n| d10 / d50 / d90 (m) | {} / {} / {} |\n| d32 / d43 (m) | {} / {} |\n",
        psd.min(),
        psd.max(),
        psd.mean(),
        psd.stdev(),
        psd.mean_volume(),
        d10,
        d50,
        d90,
        psd.d32(),
        psd.d43()
    )
}

fn sample_cmd(kind: DistKind, s: Sample) -> Result<()> {
    let (spec, psd) = build(kind, &s.psd)?;
    let stop = stop_rule(&s.out)?;
    if matches!(stop, Stop::Forever) && (s.out.hist.is_some() || s.out.rrd.is_some()) {
        return Err(usage(
            "--hist and --rrd need a finite --count, --volume or --mass",
        ));
    }
    if s.out.bins == 0 {
        return Err(usage("--bins must be at least 1"));
    }
    let rec = s
        .out
        .rrd
        .as_deref()
        .map(|p| {
            let group = entity::psd::phase_group(s.out.phase);
            Recording::create_with(
                p,
                "polydem-psd-sample",
                &format!("psd-sample {spec}"),
                &Layout::PsdSample {
                    groups: vec![group],
                },
            )
        })
        .transpose()?;
    let mut hist = (s.out.hist.is_some() || rec.is_some()).then(|| {
        Histogram::new(
            psd.min(),
            psd.max().max(psd.min() * (1.0 + 1e-12)),
            s.out.bins,
        )
    });
    let n = match &s.out.output {
        Some(p) => {
            let f = File::create(p).with_context(|| format!("creating {}", p.display()))?;
            draw(&psd, stop, s.out.seed, BufWriter::new(f), hist.as_mut())?
        }
        None => draw(
            &psd,
            stop,
            s.out.seed,
            std::io::stdout().lock(),
            hist.as_mut(),
        )?,
    };
    if let (Some(path), Some(h)) = (&s.out.hist, &hist) {
        write_hist(path, h, &psd, s.out.phase)?;
    }
    if let (Some(rec), Some(h)) = (&rec, &hist) {
        record_psd(rec, &entity::psd::phase_group(s.out.phase), &spec, &psd, h)?;
    }
    eprintln!("psd-sample: {n} diameters from {spec}");
    Ok(())
}

fn stats_text(spec: &PsdSpec, psd: &Psd, prefix: &str, id: u32, phase: u32) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let [d10, d50, d90] = psd.d10_d50_d90();
    let rows: [(&str, f64); 13] = [
        ("min_m", psd.min()),
        ("max_m", psd.max()),
        ("window_probability", psd.window_probability()),
        ("mean_m", psd.mean()),
        ("stdev_m", psd.stdev()),
        ("mean_d3_m3", psd.raw_moment(3)),
        ("mean_volume_m3", psd.mean_volume()),
        ("d10_m", d10),
        ("d50_m", d50),
        ("d90_m", d90),
        ("d32_m", psd.d32()),
        ("d43_m", psd.d43()),
        ("particles_per_m3_solid", 1.0 / psd.mean_volume()),
    ];
    let _ = writeln!(s, "spec = {spec}");
    for (k, v) in rows {
        let _ = writeln!(s, "{k} = {}", polydem_psd::fmt_real(v));
    }
    let _ = writeln!(s, "# MFiX keywords");
    for k in spec.mfix_keywords(prefix, id, phase) {
        let _ = writeln!(s, "{k}");
    }
    s
}

fn stats_cmd(d: Describe) -> Result<()> {
    let (spec, psd) = build(d.kind, &d.psd)?;
    let text = stats_text(&spec, &psd, if d.bc { "BC" } else { "IC" }, d.id, d.phase);
    std::io::stdout()
        .lock()
        .write_all(text.as_bytes())
        .context("writing stdout")?;
    Ok(())
}

fn convert_cmd(c: Convert) -> Result<()> {
    let (spec, psd) = build(c.kind, &c.psd)?;
    if c.rows < 2 || c.rows > mfix::MFIX_MAX_ROWS {
        return Err(usage(format!(
            "--rows must be in 2..={} (MFiX reads at most {} rows)",
            mfix::MFIX_MAX_ROWS,
            mfix::MFIX_MAX_ROWS
        )));
    }
    let table = mfix::to_mfix_table(&psd, c.rows)?;
    let path = match (&c.output, c.ic, c.bc, c.phase) {
        (Some(p), None, None, _) => p.clone(),
        (None, Some(id), None, Some(m)) => {
            c.dir.join(PsdFileName::new(Region::Ic, id, m)?.to_string())
        }
        (None, None, Some(id), Some(m)) => {
            c.dir.join(PsdFileName::new(Region::Bc, id, m)?.to_string())
        }
        _ => {
            return Err(usage(
                "give --output FILE, or --ic ID --phase M, or --bc ID --phase M",
            ));
        }
    };
    let header = format!("!Diameter(m) CDF  from {spec}");
    std::fs::write(&path, mfix::write_custom(&table, &header))
        .with_context(|| format!("writing {}", path.display()))?;
    let tp = Psd::tabulated(table)?;
    eprintln!(
        "psd-sample: wrote {} ({} rows); mean {} m vs exact {} m",
        path.display(),
        match tp.shape() {
            polydem_psd::Shape::Tabulated(t) => t.x.len(),
            _ => 0,
        },
        tp.mean(),
        psd.mean()
    );
    Ok(())
}

fn read_diameters(input: &str) -> Result<Vec<f64>> {
    let (reader, name): (Box<dyn BufRead>, String) = if input == "-" {
        (Box::new(BufReader::new(std::io::stdin())), "<stdin>".into())
    } else {
        let f = File::open(input).with_context(|| format!("opening {input}"))?;
        (Box::new(BufReader::new(f)), input.to_owned())
    };
    let rdr = DiameterReader::new(reader, &name)?;
    let mut v = Vec::new();
    for d in rdr {
        v.push(d?);
    }
    Ok(v)
}

fn fit_cmd(f: FitArgs) -> Result<()> {
    let data = read_diameters(&f.input)?;
    let bounds = f.min.zip(f.max);
    let families: &[Family] = match f.family.as_str() {
        "normal" => &[Family::Normal],
        "lognormal" => &[Family::LogNormal],
        _ => &[Family::Normal, Family::LogNormal],
    };
    use std::fmt::Write as _;
    let mut out = String::new();
    let mut best: Option<polydem_psd::fit::Fit> = None;
    for &fam in families {
        let r = fit(&data, fam, bounds)?;
        let _ = writeln!(
            out,
            "# {:?} fit, n = {}{}",
            fam,
            r.n,
            bounds
                .map(|(a, b)| format!(", truncated to [{a}, {b}] m"))
                .unwrap_or_default()
        );
        for p in r.params.iter().chain(r.physical.iter().flatten()) {
            let _ = writeln!(out, "{} = {} ± {}", p.name, p.value, p.se);
        }
        let _ = writeln!(
            out,
            "log_likelihood = {}\naic = {}\nks_d = {}\nks_p = {}\nspec = {}",
            r.log_likelihood, r.aic, r.ks_d, r.ks_p, r.spec
        );
        if best.as_ref().is_none_or(|b| r.aic < b.aic) {
            best = Some(r);
        }
    }
    let Some(best) = best else {
        bail!("no family fitted")
    };
    let _ = writeln!(out, "# best (lowest AIC)\nbest = {}", best.spec);
    std::io::stdout()
        .lock()
        .write_all(out.as_bytes())
        .context("writing stdout")?;
    if let Some(p) = &f.out_table {
        let psd = best.spec.build()?;
        let t = mfix::to_mfix_table(&psd, mfix::MFIX_MAX_ROWS)?;
        std::fs::write(
            p,
            mfix::write_custom(&t, &format!("!Diameter(m) CDF  fit {}", best.spec)),
        )
        .with_context(|| format!("writing {}", p.display()))?;
    }
    Ok(())
}

fn demo_cmd(d: Demo) -> Result<()> {
    std::fs::create_dir_all(&d.out_dir)
        .with_context(|| format!("creating {}", d.out_dir.display()))?;
    let t0 = std::time::Instant::now();
    // The MFiX hopper tutorial (hopper_mass_inflow.mfx): IC 2 phase 1 and BC 2 phase 2.
    let phases = [
        (
            1u32,
            "normal:mean=0.002,stdev=0.0002,min=0.001,max=0.003",
            "initial bed (IC 2)",
        ),
        (
            2u32,
            "lognormal:mean=0.0041,stdev=0.001,min=0.002,max=0.008",
            "mass inlet (BC 2)",
        ),
    ];
    let rec = Recording::create_with(
        &d.out_dir.join("psd.rrd"),
        "polydem-psd-sample",
        "psd-sample demo: the hopper tutorial's two PSDs",
        &Layout::PsdSample {
            groups: phases
                .iter()
                .map(|p| entity::psd::phase_group(p.0))
                .collect(),
        },
    )?;
    let mut hist_csv = Vec::new();
    hist_csv.extend_from_slice(polydem_core::histogram::HIST_HEADER.as_bytes());
    hist_csv.push(b'\n');
    let mut report = String::new();
    for (phase, s, what) in phases {
        let spec = PsdSpec::parse(s)?;
        let psd = spec.build()?;
        let mut h = Histogram::new(psd.min(), psd.max(), 40);
        let path = d.out_dir.join(format!("phase{phase}_d.csv"));
        let f = File::create(&path).with_context(|| format!("creating {}", path.display()))?;
        let n = draw(
            &psd,
            Stop::Count(d.count),
            d.seed.wrapping_add(u64::from(phase)),
            BufWriter::new(f),
            Some(&mut h),
        )?;
        let ex = expected_fn(&psd, n);
        h.write_rows(&mut hist_csv, None, phase, Some(&ex));
        record_psd(&rec, &entity::psd::phase_group(phase), &spec, &psd, &h)?;
        report.push_str(&format!(
            "phase {phase} ({what}): {spec}\n  {n} diameters → {}\n  exact mean {:.4} mm, stdev {:.4} mm, mean volume {:.4e} m³, d10/d50/d90 {:.3}/{:.3}/{:.3} mm\n",
            path.display(),
            psd.mean() * 1e3,
            psd.stdev() * 1e3,
            psd.mean_volume(),
            psd.quantile(0.1) * 1e3,
            psd.quantile(0.5) * 1e3,
            psd.quantile(0.9) * 1e3,
        ));
    }
    let hp = d.out_dir.join("hist.csv");
    std::fs::write(&hp, &hist_csv).with_context(|| format!("writing {}", hp.display()))?;
    rec.flush()?;
    eprint!("{report}");
    eprintln!(
        "histograms → {}\nrecording  → {} (replay: rerun {})\ndone in {:.2} s",
        hp.display(),
        rec.path().display(),
        rec.path().display(),
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}
