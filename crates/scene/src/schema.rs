//! The scene file as written (TOML), before validation. Every table denies unknown keys;
//! keyword values are closed enums, so a typo is an error naming the allowed values.
//!
//! ```toml
//! title = "…"
//! gravity = [0.0, -9.80665, 0.0]
//! [domain]            lo = [x, y, z], hi = [x, y, z]                        (m),
//!                     periodic = ["x", "y"] (axes whose faces are periodic; default none)
//! [geometry]          stl = "path" (relative to the scene file) | hopper = "mfix_tutorial";
//!                     one_sided = true; contain = true (count particles outside as leaks)
//! [[geometry.plane]]  name, point, normal (into the particles' side)
//! [[phase]]           id (1, 2, … in order), density, psd = "normal:mean=…", reference_diameter,
//!                     young_modulus, poisson_ratio
//! [contact]           normal = hooke|hertz, damping = restitution|mfix|tsuji,
//!                     tangential = none|linear_history|mindlin (default: by friction),
//!                     rolling = none|constant|epsd, wall_young_modulus, wall_poisson_ratio,
//!                     cohesion = none|vdw|sjkr|sjkr2|dmt|jkr
//! [contact.particles] the contact parameters, as polydem_solver::contact_parameters! lists
//!                     them (kn, restitution, friction, …)
//! [contact.wall]      the same for every phase–wall pair (default: as particles)
//! [[contact.pair]]    phases = [a, b] and any of the contact parameters
//! [[contact.phase_wall]] phase = m and any of the contact parameters
//! [[init]]            phase, lattice = hex|cubic, spacing, space_factor, randomness,
//!                     rand_factor, fill = bottom_up|spread, solids_fraction | count | mass,
//!                     box = [xlo, ylo, zlo, xhi, yhi, zhi] (default: the domain),
//!                     inside_geometry = true, wall_clearance, region_volume, velocity,
//!                     granular_temperature (m²/s²)
//! [[inlet]]           phase, shape = circle|rectangle, center, normal (into the domain),
//!                     radius | size = [a, b] + u_axis, velocity,
//!                     solids_fraction | volume_rate | mass_rate, start, end, area, attempts
//! [[outlet]]          name, shape = plane|box, point + normal (plane: the side the normal
//!                     points away from is outside) | box = [xlo, ylo, zlo, xhi, yhi, zhi]
//! [[monitor]]         name (file <name>.csv), kind = sum|min|max|average|stdev|
//!                     mass_average|volume_average|flow|mass_flow|volume_flow (MFiX 101…110),
//!                     box = [xlo, ylo, zlo, xhi, yhi, zhi] (flow kinds: one side flat, the
//!                     plane), interval (s), phases (default all), variables
//! [output]            frame_interval, hist_bins, checkpoint_interval
//! [run]               end_time, dt | dt_factor, force_dt, integrator, threads, seed, skin
//! ```

use polydem_solver::Interaction;
use polydem_solver::config::ParamRule;
use serde::{Deserialize, Serialize};

pub use crate::motion::{InterpKw, MotionKw, SignalKw, SurfaceKw, TableKw};

/// The whole file.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// A title for logs and recordings.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub title: Option<String>,
    /// Gravity, m/s².
    pub gravity: [f64; 3],
    /// The domain box: particles outside it are errors at the start.
    pub domain: Domain,
    /// Walls.
    #[serde(default)]
    pub geometry: Geometry,
    /// Phases, `id` 1, 2, … in order.
    #[serde(rename = "phase")]
    pub phases: Vec<Phase>,
    /// Contact law and parameters.
    pub contact: Contact,
    /// Initial lattice regions (replaced by `dem-run --init`).
    #[serde(default, rename = "init", skip_serializing_if = "Vec::is_empty")]
    pub inits: Vec<Init>,
    /// Mass inlets.
    #[serde(default, rename = "inlet", skip_serializing_if = "Vec::is_empty")]
    pub inlets: Vec<InletSpec>,
    /// Outlets.
    #[serde(default, rename = "outlet", skip_serializing_if = "Vec::is_empty")]
    pub outlets: Vec<OutletSpec>,
    /// Particle monitors.
    #[serde(default, rename = "monitor", skip_serializing_if = "Vec::is_empty")]
    pub monitors: Vec<MonitorSpec>,
    /// Outputs.
    pub output: Output,
    /// Run control.
    pub run: Run,
}

