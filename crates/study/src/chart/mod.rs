//! The study's two charts, drawn with `plotters` on its bitmap backend and encoded as PNG:
//! error against wall time with the Pareto front (log–log, 10ⁿ ticks), and the stability map
//! (one panel per method family, cells coloured stable / inaccurate / unstable).
//!
//! Text is DejaVu Sans, embedded from `data/fonts/` and rasterised by plotters' `ab_glyph`
//! backend: no system font is looked up, so a fresh machine draws the same glyphs. Every chart
//! is drawn at [`SUPERSAMPLE`] times its size and averaged down, which anti-aliases lines and
//! markers as well as the glyphs. Labels take `_c` / `_{..}` for subscripts and `^{..}` for
//! superscripts (`t_c/50`, `10^{−3}`): see [`rich_segments`].
//!
//! One file each: `canvas.rs` (colours, the font, the supersampled canvas and the
//! [`Image`] it gives, PNG), `text.rs` (rich text, labels, decade labels, titles),
//! `pareto.rs` ([`pareto_chart`]) and `stability.rs` ([`stability_map`]).

mod canvas;
mod pareto;
mod stability;
mod text;

pub(crate) use canvas::{Area, DrawResult, INK, font, render, rgb, s};
pub use canvas::{FONT_FAMILY, GREEN, Image, ORANGE, PALETTE, RED, Rgb, SUPERSAMPLE, THRESHOLD};
pub use pareto::{ERROR_FLOOR, Legend, Marker, ParetoLayout, ParetoPoint, pareto_chart};
pub use stability::{MapPanel, map_cell, stability_map};
pub(crate) use text::{Anchor, draw_titles, label};
pub use text::{Script, Titles, decade_label, decade_unicode, rich_segments};
