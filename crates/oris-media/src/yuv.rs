//! RGB to planar YUV 4:2:0 (`yuv420p`), the layout H.264 encoders take, with the BT.709
//! matrix in limited ("TV") range, which is what HD video players assume and what
//! [`crate::VideoEncoder`] tags the stream with. Converting here instead of in ffmpeg
//! halves the bytes piped to it, and [`Yuv420::update`] converts only the rectangles a
//! frame redrew (`oris_render::Renderer::redrawn`).
//!
//! Integer arithmetic (16 fractional bits), so the result is the same on every machine.
//! Chroma is the mean of each 2 x 2 block (centred siting); an odd last row or column
//! uses its one or two pixels.

/// BT.709 limited range in 1/65536: `Y = 16 + (KR R + KG G + KB B)`, and
/// `Cb, Cr = 128 + (.. R + .. G + .. B)`, for 8-bit sRGB-encoded R, G, B. From
/// Kr = 0.2126, Kb = 0.0722, luma scaled by 219/255 and chroma by 224/255.
const Y_R: i32 = 11966;
const Y_G: i32 = 40254;
const Y_B: i32 = 4064;
const CB_R: i32 = -6596;
const CB_G: i32 = -22188;
const CB_B: i32 = 28784;
const CR_R: i32 = 28784;
const CR_G: i32 = -26145;
const CR_B: i32 = -2639;

/// A planar YUV 4:2:0 image: the Y plane (`width * height`), then Cb and Cr (each
/// `ceil(width / 2) * ceil(height / 2)`), rows top to bottom.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Yuv420 {
    width: u32,
    height: u32,
    data: Vec<u8>,
}

impl Yuv420 {
    /// A black image (Y 16, Cb and Cr 128).
    pub fn new(width: u32, height: u32) -> Yuv420 {
        let mut data = vec![16u8; Self::byte_len(width, height)];
        data[width as usize * height as usize..].fill(128);
        Yuv420 {
            width,
            height,
            data,
        }
    }

    /// Converts a whole RGB8 image (`width * height * 3` bytes, row-major).
    ///
    /// # Panics
    /// If `rgb` has another length.
    pub fn from_rgb(rgb: &[u8], width: u32, height: u32) -> Yuv420 {
        let mut y = Yuv420::new(width, height);
        y.update(rgb, [0, 0, width, height]);
        y
    }

    /// Bytes of a `width x height` image: the three planes.
    pub fn byte_len(width: u32, height: u32) -> usize {
        width as usize * height as usize + 2 * Self::chroma_len(width, height)
    }

