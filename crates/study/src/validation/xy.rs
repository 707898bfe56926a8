//! Line-and-marker charts for the validation page: one or more panels side by side, each
//! with its own axes and its legend under it. Drawn with the study's rendering (plotters'
//! bitmap backend at [`crate::chart::SUPERSAMPLE`]×, DejaVu Sans embedded, averaged down),
//! so the validation charts look like the study's.

use plotters::prelude::*;

use crate::StudyError;
use crate::chart::{
    Anchor, Area, DrawResult, INK, Image, Rgb, Titles, draw_titles, font, label, render, rgb, s,
};

/// Marker shapes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    /// Filled disc.
    Disc,
    /// Open ring.
    Ring,
    /// Filled square.
    Square,
    /// Open triangle.
    Triangle,
    /// Diagonal cross.
    Cross,
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// A solid line.
    Line,
    /// A dashed line.
    Dashed,
    /// Markers only.
    Points(Shape),
    /// A solid line through markers.
    LinePoints(Shape),
}

/// One series of a panel.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// Colour.
    pub colour: Rgb,
    /// Line, markers or both.
    pub style: Style,
    /// (x, y) points.
    pub points: Vec<(f64, f64)>,
    /// Half-height of an error bar at each point (same length as `points`), or empty.
    pub y_err: Vec<f64>,
}

impl Series {
    /// A series without error bars.
    pub fn new(
        label: impl Into<String>,
        colour: Rgb,
        style: Style,
        points: Vec<(f64, f64)>,
    ) -> Self {
        Self {
            label: label.into(),
            colour,
            style,
            points,
            y_err: Vec::new(),
        }
    }
}

/// One panel: axes, ranges and series.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// Heading above the plot (may be empty).
    pub heading: String,
    /// x-axis text.
    pub x_label: String,
    /// y-axis text.
    pub y_label: String,
    /// x range.
    pub x_range: (f64, f64),
    /// y range.
    pub y_range: (f64, f64),
    /// The series, drawn in order (later ones on top).
    pub series: Vec<Series>,
}

const PANEL_W: f64 = 560.0;
const PLOT_H: f64 = 430.0;
const ROW_H: f64 = 21.0;

/// Series with an empty label are drawn but left out of the legend.
fn legend_rows(p: &Panel) -> usize {
    p.series.iter().filter(|s| !s.label.is_empty()).count()
}

/// Draw `panels` side by side under `titles`.
///
/// # Errors
/// [`StudyError::Chart`] if plotters fails.
pub fn figure(titles: &Titles, panels: &[Panel]) -> Result<Image, StudyError> {
    let top = 70.0 + 19.0 * titles.subtitle.len() as f64;
    let rows = panels.iter().map(legend_rows).max().unwrap_or(0);
    let legend_h = 16.0 + ROW_H * rows as f64;
    let w = (PANEL_W * panels.len().max(1) as f64 + 20.0).ceil() as u32;
    let h = (top + PLOT_H + legend_h + 14.0).ceil() as u32;
    render(w, h, |root| {
        draw_titles(root, titles)?;
        for (k, p) in panels.iter().enumerate() {
            let x0 = 10.0 + PANEL_W * k as f64;
            let area = root.clone().shrink(
                (s(x0), s(top)),
                (s(PANEL_W) as u32, s(PLOT_H + legend_h) as u32),
            );
            panel(root, &area, p, (x0, top))?;
        }
        Ok(())
    })
}

