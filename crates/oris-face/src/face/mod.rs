//! The prepared face: a raw face mesh made ready to speak and emote.
//!
//! Contract: from a mesh and its [`FaceDescription`] build a [`Face`]: the mouth and eyes cut
//! open, lips marked, the mesh Loop-subdivided (landmark ids kept), the lips sealed so the
//! neutral mouth is closed, a dark cavity behind the lips, eyeballs behind the lids, upper
//! teeth on the skull, lower teeth and tongue on the jaw. Every vertex is tagged with the
//! [`Part`] it belongs to and, for skin, its rest height above the lip line (the trimming
//! surface). Vertices that are not skin but must move with it (the lips' inner surface, the
//! cavity, the eye skirts) are [`Follower`]s of a skin vertex. Deterministic; no I/O. It
//! knows no muscles, rigs or poses: those find their places through its landmarks and tags.

pub mod brows;
pub mod eyes;
pub mod mouth;
pub mod openings;
mod pieces;
pub mod shapes;

use crate::description::{opening_pairs, FaceDescription, REFERENCE_HEIGHT};
use crate::mesh::{Material, TriMesh};
use glam::Vec3;
use std::collections::BTreeMap;

pub use eyes::Eye;
pub use openings::{LipLine, Opening};

/// What a vertex belongs to; muscles act on skin only, the jaw on skin and what it carries.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    /// The face's surface, moved by the muscles.
    Skin,
    /// Moves with a skin vertex (see [`Follower`]).
    Attached,
    /// The upper teeth and gums, fixed to the skull.
    UpperTeeth,
    /// The lower teeth and gums, carried by the jaw.
    LowerTeeth,
    /// The tongue, moved by its controls and carried by the jaw.
    Tongue,
    /// The subject's left eyeball (+x).
    EyeballLeft,
    /// The subject's right eyeball.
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
    /// The attached vertex.
    pub vertex: u32,
    /// The skin vertex it follows.
    pub parent: u32,
    /// Fraction of the parent's muscle displacement it takes.
    pub factor: f32,
    /// How it takes the jaw's rotation.
    pub jaw: JawFollow,
    /// Whether it turns with its parent's eyelid.
    pub eyelid: bool,
}

/// A face prepared to speak: the mesh with its openings, inner parts and per-vertex tags.
#[derive(Clone, Debug)]
pub struct Face {
    /// Topology, materials and rest positions.
    pub mesh: TriMesh,
    /// Landmark name -> vertex id (ids survive subdivision).
    pub landmarks: BTreeMap<String, u32>,
    /// What each vertex belongs to.
    pub parts: Vec<Part>,
    /// Rest height above the lip line, measured before the lips were sealed (skin and
    /// attached vertices; the sign says upper or lower lip side).
    pub lip_side: Vec<f32>,
    /// The vertices that move with a skin vertex.
    pub followers: Vec<Follower>,
    /// The lip line (the trimming surface) of the unsealed rest face.
    pub lip_line: LipLine,
    /// The mouth opening's inner lip chains.
    pub mouth: Opening,
    /// Subject's left eye (+x), then right.
    pub eyes: [Eye; 2],
    /// Incisal edge of the upper teeth on the midline at rest.
    pub upper_incisor_edge: Vec3,
    /// Incisal edge of the lower teeth on the midline at rest.
    pub lower_incisor_edge: Vec3,
    /// The tongue at rest, for its controls.
    pub tongue: mouth::TongueShape,
    /// The tongue vertex at the tip (front-most).
    pub tongue_tip: u32,
    /// Chin to forehead_top distance (face units).
    pub height: f32,
    /// `height` over the reference height: face units per reference centimetre.
    pub scale: f32,
    /// Rest bounds of the skin.
    pub skin_bounds: (Vec3, Vec3),
    /// What the preparation found doubtful in the mesh, each with what to change (pieces
    /// not joined to the face, taken for skin; inner lip contours deep behind the outer
    /// ones); empty for the canonical face.
    pub warnings: Vec<String>,
}

