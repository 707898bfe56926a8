//! The solver's walls: the planes and triangle meshes (their geometry and contact rules are
//! `crate::walls`), each particle's wall candidates (found at the neighbour-list rebuilds) and
//! the springs of its wall contacts; the contacts of one particle with its candidates, the
//! spring each contact continues, and the force of one wall contact.

use polydem_core::Vec3;
use rayon::prelude::*;

use crate::config::SolverConfig;
use crate::contact::{ContactGeometry, NormalModel, RollingModel, TangentialModel};
use crate::error::{SolverError, config_err};
use crate::walls::{Plane, RawBuf, TriMesh, WallContact, mesh_contacts};

use super::{GRAIN, Solver};

/// One contact's springs (tangential and rolling).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(super) struct PairHist {
    pub(super) xi: Vec3,
    pub(super) roll: Vec3,
}

/// A wall contact's springs, matched step to step by wall object and contact point.
#[derive(Debug, Clone, Copy)]
pub(super) struct WallHist {
    pub(super) obj: u32,
    pub(super) point: Vec3,
    pub(super) h: PairHist,
}

/// The walls and each particle's dealings with them. Wall objects are numbered planes first,
/// then meshes.
#[derive(Debug, Clone)]
pub(super) struct WallContacts {
    pub(super) planes: Vec<Plane>,
    pub(super) meshes: Vec<TriMesh>,
    /// Per particle, its wall candidates at the last rebuild (planes and triangles within
    /// r + skin of its build position): offsets into `obj`/`tri` (len n + 1).
    pub(super) start: Vec<u32>,
    /// Each candidate's wall object.
    pub(super) obj: Vec<u32>,
    /// Each candidate's triangle (0 for a plane); a mesh's candidates are consecutive.
    pub(super) tri: Vec<u32>,
    /// Per particle, the springs of its wall contacts.
    pub(super) hist: Vec<Vec<WallHist>>,
}

impl WallContacts {
    /// The walls of `cfg`, with no particle.
    ///
    /// # Errors
    /// [`SolverError::Config`] for a degenerate plane, [`SolverError::Mesh`] for an unusable
    /// mesh.
    pub(super) fn new(cfg: &SolverConfig) -> Result<Self, SolverError> {
        let mut planes = Vec::new();
        for (k, p) in cfg.planes.iter().enumerate() {
            planes.push(Plane::new(p).ok_or_else(|| {
                config_err(
                    format!("planes[{k}]"),
                    "needs a finite point and a non-zero normal",
                )
            })?);
        }
        let mut meshes = Vec::new();
        for (k, m) in cfg.meshes.iter().enumerate() {
            meshes.push(TriMesh::new(m).map_err(|source| SolverError::Mesh { index: k, source })?);
        }
        Ok(Self {
            planes,
            meshes,
            start: vec![0],
            obj: Vec::new(),
            tri: Vec::new(),
            hist: Vec::new(),
        })
    }

    /// Wall objects (planes and meshes).
    pub(super) fn count(&self) -> usize {
        self.planes.len() + self.meshes.len()
    }

    /// No wall at all.
    pub(super) fn is_empty(&self) -> bool {
        self.planes.is_empty() && self.meshes.is_empty()
    }

    /// Triangles over every mesh.
    pub(super) fn triangles(&self) -> usize {
        self.meshes.iter().map(|m| m.tris.len()).sum()
    }

    /// Planes and mesh triangles within r + 2h of a sphere at `p` with half-skin `h`, as
    /// (wall object, triangle).
    pub(super) fn near(&self, p: &Vec3, r: f64, h: f64, buf: &mut Vec<u32>) -> Vec<(u32, u32)> {
        let skin = 2.0 * h;
        let np = self.planes.len() as u32;
        let mut out = Vec::new();
        for (k, pl) in self.planes.iter().enumerate() {
            if pl.signed_distance(p) < r + skin {
                out.push((k as u32, 0));
            }
        }
        for (m, mesh) in self.meshes.iter().enumerate() {
            mesh.triangles_within(p, r + skin, buf);
            out.extend(buf.iter().map(|&t| (np + m as u32, t)));
        }
        out
    }

    /// Whether a sphere of radius `r` centred at `p` touches a wall.
    pub(super) fn touch(&self, p: &Vec3, r: f64) -> bool {
        if self.planes.iter().any(|pl| pl.signed_distance(p) < r) {
            return true;
        }
        let mut buf = Vec::new();
        for m in &self.meshes {
            m.triangles_within(p, r, &mut buf);
            if !buf.is_empty() {
                return true;
            }
        }
        false
    }

    /// Every particle's candidates anew, at build positions `x` (radii `r`, half-skins `h`).
    pub(super) fn find_candidates(&mut self, x: &[Vec3], r: &[f64], h: &[f64]) {
        let me: &Self = self;
        let cands: Vec<Vec<(u32, u32)>> = x
            .par_iter()
            .zip(r.par_iter())
            .zip(h.par_iter())
            .with_max_len(GRAIN)
            .map_init(Vec::new, |buf, ((p, r), h)| me.near(p, *r, *h, buf))
            .collect();
        self.start.clear();
        self.start.push(0);
        self.obj.clear();
        self.tri.clear();
        for c in cands {
            for (o, t) in c {
                self.obj.push(o);
                self.tri.push(t);
            }
            self.start.push(self.obj.len() as u32);
        }
    }

    /// Append the candidates of one more particle (at `p`, radius `r`, half-skin `h`).
    pub(super) fn push_candidates(&mut self, p: &Vec3, r: f64, h: f64, buf: &mut Vec<u32>) {
        for (o, t) in self.near(p, r, h, buf) {
            self.obj.push(o);
            self.tri.push(t);
        }
        self.start.push(self.obj.len() as u32);
    }

    /// The contacts of a sphere at `p` of radius `r` with candidates `ws..we`, into `out`:
    /// each plane within r + `margin`, and each mesh's (one per touching patch,
    /// [`mesh_contacts`]).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn contacts(
        &self,
        p: Vec3,
        r: f64,
        ws: usize,
        we: usize,
        margin: f64,
        raw: &mut Vec<RawBuf>,
        out: &mut Vec<WallContact>,
    ) {
        out.clear();
        let np = self.planes.len() as u32;
        let mut k = ws;
        while k < we {
            let obj = self.obj[k];
            if obj < np {
                let pl = &self.planes[obj as usize];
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
                while e < we && self.obj[e] == obj {
                    e += 1;
                }
                mesh_contacts(
                    &self.meshes[(obj - np) as usize],
                    obj,
                    &p,
                    r,
                    margin,
                    &self.tri[k..e],
                    raw,
                    out,
                );
                k = e;
            }
        }
    }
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

/// Force and torque on particle `i` (velocities `vi`, `wi` at the force's time) of wall
/// contact `wc`, continuing its springs `h`.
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
