//! Rich text on the canvas: `_c` / `_{..}` subscripts and `^{..}` superscripts
//! ([`rich_segments`]), labels anchored left, centre or right, decade labels, and a chart's
//! title lines.

use plotters::prelude::*;

use super::canvas::{Area, DrawResult, INK, MUTED, SUPERSAMPLE, font, s};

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
/// `_{..}` / `^{..}` the braced text; `\_`, `\^` (a backslash before any character) is that
/// character as it is (file names: `silo\_discharge.toml`).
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
            '\\' => {
                push(it.next().unwrap_or(c).to_string(), Script::Normal);
                continue;
            }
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

/// Title and subtitle of a chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Titles {
    /// Bold-ish headline.
    pub title: String,
    /// Lines under it, smaller.
    pub subtitle: Vec<String>,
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

/// Width of rich text (drawing pixels), as [`label`] draws it.
pub(super) fn label_width(area: &Area<'_>, t: &str, size: f64) -> DrawResult<i32> {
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
        assert_eq!(
            rich_segments("silo\\_discharge.toml t_c"),
            vec![
                ("silo_discharge.toml t".to_string(), Script::Normal),
                ("c".to_string(), Script::Sub)
            ]
        );
        assert_eq!(decade_unicode(-12), "10⁻¹²");
        assert_eq!(decade_unicode(0), "10⁰");
    }
}
