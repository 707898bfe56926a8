//! Particle monitors (MFiX's DEM monitor types 101…110, `monitor_average_des.f`,
//! `monitor_flowrate_des.f`, `monitor_functions_des.f`): statistics of the particles in a
//! box, or of their flow through a plane, sampled every monitor interval.
//!
//! A particle counts when its phase is selected and its centre is in the box (bounds
//! included). Each variable (MFiX's names) is summed with a weight: 1, or the particle's mass
//! (106, 109) or volume (107, 110). 101 gives Σ w·x; 104, 106 and 107 give Σ w·x / Σ w;
//! 105 the population standard deviation; 102 and 103 the extremes. An average over no
//! particle is NaN (MFiX writes −UNDEFINED).
//!
//! Flows (108, 109, 110) follow MFiX 21.3's rule: the plane is the box's flat axis a at
//! x₀; on each side s = ±1 a particle of radius r and normal velocity v_a ≠ 0 counts when its
//! centre lies between x₀ + s·r and x₀ + s·3r, with weight w·v_a/(2r) — the particles in a
//! slab of thickness 2r crossing it at their speed, i.e. the flux through the plane averaged
//! over the slab. Of the two sides, the one larger in magnitude is kept (at an outlet or an
//! inlet only one side holds particles). With `pmass` that is the mass flow, kg/s, positive
//! along +a. A consequence of the rule: through a plane inside a sparse flow each particle is
//! counted once on each side (its time integral is twice the mass that crossed), and in a
//! dense flow the larger of two noisy estimates is biased upwards; on an outlet plane
//! (nothing behind it) neither happens. Put mass-flow monitors on outlets.

use polydem_core::observer::FrameView;

use crate::SceneError;
use crate::schema::{MonitorKind, MonitorSpec};

/// The variables a monitor can report (MFiX's names).
pub const VARIABLES: &[&str] = &[
    "r_p", "pmass", "pcount", "pvol", "ro_p", "vel_x", "vel_y", "vel_z", "pos_x", "pos_y", "pos_z",
    "rot_x", "rot_y", "rot_z",
];

/// The variables of a wall's load (`kind = "wall"`).
pub const WALL_VARIABLES: &[&str] = &[
    "force_x", "force_y", "force_z", "torque_x", "torque_y", "torque_z", "power",
];

/// A validated monitor and when it samples next.
#[derive(Debug, Clone)]
pub(crate) struct Monitor {
    pub name: String,
    pub kind: MonitorKind,
    lo: [f64; 3],
    hi: [f64; 3],
    /// The flat axis of a flow's plane.
    axis: Option<usize>,
    /// A wall load's wall (its number in the solver).
    wall: Option<u32>,
    pub interval: f64,
    /// Selected phases (index phase − 1).
    phases: Vec<bool>,
    vars: Vec<usize>,
    pub columns: Vec<String>,
    pub description: String,
    pub next: f64,
}

fn invalid(key: String, problem: impl Into<String>) -> SceneError {
    SceneError::Invalid {
        key,
        problem: problem.into(),
    }
}

