//! The study's two charts, drawn with `plotters` on its bitmap backend and encoded as PNG:
//! error against wall time with the Pareto front (log–log, 10ⁿ ticks), and the stability map
//! (one panel per method family, cells coloured stable / inaccurate / unstable).
//!
//! Text is DejaVu Sans, embedded from `data/fonts/` and rasterised by plotters' `ab_glyph`
//! backend: no system font is looked up, so a fresh machine draws the same glyphs. Every chart
//! is drawn at [`SUPERSAMPLE`] times its size and averaged down, which anti-aliases lines and
//! markers as well as the glyphs. Labels take `_c` / `_{..}` for subscripts and `^{..}` for
//! superscripts (`t_c/50`, `10^{−3}`): see [`rich_segments`].

use std::path::Path;
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::register_font;

use crate::StudyError;

/// An RGB colour.
pub type Rgb = [u8; 3];

/// Colour of a stable cell.
pub const GREEN: Rgb = [46, 160, 67];
/// Colour of an inaccurate cell.
pub const ORANGE: Rgb = [245, 150, 30];
/// Colour of an unstable cell.
pub const RED: Rgb = [214, 39, 40];
/// Colour of the error threshold line and its label.
pub const THRESHOLD: Rgb = [204, 102, 0];

/// Family colours (matplotlib's tab10).
pub const PALETTE: [Rgb; 10] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [127, 127, 127],
    [188, 189, 34],
    [23, 190, 207],
];

pub(crate) const INK: RGBColor = RGBColor(20, 20, 20);
pub(crate) const MUTED: RGBColor = RGBColor(90, 90, 90);

/// Charts are drawn at this many times their size and averaged down (anti-aliasing).
pub const SUPERSAMPLE: u32 = 2;

/// The font the charts use, registered with plotters under this family name.
pub const FONT_FAMILY: &str = "DejaVu Sans";
const FONT_BYTES: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../data/fonts/DejaVuSans.ttf"
));

/// Register the embedded font (once per process) under [`FONT_FAMILY`] and `sans-serif`.
fn register() -> Result<(), StudyError> {
    static DONE: OnceLock<bool> = OnceLock::new();
    let ok = *DONE.get_or_init(|| {
        register_font(FONT_FAMILY, FontStyle::Normal, FONT_BYTES).is_ok()
            && register_font("sans-serif", FontStyle::Normal, FONT_BYTES).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(StudyError::Chart(
            "the embedded font data/fonts/DejaVuSans.ttf does not parse".into(),
        ))
    }
}

pub(crate) fn rgb(c: Rgb) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

/// Final-size pixels → drawing pixels.
pub(crate) fn s(v: f64) -> i32 {
    (v * SUPERSAMPLE as f64).round() as i32
}

pub(crate) fn font(size: f64, c: RGBColor) -> TextStyle<'static> {
    (FONT_FAMILY, size * SUPERSAMPLE as f64)
        .into_font()
        .color(&c)
}

/// An RGB image of the final size.
#[derive(Debug, Clone, PartialEq)]
pub struct Image {
    /// Width, px.
    pub w: u32,
    /// Height, px.
    pub h: u32,
    /// Row-major RGB bytes.
    pub px: Vec<u8>,
}

impl Image {
    /// The colour at a pixel.
    pub fn get(&self, x: u32, y: u32) -> Rgb {
        let i = ((y * self.w + x) * 3) as usize;
        [self.px[i], self.px[i + 1], self.px[i + 2]]
    }

