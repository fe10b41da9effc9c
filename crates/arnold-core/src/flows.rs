//! Other 3-D chaotic flows that can drive the robot in place of the Arnold flow (the paper's
//! conclusion: "other 3D chaotic systems"), each with its standard chaotic parameters, its
//! Jacobian, and how a start point seeds it; plus [`Scaled`], which maps the flow's time onto
//! the robot's.
//!
//! Heading and time scale. Each flow drives the heading with one of its variables, the coupling
//! of Nakamura and Sekiguchi (2001) that every paper since uses, and runs at a time scale τ
//! ([`Scaled`]) so that the robot keeps the paper's speed 1 and step 0.1 (the same distance per
//! iteration for every flow). Li et al. (IJARS 2016) chose the Lorenz variable by the coverage
//! statistics it gives; we choose each flow's variable and τ the same way, on equal terms: the
//! pair of x/y/z and τ = τ₀·2^k (k = −3..2, τ₀ = 0.0955/λ₁ the scale that gives the flow the
//! Arnold flow's largest exponent per robot time) with the highest mean coverage of a 20 × 20
//! workplace after 10,000 mirror-mapped iterations from four starts, among the τ with which the
//! greedy planner reaches 99 % of a 50 × 50 workplace within 10,000 iterations (for Chua's
//! circuits and Sprott C that raised τ 4–8 fold over the raw-coverage optimum; Sprott B meets
//! it at no τ and takes the one that gets closest). docs/flows.md has the scan.
//!
//! Seeding. The Arnold flow is 2π-periodic, so the paper's seeding `(xr0, yr0, 0)` is a point of
//! its phase space for any start. The flows here are dissipative with a bounded attractor but not
//! periodic, and some (the piecewise-linear Chua circuit, Rössler) send far-away states to
//! infinity. [`Flow::seed`] therefore reads the start as two angles, like the Arnold flow does:
//! `u0 = p + r ⊙ (sin xr0, sin yr0, 0)` with a reference point `p` in the attractor's basin (the
//! state [`Flow::fixed_state`] returns, the "fixed" seeding) and radii `r` that keep the seeds in
//! the basin. Distinct starts give distinct seeds, and every seed is a bounded, chaotic orbit.

use crate::dynamics::{Flow, Heading};
use crate::error::{finite, positive, Error, Result};

/// `p + r ⊙ (sin xr0, sin yr0, 0)`: the start read as two angles around a reference point.
#[inline]
fn seed_around(p: [f64; 3], r: [f64; 2], start: [f64; 2]) -> [f64; 3] {
    [
        p[0] + r[0] * start[0].sin(),
        p[1] + r[1] * start[1].sin(),
        p[2],
    ]
}

/// The Lorenz system (E. N. Lorenz, *Deterministic nonperiodic flow*, J. Atmos. Sci. 20, 1963):
/// `x' = σ(y − x)`, `y' = x(ρ − z) − y`, `z' = xy − βz`; chaotic at (σ, ρ, β) = (10, 28, 8/3),
/// where the exponents are (0.9056, 0, −14.5723) (J. C. Sprott, *Chaos and Time-Series
/// Analysis*, 2003) and their sum is exactly −(σ + 1 + β).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lorenz {
    pub sigma: f64,
    pub rho: f64,
    pub beta: f64,
}

impl Default for Lorenz {
    fn default() -> Self {
        Lorenz {
            sigma: 10.0,
            rho: 28.0,
            beta: 8.0 / 3.0,
        }
    }
}

impl Lorenz {
    pub fn new(sigma: f64, rho: f64, beta: f64) -> Result<Self> {
        Ok(Lorenz {
            sigma: finite("sigma", sigma)?,
            rho: finite("rho", rho)?,
            beta: finite("beta", beta)?,
        })
    }
}

impl Flow for Lorenz {
    #[inline]
    fn rhs(&self, u: &[f64; 3]) -> [f64; 3] {
        let [x, y, z] = *u;
        [
            self.sigma * (y - x),
            x * (self.rho - z) - y,
            x * y - self.beta * z,
        ]
    }
    fn jacobian(&self, u: &[f64; 3]) -> [[f64; 3]; 3] {
        let [x, y, z] = *u;
        [
            [-self.sigma, self.sigma, 0.0],
            [self.rho - z, -1.0, -x],
            [y, x, -self.beta],
        ]
    }
    fn name(&self) -> &'static str {
        "lorenz"
    }
    fn default_heading(&self) -> Heading {
        Heading::Z
    }
    fn default_time_scale(&self) -> f64 {
        0.0125
    }
    fn fixed_state(&self) -> [f64; 3] {
        [1.0, 1.0, 1.0]
    }
    fn seed(&self, start: [f64; 2]) -> [f64; 3] {
        seed_around(self.fixed_state(), [10.0, 10.0], start)
    }
}

