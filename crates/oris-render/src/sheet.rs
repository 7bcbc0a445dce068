//! Contact sheets: images in a grid with a label under each, and a title.
//!
//! Contract: takes finished images and their labels, gives one new image; it knows
//! nothing of what the images show.
//!
//! Text is the public-domain 8x8 bitmap font of `font8x8`, drawn at 2x
//! (16 px per character) in dark grey on a light background. Labels are
//! expected to be ASCII; anything the font lacks is drawn as '?'. A label too
//! wide for its cell wraps onto a second line after a '_', '-' or space (muscle
//! names are long); what still does not fit is cut and ends in "..".

use font8x8::{UnicodeFonts, BASIC_FONTS};
use image::{Rgb, RgbImage};

/// Sheet background.
pub const SHEET_BACKGROUND: [u8; 3] = [238, 238, 236];
/// Text colour.
pub const SHEET_TEXT: [u8; 3] = [60, 60, 64];
/// Font scale: each 8x8 glyph is drawn `TEXT_SCALE` times larger.
pub const TEXT_SCALE: u32 = 2;
const GLYPH: u32 = 8 * TEXT_SCALE;
const MARGIN: u32 = 12;
const LABEL_GAP: u32 = 6;

/// Lay `tiles` out in rows of `columns` (at least 1), each in a cell as large
/// as the largest tile, centred, with its label centred underneath; an
/// optional `title` goes on top. Deterministic; never panics.
pub fn contact_sheet(tiles: &[(RgbImage, String)], columns: u32, title: Option<&str>) -> RgbImage {
    let columns = columns.max(1).min(tiles.len().max(1) as u32);
    let rows = (tiles.len() as u32).div_ceil(columns);
    let cell_w = tiles.iter().map(|t| t.0.width()).max().unwrap_or(0);
    let tile_h = tiles.iter().map(|t| t.0.height()).max().unwrap_or(0);
    let max_chars = (cell_w / GLYPH) as usize;
    let two_lines = tiles.iter().any(|t| t.1.chars().count() > max_chars);
    let cell_h = tile_h + LABEL_GAP + GLYPH * if two_lines { 2 } else { 1 };
    let title = title.filter(|t| !t.is_empty());
    let title_h = if title.is_some() { GLYPH + MARGIN } else { 0 };
    let grid_w = if tiles.is_empty() {
        0
    } else {
        columns * cell_w + (columns - 1) * MARGIN
    };
    let title_w = title.map_or(0, |t| t.chars().count() as u32 * GLYPH);
    let width = grid_w.max(title_w) + 2 * MARGIN;
    let grid_h = if rows == 0 {
        0
    } else {
        rows * cell_h + (rows - 1) * MARGIN
    };
    let height = (MARGIN + title_h + grid_h + MARGIN).max(2 * MARGIN);
    let mut sheet = RgbImage::from_pixel(width, height, Rgb(SHEET_BACKGROUND));
    if let Some(t) = title {
        draw_text(&mut sheet, t, MARGIN, MARGIN, width - 2 * MARGIN);
    }
    let grid_x0 = (width - grid_w) / 2;
    for (i, (img, label)) in tiles.iter().enumerate() {
        let (col, row) = (i as u32 % columns, i as u32 / columns);
        let cx = grid_x0 + col * (cell_w + MARGIN);
        let cy = MARGIN + title_h + row * (cell_h + MARGIN);
        let ox = cx + (cell_w - img.width()) / 2;
        let oy = cy + (tile_h - img.height()) / 2;
        image::imageops::replace(&mut sheet, img, ox as i64, oy as i64);
        for (k, text) in wrap_label(label, cell_w).iter().enumerate() {
            let tw = text.chars().count() as u32 * GLYPH;
            let tx = cx + cell_w.saturating_sub(tw) / 2;
            draw_text(
                &mut sheet,
                text,
                tx,
                cy + tile_h + LABEL_GAP + k as u32 * GLYPH,
                cell_w,
            );
        }
    }
    sheet
}

/// The label on one line, or on two broken after a separator, each cut to `width`.
fn wrap_label(label: &str, width: u32) -> Vec<String> {
    let max = (width / GLYPH) as usize;
    let chars: Vec<char> = label.chars().collect();
    if chars.len() <= max || max < 3 {
        return vec![fit_label(label, width)];
    }
    // break after the last separator that leaves the first line within the width
    let cut = (1..=max.min(chars.len() - 1))
        .rev()
        .find(|&i| matches!(chars[i - 1], '_' | '-' | ' '));
    match cut {
        Some(i) => {
            let first: String = chars[..i].iter().collect();
            let rest: String = chars[i..].iter().collect();
            vec![
                first.trim_end().to_string(),
                fit_label(rest.trim_start(), width),
            ]
        }
        None => vec![fit_label(label, width)],
    }
}

