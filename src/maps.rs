//! Bindings of the map workplaces (`arnold_core::freespace`): building one from an occupancy-grid
//! map, polygons or pixel classes, and its queries (reachability, coverage of the reachable free
//! cells, the collision checker). Points cross in the map frame; the core works in the local one.

use std::path::PathBuf;
use std::sync::Arc;

use arnold_core as core;
use core::freespace::{raster, ros, FreeSpace, MapWorkplace};
use core::Method;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::{points, points_out, to_py_err};

/// A validated map workplace (Python: `arnold_ccpp.MapWorkplace`).
#[pyclass(name = "MapSpec", frozen, module = "arnold_ccpp._arnold")]
pub struct PyMap {
    pub(crate) inner: Arc<MapWorkplace>,
}

#[allow(clippy::too_many_arguments)]
fn build(
    py: Python<'_>,
    nx: usize,
    ny: usize,
    resolution: f64,
    origin: [f64; 2],
    radius: f64,
    cell: f64,
    class: Vec<u8>,
) -> PyResult<PyMap> {
    py.detach(|| {
        FreeSpace::new(nx, ny, resolution, origin, radius, class)
            .and_then(|f| MapWorkplace::new(f, cell))
    })
    .map(|m| PyMap { inner: Arc::new(m) })
    .map_err(|e| to_py_err(py, e))
}

fn limit(py: Python<'_>, nx: usize, ny: usize, max_pixels: u64) -> PyResult<()> {
    core::error::within_limit("map pixels", nx as u128 * ny as u128, max_pixels as u128)
        .map_err(|e| to_py_err(py, e))
}

/// A map from pixel classes: uint8 `(ny * nx,)` row-major with row 0 at the bottom, 0 free,
/// 1 occupied, 2 unknown.
#[pyfunction]
#[pyo3(signature = (classes, nx, ny, resolution, origin, robot_radius, cell, max_pixels))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn map_from_classes(
    py: Python<'_>,
    classes: PyReadonlyArray1<'_, u8>,
    nx: usize,
    ny: usize,
    resolution: f64,
    origin: (f64, f64),
    robot_radius: f64,
    cell: f64,
    max_pixels: u64,
) -> PyResult<PyMap> {
    limit(py, nx, ny, max_pixels)?;
    let class = classes
        .as_slice()
        .map_err(|_| PyTypeError::new_err("classes must be C-contiguous"))?
        .to_vec();
    build(
        py,
        nx,
        ny,
        resolution,
        [origin.0, origin.1],
        robot_radius,
        cell,
        class,
    )
}

/// Loads a ROS map_server YAML and its image. Returns `(map, metadata dict, occupancy)` with the
/// `OccupancyGrid` values as int8 `(ny, nx)`, row 0 at the bottom.
#[pyfunction]
#[pyo3(signature = (yaml, robot_radius, cell, max_pixels))]
pub(crate) fn map_from_ros<'py>(
    py: Python<'py>,
    yaml: PathBuf,
    robot_radius: f64,
    cell: f64,
    max_pixels: u64,
) -> PyResult<(PyMap, Bound<'py, PyDict>, Bound<'py, PyArray2<i8>>)> {
    let m = py
        .detach(|| ros::load(&yaml, max_pixels as u128))
        .map_err(|e| to_py_err(py, e))?;
    let meta = PyDict::new(py);
    meta.set_item("image", m.meta.image.display().to_string())?;
    meta.set_item("resolution", m.meta.resolution)?;
    meta.set_item("origin", m.meta.origin.to_vec())?;
    meta.set_item("negate", m.meta.negate)?;
    meta.set_item("occupied_thresh", m.meta.occupied_thresh)?;
    meta.set_item("free_thresh", m.meta.free_thresh)?;
    meta.set_item("mode", m.meta.mode.as_str())?;
    let class = ros::classes(&m.data);
    let map = build(
        py,
        m.width,
        m.height,
        m.meta.resolution,
        [m.meta.origin[0], m.meta.origin[1]],
        robot_radius,
        cell,
        class,
    )?;
    let occ = m.data.into_pyarray(py).reshape([m.height, m.width])?;
    Ok((map, meta, occ))
}

