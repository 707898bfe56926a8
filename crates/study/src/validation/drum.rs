//! The rotating drum beside LIGGGHTS 3.8: the dynamic angle of repose and the radial
//! segregation of the bidisperse charge of `data/scenes/rotating_drum.toml`, measured the
//! same way for both codes from particle snapshots (`scripts/validate_drum_vs_liggghts.sh`
//! runs them and writes `docs/validation/drum.csv` through the example `validation_charts`).
//!
//! **Dynamic angle of repose** ([`free_surface`]): the particles of the drum's mid-plane slab
//! (|y − y_mid| ≤ [`Drum::slab_half`], the middle half of the drum's length, away from the end
//! plates' friction) are binned along x over |x| ≤ [`Drum::fit_half_width`]; each bin's surface
//! height is its highest particle top (z + d/2); a least-squares line z = a + b·x through the
//! bins is the free surface, and its inclination atan(b) the angle (signed: with ω_y > 0 the
//! shell at −x rises, so the bed's surface rises towards −x and the angle is negative). Taking
//! the highest particle per bin offsets every bin by at most one particle layer and by the
//! same amount on a flat surface, which the intercept absorbs. Per run the steady angle is
//! the mean of |angle| over the frames in [`STEADY_FROM`]..end, with their sample sd.
//!
//! **Radial segregation** ([`segregation_index`]): in the x–z plane, the distances of the
//! particles from the charge's centre of volume; with r̄_s and r̄_l the mean distance of the
//! small and of the large phase, S = 1 − r̄_s/r̄_l. S > 0 when the small ones sit nearer the
//! centre than the large ones (the radial core of Khakhar, McCarthy & Ottino, Phys. Fluids 9
//! (1997) 3600), 0 when both are spread alike. It is the "mean distance of the small vs the
//! large ones" measure, taken from the bed's centre rather than the drum axis so that it does
//! not depend on the fill level.
//!
//! The CSV is tidy: `code,seed,time_s,angle_deg,segregation,mid_plane_particles`, one row per
//! frame, codes as in [`super::peer::CODES`] (`polydem`: `rotating_drum_peer.toml`;
//! `liggghts`: `scripts/liggghts_drum.in`; `polydem_restitution`: `rotating_drum.toml`).

use std::path::Path;

use super::ValidationError;
use super::peer::mean_sd;
use super::table::Table;

/// One particle of a snapshot: what the measures need.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Particle {
    /// Phase id.
    pub phase: u32,
    /// Diameter, m.
    pub d: f64,
    /// Position, m.
    pub x: [f64; 3],
}

/// The drum's geometry as the measures see it: axis along y through (0, y_mid, 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drum {
    /// Inner radius, m.
    pub radius: f64,
    /// y of the mid-plane, m.
    pub y_mid: f64,
    /// Half thickness of the mid-plane slab, m.
    pub slab_half: f64,
    /// The surface is fitted over |x| ≤ this, m.
    pub fit_half_width: f64,
    /// Width of an x bin, m.
    pub bin: f64,
}

/// `data/geometry/drum.stl`: radius 50 mm, length 30 mm (y ∈ ±15 mm). The slab is the middle
/// half (|y| ≤ 7.5 mm, two to three small diameters from each end plate); the fit spans the
/// middle 60 % of the diameter (|x| ≤ 30 mm), where a rolling bed's surface is straight (its
/// ends curve along the shell); bins of 4.5 mm, one large diameter, so that each holds
/// several surface particles.
pub const DRUM: Drum = Drum {
    radius: 0.05,
    y_mid: 0.0,
    slab_half: 0.0075,
    fit_half_width: 0.03,
    bin: 0.0045,
};

/// Frames from this time on are the steady rolling bed, s: the charge, seeded on lattices,
/// falls and settles in ≈ 0.3 s and the bed takes about a quarter turn at 2 rad/s (0.8 s) to
/// rise to its dynamic angle; the chart shows the angle flat from there.
pub const STEADY_FROM: f64 = 1.0;

/// The fitted free surface of one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Surface {
    /// Inclination atan(dz/dx), degrees.
    pub angle_deg: f64,
    /// z of the line at x = 0, m.
    pub z0: f64,
    /// Bins in the fit.
    pub bins: usize,
    /// Particles in the mid-plane slab.
    pub slab_particles: usize,
}

