//! Skin folds: the fine wrinkles of squeezed skin (forehead lines over raised brows,
//! the frown's furrows, crow's feet, the nose's lines in disgust), drawn by tilting the
//! shading normal, not by moving vertices. The mesh's edges (1.3-4 mm on the prepared
//! face) are too long for a fold of a few millimetres to be geometry; this is the
//! per-pixel normal map that wrinkle maps give in games, with the map's strength driven by
//! the deformation itself instead of by animated weights.
//!
//! Contract: [`Folds`] carries an [`oris_mesh::FoldMap`] (per vertex: how much it may
//! fold, its phase across the folds, the direction across them at rest).
//! [`FoldField::vertex_attributes`] compares this frame's positions with the mesh at rest
//! (`mesh.positions`) on the skin triangles the map reaches and gives every vertex five
//! numbers: its phase, its fold strength (its weight times how far the skin is squeezed
//! along its direction: 0 below [`Folds::onset`], 1 from [`Folds::full`]) and its
//! direction turned into camera space. The renderers interpolate them across each skin
//! triangle (perspective-correct) and call [`perturb`] per pixel, which tilts the unit
//! normal by the slope of a crease profile repeated at every whole phase. Skin at rest,
//! stretched, moved rigidly or squeezed less than the onset has strength exactly 0 and
//! shades as without folds, bit for bit. Only arithmetic and square roots (no libm
//! calls), so every machine gives the same bits. It knows nothing of muscles.
//!
//! The squeeze of a triangle along a rest direction `r` (in the triangle's plane) is
//! `1 - sqrt(r^T C r)` with `C = R^-T G R^-1` the right Cauchy-Green tensor (`G` the Gram
//! matrix of this frame's two edges, `R` the rest edges in the rest triangle's own frame),
//! so a rigid motion (the jaw swinging the chin) squeezes nothing. A vertex averages its
//! skin triangles' squeezes weighted by rest area.

use std::sync::Arc;

use glam::Vec3;
use oris_mesh::{FoldMap, Material, TriMesh};

/// How squeezed skin folds, and where ([`Folds::map`]).
#[derive(Clone, Debug)]
pub struct Folds {
    /// Where the skin may fold.
    pub map: Arc<FoldMap>,
    /// The steepest tilt of a fold's wall at full strength, as a slope (rise over run).
    pub slope: f32,
    /// Squeeze (share of length lost) where folds begin ...
    pub onset: f32,
    /// ... and where they reach full strength.
    pub full: f32,
    /// Half-width of a crease, as a share of the distance between creases (0..0.5); the
    /// skin between creases stays flat.
    pub crease: f32,
}

impl PartialEq for Folds {
    fn eq(&self, o: &Folds) -> bool {
        (Arc::ptr_eq(&self.map, &o.map) || self.map == o.map)
            && self.slope.to_bits() == o.slope.to_bits()
            && self.onset.to_bits() == o.onset.to_bits()
            && self.full.to_bits() == o.full.to_bits()
            && self.crease.to_bits() == o.crease.to_bits()
    }
}

impl Folds {
    /// Folds where `map` says, with the default look: walls up to a slope of 0.8, from
    /// 4% squeeze to full strength at 20%, creases a third of the spacing wide.
    pub fn new(map: Arc<FoldMap>) -> Folds {
        Folds {
            map,
            slope: 0.8,
            onset: 0.04,
            full: 0.20,
            crease: 0.3,
        }
    }

    /// The fold strength (0..1) of a squeeze.
    #[inline]
    fn strength(&self, squeeze: f32) -> f32 {
        let span = (self.full - self.onset).max(1e-6);
        ((squeeze - self.onset) / span).clamp(0.0, 1.0)
    }
}

/// A skin triangle at rest that the map reaches, as the squeeze needs it.
#[derive(Clone, Copy)]
struct RestTri {
    v: [u32; 3],
    /// `R^-1 = [[p, q], [0, s]]` of the rest edges in the triangle's own frame.
    rinv: [f32; 3],
    /// The map's direction in that frame (unit).
    dir: [f32; 2],
    area: f32,
}

/// What [`FoldField`] knows of the mesh at rest (rebuilt when the mesh or map changes).
#[derive(Default)]
pub struct FoldField {
    triangles: Vec<[u32; 3]>,
    rest: Vec<Vec3>,
    map: Option<Arc<FoldMap>>,
    tris: Vec<RestTri>,
    /// The vertices of `tris`: the only ones that can fold.
    active: Vec<u32>,
    sum: Vec<[f32; 2]>,
    /// The camera turn the attributes were last written for (its images of x, y, z).
    turn: Option<[Vec3; 3]>,
}

