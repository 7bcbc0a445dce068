//! The eyes: an eyeball (sclera, iris, pupil) behind each lid opening and a short skirt from
//! the lid margins back onto the eyeball so no gap shows around it.
//!
//! Contract: takes the positions and a lid opening of the face being prepared and gives the
//! eyeball's centre, then the skirt and eyeball mesh (triangles in global vertex ids) with
//! the skirt's followers. It knows no eyelid motion, gaze or rig.

use super::openings::Opening;
use super::shapes::eyeball;
use super::{Follower, JawFollow};
use crate::description::EyeParams;
use crate::mesh::{Material, TriMesh};
use glam::Vec3;

/// One eye of the prepared face.
#[derive(Clone, Debug, PartialEq)]
pub struct Eye {
    /// Centre of the eyeball: lids and the eyeball rotate about it.
    pub centre: Vec3,
    /// Radius of the eyeball (face units).
    pub radius: f32,
    /// Lid margins on the prepared mesh (upper and lower chains, corner to corner).
    pub opening: Opening,
    /// The eyeball's first vertex: its vertices are `eyeball_start .. eyeball_end`.
    pub eyeball_start: u32,
    /// One past the eyeball's last vertex.
    pub eyeball_end: u32,
}

/// Where the eyeball sits: centred under the opening, its front just behind the lid margins.
pub fn eye_centre(positions: &[Vec3], opening: &Opening, p: &EyeParams, scale: f32) -> Vec3 {
    let lp = opening.boundary_loop();
    let (a, b) = (
        positions[opening.upper[0] as usize],
        positions[*opening.upper.last().unwrap() as usize],
    );
    let mid_upper = positions[opening.upper[opening.upper.len() / 2] as usize];
    let mid_lower = positions[opening.lower[opening.lower.len() / 2] as usize];
    let x = 0.5 * (a.x + b.x);
    let y = 0.5 * (mid_upper.y + mid_lower.y);
    let front = lp
        .iter()
        .map(|&i| positions[i as usize].z)
        .fold(f32::NEG_INFINITY, f32::max);
    Vec3::new(x, y, front - (p.radius + p.inset) * scale)
}

/// The eyeball mesh and the skirt from the lid margins onto it. The skirt's first ring is
/// the margin itself; its second lies on the eyeball (slightly inside) and follows the lids.
pub fn eye_parts(
    positions: &[Vec3],
    opening: &Opening,
    centre: Vec3,
    p: &EyeParams,
    scale: f32,
    first_new: u32,
) -> (TriMesh, Vec<Follower>) {
    let r = p.radius * scale;
    let lp = opening.boundary_loop();
    let m = lp.len();
    let mut skirt = TriMesh::default();
    let mut followers = Vec::new();
    for &i in &lp {
        let q = positions[i as usize];
        let dir = (q - centre).normalize_or_zero();
        let pos = centre + dir * (0.97 * r).min((q - centre).length());
        let index = first_new + skirt.positions.len() as u32;
        skirt.positions.push(pos);
        followers.push(Follower {
            vertex: index,
            parent: i,
            factor: 0.6,
            jaw: JawFollow::Fixed(0.0),
            eyelid: true,
        });
    }
    for j in 0..m {
        let (a, b) = (lp[j], lp[(j + 1) % m]);
        let (c, d) = (first_new + ((j + 1) % m) as u32, first_new + j as u32);
        skirt.triangles.push([a, b, c]);
        skirt.triangles.push([a, c, d]);
        skirt.materials.extend_from_slice(&[Material::Skin; 2]);
    }
    // face the skirt toward the eye's axis (its visible side looks into the opening)
    let get = |i: u32| {
        if i >= first_new {
            skirt.positions[(i - first_new) as usize]
        } else {
            positions[i as usize]
        }
    };
    let tris: Vec<[u32; 3]> = skirt
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(get);
            let centroid = (a + b + c) / 3.0;
            let inward = Vec3::new(centre.x - centroid.x, centre.y - centroid.y, 0.0);
            if (b - a).cross(c - a).dot(inward) < 0.0 {
                [t[0], t[2], t[1]]
            } else {
                *t
            }
        })
        .collect();
    skirt.triangles = tris;
    let ball = eyeball(centre, r, p.iris_radius * scale, p.pupil_radius * scale);
    // the eyeball's vertices follow the skirt's; its triangles are shifted to global ids
    let shift = first_new + skirt.positions.len() as u32;
    skirt.positions.extend_from_slice(&ball.positions);
    skirt
        .triangles
        .extend(ball.triangles.iter().map(|t| t.map(|i| i + shift)));
    skirt.materials.extend_from_slice(&ball.materials);
    (skirt, followers)
}
