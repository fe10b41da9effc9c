//! A minimal SIMD abstraction: one zero-sized token type per instruction set, whose methods are
//! `#[inline(always)]` wrappers of `std::arch` intrinsics (or plain scalar code).
//!
//! The kernels of this module are written once, generic over [`Simd`], and monomorphised inside
//! `#[target_feature]` functions (see [`super::dispatch`]), so every path performs the same IEEE
//! operations in the same order on every lane: `add`, `sub`, `mul`, fused `fma`/`fnma` (always
//! fused, on every path), `min`/`max` with the x86 `minpd`/`maxpd` semantics, and exact bit
//! manipulations. Results are therefore bit-identical across paths.
//!
//! The binning primitives (`cells`, `bin_run`, `bin_run32`) are the exception: they produce
//! integers that are exact by construction (see `search.rs`), so each path may compute them its
//! own way.
//!
//! A token can only be obtained where its instruction set is known to be available: [`Scalar`]
//! anywhere, [`Avx2`] and [`Avx512`] through `unsafe fn new_unchecked`, called by the dispatcher
//! after runtime detection.
//!
//! Generic kernels use plain loops rather than closures (`array::from_fn`, `map`) around these
//! methods: a closure that LLVM does not inline is compiled without the target features, and every
//! intrinsic inside it becomes a function call.

/// The lane-wise operations the fast kernels need.
pub(crate) trait Simd: Copy {
    /// Number of f64 lanes of [`Simd::V`].
    const LANES: usize;
    /// A vector of `LANES` f64.
    type V: Copy;

    fn splat(self, x: f64) -> Self::V;
    /// Loads `src[..LANES]` (panics if `src` is shorter).
    fn load(self, src: &[f64]) -> Self::V;
    /// Stores into `dst[..LANES]` (panics if `dst` is shorter).
    fn store(self, v: Self::V, dst: &mut [f64]);
    /// Lane 0.
    fn first(self, v: Self::V) -> f64;

    fn add(self, a: Self::V, b: Self::V) -> Self::V;
    fn sub(self, a: Self::V, b: Self::V) -> Self::V;
    fn mul(self, a: Self::V, b: Self::V) -> Self::V;
    /// `a * b + c` with one rounding.
    fn fma(self, a: Self::V, b: Self::V, c: Self::V) -> Self::V;
    /// `c - a * b` with one rounding.
    fn fnma(self, a: Self::V, b: Self::V, c: Self::V) -> Self::V;
    /// `if a < b { a } else { b }` (x86 `minpd`: the second operand when unordered or equal).
    fn min(self, a: Self::V, b: Self::V) -> Self::V;
    /// `if a > b { a } else { b }` (x86 `maxpd`).
    fn max(self, a: Self::V, b: Self::V) -> Self::V;
    /// `a` with the sign bit of `b` OR-ed into it: `a` where `b` is non-negative, `-|a|` where
    /// `b` has its sign bit set (the sincos uses it to keep `sin(-0) = -0`).
    fn or_sign(self, a: Self::V, b: Self::V) -> Self::V;

    /// The quadrant fix-up of the sincos: `t` holds `k mod 4` in the two low bits of its mantissa
    /// (it is `x · 2/π + 1.5·2^52`), `(s, c)` are sin and cos of the reduced argument. Returns
    /// `(sin x, cos x)`: swap if `k` is odd, negate sin if `k & 2`, negate cos if `(k + 1) & 2`.
    fn quadrant(self, t: Self::V, s: Self::V, c: Self::V) -> (Self::V, Self::V);

    /// Cell indices of `LANES` points (see [`CellParams`]) into `idx[..LANES]`; returns the bit
    /// mask of the lanes whose index may differ from the exact Map by rounding (their entries in
    /// `idx` must then be recomputed exactly by the caller).
    fn cells(self, x: Self::V, y: Self::V, p: &CellParams<Self::V>, idx: &mut [i32]) -> u32;

