//! The solver configuration of a scene: materials, the contact law (the typed choice made
//! at validation) with each table's parameters over its default, gravity, integrator, time
//! step, walls, the periodic box and outlets.

use polydem_core::{MeshData, Vec3};
use polydem_solver::{
    ContactConfig, IntegratorKind, Interaction, MeshWallConfig, OutletConfig, OutletShape,
    PeriodicBox, PhaseMaterial, PlaneWall, SolverConfig, TimeStepRule, WallMotion, WallRef,
};

use crate::scene::{Scene, largest_diameter};
use crate::schema::{IntegratorKw, OutletShapeKw};

impl Scene {
    /// The solver configuration (walls from `mesh`, the `[geometry]` one, and `extra`, the
    /// `[[geometry.mesh]]` ones in order: [`Scene::extra_meshes`]).
    pub fn solver_config(&self, mesh: Option<&MeshData>, extra: &[MeshData]) -> SolverConfig {
        let f = &self.file;
        let phases = f
            .phases
            .iter()
            .zip(&self.psds)
            .map(|(p, psd)| PhaseMaterial {
                density: p.density,
                young_modulus: p.young_modulus,
                poisson_ratio: p.poisson_ratio,
                reference_diameter: p.reference_diameter,
                min_diameter: Some(psd.min()),
            })
            .collect();
        let c = &f.contact;
        let pd = c.particles.over(Interaction::default());
        let wd = c.wall.as_ref().map_or(pd, |w| w.over(pd));
        let contact = ContactConfig {
            spec: self.law,
            pair_default: pd,
            pairs: c
                .pairs
                .iter()
                .map(|p| (p.phases[0], p.phases[1], p.params().over(pd)))
                .collect(),
            wall_default: wd,
            walls: c
                .phase_walls
                .iter()
                .map(|p| (p.phase, p.params().over(wd)))
                .collect(),
            wall_young_modulus: c.wall_young_modulus,
            wall_poisson_ratio: c.wall_poisson_ratio,
        };
        let mut cfg = SolverConfig::new(phases, contact);
        cfg.gravity = Vec3::from(f.gravity);
        cfg.integrator = match f.run.integrator {
            IntegratorKw::SymplecticEuler => IntegratorKind::SymplecticEuler,
            IntegratorKw::VelocityVerlet => IntegratorKind::VelocityVerlet,
        };
        cfg.time_step = match f.run.dt {
            Some(dt) => TimeStepRule::Fixed {
                dt,
                force: f.run.force_dt,
            },
            None => TimeStepRule::Auto {
                factor: f.run.dt_factor.unwrap_or(50.0),
            },
        };
        cfg.threads = f.run.threads;
        cfg.skin = f.run.skin;
        if let Some(m) = f.run.max_overlap {
            cfg.guard.max_overlap_fraction = m;
        }
        if let Some(e) = f.run.energy_tolerance {
            cfg.guard.energy_tolerance = e;
        }
        if let Some(n) = f.run.guard_interval {
            cfg.guard.check_interval = n;
        }
        // Renumber the particles in cell order every 1000 steps (as LIGGGHTS' `atom_modify
        // sort` does by default): outputs go by id, so only the speed shows it.
        cfg.sort_every = 1000;
        let mut axes = [false; 3];
        for a in &f.domain.periodic {
            axes[a.index()] = true;
        }
        if axes.iter().any(|&a| a) {
            cfg.periodic = Some(PeriodicBox {
                lo: Vec3::from(f.domain.lo),
                hi: Vec3::from(f.domain.hi),
                periodic: axes,
                max_diameter: Some(largest_diameter(&self.psds)),
            });
        }
        cfg.planes = f
            .geometry
            .planes
            .iter()
            .map(|p| PlaneWall {
                point: Vec3::from(p.point),
                normal: Vec3::from(p.normal),
            })
            .collect();
        if let Some(m) = mesh {
            cfg.meshes.push(MeshWallConfig {
                mesh: m.clone(),
                one_sided: f.geometry.one_sided,
            });
        }
        for (m, spec) in extra.iter().zip(&f.geometry.meshes) {
            cfg.meshes.push(MeshWallConfig {
                mesh: m.clone(),
                one_sided: spec.one_sided,
            });
        }
        let present = cfg.meshes.len();
        cfg.wall_motion = self
            .wall_motion
            .iter()
            .filter_map(|(w, k)| {
                let wall = self.solver_wall(*w)?;
                // The meshes not given here (a configuration without its meshes) have no
                // motion either.
                (!matches!((wall, mesh.is_some()), (WallRef::Mesh(0), false))
                    && !matches!(wall, WallRef::Mesh(m) if m >= present))
                .then(|| WallMotion {
                    wall,
                    motion: k.motion.clone(),
                    surface: k.surface.clone(),
                    torque_center: k.torque_center,
                })
            })
            .collect();
        cfg.rigid = self
            .rigid
            .iter()
            .map(|(phase, k)| polydem_solver::RigidGroup {
                phase: *phase,
                motion: k.motion.clone(),
                torque_center: k.torque_center,
            })
            .collect();
        cfg.outlets = f
            .outlets
            .iter()
            .enumerate()
            .map(|(k, o)| OutletConfig {
                name: o
                    .name
                    .clone()
                    .unwrap_or_else(|| format!("outlet {}", k + 1)),
                shape: match o.shape {
                    OutletShapeKw::Plane => OutletShape::Plane {
                        point: Vec3::from(o.point.unwrap_or_default()),
                        normal: Vec3::from(o.normal.unwrap_or_default()),
                    },
                    OutletShapeKw::Box => {
                        let b = o.region_box.unwrap_or_default();
                        OutletShape::Box {
                            min: Vec3::new(b[0], b[1], b[2]),
                            max: Vec3::new(b[3], b[4], b[5]),
                        }
                    }
                },
            })
            .collect();
        cfg
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use polydem_solver::Interaction;
    use polydem_solver::config::ParamRule;

    use crate::Scene;

    /// A valid value for each rule, distinct per parameter and from the defaults.
    fn valid(rule: ParamRule, k: usize) -> f64 {
        match rule {
            ParamRule::HookeStiffness => 100.0 + k as f64,
            ParamRule::Fraction => 0.125 + 0.0625 * (k % 12) as f64,
            ParamRule::NonNegative | ParamRule::Vdw | ParamRule::Sjkr | ParamRule::Adhesion => {
                0.5 + 0.25 * k as f64
            }
        }
    }

    /// Whether the scenes of these tests (`hooke`, no cohesion) use a parameter of this rule:
    /// the cohesions' are refused without their law (tested in `cohesion_parameters_…`).
    fn applies(rule: ParamRule) -> bool {
        !matches!(rule, ParamRule::Vdw | ParamRule::Sjkr | ParamRule::Adhesion)
    }

    /// `name = value` lines of every contact parameter the scene's law uses, value
    /// `valid(rule, k + shift)`.
    fn table(shift: usize) -> String {
        Interaction::default()
            .fields()
            .iter()
            .enumerate()
            .filter(|(_, (_, _, rule))| applies(*rule))
            .map(|(k, (name, _, rule))| format!("{name} = {:?}\n", valid(*rule, k + shift)))
            .collect()
    }

    fn scene(particles: &str, wall: &str, pair: &str, phase_wall: &str) -> String {
        format!(
            r#"
gravity = [0.0, 0.0, -9.81]
[domain]
lo = [0.0, 0.0, 0.0]
hi = [0.02, 0.02, 0.02]
[[phase]]
id = 1
density = 2500.0
psd = "mono:d=0.002"
[[phase]]
id = 2
density = 1000.0
psd = "mono:d=0.003"
[contact]
normal = "hooke"
[contact.particles]
{particles}
[contact.wall]
{wall}
[[contact.pair]]
phases = [1, 2]
{pair}
[[contact.phase_wall]]
phase = 2
{phase_wall}
[output]
frame_interval = 0.01
[run]
end_time = 0.01
"#
        )
    }

    fn values(i: &Interaction) -> Vec<f64> {
        i.fields().iter().map(|f| f.1).collect()
    }

    fn expected(shift: usize) -> Vec<f64> {
        Interaction::default()
            .fields()
            .iter()
            .enumerate()
            .map(|(k, (_, default, rule))| {
                if applies(*rule) {
                    valid(*rule, k + shift)
                } else {
                    *default
                }
            })
            .collect()
    }

    #[test]
    fn cohesion_parameters_reach_the_solver_under_their_law_and_are_refused_without_it() {
        let vdw = "kn = 100.0\nhamaker_constant = 1e-19\nvdw_inner_cutoff = 4e-10\nvdw_outer_cutoff = 1e-7\nasperities = 1e-8\n";
        let text = scene(vdw, vdw, "", "").replace(
            "normal = \"hooke\"\n",
            "normal = \"hooke\"\ncohesion = \"vdw\"\n",
        );
        let s = Scene::parse(&text, Path::new(".")).unwrap_or_else(|e| panic!("{e}"));
        let c = s.solver_config(None, &[]).contact;
        assert_eq!(c.spec.cohesion_name(), "vdw");
        assert_eq!(c.pair_default.hamaker_constant, 1e-19);
        assert_eq!(c.wall_default.vdw_outer_cutoff, 1e-7);
        // The printed scene reads back the same.
        let again = Scene::parse(&s.effective_toml(), Path::new(".")).unwrap();
        assert_eq!(again.file(), s.file());
        // Without `cohesion = "vdw"`: refused by key.
        let m = Scene::parse(&scene(vdw, vdw, "", ""), Path::new("."))
            .map(|_| ())
            .unwrap_err()
            .to_string();
        assert!(
            m.contains("`contact.particles.hamaker_constant`") && m.contains("vdw"),
            "{m}"
        );
        // jkr needs hertz.
        let m = Scene::parse(
            &scene(
                "kn = 100.0\nwork_of_adhesion = 0.1\n",
                "kn = 100.0\n",
                "",
                "",
            )
            .replace(
                "normal = \"hooke\"\n",
                "normal = \"hooke\"\ncohesion = \"jkr\"\n",
            ),
            Path::new("."),
        )
        .map(|_| ())
        .unwrap_err()
        .to_string();
        assert!(m.contains("contact.cohesion") && m.contains("hertz"), "{m}");
    }

    #[test]
    fn every_contact_parameter_reaches_the_solver_from_each_table_and_prints_back() {
        let text = scene(&table(0), &table(1), &table(2), &table(3));
        let s = Scene::parse(&text, Path::new(".")).unwrap_or_else(|e| panic!("{e}"));
        let c = s.solver_config(None, &[]).contact;
        assert_eq!(values(&c.pair_default), expected(0));
        assert_eq!(values(&c.wall_default), expected(1));
        assert_eq!(c.pairs.len(), 1);
        assert_eq!((c.pairs[0].0, c.pairs[0].1), (1, 2));
        assert_eq!(values(&c.pairs[0].2), expected(2));
        assert_eq!(c.walls.len(), 1);
        assert_eq!(c.walls[0].0, 2);
        assert_eq!(values(&c.walls[0].1), expected(3));
        // The effective scene holds every parameter of every table, and reads back the same.
        let eff = s.effective_toml();
        let again = Scene::parse(&eff, Path::new(".")).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(again.file(), s.file());
        for (name, _, _) in Interaction::default()
            .fields()
            .into_iter()
            .filter(|f| applies(f.2))
        {
            assert_eq!(
                eff.matches(&format!("\n{name} = ")).count(),
                4,
                "{name}: {eff}"
            );
        }
    }

    #[test]
    fn every_contact_parameter_out_of_range_is_refused_in_each_table_naming_its_key() {
        let fields = Interaction::default().fields();
        for (k, (name, _, rule)) in fields.iter().enumerate() {
            if !applies(*rule) {
                continue;
            }
            let bad = match rule {
                ParamRule::Fraction => 1.5,
                _ => -1.0,
            };
            let line = format!("{name} = {bad:?}\n");
            let ok = table(0);
            for (slot, key) in [
                (0, "contact.particles"),
                (1, "contact.wall"),
                (2, "contact.pair[1]"),
                (3, "contact.phase_wall[1]"),
            ] {
                let mut tables = [ok.clone(), ok.clone(), ok.clone(), ok.clone()];
                tables[slot] = ok.replace(&format!("{name} = {:?}\n", valid(*rule, k)), &line);
                assert!(tables[slot].contains(&line), "{name}");
                let text = scene(&tables[0], &tables[1], &tables[2], &tables[3]);
                let m = Scene::parse(&text, Path::new("."))
                    .map(|_| ())
                    .unwrap_err()
                    .to_string();
                assert!(m.contains(&format!("`{key}.{name}`")), "{key}.{name}: {m}");
            }
        }
    }
}
