//! `seed-lattice`: seed one phase of particles on a cubic or HCP lattice into a box or the
//! inside of an STL, and write the particles CSV (`id,phase,d,x,y,z,vx,vy,vz`) on stdout.
//!
//! ```text
//! psd-sample normal --mean 2e-3 --stdev 2e-4 --min 1e-3 --max 3e-3 --seed 7 --count 0 \
//!   | seed-lattice --stl hopper.stl --lattice hex --solids-fraction 0.01 --d-max 3e-3 \
//!       --wall-clearance 4.2e-3 > bed.csv
//! seed-lattice --psd normal --mean 2e-3 --stdev 2e-4 --min 1e-3 --max 3e-3 --seed 7 \
//!   --stl hopper.stl --solids-fraction 0.01 --wall-clearance 4.2e-3 > bed.csv
//! ```
//!
//! Diameters come from stdin or `--input` (CSV with a `d` column, the output of
//! `psd-sample`), or are sampled from `--psd KIND` with the same flags as `psd-sample` (and
//! the same random stream, so `--count N` gives the same diameters both ways). The largest
//! diameter that sets the pitch is `--d-max` when given (a larger diameter is an error),
//! otherwise the largest of the diameters used; a sampled PSD uses its maximum.

use std::fs::File;
use std::io::{BufRead, BufReader, BufWriter, IsTerminal as _, Write as _};
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context as _, Result};
use clap::{Parser, ValueEnum};
use polydem_cli::{DistKind, PsdArgs, main_with, usage};
use polydem_core::ParticleTable;
use polydem_core::csv_schema::DiameterReader;
use polydem_core::rng;
use polydem_geometry::{WallMesh, read_stl};
use polydem_record::Recording;
use polydem_record::entity;
use polydem_record::layout::Layout;
use polydem_seed::{
    DEFAULT_GRAVITY, Diameters, Fill, LatticeKind, LatticeParams, PhaseSpec, Quantity, Region,
    SeedError, SeedReport, Seeder,
};

const EXAMPLES: &str = "\
Examples:
  psd-sample normal --mean 2e-3 --stdev 2e-4 --min 1e-3 --max 3e-3 --count 0 --seed 7 \\
    | seed-lattice --stl hopper.stl --solids-fraction 0.01 --d-max 3e-3 --wall-clearance 4.2e-3
  seed-lattice --psd mono --d 1e-3 --box 0,0,0,0.05,0.05,0.05 --count 1000 --lattice cubic
  seed-lattice --input d.csv --box 0,0,0,0.1,0.2,0.1 --mass 0.5 --density 2500 --rrd seed.rrd";

#[derive(Parser)]
#[command(
    name = "seed-lattice",
    version,
    about = "Seed particles on a cubic or HCP lattice, bottom-up against gravity, into a box or an STL; never overlapping",
    after_long_help = EXAMPLES,
    allow_negative_numbers = true,
    max_term_width = 100
)]
struct Cli {
    /// Read diameters (CSV column `d`) from this file; `-` is stdin (the default without --psd).
    #[arg(long, short = 'i', conflicts_with = "psd")]
    input: Option<PathBuf>,
    /// Sample this distribution instead of reading diameters (flags as in psd-sample).
    #[arg(long, value_enum)]
    psd: Option<DistKind>,
    #[command(flatten)]
    psd_args: PsdArgs,
    /// Largest diameter the input may hold, m: sets the lattice pitch (default: the largest
    /// diameter used; a sampled PSD uses its max).
    #[arg(long, conflicts_with = "psd")]
    d_max: Option<f64>,

    /// Region box `xlo,ylo,zlo,xhi,yhi,zhi`, m (default: the STL's bounds).
    #[arg(long = "box", value_parser = parse_box, allow_hyphen_values = true)]
    region_box: Option<[f64; 6]>,
    /// Seed inside this STL (intersected with the box); open rims are capped by planes.
    #[arg(long)]
    stl: Option<PathBuf>,
    /// Region volume the solids fraction refers to, m³ (default: the exact volume of the
    /// box ∩ STL; MFiX's hopper uses its cut-cell IC_VOL ≈ 1.7178e-3).
    #[arg(long)]
    region_volume: Option<f64>,

