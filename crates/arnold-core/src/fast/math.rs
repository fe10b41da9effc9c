//! A vectorised f64 sincos: Cody–Waite reduction by π/2 with a three-part split of π/2 (each part
//! applied with a fused multiply-add), minimax polynomials for sin and cos on [−π/4, π/4], and the
//! quadrant fix-up. Both results of a lane come from one reduction.
//!
//! - Reduction: `k = round(x · 2/π)` by the `1.5·2^52` magic-number trick (which also leaves
//!   `k mod 4` in the low mantissa bits), `r = ((x − k·P1) − k·P2) − k·P3`. With P1 the double
//!   nearest π/2 the first FMA is exact for `|k| < 2^51`, and P1 + P2 + P3 is π/2 to about 160
//!   bits, so `r` is accurate to about one ulp for `|x|` up to about 3·10^15. Beyond that the
//!   magic-number rounding fails and the result is meaningless, so the kernels use this sincos
//!   only for arguments within `TRIG_LIMIT` = 10^9 (the range measured below) and std `sin`/`cos`
//!   beyond (see `kernel.rs`). A non-finite `x` gives NaN.
//! - Polynomials: the coefficients of the fdlibm kernels (`k_sin.c`, `k_cos.c`, Sun Microsystems
//!   1993, "freely granted"), minimax on |r| ≤ π/4 with an error below 2^−58:
//!   `sin r = r + r·z·(S1 + z S2 + … + z⁵ S6)` and `cos r = 1 − (z/2 − z²·(C1 + … + z⁵ C6))`,
//!   `z = r²`, the bracket of cos (below 0.31) rounded once before `1 − ·`. sin takes the sign
//!   bit of `r` before its last reduction step (it has that sign on the interval), so that
//!   `sin(−0) = −0` as in std.
//!
//! Measured (tests/fast.rs): max |fast − std| = 1.11e-16 (one ulp of values below 1) over
//! 3.5 million arguments with |x| up to 1e9; against correctly rounded values (mpmath) the worst
//! seen was 1.26 ulp, std's 0.50 ulp.

use super::simd::Simd;

/// 2/π.
pub(crate) const FRAC_2_PI: f64 = f64::from_bits(0x3fe45f306dc9c883);
/// 1.5 · 2^52: adding it rounds to an integer and leaves that integer in the low mantissa bits.
pub(crate) const MAGIC: f64 = 6755399441055744.0;
/// π/2 = P1 + P2 + P3 to about 160 bits.
pub(crate) const PIO2_1: f64 = f64::from_bits(0x3ff921fb54442d18);
pub(crate) const PIO2_2: f64 = f64::from_bits(0x3c91a62633145c07);
pub(crate) const PIO2_3: f64 = f64::from_bits(0xb91f1976b7ed8fbc);

const S1: f64 = f64::from_bits(0xbfc5555555555549);
const S2: f64 = f64::from_bits(0x3f8111111110f8a6);
const S3: f64 = f64::from_bits(0xbf2a01a019c161d5);
const S4: f64 = f64::from_bits(0x3ec71de357b1fe7d);
const S5: f64 = f64::from_bits(0xbe5ae5e68a2b9ceb);
const S6: f64 = f64::from_bits(0x3de5d93a5acfd57c);

const C1: f64 = f64::from_bits(0x3fa555555555554c);
const C2: f64 = f64::from_bits(0xbf56c16c16c15177);
const C3: f64 = f64::from_bits(0x3efa01a019cb1590);
const C4: f64 = f64::from_bits(0xbe927e4f809c52ad);
const C5: f64 = f64::from_bits(0x3e21ee9ebdb4b1c4);
const C6: f64 = f64::from_bits(0xbda8fae9be8838d4);

/// `(sin x, cos x)` lane-wise.
#[inline(always)]
pub(crate) fn sincos<S: Simd>(s: S, x: S::V) -> (S::V, S::V) {
    let ([sin], [cos]) = sincos_k(s, [x]);
    (sin, cos)
}

/// [`sincos`] of `K` vectors at once, operation by operation (the independent chains interleave,
/// which the out-of-order core needs to fill its pipelines); every lane sees the same operations.
#[inline(always)]
pub(crate) fn sincos_k<S: Simd, const K: usize>(s: S, x: [S::V; K]) -> ([S::V; K], [S::V; K]) {
    // One operation on each of the K vectors.
    // (Loops, not closures: a closure that is not inlined would lose the target features.)
    let zero = [s.splat(0.0); K];
    macro_rules! each {
        (|$i:ident| $e:expr) => {{
            let mut v = zero;
            for $i in 0..K {
                v[$i] = $e;
            }
            v
        }};
    }
    let c = |v: f64| s.splat(v);
    let t = each!(|i| s.fma(x[i], c(FRAC_2_PI), c(MAGIC)));
    let k = each!(|i| s.sub(t[i], c(MAGIC)));
    let r = each!(|i| s.fnma(k[i], c(PIO2_1), x[i]));
    let r2 = each!(|i| s.fnma(k[i], c(PIO2_2), r[i]));
    let r = each!(|i| s.fnma(k[i], c(PIO2_3), r2[i]));
    let z = each!(|i| s.mul(r[i], r[i]));

    let p = each!(|i| s.fma(c(S6), z[i], c(S5)));
    let p = each!(|i| s.fma(p[i], z[i], c(S4)));
    let p = each!(|i| s.fma(p[i], z[i], c(S3)));
    let p = each!(|i| s.fma(p[i], z[i], c(S2)));
    let p = each!(|i| s.fma(p[i], z[i], c(S1)));
    let sin = each!(|i| s.fma(s.mul(r[i], z[i]), p[i], r[i]));
    // sin(-0) = -0, as std: on |r| <= pi/4 sin r has the sign of r, so OR-ing in a sign bit that
    // is r's changes only a zero. The sign is taken from r2, which keeps x = -0 as -0 (the last
    // reduction step adds +0 = -0 * P3, P3 < 0, and turns it into +0). r2 and r differ by
    // |k P3| < 5e-25 within the polynomial's range, while the doubles there come no closer than
    // about 1e-18 to a multiple of pi/2 (the expected nearest of 2^62 doubles to 6.4e8
    // multiples), so their signs agree for every other argument (tests/fast.rs checks the sign
    // against std at the neighbours of multiples of pi/2).
    let sin = each!(|i| s.or_sign(sin[i], r2[i]));

    let q = each!(|i| s.fma(c(C6), z[i], c(C5)));
    let q = each!(|i| s.fma(q[i], z[i], c(C4)));
    let q = each!(|i| s.fma(q[i], z[i], c(C3)));
    let q = each!(|i| s.fma(q[i], z[i], c(C2)));
    let q = each!(|i| s.fma(q[i], z[i], c(C1)));
    // cos r = 1 − (z/2 − z² Q): the bracket (< 0.31) is rounded once, then 1 − it.
    let u = each!(|i| s.fnma(s.mul(z[i], z[i]), q[i], s.mul(c(0.5), z[i])));
    let cos = each!(|i| s.sub(c(1.0), u[i]));

    let (mut so, mut co) = (zero, zero);
    for i in 0..K {
        (so[i], co[i]) = s.quadrant(t[i], sin[i], cos[i]);
    }
    (so, co)
}
