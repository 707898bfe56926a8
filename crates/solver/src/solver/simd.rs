//! The vectorised contact kernel: lanes = contacts of the compacted list, 4 (AVX2) or 8
//! (AVX-512) at a time, chosen at run time (`pulp`'s tokens; no `-C target-cpu`).
//!
//! Each batch gathers its contacts' particle records (`kp`: x, y, z, r; `kin`: v, ω, m) and
//! pair parameters into lanes, runs [`super::kernel::pair_kernel`]'s operations in its order on
//! every lane — the laws' `force_lanes`, branches as selects — and stores the force and both
//! torques per contact (structure of arrays) and the springs back per pair. The compaction
//! pads the list with copies of its last contact to whole batches, so a tail batch computes
//! them in its unused lanes and drops their results. On AVX2 the records are transposed in
//! registers (4×4 unpack/permute). The test
//! `simd_kernel_matches_the_scalar_oracle_bit_for_bit` holds it to the scalar kernel's bits.

use polydem_core::Vec3;
use pulp::{Simd, WithSimd};

use crate::config::KernelChoice;
use crate::contact::{
    CohesionModel, LaneCohesion, LaneGeometry, LaneNormal, LaneParams, NormalModel, RollingModel,
    TangentialModel,
};
use crate::error::{SolverError, config_err};
use crate::lanes::{F, M, V};

use super::Solver;
use super::pairs::{BlockSprings, Contacts, scalar_contacts};

/// Which lanes the solver runs its contacts on (resolved from [`crate::KernelChoice`]).
#[derive(Debug, Clone, Copy)]
pub(super) enum Lanes {
    /// The scalar kernel.
    Scalar,
    /// AVX2, 4 lanes.
    #[cfg(target_arch = "x86_64")]
    V3(pulp::x86::V3),
    /// AVX-512, 8 lanes.
    #[cfg(target_arch = "x86_64")]
    V4(pulp::x86::V4),
}

impl Lanes {
    /// Resolve a choice on this CPU; `Auto` reads `POLYDEM_KERNEL` first.
    pub(super) fn resolve(choice: KernelChoice) -> Result<Lanes, SolverError> {
        let choice = match choice {
            KernelChoice::Auto => match std::env::var("POLYDEM_KERNEL") {
                Ok(v) => KernelChoice::from_name(v.trim()).ok_or_else(|| {
                    config_err(
                        "POLYDEM_KERNEL",
                        format!("`{v}` is not a kernel (auto, scalar, avx2, avx512)"),
                    )
                })?,
                Err(_) => KernelChoice::Auto,
            },
            c => c,
        };
        let unavailable = |c: KernelChoice| {
            config_err(
                "kernel",
                format!(
                    "`{}` is not supported by this CPU (available: {})",
                    c.name(),
                    KernelChoice::available()
                        .iter()
                        .map(|k| k.name())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )
        };
        match choice {
            KernelChoice::Scalar => Ok(Lanes::Scalar),
            #[cfg(target_arch = "x86_64")]
            KernelChoice::Avx2 => pulp::x86::V3::try_new()
                .map(Lanes::V3)
                .ok_or_else(|| unavailable(choice)),
            #[cfg(target_arch = "x86_64")]
            KernelChoice::Avx512 => pulp::x86::V4::try_new()
                .map(Lanes::V4)
                .ok_or_else(|| unavailable(choice)),
            #[cfg(target_arch = "x86_64")]
            KernelChoice::Auto => Ok(pulp::x86::V4::try_new()
                .map(Lanes::V4)
                .or_else(|| pulp::x86::V3::try_new().map(Lanes::V3))
                .unwrap_or(Lanes::Scalar)),
            #[cfg(not(target_arch = "x86_64"))]
            KernelChoice::Auto => Ok(Lanes::Scalar),
            #[cfg(not(target_arch = "x86_64"))]
            c => Err(unavailable(c)),
        }
    }

    /// The kernel's name for logs (`scalar`, `avx2 (4 lanes)`, `avx512 (8 lanes)`).
    pub(super) fn name(self) -> &'static str {
        match self {
            Lanes::Scalar => "scalar",
            #[cfg(target_arch = "x86_64")]
            Lanes::V3(_) => "avx2 (4 lanes)",
            #[cfg(target_arch = "x86_64")]
            Lanes::V4(_) => "avx512 (8 lanes)",
        }
    }
}