/// Outlet shapes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum OutletShapeKw {
    /// A plane (`point`, `normal` into the domain): centres behind it have left.
    Plane,
    /// A box (`box`): centres inside it have left.
    Box,
}

/// `[[outlet]]`: particles whose centre reaches it leave the run.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct OutletSpec {
    /// Name for the log and the summary (default `outlet <k>`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Its shape.
    pub shape: OutletShapeKw,
    /// Plane: a point on it, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub point: Option<[f64; 3]>,
    /// Plane: its normal, pointing into the domain.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub normal: Option<[f64; 3]>,
    /// Box: `[xlo, ylo, zlo, xhi, yhi, zhi]`, m.
    #[serde(default, rename = "box", skip_serializing_if = "Option::is_none")]
    pub region_box: Option<[f64; 6]>,
}

/// What a monitor computes (MFiX's DEM monitor types 101…110).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MonitorKind {
    /// 101: Σ of each variable over the particles in the box.
    Sum,
    /// 102: minimum.
    Min,
    /// 103: maximum.
    Max,
    /// 104: arithmetic mean.
    Average,
    /// 105: standard deviation (population, as MFiX).
    Stdev,
    /// 106: mass-weighted mean.
    MassAverage,
    /// 107: volume-weighted mean.
    VolumeAverage,
    /// 108: flow through the plane: Σ var·v_n/(2r) over the particles within 2r of the
    /// plane (shifted by r), the larger in magnitude of the two sides (so `pmass` gives
    /// kg/s, `pcount` particles/s; positive along the axis).
    Flow,
    /// 109: the same with each particle weighted by its mass.
    MassFlow,
    /// 110: the same with each particle weighted by its volume.
    VolumeFlow,
    /// Not an MFiX type: the load of the particles on a moving wall (`wall`: its name), its
    /// force, torque and power (variables `force_x` … `torque_z`, `power`), summed exactly.
    Wall,
}

impl MonitorKind {
    /// MFiX's `monitor_type` number (0 for a wall's load, which MFiX does not monitor).
    pub fn mfix_type(self) -> u32 {
        match self {
            MonitorKind::Sum => 101,
            MonitorKind::Min => 102,
            MonitorKind::Max => 103,
            MonitorKind::Average => 104,
            MonitorKind::Stdev => 105,
            MonitorKind::MassAverage => 106,
            MonitorKind::VolumeAverage => 107,
            MonitorKind::Flow => 108,
            MonitorKind::MassFlow => 109,
            MonitorKind::VolumeFlow => 110,
            MonitorKind::Wall => 0,
        }
    }

    /// The kind of MFiX's `monitor_type` number, if it is a particle monitor.
    pub fn from_mfix(t: u32) -> Option<MonitorKind> {
        Some(match t {
            101 => MonitorKind::Sum,
            102 => MonitorKind::Min,
            103 => MonitorKind::Max,
            104 => MonitorKind::Average,
            105 => MonitorKind::Stdev,
            106 => MonitorKind::MassAverage,
            107 => MonitorKind::VolumeAverage,
            108 => MonitorKind::Flow,
            109 => MonitorKind::MassFlow,
            110 => MonitorKind::VolumeFlow,
            _ => return None,
        })
    }

    /// Whether it measures a flow through a plane.
    pub fn is_flow(self) -> bool {
        matches!(
            self,
            MonitorKind::Flow | MonitorKind::MassFlow | MonitorKind::VolumeFlow
        )
    }
}

/// `[[monitor]]`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MonitorSpec {
    /// Name: the CSV is `<name>.csv`, the recording's scalars `monitors/<name>/<variable>`.
    pub name: String,
    /// What it computes.
    pub kind: MonitorKind,
    /// The region `[xlo, ylo, zlo, xhi, yhi, zhi]`, m (bounds included); for a flow, the
    /// plane: one axis with lo = hi, the other two bounding the patch; none for a wall's load.
    #[serde(rename = "box", default = "no_box", skip_serializing_if = "is_no_box")]
    pub region_box: [f64; 6],
    /// For `kind = "wall"`: the moving wall's name (a plane's `name`, else `plane_<k>`; the
    /// `[geometry]` mesh's STL stem, or `hopper`; a `[[geometry.mesh]]`'s `name`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wall: Option<String>,
    /// Simulated time between samples, s (the first at the start).
    pub interval: f64,
    /// Phases counted (default: all).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub phases: Vec<u32>,
    /// Variables, MFiX's names: `pmass`, `pcount`, `pvol`, `r_p`, `ro_p`, `vel_x`, `vel_y`,
    /// `vel_z`, `pos_x`, `pos_y`, `pos_z`, `rot_x`, `rot_y`, `rot_z`.
    pub variables: Vec<String>,
}

