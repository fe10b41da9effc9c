//! The complete-coverage planner (paper §6, docs/conventions.md#planner): repeatedly take the
//! candidate whose mapped start is nearest the current end, contract it onto the end, append it,
//! until the target coverage is reached. [`plan_with`] also offers the coverage-aware
//! [`Selection::Greedy`] (see [`crate::greedy`]) and candidate sets that mix headings.

use crate::candidates::{validate_records, Candidate};
use crate::contraction::{axis_maps_at_most, contract_into};
use crate::control::Control;
use crate::dynamics::{Flow, Heading, Robot};
use crate::error::{
    count, count_usize, unit_interval, within_limit, Error, Result, DEFAULT_MAX_MEMORY,
    DEFAULT_MAX_POINTS,
};
use crate::freespace::MapWorkplace;
use crate::greedy::{self, Pick};
use crate::nearest::nearest;
use crate::selection::Selection;
use crate::transit::{Obstacles, TransitScratch};
pub use crate::workplace::path_length;
use crate::workplace::{Grid, Workplace};

/// Why a plan stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// The target coverage was reached.
    TargetReached,
    /// `max_sections` sections were appended.
    MaxSections,
    /// `max_iterations` iterations were used.
    MaxIterations,
    /// Every candidate was used (and reuse was not allowed).
    CandidatesExhausted,
    /// On a map: no uncovered reachable cell can be reached any more (cannot happen while the
    /// coverage is below 1, reported rather than looped on).
    NoReachableCell,
}

impl StopReason {
    pub fn as_str(self) -> &'static str {
        match self {
            StopReason::TargetReached => "target reached",
            StopReason::MaxSections => "max_sections exhausted",
            StopReason::MaxIterations => "max_iterations exhausted",
            StopReason::CandidatesExhausted => "candidates used up",
            StopReason::NoReachableCell => "no uncovered reachable cell left",
        }
    }
}

/// Default of [`PlanOptions::target`] (the paper's 90 %).
pub const DEFAULT_TARGET: f64 = 0.90;
/// Default of [`PlanOptions::max_sections`].
pub const DEFAULT_MAX_SECTIONS: usize = 1000;
/// Default of [`PlanOptions::max_iterations`].
pub const DEFAULT_MAX_ITERATIONS: usize = 1_000_000;
/// Default of [`PlanOptions::min_factor`].
pub const DEFAULT_MIN_FACTOR: f64 = 0.5;

/// Planner settings.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanOptions {
    /// Coverage to reach, in [0, 1] (paper: 0.90).
    pub target: f64,
    /// Stop after this many sections.
    pub max_sections: usize,
    /// Do not start a new section once this many iterations are used.
    pub max_iterations: usize,
    /// Whether a candidate may be used more than once.
    pub allow_reuse: bool,
    /// Smallest contraction factor (on either axis) a candidate should need: the nearest candidate
    /// that satisfies it (and ends off the walls) is preferred; see `nearest`.
    pub min_factor: f64,
    /// Prefer candidates whose contracted end is off the walls (see `nearest`); `false` with
    /// `min_factor = 0` is the paper's literal nearest rule, which stalls on the paper's set.
    pub avoid_walls: bool,
    /// The most points the plan may hold: `max_iterations` plus the longest candidate (a plan
    /// overshoots `max_iterations` by at most one section) plus the start must fit, or the plan
    /// is refused before it starts.
    pub max_points: u64,
}

impl PlanOptions {
    /// Validated options (signed counts, so a negative value from an outside caller gets the
    /// same message as zero).
    pub fn new(
        target: f64,
        max_sections: i64,
        max_iterations: i64,
        allow_reuse: bool,
        min_factor: f64,
        avoid_walls: bool,
    ) -> Result<Self> {
        let o = PlanOptions {
            target,
            max_sections: count("max_sections", max_sections, 1)?,
            max_iterations: count("max_iterations", max_iterations, 1)?,
            allow_reuse,
            min_factor,
            avoid_walls,
            max_points: DEFAULT_MAX_POINTS,
        };
        o.validate()?;
        Ok(o)
    }

    /// Checks options built as a struct literal.
    pub fn validate(&self) -> Result<()> {
        unit_interval("target", self.target)?;
        count_usize("max_sections", self.max_sections, 1)?;
        count_usize("max_iterations", self.max_iterations, 1)?;
        unit_interval("min_factor", self.min_factor)?;
        Ok(())
    }
}

