//! The Pareto chart: error against wall time, log–log, the front joined and labelled, the
//! threshold over a shaded inaccurate region, tripped guards on a band above the axes, the
//! legend beside the axes.

use plotters::prelude::*;

use super::canvas::{
    Area, DrawResult, INK, Image, MUTED, PALETTE, RED, SUPERSAMPLE, THRESHOLD, font, render, rgb, s,
};
use super::text::{Anchor, Titles, decade_label, decade_unicode, draw_titles, label, label_width};
use crate::StudyError;

/// One point of a Pareto chart.
#[derive(Debug, Clone, PartialEq)]
pub struct ParetoPoint {
    /// Colour index (the contact model in [`Legend::colours`]).
    pub family: usize,
    /// Marker shape (the integrator).
    pub marker: Marker,
    /// Wall time, s.
    pub wall_s: f64,
    /// Headline error; `None` when the guard tripped.
    pub error: Option<f64>,
    /// Short annotation in rich text (`t_c/50`).
    pub note: String,
    /// On the front.
    pub front: bool,
}

/// Marker shapes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    /// Filled disc.
    Circle,
    /// Filled square.
    Square,
}

/// What the colours and marker shapes of a Pareto chart mean.
#[derive(Debug, Clone, PartialEq)]
pub struct Legend {
    /// Per colour index: a first line and an optional smaller second line.
    pub colours: Vec<(String, Option<String>)>,
    /// Marker shapes and their meaning.
    pub markers: Vec<(Marker, String)>,
}

/// Smallest error drawn: an exact 0 (the reference itself) is drawn at this floor.
pub const ERROR_FLOOR: f64 = 1e-6;

/// Where a Pareto chart put things (final pixels), for tests.
#[derive(Debug, Clone, PartialEq)]
pub struct ParetoLayout {
    /// Centre of every point's marker, in the order of the points (unstable ones on the band
    /// above the axes).
    pub markers: Vec<(u32, u32)>,
    /// Height of the threshold line, and the x range of the plot.
    pub threshold_y: u32,
    /// Left and right edge of the plot area.
    pub plot_x: (u32, u32),
}

