//! The Arnold robot's right-hand side and one-step methods on vectors of states
//! (structure of arrays: one vector per state component, one lane per trajectory).
//!
//! Operation order of fast mode (every lane, every path):
//! - `f(u)`: `(sx, cx) = sincos(x)`, likewise y and z; `f0 = fma(A, sz, C·cy)`,
//!   `f1 = fma(B, sx, A·cz)`, `f2 = fma(C, sy, B·cx)`, `f3 = v·cos θ`, `f4 = v·sin θ` (θ's sin and
//!   cos are the ones already computed for x, y or z).
//! - Heun: `u1 = fma(h, f(u), u)`, `u ← fma(h/2, f(u) + f(u1), u)`.
//! - RK4: `k1 = f(u)`, `k2 = f(fma(h/2, k1, u))`, `k3 = f(fma(h/2, k2, u))`,
//!   `k4 = f(fma(h, k3, u))`, `u ← fma(h/6, fma(2, k2 + k3, k1 + k4), u)`.
//! - Euler: `u ← fma(h, f(u), u)`.
//!
//! The polynomial sincos is used only where its reduction is proven and tested (arguments within
//! [`TRIG_LIMIT`] in magnitude; see `math.rs`): a step whose x, y or z exceeds
//! `TRIG_LIMIT − 2 h (|A| + |B| + |C|)` in magnitude at its start (so that a stage could leave the
//! range), or is not finite, evaluates all its sines and cosines with std `sin`/`cos` instead,
//! in the same operation order. The rule depends on the lane's own state only, so a trajectory
//! still gives the same bits alone, in any lane of any block, and on every path.

use super::math::sincos_k;
use super::simd::Simd;

pub(crate) const HEUN: u8 = 0;
pub(crate) const RK4: u8 = 1;
pub(crate) const EULER: u8 = 2;

/// Scalar parameters of the robot (see [`super::Kernel`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Params {
    pub a: f64,
    pub b: f64,
    pub c: f64,
    pub speed: f64,
    pub step: f64,
}

/// Largest magnitude of an argument of the polynomial sincos in the kernels (see the module
/// documentation): 10^9, the range over which its accuracy is measured.
pub(crate) const TRIG_LIMIT: f64 = 1e9;

impl Params {
    /// Bound on |x|, |y|, |z| at the start of a step for the polynomial sincos: every stage of
    /// the step moves them by at most `h (|A| + |B| + |C|)`; the factor 2 covers rounding. May be
    /// `−inf` or NaN (huge parameters), and then every step uses std.
    #[inline(always)]
    pub(crate) fn trig_bound(&self) -> f64 {
        TRIG_LIMIT - 2.0 * self.reach()
    }

    /// `h (|A| + |B| + |C|)`: the most one step moves a flow variable.
    #[inline(always)]
    fn reach(&self) -> f64 {
        self.step * (self.a.abs() + self.b.abs() + self.c.abs())
    }
}

/// The parameters broadcast to vectors.
#[derive(Clone, Copy)]
pub(crate) struct Coeffs<V> {
    a: V,
    b: V,
    c: V,
    v: V,
    h: V,
    h2: V,
    h6: V,
    two: V,
}

impl<V: Copy> Coeffs<V> {
    #[inline(always)]
    pub(crate) fn new<S: Simd<V = V>>(s: S, p: &Params) -> Self {
        Coeffs {
            a: s.splat(p.a),
            b: s.splat(p.b),
            c: s.splat(p.c),
            v: s.splat(p.speed),
            h: s.splat(p.step),
            h2: s.splat(p.step * 0.5),
            h6: s.splat(p.step / 6.0),
            two: s.splat(2.0),
        }
    }
}

/// `mono!(integrator, heading, |I, H| body)` evaluates `body` with the consts `I` (one of
/// [`HEUN`], [`RK4`], [`EULER`]) and `H` (the heading index) matching the runtime values, so that
/// each combination is compiled, and dispatched, on its own.
macro_rules! mono {
    ($integrator:expr, $heading:expr, |$i:ident, $h:ident| $body:expr) => {{
        use $crate::dynamics::Heading as Hd;
        use $crate::integrate::Integrator as In;
        match ($integrator, $heading) {
            (In::Heun, Hd::X) => mono!(@ $i = HEUN, $h = 0, $body),
            (In::Heun, Hd::Y) => mono!(@ $i = HEUN, $h = 1, $body),
            (In::Heun, Hd::Z) => mono!(@ $i = HEUN, $h = 2, $body),
            (In::Rk4, Hd::X) => mono!(@ $i = RK4, $h = 0, $body),
            (In::Rk4, Hd::Y) => mono!(@ $i = RK4, $h = 1, $body),
            (In::Rk4, Hd::Z) => mono!(@ $i = RK4, $h = 2, $body),
            (In::Euler, Hd::X) => mono!(@ $i = EULER, $h = 0, $body),
            (In::Euler, Hd::Y) => mono!(@ $i = EULER, $h = 1, $body),
            (In::Euler, Hd::Z) => mono!(@ $i = EULER, $h = 2, $body),
        }
    }};
    (@ $i:ident = $iv:ident, $h:ident = $hv:expr, $body:expr) => {{
        const $i: u8 = $crate::fast::kernel::$iv;
        const $h: usize = $hv;
        $body
    }};
}
pub(crate) use mono;