impl Default for PlanOptions {
    fn default() -> Self {
        PlanOptions {
            target: DEFAULT_TARGET,
            max_sections: DEFAULT_MAX_SECTIONS,
            max_iterations: DEFAULT_MAX_ITERATIONS,
            allow_reuse: false,
            min_factor: DEFAULT_MIN_FACTOR,
            avoid_walls: true,
            max_points: DEFAULT_MAX_POINTS,
        }
    }
}

/// One appended section.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Section {
    /// Index of the candidate record used.
    pub candidate: usize,
    /// The candidate's raw start and horizon.
    pub start: [f64; 2],
    pub n: usize,
    /// The heading the candidate was scored (and is regenerated) with.
    pub heading: Heading,
    /// Iterations appended: `n`, or fewer when the greedy selection cut the section short (the
    /// cut point is then the next end).
    pub used: usize,
    /// The candidate's mapped start (before contraction).
    pub mapped_start: [f64; 2],
    /// The point it was contracted onto (the previous end).
    pub target: [f64; 2],
    /// Contraction factors (x, y), each in [0, 1].
    pub factors: [f64; 2],
    /// Index in the path of the section's first point (its join point).
    pub first_index: usize,
    /// Coverage of the whole path after this section.
    pub coverage_after: f64,
}

/// A planned path.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    pub path: Vec<[f64; 2]>,
    pub sections: Vec<Section>,
    /// On a map, the transits between chaotic sections (empty on a rectangle).
    pub transits: Vec<Transit>,
    pub coverage: f64,
    /// Total iterations: the sum of the sections' `used` iterations (`path.len() - 1`).
    pub iterations: usize,
    /// Iteration at which the coverage first reached the target.
    pub reached_at: Option<usize>,
    pub reason: StopReason,
    /// Sections whose greedy fallback search stopped at [`greedy::MAX_FALLBACK_K`] times `k`
    /// candidates and took the nearest (0 for almost every plan).
    pub capped: usize,
}

/// A transit: a shortest collision-free route to uncovered space, driven when no chaotic section
/// adds a cell (maps only, see [`crate::transit`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transit {
    /// Index in the path of its first point (the end it leaves from).
    pub first_index: usize,
    /// Points it appends.
    pub steps: usize,
    /// Its length.
    pub length: f64,
}

impl Plan {
    /// Euclidean length of the path.
    pub fn length(&self) -> f64 {
        path_length(&self.path)
    }
}

/// Plans a continuous path from `start` with the nearest-candidate rule. Each chosen candidate's
/// trajectory is regenerated with `robot` (which must be the robot that built `cands`).
pub fn plan<F: Flow + Clone>(
    ws: &Workplace,
    robot: &Robot<F>,
    start: [f64; 2],
    cands: &[Candidate],
    opts: &PlanOptions,
    control: &Control,
) -> Result<Plan> {
    plan_with(
        ws,
        robot,
        start,
        cands,
        None,
        opts,
        &Selection::Nearest,
        control,
    )
}

/// Plans a continuous path from `start` with the given selection strategy.
///
/// `headings[i]`, if given, is the heading record `i` was scored with: its trajectory is
/// regenerated with `robot` but that heading, so one candidate set may mix headings (the paper's
/// future work 3). `None` uses `robot.heading` for every record.
#[allow(clippy::too_many_arguments)]
pub fn plan_with<F: Flow + Clone>(
    ws: &Workplace,
    robot: &Robot<F>,
    start: [f64; 2],
    cands: &[Candidate],
    headings: Option<&[Heading]>,
    opts: &PlanOptions,
    selection: &Selection,
    control: &Control,
) -> Result<Plan> {
    plan_job(
        &Job::new(ws, robot, start, cands, opts, selection).headings(headings),
        None,
        control,
    )
}

/// [`plan_with`] on a map workplace (local frame): sections end before their first collision,
/// coverage counts the cells reachable from `start`, and a transit (see [`crate::transit`])
/// follows every section that adds no cell.
#[allow(clippy::too_many_arguments)]
pub fn plan_on_map<F: Flow + Clone>(
    map: &MapWorkplace,
    robot: &Robot<F>,
    start: [f64; 2],
    cands: &[Candidate],
    headings: Option<&[Heading]>,
    opts: &PlanOptions,
    selection: &Selection,
    control: &Control,
) -> Result<Plan> {
    plan_job(
        &Job::new(map.grid(), robot, start, cands, opts, selection).headings(headings),
        Some(map),
        control,
    )
}

