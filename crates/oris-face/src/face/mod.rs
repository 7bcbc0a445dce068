//! The prepared face: a raw face mesh made ready to speak and emote.
//!
//! Contract: from a mesh and its [`FaceDescription`] build a [`Face`]: the mouth and eyes cut
//! open, lips marked, the mesh Loop-subdivided (landmark ids kept), the lips sealed so the
//! neutral mouth is closed, a dark cavity behind the lips, eyeballs behind the lids, upper
//! teeth on the skull, lower teeth and tongue on the jaw. Every vertex is tagged with the
//! [`Part`] it belongs to and, for skin, its rest height above the lip line (the trimming
//! surface). Vertices that are not skin but must move with it (the lips' inner surface, the
//! cavity, the eye skirts) are [`Follower`]s of a skin vertex. Deterministic; no I/O.

pub mod eyes;
pub mod mouth;
pub mod openings;
pub mod shapes;

use crate::description::{FaceDescription, REFERENCE_HEIGHT};
use crate::mesh::TriMesh;
use glam::Vec3;
use std::collections::BTreeMap;

pub use eyes::Eye;
pub use openings::{LipLine, Opening};

/// What a vertex belongs to; muscles act on skin only, the jaw on skin and what it carries.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    Skin,
    /// Moves with a skin vertex (see [`Follower`]).
    Attached,
    UpperTeeth,
    LowerTeeth,
    Tongue,
    EyeballLeft,
    EyeballRight,
}

/// How an attached vertex takes the jaw's rotation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum JawFollow {
    /// The parent's jaw weight.
    Parent,
    /// Its own jaw weight.
    Fixed(f32),
}

/// An attached vertex moves by `factor` times its parent's muscle displacement.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Follower {
    pub vertex: u32,
    pub parent: u32,
    pub factor: f32,
    pub jaw: JawFollow,
    /// Whether it turns with its parent's eyelid.
    pub eyelid: bool,
}

#[derive(Clone, Debug)]
pub struct Face {
    /// Topology, materials and rest positions.
    pub mesh: TriMesh,
    pub landmarks: BTreeMap<String, u32>,
    pub parts: Vec<Part>,
    /// Rest height above the lip line, measured before the lips were sealed (skin and
    /// attached vertices; the sign says upper or lower lip side).
    pub lip_side: Vec<f32>,
    pub followers: Vec<Follower>,
    pub lip_line: LipLine,
    pub mouth: Opening,
    /// Subject's left eye (+x), then right.
    pub eyes: [Eye; 2],
    /// Incisal edges on the midline at rest.
    pub upper_incisor_edge: Vec3,
    pub lower_incisor_edge: Vec3,
    pub tongue: mouth::TongueShape,
    /// The tongue vertex at the tip (front-most).
    pub tongue_tip: u32,
    /// Chin to forehead_top distance, and its ratio to the reference height.
    pub height: f32,
    pub scale: f32,
    /// Rest bounds of the skin.
    pub skin_bounds: (Vec3, Vec3),
}

#[derive(Debug, thiserror::Error)]
pub enum FaceError {
    #[error(
        "opening {0}/{1} was not found on the mesh boundary after cutting (check the contours)"
    )]
    OpeningNotFound(String, String),
    #[error("landmark '{0}' is missing from the face description")]
    Landmark(String),
}

impl Face {
    /// The embedded MediaPipe canonical face, prepared.
    pub fn canonical() -> Face {
        let mesh = TriMesh::from_obj(
            crate::description::CANONICAL_OBJ,
            "<embedded canonical_face.obj>",
        )
        .expect("embedded mesh parses");
        Face::prepare(mesh, &FaceDescription::canonical()).expect("embedded face prepares")
    }

    pub fn landmark(&self, name: &str) -> Option<u32> {
        self.landmarks.get(name).copied()
    }

    pub fn landmark_position(&self, name: &str) -> Option<Vec3> {
        self.landmark(name).map(|i| self.mesh.positions[i as usize])
    }

    pub fn skin_vertex_count(&self) -> usize {
        self.parts.iter().filter(|p| **p == Part::Skin).count()
    }

