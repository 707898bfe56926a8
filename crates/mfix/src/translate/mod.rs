//! A deck as a polydem scene.
//!
//! | MFiX | scene |
//! |---|---|
//! | `tstop`, `dtsolid_factor`, `gravity_x/y/z`, `des_intg_method = 'EULER'` | `[run]` end_time, dt_factor, `gravity`, symplectic Euler |
//! | `x_min` … `z_max` | `[domain]`, and MFiX's default wall on every domain face (`[[geometry.plane]]`) |
//! | `use_stl`, `geometry.stl` or the GUI's `geometry_dict` (one STL, or built: GUI transforms, several STLs, implicit shapes), `scale_stl`/`tx_stl`…/`flip_stl_normals` | `[geometry] stl` (normals into the fluid; a built or changed mesh is written as `<deck>.polydem.stl`) |
//! | `solids_model = 'DEM'`, `d_p0`, `ro_s0`, IC/BC PSD keywords | `[[phase]]` density, reference_diameter, psd (one PSD per phase) |
//! | `des_coll_model = 'LSD'`, `kn`, `kt_fac`, `des_en_input`, `des_etat_fac`, `mew` (and `_w`) | `hooke` + `mfix` damping (D_P0 masses), `linear_history` |
//! | `des_coll_model = 'HERTZIAN'`, `e_young`, `v_poisson`, `ew_young`, `vw_poisson` | `hertz` + `restitution` damping |
//! | IC box with `ic_ep_s` / `ic_des_np` / `ic_des_sm`, lattice keywords, velocities, `ic_theta_m` | `[[init]]` box ∩ geometry, MFiX's 1.05·MAX_RADIUS wall clearance |
//! | `MI` with `bc_ep_s` (or `bc_massflow_s`, `bc_volflow_s`), velocities, start/end | `[[inlet]]` on the opening of the STL in that plane (its true area), or the BC rectangle |
//! | `NSW`/`FSW`/`PSW` on a domain face; `CG_NSW`/`CG_FSW`/`CG_PSW` | that face's plane; the STL |
//! | `CG_PO`/`CG_MI` flush with a domain face | a PO/MI on that face, as MFiX converts them |
//! | `cyclic_x/y/z` | `[domain] periodic` (those faces are not walls; a BC on one is refused) |
//! | `vtk_dt` | `[output] frame_interval` |
//! | `keyframe(n)`, `kf_keyword(n,col)`, `kf_interp(n)` (`.KF/keyframe_NNNN.csv`), `omega_unit` | table signals (`{ table, column, interp, scale }`) on the keyword each column drives; ω in rad/s |
//! | `bc_wall_vel`, `bc_wall_omega`, `bc_wall_rot_center` on a CG_ wall | `[geometry] surface`; with several CG walls moving differently, the static `geometry_NNNN.stl` is `[geometry]` and each moving one a `[[geometry.mesh]]` with its `surface` |
//! | `is_type = 'STL'` (`is_NNNN.stl`), `is_wall_vel`, `is_wall_omega`, `is_wall_rot_center` | `[[geometry.mesh]]` with `motion = [translate, rotate z, rotate y, rotate x]` (MFiX's R_z·R_y·R_x about the centre plus the translation) |
//! | `particle_input.csv` (MFiX 25) or `particle_input.dat` | the initial particles |

//!
//! One file per deck section, each a function of the shared [`context`] returning its part
//! of the scene and its notes: [`gas`] (a coupled deck is refused first), [`verdict`]
//! (refusals, then keywords MFiX does not have), [`run`], [`domain`], [`geometry`] (with [`motion`]: keyframes and moving walls), [`phases`] (with [`psd`]), [`init`], [`bc`] (with
//! [`inlets`] and [`outlets`]), [`contact`] (and DTSOLID), [`monitors`], [`output`];
//! [`translate`] calls them in that order and assembles the scene.

mod bc;
mod contact;
mod context;
mod domain;
mod gas;
mod geometry;
mod init;
mod inlets;
mod monitors;
mod motion;
mod outlets;
mod output;
mod phases;
mod psd;
mod run;
mod softness;
mod verdict;

use std::path::{Path, PathBuf};

use polydem_scene::Scene;
use polydem_scene::schema::{Domain, Geometry, Output, SceneFile};

use crate::DeckError;
use crate::parse::{Deck, parse_deck};

