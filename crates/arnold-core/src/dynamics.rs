//! The chaotic robot of the paper's Eqs. 1–6: the Arnold (ABC) flow drives the heading of a
//! constant-speed robot, giving the 5-D state `(x, y, z, xr, yr)`.

use crate::error::{finite, positive, Error, Result};
use crate::integrate::{Integrator, Mode, Rhs};

/// A 3-D autonomous flow that can drive the robot's heading.
///
/// Implement this for another chaotic system (the ones of [`crate::flows`]: Lorenz, Chen, Lü,
/// Rössler, Chua, Sprott) and the robot, the candidate search, the planner, mirror mapping and
/// the Lyapunov analysis work with it unchanged.
pub trait Flow: Sync + Send {
    /// The vector field `u' = f(u)`.
    fn rhs(&self, u: &[f64; 3]) -> [f64; 3];
    /// The Jacobian `∂f/∂u` at `u`, row-major (`j[i][k] = ∂f_i/∂u_k`).
    fn jacobian(&self, u: &[f64; 3]) -> [[f64; 3]; 3];
    /// A short name for reports.
    fn name(&self) -> &'static str;
    /// `Some` if this flow is the Arnold flow, which [`Mode::Fast`] can integrate with the
    /// vectorised kernels of [`crate::fast`]; other flows run exact arithmetic in either mode.
    fn as_arnold(&self) -> Option<&Arnold> {
        None
    }
    /// The initial state for a robot starting at `start` with [`ArnoldState::Start`]: the paper's
    /// `(xr0, yr0, 0)` by default (the Arnold flow is 2π-periodic, so any start is a state of
    /// it); bounded flows that are not periodic read the start as angles ([`crate::flows`]).
    #[inline]
    fn seed(&self, start: [f64; 2]) -> [f64; 3] {
        [start[0], start[1], 0.0]
    }
    /// The initial state of [`ArnoldState::Fixed`]: the paper's `(4, 3.5, 0)` by default.
    fn fixed_state(&self) -> [f64; 3] {
        ArnoldState::FIXED
    }
    /// The flow variable that drives the heading unless the robot says otherwise.
    fn default_heading(&self) -> Heading {
        Heading::Z
    }
    /// Flow-time units per robot-time unit with which the robot runs this flow unless told
    /// otherwise ([`crate::flows::Scaled`]); 1 for the Arnold flow.
    fn default_time_scale(&self) -> f64 {
        1.0
    }
}

macro_rules! forward_flow {
    ($($t:tt)*) => {
        $($t)* {
            #[inline]
            fn rhs(&self, u: &[f64; 3]) -> [f64; 3] {
                (**self).rhs(u)
            }
            fn jacobian(&self, u: &[f64; 3]) -> [[f64; 3]; 3] {
                (**self).jacobian(u)
            }
            fn name(&self) -> &'static str {
                (**self).name()
            }
            fn as_arnold(&self) -> Option<&Arnold> {
                (**self).as_arnold()
            }
            #[inline]
            fn seed(&self, start: [f64; 2]) -> [f64; 3] {
                (**self).seed(start)
            }
            fn fixed_state(&self) -> [f64; 3] {
                (**self).fixed_state()
            }
            fn default_heading(&self) -> Heading {
                (**self).default_heading()
            }
            fn default_time_scale(&self) -> f64 {
                (**self).default_time_scale()
            }
        }
    };
}

// A flow behind a reference or a shared pointer is that flow (`Robot<Arc<dyn Flow>>` holds any).
forward_flow!(impl<F: Flow + ?Sized> Flow for &F);
forward_flow!(impl<F: Flow + ?Sized> Flow for std::sync::Arc<F>);

/// The Arnold (ABC) flow, paper Eq. 1: `x' = A sin z + C cos y`, `y' = B sin x + A cos z`,
/// `z' = C sin y + B cos x`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arnold {
    pub a: f64,
    pub b: f64,
    pub c: f64,
}

impl Default for Arnold {
    /// The paper's chaotic parameters (A, B, C) = (1, 0.5, 0.5).
    fn default() -> Self {
        Arnold {
            a: 1.0,
            b: 0.5,
            c: 0.5,
        }
    }
}

impl Arnold {
    /// Validated constructor: every coefficient must be finite.
    pub fn new(a: f64, b: f64, c: f64) -> Result<Self> {
        Ok(Arnold {
            a: finite("a", a)?,
            b: finite("b", b)?,
            c: finite("c", c)?,
        })
    }
}

impl Flow for Arnold {
    #[inline(always)]
    fn rhs(&self, u: &[f64; 3]) -> [f64; 3] {
        let [x, y, z] = *u;
        [
            self.a * z.sin() + self.c * y.cos(),
            self.b * x.sin() + self.a * z.cos(),
            self.c * y.sin() + self.b * x.cos(),
        ]
    }

    fn jacobian(&self, u: &[f64; 3]) -> [[f64; 3]; 3] {
        let [x, y, z] = *u;
        [
            [0.0, -self.c * y.sin(), self.a * z.cos()],
            [self.b * x.cos(), 0.0, -self.a * z.sin()],
            [-self.b * x.sin(), self.c * y.cos(), 0.0],
        ]
    }

    fn name(&self) -> &'static str {
        "arnold"
    }

    fn as_arnold(&self) -> Option<&Arnold> {
        Some(self)
    }
}

/// Which flow variable is the robot's heading θ (paper §3.3: z is the default, x and y the others).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Heading {
    X,
    Y,
    Z,
}

