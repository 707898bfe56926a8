//! Contact: MFiX's LSD (Hooke with MFiX's D_P0 damping, linear history friction) or
//! Hertzian model, restitution per phase pair and per phase–wall pair, friction; and MFiX's
//! DTSOLID for LSD.

use polydem_scene::schema::{
    CohesionKw, Contact, DampingKw, NormalKw, PairOverride, Params, Phase, PhaseWallOverride,
    RollingKw, TangentialKw,
};
use polydem_solver::contact::{damping_ratio_from_restitution, lsd_contact_time};

use super::Noted;
use super::context::Ctx;
use super::phases::Solids;
use crate::DeckError;

/// The contact model of the deck.
pub(super) struct ContactModel {
    pub(super) contact: Contact,
    /// `des_coll_model = 'LSD'` (MFiX's default).
    pub(super) lsd: bool,
    /// The normal restitution of each phase pair, in MFiX's order (1,1), (1,2), …, (2,2), ….
    pub(super) en: Vec<f64>,
}

/// The 1-based index of phase pair (a, b) in MFiX's order (1,1), (1,2), …, (1,N), (2,2), ….
fn pair_index(mmax: u32, a: u32, b: u32) -> u32 {
    let (a, b) = (a.min(b), a.max(b));
    (1..a).map(|i| mmax - i + 1).sum::<u32>() + (b - a) + 1
}

