//! The fast path behind [`crate::render`]: edge-adaptive anti-aliasing with reusable
//! buffers ([`Renderer`]). docs/renderer.md has the measurements.
//!
//! 1. Vertices: camera space, vertex normals from the camera-space positions (a rotation
//!    keeps cross products), projection to pixels and snapping to 1/256 pixel once per
//!    vertex; only triangles reaching behind the near plane take the clipping path.
//!    Closed parts of the mesh seen from outside skip the faces turned away ([`Parts`]).
//! 2. Triangle setup: fixed-point vertices, the 1/depth plane and the perspective-correct
//!    normal as an affine function of the pixel position (`sum l_i n_i / z_i` is linear
//!    in screen space, renormalised when shaded), binned into bands of [`BAND_ROWS`] rows.
//! 3. Per band, visibility at one sample per pixel (the pixel centre; the same exact
//!    edge functions, tie rule and z-test as the reference), for the band's rows plus one
//!    row above and below; 8 pixels at a time with AVX2.
//! 4. Edge detection: two neighbouring pixels (across or down) whose centres see
//!    different triangles are a *discontinuity* unless the two triangles share a mesh
//!    vertex and have the same look (material and side): across such a shared edge the
//!    interpolated normal is continuous (vertex normals are shared), so there is nothing
//!    to anti-alias. Both pixels of a discontinuous pair are flagged, and so is a pixel
//!    whose diagonal neighbour differs from both side neighbours next to it (its corner
//!    may be cut). Silhouettes, material boundaries, the lip line, front/back changes and
//!    separate parts overlapping (teeth behind lips, eyeballs behind lids) all flag.
//! 5. Flagged pixels get `s x s` coverage samples (regular grid, like the reference):
//!    every triangle of the band whose box touches a flagged pixel is tested there, exactly
//!    as in a full supersampled pass, so a sliver missed by the centre samples is still
//!    found inside a flagged pixel. Each triangle seen in the pixel is shaded once at the
//!    centroid of its samples and weighted by their count; the background by its count.
//!    Every other pixel is shaded once at its centre.
//! 6. Shading in rows: the normals and material constants of a row's pixels are gathered
//!    into flat arrays, lit in one branch-free loop the compiler vectorises (8 lanes with
//!    AVX2 when the CPU has it, else SSE2; plain IEEE operations without fused
//!    multiply-add, so both give the same bits), then encoded to sRGB by table.
//!
//! What it cannot see: a feature thinner than a pixel that covers no pixel centre in any
//! of the pixels around it (a 0.3 px gap between lips along its whole length) is missed,
//! where full supersampling shows it faintly. The tests bound the difference from the
//! full 3x3 reference on the prepared face.

use crate::camera::Camera;
use crate::shade::{self, Encoder, Prepared};
use crate::RenderOptions;
use glam::{Vec3, Vec3A};
use oris_core::mesh::{Material, TriMesh};
use std::sync::OnceLock;

/// Fixed-point subpixel resolution: 8 bits (as in the reference rasterizer).
const SUB: f32 = 256.0;
const ONE: i64 = 256;
const HALF: i64 = 128;
/// Triangles reaching farther than this many *samples* from the image are dropped
/// (keeps every fine-grid edge function inside an i64), as in the reference.
const GUARD_SAMPLES: f32 = (1u32 << 21) as f32;
/// Output rows per band.
pub(crate) const BAND_ROWS: u32 = 32;
const NONE: u32 = u32::MAX;
/// Coverage samples per axis in edge pixels are capped at 16 (256 a pixel).
pub(crate) const MAX_SUPERSAMPLE: u32 = 16;
const CAVITY: u8 = Material::Cavity as u8;

/// A vertex in camera space, projected when in front of the near plane.
#[derive(Clone, Copy, Default)]
struct PVert {
    /// Camera-space position and unit normal.
    p: Vec3,
    n: Vec3,
    /// Snapped screen position (1/256 pixel) and 1/depth; valid when `ok`.
    fx: i64,
    fy: i64,
    invz: f32,
    /// In front of the near plane.
    front: bool,
    /// Projected inside the guard band.
    ok: bool,
}

/// Coverage data of a set-up triangle (vertices oriented so the signed area is positive;
/// the guard band keeps the fixed-point coordinates below 2^29).
#[derive(Clone, Copy)]
struct RTri {
    fx: [i32; 3],
    fy: [i32; 3],
    /// Inclusive pixel-centre bounds `[x_lo, x_hi, y_lo, y_hi]` (may be empty: lo > hi).
    cb: [i32; 4],
    /// Inclusive bounds of the pixels the triangle's box touches, clipped to the image.
    pb: [i32; 4],
    /// 1/depth: `d[2] + d[0] (x - x0) + d[1] (y - y0)` in pixels.
    d: [f32; 3],
    /// The largest 1/depth of the vertices (the nearest point).
    zmax: f32,
    x0: f32,
    y0: f32,
    /// The closed part it belongs to when that part is tested for occlusion, else NONE.
    part: u32,
}

/// Which faces of a closed part cannot be seen this frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Cull {
    None,
    /// Outward-wound part: its back faces.
    Back,
    /// Inward-wound part: its front faces.
    Front,
}

/// The connected parts of a mesh (triangles linked by shared vertices) that are closed
/// and consistently wound: every directed edge `a -> b` of the part appears exactly once,
/// and so does `b -> a`. Seen from outside, such a surface hides the faces turned away
/// from the viewer behind the ones turned toward it (a ray from outside enters through a
/// face turned toward it first), so they need not be drawn: the teeth, gums, tongue and
/// eyeballs of the prepared face, about a quarter of its triangles each frame. A pure
/// function of the triangle list, cached by comparing the whole list.
#[derive(Default)]
struct Parts {
    triangles: Vec<[u32; 3]>,
    vertices: usize,
    /// Per triangle and per vertex: the closed part's index (`< closed.len()`), or
    /// `u32::MAX` for open parts and unused vertices.
    tri_part: Vec<u32>,
    vertex_part: Vec<u32>,
    /// One entry per closed part.
    closed: Vec<()>,
}

impl Parts {
    /// [`Parts::of`], through a process-wide cache of the last mesh analysed, so fresh
    /// renderers (one per thread, per call of `render_frames`) do not redo it.
    fn shared(triangles: &[[u32; 3]], vertices: usize) -> std::sync::Arc<Parts> {
        use std::sync::{Arc, Mutex};
        static LAST: Mutex<Option<Arc<Parts>>> = Mutex::new(None);
        let mut last = LAST.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(p) = last.as_ref() {
            if p.vertices == vertices && p.triangles == triangles {
                return Arc::clone(p);
            }
        }
        let p = Arc::new(Parts::of(triangles, vertices));
        *last = Some(Arc::clone(&p));
        p
    }

    fn of(triangles: &[[u32; 3]], vertices: usize) -> Parts {
        // Union-find over vertices.
        let mut parent: Vec<u32> = (0..vertices as u32).collect();
        fn root(parent: &mut [u32], mut x: u32) -> u32 {
            while parent[x as usize] != x {
                let up = parent[parent[x as usize] as usize];
                parent[x as usize] = up;
                x = up;
            }
            x
        }
        for t in triangles {
            let a = root(&mut parent, t[0]);
            for &v in &t[1..] {
                let b = root(&mut parent, v);
                if a != b {
                    parent[b as usize] = a;
                }
            }
        }
        let roots: Vec<u32> = (0..vertices as u32).map(|v| root(&mut parent, v)).collect();
        // Directed edges, sorted: closed and consistent iff each appears once and its
        // reverse once.
        let mut edges: Vec<u64> = triangles
            .iter()
            .flat_map(|t| (0..3).map(move |k| (t[k] as u64) << 32 | t[(k + 1) % 3] as u64))
            .collect();
        edges.sort_unstable();
        let count = |e: u64| {
            let lo = edges.partition_point(|&x| x < e);
            edges[lo..].iter().take_while(|&&x| x == e).count()
        };
        let mut open = vec![false; vertices];
        for t in triangles {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                let fine = a != b
                    && count((a as u64) << 32 | b as u64) == 1
                    && count((b as u64) << 32 | a as u64) == 1;
                if !fine {
                    open[roots[a as usize] as usize] = true;
                }
            }
        }
        let mut index = vec![u32::MAX; vertices];
        let mut closed = Vec::new();
        let mut used = vec![false; vertices];
        for t in triangles {
            used[roots[t[0] as usize] as usize] = true;
        }
        for r in 0..vertices {
            if used[r] && roots[r] as usize == r && !open[r] {
                index[r] = closed.len() as u32;
                closed.push(());
            }
        }
        let vertex_part = roots.iter().map(|&r| index[r as usize]).collect();
        let tri_part = triangles
            .iter()
            .map(|t| index[roots[t[0] as usize] as usize])
            .collect();
        Parts {
            triangles: triangles.to_vec(),
            vertices,
            tri_part,
            vertex_part,
            closed,
        }
    }
}

/// Shading data: the perspective-weighted normal `n0 + nx (x - x0) + ny (y - y0)`
/// (unnormalised) and the look.
#[derive(Clone, Copy)]
struct STri {
    n0: Vec3A,
    nx: Vec3A,
    ny: Vec3A,
    x0: f32,
    y0: f32,
    look: u8,
}

/// What the edge test compares: the source triangle's mesh vertices and the look.
#[derive(Clone, Copy)]
struct Topo {
    v: [u32; 3],
    look: u8,
}

impl Topo {
    /// Same look and at least one mesh vertex in common: the surface runs on smoothly.
    #[inline]
    fn continuous(&self, o: &Topo) -> bool {
        let [a, b, c] = self.v;
        let [x, y, z] = o.v;
        self.look == o.look
            && ((a == x)
                | (a == y)
                | (a == z)
                | (b == x)
                | (b == y)
                | (b == z)
                | (c == x)
                | (c == y)
                | (c == z))
    }
}