/// The free surface of `ps` in the drum's mid-plane (see the module doc); `None` when fewer
/// than three bins hold particles.
pub fn free_surface(ps: &[Particle], drum: &Drum) -> Option<Surface> {
    let nb = ((2.0 * drum.fit_half_width / drum.bin).round() as usize).max(1);
    let width = 2.0 * drum.fit_half_width / nb as f64;
    let mut top = vec![f64::NEG_INFINITY; nb];
    let mut slab = 0;
    for p in ps {
        if (p.x[1] - drum.y_mid).abs() > drum.slab_half {
            continue;
        }
        slab += 1;
        let u = (p.x[0] + drum.fit_half_width) / width;
        if !(0.0..nb as f64).contains(&u) {
            continue;
        }
        let k = u as usize;
        top[k] = top[k].max(p.x[2] + 0.5 * p.d);
    }
    let pts: Vec<(f64, f64)> = top
        .iter()
        .enumerate()
        .filter(|(_, z)| z.is_finite())
        .map(|(k, &z)| (-drum.fit_half_width + (k as f64 + 0.5) * width, z))
        .collect();
    let (slope, z0) = super::peer::line_fit(&pts, (f64::NEG_INFINITY, f64::INFINITY))?;
    Some(Surface {
        angle_deg: slope.atan().to_degrees(),
        z0,
        bins: pts.len(),
        slab_particles: slab,
    })
}

/// S = 1 − r̄_small/r̄_large of the module doc; the small phase is the one of smaller mean
/// diameter. `None` unless exactly two phases are present.
pub fn segregation_index(ps: &[Particle]) -> Option<f64> {
    let mut phases: Vec<u32> = ps.iter().map(|p| p.phase).collect();
    phases.sort_unstable();
    phases.dedup();
    if phases.len() != 2 {
        return None;
    }
    let vol = |p: &Particle| p.d.powi(3);
    let v: f64 = ps.iter().map(vol).sum();
    let cx = ps.iter().map(|p| vol(p) * p.x[0]).sum::<f64>() / v;
    let cz = ps.iter().map(|p| vol(p) * p.x[2]).sum::<f64>() / v;
    let stats = |ph: u32| {
        let (mut n, mut d, mut r) = (0.0, 0.0, 0.0);
        for p in ps.iter().filter(|p| p.phase == ph) {
            n += 1.0;
            d += p.d;
            r += (p.x[0] - cx).hypot(p.x[2] - cz);
        }
        (d / n, r / n)
    };
    let (a, b) = (stats(phases[0]), stats(phases[1]));
    let (small, large) = if a.0 <= b.0 { (a, b) } else { (b, a) };
    Some(1.0 - small.1 / large.1)
}

/// A particles CSV with (at least) the columns `phase,d,x,y,z`, as polydem's `-o` and
/// `--snapshots` write and the script converts LIGGGHTS' dumps to.
///
/// # Errors
/// [`ValidationError::Open`] / [`ValidationError::Read`] naming the file, line and field.
pub fn read_particles(path: &Path) -> Result<Vec<Particle>, ValidationError> {
    let t = Table::open(path)?;
    let [phase, d, x, y, z] = t.columns(["phase", "d", "x", "y", "z"])?;
    t.rows()
        .map(|r| {
            Ok(Particle {
                phase: r.get(phase)?,
                d: r.get(d)?,
                x: [r.get(x)?, r.get(y)?, r.get(z)?],
            })
        })
        .collect()
}

/// One measured frame of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Which code (and scene).
    pub code: String,
    /// Seed of the initial particles.
    pub seed: u64,
    /// Time, s.
    pub time: f64,
    /// The free surface's inclination, degrees (NaN when it could not be fitted).
    pub angle_deg: f64,
    /// The segregation index S.
    pub segregation: f64,
    /// Particles in the mid-plane slab.
    pub mid_plane: usize,
}

/// Measure every frame of a snapshot folder (its `frames.csv` index: `time_s` and `file`).
///
/// # Errors
/// [`ValidationError`] when a file cannot be read or a frame holds not two phases.
pub fn measure_series(
    dir: &Path,
    code: &str,
    seed: u64,
    drum: &Drum,
) -> Result<Vec<Frame>, ValidationError> {
    let t = Table::open(&dir.join("frames.csv"))?;
    let [time, file] = t.columns(["time_s", "file"])?;
    t.rows()
        .map(|r| {
            let path = dir.join(r.text(file)?);
            let ps = read_particles(&path)?;
            let surface = free_surface(&ps, drum);
            let segregation = segregation_index(&ps).ok_or_else(|| {
                ValidationError::Data(format!("{}: not two phases", path.display()))
            })?;
            Ok(Frame {
                code: code.to_owned(),
                seed,
                time: r.get(time)?,
                angle_deg: surface.map_or(f64::NAN, |s| s.angle_deg),
                segregation,
                mid_plane: surface.map_or(0, |s| s.slab_particles),
            })
        })
        .collect()
}