/// Everything one plan takes: the workplace (a map's coverage grid with [`plan_job`]'s `map`),
/// the robot, the start, the candidate records (with their headings), the options and the
/// selection, and optionally per-cell weights and a keyed choice of the greedy's sections.
#[derive(Debug, Clone, Copy)]
pub struct Job<'a, F: Flow> {
    pub ws: &'a Workplace,
    pub robot: &'a Robot<F>,
    pub start: [f64; 2],
    pub cands: &'a [Candidate],
    /// The heading of each record (`None`: the robot's for all).
    pub headings: Option<&'a [Heading]>,
    pub opts: &'a PlanOptions,
    pub selection: &'a Selection,
    /// Per cell of `ws` (row-major, row 0 at the bottom), what covering it is worth to the
    /// greedy's score (finite, >= 0). Cells of weight 0 do not count: the coverage, the target and
    /// the stop are measured over the cells of positive weight (that are reachable, on a map),
    /// and the fallbacks seek those; the robot may cross the others. `None`: every cell weighs 1
    /// (the plain plan, bit for bit).
    pub weights: Option<&'a [f64]>,
    /// A keyed choice among the best greedy sections (see [`greedy::KeyedChoice`]).
    pub choice: Option<greedy::KeyedChoice>,
}

impl<'a, F: Flow> Job<'a, F> {
    pub fn new(
        ws: &'a Workplace,
        robot: &'a Robot<F>,
        start: [f64; 2],
        cands: &'a [Candidate],
        opts: &'a PlanOptions,
        selection: &'a Selection,
    ) -> Self {
        Job {
            ws,
            robot,
            start,
            cands,
            headings: None,
            opts,
            selection,
            weights: None,
            choice: None,
        }
    }

    pub fn headings(self, headings: Option<&'a [Heading]>) -> Self {
        Job { headings, ..self }
    }

    pub fn weights(self, weights: Option<&'a [f64]>) -> Self {
        Job { weights, ..self }
    }

    pub fn choice(self, choice: Option<greedy::KeyedChoice>) -> Self {
        Job { choice, ..self }
    }
}

/// Plans `job`; with `map` (whose coverage grid must be `job.ws`) on the map, as
/// [`plan_on_map`]. Every input is checked before any work.
pub fn plan_job<F: Flow + Clone>(
    job: &Job<'_, F>,
    map: Option<&MapWorkplace>,
    control: &Control,
) -> Result<Plan> {
    match map {
        None => plan_core(job, None, control),
        Some(m) => {
            if m.grid() != job.ws {
                return Err(Error::invalid(
                    "map",
                    "a map whose coverage grid is not the job's workplace",
                    "the map of the workplace planned on",
                ));
            }
            let reach = m.reach("start", job.start)?;
            let obstacles = Obstacles::new(m, &reach);
            plan_core(job, Some(&obstacles), control)
        }
    }
}

