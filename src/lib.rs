//! PyO3 bindings of arnold-core: convert, release the GIL, call the core, convert back.
//!
//! Everything user-facing lives in the Python package `arnold_ccpp`; this private module
//! (`arnold_ccpp._arnold`) only validates through the core's constructors and moves arrays.

use std::sync::mpsc;
use std::time::Duration;

use arnold_core as core;
use core::{ArnoldState, Control, Heading, Integrator, Method, MirrorMode, Mode, Robot, Workplace};
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods,
};

mod drive;
mod flows;
mod maps;
mod plan;
mod planmaps;
use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple, PyType};

use core::error::DEFAULT_MAX_POINTS;

/// Raises the Python exception of the package's hierarchy (`arnold_ccpp.errors`) for a core error.
pub(crate) fn to_py_err(py: Python<'_>, err: core::Error) -> PyErr {
    let class = match &err {
        core::Error::InvalidParameter { .. } => "ParameterError",
        core::Error::TooLarge { .. } => "LimitError",
        core::Error::EmptyCandidates => "EmptyCandidatesError",
        core::Error::NonFinite { .. } => "NonFiniteError",
        core::Error::OutOfMemory { .. } => "LimitError",
        // Only Ctrl-C or a failing progress callback cancels, and run_long re-raises those.
        core::Error::Cancelled => return PyKeyboardInterrupt::new_err(err.to_string()),
        core::Error::InvalidFile { .. } => "ParameterError",
        core::Error::Io { not_found, .. } => {
            return if *not_found {
                pyo3::exceptions::PyFileNotFoundError::new_err(err.to_string())
            } else {
                pyo3::exceptions::PyOSError::new_err(err.to_string())
            };
        }
    };
    let mut msg = err.to_string();
    let mut cause = None;
    if matches!(err, core::Error::NonFinite { .. }) {
        if let Some((what, e)) = flows::take_failure() {
            if e.is_instance_of::<PyKeyboardInterrupt>(py) {
                return e; // Ctrl-C arrived inside a user's callable
            }
            msg = format!("{msg}; the user flow's {what}: {e}");
            cause = Some(e);
        }
    }
    let out = match py
        .import("arnold_ccpp.errors")
        .and_then(|m| m.getattr(class))
        .and_then(|c| c.cast_into::<PyType>().map_err(PyErr::from))
    {
        Ok(ty) => PyErr::from_type(ty, msg),
        Err(e) => e,
    };
    out.set_cause(py, cause);
    out
}

/// Runs `work` without the GIL on a worker thread while this thread polls for Ctrl-C
/// (`check_signals`) and reports progress to `progress(done, total)` about every 100 ms.
/// A signal or a failing callback cancels the work and is re-raised. The work runs on the
/// core's fork-safe thread pool (`arnold_core::pool`), so a child made by `os.fork` or
/// `multiprocessing` after a parallel call gets a pool of its own instead of hanging.
pub(crate) fn run_long<T: Send>(
    py: Python<'_>,
    progress: Option<Py<PyAny>>,
    work: impl FnOnce(&Control) -> core::Result<T> + Send,
) -> PyResult<T> {
    let control = Control::new();
    let mut interrupt: Option<PyErr> = None;
    let outcome = py.detach(|| {
        std::thread::scope(|scope| {
            let (tx, rx) = mpsc::channel::<()>();
            let control = &control;
            let handle = scope.spawn(move || {
                let out = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    core::pool::install(None, || work(control)).and_then(|r| r)
                }));
                let _ = tx.send(());
                out
            });
            let mut last_reported = None;
            while let Err(mpsc::RecvTimeoutError::Timeout) =
                rx.recv_timeout(Duration::from_millis(100))
            {
                if interrupt.is_some() {
                    continue;
                }
                Python::attach(|py| {
                    if let Err(e) = py.check_signals() {
                        interrupt = Some(e);
                    } else if let Some(cb) = &progress {
                        let now = control.progress();
                        if last_reported != Some(now) {
                            last_reported = Some(now);
                            if let Err(e) = cb.bind(py).call1(now) {
                                interrupt = Some(e);
                            }
                        }
                    }
                });
                if interrupt.is_some() {
                    control.cancel();
                }
            }
            handle.join()
        })
    });
    if let Some(e) = interrupt {
        return Err(e);
    }
    match outcome {
        Ok(Ok(Ok(v))) => {
            if let Some(cb) = &progress {
                let now = control.progress();
                cb.bind(py).call1(now)?;
            }
            Ok(v)
        }
        Ok(Ok(Err(e))) => Err(to_py_err(py, e)),
        Ok(Err(_)) | Err(_) => Err(PyRuntimeError::new_err(
            "internal error: the Rust core panicked (this is a bug in arnold-ccpp; please report it)",
        )),
    }
}

