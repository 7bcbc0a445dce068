//! Triangle setup, near-plane clipping and coverage (a visibility buffer).
//!
//! Pass 1 ([`prepare`]) moves the mesh into camera space, clips every
//! triangle against the near plane (Sutherland-Hodgman; a clipped triangle
//! becomes one or two), projects it, snaps the screen vertices to 1/256 pixel
//! and records whether we see its front (counter-clockwise as seen) or back.
//! Pass 2 ([`bin`], [`rasterize_band`]) works through the image in bands of
//! sample rows small enough to stay in cache, filling, per sample, the nearest
//! triangle's id and its 1/depth, using exact integer edge functions with a
//! consistent tie rule (a sample on an edge shared by two triangles belongs to
//! exactly one) and sample points at pixel centres. Shading happens afterwards
//! (see `resolve`), only for visible surfaces.

use crate::camera::Camera;
use glam::Vec3;

/// Fixed-point subpixel resolution: 8 bits.
const SUB_BITS: u32 = 8;
const SUB: f32 = (1u32 << SUB_BITS) as f32;
/// Triangles reaching farther than this (in pixels) from the image after
/// clipping are dropped: only geometry within a hair of the eye gets there,
/// and the bound keeps every edge function inside an i64.
const GUARD_PX: f32 = (1u32 << 21) as f32;

/// No triangle covers the sample.
pub(crate) const NONE: u32 = u32::MAX;

/// A projected triangle ready for coverage and shading.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Tri {
    /// Snapped screen vertices, fixed point (1/256 px), oriented so that the
    /// signed area is positive.
    pub fx: [i64; 3],
    pub fy: [i64; 3],
    /// 1 / view depth at each vertex.
    pub invz: [f32; 3],
    /// Camera-space vertex normals, turned toward the side we see.
    pub n: [Vec3; 3],
    /// Camera-space geometric normal toward the viewer (fallback).
    pub face_n: Vec3,
    /// Screen-space barycentric planes of vertices 0 and 1:
    /// `l = c + a * (x - x0) + b * (y - y0)` in pixel units.
    pub l0: [f32; 3],
    pub l1: [f32; 3],
    /// Screen position of vertex 0 in pixels.
    pub x0: f32,
    pub y0: f32,
    /// 1/depth plane, same form as `l0`.
    pub d: [f32; 3],
    /// Index into the prepared looks (the material, or the back-face look).
    pub look: u8,
    /// The mesh triangle this one was clipped from.
    pub source: u32,
    /// Per vertex the fold attributes (`crate::folds`), when the triangle is skin with
    /// a fold at one of its vertices.
    pub fold: Option<[[f32; 5]; 3]>,
}

/// Where camera space lands on the (supersampled) image.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Projection {
    pub cx: f32,
    pub cy: f32,
    /// Focal length in pixels.
    pub f: f32,
    /// Samples per output pixel along each axis (the folds' level of detail).
    pub per_pixel: f32,
}

impl Projection {
    pub fn new(camera: &Camera, width: u32, height: u32) -> Projection {
        Projection {
            cx: width as f32 * 0.5,
            cy: height as f32 * 0.5,
            f: camera.focal() * height as f32 * 0.5,
            per_pixel: 1.0,
        }
    }
}

#[derive(Clone, Copy)]
struct ClipVert {
    p: Vec3,
    n: Vec3,
    fold: [f32; 5],
}

