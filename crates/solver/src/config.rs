//! What a solver is built from: materials, contact parameters, run control.
//!
//! Phases are numbered from 1 as in the particle table: `phases[k]` describes phase `k + 1`.
//! Contact parameters are given per phase pair and per phase–wall, with a default for each,
//! and are resolved once at setup into a table the hot loop reads (no mixing while stepping).

use polydem_core::{MeshData, Vec3};

use crate::outlet::OutletConfig;

/// One solids phase.
#[derive(Debug, Clone, PartialEq)]
pub struct PhaseMaterial {
    /// Particle density, kg/m³.
    pub density: f64,
    /// Young's modulus, Pa (Hertz–Mindlin only).
    pub young_modulus: Option<f64>,
    /// Poisson ratio, in (−1, 0.5] (Hertz–Mindlin only).
    pub poisson_ratio: Option<f64>,
    /// MFiX's `D_P0`, m: the nominal diameter whose mass MFiX uses for damping. Needed only
    /// with `damping = "mfix"`.
    pub reference_diameter: Option<f64>,
    /// Smallest diameter this phase may bring later (an inlet's PSD minimum), m. The time
    /// step is sized for it from the start, so it never has to shrink mid-run.
    pub min_diameter: Option<f64>,
}

impl PhaseMaterial {
    /// A phase of density `density` with nothing else set.
    pub fn new(density: f64) -> Self {
        Self {
            density,
            young_modulus: None,
            poisson_ratio: None,
            reference_diameter: None,
            min_diameter: None,
        }
    }
}

/// Contact parameters of one kind of pair (phase–phase or phase–wall).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interaction {
    /// Linear normal stiffness, N/m (MFiX `KN` / `KN_W`; `hooke` only).
    pub kn: f64,
    /// Tangential stiffness as a fraction of `kn` (MFiX `KT_FAC`, default 2/7; `hooke` only).
    pub kt_fac: f64,
    /// Normal coefficient of restitution, in [0, 1].
    pub restitution: f64,
    /// Tangential damping as a fraction of the normal damping (MFiX `DES_ETAT_FAC`, default 0.5).
    pub etat_fac: f64,
    /// Coulomb friction coefficient μ.
    pub friction: f64,
    /// Rolling resistance coefficient μ_r (dimensionless: the torque arm is μ_r·R*).
    pub rolling_friction: f64,
}

impl Default for Interaction {
    fn default() -> Self {
        Self {
            kn: 0.0,
            kt_fac: 2.0 / 7.0,
            restitution: 1.0,
            etat_fac: 0.5,
            friction: 0.0,
            rolling_friction: 0.0,
        }
    }
}

/// Which contact law, by keyword (see [`crate::contact::registry`]), and its parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactConfig {
    /// Normal part: `hooke` (linear spring–dashpot) or `hertz`.
    pub normal: String,
    /// Damping: `restitution` (per actual pair mass, every pair recovers its e), `mfix`
    /// (MFiX's nominal phase masses, `hooke` only) or `tsuji` (`hertz`; Tsuji form with the
    /// coefficient mapped so e is recovered). `restitution` with `hertz` means `tsuji`.
    pub damping: String,
    /// Tangential part: `none`, `linear_history` (k_t = kt_fac·k_n, constant) or `mindlin`
    /// (k_t = 8 G* √(R* δ)).
    pub tangential: String,
    /// Rolling resistance: `none`, `constant` (constant directional torque) or `epsd`.
    pub rolling: String,
    /// Parameters of every phase pair not listed in `pairs`.
    pub pair_default: Interaction,
    /// Per phase pair overrides: `(phase a, phase b, params)`, order of a and b irrelevant.
    pub pairs: Vec<(u32, u32, Interaction)>,
    /// Parameters of every phase–wall pair not listed in `walls`.
    pub wall_default: Interaction,
    /// Per phase–wall overrides.
    pub walls: Vec<(u32, Interaction)>,
    /// Wall Young's modulus, Pa (`hertz`); `None` is a rigid wall.
    pub wall_young_modulus: Option<f64>,
    /// Wall Poisson ratio (`hertz`).
    pub wall_poisson_ratio: Option<f64>,
}

impl ContactConfig {
    /// MFiX-style linear spring–dashpot with the same parameters for pairs and walls.
    pub fn lsd(kn: f64, restitution: f64, friction: f64) -> Self {
        let i = Interaction {
            kn,
            restitution,
            friction,
            ..Interaction::default()
        };
        Self {
            normal: "hooke".into(),
            damping: "restitution".into(),
            tangential: if friction > 0.0 {
                "linear_history".into()
            } else {
                "none".into()
            },
            rolling: "none".into(),
            pair_default: i,
            pairs: Vec::new(),
            wall_default: i,
            walls: Vec::new(),
            wall_young_modulus: None,
            wall_poisson_ratio: None,
        }
    }

