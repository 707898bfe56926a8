//! Building a run from a validated scene: walls, initial particles, the solver, the inlets
//! and the monitors.

use polydem_core::ParticleTable;
use polydem_geometry::WallMesh;
use polydem_solver::Solver;

use crate::run::Run;
use crate::scene::Scene;
use crate::{SceneError, inlets};

impl Scene {
    /// Build the run: walls, initial particles (`init`, or the scene's own `[[init]]`
    /// seeding), the solver and the inlets.
    ///
    /// # Errors
    /// [`SceneError::Geometry`], [`SceneError::Seed`], [`SceneError::Particle`],
    /// [`SceneError::Overlap`], [`SceneError::Solver`] (e.g. a dt above the stability
    /// limit), [`SceneError::Invalid`] for an inlet the solver refuses (key named).
    pub fn build(&self, init: Option<ParticleTable>) -> Result<Run, SceneError> {
        let mesh = self.mesh()?;
        let wall = match &mesh {
            Some(m) => Some(WallMesh::new(m).map_err(|source| SceneError::Geometry {
                key: "geometry".into(),
                err: Box::new(source),
            })?),
            None => None,
        };
        let (particles, reports) = match init {
            Some(t) => (t, Vec::new()),
            None => self.seed_initial(wall.as_ref())?,
        };
        self.check_initial(&particles)?;
        let extra = self.extra_meshes()?;
        let cfg = self.solver_config(mesh.as_ref(), &extra);
        let solver = Solver::new(&cfg, &particles)?;
        let next_id = particles.id.iter().max().map_or(0, |m| m + 1);
        let inlets = self
            .file
            .inlets
            .iter()
            .enumerate()
            .map(|(k, s)| inlets::inlet(self, k, s))
            .collect::<Result<Vec<_>, _>>()?;
        let mut monitors = Vec::new();
        for (k, m) in self.file.monitors.iter().enumerate() {
            let mut m = crate::monitor::Monitor::new(
                m,
                k + 1,
                self.file.phases.len(),
                &self.moving_wall_names(),
            )?;
            m.next = solver.time();
            monitors.push(m);
        }
        let densities = self.file.phases.iter().map(|p| p.density).collect();
        let contain = if self.file.geometry.contain {
            wall
        } else {
            None
        };
        Ok(Run::new(
            solver,
            inlets,
            next_id,
            contain,
            (self.file.domain.lo, self.file.domain.hi),
            self.file.output.frame_interval,
            reports,
        )
        .with_monitors(monitors, densities))
    }
}