/// Shading inputs and outputs as flat arrays (structure of arrays) so the lighting loop
/// vectorises: the unnormalised normal and the look's constants in, linear RGB and the
/// sRGB table indices out. Used indexed by column for a row's pixels, and packed for
/// the sample groups of its flagged pixels.
#[derive(Default)]
struct Lanes {
    nx: Vec<f32>,
    ny: Vec<f32>,
    nz: Vec<f32>,
    br: Vec<f32>,
    bg: Vec<f32>,
    bb: Vec<f32>,
    spec: Vec<f32>,
    shin: Vec<f32>,
    lit: Vec<f32>,
    or: Vec<f32>,
    og: Vec<f32>,
    ob: Vec<f32>,
    ir: Vec<u32>,
    ig: Vec<u32>,
    ib: Vec<u32>,
}

/// Lanes `0..len` of every input array (all exactly `len` long).
struct LaneInputs<'a> {
    len: usize,
    nx: &'a mut [f32],
    ny: &'a mut [f32],
    nz: &'a mut [f32],
    br: &'a mut [f32],
    bg: &'a mut [f32],
    bb: &'a mut [f32],
    spec: &'a mut [f32],
    shin: &'a mut [f32],
    lit: &'a mut [f32],
}

impl LaneInputs<'_> {
    #[inline(always)]
    fn set(&mut self, i: usize, n: Vec3A, m: &Prepared) {
        assert!(i < self.len, "lane out of range");
        // SAFETY: every array is exactly `len` long (built by `Lanes::slices`), and
        // i < len was checked once for all nine.
        unsafe {
            *self.nx.get_unchecked_mut(i) = n.x;
            *self.ny.get_unchecked_mut(i) = n.y;
            *self.nz.get_unchecked_mut(i) = n.z;
            *self.br.get_unchecked_mut(i) = m.base.x;
            *self.bg.get_unchecked_mut(i) = m.base.y;
            *self.bb.get_unchecked_mut(i) = m.base.z;
            *self.spec.get_unchecked_mut(i) = m.specular;
            *self.shin.get_unchecked_mut(i) = m.shininess;
            *self.lit.get_unchecked_mut(i) = m.lighting;
        }
    }
}

impl Lanes {
    /// Make room for `n` lanes.
    fn reserve(&mut self, n: usize) {
        if self.nx.len() >= n {
            return;
        }
        let n = n.next_power_of_two();
        for v in [
            &mut self.nx,
            &mut self.ny,
            &mut self.nz,
            &mut self.br,
            &mut self.bg,
            &mut self.bb,
            &mut self.spec,
            &mut self.shin,
            &mut self.lit,
            &mut self.or,
            &mut self.og,
            &mut self.ob,
        ] {
            v.resize(n, 0.0);
        }
        for v in [&mut self.ir, &mut self.ig, &mut self.ib] {
            v.resize(n, 0);
        }
    }

    /// The input arrays, for writing lanes in a loop without reloading the vectors.
    fn slices(&mut self, n: usize) -> LaneInputs<'_> {
        LaneInputs {
            len: n,
            nx: &mut self.nx[..n],
            ny: &mut self.ny[..n],
            nz: &mut self.nz[..n],
            br: &mut self.br[..n],
            bg: &mut self.bg[..n],
            bb: &mut self.bb[..n],
            spec: &mut self.spec[..n],
            shin: &mut self.shin[..n],
            lit: &mut self.lit[..n],
        }
    }

    /// Light lanes `lo..hi` into `or`, `og`, `ob`, and with `index` also their sRGB
    /// table indices.
    fn shade(&mut self, lo: usize, hi: usize, index: bool) {
        // Whole blocks of eight: the extra lanes hold stale but finite data, never read.
        let hi = lo + (hi - lo).div_ceil(8) * 8;
        self.reserve(hi);
        #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
        {
            if simd_avx2() {
                // SAFETY: the CPU has AVX2 (checked by `simd_avx2`).
                unsafe { self.shade_avx2(lo, hi, index) };
                return;
            }
        }
        self.shade_impl(lo, hi, index);
    }

    #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
    #[target_feature(enable = "avx2")]
    unsafe fn shade_avx2(&mut self, lo: usize, hi: usize, index: bool) {
        self.shade_impl(lo, hi, index);
    }

    #[inline(always)]
    fn shade_impl(&mut self, lo: usize, hi: usize, index: bool) {
        let r = lo..hi;
        light(
            [
                &self.nx[r.clone()],
                &self.ny[r.clone()],
                &self.nz[r.clone()],
            ],
            [
                &self.br[r.clone()],
                &self.bg[r.clone()],
                &self.bb[r.clone()],
            ],
            [
                &self.spec[r.clone()],
                &self.shin[r.clone()],
                &self.lit[r.clone()],
            ],
            [
                &mut self.or[r.clone()],
                &mut self.og[r.clone()],
                &mut self.ob[r.clone()],
            ],
        );
        if index {
            for (o, i) in [
                (&self.or[r.clone()], &mut self.ir[r.clone()]),
                (&self.og[r.clone()], &mut self.ig[r.clone()]),
                (&self.ob[r.clone()], &mut self.ib[r.clone()]),
            ] {
                for (o, i) in o.iter().zip(i.iter_mut()) {
                    *i = Encoder::index(*o);
                }
            }
        }
    }
}

/// Vector paths may be used (AVX2 present and not switched off for a test).
#[inline]
fn simd_avx2() -> bool {
    #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
    {
        !PORTABLE_ONLY.load(std::sync::atomic::Ordering::Relaxed)
            && std::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(any(target_arch = "x86", target_arch = "x86_64")))]
    {
        false
    }
}

/// Tests switch the vector paths off to check that both give the same bytes.
pub(crate) static PORTABLE_ONLY: std::sync::atomic::AtomicBool =
    std::sync::atomic::AtomicBool::new(false);

/// Blinn-Phong of [`shade::shade`] over flat arrays (unnormalised normals, base colours,
/// specular strength, shininess and lighting weight in; linear RGB out), branch-free so
/// it vectorises: the same lights, hemispherical ambient, Schlick highlights and lighting
/// blend; a zero normal counts as facing the viewer. Each lane is plain IEEE single
/// precision without fused multiply-add, so every vector width gives the same bits.
#[inline(always)]
fn light(n: [&[f32]; 3], base: [&[f32]; 3], m: [&[f32]; 3], out: [&mut [f32]; 3]) {
    let lights = shade::lights();
    let halves = shade::half_vectors(&lights, shade::VIEWER);
    let (l1, l2) = (lights[0].dir, lights[1].dir);
    let (c1, c2) = (lights[0].color, lights[1].color);
    let (h1, h2) = (halves[0], halves[1]);
    let ag = shade::AMBIENT_GROUND;
    let asky = shade::AMBIENT_SKY - shade::AMBIENT_GROUND;
    let [nx, ny, nz] = n;
    let [br, bg, bb] = base;
    let [sp, sh, lt] = m;
    let [or, og, ob] = out;
    let len = nx.len();
    let (ny, nz, br, bg, bb) = (&ny[..len], &nz[..len], &br[..len], &bg[..len], &bb[..len]);
    let (sp, sh, lt) = (&sp[..len], &sh[..len], &lt[..len]);
    let (or, og, ob) = (&mut or[..len], &mut og[..len], &mut ob[..len]);
    for i in 0..len {
        let (x, y, z) = (nx[i], ny[i], nz[i]);
        let l2n = x * x + y * y + z * z;
        let ok = l2n > 1e-30 && l2n < f32::INFINITY;
        let inv = 1.0 / l2n.sqrt();
        let (x, y, z) = if ok {
            (x * inv, y * inv, z * inv)
        } else {
            (0.0, 0.0, 1.0)
        };
        let amb = ag + asky * (0.5 + 0.5 * y);
        let ndl1 = x * l1.x + y * l1.y + z * l1.z;
        let ndl2 = x * l2.x + y * l2.y + z * l2.z;
        let d1 = ndl1.max(0.0);
        let d2 = ndl2.max(0.0);
        let ndh1 = (x * h1.x + y * h1.y + z * h1.z).max(0.0);
        let ndh2 = (x * h2.x + y * h2.y + z * h2.z).max(0.0);
        // Schlick's x / (n - n x + x) for both lights through one division.
        let s = sh[i];
        let q1 = s - s * ndh1 + ndh1;
        let q2 = s - s * ndh2 + ndh2;
        let rq = sp[i] / (q1 * q2);
        let s1 = if ndl1 > 0.0 { ndh1 * q2 * rq } else { 0.0 };
        let s2 = if ndl2 > 0.0 { ndh2 * q1 * rq } else { 0.0 };
        let k = lt[i];
        let kb = 1.0 - k;
        let dr = amb + c1.x * d1 + c2.x * d2;
        let dg = amb + c1.y * d1 + c2.y * d2;
        let db = amb + c1.z * d1 + c2.z * d2;
        let sr = c1.x * s1 + c2.x * s2;
        let sg = c1.y * s1 + c2.y * s2;
        let sb = c1.z * s1 + c2.z * s2;
        or[i] = br[i] * kb + (br[i] * dr + sr) * k;
        og[i] = bg[i] * kb + (bg[i] * dg + sg) * k;
        ob[i] = bb[i] * kb + (bb[i] * db + sb) * k;
    }
}

fn encoder() -> &'static Encoder {
    static ENC: OnceLock<Encoder> = OnceLock::new();
    ENC.get_or_init(Encoder::new)
}

/// A flagged pixel of the current row: its column, its sample groups (lanes
/// `first..first + count` of the packed requests) and the background's weight.
#[derive(Clone, Copy)]
struct Composite {
    x: u32,
    first: u32,
    count: u32,
    bg: f32,
}

/// The band being drawn: output rows `y0..y1`, visibility rows `ry0..ry1` (one more
/// above and below where the image has them), and the columns `x0..x1` that any of its
/// triangles may touch, widened by one (everything else is background).
#[derive(Clone, Copy)]
struct Band {
    b: usize,
    y0: u32,
    y1: u32,
    ry0: u32,
    ry1: u32,
    x0: usize,
    x1: usize,
    w: usize,
    s: u32,
}

