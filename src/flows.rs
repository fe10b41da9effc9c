//! The flows that can drive the robot, as one type the bindings can hold: the core's flows by
//! `match` (the Arnold flow keeps its fast SIMD path through [`Flow::as_arnold`]; the others run
//! the exact, rayon-parallel path) and a user's flow given as Python callables.

use std::sync::{Arc, Mutex};

use arnold_core as core;
use core::flows::{Chen, Chua, Diode, Lorenz, Lu, Rossler, Sprott};
use core::{Arnold, Flow, Heading};
use pyo3::prelude::*;

use crate::to_py_err;

/// A user's flow: `rhs(x, y, z) -> (fx, fy, fz)` and optionally `jacobian(x, y, z) -> 3 × 3`,
/// called with the GIL held (so serially, whatever the thread count). An exception or a result
/// that is not three (or 3 × 3) numbers becomes NaN, which the integration reports as
/// `NonFiniteError` at that step, naming the failure recorded in [`FAILURE`].
pub(crate) struct Callables {
    rhs: Py<PyAny>,
    jacobian: Option<Py<PyAny>>,
    reference: [f64; 3],
    radius: [f64; 2],
}

/// The first failure of a user's callable since it was last taken: which callable, where, and
/// the Python exception. The NaN it became ends the integration with `NonFinite`, and
/// [`crate::to_py_err`] takes this to name the cause (or to re-raise a Ctrl-C that arrived
/// inside the callable).
static FAILURE: Mutex<Option<(String, PyErr)>> = Mutex::new(None);

fn record_failure(what: &str, u: &[f64; 3], err: PyErr) {
    let mut slot = FAILURE.lock().unwrap_or_else(|e| e.into_inner());
    if slot.is_none() {
        let at = format!("({}, {}, {})", u[0], u[1], u[2]);
        *slot = Some((format!("{what} failed at (x, y, z) = {at}"), err));
    }
}

/// The recorded failure of a user's callable, if any (and forgets it).
pub(crate) fn take_failure() -> Option<(String, PyErr)> {
    FAILURE.lock().unwrap_or_else(|e| e.into_inner()).take()
}

impl Callables {
    fn call_rhs(&self, u: &[f64; 3]) -> [f64; 3] {
        Python::attach(|py| {
            match self
                .rhs
                .bind(py)
                .call1((u[0], u[1], u[2]))
                .and_then(|r| r.extract::<[f64; 3]>())
            {
                Ok(v) => v,
                Err(e) => {
                    record_failure("rhs_fn", u, e);
                    [f64::NAN; 3]
                }
            }
        })
    }

    fn call_jacobian(&self, u: &[f64; 3]) -> [[f64; 3]; 3] {
        match &self.jacobian {
            Some(j) => Python::attach(|py| {
                match j
                    .bind(py)
                    .call1((u[0], u[1], u[2]))
                    .and_then(|r| r.extract::<[[f64; 3]; 3]>())
                {
                    Ok(v) => v,
                    Err(e) => {
                        record_failure("jacobian_fn", u, e);
                        [[f64::NAN; 3]; 3]
                    }
                }
            }),
            None => central_differences(|v| self.call_rhs(v), u),
        }
    }
}

/// The Jacobian of `f` at `u` by central differences with a step of `ε^(1/3)` relative to the
/// component (error O(h²) ≈ 1e-10 relative for smooth fields).
fn central_differences(f: impl Fn(&[f64; 3]) -> [f64; 3], u: &[f64; 3]) -> [[f64; 3]; 3] {
    let mut j = [[0.0; 3]; 3];
    for k in 0..3 {
        let h = f64::EPSILON.cbrt() * u[k].abs().max(1.0);
        let (mut up, mut dn) = (*u, *u);
        up[k] += h;
        dn[k] -= h;
        let (fp, fm) = (f(&up), f(&dn));
        for i in 0..3 {
            j[i][k] = (fp[i] - fm[i]) / (up[k] - dn[k]);
        }
    }
    j
}

/// One of the flows the package ships, or a user's.
#[derive(Clone)]
pub(crate) enum Kind {
    Arnold(Arnold),
    Lorenz(Lorenz),
    Chen(Chen),
    Lu(Lu),
    Rossler(Rossler),
    Chua(Chua),
    Sprott(Sprott),
    User(Arc<Callables>),
}

