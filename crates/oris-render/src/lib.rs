//! oris-render: a headless, deterministic software renderer for oris faces.
//!
//! Contract: [`render`] takes a triangle mesh's topology and materials
//! ([`TriMesh`]), one position per mesh vertex (rest or deformed, in
//! centimetres), a [`Camera`] and [`RenderOptions`], and returns an sRGB
//! [`RgbImage`] of exactly `width` x `height` pixels. The same inputs give the
//! same bytes on the same build (one frame per thread, no randomness,
//! fixed-point coverage, vector paths bit-identical to the portable ones,
//! table-based colour encoding). It draws perspective-projected, z-buffered,
//! smooth Blinn-Phong-shaded triangles, both sides (a triangle seen from its
//! back is drawn in the palette's `Cavity` look), anti-aliased edge-adaptively:
//! one visibility sample per pixel, and `supersample x supersample` coverage
//! samples (box filter in linear light, lighting once per visible triangle) in
//! the pixels where the visible surface is discontinuous. [`Renderer`] keeps
//! the buffers between frames ([`Renderer::render_into`] fills a caller's
//! buffer); [`render_frames`] draws many frames on all cores;
//! [`render_supersampled`] is the full-supersampling reference. Around it:
//! camera presets that frame a given box ([`Camera::preset`]), atomic PNG
//! writing ([`write_png_atomic`]) and labelled contact sheets
//! ([`contact_sheet`]). It knows nothing about muscles, rigs, poses or
//! animation: it only draws the positions it is given. See docs/renderer.md.
//!
//! Conventions: the face looks down +z toward the viewer, y is up, x is to the
//! viewer's right. Lights are attached to the camera (see [`shade`]).

#![warn(missing_docs)]
mod adaptive;
pub mod camera;
pub mod folds;
pub mod png;
mod raster;
mod resolve;
pub mod shade;
pub mod sheet;

pub use adaptive::Renderer;
pub use camera::{Camera, ParseViewError, View};
pub use folds::Folds;
pub use png::{png_bytes, write_png_atomic, WritePngError};
pub use shade::{Look, Palette};
pub use sheet::contact_sheet;

use glam::Vec3;
use image::RgbImage;
use oris_mesh::{Material, TriMesh};
use raster::{Band, Projection, NONE};
use resolve::{Rate, Resolver};
use shade::{Encoder, Prepared};

/// Image size, anti-aliasing, background and materials.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderOptions {
    /// Image width in pixels (0 gives an empty image).
    pub width: u32,
    /// Image height in pixels (0 gives an empty image).
    pub height: u32,
    /// Samples per pixel along each axis (1 = none; 3 = 9 samples a pixel),
    /// taken in the pixels on a discontinuity (see [`render`]). 0 is treated as
    /// 1; [`render`] caps it at 16, [`render_supersampled`] does not.
    pub supersample: u32,
    /// sRGB background colour.
    pub background: [u8; 3],
    /// The look of each material; the back side of any triangle uses the `Cavity` look.
    pub palette: Palette,
    /// How squeezed skin folds, and where (see [`folds`]); `None` draws the skin smooth.
    pub folds: Option<Folds>,
}

impl Default for RenderOptions {
    fn default() -> RenderOptions {
        RenderOptions {
            width: 512,
            height: 512,
            supersample: 3,
            background: [206, 210, 216],
            palette: Palette::default(),
            folds: None,
        }
    }
}

impl RenderOptions {
    /// Defaults at the given size.
    pub fn new(width: u32, height: u32) -> RenderOptions {
        RenderOptions {
            width,
            height,
            ..RenderOptions::default()
        }
    }

    /// Video frames: the defaults with 2 x 2 coverage samples in edge pixels instead of
    /// 3 x 3 (the interior is shaded once a pixel either way). About 5% faster on the
    /// prepared face at 1280x720; edges get 5 coverage levels instead of 10.
    pub fn video(width: u32, height: u32) -> RenderOptions {
        RenderOptions {
            supersample: 2,
            ..RenderOptions::new(width, height)
        }
    }

    /// Width / height, for [`Camera::preset`].
    pub fn aspect(&self) -> f32 {
        self.width.max(1) as f32 / self.height.max(1) as f32
    }
}