    /// Lattice: cubic or hex (HCP, MFiX HEXA).
    #[arg(long, default_value = "hex", value_parser = parse_lattice)]
    lattice: LatticeKind,
    /// Clearance between neighbours as a fraction of the largest diameter (MFiX IC_DES_SPACING).
    #[arg(long, default_value_t = 0.05)]
    spacing: f64,
    /// Per-axis factors on the clearance `fx,fy,fz`.
    #[arg(long, value_parser = parse_vec3, default_value = "1,1,1")]
    space_factor: [f64; 3],
    /// Random site offsets in [0, 1] (MFiX IC_DES_RAND), bounded so nothing can overlap.
    #[arg(long, default_value_t = 0.0)]
    randomness: f64,
    /// Per-axis randomness factors `fx,fy,fz` in [0, 1].
    #[arg(long, value_parser = parse_vec3, default_value = "1,1,1")]
    rand_factor: [f64; 3],
    /// Gravity direction `gx,gy,gz`; layers stack against it.
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    gravity: Option<[f64; 3]>,
    /// Fill bottom-up (MFiX) or spread evenly over the region.
    #[arg(long, value_enum, default_value = "bottom-up")]
    fill: FillArg,
    /// Smallest centre distance to walls (STL facets, box faces), m (default 1.05·d_max/2;
    /// MFiX's hopper tutorial: 4.2e-3).
    #[arg(long)]
    wall_clearance: Option<f64>,

    /// Solids volume fraction of the region.
    #[arg(long)]
    solids_fraction: Option<f64>,
    /// Number of particles.
    #[arg(long)]
    count: Option<u64>,
    /// Total mass, kg (needs --density).
    #[arg(long, requires = "density")]
    mass: Option<f64>,
    /// Particle density, kg/m³.
    #[arg(long)]
    density: Option<f64>,

    /// Phase index written to the `phase` column.
    #[arg(long, default_value_t = 1)]
    phase: u32,
    /// Stack above the particles of this CSV (written first, ids continued).
    #[arg(long)]
    on: Option<PathBuf>,
    /// Seed of the random streams (PSD sampling: "psd-sample", offsets: "seed-lattice/jitter").
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Write the particles here instead of stdout.
    #[arg(long, short = 'o')]
    output: Option<PathBuf>,
    /// Record the geometry and the seeded particles in a Rerun .rrd file.
    #[arg(long)]
    rrd: Option<PathBuf>,
    /// Do not print the seeding report on stderr.
    #[arg(long, short = 'q')]
    quiet: bool,
}

#[derive(Clone, Copy, ValueEnum)]
enum FillArg {
    BottomUp,
    Spread,
}

fn parse_lattice(s: &str) -> Result<LatticeKind, String> {
    s.parse().map_err(|e: SeedError| e.to_string())
}

fn parse_list(s: &str, n: usize) -> Result<Vec<f64>, String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| {
            x.trim()
                .parse::<f64>()
                .map_err(|_| format!("{x:?} is not a number"))
        })
        .collect::<Result<_, _>>()?;
    if v.len() != n {
        return Err(format!(
            "expected {n} comma-separated numbers, got {}",
            v.len()
        ));
    }
    Ok(v)
}

fn parse_vec3(s: &str) -> Result<[f64; 3], String> {
    let v = parse_list(s, 3)?;
    Ok([v[0], v[1], v[2]])
}

fn parse_box(s: &str) -> Result<[f64; 6], String> {
    let v = parse_list(s, 6)?;
    Ok([v[0], v[1], v[2], v[3], v[4], v[5]])
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    main_with("seed-lattice", || run(cli))
}

/// Settings errors are usage errors (exit 2); everything else is a runtime error (exit 1).
fn settings<T>(r: Result<T, SeedError>) -> Result<T> {
    r.map_err(|e| usage(e.to_string()))
}

