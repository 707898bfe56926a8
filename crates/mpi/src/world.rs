//! [`MpiDomain`]: the solver's [`Domain`] over MPI ranks (rsmpi), on a [`Brick`].
//!
//! Messages are 8-byte words. The ghost layer at rebuilds (id, position + shift, radius,
//! half-skin) and every step the forward refresh of the ghosts (position + shift and radius,
//! then the eight words of [`Kin`]) go point to point between peer ranks only (those whose
//! slabs are within two ghost widths, [`Brick::peers`]), as LAMMPS' `comm_brick` swaps with
//! its neighbours: what a rank sends and waits for does not grow with the rank count. The
//! migration of particles at rebuilds goes point to point too, to the ranks whose new
//! sub-domains meet the sender's old one widened by the ghost width
//! ([`Brick::migration_peers`]: the neighbours, or more after the balancer moved the cuts
//! far); each message's length is the count. A particle that has moved further than that
//! since the last rebuild (the rebuild trigger keeps it within its half-skin, so only a bug
//! or an edited state does it) is not refused: one `MPI_Allreduce` of a flag per migration
//! tells every rank, and that migration falls back to one `MPI_Alltoallv` over every rank
//! (counted: [`MpiDomain::fallbacks`]). The sender adds the shift,
//! with the serial box's one addition per shifted coordinate. Reductions are `MPI_Allreduce`
//! of f64 maxima and minima (exact) and of integer sums (exact: the solver's sums travel as
//! the limbs of [`polydem_solver::exact::ExactSum`]).

use mpi::Count;
use mpi::collective::SystemOperation;
use mpi::datatype::{Partition, PartitionMut};
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;
use polydem_core::Vec3;
use polydem_solver::Kin;
use polydem_solver::domain::{Domain, GhostSource, GhostTable, shifted};

use crate::brick::Brick;

/// Words of a ghost at a rebuild (id, position, radius, half-skin) and every step (position
/// and radius, then `Kin`).
const GHOST_WORDS: usize = 6;
const FORWARD_WORDS: usize = 12;
/// Bins per axis of the load histogram of the balancer.
const BALANCE_BINS: usize = 512;

fn world() -> SimpleCommunicator {
    SimpleCommunicator::world()
}

/// Message tags: ghost layers at rebuilds, forward refreshes every step, migrations.
const TAG_GHOSTS: i32 = 11;
const TAG_FORWARD: i32 = 12;
const TAG_MIGRATE: i32 = 13;

/// Send `send[i]` to rank `to[i]` and receive one message from each rank of `from`, in
/// `from`'s order (every rank that sends here must be in it, and each sends one).
fn exchange(to: &[usize], send: &[&[u64]], from: &[usize], tag: i32) -> Vec<Vec<u64>> {
    let w = world();
    mpi::request::scope(|scope| {
        let reqs: Vec<_> = to
            .iter()
            .zip(send)
            .map(|(&r, m)| {
                w.process_at_rank(r as i32)
                    .immediate_send_with_tag(scope, *m, tag)
            })
            .collect();
        let got: Vec<Vec<u64>> = from
            .iter()
            .map(|&r| {
                w.process_at_rank(r as i32)
                    .receive_vec_with_tag::<u64>(tag)
                    .0
            })
            .collect();
        for q in reqs {
            q.wait();
        }
        got
    })
}

/// Send `send[r]` to each peer r and receive one message from each, in `peers`' order.
fn swap(peers: &[usize], send: &[Vec<u64>], tag: i32) -> Vec<Vec<u64>> {
    let msgs: Vec<&[u64]> = peers.iter().map(|&r| &send[r][..]).collect();
    exchange(peers, &msgs, peers, tag)
}

fn displs(counts: &[Count]) -> Vec<Count> {
    counts
        .iter()
        .scan(0, |acc, &c| {
            let d = *acc;
            *acc += c;
            Some(d)
        })
        .collect()
}

/// Send `send[r]` to rank r; what each rank sent here, concatenated in rank order.
fn all_to_all(send: &[Vec<u64>]) -> Vec<u64> {
    let w = world();
    let sc: Vec<Count> = send.iter().map(|v| v.len() as Count).collect();
    let mut rc = vec![0 as Count; send.len()];
    w.all_to_all_into(&sc[..], &mut rc[..]);
    let (sd, rd) = (displs(&sc), displs(&rc));
    let flat: Vec<u64> = send.concat();
    let mut recv = vec![0u64; rc.iter().map(|&c| c as usize).sum()];
    {
        let s = Partition::new(&flat[..], &sc[..], &sd[..]);
        let mut r = PartitionMut::new(&mut recv[..], &rc[..], &rd[..]);
        w.all_to_all_varcount_into(&s, &mut r);
    }
    recv
}

