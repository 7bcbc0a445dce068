//! Materials and Blinn-Phong shading.
//!
//! Shading happens in linear light: palette colours are sRGB bytes, converted
//! once per render, lit, averaged over the supersamples and encoded back to
//! sRGB through a fixed table (so the result is bit-for-bit reproducible).
//!
//! Lights are fixed relative to the camera, so every view is lit the same way
//! as seen by the viewer: a warm key light from the upper left and front, a
//! cooler weaker fill from the right and slightly below, and an ambient term.
//! Highlights use a non-local viewer (the view axis; see `VIEWER`).

use glam::Vec3;
use oris_mesh::Material;

/// How one material looks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Look {
    /// Base (diffuse) colour, sRGB.
    pub base: [u8; 3],
    /// Strength of the white Blinn-Phong highlight (0 = matte).
    pub specular: f32,
    /// Blinn-Phong exponent (higher = tighter highlight).
    pub shininess: f32,
    /// How much the lights act on it: 1 = fully lit, 0 = flat base colour (clamped to
    /// 0..=1 when rendering).
    pub lighting: f32,
}

impl Look {
    /// A fully lit look (`lighting` 1) with base colour `base` (sRGB), highlight strength
    /// `specular` (0 = matte; negative counts as 0) and Blinn-Phong exponent `shininess`
    /// (at least 1).
    pub const fn new(base: [u8; 3], specular: f32, shininess: f32) -> Look {
        Look {
            base,
            specular,
            shininess,
            lighting: 1.0,
        }
    }
}

/// One [`Look`] per [`Material`]. The back side of every triangle is drawn
/// with the `Cavity` look whatever the triangle's own material.
#[derive(Clone, Debug, PartialEq)]
pub struct Palette {
    looks: [Look; Material::ALL.len()],
}

impl Default for Palette {
    fn default() -> Palette {
        let look = |m: Material| match m {
            Material::Skin => Look::new([218, 164, 136], 0.12, 24.0),
            Material::Lips => Look::new([178, 92, 98], 0.22, 36.0),
            Material::Teeth => Look::new([236, 230, 212], 0.35, 60.0),
            Material::Gums => Look::new([212, 120, 128], 0.25, 40.0),
            Material::Tongue => Look::new([196, 88, 96], 0.30, 40.0),
            Material::Sclera => Look::new([242, 240, 234], 0.45, 80.0),
            Material::Iris => Look::new([92, 112, 128], 0.50, 90.0),
            Material::Pupil => Look::new([14, 12, 14], 0.60, 120.0),
            Material::Brow => Look::new([98, 70, 52], 0.04, 6.0),
            Material::Cavity => Look {
                base: [52, 20, 18],
                specular: 0.0,
                shininess: 1.0,
                lighting: 0.08,
            },
        };
        Palette {
            looks: Material::ALL.map(look),
        }
    }
}

impl Palette {
    /// The look of material `m`.
    pub fn look(&self, m: Material) -> Look {
        self.looks[m as usize]
    }

    /// Replace the look of material `m`.
    pub fn set(&mut self, m: Material, look: Look) {
        self.looks[m as usize] = look;
    }

    /// The palette with the look of `m` replaced (builder form of [`Palette::set`]).
    pub fn with(mut self, m: Material, look: Look) -> Palette {
        self.set(m, look);
        self
    }
}

/// Hemispherical ambient light (linear, relative to the base colour): from
/// `AMBIENT_SKY` on surfaces facing straight up to `AMBIENT_GROUND` facing
/// straight down, which keeps the shadow side from going flat.
pub(crate) const AMBIENT_SKY: f32 = 0.16;
pub(crate) const AMBIENT_GROUND: f32 = 0.05;

/// A directional light in camera space (x right, y up, z toward the viewer).
#[derive(Clone, Copy)]
pub(crate) struct Light {
    /// Unit vector from the surface toward the light.
    pub dir: Vec3,
    /// Linear RGB intensity.
    pub color: Vec3,
}

pub(crate) fn lights() -> [Light; 2] {
    [
        // Key: from the viewer's upper left, in front.
        Light {
            dir: Vec3::new(-0.50, 0.55, 0.67).normalize(),
            color: Vec3::new(1.10, 1.02, 0.92),
        },
        // Fill: from the right, a little below, weaker and cooler.
        Light {
            dir: Vec3::new(0.75, -0.05, 0.66).normalize(),
            color: Vec3::new(0.22, 0.25, 0.30),
        },
    ]
}

/// A material prepared for shading: linear colour and weights.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Prepared {
    pub base: Vec3,
    pub specular: f32,
    pub shininess: f32,
    pub lighting: f32,
}

impl Prepared {
    pub fn from_look(l: &Look) -> Prepared {
        Prepared {
            base: Vec3::from(l.base.map(srgb_to_linear)),
            specular: l.specular.max(0.0),
            shininess: l.shininess.max(1.0),
            lighting: l.lighting.clamp(0.0, 1.0),
        }
    }
}

