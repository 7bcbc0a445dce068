//! Time and write one frame of the prepared face (teeth, tongue, eyes) as a video would
//! draw it: `cargo run --release -p oris-render --example video_frame -- OUT.png [W H SS REPEAT]`.
//! The pose opens the jaw and smiles a little so the teeth and tongue show.

use oris_face::{Face, Pose, PoseField, Rig};
use oris_render::{
    render_frames_on, render_supersampled, write_png_atomic, Camera, RenderOptions, Renderer, View,
};
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let out = args.get(1).map_or("frame.png", |s| s.as_str());
    let num = |i: usize, d: u32| args.get(i).map_or(Ok(d), |s| s.parse());
    let (w, h, ss, repeat) = (num(2, 1280)?, num(3, 720)?, num(4, 3)?, num(5, 10)?.max(1));
    let face = Face::canonical();
    let rig = Rig::default_for(&face);
    let mut pose = Pose::neutral(&rig);
    if std::env::var_os("NEUTRAL").is_none() {
        pose.set(&rig, "jaw", 0.45)?;
        pose.set(&rig, "zygomatic_major_left", 0.3)?;
    }
    let positions = PoseField::new(&face, &rig).evaluate(&rig, &pose);
    let mut face = face;
    if std::env::var_os("NOTEETH").is_some() {
        let keep: Vec<usize> = (0..face.mesh.triangles.len())
            .filter(|&t| {
                !matches!(
                    face.mesh.materials[t],
                    oris_mesh::Material::Teeth
                        | oris_mesh::Material::Gums
                        | oris_mesh::Material::Tongue
                )
            })
            .collect();
        face.mesh.triangles = keep.iter().map(|&t| face.mesh.triangles[t]).collect();
        face.mesh.materials = keep.iter().map(|&t| face.mesh.materials[t]).collect();
    }
    let opts = RenderOptions {
        supersample: ss,
        ..RenderOptions::new(w, h)
    };
    let cam = Camera::preset(View::Front, face.skin_bounds, opts.aspect());
    let mut times = Vec::new();
    let mut img = None;
    let mut renderer = Renderer::new();
    for _ in 0..repeat {
        let t = Instant::now();
        img = Some(renderer.render(&face.mesh, &positions, &cam, &opts));
        times.push(t.elapsed().as_secs_f64() * 1e3);
    }
    times.sort_by(f64::total_cmp);
    println!(
        "{w}x{h} ss{ss}: {} vertices, {} triangles; median {:.2} ms, best {:.2} ms",
        positions.len(),
        face.mesh.triangles.len(),
        times[times.len() / 2],
        times[0]
    );
    println!("{} edge pixels", renderer.edge_pixels());
    for (name, ms) in renderer.last_stage_ms() {
        print!("{name} {ms:.2}, ");
    }
    println!("(ms, last frame)");
    if let Some(threads) = std::env::var_os("THREADS") {
        let threads: usize = threads.to_str().unwrap_or("2").parse()?;
        let frames = vec![positions.clone(); 2 * repeat as usize];
        let _ = render_frames_on(&face.mesh, &frames[..threads], &cam, &opts, threads);
        let t = Instant::now();
        let imgs = render_frames_on(&face.mesh, &frames, &cam, &opts, threads);
        let ms = t.elapsed().as_secs_f64() * 1e3;
        println!(
            "{} frames on {threads} threads: {:.2} ms a frame ({:.2} ms per frame per thread)",
            imgs.len(),
            ms / imgs.len() as f64,
            ms * threads as f64 / imgs.len() as f64
        );
    }
    let img = img.expect("repeat >= 1");
    write_png_atomic(&img, out)?;
    // CROP=x,y,w,h,scale also writes OUT.crop.png, enlarged without filtering.
    if let Some(c) = std::env::var_os("CROP") {
        let v: Vec<u32> = c
            .to_str()
            .unwrap_or("")
            .split(',')
            .map(|x| x.parse().unwrap_or(0))
            .collect();
        if let [x, y, cw, ch, k] = v[..] {
            let crop = image::imageops::crop_imm(&img, x, y, cw, ch).to_image();
            let big = image::imageops::resize(
                &crop,
                cw * k,
                ch * k,
                image::imageops::FilterType::Nearest,
            );
            write_png_atomic(&big, format!("{out}.crop.png"))?;
        }
    }
    if std::env::var_os("COMPARE").is_some() {
        let t = Instant::now();
        let reference = render_supersampled(&face.mesh, &positions, &cam, &opts);
        println!(
            "reference (full supersampling): {:.2} ms",
            t.elapsed().as_secs_f64() * 1e3
        );
        let (mut max, mut sum, mut n, mut differ) = (0u8, 0u64, 0u64, 0u64);
        for (p, q) in img.pixels().zip(reference.pixels()) {
            let d = (0..3).map(|k| p.0[k].abs_diff(q.0[k])).max().unwrap();
            max = max.max(d);
            sum += (0..3).map(|k| p.0[k].abs_diff(q.0[k]) as u64).sum::<u64>();
            n += 3;
            differ += (d > 2) as u64;
        }
        println!(
            "vs reference: max {max}, mean {:.4} levels, {differ} pixels differ by more than 2",
            sum as f64 / n as f64
        );
        write_png_atomic(&reference, format!("{out}.reference.png"))?;
    }
    Ok(())
}