/// A section's part of the scene and the notes a run logs about it.
type Noted<T> = (T, Vec<String>);

/// A translated deck.
#[derive(Debug, Clone)]
pub struct Translation {
    /// The scene; relative paths in it are relative to [`Translation::base`].
    pub scene: SceneFile,
    /// The initial particles of `particle_input.dat` (`gener_part_config = .False.`),
    /// which replace the scene's seeding.
    pub initial: Option<polydem_core::ParticleTable>,
    /// The deck's folder.
    pub base: PathBuf,
    /// The deck's name, for logs.
    pub name: String,
    /// What a run logs once: the gas skipped, MFiX defaults applied, derived values.
    pub notes: Vec<String>,
    /// The irrelevant keywords the deck sets, grouped by reason (for one log line each).
    pub irrelevant: Vec<(&'static str, Vec<String>)>,
    /// `ppo = .True.`: MFiX's pre-processing only; a run translates, reports and stops.
    pub preprocess_only: bool,
}

impl Translation {
    /// The validated scene.
    ///
    /// # Errors
    /// [`DeckError::Scene`] if the scene refuses a translated value.
    pub fn to_scene(&self) -> Result<Scene, DeckError> {
        Scene::validate(self.scene.clone(), self.base.clone(), self.name.clone()).map_err(
            |source| DeckError::Scene {
                file: self.name.clone(),
                err: Box::new(source),
            },
        )
    }

    /// The equivalent scene as TOML, with a header naming the deck.
    ///
    /// # Errors
    /// As [`Translation::to_scene`].
    pub fn scene_toml(&self) -> Result<String, DeckError> {
        let s = self.to_scene()?;
        let mut out = format!(
            "# polydem scene translated from the MFiX deck {} by dem-run --print-scene.\n\
             # Relative paths are relative to the deck's folder: save this file there.\n",
            self.name
        );
        for n in &self.notes {
            out.push_str(&format!("# {n}\n"));
        }
        out.push_str(&s.effective_toml());
        Ok(out)
    }
}

/// Read and translate a deck file.
///
/// # Errors
/// Every [`DeckError`].
pub fn load(path: &Path) -> Result<Translation, DeckError> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| DeckError::Read {
        path: name.clone(),
        err: source,
    })?;
    let deck = parse_deck(&text, &name)?;
    let base = path
        .parent()
        .map(|p| {
            if p.as_os_str().is_empty() {
                PathBuf::from(".")
            } else {
                p.to_owned()
            }
        })
        .unwrap_or_else(|| PathBuf::from("."));
    translate(&deck, &base)
}

