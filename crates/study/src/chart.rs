//! A tiny rasteriser (RGB canvas, lines, markers, rectangles, 5×7 text) and the study's two
//! charts: error against wall time with the Pareto front, and the stability map.

use std::path::Path;

use crate::StudyError;
use crate::font::glyph;

/// An RGB colour.
pub type Rgb = [u8; 3];

/// Colour of a stable cell / point.
pub const GREEN: Rgb = [46, 160, 67];
/// Colour of an inaccurate cell / point.
pub const ORANGE: Rgb = [245, 150, 30];
/// Colour of an unstable cell / point.
pub const RED: Rgb = [214, 39, 40];
const BLACK: Rgb = [0, 0, 0];
const GREY: Rgb = [200, 200, 200];
const WHITE: Rgb = [255, 255, 255];

/// Family colours (tab10).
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

/// An RGB image.
#[derive(Debug, Clone, PartialEq)]
pub struct Canvas {
    /// Width, px.
    pub w: usize,
    /// Height, px.
    pub h: usize,
    /// Row-major RGB bytes.
    pub px: Vec<u8>,
}

impl Canvas {
    /// A white canvas.
    pub fn new(w: usize, h: usize) -> Self {
        Self {
            w,
            h,
            px: vec![255; w * h * 3],
        }
    }

    /// Set one pixel (ignored outside).
    pub fn set(&mut self, x: i64, y: i64, c: Rgb) {
        if x < 0 || y < 0 || x >= self.w as i64 || y >= self.h as i64 {
            return;
        }
        let i = (y as usize * self.w + x as usize) * 3;
        self.px[i..i + 3].copy_from_slice(&c);
    }

    /// The colour at a pixel.
    pub fn get(&self, x: usize, y: usize) -> Rgb {
        let i = (y * self.w + x) * 3;
        [self.px[i], self.px[i + 1], self.px[i + 2]]
    }

    /// Filled rectangle [x0, x1) × [y0, y1).
    pub fn rect(&mut self, x0: i64, y0: i64, x1: i64, y1: i64, c: Rgb) {
        for y in y0..y1 {
            for x in x0..x1 {
                self.set(x, y, c);
            }
        }
    }

    /// Line of width `w` px (Bresenham, square pen); every `dash`-th run of 6 px skipped
    /// when `dash` is set.
    #[allow(clippy::too_many_arguments)]
    pub fn line(&mut self, x0: f64, y0: f64, x1: f64, y1: f64, w: i64, c: Rgb, dash: bool) {
        let (mut x, mut y) = (x0.round() as i64, y0.round() as i64);
        let (xe, ye) = (x1.round() as i64, y1.round() as i64);
        let dx = (xe - x).abs();
        let dy = -(ye - y).abs();
        let (sx, sy) = (if x < xe { 1 } else { -1 }, if y < ye { 1 } else { -1 });
        let mut err = dx + dy;
        let mut n = 0i64;
        loop {
            if !dash || (n / 6) % 2 == 0 {
                let o = w / 2;
                self.rect(x - o, y - o, x - o + w, y - o + w, c);
            }
            n += 1;
            if x == xe && y == ye {
                break;
            }
            let e2 = 2 * err;
            if e2 >= dy {
                err += dy;
                x += sx;
            }
            if e2 <= dx {
                err += dx;
                y += sy;
            }
        }
    }

    /// Filled disc.
    pub fn disc(&mut self, cx: f64, cy: f64, r: f64, c: Rgb) {
        let ri = r.ceil() as i64;
        let (x0, y0) = (cx.round() as i64, cy.round() as i64);
        for dy in -ri..=ri {
            for dx in -ri..=ri {
                if ((dx * dx + dy * dy) as f64) <= r * r {
                    self.set(x0 + dx, y0 + dy, c);
                }
            }
        }
    }

    /// Ring (circle outline) of width 2.
    pub fn ring(&mut self, cx: f64, cy: f64, r: f64, c: Rgb) {
        let ri = r.ceil() as i64 + 2;
        let (x0, y0) = (cx.round() as i64, cy.round() as i64);
        for dy in -ri..=ri {
            for dx in -ri..=ri {
                let d = ((dx * dx + dy * dy) as f64).sqrt();
                if (d - r).abs() <= 1.0 {
                    self.set(x0 + dx, y0 + dy, c);
                }
            }
        }
    }

    /// A cross marker.
    pub fn cross(&mut self, cx: f64, cy: f64, r: f64, c: Rgb) {
        self.line(cx - r, cy - r, cx + r, cy + r, 2, c, false);
        self.line(cx - r, cy + r, cx + r, cy - r, 2, c, false);
    }

