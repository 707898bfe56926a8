//! Resolving per-phase materials and per-pair parameters into the table the hot loop reads.

use crate::config::{Interaction, SolverConfig};
use crate::contact::registry::{ContactSpec, NormalKind};
use crate::contact::{
    CohesionModel, CohesionParams, PairParams, damping_ratio_from_restitution, hertz,
};
use crate::error::{SolverError, config_err};

/// Resolved parameters: `pp[a * n + b]` for phases a, b (0-based), `pw[a]` for phase–wall;
/// the cohesion's in `cp` and `cw` alike (a table of their own, so a run without cohesion
/// gathers nothing more per contact).
#[derive(Debug, Clone)]
pub(crate) struct ParamTable {
    pub n: usize,
    pub pp: Vec<PairParams>,
    pub pw: Vec<PairParams>,
    pub cp: Vec<CohesionParams>,
    pub cw: Vec<CohesionParams>,
}

impl ParamTable {
    /// Whether any pair or wall attracts under `law` (all its parameters 0: no cohesion).
    pub(crate) fn any_cohesion(&self, law: CohesionModel) -> bool {
        self.cp.iter().chain(&self.cw).any(|c| match law {
            CohesionModel::None => false,
            CohesionModel::Vdw => c.hamaker > 0.0,
            CohesionModel::Sjkr | CohesionModel::Sjkr2 => c.energy_density > 0.0,
            CohesionModel::Dmt | CohesionModel::Jkr => c.work > 0.0,
        })
    }

    /// The largest outer cutoff of the `vdw` pairs and walls that attract, m.
    pub(crate) fn max_vdw_outer(&self) -> f64 {
        self.cp
            .iter()
            .chain(&self.cw)
            .filter(|c| c.hamaker > 0.0)
            .map(|c| c.outer)
            .fold(0.0, f64::max)
    }
}

/// The cohesion parameters of one interaction, checked for its law: with `vdw` and A > 0,
/// D₀ > 0 (MFiX's check that it is given). An outer cutoff at or below D₀ is MFiX's too
/// (its `wall_vdw_outer_cutoff` defaults to 0): the plateau then acts only up to it.
fn cohesion(key: &str, i: &Interaction, law: CohesionModel) -> Result<CohesionParams, SolverError> {
    let c = CohesionParams {
        hamaker: i.hamaker_constant,
        inner: i.vdw_inner_cutoff,
        outer: i.vdw_outer_cutoff,
        asperities: i.asperities,
        energy_density: i.cohesion_energy_density,
        work: i.work_of_adhesion,
    };
    if law == CohesionModel::Vdw && c.hamaker > 0.0 && !(c.inner > 0.0) {
        return Err(config_err(
            format!("{key}.vdw_inner_cutoff"),
            format!(
                "the `vdw` cohesion needs an inner cutoff > 0 m with hamaker_constant > 0 (got {})",
                c.inner
            ),
        ));
    }
    Ok(c)
}

/// Every parameter finite, `kn` > 0 for the `hooke` law, then each parameter the law uses
/// within its rule ([`crate::config::ParamRule`], the rule the scene checks too).
fn check_interaction(key: &str, i: &Interaction, spec: &ContactSpec) -> Result<(), SolverError> {
    let fields = i.fields();
    for (name, v, _) in fields {
        if !v.is_finite() {
            return Err(config_err(
                format!("{key}.{name}"),
                "must be a finite number",
            ));
        }
    }
    if matches!(spec.normal, NormalKind::Hooke | NormalKind::HookeMfix) && i.kn <= 0.0 {
        return Err(config_err(
            format!("{key}.kn"),
            format!("the `hooke` model needs kn > 0 N/m (got {})", i.kn),
        ));
    }
    for (name, v, rule) in fields {
        if rule.unused_by(spec).is_none()
            && let Some(problem) = rule.problem(v)
        {
            return Err(config_err(format!("{key}.{name}"), problem));
        }
    }
    Ok(())
}

fn elastic(cfg: &SolverConfig, a: usize) -> Result<(f64, f64), SolverError> {
    let ph = &cfg.phases[a];
    let e = ph.young_modulus.ok_or_else(|| {
        config_err(
            format!("phases[{}].young_modulus", a + 1),
            "required by the `hertz` model",
        )
    })?;
    let nu = ph.poisson_ratio.ok_or_else(|| {
        config_err(
            format!("phases[{}].poisson_ratio", a + 1),
            "required by the `hertz` model",
        )
    })?;
    if !(e.is_finite() && e > 0.0) {
        return Err(config_err(
            format!("phases[{}].young_modulus", a + 1),
            format!("must be > 0 Pa (got {e})"),
        ));
    }
    if !(nu > -1.0 && nu <= 0.5) {
        return Err(config_err(
            format!("phases[{}].poisson_ratio", a + 1),
            format!("must be in (−1, 0.5] (got {nu})"),
        ));
    }
    Ok((e, nu))
}

fn nominal_mass(cfg: &SolverConfig, a: usize) -> Result<f64, SolverError> {
    let ph = &cfg.phases[a];
    let d = ph.reference_diameter.ok_or_else(|| {
        config_err(
            format!("phases[{}].reference_diameter", a + 1),
            "required by `mfix` damping (MFiX's D_P0)",
        )
    })?;
    if !(d.is_finite() && d > 0.0) {
        return Err(config_err(
            format!("phases[{}].reference_diameter", a + 1),
            format!("must be > 0 m (got {d})"),
        ));
    }
    Ok(ph.density * std::f64::consts::PI / 6.0 * d * d * d)
}

