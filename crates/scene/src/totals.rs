//! What a run's summary and its final particles file report, over every rank:
//! [`Run::totals`].

use polydem_core::ParticleTable;
use polydem_core::observer::StepStats;
use polydem_solver::OutletStats;

use crate::{Outcome, Run};

/// A run's particles and counts summed over every rank (gathered on rank 0).
#[derive(Debug, Clone)]
pub struct Totals {
    /// The final particles, in id order (empty on ranks other than 0).
    pub particles: ParticleTable,
    /// Statistics of the current state (its contacts counted over every rank).
    pub stats: StepStats,
    /// Pairs in the neighbour lists now.
    pub listed_pairs: u64,
    /// Crossings of a periodic face shifted back so far.
    pub wraps: u64,
    /// Moves of particles between ranks so far.
    pub migrations: u64,
    /// Rebuilds whose migration went to every rank, not the neighbours alone.
    pub migration_fallbacks: u64,
    /// Ghost particles now.
    pub ghosts: u64,
    /// Σ over steps of the particle count.
    pub particle_steps: u64,
    /// The most particles any rank holds.
    pub most_per_rank: u64,
    /// The particles per rank on average.
    pub mean_per_rank: f64,
    /// Ranks the run is shared among (1: serial).
    pub ranks: usize,
    /// Per outlet (the [`Outcome`]'s order): its name, the particles that left per phase,
    /// their mass per phase (kg, an exact sum over the ranks, rounded) and when the last
    /// one left.
    pub outlets: Vec<(String, OutletStats)>,
}

impl Run {
    /// The totals over every rank after `out` (what [`Run::run_to`] returned last). Every
    /// rank must call it at the same point: it takes part in the reductions and the gather.
    pub fn totals(&self, out: &Outcome) -> Totals {
        let s = self.solver();
        let stats = s.stats();
        let frame = s.root_frame();
        let sum = |x: u64| s.sum_over_ranks(x);
        let n = s.global_len() as u64;
        // Counts are exact as f64 below 2^53.
        let most = s.max_over_ranks(s.len() as f64);
        let counts: Vec<Vec<u64>> = out
            .outlets
            .iter()
            .map(|(_, st)| st.count.iter().map(|&c| sum(c)).collect())
            .collect();
        let last: Vec<Option<f64>> = out
            .outlets
            .iter()
            .map(|(_, st)| {
                let t = s.max_over_ranks(st.last.unwrap_or(f64::NEG_INFINITY));
                t.is_finite().then_some(t)
            })
            .collect();
        let masses: Vec<Vec<f64>> = out
            .outlets
            .iter()
            .map(|(_, st)| st.mass.iter().map(|&m| s.exact_sum_over_ranks(m)).collect())
            .collect();
        let outlets = out
            .outlets
            .iter()
            .zip(counts.into_iter().zip(masses).zip(last))
            .map(|((name, _), ((count, mass), last))| {
                (name.clone(), OutletStats { count, mass, last })
            })
            .collect();
        let particles = frame.map_or_else(ParticleTable::default, |f| f.to_table());
        Totals {
            particles,
            stats,
            listed_pairs: sum(s.listed_pairs() as u64),
            wraps: sum(s.wraps()),
            migrations: sum(s.migrations()),
            migration_fallbacks: s.migration_fallbacks(),
            ghosts: sum(s.ghosts() as u64),
            particle_steps: sum(u64::try_from(out.particle_steps).unwrap_or(u64::MAX)),
            most_per_rank: most as u64,
            mean_per_rank: n as f64 / s.ranks() as f64,
            ranks: s.ranks(),
            outlets,
        }
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use crate::Scene;

    /// A box fed from the top by an inlet and drained by an outlet plane across it.
    const SCENE: &str = r#"
gravity = [0.0, -9.81, 0.0]
[domain]
lo = [0.0, -0.02, 0.0]
hi = [0.02, 0.05, 0.02]
[[phase]]
id = 1
density = 2500.0
psd = "uniform:min=0.001,max=0.002"
[contact]
normal = "hooke"
[contact.particles]
kn = 100.0
restitution = 0.5
[[inlet]]
phase = 1
shape = "rectangle"
center = [0.01, 0.05, 0.01]
normal = [0.0, -1.0, 0.0]
size = [0.02, 0.02]
u_axis = [1.0, 0.0, 0.0]
velocity = [0.0, -1.0, 0.0]
solids_fraction = 0.05
[[outlet]]
name = "floor"
shape = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 1.0, 0.0]
[output]
frame_interval = 0.01
[run]
end_time = 0.08
"#;

    #[test]
    fn serial_totals_are_the_run_own_counts() {
        let scene = Scene::parse(SCENE, Path::new(".")).unwrap();
        let mut run = scene.build(None).unwrap();
        let out = run.run_to(0.08, &mut (), &mut |_| true).unwrap();
        let t = run.totals(&out);
        let s = run.solver();
        assert_eq!(t.ranks, 1);
        assert_eq!(t.particles.len(), s.len());
        assert_eq!(
            (t.most_per_rank, t.mean_per_rank),
            (s.len() as u64, s.len() as f64)
        );
        assert_eq!(u128::from(t.particle_steps), out.particle_steps);
        assert_eq!(t.listed_pairs, s.listed_pairs() as u64);
        assert_eq!((t.wraps, t.migrations, t.ghosts), (0, 0, 0));
        // On one rank the sums over ranks are the outlet's own figures.
        assert_eq!(t.outlets, out.outlets);
        let (name, floor) = &t.outlets[0];
        assert_eq!(name, "floor");
        assert!(floor.count[0] > 0 && floor.last.is_some(), "{floor:?}");
        // The final particles come in id order.
        assert!(t.particles.id.windows(2).all(|w| w[0] < w[1]));
    }
}
