//! Running on MPI ranks (`--features mpi`, started by `mpirun -np N`): start-up, sharing the
//! run among the ranks, and ending every rank on an error.
//!
//! MPI starts only when a launcher started this process (OpenMPI's `OMPI_COMM_WORLD_SIZE`,
//! MPICH's and PMIx's `PMI_SIZE` / `PMIX_RANK`), so a plain `dem-run` stays serial. An
//! error or a panic on any rank prints its message (with the rank) and calls `MPI_Abort`
//! with the exit code, which ends every rank: no rank waits forever in a collective.

use polydem_mpi::brick::Brick;
use polydem_mpi::mpi;
use polydem_mpi::mpi::traits::*;
use polydem_mpi::world::MpiDomain;

/// This process's place among the ranks.
pub struct Parallel {
    _universe: mpi::environment::Universe,
    pub rank: usize,
    pub size: usize,
}

/// Start MPI when a launcher started this process; None otherwise (serial).
pub fn start() -> Option<Parallel> {
    let launched = ["OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"]
        .iter()
        .any(|v| std::env::var_os(v).is_some());
    if !launched {
        return None;
    }
    // Calls come from the solver's pool threads, one at a time.
    let (universe, level) = mpi::initialize_with_threading(mpi::Threading::Serialized)?;
    let w = universe.world();
    let (rank, size) = (w.rank() as usize, w.size() as usize);
    if level < mpi::Threading::Serialized {
        eprintln!(
            "dem-run (rank {rank}): error: the MPI library gives thread level {level:?}; polydem \
             calls MPI from its solver's pool threads, one at a time, which needs Serialized"
        );
        w.abort(1);
    }
    if size > 1 {
        let hook = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            eprintln!("dem-run (rank {rank} of {size}): panic; ending every rank");
            hook(info);
            mpi::topology::SimpleCommunicator::world().abort(101);
        }));
    }
    Some(Parallel {
        _universe: universe,
        rank,
        size,
    })
}

impl Parallel {
    /// End every rank with `code` after this rank's error. Rank 0 has flushed its outputs
    /// by then (dem-run closes them before it reports an error) and ends every rank at once;
    /// the others give it a few seconds first, so that an error every rank meets at the same
    /// step (a guard trip, a refused decomposition) leaves rank 0's outputs complete.
    pub fn abort(&self, code: i32) -> ! {
        if self.rank != 0 {
            std::thread::sleep(std::time::Duration::from_secs(5));
        }
        mpi::topology::SimpleCommunicator::world().abort(code)
    }

    /// Share the run among the ranks: a brick over `lo`..`hi` (the periodic box, or the
    /// scene's domain box), the cuts moved by load every `balance_every` rebuilds.
    pub fn distribute(
        &self,
        run: &mut polydem_scene::Run,
        max_diameter: f64,
        balance_every: u64,
    ) -> anyhow::Result<String> {
        let s = run.solver();
        let (lo, hi) = s.domain_box().unwrap_or_else(|| {
            let (lo, hi) = run.domain_box();
            (lo.into(), hi.into())
        });
        let brick = Brick::new(lo, hi, s.periodic_axes(), self.size);
        let dims = brick.dims;
        run.distribute(Box::new(MpiDomain::new(brick, balance_every)), max_diameter)?;
        Ok(format!(
            "{} MPI ranks, a brick of {}×{}×{} sub-domains over [{}, {}] × [{}, {}] × [{}, {}] m",
            self.size, dims[0], dims[1], dims[2], lo.x, hi.x, lo.y, hi.y, lo.z, hi.z
        ))
    }
}
