//! Inside the mouth: the cavity behind the lips, the upper teeth (fixed to the skull), the
//! lower teeth and the tongue (carried by the jaw).
//!
//! Contract: takes the mouth opening, the lip line and the preparation's parameters of the
//! face being prepared and gives the cavity (with its followers and lip sides) and the
//! teeth, gums and tongue meshes with the incisal edges and the tongue's rest shape. It
//! knows no muscle, jaw angle or tongue control.

use super::openings::{LipLine, Opening};
use super::shapes::superellipsoid;
use super::{Follower, JawFollow};
use crate::description::{MouthParams, TeethParams, Tessellation, TongueParams};
use crate::mesh::{Material, TriMesh};
use glam::{Mat3, Vec3};

/// One ring of the cavity tube behind the lips.
struct Ring {
    depth: f32,
    width: f32,
    height: f32,
    follow: f32,
    material: Material,
}

/// Extrude the mouth's boundary loop backward into a closed dark pouch: the first ring is
/// the lips' inner surface, then the cavity widens and closes behind the teeth. Returns the
/// pouch (its first ring reuses the lip vertices, given as indices into `positions`) and
/// the followers that tie its vertices to the lips and jaw.
pub fn cavity(
    positions: &[Vec3],
    opening: &Opening,
    line: &LipLine,
    side: &[f32],
    p: &MouthParams,
    scale: f32,
    first_new: u32,
) -> (TriMesh, Vec<Follower>, Vec<f32>) {
    let lp = opening.boundary_loop();
    let upper: std::collections::HashSet<u32> = opening.upper.iter().copied().collect();
    let lower: std::collections::HashSet<u32> = opening.lower.iter().copied().collect();
    let cx = line.centre_x();
    let hw = line.half_width().max(1e-3);
    let rings = [
        Ring {
            depth: p.lip_depth,
            width: 1.0,
            height: 0.08,
            follow: 1.0,
            material: Material::Lips,
        },
        Ring {
            depth: p.lip_depth + 0.55,
            width: 0.5 * (1.0 + p.cavity_width),
            height: 0.5 * p.cavity_height,
            follow: 0.5,
            material: Material::Cavity,
        },
        Ring {
            depth: 0.55 * p.cavity_depth,
            width: p.cavity_width,
            height: p.cavity_height,
            follow: 0.0,
            material: Material::Cavity,
        },
        Ring {
            depth: p.cavity_depth,
            width: 0.7 * p.cavity_width,
            height: 0.7 * p.cavity_height,
            follow: 0.0,
            material: Material::Cavity,
        },
    ];
    let mut mesh = TriMesh::default();
    let mut followers = Vec::new();
    let mut sides = Vec::new();
    let m = lp.len();
    // local vertex index space: 0..m are the lip vertices (remapped below), then ring vertices
    for (k, r) in rings.iter().enumerate() {
        for &i in &lp {
            let q = positions[i as usize];
            let sigma = if upper.contains(&i) && lower.contains(&i) {
                0.0
            } else if upper.contains(&i) {
                1.0
            } else {
                -1.0
            };
            let u = ((q.x - cx) / hw).clamp(-1.0, 1.0);
            let lift = sigma * r.height * scale * (1.0 - u * u).max(0.0).sqrt();
            let pos = Vec3::new(cx + (q.x - cx) * r.width, q.y + lift, q.z - r.depth * scale);
            let s = side[i as usize];
            let jaw = if k == 0 {
                JawFollow::Parent
            } else {
                JawFollow::Fixed(smooth01(0.5 - s / (0.6 * scale)))
            };
            let index = first_new + mesh.positions.len() as u32;
            mesh.positions.push(pos);
            followers.push(Follower {
                vertex: index,
                parent: i,
                factor: r.follow,
                jaw,
                eyelid: false,
            });
            sides.push(s);
        }
    }
    let front_z = lp
        .iter()
        .map(|&i| positions[i as usize].z)
        .fold(f32::NEG_INFINITY, f32::max);
    let cap = Vec3::new(cx, line.y_at(cx), front_z - (p.cavity_depth + 0.3) * scale);
    let cap_index = first_new + mesh.positions.len() as u32;
    mesh.positions.push(cap);
    followers.push(Follower {
        vertex: cap_index,
        parent: lp[0],
        factor: 0.0,
        jaw: JawFollow::Fixed(0.5),
        eyelid: false,
    });
    sides.push(0.0);
    // global index of ring r (0 = lips), slot j
    let g = |r: usize, j: usize| -> u32 {
        if r == 0 {
            lp[j % m]
        } else {
            first_new + ((r - 1) * m + j % m) as u32
        }
    };
    for (r, ring) in rings.iter().enumerate() {
        for j in 0..m {
            let (a, b, c, d) = (g(r, j), g(r, j + 1), g(r + 1, j + 1), g(r + 1, j));
            mesh.triangles.push([a, b, c]);
            mesh.triangles.push([a, c, d]);
            mesh.materials.extend_from_slice(&[ring.material; 2]);
        }
    }
    for j in 0..m {
        mesh.triangles
            .push([g(rings.len(), j), g(rings.len(), j + 1), cap_index]);
        mesh.materials.push(Material::Cavity);
    }
    // orient every triangle to face the tube's axis (its visible side is the inside)
    let lookup = |i: u32| -> Vec3 {
        if i >= first_new {
            mesh.positions[(i - first_new) as usize]
        } else {
            positions[i as usize]
        }
    };
    let axis_y = line.y_at(cx);
    let mut tris = mesh.triangles.clone();
    for t in &mut tris {
        let [a, b, c] = t.map(lookup);
        let centroid = (a + b + c) / 3.0;
        let inward = Vec3::new(cx - centroid.x, axis_y - centroid.y, 0.0);
        if (b - a).cross(c - a).dot(inward) < 0.0 {
            t.swap(1, 2);
        }
    }
    mesh.triangles = tris;
    (mesh, followers, sides)
}