/// Direction toward the viewer used for highlights: a non-local viewer (as
/// in fixed-function OpenGL's default), i.e. the camera's view axis for every
/// pixel. With the presets' narrow field of view the difference from the true
/// per-pixel direction is a few degrees, and the half vectors become
/// constants of the render.
pub(crate) const VIEWER: Vec3 = Vec3::Z;

/// Unit half vectors between each light and the view direction `v` (unit,
/// from the surface toward the eye).
#[inline]
pub(crate) fn half_vectors(lights: &[Light; 2], v: Vec3) -> [Vec3; 2] {
    lights.map(|l| (l.dir + v).normalize_or(v))
}

/// Blinn-Phong in camera space. `n` unit normal facing the viewer's side of
/// the surface; `halves` from [`half_vectors`]. Returns linear RGB.
#[inline]
pub(crate) fn shade(m: &Prepared, lights: &[Light; 2], halves: &[Vec3; 2], n: Vec3) -> Vec3 {
    let sky = 0.5 + 0.5 * n.y;
    let mut diffuse = Vec3::splat(AMBIENT_GROUND + (AMBIENT_SKY - AMBIENT_GROUND) * sky);
    let mut spec = Vec3::ZERO;
    for (l, h) in lights.iter().zip(halves) {
        let ndl = n.dot(l.dir);
        if ndl <= 0.0 {
            continue;
        }
        diffuse += l.color * ndl;
        let ndh = n.dot(*h);
        if ndh > 0.0 {
            spec += l.color * (m.specular * pow_schlick(ndh, m.shininess));
        }
    }
    let k = m.lighting;
    let lit = m.base * diffuse + spec;
    m.base * (1.0 - k) + lit * k
}

/// Schlick's cheap stand-in for `x.powf(n)` on [0, 1]: x / (n - n x + x).
#[inline]
fn pow_schlick(x: f32, n: f32) -> f32 {
    x / (n - n * x + x)
}

pub(crate) fn srgb_to_linear(c: u8) -> f32 {
    let c = c as f32 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

fn linear_to_srgb(l: f32) -> f32 {
    if l <= 0.003_130_8 {
        l * 12.92
    } else {
        1.055 * l.powf(1.0 / 2.4) - 0.055
    }
}

/// Linear [0, 1] to sRGB bytes through a table of `ENCODE_STEPS + 1` entries.
pub(crate) struct Encoder {
    /// `ENCODE_STEPS + 1` entries, padded with 255 to `TABLE_LEN` so that an index
    /// masked with `TABLE_LEN - 1` needs no bounds check.
    table: Box<[u8; TABLE_LEN]>,
}

/// Length of the padded encoding table (a power of two above `ENCODE_STEPS`).
pub(crate) const TABLE_LEN: usize = 8192;

pub(crate) const ENCODE_STEPS: usize = 4096;

impl Encoder {
    pub fn new() -> Encoder {
        let mut table = Box::new([255u8; TABLE_LEN]);
        for (i, t) in table.iter_mut().take(ENCODE_STEPS + 1).enumerate() {
            let s = linear_to_srgb(i as f32 / ENCODE_STEPS as f32);
            *t = (s * 255.0 + 0.5).clamp(0.0, 255.0) as u8;
        }
        Encoder { table }
    }

    #[inline]
    pub fn encode(&self, l: f32) -> u8 {
        // NaN maps to 0 through the saturating cast.
        let i = (l.clamp(0.0, 1.0) * ENCODE_STEPS as f32 + 0.5) as usize;
        self.table[i.min(ENCODE_STEPS)]
    }

    /// The table index [`Encoder::encode`] uses for `l` (at most `ENCODE_STEPS`),
    /// branch-free so loops over it vectorise; NaN gives 0.
    #[inline(always)]
    #[allow(clippy::manual_clamp)] // clamp keeps NaN; max-then-min maps it to 0
    pub fn index(l: f32) -> u32 {
        let v = l.max(0.0).min(1.0) * ENCODE_STEPS as f32 + 0.5;
        // SAFETY: `max` turns NaN into 0, so v is finite and in [0.5, 4096.5].
        unsafe { v.to_int_unchecked::<i32>() as u32 }
    }

    /// `table()[Encoder::index(l)] == encode(l)`; padded to `TABLE_LEN`.
    pub fn table(&self) -> &[u8; TABLE_LEN] {
        &self.table
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn encoder_round_trips_bytes() {
        let e = Encoder::new();
        for b in 0..=255u8 {
            let back = e.encode(srgb_to_linear(b));
            assert!((back as i32 - b as i32).abs() <= 1, "{b} -> {back}");
        }
        assert_eq!(e.encode(f32::NAN), 0);
        assert_eq!(e.encode(7.0), 255);
    }

    #[test]
    fn cavity_is_nearly_unlit() {
        let p = Palette::default();
        let c = Prepared::from_look(&p.look(Material::Cavity));
        let h = half_vectors(&lights(), Vec3::Z);
        let lit = shade(&c, &lights(), &h, Vec3::Z);
        let dark = shade(&c, &lights(), &h, -Vec3::Z);
        assert!((lit - dark).max_element() < 0.2 * c.base.max_element());
    }
}