/// Rasterises polygons (a list of polygons, each a list of rings, each a float64 `(N, 2)` array;
/// the first ring is the outer one) at `resolution`: pixels whose centre is inside are free.
/// The map's lower-left corner is the polygons' bounding box corner less `margin`.
#[pyfunction]
#[pyo3(signature = (polygons, resolution, robot_radius, cell, max_pixels, margin = 0.0))]
pub(crate) fn map_from_polygons(
    py: Python<'_>,
    polygons: Vec<Vec<PyReadonlyArray2<'_, f64>>>,
    resolution: f64,
    robot_radius: f64,
    cell: f64,
    max_pixels: u64,
    margin: f64,
) -> PyResult<PyMap> {
    let mut polys: Vec<raster::Polygon> = Vec::with_capacity(polygons.len());
    let mut total = 0u128;
    for p in &polygons {
        let mut rings = Vec::with_capacity(p.len());
        for r in p {
            let pts = points(r, "polygon ring")?;
            total += pts.len() as u128;
            core::error::within_limit("polygon vertices", total, raster::MAX_VERTICES)
                .map_err(|e| to_py_err(py, e))?;
            rings.push(pts.to_vec());
        }
        polys.push(rings);
    }
    let err = |e| to_py_err(py, e);
    core::error::positive("resolution", resolution).map_err(err)?;
    if !(margin.is_finite() && margin >= 0.0) {
        return Err(err(core::Error::invalid(
            "margin",
            margin,
            "a finite number >= 0",
        )));
    }
    let polys = py.detach(|| raster::validate(&polys)).map_err(err)?;
    let (lo, hi) = raster::bounds(&polys);
    let origin = [lo[0] - margin, lo[1] - margin];
    let qx = ((hi[0] + margin - origin[0]) / resolution).ceil().max(1.0);
    let qy = ((hi[1] + margin - origin[1]) / resolution).ceil().max(1.0);
    core::error::within_limit(
        "map pixels",
        (qx * qy).min(1e30) as u128,
        max_pixels as u128,
    )
    .map_err(err)?;
    let (nx, ny) = (qx as usize, qy as usize);
    let class = py
        .detach(|| raster::fill(&polys, origin, resolution, nx, ny))
        .map_err(err)?;
    build(py, nx, ny, resolution, origin, robot_radius, cell, class)
}

/// The parameter names a start is checked under (core errors carry `&'static str` names).
fn static_name(name: &str) -> &'static str {
    match name {
        "start" => "start",
        "--start" => "--start",
        "target" => "target",
        _ => "path[0]",
    }
}

/// The coverage method of the bindings' string and radius.
fn method(py: Python<'_>, name: &str, radius: Option<f64>) -> PyResult<Method> {
    Method::parse(name, radius).map_err(|e| to_py_err(py, e))
}

#[pymethods]
impl PyMap {
    /// Pixels per row.
    #[getter]
    fn nx(&self) -> usize {
        self.inner.free().nx()
    }
    /// Rows of pixels.
    #[getter]
    fn ny(&self) -> usize {
        self.inner.free().ny()
    }
    /// Pixel side, metres.
    #[getter]
    fn resolution(&self) -> f64 {
        self.inner.free().resolution()
    }
    /// Lower-left corner of the map in the map frame.
    #[getter]
    fn origin(&self) -> (f64, f64) {
        let o = self.inner.free().origin();
        (o[0], o[1])
    }
    /// Map width (nx * resolution), metres.
    #[getter]
    fn width(&self) -> f64 {
        self.inner.free().width()
    }
    /// Map height, metres.
    #[getter]
    fn height(&self) -> f64 {
        self.inner.free().height()
    }
    /// Robot radius, metres.
    #[getter]
    fn robot_radius(&self) -> f64 {
        self.inner.free().radius()
    }
    /// Coverage-grid columns.
    #[getter]
    fn grid_nx(&self) -> usize {
        self.inner.grid().nx()
    }
    /// Coverage-grid rows.
    #[getter]
    fn grid_ny(&self) -> usize {
        self.inner.grid().ny()
    }

    /// Pixel classes, uint8 (ny, nx), row 0 at the bottom: 0 free, 1 occupied, 2 unknown.
    fn classes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<u8>>> {
        let f = self.inner.free();
        f.classes()
            .to_vec()
            .into_pyarray(py)
            .reshape([f.ny(), f.nx()])
    }

    /// Whether each pixel's centre is clear for the robot, bool (ny, nx).
    fn clear_pixels<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<bool>>> {
        let f = self.inner.free();
        let v: Vec<bool> = f.safe_labels().iter().map(|&l| l != 0).collect();
        v.into_pyarray(py).reshape([f.ny(), f.nx()])
    }