/// The Chen system (G. Chen and T. Ueta, *Yet another chaotic attractor*, IJBC 9, 1999):
/// `x' = a(y − x)`, `y' = (c − a)x − xz + cy`, `z' = xy − bz`; chaotic at (a, b, c) = (35, 3, 28),
/// λ₁ ≈ 2.03 (Lü and Chen, IJBC 12, 2002), exponents summing exactly to c − a − b.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Chen {
    pub a: f64,
    pub b: f64,
    pub c: f64,
}

impl Default for Chen {
    fn default() -> Self {
        Chen {
            a: 35.0,
            b: 3.0,
            c: 28.0,
        }
    }
}

impl Chen {
    pub fn new(a: f64, b: f64, c: f64) -> Result<Self> {
        Ok(Chen {
            a: finite("a", a)?,
            b: finite("b", b)?,
            c: finite("c", c)?,
        })
    }
}

impl Flow for Chen {
    #[inline]
    fn rhs(&self, u: &[f64; 3]) -> [f64; 3] {
        let [x, y, z] = *u;
        [
            self.a * (y - x),
            (self.c - self.a) * x - x * z + self.c * y,
            x * y - self.b * z,
        ]
    }
    fn jacobian(&self, u: &[f64; 3]) -> [[f64; 3]; 3] {
        let [x, y, z] = *u;
        [
            [-self.a, self.a, 0.0],
            [self.c - self.a - z, self.c, -x],
            [y, x, -self.b],
        ]
    }
    fn name(&self) -> &'static str {
        "chen"
    }
    fn default_heading(&self) -> Heading {
        Heading::Z
    }
    fn default_time_scale(&self) -> f64 {
        0.00625
    }
    fn fixed_state(&self) -> [f64; 3] {
        [1.0, 1.0, 1.0]
    }
    fn seed(&self, start: [f64; 2]) -> [f64; 3] {
        seed_around(self.fixed_state(), [10.0, 10.0], start)
    }
}

/// The Lü system (J. Lü and G. Chen, *A new chaotic attractor coined*, IJBC 12, 2002), the
/// transition between Lorenz and Chen: `x' = a(y − x)`, `y' = −xz + cy`, `z' = xy − bz`; chaotic
/// at (a, b, c) = (36, 3, 20), exponents summing exactly to c − a − b.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lu {
    pub a: f64,
    pub b: f64,
    pub c: f64,
}

impl Default for Lu {
    fn default() -> Self {
        Lu {
            a: 36.0,
            b: 3.0,
            c: 20.0,
        }
    }
}

impl Lu {
    pub fn new(a: f64, b: f64, c: f64) -> Result<Self> {
        Ok(Lu {
            a: finite("a", a)?,
            b: finite("b", b)?,
            c: finite("c", c)?,
        })
    }
}

impl Flow for Lu {
    #[inline]
    fn rhs(&self, u: &[f64; 3]) -> [f64; 3] {
        let [x, y, z] = *u;
        [self.a * (y - x), -x * z + self.c * y, x * y - self.b * z]
    }
    fn jacobian(&self, u: &[f64; 3]) -> [[f64; 3]; 3] {
        let [x, y, z] = *u;
        [[-self.a, self.a, 0.0], [-z, self.c, -x], [y, x, -self.b]]
    }
    fn name(&self) -> &'static str {
        "lu"
    }
    fn default_heading(&self) -> Heading {
        Heading::Z
    }
    fn default_time_scale(&self) -> f64 {
        0.00875
    }
    fn fixed_state(&self) -> [f64; 3] {
        [1.0, 1.0, 1.0]
    }
    fn seed(&self, start: [f64; 2]) -> [f64; 3] {
        seed_around(self.fixed_state(), [10.0, 10.0], start)
    }
}

/// The Rössler system (O. E. Rössler, *An equation for continuous chaos*, Phys. Lett. A 57,
/// 1976): `x' = −y − z`, `y' = x + ay`, `z' = b + z(x − c)`; chaotic at (a, b, c) = (0.2, 0.2,
/// 5.7), exponents (0.0714, 0, −5.3943) (Sprott 2003); their sum is the time average of the
/// divergence `a + x − c`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rossler {
    pub a: f64,
    pub b: f64,
    pub c: f64,
}

impl Default for Rossler {
    fn default() -> Self {
        Rossler {
            a: 0.2,
            b: 0.2,
            c: 5.7,
        }
    }
}

impl Rossler {
    pub fn new(a: f64, b: f64, c: f64) -> Result<Self> {
        Ok(Rossler {
            a: finite("a", a)?,
            b: finite("b", b)?,
            c: finite("c", c)?,
        })
    }
}

