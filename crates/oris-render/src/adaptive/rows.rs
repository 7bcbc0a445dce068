//! The per-pixel loops of stage 6 over one row, portable with AVX2 twins that give the
//! same bits: gathering the pixels' normals and kinds from the centre visibility
//! ([`gather`], in runs of one triangle), and encoding the lit colours to sRGB bytes
//! through the encoding table, the background through its spare entries ([`encode`]).
//! Contract: [`gather`] writes lanes `x0..x1` (the AVX2 path up to 7 past them) and
//! pushes the row's runs of one look; [`encode`] writes exactly `3 (hi - lo)` bytes.

use super::STri;
use super::NONE;
use crate::shade::{Encoder, ENCODE_STEPS, TABLE_LEN};
use glam::Vec3A;

/// What each column of a row is.
pub(super) const KIND_BG: u8 = 0;
pub(super) const KIND_DIRECT: u8 = 1;
pub(super) const KIND_EDGE: u8 = 2;

/// Where the row's encoding table holds the background's R, G and B (past the entries
/// an index of [`Encoder::index`] can reach).
pub(super) const BG_INDEX: usize = TABLE_LEN - 3;

/// The same table for the vector path: entries `0..=ENCODE_STEPS` as `u32`, then the
/// background's R, G and B (so every index a lane can hold is in range).
pub(super) const TABLE32_LEN: usize = ENCODE_STEPS + 4;
const BG32: usize = ENCODE_STEPS + 1;

/// The encoding tables of a background colour, built once per colour.
#[derive(Default)]
pub(super) struct Tables {
    bg: Option<[u8; 3]>,
    bytes: Vec<u8>,
    words: Vec<u32>,
}

impl Tables {
    /// Make the tables those of background `bg` (when they are not already).
    pub(super) fn for_background(&mut self, enc: &Encoder, bg: [u8; 3]) {
        if self.bg != Some(bg) {
            self.bg = Some(bg);
            self.bytes.clear();
            self.bytes.extend_from_slice(enc.table());
            self.bytes[BG_INDEX..].copy_from_slice(&bg);
            self.words.clear();
            self.words
                .extend(self.bytes[..=ENCODE_STEPS].iter().map(|&b| b as u32));
            self.words.extend(bg.map(u32::from));
        }
    }

    /// The byte table (background at [`BG_INDEX`]) and the `u32` table (at `BG32`).
    pub(super) fn tables(&self) -> (&[u8], &[u32]) {
        (&self.bytes, &self.words)
    }
}

/// The lanes a row's gather writes: the normals and each column's kind.
pub(super) struct GatherOut<'a> {
    pub nx: &'a mut [f32],
    pub ny: &'a mut [f32],
    pub nz: &'a mut [f32],
    pub kind: &'a mut [u8],
    /// The row's runs of one look (first column and look), in order.
    pub runs: &'a mut Vec<(u32, u8)>,
}

/// For columns `x0..x1` of a row whose centre visibility is `ids` (at least `x1 + 8`
/// long): the unnormalised normal of the centre's triangle at the pixel centre (row
/// `yc`; `stris`' last entry stands in for the background), the kind (direct or
/// background) and the runs of one look. The output lanes must be at least `x1 + 8`
/// long. No folds: their tilt is the caller's.
pub(super) fn gather(
    ids: &[u32],
    stris: &[STri],
    (x0, x1, yc): (usize, usize, f32),
    out: &mut GatherOut,
    avx2: bool,
) {
    assert!(
        ids.len() >= x1 + 8
            && out.nx.len() >= x1 + 8
            && out.ny.len() >= x1 + 8
            && out.nz.len() >= x1 + 8
            && out.kind.len() >= x1 + 8
            && !stris.is_empty()
            && x1 < 1 << 22,
        "gather: lanes shorter than the row"
    );
    #[cfg(target_arch = "x86_64")]
    if avx2 {
        // SAFETY: AVX2 is present (checked by the caller); the lengths were checked above.
        unsafe { simd::gather(ids, stris, (x0, x1, yc), out) };
        return;
    }
    let _ = avx2; // only read on x86_64
    gather_portable(ids, stris, (x0, x1, yc), out);
}