fn smooth01(t: f32) -> f32 {
    crate::curve::smoothstep(t.clamp(0.0, 1.0))
}

/// The dental arch: a parabola in the horizontal plane, front at `front_z` on the midline.
struct Arch {
    centre_x: f32,
    front_z: f32,
    half_width: f32,
    depth: f32,
}

impl Arch {
    fn z(&self, x: f32) -> f32 {
        let u = (x - self.centre_x) / self.half_width;
        self.front_z - self.depth * u * u
    }
    fn tangent(&self, x: f32) -> Vec3 {
        let dz = -2.0 * self.depth * (x - self.centre_x) / (self.half_width * self.half_width);
        Vec3::new(1.0, 0.0, dz).normalize()
    }
    /// Walk `s` along the arch from the midline (positive: toward +x).
    fn x_at_arc(&self, s: f32) -> f32 {
        let mut x = self.centre_x;
        let steps = 200;
        let ds = s / steps as f32;
        for _ in 0..steps {
            let t = self.tangent(x);
            x += ds * t.x;
        }
        x
    }
}

/// Widths (along the arch) and labio-lingual depths of the seven teeth of a half arch,
/// incisor to molar, in reference centimetres.
const TOOTH_WIDTH: [f32; 7] = [0.86, 0.66, 0.76, 0.7, 0.68, 1.0, 0.95];
const TOOTH_DEPTH: [f32; 7] = [0.36, 0.36, 0.5, 0.62, 0.66, 0.95, 0.92];

/// Build one jaw's teeth (and gums) along an arch. `edge_y` is the incisal edge height,
/// `crown` the visible crown height and `up` +1 for upper teeth (crowns rise from the edge),
/// -1 for lower.
fn dentition(
    arch: &Arch,
    edge_y: f32,
    crown: f32,
    up: f32,
    scale: f32,
    p: &TeethParams,
) -> TriMesh {
    let mut out = TriMesh::default();
    for side in [-1.0f32, 1.0] {
        let mut s = 0.0;
        for k in 0..7 {
            let w = TOOTH_WIDTH[k] * scale;
            let d = TOOTH_DEPTH[k] * scale;
            let mid_s = s + 0.5 * w;
            s += w + 0.02 * scale;
            let x = arch.x_at_arc(side * mid_s);
            let t = arch.tangent(x);
            let n = Vec3::new(-t.z, 0.0, t.x); // outward (labial)
            let h = crown * (1.0 - 0.06 * k as f32) * scale;
            let base = Vec3::new(x, edge_y, arch.z(x)) - n * (0.5 * d);
            let frame = Mat3::from_cols(t, Vec3::Y, n);
            // crowns of back teeth sit a little higher (the occlusal curve)
            let lift = up * 0.04 * (k as f32) * scale;
            let centre = base + Vec3::Y * (up * 0.5 * h + lift);
            out.append(&superellipsoid(
                centre,
                frame,
                Vec3::new(0.47 * w, 0.5 * h, 0.5 * d),
                0.35,
                0.45,
                p.tooth_mesh,
                Material::Teeth,
            ));
            let gum_c = base + Vec3::Y * (up * (h + 0.12 * scale) + lift);
            out.append(&superellipsoid(
                gum_c,
                frame,
                Vec3::new(0.56 * w, 0.3 * scale, 0.62 * d),
                0.6,
                0.6,
                p.gum_mesh,
                Material::Gums,
            ));
        }
    }
    out
}