    pub fn prepare(mut mesh: TriMesh, d: &FaceDescription) -> Result<Face, FaceError> {
        let lm = |name: &str| {
            d.landmark(name)
                .ok_or_else(|| FaceError::Landmark(name.to_string()))
        };
        let c = |name: &str| &d.contours[name];
        let height = (mesh.positions[lm("forehead_top")? as usize]
            - mesh.positions[lm("chin")? as usize])
            .length();
        let scale = height / REFERENCE_HEIGHT;
        mesh.materials = vec![crate::mesh::Material::Skin; mesh.triangles.len()];
        for (u, l) in crate::description::opening_pairs() {
            openings::cut_opening(&mut mesh, c(u), c(l));
        }
        let mut inner: Vec<u32> = c("inner_lip_upper").clone();
        inner.extend(c("inner_lip_lower"));
        openings::mark_lips(
            &mut mesh,
            &inner,
            c("outer_lip_upper"),
            c("outer_lip_lower"),
        );
        for _ in 0..d.preparation.subdivisions {
            mesh = crate::subdivide::loop_subdivide(&mesh);
        }
        let find = |mesh: &TriMesh, u: &str, l: &str| {
            let (uc, lc) = (c(u), c(l));
            openings::find_opening(
                &mesh.triangles,
                uc[0],
                *uc.last().unwrap(),
                uc[uc.len() / 2],
            )
            .filter(|o| o.lower.contains(&lc[lc.len() / 2]))
            .ok_or_else(|| FaceError::OpeningNotFound(u.to_string(), l.to_string()))
        };
        let mouth = find(&mesh, "inner_lip_upper", "inner_lip_lower")?;
        let eye_l = find(&mesh, "eye_left_upper", "eye_left_lower")?;
        let eye_r = find(&mesh, "eye_right_upper", "eye_right_lower")?;

        // the lip line and every skin vertex's side, from the unsealed rest face
        let skin_count = mesh.positions.len();
        let lip_line = LipLine {
            upper: openings::Profile::of(&mesh.positions, &mouth.upper, |p| p.y),
            lower: openings::Profile::of(&mesh.positions, &mouth.lower, |p| p.y),
        };
        let eps = 1e-4 * scale;
        let mut lip_side: Vec<f32> = mesh
            .positions
            .iter()
            .map(|p| lip_line.height_above(*p))
            .collect();
        let corners = [mouth.upper[0], *mouth.upper.last().unwrap()];
        for &v in &mouth.upper {
            if !corners.contains(&v) {
                lip_side[v as usize] = lip_side[v as usize].max(eps);
            }
        }
        for &v in &mouth.lower {
            if !corners.contains(&v) {
                lip_side[v as usize] = lip_side[v as usize].min(-eps);
            }
        }
        for &v in &corners {
            lip_side[v as usize] = 0.0;
        }
        let skin = vec![true; skin_count];
        openings::seal_lips(
            &mut mesh.positions,
            &skin,
            &lip_side,
            &lip_line,
            d.preparation.seal_reach * scale,
            0.025 * scale,
        );
        let skin_bounds = crate::mesh::bounds_of(&mesh.positions);
        let mut parts = vec![Part::Skin; skin_count];
        let mut followers = Vec::new();

        // cavity behind the lips (its triangles use global ids)
        let first = mesh.positions.len() as u32;
        let (cav, cav_followers, cav_sides) = mouth::cavity(
            &mesh.positions,
            &mouth,
            &lip_line,
            &lip_side,
            &d.preparation.mouth,
            scale,
            first,
        );
        push_attached(&mut mesh, cav);
        parts.resize(mesh.positions.len(), Part::Attached);
        lip_side.extend(cav_sides);
        followers.extend(cav_followers);

        // eyes
        let mut eyes = Vec::new();
        for (opening, part) in [(eye_l, Part::EyeballLeft), (eye_r, Part::EyeballRight)] {
            let centre = eyes::eye_centre(&mesh.positions, &opening, &d.preparation.eyes, scale);
            let first = mesh.positions.len() as u32;
            let (parts_mesh, eye_followers) = eyes::eye_parts(
                &mesh.positions,
                &opening,
                centre,
                &d.preparation.eyes,
                scale,
                first,
            );
            let skirt_len = eye_followers.len();
            push_attached(&mut mesh, parts_mesh);
            for (k, _) in (first..mesh.positions.len() as u32).enumerate() {
                parts.push(if k < skirt_len { Part::Attached } else { part });
                let side = if k < skirt_len {
                    lip_side[eye_followers[k].parent as usize]
                } else {
                    0.0
                };
                lip_side.push(side);
            }
            followers.extend(eye_followers);
            eyes.push(Eye {
                centre,
                radius: d.preparation.eyes.radius * scale,
                opening,
                eyeball_start: first + skirt_len as u32,
                eyeball_end: mesh.positions.len() as u32,
            });
        }

        // teeth and tongue
        let upper_inner = mesh.positions[lm("upper_lip_inner_centre")? as usize];
        let mp = mouth::mouthparts(
            &lip_line,
            upper_inner,
            &d.preparation.teeth,
            &d.preparation.tongue,
            scale,
        );
        for (m, part) in [
            (&mp.upper_teeth, Part::UpperTeeth),
            (&mp.lower_teeth, Part::LowerTeeth),
            (&mp.tongue, Part::Tongue),
        ] {
            mesh.append(m);
            parts.resize(mesh.positions.len(), part);
            lip_side.resize(mesh.positions.len(), 0.0);
        }
        let tongue_tip = (0..mesh.positions.len())
            .filter(|&i| parts[i] == Part::Tongue)
            .max_by(|&a, &b| mesh.positions[a].z.total_cmp(&mesh.positions[b].z))
            .expect("tongue has vertices") as u32;
        mesh.uvs.clear();
        let [left, right]: [Eye; 2] = eyes.try_into().expect("two eyes");
        Ok(Face {
            mesh,
            landmarks: d.landmarks.clone(),
            parts,
            lip_side,
            followers,
            lip_line,
            mouth,
            eyes: [left, right],
            tongue: mp.tongue_shape,
            tongue_tip,
            upper_incisor_edge: mp.upper_edge,
            lower_incisor_edge: mp.lower_edge,
            height,
            scale,
            skin_bounds,
        })
    }
}

/// Append a mesh whose triangles already use global vertex ids.
fn push_attached(mesh: &mut TriMesh, part: TriMesh) {
    mesh.positions.extend_from_slice(&part.positions);
    mesh.triangles.extend_from_slice(&part.triangles);
    mesh.materials.extend_from_slice(&part.materials);
}
