//! The typed objects of the candidate search and the planner: a candidate set that owns its
//! validated records, the planner's options, and the plan it returns.

use arnold_core as core;
use core::candidates::{validate_records, Search, DEFAULT_MAX_RECORDS, MAX_HORIZON};
use core::greedy::{
    DEFAULT_ITERATION_COST, DEFAULT_K, DEFAULT_MARGIN, DEFAULT_MAX_SECTION, DEFAULT_MIN_SECTION,
};
use core::planner::{
    DEFAULT_MAX_ITERATIONS, DEFAULT_MAX_SECTIONS, DEFAULT_MIN_FACTOR, DEFAULT_TARGET,
};
use core::{Candidate, GreedyOptions, Heading, PlanOptions, Selection};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;

use crate::maps::PyMap;
use crate::{points, points_out, readonly, run_long, to_py_err, PyRobot, PyWorkplace};
use core::error::DEFAULT_MAX_POINTS;

/// The records of Algorithm 1, owned and validated (Python: `arnold_ccpp.CandidateSet` wraps it).
#[pyclass(name = "CandidateSet", frozen, module = "arnold_ccpp._arnold")]
pub(crate) struct PyCandidates {
    pub(crate) records: Vec<Candidate>,
    pub(crate) headings: Vec<Heading>,
}

/// One heading per record, parsed from its letter (`"x"`, `"y"`, `"z"`).
fn parse_headings(letters: &str) -> core::Result<Vec<Heading>> {
    letters
        .char_indices()
        .map(|(i, ch)| {
            Heading::parse(ch.encode_utf8(&mut [0; 4])).map_err(|_| {
                core::Error::invalid(
                    "headings",
                    format!("record {i}: {ch:?}"),
                    "one of \"x\", \"y\", \"z\" per record",
                )
            })
        })
        .collect()
}

fn same_length(name: &'static str, got: usize, want: usize) -> core::Result<()> {
    if got == want {
        Ok(())
    } else {
        Err(core::Error::invalid(
            name,
            format!("{got} records"),
            format!("one per record ({want}, as starts)"),
        ))
    }
}