/// A state per component, for `K` vectors of lanes: `u[c][k]`.
pub(crate) type States<V, const K: usize> = [[V; K]; 5];

/// Sines and cosines of `K` vectors: the polynomial, or std `sin`/`cos` lane by lane if `STD`.
#[inline(always)]
fn trig<S: Simd, const K: usize, const STD: bool>(s: S, x: [S::V; K]) -> ([S::V; K], [S::V; K]) {
    if !STD {
        return sincos_k(s, x);
    }
    let (mut so, mut co) = (x, x);
    for k in 0..K {
        let (mut b, mut sb, mut cb) = ([0.0; 8], [0.0; 8], [0.0; 8]);
        s.store(x[k], &mut b);
        for j in 0..S::LANES {
            sb[j] = b[j].sin();
            cb[j] = b[j].cos();
        }
        so[k] = s.load(&sb);
        co[k] = s.load(&cb);
    }
    (so, co)
}

/// `|v| > bound`, or `v` is not a number.
#[inline(always)]
pub(crate) fn beyond(v: f64, bound: f64) -> bool {
    v.is_nan() || v.abs() > bound
}

/// Per vector, the lanes whose x, y or z is not within `bound` in magnitude (or not finite).
#[inline(always)]
fn outside<S: Simd, const K: usize>(s: S, u: &States<S::V, K>, bound: f64) -> [[bool; 8]; K] {
    let mut out = [[false; 8]; K];
    for uc in u.iter().take(3) {
        for (k, o) in out.iter_mut().enumerate() {
            let mut b = [0.0; 8];
            s.store(uc[k], &mut b);
            for j in 0..S::LANES {
                o[j] |= beyond(b[j], bound);
            }
        }
    }
    out
}

/// One step of the kernel's rule: std sines and cosines for the lanes that are [`outside`]
/// `bound` ([`Params::trig_bound`]), the polynomial for the others.
#[inline(always)]
fn step_ruled<S: Simd, const I: u8, const H: usize, const K: usize>(
    s: S,
    p: &Coeffs<S::V>,
    u: &mut States<S::V, K>,
    bound: f64,
) {
    let out = outside(s, u, bound);
    if !out.iter().flatten().any(|&o| o) {
        return step::<S, I, H, K, false>(s, p, u);
    }
    let mut exact = *u;
    step::<S, I, H, K, true>(s, p, &mut exact);
    step::<S, I, H, K, false>(s, p, u);
    for c in 0..5 {
        for k in 0..K {
            let (mut a, mut b) = ([0.0; 8], [0.0; 8]);
            s.store(u[c][k], &mut a);
            s.store(exact[c][k], &mut b);
            for j in 0..S::LANES {
                if out[k][j] {
                    a[j] = b[j];
                }
            }
            u[c][k] = s.load(&a);
        }
    }
}

#[inline(always)]
fn rhs<S: Simd, const H: usize, const K: usize, const STD: bool>(
    s: S,
    p: &Coeffs<S::V>,
    u: &States<S::V, K>,
) -> States<S::V, K> {
    let (sx, cx) = trig::<S, K, STD>(s, u[0]);
    let (sy, cy) = trig::<S, K, STD>(s, u[1]);
    let (sz, cz) = trig::<S, K, STD>(s, u[2]);
    let (st, ct) = match H {
        0 => (sx, cx),
        1 => (sy, cy),
        _ => (sz, cz),
    };
    // (Loops, not closures: a closure that is not inlined would lose the target features.)
    let mut f = [sx; 5];
    for k in 0..K {
        f[0][k] = s.fma(p.a, sz[k], s.mul(p.c, cy[k]));
        f[1][k] = s.fma(p.b, sx[k], s.mul(p.a, cz[k]));
        f[2][k] = s.fma(p.c, sy[k], s.mul(p.b, cx[k]));
        f[3][k] = s.mul(p.v, ct[k]);
        f[4][k] = s.mul(p.v, st[k]);
    }
    f
}