/// Stage 2: the scalar oracle, or the vectorised kernel on this CPU's lanes.
pub(super) fn contacts<N: NormalModel, T: TangentialModel>(
    lanes: Lanes,
    sr: &Solver,
    nm: &N,
    tm: &T,
    sp: &mut BlockSprings<'_>,
    cs: &mut Contacts,
) {
    let op = LaneKernel { sr, nm, tm, sp, cs };
    match lanes {
        Lanes::Scalar => scalar_contacts(sr, nm, tm, op.sp, op.cs),
        #[cfg(target_arch = "x86_64")]
        Lanes::V3(s) => Simd::vectorize(s, op),
        #[cfg(target_arch = "x86_64")]
        Lanes::V4(s) => Simd::vectorize(s, op),
    }
}

struct LaneKernel<'a, 'b, 'c, N, T> {
    sr: &'a Solver,
    nm: &'a N,
    tm: &'a T,
    sp: &'a mut BlockSprings<'b>,
    cs: &'c mut Contacts,
}

/// Input slots of a batch, one array of lanes each. The particle slots follow the records'
/// word order (`kp`: x, y, z, r; [`crate::kin::Kin::rows`]: v, ω, m, phase), so a batch of 4 can be
/// transposed from whole records.
const QI: usize = 0; // x, y, z, r of the owner
const QJ: usize = 4; // of the partner
const KI: usize = 8; // v (at the force's time), ω, m, phase bits of the owner
const KJ: usize = 16; // of the partner
const VI: usize = KI;
const WI: usize = KI + 3;
const MI: usize = KI + 6;
const VJ: usize = KJ;
const WJ: usize = KJ + 3;
const MJ: usize = KJ + 6;
const XI: usize = 24; // tangential spring
const RO: usize = 27; // rolling spring
const SLOTS: usize = 30;

impl<N: NormalModel, T: TangentialModel> WithSimd for LaneKernel<'_, '_, '_, N, T> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: Simd>(self, s: S) {
        let LaneKernel { sr, nm, tm, sp, cs } = self;
        let l = S::F64_LANES;
        debug_assert!(l <= 8);
        cs.size_outputs(l);
        let n = cs.n;
        let mut buf = Buffers {
            a: [[0.0; 8]; SLOTS],
            rows: [[[0.0; 4]; 8]; 6],
            hit: [0.0; 8],
            xs: [[0.0; 8]; 6],
        };
        let mut c0 = 0;
        while c0 < n {
            batch(s, sr, nm, tm, sp, cs, &mut buf, c0, (n - c0).min(l));
            c0 += l;
        }
    }
}

/// The batch's transposed inputs and its outputs before they are scattered (kept across
/// batches: every lane in use is rewritten each time).
struct Buffers {
    a: [[f64; 8]; SLOTS],
    /// The gathered records, one row of four words per lane, before the transpose.
    rows: [[[f64; 4]; 8]; 6],
    hit: [f64; 8],
    xs: [[f64; 8]; 6],
}

