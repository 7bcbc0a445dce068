//! Contact sheets: `muscles`: every muscle and the jaw at full
//! contraction, and neutral; `controls`: also eyelids, tongue and gaze; `emotions`: the
//! emotions at full intensity (the paper's figure 4); `visemes`: every viseme (figure 5;
//! glides at both ends); `blend EMOTION VISEME`: the emotion, the viseme, and their weighted
//! and speech-aware blends (figure 6); [`basis_faces`]: every shape of a blendshape basis
//! as its morph target shows it.

use crate::character::{Character, Framing};
use crate::error::{Error, Result};
use crate::measure::viseme_poses;
use image::RgbImage;
use oris_face::rig::ControlKind;
use oris_face::Pose;
use oris_render::{contact_sheet, render, View};
use oris_speech::viseme::{blend, BlendMode};

/// The poses of a sheet, labelled, and its title: `what` is muscles, controls, emotions,
/// visemes, or blend (then `args` holds the emotion and the viseme).
pub fn poses(
    character: &Character,
    what: &str,
    args: &[String],
) -> Result<(String, Vec<(String, Pose)>)> {
    let (rig, lib) = (&character.rig, character);

    let neutral = Pose::neutral(rig);
    // the tongue is only seen with the mouth open: its tiles open the jaw halfway
    let jaw = rig.control("jaw");
    let with = |i: usize, v: f32| {
        let mut p = neutral.clone();
        p.values[i] = v;
        if let (ControlKind::Tongue(_), Some(j)) = (rig.controls[i].kind, jaw) {
            p.values[j] = 0.5;
        }
        p
    };
    let mut poses: Vec<(String, Pose)> = vec![];
    let title;
    match what {
        "muscles" | "controls" => {
            let all = what == "controls";
            poses.push(("neutral".into(), neutral.clone()));
            for (i, c) in rig.controls.iter().enumerate() {
                let muscle = matches!(
                    c.kind,
                    ControlKind::Linear(_)
                        | ControlKind::Sphincter
                        | ControlKind::Ring(_)
                        | ControlKind::LipMargin(_)
                        | ControlKind::Jaw
                );
                if !muscle && !all {
                    continue;
                }
                if c.min < 0.0 {
                    poses.push((format!("{} {}", c.name, c.min), with(i, c.min)));
                    poses.push((format!("{} +{}", c.name, c.max), with(i, c.max)));
                } else {
                    poses.push((c.name.clone(), with(i, c.max)));
                }
            }
            let beyond = rig.linear.iter().filter(|m| m.beyond_paper).count()
                + rig.rings.len()
                + rig.lip_margins.len();
            title = if all {
                "oris: every control at full contraction".to_string()
            } else if beyond > 0 {
                format!(
                    "oris: the {} muscles, the jaw and {beyond} beyond the paper at full contraction",
                    rig.muscle_count()
                )
            } else {
                format!(
                    "oris: the {} muscles and the jaw at full contraction",
                    rig.muscle_count()
                )
            };
        }
        "emotions" if args.is_empty() => {
            for e in lib.expressions.emotions.values() {
                poses.push((e.name.clone(), e.posture.to_pose(rig)));
            }
            title = "oris: emotions at full intensity (Edge & Maddock fig. 4)".into();
        }
        "emotions" => {
            // each emotion at each intensity given, a row per emotion
            let levels = args
                .iter()
                .map(|a| match a.parse::<f32>() {
                    Ok(v) if (0.0..=1.0).contains(&v) => Ok(v),
                    _ => Err(Error::input(format!(
                        "sheet emotions: '{a}' is not an intensity 0..1"
                    ))),
                })
                .collect::<Result<Vec<f32>>>()?;
            for e in lib.expressions.emotions.values() {
                for &k in &levels {
                    let posture = lib.expressions.emotion(&e.name, k)?;
                    poses.push((format!("{} {k}", e.name), posture.to_pose(rig)));
                }
            }
            title = format!("oris: emotions at intensities {}", args.join(", "));
        }
        "visemes" => {
            poses = viseme_poses(rig, &lib.visemes);
            title =
                "oris: visemes, DECtalk codes; CODE> is the end of a diphthong's glide (fig. 5)"
                    .into();
        }
        "blend" => {
            let [emotion, code] = args else {
                return Err(Error::input(
                    "usage: oris sheet blend EMOTION VISEME (e.g. happiness aa)",
                ));
            };
            let e = lib.expressions.emotion(emotion, 1.0)?;
            let v = lib
                .visemes
                .get(code)
                .ok_or_else(|| Error::input(format!("unknown viseme '{code}'")))?;
            let keep = lib.keep.of(v.keep.as_deref());
            poses.push((emotion.clone(), e.to_pose(rig)));
            poses.push((format!("/{code}/"), v.at(0.0).to_pose(rig)));
            for w in [0.5, 1.0] {
                poses.push((
                    format!("weighted {w}+1"),
                    blend(rig, &e, w, &v.at(0.0), 1.0, keep, BlendMode::Weighted),
                ));
                poses.push((
                    format!("speech-aware {w}+1"),
                    blend(rig, &e, w, &v.at(0.0), 1.0, keep, BlendMode::SpeechAware),
                ));
            }
            title =
                format!("oris: {emotion} with /{code}/, weighted and speech-aware blends (fig. 6)");
        }
        other => {
            return Err(Error::input(format!(
                "unknown sheet '{other}': choose muscles, controls, emotions, visemes or blend"
            )))
        }
    }
    Ok((title, poses))
}

