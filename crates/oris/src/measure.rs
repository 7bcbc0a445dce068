//! Measuring postures: lip opening, width, protrusion, jaw angle, visible teeth and tongue
//! tip, face-relative, for one pose or every viseme, as a table, CSV or JSON.

use crate::character::{Character, Framing};
use crate::error::{Error, Result};
use oris_face::face::Part;
use oris_face::measure::{measure, Measurements};
use oris_face::{Pose, Rig};
use oris_render::{triangle_ids, View};
use oris_speech::viseme::Visemes;
use std::fmt::Write as _;

/// A posture's measurements, with the visible teeth areas from a front view.
#[derive(Clone, Copy, Debug)]
pub struct Row {
    /// Lip opening, width, protrusion, jaw, tongue tip, lower lip to upper teeth.
    pub m: Measurements,
    /// Visible upper teeth area as a fraction of the face's front-view area.
    pub upper_teeth: f32,
    /// Visible lower teeth area as a fraction of the face's front-view area.
    pub lower_teeth: f32,
}

/// Measure a pose of the character (the teeth areas from a 320 x 320 front render).
pub fn measure_pose(character: &Character, pose: &Pose) -> Row {
    let (face, rig) = (&character.face, &character.rig);
    let p = character.field.evaluate(rig, pose);
    let m = measure(face, rig, &p);
    let (w, h) = (320, 320);
    let ids = triangle_ids(
        &face.mesh,
        &p,
        &character.camera(View::Front, 1.0, Framing::Face),
        w,
        h,
    );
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

/// The column names of a measurement table.
pub const HEADER: [&str; 11] = [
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

/// A row of a measurement table: the posture's name, then the values (four decimals;
/// the jaw in degrees with two).
pub fn cells(name: &str, r: &Row) -> Vec<String> {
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
pub fn viseme_poses(rig: &Rig, visemes: &Visemes) -> Vec<(String, Pose)> {
    let mut out = Vec::new();
    for v in &visemes.list {
        out.push((v.code.clone(), v.at(0.0).to_pose(rig)));
        if v.is_glide() {
            out.push((format!("{}>", v.code), v.at(1.0).to_pose(rig)));
        }
    }
    out
}

/// Rows as text: `table` (aligned columns under a line on units), `csv` or `json`.
/// `height` is the face height the values are fractions of.
pub fn format_rows(rows: &[(String, Row)], format: &str, height: f32) -> Result<String> {
    let mut out = String::new();
    match format {
        "table" => {
            let _ = writeln!(out, "All lengths and areas are fractions of the face height ({height:.2} units) / front-view face area.");

            let _ = writeln!(
                out,
                "{}",
                HEADER
                    .iter()
                    .map(|h| format!("{h:>17}"))
                    .collect::<String>()
            );
            for (n, r) in rows {
                let _ = writeln!(
                    out,
                    "{}",
                    cells(n, r)
                        .iter()
                        .map(|c| format!("{c:>17}"))
                        .collect::<String>()
                );
            }
        }
        "csv" => {
            let _ = writeln!(out, "{}", HEADER.join(","));
            for (n, r) in rows {
                let _ = writeln!(out, "{}", cells(n, r).join(","));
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
            let _ = writeln!(out, "[\n{}\n]", items.join(",\n"));
        }
        other => {
            return Err(Error::input(format!(
                "unknown --format '{other}': choose table, csv or json"
            )))
        }
    }
    Ok(out)
}

/// The column names of an expression table (`oris measure --expressions`).
pub const EXPRESSION_HEADER: [&str; 13] = [
    "posture",
    "brow_inner",
    "brow_mid",
    "brow_outer",
    "brow_gap",
    "upper_lid",
    "lower_lid",
    "eye_aperture",
    "cheek",
    "nasolabial",
    "mouth_corner_down",
    "red_upper",
    "red_lower",
];

/// Every emotion at full intensity and every action unit at level E, with the brows, eyes,
/// cheeks and lips measured (changes from rest as percentages of the face height; the eye's
/// aperture and each lip's visible red as shares of their rest sizes). Empty when the
/// face's description lacks the brow, lid or cheek landmarks.
pub fn expression_table(character: &Character) -> Vec<Vec<String>> {
    let (face, rig, field) = (&character.face, &character.rig, &character.field);
    let mut poses: Vec<(String, Pose)> = Vec::new();
    for e in character.expressions.emotions.values() {
        poses.push((e.name.clone(), e.posture.to_pose(rig)));
    }
    for (code, au) in &character.expressions.aus {
        poses.push((format!("AU{code}"), au.posture.to_pose(rig)));
    }
    let pct = |v: f32| format!("{:.2}", 100.0 * v);
    poses
        .iter()
        .filter_map(|(name, pose)| {
            let x = oris_face::measure::measure_expression(face, &field.evaluate(rig, pose))?;
            Some(vec![
                name.clone(),
                pct(x.brow_inner),
                pct(x.brow_mid),
                pct(x.brow_outer),
                pct(x.brow_gap),
                pct(x.upper_lid),
                pct(x.lower_lid),
                format!("{:.2}", x.eye_aperture),
                pct(x.cheek),
                pct(x.nasolabial),
                pct(x.mouth_corner_down),
                format!("{:.2}", x.red_upper),
                format!("{:.2}", x.red_lower),
            ])
        })
        .collect()
}