impl FoldField {
    /// Every vertex's `[phase, strength, across_x, across_y, across_z]` for `positions`
    /// (the direction turned by `to_camera`); 0 strength where the map gives no weight.
    ///
    /// # Panics
    /// If `positions.len() != mesh.positions.len()` or a triangle index is out of range.
    pub fn vertex_attributes(
        &mut self,
        mesh: &TriMesh,
        positions: &[Vec3],
        folds: &Folds,
        to_camera: impl Fn(Vec3) -> Vec3,
        out: &mut Vec<[f32; 5]>,
    ) {
        assert_eq!(
            positions.len(),
            mesh.positions.len(),
            "folds: one position per vertex"
        );
        let fresh = match &self.map {
            Some(m) => Arc::ptr_eq(m, &folds.map) || **m == *folds.map,
            None => false,
        };
        if !fresh || self.triangles != mesh.triangles || self.rest != mesh.positions {
            self.prepare(mesh, &folds.map);
        }
        // Phases and directions change only with the camera; strengths each frame, and
        // only where the map reaches.
        let map = &folds.map.vertices;
        let turn = [to_camera(Vec3::X), to_camera(Vec3::Y), to_camera(Vec3::Z)];
        if self.turn != Some(turn) || out.len() != positions.len() {
            self.turn = Some(turn);
            out.clear();
            out.extend((0..positions.len()).map(|i| match map.get(i) {
                Some(f) => {
                    let d = to_camera(f.across);
                    [f.phase, 0.0, d.x, d.y, d.z]
                }
                None => [0.0; 5],
            }));
        }
        for &i in &self.active {
            self.sum[i as usize] = [0.0; 2];
        }
        for t in &self.tris {
            let [a, b, c] = t.v.map(|i| positions[i as usize]);
            let (f1, f2) = (b - a, c - a);
            let (g11, g12, g22) = (f1.dot(f1), f1.dot(f2), f2.dot(f2));
            // C = R^-T G R^-1, read along the direction (x, y): stretch^2 = |F r|^2.
            let [p, q, s] = t.rinv;
            let [x, y] = t.dir;
            // R^-1 r, then its Gram-weighted square length.
            let (m1, m2) = (p * x + q * y, s * y);
            let stretch2 = m1 * m1 * g11 + 2.0 * m1 * m2 * g12 + m2 * m2 * g22;
            // Stretched skin counts as no squeeze.
            let squeeze = (1.0 - stretch2.max(0.0).sqrt()).max(0.0);
            for &i in &t.v {
                let e = &mut self.sum[i as usize];
                e[0] += t.area * squeeze;
                e[1] += t.area;
            }
        }
        // A vertex without strength keeps its phase and direction, so that a triangle
        // with folds at one corner only interpolates the phase as it runs.
        for &i in &self.active {
            let (i, s) = (i as usize, self.sum[i as usize]);
            let w = map.get(i).map_or(0.0, |f| f.weight.min(1.0));
            out[i][1] = if w > 0.0 && s[1] > 0.0 {
                w * folds.strength(s[0] / s[1])
            } else {
                0.0
            };
        }
    }

    fn prepare(&mut self, mesh: &TriMesh, map: &Arc<FoldMap>) {
        self.triangles = mesh.triangles.clone();
        self.rest = mesh.positions.clone();
        self.map = Some(map.clone());
        self.turn = None;
        self.sum.clear();
        self.sum.resize(mesh.positions.len(), [0.0; 2]);
        self.tris.clear();
        let fold = |i: u32| map.vertices.get(i as usize).copied().unwrap_or_default();
        for (t, tri) in mesh.triangles.iter().enumerate() {
            if mesh.materials.get(t).copied().unwrap_or(Material::Skin) != Material::Skin {
                continue;
            }
            let f = tri.map(fold);
            if f.iter().all(|f| f.weight <= 0.0) {
                continue;
            }
            let [a, b, c] = tri.map(|i| self.rest[i as usize]);
            let (e1, e2) = (b - a, c - a);
            let n = e1.cross(e2);
            let (len1, area2) = (e1.length(), n.length());
            if len1 <= 1e-9 || area2 <= 1e-12 {
                continue;
            }
            let ex = e1 / len1;
            let ey = (n / area2).cross(ex);
            // R = [[len1, e2.ex], [0, e2.ey]]; its inverse is upper triangular.
            let (r12, r22) = (e2.dot(ex), e2.dot(ey));
            let rinv = [1.0 / len1, -r12 / (len1 * r22), 1.0 / r22];
            // The map's direction here, weighted, in the triangle's frame.
            let across = f.iter().fold(Vec3::ZERO, |s, f| s + f.across * f.weight);
            let (x, y) = (across.dot(ex), across.dot(ey));
            let len = (x * x + y * y).sqrt();
            if len <= 1e-6 {
                continue; // the direction stands out of this triangle's plane
            }
            self.tris.push(RestTri {
                v: *tri,
                rinv,
                dir: [x / len, y / len],
                area: 0.5 * area2,
            });
        }
        self.active = self.tris.iter().flat_map(|t| t.v).collect();
        self.active.sort_unstable();
        self.active.dedup();
    }
}

