//! MFiX's `particle_input.dat` (read when `gener_part_config = .False.`), both forms MFiX 21.3
//! reads:
//!
//! - **Version 1.0** (legacy; any file whose first line is not `Version 2.0`): one particle
//!   per record, `x y z radius density u v w` (3-D), as many records as the deck's
//!   `particles`. The phase is found as MFiX's `set_phase_index` finds it: the first phase
//!   whose D_P0 and RO_S0 match the particle's diameter and density within 1e-15, else
//!   within a relative 1e-4.
//! - **Version 2.0**: 18 instruction lines, `Dimension: 3`, `Particles: N`, 3 lines, one
//!   option line per variable (`Coordinates T`, `Phase_ID T|F [value]`, `Diameter T|F
//!   [value]`, `Density T|F [value]`, `Velocity T|F [u v w]`, then `Temperature`, `Species`,
//!   `User scalar`, whose columns polydem never reads since its runs have no energy, species
//!   or user variables), 3 lines, then the data from line 35: the columns of the `T`
//!   variables in that order, a `F` variable taking its value for every particle.
//!
//! Values are separated by blanks or commas. Errors name the file, the line and the field.

use polydem_core::ParticleTable;

use crate::DeckError;

/// A phase as the file is matched against: MFiX's D_P0 and RO_S0.
#[derive(Debug, Clone, Copy)]
pub struct PhaseRef {
    /// D_P0, m.
    pub d_p0: f64,
    /// RO_S0, kg/m³.
    pub density: f64,
}

fn err(file: &str, line: usize, msg: String) -> DeckError {
    DeckError::Syntax {
        file: file.to_owned(),
        line,
        msg,
    }
}

fn tokens(l: &str) -> Vec<&str> {
    l.split(|c: char| c.is_whitespace() || c == ',')
        .filter(|s| !s.is_empty())
        .collect()
}

fn number(tok: &str, file: &str, line: usize, field: &str) -> Result<f64, DeckError> {
    tok.replace(['d', 'D'], "e")
        .parse::<f64>()
        .ok()
        .filter(|x| x.is_finite())
        .ok_or_else(|| err(file, line, format!("{field}: `{tok}` is not a number")))
}

/// The phase of a particle by MFiX's rule (see the module doc), 1-based.
fn phase_of(d: f64, rho: f64, phases: &[PhaseRef]) -> Option<u32> {
    let strict = phases
        .iter()
        .position(|p| (d - p.d_p0).abs() < 1e-15 && (rho - p.density).abs() < 1e-15);
    let loose = || {
        phases.iter().position(|p| {
            (d - p.d_p0).abs() / p.d_p0 < 1e-4 && (rho - p.density).abs() / p.density < 1e-4
        })
    };
    strict.or_else(loose).map(|k| k as u32 + 1)
}

struct Row {
    line: usize,
    pos: [f64; 3],
    d: f64,
    rho: f64,
    phase: Option<u32>,
    vel: [f64; 3],
}

/// Read `particle_input.dat` text; `particles` is the deck's `particles` keyword (the record
/// count of version 1.0).
///
/// # Errors
/// [`DeckError::Syntax`] naming the line and field: a 2-D file, a missing or non-numeric
/// value, fewer records than announced, a phase outside 1..=phases or matching no phase, a
/// density other than the phase's RO_S0 (polydem phases have one density), a diameter ≤ 0.
pub fn read_particle_input(
    text: &str,
    file: &str,
    particles: Option<u64>,
    phases: &[PhaseRef],
) -> Result<ParticleTable, DeckError> {
    let lines: Vec<&str> = text.lines().collect();
    let v2 = lines
        .first()
        .is_some_and(|l| l.trim_start().starts_with("Version 2.0"));
    let rows = if v2 {
        read_v2(&lines, file)?
    } else {
        read_v1(&lines, file, particles)?
    };
    table(rows, file, phases)
}