/// Borrows an `(N, 2)` C-contiguous float64 array as points (the Python layer coerces first).
pub(crate) fn points<'a>(
    arr: &'a PyReadonlyArray2<'_, f64>,
    name: &str,
) -> PyResult<&'a [[f64; 2]]> {
    let shape = arr.shape();
    if shape[1] != 2 {
        return Err(PyTypeError::new_err(format!(
            "{name} must have shape (N, 2), got {shape:?}"
        )));
    }
    let flat = arr
        .as_slice()
        .map_err(|_| PyTypeError::new_err(format!("{name} must be C-contiguous")))?;
    Ok(flat.as_chunks::<2>().0)
}

/// Returns owned points as an `(N, 2)` float64 array without a copy.
pub(crate) fn points_out<'py>(
    py: Python<'py>,
    pts: Vec<[f64; 2]>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let n = pts.len();
    pts.into_flattened().into_pyarray(py).reshape([n, 2])
}

/// Marks an array read-only (results are immutable).
pub(crate) fn readonly<'py, T>(arr: Bound<'py, T>) -> PyResult<Bound<'py, T>> {
    arr.as_any().getattr("flags")?.setattr("writeable", false)?;
    Ok(arr)
}

fn check_points(py: Python<'_>, n: usize, max_points: u64) -> PyResult<()> {
    core::error::within_limit(
        "n + 1 (points; raise max_points to allow more)",
        n as u128 + 1,
        max_points as u128,
    )
    .map_err(|e| to_py_err(py, e))
}

/// The chaotic robot's parameters, validated once (Python: `arnold_ccpp.ChaoticRobot`).
#[pyclass(name = "RobotSpec", frozen, module = "arnold_ccpp._arnold")]
pub(crate) struct PyRobot {
    pub(crate) inner: Robot<flows::AnyFlow>,
}

#[pymethods]
impl PyRobot {
    /// Validates and stores the robot: `flow` (a `FlowSpec`) run at `time_scale` flow-time units
    /// per robot-time unit. `arnold_state` is "start", "fixed" or a triple.
    #[new]
    #[pyo3(signature = (flow, time_scale, heading, speed, step, integrator, arnold_state, mode))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        flow: &flows::PyFlow,
        time_scale: f64,
        heading: &str,
        speed: f64,
        step: f64,
        integrator: &str,
        arnold_state: &Bound<'_, PyAny>,
        mode: &str,
    ) -> PyResult<Self> {
        let state = if let Ok(s) = arnold_state.extract::<String>() {
            match s.as_str() {
                "start" => Ok(ArnoldState::Start),
                "fixed" => Ok(ArnoldState::Fixed),
                _ => Err(core::Error::invalid(
                    "arnold_state",
                    format!("{s:?}"),
                    "\"start\", \"fixed\" or a triple of finite numbers",
                )),
            }
        } else {
            let u: (f64, f64, f64) = arnold_state.extract().map_err(|_| {
                PyTypeError::new_err(
                    "arnold_state must be \"start\", \"fixed\" or a triple of numbers",
                )
            })?;
            ArnoldState::explicit([u.0, u.1, u.2])
        };
        let build = || -> core::Result<Robot<flows::AnyFlow>> {
            Robot::new(
                flows::AnyFlow {
                    kind: flow.kind.clone(),
                    time_scale: core::error::positive("time_scale", time_scale)?,
                },
                Heading::parse(heading)?,
                speed,
                step,
                Integrator::parse(integrator)?,
                state?,
                Mode::parse(mode)?,
            )
        };
        build()
            .map(|inner| PyRobot { inner })
            .map_err(|e| to_py_err(py, e))
    }

    /// The flow's initial state `(x0, y0, z0)` for a robot starting at `start`.
    fn initial_state(&self, start: (f64, f64)) -> (f64, f64, f64) {
        let r = &self.inner;
        let [x, y, z] = r.arnold_state.initial_for(&r.flow, [start.0, start.1]);
        (x, y, z)
    }
}

/// A validated workplace (Python: `arnold_ccpp.Workplace`).
#[pyclass(name = "WorkplaceSpec", frozen, module = "arnold_ccpp._arnold")]
pub(crate) struct PyWorkplace {
    pub(crate) inner: Workplace,
}