/// Camera-space triangles of the mesh, clipped, projected and set up.
/// `look_of(t, back)` names the look of mesh triangle `t` seen from its front
/// or back side.
pub(crate) fn prepare(
    triangles: &[[u32; 3]],
    cam_pos: &[Vec3],
    cam_n: &[Vec3],
    fold: &[[f32; 5]],
    proj: &Projection,
    look_of: impl Fn(usize, bool) -> u8,
) -> Vec<Tri> {
    let near = -Camera::NEAR_CM;
    let mut out = Vec::with_capacity(triangles.len());
    let mut poly: Vec<ClipVert> = Vec::with_capacity(4);
    for (t, tri) in triangles.iter().enumerate() {
        let v = tri.map(|i| ClipVert {
            p: cam_pos[i as usize],
            n: cam_n[i as usize],
            fold: fold.get(i as usize).copied().unwrap_or([0.0; 5]),
        });
        poly.clear();
        if v.iter().all(|c| c.p.z <= near) {
            poly.extend_from_slice(&v);
        } else {
            // Keep the part with z <= near.
            for k in 0..3 {
                let (a, b) = (v[k], v[(k + 1) % 3]);
                let (ina, inb) = (a.p.z <= near, b.p.z <= near);
                if ina {
                    poly.push(a);
                }
                if ina != inb {
                    let s = (near - a.p.z) / (b.p.z - a.p.z);
                    poly.push(ClipVert {
                        p: a.p.lerp(b.p, s),
                        n: a.n.lerp(b.n, s),
                        fold: std::array::from_fn(|k| a.fold[k] + (b.fold[k] - a.fold[k]) * s),
                    });
                }
            }
        }
        for k in 1..poly.len().saturating_sub(1) {
            if let Some(mut setup) = setup([poly[0], poly[k], poly[k + 1]], proj, &|back| {
                look_of(t, back)
            }) {
                setup.source = t as u32;
                out.push(setup);
            }
        }
    }
    out
}

fn setup(v: [ClipVert; 3], proj: &Projection, look_of: &dyn Fn(bool) -> u8) -> Option<Tri> {
    let mut sx = [0f32; 3];
    let mut sy = [0f32; 3];
    let mut invz = [0f32; 3];
    for k in 0..3 {
        let iz = 1.0 / -v[k].p.z;
        let x = proj.cx + v[k].p.x * iz * proj.f;
        let y = proj.cy - v[k].p.y * iz * proj.f;
        if !(x.abs() < GUARD_PX && y.abs() < GUARD_PX && iz.is_finite()) {
            return None;
        }
        sx[k] = x;
        sy[k] = y;
        invz[k] = iz;
    }
    let mut fx = sx.map(|x| (x * SUB).round() as i64);
    let mut fy = sy.map(|y| (y * SUB).round() as i64);
    let area = (fx[1] - fx[0]) * (fy[2] - fy[0]) - (fy[1] - fy[0]) * (fx[2] - fx[0]);
    if area == 0 {
        return None;
    }
    // Screen y points down, so a triangle that is counter-clockwise as seen
    // (its front, by the mesh's winding) has a negative area here.
    let back = area > 0;
    let mut n = v.map(|c| c.n);
    let mut verts = v;
    if !back {
        fx.swap(1, 2);
        fy.swap(1, 2);
        invz.swap(1, 2);
        n.swap(1, 2);
        verts.swap(1, 2);
    }
    let face = (verts[1].p - verts[0].p).cross(verts[2].p - verts[0].p);
    // After the swap the vertices run clockwise as seen, so `face` points away
    // from the viewer; the side we see is the opposite one.
    let face_n = (-face).normalize_or(Vec3::Z);
    if back {
        n = n.map(|x| -x);
    }
    let area = area.abs() as f32;
    let px = fx.map(|x| x as f32 / SUB);
    let py = fy.map(|y| y as f32 / SUB);
    // Barycentric of vertex i is E_jk(p) / area, E_ab(p) = (b-a) x (p-a).
    let plane = |a: usize, b: usize| -> [f32; 3] {
        let (ex, ey) = (px[b] - px[a], py[b] - py[a]);
        let s = SUB * SUB / area;
        // E(p) = ex * (py - ay) - ey * (px - ax); evaluate relative to v0.
        let c = (ex * (py[0] - py[a]) - ey * (px[0] - px[a])) * s;
        [-ey * s, ex * s, c]
    };
    let l0 = plane(1, 2);
    let l1 = plane(2, 0);
    let d = [
        l0[0] * invz[0] + l1[0] * invz[1] - (l0[0] + l1[0]) * invz[2],
        l0[1] * invz[0] + l1[1] * invz[1] - (l0[1] + l1[1]) * invz[2],
        invz[0],
    ];
    let look = look_of(back);
    let folded =
        !back && look == oris_mesh::Material::Skin as u8 && verts.iter().any(|v| v.fold[1] != 0.0);
    Some(Tri {
        fx,
        fy,
        invz,
        n,
        face_n,
        l0,
        l1,
        x0: px[0],
        y0: py[0],
        d,
        look,
        source: 0,
        fold: folded
            .then(|| {
                let k = crate::folds::detail(verts.map(|v| v.fold[0]), px, py, proj.per_pixel);
                verts.map(|v| {
                    let mut f = v.fold;
                    f[1] *= k;
                    f
                })
            })
            .filter(|f| f.iter().any(|v| v[1] != 0.0)),
    })
}

