//! Soft contacts: the overlaps a deck's stiffness lets its particles reach, estimated before
//! the run, so a deck MFiX runs with soft springs is run knowingly (the stability guard stops
//! a run when an overlap exceeds its limit, 0.2 of the smaller diameter by default).
//!
//! Two estimates, each an upper bound of its case:
//! - **Impact** (LSD walls): a D_P0 particle falling the domain's height h onto a wall at
//!   v = √(2 g h) overlaps it by v·√(m/kn_w)·f(ζ): the damped linear spring's deepest point,
//!   f = exp(−ζ/√(1−ζ²) · atan(√(1−ζ²)/ζ)) for the damping ratio ζ = −ln e/√(π² + ln² e) of
//!   the phase's wall restitution e (`des_en_wall_input`; MFiX's D_P0 damping gives a D_P0
//!   particle exactly that ζ; f = 1 at e = 1, e⁻¹ at e = 0). Above 0.2 of its diameter the
//!   guard's limit is raised to 1.25 × that overlap (at most 0.9). MFiX 25's conveyor
//!   (10 cm, kn_w = 10⁴ N/m, e = 0.1: f = 0.50) estimates 0.30 of a diameter; its run to
//!   60 s reaches 0.26 at the guard's checks.
//! - **Bed weight**: a packed bed as tall as the domain along gravity (H) at the random close
//!   packing fraction φ = 0.64 presses with p = φ ρ g H (hydrostatic: no wall friction
//!   carries any of it, Janssen's relief left out). The worst-placed smallest particle
//!   carries the column standing on the largest one, F = p·d_max², against a wall or
//!   against that large particle: LSD overlaps by δ = F / kn (kn_w for a wall); Hertz by
//!   δ = (3F / (4 E* √R*))^(2/3) with R* = r_min for a wall and r_min r_max / (r_min + r_max)
//!   for the pair, E* from `e_young`/`v_poisson` (and `ew_young`/`vw_poisson` for a wall).
//!   A warning when δ / d_min exceeds the guard's overlap limit in effect (the deck's, after
//!   the impact estimate, else 0.2): the run is then likely to stop on it. The estimate bounds
//!   a bed at rest from above (the tallest bed, the densest packing, the worst placement);
//!   impacts add to it. hopper_mass_inflow (1–8 mm at kn = 1000 N/m) estimates 0.174 and runs
//!   under the default 0.2; hopper_custom_psd (0.29–3.3 mm at 100 N/m) estimates 0.83.

use polydem_scene::schema::{Contact, Phase};

use super::context::Ctx;
use super::domain::DomainBox;
use super::phases::Solids;
use crate::DeckError;

/// The random close packing fraction of spheres, the densest a poured bed gets.
const PACKING: f64 = 0.64;

/// The domain's height along gravity and the speed of a fall through it.
fn fall_height(gravity: [f64; 3], domain: &DomainBox) -> (f64, f64) {
    let gn = gravity.iter().map(|g| g * g).sum::<f64>().sqrt();
    if gn > 0.0 {
        let h: f64 = (0..3)
            .map(|a| gravity[a].abs() / gn * (domain.hi[a] - domain.lo[a]))
            .sum();
        (h, gn)
    } else {
        (0.0, 0.0)
    }
}

/// The impact estimate (LSD walls, module doc): the guard's limit raised to 1.25 × the
/// overlap of a D_P0 particle falling the domain's height onto a wall when that exceeds 0.2
/// (at most 0.9), combined with a limit already `given` (the larger), and its note.
pub(super) fn impact_limit(
    cx: &Ctx,
    gravity: [f64; 3],
    domain: &DomainBox,
    solids: &Solids,
    given: Option<f64>,
    notes: &mut Vec<String>,
) -> Result<Option<f64>, DeckError> {
    let kn_w = match cx.real("kn_w", &[])? {
        Some(k) if k > 0.0 && cx.text("des_coll_model", &[])?.as_deref() != Some("HERTZIAN") => k,
        _ => return Ok(given),
    };
    let (h, gn) = fall_height(gravity, domain);
    let v = (2.0 * gn * h).sqrt();
    let mut worst = 0.0_f64;
    for k in 0..solids.mmax as usize {
        let d = solids.d_p0[k];
        let m = solids.rho[k] * std::f64::consts::PI / 6.0 * d.powi(3);
        let e = cx
            .real("des_en_wall_input", &[k as u32 + 1])?
            .unwrap_or(1.0);
        worst = worst.max(v * (m / kn_w).sqrt() * damped_peak(e) / d);
    }
    let soft = (worst > 0.2).then(|| ((1.25 * worst * 100.0).ceil() / 100.0).min(0.9));
    if let Some(l) = soft {
        notes.push(format!(
            "warning: the contacts are soft for the deck's sizes: a D_P0 particle falling the domain's height ({h:.3} m, {v:.2} m/s) onto a wall overlaps it by {worst:.2} of its diameter at the deepest (kn_w = {kn_w} N/m, damped by des_en_wall_input), which MFiX runs; the stability guard's overlap limit is raised to {l} ([run] max_overlap, 1.25 × that overlap)"
        ));
    }
    Ok(match (given, soft) {
        (Some(a), Some(b)) => Some(a.max(b)),
        (a, b) => a.or(b),
    })
}