/// How much of a triangle's folds to draw at its size on screen: its vertices' phases
/// `phase` at screen positions `x`, `y` (in units of `1 / per_pixel` pixels). Creases
/// closer than 8 pixels fade, and under 4 pixels apart they are not drawn: finer than that
/// they would alias into dots and, in a video, shimmer (the folds' level of detail, as a
/// texture's mipmaps).
pub(crate) fn detail(phase: [f32; 3], x: [f32; 3], y: [f32; 3], per_pixel: f32) -> f32 {
    let (ex1, ey1, ex2, ey2) = (x[1] - x[0], y[1] - y[0], x[2] - x[0], y[2] - y[0]);
    let det = ex1 * ey2 - ex2 * ey1;
    if det.abs() <= 1e-12 {
        return 0.0;
    }
    let (p1, p2) = (phase[1] - phase[0], phase[2] - phase[0]);
    // The phase's screen gradient (affine over the triangle), in creases per pixel.
    let gx = (p1 * ey2 - p2 * ey1) / det;
    let gy = (p2 * ex1 - p1 * ex2) / det;
    let per_px = (gx * gx + gy * gy).sqrt() * per_pixel;
    if per_px <= 0.0 {
        return 1.0;
    }
    ((1.0 / per_px - 4.0) / 4.0).clamp(0.0, 1.0)
}

/// The tilt of a crease's wall at a point with phase `phase` and strength `k` (times the
/// wall's steepest slope), signed across the folds; `None` where the skin is flat (no
/// strength, or between creases).
#[inline]
pub(crate) fn crease(phase: f32, k: f32, folds: &Folds) -> Option<f32> {
    if k <= 1e-4 {
        return None;
    }
    let g = phase - phase.floor();
    // Distance to the nearest crease (in spacings) and which side of it.
    let (x, side) = if g < 0.5 { (g, 1.0) } else { (1.0 - g, -1.0) };
    let w = folds.crease.clamp(1e-3, 0.5);
    if x >= w {
        return None;
    }
    // The slope of -(1 - (x/w)^2)^2, scaled so that its steepest point is 1.
    let r = x / w;
    let slope = r * (1.0 - r * r) * (1.0 / 0.384_900_18);
    Some(folds.slope * k.min(1.0) * slope * side)
}

/// The unit normal `n` tilted by `amount` (from [`crease`]) against the direction across
/// the folds `d` (camera space), taken into the surface.
#[inline]
pub(crate) fn tilt(n: Vec3, d: Vec3, amount: f32) -> Vec3 {
    let d = d - n * n.dot(d);
    let len = d.length();
    if len <= 1e-6 {
        return n;
    }
    (n - d * (amount / len)).normalize_or(n)
}