    fn chroma_len(width: u32, height: u32) -> usize {
        width.div_ceil(2) as usize * height.div_ceil(2) as usize
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The three planes, back to back (what `-pix_fmt yuv420p` reads).
    pub fn as_bytes(&self) -> &[u8] {
        &self.data
    }

    /// Re-converts the pixels `[x0, y0, x1, y1)` of `rgb` (the rectangle grown to even
    /// coordinates, so whole chroma blocks) and keeps the rest. The result is the same as
    /// [`Yuv420::from_rgb`] when every pixel outside the rectangles updated since is
    /// unchanged.
    ///
    /// # Panics
    /// If `rgb` is not `width * height * 3` bytes.
    pub fn update(&mut self, rgb: &[u8], rect: [u32; 4]) {
        let (w, h) = (self.width as usize, self.height as usize);
        assert_eq!(rgb.len(), w * h * 3, "rgb must be width * height * 3 bytes");
        let x0 = (rect[0] as usize & !1).min(w);
        let y0 = (rect[1] as usize & !1).min(h);
        let x1 = (rect[2] as usize).min(w).max(x0);
        let y1 = (rect[3] as usize).min(h).max(y0);
        if x0 == x1 || y0 == y1 {
            return;
        }
        // Whole blocks: an end inside the image grows to even (an odd end is below n).
        let grow = |e: usize, n: usize| if e == n { n } else { (e + 1) & !1 };
        let (x1, y1) = (grow(x1, w), grow(y1, h));
        let luma_len = w * h;
        let cw = w.div_ceil(2);
        let (ys, planes) = self.data.split_at_mut(luma_len);
        let (cbs, crs) = planes.split_at_mut(Self::chroma_len(self.width, self.height));
        // Rows in pairs (a chroma row each), columns in pairs (a chroma block each); an
        // odd last row or column repeats its pixel into the block. x0 is even and x1 even
        // or w, so the blocks cover exactly the rectangle's columns.
        let (c0, c1) = (x0 / 2, x1.div_ceil(2));
        // Blocks of two columns, then a last one-column block at an odd edge.
        let inner = (x1 / 2).min(w / 2);
        for cy in y0 / 2..y1.div_ceil(2) {
            let (ya, yb) = (2 * cy, (2 * cy + 1).min(h - 1));
            let (ra, rb) = (&rgb[ya * w * 3..][..w * 3], &rgb[yb * w * 3..][..w * 3]);
            let (top, bottom) = ys.split_at_mut(yb.max(ya + 1) * w);
            let la = &mut top[ya * w..][..w];
            let cbr = &mut cbs[cy * cw..][..cw];
            let crr = &mut crs[cy * cw..][..cw];
            // (An odd last row is its own pair: its second luma row is not written.)
            let lb: &mut [u8] = if yb != ya { &mut bottom[..w] } else { &mut [] };
            blocks(
                (ra, rb),
                (la, lb),
                (&mut cbr[..], &mut crr[..]),
                c0..inner,
                simd_avx2(),
            );
            let last = 3 * (w - 1);
            if c1 > inner {
                la[w - 1] = luma(ra[last], ra[last + 1], ra[last + 2]);
                let sum = |k: usize| -> i32 { 2 * (ra[last + k] as i32 + rb[last + k] as i32) };
                (cbr[inner], crr[inner]) = chroma(sum(0), sum(1), sum(2));
                if let Some(l) = lb.get_mut(w - 1) {
                    *l = luma(rb[last], rb[last + 1], rb[last + 2]);
                }
            }
        }
    }
}

/// The AVX2 path may be used (present, and not switched off for a test).
fn simd_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        !PORTABLE_ONLY.load(std::sync::atomic::Ordering::Relaxed)
            && std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Tests switch the AVX2 path off to compare it with the portable one.
static PORTABLE_ONLY: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// The whole 2 x 2 blocks `cols` of a row pair: RGB rows `ra`, `rb` (whole image rows),
/// their luma rows `la`, `lb` (`lb` empty when the pair is one odd last row) and the
/// chroma rows. Eight pixels at a time with AVX2 (the same integers as the portable loop),
/// the rest one block at a time.
#[inline]
#[allow(unsafe_code)]
fn blocks(
    (ra, rb): (&[u8], &[u8]),
    (la, lb): (&mut [u8], &mut [u8]),
    (cbr, crr): (&mut [u8], &mut [u8]),
    cols: std::ops::Range<usize>,
    avx2: bool,
) {
    let (mut c, end) = (cols.start, cols.end);
    #[cfg(target_arch = "x86_64")]
    if avx2 {
        // SAFETY: AVX2 is present (checked by the caller).
        c = unsafe { simd::blocks(ra, rb, la, lb, cbr, crr, c, end) };
    }
    let _ = avx2; // only read on x86_64
    let pairs = ra[6 * c..6 * end]
        .chunks_exact(6)
        .zip(rb[6 * c..6 * end].chunks_exact(6));
    let chromas = cbr[c..end].iter_mut().zip(&mut crr[c..end]);
    let lumas = la[2 * c..2 * end].chunks_exact_mut(2);
    for (((cb, cr), (pa, pb)), l) in chromas.zip(pairs).zip(lumas) {
        l[0] = luma(pa[0], pa[1], pa[2]);
        l[1] = luma(pa[3], pa[4], pa[5]);
        let sum =
            |k: usize| -> i32 { pa[k] as i32 + pa[k + 3] as i32 + pb[k] as i32 + pb[k + 3] as i32 };
        (*cb, *cr) = chroma(sum(0), sum(1), sum(2));
    }
    if !lb.is_empty() {
        let row = &rb[6 * c..6 * end];
        for (o, p) in lb[2 * c..2 * end].iter_mut().zip(row.chunks_exact(3)) {
            *o = luma(p[0], p[1], p[2]);
        }
    }
}

/// The AVX2 twin of the block loop: the same integer arithmetic (luma with the halved
/// coefficients, which are all even: `(2 X + 2 K) >> 16 == (X + K) >> 15`), so the same
/// bytes. The only unsafe code of the conversion.
#[cfg(target_arch = "x86_64")]
#[allow(unsafe_code)]
mod simd {
    use super::*;
    use std::arch::x86_64::*;