#[pymethods]
impl PyCandidates {
    /// Validates hand-made records on `ws`: starts `(k, 2)`, horizons `(k,)` int64,
    /// mapped_starts and mapped_ends `(k, 2)` in Ω, coverage `(k,)` in [0, 1], and `headings` a
    /// string of `k` letters x/y/z.
    #[new]
    #[pyo3(signature = (ws, starts, horizons, mapped_starts, mapped_ends, coverage, headings))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        ws: &PyWorkplace,
        starts: PyReadonlyArray2<'_, f64>,
        horizons: PyReadonlyArray1<'_, i64>,
        mapped_starts: PyReadonlyArray2<'_, f64>,
        mapped_ends: PyReadonlyArray2<'_, f64>,
        coverage: PyReadonlyArray1<'_, f64>,
        headings: &str,
    ) -> PyResult<Self> {
        let s = points(&starts, "starts")?;
        let (ms, me) = (
            points(&mapped_starts, "mapped_starts")?,
            points(&mapped_ends, "mapped_ends")?,
        );
        let hs = horizons
            .as_slice()
            .map_err(|_| PyTypeError::new_err("horizons must be C-contiguous"))?;
        let cov = coverage
            .as_slice()
            .map_err(|_| PyTypeError::new_err("coverage must be C-contiguous"))?;
        let build = || -> core::Result<PyCandidates> {
            let k = s.len();
            core::error::within_limit(
                "records (rows of starts)",
                k as u128,
                DEFAULT_MAX_RECORDS as u128,
            )?;
            same_length("horizons", hs.len(), k)?;
            same_length("mapped_starts", ms.len(), k)?;
            same_length("mapped_ends", me.len(), k)?;
            same_length("coverage", cov.len(), k)?;
            let heads = parse_headings(headings)?;
            same_length("headings", heads.len(), k)?;
            let mut records = Vec::with_capacity(k);
            for i in 0..k {
                let n = usize::try_from(hs[i]).map_err(|_| {
                    core::Error::invalid(
                        "horizons",
                        format!("record {i}: {}", hs[i]),
                        "an integer >= 1",
                    )
                })?;
                records.push(Candidate {
                    start: s[i],
                    n,
                    mapped_start: ms[i],
                    mapped_end: me[i],
                    coverage: cov[i],
                    raw_bounds: None,
                });
            }
            validate_records(&ws.inner, &records)?;
            Ok(PyCandidates {
                records,
                headings: heads,
            })
        };
        build().map_err(|e| to_py_err(py, e))
    }

    fn __len__(&self) -> usize {
        self.records.len()
    }

    /// The records of `sets` one after the other, each with its heading (and the raw bounds a
    /// search stored, which a set made from arrays lacks). The caller checks that the sets were
    /// built on one workplace by robots that differ at most in their heading.
    #[staticmethod]
    fn concat(py: Python<'_>, sets: Vec<PyRef<'_, PyCandidates>>) -> PyResult<Self> {
        let total: u128 = sets.iter().map(|s| s.records.len() as u128).sum();
        core::error::within_limit(
            "records (rows of the sets together)",
            total,
            DEFAULT_MAX_RECORDS as u128,
        )
        .map_err(|e| to_py_err(py, e))?;
        Ok(PyCandidates {
            records: sets
                .iter()
                .flat_map(|s| s.records.iter().copied())
                .collect(),
            headings: sets
                .iter()
                .flat_map(|s| s.headings.iter().copied())
                .collect(),
        })
    }

    /// The longest horizon a record may have.
    #[classattr]
    const MAX_HORIZON: usize = MAX_HORIZON;

    /// The most records a set holds unless `max_records` is raised.
    #[classattr]
    const DEFAULT_MAX_RECORDS: u64 = DEFAULT_MAX_RECORDS;

    /// The paper's horizons, 800 to 1900 step 100.
    #[classattr]
    #[pyo3(name = "PAPER_HORIZONS")]
    fn paper_horizons() -> Vec<usize> {
        Search::paper().horizons
    }

    /// The paper's threshold on the first horizon's coverage, 0.40.
    #[classattr]
    #[pyo3(name = "PAPER_THRESHOLD")]
    fn paper_threshold() -> f64 {
        Search::paper().threshold
    }

    /// Raw starts, float64 `(k, 2)` (a read-only copy).
    #[getter]
    fn starts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        readonly(points_out(
            py,
            self.records.iter().map(|c| c.start).collect(),
        )?)
    }

    /// Horizons, int64 `(k,)` (a read-only copy).
    #[getter]
    fn horizons<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<i64>>> {
        let v: Vec<i64> = self.records.iter().map(|c| c.n as i64).collect();
        readonly(v.into_pyarray(py))
    }

    /// Mapped starts, float64 `(k, 2)` (a read-only copy).
    #[getter]
    fn mapped_starts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        readonly(points_out(
            py,
            self.records.iter().map(|c| c.mapped_start).collect(),
        )?)
    }

    /// Mapped ends, float64 `(k, 2)` (a read-only copy).
    #[getter]
    fn mapped_ends<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        readonly(points_out(
            py,
            self.records.iter().map(|c| c.mapped_end).collect(),
        )?)
    }

    /// Coverage of each record's mapped trajectory, float64 `(k,)` (a read-only copy).
    #[getter]
    fn coverage<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let v: Vec<f64> = self.records.iter().map(|c| c.coverage).collect();
        readonly(v.into_pyarray(py))
    }

    /// The heading letter of every record, one character per record.
    #[getter]
    fn headings(&self) -> String {
        self.headings.iter().map(|h| h.as_str()).collect()
    }
}

/// Algorithm 1 on `starts` (float64 `(N, 2)`) with `horizons` and `threshold`; the record limits
/// `max_starts` and `max_records` and the budget `max_memory` (bytes of working memory) are
/// checked before any work. Returns a `CandidateSet`.
#[pyfunction]
#[pyo3(signature = (robot, ws, starts, horizons, threshold, threads = None, progress = None,
                    max_starts = u64::MAX, max_records = u64::MAX, max_memory = None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn build_candidates(
    py: Python<'_>,
    robot: &PyRobot,
    ws: &PyWorkplace,
    starts: PyReadonlyArray2<'_, f64>,
    horizons: Vec<i64>,
    threshold: f64,
    threads: Option<usize>,
    progress: Option<Py<PyAny>>,
    max_starts: u64,
    max_records: u64,
    max_memory: Option<u64>,
) -> PyResult<PyCandidates> {
    let pts = points(&starts, "starts")?;
    let mut search = Search::from_signed(&horizons, threshold)
        .and_then(|s| {
            core::error::within_limit(
                "len(starts) (raise max_starts to allow more)",
                pts.len() as u128,
                max_starts as u128,
            )?;
            core::error::within_limit(
                "records (starts x horizons; raise max_records to allow more)",
                pts.len() as u128 * s.horizons.len() as u128,
                max_records as u128,
            )?;
            Ok(s)
        })
        .map_err(|e| to_py_err(py, e))?;
    if let Some(m) = max_memory {
        search.max_memory = m as u128;
    }
    let (r, w) = (&robot.inner, &ws.inner);
    let records = run_long(py, progress, |control| {
        core::build_candidates(r, w, pts, &search, threads, control)
    })?;
    Ok(PyCandidates {
        headings: vec![r.heading; records.len()],
        records,
    })
}

