//! Skin that bunches where a muscle compresses it (beyond the paper).
//!
//! Contract: Waters' muscles move the skin along its surface and never thicken it, so skin a
//! muscle squeezes together (between the brows in a frown, under the eye in a cheek raise,
//! the chin boss under the mentalis, the nose's root under its wrinkler) stays as flat as at
//! rest, where real soft tissue, nearly incompressible, bunches outward. A [`Bulge`] gives
//! that back as a displacement along the rest normal: where the skin around a vertex loses
//! area to a muscle's pull (its incident skin triangles' area over their rest area, `r`), it
//! rises by `thickness x (1 - r)`, averaged over the vertex and its neighbours so that the
//! mesh's irregular triangles do not show. Skin that stretches does not thin inward (the
//! bone and fat under it resist). Only vertices the muscle already moves bulge, so a
//! muscle's reach is unchanged. It is taken per muscle at unit contraction and scaled with
//! it, as the bone's slide is, so every muscle stays linear in its contraction and a pose
//! remains a sum of fields (morph targets stay exact). It knows the face's mesh and parts,
//! nothing of poses or rendering.

use crate::face::{Face, Part};
use glam::Vec3;

/// The bunching of one face's skin, precomputed from its rest mesh.
#[derive(Clone, Debug)]
pub struct Bulge {
    /// Skin triangles (all three corners skin).
    triangles: Vec<[u32; 3]>,
    /// Their rest areas.
    rest_area: Vec<f32>,
    /// Per vertex, its rest normal (area-weighted, unit; zero off the skin).
    normals: Vec<Vec3>,
    /// Per vertex, the sum of its incident skin triangles' rest areas.
    rest_sum: Vec<f32>,
    /// Per vertex, its skin neighbours (CSR offsets into `neighbours`).
    offsets: Vec<u32>,
    neighbours: Vec<u32>,
}

impl Bulge {
    /// The bunching of `face`'s skin.
    pub fn of(face: &Face) -> Bulge {
        Bulge::new(&face.mesh.positions, &face.mesh.triangles, |v| {
            face.parts[v as usize] == Part::Skin
        })
    }

    /// The bunching of the triangles of a mesh (rest positions `p`) whose corners are all
    /// `skin`.
    pub fn new(p: &[Vec3], triangles: &[[u32; 3]], skin: impl Fn(u32) -> bool) -> Bulge {
        let n = p.len();
        let triangles: Vec<[u32; 3]> = triangles
            .iter()
            .copied()
            .filter(|t| t.iter().all(|&v| skin(v)))
            .collect();
        let mut normals = vec![Vec3::ZERO; n];
        let mut rest_sum = vec![0.0f32; n];
        let mut rest_area = Vec::with_capacity(triangles.len());
        let mut adjacency: Vec<Vec<u32>> = vec![Vec::new(); n];
        for t in &triangles {
            let [a, b, c] = t.map(|v| p[v as usize]);
            let cross = (b - a).cross(c - a);
            let area = 0.5 * cross.length();
            rest_area.push(area);
            for (k, &v) in t.iter().enumerate() {
                normals[v as usize] += cross;
                rest_sum[v as usize] += area;
                for &w in &[t[(k + 1) % 3], t[(k + 2) % 3]] {
                    if !adjacency[v as usize].contains(&w) {
                        adjacency[v as usize].push(w);
                    }
                }
            }
        }
        for nv in &mut normals {
            *nv = nv.normalize_or_zero();
        }
        let mut offsets = Vec::with_capacity(n + 1);
        let mut neighbours = Vec::new();
        offsets.push(0);
        for mut a in adjacency {
            a.sort_unstable();
            neighbours.extend(a);
            offsets.push(neighbours.len() as u32);
        }
        Bulge {
            triangles,
            rest_area,
            normals,
            rest_sum,
            offsets,
            neighbours,
        }
    }

