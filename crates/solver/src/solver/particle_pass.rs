//! The per-particle pass: partner shares, gravity and wall contacts summed in a fixed order.

use super::*;

/// A wall contact's springs, matched step to step by wall object and contact point.
#[derive(Debug, Clone, Copy)]
pub(super) struct WallHist {
    pub(super) obj: u32,
    pub(super) point: Vec3,
    pub(super) h: PairHist,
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
    let mut wall_hist = std::mem::take(&mut s.wall_hist);
    let mut vel = std::mem::take(&mut s.vel);
    let mut omega = std::mem::take(&mut s.omega);
    {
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
            .for_each(|(b, ((((fs, ts), whs), vs), ws))| {
                let (i0, m) = (b * GRAIN, fs.len());
                let (ts, whs, vs, ws) = (&mut ts[..m], &mut whs[..m], &mut vs[..m], &mut ws[..m]);
                let mass = &sr.mass[i0..i0 + m];
                let (im, ii) = (&sr.inv_mass[i0..i0 + m], &sr.inv_inertia[i0..i0 + m]);
                let rev = &sr.list.rev_start[i0..=i0 + m];
                let wst = &sr.wall_start[i0..=i0 + m];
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
                        wall_contacts(sr, i, ws_, we, margin, &mut raw, &mut wcs);
                        newh.clear();
                        for wc in wcs.iter() {
                            let mut h = if keep_hist {
                                take_wall_hist(wh, wc, sr.radius[i])
                            } else {
                                PairHist::default()
                            };
                            let (fw, tw) = wall_force(sr, nm, tm, rolling, rot, i, vw, wc, &mut h);
                            fi += fw;
                            ti += tw;
                            if keep_hist {
                                newh.push(WallHist {
                                    obj: wc.obj,
                                    point: wc.point,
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
            });
    }
    s.force = force;
    s.torque = torque;
    s.wall_hist = wall_hist;
    s.vel = vel;
    s.omega = omega;
}

/// Take the spring of the previous contact with the same wall nearest to this one (within the
/// radius), so a sphere rolling across triangles keeps its spring as on one plane.
pub(super) fn take_wall_hist(old: &mut [WallHist], wc: &WallContact, r: f64) -> PairHist {
    let mut best: Option<(usize, f64)> = None;
    for (k, o) in old.iter().enumerate() {
        if o.obj != wc.obj {
            continue;
        }
        let d2 = (o.point - wc.point).norm_squared();
        if d2 < r * r && best.is_none_or(|(_, b)| d2 < b) {
            best = Some((k, d2));
        }
    }
    match best {
        Some((k, _)) => {
            let h = old[k].h;
            old[k].obj = u32::MAX; // used
            h
        }
        None => PairHist::default(),
    }
}

pub(super) fn wall_contacts(
    s: &Solver,
    i: usize,
    ws: usize,
    we: usize,
    margin: f64,
    raw: &mut Vec<RawBuf>,
    out: &mut Vec<WallContact>,
) {
    out.clear();
    let p = s.pos[i];
    let r = s.radius[i];
    let np = s.planes.len() as u32;
    let mut k = ws;
    while k < we {
        let obj = s.wall_obj[k];
        if obj < np {
            let pl = &s.planes[obj as usize];
            let sd = pl.signed_distance(&p);
            if sd < r + margin {
                out.push(WallContact {
                    obj,
                    normal: -pl.normal,
                    overlap: r - sd,
                    point: p - pl.normal * sd,
                });
            }
            k += 1;
        } else {
            let mut e = k;
            while e < we && s.wall_obj[e] == obj {
                e += 1;
            }
            mesh_contacts(
                &s.meshes[(obj - np) as usize],
                obj,
                &p,
                r,
                margin,
                &s.wall_tri[k..e],
                raw,
                out,
            );
            k = e;
        }
    }
}

#[inline]
#[allow(clippy::too_many_arguments)]
pub(super) fn wall_force<N: NormalModel, T: TangentialModel>(
    s: &Solver,
    nm: &N,
    tm: &T,
    rolling: RollingModel,
    rot: bool,
    i: usize,
    (vi, wi): (Vec3, Vec3),
    wc: &WallContact,
    h: &mut PairHist,
) -> (Vec3, Vec3) {
    let pw = &s.table.pw[s.phase1[i] as usize - 1];
    let n = wc.normal;
    let arm = s.radius[i] - wc.overlap;
    let mut v = vi;
    if rot {
        v += (wi * arm).cross(&n);
    }
    let v_n = v.dot(&n);
    let g = ContactGeometry {
        normal: n,
        overlap: wc.overlap,
        r_eff: s.radius[i],
        m_eff: s.mass[i],
        v_n,
        v_t: v - n * v_n,
        dt: s.dt,
    };
    let nf = nm.force(pw, &g);
    let mut f = n * (-nf.total);
    let mut t = Vec3::zeros();
    if wc.overlap <= 0.0 {
        return (f, t);
    }
    if T::ACTIVE {
        let ft = tm.force(pw, &g, &nf, &mut h.xi);
        f += ft;
        if rot {
            t += n.cross(&ft) * arm;
        }
    }
    if rolling != RollingModel::None && rot {
        t += rolling.torque(
            pw.mu_roll,
            g.r_eff,
            nf.total.abs(),
            nf.stiffness,
            &n,
            &wi,
            g.dt,
            &mut h.roll,
        );
    }
    (f, t)
}