/// The planner's settings, validated by the core (Python: the keywords of `plan_coverage`).
#[pyclass(name = "PlanOptions", frozen, module = "arnold_ccpp._arnold")]
pub(crate) struct PyPlanOptions {
    inner: PlanOptions,
}

#[pymethods]
impl PyPlanOptions {
    #[new]
    #[pyo3(signature = (target = DEFAULT_TARGET, max_sections = DEFAULT_MAX_SECTIONS as i64,
                        max_iterations = DEFAULT_MAX_ITERATIONS as i64, allow_reuse = false,
                        min_factor = DEFAULT_MIN_FACTOR, avoid_walls = true,
                        max_points = DEFAULT_MAX_POINTS as i64))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        target: f64,
        max_sections: i64,
        max_iterations: i64,
        allow_reuse: bool,
        min_factor: f64,
        avoid_walls: bool,
        max_points: i64,
    ) -> PyResult<Self> {
        let build = || -> core::Result<PlanOptions> {
            let mut o = PlanOptions::new(
                target,
                max_sections,
                max_iterations,
                allow_reuse,
                min_factor,
                avoid_walls,
            )?;
            o.max_points = core::error::count("max_points", max_points, 2)? as u64;
            Ok(o)
        };
        build()
            .map(|inner| PyPlanOptions { inner })
            .map_err(|e| to_py_err(py, e))
    }

    #[getter]
    fn target(&self) -> f64 {
        self.inner.target
    }
    #[getter]
    fn max_sections(&self) -> usize {
        self.inner.max_sections
    }
    #[getter]
    fn max_iterations(&self) -> usize {
        self.inner.max_iterations
    }
    #[getter]
    fn allow_reuse(&self) -> bool {
        self.inner.allow_reuse
    }
    #[getter]
    fn min_factor(&self) -> f64 {
        self.inner.min_factor
    }
    #[getter]
    fn avoid_walls(&self) -> bool {
        self.inner.avoid_walls
    }
    #[getter]
    fn max_points(&self) -> u64 {
        self.inner.max_points
    }
}

/// The greedy selection's settings, validated by the core.
#[pyclass(name = "GreedyOptions", frozen, module = "arnold_ccpp._arnold")]
pub(crate) struct PyGreedyOptions {
    inner: GreedyOptions,
    iteration_cost: f64,
}

#[pymethods]
impl PyGreedyOptions {
    #[new]
    #[pyo3(signature = (k = DEFAULT_K as i64, min_section = DEFAULT_MIN_SECTION as i64,
                        scoring = "mixed", iteration_cost = DEFAULT_ITERATION_COST, cut = true,
                        margin = DEFAULT_MARGIN, max_section = DEFAULT_MAX_SECTION as i64,
                        max_scale = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        k: i64,
        min_section: i64,
        scoring: &str,
        iteration_cost: f64,
        cut: bool,
        margin: f64,
        max_section: i64,
        max_scale: Option<f64>,
    ) -> PyResult<Self> {
        GreedyOptions::new(
            k,
            min_section,
            scoring,
            iteration_cost,
            cut,
            max_section,
            margin,
            max_scale,
        )
        .map(|inner| PyGreedyOptions {
            inner,
            iteration_cost,
        })
        .map_err(|e| to_py_err(py, e))
    }

    #[getter]
    fn k(&self) -> usize {
        self.inner.k
    }
    #[getter]
    fn min_section(&self) -> usize {
        self.inner.min_section
    }
    #[getter]
    fn scoring(&self) -> &'static str {
        self.inner.scoring.as_str()
    }
    #[getter]
    fn iteration_cost(&self) -> f64 {
        self.iteration_cost
    }
    #[getter]
    fn cut(&self) -> bool {
        self.inner.cut
    }
    #[getter]
    fn margin(&self) -> f64 {
        self.inner.margin
    }
    #[getter]
    fn max_section(&self) -> usize {
        self.inner.max_section
    }
    #[getter]
    fn max_scale(&self) -> Option<f64> {
        self.inner.max_scale
    }
}

/// One appended section of a plan (Python: `arnold_ccpp.Section`).
#[pyclass(name = "Section", frozen, get_all, module = "arnold_ccpp._arnold")]
pub(crate) struct PySection {
    candidate: usize,
    raw_start: (f64, f64),
    n: usize,
    heading: &'static str,
    used: usize,
    mapped_start: (f64, f64),
    onto: (f64, f64),
    factors: (f64, f64),
    first_index: usize,
    coverage_after: f64,
}