    /// Adds the bunching of tissue `thickness` (face units) to `field`, one muscle's
    /// displacement of every vertex at unit contraction (dense, zero where it does not move)
    /// from the rest positions `rest`.
    pub fn add(&self, field: &mut [Vec3], rest: &[Vec3], thickness: f32) {
        if thickness <= 0.0 {
            return;
        }
        let n = field.len();
        let mut area = vec![0.0f32; n];
        let mut touched = vec![false; n];
        for (t, &a0) in self.triangles.iter().zip(&self.rest_area) {
            let moved = t.iter().any(|&v| field[v as usize] != Vec3::ZERO);
            let [a, b, c] = t.map(|v| rest[v as usize] + field[v as usize]);
            let a1 = if moved {
                0.5 * (b - a).cross(c - a).length()
            } else {
                a0
            };
            for &v in t {
                area[v as usize] += a1;
                touched[v as usize] |= moved;
            }
        }
        // the squeeze at each vertex: the share of its surroundings' area lost
        let squeeze: Vec<f32> = (0..n)
            .map(|v| {
                if !touched[v] || self.rest_sum[v] <= 0.0 {
                    0.0
                } else {
                    (1.0 - area[v] / self.rest_sum[v]).max(0.0)
                }
            })
            .collect();
        for v in 0..n {
            if field[v] == Vec3::ZERO {
                continue;
            }
            let ring = &self.neighbours[self.offsets[v] as usize..self.offsets[v + 1] as usize];
            let sum: f32 = squeeze[v] + ring.iter().map(|&w| squeeze[w as usize]).sum::<f32>();
            let mean = sum / (1 + ring.len()) as f32;
            if mean > 0.0 {
                field[v] += self.normals[v] * (thickness * mean);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A flat n x n grid of unit squares in the xy plane (normal +z).
    fn grid(n: u32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let mut p = vec![];
        for y in 0..n {
            for x in 0..n {
                p.push(Vec3::new(x as f32, y as f32, 0.0));
            }
        }
        let mut t = vec![];
        for y in 0..n - 1 {
            for x in 0..n - 1 {
                let i = y * n + x;
                t.push([i, i + 1, i + n + 1]);
                t.push([i, i + n + 1, i + n]);
            }
        }
        (p, t)
    }

    #[test]
    fn squeezed_skin_rises_by_the_area_it_loses_and_stretched_skin_stays() {
        let n = 9;
        let (p, t) = grid(n);
        let bulge = Bulge::new(&p, &t, |_| true);
        // squeeze everything toward x = 4 by 20% (area ratio 0.8), all but the border
        let squeeze = |k: f32| -> Vec<Vec3> {
            p.iter()
                .map(|q| {
                    let inner = q.x > 0.0 && q.x < 8.0 && q.y > 0.0 && q.y < 8.0;
                    if inner {
                        Vec3::new((4.0 - q.x) * k, 0.0, 0.0)
                    } else {
                        Vec3::ZERO
                    }
                })
                .collect()
        };
        let mut field = squeeze(0.2);
        bulge.add(&mut field, &p, 0.5);
        // a vertex near the middle and its ring lost 20% of their area: up by 0.5 x 0.2
        let mid = (4 * n + 3) as usize;
        assert!((field[mid].z - 0.1).abs() < 1e-5, "{}", field[mid].z);
        assert!(field.iter().all(|d| d.z >= 0.0));
        // what the muscle does not move does not bulge
        assert_eq!(field[0], Vec3::ZERO);
        // stretched everywhere by 20%: nothing goes in or out
        let stretch: Vec<Vec3> = p
            .iter()
            .map(|q| Vec3::new((q.x - 4.0) * 0.2, 0.0, 0.0))
            .collect();
        let mut field = stretch.clone();
        bulge.add(&mut field, &p, 0.5);
        assert_eq!(field, stretch);
        // no thickness, no bunching
        let mut field = squeeze(0.2);
        bulge.add(&mut field, &p, 0.0);
        assert_eq!(field, squeeze(0.2));
    }
}
