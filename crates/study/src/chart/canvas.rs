//! The drawing surface the charts share: colours, the embedded font, sizes in final pixels,
//! the supersampled canvas ([`render`]) and the [`Image`] it gives, encoded as PNG.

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
pub(super) const MUTED: RGBColor = RGBColor(90, 90, 90);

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
