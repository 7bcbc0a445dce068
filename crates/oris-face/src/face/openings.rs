//! The face's openings: cutting the mouth and eyes open, finding their upper and lower
//! chains on the prepared mesh, the lip line (the trimming surface through it) and sealing
//! the lips so the neutral mouth is closed.
//!
//! Contract: takes a mesh (or its triangles and positions) and vertex chains given by the
//! face description, and gives the cut mesh, the lip triangles marked, the openings' chains
//! on the prepared mesh, the lip line and the sealed positions. It knows no muscle, part
//! inside the mouth or landmark name.

use crate::mesh::{Material, TriMesh};
use glam::Vec3;
use std::collections::{HashMap, HashSet};

/// An opening's two boundary chains on the prepared mesh, each running from the first
/// corner to the second (the corners are shared).
#[derive(Clone, Debug, PartialEq)]
pub struct Opening {
    /// The upper chain (upper lip, upper lid).
    pub upper: Vec<u32>,
    /// The lower chain.
    pub lower: Vec<u32>,
}

impl Opening {
    /// The boundary loop: upper chain corner to corner, then the lower chain back.
    pub fn boundary_loop(&self) -> Vec<u32> {
        let mut l = self.upper.clone();
        l.extend(
            self.lower
                .iter()
                .rev()
                .skip(1)
                .take(self.lower.len().saturating_sub(2)),
        );
        l
    }
}

/// Remove the triangles that span an opening: all corners on the two chains, with vertices
/// from both chains (not only corners). Returns how many were removed.
pub fn cut_opening(mesh: &mut TriMesh, upper: &[u32], lower: &[u32]) -> usize {
    let corners: HashSet<u32> = [upper[0], *upper.last().unwrap()].into();
    let up: HashSet<u32> = upper
        .iter()
        .copied()
        .filter(|v| !corners.contains(v))
        .collect();
    let lo: HashSet<u32> = lower
        .iter()
        .copied()
        .filter(|v| !corners.contains(v))
        .collect();
    let before = mesh.triangles.len();
    let mut keep_t = Vec::with_capacity(before);
    let mut keep_m = Vec::with_capacity(before);
    for (t, m) in mesh.triangles.iter().zip(&mesh.materials) {
        let on = t
            .iter()
            .all(|v| corners.contains(v) || up.contains(v) || lo.contains(v));
        let spans = t.iter().any(|v| up.contains(v)) && t.iter().any(|v| lo.contains(v));
        if !(on && spans) {
            keep_t.push(*t);
            keep_m.push(*m);
        }
    }
    mesh.triangles = keep_t;
    mesh.materials = keep_m;
    before - mesh.triangles.len()
}

/// Mark as lips every triangle reachable from the inner lip chains without crossing an
/// edge of the outer lip chains.
pub fn mark_lips(mesh: &mut TriMesh, inner: &[u32], outer_upper: &[u32], outer_lower: &[u32]) {
    let key = |a: u32, b: u32| if a < b { (a, b) } else { (b, a) };
    let mut barrier = HashSet::new();
    for chain in [outer_upper, outer_lower] {
        for w in chain.windows(2) {
            barrier.insert(key(w[0], w[1]));
        }
    }
    let mut by_edge: HashMap<(u32, u32), Vec<usize>> = HashMap::new();
    for (i, t) in mesh.triangles.iter().enumerate() {
        for k in 0..3 {
            by_edge
                .entry(key(t[k], t[(k + 1) % 3]))
                .or_default()
                .push(i);
        }
    }
    let inner: HashSet<u32> = inner.iter().copied().collect();
    let mut stack: Vec<usize> = (0..mesh.triangles.len())
        .filter(|&i| {
            mesh.triangles[i]
                .iter()
                .filter(|v| inner.contains(v))
                .count()
                >= 2
        })
        .collect();
    let mut seen = vec![false; mesh.triangles.len()];
    while let Some(i) = stack.pop() {
        if seen[i] {
            continue;
        }
        seen[i] = true;
        mesh.materials[i] = Material::Lips;
        let t = mesh.triangles[i];
        for k in 0..3 {
            let e = key(t[k], t[(k + 1) % 3]);
            if barrier.contains(&e) {
                continue;
            }
            for &j in &by_edge[&e] {
                if !seen[j] {
                    stack.push(j);
                }
            }
        }
    }
}

/// Find the opening whose loop passes through `corner_a`, `corner_b` and `upper_mid` on the
/// boundary of `triangles`, split at the corners into the chain through `upper_mid` and the
/// other one.
pub fn find_opening(
    triangles: &[[u32; 3]],
    corner_a: u32,
    corner_b: u32,
    upper_mid: u32,
) -> Option<Opening> {
    let edges = crate::subdivide::boundary_edges(triangles);
    let next: HashMap<u32, u32> = edges.iter().copied().collect();
    let mut lp = vec![corner_a];
    let mut v = *next.get(&corner_a)?;
    while v != corner_a {
        lp.push(v);
        if lp.len() > edges.len() {
            return None;
        }
        v = *next.get(&v)?;
    }
    let ib = lp.iter().position(|&x| x == corner_b)?;
    let first: Vec<u32> = lp[..=ib].to_vec();
    let mut second: Vec<u32> = lp[ib..].to_vec();
    second.push(corner_a);
    second.reverse();
    if first.contains(&upper_mid) {
        Some(Opening {
            upper: first,
            lower: second,
        })
    } else if second.contains(&upper_mid) {
        Some(Opening {
            upper: second,
            lower: first,
        })
    } else {
        None
    }
}

