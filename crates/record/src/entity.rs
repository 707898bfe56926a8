//! Every Rerun entity path our recordings hold, spelled once: the loggers (`dem-run` and its
//! [`RerunObserver`](crate::observer::RerunObserver), `psd-sample`, `seed-lattice`, the study)
//! and the default layouts ([`crate::layout`]) take them from here, so a view cannot point at
//! an entity nobody logs. Paths are written without the leading `/`; a blueprint names the
//! same entity from the root ([`origin`]).
//!
//! | stage | entities |
//! |---|---|
//! | `dem-run` | [`SCENE`]; [`world`]: `world/geometry/<name>` (a moving one with a transform per frame), `world/particles`; [`walls`]: `walls/<name>/<quantity>`; [`stats`]`/…`; [`histograms`]: `histograms/phase_<m>`; [`monitors`]: `monitors/<name>/<variable>` |
//! | `psd-sample` | [`psd`]: `psd/phase_<m>/{histogram, expected, pdf, summary}` |
//! | `seed-lattice` | `world/geometry/stl`; [`seed`]: `seed/{particles, report, count, solids_fraction}` |
//! | `dem-study` | [`study`]: `charts/pareto_<benchmark>`, `charts/stability_map`, `pareto/<benchmark>`, `summary` |

/// The path of `entity` from the root, as a blueprint's origin or query names it.
pub fn origin(entity: &str) -> String {
    format!("/{entity}")
}

/// `dem-run`: the effective scene (markdown).
pub const SCENE: &str = "scene";

/// The 3-D world: walls and particles (`dem-run`, `seed-lattice`).
pub mod world {
    /// Everything the 3-D view shows.
    pub const ROOT: &str = "world";
    /// The particles of a frame (points).
    pub const PARTICLES: &str = "world/particles";

    /// A static wall mesh (`world/geometry/<name>`: the STL's file stem, `hopper` for the
    /// procedural one, `stl` in `seed-lattice`).
    pub fn geometry(name: &str) -> String {
        format!("world/geometry/{name}")
    }
}

/// `dem-run`: the walls that move, their loads at each frame (scalars).
pub mod walls {
    /// Every wall's loads: `walls`.
    pub const ROOT: &str = "walls";

    /// Quantity `q` (`force_x`, …, `torque_z`, `power`) of the wall `name`:
    /// `walls/<name>/<q>`.
    pub fn quantity(name: &str, q: &str) -> String {
        format!("walls/{name}/{q}")
    }
}

/// `dem-run`: the per-step statistics (scalars).
pub mod stats {
    /// Particles in the domain.
    pub const PARTICLES: &str = "stats/particles";
    /// Kinetic energy, J.
    pub const KINETIC_ENERGY: &str = "stats/kinetic_energy";
    /// Contacts.
    pub const CONTACTS: &str = "stats/contacts";
    /// Largest overlap over the diameter.
    pub const MAX_OVERLAP_RATIO: &str = "stats/max_overlap_ratio";
    /// Time step, s.
    pub const DT: &str = "stats/dt";
    /// Wall-clock seconds per step.
    pub const WALL_SECONDS_PER_STEP: &str = "stats/wall_seconds_per_step";
}

/// `dem-run`: the diameter histograms of each frame (bar charts).
pub mod histograms {
    /// The histogram of phase `m` (1-based): `histograms/phase_<m>`.
    pub fn phase(m: u32) -> String {
        format!("histograms/phase_{m}")
    }
}

/// `dem-run`: the particle monitors (scalars).
pub mod monitors {
    /// Every variable of monitor `name`: `monitors/<name>`.
    pub fn monitor(name: &str) -> String {
        format!("monitors/{name}")
    }

    /// Variable `variable` of monitor `name`: `monitors/<name>/<variable>`.
    pub fn variable(name: &str, variable: &str) -> String {
        format!("monitors/{name}/{variable}")
    }
}

/// `psd-sample`: one group per phase (`psd/<group>/…`, e.g. `psd/phase_1/histogram`).
pub mod psd {
    /// The group of phase `m`: `phase_<m>`.
    pub fn phase_group(m: u32) -> String {
        format!("phase_{m}")
    }

    /// The sampled histogram (bar chart).
    pub fn histogram(group: &str) -> String {
        format!("psd/{group}/histogram")
    }

    /// The exact expected counts per bin (bar chart).
    pub fn expected(group: &str) -> String {
        format!("psd/{group}/expected")
    }

    /// The exact pdf scaled to counts per bin (line).
    pub fn pdf(group: &str) -> String {
        format!("psd/{group}/pdf")
    }

    /// The summary table (markdown).
    pub fn summary(group: &str) -> String {
        format!("psd/{group}/summary")
    }
}

/// `seed-lattice`: the seeded particles and the seeding report.
pub mod seed {
    /// The seeded particles (points).
    pub const PARTICLES: &str = "seed/particles";
    /// The seeding report (markdown).
    pub const REPORT: &str = "seed/report";
    /// Particles seeded (scalar).
    pub const COUNT: &str = "seed/count";
    /// Achieved solids fraction (scalar).
    pub const SOLIDS_FRACTION: &str = "seed/solids_fraction";
}

/// `dem-study`: the charts, the Pareto points and the summary.
pub mod study {
    /// The Pareto chart of a benchmark (encoded image): `charts/pareto_<benchmark>`.
    pub fn pareto_chart(benchmark: &str) -> String {
        format!("charts/pareto_{benchmark}")
    }

    /// The stability map (encoded image).
    pub const STABILITY_MAP: &str = "charts/stability_map";

    /// A benchmark's points, log₁₀ wall time against log₁₀ error: `pareto/<benchmark>`.
    pub fn pareto_points(benchmark: &str) -> String {
        format!("pareto/{benchmark}")
    }

    /// The markdown summary.
    pub const SUMMARY: &str = "summary";
}