impl Flow for Rossler {
    #[inline]
    fn rhs(&self, u: &[f64; 3]) -> [f64; 3] {
        let [x, y, z] = *u;
        [-y - z, x + self.a * y, self.b + z * (x - self.c)]
    }
    fn jacobian(&self, u: &[f64; 3]) -> [[f64; 3]; 3] {
        let [x, _, z] = *u;
        [[0.0, -1.0, -1.0], [1.0, self.a, 0.0], [z, 0.0, x - self.c]]
    }
    fn name(&self) -> &'static str {
        "rossler"
    }
    fn default_heading(&self) -> Heading {
        Heading::Y
    }
    fn default_time_scale(&self) -> f64 {
        0.1625
    }
    fn fixed_state(&self) -> [f64; 3] {
        [1.0, 1.0, 0.0]
    }
    fn seed(&self, start: [f64; 2]) -> [f64; 3] {
        seed_around(self.fixed_state(), [5.0, 5.0], start)
    }
}

/// Chua's circuit, dimensionless: `x' = α(y − x − g(x))`, `y' = x − y + z`, `z' = −βy`, with the
/// nonlinearity either the piecewise-linear diode `g(x) = m1 x + (m0 − m1)(|x + 1| − |x − 1|)/2`
/// (the double scroll: T. Matsumoto, L. O. Chua and M. Komuro, *The double scroll*, IEEE Trans.
/// CAS 32, 1985, at α = 15.6, β = 28, m0 = −8/7, m1 = −5/7) or the smooth cubic `g(x) = c3 x³ +
/// c1 x` (A. Huang, L. Pivka, C. W. Wu and M. Franz, *Chua's equation with cubic nonlinearity*,
/// IJBC 6, 1996: `g(x) = x³/16 − 7x/6` at α = 15.6, β = 28, i.e. `x' = α(y − x³/16 + x/6)`). The exponents sum to the time average of the divergence
/// `−α(1 + g'(x)) − 1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Chua {
    pub alpha: f64,
    pub beta: f64,
    pub diode: Diode,
}

/// The nonlinearity of [`Chua`]'s circuit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Diode {
    /// `g(x) = m1 x + (m0 − m1)(|x + 1| − |x − 1|)/2` (the double scroll).
    PiecewiseLinear { m0: f64, m1: f64 },
    /// `g(x) = c3 x³ + c1 x`.
    Cubic { c3: f64, c1: f64 },
}

impl Chua {
    /// The piecewise-linear double scroll at its standard parameters.
    pub fn double_scroll() -> Self {
        Chua {
            alpha: 15.6,
            beta: 28.0,
            diode: Diode::PiecewiseLinear {
                m0: -8.0 / 7.0,
                m1: -5.0 / 7.0,
            },
        }
    }

    /// The smooth cubic form at its standard parameters.
    pub fn cubic() -> Self {
        Chua {
            alpha: 15.6,
            beta: 28.0,
            diode: Diode::Cubic {
                c3: 1.0 / 16.0,
                c1: -7.0 / 6.0,
            },
        }
    }

    pub fn new(alpha: f64, beta: f64, diode: Diode) -> Result<Self> {
        match diode {
            Diode::PiecewiseLinear { m0, m1 } => {
                finite("m0", m0)?;
                finite("m1", m1)?;
            }
            Diode::Cubic { c3, c1 } => {
                finite("c3", c3)?;
                finite("c1", c1)?;
            }
        }
        Ok(Chua {
            alpha: finite("alpha", alpha)?,
            beta: finite("beta", beta)?,
            diode,
        })
    }

    /// The diode's characteristic `g(x)` and its slope `g'(x)` (at the breakpoints ±1 of the
    /// piecewise-linear diode, the outer slope).
    #[inline]
    pub fn diode(&self, x: f64) -> (f64, f64) {
        match self.diode {
            Diode::PiecewiseLinear { m0, m1 } => (
                m1 * x + 0.5 * (m0 - m1) * ((x + 1.0).abs() - (x - 1.0).abs()),
                if x.abs() < 1.0 { m0 } else { m1 },
            ),
            Diode::Cubic { c3, c1 } => (c3 * x * x * x + c1 * x, 3.0 * c3 * x * x + c1),
        }
    }
}