/// The box of a monitor that has none (a wall's load): every bound +∞ (not NaN, so a scene
/// still equals itself). A region or flow monitor without a box is refused as not finite.
pub(crate) fn no_box() -> [f64; 6] {
    [f64::INFINITY; 6]
}

pub(crate) fn is_no_box(b: &[f64; 6]) -> bool {
    b.iter().all(|x| *x == f64::INFINITY)
}

/// `[domain]`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Domain {
    /// Low corner, m.
    pub lo: [f64; 3],
    /// High corner, m.
    pub hi: [f64; 3],
    /// Periodic axes: a particle leaving through one of their faces comes back through the
    /// other, and contacts act across them.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub periodic: Vec<Axis>,
}

/// An axis of the domain.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    /// x.
    X,
    /// y.
    Y,
    /// z.
    Z,
}

impl Axis {
    /// 0, 1 or 2.
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }
}

/// `[geometry]`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Geometry {
    /// An STL file, relative to the scene file's folder.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stl: Option<String>,
    /// A procedural shape instead of an STL: `mfix_tutorial` (the MFiX hopper).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hopper: Option<HopperKind>,
    /// Particles live on the side the mesh normals point to.
    #[serde(default = "yes")]
    pub one_sided: bool,
    /// The mesh's capped closure contains the particles: frames count those outside as leaks.
    #[serde(default = "yes")]
    pub contain: bool,
    /// Plane walls.
    #[serde(default, rename = "plane", skip_serializing_if = "Vec::is_empty")]
    pub planes: Vec<Plane>,
    /// The mesh's motions, composed in order (`crate::motion`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub motion: Vec<MotionKw>,
    /// The mesh's surface velocity (the geometry stays).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub surface: Option<SurfaceKw>,
    /// The point the mesh's torque is reported about, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_center: Option<[f64; 3]>,
    /// More mesh walls (`[[geometry.mesh]]`: paddles, belts, baffles), each its own STL,
    /// motion and surface; walls only (the `stl`/`hopper` mesh above is the one seeding and
    /// containment use).
    #[serde(default, rename = "mesh", skip_serializing_if = "Vec::is_empty")]
    pub meshes: Vec<ExtraMesh>,
}

/// `[[geometry.mesh]]`: one more mesh wall.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ExtraMesh {
    /// Name for logs, the recording (`world/geometry/<name>`) and its loads.
    pub name: String,
    /// The STL file, relative to the scene file's folder.
    pub stl: String,
    /// Particles live on the side the normals point to (`false`: both sides solid).
    #[serde(default = "yes")]
    pub one_sided: bool,
    /// Its motions, composed in order (`crate::motion`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub motion: Vec<MotionKw>,
    /// Its surface velocity (the geometry stays).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub surface: Option<SurfaceKw>,
    /// The point its torque is reported about, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_center: Option<[f64; 3]>,
}

impl Default for Geometry {
    fn default() -> Self {
        Geometry {
            stl: None,
            hopper: None,
            one_sided: true,
            contain: true,
            planes: Vec::new(),
            motion: Vec::new(),
            surface: None,
            torque_center: None,
            meshes: Vec::new(),
        }
    }
}

fn yes() -> bool {
    true
}

/// Procedural hoppers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum HopperKind {
    /// The MFiX tutorial hopper (`HopperParams::mfix_tutorial`).
    MfixTutorial,
}

/// `[[geometry.plane]]`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Plane {
    /// Name for logs.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// A point on the plane, m.
    pub point: [f64; 3],
    /// Normal into the particles' side.
    pub normal: [f64; 3],
    /// The plane's motions, composed in order (`crate::motion`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub motion: Vec<MotionKw>,
    /// The plane's surface velocity (the plane stays: a belt).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub surface: Option<SurfaceKw>,
    /// The point the plane's torque is reported about, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_center: Option<[f64; 3]>,
}

impl Plane {
    /// A plane at rest.
    pub fn at_rest(name: Option<String>, point: [f64; 3], normal: [f64; 3]) -> Self {
        Self {
            name,
            point,
            normal,
            motion: Vec::new(),
            surface: None,
            torque_center: None,
        }
    }
}