/// Read MFiX 25's `particle_input.csv` text (MFiX reads it before `particle_input.dat`):
/// a header row naming the columns (case-insensitive: `x` with `y`, `z` after it, `phase_id`,
/// `diameter`, `density`, `u` with `v`, `w` after it; others such as `usr_var1`, `t_s`,
/// `species1` are not read), then one particle per row. A missing `phase_id` is phase 1
/// (one phase only, as MFiX), a missing `diameter` or `density` the phase's D_P0 or RO_S0, a
/// missing velocity zero. With the deck's `particles` = N, the first N rows (MFiX: fewer
/// rows than N is an error).
///
/// # Errors
/// [`DeckError::Syntax`] naming the line and column, as [`read_particle_input`].
pub fn read_particle_csv(
    text: &str,
    file: &str,
    particles: Option<u64>,
    phases: &[PhaseRef],
) -> Result<ParticleTable, DeckError> {
    let mut lines = text.lines().enumerate();
    let Some((_, head)) = lines.next() else {
        return Err(err(file, 1, "no header row".into()));
    };
    let names: Vec<String> = head
        .split(',')
        .map(|c| c.trim().trim_matches('"').trim().to_ascii_lowercase())
        .collect();
    let col = |n: &str| names.iter().position(|c| c == n);
    let Some(x) = col("x") else {
        return Err(err(
            file,
            1,
            format!(
                "no column `x` (the coordinates x, y, z; MFiX: missing particle coordinates); the header is {head:?}"
            ),
        ));
    };
    let pid = col("phase_id");
    if pid.is_none() && phases.len() > 1 {
        return Err(err(
            file,
            1,
            "no column `phase_id`, which MFiX requires with several solids phases".into(),
        ));
    }
    let (dia, den, u) = (col("diameter"), col("density"), col("u"));
    let mut rows = Vec::new();
    for (k, l) in lines {
        if particles.is_some_and(|n| rows.len() as u64 >= n) {
            break;
        }
        if l.trim().is_empty() {
            continue;
        }
        let line = k + 1;
        let cells: Vec<&str> = l.split(',').map(str::trim).collect();
        if cells.len() != names.len() {
            return Err(err(
                file,
                line,
                format!("{} columns, the header has {}", cells.len(), names.len()),
            ));
        }
        let get = |c: usize, field: &str| number(cells[c], file, line, field);
        let phase = match pid {
            Some(c) => {
                let m = get(c, "phase_id")?;
                if m.fract() != 0.0 || m < 1.0 {
                    return Err(err(
                        file,
                        line,
                        format!("phase_id: `{}` is not a phase number", cells[c]),
                    ));
                }
                m as u32
            }
            None => 1,
        };
        let pref = phases.get(phase as usize - 1);
        let d = match dia {
            Some(c) => get(c, "diameter")?,
            None => pref.map_or(f64::NAN, |p| p.d_p0),
        };
        let rho = match den {
            Some(c) => get(c, "density")?,
            None => pref.map_or(f64::NAN, |p| p.density),
        };
        let vel = match u {
            Some(c) if c + 2 < cells.len() => [get(c, "u")?, get(c + 1, "v")?, get(c + 2, "w")?],
            _ => [0.0; 3],
        };
        if x + 2 >= cells.len() {
            return Err(err(
                file,
                line,
                "the coordinates need x, y, z in three columns".into(),
            ));
        }
        rows.push(Row {
            line,
            pos: [get(x, "x")?, get(x + 1, "y")?, get(x + 2, "z")?],
            d,
            rho,
            phase: Some(phase),
            vel,
        });
    }
    if let Some(n) = particles
        && (rows.len() as u64) < n
    {
        return Err(err(
            file,
            text.lines().count(),
            format!(
                "particles = {n} in the deck, but the file has only {} (MFiX: \"Expecting {n} particles\")",
                rows.len()
            ),
        ));
    }
    table(rows, file, phases)
}