fn panel(root: &Area<'_>, area: &Area<'_>, p: &Panel, (x0, top): (f64, f64)) -> DrawResult<()> {
    let (plot, _) = area.split_vertically(s(PLOT_H));
    let head = if p.heading.is_empty() { 8.0 } else { 30.0 };
    if !p.heading.is_empty() {
        label(
            root,
            &p.heading,
            (s(x0 + 70.0), s(top + 18.0)),
            16.5,
            INK,
            Anchor::Left,
        )?;
    }
    let mut chart = ChartBuilder::on(&plot)
        .margin_top(s(head))
        .margin_right(s(18.0))
        .margin_left(s(6.0))
        .x_label_area_size(s(52.0))
        .y_label_area_size(s(66.0))
        .build_cartesian_2d(p.x_range.0..p.x_range.1, p.y_range.0..p.y_range.1)?;
    chart
        .configure_mesh()
        .x_labels(8)
        .y_labels(8)
        .max_light_lines(1)
        .light_line_style(RGBColor(242, 242, 242).stroke_width(s(1.0) as u32))
        .bold_line_style(RGBColor(214, 214, 214).stroke_width(s(1.0) as u32))
        .axis_style(INK.stroke_width(s(1.2) as u32))
        .set_all_tick_mark_size(s(5.0))
        .label_style(font(14.5, INK))
        .x_desc(p.x_label.as_str())
        .y_desc(p.y_label.as_str())
        .axis_desc_style(font(16.0, INK))
        .draw()?;
    let r = s(4.5);
    for ser in &p.series {
        let col = rgb(ser.colour);
        let line = col.stroke_width(s(2.0) as u32);
        // Lines are drawn in runs of consecutive points inside the ranges (plotters would
        // draw a line leaving the plot along its edge).
        let inside = |&(x, y): &(f64, f64)| {
            x >= p.x_range.0 && x <= p.x_range.1 && y >= p.y_range.0 && y <= p.y_range.1
        };
        let runs = ser.points.split(|q| !inside(q)).filter(|r| r.len() >= 2);
        for run in runs {
            match ser.style {
                Style::Line | Style::LinePoints(_) => {
                    chart.draw_series(LineSeries::new(run.iter().copied(), line))?;
                }
                Style::Dashed => {
                    chart.draw_series(DashedLineSeries::new(
                        run.iter().copied(),
                        s(8.0),
                        s(5.0),
                        line,
                    ))?;
                }
                Style::Points(_) => {}
            }
        }
        for (i, &(x, y)) in ser.points.iter().enumerate() {
            if let Some(&e) = ser.y_err.get(i) {
                chart.draw_series([PathElement::new(
                    vec![(x, y - e), (x, y + e)],
                    col.stroke_width(s(1.5) as u32),
                )])?;
            }
        }
        if let Style::Points(shape) | Style::LinePoints(shape) = ser.style {
            for pt in ser.points.iter().filter(|q| inside(q)) {
                let c = chart.backend_coord(pt);
                marker(root, shape, c, r, col)?;
            }
        }
    }
    // Legend under the plot.
    let lx = s(x0 + 74.0);
    let mut y = s(top + PLOT_H + 14.0);
    for ser in p.series.iter().filter(|s| !s.label.is_empty()) {
        let col = rgb(ser.colour);
        let (a, b) = (lx, lx + s(26.0));
        let mid = y - s(5.0);
        match ser.style {
            Style::Line | Style::LinePoints(_) => {
                root.draw(&PathElement::new(
                    vec![(a, mid), (b, mid)],
                    col.stroke_width(s(2.0) as u32),
                ))?;
            }
            Style::Dashed => {
                for (u, v) in [(0.0, 9.0), (14.0, 26.0)] {
                    root.draw(&PathElement::new(
                        vec![(a + s(u), mid), (a + s(v), mid)],
                        col.stroke_width(s(2.0) as u32),
                    ))?;
                }
            }
            Style::Points(_) => {}
        }
        if let Style::Points(shape) | Style::LinePoints(shape) = ser.style {
            marker(root, shape, (a + s(13.0), mid), r, col)?;
        }
        let t = if ser.y_err.is_empty() {
            ser.label.clone()
        } else {
            format!("{} (bars: ±1 sd)", ser.label)
        };
        label(root, &t, (b + s(10.0), y), 14.0, INK, Anchor::Left)?;
        y += s(ROW_H);
    }
    Ok(())
}

fn marker(area: &Area<'_>, m: Shape, c: (i32, i32), r: i32, col: RGBColor) -> DrawResult<()> {
    let thin = col.stroke_width(s(1.6) as u32);
    match m {
        Shape::Disc => area.draw(&Circle::new(c, r, col.filled()))?,
        Shape::Ring => area.draw(&Circle::new(c, r, thin))?,
        Shape::Square => {
            let q = r * 9 / 10;
            area.draw(&Rectangle::new(
                [(c.0 - q, c.1 - q), (c.0 + q, c.1 + q)],
                col.filled(),
            ))?
        }
        Shape::Triangle => {
            let h = r + r / 4;
            area.draw(&PathElement::new(
                vec![
                    (c.0, c.1 - h),
                    (c.0 + h, c.1 + h * 3 / 4),
                    (c.0 - h, c.1 + h * 3 / 4),
                    (c.0, c.1 - h),
                ],
                thin,
            ))?
        }
        Shape::Cross => area.draw(&Cross::new(c, r, thin))?,
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::chart::PALETTE;

    #[test]
    fn a_two_panel_figure_has_its_size_and_draws_its_series() {
        let titles = Titles {
            title: "t".into(),
            subtitle: vec!["s".into()],
        };
        let pan = |c: Rgb| Panel {
            heading: "h".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            x_range: (0.0, 1.0),
            y_range: (0.0, 1.0),
            series: vec![
                Series::new("line", c, Style::Line, vec![(0.0, 0.0), (1.0, 1.0)]),
                Series::new("dots", c, Style::Points(Shape::Disc), vec![(0.5, 0.2)]),
            ],
        };
        let img = figure(&titles, &[pan(PALETTE[0]), pan(PALETTE[3])]).unwrap();
        assert_eq!(img.w, (2.0 * PANEL_W + 20.0) as u32);
        // Both colours are present somewhere in the image.
        for c in [PALETTE[0], PALETTE[3]] {
            let found = (0..img.h).any(|y| (0..img.w).any(|x| img.get(x, y) == c));
            assert!(found, "{c:?} not drawn");
        }
    }
}