    /// Encode as PNG.
    ///
    /// # Errors
    /// [`StudyError::Write`].
    pub fn write_png(&self, path: &Path) -> Result<(), StudyError> {
        let werr = |e: &dyn std::fmt::Display| StudyError::Write {
            path: path.display().to_string(),
            msg: e.to_string(),
        };
        let f = std::fs::File::create(path).map_err(|e| werr(&e))?;
        let mut enc = png::Encoder::new(std::io::BufWriter::new(f), self.w, self.h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc.write_header().map_err(|e| werr(&e))?;
        w.write_image_data(&self.px).map_err(|e| werr(&e))?;
        w.finish().map_err(|e| werr(&e))
    }
}

pub(crate) type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;
pub(crate) type DrawResult<T> = Result<T, Box<dyn std::error::Error>>;

/// Draw on a white `w` × `h` canvas (final pixels) at [`SUPERSAMPLE`]× and average down.
pub(crate) fn render(
    w: u32,
    h: u32,
    draw: impl FnOnce(&Area<'_>) -> DrawResult<()>,
) -> Result<Image, StudyError> {
    register()?;
    let k = SUPERSAMPLE;
    let (bw, bh) = (w * k, h * k);
    let mut buf = vec![255u8; (bw * bh * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (bw, bh)).into_drawing_area();
        let cerr = |e: &dyn std::fmt::Display| StudyError::Chart(e.to_string());
        root.fill(&WHITE).map_err(|e| cerr(&e))?;
        draw(&root).map_err(|e| cerr(&e))?;
        root.present().map_err(|e| cerr(&e))?;
    }
    let mut px = vec![0u8; (w * h * 3) as usize];
    for y in 0..h {
        for x in 0..w {
            for c in 0..3 {
                let mut sum = 0u32;
                for dy in 0..k {
                    for dx in 0..k {
                        sum += buf[(((y * k + dy) * bw + x * k + dx) * 3 + c) as usize] as u32;
                    }
                }
                px[((y * w + x) * 3 + c) as usize] = ((sum + k * k / 2) / (k * k)) as u8;
            }
        }
    }
    Ok(Image { w, h, px })
}

/// Script of a piece of rich text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Script {
    /// On the baseline.
    Normal,
    /// Lowered and smaller.
    Sub,
    /// Raised and smaller.
    Super,
}

/// Split `t` into pieces: `_x` / `^x` make the one character x a sub- / superscript,
/// `_{..}` / `^{..}` the braced text.
pub fn rich_segments(t: &str) -> Vec<(String, Script)> {
    let mut out: Vec<(String, Script)> = Vec::new();
    let mut push = |s: String, k: Script| {
        if s.is_empty() {
            return;
        }
        match out.last_mut() {
            Some((last, lk)) if *lk == k => last.push_str(&s),
            _ => out.push((s, k)),
        }
    };
    let mut it = t.chars().peekable();
    while let Some(c) = it.next() {
        let k = match c {
            '_' => Script::Sub,
            '^' => Script::Super,
            _ => {
                push(c.to_string(), Script::Normal);
                continue;
            }
        };
        match it.next() {
            Some('{') => {
                let mut s = String::new();
                for d in it.by_ref() {
                    if d == '}' {
                        break;
                    }
                    s.push(d);
                }
                push(s, k);
            }
            Some(d) => push(d.to_string(), k),
            None => push(c.to_string(), Script::Normal),
        }
    }
    out
}

/// Horizontal anchor of a label.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Anchor {
    Left,
    Centre,
    Right,
}

/// Draw rich text with its baseline at `y` (drawing pixels); returns its width.
///
/// plotters' ab_glyph backend puts the baseline of top-anchored text half a font size
/// below the anchor; the pieces are placed from that.
pub(crate) fn label(
    area: &Area<'_>,
    t: &str,
    (x, y): (i32, i32),
    size: f64,
    c: RGBColor,
    anchor: Anchor,
) -> DrawResult<i32> {
    let segs = rich_segments(t);
    let px = size * SUPERSAMPLE as f64;
    let small = 0.72 * size;
    let mut pieces = Vec::new();
    let mut width = 0i32;
    for (s, k) in &segs {
        let (sz, shift) = match k {
            Script::Normal => (size, 0.0),
            Script::Sub => (small, 0.22 * px),
            Script::Super => (small, -0.38 * px),
        };
        let style = font(sz, c);
        let (w, _) = area.estimate_text_size(s, &style)?;
        pieces.push((s.as_str(), style, sz * SUPERSAMPLE as f64, shift, width));
        width += w as i32;
    }
    let x0 = match anchor {
        Anchor::Left => x,
        Anchor::Centre => x - width / 2,
        Anchor::Right => x - width,
    };
    for (s, style, spx, shift, off) in pieces {
        let top = y as f64 + shift - spx / 2.0;
        area.draw(&Text::new(s, (x0 + off, top.round() as i32), style))?;
    }
    Ok(width)
}

/// `10^{k}` with a true minus sign.
pub fn decade_label(k: i32) -> String {
    if k < 0 {
        format!("10^{{−{}}}", -k)
    } else {
        format!("10^{{{k}}}")
    }
}

/// `10ⁿ` in Unicode superscripts (for plotters' own tick labels).
pub fn decade_unicode(k: i32) -> String {
    const SUP: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s = String::from("10");
    if k < 0 {
        s.push('⁻');
    }
    for d in k.unsigned_abs().to_string().bytes() {
        s.push(SUP[(d - b'0') as usize]);
    }
    s
}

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