/// `[[phase]]`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Phase {
    /// 1-based index.
    pub id: u32,
    /// Density, kg/m³.
    pub density: f64,
    /// Size distribution, one-line form (`normal:mean=…,stdev=…,min=…,max=…`).
    pub psd: String,
    /// MFiX `D_P0`, m (needed with `damping = "mfix"`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference_diameter: Option<f64>,
    /// Young's modulus, Pa (Hertz).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub young_modulus: Option<f64>,
    /// Poisson ratio (Hertz).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub poisson_ratio: Option<f64>,
    /// Makes the phase a rigid particle group (MFiX's `des_rigid_motion`): its particles
    /// move as one body with these motions (the walls' `motion` syntax, composed in order;
    /// `[]`: held where given), push the others and are pushed by nothing.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rigid_motion: Option<Vec<MotionKw>>,
    /// The point the load on a rigid group is reported about, m (default: its first
    /// rotation's centre, else the origin).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rigid_torque_center: Option<[f64; 3]>,
}

/// Normal contact models.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum NormalKw {
    /// Linear spring–dashpot.
    Hooke,
    /// Hertz.
    Hertz,
}

/// Damping models.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DampingKw {
    /// Per actual pair mass: every pair recovers its restitution.
    Restitution,
    /// MFiX's nominal phase masses (D_P0).
    Mfix,
    /// Tsuji (Hertz).
    Tsuji,
}

/// Tangential models.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TangentialKw {
    /// No tangential force.
    None,
    /// Linear spring with Coulomb cap.
    LinearHistory,
    /// Mindlin.
    Mindlin,
}

/// Rolling models.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RollingKw {
    /// None.
    None,
    /// Constant directional torque.
    Constant,
    /// Elastic–plastic spring–dashpot.
    Epsd,
}

/// Cohesion models.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CohesionKw {
    /// None.
    #[default]
    None,
    /// MFiX's van der Waals (hamaker_constant, vdw_inner_cutoff, vdw_outer_cutoff, asperities).
    Vdw,
    /// LIGGGHTS' simplified JKR (cohesion_energy_density).
    Sjkr,
    /// LIGGGHTS' sjkr2 (cohesion_energy_density).
    Sjkr2,
    /// LAMMPS' DMT (work_of_adhesion; hertz).
    Dmt,
    /// LAMMPS' JKR (work_of_adhesion; hertz).
    Jkr,
}

impl CohesionKw {
    fn is_none(&self) -> bool {
        *self == CohesionKw::None
    }
}

/// `[contact]`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Contact {
    /// Normal model.
    pub normal: NormalKw,
    /// Damping model.
    #[serde(default = "default_damping")]
    pub damping: DampingKw,
    /// Tangential model (default: `linear_history` for `hooke`, `mindlin` for `hertz` when
    /// some friction is > 0, else `none`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tangential: Option<TangentialKw>,
    /// Rolling model.
    #[serde(default = "default_rolling")]
    pub rolling: RollingKw,
    /// Cohesion model (default none; its parameters are in the parameter tables).
    #[serde(default, skip_serializing_if = "CohesionKw::is_none")]
    pub cohesion: CohesionKw,
    /// Wall Young's modulus, Pa (Hertz).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wall_young_modulus: Option<f64>,
    /// Wall Poisson ratio (Hertz).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wall_poisson_ratio: Option<f64>,
    /// Every phase pair.
    pub particles: Params,
    /// Every phase–wall pair (default: as `particles`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wall: Option<Params>,
    /// Per pair overrides.
    #[serde(default, rename = "pair", skip_serializing_if = "Vec::is_empty")]
    pub pairs: Vec<PairOverride>,
    /// Per phase–wall overrides.
    #[serde(default, rename = "phase_wall", skip_serializing_if = "Vec::is_empty")]
    pub phase_walls: Vec<PhaseWallOverride>,
}

fn default_damping() -> DampingKw {
    DampingKw::Restitution
}
fn default_rolling() -> RollingKw {
    RollingKw::None
}