/// The particles of `rows`, their phases found and checked.
fn table(rows: Vec<Row>, file: &str, phases: &[PhaseRef]) -> Result<ParticleTable, DeckError> {
    let mut t = ParticleTable::default();
    for (k, r) in rows.into_iter().enumerate() {
        let phase = match r.phase {
            Some(m) if m >= 1 && m as usize <= phases.len() => m,
            Some(m) => {
                return Err(err(
                    file,
                    r.line,
                    format!("Phase_ID: phase {m} is not defined (mmax = {})", phases.len()),
                ));
            }
            None => phase_of(r.d, r.rho, phases).ok_or_else(|| {
                err(
                    file,
                    r.line,
                    format!(
                        "diameter {} m and density {} kg/m³ match no phase's D_P0 and RO_S0 (MFiX Error 1100)",
                        r.d, r.rho
                    ),
                )
            })?,
        };
        if !(r.d > 0.0) {
            return Err(err(
                file,
                r.line,
                format!("Diameter: must be > 0 m (got {})", r.d),
            ));
        }
        let want = phases[phase as usize - 1].density;
        if (r.rho - want).abs() > 1e-4 * want {
            return Err(err(
                file,
                r.line,
                format!(
                    "Density: {} kg/m³ differs from phase {phase}'s ro_s0 = {want} (a polydem phase has one density)",
                    r.rho
                ),
            ));
        }
        t.id.push(k as u64);
        t.phase.push(phase);
        t.d.push(r.d);
        t.x.push(r.pos[0]);
        t.y.push(r.pos[1]);
        t.z.push(r.pos[2]);
        t.vx.push(r.vel[0]);
        t.vy.push(r.vel[1]);
        t.vz.push(r.vel[2]);
    }
    Ok(t)
}

fn read_v1(lines: &[&str], file: &str, particles: Option<u64>) -> Result<Vec<Row>, DeckError> {
    const FIELDS: [&str; 8] = ["x", "y", "z", "radius", "density", "u", "v", "w"];
    // List-directed: the values of one record may span lines.
    let mut vals: Vec<(f64, usize)> = Vec::new();
    let mut rows = Vec::new();
    let want = particles.map(|n| n as usize);
    let mut start_line = 0;
    for (k, l) in lines.iter().enumerate() {
        if want.is_some_and(|n| rows.len() >= n) {
            break;
        }
        for tok in tokens(l) {
            if vals.is_empty() {
                start_line = k + 1;
            }
            let field = FIELDS[vals.len()];
            vals.push((number(tok, file, k + 1, field)?, k + 1));
            if vals.len() == 8 {
                let v: Vec<f64> = vals.iter().map(|x| x.0).collect();
                rows.push(Row {
                    line: start_line,
                    pos: [v[0], v[1], v[2]],
                    d: 2.0 * v[3],
                    rho: v[4],
                    phase: None,
                    vel: [v[5], v[6], v[7]],
                });
                vals.clear();
                if want.is_some_and(|n| rows.len() >= n) {
                    break;
                }
            }
        }
    }
    if !vals.is_empty() {
        return Err(err(
            file,
            start_line,
            format!(
                "record {} ends after {} (expected x y z radius density u v w; a 2-D file has 6 values, and polydem is 3-D)",
                rows.len() + 1,
                FIELDS[vals.len() - 1]
            ),
        ));
    }
    if let Some(n) = want
        && rows.len() < n
    {
        return Err(err(
            file,
            lines.len(),
            format!(
                "end of file after {} of the deck's particles = {n} records (MFiX Error 1201)",
                rows.len()
            ),
        ));
    }
    Ok(rows)
}

