//! The default viewer layouts (Rerun blueprints) our recordings carry, one per stage, so a
//! recording opens on what matters instead of Rerun's automatic grid of every entity.
//!
//! - [`dem_run`]: the 3-D view of `world/` (walls and particles) on the left, two thirds of
//!   the width, with the effective scene in a second tab; on the right the diameter
//!   histogram of each phase (`histograms/phase_<m>`) above the `stats/*` time series
//!   (particles, kinetic energy, contacts, largest overlap ratio), and below them one time
//!   series per particle monitor (`monitors/<name>/*`) when the scene has any; the
//!   `sim_time` timeline.
//! - [`psd_sample`]: one row per phase (`psd/<name>/`): the sampled histogram, the exact
//!   expected counts, the exact pdf (counts per bin), and the summary table.
//! - [`seed_lattice`]: the 3-D view of the geometry and the seeded particles, with the
//!   seeding report beside it.
//!
//! The blueprint is written at the start of the file and activated when it is opened
//! (`Recording::create_with`); the side panels start collapsed, the time panel expanded.
//! Every view names its entities through [`crate::entity`], where the loggers take them.

use rerun::blueprint::components::PanelState;
use rerun::blueprint::{
    BarChartView, Blueprint, BlueprintPanel, ContainerLike, Horizontal, SelectionPanel,
    Spatial2DView, Spatial3DView, Tabs, TextDocumentView, TimePanel, TimeSeriesView, Vertical,
};

use crate::entity::{self, origin, stats};

/// Which stage's layout a recording gets.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Layout {
    /// `dem-run`: the phases (1-based) whose histograms are logged, and the scene's monitors.
    DemRun {
        /// Phase ids.
        phases: Vec<u32>,
        /// Monitor names (`monitors/<name>/`), in the scene's order.
        monitors: Vec<String>,
    },
    /// `psd-sample`: the names of the `psd/<name>/` groups (e.g. `phase_1`).
    PsdSample {
        /// Group names.
        groups: Vec<String>,
    },
    /// `seed-lattice`.
    SeedLattice,
}

impl Layout {
    /// The blueprint of this layout.
    pub fn blueprint(&self) -> Blueprint {
        match self {
            Layout::DemRun { phases, monitors } => dem_run(phases, monitors),
            Layout::PsdSample { groups } => psd_sample(groups),
            Layout::SeedLattice => seed_lattice(),
        }
    }
}

fn panels(root: impl Into<ContainerLike>, timeline: &str) -> Blueprint {
    Blueprint::new(root)
        .with_auto_views(false)
        .with_auto_layout(false)
        .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
        .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
        .with_time_panel(
            TimePanel::new()
                .with_state(PanelState::Expanded)
                .with_timeline(timeline),
        )
}

/// The `dem-run` layout (see the module docs).
pub fn dem_run(phases: &[u32], monitors: &[String]) -> Blueprint {
    let world = Tabs::new([
        Spatial3DView::new("walls and particles")
            .with_origin(origin(entity::world::ROOT))
            .into(),
        TextDocumentView::new("scene")
            .with_origin(origin(entity::SCENE))
            .with_contents(["$origin"])
            .into(),
    ]);
    let hists = Horizontal::new(phases.iter().map(|m| {
        BarChartView::new(format!("diameters, phase {m} (mm)"))
            .with_origin(origin(&entity::histograms::phase(*m)))
            .with_contents(["$origin"])
            .into()
    }));
    let series = |path: &str, title: &str| -> ContainerLike {
        TimeSeriesView::new(title)
            .with_origin(origin(path))
            .with_contents(["$origin"])
            .into()
    };
    let stats = Vertical::new([
        Horizontal::new([
            series(stats::PARTICLES, "particles"),
            series(stats::CONTACTS, "contacts"),
        ])
        .into(),
        Horizontal::new([
            series(stats::KINETIC_ENERGY, "kinetic energy (J)"),
            series(stats::MAX_OVERLAP_RATIO, "largest overlap / d"),
        ])
        .into(),
    ]);
    let right = if monitors.is_empty() {
        Vertical::new([hists.into(), stats.into()]).with_row_shares([1.0, 2.0])
    } else {
        // One time series per monitor, all its variables, in a row below the stats.
        let mons = Horizontal::new(monitors.iter().map(|m| {
            TimeSeriesView::new(format!("monitor {m}"))
                .with_origin(origin(&entity::monitors::monitor(m)))
                .with_contents(["$origin/**"])
                .into()
        }));
        Vertical::new([hists.into(), stats.into(), mons.into()]).with_row_shares([1.0, 2.0, 1.0])
    };
    panels(
        Horizontal::new([world.into(), right.into()]).with_column_shares([2.0, 1.0]),
        "sim_time",
    )
}

/// The `psd-sample` layout (see the module docs).
pub fn psd_sample(groups: &[String]) -> Blueprint {
    let rows = groups.iter().map(|g| {
        Horizontal::new([
            BarChartView::new(format!("{g}: sampled counts per bin (mm)"))
                .with_origin(origin(&entity::psd::histogram(g)))
                .with_contents(["$origin"])
                .into(),
            BarChartView::new(format!("{g}: exact expected counts (mm)"))
                .with_origin(origin(&entity::psd::expected(g)))
                .with_contents(["$origin"])
                .into(),
            Spatial2DView::new(format!("{g}: exact pdf, counts per bin (mm)"))
                .with_origin(origin(&entity::psd::pdf(g)))
                .with_contents(["$origin"])
                .into(),
            TextDocumentView::new(format!("{g}: summary"))
                .with_origin(origin(&entity::psd::summary(g)))
                .with_contents(["$origin"])
                .into(),
        ])
        .into()
    });
    panels(Vertical::new(rows), "step")
}

/// The `seed-lattice` layout (see the module docs).
pub fn seed_lattice() -> Blueprint {
    panels(
        Horizontal::new([
            Spatial3DView::new("seeded particles")
                .with_origin("/")
                .with_contents([
                    format!("+ {}/**", origin(entity::world::ROOT)),
                    format!("+ {}", origin(entity::seed::PARTICLES)),
                ])
                .into(),
            TextDocumentView::new("seeding report")
                .with_origin(origin(entity::seed::REPORT))
                .with_contents(["$origin"])
                .into(),
        ])
        .with_column_shares([3.0, 1.0]),
        "sim_time",
    )
}