    /// Marks in `grid` the cells of the points `(x[i], y[i])` of one trajectory, `x.len()` a
    /// multiple of `LANES` (one vector holds `LANES` consecutive points). `exact(i)` must return
    /// the exact flat index of a point flagged by [`Simd::cells`]. A path may skip the store of an
    /// index equal to the previous point's.
    #[inline(always)]
    fn bin_run(
        self,
        x: &[f64],
        y: &[f64],
        p: &CellParams<Self::V>,
        grid: &mut CellGrid,
        exact: &mut impl FnMut(usize) -> i32,
    ) {
        let mut idx = [0i32; 8];
        let l = Self::LANES;
        for (c, (xc, yc)) in x.chunks_exact(l).zip(y.chunks_exact(l)).enumerate() {
            let mut amb = self.cells(self.load(xc), self.load(yc), p, &mut idx);
            while amb != 0 {
                let j = amb.trailing_zeros() as usize;
                amb &= amb - 1;
                idx[j] = exact(c * l + j);
            }
            for &i in &idx[..l] {
                grid.cells[i as usize & GRID_MASK] = 1;
            }
        }
    }

    /// Transposes a `LANES × LANES` tile: `dst[j · stride + i] = src[i · src_stride + j]`, and
    /// likewise into `dst32` rounded to f32 unless `dst32` is empty.
    #[inline(always)]
    fn transpose(
        self,
        src: &[f64],
        src_stride: usize,
        dst: &mut [f64],
        dst32: &mut [f32],
        stride: usize,
    ) {
        let l = Self::LANES;
        for i in 0..l {
            for j in 0..l {
                dst[j * stride + i] = src[i * src_stride + j];
            }
        }
        if !dst32.is_empty() {
            for i in 0..l {
                for j in 0..l {
                    dst32[j * stride + i] = src[i * src_stride + j] as f32;
                }
            }
        }
    }

    /// Whether [`Simd::bin_run32`] is implemented (and worth it) on this path.
    const BIN32: bool = false;

    /// [`Simd::bin_run`] on f32 copies of the positions (`x.len()` a multiple of 16), with the
    /// parameters of [`CellParams32`]; `exact(i)` must return the exact flat index of point `i`.
    fn bin_run32(
        self,
        _x: &[f32],
        _y: &[f32],
        _p: &CellParams32,
        _grid: &mut CellGrid,
        _exact: &mut impl FnMut(usize) -> i32,
    ) {
        unreachable!("no f32 binning on this path")
    }
}

/// Parameters of the fast binning of one trajectory prefix (`super::search`), broadcast: for
/// axis x (y likewise) `m_x = fma(x, r_x, −c_x)` approximates `mapped_x / cell` (`c_x = lo_x · r_x`),
/// clamped to `[0.5, top_x]` with `top_x = nx − 0.5`. The flat index is
/// `trunc(fma(floor(m_y), nx, m_x))` `= floor(m_y) · nx + floor(m_x)`; a point is flagged when
/// `m_x` or `m_y` lies within `tol` of an integer (then either formula may be off by one).
#[derive(Clone, Copy)]
pub(crate) struct CellParams<V> {
    pub r_x: V,
    pub c_x: V,
    pub top_x: V,
    pub r_y: V,
    pub c_y: V,
    pub top_y: V,
    pub nx: V,
    pub tol: V,
    pub half: V,
}

/// [`CellParams`] in f32, for 16 points per AVX-512 vector (`super::search` bounds the error).
#[derive(Debug, Clone, Copy)]
pub(crate) struct CellParams32 {
    pub r_x: f32,
    pub c_x: f32,
    pub top_x: f32,
    pub r_y: f32,
    pub c_y: f32,
    pub top_y: f32,
    pub nx: f32,
    pub tol: f32,
}

const SIGN: u64 = 1 << 63;

/// Bytes of the covered-cell grid of the fast binning: a power of two, so that masking an index
/// (a no-op for the indices produced, all below `n_cells + 1 ≤ GRID_BYTES`) proves it in bounds.
pub(crate) const GRID_BYTES: usize = 1 << 14;
pub(crate) const GRID_MASK: usize = GRID_BYTES - 1;
/// Capacity of the index queue of [`CellGrid`] (a power of two).
pub(crate) const QUEUE: usize = 1024;

/// The covered cells of the fast binning, and a scratch queue of cell indices.
pub(crate) struct CellGrid {
    /// One byte per cell (1: covered), then the trash cell `n_cells`.
    pub cells: [u8; GRID_BYTES],
    pub queue: [i32; QUEUE + 16],
}