fn plan_core<F: Flow + Clone>(
    job: &Job<'_, F>,
    obstacles: Option<&Obstacles>,
    control: &Control,
) -> Result<Plan> {
    let &Job {
        ws,
        robot,
        start,
        cands,
        headings,
        opts,
        selection,
        weights,
        choice,
    } = job;
    ws.check_inside("start", start)?;
    if cands.is_empty() {
        return Err(Error::EmptyCandidates);
    }
    if let Some(h) = headings {
        if h.len() != cands.len() {
            return Err(Error::invalid(
                "headings",
                format!("{} entries", h.len()),
                format!("one per candidate record ({})", cands.len()),
            ));
        }
    }
    if let Some(w) = weights {
        if w.len() != ws.n_cells() {
            return Err(Error::invalid(
                "weights",
                format!("{} entries", w.len()),
                format!(
                    "one per cell ({} x {} = {})",
                    ws.nx(),
                    ws.ny(),
                    ws.n_cells()
                ),
            ));
        }
        if let Some((i, x)) = w
            .iter()
            .enumerate()
            .find(|(_, x)| !(x.is_finite() && **x >= 0.0))
        {
            return Err(Error::invalid(
                "weights",
                format!("cell {i}: {x}"),
                "finite numbers >= 0",
            ));
        }
    }
    if let Some(c) = choice {
        count_usize("choice top", c.top, 1)?;
        if !(c.temperature.is_finite() && c.temperature > 0.0) {
            return Err(Error::invalid(
                "temperature",
                c.temperature,
                "a finite number > 0",
            ));
        }
    }
    opts.validate()?;
    selection.validate()?;
    if let Selection::Greedy(g) = selection {
        // A section spans at most max_scale · v·h per iteration: one that cannot cross a cell
        // in max_section iterations adds no cell, so every section would score every candidate
        // and stall until max_sections.
        let scale = g.max_scale_on(obstacles.is_some());
        let vh = robot.speed.abs() * robot.step.abs();
        let least = ws.cell() / (vh * g.max_section as f64);
        if scale < least {
            return Err(Error::invalid(
                "max_scale",
                scale,
                format!(
                    "at least {least:.6} here: a section of max_section = {} iterations of the \
                     robot's step v·h = {vh} must be able to span a cell ({})",
                    g.max_section,
                    ws.cell()
                ),
            ));
        }
    }
    validate_records(ws, cands)?;
    let longest = cands.iter().map(|c| c.n).max().unwrap_or(0);
    within_limit(
        "max_iterations + longest candidate + 1 (points of the plan; raise max_points to allow more)",
        opts.max_iterations as u128 + longest as u128 + 1,
        opts.max_points as u128,
    )?;
    // Working memory: per worker of the greedy evaluation a trajectory and a grid, and the
    // section being appended (its trajectory and its Map).
    let n_max = longest as u128 + 1;
    let pool = crate::pool::current()?;
    let workers = match selection {
        Selection::Greedy(_) => pool.current_num_threads() as u128,
        Selection::Nearest => 0,
    };
    within_limit(
        "plan working memory in bytes (threads x the longest candidate's trajectory)",
        workers * (n_max * 16 + ws.n_cells() as u128 * 4) + n_max * 32,
        DEFAULT_MAX_MEMORY,
    )?;
    pool.install(|| plan_sections(job, obstacles, control))
}

