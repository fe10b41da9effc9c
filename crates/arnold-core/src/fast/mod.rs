//! Fast mode ([`Mode::Fast`](crate::integrate::Mode)): the Arnold robot integrated with an own
//! vectorised polynomial sincos on structure-of-arrays blocks of trajectories, and Algorithm 1 with
//! integration and binning fused per block.
//!
//! # What fast mode covers
//!
//! Robots whose flow is the [`Arnold`] flow ([`Flow::as_arnold`]): any coefficients, heading
//! x/y/z, speed, step, [`ArnoldState`], and all three integrators (Heun, RK4, Euler, each with the
//! operation order documented in `kernel.rs`). For any other flow `Mode::Fast` is accepted and
//! behaves exactly like `Mode::Exact`. In fast mode [`Robot::advance`], [`Robot::for_each_state`],
//! [`Robot::states`], [`Robot::trajectory`], [`Robot::trajectory_into`] and
//! [`build_candidates`](crate::candidates::build_candidates) (hence the planner and the mirror
//! baseline, which use them) all follow the same per-step arithmetic, so a trajectory is
//! bit-identical whether it is computed alone, as any lane of any block, on any thread count or on
//! any [`Path`]. The Lyapunov analysis evaluates the flow and its Jacobian directly and is always
//! exact.
//!
//! Fast and exact trajectories agree to rounding at short horizons (about 1e-14 after 100 steps)
//! and then diverge, as any two codings of a chaotic flow do (docs/conventions.md#performance).
//!
//! # Layout
//!
//! The search hands rayon blocks of [`LANES`] = 16 starts. A block is integrated as
//! `16 / lanes` vectors (two on AVX-512, four on AVX2, sixteen scalars), advanced together
//! operation by operation so that their dependency chains interleave; the state is structure of
//! arrays (one vector per component). Every 8 steps the positions are transposed in registers into
//! one row per trajectory (f64, plus an f32 copy on AVX-512), which is all the block keeps. Each
//! trajectory is then scored horizon by horizon with SIMD along its points (see `search.rs` for
//! why the division-free binning gives exactly the cells of the Map). A single trajectory
//! ([`Robot::trajectory`] and friends) runs the same step on one vector whose lanes all hold it.
//!
//! # Dispatch
//!
//! [`active_path`] is [`set_forced_path`] if set, else the environment variable `ARNOLD_SIMD`
//! (`scalar`, `avx2`, `avx512`, read once; unknown or unsupported values are ignored), else the
//! best path [`is_x86_feature_detected!`] finds. Every path performs the same IEEE operations per
//! lane (fused multiply-adds everywhere: `f64::mul_add` on the scalar path, a library call where
//! the CPU lacks FMA), so all give the same bits.
//!
//! [`Arnold`]: crate::dynamics::Arnold
//! [`Flow::as_arnold`]: crate::dynamics::Flow::as_arnold
//! [`ArnoldState`]: crate::dynamics::ArnoldState
//! [`Robot::advance`]: crate::dynamics::Robot::advance
//! [`Robot::for_each_state`]: crate::dynamics::Robot::for_each_state
//! [`Robot::states`]: crate::dynamics::Robot::states
//! [`Robot::trajectory`]: crate::dynamics::Robot::trajectory
//! [`Robot::trajectory_into`]: crate::dynamics::Robot::trajectory_into

mod dispatch;
pub(crate) mod kernel;
mod math;
mod search;
mod simd;

pub use dispatch::{
    active_path, detected_path, env_path, forced_path, set_forced_path, supported_paths, Path,
};
pub(crate) use search::search;

use dispatch::{dispatch, Job};
use kernel::{mono, Params};
use simd::Simd;

use crate::dynamics::{Arnold, Flow, Robot};
use crate::error::{Error, Result};
use crate::integrate::Mode;

/// Trajectories per block of the fused search (two AVX-512 vectors, four AVX2 vectors).
pub const LANES: usize = 16;

const _: () = assert!(LANES == crate::records::BLOCK && LANES.is_multiple_of(8));

/// The fast-mode Arnold robot: a [`Robot<Arnold>`] (its fields are the robot's, through
/// `Deref`) whose steps are the fast kernel's, whatever its `mode` field says.
#[derive(Debug, Clone, PartialEq)]
pub struct Kernel(Robot<Arnold>);

impl std::ops::Deref for Kernel {
    type Target = Robot<Arnold>;
    fn deref(&self) -> &Robot<Arnold> {
        &self.0
    }
}

impl Kernel {
    /// The fast kernel of `robot` if its flow is the Arnold flow (whatever its mode).
    pub fn of<F: Flow>(robot: &Robot<F>) -> Option<Kernel> {
        robot.flow.as_arnold().map(|flow| {
            Kernel(Robot {
                flow: *flow,
                heading: robot.heading,
                speed: robot.speed,
                step: robot.step,
                integrator: robot.integrator,
                arnold_state: robot.arnold_state,
                mode: Mode::Fast,
            })
        })
    }