/// Reusable buffers for rendering frame after frame without allocating. `Renderer` is
/// `Send`: each thread of a pool can own one (see [`crate::render_frames`]).
///
/// The output is a function of the inputs only: any renderer, fresh or reused, on any
/// thread, gives the same bytes as [`crate::render`].
#[derive(Default)]
pub struct Renderer {
    verts: Vec<PVert>,
    rtris: Vec<RTri>,
    stris: Vec<STri>,
    topo: Vec<Topo>,
    bins: Vec<Vec<u32>>,
    /// Per band, the inclusive pixel columns its triangles may touch.
    band_x: Vec<(i32, i32)>,
    /// Band visibility at pixel centres: `BAND_ROWS + 2` rows of `w`.
    ids: Vec<u32>,
    depth: Vec<f32>,
    /// Flag bits of the band's own rows, `words` u64 per row.
    flags: Vec<u64>,
    words: usize,
    /// Sample slot of each flagged pixel (read only where flagged).
    slot: Vec<u32>,
    sub_ids: Vec<u32>,
    sub_depth: Vec<f32>,
    sub_off: Vec<i64>,
    sub_doff: Vec<f32>,
    /// The row's pixels, by column.
    row: Lanes,
    /// What each column of the row is: `KIND_*`.
    kind: Vec<u8>,
    /// The sample groups of the row's flagged pixels, packed, and their weights.
    comp: Lanes,
    comp_w: Vec<f32>,
    comps: Vec<Composite>,
    slot_min: Vec<f32>,
    across: Vec<u64>,
    down: Vec<u64>,
    /// 8 x 8 tiles of the band holding a flagged pixel.
    tiles: Vec<u64>,
    groups: Vec<(u32, u32, f32, f32)>,
    bg_row: Vec<u8>,
    focal_px: f32,
    /// The mesh's closed parts (recomputed when the triangle list changes).
    parts: std::sync::Arc<Parts>,
    part_volume: Vec<f32>,
    part_max_z: Vec<f32>,
    part_cull: Vec<Cull>,
    /// Per closed part: its pixel box this frame, the 1/depth of its nearest vertex, and
    /// (per band) whether every pixel centre in its box is already nearer.
    part_box: Vec<[i32; 4]>,
    part_near: Vec<f32>,
    part_hidden: Vec<u8>,
    flagged: usize,
    stage: [f64; 7],
}

impl Renderer {
    pub fn new() -> Renderer {
        Renderer::default()
    }

    /// How many pixels of the last frame took extra coverage samples (were found on a
    /// discontinuity).
    pub fn edge_pixels(&self) -> usize {
        self.flagged
    }