/// The section loop of [`plan_job`] (inputs validated).
fn plan_sections<F: Flow + Clone>(
    job: &Job<'_, F>,
    obstacles: Option<&Obstacles>,
    control: &Control,
) -> Result<Plan> {
    let &Job {
        ws,
        robot,
        start,
        cands,
        headings,
        opts,
        selection,
        weights,
        choice,
    } = job;
    let robots = greedy::Robots::new(robot);
    let heading_of = |i: usize| headings.map_or(robot.heading, |h| h[i]);
    let mut used = vec![false; cands.len()];
    let mut grid = Grid::new(ws);
    obstacles.map(|o| o.seed(&mut grid));
    if let Some(w) = weights {
        // Cells of weight 0 do not count: marked covered, like a map's unreachable cells.
        for (i, &x) in w.iter().enumerate() {
            if x == 0.0 {
                grid.visit_index(i);
            }
        }
    }
    // Covered counted cells over counted cells (1 when none counts); without weights, on a
    // rectangle `covered / n_cells` and on a map the reachable cells' rate, in the same bits.
    let offset = grid.covered();
    let n_counted = ws.n_cells() - offset;
    let rate = |g: &Grid| {
        if n_counted == 0 {
            1.0
        } else {
            (g.covered() - offset) as f64 / n_counted as f64
        }
    };
    let free = obstacles.map(|o| o.free);
    let mut path = vec![start];
    grid.visit(ws, start);
    let mut reached_at = (rate(&grid) >= opts.target).then_some(0);
    let mut sections = Vec::new();
    let mut transits = Vec::new();
    let (mut raw, mut mapped) = (Vec::new(), Vec::new());
    let mut iterations = 0usize;
    let mut scratch = greedy::Scratch::default();
    let mut transit_scratch = TransitScratch::default();
    // Whether the last section added no cell (on a map: drive a transit next).
    let mut stuck = false;
    let transit_step = ws.cell() / 2.0;
    control.set_total(opts.max_sections as u64);
    let reason = loop {
        if reached_at.is_some() {
            break StopReason::TargetReached;
        }
        if sections.len() >= opts.max_sections {
            break StopReason::MaxSections;
        }
        if iterations >= opts.max_iterations {
            break StopReason::MaxIterations;
        }
        if control.is_cancelled() {
            return Err(Error::Cancelled);
        }
        let e = *path.last().expect("path starts non-empty");
        let choice = match selection {
            _ if stuck => Some(Pick::Transit),
            Selection::Nearest => nearest(ws, cands, &used, e, opts.min_factor, opts.avoid_walls)
                .map(|ci| Pick::Section(ci, cands[ci].n)),
            Selection::Greedy(g) => {
                let draw = choice.as_ref().map(|c| (c, sections.len() as u64));
                let counted = obstacles.map(|o| &o.counted[..]);
                match weights {
                    None => greedy::choose(
                        ws,
                        &robots,
                        cands,
                        &heading_of,
                        &used,
                        &grid,
                        &grid,
                        e,
                        free,
                        counted,
                        g,
                        draw,
                        &mut scratch,
                        control,
                    )?,
                    Some(weights) => greedy::choose(
                        ws,
                        &robots,
                        cands,
                        &heading_of,
                        &used,
                        &grid,
                        &greedy::Weighted {
                            grid: &grid,
                            weights,
                        },
                        e,
                        free,
                        counted,
                        g,
                        draw,
                        &mut scratch,
                        control,
                    )?,
                }
            }
        };
        let approach = matches!(choice, Some(Pick::Approach(..)));
        let (ci, n_used) = match (choice, obstacles) {
            (None, _) => break StopReason::CandidatesExhausted,
            (Some(Pick::Section(ci, n) | Pick::Approach(ci, n)), _) => (ci, n),
            (Some(Pick::Transit), None) => unreachable!("transits are only picked on maps"),
            (Some(Pick::Transit), Some(o)) => {
                stuck = false;
                let Some(route) = o.transit(ws, &grid, &path, transit_step, &mut transit_scratch)
                else {
                    break StopReason::NoReachableCell;
                };
                let first_index = path.len() - 1;
                path.extend_from_slice(&route);
                for (i, &p) in path.iter().enumerate().skip(first_index + 1) {
                    if grid.visit(ws, p) && reached_at.is_none() && rate(&grid) >= opts.target {
                        reached_at = Some(i);
                    }
                }
                iterations += route.len();
                transits.push(Transit {
                    first_index,
                    steps: route.len(),
                    length: path_length(&path[first_index..]),
                });
                continue;
            }
        };
        if !opts.allow_reuse {
            used[ci] = true;
        }
        let c = &cands[ci];
        let heading = heading_of(ci);
        let bounds = greedy::map_prefix(
            ws,
            robots.get(heading),
            c,
            n_used,
            control,
            &mut raw,
            &mut mapped,
        )?;
        let max_factors = match selection {
            Selection::Greedy(g) => {
                greedy::max_factors(ws, &bounds, g.max_scale_on(free.is_some()))
            }
            Selection::Nearest => [f64::INFINITY; 2],
        };
        let maps = axis_maps_at_most(ws, mapped[0], e, max_factors);
        let first_index = path.len() - 1;
        path.pop();
        contract_into(ws, &mapped[..=n_used], e, &maps, &mut path);
        let mut n_used = n_used;
        if let Some(f) = free {
            // A section ends before its first collision (the greedy has already cut there).
            if let Some((s, _)) = f.first_collision(&path[first_index..]) {
                path.truncate(first_index + s + 1);
                n_used = s;
            }
        }
        let before = grid.covered();
        for (i, &p) in path.iter().enumerate().skip(first_index + 1) {
            if grid.visit(ws, p) && reached_at.is_none() && rate(&grid) >= opts.target {
                reached_at = Some(i);
            }
        }
        // An approach adds no cell by design (the next one ends nearer still); one that was not
        // even one step long counts as stuck, so that a transit follows.
        stuck = free.is_some() && grid.covered() == before && !(approach && n_used > 0);
        if n_used == 0 {
            // Not even its first step was clear: nothing to record.
            control.advance(1);
            continue;
        }
        iterations += n_used;
        sections.push(Section {
            candidate: ci,
            start: c.start,
            n: c.n,
            heading,
            used: n_used,
            mapped_start: mapped[0],
            target: e,
            factors: [maps[0].factor, maps[1].factor],
            first_index,
            coverage_after: rate(&grid),
        });
        control.advance(1);
    };
    Ok(Plan {
        coverage: rate(&grid),
        path,
        sections,
        transits,
        iterations,
        reached_at,
        reason,
        capped: scratch.capped,
    })
}
