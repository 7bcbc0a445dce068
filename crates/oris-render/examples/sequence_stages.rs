//! Where a coherent frame's time goes, summed over a speech-like sequence drawn ten times:
//! `cargo run --release -p oris-render --example sequence_stages` (`NOMOUTH=1`: without
//! the teeth, gums, tongue and cavity, to see what the inside of the mouth costs). About
//! 3.9 ms a frame on the project machine when it is quiet: a quick check before timing
//! anything else.
use oris_face::{Face, Pose, PoseField, Rig};
use oris_render::{Camera, RenderOptions, Renderer, View};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut face = Face::canonical();
    if std::env::var_os("NOMOUTH").is_some() {
        let keep: Vec<usize> = (0..face.mesh.triangles.len())
            .filter(|&t| {
                !matches!(
                    face.mesh.materials[t],
                    oris_mesh::Material::Teeth
                        | oris_mesh::Material::Gums
                        | oris_mesh::Material::Tongue
                        | oris_mesh::Material::Cavity
                )
            })
            .collect();
        face.mesh.triangles = keep.iter().map(|&t| face.mesh.triangles[t]).collect();
        face.mesh.materials = keep.iter().map(|&t| face.mesh.materials[t]).collect();
    }
    let rig = Rig::default_for(&face);
    let field = PoseField::new(&face, &rig);
    let mut frames = Vec::new();
    for i in (0..60).step_by(2) {
        let t = i as f32 / 30.0;
        let syl = (t * 4.0 * std::f32::consts::TAU).sin() * 0.5 + 0.5;
        let mut pose = Pose::neutral(&rig);
        pose.set(&rig, "jaw", 0.1 + 0.35 * syl)?;
        pose.set(&rig, "orbicularis_oris", 0.4 * (1.0 - syl))?;
        pose.set(&rig, "zygomatic_major_left", 0.3)?;
        pose.set(&rig, "zygomatic_major_right", 0.3)?;
        frames.push(field.evaluate(&rig, &pose));
    }
    let opts = RenderOptions::video(1280, 720);
    let cam = Camera::preset(View::Front, face.skin_bounds, opts.aspect());
    let mut r = Renderer::new();
    let mut sum = [0.0f64; 8];
    let mut names = [""; 8];
    let t = std::time::Instant::now();
    let n = 10 * frames.len();
    for _ in 0..10 {
        for f in &frames {
            r.render_next(&face.mesh, f, &cam, &opts);
            for (k, (name, ms)) in r.last_stage_ms().into_iter().enumerate() {
                sum[k] += ms;
                names[k] = name;
            }
        }
    }
    println!(
        "{:.3} ms a frame",
        t.elapsed().as_secs_f64() * 1e3 / n as f64
    );
    for k in 0..8 {
        println!("  {:<13} {:.3} ms", names[k], sum[k] / n as f64);
    }
    Ok(())
}