    /// Where the last frame's time went, in milliseconds: vertices (camera space,
    /// normals, projection), triangle set-up, binning, visibility at pixel centres, edge
    /// detection, coverage samples in edge pixels, shading and writing.
    pub fn last_stage_ms(&self) -> [(&'static str, f64); 7] {
        let names = [
            "vertices",
            "setup",
            "bin",
            "visibility",
            "edges",
            "edge samples",
            "shading",
        ];
        std::array::from_fn(|i| (names[i], self.stage[i]))
    }

    /// [`crate::render`] into a new image, reusing this renderer's buffers.
    pub fn render(
        &mut self,
        mesh: &TriMesh,
        positions: &[Vec3],
        camera: &Camera,
        opts: &RenderOptions,
    ) -> image::RgbImage {
        let mut out = vec![0u8; opts.width as usize * opts.height as usize * 3];
        self.render_into(mesh, positions, camera, opts, &mut out);
        image::RgbImage::from_raw(opts.width, opts.height, out).expect("buffer sized to image")
    }

    /// Draw into `out`: RGB8, row-major, `width * height * 3` bytes, every byte written
    /// (e.g. a frame buffer piped to a video encoder). Same contract and output as
    /// [`crate::render`].
    ///
    /// # Panics
    /// If `out.len() != width * height * 3`, `positions.len() != mesh.positions.len()`,
    /// or a triangle index is out of range.
    pub fn render_into(
        &mut self,
        mesh: &TriMesh,
        positions: &[Vec3],
        camera: &Camera,
        opts: &RenderOptions,
        out: &mut [u8],
    ) {
        assert_eq!(
            positions.len(),
            mesh.positions.len(),
            "render: positions must have one entry per mesh vertex"
        );
        let (w, h) = (opts.width, opts.height);
        assert_eq!(
            out.len(),
            w as usize * h as usize * 3,
            "render_into: out must hold width * height * 3 bytes"
        );
        if w == 0 || h == 0 {
            return;
        }
        let s = opts.supersample.clamp(1, MAX_SUPERSAMPLE);
        if self.parts.triangles != mesh.triangles || self.parts.vertices != positions.len() {
            self.parts = Parts::shared(&mesh.triangles, positions.len());
        }
        self.stage = [0.0; 7];
        let mut clock = std::time::Instant::now();
        let mut lap = |st: &mut [f64; 7], k: usize| {
            let now = std::time::Instant::now();
            st[k] += (now - clock).as_secs_f64() * 1e3;
            clock = now;
        };
        self.project(positions, &mesh.triangles, camera, w, h, s);
        lap(&mut self.stage, 0);
        self.setup(mesh, w, h, s);
        lap(&mut self.stage, 1);
        self.bin(h);
        lap(&mut self.stage, 2);

        let looks = Material::ALL.map(|m| Prepared::from_look(&opts.palette.look(m)));
        let bg_lin = Vec3::from(opts.background.map(shade::srgb_to_linear));
        self.bg_row.clear();
        for _ in 0..w {
            self.bg_row.extend_from_slice(&opts.background);
        }
        let wu = w as usize;
        self.words = wu.div_ceil(64);
        let rows = BAND_ROWS as usize;
        // Eight more for the vector spans reading past a row's end.
        self.ids.resize(wu * (rows + 2) + 8, NONE);
        self.depth.resize(wu * (rows + 2) + 8, 0.0);
        self.flags.resize(self.words * rows, 0);
        self.slot.resize(wu * rows, 0);
        self.flagged = 0;
        let row_bytes = wu * 3;
        for b in 0..self.bins.len() {
            let y0 = b as u32 * BAND_ROWS;
            let y1 = (y0 + BAND_ROWS).min(h);
            let band_out = &mut out[y0 as usize * row_bytes..y1 as usize * row_bytes];
            if self.bins[b].is_empty() {
                for row in band_out.chunks_exact_mut(row_bytes) {
                    row.copy_from_slice(&self.bg_row);
                }
                continue;
            }
            let (bx0, bx1) = self.band_x[b];
            let band = Band {
                b,
                y0,
                y1,
                ry0: y0.saturating_sub(1),
                ry1: (y1 + 1).min(h),
                x0: (bx0 - 1).max(0) as usize,
                x1: ((bx1 + 2) as usize).min(wu),
                w: wu,
                s,
            };
            self.raster_band(&band);
            lap(&mut self.stage, 3);
            let n_flagged = if s > 1 { self.flag_band(&band) } else { 0 };
            lap(&mut self.stage, 4);
            if n_flagged > 0 {
                self.flagged += n_flagged;
                self.subsample_band(&band, n_flagged);
            }
            lap(&mut self.stage, 5);
            self.shade_band(&band, &looks, bg_lin, band_out);
            lap(&mut self.stage, 6);
        }
    }

    #[inline(never)]
    fn project(
        &mut self,
        positions: &[Vec3],
        triangles: &[[u32; 3]],
        camera: &Camera,
        w: u32,
        h: u32,
        s: u32,
    ) {
        let basis = camera.basis();
        let eye = camera.eye;
        let near = -Camera::NEAR_CM;
        let (cx, cy) = (w as f32 * 0.5, h as f32 * 0.5);
        let f = camera.focal() * h as f32 * 0.5;
        self.focal_px = f;
        let guard = GUARD_SAMPLES / s as f32;
        self.verts.clear();
        self.verts.extend(positions.iter().map(|&q| {
            let q = q - eye;
            let p = Vec3::new(q.dot(basis.right), q.dot(basis.up), q.dot(basis.back));
            PVert {
                p,
                front: p.z <= near,
                ..PVert::default()
            }
        }));
        // Vertex normals: area-weighted face normals, in camera space directly; and six
        // times the signed volume of each closed part (a . ((b - a) x (c - a)) summed).
        let parts = &self.parts;
        let closed = parts.closed.len();
        self.part_volume.clear();
        self.part_volume.resize(closed, 0.0);
        for (t, tri) in triangles.iter().enumerate() {
            let [a, b, c] = tri.map(|i| self.verts[i as usize].p);
            let fnorm = (b - a).cross(c - a);
            for &i in tri {
                self.verts[i as usize].n += fnorm;
            }
            let part = parts.tri_part[t] as usize;
            if part < closed {
                self.part_volume[part] += a.dot(fnorm);
            }
        }
        // A closed part entirely in front of the near plane (so the eye is outside it)
        // shows only the faces turned outward: the others are hidden behind them.
        self.part_max_z.clear();
        self.part_max_z.resize(closed, f32::NEG_INFINITY);
        for (v, &part) in self.verts.iter().zip(&parts.vertex_part) {
            if (part as usize) < closed {
                let z = &mut self.part_max_z[part as usize];
                *z = z.max(v.p.z);
            }
        }
        self.part_near.clear();
        self.part_near.extend(self.part_max_z.iter().map(|&z| {
            if z < 0.0 {
                -1.0 / z
            } else {
                f32::INFINITY
            }
        }));
        self.part_cull.clear();
        self.part_cull
            .extend(
                self.part_volume
                    .iter()
                    .zip(&self.part_max_z)
                    .map(|(&vol, &z)| match () {
                        _ if z > near => Cull::None,
                        _ if vol > 0.0 => Cull::Back,
                        _ if vol < 0.0 => Cull::Front,
                        _ => Cull::None,
                    }),
            );
        for v in &mut self.verts {
            v.n = v.n.normalize_or_zero();
            if v.front {
                let iz = 1.0 / -v.p.z;
                let x = cx + v.p.x * iz * f;
                let y = cy - v.p.y * iz * f;
                if x.abs() < guard && y.abs() < guard && iz.is_finite() {
                    v.fx = snap(x);
                    v.fy = snap(y);
                    v.invz = iz;
                    v.ok = true;
                }
            }
        }
    }

    #[inline(never)]
    fn setup(&mut self, mesh: &TriMesh, w: u32, h: u32, s: u32) {
        self.rtris.clear();
        self.stris.clear();
        self.topo.clear();
        let closed = self.parts.closed.len();
        let Renderer {
            verts,
            rtris,
            stris,
            topo,
            parts,
            part_cull,
            part_box,
            focal_px,
            ..
        } = self;
        part_box.clear();
        part_box.resize(closed, [i32::MAX, i32::MIN, i32::MAX, i32::MIN]);
        let mut sink = Sink {
            rtris,
            stris,
            topo,
            boxes: part_box,
        };
        for (t, tri) in mesh.triangles.iter().enumerate() {
            let v = tri.map(|i| &verts[i as usize]);
            let mat = mesh.materials.get(t).copied().unwrap_or(Material::Skin) as u8;
            if v[0].front && v[1].front && v[2].front {
                if v[0].ok && v[1].ok && v[2].ok {
                    let part = parts.tri_part[t] as usize;
                    let cull = if part < closed {
                        part_cull[part]
                    } else {
                        Cull::None
                    };
                    // Parts seen from outside are also tested for occlusion by band.
                    let group = if cull != Cull::None {
                        part as u32
                    } else {
                        NONE
                    };
                    push_tri(&mut sink, v, *tri, mat, w, h, cull, group);
                }
                continue;
            }
            if !(v[0].front || v[1].front || v[2].front) {
                continue;
            }
            clip(&mut sink, v.map(|p| *p), *tri, mat, (w, h, s, *focal_px));
        }
        // A spare entry the shading loop reads for background pixels (never shown).
        self.stris.push(STri {
            n0: Vec3A::Z,
            nx: Vec3A::ZERO,
            ny: Vec3A::ZERO,
            x0: 0.0,
            y0: 0.0,
            look: 0,
        });
    }

    /// For each band, the triangles whose pixel box meets its rows or the row above or
    /// below, in submission order, and the columns they span.
    #[inline(never)]
    fn bin(&mut self, h: u32) {
        let nb = h.div_ceil(BAND_ROWS) as usize;
        self.bins.resize_with(nb, Vec::new);
        self.bins.truncate(nb);
        for b in &mut self.bins {
            b.clear();
        }
        self.band_x.clear();
        self.band_x.resize(nb, (i32::MAX, i32::MIN));
        let r = BAND_ROWS as i32;
        for (id, t) in self.rtris.iter().enumerate() {
            let lo = ((t.pb[2] - 1).max(0) / r) as usize;
            let hi = (((t.pb[3] + 1) / r) as usize).min(nb - 1);
            for (b, x) in self.bins[lo..=hi].iter_mut().zip(&mut self.band_x[lo..=hi]) {
                b.push(id as u32);
                x.0 = x.0.min(t.pb[0]);
                x.1 = x.1.max(t.pb[1]);
            }
        }
    }

    /// Visibility at pixel centres for the band's visibility rows. A triangle replaces
    /// what is there only when strictly nearer, so ties keep the earlier one.
    #[inline(never)]
    fn raster_band(&mut self, band: &Band) {
        #[cfg(target_arch = "x86_64")]
        if simd_avx2() {
            // SAFETY: the CPU has AVX2.
            unsafe { self.raster_band_avx2(band) };
            return;
        }
        self.raster_band_impl(band, false);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn raster_band_avx2(&mut self, band: &Band) {
        self.raster_band_impl(band, true);
    }

    #[inline(always)]
    fn raster_band_impl(&mut self, band: &Band, avx2: bool) {
        let (wu, ry0, ry1) = (band.w, band.ry0 as i64, band.ry1 as i64);
        for r in 0..(band.ry1 - band.ry0) as usize {
            self.ids[r * wu + band.x0..r * wu + band.x1].fill(NONE);
            self.depth[r * wu + band.x0..r * wu + band.x1].fill(0.0);
        }
        let ids = &mut self.ids[..];
        let depth = &mut self.depth[..];
        let bin = &self.bins[band.b];
        let rtris = &self.rtris;
        // First everything but the closed parts; then each closed part whose nearest
        // vertex is farther than every pixel centre in its box (in these rows) is hidden
        // here and skipped, the others drawn. (Only the order of equal depths changes.)
        for &id in bin {
            let t = &rtris[id as usize];
            if t.part == NONE {
                raster_tri(ids, depth, t, id, wu, ry0, ry1, avx2);
            }
        }
        let hidden = &mut self.part_hidden;
        hidden.clear();
        hidden.resize(self.part_near.len(), UNTESTED);
        for &id in bin {
            let t = &rtris[id as usize];
            if t.part == NONE {
                continue;
            }
            let p = t.part as usize;
            if hidden[p] == UNTESTED {
                let b = self.part_box[p];
                let (r0, r1) = (b[2].max(ry0 as i32), b[3].min(ry1 as i32 - 1));
                let near = self.part_near[p];
                // (Columns outside the band's extent hold another band's data: a box
                // reaching there counts as not covered.)
                let covered = r0 <= r1
                    && b[0] as usize >= band.x0
                    && (b[1] as usize) < band.x1
                    && (r0..=r1).all(|y| {
                        let row = &depth[(y as i64 - ry0) as usize * wu..][..wu];
                        row[b[0] as usize..=b[1] as usize].iter().all(|&d| d > near)
                    });
                hidden[p] = if covered { HIDDEN } else { SHOWN };
            }
            if hidden[p] == SHOWN {
                raster_tri(ids, depth, t, id, wu, ry0, ry1, avx2);
            }
        }
    }
    /// Flag the pixels of the band's rows that take part in a discontinuous neighbour
    /// pair (across or down), or whose corner a discontinuity may cut (below); returns
    /// how many, with sample slots assigned.
    #[inline(never)]
    fn flag_band(&mut self, band: &Band) -> usize {
        let (wu, words) = (band.w, self.words);
        let (y0, y1, ry0, ry1) = (band.y0, band.y1, band.ry0, band.ry1);
        let (x0, x1) = (band.x0, band.x1);
        let vrows = (ry1 - ry0) as usize;
        // Pair bits, one row of words per visibility row: `across[r]` bit x: pixels x and
        // x + 1 of row r differ; `down[r]` bit x: pixel x of rows r and r + 1 differ.
        let across = &mut self.across;
        let down = &mut self.down;
        across.clear();
        across.resize(words * vrows, 0);
        down.clear();
        down.resize(words * vrows, 0);
        let topo = &self.topo;
        let disc = |a: u32, b: u32| -> bool {
            a == NONE || b == NONE || !topo[a as usize].continuous(&topo[b as usize])
        };
        let ids = &self.ids;
        let row_of = |r: usize| &ids[r * wu..][..wu];
        let avx2 = simd_avx2();
        // For each 64-column word, the columns where the ids differ (a bit mask), then
        // the continuity test on those only.
        let test = |a: &[u32], b: &[u32], bits: &mut [u64], lo: usize, hi: usize| {
            let mut c = lo - lo % 64;
            while c < hi {
                let n = (hi - c).min(64);
                let mut m = differ(&a[c..c + n], &b[c..c + n], avx2);
                if c < lo {
                    m &= u64::MAX << (lo - c);
                }
                while m != 0 {
                    let x = c + m.trailing_zeros() as usize;
                    m &= m - 1;
                    if disc(a[x], b[x]) {
                        bits[x / 64] |= 1u64 << (x % 64);
                    }
                }
                c += 64;
            }
        };
        for r in 0..vrows {
            let row = row_of(r);
            test(
                &row[..wu - 1],
                &row[1..],
                &mut across[r * words..][..words],
                x0,
                x1 - 1,
            );
            if r + 1 < vrows {
                test(row, row_of(r + 1), &mut down[r * words..][..words], x0, x1);
            }
        }
        // A pixel is flagged when a pair it belongs to differs, or when the diagonal
        // neighbour differs from both side neighbours next to it (the discontinuity may
        // cut this pixel's corner without separating its centre from any side
        // neighbour's).
        let rows = (y1 - y0) as usize;
        let flags = &mut self.flags[..words * rows];
        let get = |m: &[u64], r: usize, k: usize| m[r * words + k];
        // Bit x of the result is bit x + 1 (`next`) or x - 1 (`prev`) of row r.
        let next = |m: &[u64], r: usize, k: usize| {
            (get(m, r, k) >> 1)
                | if k + 1 < words {
                    get(m, r, k + 1) << 63
                } else {
                    0
                }
        };
        let prev = |m: &[u64], r: usize, k: usize| {
            (get(m, r, k) << 1) | if k > 0 { get(m, r, k - 1) >> 63 } else { 0 }
        };
        for lr in 0..rows {
            let r = (y0 - ry0) as usize + lr;
            for k in 0..words {
                let mut f = get(across, r, k) | prev(across, r, k);
                if r + 1 < vrows {
                    f |= get(down, r, k);
                    f |= (next(down, r, k) & get(across, r + 1, k))
                        | (prev(down, r, k) & prev(across, r + 1, k));
                }
                if r > 0 {
                    f |= get(down, r - 1, k);
                    f |= (next(down, r - 1, k) & get(across, r - 1, k))
                        | (prev(down, r - 1, k) & prev(across, r - 1, k));
                }
                flags[lr * words + k] = f;
            }
        }
        let mut count = 0usize;
        for (r, fr) in flags.chunks_exact(words).enumerate() {
            let slots = &mut self.slot[r * wu..][..wu];
            for (k, &word) in fr.iter().enumerate() {
                let mut bits = word;
                while bits != 0 {
                    let x = k * 64 + bits.trailing_zeros() as usize;
                    bits &= bits - 1;
                    slots[x] = count as u32;
                    count += 1;
                }
            }
        }
        count
    }

    /// `s x s` coverage samples in each of the band's `count` flagged pixels, from all of
    /// its triangles: the same edge functions on the fine grid, so a sample on an edge
    /// shared by two triangles still belongs to exactly one.
    #[inline(never)]
    fn subsample_band(&mut self, band: &Band, count: usize) {
        let s = band.s as usize;
        let s2 = s * s;
        let (y0, y1, wu, words) = (band.y0, band.y1, band.w, self.words);
        self.sub_ids.clear();
        self.sub_ids.resize(count * s2, NONE);
        self.sub_depth.clear();
        self.sub_depth.resize(count * s2, 0.0);
        self.sub_off.resize(3 * s2, 0);
        self.slot_min.clear();
        self.slot_min.resize(count, 0.0);
        self.sub_doff.resize(s2, 0.0);
        let Renderer {
            bins,
            rtris,
            flags,
            slot,
            sub_ids,
            sub_depth,
            sub_off,
            sub_doff,
            slot_min,
            tiles,
            part_hidden,
            ..
        } = self;
        let flags = &flags[..words * (y1 - y0) as usize];
        // Which 8 x 8 tiles of the band hold a flagged pixel: rows of `tile_words` u64.
        let tile_words = wu.div_ceil(8).div_ceil(64);
        let tile_rows = (y1 - y0).div_ceil(8) as usize;
        tiles.clear();
        tiles.resize(tile_words * tile_rows, 0);
        for (r, fr) in flags.chunks_exact(words).enumerate() {
            for (wi, &word) in fr.iter().enumerate() {
                let mut bits = word;
                while bits != 0 {
                    let tx = (wi * 64 + bits.trailing_zeros() as usize) / 8;
                    bits &= !(0xffu64 << ((tx * 8) % 64));
                    tiles[(r / 8) * tile_words + tx / 64] |= 1u64 << (tx % 64);
                }
            }
        }
        let offs: [f32; 16] = std::array::from_fn(|i| (i as f32 + 0.5) / s as f32);
        let ss = (s * s) as i64;
        let bits_in = |row: &[u64], lo: usize, hi: usize| -> u64 {
            // OR of the bits lo..=hi of a bit row, as one word (non-zero if any is set).
            let (w_lo, w_hi) = (lo / 64, hi / 64);
            let mut any = 0u64;
            for (wi, &word) in row.iter().enumerate().take(w_hi + 1).skip(w_lo) {
                let mut bits = word;
                if wi == w_lo {
                    bits &= u64::MAX << (lo % 64);
                }
                if wi == w_hi && hi % 64 != 63 {
                    bits &= (1u64 << (hi % 64 + 1)) - 1;
                }
                any |= bits;
            }
            any
        };
        for &id in &bins[band.b] {
            let t = &rtris[id as usize];
            let y_lo = t.pb[2].max(y0 as i32);
            let y_hi = t.pb[3].min(y1 as i32 - 1);
            if y_lo > y_hi || (t.part != NONE && part_hidden[t.part as usize] == HIDDEN) {
                continue;
            }
            let (x_lo, x_hi) = (t.pb[0] as usize, t.pb[1] as usize);
            // Small boxes (most): read their flag bits directly; larger ones ask the tiles.
            let any = if x_hi - x_lo < 64 && y_hi - y_lo < 8 {
                let mut any = 0u64;
                for py in y_lo..y_hi + 1 {
                    let lr = (py as u32 - y0) as usize;
                    any |= window(&flags[lr * words..][..words], x_lo, x_hi);
                }
                any
            } else {
                let (ty_lo, ty_hi) = (
                    (y_lo as u32 - y0) as usize / 8,
                    (y_hi as u32 - y0) as usize / 8,
                );
                let mut any = 0u64;
                for ty in ty_lo..ty_hi + 1 {
                    any |= bits_in(&tiles[ty * tile_words..][..tile_words], x_lo / 8, x_hi / 8);
                }
                any
            };
            if any == 0 {
                continue;
            }
            // Columns x_lo..=x_hi in chunks of at most 64, as bit windows of each flag row.
            let mut prepared = false;
            let (ex, ey, ax, ay, omax) = edge_setup(t, s);
            for py in y_lo..y_hi + 1 {
                let lr = (py as u32 - y0) as usize;
                let fr = &flags[lr * words..][..words];
                let mut c0 = x_lo;
                while c0 <= x_hi {
                    let c1 = (c0 + 63).min(x_hi);
                    // Bit i is column lo + i.
                    let mut bits = window(fr, c0, c1);
                    let lo = c0;
                    c0 = c1 + 1;
                    if bits == 0 {
                        continue;
                    }
                    while bits != 0 {
                        let px = lo + bits.trailing_zeros() as usize;
                        bits &= bits - 1;
                        // Edge functions at the pixel's top-left corner (pixel fixed point),
                        // scaled to the fine grid; the largest sample offset says whether
                        // any sample of the pixel can be inside.
                        let (cx, cy) = (px as i64 * ONE, py as i64 * ONE);
                        let ec: [i64; 3] = std::array::from_fn(|k| {
                            (ex[k] * (cy - ay[k]) - ey[k] * (cx - ax[k])) * ss
                        });
                        let outside =
                            ((ec[0] + omax[0]) | (ec[1] + omax[1]) | (ec[2] + omax[2])) < 0;
                        let sl = slot[lr * wu + px] as usize;
                        // ... or every sample already nearer than the triangle's nearest
                        // vertex: one branch for both.
                        if outside | (slot_min[sl] > t.zmax) {
                            continue;
                        }
                        if !prepared {
                            prepared = true;
                            prepare_samples(t, s, &offs, sub_off, sub_doff);
                        }
                        let [dx, dy, d0] = t.d;
                        let dc = d0 + dx * (px as f32 - t.x0) + dy * (py as f32 - t.y0);
                        let deps = &mut sub_depth[sl * s2..][..s2];
                        let ids = &mut sub_ids[sl * s2..][..s2];
                        let (off, doff) = (&sub_off[..3 * s2], &sub_doff[..s2]);
                        slot_min[sl] = match s2 {
                            4 => samples::<4>(ec, off, doff, dc, deps, ids, id),
                            9 => samples::<9>(ec, off, doff, dc, deps, ids, id),
                            16 => samples::<16>(ec, off, doff, dc, deps, ids, id),
                            _ => samples_dyn(ec, off, doff, dc, deps, ids, id),
                        };
                    }
                }
            }
        }
    }

    /// Shade and write the band's output rows (`band_out` holds exactly those rows).
    #[inline(never)]
    fn shade_band(
        &mut self,
        band: &Band,
        looks: &[Prepared; 9],
        bg_lin: Vec3,
        band_out: &mut [u8],
    ) {
        let (wu, s, words) = (band.w, band.s as usize, self.words);
        let (x0, x1) = (band.x0, band.x1);
        let s2 = s * s;
        let inv_s2 = 1.0 / s2 as f32;
        let offs: [f32; 16] = std::array::from_fn(|i| (i as f32 + 0.5) / s as f32);
        let enc = encoder();
        // Sixteen entries so a look index masked with 15 needs no bounds check.
        let looks16: [Prepared; 16] = std::array::from_fn(|i| looks[i.min(8)]);
        self.row.reserve(wu);
        self.kind.resize(wu, KIND_BG);
        let Renderer {
            ids,
            flags,
            slot,
            sub_ids,
            stris,
            row,
            kind,
            comp,
            comp_w,
            comps,
            groups,
            bg_row,
            ..
        } = self;
        let stris = &stris[..];
        for r in band.y0..band.y1 {
            let lr = (r - band.y0) as usize;
            let ids = &ids[(r - band.ry0) as usize * wu..][..wu];
            let fr = &flags[lr * words..][..words];
            let out = &mut band_out[lr * wu * 3..][..wu * 3];
            // This row's covered columns (or flagged ones): the rest is background.
            let flagged = |x: usize| s > 1 && (fr[x / 64] >> (x % 64)) & 1 != 0;
            let (mut lo, mut hi) = (x0, x1);
            while lo < hi && ids[lo] == NONE && !flagged(lo) {
                lo += 1;
            }
            while hi > lo && ids[hi - 1] == NONE && !flagged(hi - 1) {
                hi -= 1;
            }
            let (x0, x1) = (lo, hi);
            out[..x0 * 3].copy_from_slice(&bg_row[..x0 * 3]);
            out[x1 * 3..].copy_from_slice(&bg_row[x1 * 3..]);
            comp_w.clear();
            comps.clear();
            let yc = r as f32 + 0.5;
            let mut nc = 0usize;
            {
                let mut lanes = row.slices(wu);
                let kind = &mut kind[..wu];
                kind[x0..x1].fill(KIND_BG);
                // Every pixel branch-free (the background reads the spare last entry),
                // then the flagged ones of each 64-column flag word redone from their
                // samples.
                let spare = stris.len() - 1;
                for x in x0..x1 {
                    let id = ids[x];
                    let t = &stris[(id as usize).min(spare)];
                    let m = &looks16[t.look as usize & 15];
                    lanes.set(x, normal_at(t, x as f32 + 0.5, yc), m);
                    kind[x] = if id != NONE { KIND_DIRECT } else { KIND_BG };
                }
                let row_flags: usize = fr.iter().map(|w| w.count_ones() as usize).sum();
                comp.reserve(row_flags * s2);
                let mut cl = comp.slices(row_flags * s2);
                let mut k = if s > 1 { x0 / 64 } else { words };
                while k < words && k * 64 < x1 {
                    let mut word = fr[k];
                    k += 1;
                    while word != 0 {
                        let x = (k - 1) * 64 + word.trailing_zeros() as usize;
                        word &= word - 1;
                        kind[x] = KIND_EDGE;
                        let sl = slot[lr * wu + x] as usize;
                        let sub = &sub_ids[sl * s2..][..s2];
                        groups.clear();
                        let mut bg_count = 0u32;
                        for (j, sub_row) in sub.chunks_exact(s).enumerate() {
                            let py = r as f32 + offs[j];
                            for (i, &sid) in sub_row.iter().enumerate() {
                                if sid == NONE {
                                    bg_count += 1;
                                    continue;
                                }
                                let px = x as f32 + offs[i];
                                match groups.iter_mut().find(|g| g.0 == sid) {
                                    Some(g) => {
                                        g.1 += 1;
                                        g.2 += px;
                                        g.3 += py;
                                    }
                                    None => groups.push((sid, 1, px, py)),
                                }
                            }
                        }
                        // Every sample on the centre's triangle: the centre's shading
                        // (already in the row's lanes) is the one at the samples' centroid.
                        if bg_count == 0 && groups.len() == 1 && groups[0].0 == ids[x] {
                            kind[x] = KIND_DIRECT;
                            continue;
                        }
                        comps.push(Composite {
                            x: x as u32,
                            first: nc as u32,
                            count: groups.len() as u32,
                            bg: bg_count as f32 * inv_s2,
                        });
                        for &(gid, n, sx, sy) in groups.iter() {
                            let k = 1.0 / n as f32;
                            let t = &stris[gid as usize];
                            cl.set(nc, normal_at(t, sx * k, sy * k), &looks[t.look as usize]);
                            comp_w.push(n as f32 * inv_s2);
                            nc += 1;
                        }
                    }
                }
            }
            row.shade(x0, x1, true);
            let table = enc.table();
            let (ir, ig, ib) = (&row.ir[..wu], &row.ig[..wu], &row.ib[..wu]);
            let kind = &kind[..wu];
            // Branch-free: flagged pixels are overwritten below, and the lanes of
            // background pixels hold valid (unused) indices.
            let bgc = [bg_row[0], bg_row[1], bg_row[2]];
            let mask = shade::TABLE_LEN - 1;
            let pixels = out[x0 * 3..x1 * 3].chunks_exact_mut(3);
            let lanes = kind[x0..x1]
                .iter()
                .zip(&ir[x0..x1])
                .zip(&ig[x0..x1])
                .zip(&ib[x0..x1]);
            for (o, (((&k, &r), &g), &b)) in pixels.zip(lanes) {
                let lit = k != KIND_BG;
                let c = [
                    table[r as usize & mask],
                    table[g as usize & mask],
                    table[b as usize & mask],
                ];
                o[0] = if lit { c[0] } else { bgc[0] };
                o[1] = if lit { c[1] } else { bgc[1] };
                o[2] = if lit { c[2] } else { bgc[2] };
            }
            if nc > 0 {
                comp.shade(0, nc, false);
            }
            for p in comps.iter() {
                let mut acc = bg_lin * p.bg;
                let lanes = p.first as usize..(p.first + p.count) as usize;
                for (j, &wt) in lanes.clone().zip(&comp_w[lanes]) {
                    acc += Vec3::new(comp.or[j], comp.og[j], comp.ob[j]) * wt;
                }
                let o = &mut out[p.x as usize * 3..p.x as usize * 3 + 3];
                o[0] = enc.encode(acc.x);
                o[1] = enc.encode(acc.y);
                o[2] = enc.encode(acc.z);
            }
        }
    }
}

const KIND_BG: u8 = 0;
const KIND_DIRECT: u8 = 1;
const KIND_EDGE: u8 = 2;

/// States of `Renderer::part_hidden` for the current band.
const UNTESTED: u8 = 0;
const HIDDEN: u8 = 1;
const SHOWN: u8 = 2;

/// Visibility at the pixel centres of triangle `t` (id `id`) in visibility rows
/// `ry0..ry1` of the band buffers (`wu` wide).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn raster_tri(
    ids: &mut [u32],
    depth: &mut [f32],
    t: &RTri,
    id: u32,
    wu: usize,
    ry0: i64,
    ry1: i64,
    avx2: bool,
) {
    let y_lo = (t.cb[2] as i64).max(ry0);
    let y_hi = (t.cb[3] as i64).min(ry1 - 1);
    let (x_lo, x_hi) = (t.cb[0] as i64, t.cb[1] as i64);
    if y_lo > y_hi || x_lo > x_hi {
        return;
    }
    let (fx, fy) = (t.fx.map(i64::from), t.fy.map(i64::from));
    let mut ex = [0i64; 3];
    let mut ey = [0i64; 3];
    let mut row = [0i64; 3];
    let (sx0, sy0) = (x_lo * ONE + HALF, y_lo * ONE + HALF);
    for k in 0..3 {
        let (a, c) = ((k + 1) % 3, (k + 2) % 3);
        ex[k] = fx[c] - fx[a];
        ey[k] = fy[c] - fy[a];
        // Tie rule: an edge owns the samples exactly on it when it runs down the
        // screen, or exactly horizontally toward -x.
        let owns = ey[k] > 0 || (ey[k] == 0 && ex[k] < 0);
        row[k] = ex[k] * (sy0 - fy[a]) - ey[k] * (sx0 - fx[a]) - (!owns) as i64;
    }
    let [dx, dy, d0] = t.d;
    let xs = x_lo as f32 + 0.5 - t.x0;
    let n = (x_hi - x_lo + 1) as usize;
    // Within a small box the edge functions fit an i32 (|E| < 2 ext (ext + 256),
    // also over the up to 7 lanes a vector span runs past the box).
    let ext = (fx[0].max(fx[1]).max(fx[2]) - fx[0].min(fx[1]).min(fx[2]))
        .max(fy[0].max(fy[1]).max(fy[2]) - fy[0].min(fy[1]).min(fy[2]));
    let small = ext < 16_000 && n <= 64;
    #[cfg(target_arch = "x86_64")]
    if small && avx2 {
        let rows = (y_hi - y_lo + 1) as usize;
        let first = (y_lo - ry0) as usize * wu + x_lo as usize;
        let len = (rows - 1) * wu + n + 7;
        // SAFETY: only called with AVX2 present; the band buffers hold 8 more elements
        // than any row span reaches, so `first + len` is in range (checked by slicing).
        unsafe {
            simd::tri_i32(
                &mut ids[first..first + len],
                &mut depth[first..first + len],
                (wu, rows, n, id),
                row.map(|v| v as i32),
                ey.map(|v| (v * ONE) as i32),
                ex.map(|v| (v * ONE) as i32),
                (d0, dx, dy, xs),
                (y_lo, t.y0),
            )
        };
        return;
    }
    for y in y_lo..y_hi + 1 {
        let base = (y - ry0) as usize * wu + x_lo as usize;
        let dyrow = d0 + dy * ((y as f32 + 0.5) - t.y0);
        if small {
            let e = row.map(|v| v as i32);
            let step = ey.map(|v| (v * ONE) as i32);
            #[cfg(target_arch = "x86_64")]
            if avx2 {
                // SAFETY: only called with AVX2 present; `ids` and `depth` hold 8
                // more elements than any row span reaches.
                unsafe {
                    simd::span_i32(
                        &mut ids[base..base + n + 7],
                        &mut depth[base..base + n + 7],
                        n,
                        id,
                        e,
                        step,
                        (dyrow, dx, xs),
                    )
                };
                for k in 0..3 {
                    row[k] += ex[k] * ONE;
                }
                continue;
            }
            let _ = avx2; // only read on x86_64
            span_i32(
                &mut ids[base..base + n],
                &mut depth[base..base + n],
                id,
                e,
                step,
                (dyrow, dx, xs),
            );
        } else {
            span_i64(
                &mut ids[base..base + n],
                &mut depth[base..base + n],
                id,
                row,
                ey.map(|v| v * ONE),
                (dyrow, dx, xs),
            );
        }
        for k in 0..3 {
            row[k] += ex[k] * ONE;
        }
    }
}

/// Where set-up triangles go.
struct Sink<'a> {
    rtris: &'a mut Vec<RTri>,
    stris: &'a mut Vec<STri>,
    topo: &'a mut Vec<Topo>,
    /// Pixel boxes of the closed parts tested for occlusion.
    boxes: &'a mut Vec<[i32; 4]>,
}