/// `fma(h, f, u)` component-wise.
#[inline(always)]
fn axpy<S: Simd, const K: usize>(
    s: S,
    h: S::V,
    f: &States<S::V, K>,
    u: &States<S::V, K>,
) -> States<S::V, K> {
    let mut out = *u;
    for c in 0..5 {
        for k in 0..K {
            out[c][k] = s.fma(h, f[c][k], u[c][k]);
        }
    }
    out
}

/// One step of integrator `I` with heading `H` on `K` vectors of states (std sines and cosines if
/// `STD`; the kernels choose per lane with [`step_ruled`]).
#[inline(always)]
pub(crate) fn step<S: Simd, const I: u8, const H: usize, const K: usize, const STD: bool>(
    s: S,
    p: &Coeffs<S::V>,
    u: &mut States<S::V, K>,
) {
    match I {
        HEUN => {
            let f = rhs::<S, H, K, STD>(s, p, u);
            let g = rhs::<S, H, K, STD>(s, p, &axpy(s, p.h, &f, u));
            for c in 0..5 {
                for k in 0..K {
                    u[c][k] = s.fma(p.h2, s.add(f[c][k], g[c][k]), u[c][k]);
                }
            }
        }
        RK4 => {
            let k1 = rhs::<S, H, K, STD>(s, p, u);
            let k2 = rhs::<S, H, K, STD>(s, p, &axpy(s, p.h2, &k1, u));
            let k3 = rhs::<S, H, K, STD>(s, p, &axpy(s, p.h2, &k2, u));
            let k4 = rhs::<S, H, K, STD>(s, p, &axpy(s, p.h, &k3, u));
            for c in 0..5 {
                for k in 0..K {
                    let sum = s.fma(p.two, s.add(k2[c][k], k3[c][k]), s.add(k1[c][k], k4[c][k]));
                    u[c][k] = s.fma(p.h6, sum, u[c][k]);
                }
            }
        }
        _ => {
            let f = rhs::<S, H, K, STD>(s, p, u);
            *u = axpy(s, p.h, &f, u);
        }
    }
}

/// Integrates `init.len()` trajectories (a multiple of `S::LANES`, at most [`super::LANES`])
/// for `n` steps, writing the positions lane-major: `xt[l · stride + i]`, `yt[l · stride + i]` for
/// lane `l` and step `i`, and the same rounded to f32 into `xt32`, `yt32` unless they are empty.
/// `stride` must be a multiple of 8 and at least `n + 1`; the rows from `n + 1` to the next
/// multiple of `S::LANES` are overwritten with unspecified values.
///
/// The positions of `S::LANES` steps are collected in a small tile (across the lanes, as the
/// integrator produces them) and transposed into the lane-major rows.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn integrate_block<S: Simd, const I: u8, const H: usize>(
    s: S,
    p: &Params,
    init: &[[f64; 5]; super::LANES],
    n: usize,
    xt: &mut [f64],
    yt: &mut [f64],
    xt32: &mut [f32],
    yt32: &mut [f32],
    stride: usize,
) {
    let mut state = *init;
    integrate_chunk::<S, I, H>(s, p, &mut state, 0, n, xt, yt, xt32, yt32, stride);
}

/// A piece of [`integrate_block`]: `state` holds each lane's state at step `from − 1` (its
/// initial state when `from` is 0) and is left at step `to`; the positions of steps
/// `from..=to` are written as `integrate_block` writes steps `0..=to − from` (`stride` at least
/// `to − from + 1`). `from` must be a multiple of 8: the pieces `0..=7`, `8..=15`, … (each a
/// multiple of 8 steps long but the last) give, one after another, the bits of the whole block,
/// as the rule of `step_ruled` is checked at the same steps from the same states.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn integrate_chunk<S: Simd, const I: u8, const H: usize>(
    s: S,
    p: &Params,
    state: &mut [[f64; 5]; super::LANES],
    from: usize,
    to: usize,
    xt: &mut [f64],
    yt: &mut [f64],
    xt32: &mut [f32],
    yt32: &mut [f32],
    stride: usize,
) {
    // All the block's vectors advance together (K = LANES / S::LANES, a constant per path).
    match S::LANES {
        8 => integrate_k::<S, I, H, 2>(s, p, state, from, to, xt, yt, xt32, yt32, stride),
        4 => integrate_k::<S, I, H, 4>(s, p, state, from, to, xt, yt, xt32, yt32, stride),
        _ => {
            assert_eq!(S::LANES, 1);
            integrate_k::<S, I, H, { super::LANES }>(
                s, p, state, from, to, xt, yt, xt32, yt32, stride,
            )
        }
    }
}