/// The deepest overlap of a linear spring–dashpot hit at speed v, as a fraction of the
/// undamped v/ω, for restitution `e` (module doc).
fn damped_peak(e: f64) -> f64 {
    if !(e > 0.0) {
        return (-1.0_f64).exp();
    }
    if e >= 1.0 {
        return 1.0;
    }
    let l = e.ln();
    let zeta = -l / (std::f64::consts::PI.powi(2) + l * l).sqrt();
    let w = (1.0 - zeta * zeta).sqrt();
    (-zeta / w * (w / zeta).atan()).exp()
}

/// The bed-weight estimate (module doc) for every contact kind the deck has.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct BedWeight {
    /// The bed's height (the domain's extent along gravity), m.
    pub(crate) height: f64,
    /// p = φ ρ g H, Pa.
    pub(crate) pressure: f64,
    /// The smallest and largest diameters over the phases' PSDs, m.
    pub(crate) d_min: f64,
    /// See `d_min`.
    pub(crate) d_max: f64,
    /// F = p·d_max², N.
    pub(crate) force: f64,
    /// The pair overlap (small particle under a large one) / d_min.
    pub(crate) pair: f64,
    /// The wall overlap (small particle against a wall) / d_min.
    pub(crate) wall: f64,
}

/// Hertz's overlap under force `f` for effective modulus `e_star` and radius `r_star`.
fn hertz_overlap(f: f64, e_star: f64, r_star: f64) -> f64 {
    (3.0 * f / (4.0 * e_star * r_star.sqrt())).powf(2.0 / 3.0)
}

/// The bed-weight estimate (module doc) for `phases` with their diameter ranges `d_range`
/// (m) under `contact`, in a domain of height `height` along gravity of magnitude `g`.
/// None when the deck gives no stiffness to estimate with.
pub(crate) fn bed_weight(
    contact: &Contact,
    phases: &[Phase],
    d_range: &[(f64, f64)],
    height: f64,
    g: f64,
) -> Option<BedWeight> {
    let d_min = d_range.iter().map(|r| r.0).fold(f64::INFINITY, f64::min);
    let d_max = d_range.iter().map(|r| r.1).fold(0.0, f64::max);
    let rho = phases.iter().map(|p| p.density).fold(0.0, f64::max);
    if !(d_min > 0.0 && d_max >= d_min && height > 0.0 && g > 0.0) {
        return None;
    }
    let pressure = PACKING * rho * g * height;
    let force = pressure * d_max * d_max;
    let (r_min, r_max) = (0.5 * d_min, 0.5 * d_max);
    let (pair, wall) = match contact.normal {
        polydem_scene::schema::NormalKw::Hooke => {
            let kn = contact.particles.kn?;
            let kn_w = contact.wall.as_ref().and_then(|w| w.kn).unwrap_or(kn);
            (force / kn, force / kn_w)
        }
        polydem_scene::schema::NormalKw::Hertz => {
            // The softest combination of the phases' materials.
            let red = |p: &Phase| Some((1.0 - p.poisson_ratio?.powi(2)) / p.young_modulus?);
            let soft = phases.iter().map(red).collect::<Option<Vec<f64>>>()?;
            let s_max = soft.iter().copied().fold(0.0, f64::max);
            let e_pair = 1.0 / (2.0 * s_max);
            let s_wall = (1.0 - contact.wall_poisson_ratio?.powi(2)) / contact.wall_young_modulus?;
            let e_wall = 1.0 / (s_max + s_wall);
            (
                hertz_overlap(force, e_pair, r_min * r_max / (r_min + r_max)),
                hertz_overlap(force, e_wall, r_min),
            )
        }
    };
    Some(BedWeight {
        height,
        pressure,
        d_min,
        d_max,
        force,
        pair: pair / d_min,
        wall: wall / d_min,
    })
}

