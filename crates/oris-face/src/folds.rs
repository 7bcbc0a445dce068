//! Fold regions: where squeezed skin folds into fine wrinkles, beyond the paper. The rig's
//! `[[fold]]` entries (forehead lines across a raised forehead, the frown's vertical
//! furrows, crow's feet fanning from the outer eye corner, ...) bound to a face, and
//! resolved to the per-vertex [`FoldMap`] a renderer draws them from (oris-render's
//! `folds` module tilts the shading normal by the map where the skin is squeezed along
//! it). Contract: [`bind`] checks every entry and places it on the face (a [`RigError`]
//! naming the file, the entry and the reason otherwise); [`fold_map`] gives each skin
//! vertex the region that weighs most there: its weight, its phase across the folds (one
//! crease per whole number) and the direction across them at rest. It does not move the
//! skin, and knows nothing of muscles or of how the folds are drawn.

use glam::Vec3;
use oris_mesh::{FoldMap, FoldVertex};

use crate::face::{Face, Part};
use crate::rig::spec::{FoldPattern, FoldSpec};
use crate::rig::RigError;

/// A fold region bound to a face (lengths in the face's units).
#[derive(Clone, Debug, PartialEq)]
pub struct Fold {
    /// The region's name (a symmetric entry's mirror ends in `_right`).
    pub name: String,
    /// Its centre.
    pub centre: Vec3,
    /// Semi-axes: full weight within half of them, none beyond.
    pub radius: Vec3,
    /// How the folds run.
    pub run: FoldRun,
    /// Distance between neighbouring creases (for a fan, at half the radius).
    pub spacing: f32,
    /// Where the creases lie: the phase at the centre.
    pub phase: f32,
    /// How deep they fold, 0..1.
    pub depth: f32,
    /// What the folds are, in words.
    pub does: String,
}

/// How a region's folds run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FoldRun {
    /// Straight folds; the skin squeezed along `across` (unit).
    Parallel {
        /// The squeeze's direction.
        across: Vec3,
    },
    /// Folds fanning out from the centre toward `toward` (unit), within `half_angle`
    /// radians of it; the skin squeezed around the centre.
    Radial {
        /// The middle of the fan.
        toward: Vec3,
        /// Half the fan's angle.
        half_angle: f32,
    },
}

/// Binds the rig's `[[fold]]` entries to `face`, each symmetric one followed by its mirror.
pub fn bind(specs: &[FoldSpec], face: &Face, source_name: &str) -> Result<Vec<Fold>, RigError> {
    let invalid = |what: &str, reason: String| RigError::Invalid {
        source_name: source_name.to_string(),
        what: what.to_string(),
        reason,
    };
    let mut out: Vec<Fold> = Vec::new();
    for s in specs {
        let positive = |field: &str, v: f32| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(invalid(
                    &s.name,
                    format!("{field} must be a positive number, found {v}"),
                ))
            }
        };
        for r in s.radius.axes() {
            positive("radius", r)?;
        }
        positive("spacing", s.spacing)?;
        if !s.phase.is_finite() {
            return Err(invalid(
                &s.name,
                format!("phase must be a number, found {}", s.phase),
            ));
        }
        if !(0.0..=1.0).contains(&s.depth) {
            return Err(invalid(
                &s.name,
                format!("depth must be in 0..1, found {}", s.depth),
            ));
        }
        let direction = |field: &str, v: Option<[f32; 3]>| -> Result<Vec3, RigError> {
            let v = v.ok_or_else(|| {
                invalid(
                    &s.name,
                    format!("a {:?} fold needs `{field}`", s.pattern).to_lowercase(),
                )
            })?;
            let v = Vec3::from(v);
            if !v.is_finite() || v.length() < 1e-6 {
                return Err(invalid(
                    &s.name,
                    format!("{field} must be a direction, found {v}"),
                ));
            }
            Ok(v.normalize())
        };
        let run = match s.pattern {
            FoldPattern::Parallel => FoldRun::Parallel {
                across: direction("across", s.across)?,
            },
            FoldPattern::Radial => {
                let fan = s.fan_deg.unwrap_or(180.0);
                if !(fan > 0.0 && fan <= 180.0) {
                    return Err(invalid(
                        &s.name,
                        format!("fan_deg must be in 0..180, found {fan}"),
                    ));
                }
                FoldRun::Radial {
                    toward: direction("toward", s.toward)?,
                    half_angle: fan.to_radians(),
                }
            }
        };
        let sides: Vec<(String, bool)> = if s.symmetric {
            if !crate::rig::spec::is_left(&s.name) {
                return Err(invalid(
                    &s.name,
                    "a symmetric fold is written for the left side: its name must end in _left"
                        .into(),
                ));
            }
            vec![
                (s.name.clone(), false),
                (crate::rig::spec::mirror_name(&s.name), true),
            ]
        } else {
            vec![(s.name.clone(), false)]
        };
        for (name, mirror) in sides {
            if out.iter().any(|f| f.name == name) {
                return Err(invalid(&name, "defined twice".into()));
            }
            let at = if mirror {
                s.at.mirrored()
            } else {
                s.at.clone()
            };
            let centre = at
                .resolve(face)
                .map_err(|r| invalid(&name, format!("at: {r}")))?;
            let flip = |v: Vec3| if mirror { Vec3::new(-v.x, v.y, v.z) } else { v };
            let run = match run {
                FoldRun::Parallel { across } => FoldRun::Parallel {
                    across: flip(across),
                },
                FoldRun::Radial { toward, half_angle } => FoldRun::Radial {
                    toward: flip(toward),
                    half_angle,
                },
            };
            out.push(Fold {
                name,
                centre,
                radius: Vec3::from(s.radius.axes()) * face.scale,
                run,
                spacing: s.spacing * face.scale,
                phase: s.phase,
                depth: s.depth,
                does: s.does.clone(),
            });
        }
    }
    Ok(out)
}