    pub(crate) fn params(&self) -> Params {
        Params {
            a: self.flow.a,
            b: self.flow.b,
            c: self.flow.c,
            speed: self.speed,
            step: self.step,
        }
    }

    /// One fast step of `u`, on the active path.
    pub fn advance(&self, u: &mut [f64; 5]) {
        self.advance_on(active_path(), u)
    }

    /// One fast step of `u` on `path` (panics if the CPU lacks `path`).
    pub fn advance_on(&self, path: Path, u: &mut [f64; 5]) {
        struct J<'a, const I: u8, const H: usize>(Params, &'a mut [f64; 5]);
        impl<const I: u8, const H: usize> Job for J<'_, I, H> {
            type Out = ();
            #[inline(always)]
            fn run<S: Simd>(self, s: S) {
                kernel::advance::<S, I, H>(s, &self.0, self.1)
            }
        }
        let p = self.params();
        mono!(self.integrator, self.heading, |I, H| dispatch(
            path,
            J::<I, H>(p, u)
        ))
    }

    /// Calls `visit(i, state)` for the start (i = 0) and each of `n` fast steps.
    pub fn for_each_state(&self, start: [f64; 2], n: usize, visit: impl FnMut(usize, &[f64; 5])) {
        self.for_each_state_on(active_path(), start, n, visit)
    }

    /// [`Kernel::for_each_state`] on `path` (panics if the CPU lacks `path`).
    pub fn for_each_state_on(
        &self,
        path: Path,
        start: [f64; 2],
        n: usize,
        mut visit: impl FnMut(usize, &[f64; 5]),
    ) {
        let _ = self.try_for_each_state_on(path, start, n, |i, u| {
            visit(i, u);
            Ok(())
        });
    }

    /// [`Kernel::for_each_state`], stopping at the first error `visit` returns.
    pub fn try_for_each_state(
        &self,
        start: [f64; 2],
        n: usize,
        visit: impl FnMut(usize, &[f64; 5]) -> Result<()>,
    ) -> Result<()> {
        self.try_for_each_state_on(active_path(), start, n, visit)
    }

    /// [`Kernel::try_for_each_state`] on `path` (panics if the CPU lacks `path`).
    pub fn try_for_each_state_on(
        &self,
        path: Path,
        start: [f64; 2],
        n: usize,
        mut visit: impl FnMut(usize, &[f64; 5]) -> Result<()>,
    ) -> Result<()> {
        struct J<'a, V, const I: u8, const H: usize>(Params, [f64; 5], usize, &'a mut V);
        impl<V: FnMut(usize, &[f64; 5]) -> Result<()>, const I: u8, const H: usize> Job for J<'_, V, I, H> {
            type Out = Result<()>;
            #[inline(always)]
            fn run<S: Simd>(self, s: S) -> Result<()> {
                let J(p, init, n, visit) = self;
                kernel::single::<S, I, H>(s, &p, init, n, visit)
            }
        }
        let (p, init) = (self.params(), self.initial_state(start));
        let visit = &mut visit;
        mono!(self.integrator, self.heading, |I, H| dispatch(
            path,
            J::<_, I, H>(p, init, n, visit)
        ))
    }

    /// The robot positions, `n + 1` rows, into `out` (cleared first).
    pub fn trajectory_into(&self, start: [f64; 2], n: usize, out: &mut Vec<[f64; 2]>) {
        self.trajectory_into_on(active_path(), start, n, out)
    }

    /// [`Kernel::trajectory_into`] on `path` (panics if the CPU lacks `path`).
    pub fn trajectory_into_on(
        &self,
        path: Path,
        start: [f64; 2],
        n: usize,
        out: &mut Vec<[f64; 2]>,
    ) {
        out.clear();
        out.reserve(n + 1);
        self.for_each_state_on(path, start, n, |_, u| out.push([u[3], u[4]]));
    }

    /// Integrates up to [`LANES`] trajectories at once for `n` steps. The positions are written
    /// lane-major into `xs` and `ys` (resized to `LANES · stride`): step `i` of `starts[l]` is at
    /// `l · stride + i`, with `stride` (returned) = `n + 1` rounded up to a multiple of 8; the
    /// padding rows hold unspecified values. Lanes past `starts.len()` repeat the last start.
    pub fn block_into(
        &self,
        starts: &[[f64; 2]],
        n: usize,
        xs: &mut Vec<f64>,
        ys: &mut Vec<f64>,
    ) -> Result<usize> {
        self.block_into_on(active_path(), starts, n, xs, ys)
    }

    /// [`Kernel::block_into`] on `path`.
    pub fn block_into_on(
        &self,
        path: Path,
        starts: &[[f64; 2]],
        n: usize,
        xs: &mut Vec<f64>,
        ys: &mut Vec<f64>,
    ) -> Result<usize> {
        if starts.is_empty() || starts.len() > LANES {
            return Err(Error::invalid(
                "starts",
                format!("{} rows", starts.len()),
                format!("1 to {LANES} rows"),
            ));
        }
        dispatch::check(path)?;
        let stride = stride_for(n).ok_or_else(|| Error::invalid("n", n, "a smaller horizon"))?;
        for v in [&mut *xs, &mut *ys] {
            let more = (LANES * stride).saturating_sub(v.len());
            crate::error::try_reserve(v, more, "a block of positions")?;
            v.resize(LANES * stride, 0.0);
        }
        let mut state = self.block_init(starts);
        self.integrate(path, &mut state, [0, n], xs, ys, stride);
        Ok(stride)
    }

    /// The initial states of a block integrated in pieces ([`Kernel::block_piece`]); lanes past
    /// `starts.len()` repeat the last start (`starts` must hold 1 to [`LANES`] rows).
    pub fn block_states(&self, starts: &[[f64; 2]]) -> Result<[[f64; 5]; LANES]> {
        if starts.is_empty() || starts.len() > LANES {
            return Err(Error::invalid(
                "starts",
                format!("{} rows", starts.len()),
                format!("1 to {LANES} rows"),
            ));
        }
        Ok(self.block_init(starts))
    }

    /// A piece of [`Kernel::block_into`]: steps `from..=to` of the block whose states at step
    /// `from − 1` (from [`Kernel::block_states`] when `from` is 0) are in `state`, which is left
    /// at step `to`. The positions are written as `block_into` writes steps `0..=to − from`
    /// (returns the stride). `from` must be a multiple of 8; pieces `0..=7`, `8..=15`, … (each a
    /// multiple of 8 steps long, but the last) give the whole block's bits, so a caller can stop
    /// integrating once it needs no more steps.
    pub fn block_piece(
        &self,
        state: &mut [[f64; 5]; LANES],
        from: usize,
        to: usize,
        xs: &mut Vec<f64>,
        ys: &mut Vec<f64>,
    ) -> Result<usize> {
        self.block_piece_on(active_path(), state, from, to, xs, ys)
    }

    /// [`Kernel::block_piece`] on `path`.
    pub fn block_piece_on(
        &self,
        path: Path,
        state: &mut [[f64; 5]; LANES],
        from: usize,
        to: usize,
        xs: &mut Vec<f64>,
        ys: &mut Vec<f64>,
    ) -> Result<usize> {
        if !from.is_multiple_of(8) || from > to {
            return Err(Error::invalid(
                "from",
                from,
                format!("a multiple of 8 at most to = {to}"),
            ));
        }
        dispatch::check(path)?;
        let stride =
            stride_for(to - from).ok_or_else(|| Error::invalid("to", to, "a smaller horizon"))?;
        for v in [&mut *xs, &mut *ys] {
            let more = (LANES * stride).saturating_sub(v.len());
            crate::error::try_reserve(v, more, "a block of positions")?;
            v.resize(LANES * stride, 0.0);
        }
        self.integrate(path, state, [from, to], xs, ys, stride);
        Ok(stride)
    }

    pub(crate) fn block_init(&self, starts: &[[f64; 2]]) -> [[f64; 5]; LANES] {
        let last = starts.len() - 1;
        std::array::from_fn(|l| self.initial_state(starts[l.min(last)]))
    }

    /// Steps `from..=to` (`steps = [from, to]`) of the block integration on `path` (supported)
    /// from `state` into lane-major rows of `stride` (see [`Kernel::block_piece`]).
    fn integrate(
        &self,
        path: Path,
        state: &mut [[f64; 5]; LANES],
        steps: [usize; 2],
        xs: &mut [f64],
        ys: &mut [f64],
        stride: usize,
    ) {
        struct J<'a, const I: u8, const H: usize>(
            Params,
            &'a mut [[f64; 5]; LANES],
            [usize; 2],
            &'a mut [f64],
            &'a mut [f64],
            usize,
        );
        impl<const I: u8, const H: usize> Job for J<'_, I, H> {
            type Out = ();
            #[inline(always)]
            fn run<S: Simd>(self, s: S) {
                let J(p, state, [from, to], xs, ys, stride) = self;
                kernel::integrate_chunk::<S, I, H>(
                    s,
                    &p,
                    state,
                    from,
                    to,
                    xs,
                    ys,
                    &mut [],
                    &mut [],
                    stride,
                )
            }
        }
        let p = self.params();
        mono!(self.integrator, self.heading, |I, H| dispatch(
            path,
            J::<I, H>(p, state, steps, xs, ys, stride)
        ))
    }
}

