//! Bindings of `arnold_core::drive`: timed trajectories from a plan, tracking, the 6-D robot.

use arnold_core as core;
use core::drive::{
    self, geometry::ReferenceOptions, ChaoticDrive, Corners, Gains, Limits, TimingOptions,
    TrackOptions,
};
use numpy::{IntoPyArray, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::{check_points, points, run_long, to_py_err, PyRobot};

/// A float64 (K, D) array.
type Rows<'py> = Bound<'py, PyArray2<f64>>;

fn rows<'py, const D: usize>(py: Python<'py>, v: Vec<[f64; D]>) -> PyResult<Rows<'py>> {
    let n = v.len();
    v.into_flattened().into_pyarray(py).reshape([n, D])
}

#[allow(clippy::too_many_arguments)]
fn limits(
    py: Python<'_>,
    wheel_base: f64,
    max_wheel_speed: f64,
    max_accel: f64,
    max_angular_accel: f64,
    min_turn_radius: Option<f64>,
) -> PyResult<Limits> {
    Limits::new(
        wheel_base,
        max_wheel_speed,
        max_accel,
        max_angular_accel,
        min_turn_radius,
    )
    .map_err(|e| to_py_err(py, e))
}

/// Timed trajectory of a plan (float64 (N, 2), metres) for a differential-drive base.
///
/// Returns a dict: `samples` float64 (K, 8) rows (t, x, y, yaw, v, w, v_l, v_r), `plan_index`
/// int64 (K,), `vertices` int64, `duration`, `rounded`, `spins`, `total_turn`, `length`.
#[pyfunction]
#[pyo3(signature = (plan, base, min_turn_radius, corners, tolerance, turn_in_place, pinned,
                    timing, progress = None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn drive_trajectory<'py>(
    py: Python<'py>,
    plan: PyReadonlyArray2<'py, f64>,
    base: (f64, f64, f64, f64),
    min_turn_radius: Option<f64>,
    corners: &str,
    tolerance: f64,
    turn_in_place: bool,
    pinned: Vec<usize>,
    timing: (f64, f64, u64),
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let (wheel_base, max_wheel_speed, max_accel, max_angular_accel) = base;
    let (ds, dt, max_samples) = timing;
    let lim = limits(
        py,
        wheel_base,
        max_wheel_speed,
        max_accel,
        max_angular_accel,
        min_turn_radius,
    )?;
    let corners = Corners::parse(corners).map_err(|e| to_py_err(py, e))?;
    let pts = points(&plan, "plan")?;
    let ropts = ReferenceOptions {
        corners,
        tolerance,
        turn_in_place,
        pinned,
    };
    let topts = TimingOptions {
        ds,
        dt,
        max_samples,
    };
    let tr = run_long(py, progress, |control| {
        let r = drive::build_reference(pts, &lim, &ropts)?;
        drive::time_reference(r, &lim, &topts, control)
    })?;
    let d = PyDict::new(py);
    let r = &tr.reference;
    d.set_item("duration", tr.duration)?;
    d.set_item("rounded", r.rounded)?;
    d.set_item("spins", r.spins)?;
    d.set_item("total_turn", r.total_turn)?;
    d.set_item("length", r.length)?;
    d.set_item(
        "vertices",
        r.vertices
            .iter()
            .map(|&i| i as i64)
            .collect::<Vec<_>>()
            .into_pyarray(py),
    )?;
    d.set_item(
        "plan_index",
        tr.plan_index
            .iter()
            .map(|&i| i as i64)
            .collect::<Vec<_>>()
            .into_pyarray(py),
    )?;
    d.set_item("samples", rows(py, tr.samples)?)?;
    Ok(d)
}

/// Closed-loop tracking of a reference float64 (K, 6) rows (t, x, y, yaw, v, w) by Kanayama's
/// controller. Returns a dict: `samples` (K, 8), `error` (K,), `max_error`, `rms_error`.
#[pyfunction]
#[pyo3(signature = (reference, base, gains, start, noise, seed, progress = None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn drive_track<'py>(
    py: Python<'py>,
    reference: PyReadonlyArray2<'py, f64>,
    base: (f64, f64, f64, f64),
    gains: (f64, f64, f64),
    start: (f64, f64, f64),
    noise: f64,
    seed: u64,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let (wheel_base, max_wheel_speed, max_accel, max_angular_accel) = base;
    let lim = limits(
        py,
        wheel_base,
        max_wheel_speed,
        max_accel,
        max_angular_accel,
        None,
    )?;
    let gains = Gains::new(gains.0, gains.1, gains.2).map_err(|e| to_py_err(py, e))?;
    if reference.shape()[1] != 6 {
        return Err(PyTypeError::new_err(format!(
            "reference must have shape (K, 6), got {:?}",
            reference.shape()
        )));
    }
    let flat = reference
        .as_slice()
        .map_err(|_| PyTypeError::new_err("reference must be C-contiguous"))?;
    let refs = flat.as_chunks::<6>().0;
    let opts = TrackOptions {
        gains,
        start: [start.0, start.1, start.2],
        noise,
        seed,
    };
    let t = run_long(py, progress, |control| {
        drive::track(refs, &lim, &opts, control)
    })?;
    let d = PyDict::new(py);
    d.set_item("max_error", t.max_error)?;
    d.set_item("rms_error", t.rms_error)?;
    d.set_item("error", t.error.into_pyarray(py))?;
    d.set_item("samples", rows(py, t.samples)?)?;
    Ok(d)
}

/// The 6-D chaotic robot of Eq. 4: states float64 (n + 1, 6) (x, y, z, x_r, y_r, theta) and
/// wheel speeds float64 (n + 1, 2) (v_l, v_r).
#[pyfunction]
#[pyo3(signature = (robot, start, n, wheel_base, max_wheel_speed, gain, max_points))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn chaotic_drive_states<'py>(
    py: Python<'py>,
    robot: &PyRobot,
    start: (f64, f64),
    n: usize,
    wheel_base: f64,
    max_wheel_speed: f64,
    gain: f64,
    max_points: u64,
) -> PyResult<(Rows<'py>, Rows<'py>)> {
    check_points(py, n, max_points)?;
    let drive =
        ChaoticDrive::new(wheel_base, max_wheel_speed, gain).map_err(|e| to_py_err(py, e))?;
    let r = &robot.inner;
    let (s, w) = run_long(py, None, |_| {
        Ok(drive::chaotic_states(r, &drive, [start.0, start.1], n))
    })?;
    Ok((rows(py, s)?, rows(py, w)?))
}