    /// Hertz–Mindlin with the same restitution and friction for pairs and walls; the elastic
    /// constants come from the phases and `wall_young_modulus`/`wall_poisson_ratio`.
    pub fn hertz_mindlin(restitution: f64, friction: f64) -> Self {
        let i = Interaction {
            restitution,
            friction,
            ..Interaction::default()
        };
        Self {
            normal: "hertz".into(),
            damping: "tsuji".into(),
            tangential: if friction > 0.0 {
                "mindlin".into()
            } else {
                "none".into()
            },
            rolling: "none".into(),
            pair_default: i,
            pairs: Vec::new(),
            wall_default: i,
            walls: Vec::new(),
            wall_young_modulus: None,
            wall_poisson_ratio: None,
        }
    }
}

/// Time integration scheme.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IntegratorKind {
    /// Semi-implicit (symplectic) Euler, MFiX's `EULER`: v += a dt, then x += v dt.
    SymplecticEuler,
    /// Velocity Verlet (kick–drift–force–kick).
    VelocityVerlet,
}

impl IntegratorKind {
    /// Name, as in messages and summaries.
    pub fn name(self) -> &'static str {
        match self {
            IntegratorKind::SymplecticEuler => "symplectic_euler",
            IntegratorKind::VelocityVerlet => "velocity_verlet",
        }
    }
}

/// How the time step is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TimeStepRule {
    /// dt = (shortest collision time over the pairs that can occur) / factor.
    Auto {
        /// Divisor (MFiX `DTSOLID_FACTOR`, default 50).
        factor: f64,
    },
    /// A user time step: warned about above t_c/10, refused above the integrator's measured
    /// stability limit unless `force`.
    Fixed {
        /// The step, s.
        dt: f64,
        /// Run even above the stability limit.
        force: bool,
    },
}

/// Stability guard settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GuardConfig {
    /// Largest allowed overlap as a fraction of the smaller diameter of the pair (default 0.2).
    pub max_overlap_fraction: f64,
    /// Allowed growth of the total mechanical energy (kinetic + gravitational + elastic)
    /// beyond what inlets brought, as a fraction of the energy scale (default 0.1). The scale
    /// is the largest of: kinetic energy in the walls' frame (with no walls, the centre-of-mass
    /// frame) plus elastic energy seen
    /// so far, the energy of every particle falling one diameter, what inlets brought.
    pub energy_tolerance: f64,
    /// Check overlap and energy every this many steps (NaN is checked every step; default 25,
    /// half a collision time at the default dt: a blow-up needs several). Never less often
    /// than twice per shortest collision time: at dt = t_c/10 the solver also checks every 5
    /// steps, at t_c/2 every step — those extra checks test the overlap always and the energy
    /// only between contacts (elastic energy under 0.1 % of the scale), where a rebound
    /// that gained energy shows it and no in-contact oscillation can be mistaken for one.
    pub check_interval: u64,
}

impl Default for GuardConfig {
    fn default() -> Self {
        Self {
            max_overlap_fraction: 0.2,
            energy_tolerance: 0.1,
            check_interval: 25,
        }
    }
}

/// A plane wall: the half-space the particles live in is `(x − point)·normal ≥ 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneWall {
    /// A point on the plane, m.
    pub point: Vec3,
    /// Normal pointing into the particles' side (normalised by the solver).
    pub normal: Vec3,
}

/// A triangle-mesh wall.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshWallConfig {
    /// The triangles (counter-clockwise seen from the particles' side when `one_sided`).
    pub mesh: MeshData,
    /// Particles live on the side the normals point to; a centre found behind a face is
    /// pushed back out along the face normal (no leak through thin contacts). `false` makes
    /// both sides solid (a baffle).
    pub one_sided: bool,
}

/// A box with periodic axes: the serial domain's configuration ([`SolverConfig::periodic`];
/// [`crate::PeriodicDomain`] runs it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeriodicBox {
    /// Low corner, m.
    pub lo: Vec3,
    /// High corner, m.
    pub hi: Vec3,
    /// Which axes are periodic (at least one).
    pub periodic: [bool; 3],
    /// Largest diameter the run can hold (inlets and distributions included), m; the ghost
    /// width is this (or the largest present, if bigger) plus the skin. `None`: the largest
    /// present.
    pub max_diameter: Option<f64>,
}