impl Monitor {
    /// Validate `[[monitor]]` number `k` (1-based) of a scene with `n_phases` phases and the
    /// moving walls `walls` (name, number in the solver).
    pub(crate) fn new(
        spec: &MonitorSpec,
        k: usize,
        n_phases: usize,
        walls: &[(String, u32)],
    ) -> Result<Self, SceneError> {
        let key = |f: &str| format!("monitor[{k}].{f}");
        let name_ok = !spec.name.is_empty()
            && spec
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "_-.".contains(c))
            && !spec.name.starts_with('.');
        if !name_ok {
            return Err(invalid(
                key("name"),
                format!(
                    "'{}' must be a file name: letters, digits, '_', '-', '.' (not first)",
                    spec.name
                ),
            ));
        }
        if !(spec.interval.is_finite() && spec.interval > 0.0) {
            return Err(invalid(
                key("interval"),
                format!("must be > 0 s (got {})", spec.interval),
            ));
        }
        if spec.kind == MonitorKind::Wall {
            return Self::wall_load(spec, k, walls);
        }
        if spec.wall.is_some() {
            return Err(invalid(
                key("wall"),
                "only a `kind = \"wall\"` monitor names a wall",
            ));
        }
        let b = spec.region_box;
        let (lo, hi) = ([b[0], b[1], b[2]], [b[3], b[4], b[5]]);
        if !b.iter().all(|x| x.is_finite()) || (0..3).any(|a| lo[a] > hi[a]) {
            return Err(invalid(
                key("box"),
                "needs finite [xlo, ylo, zlo, xhi, yhi, zhi] with lo ≤ hi",
            ));
        }
        let flat: Vec<usize> = (0..3).filter(|&a| lo[a] == hi[a]).collect();
        let axis = if spec.kind.is_flow() {
            if flat.len() != 1 {
                return Err(invalid(
                    key("box"),
                    format!(
                        "a flow monitor ('{}', MFiX type {}) needs a plane: exactly one axis with lo = hi (got {})",
                        kind_name(spec.kind),
                        spec.kind.mfix_type(),
                        flat.len()
                    ),
                ));
            }
            Some(flat[0])
        } else {
            if !flat.is_empty() {
                return Err(invalid(
                    key("box"),
                    "a region monitor needs a box with lo < hi on every axis (a flat box holds no particle centre but by chance)",
                ));
            }
            None
        };
        let mut phases = vec![spec.phases.is_empty(); n_phases];
        for &p in &spec.phases {
            if p == 0 || p as usize > n_phases {
                return Err(invalid(
                    key("phases"),
                    format!("phase {p} is not in the scene (1..={n_phases})"),
                ));
            }
            phases[p as usize - 1] = true;
        }
        if spec.variables.is_empty() {
            return Err(invalid(
                key("variables"),
                format!("needs at least one of {}", VARIABLES.join(", ")),
            ));
        }
        let mut vars = Vec::new();
        for v in &spec.variables {
            let Some(i) = VARIABLES.iter().position(|x| x == v) else {
                return Err(invalid(
                    key("variables"),
                    format!("unknown variable '{v}' (known: {})", VARIABLES.join(", ")),
                ));
            };
            vars.push(i);
        }
        const AX: [&str; 3] = ["x", "y", "z"];
        let phase_list = if spec.phases.is_empty() {
            "all phases".to_owned()
        } else {
            let p: Vec<String> = spec.phases.iter().map(u32::to_string).collect();
            format!("phases {}", p.join(", "))
        };
        let description = match axis {
            Some(a) => {
                let (u, w) = ((a + 1) % 3, (a + 2) % 3);
                let (u, w) = (u.min(w), u.max(w));
                format!(
                    "{} (MFiX monitor type {}) through the plane {} = {} m, {} in [{}, {}], {} in [{}, {}] m, area {:e} m², {phase_list}",
                    kind_name(spec.kind),
                    spec.kind.mfix_type(),
                    AX[a],
                    lo[a],
                    AX[u],
                    lo[u],
                    hi[u],
                    AX[w],
                    lo[w],
                    hi[w],
                    (hi[u] - lo[u]) * (hi[w] - lo[w])
                )
            }
            None => format!(
                "{} (MFiX monitor type {}) over the box [{}, {}] × [{}, {}] × [{}, {}] m, volume {:e} m³, {phase_list}",
                kind_name(spec.kind),
                spec.kind.mfix_type(),
                lo[0],
                hi[0],
                lo[1],
                hi[1],
                lo[2],
                hi[2],
                (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2])
            ),
        };
        Ok(Monitor {
            name: spec.name.clone(),
            kind: spec.kind,
            lo,
            hi,
            axis,
            wall: None,
            interval: spec.interval,
            phases,
            vars,
            columns: spec.variables.clone(),
            description,
            next: 0.0,
        })
    }

    /// A wall's load monitor (`kind = "wall"`).
    fn wall_load(
        spec: &MonitorSpec,
        k: usize,
        walls: &[(String, u32)],
    ) -> Result<Self, SceneError> {
        let key = |f: &str| format!("monitor[{k}].{f}");
        let names = || {
            if walls.is_empty() {
                "the scene has none".to_owned()
            } else {
                walls
                    .iter()
                    .map(|(n, _)| format!("'{n}'"))
                    .collect::<Vec<_>>()
                    .join(", ")
            }
        };
        let Some(name) = &spec.wall else {
            return Err(invalid(
                key("wall"),
                format!("a wall monitor names its moving wall ({})", names()),
            ));
        };
        let Some(&(_, number)) = walls.iter().find(|(n, _)| n == name) else {
            return Err(invalid(
                key("wall"),
                format!(
                    "'{name}' is not a moving wall (loads are summed on walls with a motion or a surface velocity: {})",
                    names()
                ),
            ));
        };
        if !crate::schema::is_no_box(&spec.region_box) {
            return Err(invalid(key("box"), "a wall monitor has no box"));
        }
        if !spec.phases.is_empty() {
            return Err(invalid(key("phases"), "a wall's load is over every phase"));
        }
        if !(spec.interval.is_finite() && spec.interval > 0.0) {
            return Err(invalid(
                key("interval"),
                format!("must be > 0 s (got {})", spec.interval),
            ));
        }
        let mut vars = Vec::new();
        for v in &spec.variables {
            let Some(i) = WALL_VARIABLES.iter().position(|x| x == v) else {
                return Err(invalid(
                    key("variables"),
                    format!(
                        "unknown wall variable '{v}' (known: {})",
                        WALL_VARIABLES.join(", ")
                    ),
                ));
            };
            vars.push(i);
        }
        if vars.is_empty() {
            return Err(invalid(
                key("variables"),
                format!("needs at least one of {}", WALL_VARIABLES.join(", ")),
            ));
        }
        Ok(Monitor {
            name: spec.name.clone(),
            kind: spec.kind,
            lo: [0.0; 3],
            hi: [0.0; 3],
            axis: None,
            wall: Some(number),
            interval: spec.interval,
            phases: Vec::new(),
            vars,
            columns: spec.variables.clone(),
            description: format!(
                "load of the particles on the moving wall '{name}' (force N, torque about its torque centre N·m, power to the particles W), summed exactly over every particle and rank"
            ),
            next: 0.0,
        })
    }

    /// The monitor's values for a frame; `density` per phase (index phase − 1).
    pub(crate) fn sample(&self, f: &FrameView<'_>, density: &[f64]) -> Vec<f64> {
        if let Some(w) = self.wall {
            let l = f
                .walls
                .iter()
                .find(|x| x.wall == w)
                .copied()
                .unwrap_or_default();
            return self
                .vars
                .iter()
                .map(|&v| match v {
                    0..=2 => l.force[v],
                    3..=5 => l.torque[v - 3],
                    _ => l.power,
                })
                .collect();
        }
        let n = f.ids.len();
        let vol = |i: usize| std::f64::consts::PI / 6.0 * f.diameter[i].powi(3);
        let value = |var: usize, i: usize| -> f64 {
            let ph = f.phase[i] as usize - 1;
            let (p, v) = (f.position[i], f.velocity[i]);
            let w = f
                .angular_velocity
                .map_or([0.0; 3], |w| [w[i].x, w[i].y, w[i].z]);
            match VARIABLES[var] {
                "r_p" => 0.5 * f.diameter[i],
                "pmass" => density[ph] * vol(i),
                "pcount" => 1.0,
                "pvol" => vol(i),
                "ro_p" => density[ph],
                "vel_x" => v.x,
                "vel_y" => v.y,
                "vel_z" => v.z,
                "pos_x" => p.x,
                "pos_y" => p.y,
                "pos_z" => p.z,
                "rot_x" => w[0],
                "rot_y" => w[1],
                "rot_z" => w[2],
                _ => f64::NAN,
            }
        };
        let base_weight = |i: usize| -> f64 {
            match self.kind {
                MonitorKind::MassAverage | MonitorKind::MassFlow => {
                    density[f.phase[i] as usize - 1] * vol(i)
                }
                MonitorKind::VolumeAverage | MonitorKind::VolumeFlow => vol(i),
                _ => 1.0,
            }
        };
        let selected = |i: usize, skip: Option<usize>| -> bool {
            let ph = f.phase[i] as usize;
            ph >= 1
                && ph <= self.phases.len()
                && self.phases[ph - 1]
                && (0..3).all(|a| {
                    Some(a) == skip
                        || (f.position[i][a] >= self.lo[a] && f.position[i][a] <= self.hi[a])
                })
        };
        if let Some(a) = self.axis {
            let x0 = self.lo[a];
            let mut best = vec![0.0_f64; self.vars.len()];
            for s in [1.0, -1.0] {
                let mut sums = vec![0.0; self.vars.len()];
                for i in (0..n).filter(|&i| selected(i, Some(a))) {
                    let r = 0.5 * f.diameter[i];
                    let v = f.velocity[i][a];
                    if v == 0.0 {
                        continue;
                    }
                    // Between x₀ + s·r and x₀ + s·3r (MFiX: |v| > |x − x₀c|/τ, τ = 2r/|v|).
                    let d = f.position[i][a] - (x0 + s * r);
                    if !(d * s > 0.0 && d.abs() < 2.0 * r) {
                        continue;
                    }
                    let w = base_weight(i) * v / (2.0 * r);
                    for (k, &var) in self.vars.iter().enumerate() {
                        sums[k] += w * value(var, i);
                    }
                }
                for (b, x) in best.iter_mut().zip(sums) {
                    if x.abs() > b.abs() {
                        *b = x;
                    }
                }
            }
            return best;
        }
        let members: Vec<usize> = (0..n).filter(|&i| selected(i, None)).collect();
        self.vars
            .iter()
            .map(|&var| {
                let xs = members.iter().map(|&i| (base_weight(i), value(var, i)));
                match self.kind {
                    MonitorKind::Sum => xs.map(|(w, x)| w * x).sum(),
                    MonitorKind::Min => xs.map(|(_, x)| x).reduce(f64::min).unwrap_or(f64::NAN),
                    MonitorKind::Max => xs.map(|(_, x)| x).reduce(f64::max).unwrap_or(f64::NAN),
                    MonitorKind::Stdev => {
                        let (sw, swx) = xs
                            .clone()
                            .fold((0.0, 0.0), |(a, b), (w, x)| (a + w, b + w * x));
                        if sw > 0.0 {
                            let mean = swx / sw;
                            (xs.map(|(w, x)| w * (x - mean).powi(2)).sum::<f64>() / sw).sqrt()
                        } else {
                            f64::NAN
                        }
                    }
                    _ => {
                        let (sw, swx) = xs.fold((0.0, 0.0), |(a, b), (w, x)| (a + w, b + w * x));
                        if sw > 0.0 { swx / sw } else { f64::NAN }
                    }
                }
            })
            .collect()
    }
}