/// The parts inside the mouth, placed behind the closed lips.
pub struct Mouthparts {
    /// The upper teeth and gums (fixed to the skull).
    pub upper_teeth: TriMesh,
    /// The lower teeth and gums (carried by the jaw).
    pub lower_teeth: TriMesh,
    /// The tongue.
    pub tongue: TriMesh,
    /// Height of the upper incisors' edge and the front of the upper arch on the midline.
    pub upper_edge: Vec3,
    /// The same for the lower incisors and arch.
    pub lower_edge: Vec3,
    /// The tongue at rest, for its controls.
    pub tongue_shape: TongueShape,
}

/// The tongue at rest, for its controls: tip (front-most point of its top), length along
/// -z, half width, and the midline x.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TongueShape {
    /// The tip: the front-most point of the tongue's top, on the midline (its x).
    pub tip: Vec3,
    /// Length from the tip back to the root.
    pub length: f32,
    /// Half width.
    pub half_width: f32,
}

/// Place the teeth behind the closed lips and the tongue behind the lower teeth.
pub fn mouthparts(
    line: &LipLine,
    upper_lip_inner: Vec3,
    t: &TeethParams,
    g: &TongueParams,
    scale: f32,
) -> Mouthparts {
    let cx = line.centre_x();
    let y0 = line.y_at(cx);
    let upper_arch = Arch {
        centre_x: cx,
        front_z: upper_lip_inner.z - t.behind_lip * scale,
        half_width: t.arch_half_width * scale,
        depth: t.arch_depth * scale,
    };
    let lower_arch = Arch {
        centre_x: cx,
        front_z: upper_arch.front_z - t.overjet * scale,
        half_width: 0.93 * t.arch_half_width * scale,
        depth: t.arch_depth * scale,
    };
    let upper_edge_y = y0 - t.show_below_lip * scale;
    let lower_edge_y = upper_edge_y + t.overbite * scale;
    let upper_teeth = dentition(&upper_arch, upper_edge_y, t.upper_crown, 1.0, scale, t);
    let lower_teeth = dentition(&lower_arch, lower_edge_y, t.lower_crown, -1.0, scale, t);
    // tongue: a flattened rounded body behind the lower incisors, tapering to the tip
    let tip_z = lower_arch.front_z - (TOOTH_DEPTH[0] + g.behind_teeth) * scale;
    let half = Vec3::new(g.half_width, 0.5 * g.thickness, 0.5 * g.length) * scale;
    let centre = Vec3::new(cx, lower_edge_y - 0.3 * scale - half.y, tip_z - half.z);
    let mut tongue = superellipsoid(
        centre,
        Mat3::IDENTITY,
        half,
        0.75,
        0.8,
        Tessellation::tongue(),
        Material::Tongue,
    );
    for q in &mut tongue.positions {
        let front = ((q.z - centre.z) / half.z).clamp(-1.0, 1.0); // +1 at the tip
        let taper = 1.0 - 0.45 * smooth01(front);
        q.x = cx + (q.x - cx) * taper;
        // the top is flatter than the underside
        if q.y > centre.y {
            q.y = centre.y + (q.y - centre.y) * 0.8;
        }
    }
    Mouthparts {
        upper_teeth,
        lower_teeth,
        tongue,
        tongue_shape: TongueShape {
            tip: Vec3::new(cx, centre.y + half.y * 0.8, tip_z),
            length: 2.0 * half.z,
            half_width: half.x,
        },
        upper_edge: Vec3::new(cx, upper_edge_y, upper_arch.front_z),
        lower_edge: Vec3::new(cx, lower_edge_y, lower_arch.front_z),
    }
}