#[pymethods]
impl PyWorkplace {
    #[new]
    fn new(py: Python<'_>, width: f64, height: f64, cell: f64) -> PyResult<Self> {
        Workplace::new(width, height, cell)
            .map(|inner| PyWorkplace { inner })
            .map_err(|e| to_py_err(py, e))
    }

    /// Number of columns.
    #[getter]
    fn nx(&self) -> usize {
        self.inner.nx()
    }

    /// Number of rows.
    #[getter]
    fn ny(&self) -> usize {
        self.inner.ny()
    }

    /// The row-major cell index `iy * nx + ix` of each point, int64 `(N,)`; -1 outside Ω.
    fn cell_indices<'py>(
        &self,
        py: Python<'py>,
        path: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<i64>>> {
        let pts = points(&path, "path")?;
        let w = &self.inner;
        let idx: Vec<i64> = py.detach(|| {
            pts.iter()
                .map(|&p| w.cell_index(p).map_or(-1, |i| i as i64))
                .collect()
        });
        Ok(idx.into_pyarray(py))
    }

    /// Every point folded into Ω as seen in mirrors at the walls, float64 `(N, 2)`.
    fn fold<'py>(
        &self,
        py: Python<'py>,
        path: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let pts = points(&path, "path")?;
        let out = py.detach(|| core::mirror::fold(&self.inner, pts));
        points_out(py, out)
    }
}

/// Integrates `robot` from `start` for `n` steps without the GIL: the full states as float64
/// `(n + 1, 5)` if `full`, else the positions as `(n + 1, 2)`.
fn integrate<'py>(
    py: Python<'py>,
    robot: &PyRobot,
    start: (f64, f64),
    n: usize,
    max_points: u64,
    full: bool,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    check_points(py, n, max_points)?;
    let r = &robot.inner;
    let s = [start.0, start.1];
    let flat = run_long(py, None, |control| {
        Ok(if full {
            r.try_states(s, n, control)?.into_flattened()
        } else {
            let mut out = Vec::new();
            r.try_trajectory_into(s, n, control, &mut out)?;
            out.into_flattened()
        })
    })?;
    flat.into_pyarray(py)
        .reshape([n + 1, if full { 5 } else { 2 }])
}

/// Robot positions, float64 (n + 1, 2); row 0 is the start.
#[pyfunction]
#[pyo3(signature = (robot, start, n, max_points = DEFAULT_MAX_POINTS))]
fn trajectory<'py>(
    py: Python<'py>,
    robot: &PyRobot,
    start: (f64, f64),
    n: usize,
    max_points: u64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    integrate(py, robot, start, n, max_points, false)
}

/// Full states, float64 (n + 1, 5): x, y, z, xr, yr.
#[pyfunction]
#[pyo3(signature = (robot, start, n, max_points = DEFAULT_MAX_POINTS))]
fn states<'py>(
    py: Python<'py>,
    robot: &PyRobot,
    start: (f64, f64),
    n: usize,
    max_points: u64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    integrate(py, robot, start, n, max_points, true)
}

/// The Map: per-axis min–max of the path onto the workplace, float64 (N, 2).
#[pyfunction]
fn compress<'py>(
    py: Python<'py>,
    ws: &PyWorkplace,
    path: PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let pts = points(&path, "path")?;
    let out = py.detach(|| ws.inner.compress(pts));
    points_out(py, out)
}

/// Coverage rate in [0, 1] by `method` ("points", "segments" or "footprint" with `radius`).
#[pyfunction]
#[pyo3(signature = (ws, path, method = "points", radius = None))]
fn coverage(
    py: Python<'_>,
    ws: &PyWorkplace,
    path: PyReadonlyArray2<'_, f64>,
    method: &str,
    radius: Option<f64>,
) -> PyResult<f64> {
    let m = Method::parse(method, radius).map_err(|e| to_py_err(py, e))?;
    let pts = points(&path, "path")?;
    Ok(py.detach(|| ws.inner.coverage_by(pts, m)))
}

/// Coverage after each point, float64 (N,), by `method`.
#[pyfunction]
#[pyo3(signature = (ws, path, method = "points", radius = None))]
fn coverage_curve<'py>(
    py: Python<'py>,
    ws: &PyWorkplace,
    path: PyReadonlyArray2<'py, f64>,
    method: &str,
    radius: Option<f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let m = Method::parse(method, radius).map_err(|e| to_py_err(py, e))?;
    let pts = points(&path, "path")?;
    Ok(py
        .detach(|| ws.inner.coverage_curve_by(pts, m))
        .into_pyarray(py))
}