/// Why a mesh and its description could not be prepared.
#[derive(Debug, thiserror::Error)]
pub enum FaceError {
    /// The opening between the named upper and lower contours was not found on the mesh
    /// boundary after cutting.
    #[error(
        "opening {0}/{1} was not found on the mesh boundary after cutting (check the contours)"
    )]
    OpeningNotFound(String, String),
    /// A landmark the preparation needs is not named.
    #[error("landmark '{0}' is missing from the face description")]
    Landmark(String),
    /// Two consecutive points of a contour are not joined by an edge of the mesh.
    #[error("contour '{contour}': vertices {a} and {b} are not joined by a mesh edge (a contour must follow the mesh's edges, point to neighbouring point)")]
    ContourGap {
        /// The contour's name.
        contour: String,
        /// The first vertex.
        a: u32,
        /// The next one.
        b: u32,
    },
    /// The lips spread beyond the outer lip contours.
    #[error("the lips took {share:.0}% of the mesh's triangles: the outer lip contours must close the lips off from the rest of the face (check outer_lip_upper and outer_lip_lower)")]
    LipsLeak {
        /// Percent of the triangles marked as lips.
        share: f32,
    },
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

    /// The vertex id of a landmark.
    pub fn landmark(&self, name: &str) -> Option<u32> {
        self.landmarks.get(name).copied()
    }

    /// The rest position of a landmark.
    pub fn landmark_position(&self, name: &str) -> Option<Vec3> {
        self.landmark(name).map(|i| self.mesh.positions[i as usize])
    }

    /// How many vertices are skin.
    pub fn skin_vertex_count(&self) -> usize {
        self.parts.iter().filter(|p| **p == Part::Skin).count()
    }

    /// Prepare a raw face mesh and its description, step by step (see the module's
    /// contract). Fails when a landmark it needs is missing or an opening is not found
    /// after cutting.
    pub fn prepare(mut mesh: TriMesh, d: &FaceDescription) -> Result<Face, FaceError> {
        let (height, scale) = face_size(&mesh, d)?;
        check_contours(&mesh, d)?;
        let mut warnings = pieces::detached_pieces(&mesh, d);
        warnings.extend(mouth_contour_depth(&mesh, d));
        cut_openings(&mut mesh, d);
        mark_lips(&mut mesh, d);
        let lips = mesh
            .materials
            .iter()
            .filter(|m| **m == Material::Lips)
            .count();
        let share = 100.0 * lips as f32 / mesh.triangles.len().max(1) as f32;
        if share > MAX_LIP_SHARE {
            return Err(FaceError::LipsLeak { share });
        }
        let mut mesh = subdivide(mesh, d.preparation.subdivisions);
        brows::mark_brows(&mut mesh, d);
        let (mouth, [eye_l, eye_r]) = find_openings(&mesh, d)?;
        let lip_line = trace_lip_line(&mesh.positions, &mouth);
        let lip_side = lip_sides(&mesh.positions, &mouth, &lip_line, scale);
        seal(&mut mesh.positions, &lip_side, &lip_line, d, scale);
        let skin_bounds = crate::mesh::bounds_of(&mesh.positions);
        let mut tags = Tags::skin(lip_side);
        add_cavity(&mut mesh, &mut tags, &mouth, &lip_line, d, scale);
        let left = add_eye(&mut mesh, &mut tags, eye_l, Part::EyeballLeft, d, scale);
        let right = add_eye(&mut mesh, &mut tags, eye_r, Part::EyeballRight, d, scale);
        let upper_inner = mesh.positions[landmark(d, "upper_lip_inner_centre")? as usize];
        let mp = add_mouthparts(&mut mesh, &mut tags, &lip_line, upper_inner, d, scale);
        let tongue_tip = tongue_tip(&mesh.positions, &tags.parts);
        mesh.uvs.clear();
        let Tags {
            parts,
            lip_side,
            followers,
        } = tags;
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
            warnings,
        })
    }
}

/// The per-vertex tags gathered while the preparation appends parts: each vertex's part and
/// lip side, and the followers.
struct Tags {
    parts: Vec<Part>,
    lip_side: Vec<f32>,
    followers: Vec<Follower>,
}

impl Tags {
    /// Every vertex so far is skin, with these lip sides.
    fn skin(lip_side: Vec<f32>) -> Tags {
        Tags {
            parts: vec![Part::Skin; lip_side.len()],
            lip_side,
            followers: Vec::new(),
        }
    }
}

/// The vertex of a landmark the preparation needs.
fn landmark(d: &FaceDescription, name: &str) -> Result<u32, FaceError> {
    d.landmark(name)
        .ok_or_else(|| FaceError::Landmark(name.to_string()))
}

/// How far behind the outer lip contour, as a share of the mouth's width, the inner one may
/// lie before it is taken for a contour on the mouth's socket instead of where the lips meet
/// (the canonical face: 0.06).
const MAX_INNER_LIP_DEPTH: f32 = 0.25;