/// Near-plane clipping (Sutherland-Hodgman) of a triangle with a vertex behind it.
#[cold]
fn clip(
    sink: &mut Sink,
    v: [PVert; 3],
    tri: [u32; 3],
    mat: u8,
    (w, h, s, f): (u32, u32, u32, f32),
) {
    let near = -Camera::NEAR_CM;
    let mut poly = [PVert::default(); 4];
    let mut n = 0;
    for k in 0..3 {
        let (a, b) = (v[k], v[(k + 1) % 3]);
        if a.front {
            poly[n] = a;
            n += 1;
        }
        if a.front != b.front {
            let t = (near - a.p.z) / (b.p.z - a.p.z);
            poly[n] = PVert {
                p: a.p.lerp(b.p, t),
                n: a.n.lerp(b.n, t),
                front: true,
                ..PVert::default()
            };
            n += 1;
        }
    }
    // Project the clipped polygon's vertices as `project` does.
    let (cx, cy) = (w as f32 * 0.5, h as f32 * 0.5);
    let guard = GUARD_SAMPLES / s as f32;
    for q in &mut poly[..n] {
        let iz = 1.0 / -q.p.z;
        let x = cx + q.p.x * iz * f;
        let y = cy - q.p.y * iz * f;
        if !(x.abs() < guard && y.abs() < guard && iz.is_finite()) {
            return;
        }
        q.fx = snap(x);
        q.fy = snap(y);
        q.invz = iz;
        q.ok = true;
    }
    for k in 1..n.saturating_sub(1) {
        push_tri(
            sink,
            [&poly[0], &poly[k], &poly[k + 1]],
            tri,
            mat,
            w,
            h,
            Cull::None,
            NONE,
        );
    }
}