/// Visits per cell, uint32 (ny, nx).
#[pyfunction]
fn visit_counts<'py>(
    py: Python<'py>,
    ws: &PyWorkplace,
    path: PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, PyArray2<u32>>> {
    let pts = points(&path, "path")?;
    let counts = py.detach(|| ws.inner.visit_counts(pts));
    counts
        .into_pyarray(py)
        .reshape([ws.inner.ny(), ws.inner.nx()])
}

/// A contracted path and its axis factors `(kx, ky)`.
type Contracted<'py> = (Bound<'py, PyArray2<f64>>, (f64, f64));

/// The contraction: returns (path (N, 2), (kx, ky)).
#[pyfunction]
fn contract<'py>(
    py: Python<'py>,
    ws: &PyWorkplace,
    path: PyReadonlyArray2<'py, f64>,
    target: (f64, f64),
) -> PyResult<Contracted<'py>> {
    let pts = points(&path, "path")?;
    let c = py
        .detach(|| core::contract(&ws.inner, pts, [target.0, target.1]))
        .map_err(|e| to_py_err(py, e))?;
    Ok((points_out(py, c.path)?, (c.factors[0], c.factors[1])))
}

/// The mirror-mapping baseline. Returns a dict: path, reflection_steps, reflection_points.
#[pyfunction]
#[pyo3(signature = (ws, robot, start, n, mode, until_reflections = None, max_points = DEFAULT_MAX_POINTS))]
#[allow(clippy::too_many_arguments)]
fn mirror_mapping<'py>(
    py: Python<'py>,
    ws: &PyWorkplace,
    robot: &PyRobot,
    start: (f64, f64),
    n: usize,
    mode: &str,
    until_reflections: Option<usize>,
    max_points: u64,
) -> PyResult<Bound<'py, PyDict>> {
    check_points(py, n, max_points)?;
    let mode = MirrorMode::parse(mode).map_err(|e| to_py_err(py, e))?;
    let (r, w) = (&robot.inner, &ws.inner);
    let max_reflections = usize::try_from(max_points).unwrap_or(usize::MAX);
    let run = run_long(py, None, |control| {
        core::mirror::mirror_mapping_with(
            w,
            r,
            [start.0, start.1],
            n,
            mode,
            until_reflections,
            max_reflections,
            control,
        )
    })?;
    let d = PyDict::new(py);
    d.set_item("path", points_out(py, run.path)?)?;
    d.set_item(
        "reflection_steps",
        run.reflection_steps
            .iter()
            .map(|&i| i as i64)
            .collect::<Vec<_>>()
            .into_pyarray(py),
    )?;
    d.set_item("reflection_points", points_out(py, run.reflection_points)?)?;
    Ok(d)
}

/// The three Lyapunov exponents of `flow` (largest first), per unit of the flow's time.
#[pyfunction]
#[pyo3(signature = (flow, state, step, transient, time, renormalize_every))]
fn lyapunov_exponents<'py>(
    py: Python<'py>,
    flow: &flows::PyFlow,
    state: (f64, f64, f64),
    step: f64,
    transient: f64,
    time: f64,
    renormalize_every: usize,
) -> PyResult<Bound<'py, PyTuple>> {
    let flow = &flow.kind;
    let opts = core::LyapunovOptions {
        step,
        transient,
        time,
        renormalize_every,
    };
    let ex = run_long(py, None, |control| {
        core::lyapunov::lyapunov_exponents_with(flow, [state.0, state.1, state.2], &opts, control)
    })?;
    PyTuple::new(py, ex)
}

#[pymodule]
mod _arnold {
    #[pymodule_export]
    use super::drive::{chaotic_drive_states, drive_track, drive_trajectory};
    #[pymodule_export]
    use super::flows::PyFlow;
    #[pymodule_export]
    use super::maps::{map_from_classes, map_from_polygons, map_from_ros, PyMap};
    #[pymodule_export]
    use super::plan::{
        build_candidates, plan, PyCandidates, PyGreedyOptions, PyPlan, PyPlanOptions, PySection,
    };
    #[pymodule_export]
    use super::planmaps::{map_reflect, map_sweep};
    #[pymodule_export]
    use super::{
        compress, contract, coverage, coverage_curve, lyapunov_exponents, mirror_mapping, states,
        trajectory, visit_counts, PyRobot, PyWorkplace,
    };
}
