//! From a band of samples to finished pixels: shading and the box filter.
//!
//! Coverage and depth are resolved per sample (the supersampled grid), and
//! each output pixel is the box-filtered mean of its `s * s` samples in linear
//! light. Shading frequency: by default each triangle visible in a pixel is
//! shaded once, at the centroid of the samples it covers there, and weighted
//! by their count (like multisampling with centroid sampling). Edges and
//! silhouettes are therefore anti-aliased exactly as with full supersampling;
//! only the variation of lighting *within* one output pixel is not sampled
//! again. `PerSample` shades every sample (plain supersampling); it was about
//! 3x slower at 3x3 samples (1024x1024: 173 ms against 53 ms) and differs by
//! at most 9 levels on a few edge pixels (mean 0.01 levels), so it is kept
//! only as the reference the default is tested against.

use crate::raster::{Band, Tri, NONE};
use crate::shade::{self, Encoder, Light, Prepared};
use glam::Vec3;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Rate {
    PerPixel,
    #[allow(dead_code)] // used by the tests as the reference
    PerSample,
}

/// Everything shading needs that does not change across the image.
pub(crate) struct Resolver<'a> {
    pub tris: &'a [Tri],
    pub looks: [Prepared; oris_mesh::Material::ALL.len()],
    pub lights: [Light; 2],
    /// From [`shade::half_vectors`] for the non-local viewer.
    pub halves: [Vec3; 2],
    pub enc: Encoder,
    pub s: u32,
    pub width: u32,
    pub background: [u8; 3],
    pub bg_linear: Vec3,
    pub rate: Rate,
    /// How squeezed skin folds.
    pub folds: Option<crate::Folds>,
}

impl Resolver<'_> {
    /// Linear colour of triangle `id` at sample-grid position (px, py).
    #[inline]
    fn shade_at(&self, id: u32, px: f32, py: f32) -> Vec3 {
        let t = &self.tris[id as usize];
        let (rx, ry) = (px - t.x0, py - t.y0);
        let l0 = (t.l0[2] + t.l0[0] * rx + t.l0[1] * ry).max(0.0);
        let l1 = (t.l1[2] + t.l1[0] * rx + t.l1[1] * ry).max(0.0);
        let l2 = (1.0 - l0 - l1).max(0.0);
        // Perspective-correct: weight the screen barycentrics by 1/depth; the
        // normal is renormalised, so the weights need not sum to one.
        let n = t.n[0] * (l0 * t.invz[0]) + t.n[1] * (l1 * t.invz[1]) + t.n[2] * (l2 * t.invz[2]);
        let mut n = n.normalize_or(t.face_n);
        if let (Some(f), Some(folds)) = (&t.fold, &self.folds) {
            let w = [l0 * t.invz[0], l1 * t.invz[1], l2 * t.invz[2]];
            let sum = w[0] + w[1] + w[2];
            if sum > 0.0 {
                let a = std::array::from_fn(|k| {
                    (f[0][k] * w[0] + f[1][k] * w[1] + f[2][k] * w[2]) / sum
                });
                n = crate::folds::perturb(n, a, folds);
            }
        }
        shade::shade(&self.looks[t.look as usize], &self.lights, &self.halves, n)
    }

    #[inline]
    fn encode(&self, c: Vec3, px: &mut [u8]) {
        px[0] = self.enc.encode(c.x);
        px[1] = self.enc.encode(c.y);
        px[2] = self.enc.encode(c.z);
    }

    /// Write the output rows covered by `band` into `out` (the whole image,
    /// RGB8, `width` pixels wide).
    pub fn resolve(&self, band: &Band, out: &mut [u8]) {
        let s = self.s;
        let sw = band.width as usize;
        let inv_samples = 1.0 / (s * s) as f32;
        let mut groups: Vec<(u32, u32, f32, f32)> = Vec::with_capacity((s * s) as usize);
        let oy0 = band.y0 / s;
        for oy in oy0..oy0 + band.rows / s {
            for ox in 0..self.width {
                let o = (oy as usize * self.width as usize + ox as usize) * 3;
                let Some(o_px) = out.get_mut(o..o + 3) else {
                    return;
                };
                // Fast path: one triangle (or none) covers the whole pixel;
                // the centroid of its samples is the pixel centre.
                let first = band.ids[(oy * s - band.y0) as usize * sw + (ox * s) as usize];
                let uniform = (0..s).all(|j| {
                    let row = (oy * s + j - band.y0) as usize * sw + (ox * s) as usize;
                    band.ids[row..row + s as usize]
                        .iter()
                        .all(|&id| id == first)
                });
                if uniform && (first == NONE || self.rate == Rate::PerPixel) {
                    if first == NONE {
                        o_px.copy_from_slice(&self.background);
                    } else {
                        let c = (ox as f32 + 0.5) * s as f32;
                        let r = (oy as f32 + 0.5) * s as f32;
                        self.encode(self.shade_at(first, c, r), o_px);
                    }
                    continue;
                }
                groups.clear();
                let mut bg_count = 0u32;
                for j in 0..s {
                    let row = (oy * s + j - band.y0) as usize * sw;
                    for i in 0..s {
                        let x = ox * s + i;
                        let id = band.ids[row + x as usize];
                        if id == NONE {
                            bg_count += 1;
                            continue;
                        }
                        let (px, py) = (x as f32 + 0.5, (oy * s + j) as f32 + 0.5);
                        match groups.iter_mut().find(|g| g.0 == id) {
                            Some(g) if self.rate == Rate::PerPixel => {
                                g.1 += 1;
                                g.2 += px;
                                g.3 += py;
                            }
                            _ => groups.push((id, 1, px, py)),
                        }
                    }
                }
                if groups.is_empty() {
                    o_px.copy_from_slice(&self.background);
                    continue;
                }
                let mut acc = self.bg_linear * bg_count as f32;
                for &(id, n, sx, sy) in &groups {
                    acc += if n == 1 {
                        self.shade_at(id, sx, sy)
                    } else {
                        let k = 1.0 / n as f32;
                        self.shade_at(id, sx * k, sy * k) * n as f32
                    };
                }
                self.encode(acc * inv_samples, o_px);
            }
        }
    }
}