/// The header of `drum.csv`.
pub const HEADER: &str = "code,seed,time_s,angle_deg,segregation,mid_plane_particles";

/// `drum.csv` from measured frames.
pub fn to_csv(frames: &[Frame]) -> String {
    let mut s = format!("{HEADER}\n");
    for f in frames {
        s += &format!(
            "{},{},{:.6},{:.4},{:.5},{}\n",
            f.code, f.seed, f.time, f.angle_deg, f.segregation, f.mid_plane
        );
    }
    s
}

/// Read `drum.csv`.
///
/// # Errors
/// [`ValidationError::Open`] / [`ValidationError::Read`] naming the file, line and field.
pub fn read_csv(path: &Path) -> Result<Vec<Frame>, ValidationError> {
    let t = Table::open_exact(path, HEADER)?;
    t.rows()
        .map(|r| {
            Ok(Frame {
                code: r.text(0)?.to_owned(),
                seed: r.get(1)?,
                time: r.get(2)?,
                angle_deg: r.get(3)?,
                segregation: r.get(4)?,
                mid_plane: r.get(5)?,
            })
        })
        .collect()
}

/// The runs in the file: (code, seed) in the order they first appear.
pub fn runs(frames: &[Frame]) -> Vec<(String, u64)> {
    let mut v: Vec<(String, u64)> = Vec::new();
    for f in frames {
        if !v.iter().any(|(c, k)| *c == f.code && *k == f.seed) {
            v.push((f.code.clone(), f.seed));
        }
    }
    v
}

/// One run's frames in time order.
pub fn run<'a>(frames: &'a [Frame], code: &str, seed: u64) -> Vec<&'a Frame> {
    frames
        .iter()
        .filter(|f| f.code == code && f.seed == seed)
        .collect()
}

/// A run's steady dynamic angle of repose: mean and sample sd of |angle| over its frames from
/// [`STEADY_FROM`] on (less 1 ms: LIGGGHTS' frames fall at whole steps, 0.1 ms before the
/// frame times), and the number of frames; `None` with fewer than two.
pub fn steady_angle(frames: &[Frame], code: &str, seed: u64) -> Option<(f64, f64, usize)> {
    let a: Vec<f64> = run(frames, code, seed)
        .iter()
        .filter(|f| f.time >= STEADY_FROM - 1e-3 && f.angle_deg.is_finite())
        .map(|f| f.angle_deg.abs())
        .collect();
    (a.len() >= 2).then(|| {
        let (m, sd) = mean_sd(&a);
        (m, sd, a.len())
    })
}

