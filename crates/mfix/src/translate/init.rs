//! Initial conditions: the IC regions that carry solids (by volume fraction, count or
//! mass), MFiX's `particle_input.dat` when `gener_part_config = .False.`, and the scene's
//! `[[init]]` lattices.

use polydem_scene::schema::{FillKw, Init, LatticeKw};

use super::Noted;
use super::context::{AXES, Corners, Ctx};
use super::domain::DomainBox;
use super::geometry::Walls;
use super::phases::Solids;
use super::psd::PsdTable;
use crate::DeckError;

/// One IC region seeding one phase.
pub(super) struct IcPhase {
    pub(super) ic: u32,
    pub(super) m: u32,
    pub(super) box_: Corners,
    /// (`ic_ep_s`, `ic_des_np`, `ic_des_sm`): one of them is given.
    pub(super) quantity: (Option<f64>, Option<u64>, Option<f64>),
}

/// The IC solids of the deck.
pub(super) struct IcSolids {
    /// `gener_part_config`: the ICs seed (else particle_input.dat holds the particles).
    pub(super) gener: bool,
    /// The (IC, phase) pairs that seed, in IC then phase order.
    pub(super) phases: Vec<IcPhase>,
}

/// The ICs with solids, checked; their PSDs go into `psds` (the notes of GUI PSD files).
pub(super) fn ic_phases(
    cx: &Ctx,
    solids: &Solids,
    psds: &mut PsdTable,
) -> Result<Noted<IcSolids>, DeckError> {
    let mut notes = Vec::new();
    let gener = cx.logical("gener_part_config", &[])?.unwrap_or(false);
    let mut ic_phases = Vec::new();
    let mut ics: Vec<u32> = Vec::new();
    for key in [
        "ic_x_w", "ic_x_e", "ic_y_s", "ic_y_n", "ic_z_b", "ic_z_t", "ic_ep_s",
    ] {
        ics.extend(cx.first_indices(key));
    }
    ics.sort_unstable();
    ics.dedup();
    for &ic in &ics {
        let Some(b) = cx.region_box("ic", ic)? else {
            return Err(cx.invalid(
                "ic_x_w",
                &[ic],
                format!("IC {ic} has solids keywords but no region (ic_x_w … ic_z_t)"),
            ));
        };
        if cx.text("ic_type", &[ic])?.is_some() {
            return Err(cx.refused("ic_type", &[ic], "IC patches (restarts) are not supported"));
        }
        if cx.real("ic_ep_g", &[ic])? == Some(1.0) {
            continue;
        }
        for m in 1..=solids.mmax {
            let ep = cx.real("ic_ep_s", &[ic, m])?.filter(|x| *x > 0.0);
            let np = cx.real("ic_des_np", &[ic, m])?.filter(|x| *x > 0.0);
            let sm = cx.real("ic_des_sm", &[ic, m])?.filter(|x| *x > 0.0);
            let given = [ep, np, sm].iter().filter(|x| x.is_some()).count();
            if given == 0 {
                continue;
            }
            if given > 1 {
                return Err(cx.invalid(
                    "ic_ep_s",
                    &[ic, m],
                    "give one of ic_ep_s, ic_des_np, ic_des_sm per IC and phase (MFiX Error 1005)",
                ));
            }
            if let Some(e) = ep
                && e > 0.7
            {
                return Err(cx.invalid(
                    "ic_ep_s",
                    &[ic, m],
                    format!("must be in [0, 0.7] (MFiX Error 1012; got {e})"),
                ));
            }
            if let Some(n) = np
                && n.fract() != 0.0
            {
                return Err(cx.invalid("ic_des_np", &[ic, m], "must be an integer"));
            }
            if !gener {
                // MFiX reads particle_input.dat instead; IC solids do not seed.
                continue;
            }
            notes.extend(psds.take(cx, "ic", ic, m, solids.d_p0[m as usize - 1])?);
            ic_phases.push(IcPhase {
                ic,
                m,
                box_: b,
                quantity: (ep, np.map(|n| n as u64), sm),
            });
        }
    }
    Ok((
        IcSolids {
            gener,
            phases: ic_phases,
        },
        notes,
    ))
}

