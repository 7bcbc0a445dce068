//! PNG writing and contact sheets.

use image::{Rgb, RgbImage};
use oris_render::{contact_sheet, write_png_atomic};

fn gradient(w: u32, h: u32) -> RgbImage {
    RgbImage::from_fn(w, h, |x, y| {
        Rgb([(x * 7) as u8, (y * 11) as u8, (x ^ y) as u8])
    })
}

#[test]
fn png_is_written_atomically_and_decodes_to_the_same_pixels() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("frame.png");
    let img = gradient(37, 23);
    write_png_atomic(&img, &path).unwrap();
    // Overwriting an existing file works the same way.
    write_png_atomic(&img, &path).unwrap();
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert_eq!(
        names,
        vec!["frame.png".to_string()],
        "no temporary file left"
    );
    let back = image::open(&path).unwrap().to_rgb8();
    assert_eq!(back.dimensions(), img.dimensions());
    assert_eq!(back.as_raw(), img.as_raw());
}

#[test]
fn failed_png_write_names_the_path_and_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("missing").join("frame.png");
    let e = write_png_atomic(&gradient(4, 4), &path).unwrap_err();
    assert!(e.to_string().contains("frame.png"), "{e}");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

#[test]
fn contact_sheet_places_tiles_and_labels() {
    let tiles: Vec<_> = ["front", "three-quarter", "profile", "extra"]
        .iter()
        .enumerate()
        .map(|(i, l)| {
            (
                RgbImage::from_pixel(100, 80, Rgb([200, 40 * i as u8, 0])),
                l.to_string(),
            )
        })
        .collect();
    let sheet = contact_sheet(&tiles, 3, Some("views"));
    // 3 columns, 2 rows: wider than 3 tiles, taller than 2.
    assert!(
        sheet.width() >= 300 && sheet.width() < 400,
        "{}",
        sheet.width()
    );
    assert!(sheet.height() >= 160 + 2 * 16 + 16, "{}", sheet.height());
    let count = |c: [u8; 3]| sheet.pixels().filter(|p| p.0 == c).count();
    for i in 0..4u8 {
        assert_eq!(count([200, 40 * i, 0]), 100 * 80, "tile {i} drawn whole");
    }
    let text = count(oris_render::sheet::SHEET_TEXT);
    assert!(text > 200, "labels and title drawn: {text}");
    let again = contact_sheet(&tiles, 3, Some("views"));
    assert_eq!(again.as_raw(), sheet.as_raw());
}
