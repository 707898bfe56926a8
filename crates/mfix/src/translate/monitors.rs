//! Particle monitors (MFiX's types 101–110) as the scene's `[[monitor]]`; cell-field
//! monitors are refused.

use polydem_scene::schema::{MonitorKind, MonitorSpec};

use super::Noted;
use super::context::Ctx;
use crate::DeckError;
use crate::parse::{Entry, Value};

/// Every monitor of the deck.
pub(super) fn section(cx: &Ctx, mmax: u32) -> Result<Noted<Vec<MonitorSpec>>, DeckError> {
    let mut notes = Vec::new();
    let mut monitors = Vec::new();
    for i in cx.first_indices("monitor_type") {
        let t = cx.need("monitor_type", &[i], "the monitor's type")?;
        let Some(kind) = MonitorKind::from_mfix(t as u32).filter(|_| t.fract() == 0.0) else {
            return Err(cx.refused(
                "monitor_type",
                &[i],
                "only particle monitors (types 101–110) are supported; cell-field monitors (0–14) need MFiX's Eulerian fields",
            ));
        };
        let name = match cx.entry("monitor_name", &[i]) {
            Some(Entry {
                value: Value::Text(s),
                ..
            }) => s.trim().to_owned(),
            Some(_) => {
                return Err(cx.invalid("monitor_name", &[i], "must be a quoted string"));
            }
            None => format!("monitor_{i:03}"),
        };
        let interval = cx.need("monitor_dt", &[i], "the time between samples, s")?;
        let b = cx.region_box("monitor", i)?.ok_or_else(|| {
            cx.invalid(
                "monitor_x_w",
                &[i],
                format!("is required: monitor {i} is given by monitor_x_w … monitor_z_t"),
            )
        })?;
        let mut phases = Vec::new();
        for m in 1..=mmax {
            if cx.logical("monitor_part_phase", &[i, m])? == Some(true) {
                phases.push(m);
            }
        }
        let mut variables = Vec::new();
        for (key, var) in [
            ("monitor_radius", "r_p"),
            ("monitor_pmass", "pmass"),
            ("monitor_pcount", "pcount"),
            ("monitor_pvol", "pvol"),
            ("monitor_ro_p", "ro_p"),
            ("monitor_vel_x", "vel_x"),
            ("monitor_vel_y", "vel_y"),
            ("monitor_vel_z", "vel_z"),
            ("monitor_pos_x", "pos_x"),
            ("monitor_pos_y", "pos_y"),
            ("monitor_pos_z", "pos_z"),
            ("monitor_rot_x", "rot_x"),
            ("monitor_rot_y", "rot_y"),
            ("monitor_rot_z", "rot_z"),
        ] {
            if cx.logical(key, &[i])? == Some(true) {
                variables.push(var.to_owned());
            }
        }
        if variables.is_empty() {
            return Err(cx.invalid(
                "monitor_type",
                &[i],
                "the monitor selects no variable (monitor_pmass, monitor_pcount, monitor_vel_x, …)",
            ));
        }
        if phases.is_empty() {
            notes.push(format!(
                "monitor {i} ('{name}'): no monitor_part_phase({i},m) set, so every phase counts"
            ));
        }
        monitors.push(MonitorSpec {
            name,
            kind,
            region_box: [b.0[0], b.0[1], b.0[2], b.1[0], b.1[1], b.1[2]],
            interval,
            phases,
            variables,
            wall: None,
        });
    }
    if !monitors.is_empty() {
        notes.push("monitors: region monitors use the given coordinates (MFiX snaps them to the fluid grid's cell faces); written as <monitor_name>.csv by dem-run --monitors DIR".to_owned());
    }
    Ok((monitors, notes))
}