/// A sub-domain of a brick of MPI ranks.
#[derive(Debug)]
pub struct MpiDomain {
    brick: Brick,
    rank: usize,
    /// Ghosts sent to each rank: (owned index, shift), in the order they are sent.
    send: Vec<Vec<(u32, Vec3)>>,
    /// The ranks this one swaps ghosts with (itself included), ascending.
    peers: Vec<usize>,
    /// Rebuilds between balancing passes (0: never).
    balance_every: u64,
    rebuilds: u64,
    /// Cut moves so far.
    balanced: u64,
    /// The cuts at the last rebuild, before the balancer moved them (None: unmoved since).
    before: Option<Brick>,
    /// The ghost width of the last rebuild: the margin of the migration's peers, m.
    width: f64,
    /// Migrations that fell back to an exchange among every rank.
    fallbacks: u64,
}

impl MpiDomain {
    /// The sub-domain of this rank (of MPI_COMM_WORLD) in `brick`; the load balancer moves
    /// the cuts every `balance_every` rebuilds (0: never).
    pub fn new(brick: Brick, balance_every: u64) -> Self {
        let w = world();
        let (rank, size) = (w.rank() as usize, w.size() as usize);
        assert_eq!(brick.ranks(), size, "a brick for the world's ranks");
        Self {
            brick,
            rank,
            send: vec![Vec::new(); size],
            peers: Vec::new(),
            balance_every,
            rebuilds: 0,
            balanced: 0,
            before: None,
            width: 0.0,
            fallbacks: 0,
        }
    }

    /// Migrations that fell back to an exchange among every rank (a particle beyond the
    /// peers of the rank that held it; see the module docs).
    pub fn fallbacks(&self) -> u64 {
        self.fallbacks
    }

    /// The brick as it stands (the balancer moves its cuts).
    pub fn brick(&self) -> &Brick {
        &self.brick
    }
}

impl Domain for MpiDomain {
    fn global_box(&self) -> (Vec3, Vec3) {
        (self.brick.lo, self.brick.hi)
    }

    fn periodic(&self) -> [bool; 3] {
        self.brick.periodic
    }

    fn ranks(&self) -> usize {
        self.brick.ranks()
    }

    fn rank(&self) -> usize {
        self.rank
    }

    fn owner_of(&self, p: &Vec3) -> usize {
        self.brick.owner_of(p)
    }

    fn max_f64(&self, x: &mut [f64]) {
        let s = x.to_vec();
        world().all_reduce_into(&s[..], x, SystemOperation::max());
    }

    fn min_f64(&self, x: &mut [f64]) {
        let s = x.to_vec();
        world().all_reduce_into(&s[..], x, SystemOperation::min());
    }

    fn sum_i64(&self, x: &mut [i64]) {
        let s = x.to_vec();
        world().all_reduce_into(&s[..], x, SystemOperation::sum());
    }

    fn sum_u64(&self, x: &mut [u64]) {
        let s = x.to_vec();
        world().all_reduce_into(&s[..], x, SystemOperation::sum());
    }

    fn migrate(&mut self, out: Vec<(usize, Vec<u64>)>) -> Vec<Vec<u64>> {
        let old = self.before.take();
        let (to, from) =
            self.brick
                .migration_peers(old.as_ref().unwrap_or(&self.brick), self.rank, self.width);
        let mut far = [u64::from(
            out.iter().any(|(r, _)| to.binary_search(r).is_err()),
        )];
        self.sum_u64(&mut far);
        let recv = if far[0] == 0 {
            let mut send = vec![Vec::new(); to.len()];
            for (r, rec) in out {
                let i = to.binary_search(&r).unwrap_or_default();
                send[i].push(rec.len() as u64);
                send[i].extend(rec);
            }
            let msgs: Vec<&[u64]> = send.iter().map(Vec::as_slice).collect();
            exchange(&to, &msgs, &from, TAG_MIGRATE).concat()
        } else {
            self.fallbacks += 1;
            let mut send = vec![Vec::new(); self.ranks()];
            for (r, rec) in out {
                send[r].push(rec.len() as u64);
                send[r].extend(rec);
            }
            all_to_all(&send)
        };
        let mut got = Vec::new();
        let mut k = 0;
        while k < recv.len() {
            let len = recv[k] as usize;
            got.push(recv[k + 1..k + 1 + len].to_vec());
            k += 1 + len;
        }
        got
    }