    /// Text with its top-left corner at (x, y), glyphs scaled by `s` (6·s px per char).
    pub fn text(&mut self, x: i64, y: i64, s: i64, t: &str, c: Rgb) {
        for (k, ch) in t.chars().enumerate() {
            let g = glyph(ch);
            let ox = x + k as i64 * 6 * s;
            for (row, bits) in g.iter().enumerate() {
                for col in 0..5 {
                    if bits & (0x10 >> col) != 0 {
                        self.rect(
                            ox + col * s,
                            y + row as i64 * s,
                            ox + (col + 1) * s,
                            y + (row as i64 + 1) * s,
                            c,
                        );
                    }
                }
            }
        }
    }

    /// Width of `t` in px at scale `s`.
    pub fn text_width(t: &str, s: i64) -> i64 {
        t.chars().count() as i64 * 6 * s - s
    }

    /// Text rotated a quarter turn anticlockwise (for a y-axis title), its glyphs' tops to
    /// the left, starting at the bottom (x, y).
    pub fn text_vertical(&mut self, x: i64, y: i64, s: i64, t: &str, c: Rgb) {
        for (k, ch) in t.chars().enumerate() {
            let g = glyph(ch);
            let oy = y - k as i64 * 6 * s;
            for (row, bits) in g.iter().enumerate() {
                for col in 0..5 {
                    if bits & (0x10 >> col) != 0 {
                        let px = x + row as i64 * s;
                        let py = oy - (col + 1) * s;
                        self.rect(px, py, px + s, py + s, c);
                    }
                }
            }
        }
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
        let mut enc = png::Encoder::new(std::io::BufWriter::new(f), self.w as u32, self.h as u32);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc.write_header().map_err(|e| werr(&e))?;
        w.write_image_data(&self.px).map_err(|e| werr(&e))?;
        w.finish().map_err(|e| werr(&e))
    }
}

/// `1e-3`-style decade label.
fn decade(k: i32) -> String {
    format!("1e{k}")
}

/// A log-log plot area.
struct LogAxes {
    x0: f64,
    y0: f64,
    x1: f64,
    y1: f64,
    lx: (f64, f64),
    ly: (f64, f64),
}

impl LogAxes {
    fn px(&self, x: f64, y: f64) -> (f64, f64) {
        let fx = (x.log10() - self.lx.0) / (self.lx.1 - self.lx.0);
        let fy = (y.log10() - self.ly.0) / (self.ly.1 - self.ly.0);
        (
            self.x0 + fx * (self.x1 - self.x0),
            self.y1 - fy * (self.y1 - self.y0),
        )
    }

    fn draw(&self, c: &mut Canvas, xlabel: &str, ylabel: &str) {
        for k in self.lx.0.round() as i32..=self.lx.1.round() as i32 {
            let (x, _) = self.px(10f64.powi(k), 1.0);
            c.line(x, self.y0, x, self.y1, 1, GREY, false);
            let t = decade(k);
            c.text(
                x as i64 - Canvas::text_width(&t, 2) / 2,
                self.y1 as i64 + 8,
                2,
                &t,
                BLACK,
            );
        }
        for k in self.ly.0.round() as i32..=self.ly.1.round() as i32 {
            let (_, y) = self.px(1.0, 10f64.powi(k));
            c.line(self.x0, y, self.x1, y, 1, GREY, false);
            let t = decade(k);
            c.text(
                self.x0 as i64 - Canvas::text_width(&t, 2) - 8,
                y as i64 - 7,
                2,
                &t,
                BLACK,
            );
        }
        c.line(self.x0, self.y1, self.x1, self.y1, 2, BLACK, false);
        c.line(self.x0, self.y0, self.x0, self.y1, 2, BLACK, false);
        let xm = 0.5 * (self.x0 + self.x1);
        c.text(
            xm as i64 - Canvas::text_width(xlabel, 2) / 2,
            self.y1 as i64 + 32,
            2,
            xlabel,
            BLACK,
        );
        let ym = 0.5 * (self.y0 + self.y1);
        c.text_vertical(
            12,
            ym as i64 + Canvas::text_width(ylabel, 2) / 2,
            2,
            ylabel,
            BLACK,
        );
    }
}

/// One point of a Pareto chart.
#[derive(Debug, Clone, PartialEq)]
pub struct ParetoPoint {
    /// Family index (colour and legend).
    pub family: usize,
    /// Wall time, s.
    pub wall_s: f64,
    /// Headline error; `None` when the guard tripped.
    pub error: Option<f64>,
    /// Short annotation (the dt factor).
    pub note: String,
    /// On the front.
    pub front: bool,
}

