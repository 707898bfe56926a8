//! Method choices and the grids of the presets.

use polydem_solver::IntegratorKind;

/// Contact law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Law {
    /// Linear spring–dashpot (MFiX LSD, `hooke`), k_n = 1000 N/m.
    Lsd,
    /// Hertz–Mindlin with Tsuji damping, E = 1 MPa, ν = 0.3.
    Hertz,
}

impl Law {
    /// CSV name.
    pub fn name(self) -> &'static str {
        match self {
            Law::Lsd => "lsd",
            Law::Hertz => "hertz",
        }
    }
}

/// How the dashpot is sized.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Damping {
    /// From each pair's actual reduced mass: every pair recovers its e (polydem's default;
    /// Tsuji for Hertz, size-independent). dt from the shortest collision time over the
    /// pairs that can occur.
    PairMass,
    /// MFiX semantics: η from the nominal `D_P0` masses (D_P0 = the geometric mean of the
    /// smallest and largest diameter), and DTSOLID = t_c of two nominal particles / factor.
    /// LSD only.
    MfixNominal,
}

impl Damping {
    /// CSV name.
    pub fn name(self) -> &'static str {
        match self {
            Damping::PairMass => "pair_mass",
            Damping::MfixNominal => "mfix_nominal",
        }
    }
}

/// Neighbour-list rebuild policy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Rebuild {
    /// The solver's own rule: rebuild when a particle has moved half the skin.
    Displacement,
    /// Also rebuild every n steps (MFiX `NEIGHBOR_SEARCH_N`, 10 in the tutorial).
    Every(u32),
}

impl Rebuild {
    /// CSV name (`displacement`, `every10`).
    pub fn name(self) -> String {
        match self {
            Rebuild::Displacement => "displacement".into(),
            Rebuild::Every(n) => format!("every{n}"),
        }
    }
}

/// The integrator in words, for chart legends.
pub fn integrator_title(i: IntegratorKind) -> &'static str {
    match i {
        IntegratorKind::SymplecticEuler => "symplectic Euler",
        IntegratorKind::VelocityVerlet => "velocity Verlet",
    }
}

/// Short integrator name for CSV and labels.
pub fn integrator_name(i: IntegratorKind) -> &'static str {
    match i {
        IntegratorKind::SymplecticEuler => "euler",
        IntegratorKind::VelocityVerlet => "verlet",
    }
}

/// One method choice.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Method {
    /// Integrator.
    pub integrator: IntegratorKind,
    /// dt = t_c / dt_factor.
    pub dt_factor: f64,
    /// Contact law.
    pub law: Law,
    /// Damping.
    pub damping: Damping,
    /// Verlet skin as a fraction of the smallest diameter.
    pub skin: f64,
    /// Rebuild policy.
    pub rebuild: Rebuild,
}

/// The default skin fraction of the solver (0.2 × smallest diameter).
pub const DEFAULT_SKIN: f64 = 0.2;

impl Method {
    /// A method with the default skin and rebuild policy.
    pub fn new(family: Family, dt_factor: f64) -> Self {
        Self {
            integrator: family.integrator,
            dt_factor,
            law: family.law,
            damping: family.damping,
            skin: DEFAULT_SKIN,
            rebuild: Rebuild::Displacement,
        }
    }

    /// Its family (everything but dt, skin and rebuild).
    pub fn family(&self) -> Family {
        Family {
            law: self.law,
            damping: self.damping,
            integrator: self.integrator,
        }
    }

    /// Label of everything but dt: `lsd/pair_mass/verlet` plus `/skin0.05/every10` when not
    /// the defaults.
    pub fn family_label(&self) -> String {
        let mut s = self.family().label();
        if self.skin != DEFAULT_SKIN || self.rebuild != Rebuild::Displacement {
            s += &format!("/skin{}/{}", self.skin, self.rebuild.name());
        }
        s
    }

