//! A vectorised f64 sincos: Cody–Waite reduction by π/2 with a three-part split of π/2 (each part
//! applied with a fused multiply-add), then minimax polynomials for sin and cos on [−π/4, π/4]
//! and the quadrant fix-up.
//!
//! - Reduction: `k = round(x · 2/π)` by the `1.5·2^52` magic-number trick (which also leaves
//!   `k mod 4` in the low mantissa bits), `r = ((x − k·P1) − k·P2) − k·P3`. With P1 the double
//!   nearest π/2 the first FMA is exact for `|k| < 2^51`, so `r` is accurate to about one ulp up
//!   to `|x| ≈ 3·10^15`; beyond that the trick breaks and results are meaningless (not NaN-safe
//!   either: use std there). Non-finite `x` gives NaN.
//! - Polynomials: the fdlibm kernels (`k_sin.c`, `k_cos.c`, Sun Microsystems 1993, "freely
//!   granted"), whose minimax error on |r| ≤ π/4 is below 2^−58:
//!   `sin r ≈ r + r³ (S1 + z S2 + … + z⁵ S6)`, `cos r ≈ 1 − z/2 + z² (C1 + … + z⁵ C6)`, `z = r²`.
//!
//! Measured (tests/fast.rs): max |error| against std below 1.2e-16 for |x| ≤ 1e6.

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
    let t = s.fma(x, s.splat(FRAC_2_PI), s.splat(MAGIC));
    let k = s.sub(t, s.splat(MAGIC));
    let r = s.fnma(k, s.splat(PIO2_1), x);
    let r = s.fnma(k, s.splat(PIO2_2), r);
    let r = s.fnma(k, s.splat(PIO2_3), r);
    let z = s.mul(r, r);

    let p = s.fma(s.splat(S6), z, s.splat(S5));
    let p = s.fma(p, z, s.splat(S4));
    let p = s.fma(p, z, s.splat(S3));
    let p = s.fma(p, z, s.splat(S2));
    let p = s.fma(p, z, s.splat(S1));
    let sin = s.fma(s.mul(r, z), p, r);

    let q = s.fma(s.splat(C6), z, s.splat(C5));
    let q = s.fma(q, z, s.splat(C4));
    let q = s.fma(q, z, s.splat(C3));
    let q = s.fma(q, z, s.splat(C2));
    let q = s.fma(q, z, s.splat(C1));
    // cos r = 1 − (z/2 − z² Q): the bracket (< 0.31) is rounded once, then 1 − it.
    let u = s.fnma(s.mul(z, z), q, s.mul(s.splat(0.5), z));
    let cos = s.sub(s.splat(1.0), u);

    s.quadrant(t, sin, cos)
}
