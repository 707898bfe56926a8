//! The pair pass, in two stages per fixed block of owners (so nothing depends on the threads):
//!
//! 1. **Compaction** ([`compact`]): one branch-free sweep over the block's listed pairs writes
//!    those within reach (touching, or within the linear dashpot's look-ahead) into a dense
//!    contact list in CSR order, and resets the springs and partner share of pairs that parted
//!    (as LAMMPS KOKKOS' `pair gran/hooke/history` does).
//! 2. **A contact kernel** over that list: the scalar oracle ([`super::kernel::pair_kernel`]) or
//!    the vectorised one ([`super::simd`], lanes = contacts), which agree bit for bit. Each
//!    writes per contact, as structure of arrays, the force on the owner and both torques.
//!
//! Then [`accumulate`] sums each owner's contacts in list order and writes each partner's share
//! into the pair's reverse-index slot ([`PartnerOut`]), which the per-particle pass sums in a
//! fixed order.

use std::sync::atomic::AtomicU64;
use std::sync::atomic::Ordering::Relaxed;

use polydem_core::Vec3;
use rayon::prelude::*;

use crate::contact::{NormalModel, TangentialModel};

use super::Solver;
use super::kernel::{pair_kernel, separation};
use super::simd;

/// What the partner of a pair receives: the force on the owner (the partner gets its
/// opposite) and the partner's torque, zeros while apart. It is stored in the pair's slot of
/// the reverse index (`PairList::rev_pos`), so each particle sums its shares as one contiguous
/// run, with no flag to test. Each slot is written only by its own pair, during the pair pass;
/// relaxed atomic moves (plain moves on x86) let owner blocks on any thread write those
/// scattered slots without `unsafe`, and the pass's join orders them before the sum reads.
#[derive(Debug, Default)]
pub(super) struct PartnerOut([AtomicU64; 6]);

impl PartnerOut {
    #[inline(always)]
    pub(super) fn set(&self, f: &Vec3, tj: &Vec3) {
        for (a, v) in self.0.iter().zip([f.x, f.y, f.z, tj.x, tj.y, tj.z]) {
            a.store(v.to_bits(), Relaxed);
        }
    }

    #[inline(always)]
    pub(super) fn get(&self) -> (Vec3, Vec3) {
        let v = |k: usize| f64::from_bits(self.0[k].load(Relaxed));
        (Vec3::new(v(0), v(1), v(2)), Vec3::new(v(3), v(4), v(5)))
    }
}

/// Owners per block of the pair pass (fixed, so results do not depend on the threads).
pub(super) const BLOCK: usize = 256;

/// The contact list's padding: the widest batch of lanes (AVX-512, 8 f64).
pub(super) const PAD: usize = 8;

/// Split `v` into consecutive slices of the lengths given by CSR offsets `start`.
pub(super) fn split_by<'a, T>(mut v: &'a mut [T], start: &[u32]) -> Vec<&'a mut [T]> {
    let mut out = Vec::with_capacity(start.len().saturating_sub(1));
    for w in start.windows(2) {
        let (a, b) = std::mem::take(&mut v).split_at_mut((w[1] - w[0]) as usize);
        out.push(a);
        v = b;
    }
    out
}

/// The contacts of one block of owners: what the compaction found and a kernel filled in.
#[derive(Debug, Default)]
pub(super) struct Contacts {
    /// Contacts in the list (the arrays below only grow: their tails are stale).
    pub n: usize,
    /// Pair index (into the list) of each contact, in CSR order.
    pub pair: Vec<u32>,
    /// Owner (particle index) of each contact.
    pub owner: Vec<u32>,
    /// Partner (particle index) of each contact. These three are padded with copies of the
    /// last contact to a whole batch of the widest lanes ([`PAD`]), so a kernel's batch reads
    /// whole lanes without a tail case.
    pub partner: Vec<u32>,
    /// Per contact: force on the owner (x, y, z), the owner's torque, the partner's torque;
    /// padded to whole batches of lanes.
    pub out: [Vec<f64>; 9],
    /// 1 where the pair interacts this step, 0 where it turned out apart (its springs are
    /// then zero).
    pub hit: Vec<u8>,
    /// Per contact, with a cohesion that keeps a bond (JKR): its touch flag of the last step,
    /// the bond (padded as `pair`); empty otherwise.
    pub was: Vec<u8>,
}

impl Contacts {
    /// Size the outputs for the current list, in whole batches of `lanes`.
    pub fn size_outputs(&mut self, lanes: usize) {
        let n = self.n.div_ceil(lanes) * lanes;
        for o in &mut self.out {
            if o.len() < n {
                o.resize(n, 0.0);
            }
        }
        if self.hit.len() < n {
            self.hit.resize(n, 0);
        }
    }
}