/// Smallest error drawn: an exact 0 (the reference itself) is drawn at this floor.
pub const ERROR_FLOOR: f64 = 1e-6;

/// Error against wall time, log–log, front joined and ringed, unstable points as crosses on
/// the top edge, the inaccuracy threshold dashed.
pub fn pareto_chart(
    title: &str,
    families: &[String],
    pts: &[ParetoPoint],
    threshold: f64,
) -> Canvas {
    let (w, h) = (1100usize, 640usize);
    let mut c = Canvas::new(w, h);
    let walls: Vec<f64> = pts.iter().map(|p| p.wall_s.max(1e-7)).collect();
    let errs: Vec<f64> = pts
        .iter()
        .filter_map(|p| p.error)
        .map(|e| e.max(ERROR_FLOOR))
        .chain([threshold])
        .collect();
    let lo = |v: &[f64]| {
        v.iter()
            .copied()
            .fold(f64::INFINITY, f64::min)
            .log10()
            .floor()
    };
    let hi = |v: &[f64]| {
        v.iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max)
            .log10()
            .ceil()
    };
    let mut lx = (lo(&walls), hi(&walls));
    let mut ly = (lo(&errs), hi(&errs) + 1.0);
    if lx.1 <= lx.0 {
        lx.1 = lx.0 + 1.0;
    }
    if ly.1 <= ly.0 {
        ly.1 = ly.0 + 1.0;
    }
    let ax = LogAxes {
        x0: 110.0,
        y0: 50.0,
        x1: 760.0,
        y1: 570.0,
        lx,
        ly,
    };
    c.text(110, 14, 2, title, BLACK);
    ax.draw(&mut c, "wall time (s)", "headline relative error");
    let (_, ty) = ax.px(1.0, threshold);
    c.line(ax.x0, ty, ax.x1, ty, 2, ORANGE, true);
    c.text(
        ax.x1 as i64 - 250,
        ty as i64 - 18,
        2,
        &format!("inaccurate > {}%", threshold * 100.0),
        ORANGE,
    );
    // Front line.
    let mut front: Vec<&ParetoPoint> = pts.iter().filter(|p| p.front).collect();
    front.sort_by(|a, b| a.wall_s.total_cmp(&b.wall_s));
    for ab in front.windows(2) {
        let (xa, ya) = ax.px(ab[0].wall_s, ab[0].error.unwrap_or(1.0).max(ERROR_FLOOR));
        let (xb, yb) = ax.px(ab[1].wall_s, ab[1].error.unwrap_or(1.0).max(ERROR_FLOOR));
        c.line(xa, ya, xb, yb, 2, BLACK, false);
    }
    for p in pts {
        let col = PALETTE[p.family % PALETTE.len()];
        match p.error {
            Some(e) => {
                let (x, y) = ax.px(p.wall_s.max(1e-7), e.max(ERROR_FLOOR));
                c.disc(x, y, 5.0, col);
                if p.front {
                    c.ring(x, y, 9.0, BLACK);
                    c.text(x as i64 + 10, y as i64 + 6, 1, &p.note, BLACK);
                }
            }
            None => {
                let (x, _) = ax.px(p.wall_s.max(1e-7), 1.0);
                c.cross(x, ax.y0 + 8.0, 5.0, col);
            }
        }
    }
    // Legend.
    let lx0 = 790i64;
    let mut y = 60i64;
    c.text(lx0, y, 2, "method family", BLACK);
    y += 26;
    for (k, f) in families.iter().enumerate() {
        c.disc(
            lx0 as f64 + 6.0,
            y as f64 + 6.0,
            5.0,
            PALETTE[k % PALETTE.len()],
        );
        // Long labels are split at the skin part.
        let (a, b) = match f.find("/skin") {
            Some(i) => (&f[..i], Some(&f[i..])),
            None => (f.as_str(), None),
        };
        c.text(lx0 + 18, y, 2, a, BLACK);
        y += 18;
        if let Some(b) = b {
            c.text(lx0 + 18, y, 2, b, BLACK);
            y += 18;
        }
        y += 4;
    }
    y += 10;
    c.ring(lx0 as f64 + 6.0, y as f64 + 6.0, 9.0, BLACK);
    c.text(lx0 + 22, y, 2, "pareto front", BLACK);
    y += 24;
    c.cross(lx0 as f64 + 6.0, y as f64 + 6.0, 5.0, BLACK);
    c.text(lx0 + 22, y, 2, "guard tripped", BLACK);
    y += 24;
    c.text(lx0, y, 1, "labels: dt = tc/N; error 0 drawn at 1e-6", BLACK);
    c
}