/// The bed-weight warning of a deck, when its overlap exceeds the guard's limit in effect
/// (`limit`, else the default 0.2) of d_min.
pub(super) fn bed_weight_note(
    contact: &Contact,
    phases: &[Phase],
    d_range: &[(f64, f64)],
    gravity: [f64; 3],
    domain: &DomainBox,
    limit: Option<f64>,
) -> Option<String> {
    let (height, g) = fall_height(gravity, domain);
    let b = bed_weight(contact, phases, d_range, height, g)?;
    let worst = b.pair.max(b.wall);
    let limit = limit.unwrap_or(0.2);
    if !(worst > limit) {
        return None;
    }
    let keys = match contact.normal {
        polydem_scene::schema::NormalKw::Hooke => "kn, kn_w",
        polydem_scene::schema::NormalKw::Hertz => "e_young, v_poisson, ew_young, vw_poisson",
    };
    let how = match contact.normal {
        polydem_scene::schema::NormalKw::Hooke => "F/kn",
        polydem_scene::schema::NormalKw::Hertz => "(3F/(4E*√R*))^(2/3)",
    };
    Some(format!(
        "warning: the contacts ({keys}) are soft for the deck's size range ({:.4}–{:.4} mm over d_p0 and the PSDs, densest ro_s0): under a bed as tall as the domain ({:.3} m at solids fraction {PACKING}, p = {:.4e} Pa) a {:.4} mm particle carrying the column on a {:.4} mm one (F = p·d_max² = {:.4e} N) overlaps it by {how} = {:.3} of its diameter and a wall by {:.3}, above the stability guard's overlap limit {limit} (the run is likely to stop on it; MFiX runs it): raise [run] max_overlap (dem-run --max-overlap) knowingly, or stiffen the contacts",
        b.d_min * 1e3,
        b.d_max * 1e3,
        b.height,
        b.pressure,
        b.d_min * 1e3,
        b.d_max * 1e3,
        b.force,
        b.pair,
        b.wall,
    ))
}

#[cfg(test)]
mod tests {
    use super::{damped_peak, hertz_overlap};

    #[test]
    fn the_damped_peak_is_the_deepest_point_of_the_damped_oscillator() {
        // x(t) = (v/ω_d) e^(−ζωt) sin(ω_d t) sampled finely (ω = v = 1): its maximum is
        // damped_peak(e) to the sampling's 1e-9; the restitution x′ at the release (x = 0
        // again) recovers e, which checks ζ(e).
        for e in [0.1, 0.5, 0.9] {
            let l: f64 = f64::ln(e);
            let z = -l / (std::f64::consts::PI.powi(2) + l * l).sqrt();
            let wd = (1.0 - z * z).sqrt();
            let x = |t: f64| (-z * t).exp() * (wd * t).sin() / wd;
            let n = 200_000;
            let top = (0..=n)
                .map(|k| x(k as f64 * std::f64::consts::PI / wd / n as f64))
                .fold(0.0, f64::max);
            assert!((top - damped_peak(e)).abs() < 1e-9, "{e}: {top}");
            let release = (-z * std::f64::consts::PI / wd).exp();
            assert!((release - e).abs() < 1e-12, "{e}: {release}");
        }
        assert_eq!(damped_peak(1.0), 1.0);
    }

    #[test]
    fn hertz_overlap_inverts_the_hertz_force() {
        // F = (4/3) E* √R* δ^(3/2) (Hertz 1882) at the overlap returned, to rounding.
        for (f, e, r) in [
            (3.0e-3, 5.5e4, 4.5e-4),
            (195.0, 1.0e7, 0.05),
            (1e-6, 1e9, 1e-4),
        ] {
            let d = hertz_overlap(f, e, r);
            let back = 4.0 / 3.0 * e * r.sqrt() * d.powf(1.5);
            assert!((back / f - 1.0).abs() < 1e-12, "{back} vs {f}");
        }
    }
}
