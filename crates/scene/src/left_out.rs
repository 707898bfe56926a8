//! What a run of a scene leaves out of the physics, and why: the solver's own list (its
//! [`polydem_solver::ModelSummary`]) followed by what the scene itself rules out.

use polydem_solver::ModelSummary;

use crate::Scene;
use crate::schema::RollingKw;

/// A part of the physics a run leaves out; its `Display` is the reason as the log prints it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LeftOut {
    /// Left out by the solver (its parameters make the part do nothing).
    Solver(polydem_solver::LeftOut),
    /// The fluid phase: every run is purely granular.
    FluidPhase,
    /// Rolling resistance, by the scene's keyword `contact.rolling = "none"`.
    RollingByKeyword,
    /// Wall queries, since the scene has no walls.
    WallQueries,
    /// Wall queries away from the walls: only particles within r + skin of a wall test it.
    WallQueriesAwayFromWalls,
}

impl std::fmt::Display for LeftOut {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LeftOut::Solver(l) => l.fmt(f),
            LeftOut::FluidPhase => {
                f.write_str("fluid phase (pure granular run, as the MFiX tutorial's ro_g0 = 0)")
            }
            LeftOut::RollingByKeyword => {
                f.write_str("rolling resistance (contact.rolling = \"none\")")
            }
            LeftOut::WallQueries => f.write_str("wall queries (the scene has no walls)"),
            LeftOut::WallQueriesAwayFromWalls => f.write_str(
                "wall queries away from walls (only particles within r + skin of a wall test it)",
            ),
        }
    }
}

impl Scene {
    /// What a run of this scene leaves out: the solver's list (`model`, the summary of the
    /// solver built from this scene) first, then the fluid, rolling resistance when the
    /// scene's keyword turns it off (unless the solver already named it), and the wall
    /// queries.
    pub fn left_out(&self, model: &ModelSummary) -> Vec<LeftOut> {
        let mut all: Vec<LeftOut> = model.left_out.iter().map(|&l| LeftOut::Solver(l)).collect();
        all.push(LeftOut::FluidPhase);
        if self.file().contact.rolling == RollingKw::None
            && !model
                .left_out
                .contains(&polydem_solver::LeftOut::RollingResistance)
        {
            all.push(LeftOut::RollingByKeyword);
        }
        let g = &self.file().geometry;
        all.push(
            if g.planes.is_empty() && g.stl.is_none() && g.hopper.is_none() {
                LeftOut::WallQueries
            } else {
                LeftOut::WallQueriesAwayFromWalls
            },
        );
        all
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::LeftOut;
    use crate::Scene;

    fn scene(contact: &str, walls: &str) -> Scene {
        let text = format!(
            r#"
gravity = [0.0, 0.0, -9.81]
[domain]
lo = [0.0, 0.0, 0.0]
hi = [0.02, 0.02, 0.02]
{walls}
[[phase]]
id = 1
density = 2500.0
psd = "mono:d=0.002"
[contact]
normal = "hooke"
{contact}
[contact.particles]
kn = 1000.0
restitution = 0.5
[[init]]
phase = 1
count = 4
[output]
frame_interval = 0.01
[run]
end_time = 0.01
"#
        );
        Scene::parse(&text, Path::new(".")).unwrap()
    }

    fn left_out(s: &Scene) -> Vec<String> {
        let run = s.build(None).unwrap();
        s.left_out(run.solver().model_summary())
            .iter()
            .map(ToString::to_string)
            .collect()
    }

    #[test]
    fn frictionless_scene_without_walls() {
        let s = scene("", "");
        let run = s.build(None).unwrap();
        assert_eq!(
            s.left_out(run.solver().model_summary()),
            vec![
                LeftOut::Solver(polydem_solver::LeftOut::Rotation),
                LeftOut::FluidPhase,
                LeftOut::RollingByKeyword,
                LeftOut::WallQueries,
            ]
        );
        assert_eq!(
            left_out(&s),
            [
                "rotation (no torque can arise)",
                "fluid phase (pure granular run, as the MFiX tutorial's ro_g0 = 0)",
                "rolling resistance (contact.rolling = \"none\")",
                "wall queries (the scene has no walls)",
            ]
        );
    }

    #[test]
    fn rolling_named_once_when_the_solver_drops_it() {
        // A tangential and a rolling law whose coefficients are all 0: the solver leaves
        // both out, and rotation, and the keyword's rolling line is not added.
        let walls = "[[geometry.plane]]\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]";
        let s = scene(
            "tangential = \"linear_history\"\nrolling = \"constant\"",
            walls,
        );
        assert_eq!(
            left_out(&s),
            [
                "tangential springs (every friction coefficient is 0)",
                "rolling resistance (every rolling coefficient is 0)",
                "rotation (no torque can arise)",
                "fluid phase (pure granular run, as the MFiX tutorial's ro_g0 = 0)",
                "wall queries away from walls (only particles within r + skin of a wall test it)",
            ]
        );
    }
}
