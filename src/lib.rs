//! PyO3 bindings of arnold-core: convert, release the GIL, call the core, convert back.
//!
//! Everything user-facing lives in the Python package `arnold_ccpp`; this private module
//! (`arnold_ccpp._arnold`) only validates through the core's constructors and moves arrays.

use std::sync::mpsc;
use std::time::Duration;

use arnold_core as core;
use core::{
    candidates::Search, Arnold, ArnoldState, Candidate, Control, GreedyOptions, Heading,
    Integrator, Method, MirrorMode, Mode, PlanOptions, Robot, Scoring, Selection, Workplace,
};
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2,
    PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyRuntimeError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple, PyType};

/// The largest number of points a trajectory call returns unless `max_points` is raised.
const DEFAULT_MAX_POINTS: u64 = 50_000_000;

/// Raises the Python exception of the package's hierarchy (`arnold_ccpp.errors`) for a core error.
fn to_py_err(py: Python<'_>, err: core::Error) -> PyErr {
    let class = match &err {
        core::Error::InvalidParameter { .. } => "ParameterError",
        core::Error::TooLarge { .. } => "LimitError",
        core::Error::EmptyCandidates => "EmptyCandidatesError",
        core::Error::NonFinite { .. } => "NonFiniteError",
        core::Error::Cancelled => "CancelledError",
    };
    let msg = err.to_string();
    match py
        .import("arnold_ccpp.errors")
        .and_then(|m| m.getattr(class))
        .and_then(|c| c.cast_into::<PyType>().map_err(PyErr::from))
    {
        Ok(ty) => PyErr::from_type(ty, msg),
        Err(e) => e,
    }
}