    /// The contact model in words, for chart legends: the law and damping, and the
    /// neighbour-list setting when not the default, e.g. ("LSD, pair-mass damping",
    /// Some("skin 0.05 d_min")).
    pub fn model_title(&self) -> (String, Option<String>) {
        let law = match self.law {
            Law::Lsd => "LSD",
            Law::Hertz => "Hertz–Mindlin",
        };
        let damping = match self.damping {
            Damping::PairMass => "pair-mass damping",
            Damping::MfixNominal => "MFiX nominal-mass damping",
        };
        let mut nl = Vec::new();
        if self.skin != DEFAULT_SKIN {
            nl.push(format!("skin {} d_{{min}}", self.skin));
        }
        if let Rebuild::Every(n) = self.rebuild {
            nl.push(format!("rebuilt every {n} steps"));
        }
        let nl = (!nl.is_empty()).then(|| nl.join(", "));
        (format!("{law}, {damping}"), nl)
    }

    /// The integrator in words.
    pub fn integrator_title(&self) -> &'static str {
        integrator_title(self.integrator)
    }

    /// The family in words (two lines): the model, then the integrator and any
    /// neighbour-list setting.
    pub fn family_title(&self) -> (String, String) {
        let (model, nl) = self.model_title();
        let mut second = self.integrator_title().to_string();
        if let Some(nl) = nl {
            second = format!("{second}, {nl}");
        }
        (model, second)
    }

    /// Full label with dt.
    pub fn label(&self) -> String {
        format!("{}/tc{}", self.family_label(), self.dt_factor)
    }
}

/// Contact law, damping and integrator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Family {
    /// Contact law.
    pub law: Law,
    /// Damping.
    pub damping: Damping,
    /// Integrator.
    pub integrator: IntegratorKind,
}

impl Family {
    /// `lsd/pair_mass/verlet`.
    pub fn label(&self) -> String {
        format!(
            "{}/{}/{}",
            self.law.name(),
            self.damping.name(),
            integrator_name(self.integrator)
        )
    }

    /// The six families: (LSD pair mass, LSD MFiX nominal, Hertz) × (Euler, Verlet).
    pub fn all() -> Vec<Family> {
        let mut v = Vec::new();
        for (law, damping) in [
            (Law::Lsd, Damping::PairMass),
            (Law::Lsd, Damping::MfixNominal),
            (Law::Hertz, Damping::PairMass),
        ] {
            for integrator in [
                IntegratorKind::SymplecticEuler,
                IntegratorKind::VelocityVerlet,
            ] {
                v.push(Family {
                    law,
                    damping,
                    integrator,
                });
            }
        }
        v
    }
}

/// Benchmark (a).
#[derive(Debug, Clone, PartialEq)]
pub struct BinaryGrid {
    /// Families.
    pub families: Vec<Family>,
    /// dt factors.
    pub dt_factors: Vec<f64>,
    /// Size ratios d_large / d_small (d_small = 2 mm).
    pub ratios: Vec<f64>,
}

/// Benchmark (b).
#[derive(Debug, Clone, PartialEq)]
pub struct SettleGrid {
    /// Families.
    pub families: Vec<Family>,
    /// dt factors (the t_c/200 Verlet reference is always run).
    pub dt_factors: Vec<f64>,
    /// Lattice sites per side of the square base.
    pub side: usize,
    /// Lattice layers.
    pub layers: usize,
    /// Settling time, s.
    pub t_end: f64,
    /// Skin fractions and rebuild policies tried at `variant_dt` (LSD pair mass, both
    /// integrators).
    pub variants: Vec<(f64, Rebuild)>,
    /// dt factor of the neighbour-list variants.
    pub variant_dt: f64,
}

/// Benchmark (c).
#[derive(Debug, Clone, PartialEq)]
pub struct HopperGrid {
    /// Families.
    pub families: Vec<Family>,
    /// dt factors (the finest is the reference).
    pub dt_factors: Vec<f64>,
    /// Simulated time, s.
    pub t_end: f64,
    /// Fraction of the tutorial's 3 981-particle bed (1.0 = all of it).
    pub bed_fraction: f64,
    /// The scene file (default: the repository's tutorial scene).
    pub scene: std::path::PathBuf,
}

