//! Closed shapes for the parts inside the face: latitude-longitude meshes with single pole
//! vertices, superellipsoids (teeth, gums, tongue) and banded spheres (eyeballs).
//!
//! Contract: takes a centre, a frame, sizes and a tessellation and gives a closed mesh with
//! outward triangles and a material per triangle. It knows no face, landmark or muscle.

use crate::description::Tessellation;
use crate::mesh::{Material, TriMesh};
use glam::{Mat3, Vec3};

/// A closed latitude-longitude mesh: `point(u, v)` with u in [0, 1] from the first pole to
/// the second and v in [0, 1) around. `rings` are the interior u values (strictly between 0
/// and 1, increasing); `material(ring_band)` gives the material of the band that starts at
/// ring index `band` (band 0 touches the first pole). Triangles face outward when `point`
/// goes counter-clockwise around the first pole seen from outside it.
pub fn lat_long(
    rings: &[f32],
    segments: usize,
    point: impl Fn(f32, f32) -> Vec3,
    material: impl Fn(usize) -> Material,
) -> TriMesh {
    let mut m = TriMesh::default();
    m.positions.push(point(0.0, 0.0));
    for &u in rings {
        for s in 0..segments {
            m.positions.push(point(u, s as f32 / segments as f32));
        }
    }
    m.positions.push(point(1.0, 0.0));
    let last = (m.positions.len() - 1) as u32;
    let ring = |r: usize, s: usize| (1 + r * segments + s % segments) as u32;
    for s in 0..segments {
        m.triangles.push([0, ring(0, s), ring(0, s + 1)]);
        m.materials.push(material(0));
    }
    for r in 0..rings.len().saturating_sub(1) {
        for s in 0..segments {
            let (a, b, c, d) = (
                ring(r, s),
                ring(r, s + 1),
                ring(r + 1, s + 1),
                ring(r + 1, s),
            );
            m.triangles.push([a, d, c]);
            m.triangles.push([a, c, b]);
            m.materials.extend_from_slice(&[material(r + 1); 2]);
        }
    }
    let r = rings.len() - 1;
    for s in 0..segments {
        m.triangles.push([last, ring(r, s + 1), ring(r, s)]);
        m.materials.push(material(rings.len()));
    }
    orient_outward(&mut m);
    m
}

/// Flip every triangle whose normal points toward the shape's centroid (for star-shaped
/// closed shapes: makes all normals point outward).
pub fn orient_outward(m: &mut TriMesh) {
    let c = m.positions.iter().copied().sum::<Vec3>() / m.positions.len().max(1) as f32;
    for t in &mut m.triangles {
        let [a, b, d] = t.map(|i| m.positions[i as usize]);
        let n = (b - a).cross(d - a);
        if n.dot((a + b + d) / 3.0 - c) < 0.0 {
            t.swap(1, 2);
        }
    }
}

fn spow(x: f32, e: f32) -> f32 {
    x.signum() * x.abs().powf(e)
}

/// A superellipsoid (rounded box for small exponents, ellipsoid for 1) with semi-axes `half`
/// in the frame (`right`, `up`, `forward` = columns of `frame`) centred at `centre`.
#[allow(clippy::too_many_arguments)]
pub fn superellipsoid(
    centre: Vec3,
    frame: Mat3,
    half: Vec3,
    e_vertical: f32,
    e_around: f32,
    tessellation: Tessellation,
    material: Material,
) -> TriMesh {
    let Tessellation { rings, segments } = tessellation;
    let n = rings.max(1) + 1;
    let rings: Vec<f32> = (1..n).map(|i| i as f32 / n as f32).collect();
    lat_long(
        &rings,
        segments.max(3) as usize,
        |u, v| {
            let eta = std::f32::consts::PI * (u - 0.5); // -pi/2 .. pi/2 (bottom to top)
            let om = std::f32::consts::TAU * v;
            let ce = spow(eta.cos(), e_vertical);
            let local = Vec3::new(
                half.x * ce * spow(om.cos(), e_around),
                half.y * spow(eta.sin(), e_vertical),
                half.z * ce * spow(om.sin(), e_around),
            );
            centre + frame * local
        },
        |_| material,
    )
}

/// A sphere of `radius` around `centre` whose pole looks along `axis`, banded into pupil,
/// iris and sclera by polar angle (band edges land exactly on rings, so the iris is round).
pub fn eyeball(centre: Vec3, radius: f32, iris_radius: f32, pupil_radius: f32) -> TriMesh {
    let pupil = (pupil_radius / radius).clamp(0.01, 0.9).asin();
    let iris = (iris_radius / radius)
        .clamp(pupil_radius / radius + 0.01, 0.95)
        .asin();
    let pi = std::f32::consts::PI;
    let mut angles = vec![pupil * 0.5, pupil, (pupil + iris) * 0.5, iris * 0.92, iris];
    let rest = 12;
    for k in 1..rest {
        angles.push(iris + (pi - iris) * k as f32 / rest as f32);
    }
    let rings: Vec<f32> = angles.iter().map(|a| a / pi).collect();
    lat_long(
        &rings,
        40,
        |u, v| {
            let theta = u * pi;
            let om = std::f32::consts::TAU * v;
            centre + radius * Vec3::new(theta.sin() * om.cos(), theta.sin() * om.sin(), theta.cos())
        },
        |band| match band {
            0 | 1 => Material::Pupil,
            2..=4 => Material::Iris,
            _ => Material::Sclera,
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn closed_and_outward(m: &TriMesh) {
        let c = m.positions.iter().copied().sum::<Vec3>() / m.positions.len() as f32;
        assert!(
            crate::subdivide::boundary_edges(&m.triangles).is_empty(),
            "closed"
        );
        for t in &m.triangles {
            let [a, b, d] = t.map(|i| m.positions[i as usize]);
            assert!((b - a).cross(d - a).dot((a + b + d) / 3.0 - c) >= 0.0);
        }
    }

    #[test]
    fn eyeball_bands_are_round_and_closed() {
        let m = eyeball(Vec3::ZERO, 1.2, 0.6, 0.25);
        closed_and_outward(&m);
        // every iris vertex lies within the iris radius of the axis, on the front half
        for (t, mat) in m.triangles.iter().zip(&m.materials) {
            for &i in t {
                let p = m.positions[i as usize];
                assert!((p.length() - 1.2).abs() < 1e-5);
                if *mat == Material::Pupil {
                    assert!(p.truncate().length() <= 0.25 + 1e-4 && p.z > 0.0);
                }
            }
        }
        assert!(m.materials.contains(&Material::Iris) && m.materials.contains(&Material::Sclera));
    }

    #[test]
    fn superellipsoid_fills_its_box() {
        let m = superellipsoid(
            Vec3::new(1., 2., 3.),
            Mat3::IDENTITY,
            Vec3::new(0.5, 0.3, 0.2),
            0.3,
            0.3,
            Tessellation {
                rings: 9,
                segments: 16,
            },
            Material::Teeth,
        );
        assert_eq!(m.triangles.len(), 2 * 9 * 16);
        closed_and_outward(&m);
        let (lo, hi) = m.bounds();
        assert!((hi - lo - Vec3::new(1.0, 0.6, 0.4)).abs().max_element() < 1e-4);
    }
}
