//! The innermost loops: row spans of the centre rasteriser and the id comparison of
//! edge detection, portable, with hand-written AVX2 twins in [`simd`]. Contract: every
//! AVX2 function gives exactly the bits of its portable twin (integer edge functions,
//! the same single-precision operations in the same order); callers check the CPU.

/// Bit i set where `a[i] != b[i]` (at most 64 entries).
#[inline(always)]
pub(super) fn differ(a: &[u32], b: &[u32], avx2: bool) -> u64 {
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

/// One row span of a triangle: the edge functions at its first pixel centre, their step
/// per pixel, and the 1/depth (`dyrow + dx * (xs + i)`); branch-free.
#[inline(always)]
pub(super) fn span_i32(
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
pub(super) fn span_i64(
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

/// Hand-written AVX2 versions of the hottest loops, bit-identical to the portable ones
/// (integer edge functions, and the same single-precision operations in the same order).
#[cfg(target_arch = "x86_64")]
pub(super) mod simd {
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
        // The edge functions of each row's first eight centres, stepped by a row in
        // the vectors (wrapping, as the scalar `e += sy` before the subtraction).
        let first = |k: usize| {
            _mm256_sub_epi32(
                _mm256_set1_epi32(e[k]),
                _mm256_mullo_epi32(lane, _mm256_set1_epi32(sx[k])),
            )
        };
        let (mut r0, mut r1, mut r2) = (first(0), first(1), first(2));
        let (y0s, y1s, y2s) = (
            _mm256_set1_epi32(sy[0]),
            _mm256_set1_epi32(sy[1]),
            _mm256_set1_epi32(sy[2]),
        );
        let row_d = |r: usize| d0 + dy * (((y_lo + r as i64) as f32 + 0.5) - y0);
        if n <= 8 {
            // One span of at most eight per row (most triangles): the lanes' validity and
            // their `xs + i` are the same on every row (`lanef + 0.0` is `lanef`).
            let valid = _mm256_cmpgt_epi32(nv, lane);
            let xl = _mm256_mul_ps(dxv, _mm256_add_ps(xsv, lanef));
            for r in 0..rows {
                let d = _mm256_add_ps(_mm256_set1_ps(row_d(r)), xl);
                let inside =
                    _mm256_cmpgt_epi32(_mm256_or_si256(_mm256_or_si256(r0, r1), r2), minus1);
                let pd = depth.as_mut_ptr().add(r * wu);
                let pi = ids.as_mut_ptr().add(r * wu) as *mut __m256i;
                let old_d = _mm256_loadu_ps(pd);
                let old_i = _mm256_loadu_si256(pi);
                let nearer = _mm256_castps_si256(_mm256_cmp_ps::<_CMP_GT_OQ>(d, old_d));
                let win = _mm256_and_si256(_mm256_and_si256(valid, inside), nearer);
                _mm256_storeu_ps(pd, _mm256_blendv_ps(old_d, d, _mm256_castsi256_ps(win)));
                _mm256_storeu_si256(pi, _mm256_blendv_epi8(old_i, idv, win));
                r0 = _mm256_add_epi32(r0, y0s);
                r1 = _mm256_add_epi32(r1, y1s);
                r2 = _mm256_add_epi32(r2, y2s);
            }
            return;
        }
        let step8 = |k: usize| _mm256_set1_epi32(sx[k].wrapping_mul(8));
        let (s0, s1, s2) = (step8(0), step8(1), step8(2));
        for r in 0..rows {
            let dyv = _mm256_set1_ps(row_d(r));
            let (mut e0, mut e1, mut e2) = (r0, r1, r2);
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
            r0 = _mm256_add_epi32(r0, y0s);
            r1 = _mm256_add_epi32(r1, y1s);
            r2 = _mm256_add_epi32(r2, y2s);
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