fn read_v2(lines: &[&str], file: &str) -> Result<Vec<Row>, DeckError> {
    let line = |k: usize| -> Result<&str, DeckError> {
        lines
            .get(k - 1)
            .copied()
            .ok_or_else(|| err(file, k, "the Version 2.0 header ends early".into()))
    };
    let last_int = |k: usize, what: &str| -> Result<u64, DeckError> {
        let l = line(k)?;
        tokens(l)
            .last()
            .and_then(|t| t.parse::<u64>().ok())
            .ok_or_else(|| {
                err(
                    file,
                    k,
                    format!("{what}: expected an integer at the end of `{l}`"),
                )
            })
    };
    let dim = last_int(19, "Dimension")?;
    if dim != 3 {
        return Err(err(
            file,
            19,
            format!("Dimension: {dim}-D data; polydem runs 3-D decks only"),
        ));
    }
    let n = last_int(20, "Particles")? as usize;
    // Option lines 24..=31: name, T|F, defaults.
    let option = |k: usize, name: &str, size: usize| -> Result<(bool, Vec<f64>), DeckError> {
        let l = line(k)?;
        let t = tokens(l);
        let flag = t.get(1).map(|s| s.to_ascii_uppercase());
        match flag.as_deref().map(|s| &s[..1]) {
            Some("T") => Ok((true, Vec::new())),
            Some("F") => {
                let vals = t
                    .get(2..2 + size)
                    .ok_or_else(|| {
                        err(
                            file,
                            k,
                            format!(
                                "{name}: F needs {size} default value(s) after it (MFiX Error 120)"
                            ),
                        )
                    })?
                    .iter()
                    .map(|s| number(s, file, k, name))
                    .collect::<Result<Vec<f64>, _>>()?;
                Ok((false, vals))
            }
            _ => Err(err(
                file,
                k,
                format!("{name}: the option must be T or F (got `{l}`; MFiX Error 130)"),
            )),
        }
    };
    let (xyz, _) = option(24, "Coordinates", 3)?;
    if !xyz {
        return Err(err(
            file,
            24,
            "Coordinates: must be T (MFiX Error 110)".into(),
        ));
    }
    let phase = option(25, "Phase_ID", 1)?;
    let diameter = option(26, "Diameter", 1)?;
    let density = option(27, "Density", 1)?;
    let velocity = option(28, "Velocity", 3)?;
    // Lines 29–31 (temperature, species, user scalars) hold no columns without energy,
    // species or user variables.
    let mut names: Vec<&str> = vec!["x", "y", "z"];
    if phase.0 {
        names.push("Phase_ID");
    }
    if diameter.0 {
        names.push("Diameter");
    }
    if density.0 {
        names.push("Density");
    }
    if velocity.0 {
        names.extend(["u", "v", "w"]);
    }
    let mut rows = Vec::with_capacity(n);
    let mut k = 35;
    while rows.len() < n {
        let Some(l) = lines.get(k - 1) else {
            return Err(err(
                file,
                lines.len(),
                format!(
                    "end of file after {} of Particles = {n} records (MFiX Error 1201)",
                    rows.len()
                ),
            ));
        };
        let t = tokens(l);
        if t.is_empty() {
            k += 1;
            continue;
        }
        if t.len() < names.len() {
            return Err(err(
                file,
                k,
                format!(
                    "{} values, expected {} ({})",
                    t.len(),
                    names.len(),
                    names.join(" ")
                ),
            ));
        }
        let mut v = Vec::with_capacity(names.len());
        for (tok, name) in t.iter().zip(&names) {
            v.push(number(tok, file, k, name)?);
        }
        let mut c = 3;
        let mut take = |opt: &(bool, Vec<f64>), size: usize| -> Vec<f64> {
            if opt.0 {
                let out = v[c..c + size].to_vec();
                c += size;
                out
            } else {
                opt.1.clone()
            }
        };
        let ph = take(&phase, 1)[0];
        let d = take(&diameter, 1)[0];
        let rho = take(&density, 1)[0];
        let vel = take(&velocity, 3);
        if ph.fract() != 0.0 || ph < 1.0 {
            return Err(err(
                file,
                k,
                format!("Phase_ID: `{ph}` is not a phase number"),
            ));
        }
        rows.push(Row {
            line: k,
            pos: [v[0], v[1], v[2]],
            d,
            rho,
            phase: Some(ph as u32),
            vel: [vel[0], vel[1], vel[2]],
        });
        k += 1;
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    const PHASES: [PhaseRef; 2] = [
        PhaseRef {
            d_p0: 2e-3,
            density: 2500.0,
        },
        PhaseRef {
            d_p0: 4e-3,
            density: 1000.0,
        },
    ];

    #[test]
    fn version_1_records_find_their_phase_by_diameter_and_density() {
        let text = "0.01 0.02 0.03 1.0e-3 2500.0 0.0 -0.1 0.0\n\
                    0.05, 0.02, 0.03, 2.0D-3, 1000.0,\n 0.1 0 0\n";
        let t = read_particle_input(text, "p.dat", Some(2), &PHASES).unwrap();
        assert_eq!(t.phase, vec![1, 2]);
        assert_eq!(t.d, vec![2e-3, 4e-3]);
        assert_eq!((t.x[1], t.vx[1], t.vy[0]), (0.05, 0.1, -0.1));
        // Within a relative 1e-4, as MFiX.
        let t = read_particle_input("0 0 0 1.00005e-3 2500.1 0 0 0\n", "p.dat", Some(1), &PHASES)
            .unwrap();
        assert_eq!(t.phase, vec![1]);
        let e = read_particle_input("0 0 0 1.5e-3 2500 0 0 0\n", "p.dat", Some(1), &PHASES)
            .unwrap_err()
            .to_string();
        assert!(e.contains("p.dat:1") && e.contains("match no phase"), "{e}");
        let e = read_particle_input(
            "0 0 0 1e-3 2500 0 0 0\n0 0 1e-3 5e-4\n",
            "p.dat",
            Some(2),
            &PHASES,
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("p.dat:2") && e.contains("ends after radius"),
            "{e}"
        );
        let e = read_particle_input("0 0 0 1e-3 2500 0 0 0\n", "p.dat", Some(3), &PHASES)
            .unwrap_err()
            .to_string();
        assert!(e.contains("Error 1201"), "{e}");
        let e = read_particle_input("0 0 zero 1e-3 2500 0 0 0\n", "p.dat", Some(1), &PHASES)
            .unwrap_err()
            .to_string();
        assert!(e.contains("p.dat:1: z: `zero` is not a number"), "{e}");
    }

    fn v2(options: &str, data: &str) -> String {
        let mut s = String::from("Version 2.0\n");
        for k in 2..=18 {
            s.push_str(&format!("! instructions {k}\n"));
        }
        s.push_str("Dimension: 3\nParticles: 2\n!\n!\n!\n");
        s.push_str(options);
        s.push_str("!\n!\n!\n");
        s.push_str(data);
        s
    }

    #[test]
    fn version_2_reads_the_columns_its_options_name() {
        let opts = "Coordinates: T\nPhase_ID: T\nDiameter: T\nDensity: F 1000.0\nVelocity: F 0.0 0.0 -1.0\nTemperature: F 300\nSpecies: F\nUser scalar: F\n";
        let text = v2(opts, "0.01 0.02 0.03 2 3.5e-3\n0.04 0.05 0.06 2 4.5e-3\n");
        assert_eq!(text.lines().nth(34), Some("0.01 0.02 0.03 2 3.5e-3"));
        let t = read_particle_input(&text, "p.dat", None, &PHASES).unwrap();
        assert_eq!(t.phase, vec![2, 2]);
        assert_eq!(t.d, vec![3.5e-3, 4.5e-3]);
        assert_eq!((t.z[1], t.vz[0]), (0.06, -1.0));
        // A density other than the phase's is refused by line and field.
        let text = v2(
            &opts.replace("Density: F 1000.0", "Density: T"),
            "0.01 0.02 0.03 2 3.5e-3 1000\n0.04 0.05 0.06 2 4.5e-3 1200\n",
        );
        let e = read_particle_input(&text, "p.dat", None, &PHASES)
            .unwrap_err()
            .to_string();
        assert!(e.contains("p.dat:36: Density"), "{e}");
        let e = read_particle_input(&v2(opts, "0.01 0.02 0.03 2\n"), "p.dat", None, &PHASES)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("p.dat:35") && e.contains("x y z Phase_ID Diameter"),
            "{e}"
        );
        let e = read_particle_input(
            &v2(&opts.replace("Diameter: T", "Diameter: X"), ""),
            "p.dat",
            None,
            &PHASES,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("p.dat:26: Diameter"), "{e}");
        let two_d = v2(opts, "").replace("Dimension: 3", "Dimension: 2");
        let e = read_particle_input(&two_d, "p.dat", None, &PHASES)
            .unwrap_err()
            .to_string();
        assert!(e.contains("p.dat:19") && e.contains("2-D"), "{e}");
    }
}
