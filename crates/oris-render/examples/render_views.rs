//! Render a mesh from the three standard views into PNGs plus a contact sheet.
//!
//! `cargo run --release -p oris-render --example render_views -- MESH.obj OUT_DIR [SIZE] [SUPERSAMPLE] [REPEAT]`

use oris_mesh::TriMesh;
use oris_render::{contact_sheet, render, write_png_atomic, Camera, RenderOptions, View};
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 3 {
        eprintln!("usage: render_views MESH.obj OUT_DIR [SIZE] [SUPERSAMPLE] [REPEAT]");
        std::process::exit(2);
    }
    let text = std::fs::read_to_string(&args[1])?;
    let mesh = TriMesh::from_obj(&text, &args[1])?;
    let out = std::path::Path::new(&args[2]);
    std::fs::create_dir_all(out)?;
    let size: u32 = args.get(3).map_or(Ok(768), |s| s.parse())?;
    let mut opts = RenderOptions::new(size, size);
    if let Some(s) = args.get(4) {
        opts.supersample = s.parse()?;
    }
    let repeat: u32 = args.get(5).map_or(Ok(1), |s| s.parse())?;
    let repeat = repeat.max(1);
    let mut tiles = Vec::new();
    for view in View::ALL {
        let cam = Camera::preset(view, mesh.bounds(), opts.aspect());
        let mut best = f64::INFINITY;
        let mut img = None;
        for _ in 0..repeat {
            let t = Instant::now();
            img = Some(render(&mesh, &mesh.positions, &cam, &opts));
            best = best.min(t.elapsed().as_secs_f64() * 1e3);
        }
        let img = img.expect("repeat >= 1");
        println!("{view}: {best:.1} ms (best of {repeat})");
        write_png_atomic(&img, out.join(format!("{view}.png")))?;
        tiles.push((img, view.to_string()));
    }
    let small: Vec<_> = tiles
        .iter()
        .map(|(img, l)| {
            let s = image::imageops::resize(img, 256, 256, image::imageops::FilterType::Triangle);
            (s, l.clone())
        })
        .collect();
    write_png_atomic(
        &contact_sheet(&small, 3, Some("canonical face")),
        out.join("sheet.png"),
    )?;
    Ok(())
}