/// The unit normal `n` (camera space) tilted by the folds at a point with interpolated
/// attributes `[phase, strength, across (camera space)]`. Unchanged (the same bits) where
/// the strength is 0 or the point lies between creases.
#[inline]
pub(crate) fn perturb(n: Vec3, attrs: [f32; 5], folds: &Folds) -> Vec3 {
    let [phase, k, dx, dy, dz] = attrs;
    match crease(phase, k, folds) {
        Some(a) => tilt(n, Vec3::new(dx, dy, dz), a),
        None => n,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use oris_mesh::FoldVertex;

    /// A flat sheet in the xy plane (facing +z), `n x n` squares of side `h`, folding
    /// everywhere across y with a crease every `spacing`.
    fn sheet(n: u32, h: f32, spacing: f32) -> (TriMesh, Folds) {
        let mut positions = Vec::new();
        for j in 0..=n {
            for i in 0..=n {
                positions.push(Vec3::new(i as f32 * h, j as f32 * h, 10.0));
            }
        }
        let mut triangles = Vec::new();
        let id = |i: u32, j: u32| j * (n + 1) + i;
        for j in 0..n {
            for i in 0..n {
                triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        let map = FoldMap {
            vertices: positions
                .iter()
                .map(|p| FoldVertex {
                    weight: 1.0,
                    phase: p.y / spacing,
                    across: Vec3::Y,
                })
                .collect(),
        };
        let mesh = TriMesh {
            materials: vec![Material::Skin; triangles.len()],
            positions,
            triangles,
            ..TriMesh::default()
        };
        (mesh, Folds::new(Arc::new(map)))
    }

    fn strengths(mesh: &TriMesh, folds: &Folds, f: impl Fn(Vec3) -> Vec3) -> Vec<f32> {
        let pos: Vec<Vec3> = mesh.positions.iter().map(|&p| f(p)).collect();
        let mut out = Vec::new();
        FoldField::default().vertex_attributes(mesh, &pos, folds, |v| v, &mut out);
        out.iter().map(|a| a[1]).collect()
    }

    #[test]
    fn rest_rigid_motion_and_stretch_make_no_folds() {
        let (mesh, folds) = sheet(6, 0.5, 0.35);
        let (s, c) = 40f32.to_radians().sin_cos();
        type Motion = Box<dyn Fn(Vec3) -> Vec3>;
        let cases: [(&str, Motion); 4] = [
            ("rest", Box::new(|p| p)),
            (
                "rigid",
                Box::new(move |p| Vec3::new(p.x + 1.0, p.y * c - p.z * s, p.y * s + p.z * c)),
            ),
            ("stretched", Box::new(|p| Vec3::new(p.x, p.y * 1.3, p.z))),
            // Squeezed across the folds' direction only: they do not care.
            (
                "squeezed sideways",
                Box::new(|p| Vec3::new(p.x * 0.6, p.y, p.z)),
            ),
        ];
        for (name, f) in cases {
            let worst = strengths(&mesh, &folds, f).into_iter().fold(0.0, f32::max);
            assert_eq!(worst, 0.0, "{name}");
        }
    }

    #[test]
    fn a_squeeze_along_the_map_folds_by_its_share() {
        let (mesh, folds) = sheet(6, 0.5, 0.35);
        // 12% shorter along y: strength (0.12 - 0.04) / 0.16 = 0.5 everywhere.
        for k in strengths(&mesh, &folds, |p| Vec3::new(p.x, p.y * 0.88, p.z)) {
            assert!((k - 0.5).abs() < 1e-3, "{k}");
        }
        // 30%: full.
        for k in strengths(&mesh, &folds, |p| Vec3::new(p.x, p.y * 0.7, p.z)) {
            assert!((k - 1.0).abs() < 1e-6, "{k}");
        }
    }

    #[test]
    fn the_tilt_repeats_at_every_crease_and_runs_across_the_folds() {
        let (_, folds) = sheet(6, 0.5, 0.35);
        let n = Vec3::Z;
        let tilt = |phase: f32| perturb(n, [phase, 0.5, 0.0, 1.0, 0.0], &folds);
        for k in 0..40 {
            let p = 3.0 + k as f32 * 0.0217;
            let (a, b) = (tilt(p), tilt(p + 1.0));
            assert!((a - b).length() < 1e-4, "not periodic at {p}: {a} {b}");
            assert_eq!(a.x, 0.0, "tilts sideways at {p}: {a}");
        }
        // Flat between creases; on their walls tilted by at most slope x strength, and
        // the two walls of a crease lean opposite ways (a valley).
        assert_eq!(tilt(3.5), n);
        let steepest = (0..200)
            .map(|k| tilt(3.0 + k as f32 / 200.0))
            .map(|t| t.y.abs() / t.z)
            .fold(0.0, f32::max);
        assert!(
            (steepest - folds.slope * 0.5).abs() < 0.01,
            "steepest {steepest}"
        );
        assert!(tilt(3.1).y < 0.0 && tilt(2.9).y > 0.0);
        // No strength, no tilt.
        assert_eq!(perturb(n, [3.1, 0.0, 0.0, 1.0, 0.0], &folds), n);
    }
}