impl CellGrid {
    pub(crate) fn new() -> Box<CellGrid> {
        Box::new(CellGrid {
            cells: [0; GRID_BYTES],
            queue: [0; QUEUE + 16],
        })
    }
}

/// Portable scalar code: one lane.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Scalar;

impl Simd for Scalar {
    const LANES: usize = 1;
    type V = f64;

    #[inline(always)]
    fn splat(self, x: f64) -> f64 {
        x
    }
    #[inline(always)]
    fn load(self, src: &[f64]) -> f64 {
        src[0]
    }
    #[inline(always)]
    fn store(self, v: f64, dst: &mut [f64]) {
        dst[0] = v;
    }
    #[inline(always)]
    fn first(self, v: f64) -> f64 {
        v
    }
    #[inline(always)]
    fn add(self, a: f64, b: f64) -> f64 {
        a + b
    }
    #[inline(always)]
    fn sub(self, a: f64, b: f64) -> f64 {
        a - b
    }
    #[inline(always)]
    fn mul(self, a: f64, b: f64) -> f64 {
        a * b
    }
    #[inline(always)]
    fn fma(self, a: f64, b: f64, c: f64) -> f64 {
        a.mul_add(b, c)
    }
    #[inline(always)]
    fn fnma(self, a: f64, b: f64, c: f64) -> f64 {
        (-a).mul_add(b, c)
    }
    #[inline(always)]
    fn min(self, a: f64, b: f64) -> f64 {
        if a < b {
            a
        } else {
            b
        }
    }
    #[inline(always)]
    fn max(self, a: f64, b: f64) -> f64 {
        if a > b {
            a
        } else {
            b
        }
    }
    #[inline(always)]
    fn or_sign(self, a: f64, b: f64) -> f64 {
        f64::from_bits(a.to_bits() | (b.to_bits() & SIGN))
    }
    #[inline(always)]
    fn quadrant(self, t: f64, s: f64, c: f64) -> (f64, f64) {
        let q = t.to_bits();
        let (s1, c1) = if q & 1 != 0 { (c, s) } else { (s, c) };
        let sn = f64::from_bits(s1.to_bits() ^ ((q << 62) & SIGN));
        let cn = f64::from_bits(c1.to_bits() ^ (((q.wrapping_add(1)) << 62) & SIGN));
        (sn, cn)
    }
    #[inline(always)]
    fn cells(self, x: f64, y: f64, p: &CellParams<f64>, idx: &mut [i32]) -> u32 {
        let mx = self.min(self.max(x.mul_add(p.r_x, -p.c_x), p.half), p.top_x);
        let my = self.min(self.max(y.mul_add(p.r_y, -p.c_y), p.half), p.top_y);
        let near = |m: f64| (m - m.round_ties_even()).abs();
        let amb = near(mx).min(near(my)) < p.tol;
        idx[0] = my.floor().mul_add(p.nx, mx) as i32;
        amb as u32
    }
}