#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn integrate_k<S: Simd, const I: u8, const H: usize, const K: usize>(
    s: S,
    p: &Params,
    init: &mut [[f64; 5]; super::LANES],
    from: usize,
    n: usize,
    xt: &mut [f64],
    yt: &mut [f64],
    xt32: &mut [f32],
    yt32: &mut [f32],
    stride: usize,
) {
    const M: usize = super::LANES;
    let l = S::LANES;
    assert_eq!(K * l, M);
    assert!(from.is_multiple_of(8) && from <= n);
    assert!(stride.is_multiple_of(8) && stride > n - from);
    assert!(xt.len() >= M * stride && yt.len() >= M * stride);
    let f32s = !xt32.is_empty();
    assert!(!f32s || (xt32.len() >= M * stride && yt32.len() >= M * stride));
    let co = Coeffs::new(s, p);
    let mut u: States<S::V, K> = [[s.splat(0.0); K]; 5];
    for (c, uc) in u.iter_mut().enumerate() {
        let mut col = [0.0; M];
        for (j, v) in init.iter().enumerate() {
            col[j] = v[c];
        }
        for (k, uck) in uc.iter_mut().enumerate() {
            *uck = s.load(&col[k * l..]);
        }
    }
    // Tile rows of M lanes; row `i % l` holds step `i`.
    let mut tx = [0.0; 8 * M];
    let mut ty = [0.0; 8 * M];
    if from == 0 {
        for (j, v) in init.iter().enumerate() {
            tx[j] = v[3];
            ty[j] = v[4];
        }
    }
    // The rule of `step_ruled`, checked once per tile: a tile whose lanes start within
    // `tile_bound` stays within `bound` for its (at most 8) steps, so it takes the plain step.
    let bound = p.trig_bound();
    let tile_bound = bound - 16.0 * p.reach();
    let mut ruled = false;
    for i in from..=n {
        let slot = i % l;
        if slot == 0 {
            ruled = outside(s, &u, tile_bound).iter().flatten().any(|&o| o);
        }
        if i > 0 {
            if ruled {
                step_ruled::<S, I, H, K>(s, &co, &mut u, bound);
            } else {
                step::<S, I, H, K, false>(s, &co, &mut u);
            }
            for k in 0..K {
                s.store(u[3][k], &mut tx[slot * M + k * l..]);
                s.store(u[4][k], &mut ty[slot * M + k * l..]);
            }
        }
        if slot == l - 1 || i == n {
            let row = i - slot - from;
            for k in 0..K {
                let lanes = k * l * stride + row;
                let (x32, y32): (&mut [f32], &mut [f32]) = if f32s {
                    (&mut xt32[lanes..], &mut yt32[lanes..])
                } else {
                    (&mut [], &mut [])
                };
                s.transpose(&tx[k * l..], M, &mut xt[lanes..], x32, stride);
                s.transpose(&ty[k * l..], M, &mut yt[lanes..], y32, stride);
            }
        }
    }
    // The states at step n, for the next piece.
    for (c, uc) in u.iter().enumerate() {
        let mut col = [0.0; M];
        for (k, uck) in uc.iter().enumerate() {
            s.store(*uck, &mut col[k * l..]);
        }
        for (j, v) in init.iter_mut().enumerate() {
            v[c] = col[j];
        }
    }
}

/// One trajectory in lane 0 of a vector (all lanes compute the same): calls `visit(i, state)` for
/// the start and each of `n` steps, stopping at the first error it returns.
#[inline(always)]
pub(crate) fn single<S: Simd, const I: u8, const H: usize>(
    s: S,
    p: &Params,
    init: [f64; 5],
    n: usize,
    visit: &mut impl FnMut(usize, &[f64; 5]) -> crate::error::Result<()>,
) -> crate::error::Result<()> {
    let co = Coeffs::new(s, p);
    let mut u: States<S::V, 1> = [[s.splat(0.0)]; 5];
    for c in 0..5 {
        u[c][0] = s.splat(init[c]);
    }
    visit(0, &init)?;
    let mut out = init;
    let bound = p.trig_bound();
    for i in 1..=n {
        step_ruled::<S, I, H, 1>(s, &co, &mut u, bound);
        for c in 0..5 {
            out[c] = s.first(u[c][0]);
        }
        visit(i, &out)?;
    }
    Ok(())
}

/// One step of one state.
#[inline(always)]
pub(crate) fn advance<S: Simd, const I: u8, const H: usize>(s: S, p: &Params, u: &mut [f64; 5]) {
    let co = Coeffs::new(s, p);
    let mut v: States<S::V, 1> = [[s.splat(0.0)]; 5];
    for c in 0..5 {
        v[c][0] = s.splat(u[c]);
    }
    step_ruled::<S, I, H, 1>(s, &co, &mut v, p.trig_bound());
    for c in 0..5 {
        u[c] = s.first(v[c][0]);
    }
}
