//! Draw a pose, then the same pose with one control a little stronger, and paint the
//! rectangles the second frame redrew:
//! `cargo run --release -p oris-render --example redrawn -- CONTROL OUT.png`.
use oris_face::{Face, Pose, PoseField, Rig};
use oris_render::{write_png_atomic, Camera, RenderOptions, Renderer, View};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let control = args.get(1).map_or("jaw", |s| s.as_str());
    let out = args.get(2).map_or("redrawn.png", |s| s.as_str());
    let face = Face::canonical();
    let rig = Rig::default_for(&face);
    let field = PoseField::new(&face, &rig);
    let pose = |v: f32| -> Result<Vec<glam::Vec3>, Box<dyn std::error::Error>> {
        let mut p = Pose::neutral(&rig);
        p.set(&rig, "jaw", 0.3)?;
        p.set(&rig, control, v)?;
        Ok(field.evaluate(&rig, &p))
    };
    let (a, b) = (pose(0.2)?, pose(0.25)?);
    let opts = RenderOptions::video(1280, 720);
    let cam = Camera::preset(View::Front, face.skin_bounds, opts.aspect());
    let mut r = Renderer::new();
    r.render_next(&face.mesh, &a, &cam, &opts);
    r.render_next(&face.mesh, &b, &cam, &opts);
    let mut img = image::RgbImage::from_raw(1280, 720, r.last_frame().to_vec()).expect("frame");
    let rects = r.redrawn();
    let area: u32 = rects.iter().map(|q| (q[2] - q[0]) * (q[3] - q[1])).sum();
    println!(
        "{control}: redrew {:.1}% of the frame, {} edge pixels",
        100.0 * area as f64 / (1280.0 * 720.0),
        r.edge_pixels()
    );
    for (name, ms) in r.last_stage_ms() {
        print!("{name} {ms:.2}, ");
    }
    println!("(ms)");
    for q in rects {
        for y in q[1]..q[3] {
            for x in q[0]..q[2] {
                let p = img.get_pixel_mut(x, y);
                p.0[0] = p.0[0] / 2 + 127;
            }
        }
    }
    write_png_atomic(&img, std::path::Path::new(out))?;
    Ok(())
}