/// `Params`, `PairOverride` and `PhaseWallOverride` from the list of
/// [`polydem_solver::contact_parameters!`]: one optional field per parameter, written only
/// when given.
macro_rules! scene_parameters {
    ($( $(#[$doc:meta])* $name:ident: default $default:expr, rule $rule:expr; )*) => {
        /// Contact parameters (those of [`polydem_solver::contact_parameters!`]); missing ones
        /// take the solver's defaults (kt_fac 2/7, etat_fac 0.5, restitution 1, friction 0,
        /// rolling 0) or, in overrides, the table they override.
        #[derive(Debug, Clone, Copy, Default, PartialEq, Deserialize, Serialize)]
        #[serde(deny_unknown_fields)]
        pub struct Params {
            $(
                $(#[$doc])*
                #[serde(default, skip_serializing_if = "Option::is_none")]
                pub $name: Option<f64>,
            )*
        }

        /// `[[contact.pair]]`: the two phases and any parameter of [`Params`].
        #[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
        #[serde(deny_unknown_fields)]
        pub struct PairOverride {
            /// The two phases.
            pub phases: [u32; 2],
            $(
                $(#[$doc])*
                #[serde(default, skip_serializing_if = "Option::is_none")]
                pub $name: Option<f64>,
            )*
        }

        /// `[[contact.phase_wall]]`: the phase and any parameter of [`Params`].
        #[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
        #[serde(deny_unknown_fields)]
        pub struct PhaseWallOverride {
            /// The phase.
            pub phase: u32,
            $(
                $(#[$doc])*
                #[serde(default, skip_serializing_if = "Option::is_none")]
                pub $name: Option<f64>,
            )*
        }

        impl Params {
            /// Each parameter given: its name, value and rule, in the list's order.
            pub fn given(&self) -> impl Iterator<Item = (&'static str, f64, ParamRule)> {
                [$( (stringify!($name), self.$name, $rule), )*]
                    .into_iter()
                    .filter_map(|(name, v, rule)| v.map(|v| (name, v, rule)))
            }

            /// `base` with the parameters given here in place of its own.
            pub fn over(&self, base: Interaction) -> Interaction {
                Interaction {
                    $( $name: self.$name.unwrap_or(base.$name), )*
                }
            }
        }

        impl PairOverride {
            /// Parameters `p` for the pair `phases`.
            pub fn new(phases: [u32; 2], p: Params) -> Self {
                Self { phases, $( $name: p.$name, )* }
            }

            /// The parameters it gives.
            pub fn params(&self) -> Params {
                Params { $( $name: self.$name, )* }
            }
        }

        impl PhaseWallOverride {
            /// Parameters `p` for phase `phase` against the walls.
            pub fn new(phase: u32, p: Params) -> Self {
                Self { phase, $( $name: p.$name, )* }
            }

            /// The parameters it gives.
            pub fn params(&self) -> Params {
                Params { $( $name: self.$name, )* }
            }
        }
    };
}

polydem_solver::contact_parameters!(scene_parameters);

/// Lattices.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LatticeKw {
    /// Hexagonal close packed (MFiX HEXA).
    Hex,
    /// Cubic.
    Cubic,
}

/// Fill orders.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FillKw {
    /// Layer by layer against gravity (MFiX).
    BottomUp,
    /// Evenly over the region.
    Spread,
}

/// `[[init]]`: one phase seeded on a lattice.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Init {
    /// Phase.
    pub phase: u32,
    /// Lattice.
    #[serde(default = "default_lattice")]
    pub lattice: LatticeKw,
    /// Clearance, fraction of the largest diameter.
    #[serde(default = "default_spacing")]
    pub spacing: f64,
    /// Per-axis clearance factors.
    #[serde(default = "ones")]
    pub space_factor: [f64; 3],
    /// Randomness in [0, 1].
    #[serde(default)]
    pub randomness: f64,
    /// Per-axis randomness factors.
    #[serde(default = "ones")]
    pub rand_factor: [f64; 3],
    /// Fill order.
    #[serde(default = "default_fill")]
    pub fill: FillKw,
    /// Solids fraction of the region volume.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub solids_fraction: Option<f64>,
    /// Number of particles.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub count: Option<u64>,
    /// Total mass, kg.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass: Option<f64>,
    /// Region box `[xlo, ylo, zlo, xhi, yhi, zhi]`, m (default: the domain).
    #[serde(default, rename = "box", skip_serializing_if = "Option::is_none")]
    pub region_box: Option<[f64; 6]>,
    /// Intersect the box with the inside of the geometry's mesh.
    #[serde(default = "yes")]
    pub inside_geometry: bool,
    /// Smallest centre distance to walls, m (default 1.05·d_max/2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wall_clearance: Option<f64>,
    /// Region volume the solids fraction refers to, m³ (default: the exact box ∩ mesh volume).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub region_volume: Option<f64>,
    /// Initial velocity, m/s.
    #[serde(default)]
    pub velocity: [f64; 3],
    /// Initial granular temperature Θ, m²/s² (MFiX `ic_theta_m`): velocity fluctuations
    /// about `velocity`, Gaussian per component, with zero mean over the region and
    /// (1/3N)·Σ|v − velocity|² = Θ exactly; stream `"init/<k>/theta"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub granular_temperature: Option<f64>,
}

fn default_lattice() -> LatticeKw {
    LatticeKw::Hex
}
fn default_spacing() -> f64 {
    0.05
}
fn ones() -> [f64; 3] {
    [1.0; 3]
}
fn default_fill() -> FillKw {
    FillKw::BottomUp
}

/// Inlet patch shapes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ShapeKw {
    /// A disc: `radius`.
    Circle,
    /// A rectangle: `size = [a, b]`, `u_axis`.
    Rectangle,
}

/// `[[inlet]]`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct InletSpec {
    /// Phase injected (its PSD gives the diameters).
    pub phase: u32,
    /// Patch shape.
    pub shape: ShapeKw,
    /// Patch centre, m.
    pub center: [f64; 3],
    /// Normal into the domain.
    pub normal: [f64; 3],
    /// Disc radius, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// Rectangle sides, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub size: Option<[f64; 2]>,
    /// Rectangle's first side direction.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub u_axis: Option<[f64; 3]>,
    /// Velocity of entering particles, m/s.
    pub velocity: [f64; 3],
    /// Solids fraction of the entering stream.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub solids_fraction: Option<f64>,
    /// Volume rate, m³/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub volume_rate: Option<f64>,
    /// Mass rate, kg/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass_rate: Option<f64>,
    /// Start time, s.
    #[serde(default)]
    pub start: f64,
    /// End time, s (default: never).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end: Option<f64>,
    /// Open area for the solids-fraction rate, m² (default: the patch area).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub area: Option<f64>,
    /// Candidate centres per due particle.
    #[serde(default = "default_attempts")]
    pub attempts: u32,
}