impl Heading {
    /// Index of the heading variable in the state `(x, y, z, xr, yr)`.
    pub fn index(self) -> usize {
        match self {
            Heading::X => 0,
            Heading::Y => 1,
            Heading::Z => 2,
        }
    }

    /// Parses `"x"`, `"y"` or `"z"`.
    pub fn parse(s: &str) -> Result<Self> {
        match s {
            "x" => Ok(Heading::X),
            "y" => Ok(Heading::Y),
            "z" => Ok(Heading::Z),
            _ => Err(Error::invalid(
                "heading",
                format!("{s:?}"),
                "one of \"x\", \"y\", \"z\"",
            )),
        }
    }

    pub fn as_str(self) -> &'static str {
        match self {
            Heading::X => "x",
            Heading::Y => "y",
            Heading::Z => "z",
        }
    }
}

/// How the robot's start point seeds the flow's initial state (docs/conventions.md#seeding); for
/// flows other than the Arnold flow, `Start` and `Fixed` mean [`Flow::seed`] and
/// [`Flow::fixed_state`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ArnoldState {
    /// `(x0, y0, z0) = (xr0, yr0, 0)`: the start point seeds the chaos (default).
    Start,
    /// `(4, 3.5, 0)` for every start, as the paper's text says.
    Fixed,
    /// An explicit triple.
    Explicit([f64; 3]),
}

impl ArnoldState {
    /// The paper's fixed initial state.
    pub const FIXED: [f64; 3] = [4.0, 3.5, 0.0];

    /// The Arnold flow's initial state for a robot starting at `start`.
    #[inline]
    pub fn initial(&self, start: [f64; 2]) -> [f64; 3] {
        self.initial_for(&Arnold::default(), start)
    }

    /// The initial state of `flow` for a robot starting at `start`.
    #[inline]
    pub fn initial_for<F: Flow + ?Sized>(&self, flow: &F, start: [f64; 2]) -> [f64; 3] {
        match *self {
            ArnoldState::Start => flow.seed(start),
            ArnoldState::Fixed => flow.fixed_state(),
            ArnoldState::Explicit(u) => u,
        }
    }

    /// Validated explicit state.
    pub fn explicit(u: [f64; 3]) -> Result<Self> {
        for (name, v) in ["arnold_state[0]", "arnold_state[1]", "arnold_state[2]"]
            .into_iter()
            .zip(u)
        {
            finite(name, v)?;
        }
        Ok(ArnoldState::Explicit(u))
    }
}

/// The chaotic mobile robot of Eq. 6 (generalised to any [`Flow`] and heading variable).
#[derive(Debug, Clone, PartialEq)]
pub struct Robot<F: Flow = Arnold> {
    pub flow: F,
    pub heading: Heading,
    /// Linear speed v (units per unit time).
    pub speed: f64,
    /// Integration step h (time units).
    pub step: f64,
    pub integrator: Integrator,
    pub arnold_state: ArnoldState,
    /// Exact (std sin/cos) or fast (vectorised polynomial) evaluation.
    pub mode: Mode,
}

impl Default for Robot<Arnold> {
    /// The paper's robot: Arnold(1, 0.5, 0.5), heading z, v = 1, h = 0.1, Heun, seeded by the
    /// start, in fast mode (the Python package's and the command line's default too).
    fn default() -> Self {
        Robot {
            flow: Arnold::default(),
            heading: Heading::Z,
            speed: 1.0,
            step: 0.1,
            integrator: Integrator::Heun,
            arnold_state: ArnoldState::Start,
            mode: Mode::Fast,
        }
    }
}

/// The 5-D right-hand side of the robot: the flow plus `xr' = v cos θ`, `yr' = v sin θ`.
struct RobotRhs<'a, F: Flow> {
    flow: &'a F,
    heading: usize,
    speed: f64,
}

impl<F: Flow> Rhs<5> for RobotRhs<'_, F> {
    #[inline(always)]
    fn eval(&self, s: &[f64; 5], out: &mut [f64; 5]) {
        let [fx, fy, fz] = self.flow.rhs(&[s[0], s[1], s[2]]);
        let theta = s[self.heading];
        out[0] = fx;
        out[1] = fy;
        out[2] = fz;
        out[3] = self.speed * theta.cos();
        out[4] = self.speed * theta.sin();
    }
}

impl<F: Flow> Robot<F> {
    /// Validated constructor.
    pub fn new(
        flow: F,
        heading: Heading,
        speed: f64,
        step: f64,
        integrator: Integrator,
        arnold_state: ArnoldState,
        mode: Mode,
    ) -> Result<Self> {
        Ok(Robot {
            flow,
            heading,
            speed: positive("speed", speed)?,
            step: positive("step", step)?,
            integrator,
            arnold_state,
            mode,
        })
    }

    /// The full initial state `(x0, y0, z0, xr0, yr0)` for a robot starting at `start`.
    pub fn initial_state(&self, start: [f64; 2]) -> [f64; 5] {
        let [x0, y0, z0] = self.arnold_state.initial_for(&self.flow, start);
        [x0, y0, z0, start[0], start[1]]
    }

    /// Advances the state `s` by one exact step of the robot's integrator (std sin/cos, the
    /// operation order of a plain NumPy implementation), whatever the robot's mode; the
    /// mode-aware stepping is [`Robot::advance`] in [`crate::simulate`].
    #[inline]
    pub fn advance_exact(&self, s: &mut [f64; 5]) {
        let rhs = RobotRhs {
            flow: &self.flow,
            heading: self.heading.index(),
            speed: self.speed,
        };
        self.integrator.step(&rhs, s, self.step);
    }
}