/// Render labelled poses into a contact sheet: square tiles of `tile` pixels, `columns` to
/// a row, under the title (with the view's name).
pub fn render_sheet(
    character: &Character,
    poses: &[(String, Pose)],
    title: &str,
    view: View,
    framing: Framing,
    tile: u32,
    columns: u32,
) -> Result<RgbImage> {
    let (rig, field) = (&character.rig, &character.field);
    let posed: Vec<(String, Vec<glam::Vec3>)> = poses
        .iter()
        .map(|(label, p)| (label.clone(), field.evaluate(rig, p)))
        .collect();
    render_positions_sheet(character, &posed, title, view, framing, tile, columns)
}

/// Render labelled face positions (one per vertex, e.g. blended morph targets) into a
/// contact sheet, as [`render_sheet`] does poses.
pub fn render_positions_sheet(
    character: &Character,
    faces: &[(String, Vec<glam::Vec3>)],
    title: &str,
    view: View,
    framing: Framing,
    tile: u32,
    columns: u32,
) -> Result<RgbImage> {
    if !(64..=2048).contains(&tile) || !(1..=20).contains(&columns) {
        return Err(Error::input("--tile must be 64..2048 and --columns 1..20"));
    }
    let opts = character.render_options(tile, tile);
    let camera = character.camera(view, 1.0, framing);
    let tiles: Vec<_> = faces
        .iter()
        .map(|(label, p)| {
            (
                render(&character.face.mesh, p, &camera, &opts),
                label.clone(),
            )
        })
        .collect();
    Ok(contact_sheet(
        &tiles,
        columns,
        Some(&format!("{title} ({} view)", view.name())),
    ))
}

/// Every shape of a basis at weight 1 as an engine shows it (the rest face plus the morph
/// target), labelled; shapes the muscles cannot make say so.
pub fn basis_faces(basis: &crate::CharacterBasis) -> Vec<(String, Vec<glam::Vec3>)> {
    let b = &basis.basis;
    let unreachable = basis.unreachable();
    (0..b.len())
        .map(|i| {
            let mut w = vec![0.0; b.len()];
            w[i] = 1.0;
            let name = &b.names[i];
            let label = if unreachable.contains(&name.as_str()) {
                format!("{name} (cannot)")
            } else {
                name.clone()
            };
            (label, b.blend(&w))
        })
        .collect()
}