/// A run's segregation index at the first frame and averaged over its last `n` frames.
pub fn segregation_change(frames: &[Frame], code: &str, seed: u64, n: usize) -> Option<(f64, f64)> {
    let r = run(frames, code, seed);
    let first = r.first()?.segregation;
    let tail = &r[r.len().saturating_sub(n)..];
    let last = tail.iter().map(|f| f.segregation).sum::<f64>() / tail.len() as f64;
    Some((first, last))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A synthetic bed of spheres of diameter `d` on a square grid of pitch `h` in x–z and
    /// rows in y, filling the drum's circle below the line z = z0 + x·tan θ.
    fn tilted_bed(theta_deg: f64, z0: f64, d: f64, h: f64) -> Vec<Particle> {
        let t = theta_deg.to_radians().tan();
        let mut out = Vec::new();
        let n = (DRUM.radius / h) as i32;
        for i in -n..=n {
            for k in -n..=n {
                for j in -4..=4 {
                    let (x, z) = (f64::from(i) * h, f64::from(k) * h);
                    let y = f64::from(j) * 0.003;
                    if x.hypot(z) + 0.5 * d <= DRUM.radius && z + 0.5 * d <= z0 + x * t {
                        let phase = if (i + k).rem_euclid(3) == 0 { 2 } else { 1 };
                        out.push(Particle {
                            phase,
                            d,
                            x: [x, y, z],
                        });
                    }
                }
            }
        }
        out
    }

    #[test]
    fn the_fit_recovers_the_angle_of_a_tilted_bed() {
        let (d, h) = (0.003, 0.0005);
        for theta in [-35.0, -27.5, -10.0, 0.0, 20.0, 31.0] {
            let s = free_surface(&tilted_bed(theta, 0.002, d, h), &DRUM).unwrap();
            // Each bin's highest top lies below the line by less than one grid pitch in z
            // (h, plus h·tan θ across a column): errors e_i ∈ [−h(1 + |tan θ|), 0]. Their
            // constant part goes into the intercept; the rest, |e_i − ē| ≤ h(1 + |tan θ|)/2,
            // moves the least-squares slope by at most ē·Σ|x_i − x̄|/Σ(x_i − x̄)², which for
            // evenly spaced bins over ±L is ≈ 1.5/L; the angle moves by cos²θ times that.
            let e = 0.5 * h * (1.0 + theta.to_radians().tan().abs());
            let tol =
                (1.5 * e / DRUM.fit_half_width * theta.to_radians().cos().powi(2)).to_degrees();
            assert!(
                (s.angle_deg - theta).abs() <= tol,
                "θ {theta}: fitted {} (tolerance {tol})",
                s.angle_deg
            );
            assert_eq!(s.bins, 13);
            assert!((s.z0 - 0.002).abs() <= 2.0 * h * (1.0 + theta.to_radians().tan().abs()));
        }
        // The slab: particles off the mid-plane do not count.
        let mut bed = tilted_bed(25.0, 0.0, d, h);
        let n = bed.len();
        bed.push(Particle {
            phase: 1,
            d,
            x: [0.0, 0.012, 0.04],
        });
        let s = free_surface(&bed, &DRUM).unwrap();
        assert!((s.angle_deg - 25.0).abs() < 0.5);
        assert!(s.slab_particles < n);
        assert_eq!(free_surface(&[], &DRUM), None);
    }

    #[test]
    fn the_index_is_zero_for_a_mixture_and_positive_for_a_small_core() {
        // Two phases spread alike (every third site large, at any radius): S ≈ 0.
        let mixed = tilted_bed(0.0, 0.0, 0.003, 0.001);
        let s = segregation_index(&mixed).unwrap();
        assert!(s.abs() < 0.02, "{s}");
        // A core: the small ones within 15 mm of the bed's centre, the large ones outside.
        let mut core = mixed.clone();
        let v: f64 = core.iter().map(|p| p.d.powi(3)).sum();
        let cz = core.iter().map(|p| p.d.powi(3) * p.x[2]).sum::<f64>() / v;
        for p in &mut core {
            let r = p.x[0].hypot(p.x[2] - cz);
            (p.phase, p.d) = if r < 0.015 { (1, 0.003) } else { (2, 0.0045) };
        }
        // Mean distances of a disc's inner part and outer ring: S well above 0.
        let s = segregation_index(&core).unwrap();
        assert!(s > 0.4, "{s}");
        // Swapping which phase is small flips the sign (the small phase is the core).
        for p in &mut core {
            p.d = if p.phase == 1 { 0.005 } else { 0.002 };
        }
        assert!(segregation_index(&core).unwrap() < -0.4);
        let one: Vec<Particle> = mixed.iter().filter(|p| p.phase == 1).copied().collect();
        assert_eq!(segregation_index(&one), None);
    }

    #[test]
    fn the_csv_round_trips_and_the_summary_takes_the_steady_frames() {
        let frames: Vec<Frame> = (0..41)
            .map(|i| {
                let time = 0.05 * f64::from(i);
                Frame {
                    code: "liggghts".into(),
                    seed: 3,
                    time,
                    angle_deg: if time < STEADY_FROM {
                        -5.0
                    } else if i % 2 == 0 {
                        -26.0
                    } else {
                        -28.0
                    },
                    segregation: 0.01 * time,
                    mid_plane: 900,
                }
            })
            .collect();
        let dir = std::env::temp_dir().join(format!("polydem_drum_csv_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("drum.csv");
        std::fs::write(&p, to_csv(&frames)).unwrap();
        let back = read_csv(&p).unwrap();
        assert_eq!(back.len(), 41);
        assert_eq!(runs(&back), vec![("liggghts".to_owned(), 3)]);
        let (m, sd, n) = steady_angle(&back, "liggghts", 3).unwrap();
        assert_eq!(n, 21);
        assert!((m - 27.0 + 1.0 / 21.0).abs() < 1e-9, "{m}");
        assert!(sd > 0.9 && sd < 1.1);
        let (a, b) = segregation_change(&back, "liggghts", 3, 5).unwrap();
        assert!(a.abs() < 1e-12 && (b - 0.019).abs() < 1e-4);
        std::fs::write(&p, "code,seed\n").unwrap();
        let e = read_csv(&p).unwrap_err().to_string();
        assert!(e.contains("drum.csv:1") && e.contains("header"), "{e}");
        std::fs::write(&p, format!("{HEADER}\nx,1,0.0,nope,0.1,3\n")).unwrap();
        let e = read_csv(&p).unwrap_err().to_string();
        assert!(e.contains("drum.csv:2") && e.contains("angle_deg"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
