//! Moving walls in a scene: the TOML of a wall's `motion` (a list, composed in order: the
//! first acts in the lab frame) and `surface` velocity, and their checked translation into
//! the solver's [`MotionChain`] and [`SurfaceVelocity`] (tables read here, once, relative to
//! the scene's folder).
//!
//! ```toml
//! [geometry]
//! stl = "drum.stl"
//! motion = [{ rotate = { center = [0, 0, 0], axis = [1, 0, 0], omega = 3.14 } }]
//!
//! [[geometry.plane]]
//! point = [0, 0, 0]
//! normal = [0, 0, 1]
//! surface = { velocity = [0.5, 0, 0] }        # a belt: the plane stays, its surface moves
//!
//! # a rate from a table: CSV with a header row, time (s) in the first column
//! motion = [{ rotate = { center = [0, 0, 0], axis = [0, 0, 1],
//!             omega = { table = "omega.csv", column = 1, interp = "linear", scale = 1.0 } } }]
//! ```
//!
//! Motions: `rotate` (`center`, `axis`, `omega` rad/s), `translate` (`velocity`, m/s per
//! component), `wiggle` (LIGGGHTS' sinusoidal translation: `amplitude` m, `period` s or
//! `frequency` Hz, `phase_deg`), `riggle` (sinusoidal rotation: `center`, `axis`,
//! `amplitude_deg`, `period` or `frequency`, `phase_deg`). A rate is a number or a table column
//! (`column` 1 is the first after time; `interp` `linear` or `step`; clamped before the first
//! and after the last row, as MFiX's keyframes; `scale` multiplies it).

use std::path::Path;

use polydem_core::Vec3;
use polydem_solver::motion::{Interp, Motion, MotionChain, Signal, SurfaceVelocity, Table};
use serde::{Deserialize, Serialize};

use crate::schema::SceneFile;
use crate::{SceneError, invalid};

/// One motion of a wall, as the scene writes it.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum MotionKw {
    /// Rotation about an axis through a point.
    Rotate {
        /// A point of the axis, m.
        center: [f64; 3],
        /// The axis (normalised here).
        axis: [f64; 3],
        /// Angular speed about the axis, rad/s (right-handed).
        omega: SignalKw,
    },
    /// Translation.
    Translate {
        /// Velocity, m/s, per component.
        velocity: [SignalKw; 3],
    },
    /// Sinusoidal translation A sin(2πt/T + φ).
    Wiggle {
        /// Amplitude vector, m.
        amplitude: [f64; 3],
        /// Period, s (or `frequency`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        period: Option<f64>,
        /// Frequency, Hz (or `period`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        frequency: Option<f64>,
        /// Phase, degrees.
        #[serde(default)]
        phase_deg: f64,
    },
    /// Sinusoidal rotation θ_A sin(2πt/T + φ) about an axis through a point.
    Riggle {
        /// A point of the axis, m.
        center: [f64; 3],
        /// The axis.
        axis: [f64; 3],
        /// Amplitude, degrees.
        amplitude_deg: f64,
        /// Period, s (or `frequency`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        period: Option<f64>,
        /// Frequency, Hz (or `period`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        frequency: Option<f64>,
        /// Phase, degrees.
        #[serde(default)]
        phase_deg: f64,
    },
}

/// A rate: a constant, or a column of a table.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(untagged)]
pub enum SignalKw {
    /// A constant.
    Const(f64),
    /// A table column.
    Table(TableKw),
}

/// A column of a CSV table (header row; time, s, in the first column).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TableKw {
    /// The CSV file, relative to the scene's folder.
    pub table: String,
    /// The column, 1 = the first after time.
    pub column: usize,
    /// `linear` (default) or `step`.
    #[serde(default)]
    pub interp: InterpKw,
    /// Multiplies every value (units).
    #[serde(default = "one")]
    pub scale: f64,
}

fn one() -> f64 {
    1.0
}

/// Interpolation between a table's rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum InterpKw {
    /// Linear between rows.
    #[default]
    Linear,
    /// The last row's value until the next.
    Step,
}

/// A surface velocity that does not move the wall: v + ω × (x − c), its tangential part.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SurfaceKw {
    /// Velocity, m/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity: Option<[SignalKw; 3]>,
    /// Angular velocity, rad/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub omega: Option<[SignalKw; 3]>,
    /// Centre of the rotation, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub center: Option<[f64; 3]>,
}