/// Draw `mesh`'s triangles at `positions` as seen by `camera`.
///
/// `positions` replaces `mesh.positions` (same length and order) so deformed
/// frames reuse one topology; `mesh.materials` gives each triangle's look
/// (missing entries are skin). Triangles are clipped against the camera's near
/// plane ([`Camera::NEAR_CM`]); those reaching absurdly far off-screen after
/// clipping are dropped.
///
/// Anti-aliasing is edge-adaptive (see [`Renderer`]): one visibility sample per
/// pixel, and `supersample x supersample` coverage samples in the pixels where
/// the visible surface is discontinuous (silhouettes, material and lip edges,
/// parts overlapping). [`render_supersampled`] takes every sample everywhere and
/// is the reference this is tested against. Uses a per-thread [`Renderer`], so
/// repeated calls do not allocate working buffers again.
///
/// # Panics
/// If `positions.len() != mesh.positions.len()` or a triangle index is out
/// of range.
pub fn render(
    mesh: &TriMesh,
    positions: &[Vec3],
    camera: &Camera,
    opts: &RenderOptions,
) -> RgbImage {
    thread_local! {
        static RENDERER: std::cell::RefCell<Renderer> = std::cell::RefCell::new(Renderer::new());
    }
    RENDERER.with(|r| match r.try_borrow_mut() {
        Ok(mut r) => r.render(mesh, positions, camera, opts),
        Err(_) => Renderer::new().render(mesh, positions, camera, opts),
    })
}

/// Render many frames of one mesh (one position set each) on all cores, one
/// [`Renderer`] per thread; frame `i` of the result is exactly
/// `render(mesh, frames[i], camera, opts)`, whatever the number of threads.
pub fn render_frames<P: AsRef<[Vec3]> + Sync>(
    mesh: &TriMesh,
    frames: &[P],
    camera: &Camera,
    opts: &RenderOptions,
) -> Vec<RgbImage> {
    let threads = oris_mesh::threads();
    render_frames_on(mesh, frames, camera, opts, threads)
}

/// [`render_frames`] on at most `threads` threads (at least one).
pub fn render_frames_on<P: AsRef<[Vec3]> + Sync>(
    mesh: &TriMesh,
    frames: &[P],
    camera: &Camera,
    opts: &RenderOptions,
    threads: usize,
) -> Vec<RgbImage> {
    let threads = threads.clamp(1, frames.len().max(1));
    let mut out: Vec<Option<RgbImage>> = vec![None; frames.len()];
    if threads == 1 {
        let mut r = pooled();
        for (o, f) in out.iter_mut().zip(frames) {
            *o = Some(r.render(mesh, f.as_ref(), camera, opts));
        }
        unpool(r);
    } else {
        // Frames are dealt round-robin, so neighbouring frames are drawn at the same time.
        let mut lanes: Vec<Vec<(usize, &mut Option<RgbImage>)>> =
            (0..threads).map(|_| Vec::new()).collect();
        for (i, o) in out.iter_mut().enumerate() {
            lanes[i % threads].push((i, o));
        }
        std::thread::scope(|scope| {
            for lane in lanes {
                scope.spawn(move || {
                    let mut r = pooled();
                    for (i, o) in lane {
                        *o = Some(r.render(mesh, frames[i].as_ref(), camera, opts));
                    }
                    unpool(r);
                });
            }
        });
    }
    out.into_iter()
        .map(|o| o.expect("every frame rendered"))
        .collect()
}

/// Renderers kept between calls of [`render_frames_on`] (their buffers are sized
/// already); which one a thread gets never changes the output.
static POOL: std::sync::Mutex<Vec<Renderer>> = std::sync::Mutex::new(Vec::new());

fn pooled() -> Renderer {
    POOL.lock()
        .unwrap_or_else(|e| e.into_inner())
        .pop()
        .unwrap_or_default()
}

fn unpool(r: Renderer) {
    let mut pool = POOL.lock().unwrap_or_else(|e| e.into_inner());
    // Enough for the threads of one call on this machine; the rest are dropped.
    if pool.len() < oris_mesh::threads().max(2) {
        pool.push(r);
    }
}

/// Full supersampling: coverage and depth at every one of the `supersample^2`
/// samples of every pixel, each visible triangle shaded once per pixel at the
/// centroid of its samples there (the renderer before [`Renderer`]). The
/// reference [`render`] is tested against, several times slower.
pub fn render_supersampled(
    mesh: &TriMesh,
    positions: &[Vec3],
    camera: &Camera,
    opts: &RenderOptions,
) -> RgbImage {
    render_at_rate(mesh, positions, camera, opts, Rate::PerPixel)
}

/// Output rows per band: the band's samples (ids and depths) stay in cache.
const BAND_PIXEL_ROWS: u32 = 16;

