//! Face descriptions: which vertex is which landmark, where the openings are, and the
//! parameters that prepare a raw mesh to speak.
//!
//! Contract: parse a TOML face description (landmark name -> vertex index, opening contours
//! as upper/lower vertex chains, preparation parameters) and check it against a mesh's vertex
//! count. It knows nothing of muscles; muscles find their places through these names.

use serde::Deserialize;
use std::collections::BTreeMap;

/// The chin-to-forehead_top height on which description and rig lengths are given.
pub const REFERENCE_HEIGHT: f32 = 17.67;

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FaceDescription {
    pub landmarks: BTreeMap<String, u32>,
    pub contours: BTreeMap<String, Vec<u32>>,
    pub preparation: Preparation,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Preparation {
    pub subdivisions: u32,
    pub seal_reach: f32,
    pub eyes: EyeParams,
    pub mouth: MouthParams,
    pub teeth: TeethParams,
    pub tongue: TongueParams,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EyeParams {
    pub radius: f32,
    pub inset: f32,
    pub iris_radius: f32,
    pub pupil_radius: f32,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MouthParams {
    pub lip_depth: f32,
    pub cavity_depth: f32,
    pub cavity_width: f32,
    pub cavity_height: f32,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TeethParams {
    pub behind_lip: f32,
    pub show_below_lip: f32,
    pub arch_half_width: f32,
    pub arch_depth: f32,
    pub upper_crown: f32,
    pub lower_crown: f32,
    pub overbite: f32,
    pub overjet: f32,
    /// How finely each tooth and each gum mound is cut (each is a small closed
    /// superellipsoid; 28 of each).
    #[serde(default = "Tessellation::tooth")]
    pub tooth_mesh: Tessellation,
    #[serde(default = "Tessellation::gum")]
    pub gum_mesh: Tessellation,
}

/// How finely a generated closed part is cut: `rings` between its poles, `segments`
/// around; `2 * rings * segments` triangles.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tessellation {
    pub rings: u32,
    pub segments: u32,
}

impl Tessellation {
    /// Teeth: enough for their rounded-box crowns in a mouth close-up.
    pub fn tooth() -> Tessellation {
        Tessellation {
            rings: 6,
            segments: 12,
        }
    }

    /// Gums: soft mounds, mostly behind the lips.
    pub fn gum() -> Tessellation {
        Tessellation {
            rings: 5,
            segments: 10,
        }
    }

    /// The tongue.
    pub fn tongue() -> Tessellation {
        Tessellation {
            rings: 9,
            segments: 16,
        }
    }
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TongueParams {
    pub length: f32,
    pub half_width: f32,
    pub thickness: f32,
    pub behind_teeth: f32,
}

#[derive(Debug, thiserror::Error)]
pub enum DescriptionError {
    #[error("{source_name}: {message}")]
    Toml {
        source_name: String,
        message: String,
    },
    #[error("{source_name}: {reason}")]
    Invalid { source_name: String, reason: String },
}

/// The landmarks every face description must name (the rig and preparation rely on them).
pub const REQUIRED_LANDMARKS: &[&str] = &[
    "forehead_top",
    "chin",
    "nose_tip",
    "upper_lip_inner_centre",
    "lower_lip_inner_centre",
    "mouth_inner_corner_left",
    "mouth_inner_corner_right",
    "mouth_corner_left",
    "mouth_corner_right",
    "upper_lip_outer_centre",
    "lower_lip_outer_centre",
];

/// The contours every face description must give.
pub const REQUIRED_CONTOURS: &[&str] = &[
    "inner_lip_upper",
    "inner_lip_lower",
    "outer_lip_upper",
    "outer_lip_lower",
    "eye_left_upper",
    "eye_left_lower",
    "eye_right_upper",
    "eye_right_lower",
];

impl FaceDescription {
    /// The description of the embedded MediaPipe canonical face.
    pub fn canonical() -> FaceDescription {
        FaceDescription::parse(CANONICAL_DESCRIPTION, "<embedded face.toml>", 468)
            .expect("embedded face description is valid")
    }

    pub fn parse(
        text: &str,
        source_name: &str,
        vertex_count: usize,
    ) -> Result<FaceDescription, DescriptionError> {
        let d: FaceDescription = toml::from_str(text).map_err(|e| DescriptionError::Toml {
            source_name: source_name.to_string(),
            message: crate::datafile::toml_message(text, &e),
        })?;
        let invalid = |reason: String| DescriptionError::Invalid {
            source_name: source_name.to_string(),
            reason,
        };
        for name in REQUIRED_LANDMARKS {
            if !d.landmarks.contains_key(*name) {
                return Err(invalid(format!("required landmark '{name}' is missing")));
            }
        }
        for name in REQUIRED_CONTOURS {
            if !d.contours.contains_key(*name) {
                return Err(invalid(format!("required contour '{name}' is missing")));
            }
        }
        for (name, &v) in &d.landmarks {
            if v as usize >= vertex_count {
                return Err(invalid(format!(
                    "landmark '{name}' = {v} but the mesh has {vertex_count} vertices"
                )));
            }
        }
        for (name, chain) in &d.contours {
            if chain.len() < 3 {
                return Err(invalid(format!(
                    "contour '{name}' needs at least 3 vertices"
                )));
            }
            if let Some(v) = chain.iter().find(|&&v| v as usize >= vertex_count) {
                return Err(invalid(format!(
                    "contour '{name}' names vertex {v} but the mesh has {vertex_count} vertices"
                )));
            }
        }
        for (upper, lower) in opening_pairs() {
            let (u, l) = (&d.contours[upper], &d.contours[lower]);
            if u.first() != l.first() || u.last() != l.last() {
                return Err(invalid(format!("contours '{upper}' and '{lower}' must start and end at the same corner vertices")));
            }
        }
        if d.preparation.subdivisions > 4 {
            return Err(invalid("preparation.subdivisions must be at most 4".into()));
        }
        Ok(d)
    }

    pub fn landmark(&self, name: &str) -> Option<u32> {
        self.landmarks.get(name).copied()
    }
}

/// The (upper, lower) contour pairs that bound the openings cut into the face.
pub fn opening_pairs() -> [(&'static str, &'static str); 3] {
    [
        ("inner_lip_upper", "inner_lip_lower"),
        ("eye_left_upper", "eye_left_lower"),
        ("eye_right_upper", "eye_right_lower"),
    ]
}

pub const CANONICAL_DESCRIPTION: &str = include_str!("../assets/mediapipe/face.toml");
pub const CANONICAL_OBJ: &str = include_str!("../assets/mediapipe/canonical_face.obj");