/// A wall of the scene: a plane, the `[geometry]` mesh, or a `[[geometry.mesh]]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum SceneWall {
    Plane(usize),
    Main,
    Extra(usize),
}

impl SceneWall {
    /// The wall's number in the solver (planes first, then the `[geometry]` mesh when the
    /// scene has one, then the `[[geometry.mesh]]` ones), if the scene has it.
    pub(crate) fn number(self, f: &SceneFile) -> Option<u32> {
        let g = &f.geometry;
        let np = g.planes.len() as u32;
        let main = u32::from(g.stl.is_some() || g.hopper.is_some());
        match self {
            SceneWall::Plane(k) => Some(k as u32),
            SceneWall::Main => (main == 1).then_some(np),
            SceneWall::Extra(j) => Some(np + main + j as u32),
        }
    }

    /// The wall's name in logs, monitors and the recording: a plane's `name` (else
    /// `plane_<k>`), the `[geometry]` mesh's STL stem (or `hopper`), a `[[geometry.mesh]]`'s
    /// `name`.
    pub(crate) fn name(self, f: &SceneFile) -> String {
        let g = &f.geometry;
        match self {
            SceneWall::Plane(k) => g.planes[k]
                .name
                .clone()
                .unwrap_or_else(|| format!("plane_{}", k + 1)),
            SceneWall::Main => g
                .stl
                .as_ref()
                .and_then(|p| {
                    Path::new(p)
                        .file_stem()
                        .map(|s| s.to_string_lossy().into_owned())
                })
                .unwrap_or_else(|| "hopper".into()),
            SceneWall::Extra(j) => g.meshes[j].name.clone(),
        }
    }
}

/// The moving walls' names and numbers in the solver.
pub(crate) fn moving_wall_names(
    f: &SceneFile,
    moving: &[(SceneWall, WallKinematics)],
) -> Vec<(String, u32)> {
    moving
        .iter()
        .filter_map(|(w, _)| w.number(f).map(|n| (w.name(f), n)))
        .collect()
}

/// The rigid particle groups of `f` (phases with `rigid_motion`): each one's phase and
/// motion, its torque centre (`rigid_torque_center`, else the first rotation's centre, else
/// the origin); errors name `phase[k].rigid_motion[j]…`.
pub(crate) fn rigid_groups(
    f: &SceneFile,
    base: &Path,
) -> Result<Vec<(u32, WallKinematics)>, SceneError> {
    let mut out = Vec::new();
    for (k, ph) in f.phases.iter().enumerate() {
        let Some(motion) = &ph.rigid_motion else {
            if ph.rigid_torque_center.is_some() {
                return Err(invalid(
                    format!("phase[{}].rigid_torque_center", k + 1),
                    "belongs to a rigid group: give `rigid_motion` too",
                ));
            }
            continue;
        };
        let key = format!("phase[{}]", k + 1);
        let mut chain = MotionChain::default();
        for (j, m) in motion.iter().enumerate() {
            chain.motions.push(one_motion(
                &format!("{key}.rigid_motion[{}]", j + 1),
                m,
                base,
            )?);
        }
        let tc = ph.rigid_torque_center.unwrap_or_else(|| {
            motion
                .iter()
                .find_map(|m| match m {
                    MotionKw::Rotate { center, .. } | MotionKw::Riggle { center, .. } => {
                        Some(*center)
                    }
                    _ => None,
                })
                .unwrap_or_default()
        });
        if !tc.iter().all(|x| x.is_finite()) {
            return Err(invalid(
                format!("{key}.rigid_torque_center"),
                "must be finite (m)",
            ));
        }
        out.push((
            k as u32 + 1,
            WallKinematics {
                motion: chain,
                surface: None,
                torque_center: Vec3::from(tc),
            },
        ));
    }
    Ok(out)
}

/// The rigid groups' names (`rigid_<phase>`: in logs, monitors and the recording) and their
/// numbers in the solver (after every plane and mesh).
pub(crate) fn rigid_group_names(
    f: &SceneFile,
    rigid: &[(u32, WallKinematics)],
) -> Vec<(String, u32)> {
    let g = &f.geometry;
    let first = (g.planes.len()
        + usize::from(g.stl.is_some() || g.hopper.is_some())
        + g.meshes.len()) as u32;
    rigid
        .iter()
        .enumerate()
        .map(|(k, (ph, _))| (format!("rigid_{ph}"), first + k as u32))
        .collect()
}