fn run(cli: Cli) -> Result<()> {
    let lattice = settings(LatticeParams::new(
        cli.lattice,
        cli.spacing,
        cli.space_factor,
        cli.randomness,
        cli.rand_factor,
    ))?;
    let quantity = settings(Quantity::from_options(
        cli.solids_fraction,
        cli.count,
        cli.mass,
        cli.density,
    ))?;
    let mut spec = PhaseSpec::new(cli.phase, lattice, quantity);
    spec.gravity = cli.gravity.unwrap_or(DEFAULT_GRAVITY);
    spec.fill = match cli.fill {
        FillArg::BottomUp => Fill::BottomUp,
        FillArg::Spread => Fill::Spread,
    };
    spec.wall_clearance = cli.wall_clearance;
    spec.density = cli.density;

    // Geometry and region.
    let mesh = cli
        .stl
        .as_ref()
        .map(|p| read_stl(p).with_context(|| format!("reading {}", p.display())))
        .transpose()?;
    let wall = mesh
        .as_ref()
        .map(|m| {
            WallMesh::new(m).with_context(|| {
                format!(
                    "building the wall mesh of {}",
                    cli.stl
                        .as_ref()
                        .map_or(String::new(), |p| p.display().to_string())
                )
            })
        })
        .transpose()?;
    let (lo, hi) = match (cli.region_box, &wall) {
        (Some(b), _) => ([b[0], b[1], b[2]], [b[3], b[4], b[5]]),
        (None, Some(w)) => w.bounds(),
        (None, None) => return Err(usage("give --box, --stl or both")),
    };
    let region = match &wall {
        Some(w) => Region::in_wall(lo, hi, w).context("seeding region")?,
        None => settings(Region::new_box(lo, hi))?,
    };
    let region = match cli.region_volume {
        Some(v) => settings(region.with_volume(v))?,
        None => region,
    };

    // Earlier particles to stack on.
    let mut seeder = match &cli.on {
        Some(p) => {
            let f = File::open(p).with_context(|| format!("opening {}", p.display()))?;
            Seeder::from_particles(ParticleTable::read_csv(
                BufReader::new(f),
                &p.display().to_string(),
            )?)
        }
        None => Seeder::new(),
    };

    let mut jitter = rng::stream(cli.seed, "seed-lattice/jitter");
    let report = match cli.psd {
        Some(kind) => {
            let spec_psd = cli.psd_args.spec(kind)?;
            let psd = spec_psd
                .build()
                .with_context(|| format!("distribution {spec_psd}"))?;
            let sampler = psd.sampler();
            let mut prng = rng::stream(cli.seed, "psd-sample");
            seeder.seed(
                &spec,
                &region,
                Diameters::Sampled {
                    dist: &sampler,
                    rng: &mut prng,
                },
                &mut jitter,
            )?
        }
        None => {
            let (reader, name): (Box<dyn BufRead>, String) = match &cli.input {
                Some(p) if p.as_os_str() != "-" => (
                    Box::new(BufReader::new(
                        File::open(p).with_context(|| format!("opening {}", p.display()))?,
                    )),
                    p.display().to_string(),
                ),
                _ => {
                    let stdin = std::io::stdin();
                    if stdin.is_terminal() {
                        return Err(usage(
                            "no diameters: pipe them in (psd-sample … | seed-lattice …), give --input FILE, or --psd KIND",
                        ));
                    }
                    (Box::new(stdin.lock()), "<stdin>".to_owned())
                }
            };
            let mut ds = DiameterReader::new(reader, &name)?;
            seeder.seed(
                &spec,
                &region,
                Diameters::Stream {
                    iter: &mut ds,
                    d_max: cli.d_max,
                },
                &mut jitter,
            )?
        }
    };

    if let Some(path) = &cli.rrd {
        record(path, mesh.as_ref(), seeder.particles(), &report)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    let particles = seeder.particles();
    match &cli.output {
        Some(p) => {
            let f = File::create(p).with_context(|| format!("creating {}", p.display()))?;
            particles
                .write_csv(BufWriter::new(f))
                .with_context(|| format!("writing {}", p.display()))?;
        }
        None => {
            let out = std::io::stdout();
            let mut w = BufWriter::new(out.lock());
            particles
                .write_csv(&mut w)
                .context("writing particles to stdout")?;
            w.flush().context("writing particles to stdout")?;
        }
    }
    if !cli.quiet {
        eprintln!("seed-lattice: {report}");
    }
    Ok(())
}

/// `world/geometry/stl` (static mesh), `seed/particles` (the seeded points), `seed/report`.
fn record(
    path: &std::path::Path,
    mesh: Option<&polydem_core::MeshData>,
    t: &ParticleTable,
    report: &SeedReport,
) -> Result<()> {
    let rec = Recording::create_with(
        path,
        "polydem-seed-lattice",
        &format!("seed-lattice: {} particles", report.count),
        &Layout::SeedLattice,
    )?;
    rec.set_time(0, Some(0.0));
    if let Some(m) = mesh {
        rec.log_mesh(&entity::world::geometry("stl"), m, [160, 160, 170, 90])?;
    }
    let pos: Vec<[f64; 3]> = (0..t.len()).map(|i| t.pos(i)).collect();
    let (dlo, dhi) =
        t.d.iter()
            .fold((f64::MAX, f64::MIN), |(a, b), &d| (a.min(d), b.max(d)));
    rec.log_particles(
        entity::seed::PARTICLES,
        &pos,
        &t.d,
        &t.phase,
        (dlo.min(dhi), dhi),
    )?;
    rec.log_text(entity::seed::REPORT, &format!("```\n{report}\n```"))?;
    rec.log_scalar(entity::seed::COUNT, report.count as f64)?;
    rec.log_scalar(entity::seed::SOLIDS_FRACTION, report.solids_fraction)?;
    rec.flush()?;
    Ok(())
}