#[inline]
#[allow(clippy::too_many_arguments)]
fn push_tri(
    sink: &mut Sink,
    mut v: [&PVert; 3],
    src: [u32; 3],
    mat: u8,
    w: u32,
    h: u32,
    cull: Cull,
    part: u32,
) {
    let area =
        (v[1].fx - v[0].fx) * (v[2].fy - v[0].fy) - (v[1].fy - v[0].fy) * (v[2].fx - v[0].fx);
    if area == 0 {
        return;
    }
    // Screen y points down: counter-clockwise as seen (the front) is a negative area.
    let back = area > 0;
    if (back && cull == Cull::Back) || (!back && cull == Cull::Front) {
        return;
    }
    if !back {
        v.swap(1, 2);
    }
    let fx = [v[0].fx, v[1].fx, v[2].fx];
    let fy = [v[0].fy, v[1].fy, v[2].fy];
    let (x_min, x_max) = (fx[0].min(fx[1]).min(fx[2]), fx[0].max(fx[1]).max(fx[2]));
    let (y_min, y_max) = (fy[0].min(fy[1]).min(fy[2]), fy[0].max(fy[1]).max(fy[2]));
    let pb = [
        x_min.div_euclid(ONE).max(0),
        x_max.div_euclid(ONE).min(w as i64 - 1),
        y_min.div_euclid(ONE).max(0),
        y_max.div_euclid(ONE).min(h as i64 - 1),
    ];
    if pb[0] > pb[1] || pb[2] > pb[3] {
        return;
    }
    let first = |lo: i64| (lo - HALF + ONE - 1).div_euclid(ONE).max(0);
    let last = |hi: i64, size: u32| (hi - HALF).div_euclid(ONE).min(size as i64 - 1);
    let cb = [
        first(x_min) as i32,
        last(x_max, w) as i32,
        first(y_min) as i32,
        last(y_max, h) as i32,
    ];
    let area = area.abs() as f32;
    let px = fx.map(|x| x as f32 / SUB);
    let py = fy.map(|y| y as f32 / SUB);
    let sc = SUB * SUB / area;
    // Barycentric planes of vertices 0 and 1 relative to vertex 0 (l0 = 1, l1 = 0 there).
    let (a0, b0) = (-(py[2] - py[1]) * sc, (px[2] - px[1]) * sc);
    let (a1, b1) = (-(py[0] - py[2]) * sc, (px[0] - px[2]) * sc);
    let iz = [v[0].invz, v[1].invz, v[2].invz];
    let d = [
        a0 * iz[0] + a1 * iz[1] - (a0 + a1) * iz[2],
        b0 * iz[0] + b1 * iz[1] - (b0 + b1) * iz[2],
        iz[0],
    ];
    let sign = if back { -1.0 } else { 1.0 };
    let wn = [0, 1, 2].map(|k| v[k].n * (iz[k] * sign));
    let (e0, e1) = (wn[0] - wn[2], wn[1] - wn[2]);
    let look = if back { CAVITY } else { mat };
    sink.rtris.push(RTri {
        fx: fx.map(|v| v as i32),
        fy: fy.map(|v| v as i32),
        cb,
        pb: pb.map(|b| b as i32),
        d,
        zmax: iz[0].max(iz[1]).max(iz[2]),
        x0: px[0],
        y0: py[0],
        part,
    });
    if part != NONE {
        let b = &mut sink.boxes[part as usize];
        *b = [
            b[0].min(pb[0] as i32),
            b[1].max(pb[1] as i32),
            b[2].min(pb[2] as i32),
            b[3].max(pb[3] as i32),
        ];
    }
    sink.stris.push(STri {
        n0: wn[0].into(),
        nx: (e0 * a0 + e1 * a1).into(),
        ny: (e0 * b0 + e1 * b1).into(),
        x0: px[0],
        y0: py[0],
        look,
    });
    sink.topo.push(Topo { v: src, look });
}