/// Most bytes of positions one block of the fused search keeps (per worker). Searches whose
/// largest horizon needs more score one trajectory at a time instead (same results, the speed of
/// [`Robot::trajectory`](crate::dynamics::Robot::trajectory), 16 bytes per step of memory), so the
/// block buffers never grow past this with the horizon.
pub const MAX_BLOCK_BYTES: usize = 64 << 20;

/// Bytes of positions per row of a block: f64 and f32 copies of x and y for [`LANES`] lanes.
const BLOCK_ROW_BYTES: usize = LANES * (8 + 8 + 4 + 4);

/// Whether a block of the fused search with largest horizon `n_max` fits [`MAX_BLOCK_BYTES`].
pub(crate) fn block_fits(n_max: usize) -> bool {
    stride_for(n_max).is_some_and(|rows| rows <= MAX_BLOCK_BYTES / BLOCK_ROW_BYTES)
}

/// Working memory of one worker of the fused search: the block, the grids, and the reference
/// scoring's trajectory and grid (used for lanes it defers).
pub(crate) fn search_bytes(
    ws: &crate::workplace::Workplace,
    search: &crate::records::Search,
) -> u128 {
    let rows = stride_for(search.n_max()).map_or(u128::MAX / 4, |r| r as u128);
    rows * BLOCK_ROW_BYTES as u128
        + std::mem::size_of::<simd::CellGrid>() as u128
        + crate::records::trajectory_bytes(ws, search)
}