/// The contact section; Hertz sets each phase's Young's modulus and Poisson ratio.
pub(super) fn section(
    cx: &Ctx,
    solids: &Solids,
    phases: &mut [Phase],
) -> Result<Noted<ContactModel>, DeckError> {
    let mmax = solids.mmax;
    let mut notes = Vec::new();
    let model = cx
        .text("des_coll_model", &[])?
        .unwrap_or_else(|| "LSD".into());
    let n_pairs = (mmax * (mmax + 1) / 2) as usize;
    let mut en = Vec::new();
    for k in 1..=n_pairs as u32 {
        let e = cx.need(
            "des_en_input",
            &[k],
            &format!(
                "the normal restitution of each phase pair, {n_pairs} values in MFiX's order (1,1), (1,2), …, (2,2), …"
            ),
        )?;
        if !(0.0..=1.0).contains(&e) {
            return Err(cx.invalid("des_en_input", &[k], format!("must be in [0, 1] (got {e})")));
        }
        en.push(e);
    }
    let mut enw = Vec::new();
    for m in 1..=mmax {
        let e = cx.need(
            "des_en_wall_input",
            &[m],
            "the phase–wall normal restitution",
        )?;
        if !(0.0..=1.0).contains(&e) {
            return Err(cx.invalid(
                "des_en_wall_input",
                &[m],
                format!("must be in [0, 1] (got {e})"),
            ));
        }
        enw.push(e);
    }
    let unit = |key: &str, v: Option<f64>| -> Result<Option<f64>, DeckError> {
        match v {
            Some(x) if !(0.0..=1.0).contains(&x) => {
                Err(cx.invalid(key, &[], format!("must be in [0, 1] (got {x})")))
            }
            _ => Ok(v),
        }
    };
    let mew = cx.need("mew", &[], "the particle–particle friction coefficient")?;
    let mew_w = cx.need("mew_w", &[], "the particle–wall friction coefficient")?;
    for (k, v) in [("mew", mew), ("mew_w", mew_w)] {
        if v < 0.0 {
            return Err(cx.invalid(k, &[], format!("must be ≥ 0 (got {v})")));
        }
    }
    // mew_r / mew_rw ≠ 0 are refused by the verdict's guard (MFiX's rolling torque has no
    // polydem equivalent).
    let etat = unit("des_etat_fac", cx.real("des_etat_fac", &[])?)?;
    let etat_w = unit("des_etat_w_fac", cx.real("des_etat_w_fac", &[])?)?;
    if etat.is_none() || etat_w.is_none() {
        notes.push(
            "des_etat_fac / des_etat_w_fac undefined: 0.5, as MFiX sets them (with its warning)"
                .into(),
        );
    }
    let e_all = en[0];
    let ew_all = enw[0];
    let mut pairs = Vec::new();
    if en.iter().any(|e| *e != e_all) {
        for a in 1..=mmax {
            for b in a..=mmax {
                pairs.push(PairOverride::new(
                    [a, b],
                    Params {
                        restitution: Some(en[pair_index(mmax, a, b) as usize - 1]),
                        ..Params::default()
                    },
                ));
            }
        }
    }
    let mut phase_walls = Vec::new();
    if enw.iter().any(|e| *e != ew_all) {
        for m in 1..=mmax {
            phase_walls.push(PhaseWallOverride::new(
                m,
                Params {
                    restitution: Some(enw[m as usize - 1]),
                    ..Params::default()
                },
            ));
        }
    }
    let mut contact = Contact {
        normal: NormalKw::Hooke,
        damping: DampingKw::Mfix,
        tangential: Some(TangentialKw::LinearHistory),
        rolling: RollingKw::None,
        cohesion: CohesionKw::None,
        wall_young_modulus: None,
        wall_poisson_ratio: None,
        particles: Params {
            restitution: Some(e_all),
            etat_fac: Some(etat.unwrap_or(0.5)),
            friction: Some(mew),
            ..Params::default()
        },
        wall: Some(Params {
            restitution: Some(ew_all),
            etat_fac: Some(etat_w.unwrap_or(0.5)),
            friction: Some(mew_w),
            ..Params::default()
        }),
        pairs,
        phase_walls,
    };
    match model.as_str() {
        "LSD" => {
            let kn = cx.need("kn", &[], "the LSD normal stiffness, N/m")?;
            let kn_w = cx.need("kn_w", &[], "the LSD wall normal stiffness, N/m")?;
            let kt = unit("kt_fac", cx.real("kt_fac", &[])?)?.unwrap_or(2.0 / 7.0);
            let kt_w = unit("kt_w_fac", cx.real("kt_w_fac", &[])?)?.unwrap_or(2.0 / 7.0);
            contact.particles.kn = Some(kn);
            contact.particles.kt_fac = Some(kt);
            if let Some(w) = contact.wall.as_mut() {
                w.kn = Some(kn_w);
                w.kt_fac = Some(kt_w);
            }
            for k in ["des_et_input", "des_et_wall_input"] {
                if cx.deck.keys.contains_key(k) {
                    notes.push(format!("{k}: ignored with LSD, as MFiX ignores it"));
                }
            }
        }
        "HERTZIAN" => {
            contact.normal = NormalKw::Hertz;
            contact.damping = DampingKw::Restitution;
            contact.tangential = Some(TangentialKw::Mindlin);
            for (m, ph) in phases.iter_mut().enumerate() {
                let m = m as u32 + 1;
                ph.young_modulus =
                    Some(cx.need("e_young", &[m], "Young's modulus of the phase, Pa")?);
                let nu = cx.need("v_poisson", &[m], "Poisson's ratio of the phase")?;
                if !(nu > -1.0 && nu <= 0.5) {
                    return Err(cx.invalid(
                        "v_poisson",
                        &[m],
                        format!("must be in (−1, 0.5] (got {nu})"),
                    ));
                }
                ph.poisson_ratio = Some(nu);
            }
            contact.wall_young_modulus =
                Some(cx.need("ew_young", &[], "the wall's Young's modulus, Pa")?);
            contact.wall_poisson_ratio =
                Some(cx.need("vw_poisson", &[], "the wall's Poisson ratio")?);
            notes.push("des_coll_model = 'HERTZIAN': polydem's Hertz–Mindlin with damping from each pair's actual masses (MFiX uses the D_P0 masses and des_et_input; the tangential damping here is etat_fac·η_n)".into());
        }
        other => {
            return Err(cx.invalid(
                "des_coll_model",
                &[],
                format!("unknown model '{other}' (LSD, HERTZIAN)"),
            ));
        }
    }
    notes.extend(cohesion(cx, &mut contact)?);
    Ok((
        ContactModel {
            contact,
            lsd: model == "LSD",
            en,
        },
        notes,
    ))
}

