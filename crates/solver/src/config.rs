//! What a solver is built from: materials, contact parameters, run control.
//!
//! Phases are numbered from 1 as in the particle table: `phases[k]` describes phase `k + 1`.
//! Contact parameters are given per phase pair and per phase–wall, with a default for each,
//! and are resolved once at setup into a table the hot loop reads (no mixing while stepping).

use polydem_core::{MeshData, Vec3};

use crate::contact::registry::{ContactSpec, NormalKind, TangentialKind};
use crate::contact::{CohesionModel, RollingModel};
use crate::motion::{MotionChain, SurfaceVelocity};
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

/// The contact parameters, each spelled once: its doc, its name, its default and its rule.
///
/// Every struct and check that lists the parameters is generated from this list: the
/// solver's [`Interaction`] (its fields, its `Default`, [`Interaction::fields`], which the
/// solver's check walks), and the scene's `Params`, `PairOverride` and `PhaseWallOverride`
/// (their fields, applying them over a default, the scene's range checks). The list calls
/// the macro it is given with its entries,
/// `/// doc` `name: default VALUE, rule RULE;` (RULE a [`ParamRule`]), so a crate generates its
/// own struct with `polydem_solver::contact_parameters!(its_macro)`.
///
/// Adding a contact parameter: one entry here, and its use in the law (its field in
/// `contact::PairParams` and `LaneParams`, resolved in `params.rs`, read in the law's file).
#[macro_export]
macro_rules! contact_parameters {
    ($generate:ident) => {
        $generate! {
            /// Linear normal stiffness, N/m (MFiX `KN` / `KN_W`; `hooke` only).
            kn: default 0.0, rule $crate::config::ParamRule::HookeStiffness;
            /// Tangential stiffness as a fraction of `kn` (MFiX `KT_FAC`, default 2/7; `hooke` only).
            kt_fac: default 2.0 / 7.0, rule $crate::config::ParamRule::Fraction;
            /// Normal coefficient of restitution, in [0, 1].
            restitution: default 1.0, rule $crate::config::ParamRule::Fraction;
            /// Tangential damping as a fraction of the normal damping (MFiX `DES_ETAT_FAC`, default 0.5).
            etat_fac: default 0.5, rule $crate::config::ParamRule::Fraction;
            /// Coulomb friction coefficient μ.
            friction: default 0.0, rule $crate::config::ParamRule::NonNegative;
            /// Rolling resistance coefficient μ_r (dimensionless: the torque arm is μ_r·R*).
            rolling_friction: default 0.0, rule $crate::config::ParamRule::NonNegative;
            /// Hamaker constant A, J (MFiX `HAMAKER_CONSTANT` / `WALL_HAMAKER_CONSTANT`; `vdw` cohesion).
            hamaker_constant: default 0.0, rule $crate::config::ParamRule::Vdw;
            /// Inner cutoff D₀ of the van der Waals force, m: the plateau below it (MFiX `VDW_INNER_CUTOFF`; `vdw`).
            vdw_inner_cutoff: default 0.0, rule $crate::config::ParamRule::Vdw;
            /// Outer cutoff of the van der Waals force, m: none beyond it (MFiX `VDW_OUTER_CUTOFF`; `vdw`).
            vdw_outer_cutoff: default 0.0, rule $crate::config::ParamRule::Vdw;
            /// Asperity radius of the van der Waals force, m (MFiX `ASPERITIES`; `vdw`).
            asperities: default 0.0, rule $crate::config::ParamRule::Vdw;
            /// Cohesion energy density k, J/m³ (LIGGGHTS `cohesionEnergyDensity`; `sjkr`, `sjkr2`).
            cohesion_energy_density: default 0.0, rule $crate::config::ParamRule::Sjkr;
            /// Work of adhesion w, J/m² (twice LAMMPS' surface energy γ; `dmt`, `jkr`).
            work_of_adhesion: default 0.0, rule $crate::config::ParamRule::Adhesion;
        }
    };
}

