//! The scalar pair kernel: geometry, parameters and forces of one pair (the oracle the
//! vectorised kernel must match bit for bit).

use polydem_core::Vec3;

use crate::contact::{
    CohesionModel, ContactGeometry, NormalForce, NormalModel, PairParams, Partner, RollingModel,
    TangentialModel,
};
use crate::kin::Kin;

use super::Solver;

// Velocities at the time of the force being computed (`Kin::v`, `Kin::w`): both integrators
// hold a velocity half a step behind the positions when forces are evaluated (symplectic
// Euler's v is (x_n − x_{n−1})/dt; Verlet's is v_{n+1/2}); adding ½dt·a_prev removes that lag,
// which otherwise makes the dashpot's restitution wrong to first order in dt (13 % at e = 0.1,
// dt = t_c/50, measured).

/// Centre-to-centre vector from `i` to `j` and its squared length (from `kp`).
#[inline]
pub(super) fn separation(qi: &[f64; 4], qj: &[f64; 4]) -> (Vec3, f64) {
    let d = Vec3::new(qj[0] - qi[0], qj[1] - qi[1], qj[2] - qi[2]);
    (d, d.norm_squared())
}

// The pair kernel's parts are `inline(always)`: left to LLVM, `pair_geometry` and the spring
// stayed out-of-line calls returning a 15-f64 struct through memory (11 % more instructions on
// the 10⁴ bed, callgrind; 9 % more wall time on the tutorial).

/// Geometry of a pair given its separation, or None when apart. With `margin`, pairs up to ½|v_rel| dt apart are
/// returned too (negative overlap), for the linear dashpot's start/end fraction; pairs less
/// than `reach` apart (the cohesion's, 0 without) too.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn pair_geometry(
    s: &Solver,
    (ri, rj): (f64, f64),
    ki: &Kin,
    kj: &Kin,
    (d, dist2): (Vec3, f64),
    rot: bool,
    margin: bool,
    reach: f64,
) -> Option<(ContactGeometry, f64, f64)> {
    let rs = ri + rj;
    let mut v = ki.v - kj.v;
    let dist = dist2.sqrt();
    if dist == 0.0 {
        return None;
    }
    let overlap = rs - dist;
    // Apart by less than ½|v| dt (squares: no second square root).
    if overlap <= 0.0
        && (!margin || overlap * overlap * 4.0 >= s.dt * s.dt * v.norm_squared())
        && overlap <= -reach
    {
        return None;
    }
    let inv = 1.0 / dist;
    let n = d * inv;
    let (mi, mj) = (ki.m, kj.m);
    let (mut ai, mut aj) = (ri, rj);
    if rot {
        ai = 0.5 * (dist2 + ri * ri - rj * rj) * inv;
        aj = dist - ai;
        v += (ki.w * ai + kj.w * aj).cross(&n);
    }
    let v_n = v.dot(&n);
    Some((
        ContactGeometry {
            normal: n,
            overlap,
            r_eff: ri * rj / rs,
            m_eff: mi * mj / (mi + mj),
            v_n,
            v_t: v - n * v_n,
            dt: s.dt,
        },
        ai,
        aj,
    ))
}

#[inline(always)]
pub(super) fn pair_params<'a>(s: &'a Solver, ki: &Kin, kj: &Kin) -> &'a PairParams {
    let n = s.table.n;
    &s.table.pp[ki.phase as usize * n + kj.phase as usize]
}

/// Force on the owner, owner torque and partner torque of pair `p`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn pair_kernel<N: NormalModel, T: TangentialModel>(
    s: &Solver,
    nm: &N,
    tm: &T,
    rolling: RollingModel,
    rot: bool,
    radii: (f64, f64),
    (ki, kj): (&Kin, &Kin),
    sep: (Vec3, f64),
    (xi, roll): (&mut Vec3, &mut Vec3),
    formed: bool,
) -> Option<(Vec3, Vec3, Vec3)> {
    let z = Vec3::zeros();
    let pp = pair_params(s, ki, kj);
    let coh = s.spec.cohesion;
    let cidx = ki.phase as usize * s.table.n + kj.phase as usize;
    let reach = if coh == CohesionModel::None {
        0.0
    } else {
        let r_eff = radii.0 * radii.1 / (radii.0 + radii.1);
        coh.reach(&s.table.cp[cidx], pp, r_eff, formed)
    };
    // Apart: None (the caller resets the springs).
    let (g, ai, aj) = pair_geometry(s, radii, ki, kj, sep, rot, N::DASHPOT_JUMPS, reach)?;
    let nf = nm.force(pp, &g);
    // The cohesion's attraction, and the normal force the friction limit sees.
    let (total, nf) = if coh == CohesionModel::None {
        (nf.total, nf)
    } else {
        let c = coh.force(
            &s.table.cp[cidx],
            pp,
            &g,
            &nf,
            Partner::Particle(radii.0, radii.1),
            formed,
        );
        (nf.total - c.attraction, NormalForce { total: c.cap, ..nf })
    };
    let mut f = g.normal * (-total);
    if g.overlap <= 0.0 {
        // Dashpot fraction or attraction only (about to touch or just parted): springs are
        // kept, but for a cohesion without a bond (apart, they are MFiX's and LIGGGHTS'
        // zero).
        if coh != CohesionModel::None && !coh.has_bond() {
            *xi = z;
            *roll = z;
        }
        return Some((f, z, z));
    }
    let (mut ti, mut tj) = (z, z);
    if T::ACTIVE {
        let ft = tm.force(pp, &g, &nf, xi);
        f += ft;
        if rot {
            let c = g.normal.cross(&ft);
            ti = c * ai;
            tj = c * aj;
        }
    }
    if rolling != RollingModel::None && rot {
        let w_rel = ki.w - kj.w;
        let mr = rolling.torque(
            pp.mu_roll,
            g.r_eff,
            nf.total.abs(),
            nf.stiffness,
            &g.normal,
            &w_rel,
            g.dt,
            roll,
        );
        ti += mr;
        tj -= mr;
    }
    Some((f, ti, tj))
}
