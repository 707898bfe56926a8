//! The per-particle pass: partner shares, gravity and wall contacts summed in a fixed order.

use rayon::prelude::*;

use crate::contact::{NormalModel, TangentialModel};
use crate::walls::{RawBuf, WallContact};

use super::wall_contacts::{PairHist, WallHist, take_wall_hist, wall_force};
use super::{GRAIN, Solver};

/// The terms of one contact's load on its wall: the force on the wall, its torque about the
/// wall's torque centre, and the power the wall gives the particle (F·v_wall).
fn load_terms(s: &Solver, wc: &WallContact, f_particle: &polydem_core::Vec3) -> [f64; 7] {
    let c0 = s.walls.torque_center(wc.obj);
    let fw = -f_particle;
    let t = (wc.point - c0).cross(&fw);
    [fw.x, fw.y, fw.z, t.x, t.y, t.z, f_particle.dot(&wc.vel)]
}

/// Sum per particle, in a fixed order, with gravity and walls; with `kick > 0`, also advance
/// v += kick·F/m (and ω) with the new forces (the second half-kick of velocity Verlet, fused
/// into this last pass).
pub(super) fn particle_pass<N: NormalModel, T: TangentialModel>(
    s: &mut Solver,
    nm: &N,
    tm: &T,
    kick: f64,
) {
    let rot = s.rotation;
    let rolling = s.spec.rolling;
    let mut force = std::mem::take(&mut s.force);
    let mut torque = std::mem::take(&mut s.torque);
    let mut wall_hist = std::mem::take(&mut s.walls.hist);
    let mut vel = std::mem::take(&mut s.vel);
    let mut omega = std::mem::take(&mut s.omega);
    let loads = s.walls.any_kinematics();
    let parts: Vec<Vec<(u32, [f64; 7])>> = {
        let sr: &Solver = s;
        let keep_hist = sr.history;
        // Runs of GRAIN particles, each a plain loop over slices of one length.
        force
            .par_chunks_mut(GRAIN)
            .zip(torque.par_chunks_mut(GRAIN))
            .zip(wall_hist.par_chunks_mut(GRAIN))
            .zip(vel.par_chunks_mut(GRAIN))
            .zip(omega.par_chunks_mut(GRAIN))
            .enumerate()
            .with_max_len(1)
            .map(|(b, ((((fs, ts), whs), vs), ws))| {
                let mut part = Vec::new();
                let (i0, m) = (b * GRAIN, fs.len());
                let (ts, whs, vs, ws) = (&mut ts[..m], &mut whs[..m], &mut vs[..m], &mut ws[..m]);
                let mass = &sr.mass[i0..i0 + m];
                let (im, ii) = (&sr.inv_mass[i0..i0 + m], &sr.inv_inertia[i0..i0 + m]);
                let rev = &sr.lists.pairs.rev_start[i0..=i0 + m];
                let wst = &sr.walls.start[i0..=i0 + m];
                let (mut raw, mut wcs, mut newh) = (
                    Vec::<RawBuf>::new(),
                    Vec::<WallContact>::new(),
                    Vec::<WallHist>::new(),
                );
                for l in 0..m {
                    let i = i0 + l;
                    let (f, t, wh) = (&mut fs[l], &mut ts[l], &mut whs[l]);
                    let mut fi = *f + sr.gravity * mass[l];
                    let mut ti = *t;
                    for o in &sr.partner_out[rev[l] as usize..rev[l + 1] as usize] {
                        let (f, tj) = o.get();
                        fi -= f;
                        ti += tj;
                    }
                    let (ws_, we) = (wst[l] as usize, wst[l + 1] as usize);
                    if ws_ < we {
                        let vw = (sr.kin[i].v, sr.kin[i].w);
                        let margin = if N::DASHPOT_JUMPS {
                            0.5 * sr.dt * vw.0.norm()
                        } else {
                            0.0
                        };
                        // Walls within the cohesion's reach too.
                        let margin = if sr.coh_reach > 0.0 {
                            margin.max(sr.coh_reach)
                        } else {
                            margin
                        };
                        sr.walls.contacts(
                            sr.pos[i],
                            sr.radius[i],
                            ws_,
                            we,
                            margin,
                            &mut raw,
                            &mut wcs,
                        );
                        newh.clear();
                        for wc in wcs.iter() {
                            let mut h = if keep_hist {
                                take_wall_hist(wh, wc, sr.radius[i])
                            } else {
                                PairHist::default()
                            };
                            // A moving wall's springs are kept in its own frame (they turn
                            // with it): into the world for the law, back after.
                            let pose = sr.walls.rotation_of(wc.obj);
                            if let Some(ps) = pose {
                                h.xi = ps.rotate(&h.xi);
                                h.roll = ps.rotate(&h.roll);
                            }
                            let (fw, tw) = wall_force(sr, nm, tm, rolling, rot, i, vw, wc, &mut h);
                            fi += fw;
                            ti += tw;
                            if loads && sr.walls.kin[wc.obj as usize].is_some() {
                                part.push((wc.obj, load_terms(sr, wc, &fw)));
                            }
                            if keep_hist {
                                if let Some(ps) = pose {
                                    h.xi = ps.inverse_rotate(&h.xi);
                                    h.roll = ps.inverse_rotate(&h.roll);
                                }
                                newh.push(WallHist {
                                    obj: wc.obj,
                                    point: wc.key,
                                    h,
                                });
                            }
                        }
                        if keep_hist {
                            std::mem::swap(wh, &mut newh);
                        }
                    } else if !wh.is_empty() {
                        wh.clear();
                    }
                    *f = fi;
                    *t = ti;
                    if kick > 0.0 {
                        vs[l] += fi * (kick * im[l]);
                        if rot {
                            ws[l] += ti * (kick * ii[l]);
                        }
                    }
                }
                part
            })
            .collect()
    };
    if loads {
        s.walls.sum_loads(&parts, s.domain.as_deref());
    }
    s.force = force;
    s.torque = torque;
    s.walls.hist = wall_hist;
    s.vel = vel;
    s.omega = omega;
}