/// The definition: one pixel at a time, the triangle looked up where the id changes.
#[allow(clippy::needless_range_loop)] // (x is the pixel's column in every output, not only an index of ids)
fn gather_portable(
    ids: &[u32],
    stris: &[STri],
    (x0, x1, yc): (usize, usize, f32),
    out: &mut GatherOut,
) {
    let spare = stris.len() - 1;
    let mut run_look = u8::MAX;
    let (mut last, mut t, mut ty, mut k) = (NONE - 1, &stris[spare], Vec3A::ZERO, KIND_BG);
    for x in x0..x1 {
        let id = ids[x];
        if id != last {
            last = id;
            t = &stris[(id as usize).min(spare)];
            ty = t.ny * (yc - t.y0);
            k = if id != NONE { KIND_DIRECT } else { KIND_BG };
            if t.look != run_look {
                run_look = t.look;
                out.runs.push((x as u32, run_look));
            }
        }
        let px = x as f32 + 0.5;
        let n = t.n0 + t.nx * (px - t.x0) + ty;
        out.nx[x] = n.x;
        out.ny[x] = n.y;
        out.nz[x] = n.z;
        out.kind[x] = k;
    }
}

/// sRGB bytes of lanes `lo..hi` (linear `or`, `og`, `ob`) into `out` (`3 (hi - lo)`
/// bytes), the background's bytes where `kind` is [`KIND_BG`]: `bytes` and `words` are
/// the tables of [`Tables::for_background`].
#[allow(clippy::too_many_arguments)]
pub(super) fn encode(
    [or, og, ob]: [&[f32]; 3],
    kind: &[u8],
    (lo, hi): (usize, usize),
    bytes: &[u8],
    words: &[u32],
    out: &mut [u8],
    avx2: bool,
) {
    assert!(
        or.len() >= hi
            && og.len() >= hi
            && ob.len() >= hi
            && kind.len() >= hi
            && out.len() == 3 * (hi - lo)
            && bytes.len() == TABLE_LEN
            && words.len() == TABLE32_LEN,
        "encode: lanes shorter than the span"
    );
    // SAFETY: AVX2 is present (checked by the caller); the lengths were checked above.
    #[cfg(target_arch = "x86_64")]
    let done = match avx2 {
        true => unsafe { simd::encode([or, og, ob], kind, (lo, hi), words, out) },
        false => lo,
    };
    #[cfg(not(target_arch = "x86_64"))]
    let done = {
        let _ = (avx2, words); // only read on x86_64
        lo
    };
    let mask = TABLE_LEN - 1;
    let pixels = out[3 * (done - lo)..].chunks_exact_mut(3);
    for (x, o) in (done..hi).zip(pixels) {
        let bg = kind[x] == KIND_BG;
        for (c, l) in [or[x], og[x], ob[x]].into_iter().enumerate() {
            let i = if bg {
                BG_INDEX + c
            } else {
                Encoder::index(l) as usize
            };
            o[c] = bytes[i & mask];
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod simd {
    use super::{GatherOut, STri, BG32, ENCODE_STEPS, KIND_BG, KIND_DIRECT, NONE};
    use std::arch::x86_64::*;

    /// [`super::gather_portable`] a run of one triangle at a time: the run's end found
    /// eight ids at a time, its normals computed eight lanes at a time (the same IEEE
    /// operations as `Vec3A`'s, lane by lane). Lanes past a run's end are written and then
    /// overwritten by the next run; those past `x1` (at most 7) are left written.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn gather(
        ids: &[u32],
        stris: &[STri],
        (x0, x1, yc): (usize, usize, f32),
        out: &mut GatherOut,
    ) {
        // (Lengths checked by the caller: every slice reaches x1 + 8.)
        let spare = stris.len() - 1;
        // `i + 0.5` per lane: `c as f32 + (i + 0.5)` is `(c + i) as f32 + 0.5` exactly
        // (every value involved is an integer or a half below 2^23).
        let lane_half = _mm256_setr_ps(0.5, 1.5, 2.5, 3.5, 4.5, 5.5, 6.5, 7.5);
        let mut run_look = u8::MAX;
        let mut x = x0;
        while x < x1 {
            let id = *ids.get_unchecked(x);
            let idv = _mm256_set1_epi32(id as i32);
            // The run's end: the first id that differs, eight at a time.
            let mut e = x;
            loop {
                let v = _mm256_loadu_si256(ids.as_ptr().add(e) as *const __m256i);
                let same = _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(v, idv)));
                let n = (!(same as u32)).trailing_zeros() as usize;
                e += n;
                if n < 8 || e >= x1 {
                    break;
                }
            }
            let e = e.min(x1);
            let t = &stris[(id as usize).min(spare)];
            let ty = t.ny * (yc - t.y0);
            let k = if id != NONE { KIND_DIRECT } else { KIND_BG };
            if t.look != run_look {
                run_look = t.look;
                out.runs.push((x as u32, run_look));
            }
            let (n0x, n0y, n0z) = (
                _mm256_set1_ps(t.n0.x),
                _mm256_set1_ps(t.n0.y),
                _mm256_set1_ps(t.n0.z),
            );
            let (nxx, nxy, nxz) = (
                _mm256_set1_ps(t.nx.x),
                _mm256_set1_ps(t.nx.y),
                _mm256_set1_ps(t.nx.z),
            );
            let (tyx, tyy, tyz) = (
                _mm256_set1_ps(ty.x),
                _mm256_set1_ps(ty.y),
                _mm256_set1_ps(ty.z),
            );
            let tx0 = _mm256_set1_ps(t.x0);
            let kinds = u64::from_ne_bytes([k; 8]);
            let mut c = x;
            while c < e {
                // (x as f32 + 0.5) - x0, then n0 + nx d + ty per component.
                let px = _mm256_add_ps(_mm256_set1_ps(c as f32), lane_half);
                let d = _mm256_sub_ps(px, tx0);
                let vx = _mm256_add_ps(_mm256_add_ps(n0x, _mm256_mul_ps(nxx, d)), tyx);
                let vy = _mm256_add_ps(_mm256_add_ps(n0y, _mm256_mul_ps(nxy, d)), tyy);
                let vz = _mm256_add_ps(_mm256_add_ps(n0z, _mm256_mul_ps(nxz, d)), tyz);
                _mm256_storeu_ps(out.nx.as_mut_ptr().add(c), vx);
                _mm256_storeu_ps(out.ny.as_mut_ptr().add(c), vy);
                _mm256_storeu_ps(out.nz.as_mut_ptr().add(c), vz);
                (out.kind.as_mut_ptr().add(c) as *mut u64).write_unaligned(kinds);
                c += 8;
            }
            x = e;
        }
    }

    /// [`super::encode`] eight lanes at a time while eight remain: the table index as
    /// [`super::Encoder::index`] computes it (`max` with 0 first, so NaN gives 0; then
    /// `min` with 1, times the steps, plus 0.5, truncated), the background's entries
    /// blended in by kind, the three bytes gathered from the `u32` table and packed to
    /// 24 bytes of RGB. Returns the first lane not written.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn encode(
        [or, og, ob]: [&[f32]; 3],
        kind: &[u8],
        (lo, hi): (usize, usize),
        words: &[u32],
        out: &mut [u8],
    ) -> usize {
        let zero = _mm256_setzero_ps();
        let one = _mm256_set1_ps(1.0);
        let steps = _mm256_set1_ps(ENCODE_STEPS as f32);
        let half = _mm256_set1_ps(0.5);
        let bgi = [0, 1, 2].map(|c| _mm256_set1_epi32((BG32 + c) as i32));
        // Within each 128-bit half: bytes 0-2 of each of its four pixels, then zeros.
        let pack = _mm256_setr_epi8(
            0, 1, 2, 4, 5, 6, 8, 9, 10, 12, 13, 14, -1, -1, -1, -1, 0, 1, 2, 4, 5, 6, 8, 9, 10, 12,
            13, 14, -1, -1, -1, -1,
        );
        let join = _mm256_setr_epi32(0, 1, 2, 4, 5, 6, 3, 7);
        let table = words.as_ptr() as *const i32;
        let mut x = lo;
        while x + 8 <= hi {
            let k = _mm256_cvtepu8_epi32(_mm_loadl_epi64(kind.as_ptr().add(x) as *const __m128i));
            let bg = _mm256_cmpeq_epi32(k, _mm256_set1_epi32(KIND_BG as i32));
            let byte = |o: &[f32], c: usize| {
                let v = _mm256_loadu_ps(o.as_ptr().add(x));
                let v = _mm256_min_ps(_mm256_max_ps(v, zero), one);
                let i = _mm256_cvttps_epi32(_mm256_add_ps(_mm256_mul_ps(v, steps), half));
                let i = _mm256_blendv_epi8(i, bgi[c], bg);
                _mm256_i32gather_epi32::<4>(table, i)
            };
            let (r, g, b) = (byte(or, 0), byte(og, 1), byte(ob, 2));
            let px = _mm256_or_si256(
                _mm256_or_si256(r, _mm256_slli_epi32::<8>(g)),
                _mm256_slli_epi32::<16>(b),
            );
            let rgb = _mm256_permutevar8x32_epi32(_mm256_shuffle_epi8(px, pack), join);
            let o = out.as_mut_ptr().add(3 * (x - lo));
            _mm_storeu_si128(o as *mut __m128i, _mm256_castsi256_si128(rgb));
            _mm_storel_epi64(
                o.add(16) as *mut __m128i,
                _mm256_extracti128_si256::<1>(rgb),
            );
            x += 8;
        }
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small pseudo-random sequence (xorshift), for test inputs.
    fn rng(seed: u64) -> impl FnMut() -> u64 {
        let mut s = seed;
        move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            s
        }
    }

    fn avx2() -> bool {
        #[cfg(target_arch = "x86_64")]
        {
            std::is_x86_feature_detected!("avx2")
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            false
        }
    }

    /// The vector encoding gives the portable bytes on every kind of value: in range,
    /// negative, above 1, NaN, infinities, on the background, at every span length.
    #[test]
    fn encode_paths_agree() {
        let enc = Encoder::new();
        let mut tables = Tables::default();
        tables.for_background(&enc, [17, 200, 93]);
        let (bytes, words) = tables.tables();
        let mut next = rng(0x9e37_79b9_7f4a_7c15);
        let specials = [
            f32::NAN,
            -0.0,
            -1.0,
            1.0,
            1.5,
            f32::INFINITY,
            -f32::INFINITY,
            0.5,
        ];
        let n = 203;
        let mut lanes = [vec![0f32; n], vec![0f32; n], vec![0f32; n]];
        for l in lanes.iter_mut() {
            for v in l.iter_mut() {
                let r = next();
                *v = if r.is_multiple_of(7) {
                    specials[(r >> 8) as usize % specials.len()]
                } else {
                    (r >> 11) as f32 / (1u64 << 53) as f32 * 1.2 - 0.1
                };
            }
        }
        let kind: Vec<u8> = (0..n).map(|_| (next() % 3) as u8).collect();
        let [or, og, ob] = &lanes;
        for (lo, hi) in [(0, n), (3, 4), (5, 13), (0, 8), (1, 17), (7, 200), (9, 9)] {
            let mut portable = vec![0u8; 3 * (hi - lo)];
            encode(
                [or, og, ob],
                &kind,
                (lo, hi),
                bytes,
                words,
                &mut portable,
                false,
            );
            // The definition, pixel by pixel.
            for x in lo..hi {
                for (c, l) in [or[x], og[x], ob[x]].into_iter().enumerate() {
                    let want = if kind[x] == KIND_BG {
                        [17, 200, 93][c]
                    } else {
                        enc.encode(l)
                    };
                    assert_eq!(
                        portable[3 * (x - lo) + c],
                        want,
                        "lane {x} channel {c} ({l})"
                    );
                }
            }
            if avx2() {
                let mut fast = vec![0u8; 3 * (hi - lo)];
                encode([or, og, ob], &kind, (lo, hi), bytes, words, &mut fast, true);
                assert_eq!(fast, portable, "span {lo}..{hi}");
            }
        }
    }

    /// The vector gather gives the portable lanes (normals to the bit, kinds) and runs,
    /// on rows with runs of every length from 1 to 20, background among them.
    #[test]
    fn gather_paths_agree() {
        let mut next = rng(0x2545_f491_4f6c_dd1d);
        let mut f = move || ((next() >> 11) as f32 / (1u64 << 53) as f32) * 2.0 - 1.0;
        let stris: Vec<STri> = (0..12)
            .map(|i| STri {
                n0: Vec3A::new(f(), f(), f()),
                nx: Vec3A::new(f(), f(), f()) * 0.01,
                ny: Vec3A::new(f(), f(), f()) * 0.01,
                x0: 40.0 + f() * 30.0,
                y0: 7.0 + f() * 5.0,
                look: (i % 4) as u8,
                fold: NONE,
            })
            .collect();
        let mut seq = rng(77);
        let w = 300;
        let mut ids = vec![0u32; w + 8];
        let mut x = 0;
        while x < w + 8 {
            let r = seq();
            let len = 1 + (r % 20) as usize;
            let id = if r.is_multiple_of(5) {
                NONE
            } else {
                ((r >> 8) % 11) as u32
            };
            for v in ids.iter_mut().skip(x).take(len) {
                *v = id;
            }
            x += len;
        }
        for (x0, x1, yc) in [(0, w, 9.5f32), (13, 14, 3.5), (5, 200, 11.5), (31, 31, 0.5)] {
            let run = |avx2: bool| {
                let (mut nx, mut ny, mut nz) =
                    (vec![0f32; w + 8], vec![0f32; w + 8], vec![0f32; w + 8]);
                let mut kind = vec![9u8; w + 8];
                let mut runs = Vec::new();
                let mut out = GatherOut {
                    nx: &mut nx,
                    ny: &mut ny,
                    nz: &mut nz,
                    kind: &mut kind,
                    runs: &mut runs,
                };
                gather(&ids, &stris, (x0, x1, yc), &mut out, avx2);
                let bits = |v: &[f32]| v[x0..x1].iter().map(|f| f.to_bits()).collect::<Vec<_>>();
                (bits(&nx), bits(&ny), bits(&nz), kind[x0..x1].to_vec(), runs)
            };
            let portable = run(false);
            // The definition at a few columns: the centre's triangle at the pixel centre.
            for x in (x0..x1).step_by(7) {
                let id = ids[x];
                let t = &stris[(id as usize).min(stris.len() - 1)];
                let n = t.n0 + t.nx * ((x as f32 + 0.5) - t.x0) + t.ny * (yc - t.y0);
                assert_eq!(portable.0[x - x0], n.x.to_bits(), "column {x}");
                let k = if id == NONE { KIND_BG } else { KIND_DIRECT };
                assert_eq!(portable.3[x - x0], k, "column {x}");
            }
            if x1 > x0 {
                assert_eq!(portable.4[0].0 as usize, x0, "the first run starts the row");
            }
            if avx2() {
                assert!(run(true) == portable, "row {x0}..{x1}");
            }
        }
    }
}