/// One batch of contacts `c0..c0 + m` (m ≤ lanes).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn batch<S: Simd, N: NormalModel, T: TangentialModel>(
    s: S,
    sr: &Solver,
    nm: &N,
    tm: &T,
    sp: &mut BlockSprings<'_>,
    cs: &mut Contacts,
    buf: &mut Buffers,
    c0: usize,
    m: usize,
) {
    let l = S::F64_LANES;
    let a = &mut buf.a;
    let (rot, rolling) = (sr.rotation, sr.spec.rolling);
    let (has_xi, has_roll) = (!sp.xi.is_empty(), !sp.roll.is_empty());
    let np = sr.table.n;
    let coh = sr.spec.cohesion;
    let cohesive = coh != CohesionModel::None;
    // Gather: contact c0 + lane, transposed into lanes.
    let mut pp = [&sr.table.pp[0]; 8];
    let mut cp = [&sr.table.cp[0]; 8];
    let rows = &mut buf.rows;
    // The list is padded to whole batches with copies of its last contact (`PAD`).
    let (pair, owner, partner) = (
        &cs.pair[c0..c0 + l],
        &cs.owner[c0..c0 + l],
        &cs.partner[c0..c0 + l],
    );
    for lane in 0..l {
        let p = pair[lane] as usize;
        let (i, j) = (owner[lane] as usize, partner[lane] as usize);
        let (ki, kj) = (&sr.kin[i], &sr.kin[j]);
        let ([ki0, ki1], [kj0, kj1]) = (ki.rows(), kj.rows());
        for (r, x) in rows
            .iter_mut()
            .zip([sr.kp[i], sr.kp[j], ki0, ki1, kj0, kj1])
        {
            r[lane] = x;
        }
        let k = p - sp.base;
        if has_xi {
            let x = sp.xi[k];
            for d in 0..3 {
                a[XI + d][lane] = x[d];
            }
        }
        if has_roll {
            let x = sp.roll[k];
            for d in 0..3 {
                a[RO + d][lane] = x[d];
            }
        }
        if np > 1 {
            pp[lane] = &sr.table.pp[ki.phase as usize * np + kj.phase as usize];
            if cohesive {
                cp[lane] = &sr.table.cp[ki.phase as usize * np + kj.phase as usize];
            }
        }
    }
    // Six records per lane (kp and the two `Kin` rows of owner and partner), each row of four
    // words becoming four slots: in registers on AVX2, word by word otherwise.
    for (r, slot) in rows.iter().zip([QI, QJ, KI, KI + 4, KJ, KJ + 4]) {
        transpose(s, r, &mut a[slot..slot + 4], l);
    }
    let ld = |k: usize| F::load(s, &a[k]);
    let ld3 = |k: usize| V::new(ld(k), ld(k + 1), ld(k + 2));
    let c = |x: f64| F::splat(s, x);
    let zero = c(0.0);
    let (ri, rj) = (ld(QI + 3), ld(QJ + 3));
    let xi0 = ld3(XI);
    let roll0 = ld3(RO);
    let (wi, wj) = (ld3(WI), ld3(WJ));
    // pair_geometry
    let d = ld3(QJ) - ld3(QI);
    let dist2 = d.norm2();
    let rs = ri + rj;
    let mut v = ld3(VI) - ld3(VJ);
    let dist = dist2.sqrt();
    let overlap = rs - dist;
    let le0 = overlap.le(zero);
    let apart: M<S> = if N::DASHPOT_JUMPS {
        let dt = c(sr.dt);
        le0.and((overlap * overlap * c(4.0)).ge(dt * dt * v.norm2()))
    } else {
        le0
    };
    let pl = if np > 1 {
        LaneParams::gather(s, &pp)
    } else {
        LaneParams::splat(s, &sr.table.pp[0])
    };
    // The cohesion: its parameters, JKR's bonds (last step's touch flags), and its reach
    // (pairs closer than it are not apart).
    let (lc, formed, apart) = if cohesive {
        let lc = LaneCohesion::gather(s, &cp);
        let mut w = [0.0; 8];
        if !cs.was.is_empty() {
            for (x, &b) in w.iter_mut().zip(&cs.was[c0..c0 + l]) {
                *x = f64::from(b);
            }
        }
        let formed = F::load(s, &w).gt(zero);
        let reach = coh.reach_lanes(&lc, pl.e_star, ri * rj / rs, formed);
        (Some(lc), formed, apart.and(overlap.le(-reach)))
    } else {
        (None, le0, apart)
    };
    let none = dist.eq(zero).or(apart);
    let inv = c(1.0) / dist;
    let normal = d.scale(inv);
    let (mi, mj) = (ld(MI), ld(MJ));
    let (mut ai, mut aj) = (ri, rj);
    if rot {
        ai = c(0.5) * (dist2 + ri * ri - rj * rj) * inv;
        aj = dist - ai;
        v = v + (wi.scale(ai) + wj.scale(aj)).cross(normal);
    }
    let v_n = v.dot(normal);
    let g = LaneGeometry {
        normal,
        overlap,
        r_eff: ri * rj / rs,
        m_eff: mi * mj / (mi + mj),
        v_n,
        v_t: v - normal.scale(v_n),
        dt: c(sr.dt),
    };
    // pair_kernel
    let nf = nm.force_lanes(&pl, &g);
    let (total, nf) = match &lc {
        None => (nf.total, nf),
        Some(lc) => {
            let (att, cap) = coh.force_lanes(lc, pl.e_star, &g, &nf, (ri, rj), formed);
            (nf.total - att, LaneNormal { total: cap, ..nf })
        }
    };
    let f0 = normal.scale(-total);
    let (mut f, mut ti, mut tj) = (f0, V::zeros(s), V::zeros(s));
    let (mut xi1, mut roll1) = (xi0, roll0);
    if T::ACTIVE {
        let ft = tm.force_lanes(&pl, &g, &nf, &mut xi1);
        f = f0 + ft;
        if rot {
            let cr = normal.cross(ft);
            ti = cr.scale(ai);
            tj = cr.scale(aj);
        }
    }
    if rolling != RollingModel::None && rot {
        let mr = rolling.torque_lanes(
            pl.mu_roll,
            g.r_eff,
            nf.total.abs(),
            nf.stiffness,
            normal,
            wi - wj,
            g.dt,
            &mut roll1,
        );
        ti = ti + mr;
        tj = tj - mr;
    }
    // Lanes with overlap ≤ 0 (within the dashpot's look-ahead) get the normal force only and
    // keep their springs; lanes apart get no force and zero springs.
    let z3 = V::zeros(s);
    let dashpot_only = le0;
    let f = dashpot_only.select3(f0, f);
    let ti = dashpot_only.select3(z3, ti);
    let tj = dashpot_only.select3(z3, tj);
    // A cohesion without a bond zeroes the springs of pairs not touching.
    let (xi_kept, roll_kept) = if cohesive && !coh.has_bond() {
        (z3, z3)
    } else {
        (xi0, roll0)
    };
    let xi1 = none.select3(z3, dashpot_only.select3(xi_kept, xi1));
    let roll1 = none.select3(z3, dashpot_only.select3(roll_kept, roll1));
    for (k, x) in [f.x, f.y, f.z, ti.x, ti.y, ti.z, tj.x, tj.y, tj.z]
        .into_iter()
        .enumerate()
    {
        x.store(&mut cs.out[k][c0..c0 + l]);
    }
    let (hit, xs) = (&mut buf.hit, &mut buf.xs);
    none.select(zero, c(1.0)).store(hit);
    for (k, x) in [xi1.x, xi1.y, xi1.z, roll1.x, roll1.y, roll1.z]
        .into_iter()
        .enumerate()
    {
        x.store(&mut xs[k]);
    }
    for lane in 0..m {
        let cc = c0 + lane;
        cs.hit[cc] = u8::from(hit[lane] != 0.0);
        let k = cs.pair[cc] as usize - sp.base;
        if has_xi {
            sp.xi[k] = Vec3::new(xs[0][lane], xs[1][lane], xs[2][lane]);
        }
        if has_roll {
            sp.roll[k] = Vec3::new(xs[3][lane], xs[4][lane], xs[5][lane]);
        }
    }
}