/// particle_input.dat (`gener_part_config = .False.`, unless `particles = 0`).
pub(super) fn particle_input(
    cx: &Ctx,
    solids: &Solids,
    gener: bool,
) -> Result<Noted<Option<polydem_core::ParticleTable>>, DeckError> {
    let n_particles = cx.real("particles", &[])?;
    if gener || n_particles == Some(0.0) {
        return Ok((None, Vec::new()));
    }
    // MFiX 25 reads particle_input.csv first, then particle_input.dat.
    let csv = cx.dir.join("particle_input.csv");
    let (path, is_csv) = if csv.is_file() {
        (csv, true)
    } else {
        (cx.dir.join("particle_input.dat"), false)
    };
    let name = path.display().to_string();
    let text = std::fs::read_to_string(&path).map_err(|source| {
        if source.kind() == std::io::ErrorKind::NotFound {
            cx.invalid(
                "gener_part_config",
                &[],
                format!(
                    "is .False., so the particles come from particle_input.csv (MFiX 25, read first) or {name}, which does not exist (MFiX: DEM particle input file not found; set particles = 0 to start empty)"
                ),
            )
        } else {
            DeckError::Read {
                path: name.clone(),
                err: source,
            }
        }
    })?;
    let refs: Vec<crate::particles::PhaseRef> = (0..solids.mmax as usize)
        .map(|k| crate::particles::PhaseRef {
            d_p0: solids.d_p0[k],
            density: solids.rho[k],
        })
        .collect();
    let n = n_particles.map(|n| n.max(0.0) as u64);
    let t = if is_csv {
        crate::particles::read_particle_csv(&text, &name, n, &refs)?
    } else {
        crate::particles::read_particle_input(&text, &name, n, &refs)?
    };
    let file = if is_csv {
        "particle_input.csv"
    } else {
        "particle_input.dat"
    };
    let note = format!(
        "initial particles: {} from {file} (gener_part_config = .False.{}); a scene cannot hold them: run the TOML with --init and a particles CSV",
        t.len(),
        n.map_or_else(String::new, |n| format!(
            ", particles = {n}: the first {n} rows"
        ))
    );
    let mut notes = vec![note];
    let worst = max_overlap(&t);
    if worst > 0.0 {
        notes.push(format!(
            "initial particles from {file} overlap by up to {:.3} % of the smaller diameter (MFiX runs them: the springs push them apart); the scene allows it ([run] initial_overlap)",
            100.0 * worst
        ));
    }
    Ok((Some(t), notes))
}

/// The largest overlap of a particle of `t` with a wall, as a fraction of its diameter (0
/// when none touches one).
pub(super) fn max_wall_overlap(
    t: &polydem_core::ParticleTable,
    walls: &[&polydem_geometry::WallMesh],
) -> f64 {
    let mut worst: f64 = 0.0;
    for k in 0..t.len() {
        let r = 0.5 * t.d[k];
        let p = polydem_geometry::Point3::from(t.pos(k));
        for w in walls {
            if let Some(dist) = w.distance_up_to(&p, r) {
                worst = worst.max((r - dist) / t.d[k]);
            }
        }
    }
    worst
}

/// The largest overlap of two particles of `t` as a fraction of the smaller diameter (0 when
/// none overlap).
pub(super) fn max_overlap(t: &polydem_core::ParticleTable) -> f64 {
    use std::collections::HashMap;
    let dmax = t.d.iter().copied().fold(0.0, f64::max);
    if t.len() < 2 || !(dmax > 0.0) {
        return 0.0;
    }
    let cell = |k: usize| -> [i64; 3] { t.pos(k).map(|x| (x / dmax).floor() as i64) };
    let mut grid: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
    for k in 0..t.len() {
        grid.entry(cell(k)).or_default().push(k);
    }
    let mut worst: f64 = 0.0;
    for i in 0..t.len() {
        let (c, pi) = (cell(i), t.pos(i));
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    for &j in grid
                        .get(&[c[0] + dx, c[1] + dy, c[2] + dz])
                        .into_iter()
                        .flatten()
                    {
                        if j <= i {
                            continue;
                        }
                        let pj = t.pos(j);
                        let dist = (0..3).map(|a| (pi[a] - pj[a]).powi(2)).sum::<f64>().sqrt();
                        let gap = 0.5 * (t.d[i] + t.d[j]) - dist;
                        worst = worst.max(gap / t.d[i].min(t.d[j]));
                    }
                }
            }
        }
    }
    worst
}