macro_rules! each {
    ($kind:expr, $f:ident => $body:expr, $user:ident => $ubody:expr) => {
        match $kind {
            Kind::Arnold($f) => $body,
            Kind::Lorenz($f) => $body,
            Kind::Chen($f) => $body,
            Kind::Lu($f) => $body,
            Kind::Rossler($f) => $body,
            Kind::Chua($f) => $body,
            Kind::Sprott($f) => $body,
            Kind::User($user) => $ubody,
        }
    };
}

impl Flow for Kind {
    #[inline]
    fn rhs(&self, u: &[f64; 3]) -> [f64; 3] {
        each!(self, f => f.rhs(u), c => c.call_rhs(u))
    }
    fn jacobian(&self, u: &[f64; 3]) -> [[f64; 3]; 3] {
        each!(self, f => f.jacobian(u), c => c.call_jacobian(u))
    }
    fn name(&self) -> &'static str {
        each!(self, f => f.name(), _c => "user")
    }
    fn as_arnold(&self) -> Option<&Arnold> {
        match self {
            Kind::Arnold(a) => Some(a),
            _ => None,
        }
    }
    fn seed(&self, start: [f64; 2]) -> [f64; 3] {
        each!(self, f => f.seed(start), c => [
            c.reference[0] + c.radius[0] * start[0].sin(),
            c.reference[1] + c.radius[1] * start[1].sin(),
            c.reference[2],
        ])
    }
    fn fixed_state(&self) -> [f64; 3] {
        each!(self, f => f.fixed_state(), c => c.reference)
    }
    fn default_heading(&self) -> Heading {
        each!(self, f => f.default_heading(), _c => Heading::Z)
    }
    fn default_time_scale(&self) -> f64 {
        each!(self, f => f.default_time_scale(), _c => 1.0)
    }
}

/// The robot's flow: a [`Kind`] run at `time_scale` flow-time units per robot-time unit (see
/// `arnold_core::flows::Scaled`). The Arnold flow at time scale 1 is the paper's robot, bit for
/// bit, with its fast path.
#[derive(Clone)]
pub(crate) struct AnyFlow {
    pub(crate) kind: Kind,
    pub(crate) time_scale: f64,
}

impl Flow for AnyFlow {
    #[inline]
    fn rhs(&self, u: &[f64; 3]) -> [f64; 3] {
        let f = self.kind.rhs(u);
        if self.time_scale == 1.0 {
            f
        } else {
            f.map(|v| self.time_scale * v)
        }
    }
    fn jacobian(&self, u: &[f64; 3]) -> [[f64; 3]; 3] {
        let j = self.kind.jacobian(u);
        if self.time_scale == 1.0 {
            j
        } else {
            j.map(|row| row.map(|v| self.time_scale * v))
        }
    }
    fn name(&self) -> &'static str {
        self.kind.name()
    }
    fn as_arnold(&self) -> Option<&Arnold> {
        if self.time_scale == 1.0 {
            self.kind.as_arnold()
        } else {
            None
        }
    }
    fn seed(&self, start: [f64; 2]) -> [f64; 3] {
        self.kind.seed(start)
    }
    fn fixed_state(&self) -> [f64; 3] {
        self.kind.fixed_state()
    }
    fn default_heading(&self) -> Heading {
        self.kind.default_heading()
    }
}

/// The names `FlowSpec` accepts and their parameters, for the error message.
const KINDS: &str = "\"arnold\" (a, b, c), \"lorenz\" (sigma, rho, beta), \"chen\" (a, b, c), \
                     \"lu\" (a, b, c), \"rossler\" (a, b, c), \"chua\" (alpha, beta, m0, m1), \
                     \"chua-cubic\" (alpha, beta, c3, c1), \"sprott-b\" (), \"sprott-c\" (), \
                     \"user\" (x0, y0, z0, rx, ry) with rhs";

fn params<const N: usize>(name: &str, p: &[f64]) -> core::Result<[f64; N]> {
    p.try_into().map_err(|_| {
        core::Error::invalid(
            "params",
            format!("{} numbers for {name:?}", p.len()),
            format!("{N} numbers for {name:?}; the flows are {KINDS}"),
        )
    })
}

