//! Contact sheets: images in a grid with a label under each, and a title.
//!
//! Text is the public-domain 8x8 bitmap font of `font8x8`, drawn at 2x
//! (16 px per character) in dark grey on a light background. Labels are
//! expected to be ASCII; anything the font lacks is drawn as '?'. A label too
//! wide for its cell is cut and ends in "..".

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
    let cell_h = tile_h + LABEL_GAP + GLYPH;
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
        let text = fit_label(label, cell_w);
        let tw = text.chars().count() as u32 * GLYPH;
        let tx = cx + cell_w.saturating_sub(tw) / 2;
        draw_text(&mut sheet, &text, tx, cy + tile_h + LABEL_GAP, cell_w);
    }
    sheet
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
