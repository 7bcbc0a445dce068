//! Loop subdivision of a triangle mesh with boundaries.
//!
//! Contract: one step turns every triangle into four. The first `n` vertices of the result
//! are the input vertices (smoothed by Loop's even rule), so vertex ids such as landmark
//! numbers survive; each edge adds one vertex after them, in the order edges are first met
//! walking the triangles. Boundary curves (the cut mouth, the eye openings, the mask's rim)
//! are subdivided as cubic B-spline curves, independent of the interior, so openings stay
//! clean. Each child triangle keeps its parent's material; UVs are interpolated linearly.
//! It knows no faces or landmarks: their ids survive because the first ids are kept.
//! Written by hand: no maintained crate does Loop subdivision with boundary rules on plain
//! index buffers.

use crate::mesh::TriMesh;
use glam::Vec3;
use std::collections::HashMap;

fn key(a: u32, b: u32) -> (u32, u32) {
    if a < b {
        (a, b)
    } else {
        (b, a)
    }
}

/// One Loop subdivision step.
pub fn loop_subdivide(mesh: &TriMesh) -> TriMesh {
    let n = mesh.positions.len();
    // edge -> (new vertex index, opposite vertices)
    let mut edge_index: HashMap<(u32, u32), usize> = HashMap::new();
    let mut edges: Vec<((u32, u32), Vec<u32>)> = Vec::new();
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b, c) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
            let e = key(a, b);
            let idx = *edge_index.entry(e).or_insert_with(|| {
                edges.push((e, Vec::new()));
                edges.len() - 1
            });
            edges[idx].1.push(c);
        }
    }
    // neighbours per vertex, in first-met order (deterministic sums)
    let mut neighbours: Vec<Vec<u32>> = vec![Vec::new(); n];
    let mut boundary_neighbours: Vec<Vec<u32>> = vec![Vec::new(); n];
    for ((a, b), opp) in &edges {
        neighbours[*a as usize].push(*b);
        neighbours[*b as usize].push(*a);
        if opp.len() == 1 {
            boundary_neighbours[*a as usize].push(*b);
            boundary_neighbours[*b as usize].push(*a);
        }
    }
    let p = &mesh.positions;
    let mut positions = Vec::with_capacity(n + edges.len());
    for v in 0..n {
        let bn = &boundary_neighbours[v];
        let nb = &neighbours[v];
        let new = if bn.len() == 2 {
            p[v] * 0.75 + (p[bn[0] as usize] + p[bn[1] as usize]) * 0.125
        } else if !bn.is_empty() || nb.is_empty() {
            p[v] // a corner of the boundary, or an unused vertex: keep
        } else {
            let k = nb.len() as f32;
            let beta = if nb.len() > 3 {
                3.0 / (8.0 * k)
            } else {
                3.0 / 16.0
            };
            let sum: Vec3 = nb
                .iter()
                .map(|&u| p[u as usize])
                .fold(Vec3::ZERO, |s, q| s + q);
            p[v] * (1.0 - k * beta) + sum * beta
        };
        positions.push(new);
    }
    for ((a, b), opp) in &edges {
        let (pa, pb) = (p[*a as usize], p[*b as usize]);
        let new = if opp.len() == 2 {
            (pa + pb) * 0.375 + (p[opp[0] as usize] + p[opp[1] as usize]) * 0.125
        } else {
            (pa + pb) * 0.5
        };
        positions.push(new);
    }
    let uvs = if mesh.uvs.len() == n {
        let mut uvs = mesh.uvs.clone();
        uvs.extend(
            edges
                .iter()
                .map(|((a, b), _)| (mesh.uvs[*a as usize] + mesh.uvs[*b as usize]) * 0.5),
        );
        uvs
    } else {
        Vec::new()
    };
    let mid = |a: u32, b: u32| (n + edge_index[&key(a, b)]) as u32;
    let mut triangles = Vec::with_capacity(mesh.triangles.len() * 4);
    let mut materials = Vec::with_capacity(mesh.triangles.len() * 4);
    for (t, m) in mesh.triangles.iter().zip(&mesh.materials) {
        let [a, b, c] = *t;
        let (ab, bc, ca) = (mid(a, b), mid(b, c), mid(c, a));
        triangles.extend_from_slice(&[[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]);
        materials.extend_from_slice(&[*m; 4]);
    }
    TriMesh {
        positions,
        uvs,
        triangles,
        materials,
    }
}

/// Edges used by exactly one triangle, directed as they run in that triangle.
pub fn boundary_edges(triangles: &[[u32; 3]]) -> Vec<(u32, u32)> {
    let mut count: HashMap<(u32, u32), (u32, (u32, u32))> = HashMap::new();
    let mut order = Vec::new();
    for t in triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            let e = count.entry(key(a, b)).or_insert_with(|| {
                order.push(key(a, b));
                (0, (a, b))
            });
            e.0 += 1;
        }
    }
    order
        .into_iter()
        .filter_map(|k| (count[&k].0 == 1).then_some(count[&k].1))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::Material;

    fn tetra_open() -> TriMesh {
        // a square of two triangles: all four vertices on the boundary
        TriMesh {
            positions: vec![
                Vec3::new(0., 0., 0.),
                Vec3::new(1., 0., 0.),
                Vec3::new(1., 1., 0.),
                Vec3::new(0., 1., 0.),
            ],
            uvs: vec![],
            triangles: vec![[0, 1, 2], [0, 2, 3]],
            materials: vec![Material::Skin, Material::Lips],
        }
    }

    #[test]
    fn counts_and_ids_survive() {
        let m = tetra_open();
        let s = loop_subdivide(&m);
        assert_eq!(s.positions.len(), 4 + 5);
        assert_eq!(s.triangles.len(), 8);
        assert_eq!(
            s.materials.iter().filter(|&&m| m == Material::Lips).count(),
            4
        );
        // boundary rule: corner 1 has boundary neighbours 0 and 2
        let expect = m.positions[1] * 0.75 + (m.positions[0] + m.positions[2]) * 0.125;
        assert!((s.positions[1] - expect).length() < 1e-6);
        // the diagonal is interior: 3/8 (0+2) + 1/8 (1+3)
        let diag =
            (m.positions[0] + m.positions[2]) * 0.375 + (m.positions[1] + m.positions[3]) * 0.125;
        assert!(s.positions[4..].iter().any(|p| (*p - diag).length() < 1e-6));
        // still a flat sheet with one boundary loop of 8 edges
        assert!(s.positions.iter().all(|p| p.z == 0.0));
        assert_eq!(boundary_edges(&s.triangles).len(), 8);
    }
}