/// A wall's motion, surface velocity and the point its torque is reported about, checked.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct WallKinematics {
    pub motion: MotionChain,
    pub surface: Option<SurfaceVelocity>,
    pub torque_center: Vec3,
}

/// Translate a wall's `motion` and `surface` (scene key `key`), reading tables from `base`.
/// None when neither is given.
pub(crate) fn wall_kinematics(
    key: &str,
    motion: &[MotionKw],
    surface: Option<&SurfaceKw>,
    torque_center: Option<[f64; 3]>,
    base: &Path,
) -> Result<Option<WallKinematics>, SceneError> {
    if motion.is_empty() && surface.is_none() {
        return Ok(None);
    }
    let mut chain = MotionChain::default();
    for (k, m) in motion.iter().enumerate() {
        chain
            .motions
            .push(one_motion(&format!("{key}.motion[{}]", k + 1), m, base)?);
    }
    let surface = match surface {
        None => None,
        Some(s) => {
            let key = format!("{key}.surface");
            let sig3 = |name: &str, v: &Option<[SignalKw; 3]>| -> Result<[Signal; 3], SceneError> {
                match v {
                    None => Ok([Signal::from(0.0), Signal::from(0.0), Signal::from(0.0)]),
                    Some(v) => {
                        let mut out = Vec::new();
                        for (a, c) in v.iter().enumerate() {
                            out.push(signal(&format!("{key}.{name}[{}]", a + 1), c, base)?);
                        }
                        Ok([out[0].clone(), out[1].clone(), out[2].clone()])
                    }
                }
            };
            let center = s.center.unwrap_or_default();
            if !center.iter().all(|x| x.is_finite()) {
                return Err(invalid(format!("{key}.center"), "must be finite (m)"));
            }
            Some(SurfaceVelocity {
                velocity: sig3("velocity", &s.velocity)?,
                omega: sig3("omega", &s.omega)?,
                center: center.map(Signal::from),
            })
        }
    };
    // The torque is reported about the given point, else the first rotation's centre, else
    // the surface rotation's centre, else the origin.
    let default_center = motion
        .iter()
        .find_map(|m| match m {
            MotionKw::Rotate { center, .. } | MotionKw::Riggle { center, .. } => Some(*center),
            _ => None,
        })
        .or_else(|| {
            surface
                .as_ref()
                .map(|s| s.center.clone().map(|c| c.value(0.0)))
        })
        .unwrap_or_default();
    let tc = torque_center.unwrap_or(default_center);
    if !tc.iter().all(|x| x.is_finite()) {
        return Err(invalid(
            format!("{key}.torque_center"),
            "must be finite (m)",
        ));
    }
    Ok(Some(WallKinematics {
        motion: chain,
        surface,
        torque_center: Vec3::from(tc),
    }))
}

fn unit_axis(key: &str, a: &[f64; 3]) -> Result<Vec3, SceneError> {
    let v = Vec3::from(*a);
    let n = v.norm();
    if !(n.is_finite() && n > 0.0) {
        return Err(invalid(
            format!("{key}.axis"),
            format!("must be a finite non-zero vector (got {a:?})"),
        ));
    }
    Ok(v / n)
}

fn finite_point(key: &str, c: &[f64; 3]) -> Result<Vec3, SceneError> {
    if !c.iter().all(|x| x.is_finite()) {
        return Err(invalid(format!("{key}.center"), "must be finite (m)"));
    }
    Ok(Vec3::from(*c))
}

fn period(key: &str, period: Option<f64>, frequency: Option<f64>) -> Result<f64, SceneError> {
    match (period, frequency) {
        (Some(t), None) if t.is_finite() && t > 0.0 => Ok(t),
        (None, Some(f)) if f.is_finite() && f > 0.0 => Ok(1.0 / f),
        (Some(_), Some(_)) => Err(invalid(key, "give `period` or `frequency`, not both")),
        (None, None) => Err(invalid(key, "needs `period` (s) or `frequency` (Hz)")),
        _ => Err(invalid(key, "`period` and `frequency` must be > 0")),
    }
}