    /// Coverage-cell status for a start (map frame): uint8 (grid_ny, grid_nx), 0 reachable,
    /// 1 behind a passage narrower than the robot, 2 enclosed, 3 blocked.
    fn cell_status<'py>(
        &self,
        py: Python<'py>,
        start: (f64, f64),
        name: &str,
    ) -> PyResult<Bound<'py, PyArray2<u8>>> {
        let m = &self.inner;
        let local = m.free().to_local([start.0, start.1]);
        let name = static_name(name);
        let reach = m.reach(name, local).map_err(|e| to_py_err(py, e))?;
        let v: Vec<u8> = reach.status.iter().map(|&s| s as u8).collect();
        v.into_pyarray(py).reshape([m.grid().ny(), m.grid().nx()])
    }

    /// Pixel status for a start (map frame): uint8 (ny, nx), codes as `cell_status`, by each
    /// pixel's centre.
    fn pixel_status<'py>(
        &self,
        py: Python<'py>,
        start: (f64, f64),
        name: &str,
    ) -> PyResult<Bound<'py, PyArray2<u8>>> {
        let m = &self.inner;
        let local = m.free().to_local([start.0, start.1]);
        let st = m
            .pixel_status(static_name(name), local)
            .map_err(|e| to_py_err(py, e))?;
        let v: Vec<u8> = st.iter().map(|&s| s as u8).collect();
        v.into_pyarray(py).reshape([m.free().ny(), m.free().nx()])
    }

    /// Checks that `start` (map frame) is clear and joined to the free space; raises
    /// ParameterError naming `name` (and saying what it is too close to) otherwise.
    fn check_start(&self, py: Python<'_>, start: (f64, f64), name: &str) -> PyResult<()> {
        let m = &self.inner;
        let name: &'static str = static_name(name);
        m.start_label(name, m.free().to_local([start.0, start.1]))
            .map(|_| ())
            .map_err(|e| to_py_err(py, e))
    }

    /// Coverage after each point of `path` (map frame, float64 (N, 2)) as the fraction of the
    /// cells reachable from `start` (map frame; None: `path[0]`), float64 (N,).
    #[pyo3(signature = (path, method = "points", radius = None, start = None))]
    fn coverage_curve<'py>(
        &self,
        py: Python<'py>,
        path: PyReadonlyArray2<'py, f64>,
        method: &str,
        radius: Option<f64>,
        start: Option<(f64, f64)>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let meth = self::method(py, method, radius)?;
        let pts = points(&path, "path")?;
        let m = &self.inner;
        let curve = py
            .detach(|| {
                let local: Vec<[f64; 2]> = pts.iter().map(|&p| m.free().to_local(p)).collect();
                let (name, start) = match start {
                    Some(q) => ("start", m.free().to_local([q.0, q.1])),
                    None => ("path[0]", local.first().copied().unwrap_or([f64::NAN; 2])),
                };
                m.reach(name, start)
                    .map(|reach| m.coverage_curve(&reach, &local, meth))
            })
            .map_err(|e| to_py_err(py, e))?;
        Ok(curve.into_pyarray(py))
    }

    /// The collision checker: every segment of `path` (map frame) that comes within the robot
    /// radius of an occupied or unknown pixel or the map's edge (only the first if `first`).
    /// Returns a dict of arrays: segment (int64), t (float64, fraction along the segment),
    /// point (float64 (k, 2), map frame), kind (uint8: 1 occupied, 2 unknown, 3 edge),
    /// pixel (int64 (k, 2) as (ix, iy); -1 for the edge).
    #[pyo3(signature = (path, first = false))]
    fn collisions<'py>(
        &self,
        py: Python<'py>,
        path: PyReadonlyArray2<'py, f64>,
        first: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        let pts = points(&path, "path")?;
        let f = self.inner.free();
        let hits = py.detach(|| f.map_collisions(pts, first));
        let d = PyDict::new(py);
        d.set_item(
            "segment",
            hits.iter()
                .map(|h| h.0 as i64)
                .collect::<Vec<_>>()
                .into_pyarray(py),
        )?;
        d.set_item(
            "t",
            hits.iter()
                .map(|h| h.1.t)
                .collect::<Vec<_>>()
                .into_pyarray(py),
        )?;
        d.set_item(
            "point",
            points_out(py, hits.iter().map(|h| f.to_map(h.1.point)).collect())?,
        )?;
        d.set_item(
            "kind",
            hits.iter()
                .map(|h| h.1.kind)
                .collect::<Vec<_>>()
                .into_pyarray(py),
        )?;
        let pix: Vec<i64> = hits
            .iter()
            .flat_map(|h| match h.1.pixel {
                Some((x, y)) => [x as i64, y as i64],
                None => [-1, -1],
            })
            .collect();
        d.set_item("pixel", pix.into_pyarray(py).reshape([hits.len(), 2])?)?;
        Ok(d)
    }

    /// Whether each point (map frame, (N, 2)) is clear for the robot (the checker's rule),
    /// bool (N,).
    fn clear<'py>(
        &self,
        py: Python<'py>,
        pts: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<bool>>> {
        let p = points(&pts, "points")?;
        let f = self.inner.free();
        let out: Vec<bool> = py.detach(|| p.iter().map(|&q| f.map_point_clear(q)).collect());
        Ok(out.into_pyarray(py))
    }

    /// Exact distance (metres) from each point (map frame, (N, 2)) to the nearest occupied or
    /// unknown pixel or the map's edge (0 outside the map), float64 (N,).
    fn clearance<'py>(
        &self,
        py: Python<'py>,
        pts: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let p = points(&pts, "points")?;
        let f = self.inner.free();
        let out: Vec<f64> = py.detach(|| p.iter().map(|&q| f.clearance(f.to_local(q))).collect());
        Ok(out.into_pyarray(py))
    }
}
