//! Eyebrows: the skin triangles under each brow take the brow's material, so that the brows
//! read as brows (a face's most telling feature in surprise, anger, sadness and fear) and
//! move exactly as the skin under them.
//!
//! Contract: each side's brow is outlined by its landmarks `brow_inner`, `brow_mid`,
//! `brow_outer` (the upper edge, inner to outer) and `brow_mid_low`, `brow_inner_low` (the
//! lower edge, back to the head), seen from the front (x, y of the rest face), joined by a
//! closed centripetal Catmull-Rom curve through them. So that the brow's edge follows that
//! curve instead of the mesh's triangles (a saw-toothed edge), the nearer end of every skin
//! edge that crosses the curve slides along that edge onto it (landmarks never move; the
//! vertex stays on the surface); then a skin triangle whose centre lies inside becomes
//! [`Material::Brow`]. A description without those landmarks gives a face without brows.

use crate::description::FaceDescription;
use crate::mesh::{Material, TriMesh};
use glam::{Vec2, Vec3};
use std::collections::{HashMap, HashSet};

/// The brow outline's landmarks, in polygon order, without the side.
const OUTLINE: [&str; 5] = [
    "brow_inner",
    "brow_mid",
    "brow_outer",
    "brow_mid_low",
    "brow_inner_low",
];

fn inside(p: Vec2, poly: &[Vec2]) -> bool {
    let mut odd = false;
    let mut j = poly.len() - 1;
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[j]);
        if (a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x {
            odd = !odd;
        }
        j = i;
    }
    odd
}

/// Samples per span of the outline's curve.
const SAMPLES: usize = 12;

/// The closed centripetal Catmull-Rom curve through `points`, as a polygon.
fn outline_curve(points: &[Vec2]) -> Vec<Vec2> {
    let n = points.len();
    let mut out = Vec::with_capacity(n * SAMPLES);
    for i in 0..n {
        let p = [
            points[(i + n - 1) % n],
            points[i],
            points[(i + 1) % n],
            points[(i + 2) % n],
        ];
        // knots by the square root of the chord lengths (centripetal: no cusps, no loops)
        let mut t = [0.0f32; 4];
        for k in 1..4 {
            t[k] = t[k - 1] + p[k].distance(p[k - 1]).sqrt().max(1e-6);
        }
        for s in 0..SAMPLES {
            let u = t[1] + (t[2] - t[1]) * s as f32 / SAMPLES as f32;
            let lerp = |a: Vec2, b: Vec2, ta: f32, tb: f32| a + (b - a) * ((u - ta) / (tb - ta));
            let a1 = lerp(p[0], p[1], t[0], t[1]);
            let a2 = lerp(p[1], p[2], t[1], t[2]);
            let a3 = lerp(p[2], p[3], t[2], t[3]);
            let b1 = lerp(a1, a2, t[0], t[2]);
            let b2 = lerp(a2, a3, t[1], t[3]);
            out.push(lerp(b1, b2, t[1], t[2]));
        }
    }
    out
}

/// Where along `a -> b` (0..1) the segment first crosses the closed polygon `poly`.
fn crossing(a: Vec2, b: Vec2, poly: &[Vec2]) -> Option<f32> {
    let d = b - a;
    let mut best: Option<f32> = None;
    for i in 0..poly.len() {
        let (c, e) = (poly[i], poly[(i + 1) % poly.len()] - poly[i]);
        let den = d.perp_dot(e);
        if den.abs() < 1e-12 {
            continue;
        }
        let t = (c - a).perp_dot(e) / den;
        let u = (c - a).perp_dot(d) / den;
        if (0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&u) {
            best = Some(best.map_or(t, |b: f32| b.min(t)));
        }
    }
    best
}