/// A block's springs: tangential and rolling, indexed by pair index less the block's first.
pub(super) struct BlockSprings<'a> {
    pub xi: &'a mut [Vec3],
    pub roll: &'a mut [Vec3],
    /// The block's first pair index.
    pub base: usize,
}

thread_local! {
    /// Each worker thread's contact list, reused by every block it runs (a block runs to its
    /// end on one thread, without yielding to another block): allocated and grown once, not
    /// per block and step. Its contents never outlive a block.
    static CONTACTS: std::cell::RefCell<Contacts> = std::cell::RefCell::new(Contacts::default());
}

/// The pair pass: each owner's sums go to `force`/`torque`, each partner's share to the pair's
/// reverse-index slot ([`PartnerOut`]); the per-particle pass adds them up.
pub(super) fn pair_pass<N: NormalModel, T: TangentialModel>(s: &mut Solver, nm: &N, tm: &T) {
    let pad = if N::DASHPOT_JUMPS {
        s.dt * s.v_max
    } else {
        0.0
    };
    s.lists.look_ahead = pad;
    // The compaction's reach beyond r_i + r_j: the dashpot's look-ahead, and the cohesion's
    // reach (the lists cover it: `Solver::rebuild`).
    let reach = if s.coh_reach > 0.0 {
        pad + s.coh_reach
    } else {
        pad
    };
    let mut touch = std::mem::take(&mut s.springs.touch);
    let mut xis = std::mem::take(&mut s.springs.xi);
    let mut rolls = std::mem::take(&mut s.springs.roll);
    let mut force = std::mem::take(&mut s.force);
    let mut torque = std::mem::take(&mut s.torque);
    // Ghost owners' sums (their pairs' partner shares are what counts) go to scratch entries
    // after the owned particles', dropped below.
    let owned = force.len();
    let all = s.lists.pairs.start.len().saturating_sub(1).max(owned);
    force.resize(all, Vec3::zeros());
    torque.resize(all, Vec3::zeros());
    {
        let sr: &Solver = s;
        let start = &sr.lists.pairs.start;
        let n = force.len();
        let nb = n.div_ceil(BLOCK);
        let bstart: Vec<u32> = (0..=nb).map(|b| start[(b * BLOCK).min(n)]).collect();
        let touches = split_by(&mut touch, &bstart);
        let empty =
            |nb: usize| -> Vec<&mut [Vec3]> { (0..nb).map(|_| <&mut [Vec3]>::default()).collect() };
        let xi_b = if xis.is_empty() {
            empty(nb)
        } else {
            split_by(&mut xis, &bstart)
        };
        let roll_b = if rolls.is_empty() {
            empty(nb)
        } else {
            split_by(&mut rolls, &bstart)
        };
        force
            .par_chunks_mut(BLOCK)
            .zip(torque.par_chunks_mut(BLOCK))
            .zip(touches)
            .zip(xi_b)
            .zip(roll_b)
            .enumerate()
            .with_max_len(1)
            .for_each(|(b, ((((fs, ts), tch), xi), roll))| {
                CONTACTS.with_borrow_mut(|cs| {
                    let i0 = b * BLOCK;
                    let mut sp = BlockSprings {
                        xi,
                        roll,
                        base: bstart[b] as usize,
                    };
                    compact(sr, i0..i0 + fs.len(), reach, tch, &mut sp, cs);
                    simd::contacts(sr.lanes, sr, nm, tm, &mut sp, cs);
                    accumulate(sr, i0, fs, ts, tch, sp.base, cs);
                });
            });
    }
    s.springs.touch = touch;
    s.springs.xi = xis;
    s.springs.roll = rolls;
    force.truncate(owned);
    torque.truncate(owned);
    s.force = force;
    s.torque = torque;
}