/// Title and subtitle of a chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Titles {
    /// Bold-ish headline.
    pub title: String,
    /// Lines under it, smaller.
    pub subtitle: Vec<String>,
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

/// The title and subtitle lines at the top left of a chart.
pub(crate) fn draw_titles(root: &Area<'_>, titles: &Titles) -> DrawResult<()> {
    label(
        root,
        &titles.title,
        (s(24.0), s(32.0)),
        23.0,
        INK,
        Anchor::Left,
    )?;
    for (i, line) in titles.subtitle.iter().enumerate() {
        let y = s(55.0 + 19.0 * i as f64);
        label(root, line, (s(24.0), y), 15.0, MUTED, Anchor::Left)?;
    }
    Ok(())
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

/// Width of rich text (drawing pixels), as [`label`] draws it.
fn label_width(area: &Area<'_>, t: &str, size: f64) -> DrawResult<i32> {
    let mut w = 0;
    for (seg, k) in rich_segments(t) {
        let sz = if k == Script::Normal {
            size
        } else {
            0.72 * size
        };
        w += area.estimate_text_size(&seg, &font(sz, INK))?.0 as i32;
    }
    Ok(w)
}

/// One panel of the stability map: rows = size ratios, columns = dt factors.
#[derive(Debug, Clone, PartialEq)]
pub struct MapPanel {
    /// Title (the family in words, two lines).
    pub title: (String, String),
    /// Column headers (dt factors N of Δt = t_c/N).
    pub dt_factors: Vec<f64>,
    /// Row headers (size ratios), bottom to top.
    pub ratios: Vec<f64>,
    /// Cell colour per (ratio index, dt index); `None` = not run.
    pub cells: Vec<Vec<Option<Rgb>>>,
}

const MAP_COLS: usize = 3;
const PANEL: (f64, f64) = (385.0, 300.0);
const MAP_TOP: f64 = 100.0;
const MAP_LEFT: f64 = 30.0;

/// The pixel rectangle [x0, x1) × [y0, y1) (final pixels) of cell (ri, ci) of panel k.
pub fn map_cell(k: usize, p: &MapPanel, ri: usize, ci: usize) -> (f64, f64, f64, f64) {
    let ox = MAP_LEFT + (k % MAP_COLS) as f64 * PANEL.0;
    let oy = MAP_TOP + (k / MAP_COLS) as f64 * PANEL.1;
    let (gx, gy) = (ox + 62.0, oy + 48.0);
    let (gw, gh) = (PANEL.0 - 62.0 - 18.0, PANEL.1 - 48.0 - 62.0);
    let nc = p.dt_factors.len().max(1) as f64;
    let nr = p.ratios.len().max(1) as f64;
    let (cw, ch) = (gw / nc, gh / nr);
    let x = gx + ci as f64 * cw;
    let y = gy + (nr - 1.0 - ri as f64) * ch;
    (x, y, x + cw, y + ch)
}

fn fmt_num(v: f64) -> String {
    format!("{v}")
}

/// The stability map: one panel per family, three per row, the status colours explained in
/// a legend under the panels.
///
/// # Errors
/// [`StudyError::Chart`] if plotters fails.
pub fn stability_map(
    titles: &Titles,
    legend: &[(Rgb, String)],
    panels: &[MapPanel],
) -> Result<Image, StudyError> {
    let rows = panels.len().div_ceil(MAP_COLS).max(1);
    let w = (MAP_LEFT + MAP_COLS as f64 * PANEL.0 + 10.0) as u32;
    let h = (MAP_TOP + rows as f64 * PANEL.1 + 50.0) as u32;
    render(w, h, |root| {
        draw_titles(root, titles)?;
        for (k, p) in panels.iter().enumerate() {
            let (gx0, _, _, _) = map_cell(k, p, 0, 0);
            let (_, gy0, _, _) = map_cell(k, p, p.ratios.len().saturating_sub(1), 0);
            let (_, _, gx1, gy1) = map_cell(k, p, 0, p.dt_factors.len().saturating_sub(1));
            label(
                root,
                &p.title.0,
                (s(gx0), s(gy0 - 26.0)),
                13.5,
                INK,
                Anchor::Left,
            )?;
            label(
                root,
                &p.title.1,
                (s(gx0), s(gy0 - 10.0)),
                12.0,
                MUTED,
                Anchor::Left,
            )?;
            for (ri, row) in p.cells.iter().enumerate() {
                for (ci, cell) in row.iter().enumerate() {
                    let (x0, y0, x1, y1) = map_cell(k, p, ri, ci);
                    let r = [(s(x0 + 1.0), s(y0 + 1.0)), (s(x1 - 1.0), s(y1 - 1.0))];
                    match cell {
                        Some(c) => root.draw(&Rectangle::new(r, rgb(*c).filled()))?,
                        None => root.draw(&Rectangle::new(
                            r,
                            RGBColor(190, 190, 190).stroke_width(s(1.0) as u32),
                        ))?,
                    }
                }
            }
            for (ci, f) in p.dt_factors.iter().enumerate() {
                let (x0, _, x1, _) = map_cell(k, p, 0, ci);
                let x = s(0.5 * (x0 + x1));
                label(
                    root,
                    &fmt_num(*f),
                    (x, s(gy1 + 17.0)),
                    12.5,
                    INK,
                    Anchor::Centre,
                )?;
            }
            for (ri, r) in p.ratios.iter().enumerate() {
                let (_, y0, _, y1) = map_cell(k, p, ri, 0);
                let y = s(0.5 * (y0 + y1) + 4.5);
                label(
                    root,
                    &fmt_num(*r),
                    (s(gx0 - 7.0), y),
                    12.5,
                    INK,
                    Anchor::Right,
                )?;
            }
            label(
                root,
                "N in Δt = t_c/N",
                (s(0.5 * (gx0 + gx1)), s(gy1 + 38.0)),
                13.0,
                INK,
                Anchor::Centre,
            )?;
            let ystyle = font(13.0, INK).transform(FontTransform::Rotate270);
            root.draw(&Text::new(
                "size ratio",
                (s(gx0 - 44.0), s(0.5 * (gy0 + gy1) + 30.0)),
                ystyle,
            ))?;
        }
        let ly = s(MAP_TOP + rows as f64 * PANEL.1 + 22.0);
        let mut x = s(MAP_LEFT + 62.0);
        for (c, name) in legend {
            root.draw(&Rectangle::new(
                [(x, ly - s(13.0)), (x + s(22.0), ly + s(3.0))],
                rgb(*c).filled(),
            ))?;
            let tw = label(root, name, (x + s(30.0), ly), 14.0, INK, Anchor::Left)?;
            x += s(30.0) + tw + s(34.0);
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rich_text_splits_sub_and_superscripts() {
        assert_eq!(
            rich_segments("t_c/50"),
            vec![
                ("t".to_string(), Script::Normal),
                ("c".to_string(), Script::Sub),
                ("/50".to_string(), Script::Normal)
            ]
        );
        assert_eq!(
            rich_segments(&decade_label(-3)),
            vec![
                ("10".to_string(), Script::Normal),
                ("−3".to_string(), Script::Super)
            ]
        );
        assert_eq!(
            rich_segments("a_"),
            vec![("a_".to_string(), Script::Normal)]
        );
        assert_eq!(decade_unicode(-12), "10⁻¹²");
        assert_eq!(decade_unicode(0), "10⁰");
    }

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

    #[test]
    fn map_cells_carry_their_status_colours_and_the_png_its_size() {
        let p = MapPanel {
            title: ("a".into(), "b".into()),
            dt_factors: vec![5.0, 50.0],
            ratios: vec![1.0, 10.0],
            cells: vec![vec![Some(GREEN), Some(RED)], vec![Some(ORANGE), None]],
        };
        let titles = Titles {
            title: "t".into(),
            subtitle: vec![],
        };
        let legend = vec![(GREEN, "stable".to_string())];
        let img = stability_map(&titles, &legend, &[p.clone(), p.clone()]).unwrap();
        for k in 0..2 {
            for (ri, ci, c) in [
                (0, 0, Some(GREEN)),
                (0, 1, Some(RED)),
                (1, 0, Some(ORANGE)),
                (1, 1, None),
            ] {
                let (x0, y0, x1, y1) = map_cell(k, &p, ri, ci);
                let mid = (((x0 + x1) / 2.0) as u32, ((y0 + y1) / 2.0) as u32);
                assert_eq!(img.get(mid.0, mid.1), c.unwrap_or([255, 255, 255]));
            }
        }
        let dir = std::env::temp_dir().join(format!("polydem-study-png-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("m.png");
        img.write_png(&path).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
        let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
        assert_eq!((w, h), (img.w, img.h));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
