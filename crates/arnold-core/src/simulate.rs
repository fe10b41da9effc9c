//! The robot's trajectories in its mode: every step is the exact step of [`crate::dynamics`] or,
//! in [`Mode::Fast`] for the Arnold flow, the fast kernel of [`crate::fast`]. This module sits
//! above both, so the model does not depend on its fast implementation.

use crate::dynamics::{Flow, Robot};
use crate::fast::Kernel;
use crate::integrate::Mode;

impl<F: Flow> Robot<F> {
    /// The fast kernel, if `mode` is [`Mode::Fast`] and the flow is the Arnold flow.
    pub fn fast_kernel(&self) -> Option<Kernel> {
        match self.mode {
            Mode::Fast => Kernel::of(self),
            Mode::Exact => None,
        }
    }

    /// Advances the state `s` by one step of the robot's integrator (in fast mode, one step of
    /// the fast kernel: see [`crate::fast`]).
    #[inline]
    pub fn advance(&self, s: &mut [f64; 5]) {
        match self.fast_kernel() {
            Some(k) => k.advance(s),
            None => self.advance_exact(s),
        }
    }

    /// Calls `visit(i, state)` for the start (i = 0) and each of `n` steps; no allocation.
    #[inline]
    pub fn for_each_state(
        &self,
        start: [f64; 2],
        n: usize,
        mut visit: impl FnMut(usize, &[f64; 5]),
    ) {
        if let Some(k) = self.fast_kernel() {
            return k.for_each_state(start, n, visit);
        }
        let mut s = self.initial_state(start);
        visit(0, &s);
        for i in 1..=n {
            self.advance(&mut s);
            visit(i, &s);
        }
    }

    /// The full states, `n + 1` rows of `(x, y, z, xr, yr)`; row 0 is the initial state.
    pub fn states(&self, start: [f64; 2], n: usize) -> Vec<[f64; 5]> {
        let mut out = Vec::with_capacity(n + 1);
        self.for_each_state(start, n, |_, s| out.push(*s));
        out
    }

    /// The robot positions `(xr, yr)`, `n + 1` rows; row 0 is `start`.
    pub fn trajectory(&self, start: [f64; 2], n: usize) -> Vec<[f64; 2]> {
        let mut out = Vec::with_capacity(n + 1);
        self.trajectory_into(start, n, &mut out);
        out
    }

    /// Like [`Robot::trajectory`], into a reused buffer (cleared first).
    pub fn trajectory_into(&self, start: [f64; 2], n: usize, out: &mut Vec<[f64; 2]>) {
        out.clear();
        out.reserve(n + 1);
        self.for_each_state(start, n, |_, s| out.push([s[3], s[4]]));
    }
}
