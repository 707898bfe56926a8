//! The stability map: one panel per method family (rows = size ratios, columns = dt
//! factors), cells coloured by status, the colours explained under the panels.

use plotters::prelude::*;

use super::canvas::{INK, Image, MUTED, Rgb, font, render, rgb, s};
use super::text::{Anchor, Titles, draw_titles, label};
use crate::StudyError;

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
    use crate::chart::{GREEN, ORANGE, RED};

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