/// MFiX's cohesion (`use_cohesion`, `van_der_waals` and its constants) as the scene's `vdw`
/// cohesion: the particle constants on every phase pair, the `wall_` ones on every
/// phase–wall pair, `asperities` on both (MFiX has one). MFiX's checks
/// (`check_solids_dem.f`) become named errors: a cohesion model must be chosen, every
/// constant it reads must be given (`wall_vdw_outer_cutoff` and `asperities` default to 0, as
/// MFiX's namelist), `asperities` ≥ 0. Its `factor_rlm` check (the neighbour search must
/// reach the outer cutoff) is satisfied automatically: polydem's lists and wall candidates
/// reach the cutoff.
fn cohesion(cx: &Ctx, contact: &mut Contact) -> Result<Vec<String>, DeckError> {
    let use_c = cx.logical("use_cohesion", &[])?.unwrap_or(false);
    let vdw = cx.logical("van_der_waals", &[])?.unwrap_or(false);
    if !use_c {
        return Ok(if vdw {
            vec!["van_der_waals = .True. with use_cohesion = .False.: no cohesion, as MFiX (it turns van_der_waals off)".into()]
        } else {
            Vec::new()
        });
    }
    if !vdw {
        return Err(cx.invalid(
            "use_cohesion",
            &[],
            "use_cohesion = .True. needs a cohesion model: set van_der_waals = .True. (MFiX: \"A cohesion model was not selected\")",
        ));
    }
    let what = |k: &str| {
        format!(
            "required by the van der Waals cohesion (MFiX: input parameter {} is UNDEFINED)",
            k.to_uppercase()
        )
    };
    let a = cx.need("hamaker_constant", &[], &what("hamaker_constant"))?;
    let d0 = cx.need("vdw_inner_cutoff", &[], &what("vdw_inner_cutoff"))?;
    let d1 = cx.need("vdw_outer_cutoff", &[], &what("vdw_outer_cutoff"))?;
    let aw = cx.need("wall_hamaker_constant", &[], &what("wall_hamaker_constant"))?;
    let d0w = cx.need("wall_vdw_inner_cutoff", &[], &what("wall_vdw_inner_cutoff"))?;
    let d1w = cx.real("wall_vdw_outer_cutoff", &[])?.unwrap_or(0.0);
    let asp = cx.real("asperities", &[])?.unwrap_or(0.0);
    for (k, v, positive, unit) in [
        ("hamaker_constant", a, false, "J"),
        ("vdw_inner_cutoff", d0, true, "m"),
        ("vdw_outer_cutoff", d1, false, "m"),
        ("wall_hamaker_constant", aw, false, "J"),
        ("wall_vdw_inner_cutoff", d0w, true, "m"),
        ("wall_vdw_outer_cutoff", d1w, false, "m"),
        ("asperities", asp, false, "m"),
    ] {
        let bad = if positive { !(v > 0.0) } else { !(v >= 0.0) };
        if bad {
            let rule = if positive { "> 0" } else { "≥ 0" };
            return Err(cx.invalid(k, &[], format!("must be {rule} {unit} (got {v})")));
        }
    }
    contact.cohesion = CohesionKw::Vdw;
    contact.particles.hamaker_constant = Some(a);
    contact.particles.vdw_inner_cutoff = Some(d0);
    contact.particles.vdw_outer_cutoff = Some(d1);
    contact.particles.asperities = Some(asp);
    let wall = contact.wall.get_or_insert_with(Params::default);
    wall.hamaker_constant = Some(aw);
    wall.vdw_inner_cutoff = Some(d0w);
    wall.vdw_outer_cutoff = Some(d1w);
    wall.asperities = Some(asp);
    Ok(vec![format!(
        "use_cohesion + van_der_waals: MFiX's van der Waals force (pairs A = {a:e} J, cutoffs {d0:e}–{d1:e} m; walls A = {aw:e} J, {d0w:e}–{d1w:e} m; asperities {asp:e} m); MFiX's factor_rlm check is met by construction: the neighbour lists and wall candidates reach the outer cutoff"
    )])
}

/// MFiX's DTSOLID for LSD: the shortest damped collision time of two D_P0 particles over
/// the phase pairs (mfix-semantics §5.1), / `dt_factor`, through the solver's own LSD
/// closed forms (ζ(e), then t_c). A pair with e = 0 is critically damped: MFiX's
/// √(k/m* − (η/2m*)²) is of zero there, so it bounds nothing. `None` for Hertz (polydem's
/// automatic rule) or when no pair bounds the step.
pub(super) fn dtsolid(model: &ContactModel, solids: &Solids, dt_factor: f64) -> Noted<Option<f64>> {
    if !model.lsd {
        return (None, Vec::new());
    }
    let (mmax, d_p0, rho) = (solids.mmax, &solids.d_p0, &solids.rho);
    let kn = model.contact.particles.kn.unwrap_or(f64::NAN);
    let mass = |m: usize| std::f64::consts::FRAC_PI_6 * d_p0[m].powi(3) * rho[m];
    let mut t_min = f64::INFINITY;
    for a in 1..=mmax {
        for b in a..=mmax {
            let e = model.en[pair_index(mmax, a, b) as usize - 1];
            if e <= 0.0 {
                continue;
            }
            let (ma, mb) = (mass(a as usize - 1), mass(b as usize - 1));
            let m_eff = ma * mb / (ma + mb);
            let eta = 2.0 * damping_ratio_from_restitution(e) * (kn * m_eff).sqrt();
            t_min = t_min.min(lsd_contact_time(kn, m_eff, eta));
        }
    }
    if !t_min.is_finite() {
        return (None, Vec::new());
    }
    let v = t_min / dt_factor;
    let note = format!(
        "dt = MFiX's DTSOLID {v:e} s: the shortest collision time of two D_P0 particles over the phase pairs ({t_min:e} s) / dtsolid_factor {dt_factor}"
    );
    (Some(v), vec![note])
}