impl From<&core::Section> for PySection {
    fn from(s: &core::Section) -> Self {
        let pair = |p: [f64; 2]| (p[0], p[1]);
        PySection {
            candidate: s.candidate,
            raw_start: pair(s.start),
            n: s.n,
            heading: s.heading.as_str(),
            used: s.used,
            mapped_start: pair(s.mapped_start),
            onto: pair(s.target),
            factors: pair(s.factors),
            first_index: s.first_index,
            coverage_after: s.coverage_after,
        }
    }
}

/// A planned path (Python: `arnold_ccpp.Plan` wraps it); `path` is read-only.
#[pyclass(name = "Plan", frozen, get_all, module = "arnold_ccpp._arnold")]
pub(crate) struct PyPlan {
    path: Py<PyArray2<f64>>,
    sections: Vec<Py<PySection>>,
    coverage: f64,
    iterations: usize,
    reached_at: Option<usize>,
    /// Why the plan stopped, and (after a `;`) whether the greedy's fallback search was capped.
    reason: String,
    path_length: f64,
    /// On a map, each transit as `(first_index, steps)`: it leaves from row `first_index` of
    /// `path` and appends `steps` rows.
    transits: Vec<(usize, usize)>,
    /// Total length of the transits.
    transit_length: f64,
}

impl PyPlan {
    fn from_core(py: Python<'_>, p: core::Plan) -> PyResult<Self> {
        let path_length = p.length();
        let sections = p
            .sections
            .iter()
            .map(|s| Py::new(py, PySection::from(s)))
            .collect::<PyResult<_>>()?;
        Ok(PyPlan {
            path: readonly(points_out(py, p.path)?)?.unbind(),
            sections,
            coverage: p.coverage,
            iterations: p.iterations,
            reached_at: p.reached_at,
            reason: if p.capped == 0 {
                p.reason.as_str().to_string()
            } else {
                format!(
                    "{}; the fallback search stopped at {} x k candidates in {} sections and took \
                     the nearest",
                    p.reason.as_str(),
                    core::greedy::MAX_FALLBACK_K,
                    p.capped
                )
            },
            path_length,
            transits: p
                .transits
                .iter()
                .map(|t| (t.first_index, t.steps))
                .collect(),
            transit_length: p.transits.iter().map(|t| t.length).sum::<f64>() + 0.0,
        })
    }
}

/// The planner of §6 from `start` over `candidates` with `options`; `greedy` selects the
/// coverage-aware selection with its options (`None`: the paper's nearest rule). Every record is
/// regenerated with `robot` but its own heading. With `map` (whose coverage grid must be `ws`),
/// the plan avoids the map's obstacles and covers its cells reachable from `start` (local frame).
/// `weights` (float64, one per cell, row-major from the bottom row) are what each cell is worth
/// to the greedy's score (cells of weight 0 do not count); `choice` `(seed, top, temperature)`
/// draws each section among the `top` best.
#[pyfunction]
#[pyo3(signature = (ws, robot, start, candidates, options, greedy = None, progress = None, map = None,
                    weights = None, choice = None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn plan(
    py: Python<'_>,
    ws: &PyWorkplace,
    robot: &PyRobot,
    start: (f64, f64),
    candidates: &PyCandidates,
    options: &PyPlanOptions,
    greedy: Option<&PyGreedyOptions>,
    progress: Option<Py<PyAny>>,
    map: Option<&PyMap>,
    weights: Option<PyReadonlyArray1<'_, f64>>,
    choice: Option<(u64, usize, f64)>,
) -> PyResult<PyPlan> {
    let selection = greedy.map_or(Selection::Nearest, |g| Selection::Greedy(g.inner));
    let (r, w, o) = (&robot.inner, &ws.inner, &options.inner);
    let c = candidates;
    let m = map.map(|m| m.inner.clone());
    if m.as_ref().is_some_and(|m| m.grid() != w) {
        return Err(PyValueError::new_err(
            "invalid map: its coverage grid is not the workplace ws",
        ));
    }
    let weights: Option<Vec<f64>> = match &weights {
        None => None,
        Some(a) => Some(
            a.as_slice()
                .map_err(|_| PyTypeError::new_err("weights must be C-contiguous"))?
                .to_vec(),
        ),
    };
    let choice = choice.map(|(seed, top, temperature)| core::greedy::KeyedChoice {
        seed,
        top,
        temperature,
    });
    let p = run_long(py, progress, |control| {
        let job = core::Job::new(w, r, [start.0, start.1], &c.records, o, &selection)
            .headings(Some(&c.headings))
            .weights(weights.as_deref())
            .choice(choice);
        core::plan_job(&job, m.as_deref(), control)
    })?;
    PyPlan::from_core(py, p)
}