#[cfg(target_arch = "x86_64")]
pub(crate) use x86::{Avx2, Avx512};

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::{CellGrid, CellParams, CellParams32, Simd, GRID_MASK, QUEUE, SIGN};
    use std::arch::x86_64::*;

    /// AVX2 + FMA: 4 lanes.
    #[derive(Debug, Clone, Copy)]
    pub(crate) struct Avx2(());

    impl Avx2 {
        /// # Safety
        /// The CPU must support `avx2` and `fma`.
        #[inline(always)]
        pub(crate) unsafe fn new_unchecked() -> Self {
            Avx2(())
        }
    }

    // SAFETY (every `unsafe` block of this impl): an `Avx2` token exists only if the CPU
    // supports avx2 and fma; loads and stores go through slices of checked length.
    impl Simd for Avx2 {
        const LANES: usize = 4;
        type V = __m256d;

        #[inline(always)]
        fn splat(self, x: f64) -> __m256d {
            unsafe { _mm256_set1_pd(x) }
        }
        #[inline(always)]
        fn load(self, src: &[f64]) -> __m256d {
            let src = &src[..4];
            unsafe { _mm256_loadu_pd(src.as_ptr()) }
        }
        #[inline(always)]
        fn store(self, v: __m256d, dst: &mut [f64]) {
            let dst = &mut dst[..4];
            unsafe { _mm256_storeu_pd(dst.as_mut_ptr(), v) }
        }
        #[inline(always)]
        fn first(self, v: __m256d) -> f64 {
            unsafe { _mm256_cvtsd_f64(v) }
        }
        #[inline(always)]
        fn add(self, a: __m256d, b: __m256d) -> __m256d {
            unsafe { _mm256_add_pd(a, b) }
        }
        #[inline(always)]
        fn sub(self, a: __m256d, b: __m256d) -> __m256d {
            unsafe { _mm256_sub_pd(a, b) }
        }
        #[inline(always)]
        fn mul(self, a: __m256d, b: __m256d) -> __m256d {
            unsafe { _mm256_mul_pd(a, b) }
        }
        #[inline(always)]
        fn fma(self, a: __m256d, b: __m256d, c: __m256d) -> __m256d {
            unsafe { _mm256_fmadd_pd(a, b, c) }
        }
        #[inline(always)]
        fn fnma(self, a: __m256d, b: __m256d, c: __m256d) -> __m256d {
            unsafe { _mm256_fnmadd_pd(a, b, c) }
        }
        #[inline(always)]
        fn min(self, a: __m256d, b: __m256d) -> __m256d {
            unsafe { _mm256_min_pd(a, b) }
        }
        #[inline(always)]
        fn max(self, a: __m256d, b: __m256d) -> __m256d {
            unsafe { _mm256_max_pd(a, b) }
        }
        #[inline(always)]
        fn or_sign(self, a: __m256d, b: __m256d) -> __m256d {
            unsafe {
                let sign = _mm256_castsi256_pd(_mm256_set1_epi64x(SIGN as i64));
                _mm256_or_pd(a, _mm256_and_pd(b, sign))
            }
        }
        #[inline(always)]
        fn quadrant(self, t: __m256d, s: __m256d, c: __m256d) -> (__m256d, __m256d) {
            unsafe {
                let tb = _mm256_castpd_si256(t);
                let one = _mm256_set1_epi64x(1);
                let sign = _mm256_set1_epi64x(SIGN as i64);
                // blendv looks at the sign bit only: bit 0 of k moved there.
                let swap = _mm256_castsi256_pd(_mm256_slli_epi64::<63>(tb));
                let s1 = _mm256_blendv_pd(s, c, swap);
                let c1 = _mm256_blendv_pd(c, s, swap);
                let ss = _mm256_and_si256(_mm256_slli_epi64::<62>(tb), sign);
                let cs = _mm256_and_si256(_mm256_slli_epi64::<62>(_mm256_add_epi64(tb, one)), sign);
                (
                    _mm256_xor_pd(s1, _mm256_castsi256_pd(ss)),
                    _mm256_xor_pd(c1, _mm256_castsi256_pd(cs)),
                )
            }
        }
        #[inline(always)]
        fn cells(self, x: __m256d, y: __m256d, p: &CellParams<__m256d>, idx: &mut [i32]) -> u32 {
            let idx = &mut idx[..4];
            unsafe {
                let mx = _mm256_fmsub_pd(x, p.r_x, p.c_x);
                let my = _mm256_fmsub_pd(y, p.r_y, p.c_y);
                let mx = _mm256_min_pd(_mm256_max_pd(mx, p.half), p.top_x);
                let my = _mm256_min_pd(_mm256_max_pd(my, p.half), p.top_y);
                let fy = _mm256_round_pd::<{ _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC }>(my);
                let nx = _mm256_round_pd::<{ _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC }>(mx);
                let ny = _mm256_round_pd::<{ _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC }>(my);
                let abs = _mm256_castsi256_pd(_mm256_set1_epi64x(!SIGN as i64));
                let dx = _mm256_and_pd(_mm256_sub_pd(mx, nx), abs);
                let dy = _mm256_and_pd(_mm256_sub_pd(my, ny), abs);
                let d = _mm256_min_pd(dx, dy);
                let amb = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(d, p.tol)) as u32;
                let i = _mm256_fmadd_pd(fy, p.nx, mx);
                _mm_storeu_si128(idx.as_mut_ptr() as *mut __m128i, _mm256_cvttpd_epi32(i));
                amb
            }
        }
    }

    /// [`Simd::bin_run`] of [`Avx512`], compiled on its own so that its loop keeps its state in
    /// registers. Consecutive points mostly share a cell: only indices that differ from the
    /// previous point's are compressed into a queue, which is then stored into the grid.
    #[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2,fma,popcnt")]
    #[inline(never)]
    fn bin_run_avx512(
        s: Avx512,
        x: &[f64],
        y: &[f64],
        p: &CellParams<__m512d>,
        grid: &mut CellGrid,
        exact: &mut impl FnMut(usize) -> i32,
    ) {
        // Points per batch; a batch queues at most one index per point.
        const CAP: usize = QUEUE;
        let CellGrid { cells, queue } = grid;
        let mut prev = _mm256_set1_epi32(-1);
        for (b, (xb, yb)) in x.chunks(CAP).zip(y.chunks(CAP)).enumerate() {
            let mut qn = 0usize;
            for (c, (xc, yc)) in xb.chunks_exact(8).zip(yb.chunks_exact(8)).enumerate() {
                let (mut ii, amb) = s.cell_vec(s.load(xc), s.load(yc), p);
                if amb != 0 {
                    let mut buf = [0i32; 8];
                    // SAFETY: `buf` holds 8 i32.
                    unsafe { _mm256_storeu_si256(buf.as_mut_ptr() as *mut __m256i, ii) };
                    let mut m = amb as u32;
                    while m != 0 {
                        let j = m.trailing_zeros() as usize;
                        m &= m - 1;
                        buf[j] = exact(b * CAP + c * 8 + j);
                    }
                    // SAFETY: as above.
                    ii = unsafe { _mm256_loadu_si256(buf.as_ptr() as *const __m256i) };
                }
                // [prev[7], ii[0], …, ii[6]]: each point's predecessor.
                let before = _mm256_alignr_epi32::<7>(ii, prev);
                let changed = _mm256_cmpneq_epi32_mask(ii, before);
                prev = ii;
                // qn ≤ 8 c ≤ CAP − 8 here, so the mask changes nothing but proves the bounds.
                let dst = &mut queue[qn & (CAP - 1)..][..8];
                // SAFETY: `dst` holds 8 i32.
                unsafe {
                    _mm256_storeu_si256(
                        dst.as_mut_ptr() as *mut __m256i,
                        _mm256_maskz_compress_epi32(changed, ii),
                    )
                };
                qn += changed.count_ones() as usize;
            }
            // Stores four at a time; the last entry is repeated up to a multiple of four.
            if qn > 0 {
                let last = queue[qn - 1];
                queue[qn..qn + 3].fill(last);
            }
            for q in queue[..qn.div_ceil(4) * 4].chunks_exact(4) {
                for &c in q {
                    cells[c as usize & GRID_MASK] = 1;
                }
            }
        }
    }

    /// [`Simd::bin_run32`] of [`Avx512`]: [`bin_run_avx512`] with 16 f32 points per vector.
    #[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2,fma,popcnt")]
    #[inline(never)]
    fn bin_run32_avx512(
        x: &[f32],
        y: &[f32],
        p: &CellParams32,
        grid: &mut CellGrid,
        exact: &mut impl FnMut(usize) -> i32,
    ) {
        const CAP: usize = QUEUE;
        let CellGrid { cells, queue } = grid;
        let (rx, cx, tx) = (
            _mm512_set1_ps(p.r_x),
            _mm512_set1_ps(p.c_x),
            _mm512_set1_ps(p.top_x),
        );
        let (ry, cy, ty) = (
            _mm512_set1_ps(p.r_y),
            _mm512_set1_ps(p.c_y),
            _mm512_set1_ps(p.top_y),
        );
        let (nx, tol, half) = (
            _mm512_set1_ps(p.nx),
            _mm512_set1_ps(p.tol),
            _mm512_set1_ps(0.5),
        );
        let mut prev = _mm512_set1_epi32(-1);
        for (b, (xb, yb)) in x.chunks(CAP).zip(y.chunks(CAP)).enumerate() {
            let mut qn = 0usize;
            for (c, (xc, yc)) in xb.chunks_exact(16).zip(yb.chunks_exact(16)).enumerate() {
                let (xc, yc) = (&xc[..16], &yc[..16]);
                // SAFETY: `xc` and `yc` hold 16 f32.
                let (xv, yv) =
                    unsafe { (_mm512_loadu_ps(xc.as_ptr()), _mm512_loadu_ps(yc.as_ptr())) };
                let mx = _mm512_min_ps(_mm512_max_ps(_mm512_fmsub_ps(xv, rx, cx), half), tx);
                let my = _mm512_min_ps(_mm512_max_ps(_mm512_fmsub_ps(yv, ry, cy), half), ty);
                let fy = _mm512_roundscale_ps::<{ _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC }>(my);
                let ex = _mm512_reduce_ps::<{ _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC }>(mx);
                let ey = _mm512_reduce_ps::<{ _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC }>(my);
                let d = _mm512_range_ps::<0b1010>(ex, ey);
                let amb = _mm512_cmp_ps_mask::<_CMP_LT_OQ>(d, tol);
                let mut ii = _mm512_cvttps_epi32(_mm512_fmadd_ps(fy, nx, mx));
                if amb != 0 {
                    let mut buf = [0i32; 16];
                    // SAFETY: `buf` holds 16 i32.
                    unsafe { _mm512_storeu_si512(buf.as_mut_ptr() as *mut __m512i, ii) };
                    let mut m = amb as u32;
                    while m != 0 {
                        let j = m.trailing_zeros() as usize;
                        m &= m - 1;
                        buf[j] = exact(b * CAP + c * 16 + j);
                    }
                    // SAFETY: as above.
                    ii = unsafe { _mm512_loadu_si512(buf.as_ptr() as *const __m512i) };
                }
                // [prev[15], ii[0], …, ii[14]]: each point's predecessor.
                let before = _mm512_alignr_epi32::<15>(ii, prev);
                let changed = _mm512_cmpneq_epi32_mask(ii, before);
                prev = ii;
                // qn ≤ 16 c ≤ CAP − 16 here, so the mask changes nothing but proves the bounds.
                let dst = &mut queue[qn & (CAP - 1)..][..16];
                // SAFETY: `dst` holds 16 i32.
                unsafe {
                    _mm512_storeu_si512(
                        dst.as_mut_ptr() as *mut __m512i,
                        _mm512_maskz_compress_epi32(changed, ii),
                    )
                };
                qn += changed.count_ones() as usize;
            }
            if qn > 0 {
                let last = queue[qn - 1];
                queue[qn..qn + 3].fill(last);
            }
            for q in queue[..qn.div_ceil(4) * 4].chunks_exact(4) {
                for &c in q {
                    cells[c as usize & GRID_MASK] = 1;
                }
            }
        }
    }

    /// [`Simd::transpose`] of [`Avx512`]: an 8 × 8 tile in registers.
    #[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2,fma,popcnt")]
    #[inline]
    fn transpose_avx512(
        s: Avx512,
        src: &[f64],
        ss: usize,
        dst: &mut [f64],
        dst32: &mut [f32],
        ds: usize,
    ) {
        let mut r = [_mm512_setzero_pd(); 8];
        for (i, ri) in r.iter_mut().enumerate() {
            *ri = s.load(&src[i * ss..]);
        }
        // Pairs of rows interleaved: t[2k] = (r[2k][0], r[2k+1][0], r[2k][2], r[2k+1][2], …).
        let t = [
            _mm512_unpacklo_pd(r[0], r[1]),
            _mm512_unpackhi_pd(r[0], r[1]),
            _mm512_unpacklo_pd(r[2], r[3]),
            _mm512_unpackhi_pd(r[2], r[3]),
            _mm512_unpacklo_pd(r[4], r[5]),
            _mm512_unpackhi_pd(r[4], r[5]),
            _mm512_unpacklo_pd(r[6], r[7]),
            _mm512_unpackhi_pd(r[6], r[7]),
        ];
        // 128-bit blocks: 0x88 takes blocks (0, 2) of each source, 0xdd blocks (1, 3).
        let u = [
            _mm512_shuffle_f64x2::<0x88>(t[0], t[2]),
            _mm512_shuffle_f64x2::<0x88>(t[1], t[3]),
            _mm512_shuffle_f64x2::<0xdd>(t[0], t[2]),
            _mm512_shuffle_f64x2::<0xdd>(t[1], t[3]),
            _mm512_shuffle_f64x2::<0x88>(t[4], t[6]),
            _mm512_shuffle_f64x2::<0x88>(t[5], t[7]),
            _mm512_shuffle_f64x2::<0xdd>(t[4], t[6]),
            _mm512_shuffle_f64x2::<0xdd>(t[5], t[7]),
        ];
        let o = [
            _mm512_shuffle_f64x2::<0x88>(u[0], u[4]),
            _mm512_shuffle_f64x2::<0x88>(u[1], u[5]),
            _mm512_shuffle_f64x2::<0x88>(u[2], u[6]),
            _mm512_shuffle_f64x2::<0x88>(u[3], u[7]),
            _mm512_shuffle_f64x2::<0xdd>(u[0], u[4]),
            _mm512_shuffle_f64x2::<0xdd>(u[1], u[5]),
            _mm512_shuffle_f64x2::<0xdd>(u[2], u[6]),
            _mm512_shuffle_f64x2::<0xdd>(u[3], u[7]),
        ];
        for (j, v) in o.into_iter().enumerate() {
            s.store(v, &mut dst[j * ds..]);
        }
        if !dst32.is_empty() {
            for (j, v) in o.into_iter().enumerate() {
                let d = &mut dst32[j * ds..][..8];
                // SAFETY: `d` holds 8 f32.
                unsafe { _mm256_storeu_ps(d.as_mut_ptr(), _mm512_cvtpd_ps(v)) };
            }
        }
    }

    /// AVX-512 (F, DQ, VL) + FMA: 8 lanes.
    #[derive(Debug, Clone, Copy)]
    pub(crate) struct Avx512(());

    impl Avx512 {
        /// Flat cell indices (see [`CellParams`]) and the flagged lanes.
        #[inline(always)]
        fn cell_vec(self, x: __m512d, y: __m512d, p: &CellParams<__m512d>) -> (__m256i, u8) {
            // SAFETY: the token proves avx512f/dq.
            unsafe {
                let mx = _mm512_fmsub_pd(x, p.r_x, p.c_x);
                let my = _mm512_fmsub_pd(y, p.r_y, p.c_y);
                let mx = _mm512_min_pd(_mm512_max_pd(mx, p.half), p.top_x);
                let my = _mm512_min_pd(_mm512_max_pd(my, p.half), p.top_y);
                let fy = _mm512_roundscale_pd::<{ _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC }>(my);
                // m − round_nearest(m), exactly (M = 0 fraction bits, nearest, no exceptions).
                let rx = _mm512_reduce_pd::<{ _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC }>(mx);
                let ry = _mm512_reduce_pd::<{ _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC }>(my);
                // 0b1010: the smaller absolute value, sign cleared.
                let d = _mm512_range_pd::<0b1010>(rx, ry);
                let amb = _mm512_cmp_pd_mask::<_CMP_LT_OQ>(d, p.tol);
                let i = _mm512_fmadd_pd(fy, p.nx, mx);
                (_mm512_cvttpd_epi32(i), amb)
            }
        }

        /// # Safety
        /// The CPU must support `avx512f`, `avx512dq`, `avx512vl`, `avx2` and `fma`.
        #[inline(always)]
        pub(crate) unsafe fn new_unchecked() -> Self {
            Avx512(())
        }
    }

    // SAFETY (every `unsafe` block of this impl): an `Avx512` token exists only if the CPU
    // supports avx512f/dq/vl, avx2 and fma; loads and stores go through slices of checked length.
    impl Simd for Avx512 {
        const LANES: usize = 8;
        type V = __m512d;

        #[inline(always)]
        fn splat(self, x: f64) -> __m512d {
            unsafe { _mm512_set1_pd(x) }
        }
        #[inline(always)]
        fn load(self, src: &[f64]) -> __m512d {
            let src = &src[..8];
            unsafe { _mm512_loadu_pd(src.as_ptr()) }
        }
        #[inline(always)]
        fn store(self, v: __m512d, dst: &mut [f64]) {
            let dst = &mut dst[..8];
            unsafe { _mm512_storeu_pd(dst.as_mut_ptr(), v) }
        }
        #[inline(always)]
        fn first(self, v: __m512d) -> f64 {
            unsafe { _mm512_cvtsd_f64(v) }
        }
        #[inline(always)]
        fn add(self, a: __m512d, b: __m512d) -> __m512d {
            unsafe { _mm512_add_pd(a, b) }
        }
        #[inline(always)]
        fn sub(self, a: __m512d, b: __m512d) -> __m512d {
            unsafe { _mm512_sub_pd(a, b) }
        }
        #[inline(always)]
        fn mul(self, a: __m512d, b: __m512d) -> __m512d {
            unsafe { _mm512_mul_pd(a, b) }
        }
        #[inline(always)]
        fn fma(self, a: __m512d, b: __m512d, c: __m512d) -> __m512d {
            unsafe { _mm512_fmadd_pd(a, b, c) }
        }
        #[inline(always)]
        fn fnma(self, a: __m512d, b: __m512d, c: __m512d) -> __m512d {
            unsafe { _mm512_fnmadd_pd(a, b, c) }
        }
        #[inline(always)]
        fn min(self, a: __m512d, b: __m512d) -> __m512d {
            unsafe { _mm512_min_pd(a, b) }
        }
        #[inline(always)]
        fn max(self, a: __m512d, b: __m512d) -> __m512d {
            unsafe { _mm512_max_pd(a, b) }
        }
        #[inline(always)]
        fn or_sign(self, a: __m512d, b: __m512d) -> __m512d {
            unsafe {
                let sign = _mm512_set1_epi64(SIGN as i64);
                // 0xF8: a | (b & c)
                _mm512_castsi512_pd(_mm512_ternarylogic_epi64::<0xF8>(
                    _mm512_castpd_si512(a),
                    _mm512_castpd_si512(b),
                    sign,
                ))
            }
        }
        #[inline(always)]
        fn quadrant(self, t: __m512d, s: __m512d, c: __m512d) -> (__m512d, __m512d) {
            unsafe {
                let tb = _mm512_castpd_si512(t);
                let one = _mm512_set1_epi64(1);
                let sign = _mm512_set1_epi64(SIGN as i64);
                let swap = _mm512_test_epi64_mask(tb, one);
                let s1 = _mm512_castpd_si512(_mm512_mask_blend_pd(swap, s, c));
                let c1 = _mm512_castpd_si512(_mm512_mask_blend_pd(swap, c, s));
                let ss = _mm512_slli_epi64::<62>(tb);
                let cs = _mm512_slli_epi64::<62>(_mm512_add_epi64(tb, one));
                // 0x78: a ^ (b & c)
                (
                    _mm512_castsi512_pd(_mm512_ternarylogic_epi64::<0x78>(s1, ss, sign)),
                    _mm512_castsi512_pd(_mm512_ternarylogic_epi64::<0x78>(c1, cs, sign)),
                )
            }
        }
        #[inline(always)]
        fn cells(self, x: __m512d, y: __m512d, p: &CellParams<__m512d>, idx: &mut [i32]) -> u32 {
            let idx = &mut idx[..8];
            let (i, amb) = self.cell_vec(x, y, p);
            unsafe { _mm256_storeu_si256(idx.as_mut_ptr() as *mut __m256i, i) };
            amb as u32
        }

        #[inline(always)]
        fn bin_run(
            self,
            x: &[f64],
            y: &[f64],
            p: &CellParams<__m512d>,
            grid: &mut CellGrid,
            exact: &mut impl FnMut(usize) -> i32,
        ) {
            // SAFETY: the token proves the features of `bin_run_avx512`.
            unsafe { bin_run_avx512(self, x, y, p, grid, exact) }
        }

        #[inline(always)]
        fn transpose(
            self,
            src: &[f64],
            src_stride: usize,
            dst: &mut [f64],
            dst32: &mut [f32],
            stride: usize,
        ) {
            // SAFETY: the token proves the features of `transpose_avx512`.
            unsafe { transpose_avx512(self, src, src_stride, dst, dst32, stride) }
        }

        const BIN32: bool = true;

        #[inline(always)]
        fn bin_run32(
            self,
            x: &[f32],
            y: &[f32],
            p: &CellParams32,
            grid: &mut CellGrid,
            exact: &mut impl FnMut(usize) -> i32,
        ) {
            // SAFETY: the token proves the features of `bin_run32_avx512`.
            unsafe { bin_run32_avx512(x, y, p, grid, exact) }
        }
    }
}