/// Samples sit at `i * ONE + HALF` in fixed point.
const ONE: i64 = 1 << SUB_BITS;
const HALF: i64 = ONE / 2;

/// Inclusive sample columns and rows `[x_lo, x_hi, y_lo, y_hi]` that `t` may
/// cover inside a `width` x `height` grid, or `None`.
fn sample_bounds(t: &Tri, width: u32, height: u32) -> Option<[i64; 4]> {
    let (fx, fy) = (t.fx, t.fy);
    let first = |lo: i64| (lo - HALF + ONE - 1).div_euclid(ONE).max(0);
    let last = |hi: i64, size: u32| (hi - HALF).div_euclid(ONE).min(size as i64 - 1);
    let b = [
        first(fx[0].min(fx[1]).min(fx[2])),
        last(fx[0].max(fx[1]).max(fx[2]), width),
        first(fy[0].min(fy[1]).min(fy[2])),
        last(fy[0].max(fy[1]).max(fy[2]), height),
    ];
    (b[0] <= b[1] && b[2] <= b[3]).then_some(b)
}

/// A horizontal band of the sample grid: per sample, the nearest triangle's
/// id ([`NONE`] for none) and its 1/depth (0 for none), row-major.
pub(crate) struct Band {
    pub width: u32,
    pub y0: u32,
    pub rows: u32,
    pub ids: Vec<u32>,
    pub depth: Vec<f32>,
}

impl Band {
    pub fn new(width: u32, rows: u32) -> Band {
        let n = width as usize * rows as usize;
        Band {
            width,
            y0: 0,
            rows,
            ids: vec![NONE; n],
            depth: vec![0.0; n],
        }
    }
}

/// For each band of `band_rows` sample rows, the ids of the triangles that may
/// touch it, in submission order.
pub(crate) fn bin(tris: &[Tri], width: u32, height: u32, band_rows: u32) -> Vec<Vec<u32>> {
    let bands = height.div_ceil(band_rows.max(1)) as usize;
    let mut bins = vec![Vec::new(); bands];
    for (id, t) in tris.iter().enumerate() {
        if let Some([_, _, y_lo, y_hi]) = sample_bounds(t, width, height) {
            let (b0, b1) = (y_lo as u32 / band_rows, y_hi as u32 / band_rows);
            for b in &mut bins[b0 as usize..=b1 as usize] {
                b.push(id as u32);
            }
        }
    }
    bins
}