impl Flow for Chua {
    #[inline]
    fn rhs(&self, u: &[f64; 3]) -> [f64; 3] {
        let [x, y, z] = *u;
        let (g, _) = self.diode(x);
        [self.alpha * (y - x - g), x - y + z, -self.beta * y]
    }
    fn jacobian(&self, u: &[f64; 3]) -> [[f64; 3]; 3] {
        let (_, dg) = self.diode(u[0]);
        [
            [-self.alpha * (1.0 + dg), self.alpha, 0.0],
            [1.0, -1.0, 1.0],
            [0.0, -self.beta, 0.0],
        ]
    }
    fn name(&self) -> &'static str {
        match self.diode {
            Diode::PiecewiseLinear { .. } => "chua",
            Diode::Cubic { .. } => "chua-cubic",
        }
    }
    fn default_time_scale(&self) -> f64 {
        match self.diode {
            Diode::PiecewiseLinear { .. } => 0.1,
            Diode::Cubic { .. } => 0.15,
        }
    }
    fn fixed_state(&self) -> [f64; 3] {
        [0.1, 0.1, 0.1]
    }
    fn seed(&self, start: [f64; 2]) -> [f64; 3] {
        seed_around(self.fixed_state(), [1.5, 0.3], start)
    }
}

/// Sprott's simplest dissipative chaotic flows (J. C. Sprott, *Some simple chaotic flows*, Phys.
/// Rev. E 50, R647, 1994), each with five terms and one or two quadratic nonlinearities; the
/// divergence of B and C is −1, so their exponents sum to −1 exactly.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sprott {
    /// Case B: `x' = yz`, `y' = x − y`, `z' = 1 − xy`; λ₁ = 0.210.
    B,
    /// Case C: `x' = yz`, `y' = x − y`, `z' = 1 − x²`; λ₁ = 0.163.
    C,
}

impl Sprott {
    /// Parses `"B"` or `"C"` (either case).
    pub fn parse(s: &str) -> Result<Self> {
        match s {
            "B" | "b" => Ok(Sprott::B),
            "C" | "c" => Ok(Sprott::C),
            _ => Err(Error::invalid(
                "case",
                format!("{s:?}"),
                "one of \"B\", \"C\" (Sprott 1994)",
            )),
        }
    }

    pub fn as_str(self) -> &'static str {
        match self {
            Sprott::B => "B",
            Sprott::C => "C",
        }
    }
}

impl Flow for Sprott {
    #[inline]
    fn rhs(&self, u: &[f64; 3]) -> [f64; 3] {
        let [x, y, z] = *u;
        match self {
            Sprott::B => [y * z, x - y, 1.0 - x * y],
            Sprott::C => [y * z, x - y, 1.0 - x * x],
        }
    }
    fn jacobian(&self, u: &[f64; 3]) -> [[f64; 3]; 3] {
        let [x, y, z] = *u;
        match self {
            Sprott::B => [[0.0, z, y], [1.0, -1.0, 0.0], [-y, -x, 0.0]],
            Sprott::C => [[0.0, z, y], [1.0, -1.0, 0.0], [-2.0 * x, 0.0, 0.0]],
        }
    }
    fn name(&self) -> &'static str {
        match self {
            Sprott::B => "sprott-b",
            Sprott::C => "sprott-c",
        }
    }
    fn default_time_scale(&self) -> f64 {
        match self {
            Sprott::B => 2.0,
            Sprott::C => 1.2,
        }
    }
    fn fixed_state(&self) -> [f64; 3] {
        [0.1, 0.1, 0.1]
    }
    fn seed(&self, start: [f64; 2]) -> [f64; 3] {
        // Radii that keep the seeds away from the equilibria (±1, ±1, 0), which the orbit leaves
        // only slowly.
        seed_around(self.fixed_state(), [0.5, 0.5], start)
    }
}

/// A flow run at `time_scale` flow-time units per robot-time unit: `u' = τ f(u)`. The robot
/// integrates its 5-D state with its step h in its own time, so the flow advances τh per
/// iteration while the robot moves vh; τ lets every flow share the robot's step and speed (the
/// same distance per iteration) while its integration step τh stays accurate. The exponents of
/// `Scaled` are τ times the flow's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scaled<F> {
    pub flow: F,
    pub time_scale: f64,
}

impl<F: Flow> Scaled<F> {
    pub fn new(flow: F, time_scale: f64) -> Result<Self> {
        Ok(Scaled {
            flow,
            time_scale: positive("time_scale", time_scale)?,
        })
    }
}

impl<F: Flow> Flow for Scaled<F> {
    #[inline]
    fn rhs(&self, u: &[f64; 3]) -> [f64; 3] {
        self.flow.rhs(u).map(|v| self.time_scale * v)
    }
    fn jacobian(&self, u: &[f64; 3]) -> [[f64; 3]; 3] {
        self.flow
            .jacobian(u)
            .map(|row| row.map(|v| self.time_scale * v))
    }
    fn name(&self) -> &'static str {
        self.flow.name()
    }
    fn fixed_state(&self) -> [f64; 3] {
        self.flow.fixed_state()
    }
    fn seed(&self, start: [f64; 2]) -> [f64; 3] {
        self.flow.seed(start)
    }
    fn default_heading(&self) -> Heading {
        self.flow.default_heading()
    }
}