/// The values a contact parameter may take: one rule, checked by the scene on what a file
/// gives (naming the scene's key) and by the solver on a [`ContactConfig`] built by hand.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParamRule {
    /// A stiffness > 0 N/m, used by the `hooke` normal model only.
    HookeStiffness,
    /// A fraction in [0, 1].
    Fraction,
    /// A coefficient ≥ 0.
    NonNegative,
    /// A parameter ≥ 0 of the `vdw` cohesion only.
    Vdw,
    /// A parameter ≥ 0 of the `sjkr` and `sjkr2` cohesions only.
    Sjkr,
    /// A parameter ≥ 0 of the `dmt` and `jkr` cohesions only.
    Adhesion,
}

impl ParamRule {
    /// Why a value of this rule is refused under the law `law`, or `None` where the law uses
    /// it.
    pub fn unused_by(self, law: &ContactSpec) -> Option<&'static str> {
        match self {
            ParamRule::HookeStiffness
                if !matches!(law.normal, NormalKind::Hooke | NormalKind::HookeMfix) =>
            {
                Some(
                    "applies to normal = \"hooke\" only (hertz takes its stiffness from young_modulus and poisson_ratio)",
                )
            }
            ParamRule::Vdw if law.cohesion != CohesionModel::Vdw => {
                Some("applies to cohesion = \"vdw\" only")
            }
            ParamRule::Sjkr
                if !matches!(law.cohesion, CohesionModel::Sjkr | CohesionModel::Sjkr2) =>
            {
                Some("applies to cohesion = \"sjkr\" or \"sjkr2\" only")
            }
            ParamRule::Adhesion
                if !matches!(law.cohesion, CohesionModel::Dmt | CohesionModel::Jkr) =>
            {
                Some("applies to cohesion = \"dmt\" or \"jkr\" only")
            }
            _ => None,
        }
    }

    /// What is wrong with `v` (NaN included), or `None`.
    pub fn problem(self, v: f64) -> Option<String> {
        match self {
            ParamRule::HookeStiffness => {
                (!(v.is_finite() && v > 0.0)).then(|| format!("must be > 0 N/m (got {v})"))
            }
            ParamRule::Fraction => {
                (!(0.0..=1.0).contains(&v)).then(|| format!("must be in [0, 1] (got {v})"))
            }
            ParamRule::NonNegative | ParamRule::Vdw | ParamRule::Sjkr | ParamRule::Adhesion => {
                (!(v >= 0.0)).then(|| format!("must be ≥ 0 (got {v})"))
            }
        }
    }
}

