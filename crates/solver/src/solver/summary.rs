//! What the solver tells its caller: warnings, the active model and what it leaves out.

/// Something the solver wants the caller to know, without stopping.
#[derive(Debug, Clone, PartialEq)]
pub enum SolverWarning {
    /// A user time step above a tenth of the shortest collision time.
    LargeTimeStep {
        /// The step, s.
        dt: f64,
        /// Shortest collision time, s.
        t_c: f64,
    },
    /// A user time step above the stability limit, run anyway because it was forced.
    ForcedTimeStep {
        /// The step, s.
        dt: f64,
        /// Shortest collision time, s.
        t_c: f64,
    },
    /// Smaller particles arrived than the automatic time step was sized for; it shrank.
    TimeStepReduced {
        /// Old step, s.
        old: f64,
        /// New step, s.
        new: f64,
    },
}

impl std::fmt::Display for SolverWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SolverWarning::LargeTimeStep { dt, t_c } => {
                write!(
                    f,
                    "time step {dt:e} s is above t_c/10 ({:e} s): contacts are poorly resolved",
                    t_c / 10.0
                )
            }
            SolverWarning::ForcedTimeStep { dt, t_c } => {
                write!(
                    f,
                    "time step {dt:e} s is above the stability limit for t_c = {t_c:e} s; forced"
                )
            }
            SolverWarning::TimeStepReduced { old, new } => write!(
                f,
                "smaller particles arrived: time step reduced from {old:e} s to {new:e} s (declare the phase's \
                 min_diameter to size it from the start)"
            ),
        }
    }
}

/// A part of the model the solver leaves out of a run because the scene's parameters make it
/// do nothing; its `Display` is the reason as the log prints it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LeftOut {
    /// Tangential springs: every friction coefficient is 0.
    TangentialSprings,
    /// Rolling resistance: every rolling coefficient is 0.
    RollingResistance,
    /// Rotation: with neither friction nor rolling resistance no torque can arise.
    Rotation,
    /// Cohesion: every parameter of the chosen cohesion is 0.
    Cohesion,
}

impl std::fmt::Display for LeftOut {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            LeftOut::TangentialSprings => "tangential springs (every friction coefficient is 0)",
            LeftOut::RollingResistance => "rolling resistance (every rolling coefficient is 0)",
            LeftOut::Rotation => "rotation (no torque can arise)",
            LeftOut::Cohesion => "cohesion (every cohesion parameter is 0)",
        })
    }
}

/// Which parts of the model are active, for logs.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelSummary {
    /// Normal model keyword.
    pub normal: &'static str,
    /// Damping keyword.
    pub damping: &'static str,
    /// Tangential keyword actually used (`none` when every μ is 0).
    pub tangential: &'static str,
    /// Rolling keyword actually used.
    pub rolling: &'static str,
    /// Whether rotation is integrated.
    pub rotation: bool,
    /// Whether per-contact springs are kept.
    pub contact_history: bool,
    /// Integrator name.
    pub integrator: &'static str,
    /// Number of plane walls.
    pub planes: usize,
    /// Number of mesh walls and their triangles in total.
    pub meshes: usize,
    /// Total triangles over all meshes.
    pub mesh_triangles: usize,
    /// Walls that move or whose surface moves (prescribed motion).
    pub moving_walls: usize,
    /// Threads of the solver's pool.
    pub threads: usize,
    /// The contact kernel in use (`scalar`, `avx2 (4 lanes)`, `avx512 (8 lanes)`).
    pub kernel: &'static str,
    /// Verlet skin, m.
    pub skin: f64,
    /// Cohesion keyword (`none` when off).
    pub cohesion: &'static str,
    /// How far apart the cohesion still acts (the lists' extra reach), m.
    pub cohesion_reach: f64,
    /// What was left out, and why (in the order the solver decided).
    pub left_out: Vec<LeftOut>,
}

impl std::fmt::Display for ModelSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "contact {}/{} + {} + rolling {}; rotation {}; history {}; {}; {} planes, {} meshes ({} triangles); {} threads; kernel {}; skin {:e} m",
            self.normal,
            self.damping,
            self.tangential,
            self.rolling,
            if self.rotation { "on" } else { "off" },
            if self.contact_history { "on" } else { "off" },
            self.integrator,
            self.planes,
            self.meshes,
            self.mesh_triangles,
            self.threads,
            self.kernel,
            self.skin
        )?;
        if self.moving_walls > 0 {
            write!(
                f,
                "; {} moving walls (energy guard off: they work on the particles)",
                self.moving_walls
            )?;
        }
        if self.cohesion != "none" {
            write!(
                f,
                "; cohesion {} (reach {:e} m; energy guard off: its work is not in the budget)",
                self.cohesion, self.cohesion_reach
            )?;
        }
        for l in &self.left_out {
            write!(f, "; left out: {l}")?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn left_out_reasons_print_in_the_summary_as_the_log_shows_them() {
        let s = ModelSummary {
            normal: "hooke",
            damping: "mfix",
            tangential: "none",
            rolling: "none",
            rotation: false,
            contact_history: false,
            integrator: "symplectic_euler",
            planes: 1,
            meshes: 0,
            mesh_triangles: 0,
            moving_walls: 0,
            threads: 1,
            kernel: "scalar",
            skin: 4e-4,
            cohesion: "none",
            cohesion_reach: 0.0,
            left_out: vec![
                LeftOut::TangentialSprings,
                LeftOut::RollingResistance,
                LeftOut::Rotation,
            ],
        };
        assert_eq!(
            s.to_string(),
            "contact hooke/mfix + none + rolling none; rotation off; history off; symplectic_euler; \
             1 planes, 0 meshes (0 triangles); 1 threads; kernel scalar; skin 4e-4 m; \
             left out: tangential springs (every friction coefficient is 0); \
             left out: rolling resistance (every rolling coefficient is 0); \
             left out: rotation (no torque can arise)"
        );
    }
}