/// Rows of four words, one per lane, into four slots of lanes: `out[w][lane] = rows[lane][w]`
/// for the first `l` lanes. On AVX2 (4 lanes) the 4×4 transpose stays in registers: two
/// unpacks and two lane permutes per pair of rows, exact moves of the words.
#[inline(always)]
fn transpose<S: Simd>(s: S, rows: &[[f64; 4]; 8], out: &mut [[f64; 8]], l: usize) {
    #[cfg(target_arch = "x86_64")]
    if let Some(&v3) = (&s as &dyn std::any::Any).downcast_ref::<pulp::x86::V3>() {
        use pulp::bytemuck::cast;
        use std::arch::x86_64::__m256d;
        let r: [__m256d; 4] = [rows[0], rows[1], rows[2], rows[3]].map(cast);
        let avx = v3.avx;
        let t0 = avx._mm256_unpacklo_pd(r[0], r[1]); // a0 a1 c0 c1
        let t1 = avx._mm256_unpackhi_pd(r[0], r[1]); // b0 b1 d0 d1
        let t2 = avx._mm256_unpacklo_pd(r[2], r[3]); // a2 a3 c2 c3
        let t3 = avx._mm256_unpackhi_pd(r[2], r[3]); // b2 b3 d2 d3
        let cols: [__m256d; 4] = [
            avx._mm256_permute2f128_pd::<0x20>(t0, t2),
            avx._mm256_permute2f128_pd::<0x20>(t1, t3),
            avx._mm256_permute2f128_pd::<0x31>(t0, t2),
            avx._mm256_permute2f128_pd::<0x31>(t1, t3),
        ];
        for (o, c) in out.iter_mut().zip(cols) {
            let c: [f64; 4] = cast(c);
            o[..4].copy_from_slice(&c);
        }
        return;
    }
    for (w, o) in out.iter_mut().enumerate() {
        for lane in 0..l {
            o[lane] = rows[lane][w];
        }
    }
}