/// 1 at 0, 0 at 1, smooth at both ends.
fn fade(t: f32) -> f32 {
    let t = t.clamp(0.0, 1.0);
    1.0 - t * t * (3.0 - 2.0 * t)
}

/// Each skin vertex's fold from the region that weighs most there (see the module notes).
/// A region hides those before it in the rig where it weighs: its weight `w` leaves them
/// `1 - w` of theirs; and the winner keeps only its lead over the runner-up, so that the
/// folds fade out where one region hands over to another (the frown's furrows to the
/// forehead's lines) instead of the phase jumping there.
pub fn fold_map(face: &Face, folds: &[Fold]) -> FoldMap {
    let rest = &face.mesh.positions;
    let normals = face.mesh.vertex_normals(rest);
    // The surface's normal at a centre: that of the nearest skin vertex.
    let normal_at = |c: Vec3| {
        let mut best = (f32::INFINITY, Vec3::Z);
        for (i, p) in rest.iter().enumerate() {
            let d = p.distance_squared(c);
            if face.parts[i] == Part::Skin && d < best.0 {
                best = (d, normals[i]);
            }
        }
        best.1
    };
    let planes: Vec<Vec3> = folds.iter().map(|f| normal_at(f.centre)).collect();
    let vertices = rest
        .iter()
        .enumerate()
        .map(|(i, &p)| {
            if face.parts[i] != Part::Skin {
                return FoldVertex::default();
            }
            // Each region's own weight here, then what the later ones leave it. Where
            // none weighs, the nearest region (relative to its radius) still gives the
            // phase and direction, with weight 0: the renderer interpolates the phase
            // across triangles whose other corners fold.
            let own: Vec<f32> = folds
                .iter()
                .map(|f| fade((((p - f.centre) / f.radius).length() - 0.5) * 2.0))
                .collect();
            let nearest = (0..folds.len()).min_by(|&a, &b| {
                let rel = |k: usize| ((p - folds[k].centre) / folds[k].radius).length();
                rel(a).total_cmp(&rel(b))
            });
            let mut best = FoldVertex::default();
            let (mut best_weight, mut second) = (-1.0f32, 0.0f32);
            for (k, (f, &n)) in folds.iter().zip(&planes).enumerate() {
                let r = p - f.centre;
                let dist = (r / f.radius).length();
                let left: f32 = own[k + 1..].iter().map(|w| 1.0 - w).product();
                let mut weight = f.depth * own[k] * left;
                if weight <= best_weight && !(weight == 0.0 && Some(k) == nearest) {
                    second = second.max(weight);
                    continue;
                }
                let (phase, across) = match f.run {
                    FoldRun::Parallel { across } => (r.dot(across) / f.spacing + f.phase, across),
                    FoldRun::Radial { toward, half_angle } => {
                        // In the surface's plane at the centre: the angle from the fan's
                        // middle, and the direction around the centre.
                        let flat = r - n * r.dot(n);
                        let mid = (toward - n * toward.dot(n)).normalize_or_zero();
                        let side = n.cross(mid);
                        let angle = flat.dot(side).atan2(flat.dot(mid));
                        // Fading out at the fan's edges and toward the centre, where the
                        // folds would crowd together.
                        weight *= fade((angle.abs() / half_angle - 0.6) / 0.4)
                            * (1.0 - fade((dist - 0.15) / 0.25));
                        let reach = f.radius.max_element();
                        let count = (0.5 * reach * half_angle / f.spacing).max(1.0);
                        let around = n.cross(flat).normalize_or_zero();
                        (angle / half_angle * count + f.phase, around)
                    }
                };
                let first_nearest = weight == 0.0 && Some(k) == nearest && best_weight <= 0.0;
                if (weight > best_weight || first_nearest) && across != Vec3::ZERO {
                    second = second.max(best_weight);
                    best = FoldVertex {
                        weight,
                        phase,
                        across,
                    };
                    best_weight = weight;
                } else {
                    second = second.max(weight);
                }
            }
            // Where two regions meet, the one that wins keeps only its lead: the folds
            // fade out where the phase changes hands instead of jumping.
            best.weight = (best.weight - second).max(0.0);
            best
        })
        .collect();
    FoldMap { vertices }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rig::{RigSpec, DEFAULT_RIG};
    use crate::Rig;

    #[test]
    fn the_default_regions_lie_where_they_should_and_fold_the_right_way() {
        let face = Face::canonical();
        let rig = Rig::default_for(&face);
        let names: Vec<&str> = rig.folds.iter().map(|f| f.name.as_str()).collect();
        for n in [
            "forehead",
            "glabella",
            "crows_feet_left",
            "crows_feet_right",
            "lower_lid_right",
        ] {
            assert!(names.contains(&n), "{n} missing from {names:?}");
        }
        let map = fold_map(&face, &rig.folds);
        assert_eq!(map.vertices.len(), face.mesh.positions.len());
        let at = |name: &str| {
            let id = face.landmarks[name] as usize;
            map.vertices[id]
        };
        // The forehead's centre folds (the glabella's furrows below take a little), across
        // y; the glabella across x.
        let f = at("forehead_centre");
        assert!(f.weight > 0.8 && f.across.y > 0.99, "{f:?}");
        let g = at("glabella");
        assert!(g.weight > 0.5 && g.across.x.abs() > 0.99, "{g:?}");
        // The chin and the lips do not fold.
        assert_eq!(at("chin_front").weight, 0.0);
        assert_eq!(at("upper_lip_outer_centre").weight, 0.0);
        // Crow's feet run around the outer eye corner: beside it (lateral), across y.
        let corner = face.landmark_position("eye_outer_corner_left").unwrap();
        let beside = (0..face.mesh.positions.len())
            .filter(|&i| face.parts[i] == Part::Skin)
            .min_by(|&a, &b| {
                let want = corner + Vec3::new(1.0, 0.0, -0.6);
                let d = |i: usize| face.mesh.positions[i].distance(want);
                d(a).total_cmp(&d(b))
            })
            .unwrap();
        let c = map.vertices[beside];
        assert!(c.weight > 0.3 && c.across.y.abs() > 0.8, "{c:?}");
        // Mirrored: the right side's phase and weight match the left's mirror vertex.
        let (l, r) = (at("eye_outer_corner_left"), at("eye_outer_corner_right"));
        assert!((l.weight - r.weight).abs() < 1e-3, "{l:?} {r:?}");
        // Creases 0.8 cm apart on the forehead: the phase grows by 1 per 0.8 cm up.
        let top = at("forehead_top");
        let rise = face.landmark_position("forehead_top").unwrap().y
            - face.landmark_position("forehead_centre").unwrap().y;
        let want = rise / (0.8 * face.scale);
        assert!(
            ((top.phase - f.phase) - want).abs() < 0.05,
            "{} {want}",
            top.phase - f.phase
        );
    }

    #[test]
    fn bad_fold_entries_are_refused_by_name() {
        let face = Face::canonical();
        let with = |entry: &str| {
            let text = format!("{DEFAULT_RIG}\n[[fold]]\n{entry}\n");
            RigSpec::parse(&text, "test.toml").and_then(|s| s.bind(&face, "test.toml"))
        };
        let base = "name = \"x\"\nat = \"glabella\"\nradius = 1\ndoes = \"x\"\n";
        for (entry, says) in [
            (
                "pattern = \"parallel\"\nacross = [1, 0, 0]\nspacing = 0",
                "spacing must be a positive",
            ),
            ("pattern = \"parallel\"\nspacing = 0.3", "needs `across`"),
            ("pattern = \"radial\"\nspacing = 0.3", "needs `toward`"),
            (
                "pattern = \"parallel\"\nacross = [0, 0, 0]\nspacing = 0.3",
                "must be a direction",
            ),
            (
                "pattern = \"radial\"\ntoward = [1, 0, 0]\nfan_deg = 200\nspacing = 0.3",
                "fan_deg",
            ),
            (
                "pattern = \"parallel\"\nacross = [1, 0, 0]\nspacing = 0.3\ndepth = 2",
                "depth",
            ),
        ] {
            let err = with(&format!("{base}{entry}"))
                .expect_err(entry)
                .to_string();
            assert!(
                err.contains("test.toml") && err.contains("x") && err.contains(says),
                "{err}"
            );
        }
        let err = with("name = \"x\"\nat = \"glabella\"\nradius = \"wide\"\npattern = \"parallel\"\nacross = [1, 0, 0]\nspacing = 0.3\ndoes = \"x\"")
            .expect_err("a word for a radius")
            .to_string();
        assert!(
            err.contains("test.toml") && err.contains("radius must be a number or [x, y, z]"),
            "{err}"
        );
        let err = with(&format!("{base}pattern = \"spiral\"\nspacing = 1"))
            .expect_err("unknown pattern")
            .to_string();
        assert!(err.contains("spiral"), "{err}");
        let err = with("name = \"glabella\"\nat = \"nasion\"\nradius = 1\npattern = \"parallel\"\nacross = [1, 0, 0]\nspacing = 0.3\ndoes = \"again\"")
            .expect_err("twice")
            .to_string();
        assert!(err.contains("defined twice"), "{err}");
    }
}
