//! `oris measure`: lip opening, width, protrusion, jaw angle, visible teeth and tongue tip of
//! a posture (or of every viseme), in face-relative units.

use crate::face_args::FaceArgs;
use crate::input_error;
use crate::pose_cmd::camera_for;
use crate::posture_args::{Library, LibraryArgs, PostureArgs};
use anyhow::Result;
use clap::Args;
use oris_face::face::Part;
use oris_face::measure::{measure, Measurements};
use oris_face::{Face, Pose, PoseField, Rig};
use oris_render::{triangle_ids, View};

#[derive(Args)]
pub struct MeasureArgs {
    #[command(flatten)]
    pub posture: PostureArgs,
    /// Measure every viseme of the table instead (diphthongs at the start and end of the glide).
    #[arg(long)]
    pub all_visemes: bool,
    /// table, csv or json.
    #[arg(long, default_value = "table")]
    pub format: String,
    #[command(flatten)]
    pub library: LibraryArgs,
    #[command(flatten)]
    pub face: FaceArgs,
}

/// A posture's measurements, with the visible teeth areas from a front view.
#[derive(Clone, Copy, Debug)]
pub struct Row {
    pub m: Measurements,
    /// Visible upper / lower teeth area as a fraction of the face's front-view area.
    pub upper_teeth: f32,
    pub lower_teeth: f32,
}

pub fn measure_pose(face: &Face, rig: &Rig, field: &PoseField, pose: &Pose) -> Row {
    let p = field.evaluate(rig, pose);
    let m = measure(face, rig, &p);
    let (w, h) = (320, 320);
    let ids = triangle_ids(&face.mesh, &p, &camera_for(face, View::Front, 1.0), w, h);
    let (mut face_px, mut upper, mut lower) = (0u32, 0u32, 0u32);
    for id in ids {
        if id == u32::MAX {
            continue;
        }
        face_px += 1;
        match face.parts[face.mesh.triangles[id as usize][0] as usize] {
            Part::UpperTeeth => upper += 1,
            Part::LowerTeeth => lower += 1,
            _ => {}
        }
    }
    let f = face_px.max(1) as f32;
    Row {
        m,
        upper_teeth: upper as f32 / f,
        lower_teeth: lower as f32 / f,
    }
}

const HEADER: [&str; 11] = [
    "posture",
    "lip_opening",
    "lip_width",
    "protrusion",
    "jaw_deg",
    "upper_teeth",
    "lower_teeth",
    "tongue_tip_y",
    "tongue_tip_z",
    "lower_lip_teeth_y",
    "lower_lip_teeth_z",
];

fn cells(name: &str, r: &Row) -> Vec<String> {
    let f = |v: f32| format!("{v:.4}");
    vec![
        name.to_string(),
        f(r.m.lip_opening),
        f(r.m.lip_width),
        f(r.m.protrusion),
        format!("{:.2}", r.m.jaw_deg),
        f(r.upper_teeth),
        f(r.lower_teeth),
        f(r.m.tongue_tip.y),
        f(r.m.tongue_tip.z),
        f(r.m.lower_lip_to_upper_teeth.y),
        f(r.m.lower_lip_to_upper_teeth.z),
    ]
}

/// Every viseme's pose (glides at both ends), named by code (glide ends as CODE>).
pub fn viseme_poses(rig: &Rig, lib: &Library) -> Vec<(String, Pose)> {
    let mut out = Vec::new();
    for v in &lib.visemes.list {
        out.push((v.code.clone(), v.at(0.0).to_pose(rig)));
        if v.is_glide() {
            out.push((format!("{}>", v.code), v.at(1.0).to_pose(rig)));
        }
    }
    out
}

pub fn run(a: MeasureArgs) -> Result<()> {
    let (face, rig) = a.face.load()?;
    let lib = a.library.load(&rig)?;
    let field = PoseField::new(&face, &rig);
    let poses = if a.all_visemes {
        viseme_poses(&rig, &lib)
    } else {
        vec![("posture".to_string(), a.posture.pose(&rig, &lib)?)]
    };
    let rows: Vec<(String, Row)> = poses
        .iter()
        .map(|(n, p)| (n.clone(), measure_pose(&face, &rig, &field, p)))
        .collect();
    match a.format.as_str() {
        "table" => {
            println!("All lengths and areas are fractions of the face height ({:.2} units) / front-view face area.", face.height);
            println!(
                "{}",
                HEADER
                    .iter()
                    .map(|h| format!("{h:>17}"))
                    .collect::<String>()
            );
            for (n, r) in &rows {
                println!(
                    "{}",
                    cells(n, r)
                        .iter()
                        .map(|c| format!("{c:>17}"))
                        .collect::<String>()
                );
            }
        }
        "csv" => {
            println!("{}", HEADER.join(","));
            for (n, r) in &rows {
                println!("{}", cells(n, r).join(","));
            }
        }
        "json" => {
            let items: Vec<String> = rows
                .iter()
                .map(|(n, r)| {
                    let c = cells(n, r);
                    let fields: Vec<String> = HEADER
                        .iter()
                        .zip(&c)
                        .skip(1)
                        .map(|(h, v)| format!("\"{h}\": {v}"))
                        .collect();
                    format!(
                        "  {{\"posture\": \"{}\", {}}}",
                        n.replace('"', "\\\""),
                        fields.join(", ")
                    )
                })
                .collect();
            println!("[\n{}\n]", items.join(",\n"));
        }
        other => {
            return Err(input_error(format!(
                "unknown --format '{other}': choose table, csv or json"
            )))
        }
    }
    Ok(())
}