/// Clear `band` to rows `y0..y0 + rows` of a grid `height` samples tall and
/// rasterize the listed triangles into it. A triangle replaces what is there
/// only when strictly nearer, so ties keep the earlier one.
pub(crate) fn rasterize_band(tris: &[Tri], list: &[u32], band: &mut Band, y0: u32, height: u32) {
    band.y0 = y0;
    band.ids.fill(NONE);
    band.depth.fill(0.0);
    let width = band.width;
    let y_end = (y0 + band.rows).min(height) as i64 - 1;
    for &id in list {
        let t = &tris[id as usize];
        let Some([x_lo, x_hi, y_lo, y_hi]) = sample_bounds(t, width, height) else {
            continue;
        };
        let (y_lo, y_hi) = (y_lo.max(y0 as i64), y_hi.min(y_end));
        if y_lo > y_hi {
            continue;
        }
        let (fx, fy) = (t.fx, t.fy);
        // Edge k runs from vertex k+1 to k+2 (the one opposite vertex k).
        let mut ex = [0i64; 3];
        let mut ey = [0i64; 3];
        let mut row = [0i64; 3];
        let (sx0, sy0) = (x_lo * ONE + HALF, y_lo * ONE + HALF);
        for k in 0..3 {
            let (a, b) = ((k + 1) % 3, (k + 2) % 3);
            ex[k] = fx[b] - fx[a];
            ey[k] = fy[b] - fy[a];
            // Tie rule: an edge owns the samples exactly on it when it runs
            // down the screen, or exactly horizontally toward -x.
            let owns = ey[k] > 0 || (ey[k] == 0 && ex[k] < 0);
            let bias = if owns { 0 } else { -1 };
            row[k] = ex[k] * (sy0 - fy[a]) - ey[k] * (sx0 - fx[a]) + bias;
        }
        let step_x = ey.map(|e| e * ONE);
        let step_y = ex.map(|e| e * ONE);
        let [dx, dy, d0] = t.d;
        for y in y_lo..=y_hi {
            let mut e = row;
            let base = (y - y0 as i64) as usize * width as usize;
            let dyrow = d0 + dy * ((y as f32 + 0.5) - t.y0);
            for x in x_lo..=x_hi {
                if (e[0] | e[1] | e[2]) >= 0 {
                    let i = base + x as usize;
                    let d = dyrow + dx * ((x as f32 + 0.5) - t.x0);
                    if d > band.depth[i] {
                        band.depth[i] = d;
                        band.ids[i] = id;
                    }
                }
                e[0] -= step_x[0];
                e[1] -= step_x[1];
                e[2] -= step_x[2];
            }
            row[0] += step_y[0];
            row[1] += step_y[1];
            row[2] += step_y[2];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn flat(p: [Vec3; 3]) -> (Vec<[u32; 3]>, Vec<Vec3>, Vec<Vec3>) {
        (vec![[0, 1, 2]], p.to_vec(), vec![Vec3::Z; 3])
    }

    fn proj() -> Projection {
        Projection {
            cx: 8.0,
            cy: 8.0,
            f: 8.0,
            per_pixel: 1.0,
        }
    }

    #[test]
    fn shared_edge_samples_are_counted_once() {
        // Two triangles forming a square in front of the camera.
        let z = -1.0;
        let pos = vec![
            Vec3::new(-0.5, -0.5, z),
            Vec3::new(0.5, -0.5, z),
            Vec3::new(0.5, 0.5, z),
            Vec3::new(-0.5, 0.5, z),
        ];
        let n = vec![Vec3::Z; 4];
        let tris = prepare(&[[0, 1, 2], [0, 2, 3]], &pos, &n, &[], &proj(), |_, b| {
            b as u8
        });
        assert_eq!(tris.len(), 2);
        assert!(tris.iter().all(|t| t.look == 0), "both seen from the front");
        let bins = bin(&tris, 16, 16, 16);
        let mut band = Band::new(16, 16);
        rasterize_band(&tris, &bins[0], &mut band, 0, 16);
        let covered = band.ids.iter().filter(|&&i| i != NONE).count();
        // The square spans pixels 4..12 exactly (8 x 8 samples).
        assert_eq!(covered, 64);
    }

    #[test]
    fn near_plane_clips_instead_of_wrapping() {
        let (t, p, n) = flat([
            Vec3::new(-1.0, -1.0, -2.0),
            Vec3::new(1.0, -1.0, -2.0),
            Vec3::new(0.0, 1.0, 1.0),
        ]);
        let tris = prepare(&t, &p, &n, &[], &proj(), |_, _| 0);
        assert_eq!(tris.len(), 2, "a quad after clipping, fanned");
        for tri in &tris {
            assert!(tri
                .invz
                .iter()
                .all(|&z| z > 0.0 && z <= 1.0 / Camera::NEAR_CM + 1.0));
        }
        let (t, p, n) = flat([Vec3::new(0.0, 0.0, 1.0); 3]);
        assert!(prepare(&t, &p, &n, &[], &proj(), |_, _| 0).is_empty());
    }

    #[test]
    fn barycentric_planes_reproduce_vertices() {
        let (t, p, n) = flat([
            Vec3::new(-0.7, -0.2, -1.0),
            Vec3::new(0.4, -0.6, -1.5),
            Vec3::new(0.1, 0.8, -2.0),
        ]);
        let tri = prepare(&t, &p, &n, &[], &proj(), |_, _| 0)[0];
        for k in 0..3 {
            let (x, y) = (tri.fx[k] as f32 / SUB, tri.fy[k] as f32 / SUB);
            let ev = |pl: [f32; 3]| pl[2] + pl[0] * (x - tri.x0) + pl[1] * (y - tri.y0);
            let want = [(k == 0) as u8 as f32, (k == 1) as u8 as f32];
            assert!((ev(tri.l0) - want[0]).abs() < 1e-4);
            assert!((ev(tri.l1) - want[1]).abs() < 1e-4);
            assert!((ev(tri.d) - tri.invz[k]).abs() < 1e-4);
        }
    }
}