/// Error against wall time, log–log with 10ⁿ ticks: the Pareto front joined and ringed with
/// `t_c/N` labels, points of tripped guards as crosses on a band above the axes, the error
/// threshold dashed over a shaded inaccurate region, the legend to the right of the axes
/// (colour = contact model, marker = integrator). The height grows with the legend.
///
/// # Errors
/// [`StudyError::Chart`] if plotters fails.
pub fn pareto_chart(
    titles: &Titles,
    legend: &Legend,
    pts: &[ParetoPoint],
    threshold: f64,
) -> Result<(Image, ParetoLayout), StudyError> {
    let top = 66.0 + 19.0 * titles.subtitle.len() as f64;
    let entry = |c: &(String, Option<String>)| if c.1.is_some() { 40.0 } else { 24.0 };
    let legend_h = top
        + 40.0
        + legend.colours.iter().map(entry).sum::<f64>()
        + 36.0
        + 26.0 * legend.markers.len() as f64
        + 14.0
        + 28.0 * 3.0
        + 60.0;
    let (w, h) = (1100u32, legend_h.max(640.0).ceil() as u32);
    let lg = |v: f64| v.log10();
    let xs: Vec<f64> = pts.iter().map(|p| lg(p.wall_s.max(1e-7))).collect();
    let ys: Vec<f64> = pts
        .iter()
        .filter_map(|p| p.error)
        .filter(|e| e.is_finite())
        .map(|e| lg(e.max(ERROR_FLOOR)))
        .chain([lg(threshold)])
        .collect();
    let range = |v: &[f64]| {
        let lo = v.iter().copied().fold(f64::INFINITY, f64::min).floor();
        let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max).ceil();
        if hi > lo { (lo, hi) } else { (lo, lo + 1.0) }
    };
    let (x0, x1) = range(&xs);
    let (y0, y1) = range(&ys);
    let unstable = pts.iter().any(|p| p.error.is_none());
    let floored = pts.iter().any(|p| p.error.is_some_and(|e| e < ERROR_FLOOR));
    // The band of tripped guards sits above the last decade.
    let band = if unstable { 0.45 } else { 0.0 };
    let y_top = y1 + band;
    let y_band = y1 + 0.5 * band;
    let minor = |a: f64, b: f64| {
        let mut v = Vec::new();
        for k in a as i32..b as i32 {
            for m in 2..10 {
                v.push(f64::from(k) + f64::from(m).log10());
            }
        }
        v
    };
    let mut layout = ParetoLayout {
        markers: Vec::new(),
        threshold_y: 0,
        plot_x: (0, 0),
    };
    let img = render(w, h, |root| {
        let (left, right) = root.split_horizontally(s(770.0));
        draw_titles(root, titles)?;
        let mut chart = ChartBuilder::on(&left)
            .margin_top(s(top))
            .margin_right(s(14.0))
            .margin_left(s(12.0))
            .margin_bottom(s(10.0))
            .x_label_area_size(s(62.0))
            .y_label_area_size(s(80.0))
            .build_cartesian_2d(x0..x1, y0..y_top)?;
        // Minor grid lines at 2…9 × 10ⁿ (plotters' light lines are linear subdivisions).
        let faint = RGBColor(236, 236, 236).stroke_width(s(1.0) as u32);
        for v in minor(x0, x1) {
            chart.draw_series([PathElement::new(vec![(v, y0), (v, y1)], faint)])?;
        }
        for v in minor(y0, y1) {
            chart.draw_series([PathElement::new(vec![(x0, v), (x1, v)], faint)])?;
        }
        // Decades only: one label per integer exponent.
        let tick = |v: &f64| {
            if (v - v.round()).abs() < 1e-9 {
                decade_unicode(v.round() as i32)
            } else {
                String::new()
            }
        };
        chart
            .configure_mesh()
            .x_labels((x1 - x0) as usize + 1)
            .y_labels((y1 - y0) as usize + 1)
            .max_light_lines(0)
            .bold_line_style(RGBColor(205, 205, 205).stroke_width(s(1.0) as u32))
            .axis_style(INK.stroke_width(s(1.2) as u32))
            .set_all_tick_mark_size(s(6.0))
            .x_label_formatter(&tick)
            .y_label_formatter(&tick)
            .label_style(font(16.5, INK))
            .y_label_offset(s(4.0))
            .x_desc("wall time (s)")
            .y_desc("headline relative error")
            .axis_desc_style(font(17.5, INK))
            .draw()?;
        let th = lg(threshold);
        // Inaccurate region and threshold.
        let shade = RGBColor(THRESHOLD[0], THRESHOLD[1], THRESHOLD[2]).mix(0.07);
        chart.draw_series([Rectangle::new([(x0, th), (x1, y1)], shade.filled())])?;
        chart.draw_series(DashedLineSeries::new(
            [(x0, th), (x1, th)],
            s(9.0),
            s(5.0),
            rgb(THRESHOLD).stroke_width(s(2.0) as u32),
        ))?;
        if unstable {
            let grey = RGBColor(120, 120, 120);
            chart.draw_series([Rectangle::new(
                [(x0, y1), (x1, y_top)],
                RGBColor(250, 235, 235).filled(),
            )])?;
            chart.draw_series([PathElement::new(
                vec![(x0, y1), (x1, y1)],
                grey.stroke_width(s(1.0) as u32),
            )])?;
            // Named like a tick label, left of the axis, clear of the crosses.
            let (bx, by) = chart.backend_coord(&(x0, y_band));
            label(
                root,
                "unstable",
                (bx - s(9.0), by + s(5.0)),
                15.0,
                rgb(RED),
                Anchor::Right,
            )?;
        }
        let (tx, ty) = chart.backend_coord(&(x1, th));
        let th_text = format!("inaccurate above {} %", threshold * 100.0);
        label(
            root,
            &th_text,
            (tx - s(8.0), ty - s(7.0)),
            15.0,
            rgb(THRESHOLD),
            Anchor::Right,
        )?;
        // Front line, under the markers.
        let pos = |p: &ParetoPoint| match p.error {
            Some(e) if e.is_finite() => (lg(p.wall_s.max(1e-7)), lg(e.max(ERROR_FLOOR))),
            _ => (lg(p.wall_s.max(1e-7)), y_band),
        };
        let mut front: Vec<&ParetoPoint> = pts.iter().filter(|p| p.front).collect();
        front.sort_by(|a, b| a.wall_s.total_cmp(&b.wall_s));
        chart.draw_series(LineSeries::new(
            front.iter().map(|p| pos(p)),
            INK.stroke_width(s(1.6) as u32),
        ))?;
        let r = s(5.5);
        let centres: Vec<(i32, i32)> = pts.iter().map(|p| chart.backend_coord(&pos(p))).collect();
        for (p, &(bx, by)) in pts.iter().zip(&centres) {
            let col = rgb(PALETTE[p.family % PALETTE.len()]);
            layout.markers.push((
                (bx / SUPERSAMPLE as i32) as u32,
                (by / SUPERSAMPLE as i32) as u32,
            ));
            if p.error.is_none() {
                root.draw(&Cross::new((bx, by), r, col.stroke_width(s(2.0) as u32)))?;
                continue;
            }
            marker(root, p.marker, (bx, by), r, col.filled())?;
            if p.front {
                root.draw(&Circle::new(
                    (bx, by),
                    s(9.5),
                    INK.stroke_width(s(1.5) as u32),
                ))?;
            }
        }
        // Front labels, each in the first of four places clear of the markers, the other
        // labels and the threshold text.
        let (tw, _) = root.estimate_text_size(&th_text, &font(15.0, INK))?;
        let mut taken: Vec<(i32, i32, i32, i32)> =
            vec![(tx - s(8.0) - tw as i32, ty - s(22.0), tx, ty - s(4.0))];
        let clear = |b: (i32, i32, i32, i32), taken: &[(i32, i32, i32, i32)]| {
            let hit = |a: (i32, i32, i32, i32)| a.0 < b.2 && b.0 < a.2 && a.1 < b.3 && b.1 < a.3;
            !taken.iter().any(|a| hit(*a))
                && !centres
                    .iter()
                    .any(|&(cx, cy)| hit((cx - r, cy - r, cx + r, cy + r)))
        };
        for (p, &(bx, by)) in pts.iter().zip(&centres) {
            if !p.front || p.error.is_none() {
                continue;
            }
            let (w, hgt) = (label_width(root, &p.note, 14.0)?, s(15.0));
            let d = s(11.0);
            // (left edge of the box, baseline, anchor, anchor x)
            let places = [
                (bx - d - w, by + d + hgt, Anchor::Right, bx - d),
                (bx + d, by - d, Anchor::Left, bx + d),
                (bx + d, by + d + hgt, Anchor::Left, bx + d),
                (bx - d - w, by - d, Anchor::Right, bx - d),
            ];
            let (lx0, ly, anchor, ax) = places
                .into_iter()
                .find(|pl| clear((pl.0, pl.1 - hgt, pl.0 + w, pl.1), &taken))
                .unwrap_or(places[0]);
            taken.push((lx0, ly - hgt, lx0 + w, ly));
            label(root, &p.note, (ax, ly - s(2.0)), 14.0, INK, anchor)?;
        }
        layout.threshold_y = (ty / SUPERSAMPLE as i32) as u32;
        let (px0, _) = chart.backend_coord(&(x0, th));
        layout.plot_x = (
            (px0 / SUPERSAMPLE as i32) as u32,
            (tx / SUPERSAMPLE as i32) as u32,
        );
        // Legend, right of the axes.
        let lx = s(10.0);
        let mut y = s(top + 14.0);
        let heading = |t: &str, y: i32| label(&right, t, (lx, y), 16.0, INK, Anchor::Left);
        heading("contact model (colour)", y)?;
        y += s(26.0);
        for (k, (a, b)) in legend.colours.iter().enumerate() {
            let col = rgb(PALETTE[k % PALETTE.len()]);
            right.draw(&Circle::new((lx + s(7.0), y - s(5.0)), r, col.filled()))?;
            label(&right, a, (lx + s(22.0), y), 14.5, INK, Anchor::Left)?;
            if let Some(b) = b {
                y += s(16.0);
                label(&right, b, (lx + s(22.0), y), 13.0, MUTED, Anchor::Left)?;
            }
            y += s(24.0);
        }
        y += s(12.0);
        heading("integrator (marker)", y)?;
        y += s(26.0);
        for (m, name) in &legend.markers {
            marker(&right, *m, (lx + s(7.0), y - s(5.0)), r, MUTED.filled())?;
            label(&right, name, (lx + s(22.0), y), 14.5, INK, Anchor::Left)?;
            y += s(26.0);
        }
        // The text of a line-sample entry, right of its sample.
        let entry = |t: &str, y: i32| label(&right, t, (lx + s(28.0), y), 14.5, INK, Anchor::Left);
        y += s(14.0);
        right.draw(&PathElement::new(
            vec![(lx - s(4.0), y - s(5.0)), (lx + s(18.0), y - s(5.0))],
            INK.stroke_width(s(1.6) as u32),
        ))?;
        right.draw(&Circle::new(
            (lx + s(7.0), y - s(5.0)),
            s(9.5),
            INK.stroke_width(s(1.5) as u32),
        ))?;
        entry("Pareto front", y)?;
        y += s(28.0);
        for (a, b) in [(-4.0, 8.0), (12.0, 20.0)] {
            right.draw(&PathElement::new(
                vec![(lx + s(a), y - s(5.0)), (lx + s(b), y - s(5.0))],
                rgb(THRESHOLD).stroke_width(s(2.0) as u32),
            ))?;
        }
        entry(&format!("{} % error threshold", threshold * 100.0), y)?;
        if unstable {
            y += s(28.0);
            right.draw(&Cross::new(
                (lx + s(7.0), y - s(5.0)),
                r,
                MUTED.stroke_width(s(2.0) as u32),
            ))?;
            entry("stability guard tripped (top band)", y)?;
        }
        y += s(32.0);
        label(
            &right,
            "point labels: Δt = t_c/N",
            (lx, y),
            13.0,
            MUTED,
            Anchor::Left,
        )?;
        if floored {
            y += s(18.0);
            label(
                &right,
                &format!(
                    "error 0 (the reference run) drawn at {}",
                    decade_label(ERROR_FLOOR.log10().round() as i32)
                ),
                (lx, y),
                13.0,
                MUTED,
                Anchor::Left,
            )?;
        }
        Ok(())
    })?;
    Ok((img, layout))
}