/// Rows per lane of a block of `n` steps: `n + 1` rounded up to a multiple of 8.
pub(crate) fn stride_for(n: usize) -> Option<usize> {
    let rows = n.checked_add(1)?.div_ceil(8).checked_mul(8)?;
    rows.checked_mul(LANES).map(|_| rows)
}

/// `(sin x, cos x)` by the fast sincos (active path): the polynomial for `|x| <= 1e9`, std
/// `sin`/`cos` beyond (and for non-finite `x`), as in the kernels.
pub fn sincos(x: f64) -> (f64, f64) {
    let (mut s, mut c) = ([0.0], [0.0]);
    sincos_slice(&[x], &mut s, &mut c);
    (s[0], c[0])
}

/// Fills `sin[i], cos[i]` with the fast sincos of `x[i]` (active path). Panics if the lengths
/// differ.
pub fn sincos_slice(x: &[f64], sin: &mut [f64], cos: &mut [f64]) {
    sincos_slice_on(active_path(), x, sin, cos)
}

/// [`sincos_slice`] on `path` (panics if the CPU lacks `path` or the lengths differ).
pub fn sincos_slice_on(path: Path, x: &[f64], sin: &mut [f64], cos: &mut [f64]) {
    sincos_poly_on(path, x, sin, cos);
    for ((&v, sn), cs) in x.iter().zip(sin.iter_mut()).zip(cos.iter_mut()) {
        if kernel::beyond(v, kernel::TRIG_LIMIT) {
            (*sn, *cs) = (v.sin(), v.cos());
        }
    }
}

/// The polynomial sincos alone, for every argument (meaningless beyond about 3e15), for the
/// accuracy tests.
#[doc(hidden)]
pub fn sincos_poly_on(path: Path, x: &[f64], sin: &mut [f64], cos: &mut [f64]) {
    assert!(
        x.len() == sin.len() && x.len() == cos.len(),
        "lengths differ"
    );
    struct J<'a>(&'a [f64], &'a mut [f64], &'a mut [f64]);
    impl Job for J<'_> {
        type Out = ();
        #[inline(always)]
        fn run<S: Simd>(self, s: S) {
            let J(x, sn, cs) = self;
            let l = S::LANES;
            let full = x.len() / l * l;
            for ((xc, sc), cc) in x[..full]
                .chunks_exact(l)
                .zip(sn[..full].chunks_exact_mut(l))
                .zip(cs[..full].chunks_exact_mut(l))
            {
                let (a, b) = math::sincos(s, s.load(xc));
                s.store(a, sc);
                s.store(b, cc);
            }
            if full < x.len() {
                let mut buf = [0.0; 8];
                let rest = x.len() - full;
                buf[..rest].copy_from_slice(&x[full..]);
                let (a, b) = math::sincos(s, s.load(&buf));
                let (mut sa, mut ca) = ([0.0; 8], [0.0; 8]);
                s.store(a, &mut sa);
                s.store(b, &mut ca);
                sn[full..].copy_from_slice(&sa[..rest]);
                cs[full..].copy_from_slice(&ca[..rest]);
            }
        }
    }
    dispatch(path, J(x, sin, cos))
}

#[cfg(test)]
mod tests;