/// One panel of the stability map: rows = size ratios, columns = dt factors.
#[derive(Debug, Clone, PartialEq)]
pub struct MapPanel {
    /// Title (the family).
    pub title: String,
    /// Column headers (dt factors).
    pub dt_factors: Vec<f64>,
    /// Row headers (size ratios), bottom to top.
    pub ratios: Vec<f64>,
    /// Cell colour per (ratio index, dt index); `None` = not run.
    pub cells: Vec<Vec<Option<Rgb>>>,
}

/// The stability map: one panel per family, 3 per row.
pub fn stability_map(title: &str, subtitle: &str, panels: &[MapPanel]) -> Canvas {
    let (pw, ph) = (400i64, 300i64);
    let cols = 3i64;
    let rows = (panels.len() as i64 + cols - 1) / cols;
    let (w, h) = (cols * pw + 40, rows * ph + 140);
    let mut c = Canvas::new(w as usize, h as usize);
    c.text(20, 12, 2, title, BLACK);
    c.text(20, 36, 1, subtitle, BLACK);
    for (k, p) in panels.iter().enumerate() {
        let ox = 20 + (k as i64 % cols) * pw;
        let oy = 60 + (k as i64 / cols) * ph;
        c.text(ox + 60, oy, 2, &p.title, BLACK);
        let (gx, gy) = (ox + 60, oy + 24);
        let (gw, gh) = (pw - 90, ph - 84);
        let nc = p.dt_factors.len().max(1) as i64;
        let nr = p.ratios.len().max(1) as i64;
        let (cw, chh) = (gw / nc, gh / nr);
        for (ri, row) in p.cells.iter().enumerate() {
            for (ci, cell) in row.iter().enumerate() {
                let x = gx + ci as i64 * cw;
                let y = gy + (nr - 1 - ri as i64) * chh;
                c.rect(x, y, x + cw - 2, y + chh - 2, cell.unwrap_or(WHITE));
            }
        }
        for (ci, f) in p.dt_factors.iter().enumerate() {
            let t = format!("{f}");
            c.text(
                gx + ci as i64 * cw + cw / 2 - Canvas::text_width(&t, 2) / 2,
                gy + gh + 6,
                2,
                &t,
                BLACK,
            );
        }
        for (ri, r) in p.ratios.iter().enumerate() {
            let t = format!("{r}");
            c.text(
                gx - Canvas::text_width(&t, 2) - 8,
                gy + (nr - 1 - ri as i64) * chh + chh / 2 - 7,
                2,
                &t,
                BLACK,
            );
        }
        c.text(gx + gw / 2 - 100, gy + gh + 28, 2, "dt factor: tc/N", BLACK);
        c.text_vertical(ox + 4, gy + gh / 2 + 50, 2, "d ratio", BLACK);
    }
    let ly = h - 40;
    for (k, (col, name)) in [(GREEN, "stable"), (ORANGE, "inaccurate"), (RED, "unstable")]
        .iter()
        .enumerate()
    {
        let x = 20 + k as i64 * 220;
        c.rect(x, ly, x + 24, ly + 18, *col);
        c.text(x + 32, ly + 2, 2, name, BLACK);
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_and_lines_land_where_asked() {
        let mut c = Canvas::new(40, 20);
        c.text(1, 1, 1, "1", BLACK);
        // '1' row 0 is 0x04: only column 2 set.
        assert_eq!(c.get(3, 1), BLACK);
        assert_eq!(c.get(1, 1), WHITE);
        c.line(0.0, 15.0, 39.0, 15.0, 1, RED, false);
        assert!((0..40).all(|x| c.get(x, 15) == RED));
        let mut d = Canvas::new(40, 20);
        d.line(0.0, 15.0, 39.0, 15.0, 1, RED, true);
        let n = (0..40).filter(|&x| d.get(x, 15) == RED).count();
        assert!(n > 15 && n < 25, "dashed: {n} of 40 set");
    }

    #[test]
    fn png_round_trips_its_size() {
        let c = stability_map(
            "t",
            "s",
            &[MapPanel {
                title: "a".into(),
                dt_factors: vec![5.0, 50.0],
                ratios: vec![1.0],
                cells: vec![vec![Some(GREEN), Some(RED)]],
            }],
        );
        let dir = std::env::temp_dir().join(format!("polydem-study-png-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("m.png");
        c.write_png(&p).unwrap();
        let bytes = std::fs::read(&p).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        // IHDR width and height, big-endian, at bytes 16..24.
        let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
        let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
        assert_eq!((w as usize, h as usize), (c.w, c.h));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