fn default_attempts() -> u32 {
    8
}

/// `[output]`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Output {
    /// Simulated time between frames, s.
    pub frame_interval: f64,
    /// Equal bins of each phase's histogram over its PSD's [min, max].
    #[serde(default = "default_bins")]
    pub hist_bins: usize,
    /// Simulated time between checkpoints, s (`dem-run --checkpoint FILE`; the flag
    /// `--checkpoint-interval` overrides it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub checkpoint_interval: Option<f64>,
}

fn default_bins() -> usize {
    20
}

/// Integrators.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum IntegratorKw {
    /// Symplectic Euler (MFiX EULER).
    SymplecticEuler,
    /// Velocity Verlet.
    VelocityVerlet,
}

/// `[run]`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Run {
    /// End time, s.
    pub end_time: f64,
    /// A fixed time step, s (refused above the stability limit unless `force_dt`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dt: Option<f64>,
    /// Automatic dt = shortest collision time / factor (default 50, MFiX's DTSOLID_FACTOR).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dt_factor: Option<f64>,
    /// Run a fixed dt above the stability limit.
    #[serde(default)]
    pub force_dt: bool,
    /// Integrator.
    #[serde(default = "default_integrator")]
    pub integrator: IntegratorKw,
    /// Threads of the solver's pool.
    #[serde(default = "one")]
    pub threads: usize,
    /// Seed of every random stream.
    #[serde(default)]
    pub seed: u64,
    /// Verlet skin, m (default 0.2 × the smallest diameter).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub skin: Option<f64>,
    /// Initial particles may overlap by up to this fraction of the smaller diameter of the
    /// pair (default none: any overlap is refused). MFiX runs `particle_input` files with
    /// small overlaps (a bed saved from an earlier run); their springs push them apart.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial_overlap: Option<f64>,
    /// The stability guard's overlap limit, a fraction of the smaller diameter (default 0.2):
    /// a run stops when an overlap exceeds it (`dem-run --max-overlap`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_overlap: Option<f64>,
    /// The stability guard's energy limit: the growth of the mechanical energy with no source
    /// allowed, a fraction of the run's energy scale (default 0.1; `dem-run
    /// --energy-tolerance`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub energy_tolerance: Option<f64>,
    /// Steps between the stability guard's checks (default 25, and never fewer than two per
    /// shortest collision time; `dem-run --guard-interval`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub guard_interval: Option<u64>,
}

fn default_integrator() -> IntegratorKw {
    IntegratorKw::SymplecticEuler
}
fn one() -> usize {
    1
}