pub(crate) fn render_at_rate(
    mesh: &TriMesh,
    positions: &[Vec3],
    camera: &Camera,
    opts: &RenderOptions,
    rate: Rate,
) -> RgbImage {
    assert_eq!(
        positions.len(),
        mesh.positions.len(),
        "render: positions must have one entry per mesh vertex"
    );
    let s = opts.supersample.max(1);
    let (w, h) = (opts.width, opts.height);
    let (sw, sh) = (w * s, h * s);
    let mut out = vec![0u8; w as usize * h as usize * 3];
    if w == 0 || h == 0 {
        return RgbImage::from_raw(w, h, out).expect("empty image");
    }

    let basis = camera.basis();
    let to_cam = |p: Vec3| Vec3::new(p.dot(basis.right), p.dot(basis.up), p.dot(basis.back));
    let cam_pos: Vec<Vec3> = positions.iter().map(|&p| to_cam(p - camera.eye)).collect();
    let cam_n: Vec<Vec3> = mesh
        .vertex_normals(positions)
        .into_iter()
        .map(to_cam)
        .collect();
    let proj = Projection {
        per_pixel: s as f32,
        ..Projection::new(camera, sw, sh)
    };
    let mut fold_attrs = Vec::new();
    if let Some(f) = &opts.folds {
        folds::FoldField::default().vertex_attributes(mesh, positions, f, to_cam, &mut fold_attrs);
    }
    let tris = raster::prepare(
        &mesh.triangles,
        &cam_pos,
        &cam_n,
        &fold_attrs,
        &proj,
        |t, back| {
            if back {
                Material::Cavity as u8
            } else {
                mesh.materials.get(t).copied().unwrap_or(Material::Skin) as u8
            }
        },
    );

    let resolver = Resolver {
        tris: &tris,
        looks: Material::ALL.map(|m| Prepared::from_look(&opts.palette.look(m))),
        lights: shade::lights(),
        halves: shade::half_vectors(&shade::lights(), shade::VIEWER),
        enc: Encoder::new(),
        s,
        width: w,
        background: opts.background,
        bg_linear: Vec3::from(opts.background.map(shade::srgb_to_linear)),
        rate,
        folds: opts.folds.clone(),
    };
    let band_rows = BAND_PIXEL_ROWS * s;
    let bins = raster::bin(&tris, sw, sh, band_rows);
    let mut band = Band::new(sw, band_rows);
    for (b, list) in bins.iter().enumerate() {
        let y0 = b as u32 * band_rows;
        raster::rasterize_band(&tris, list, &mut band, y0, sh);
        resolver.resolve(&band, &mut out);
    }
    RgbImage::from_raw(w, h, out).expect("buffer sized to the image")
}

/// The mesh triangle seen at each pixel (row-major, `u32::MAX` where none), one sample a
/// pixel, with the same camera and depth test as [`render`]: for measuring what is visible
/// (how much of the teeth shows) without looking at colours.
pub fn triangle_ids(
    mesh: &TriMesh,
    positions: &[Vec3],
    camera: &Camera,
    width: u32,
    height: u32,
) -> Vec<u32> {
    assert_eq!(
        positions.len(),
        mesh.positions.len(),
        "triangle_ids: one position per mesh vertex"
    );
    let mut out = vec![NONE; width as usize * height as usize];
    if width == 0 || height == 0 {
        return out;
    }
    let basis = camera.basis();
    let to_cam = |p: Vec3| Vec3::new(p.dot(basis.right), p.dot(basis.up), p.dot(basis.back));
    let cam_pos: Vec<Vec3> = positions.iter().map(|&p| to_cam(p - camera.eye)).collect();
    let cam_n = vec![Vec3::Z; positions.len()];
    let proj = Projection::new(camera, width, height);
    let tris = raster::prepare(&mesh.triangles, &cam_pos, &cam_n, &[], &proj, |_, _| 0);
    let bins = raster::bin(&tris, width, height, BAND_PIXEL_ROWS);
    let mut band = Band::new(width, BAND_PIXEL_ROWS);
    for (b, list) in bins.iter().enumerate() {
        let y0 = b as u32 * BAND_PIXEL_ROWS;
        raster::rasterize_band(&tris, list, &mut band, y0, height);
        for r in 0..BAND_PIXEL_ROWS.min(height.saturating_sub(y0)) {
            for x in 0..width {
                let id = band.ids[(r * width + x) as usize];
                if id != NONE {
                    out[((y0 + r) * width + x) as usize] = tris[id as usize].source;
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    fn canonical_face() -> TriMesh {
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../data/mediapipe/canonical_face_model.obj");
        let text =
            std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        TriMesh::from_obj(&text, "canonical").unwrap()
    }

    /// Shading once per pixel and triangle stays within a few levels of
    /// shading every sample, and is identical where no edge crosses a pixel
    /// and the lighting is linear enough.
    #[test]
    fn per_pixel_shading_matches_per_sample_reference() {
        let face = canonical_face();
        let opts = RenderOptions::new(200, 200);
        for view in View::ALL {
            let cam = Camera::preset(view, face.bounds(), 1.0);
            let a = render_at_rate(&face, &face.positions, &cam, &opts, Rate::PerPixel);
            let b = render_at_rate(&face, &face.positions, &cam, &opts, Rate::PerSample);
            let (mut max, mut sum, mut n) = (0u8, 0u64, 0u64);
            for (p, q) in a.pixels().zip(b.pixels()) {
                for k in 0..3 {
                    let d = p.0[k].abs_diff(q.0[k]);
                    max = max.max(d);
                    sum += d as u64;
                    n += 1;
                }
            }
            let mean = sum as f64 / n as f64;
            assert!(max <= 12 && mean < 0.05, "{view}: max {max} mean {mean}");
        }
    }
}