/// A chain sampled as y over x (sorted by x), linearly interpolated, clamped at the ends.
#[derive(Clone, Debug, PartialEq)]
pub struct Profile {
    /// The chain's x values, increasing.
    pub xs: Vec<f32>,
    /// The sampled value at each x.
    pub ys: Vec<f32>,
}

impl Profile {
    /// Sample `value` of each vertex of `chain` over its x.
    pub fn of(positions: &[Vec3], chain: &[u32], value: impl Fn(Vec3) -> f32) -> Profile {
        let mut pts: Vec<(f32, f32)> = chain
            .iter()
            .map(|&i| (positions[i as usize].x, value(positions[i as usize])))
            .collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        Profile {
            xs: pts.iter().map(|p| p.0).collect(),
            ys: pts.iter().map(|p| p.1).collect(),
        }
    }
    /// The value at `x`, interpolated (clamped beyond the ends).
    pub fn at(&self, x: f32) -> f32 {
        let n = self.xs.len();
        if x <= self.xs[0] {
            return self.ys[0];
        }
        if x >= self.xs[n - 1] {
            return self.ys[n - 1];
        }
        let i = self.xs.partition_point(|&v| v <= x).clamp(1, n - 1);
        let (x0, x1) = (self.xs[i - 1], self.xs[i]);
        let t = if x1 > x0 { (x - x0) / (x1 - x0) } else { 0.0 };
        self.ys[i - 1] + (self.ys[i] - self.ys[i - 1]) * t
    }
    /// The first and last x.
    pub fn x_range(&self) -> (f32, f32) {
        (self.xs[0], *self.xs.last().unwrap())
    }
}

/// The lip line: the curve midway between the upper and lower inner lips of the unsealed
/// rest face, continued level beyond the mouth corners. The trimming surface is this curve
/// swept along depth: a point is above the lips when its height exceeds the line's at its x.
#[derive(Clone, Debug, PartialEq)]
pub struct LipLine {
    /// Height of the upper inner lip over x.
    pub upper: Profile,
    /// Height of the lower inner lip over x.
    pub lower: Profile,
}

impl LipLine {
    /// The lip line's height at x.
    pub fn y_at(&self, x: f32) -> f32 {
        0.5 * (self.upper.at(x) + self.lower.at(x))
    }
    /// Gap between the unsealed inner lips at x (zero beyond the corners).
    pub fn gap_at(&self, x: f32) -> f32 {
        let (lo, hi) = self.upper.x_range();
        if x <= lo || x >= hi {
            0.0
        } else {
            (self.upper.at(x) - self.lower.at(x)).max(0.0)
        }
    }
    /// The largest gap between the unsealed inner lips.
    pub fn max_gap(&self) -> f32 {
        self.upper
            .xs
            .iter()
            .chain(&self.lower.xs)
            .map(|&x| self.gap_at(x))
            .fold(1e-9, f32::max)
    }
    /// Signed height of `p` above the trimming surface.
    pub fn height_above(&self, p: Vec3) -> f32 {
        p.y - self.y_at(p.x)
    }
    /// Half the distance between the mouth corners.
    pub fn half_width(&self) -> f32 {
        let (lo, hi) = self.upper.x_range();
        0.5 * (hi - lo)
    }
    /// The x midway between the mouth corners.
    pub fn centre_x(&self) -> f32 {
        let (lo, hi) = self.upper.x_range();
        0.5 * (hi + lo)
    }
}

/// Close the lips: move skin on each side of the lip line toward it by half the gap plus
/// `overlap` (so the closed lips press together without a hairline crack between the two
/// edge polylines), fully at the inner lip edge and fading to nothing `reach` beyond it. `side[i]` is the
/// rest height above the lip line (its sign says which lip a vertex belongs to).
pub fn seal_lips(
    positions: &mut [Vec3],
    skin: &[bool],
    side: &[f32],
    line: &LipLine,
    reach: f32,
    overlap: f32,
) {
    for i in 0..positions.len() {
        if !skin[i] {
            continue;
        }
        let p = positions[i];
        let gap = line.gap_at(p.x);
        if gap <= 0.0 {
            continue;
        }
        let s = side[i];
        let t = (1.0 - ((s.abs() - 0.5 * gap).max(0.0) / reach)).clamp(0.0, 1.0);
        let press = overlap * (gap / line.max_gap()).sqrt();
        positions[i].y -= s.signum() * (0.5 * gap + press) * t * t;
    }
}