fn one_motion(key: &str, m: &MotionKw, base: &Path) -> Result<Motion, SceneError> {
    Ok(match m {
        MotionKw::Rotate {
            center,
            axis,
            omega,
        } => {
            let key = format!("{key}.rotate");
            Motion::Rotate {
                center: finite_point(&key, center)?,
                axis: unit_axis(&key, axis)?,
                omega: signal(&format!("{key}.omega"), omega, base)?,
            }
        }
        MotionKw::Translate { velocity } => {
            let key = format!("{key}.translate.velocity");
            let mut v = Vec::new();
            for (a, c) in velocity.iter().enumerate() {
                v.push(signal(&format!("{key}[{}]", a + 1), c, base)?);
            }
            Motion::Translate {
                velocity: [v[0].clone(), v[1].clone(), v[2].clone()],
            }
        }
        MotionKw::Wiggle {
            amplitude,
            period: t,
            frequency,
            phase_deg,
        } => {
            let key = format!("{key}.wiggle");
            if !amplitude.iter().all(|x| x.is_finite()) || !phase_deg.is_finite() {
                return Err(invalid(key, "`amplitude` and `phase_deg` must be finite"));
            }
            Motion::Wiggle {
                amplitude: Vec3::from(*amplitude),
                period: period(&key, *t, *frequency)?,
                phase: phase_deg.to_radians(),
            }
        }
        MotionKw::Riggle {
            center,
            axis,
            amplitude_deg,
            period: t,
            frequency,
            phase_deg,
        } => {
            let key = format!("{key}.riggle");
            if !amplitude_deg.is_finite() || !phase_deg.is_finite() {
                return Err(invalid(
                    key,
                    "`amplitude_deg` and `phase_deg` must be finite",
                ));
            }
            Motion::Riggle {
                center: finite_point(&key, center)?,
                axis: unit_axis(&key, axis)?,
                amplitude: amplitude_deg.to_radians(),
                period: period(&key, *t, *frequency)?,
                phase: phase_deg.to_radians(),
            }
        }
    })
}

/// A rate: a finite constant, or a table column read from `base`.
fn signal(key: &str, s: &SignalKw, base: &Path) -> Result<Signal, SceneError> {
    match s {
        SignalKw::Const(v) if v.is_finite() => Ok(Signal::from(*v)),
        SignalKw::Const(v) => Err(invalid(key, format!("must be finite (got {v})"))),
        SignalKw::Table(t) => {
            if !t.scale.is_finite() {
                return Err(invalid(format!("{key}.scale"), "must be finite"));
            }
            let table = read_table(key, t, base)?;
            Ok(Signal::Table {
                table,
                scale: t.scale,
            })
        }
    }
}

/// Column `t.column` of the CSV `t.table` (header row, time first).
fn read_table(key: &str, t: &TableKw, base: &Path) -> Result<std::sync::Arc<Table>, SceneError> {
    let path = base.join(&t.table);
    let shown = path.display().to_string();
    let text = std::fs::read_to_string(&path)
        .map_err(|e| invalid(format!("{key}.table"), format!("cannot read {shown}: {e}")))?;
    if t.column == 0 {
        return Err(invalid(
            format!("{key}.column"),
            "counts from 1 (the first column after time)",
        ));
    }
    let (mut times, mut values) = (Vec::new(), Vec::new());
    for (n, line) in text.lines().enumerate().skip(1) {
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        let num = |k: usize| -> Result<f64, SceneError> {
            let c = cells.get(k).ok_or_else(|| {
                invalid(
                    format!("{key}.column"),
                    format!(
                        "{shown}:{}: no column {k} (the row has {})",
                        n + 1,
                        cells.len()
                    ),
                )
            })?;
            c.parse::<f64>().map_err(|_| {
                invalid(
                    format!("{key}.table"),
                    format!("{shown}:{}: `{c}` is not a number", n + 1),
                )
            })
        };
        times.push(num(0)?);
        values.push(num(t.column)?);
    }
    let interp = match t.interp {
        InterpKw::Linear => Interp::Linear,
        InterpKw::Step => Interp::Step,
    };
    Table::new(times, values, interp)
        .map(std::sync::Arc::new)
        .map_err(|e| invalid(format!("{key}.table"), format!("{shown}: {e}")))
}