/// The label, cut to `width` pixels with a ".." ending when too long.
fn fit_label(label: &str, width: u32) -> String {
    let max = (width / GLYPH) as usize;
    let n = label.chars().count();
    if n <= max {
        return label.to_string();
    }
    if max < 3 {
        return label.chars().take(max).collect();
    }
    let mut s: String = label.chars().take(max - 2).collect();
    s.push_str("..");
    s
}

/// Draw `text` with its top-left corner at (x, y), at most `max_w` pixels wide.
pub fn draw_text(img: &mut RgbImage, text: &str, x: u32, y: u32, max_w: u32) {
    let fallback = BASIC_FONTS.get('?').unwrap_or([0; 8]);
    for (i, ch) in text.chars().enumerate() {
        let gx = x + i as u32 * GLYPH;
        if (i as u32 + 1) * GLYPH > max_w {
            break;
        }
        let glyph = if ch == ' ' {
            [0; 8]
        } else {
            BASIC_FONTS.get(ch).unwrap_or(fallback)
        };
        for (row, bits) in glyph.iter().enumerate() {
            for col in 0..8u32 {
                if bits & (1 << col) == 0 {
                    continue;
                }
                for dy in 0..TEXT_SCALE {
                    for dx in 0..TEXT_SCALE {
                        let px = gx + col * TEXT_SCALE + dx;
                        let py = y + row as u32 * TEXT_SCALE + dy;
                        if px < img.width() && py < img.height() {
                            img.put_pixel(px, py, Rgb(SHEET_TEXT));
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn long_labels_wrap_after_a_separator() {
        // 10 characters fit in 160 px at 16 px a glyph
        assert_eq!(
            super::wrap_label("zygomatic_major_left", 160),
            vec!["zygomatic_", "major_left"]
        );
        assert_eq!(super::wrap_label("jaw", 160), vec!["jaw"]);
        assert_eq!(
            super::wrap_label("levator_labii_superioris", 160),
            vec!["levator_", "labii_su.."]
        );
        assert_eq!(
            super::wrap_label("abcdefghijklmnop", 160),
            vec!["abcdefgh.."]
        );
    }

    use super::*;

    fn tile(w: u32, h: u32, c: u8) -> RgbImage {
        RgbImage::from_pixel(w, h, Rgb([c, 0, 0]))
    }

    #[test]
    fn grid_geometry_and_labels() {
        let tiles: Vec<_> = (0..5)
            .map(|i| (tile(40, 30, 100 + i as u8), format!("t{i}")))
            .collect();
        let s = contact_sheet(&tiles, 3, Some("hello"));
        let cell_h = 30 + LABEL_GAP + GLYPH;
        assert_eq!(s.width(), 3 * 40 + 2 * MARGIN + 2 * MARGIN);
        assert_eq!(
            s.height(),
            MARGIN + GLYPH + MARGIN + 2 * cell_h + MARGIN + MARGIN
        );
        // Tile 4 sits in row 1, column 1.
        let (x, y) = (
            MARGIN + 40 + MARGIN + 20,
            MARGIN + GLYPH + MARGIN + cell_h + MARGIN + 15,
        );
        assert_eq!(s.get_pixel(x, y).0, [104, 0, 0]);
        // Some text pixels exist under tile 0 and none in the corner.
        let under = (MARGIN..MARGIN + 40)
            .flat_map(|x| (0..GLYPH).map(move |d| (x, d)))
            .filter(|&(x, d)| {
                s.get_pixel(x, MARGIN + GLYPH + MARGIN + 30 + LABEL_GAP + d)
                    .0
                    == SHEET_TEXT
            })
            .count();
        assert!(under > 10, "{under}");
        assert_eq!(s.get_pixel(0, 0).0, SHEET_BACKGROUND);
    }

    #[test]
    fn empty_and_long_labels_do_not_panic() {
        let s = contact_sheet(&[], 0, None);
        assert!(s.width() > 0 && s.height() > 0);
        let s = contact_sheet(
            &[(tile(20, 20, 1), "a very long label".into())],
            4,
            Some("t"),
        );
        assert_eq!(s.width(), 20 + 2 * MARGIN);
        assert_eq!(fit_label("abcdefgh", 5 * GLYPH), "abc..");
        assert_eq!(fit_label("abc", 5 * GLYPH), "abc");
    }
}