fn build(
    name: &str,
    p: &[f64],
    rhs: Option<Py<PyAny>>,
    jacobian: Option<Py<PyAny>>,
) -> core::Result<Kind> {
    if name != "user" && (rhs.is_some() || jacobian.is_some()) {
        return Err(core::Error::invalid(
            "rhs",
            "a callable",
            "None unless the flow is \"user\"",
        ));
    }
    Ok(match name {
        "arnold" => {
            let [a, b, c] = params(name, p)?;
            Kind::Arnold(Arnold::new(a, b, c)?)
        }
        "lorenz" => {
            let [s, r, b] = params(name, p)?;
            Kind::Lorenz(Lorenz::new(s, r, b)?)
        }
        "chen" => {
            let [a, b, c] = params(name, p)?;
            Kind::Chen(Chen::new(a, b, c)?)
        }
        "lu" => {
            let [a, b, c] = params(name, p)?;
            Kind::Lu(Lu::new(a, b, c)?)
        }
        "rossler" => {
            let [a, b, c] = params(name, p)?;
            Kind::Rossler(Rossler::new(a, b, c)?)
        }
        "chua" => {
            let [al, be, m0, m1] = params(name, p)?;
            Kind::Chua(Chua::new(al, be, Diode::PiecewiseLinear { m0, m1 })?)
        }
        "chua-cubic" => {
            let [al, be, c3, c1] = params(name, p)?;
            Kind::Chua(Chua::new(al, be, Diode::Cubic { c3, c1 })?)
        }
        "sprott-b" | "sprott-c" => {
            let [] = params(name, p)?;
            Kind::Sprott(Sprott::parse(&name[7..])?)
        }
        "user" => {
            let [x0, y0, z0, rx, ry] = params(name, p)?;
            let names = ["reference[0]", "reference[1]", "reference[2]"];
            for (n, v) in names.into_iter().zip([x0, y0, z0]) {
                core::error::finite(n, v)?;
            }
            core::error::finite("radius[0]", rx)?;
            core::error::finite("radius[1]", ry)?;
            let rhs = rhs.ok_or_else(|| {
                core::Error::invalid("rhs", "None", "a callable for the \"user\" flow")
            })?;
            Kind::User(Arc::new(Callables {
                rhs,
                jacobian,
                reference: [x0, y0, z0],
                radius: [rx, ry],
            }))
        }
        _ => {
            return Err(core::Error::invalid(
                "flow",
                format!("{name:?}"),
                format!("one of {KINDS}"),
            ))
        }
    })
}

/// A validated flow (Python: `arnold_ccpp.Lorenz`, `Chen`, …, `UserFlow` build one).
#[pyclass(name = "FlowSpec", frozen, module = "arnold_ccpp._arnold")]
pub(crate) struct PyFlow {
    pub(crate) kind: Kind,
}

#[pymethods]
impl PyFlow {
    /// `name` is one of the shipped flows with its `params`, or "user" with `rhs` (and optionally
    /// `jacobian`) and params (x0, y0, z0, rx, ry): the reference state and the seeding radii.
    #[new]
    #[pyo3(signature = (name, params, rhs = None, jacobian = None))]
    fn new(
        py: Python<'_>,
        name: &str,
        params: Vec<f64>,
        rhs: Option<Py<PyAny>>,
        jacobian: Option<Py<PyAny>>,
    ) -> PyResult<Self> {
        build(name, &params, rhs, jacobian)
            .map(|kind| PyFlow { kind })
            .map_err(|e| to_py_err(py, e))
    }

    /// The flow's short name ("arnold", "lorenz", …, "user").
    #[getter]
    fn name(&self) -> &'static str {
        self.kind.name()
    }

    /// The flow variable ("x", "y" or "z") that drives the heading by default.
    #[getter]
    fn default_heading(&self) -> &'static str {
        self.kind.default_heading().as_str()
    }

    /// Flow-time units per robot-time unit by default.
    #[getter]
    fn default_time_scale(&self) -> f64 {
        self.kind.default_time_scale()
    }

    /// The "fixed" initial state.
    #[getter]
    fn fixed_state(&self) -> (f64, f64, f64) {
        let [x, y, z] = self.kind.fixed_state();
        (x, y, z)
    }

    /// The initial state a robot starting at `start` gets with `arnold_state="start"`.
    fn seed(&self, start: (f64, f64)) -> (f64, f64, f64) {
        let [x, y, z] = self.kind.seed([start.0, start.1]);
        (x, y, z)
    }

    /// The vector field at `u`.
    fn rhs(&self, py: Python<'_>, u: (f64, f64, f64)) -> (f64, f64, f64) {
        let [a, b, c] = py.detach(|| self.kind.rhs(&[u.0, u.1, u.2]));
        (a, b, c)
    }

    /// The Jacobian at `u`, row-major (`j[i][k] = ∂f_i/∂u_k`).
    fn jacobian(&self, py: Python<'_>, u: (f64, f64, f64)) -> [[f64; 3]; 3] {
        py.detach(|| self.kind.jacobian(&[u.0, u.1, u.2]))
    }
}