/// Bit i set where `a[i] != b[i]` (at most 64 entries).
#[inline(always)]
fn differ(a: &[u32], b: &[u32], avx2: bool) -> u64 {
    let n = a.len().min(b.len()).min(64);
    #[cfg(target_arch = "x86_64")]
    if avx2 && n == 64 {
        // SAFETY: AVX2 is present (checked by the caller); both slices hold 64 entries.
        return unsafe { simd::differ64(&a[..64], &b[..64]) };
    }
    let _ = avx2; // only read on x86_64
    let mut bits = 0u64;
    for i in 0..n {
        bits |= ((a[i] != b[i]) as u64) << i;
    }
    bits
}

/// Bits `lo..=hi` (at most 64) of a bit row, bit 0 being column `lo`.
#[inline(always)]
fn window(row: &[u64], lo: usize, hi: usize) -> u64 {
    let (w, b) = (lo / 64, lo % 64);
    let mut bits = row[w] >> b;
    if b != 0 && w + 1 < row.len() {
        bits |= row[w + 1] << (64 - b);
    }
    let n = hi - lo + 1;
    if n < 64 {
        bits &= (1u64 << n) - 1;
    }
    bits
}

/// Edge k of `t` (from vertex k+1 to k+2): its direction `ex`, `ey`, start `ax`, `ay`
/// (pixel fixed point), and the largest fine-grid offset of its edge function over the
/// `s x s` samples of a pixel relative to the corner value (in closed form; see
/// `prepare_samples`), bias included.
#[allow(clippy::type_complexity)]
fn edge_setup(t: &RTri, s: usize) -> ([i64; 3], [i64; 3], [i64; 3], [i64; 3], [i64; 3]) {
    let (ka, kb) = ([1usize, 2, 0], [2usize, 0, 1]);
    let (fx, fy) = (t.fx.map(i64::from), t.fy.map(i64::from));
    let ex: [i64; 3] = std::array::from_fn(|k| fx[kb[k]] - fx[ka[k]]);
    let ey: [i64; 3] = std::array::from_fn(|k| fy[kb[k]] - fy[ka[k]]);
    let ax: [i64; 3] = std::array::from_fn(|k| fx[ka[k]]);
    let ay: [i64; 3] = std::array::from_fn(|k| fy[ka[k]]);
    let omax: [i64; 3] = std::array::from_fn(|k| {
        let jm = if ex[k] > 0 { s as i64 - 1 } else { 0 };
        let im = if ey[k] < 0 { s as i64 - 1 } else { 0 };
        let owns = ey[k] > 0 || (ey[k] == 0 && ex[k] < 0);
        s as i64 * (ex[k] * (ONE * jm + HALF) - ey[k] * (ONE * im + HALF)) - (!owns) as i64
    });
    (ex, ey, ax, ay, omax)
}

/// Per-triangle sample offsets for `subsample_band`: for edge k and sample (i, j) (index
/// `j * s + i`), the fine-grid edge function is `s^2 * E_k(corner) + off[k * s^2 + ..]`
/// (including the tie-rule bias); the 1/depth at the sample is `d(corner) + doff[..]`.
fn prepare_samples(t: &RTri, s: usize, offs: &[f32; 16], off: &mut [i64], doff: &mut [f32]) {
    let s2 = s * s;
    let si = s as i64;
    for k in 0..3 {
        let (a, c) = ((k + 1) % 3, (k + 2) % 3);
        let (ex, ey) = (
            i64::from(t.fx[c]) - i64::from(t.fx[a]),
            i64::from(t.fy[c]) - i64::from(t.fy[a]),
        );
        let owns = ey > 0 || (ey == 0 && ex < 0);
        let bias = -((!owns) as i64);
        for j in 0..s {
            for i in 0..s {
                let o = si * (ex * (ONE * j as i64 + HALF) - ey * (ONE * i as i64 + HALF)) + bias;
                off[k * s2 + j * s + i] = o;
            }
        }
    }
    let [dx, dy, _] = t.d;
    for j in 0..s {
        for i in 0..s {
            doff[j * s + i] = dx * offs[i] + dy * offs[j];
        }
    }
}

/// Test one triangle at the `N` samples of a flagged pixel (`off`: three runs of `N`
/// edge offsets; `doff`: 1/depth offsets from the corner value `dc`), keeping the
/// nearer; returns the farthest sample depth afterwards.
#[inline(always)]
fn samples<const N: usize>(
    ec: [i64; 3],
    off: &[i64],
    doff: &[f32],
    dc: f32,
    deps: &mut [f32],
    ids: &mut [u32],
    id: u32,
) -> f32 {
    let o0: &[i64; N] = off[..N].try_into().expect("N offsets");
    let o1: &[i64; N] = off[N..2 * N].try_into().expect("N offsets");
    let o2: &[i64; N] = off[2 * N..3 * N].try_into().expect("N offsets");
    let doff: &[f32; N] = doff[..N].try_into().expect("N offsets");
    let deps: &mut [f32; N] = deps.try_into().expect("N samples");
    let ids: &mut [u32; N] = ids.try_into().expect("N samples");
    let mut min = f32::INFINITY;
    for k in 0..N {
        let inside = ((ec[0] + o0[k]) | (ec[1] + o1[k]) | (ec[2] + o2[k])) >= 0;
        let d = dc + doff[k];
        let win = inside & (d > deps[k]);
        deps[k] = if win { d } else { deps[k] };
        ids[k] = if win { id } else { ids[k] };
        min = min.min(deps[k]);
    }
    min
}

/// [`samples`] for any sample count.
fn samples_dyn(
    ec: [i64; 3],
    off: &[i64],
    doff: &[f32],
    dc: f32,
    deps: &mut [f32],
    ids: &mut [u32],
    id: u32,
) -> f32 {
    let n = deps.len();
    let mut min = f32::INFINITY;
    for k in 0..n {
        let inside = ((ec[0] + off[k]) | (ec[1] + off[n + k]) | (ec[2] + off[2 * n + k])) >= 0;
        let d = dc + doff[k];
        let win = inside & (d > deps[k]);
        deps[k] = if win { d } else { deps[k] };
        ids[k] = if win { id } else { ids[k] };
        min = min.min(deps[k]);
    }
    min
}

/// One row span of a triangle: the edge functions at its first pixel centre, their step
/// per pixel, and the 1/depth (`dyrow + dx * (xs + i)`); branch-free.
#[inline(always)]
fn span_i32(
    ids: &mut [u32],
    depth: &mut [f32],
    id: u32,
    e: [i32; 3],
    step: [i32; 3],
    (dyrow, dx, xs): (f32, f32, f32),
) {
    let depth = &mut depth[..ids.len()];
    let (mut e0, mut e1, mut e2) = (e[0], e[1], e[2]);
    for i in 0..ids.len() {
        let inside = (e0 | e1 | e2) >= 0;
        let d = dyrow + dx * (xs + i as f32);
        let win = inside & (d > depth[i]);
        depth[i] = if win { d } else { depth[i] };
        ids[i] = if win { id } else { ids[i] };
        e0 -= step[0];
        e1 -= step[1];
        e2 -= step[2];
    }
}

/// [`span_i32`] for triangles too large for 32-bit edge functions.
#[inline(always)]
fn span_i64(
    ids: &mut [u32],
    depth: &mut [f32],
    id: u32,
    e: [i64; 3],
    step: [i64; 3],
    (dyrow, dx, xs): (f32, f32, f32),
) {
    let depth = &mut depth[..ids.len()];
    let mut e = e;
    for i in 0..ids.len() {
        let inside = (e[0] | e[1] | e[2]) >= 0;
        let d = dyrow + dx * (xs + i as f32);
        let win = inside & (d > depth[i]);
        depth[i] = if win { d } else { depth[i] };
        ids[i] = if win { id } else { ids[i] };
        for k in 0..3 {
            e[k] -= step[k];
        }
    }
}