/// [`Interaction`] and its field walk from the list of [`contact_parameters!`].
macro_rules! interaction {
    ($( $(#[$doc:meta])* $name:ident: default $default:expr, rule $rule:expr; )*) => {
        /// The number of contact parameters.
        pub const CONTACT_PARAMETERS: usize = [$(stringify!($name)),*].len();

        /// Contact parameters of one kind of pair (phase–phase or phase–wall); the fields are
        /// those of [`contact_parameters!`].
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct Interaction {
            $( $(#[$doc])* pub $name: f64, )*
        }

        impl Default for Interaction {
            fn default() -> Self {
                Self { $( $name: $default, )* }
            }
        }

        impl Interaction {
            /// Each parameter's name, value and rule, in the list's order.
            pub fn fields(&self) -> [(&'static str, f64, ParamRule); CONTACT_PARAMETERS] {
                [$( (stringify!($name), self.$name, $rule), )*]
            }
        }
    };
}

contact_parameters!(interaction);

/// Which contact law (the registry's typed choice, [`crate::contact::registry`]) and its
/// parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactConfig {
    /// The law: normal part with its damping (`hooke` with damping per actual pair mass or
    /// MFiX's nominal phase masses; `hertz` with Tsuji's damping mapped so e is recovered),
    /// tangential part (`none`, `linear_history`: k_t = kt_fac·k_n, constant; `mindlin`:
    /// k_t = 8 G* √(R* δ), `hertz` only) and rolling resistance (`none`, `constant`, `epsd`).
    /// [`ContactSpec::from_keywords`] reads it from keywords.
    pub spec: ContactSpec,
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
            spec: ContactSpec {
                normal: NormalKind::Hooke,
                tangential: if friction > 0.0 {
                    TangentialKind::LinearHistory
                } else {
                    TangentialKind::None
                },
                rolling: RollingModel::None,
                cohesion: CohesionModel::None,
            },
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
            spec: ContactSpec {
                normal: NormalKind::Hertz,
                tangential: if friction > 0.0 {
                    TangentialKind::Mindlin
                } else {
                    TangentialKind::None
                },
                rolling: RollingModel::None,
                cohesion: CohesionModel::None,
            },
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

/// Which of the guard's limits a trip exceeded ([`crate::SolverError::Unstable`]): the
/// scene key and the CLI flag that set it are named by the layers above.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GuardLimit {
    /// [`GuardConfig::max_overlap_fraction`].
    MaxOverlap,
    /// [`GuardConfig::energy_tolerance`].
    EnergyTolerance,
}

/// The largest overlap the guard's checks saw, as a fraction of the smaller diameter of the
/// pair (of the particle's for a wall), with when it was seen.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct OverlapPeak {
    /// The largest overlap / smaller diameter (0 before any contact).
    pub ratio: f64,
    /// The step of the check that saw it.
    pub step: u64,
    /// The time of that check, s.
    pub time: f64,
}

/// The largest overlaps of a run at the guard's checks (every [`GuardConfig::check_interval`]
/// steps or more often, see there), over every rank: between particles and against walls.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct OverlapPeaks {
    /// Particle–particle.
    pub pair: OverlapPeak,
    /// Particle–wall.
    pub wall: OverlapPeak,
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
    /// Prescribed motions and surface velocities of walls (at most one entry per wall; a
    /// wall without one stays where it is given, with a surface at rest).
    pub wall_motion: Vec<WallMotion>,
    /// Rigid particle groups: phases whose particles move as one body with a prescribed
    /// motion (at most one entry per phase).
    pub rigid: Vec<RigidGroup>,
    /// Outlets: regions that remove the particles reaching them.
    pub outlets: Vec<OutletConfig>,
}

/// A phase whose particles move as one rigid body with a prescribed motion (MFiX's
/// `des_rigid_motion(m)`, LIGGGHTS' `fix move` on a group of particles: a screw or a stirrer
/// built from spheres).
///
/// The phase's particles given to [`crate::Solver::new`] are the group's reference geometry
/// (its pose at rest, the identity, as a wall's configured geometry): at time t each is at
/// `motion.pose(t)` of its given position, moving with the motion's velocity field there and
/// spinning with its angular velocity. They push the other particles and are pushed by
/// nothing (a driven body: infinite mass, so a contact's effective mass is the free
/// particle's); they do not touch walls or each other. A contact uses the pair parameters of
/// the two phases and the geometry of two spheres. The group is a wall object of the solver
/// (numbered after the planes and meshes, in the order of this list): its load is reported
/// as a moving wall's ([`crate::Solver::wall_loads`]), and the frames carry its particles
/// where the motion puts them.
#[derive(Debug, Clone, PartialEq)]
pub struct RigidGroup {
    /// The phase (1-based).
    pub phase: u32,
    /// The motions, composed in order (empty: the group stays where it is given).
    pub motion: MotionChain,
    /// The point the reported torque on the group is taken about, m (lab frame).
    pub torque_center: Vec3,
}

/// Which wall a [`WallMotion`] moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WallRef {
    /// `planes[k]`.
    Plane(usize),
    /// `meshes[k]`.
    Mesh(usize),
}

/// How one wall moves: its geometry follows `motion` (pose a closed-form function of time;
/// the wall's configured geometry is its pose at rest, the identity), and its surface may
/// move along itself without moving the geometry (`surface`: a belt, a drum shell).
#[derive(Debug, Clone, PartialEq)]
pub struct WallMotion {
    /// The wall.
    pub wall: WallRef,
    /// The motions, composed in order (empty: the geometry stays).
    pub motion: MotionChain,
    /// The surface's own velocity field (its tangential part enters the contacts).
    pub surface: Option<SurfaceVelocity>,
    /// The point the reported torque on the wall is taken about, m (lab frame).
    pub torque_center: Vec3,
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
            wall_motion: Vec::new(),
            rigid: Vec::new(),
            outlets: Vec::new(),
        }
    }
}