/// Translate a parsed deck; `dir` is its folder (STL and PSD files are found there).
///
/// # Errors
/// Every [`DeckError`] but [`DeckError::Read`].
pub fn translate(deck: &Deck, dir: &Path) -> Result<Translation, DeckError> {
    let cx = context::Ctx { deck, dir };
    // A coupled deck's one sentence first, whatever else it holds; then refusals, then
    // keywords MFiX does not have.
    let mut notes = Vec::new();
    notes.extend(gas::check(&cx)?);
    let irrelevant = verdict::check(&cx)?;
    let preprocess_only = cx.logical("ppo", &[])? == Some(true);
    if preprocess_only {
        notes.push("ppo = .True.: MFiX's pre-processing only: the deck is translated and checked, and not run".into());
    }
    let periodic = domain::axes(&cx)?;
    let (run, n) = run::section(&cx)?;
    notes.extend(n);
    let domain = domain::section(&cx, periodic)?;
    let (mut walls, n) = geometry::section(&cx)?;
    notes.extend(n);
    let (moving, n) = motion::section(&cx, &mut walls)?;
    notes.extend(n);
    let solids = phases::solids(&cx)?;
    // The ICs and BCs carrying each phase give its PSD.
    let mut psds = psd::PsdTable::new(solids.mmax);
    let (ics, n) = init::ic_phases(&cx, &solids, &mut psds)?;
    notes.extend(n);
    let (initial, n) = init::particle_input(&cx, &solids, ics.gener)?;
    notes.extend(n);
    let (bcs, n) = bc::section(&cx, &domain, &walls, &solids, &mut psds)?;
    notes.extend(n);
    let (mut phase_set, n) = phases::section(&cx, &solids, &psds, initial.as_ref())?;
    notes.extend(n);
    let (contact, n) = contact::section(&cx, &solids, &mut phase_set.phases)?;
    notes.extend(n);
    let (dt, n) = contact::dtsolid(&contact, &solids, run.dt_factor);
    notes.extend(n);
    let (inits, n) = init::section(&cx, &ics.phases, &domain, &walls, phase_set.max_radius)?;
    notes.extend(n);
    let (inlets, n) = inlets::section(&cx, &bcs.inlet_phases, &domain, &walls)?;
    notes.extend(n);
    notes.extend(geometry::unnamed_wall_note(&bcs.cg_walls, &walls));
    let (monitors, n) = monitors::section(&cx, solids.mmax)?;
    notes.extend(n);
    let (frame_interval, n) = output::section(&cx, run.tstop)?;
    notes.extend(n);
    if cx.real("particles", &[])? == Some(0.0) && !inits.is_empty() {
        return Err(cx.invalid(
            "particles",
            &[],
            "is 0 (start empty) but an IC seeds particles",
        ));
    }
    // particle_input's overlaps (a bed saved by an earlier run, walls placed after it): MFiX
    // runs them, its springs pushing them apart; the scene allows them, and the guard's
    // overlap limit is raised above the largest at t = 0 when that exceeds its 0.2.
    let (initial_overlap, max_overlap) = match &initial {
        None => (None, None),
        Some(t) => {
            let pairs = init::max_overlap(t);
            let mut all: Vec<&polydem_geometry::WallMesh> = walls.wall.iter().collect();
            all.extend(moving.walls.iter());
            let wall = init::max_wall_overlap(t, &all);
            let worst = pairs.max(wall);
            let limit = (worst > 0.2).then(|| ((1.25 * worst * 100.0).ceil() / 100.0).min(0.9));
            if let Some(l) = limit {
                notes.push(format!(
                    "initial particles overlap the walls by up to {:.3} of a diameter at t = 0 (MFiX runs them); the stability guard's overlap limit is raised from 0.2 to {l} ([run] max_overlap, 1.25 × that overlap)",
                    wall
                ));
            }
            (
                (pairs > 0.0).then(|| ((pairs * 1e4).ceil() + 1.0) / 1e4),
                limit,
            )
        }
    };
    // Soft contacts for the deck's heights and sizes (MFiX runs them): softness.rs.
    let max_overlap =
        softness::impact_limit(&cx, run.gravity, &domain, &solids, max_overlap, &mut notes)?;
    notes.extend(softness::bed_weight_note(
        &contact.contact,
        &phase_set.phases,
        &phase_set.d_range,
        run.gravity,
        &domain,
        max_overlap,
    ));
    let title = cx
        .entry("description", &[])
        .map(|e| e.value.to_string().trim_matches('\'').to_owned())
        .or_else(|| cx.text("run_name", &[]).ok().flatten());
    let scene = SceneFile {
        title,
        gravity: run.gravity,
        domain: Domain {
            lo: domain.lo,
            hi: domain.hi,
            periodic: domain.periodic.iter().map(|&(_, axis)| axis).collect(),
        },
        geometry: Geometry {
            stl: walls.stl,
            hopper: None,
            one_sided: true,
            contain: true,
            planes: bcs.planes,
            surface: moving.surface.clone(),
            meshes: moving.meshes.clone(),
            ..Geometry::default()
        },
        phases: {
            let mut phases = phase_set.phases;
            for (m, motion, c) in &moving.rigid {
                if let Some(p) = phases.get_mut(*m as usize - 1) {
                    p.rigid_motion = Some(motion.clone());
                    p.rigid_torque_center = Some(*c);
                }
            }
            phases
        },
        contact: contact.contact,
        inits,
        inlets,
        outlets: bcs.outlets,
        monitors,
        output: Output {
            frame_interval,
            hist_bins: 20,
            checkpoint_interval: None,
        },
        run: polydem_scene::schema::Run {
            end_time: run.tstop,
            dt,
            dt_factor: if dt.is_some() {
                None
            } else {
                Some(run.dt_factor)
            },
            force_dt: false,
            integrator: run.integrator,
            threads: 1,
            seed: 0,
            skin: None,
            initial_overlap,
            max_overlap,
            energy_tolerance: None,
            guard_interval: None,
        },
    };
    Ok(Translation {
        scene,
        initial,
        base: dir.to_owned(),
        name: deck.file.clone(),
        notes,
        irrelevant,
        preprocess_only,
    })
}