/// The (unnormalised, perspective-weighted) normal of `t` at pixel position (x, y).
#[inline(always)]
fn normal_at(t: &STri, x: f32, y: f32) -> Vec3A {
    t.n0 + t.nx * (x - t.x0) + t.ny * (y - t.y0)
}

/// Round to the 1/256-pixel grid, half away from zero (`f32::round` without the libm
/// call; exact, since every f32 inside the guard band plus 0.5 is exact in f64).
#[inline]
fn snap(x: f32) -> i64 {
    let v = x as f64 * SUB as f64;
    let r = (v.abs() + 0.5) as i64;
    if v < 0.0 {
        -r
    } else {
        r
    }
}

/// Hand-written AVX2 versions of the hottest loops, bit-identical to the portable ones
/// (integer edge functions, and the same single-precision operations in the same order).
#[cfg(target_arch = "x86_64")]
mod simd {
    use std::arch::x86_64::*;

    /// A whole small triangle box: `rows` spans of `n` pixels, `wu` apart, starting at
    /// element 0 of `ids` and `depth` (which reach 7 past the last span). Edge functions
    /// `e` at the first centre, stepping by `sx` a pixel and `sy` a row; the same
    /// arithmetic as [`super::span_i32`] row by row.
    #[target_feature(enable = "avx2")]
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub unsafe fn tri_i32(
        ids: &mut [u32],
        depth: &mut [f32],
        (wu, rows, n, id): (usize, usize, usize, u32),
        e: [i32; 3],
        sx: [i32; 3],
        sy: [i32; 3],
        (d0, dx, dy, xs): (f32, f32, f32, f32),
        (y_lo, y0): (i64, f32),
    ) {
        let need = (rows - 1) * wu + n.div_ceil(8) * 8;
        assert!(rows >= 1 && ids.len() >= need && depth.len() >= need);
        let lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
        let lanef = _mm256_cvtepi32_ps(lane);
        let nv = _mm256_set1_epi32(n as i32);
        let idv = _mm256_set1_epi32(id as i32);
        let minus1 = _mm256_set1_epi32(-1);
        let (dxv, xsv) = (_mm256_set1_ps(dx), _mm256_set1_ps(xs));
        let step = |k: usize| _mm256_mullo_epi32(lane, _mm256_set1_epi32(sx[k]));
        let (l0, l1, l2) = (step(0), step(1), step(2));
        let step8 = |k: usize| _mm256_set1_epi32(sx[k].wrapping_mul(8));
        let (s0, s1, s2) = (step8(0), step8(1), step8(2));
        let mut e = e;
        for r in 0..rows {
            let dyrow = d0 + dy * (((y_lo + r as i64) as f32 + 0.5) - y0);
            let dyv = _mm256_set1_ps(dyrow);
            let mut e0 = _mm256_sub_epi32(_mm256_set1_epi32(e[0]), l0);
            let mut e1 = _mm256_sub_epi32(_mm256_set1_epi32(e[1]), l1);
            let mut e2 = _mm256_sub_epi32(_mm256_set1_epi32(e[2]), l2);
            let pd0 = depth.as_mut_ptr().add(r * wu);
            let pi0 = ids.as_mut_ptr().add(r * wu);
            let mut c = 0;
            while c < n {
                let idx = _mm256_add_epi32(lane, _mm256_set1_epi32(c as i32));
                let valid = _mm256_cmpgt_epi32(nv, idx);
                let inside =
                    _mm256_cmpgt_epi32(_mm256_or_si256(_mm256_or_si256(e0, e1), e2), minus1);
                let fi = _mm256_add_ps(lanef, _mm256_set1_ps(c as f32));
                let d = _mm256_add_ps(dyv, _mm256_mul_ps(dxv, _mm256_add_ps(xsv, fi)));
                let pd = pd0.add(c);
                let pi = pi0.add(c) as *mut __m256i;
                let old_d = _mm256_loadu_ps(pd);
                let old_i = _mm256_loadu_si256(pi);
                let nearer = _mm256_castps_si256(_mm256_cmp_ps::<_CMP_GT_OQ>(d, old_d));
                let win = _mm256_and_si256(_mm256_and_si256(valid, inside), nearer);
                _mm256_storeu_ps(pd, _mm256_blendv_ps(old_d, d, _mm256_castsi256_ps(win)));
                _mm256_storeu_si256(pi, _mm256_blendv_epi8(old_i, idv, win));
                e0 = _mm256_sub_epi32(e0, s0);
                e1 = _mm256_sub_epi32(e1, s1);
                e2 = _mm256_sub_epi32(e2, s2);
                c += 8;
            }
            for k in 0..3 {
                e[k] = e[k].wrapping_add(sy[k]);
            }
        }
    }

    /// [`super::differ`] for exactly 64 entries.
    #[target_feature(enable = "avx2")]
    pub unsafe fn differ64(a: &[u32], b: &[u32]) -> u64 {
        assert!(a.len() >= 64 && b.len() >= 64);
        let mut bits = 0u64;
        for c in 0..8 {
            let va = _mm256_loadu_si256(a.as_ptr().add(8 * c) as *const __m256i);
            let vb = _mm256_loadu_si256(b.as_ptr().add(8 * c) as *const __m256i);
            let eq = _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(va, vb)));
            bits |= ((!eq as u64) & 0xff) << (8 * c);
        }
        bits
    }

    /// [`super::span_i32`] on 8 pixels at a time. `ids` and `depth` must hold at least
    /// `n` rounded up to a multiple of 8 elements; lanes past `n` are stored unchanged.
    #[target_feature(enable = "avx2")]
    #[inline]
    pub unsafe fn span_i32(
        ids: &mut [u32],
        depth: &mut [f32],
        n: usize,
        id: u32,
        e: [i32; 3],
        step: [i32; 3],
        (dyrow, dx, xs): (f32, f32, f32),
    ) {
        assert!(ids.len() >= n.div_ceil(8) * 8 && depth.len() >= n.div_ceil(8) * 8);
        let lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
        let edge = |k: usize| {
            _mm256_sub_epi32(
                _mm256_set1_epi32(e[k]),
                _mm256_mullo_epi32(lane, _mm256_set1_epi32(step[k])),
            )
        };
        let (mut e0, mut e1, mut e2) = (edge(0), edge(1), edge(2));
        let step8 = |k: usize| _mm256_set1_epi32(step[k].wrapping_mul(8));
        let (s0, s1, s2) = (step8(0), step8(1), step8(2));
        let nv = _mm256_set1_epi32(n as i32);
        let idv = _mm256_set1_epi32(id as i32);
        let minus1 = _mm256_set1_epi32(-1);
        let (dyv, dxv, xsv) = (
            _mm256_set1_ps(dyrow),
            _mm256_set1_ps(dx),
            _mm256_set1_ps(xs),
        );
        let mut c = 0;
        while c < n {
            let idx = _mm256_add_epi32(lane, _mm256_set1_epi32(c as i32));
            let valid = _mm256_cmpgt_epi32(nv, idx);
            let inside = _mm256_cmpgt_epi32(_mm256_or_si256(_mm256_or_si256(e0, e1), e2), minus1);
            let d = _mm256_add_ps(
                dyv,
                _mm256_mul_ps(dxv, _mm256_add_ps(xsv, _mm256_cvtepi32_ps(idx))),
            );
            let pd = depth.as_mut_ptr().add(c);
            let pi = ids.as_mut_ptr().add(c) as *mut __m256i;
            let old_d = _mm256_loadu_ps(pd);
            let old_i = _mm256_loadu_si256(pi);
            let nearer = _mm256_castps_si256(_mm256_cmp_ps::<_CMP_GT_OQ>(d, old_d));
            let win = _mm256_and_si256(_mm256_and_si256(valid, inside), nearer);
            _mm256_storeu_ps(pd, _mm256_blendv_ps(old_d, d, _mm256_castsi256_ps(win)));
            _mm256_storeu_si256(pi, _mm256_blendv_epi8(old_i, idv, win));
            e0 = _mm256_sub_epi32(e0, s0);
            e1 = _mm256_sub_epi32(e1, s1);
            e2 = _mm256_sub_epi32(e2, s2);
            c += 8;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Camera, RenderOptions, View};
    use oris_core::{Face, Pose, PoseField, Rig};
    use std::sync::atomic::Ordering;

    /// The AVX2 paths (spans, lighting) and the portable ones give the same bytes.
    #[test]
    fn vector_and_portable_paths_agree() {
        let face = Face::canonical();
        let rig = Rig::default_for(&face);
        let mut pose = Pose::neutral(&rig);
        pose.set(&rig, "jaw", 0.6).unwrap();
        let positions = PoseField::new(&face, &rig).evaluate(&rig, &pose);
        for (view, ss) in [
            (View::Front, 3),
            (View::ThreeQuarter, 2),
            (View::Profile, 4),
        ] {
            let opts = RenderOptions {
                supersample: ss,
                ..RenderOptions::new(320, 180)
            };
            let cam = Camera::preset(view, face.skin_bounds, opts.aspect());
            let fast = Renderer::new().render(&face.mesh, &positions, &cam, &opts);
            PORTABLE_ONLY.store(true, Ordering::Relaxed);
            let portable = Renderer::new().render(&face.mesh, &positions, &cam, &opts);
            PORTABLE_ONLY.store(false, Ordering::Relaxed);
            assert_eq!(fast.as_raw(), portable.as_raw(), "{view} ss{ss}");
        }
    }

    #[test]
    fn snapping_matches_f32_round() {
        for x in [
            0.0f32,
            0.49,
            0.5,
            -0.5,
            1.25,
            -3.75,
            1023.998,
            -0.001,
            4096.5 / 256.0,
        ] {
            assert_eq!(snap(x), (x * SUB).round() as i64, "{x}");
        }
    }
}
