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

use super::math::sincos;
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

/// Expands to a `match` on `(integrator, heading)` calling `$f::<$s, I, H>(args)` with the matching
/// const parameters, so the hot loops are compiled once per combination.
macro_rules! mono {
    ($integrator:expr, $heading:expr, $f:ident::<$s:ty>($($arg:expr),* $(,)?)) => {{
        use $crate::dynamics::Heading as Hd;
        use $crate::integrate::Integrator as In;
        use $crate::fast::kernel::{EULER, HEUN, RK4};
        match ($integrator, $heading) {
            (In::Heun, Hd::X) => $f::<$s, HEUN, 0>($($arg),*),
            (In::Heun, Hd::Y) => $f::<$s, HEUN, 1>($($arg),*),
            (In::Heun, Hd::Z) => $f::<$s, HEUN, 2>($($arg),*),
            (In::Rk4, Hd::X) => $f::<$s, RK4, 0>($($arg),*),
            (In::Rk4, Hd::Y) => $f::<$s, RK4, 1>($($arg),*),
            (In::Rk4, Hd::Z) => $f::<$s, RK4, 2>($($arg),*),
            (In::Euler, Hd::X) => $f::<$s, EULER, 0>($($arg),*),
            (In::Euler, Hd::Y) => $f::<$s, EULER, 1>($($arg),*),
            (In::Euler, Hd::Z) => $f::<$s, EULER, 2>($($arg),*),
        }
    }};
}
pub(crate) use mono;

#[inline(always)]
fn rhs<S: Simd, const H: usize>(s: S, p: &Coeffs<S::V>, u: &[S::V; 5]) -> [S::V; 5] {
    let (sx, cx) = sincos(s, u[0]);
    let (sy, cy) = sincos(s, u[1]);
    let (sz, cz) = sincos(s, u[2]);
    let (st, ct) = match H {
        0 => (sx, cx),
        1 => (sy, cy),
        _ => (sz, cz),
    };
    [
        s.fma(p.a, sz, s.mul(p.c, cy)),
        s.fma(p.b, sx, s.mul(p.a, cz)),
        s.fma(p.c, sy, s.mul(p.b, cx)),
        s.mul(p.v, ct),
        s.mul(p.v, st),
    ]
}

/// One step of integrator `I` with heading `H` on a vector of states.
#[inline(always)]
pub(crate) fn step<S: Simd, const I: u8, const H: usize>(
    s: S,
    p: &Coeffs<S::V>,
    u: &mut [S::V; 5],
) {
    match I {
        HEUN => {
            let f = rhs::<S, H>(s, p, u);
            let u1: [S::V; 5] = std::array::from_fn(|i| s.fma(p.h, f[i], u[i]));
            let g = rhs::<S, H>(s, p, &u1);
            for i in 0..5 {
                u[i] = s.fma(p.h2, s.add(f[i], g[i]), u[i]);
            }
        }
        RK4 => {
            let k1 = rhs::<S, H>(s, p, u);
            let t: [S::V; 5] = std::array::from_fn(|i| s.fma(p.h2, k1[i], u[i]));
            let k2 = rhs::<S, H>(s, p, &t);
            let t: [S::V; 5] = std::array::from_fn(|i| s.fma(p.h2, k2[i], u[i]));
            let k3 = rhs::<S, H>(s, p, &t);
            let t: [S::V; 5] = std::array::from_fn(|i| s.fma(p.h, k3[i], u[i]));
            let k4 = rhs::<S, H>(s, p, &t);
            for i in 0..5 {
                let sum = s.fma(p.two, s.add(k2[i], k3[i]), s.add(k1[i], k4[i]));
                u[i] = s.fma(p.h6, sum, u[i]);
            }
        }
        _ => {
            let f = rhs::<S, H>(s, p, u);
            for i in 0..5 {
                u[i] = s.fma(p.h, f[i], u[i]);
            }
        }
    }
}

/// Integrates `init.len()` trajectories (a multiple of `S::LANES`, at most [`super::LANES`])
/// for `n` steps, writing the positions lane-major: `xt[l · stride + i]`, `yt[l · stride + i]` for
/// lane `l` and step `i`. `stride` must be a multiple of 8 and at least `n + 1`; the rows from
/// `n + 1` to the next multiple of `S::LANES` are overwritten with unspecified values.
///
/// The positions of `S::LANES` steps are collected in a small tile (across the lanes, as the
/// integrator produces them) and transposed into the lane-major rows.
#[inline(always)]
pub(crate) fn integrate_block<S: Simd, const I: u8, const H: usize>(
    s: S,
    p: &Params,
    init: &[[f64; 5]],
    n: usize,
    xt: &mut [f64],
    yt: &mut [f64],
    stride: usize,
) {
    const MAXV: usize = super::LANES;
    let m = init.len();
    let l = S::LANES;
    assert!(m <= MAXV && m.is_multiple_of(l) && m > 0);
    assert!(stride.is_multiple_of(8) && stride > n);
    assert!(xt.len() >= m * stride && yt.len() >= m * stride);
    let nv = m / l;
    let co = Coeffs::new(s, p);
    let mut st = [[s.splat(0.0); 5]; MAXV];
    for (v, sv) in st.iter_mut().enumerate().take(nv) {
        for (c, comp) in sv.iter_mut().enumerate() {
            let col: [f64; MAXV] = std::array::from_fn(|j| init.get(j).map_or(0.0, |u| u[c]));
            *comp = s.load(&col[v * l..]);
        }
    }
    // Tile rows of MAXV lanes; row `i % l` holds step `i`.
    let mut tx = [0.0; 8 * MAXV];
    let mut ty = [0.0; 8 * MAXV];
    for (j, u) in init.iter().enumerate() {
        tx[j] = u[3];
        ty[j] = u[4];
    }
    for i in 0..=n {
        let slot = i % l;
        if i > 0 {
            for (v, sv) in st.iter_mut().enumerate().take(nv) {
                step::<S, I, H>(s, &co, sv);
                s.store(sv[3], &mut tx[slot * MAXV + v * l..]);
                s.store(sv[4], &mut ty[slot * MAXV + v * l..]);
            }
        }
        if slot == l - 1 || i == n {
            let row = i - slot;
            for v in 0..nv {
                let lanes = v * l * stride + row;
                s.transpose(&tx[v * l..], MAXV, &mut xt[lanes..], stride);
                s.transpose(&ty[v * l..], MAXV, &mut yt[lanes..], stride);
            }
        }
    }
}

/// One trajectory in lane 0 of a vector (all lanes compute the same): calls `visit(i, state)` for
/// the start and each of `n` steps.
#[inline(always)]
pub(crate) fn single<S: Simd, const I: u8, const H: usize>(
    s: S,
    p: &Params,
    init: [f64; 5],
    n: usize,
    visit: &mut impl FnMut(usize, &[f64; 5]),
) {
    let co = Coeffs::new(s, p);
    let mut u = init.map(|x| s.splat(x));
    visit(0, &init);
    for i in 1..=n {
        step::<S, I, H>(s, &co, &mut u);
        visit(i, &u.map(|v| s.first(v)));
    }
}

/// One step of one state.
#[inline(always)]
pub(crate) fn advance<S: Simd, const I: u8, const H: usize>(s: S, p: &Params, u: &mut [f64; 5]) {
    let co = Coeffs::new(s, p);
    let mut v = u.map(|x| s.splat(x));
    step::<S, I, H>(s, &co, &mut v);
    *u = v.map(|x| s.first(x));
}