/// A warning when the inner lip contours lie deep behind the outer ones: on a head with a
/// mouth socket, a contour along the socket's seam instead of the lips' meeting edge; sealing
/// the mouth there crushes the lips.
fn mouth_contour_depth(mesh: &TriMesh, d: &FaceDescription) -> Option<String> {
    let mean_z = |names: [&str; 2]| {
        let ids: Vec<u32> = names.iter().flat_map(|n| contour(d, n).to_vec()).collect();
        ids.iter()
            .map(|&i| mesh.positions[i as usize].z)
            .sum::<f32>()
            / ids.len().max(1) as f32
    };
    let outer = contour(d, "outer_lip_upper");
    let (first, last) = (outer.first()?, outer.last()?);
    let width = (mesh.positions[*last as usize] - mesh.positions[*first as usize]).length();
    let depth = mean_z(["outer_lip_upper", "outer_lip_lower"])
        - mean_z(["inner_lip_upper", "inner_lip_lower"]);
    (width > 0.0 && depth > MAX_INNER_LIP_DEPTH * width).then(|| {
        format!(
            "the inner lip contours lie {:.0}% of the mouth's width behind the outer ones (at most {:.0}% expected): \
             they should run along the lips' edges where the lips meet, not along the mouth's socket inside; \
             sealing the mouth there crushes the lips (change inner_lip_upper and inner_lip_lower in the description)",
            100.0 * depth / width,
            100.0 * MAX_INNER_LIP_DEPTH
        )
    })
}

/// A contour of the description (every required one is there once it is parsed).
fn contour<'a>(d: &'a FaceDescription, name: &str) -> &'a [u32] {
    &d.contours[name]
}

/// The face's size: its chin-to-forehead_top height and that height's ratio to the
/// reference height (the scale of every reference length).
fn face_size(mesh: &TriMesh, d: &FaceDescription) -> Result<(f32, f32), FaceError> {
    let height = (mesh.positions[landmark(d, "forehead_top")? as usize]
        - mesh.positions[landmark(d, "chin")? as usize])
        .length();
    Ok((height, height / REFERENCE_HEIGHT))
}

/// Makes every triangle skin and cuts the mouth and both eyes open along their contours.
fn cut_openings(mesh: &mut TriMesh, d: &FaceDescription) {
    mesh.materials = vec![Material::Skin; mesh.triangles.len()];
    for (u, l) in opening_pairs() {
        openings::cut_opening(mesh, contour(d, u), contour(d, l));
    }
}

/// The largest share of a face's triangles (percent) the lips may take; beyond it the outer
/// lip contours leak (the embedded face's lips are about 3%).
const MAX_LIP_SHARE: f32 = 20.0;

/// Every contour follows the mesh's edges: consecutive points share an edge.
fn check_contours(mesh: &TriMesh, d: &FaceDescription) -> Result<(), FaceError> {
    let mut edges = std::collections::HashSet::new();
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            edges.insert((a.min(b), a.max(b)));
        }
    }
    for (name, points) in &d.contours {
        for w in points.windows(2) {
            let (a, b) = (w[0], w[1]);
            if a != b && !edges.contains(&(a.min(b), a.max(b))) {
                return Err(FaceError::ContourGap {
                    contour: name.clone(),
                    a,
                    b,
                });
            }
        }
    }
    Ok(())
}

/// Marks as lips the triangles between the inner and the outer lip contours.
fn mark_lips(mesh: &mut TriMesh, d: &FaceDescription) {
    let mut inner: Vec<u32> = contour(d, "inner_lip_upper").to_vec();
    inner.extend(contour(d, "inner_lip_lower"));
    openings::mark_lips(
        mesh,
        &inner,
        contour(d, "outer_lip_upper"),
        contour(d, "outer_lip_lower"),
    );
}

/// Loop-subdivides `steps` times; landmark and contour vertex ids stay valid.
fn subdivide(mut mesh: TriMesh, steps: u32) -> TriMesh {
    for _ in 0..steps {
        mesh = crate::subdivide::loop_subdivide(&mesh);
    }
    mesh
}

/// Finds the mouth and the two eye openings (left, right) on the subdivided mesh.
fn find_openings(
    mesh: &TriMesh,
    d: &FaceDescription,
) -> Result<(Opening, [Opening; 2]), FaceError> {
    let mouth = find_opening(mesh, d, "inner_lip_upper", "inner_lip_lower")?;
    let eye_l = find_opening(mesh, d, "eye_left_upper", "eye_left_lower")?;
    let eye_r = find_opening(mesh, d, "eye_right_upper", "eye_right_lower")?;
    Ok((mouth, [eye_l, eye_r]))
}

/// Finds the boundary loop through the corners and middle of contour `u` whose other chain
/// passes through the middle of contour `l`.
fn find_opening(
    mesh: &TriMesh,
    d: &FaceDescription,
    u: &str,
    l: &str,
) -> Result<Opening, FaceError> {
    let (uc, lc) = (contour(d, u), contour(d, l));
    openings::find_opening(
        &mesh.triangles,
        uc[0],
        *uc.last().unwrap(),
        uc[uc.len() / 2],
    )
    .filter(|o| o.lower.contains(&lc[lc.len() / 2]))
    .ok_or_else(|| FaceError::OpeningNotFound(u.to_string(), l.to_string()))
}