/// Runs `work` without the GIL on a worker thread while this thread polls for Ctrl-C
/// (`check_signals`) and reports progress to `progress(done, total)` about every 100 ms.
/// A signal or a failing callback cancels the work and is re-raised.
fn run_long<T: Send>(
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
                let out = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| work(control)));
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
fn points<'a>(arr: &'a PyReadonlyArray2<'_, f64>, name: &str) -> PyResult<&'a [[f64; 2]]> {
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
fn points_out<'py>(py: Python<'py>, pts: Vec<[f64; 2]>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let n = pts.len();
    pts.into_flattened().into_pyarray(py).reshape([n, 2])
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
struct PyRobot {
    inner: Robot<Arnold>,
}

#[pymethods]
impl PyRobot {
    /// Validates and stores the robot. `arnold_state` is "start", "fixed" or a triple.
    #[new]
    #[pyo3(signature = (a, b, c, heading, speed, step, integrator, arnold_state, mode))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        a: f64,
        b: f64,
        c: f64,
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
        let build = || -> core::Result<Robot<Arnold>> {
            Robot::new(
                Arnold::new(a, b, c)?,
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
}

/// A validated workplace (Python: `arnold_ccpp.Workplace`).
#[pyclass(name = "WorkplaceSpec", frozen, module = "arnold_ccpp._arnold")]
struct PyWorkplace {
    inner: Workplace,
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
    let flat = run_long(py, None, |_| {
        Ok(if full {
            r.states(s, n).into_flattened()
        } else {
            r.trajectory(s, n).into_flattened()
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

/// Algorithm 1. Returns a dict of arrays: starts, horizons, mapped_starts, mapped_ends, coverage.
#[pyfunction]
#[pyo3(signature = (robot, ws, starts, horizons, threshold, threads = None, progress = None))]
#[allow(clippy::too_many_arguments)]
fn build_candidates<'py>(
    py: Python<'py>,
    robot: &PyRobot,
    ws: &PyWorkplace,
    starts: PyReadonlyArray2<'py, f64>,
    horizons: Vec<usize>,
    threshold: f64,
    threads: Option<usize>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let search = Search::new(horizons, threshold).map_err(|e| to_py_err(py, e))?;
    let pts = points(&starts, "starts")?;
    let (r, w) = (&robot.inner, &ws.inner);
    let cands = run_long(py, progress, |control| {
        core::build_candidates(r, w, pts, &search, threads, control)
    })?;
    candidates_dict(py, &cands)
}

fn candidates_dict<'py>(py: Python<'py>, cands: &[Candidate]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item(
        "starts",
        points_out(py, cands.iter().map(|c| c.start).collect())?,
    )?;
    d.set_item(
        "horizons",
        cands
            .iter()
            .map(|c| c.n as i64)
            .collect::<Vec<_>>()
            .into_pyarray(py),
    )?;
    d.set_item(
        "mapped_starts",
        points_out(py, cands.iter().map(|c| c.mapped_start).collect())?,
    )?;
    d.set_item(
        "mapped_ends",
        points_out(py, cands.iter().map(|c| c.mapped_end).collect())?,
    )?;
    d.set_item(
        "coverage",
        cands
            .iter()
            .map(|c| c.coverage)
            .collect::<Vec<_>>()
            .into_pyarray(py),
    )?;
    Ok(d)
}

/// Counts as an int64 array.
fn ints<'py>(py: Python<'py>, it: impl Iterator<Item = usize>) -> Bound<'py, PyArray1<i64>> {
    it.map(|x| x as i64).collect::<Vec<_>>().into_pyarray(py)
}

/// Heading codes of the bindings: 0 = x, 1 = y, 2 = z (the Python layer converts).
fn heading_from_code(code: u8) -> core::Result<Heading> {
    match code {
        0 => Ok(Heading::X),
        1 => Ok(Heading::Y),
        2 => Ok(Heading::Z),
        _ => Err(core::Error::invalid(
            "headings[]",
            code,
            "0 (x), 1 (y) or 2 (z)",
        )),
    }
}

/// The planner of §6 with the selection strategy `selection` ("nearest": the paper's; "greedy":
/// coverage-aware). `headings` (uint8 codes, one per record) regenerates each record with its own
/// heading. Returns a dict (path, sections as arrays, coverage, …).
#[pyfunction]
#[pyo3(signature = (ws, robot, start, starts, horizons, mapped_starts, mapped_ends, cand_coverage,
                    target, max_sections, max_iterations, allow_reuse, min_factor, avoid_walls,
                    progress = None, headings = None, selection = "nearest", k = 400,
                    min_section = 10, scoring = "mixed", iteration_cost = 0.05, cut = true,
                    margin = 0.5))]
#[allow(clippy::too_many_arguments)]
fn plan<'py>(
    py: Python<'py>,
    ws: &PyWorkplace,
    robot: &PyRobot,
    start: (f64, f64),
    starts: PyReadonlyArray2<'py, f64>,
    horizons: Vec<usize>,
    mapped_starts: PyReadonlyArray2<'py, f64>,
    mapped_ends: PyReadonlyArray2<'py, f64>,
    cand_coverage: Vec<f64>,
    target: f64,
    max_sections: usize,
    max_iterations: usize,
    allow_reuse: bool,
    min_factor: f64,
    avoid_walls: bool,
    progress: Option<Py<PyAny>>,
    headings: Option<PyReadonlyArray1<'py, u8>>,
    selection: &str,
    k: usize,
    min_section: usize,
    scoring: &str,
    iteration_cost: f64,
    cut: bool,
    margin: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let opts = PlanOptions::new(
        target,
        max_sections,
        max_iterations,
        allow_reuse,
        min_factor,
        avoid_walls,
    )
    .map_err(|e| to_py_err(py, e))?;
    let sel = Scoring::parse(scoring, iteration_cost)
        .and_then(|scoring| {
            let greedy = GreedyOptions {
                k,
                min_section,
                scoring,
                cut,
                margin,
            };
            Selection::parse(selection, greedy)
        })
        .map_err(|e| to_py_err(py, e))?;
    let heads: Option<Vec<Heading>> = match &headings {
        None => None,
        Some(h) => Some(
            h.as_slice()
                .map_err(|_| PyTypeError::new_err("headings must be C-contiguous"))?
                .iter()
                .map(|&c| heading_from_code(c))
                .collect::<core::Result<_>>()
                .map_err(|e| to_py_err(py, e))?,
        ),
    };
    let (s, ms, me) = (
        points(&starts, "starts")?,
        points(&mapped_starts, "mapped_starts")?,
        points(&mapped_ends, "mapped_ends")?,
    );
    let k = s.len();
    if ms.len() != k || me.len() != k || horizons.len() != k || cand_coverage.len() != k {
        return Err(PyTypeError::new_err(
            "candidate arrays must all have the same length",
        ));
    }
    let cands: Vec<Candidate> = (0..k)
        .map(|i| Candidate {
            start: s[i],
            n: horizons[i],
            mapped_start: ms[i],
            mapped_end: me[i],
            coverage: cand_coverage[i],
        })
        .collect();
    let (r, w) = (&robot.inner, &ws.inner);
    let p = run_long(py, progress, |control| {
        core::plan_with(
            w,
            r,
            [start.0, start.1],
            &cands,
            heads.as_deref(),
            &opts,
            &sel,
            control,
        )
    })?;
    let d = PyDict::new(py);
    let length = p.length();
    d.set_item("coverage", p.coverage)?;
    d.set_item("iterations", p.iterations)?;
    d.set_item("reached_at", p.reached_at)?;
    d.set_item("reason", p.reason.as_str())?;
    d.set_item("length", length)?;
    let sec = &p.sections;
    d.set_item(
        "section_candidate",
        sec.iter()
            .map(|x| x.candidate as i64)
            .collect::<Vec<_>>()
            .into_pyarray(py),
    )?;
    d.set_item(
        "section_start",
        points_out(py, sec.iter().map(|x| x.start).collect())?,
    )?;
    d.set_item(
        "section_n",
        sec.iter()
            .map(|x| x.n as i64)
            .collect::<Vec<_>>()
            .into_pyarray(py),
    )?;
    d.set_item(
        "section_heading",
        sec.iter().map(|x| x.heading.as_str()).collect::<Vec<_>>(),
    )?;
    d.set_item("section_used", ints(py, sec.iter().map(|x| x.used)))?;
    d.set_item(
        "section_mapped_start",
        points_out(py, sec.iter().map(|x| x.mapped_start).collect())?,
    )?;
    d.set_item(
        "section_target",
        points_out(py, sec.iter().map(|x| x.target).collect())?,
    )?;
    d.set_item(
        "section_factors",
        points_out(py, sec.iter().map(|x| x.factors).collect())?,
    )?;
    d.set_item(
        "section_first_index",
        sec.iter()
            .map(|x| x.first_index as i64)
            .collect::<Vec<_>>()
            .into_pyarray(py),
    )?;
    d.set_item(
        "section_coverage",
        sec.iter()
            .map(|x| x.coverage_after)
            .collect::<Vec<_>>()
            .into_pyarray(py),
    )?;
    d.set_item("path", points_out(py, p.path)?)?;
    Ok(d)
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
    let run = run_long(py, None, |_| {
        core::mirror_mapping(w, r, [start.0, start.1], n, mode, until_reflections)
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

/// The three Lyapunov exponents of the Arnold flow (largest first), per unit time.
#[pyfunction]
#[pyo3(signature = (a, b, c, state, step, transient, time, renormalize_every))]
#[allow(clippy::too_many_arguments)]
fn lyapunov_exponents<'py>(
    py: Python<'py>,
    a: f64,
    b: f64,
    c: f64,
    state: (f64, f64, f64),
    step: f64,
    transient: f64,
    time: f64,
    renormalize_every: usize,
) -> PyResult<Bound<'py, PyTuple>> {
    let flow = Arnold::new(a, b, c).map_err(|e| to_py_err(py, e))?;
    let opts = core::LyapunovOptions {
        step,
        transient,
        time,
        renormalize_every,
    };
    let ex = run_long(py, None, |control| {
        core::lyapunov::lyapunov_exponents_with(&flow, [state.0, state.1, state.2], &opts, control)
    })?;
    PyTuple::new(py, ex)
}

#[pymodule]
mod _arnold {
    #[pymodule_export]
    use super::{
        build_candidates, compress, contract, coverage, coverage_curve, lyapunov_exponents,
        mirror_mapping, plan, states, trajectory, visit_counts, PyRobot, PyWorkplace,
    };
}
