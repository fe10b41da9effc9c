//! Time stepping (paper Eq. 7): Heun's second-order Runge–Kutta (the paper's), classic RK4 and
//! forward Euler, generic over the state dimension so they can be tested on closed-form systems.

use crate::error::{Error, Result};

/// A right-hand side `s' = f(s)` of dimension `D`, writing into `out` (no allocation per step).
pub trait Rhs<const D: usize> {
    fn eval(&self, s: &[f64; D], out: &mut [f64; D]);
}

/// The one-step methods offered.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Integrator {
    /// `k1 = h f(s)`, `k2 = h f(s + k1)`, `s ← s + (k1 + k2)/2` — the paper's Eq. 7 (order 2).
    Heun,
    /// The classic fourth-order Runge–Kutta method.
    Rk4,
    /// Forward Euler (order 1).
    Euler,
}

impl Integrator {
    /// Parses `"heun"`, `"rk4"` or `"euler"`.
    pub fn parse(s: &str) -> Result<Self> {
        match s {
            "heun" => Ok(Integrator::Heun),
            "rk4" => Ok(Integrator::Rk4),
            "euler" => Ok(Integrator::Euler),
            _ => Err(Error::invalid(
                "integrator",
                format!("{s:?}"),
                "one of \"heun\", \"rk4\", \"euler\"",
            )),
        }
    }

    pub fn as_str(self) -> &'static str {
        match self {
            Integrator::Heun => "heun",
            Integrator::Rk4 => "rk4",
            Integrator::Euler => "euler",
        }
    }

    /// The order of convergence of the global error.
    pub fn order(self) -> u32 {
        match self {
            Integrator::Heun => 2,
            Integrator::Rk4 => 4,
            Integrator::Euler => 1,
        }
    }

    /// Advances `s` by one step of size `h`.
    ///
    /// The operation order is fixed (and mirrored by the NumPy reference in the tests), so that
    /// results are reproducible bit for bit.
    #[inline(always)]
    pub fn step<const D: usize, R: Rhs<D>>(self, rhs: &R, s: &mut [f64; D], h: f64) {
        match self {
            Integrator::Heun => {
                let mut f = [0.0; D];
                rhs.eval(s, &mut f);
                let k1: [f64; D] = std::array::from_fn(|i| h * f[i]);
                let s1: [f64; D] = std::array::from_fn(|i| s[i] + k1[i]);
                rhs.eval(&s1, &mut f);
                for i in 0..D {
                    let k2 = h * f[i];
                    s[i] += (k1[i] + k2) / 2.0;
                }
            }
            Integrator::Rk4 => {
                let half = h / 2.0;
                let mut k1 = [0.0; D];
                let mut k2 = [0.0; D];
                let mut k3 = [0.0; D];
                let mut k4 = [0.0; D];
                rhs.eval(s, &mut k1);
                let t: [f64; D] = std::array::from_fn(|i| s[i] + half * k1[i]);
                rhs.eval(&t, &mut k2);
                let t: [f64; D] = std::array::from_fn(|i| s[i] + half * k2[i]);
                rhs.eval(&t, &mut k3);
                let t: [f64; D] = std::array::from_fn(|i| s[i] + h * k3[i]);
                rhs.eval(&t, &mut k4);
                for i in 0..D {
                    s[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
                }
            }
            Integrator::Euler => {
                let mut f = [0.0; D];
                rhs.eval(s, &mut f);
                for i in 0..D {
                    s[i] += h * f[i];
                }
            }
        }
    }
}

/// How the trigonometric functions of the Arnold robot are evaluated.
///
/// `Exact` uses std `sin`/`cos` in the operation order of a plain NumPy implementation (bit-identical
/// to the NumPy reference in the tests). `Fast` uses a vectorised polynomial sincos on a
/// structure-of-arrays block of trajectories; it is deterministic too, but differs from `Exact` in
/// the last bits, which chaos amplifies over long horizons.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Mode {
    #[default]
    Exact,
    Fast,
}

impl Mode {
    /// Parses `"exact"` or `"fast"`.
    pub fn parse(s: &str) -> Result<Self> {
        match s {
            "exact" => Ok(Mode::Exact),
            "fast" => Ok(Mode::Fast),
            _ => Err(Error::invalid(
                "mode",
                format!("{s:?}"),
                "one of \"exact\", \"fast\"",
            )),
        }
    }

    pub fn as_str(self) -> &'static str {
        match self {
            Mode::Exact => "exact",
            Mode::Fast => "fast",
        }
    }
}