/// The lip line of the unsealed rest face, from the inner lips' height profiles.
fn trace_lip_line(positions: &[Vec3], mouth: &Opening) -> LipLine {
    LipLine {
        upper: openings::Profile::of(positions, &mouth.upper, |p| p.y),
        lower: openings::Profile::of(positions, &mouth.lower, |p| p.y),
    }
}

/// Every vertex's rest height above the lip line, with the inner lips kept on their own
/// side (at least `1e-4 * scale` from the line) and the mouth corners on it.
fn lip_sides(positions: &[Vec3], mouth: &Opening, lip_line: &LipLine, scale: f32) -> Vec<f32> {
    let eps = 1e-4 * scale;
    let mut lip_side: Vec<f32> = positions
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
    lip_side
}

/// Seals the lips so the neutral mouth is closed (every vertex so far is skin).
fn seal(
    positions: &mut [Vec3],
    lip_side: &[f32],
    lip_line: &LipLine,
    d: &FaceDescription,
    scale: f32,
) {
    let skin = vec![true; positions.len()];
    openings::seal_lips(
        positions,
        &skin,
        lip_side,
        lip_line,
        d.preparation.seal_reach * scale,
        0.025 * scale,
    );
}

/// Appends the cavity behind the lips: attached vertices following the lips and the jaw.
fn add_cavity(
    mesh: &mut TriMesh,
    tags: &mut Tags,
    opening: &Opening,
    lip_line: &LipLine,
    d: &FaceDescription,
    scale: f32,
) {
    // its triangles use global ids
    let first = mesh.positions.len() as u32;
    let (cav, cav_followers, cav_sides) = mouth::cavity(
        &mesh.positions,
        opening,
        lip_line,
        &tags.lip_side,
        &d.preparation.mouth,
        scale,
        first,
    );
    push_attached(mesh, cav);
    tags.parts.resize(mesh.positions.len(), Part::Attached);
    tags.lip_side.extend(cav_sides);
    tags.followers.extend(cav_followers);
}

/// Appends one eye behind its lid opening: the skirt (attached to the lid margin, on its
/// lip side), then the eyeball tagged `part`.
fn add_eye(
    mesh: &mut TriMesh,
    tags: &mut Tags,
    opening: Opening,
    part: Part,
    d: &FaceDescription,
    scale: f32,
) -> Eye {
    let p = &d.preparation.eyes;
    let centre = eyes::eye_centre(&mesh.positions, &opening, p, scale);
    let first = mesh.positions.len() as u32;
    let (parts_mesh, eye_followers) =
        eyes::eye_parts(&mesh.positions, &opening, centre, p, scale, first);
    let skirt_len = eye_followers.len();
    push_attached(mesh, parts_mesh);
    // the skirt's vertices come first, one per follower
    for f in &eye_followers {
        tags.parts.push(Part::Attached);
        tags.lip_side.push(tags.lip_side[f.parent as usize]);
    }
    tags.parts.resize(mesh.positions.len(), part);
    tags.lip_side.resize(mesh.positions.len(), 0.0);
    tags.followers.extend(eye_followers);
    Eye {
        centre,
        radius: p.radius * scale,
        opening,
        eyeball_start: first + skirt_len as u32,
        eyeball_end: mesh.positions.len() as u32,
    }
}

/// Appends the upper teeth, the lower teeth and the tongue, placed behind the closed lips.
fn add_mouthparts(
    mesh: &mut TriMesh,
    tags: &mut Tags,
    lip_line: &LipLine,
    upper_inner: Vec3,
    d: &FaceDescription,
    scale: f32,
) -> mouth::Mouthparts {
    let mp = mouth::mouthparts(
        lip_line,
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
        tags.parts.resize(mesh.positions.len(), part);
        tags.lip_side.resize(mesh.positions.len(), 0.0);
    }
    mp
}

/// The tongue's front-most vertex, its tip.
fn tongue_tip(positions: &[Vec3], parts: &[Part]) -> u32 {
    (0..positions.len())
        .filter(|&i| parts[i] == Part::Tongue)
        .max_by(|&a, &b| positions[a].z.total_cmp(&positions[b].z))
        .expect("tongue has vertices") as u32
}

/// Append a mesh whose triangles already use global vertex ids.
fn push_attached(mesh: &mut TriMesh, part: TriMesh) {
    mesh.positions.extend_from_slice(&part.positions);
    mesh.triangles.extend_from_slice(&part.triangles);
    mesh.materials.extend_from_slice(&part.materials);
}