/// Stage 1: the block's listed pairs within reach (r_i + r_j + the dashpot's look-ahead `pad`)
/// become its contact list, in CSR order; pairs out of reach that touched last step get their
/// springs and partner share reset. The list is written without a branch (each pair's entry is
/// written, and the count advances only when it is within reach).
pub(super) fn compact(
    sr: &Solver,
    owners: std::ops::Range<usize>,
    pad: f64,
    tch: &mut [u8],
    sp: &mut BlockSprings<'_>,
    cs: &mut Contacts,
) {
    let start = &sr.lists.pairs.start;
    let (a0, e0) = (start[owners.start] as usize, start[owners.end] as usize);
    if cs.pair.len() < e0 - a0 + PAD {
        cs.pair.resize(e0 - a0 + PAD, 0);
        cs.owner.resize(e0 - a0 + PAD, 0);
        cs.partner.resize(e0 - a0 + PAD, 0);
    }
    let bonds = sr.spec.cohesion.has_bond();
    if bonds && cs.was.len() < e0 - a0 + PAD {
        cs.was.resize(e0 - a0 + PAD, 0);
    }
    let mut c = 0;
    let (has_xi, has_roll) = (!sp.xi.is_empty(), !sp.roll.is_empty());
    for i in owners {
        let qi = sr.kp[i];
        let (a, e) = (start[i] as usize, start[i + 1] as usize);
        for (p, &j) in (a..e).zip(&sr.lists.pairs.pj[a..e]) {
            let qj = &sr.kp[j as usize];
            let (_, d2) = separation(&qi, qj);
            let reach = qi[3] + qj[3] + pad;
            let inside = d2 < reach * reach;
            cs.pair[c] = p as u32;
            cs.owner[c] = i as u32;
            cs.partner[c] = j;
            let k = p - a0;
            if bonds {
                cs.was[c] = tch[k];
            }
            c += usize::from(inside);
            if !inside && tch[k] != 0 {
                // Parted: its springs and share are reset (a spring is only set while touching).
                tch[k] = 0;
                let z = Vec3::zeros();
                sr.partner_out[sr.lists.pairs.rev_pos[p] as usize].set(&z, &z);
                if has_xi {
                    sp.xi[k] = z;
                }
                if has_roll {
                    sp.roll[k] = z;
                }
            }
        }
    }
    cs.n = c;
    if c > 0 {
        let last = (cs.pair[c - 1], cs.owner[c - 1], cs.partner[c - 1]);
        for k in c..c.div_ceil(PAD) * PAD {
            (cs.pair[k], cs.owner[k], cs.partner[k]) = last;
            if bonds {
                cs.was[k] = cs.was[c - 1];
            }
        }
    }
}

/// Stage 2 with the scalar kernel (the oracle): one contact at a time.
pub(super) fn scalar_contacts<N: NormalModel, T: TangentialModel>(
    sr: &Solver,
    nm: &N,
    tm: &T,
    sp: &mut BlockSprings<'_>,
    cs: &mut Contacts,
) {
    cs.size_outputs(1);
    let (rot, rolling) = (sr.rotation, sr.spec.rolling);
    let (has_xi, has_roll) = (!sp.xi.is_empty(), !sp.roll.is_empty());
    let (mut d1, mut d2) = (Vec3::zeros(), Vec3::zeros());
    for c in 0..cs.n {
        let p = cs.pair[c] as usize;
        let (i, j) = (cs.owner[c] as usize, cs.partner[c] as usize);
        let k = p - sp.base;
        let (qi, qj) = (&sr.kp[i], &sr.kp[j]);
        let x = if has_xi { &mut sp.xi[k] } else { &mut d1 };
        let r = if has_roll { &mut sp.roll[k] } else { &mut d2 };
        let formed = cs.was.get(c).is_some_and(|&w| w != 0);
        let hit = pair_kernel(
            sr,
            nm,
            tm,
            rolling,
            rot,
            (qi[3], qj[3]),
            (&sr.kin[i], &sr.kin[j]),
            separation(qi, qj),
            (x, r),
            formed,
        );
        match hit {
            Some((f, ti, tj)) => {
                for (o, v) in cs
                    .out
                    .iter_mut()
                    .zip([f.x, f.y, f.z, ti.x, ti.y, ti.z, tj.x, tj.y, tj.z])
                {
                    o[c] = v;
                }
                cs.hit[c] = 1;
            }
            None => {
                // Apart after all: no force; its springs are zero (reset if it touched).
                *x = Vec3::zeros();
                *r = Vec3::zeros();
                cs.hit[c] = 0;
            }
        }
    }
}

/// Sum each owner's contacts in list order into its force and torque (zero without
/// contacts), write each partner's share to the pair's reverse-index slot, and keep the touch
/// flags: 1 for pairs that interacted; a pair that turned out apart but touched last step gets
/// a zero share.
pub(super) fn accumulate(
    sr: &Solver,
    i0: usize,
    fs: &mut [Vec3],
    ts: &mut [Vec3],
    tch: &mut [u8],
    base: usize,
    cs: &Contacts,
) {
    fs.fill(Vec3::zeros());
    ts.fill(Vec3::zeros());
    let n = cs.n;
    let (pair, owner, hit) = (&cs.pair[..n], &cs.owner[..n], &cs.hit[..n]);
    let o: [&[f64]; 9] = std::array::from_fn(|k| &cs.out[k][..n]);
    for c in 0..n {
        let (p, li) = (pair[c] as usize, owner[c] as usize - i0);
        let k = p - base;
        let slot = sr.lists.pairs.rev_pos[p] as usize;
        if hit[c] != 0 {
            let fij = Vec3::new(o[0][c], o[1][c], o[2][c]);
            fs[li] += fij;
            ts[li] += Vec3::new(o[3][c], o[4][c], o[5][c]);
            sr.partner_out[slot].set(&fij, &Vec3::new(o[6][c], o[7][c], o[8][c]));
            tch[k] = 1;
        } else if tch[k] != 0 {
            tch[k] = 0;
            let z = Vec3::zeros();
            sr.partner_out[slot].set(&z, &z);
        }
    }
}