/// The kind in words (MFiX's monitor type names).
pub fn kind_name(k: MonitorKind) -> &'static str {
    match k {
        MonitorKind::Sum => "sum over region",
        MonitorKind::Min => "minimum over region",
        MonitorKind::Max => "maximum over region",
        MonitorKind::Average => "arithmetic average over region",
        MonitorKind::Stdev => "standard deviation over region",
        MonitorKind::MassAverage => "mass-weighted average over region",
        MonitorKind::VolumeAverage => "volume-weighted average over region",
        MonitorKind::Flow => "flow rate across surface",
        MonitorKind::MassFlow => "mass flow rate across surface",
        MonitorKind::VolumeFlow => "volumetric flow rate across surface",
        MonitorKind::Wall => "load on a moving wall",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use polydem_core::Vec3;

    fn spec(kind: MonitorKind, b: [f64; 6], vars: &[&str]) -> MonitorSpec {
        MonitorSpec {
            name: "m".into(),
            kind,
            region_box: b,
            interval: 0.1,
            phases: Vec::new(),
            variables: vars.iter().map(|s| (*s).to_owned()).collect(),
            wall: None,
        }
    }

    #[test]
    fn region_sums_and_averages_match_hand_counts() {
        // Three particles in the box (phases 1, 2, 2), one outside.
        let ids = [1, 2, 3, 4];
        let ph = [1, 2, 2, 1];
        let d = [1e-3, 2e-3, 2e-3, 1e-3];
        let p = [
            Vec3::new(0.1, 0.1, 0.1),
            Vec3::new(0.2, 0.2, 0.2),
            Vec3::new(0.3, 0.3, 0.3),
            Vec3::new(2.0, 0.0, 0.0),
        ];
        let v = [
            Vec3::new(0.0, 0.0, -1.0),
            Vec3::new(0.0, 0.0, -2.0),
            Vec3::new(0.0, 0.0, -4.0),
            Vec3::new(9.0, 9.0, 9.0),
        ];
        let f = FrameView {
            time: 0.0,
            step: 0,
            ids: &ids,
            phase: &ph,
            diameter: &d,
            position: &p,
            velocity: &v,
            angular_velocity: None,
            walls: &[],
        };
        let rho = [1000.0, 3000.0];
        let b = [0.0, 0.0, 0.0, 1.0, 1.0, 1.0];
        let pi6 = std::f64::consts::PI / 6.0;
        let (m1, m2) = (1000.0 * pi6 * 1e-9, 3000.0 * pi6 * 8e-9);
        let sum =
            Monitor::new(&spec(MonitorKind::Sum, b, &["pcount", "pmass"]), 1, 2, &[]).unwrap();
        let s = sum.sample(&f, &rho);
        assert_eq!(s[0], 3.0);
        assert!((s[1] - (m1 + 2.0 * m2)).abs() < 1e-15 * s[1]);
        let avg = Monitor::new(&spec(MonitorKind::Average, b, &["vel_z"]), 1, 2, &[]).unwrap();
        assert!((avg.sample(&f, &rho)[0] - (-7.0 / 3.0)).abs() < 1e-15);
        let mavg = Monitor::new(&spec(MonitorKind::MassAverage, b, &["vel_z"]), 1, 2, &[]).unwrap();
        let expect = (-m1 - 6.0 * m2) / (m1 + 2.0 * m2);
        assert!((mavg.sample(&f, &rho)[0] - expect).abs() < 1e-14);
        let sd = Monitor::new(&spec(MonitorKind::Stdev, b, &["vel_z"]), 1, 2, &[]).unwrap();
        let mean = -7.0 / 3.0;
        let var = ((-1.0 - mean) * (-1.0 - mean)
            + (-2.0 - mean) * (-2.0 - mean)
            + (-4.0 - mean) * (-4.0 - mean))
            / 3.0;
        assert!((sd.sample(&f, &rho)[0] - f64::sqrt(var)).abs() < 1e-14);
        let mx = Monitor::new(&spec(MonitorKind::Max, b, &["vel_z"]), 1, 2, &[]).unwrap();
        assert_eq!(mx.sample(&f, &rho)[0], -1.0);
        let mut one = spec(MonitorKind::Sum, b, &["pcount"]);
        one.phases = vec![2];
        assert_eq!(
            Monitor::new(&one, 1, 2, &[]).unwrap().sample(&f, &rho)[0],
            2.0
        );
        let empty = [5.0, 5.0, 5.0, 6.0, 6.0, 6.0];
        let e = Monitor::new(&spec(MonitorKind::Average, empty, &["vel_z"]), 1, 2, &[]).unwrap();
        assert!(e.sample(&f, &rho)[0].is_nan());
    }

    #[test]
    fn a_uniform_stream_gives_its_flux_through_the_plane() {
        // A column of particles (d = 2 mm, one every 1 mm along z) falling at 0.5 m/s through
        // z = 0: the flux is (1 particle / 1 mm)·0.5 m/s = 500 particles/s, m·500 kg/s. The
        // slab on each side holds 2r/1 mm = 2 particles, each weighted v/(2r).
        let n = 200;
        let ids: Vec<u64> = (0..n).collect();
        let ph = vec![1; n as usize];
        let d = vec![2e-3; n as usize];
        let p: Vec<Vec3> = (0..n)
            .map(|k| Vec3::new(0.0, 0.0, -0.1 + (k as f64 + 0.25) * 1e-3))
            .collect();
        let v = vec![Vec3::new(0.0, 0.0, -0.5); n as usize];
        let f = FrameView {
            time: 0.0,
            step: 0,
            ids: &ids,
            phase: &ph,
            diameter: &d,
            position: &p,
            velocity: &v,
            angular_velocity: None,
            walls: &[],
        };
        let rho = [2500.0];
        let b = [-0.01, -0.01, 0.0, 0.01, 0.01, 0.0];
        let m = Monitor::new(&spec(MonitorKind::Flow, b, &["pcount", "pmass"]), 1, 1, &[]).unwrap();
        let s = m.sample(&f, &rho);
        assert!((s[0] + 500.0).abs() < 1e-9, "{s:?}");
        let mass = 2500.0 * std::f64::consts::PI / 6.0 * 8e-9;
        assert!((s[1] + 500.0 * mass).abs() < 1e-12 * 500.0 * mass);
        // Only below the plane (an outlet: those above moved away): the same flux.
        let below: Vec<Vec3> = p
            .iter()
            .map(|q| {
                if q.z > 0.0 {
                    Vec3::new(q.x, q.y, -1.0)
                } else {
                    *q
                }
            })
            .collect();
        let f2 = FrameView {
            position: &below,
            ..f
        };
        assert!((m.sample(&f2, &rho)[0] + 500.0).abs() < 1e-9);
    }

    #[test]
    fn bad_monitors_name_their_key() {
        let flat = [0.0, 0.0, 0.0, 1.0, 1.0, 0.0];
        let cube = [0.0, 0.0, 0.0, 1.0, 1.0, 1.0];
        let e = Monitor::new(&spec(MonitorKind::Flow, cube, &["pmass"]), 2, 1, &[]).unwrap_err();
        assert!(e.to_string().contains("monitor[2].box"), "{e}");
        let e = Monitor::new(&spec(MonitorKind::Sum, flat, &["pmass"]), 1, 1, &[]).unwrap_err();
        assert!(e.to_string().contains("monitor[1].box"), "{e}");
        let e = Monitor::new(&spec(MonitorKind::Sum, cube, &["mass"]), 1, 1, &[]).unwrap_err();
        assert!(e.to_string().contains("unknown variable 'mass'"), "{e}");
        let mut s = spec(MonitorKind::Sum, cube, &["pmass"]);
        s.name = "../x".into();
        assert!(Monitor::new(&s, 1, 1, &[]).is_err());
    }
}