/// Build the table.
pub(crate) fn resolve(cfg: &SolverConfig, spec: &ContactSpec) -> Result<ParamTable, SolverError> {
    let n = cfg.phases.len();
    if n == 0 {
        return Err(config_err("phases", "at least one phase is needed"));
    }
    for (k, ph) in cfg.phases.iter().enumerate() {
        if !(ph.density.is_finite() && ph.density > 0.0) {
            return Err(config_err(
                format!("phases[{}].density", k + 1),
                format!("must be > 0 kg/m³ (got {})", ph.density),
            ));
        }
        if let Some(d) = ph.min_diameter
            && !(d.is_finite() && d > 0.0)
        {
            return Err(config_err(
                format!("phases[{}].min_diameter", k + 1),
                format!("must be > 0 m (got {d})"),
            ));
        }
    }
    let c = &cfg.contact;
    let pair_of = |a: u32, b: u32| -> Interaction {
        c.pairs
            .iter()
            .find(|(x, y, _)| (*x == a && *y == b) || (*x == b && *y == a))
            .map_or(c.pair_default, |t| t.2)
    };
    let wall_of = |a: u32| -> Interaction {
        c.walls
            .iter()
            .find(|(x, _)| *x == a)
            .map_or(c.wall_default, |t| t.1)
    };
    for (a, b, _) in &c.pairs {
        for p in [a, b] {
            if *p == 0 || *p as usize > n {
                return Err(config_err(
                    format!("contact.pair[{a},{b}]"),
                    format!("phase {p} does not exist (1..={n})"),
                ));
            }
        }
    }
    for (a, _) in &c.walls {
        if *a == 0 || *a as usize > n {
            return Err(config_err(
                format!("contact.wall[{a}]"),
                format!("phase {a} does not exist (1..={n})"),
            ));
        }
    }
    let hertz = spec.normal == NormalKind::Hertz;
    let mut alpha_cache: Vec<(f64, f64)> = Vec::new();
    let mut alpha_of = |e: f64| -> f64 {
        if let Some((_, a)) = alpha_cache.iter().find(|(x, _)| x.to_bits() == e.to_bits()) {
            return *a;
        }
        let a = hertz::alpha_from_restitution(e);
        alpha_cache.push((e, a));
        a
    };
    let base = |i: &Interaction| PairParams {
        kn: i.kn,
        kt: i.kt_fac * i.kn,
        damping_ratio: damping_ratio_from_restitution(i.restitution),
        eta_n_nominal: 0.0,
        etat_fac: i.etat_fac,
        mu: i.friction,
        mu_roll: i.rolling_friction,
        e_star: 0.0,
        g_star: 0.0,
        alpha: 0.0,
        restitution: i.restitution,
    };
    let mut pp = vec![PairParams::default(); n * n];
    let mut cp = vec![CohesionParams::default(); n * n];
    let mut cw = vec![CohesionParams::default(); n];
    for a in 0..n {
        for b in 0..n {
            let i = pair_of(a as u32 + 1, b as u32 + 1);
            let key = format!("contact.pair[{},{}]", a + 1, b + 1);
            check_interaction(&key, &i, spec)?;
            cp[a * n + b] = cohesion(&key, &i, spec.cohesion)?;
            let mut p = base(&i);
            if spec.normal == NormalKind::HookeMfix {
                let (ma, mb) = (nominal_mass(cfg, a)?, nominal_mass(cfg, b)?);
                let m = ma * mb / (ma + mb);
                p.eta_n_nominal = 2.0 * p.damping_ratio * (i.kn * m).sqrt();
            }
            if hertz {
                let (ea, na) = elastic(cfg, a)?;
                let (eb, nb) = elastic(cfg, b)?;
                p.e_star = 1.0 / ((1.0 - na * na) / ea + (1.0 - nb * nb) / eb);
                let (ga, gb) = (ea / (2.0 * (1.0 + na)), eb / (2.0 * (1.0 + nb)));
                p.g_star = 1.0 / ((2.0 - na) / ga + (2.0 - nb) / gb);
                p.alpha = alpha_of(i.restitution);
            }
            pp[a * n + b] = p;
        }
    }
    let mut pw = vec![PairParams::default(); n];
    for (a, slot) in pw.iter_mut().enumerate() {
        let i = wall_of(a as u32 + 1);
        let key = format!("contact.wall[{}]", a + 1);
        check_interaction(&key, &i, spec)?;
        cw[a] = cohesion(&key, &i, spec.cohesion)?;
        let mut p = base(&i);
        if spec.normal == NormalKind::HookeMfix {
            let m = nominal_mass(cfg, a)?;
            p.eta_n_nominal = 2.0 * p.damping_ratio * (i.kn * m).sqrt();
        }
        if hertz {
            let (ea, na) = elastic(cfg, a)?;
            let ga = ea / (2.0 * (1.0 + na));
            let (inv_e, inv_g) = match cfg.contact.wall_young_modulus {
                None => (0.0, 0.0),
                Some(ew) => {
                    let nw = cfg.contact.wall_poisson_ratio.unwrap_or(0.25);
                    if !(ew.is_finite() && ew > 0.0) {
                        return Err(config_err(
                            "contact.wall_young_modulus",
                            format!("must be > 0 Pa (got {ew})"),
                        ));
                    }
                    if !(nw > -1.0 && nw <= 0.5) {
                        return Err(config_err(
                            "contact.wall_poisson_ratio",
                            format!("must be in (−1, 0.5] (got {nw})"),
                        ));
                    }
                    ((1.0 - nw * nw) / ew, (2.0 - nw) / (ew / (2.0 * (1.0 + nw))))
                }
            };
            p.e_star = 1.0 / ((1.0 - na * na) / ea + inv_e);
            p.g_star = 1.0 / ((2.0 - na) / ga + inv_g);
            p.alpha = alpha_of(i.restitution);
        }
        *slot = p;
    }
    Ok(ParamTable { n, pp, pw, cp, cw })
}