/// A filled marker centred at `c` (drawing pixels).
fn marker(area: &Area<'_>, m: Marker, c: (i32, i32), r: i32, style: ShapeStyle) -> DrawResult<()> {
    match m {
        Marker::Circle => area.draw(&Circle::new(c, r, style))?,
        Marker::Square => {
            let q = r * 9 / 10;
            area.draw(&Rectangle::new(
                [(c.0 - q, c.1 - q), (c.0 + q, c.1 + q)],
                style,
            ))?
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::chart::Rgb;

    fn near(img: &Image, (x, y): (u32, u32), c: Rgb, r: u32) -> bool {
        let d = |a: u8, b: u8| (a as i32 - b as i32).abs() <= 6;
        (y.saturating_sub(r)..=y + r).any(|yy| {
            (x.saturating_sub(r)..=x + r).any(|xx| {
                let p = img.get(xx.min(img.w - 1), yy.min(img.h - 1));
                d(p[0], c[0]) && d(p[1], c[1]) && d(p[2], c[2])
            })
        })
    }

    #[test]
    fn pareto_markers_and_threshold_land_where_the_layout_says() {
        let pts = vec![
            ParetoPoint {
                family: 0,
                wall_s: 1e-3,
                error: Some(0.2),
                note: "t_c/5".into(),
                front: true,
                marker: Marker::Circle,
            },
            ParetoPoint {
                family: 2,
                wall_s: 1e-1,
                error: Some(1e-4),
                note: "t_c/50".into(),
                front: true,
                marker: Marker::Square,
            },
            ParetoPoint {
                family: 3,
                wall_s: 1e-2,
                error: None,
                note: "t_c/2".into(),
                front: false,
                marker: Marker::Circle,
            },
        ];
        let legend = Legend {
            colours: vec![("a".to_string(), Some("b".to_string())); 4],
            markers: vec![(Marker::Circle, "c".into()), (Marker::Square, "s".into())],
        };
        let titles = Titles {
            title: "Test".into(),
            subtitle: vec!["sub".into()],
        };
        let (img, lay) = pareto_chart(&titles, &legend, &pts, 0.05).unwrap();
        assert_eq!((img.w, img.h), (1100, 640));
        // Marker centres carry the family colours.
        assert!(near(&img, lay.markers[0], PALETTE[0], 1));
        assert!(near(&img, lay.markers[1], PALETTE[2], 1));
        // The cross of the tripped point sits on the band above the axes.
        assert!(near(&img, lay.markers[2], PALETTE[3], 2));
        assert!(lay.markers[2].1 < lay.markers[0].1);
        // The larger error is higher up, the longer wall time further right.
        assert!(lay.markers[0].1 < lay.markers[1].1 && lay.markers[0].0 < lay.markers[1].0);
        // The threshold (5 %) lies between the two errors and is drawn dashed: along it,
        // some pixels carry its colour and some do not.
        assert!(lay.markers[0].1 < lay.threshold_y && lay.threshold_y < lay.markers[1].1);
        let on = (lay.plot_x.0 + 5..lay.plot_x.1 - 300)
            .filter(|&x| near(&img, (x, lay.threshold_y), THRESHOLD, 0))
            .count();
        let span = (lay.plot_x.1 - 300 - lay.plot_x.0 - 5) as usize;
        assert!(on > span / 4 && on < span * 9 / 10, "{on} of {span}");
        // Text is drawn from the font: the title area is not blank.
        let inked = (20..120)
            .flat_map(|x| (14..34).map(move |y| (x, y)))
            .filter(|&(x, y)| img.get(x, y)[0] < 128)
            .count();
        assert!(inked > 50, "{inked}");
    }
}
