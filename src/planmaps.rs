//! Bindings of the map baselines: the sweep (grid serpentine joined by shortest collision-free
//! transits) and walks reflected at obstacle edges. Points are in the map's local frame.

use arnold_core as core;
use core::error::Error;
use core::reflect::reflect_walk;
use core::transit::Obstacles;
use numpy::{PyArray2, PyReadonlyArray2};
use pyo3::prelude::*;

use crate::maps::PyMap;
use crate::{points, points_out, readonly, to_py_err};

/// A path and pairs of indices into it: a sweep's transits `(first_index, steps)`, a reflected
/// walk's bounces `(row, step)`.
type PathAndPairs<'py> = (Bound<'py, PyArray2<f64>>, Vec<(usize, usize)>);

/// The sweep baseline on `map` from `start` (local frame), points at most `step` apart, until
/// every cell reachable from `start` is covered: float64 `(N, 2)`, local frame, and its transits
/// as `(first_index, steps)`.
#[pyfunction]
pub(crate) fn map_sweep<'py>(
    py: Python<'py>,
    map: &PyMap,
    start: (f64, f64),
    step: f64,
) -> PyResult<PathAndPairs<'py>> {
    if !(step.is_finite() && step > 0.0) {
        return Err(to_py_err(
            py,
            Error::invalid("step", step, "a finite number > 0"),
        ));
    }
    let m = map.inner.clone();
    let s = [start.0, start.1];
    let sweep = py
        .detach(|| {
            let reach = m.reach("start", s)?;
            let ob = Obstacles::new(&m, &reach);
            Ok(ob.sweep(m.grid(), s, step))
        })
        .map_err(|e| to_py_err(py, e))?;
    Ok((readonly(points_out(py, sweep.path)?)?, sweep.transits))
}

/// The walk from `start` (local frame) by the raw `steps` (`(N, 2)` displacements), reflected
/// at every obstacle edge and at the map's boundary (`turn`: mirrors apply to the later steps
/// too). Returns `(path, bounces)`: the path (start, bounce points and step ends, local frame)
/// and, per bounce, `(row of its point, step it happened in)`.
#[pyfunction]
pub(crate) fn map_reflect<'py>(
    py: Python<'py>,
    map: &PyMap,
    start: (f64, f64),
    steps: PyReadonlyArray2<'py, f64>,
    turn: bool,
) -> PyResult<PathAndPairs<'py>> {
    let d = points(&steps, "steps")?.to_vec();
    if let Some(i) = d
        .iter()
        .position(|v| !(v[0].is_finite() && v[1].is_finite()))
    {
        return Err(to_py_err(
            py,
            Error::invalid("steps", format!("row {i}"), "finite displacements"),
        ));
    }
    let m = map.inner.clone();
    let s = [start.0, start.1];
    m.start_label("start", s).map_err(|e| to_py_err(py, e))?;
    let (path, bounces) = py.detach(|| reflect_walk(m.free(), s, &d, turn));
    Ok((readonly(points_out(py, path)?)?, bounces))
}