/// Which contact kernel the pair pass uses. Every kernel gives bit-identical results (the
/// vectorised ones perform the scalar kernel's operations in its order on each lane); they
/// differ in speed only.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum KernelChoice {
    /// The widest this CPU supports (AVX-512, then AVX2, else scalar), unless the
    /// environment variable `POLYDEM_KERNEL` names one (`scalar`, `avx2`, `avx512`, `auto`).
    #[default]
    Auto,
    /// The scalar kernel (the oracle the others are tested against).
    Scalar,
    /// 4 lanes of f64 (x86-64-v3: AVX2); an error on a CPU without it.
    Avx2,
    /// 8 lanes of f64 (x86-64-v4: AVX-512); an error on a CPU without it.
    Avx512,
}

impl KernelChoice {
    /// The keyword (`auto`, `scalar`, `avx2`, `avx512`).
    pub fn name(self) -> &'static str {
        match self {
            KernelChoice::Auto => "auto",
            KernelChoice::Scalar => "scalar",
            KernelChoice::Avx2 => "avx2",
            KernelChoice::Avx512 => "avx512",
        }
    }

    /// Parse a keyword.
    pub fn from_name(s: &str) -> Option<Self> {
        [Self::Auto, Self::Scalar, Self::Avx2, Self::Avx512]
            .into_iter()
            .find(|k| k.name() == s)
    }

    /// The kernels this CPU can run, scalar first.
    pub fn available() -> Vec<KernelChoice> {
        let mut v = vec![KernelChoice::Scalar];
        #[cfg(target_arch = "x86_64")]
        {
            if pulp::x86::V3::try_new().is_some() {
                v.push(KernelChoice::Avx2);
            }
            if pulp::x86::V4::try_new().is_some() {
                v.push(KernelChoice::Avx512);
            }
        }
        v
    }
}

/// Everything a solver is built from besides the particles.
#[derive(Debug, Clone, PartialEq)]
pub struct SolverConfig {
    /// Phases 1..=N.
    pub phases: Vec<PhaseMaterial>,
    /// Contact law and parameters.
    pub contact: ContactConfig,
    /// Gravity, m/s².
    pub gravity: Vec3,
    /// Integrator.
    pub integrator: IntegratorKind,
    /// Time step rule.
    pub time_step: TimeStepRule,
    /// Impact speed used for the Hertz collision time, m/s (default: 2·max(1, fastest particle),
    /// a head-on meeting of two of the fastest).
    pub hertz_reference_speed: Option<f64>,
    /// Verlet skin, m (default 0.2 × the smallest diameter that can occur).
    pub skin: Option<f64>,
    /// Number of threads of the solver's own pool (1 = no pool).
    pub threads: usize,
    /// Steps between spatial sorts of the particles (0 = never, the default): when the solver
    /// is built, and then at the first neighbour rebuild of a step that many steps after the
    /// last sort, the particles are renumbered in cell order, so neighbours in space are
    /// neighbours in memory. The solver's index order then differs from the input's and
    /// changes at those rebuilds (ids do not); without it indices stay as given. Particles
    /// added by [`crate::Solver::add_particles`] always come last until the next step. The
    /// results per id are the same bits whatever the index order (pairs, sums and springs
    /// follow the ids).
    pub sort_every: u64,
    /// Which contact kernel runs the pair pass (all give the same bits).
    pub kernel: KernelChoice,
    /// Stability guard.
    pub guard: GuardConfig,
    /// A periodic box (None: open space): particles live in it, periodic along the axes it
    /// names; planes must be parallel to those axes and meshes inside the box.
    pub periodic: Option<PeriodicBox>,
    /// Plane walls.
    pub planes: Vec<PlaneWall>,
    /// Triangle-mesh walls.
    pub meshes: Vec<MeshWallConfig>,
    /// Outlets: regions that remove the particles reaching them.
    pub outlets: Vec<OutletConfig>,
}

impl SolverConfig {
    /// A configuration with the given phases and contact law: zero gravity, symplectic
    /// Euler, automatic dt (factor 50), one thread, no walls.
    pub fn new(phases: Vec<PhaseMaterial>, contact: ContactConfig) -> Self {
        Self {
            phases,
            contact,
            gravity: Vec3::zeros(),
            integrator: IntegratorKind::SymplecticEuler,
            time_step: TimeStepRule::Auto { factor: 50.0 },
            hertz_reference_speed: None,
            skin: None,
            threads: 1,
            sort_every: 0,
            kernel: KernelChoice::Auto,
            guard: GuardConfig::default(),
            periodic: None,
            planes: Vec::new(),
            meshes: Vec::new(),
            outlets: Vec::new(),
        }
    }
}