/// Slide the nearer end of every skin edge of `mesh` that crosses `curve` along that edge
/// onto the curve (each vertex by its shortest such slide; `fixed` vertices stay).
fn snap_to(mesh: &mut TriMesh, curve: &[Vec2], fixed: &HashSet<u32>) {
    let pos = &mesh.positions;
    let mut edges = HashSet::new();
    for (t, m) in mesh.triangles.iter().zip(&mesh.materials) {
        if *m == Material::Skin {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                edges.insert((a.min(b), a.max(b)));
            }
        }
    }
    let mut edges: Vec<(u32, u32)> = edges.into_iter().collect();
    edges.sort_unstable();
    // each vertex's shortest slide: (fraction of the edge, where it lands)
    let mut slide: HashMap<u32, (f32, Vec3)> = HashMap::new();
    for (a, b) in edges {
        let (pa, pb) = (pos[a as usize], pos[b as usize]);
        if inside(pa.truncate(), curve) == inside(pb.truncate(), curve) {
            continue;
        }
        let Some(t) = crossing(pa.truncate(), pb.truncate(), curve) else {
            continue;
        };
        let at = pa.lerp(pb, t);
        let (v, f) = if t <= 0.5 { (a, t) } else { (b, 1.0 - t) };
        if fixed.contains(&v) {
            continue;
        }
        let e = slide.entry(v).or_insert((f, at));
        if f < e.0 {
            *e = (f, at);
        }
    }
    let mut moves: Vec<(u32, Vec3)> = slide.into_iter().map(|(v, (_, at))| (v, at)).collect();
    moves.sort_unstable_by_key(|m| m.0);
    for (v, at) in moves {
        mesh.positions[v as usize] = at;
    }
}

/// Mark the brows on `mesh` (after subdivision: landmark ids are kept), sliding the vertices
/// next to each brow's outline onto it. Returns how many triangles became brow.
pub fn mark_brows(mesh: &mut TriMesh, d: &FaceDescription) -> usize {
    let fixed: HashSet<u32> = d.landmarks.values().copied().collect();
    let mut marked = 0;
    for side in ["left", "right"] {
        let ids: Option<Vec<u32>> = OUTLINE
            .iter()
            .map(|n| d.landmarks.get(&format!("{n}_{side}")).copied())
            .collect();
        let Some(ids) = ids else { continue };
        if ids.iter().any(|&i| i as usize >= mesh.positions.len()) {
            continue;
        }
        let points: Vec<Vec2> = ids
            .iter()
            .map(|&i| mesh.positions[i as usize].truncate())
            .collect();
        let curve = outline_curve(&points);
        snap_to(mesh, &curve, &fixed);
        for (t, m) in mesh.triangles.iter().zip(mesh.materials.iter_mut()) {
            if *m != Material::Skin {
                continue;
            }
            let c: Vec3 = t.iter().map(|&i| mesh.positions[i as usize]).sum::<Vec3>() / 3.0;
            if inside(c.truncate(), &curve) {
                *m = Material::Brow;
                marked += 1;
            }
        }
    }
    marked
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_point_is_inside_a_polygon_by_the_even_odd_rule() {
        let square = [Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::Y];
        assert!(inside(Vec2::splat(0.5), &square));
        assert!(!inside(Vec2::new(1.5, 0.5), &square));
        assert!(!inside(Vec2::new(-0.1, 0.5), &square));
    }

    #[test]
    fn the_outline_passes_through_its_landmarks_and_bulges_smoothly_between() {
        let points = [
            Vec2::new(0.0, 0.0),
            Vec2::new(2.0, 0.0),
            Vec2::new(2.0, 1.0),
            Vec2::new(0.0, 1.0),
        ];
        let c = outline_curve(&points);
        assert_eq!(c.len(), 4 * SAMPLES);
        for (i, p) in points.iter().enumerate() {
            assert!(c[i * SAMPLES].distance(*p) < 1e-5, "{i}");
        }
        // between two corners of a rectangle the curve swells outward, no corner left
        let mid = c[SAMPLES / 2];
        assert!((mid.x - 1.0).abs() < 0.05 && mid.y < -0.05, "{mid}");
        // a segment across the curve crosses it once, where the curve is
        let t = crossing(Vec2::new(1.0, 0.5), Vec2::new(1.0, -1.0), &c).unwrap();
        assert!((0.37..0.53).contains(&t), "{t}");
        assert!(crossing(Vec2::new(1.0, 0.5), Vec2::new(1.0, 0.6), &c).is_none());
    }
}