    /// Converts blocks `c..` in groups of four (eight pixels of each row) while the
    /// loads (16 bytes at pixel 4 of a group, so 4 bytes past it) stay inside both RGB rows
    /// and the group inside `end`; returns the first block not converted.
    #[target_feature(enable = "avx2")]
    #[allow(clippy::too_many_arguments)]
    pub(super) unsafe fn blocks(
        ra: &[u8],
        rb: &[u8],
        la: &mut [u8],
        lb: &mut [u8],
        cbr: &mut [u8],
        crr: &mut [u8],
        mut c: usize,
        end: usize,
    ) -> usize {
        let n = ra.len().min(rb.len());
        let z = -1i8;
        // Per 128-bit lane, four pixels at bytes 0, 3, 6, 9: (R, G) and (B, 0) as i16 pairs.
        let rg = _mm256_broadcastsi128_si256(_mm_setr_epi8(
            0, z, 1, z, 3, z, 4, z, 6, z, 7, z, 9, z, 10, z,
        ));
        let b0 = _mm256_broadcastsi128_si256(_mm_setr_epi8(
            2, z, z, z, 5, z, z, z, 8, z, z, z, 11, z, z, z,
        ));
        let pair = |a: i32, b: i32| (a & 0xffff) | (b << 16);
        let y_rg = _mm256_set1_epi32(pair(Y_R / 2, Y_G / 2));
        let y_b = _mm256_set1_epi32(pair(Y_B / 2, 0));
        let y_k = _mm256_set1_epi32((8 << 16) + (1 << 14));
        // Even i32 lanes Cb, odd ones Cr (each lane pair holds one block's sums).
        let c_rg = _mm256_setr_epi32(
            pair(CB_R, CB_G),
            pair(CR_R, CR_G),
            pair(CB_R, CB_G),
            pair(CR_R, CR_G),
            pair(CB_R, CB_G),
            pair(CR_R, CR_G),
            pair(CB_R, CB_G),
            pair(CR_R, CR_G),
        );
        let c_b = _mm256_setr_epi32(
            pair(CB_B, 0),
            pair(CR_B, 0),
            pair(CB_B, 0),
            pair(CR_B, 0),
            pair(CB_B, 0),
            pair(CR_B, 0),
            pair(CB_B, 0),
            pair(CR_B, 0),
        );
        let c_k = _mm256_set1_epi32((128 << 18) + (1 << 17));
        // Bytes of the packed result: luma y0..y3 at 0..4 of each lane; chroma
        // cb, cr, cb, cr at 0..4 of each lane, split into cb0 cb1 and cr0 cr1.
        let split = _mm256_broadcastsi128_si256(_mm_setr_epi8(
            0, 2, 1, 3, z, z, z, z, z, z, z, z, z, z, z, z,
        ));
        let load = |row: &[u8], at: usize| {
            let p = row.as_ptr().add(at);
            _mm256_loadu2_m128i(p.add(12) as *const __m128i, p as *const __m128i)
        };
        let luma8 = |rgv: __m256i, bv: __m256i| {
            let y = _mm256_add_epi32(
                _mm256_add_epi32(_mm256_madd_epi16(rgv, y_rg), _mm256_madd_epi16(bv, y_b)),
                y_k,
            );
            let y = _mm256_srli_epi32::<15>(y);
            let y = _mm256_packus_epi16(_mm256_packus_epi32(y, y), y);
            (
                _mm256_cvtsi256_si32(y) as u32,
                _mm_cvtsi128_si32(_mm256_extracti128_si256::<1>(y)) as u32,
            )
        };
        let store4 = |out: &mut [u8], at: usize, v: u32| {
            out[at..at + 4].copy_from_slice(&v.to_le_bytes());
        };
        while c + 4 <= end && 6 * c + 28 <= n {
            let (va, vb) = (load(ra, 6 * c), load(rb, 6 * c));
            let (rga, ba) = (_mm256_shuffle_epi8(va, rg), _mm256_shuffle_epi8(va, b0));
            let (rgb_, bb) = (_mm256_shuffle_epi8(vb, rg), _mm256_shuffle_epi8(vb, b0));
            let (lo, hi) = luma8(rga, ba);
            store4(la, 2 * c, lo);
            store4(la, 2 * c + 4, hi);
            if !lb.is_empty() {
                let (lo, hi) = luma8(rgb_, bb);
                store4(lb, 2 * c, lo);
                store4(lb, 2 * c + 4, hi);
            }
            // Block sums: both rows, then each pixel with its neighbour (lanes 2k, 2k + 1).
            let srg = _mm256_add_epi16(rga, rgb_);
            let sb = _mm256_add_epi16(ba, bb);
            let srg = _mm256_add_epi16(srg, _mm256_shuffle_epi32::<0b10_11_00_01>(srg));
            let sb = _mm256_add_epi16(sb, _mm256_shuffle_epi32::<0b10_11_00_01>(sb));
            let v = _mm256_add_epi32(
                _mm256_add_epi32(_mm256_madd_epi16(srg, c_rg), _mm256_madd_epi16(sb, c_b)),
                c_k,
            );
            let v = _mm256_srai_epi32::<18>(v);
            // Saturation to i16 then to u8 is the clamp to 0..=255.
            let v = _mm256_packus_epi16(_mm256_packs_epi32(v, v), v);
            let v = _mm256_shuffle_epi8(v, split);
            let (lo, hi) = (
                _mm256_cvtsi256_si32(v) as u32,
                _mm_cvtsi128_si32(_mm256_extracti128_si256::<1>(v)) as u32,
            );
            // lo: cb0 cb1 cr0 cr1, hi: cb2 cb3 cr2 cr3
            cbr[c..c + 4].copy_from_slice(&[lo as u8, (lo >> 8) as u8, hi as u8, (hi >> 8) as u8]);
            crr[c..c + 4].copy_from_slice(&[
                (lo >> 16) as u8,
                (lo >> 24) as u8,
                (hi >> 16) as u8,
                (hi >> 24) as u8,
            ]);
            c += 4;
        }
        c
    }
}

/// Cb and Cr of a 2 x 2 block from the sums of its four R, G and B values (18
/// fractional bits).
#[inline(always)]
fn chroma(r: i32, g: i32, b: i32) -> (u8, u8) {
    let c = |kr: i32, kg: i32, kb: i32| {
        ((kr * r + kg * g + kb * b + (128 << 18) + (1 << 17)) >> 18).clamp(0, 255) as u8
    };
    (c(CB_R, CB_G, CB_B), c(CR_R, CR_G, CR_B))
}

/// Luma (limited range) of one RGB pixel.
#[inline(always)]
fn luma(r: u8, g: u8, b: u8) -> u8 {
    let (r, g, b) = (r as i32, g as i32, b as i32);
    ((Y_R * r + Y_G * g + Y_B * b + (16 << 16) + (1 << 15)) >> 16) as u8
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one(rgb: [u8; 3]) -> [u8; 3] {
        let img: Vec<u8> = rgb.repeat(4);
        let y = Yuv420::from_rgb(&img, 2, 2);
        let d = y.as_bytes();
        assert_eq!(d.len(), 6);
        assert!(d[..4].iter().all(|&v| v == d[0]));
        [d[0], d[4], d[5]]
    }

    #[test]
    fn bt709_limited_range_reference_colours() {
        // ITU-R BT.709 in 8-bit limited range (e.g. the standard colour bars)
        assert_eq!(one([0, 0, 0]), [16, 128, 128]);
        assert_eq!(one([255, 255, 255]), [235, 128, 128]);
        assert_eq!(one([128, 128, 128]), [126, 128, 128]);
        assert_eq!(one([255, 0, 0]), [63, 102, 240]);
        assert_eq!(one([0, 255, 0]), [173, 42, 26]);
        assert_eq!(one([0, 0, 255]), [32, 240, 118]);
        // the float definition, for a skin tone
        let (r, g, b) = (224.0f64, 172.0, 150.0);
        let yl = 0.2126 * r + 0.7152 * g + 0.0722 * b;
        let want = [
            16.0 + yl * 219.0 / 255.0,
            128.0 + (b - yl) / 1.8556 * 224.0 / 255.0,
            128.0 + (r - yl) / 1.5748 * 224.0 / 255.0,
        ];
        let got = one([224, 172, 150]);
        for k in 0..3 {
            assert!(
                (got[k] as f64 - want[k]).abs() <= 0.5 + 1e-9,
                "{k}: {got:?} vs {want:?}"
            );
        }
    }

    #[test]
    fn chroma_averages_blocks_and_odd_edges() {
        // 3 x 3: a red column at x = 0, blue elsewhere
        let mut img = Vec::new();
        for _y in 0..3 {
            img.extend_from_slice(&[255, 0, 0]);
            img.extend_from_slice(&[0, 0, 255]);
            img.extend_from_slice(&[0, 0, 255]);
        }
        let y = Yuv420::from_rgb(&img, 3, 3);
        let d = y.as_bytes();
        assert_eq!(d.len(), 9 + 2 * 4);
        assert_eq!(&d[..3], &[63, 32, 32]);
        let (cb, cr) = (&d[9..13], &d[13..17]);
        // block (0, 0) mixes red and blue half and half; block (1, 0) is all blue
        let mix = one([128, 0, 128]);
        assert!((cb[0] as i32 - mix[1] as i32).abs() <= 1, "{cb:?} {mix:?}");
        assert_eq!((cb[1], cr[1]), (240, 118));
        assert_eq!((cb[3], cr[3]), (240, 118));
    }

    #[test]
    fn the_vector_path_gives_the_portable_bytes() {
        // every byte value in every channel, odd and even sizes, rectangles at any offset
        for (w, h) in [(37u32, 22u32), (64, 9), (1280, 6), (17, 3), (8, 1)] {
            let rgb: Vec<u8> = (0..w * h * 3)
                .map(|i| (i.wrapping_mul(2_654_435_761) >> 13) as u8)
                .collect();
            let rects = [[0, 0, w, h], [3, 1, w - 1, h], [5, 0, (w / 2).max(6), 1]];
            for r in rects {
                let run = |portable: bool| {
                    PORTABLE_ONLY.store(portable, std::sync::atomic::Ordering::Relaxed);
                    let mut y = Yuv420::new(w, h);
                    y.update(&rgb, r);
                    y
                };
                let (fast, slow) = (run(false), run(true));
                PORTABLE_ONLY.store(false, std::sync::atomic::Ordering::Relaxed);
                assert_eq!(fast, slow, "{w}x{h} {r:?}");
            }
        }
        // saturated colours (chroma at its clamps) and the extremes
        let mut rgb = Vec::new();
        for i in 0..64u32 * 4 {
            let c = [
                [255, 0, 0],
                [0, 0, 255],
                [0, 255, 0],
                [255, 255, 255],
                [0, 0, 0],
            ];
            rgb.extend_from_slice(&c[(i as usize * 7 / 3) % 5]);
        }
        PORTABLE_ONLY.store(true, std::sync::atomic::Ordering::Relaxed);
        let slow = Yuv420::from_rgb(&rgb, 64, 4);
        PORTABLE_ONLY.store(false, std::sync::atomic::Ordering::Relaxed);
        assert_eq!(Yuv420::from_rgb(&rgb, 64, 4), slow);
    }

    #[test]
    fn updating_rectangles_equals_converting_everything() {
        let (w, h) = (37u32, 22u32);
        let pattern = |seed: u32| -> Vec<u8> {
            (0..w * h * 3)
                .map(|i| {
                    ((i ^ seed.wrapping_mul(0x9e37_79b9)).wrapping_mul(2_654_435_761) >> 24) as u8
                })
                .collect()
        };
        let (a, mut b) = (pattern(1), pattern(1));
        let mut y = Yuv420::from_rgb(&a, w, h);
        // change two rectangles (one reaching the odd edges), update only those
        let rects = [[3u32, 5, 9, 8], [30, 17, 37, 22]];
        let other = pattern(7);
        for r in rects {
            for yy in r[1]..r[3] {
                for xx in r[0]..r[2] {
                    let i = ((yy * w + xx) * 3) as usize;
                    b[i..i + 3].copy_from_slice(&other[i..i + 3]);
                }
            }
            y.update(&b, r);
        }
        assert_eq!(y, Yuv420::from_rgb(&b, w, h));
        assert_ne!(y, Yuv420::from_rgb(&a, w, h));
    }
}