/// A grid of methods over the three benchmarks.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// Preset name.
    pub name: &'static str,
    /// Benchmark (a).
    pub binary: BinaryGrid,
    /// Benchmark (b).
    pub settle: SettleGrid,
    /// Benchmark (c), if run.
    pub hopper: Option<HopperGrid>,
    /// Random seed (settling column diameters and jitter, hopper bed).
    pub seed: u64,
}

impl Grid {
    /// CI: every family on 4 dt factors and 2 size ratios; a 36-sphere column; no hopper.
    pub fn tiny() -> Self {
        let families = Family::all();
        Self {
            name: "tiny",
            binary: BinaryGrid {
                families: families.clone(),
                dt_factors: vec![2.0, 5.0, 10.0, 50.0, 200.0],
                ratios: vec![1.0, 10.0],
            },
            settle: SettleGrid {
                families: vec![families[0], families[1]],
                dt_factors: vec![2.0, 10.0, 50.0],
                side: 3,
                layers: 4,
                t_end: 0.12,
                variants: vec![(0.05, Rebuild::Every(10))],
                variant_dt: 50.0,
            },
            hopper: None,
            seed: 1,
        }
    }

    /// The README grid: a few minutes on two cores.
    pub fn default_grid() -> Self {
        let families = Family::all();
        Self {
            name: "default",
            binary: BinaryGrid {
                families: families.clone(),
                dt_factors: vec![2.0, 3.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0],
                ratios: vec![1.0, 2.0, 3.0, 5.0, 7.0, 10.0],
            },
            settle: SettleGrid {
                families: families.clone(),
                dt_factors: vec![5.0, 10.0, 20.0, 50.0, 100.0],
                side: 5,
                layers: 8,
                t_end: 0.2,
                variants: vec![
                    (0.05, Rebuild::Displacement),
                    (0.5, Rebuild::Displacement),
                    (0.2, Rebuild::Every(10)),
                ],
                variant_dt: 50.0,
            },
            hopper: Some(HopperGrid {
                families: vec![families[0], families[1], families[3]],
                dt_factors: vec![10.0, 20.0, 50.0],
                t_end: 0.1,
                bed_fraction: 0.1,
                scene: crate::benchmark::Benchmark::hopper_scene(),
            }),
            seed: 1,
        }
    }

    /// Everything: finer factors, a bigger column, the whole hopper bed.
    pub fn full() -> Self {
        let families = Family::all();
        Self {
            name: "full",
            binary: BinaryGrid {
                families: families.clone(),
                dt_factors: vec![
                    2.0, 2.5, 3.0, 5.0, 7.0, 10.0, 15.0, 20.0, 30.0, 50.0, 100.0, 200.0,
                ],
                ratios: vec![1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 7.0, 10.0],
            },
            settle: SettleGrid {
                families: families.clone(),
                dt_factors: vec![5.0, 10.0, 20.0, 50.0, 100.0],
                side: 6,
                layers: 12,
                t_end: 0.35,
                variants: vec![
                    (0.05, Rebuild::Displacement),
                    (0.1, Rebuild::Displacement),
                    (0.5, Rebuild::Displacement),
                    (0.2, Rebuild::Every(10)),
                    (0.2, Rebuild::Every(1)),
                ],
                variant_dt: 50.0,
            },
            hopper: Some(HopperGrid {
                families,
                dt_factors: vec![10.0, 20.0, 50.0, 100.0, 200.0],
                t_end: 0.1,
                bed_fraction: 1.0,
                scene: crate::benchmark::Benchmark::hopper_scene(),
            }),
            seed: 1,
        }
    }

    /// A preset by name.
    pub fn preset(name: &str) -> Option<Self> {
        match name {
            "tiny" => Some(Self::tiny()),
            "default" => Some(Self::default_grid()),
            "full" => Some(Self::full()),
            _ => None,
        }
    }
}