    fn ghost_layer(&mut self, src: &GhostSource<'_>, width: f64, out: &mut GhostTable) {
        out.clear();
        let p = self.ranks();
        let mut words = vec![Vec::new(); p];
        for s in &mut self.send {
            s.clear();
        }
        let mut targets = Vec::new();
        for (k, x) in src.pos.iter().enumerate() {
            self.brick.ghost_targets(x, self.rank, width, &mut targets);
            for &(r, s) in &targets {
                self.send[r].push((k as u32, s));
                let q = Vec3::new(shifted(x.x, s.x), shifted(x.y, s.y), shifted(x.z, s.z));
                words[r].extend([
                    src.id[k],
                    q.x.to_bits(),
                    q.y.to_bits(),
                    q.z.to_bits(),
                    src.radius[k].to_bits(),
                    src.half_skin[k].to_bits(),
                ]);
            }
        }
        self.peers = self.brick.peers(self.rank, width);
        assert!(
            (0..p).all(|r| words[r].is_empty() || self.peers.contains(&r)),
            "a ghost for a rank that is not a peer"
        );
        let recv = swap(&self.peers, &words, TAG_GHOSTS).concat();
        let f = f64::from_bits;
        for g in recv.chunks_exact(GHOST_WORDS) {
            out.id.push(g[0]);
            out.pos.push(Vec3::new(f(g[1]), f(g[2]), f(g[3])));
            out.radius.push(f(g[4]));
            out.half_skin.push(f(g[5]));
        }
    }

    fn forward(&mut self, owned: usize, kp: &mut [[f64; 4]], kin: &mut [Kin]) {
        let words: Vec<Vec<u64>> = self
            .send
            .iter()
            .map(|list| {
                let mut w = Vec::with_capacity(list.len() * FORWARD_WORDS);
                for &(k, s) in list {
                    let (q, m) = (kp[k as usize], &kin[k as usize]);
                    w.extend([
                        shifted(q[0], s.x).to_bits(),
                        shifted(q[1], s.y).to_bits(),
                        shifted(q[2], s.z).to_bits(),
                        q[3].to_bits(),
                    ]);
                    w.extend([m.v.x, m.v.y, m.v.z, m.w.x, m.w.y, m.w.z, m.m].map(f64::to_bits));
                    w.push(m.phase);
                }
                w
            })
            .collect();
        let recv = swap(&self.peers, &words, TAG_FORWARD);
        let f = f64::from_bits;
        for (g, r) in recv
            .iter()
            .flat_map(|m| m.chunks_exact(FORWARD_WORDS))
            .enumerate()
        {
            kp[owned + g] = [f(r[0]), f(r[1]), f(r[2]), f(r[3])];
            kin[owned + g] = Kin {
                v: Vec3::new(f(r[4]), f(r[5]), f(r[6])),
                w: Vec3::new(f(r[7]), f(r[8]), f(r[9])),
                m: f(r[10]),
                phase: r[11],
            };
        }
    }

    fn gather_frame(&self, encoded: &[u64]) -> Option<Vec<u64>> {
        let w = world();
        let root = w.process_at_rank(0);
        let n = encoded.len() as Count;
        if self.rank == 0 {
            let mut counts = vec![0 as Count; self.ranks()];
            root.gather_into_root(&n, &mut counts[..]);
            let d = displs(&counts);
            let mut all = vec![0u64; counts.iter().map(|&c| c as usize).sum()];
            {
                let mut part = PartitionMut::new(&mut all[..], &counts[..], &d[..]);
                root.gather_varcount_into_root(encoded, &mut part);
            }
            Some(all)
        } else {
            root.gather_into(&n);
            root.gather_varcount_into(encoded);
            None
        }
    }

    fn check_width(&self, width: f64) -> Result<(), String> {
        self.brick.check_width(width)
    }

    fn migration_fallbacks(&self) -> u64 {
        self.fallbacks
    }

    fn rebalance(&mut self, pos: &[Vec3], weight: &[u64], width: f64) -> bool {
        self.rebuilds += 1;
        self.width = width;
        if self.balance_every == 0
            || self.ranks() == 1
            || !(self.rebuilds - 1).is_multiple_of(self.balance_every)
        {
            return false;
        }
        let mut flat = vec![0u64; 3 * BALANCE_BINS];
        let (lo, hi) = (self.brick.lo, self.brick.hi);
        for (p, &wt) in pos.iter().zip(weight) {
            for k in 0..3 {
                let u = (p[k] - lo[k]) / (hi[k] - lo[k]) * BALANCE_BINS as f64;
                let b = if u.is_nan() {
                    0.0
                } else {
                    u.clamp(0.0, (BALANCE_BINS - 1) as f64)
                };
                flat[k * BALANCE_BINS + b as usize] += wt;
            }
        }
        self.sum_u64(&mut flat);
        let hist = [0, 1, 2].map(|k| flat[k * BALANCE_BINS..(k + 1) * BALANCE_BINS].to_vec());
        let before = self.brick.clone();
        let moved = self.brick.balance(&hist, width);
        if moved {
            self.balanced += 1;
            self.before = Some(before);
        }
        moved
    }
}
