//! The LIGGGHTS peer's hopper bed (3970 spheres, `bed.data`) in polydem with the same contact
//! parameters, time step, walls and integrator as `in.hopper` (inflow left out, in both).
//!
//! `cargo run --release -p polydem-solver --example bench_hopper -- BED.DATA HOPPER.STL TEND THREADS [SKIN]`
//!
//! Prints one line `POLYDEM threads T steps S particles N wall_s W psteps_per_s P ke K`.

use std::time::Instant;

use polydem_core::{ParticleTable, Vec3};
use polydem_solver::contact::registry::NormalKind;
use polydem_solver::{
    ContactConfig, IntegratorKind, Interaction, MeshWallConfig, PhaseMaterial, PlaneWall, Solver,
    SolverConfig, TimeStepRule,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let bed = args.get(1).map_or("bed.data", String::as_str);
    let stl = args.get(2).map_or("hopper.stl", String::as_str);
    let tend: f64 = args.get(3).map_or(Ok(0.1), |s| s.parse())?;
    let threads: usize = args.get(4).map_or(Ok(1), |s| s.parse())?;
    // Verlet skin, m (in.hopper: 0.5 mm).
    let skin: f64 = args.get(5).map_or(Ok(5e-4), |s| s.parse())?;
    // bed.data: "id type diameter density x y z" rows after "Atoms".
    let text = std::fs::read_to_string(bed)?;
    let mut p = ParticleTable::default();
    let mut in_atoms = false;
    for line in text.lines() {
        if line.trim() == "Atoms" {
            in_atoms = true;
            continue;
        }
        let f: Vec<&str> = line.split_whitespace().collect();
        if in_atoms && f.len() >= 7 {
            let id: u64 = f[0].parse()?;
            let ty: u32 = f[1].parse()?;
            let d: f64 = f[2].parse()?;
            p.push(id, ty, d, [f[4].parse()?, f[5].parse()?, f[6].parse()?]);
        }
    }
    let mesh = polydem_geometry::read_stl(std::path::Path::new(stl))?;
    // in.hopper: kn = 1000, kt = 2/7 kn, e = 0.5, eta_t = 0.5 eta_n, mu = 0.5, MFiX damping
    // from D_P0 = 2 mm (phase 1) and 4 mm (phase 2), gravity 9.80665 in -y, skin 0.5 mm,
    // velocity Verlet (nve/sphere), dt = 2.716609e-6 s.
    let mut ph1 = PhaseMaterial::new(2500.0);
    ph1.reference_diameter = Some(2e-3);
    let mut ph2 = PhaseMaterial::new(1000.0);
    ph2.reference_diameter = Some(4e-3);
    let i = Interaction {
        kn: 1000.0,
        kt_fac: 2.0 / 7.0,
        restitution: 0.5,
        etat_fac: 0.5,
        friction: 0.5,
        ..Interaction::default()
    };
    let mut contact = ContactConfig::lsd(1000.0, 0.5, 0.5);
    contact.spec.normal = NormalKind::HookeMfix;
    contact.pair_default = i;
    contact.wall_default = i;
    let mut cfg = SolverConfig::new(vec![ph1, ph2], contact);
    cfg.gravity = Vec3::new(0.0, -9.80665, 0.0);
    cfg.integrator = IntegratorKind::VelocityVerlet;
    let dt = 2.716609e-6;
    cfg.time_step = TimeStepRule::Fixed { dt, force: false };
    cfg.skin = Some(skin);
    cfg.threads = threads;
    // Spatial sort every 1000 steps, as LIGGGHTS' default `atom_modify sort 1000`.
    cfg.sort_every = 1000;
    cfg.meshes.push(MeshWallConfig {
        mesh,
        one_sided: true,
    });
    cfg.planes.push(PlaneWall {
        point: Vec3::new(0.0, -0.013, 0.0),
        normal: Vec3::new(0.0, 1.0, 0.0),
    });
    let mut s = Solver::new(&cfg, &p)?;
    let steps = (tend / dt).round() as u64;
    let t0 = Instant::now();
    s.run_steps(steps as u64)?;
    let wall = t0.elapsed().as_secs_f64();
    let st = s.stats();
    println!(
        "POLYDEM threads {threads} steps {steps} particles {} wall_s {wall:.3} psteps_per_s {:.4e} ke {:.6e} contacts {} listed_pairs {} max_overlap_ratio {:.3e} rebuilds {} summary [{}]",
        s.len(),
        (s.len() as f64) * steps as f64 / wall,
        st.kinetic_energy,
        st.contacts,
        s.listed_pairs(),
        st.max_overlap_ratio,
        s.rebuilds(),
        s.model_summary()
    );
    Ok(())
}