/// The scene's `[[init]]`: one lattice per (IC, phase), inside the STL with MFiX's
/// 1.05·MAX_RADIUS wall clearance.
pub(super) fn section(
    cx: &Ctx,
    ic_phases: &[IcPhase],
    domain: &DomainBox,
    walls: &Walls,
    max_radius: f64,
) -> Result<Noted<Vec<Init>>, DeckError> {
    let (lo, hi, tol) = (domain.lo, domain.hi, domain.tol);
    let wall = walls.wall.as_ref();
    let mut inits = Vec::new();
    for icp in ic_phases {
        let (ic, m) = (icp.ic, icp.m);
        let lattice = match cx.text_rm("ic_des_lattice", ic, m)?.as_deref() {
            None | Some("HEXA") => LatticeKw::Hex,
            Some("CUBIC") => LatticeKw::Cubic,
            Some(o) => {
                return Err(cx.invalid(
                    "ic_des_lattice",
                    &[ic],
                    format!("'{o}' is not a lattice (HEXA, CUBIC; MFiX Error 1015)"),
                ));
            }
        };
        let f3 = |stem: &str, d: f64| -> Result<[f64; 3], DeckError> {
            let mut v = [d; 3];
            for (a, ax) in AXES.iter().enumerate() {
                if let Some(x) = cx.real_rm(&format!("{stem}_{ax}"), ic, m)? {
                    v[a] = x;
                }
            }
            Ok(v)
        };
        let (b_lo, b_hi) = icp.box_;
        let whole =
            (0..3).all(|a| (b_lo[a] - lo[a]).abs() <= tol && (b_hi[a] - hi[a]).abs() <= tol);
        let mut velocity = [0.0; 3];
        for (a, k) in ["ic_u_s", "ic_v_s", "ic_w_s"].iter().enumerate() {
            velocity[a] = cx.real(k, &[ic, m])?.unwrap_or(0.0);
        }
        let theta = cx.real("ic_theta_m", &[ic, m])?;
        if let Some(t) = theta
            && t < 0.0
        {
            return Err(cx.invalid(
                "ic_theta_m",
                &[ic, m],
                format!("must be ≥ 0 m²/s² (got {t})"),
            ));
        }
        inits.push(Init {
            phase: m,
            lattice,
            spacing: cx.real_rm("ic_des_spacing", ic, m)?.unwrap_or(0.05),
            space_factor: f3("ic_des_space_factor", 1.0)?,
            randomness: cx.real_rm("ic_des_rand", ic, m)?.unwrap_or(0.0),
            rand_factor: f3("ic_des_rand_factor", 1.0)?,
            fill: FillKw::BottomUp,
            solids_fraction: icp.quantity.0,
            count: icp.quantity.1,
            mass: icp.quantity.2,
            region_box: if whole {
                None
            } else {
                Some([b_lo[0], b_lo[1], b_lo[2], b_hi[0], b_hi[1], b_hi[2]])
            },
            inside_geometry: wall.is_some(),
            wall_clearance: if wall.is_some() {
                Some(1.05 * max_radius)
            } else {
                None
            },
            region_volume: None,
            velocity,
            granular_temperature: theta.filter(|t| *t > 0.0),
        });
    }
    let mut notes = Vec::new();
    if !inits.is_empty() && wall.is_some() {
        notes.push(format!(
            "seeding: lattice sites within 1.05·MAX_RADIUS = {:e} m of the walls are dropped (MFiX's STL overlap check, MAX_RADIUS = {max_radius:e} m over D_P0 and the IC/BC PSDs); ic_ep_s is a fraction of the exact IC box ∩ STL volume (MFiX: its cut-cell volume)",
            1.05 * max_radius
        ));
    }
    Ok((inits, notes))
}
