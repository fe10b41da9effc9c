//! Candidate sets (paper Algorithm 1, SPEC §5): which raw starts give mapped trajectories of high
//! coverage, with the mapped start of every horizon. Parallel over blocks of starts with rayon,
//! integration and coverage fused per block, output independent of the thread count.

use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;

use crate::control::{Control, CHECK_EVERY};
use crate::dynamics::{Flow, Robot};
use crate::error::{unit_interval, within_limit, Error, Result, DEFAULT_MAX_MEMORY};
use crate::workplace::{Bounds, Grid, Workplace};

/// Starts handed to one rayon task (SPEC §9: about 16).
pub const BLOCK: usize = 16;

/// The largest number of integration steps one search may do by default.
pub const MAX_SEARCH_STEPS: u128 = 20_000_000_000;

/// One record of the candidate set: a raw start and a horizon, with its mapped trajectory's
/// start, end and coverage.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Candidate {
    /// Raw start `(xr0, yr0)` given to the robot.
    pub start: [f64; 2],
    /// Horizon: number of iterations of the trajectory.
    pub n: usize,
    /// Start point after the Map.
    pub mapped_start: [f64; 2],
    /// End point after the Map.
    pub mapped_end: [f64; 2],
    /// Coverage of this horizon's own mapped trajectory.
    pub coverage: f64,
}

/// Validated search parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct Search {
    pub horizons: Vec<usize>,
    pub threshold: f64,
    /// Budget of the search's working memory in bytes (all workers together; the records are
    /// bounded separately by their count). Default [`DEFAULT_MAX_MEMORY`].
    pub max_memory: u128,
}

impl Search {
    /// Horizons must be non-empty, ≥ 1 and strictly increasing; the threshold in [0, 1].
    pub fn new(horizons: Vec<usize>, threshold: f64) -> Result<Self> {
        if horizons.is_empty() {
            return Err(Error::invalid(
                "horizons",
                "[]",
                "a non-empty list of integers >= 1",
            ));
        }
        if horizons[0] < 1 || horizons.windows(2).any(|w| w[1] <= w[0]) {
            return Err(Error::invalid(
                "horizons",
                format!("{horizons:?}"),
                "strictly increasing integers >= 1",
            ));
        }
        unit_interval("threshold", threshold)?;
        Ok(Search {
            horizons,
            threshold,
            max_memory: DEFAULT_MAX_MEMORY,
        })
    }

    /// The paper's horizons 800..=1900 step 100 and threshold 0.40.
    pub fn paper() -> Self {
        Search {
            horizons: (800..=1900).step_by(100).collect(),
            threshold: 0.40,
            max_memory: DEFAULT_MAX_MEMORY,
        }
    }

    pub fn n_max(&self) -> usize {
        *self.horizons.last().expect("validated non-empty")
    }
}

/// Scores the mapped prefixes of one trajectory `traj` (positions, `n_max + 1` rows) and appends a
/// record per horizon if the first horizon reaches the threshold. `control` is polled every
/// [`CHECK_EVERY`] points binned.
pub(crate) fn score(
    ws: &Workplace,
    search: &Search,
    traj: &[[f64; 2]],
    grid: &mut Grid,
    out: &mut Vec<Candidate>,
    control: &Control,
) -> Result<()> {
    let mut bounds = Bounds::EMPTY;
    let mut upto = 0usize;
    for (k, &n) in search.horizons.iter().enumerate() {
        for &p in &traj[upto..=n] {
            bounds.include(p);
        }
        upto = n + 1;
        grid.clear();
        for chunk in traj[..=n].chunks(CHECK_EVERY) {
            control.check()?;
            for &p in chunk {
                // The Map puts every point in Ω, so the index always exists.
                grid.visit(ws, ws.map_point(&bounds, p));
            }
        }
        let coverage = grid.rate();
        if k == 0 && coverage < search.threshold {
            return Ok(());
        }
        out.push(Candidate {
            start: traj[0],
            n,
            mapped_start: ws.map_point(&bounds, traj[0]),
            mapped_end: ws.map_point(&bounds, traj[n]),
            coverage,
        });
    }
    Ok(())
}

/// Runs `f` on a rayon pool of `threads` threads (`None`: the process's pool, which is fork-safe:
/// see [`crate::pool`]).
pub fn with_threads<T: Send>(threads: Option<usize>, f: impl FnOnce() -> T + Send) -> Result<T> {
    crate::pool::install(threads, f)
}

/// Algorithm 1: records, in the order of `starts` then of the horizons, every (start, horizon) of
/// each start whose first-horizon mapped coverage reaches the threshold.
///
/// The working memory (per worker: the positions of one trajectory, or of a block of [`BLOCK`] in
/// fast mode, and a grid) is estimated first and refused above `search.max_memory` with
/// [`Error::TooLarge`]; it does not grow with the number of starts. `control` is polled every
/// [`CHECK_EVERY`](crate::control::CHECK_EVERY) integration steps; a cancel returns
/// [`Error::Cancelled`]. A trajectory whose position stops being finite is
/// [`Error::NonFinite`] (the first such start in `starts` order, whatever the thread count).
pub fn build_candidates<F: Flow>(
    robot: &Robot<F>,
    ws: &Workplace,
    starts: &[[f64; 2]],
    search: &Search,
    threads: Option<usize>,
    control: &Control,
) -> Result<Vec<Candidate>> {
    if let Some(i) = starts
        .iter()
        .position(|p| !(p[0].is_finite() && p[1].is_finite()))
    {
        return Err(Error::invalid(
            "starts",
            format!("row {i} = ({}, {})", starts[i][0], starts[i][1]),
            "finite coordinates",
        ));
    }
    let n_max = search.n_max();
    within_limit(
        "search steps (starts x largest horizon)",
        starts.len() as u128 * n_max as u128,
        MAX_SEARCH_STEPS,
    )?;
    let workers = match threads {
        Some(0) => return Err(Error::invalid("threads", 0, "an integer >= 1 or None")),
        Some(t) => t,
        None => crate::pool::current()?.current_num_threads(),
    };
    let kernel = robot
        .fast_kernel()
        .filter(|_| crate::fast::block_fits(search.n_max()));
    let per_worker = match kernel {
        Some(_) => crate::fast::search_bytes(ws, search),
        None => trajectory_bytes(ws, search),
    };
    within_limit(
        "search working memory in bytes (threads x per-thread buffers; raise max_memory)",
        workers.min(starts.len().div_ceil(BLOCK)).max(1) as u128 * per_worker,
        search.max_memory,
    )?;
    control.set_total(starts.len() as u64);
    if let Some(kernel) = kernel {
        return crate::fast::search(&kernel, ws, starts, search, threads, control);
    }
    for_blocks(
        starts,
        threads,
        control,
        || Ok((Grid::try_new(ws)?, Vec::new())),
        |(grid, traj), block, out| {
            for &s in block {
                robot.try_trajectory_into(s, n_max, control, traj)?;
                score(ws, search, traj, grid, out, control)?;
            }
            Ok(())
        },
    )
}

/// Working memory of one worker that scores one trajectory at a time: its positions and a grid.
pub(crate) fn trajectory_bytes(ws: &Workplace, search: &Search) -> u128 {
    (search.n_max() as u128 + 1) * 16 + ws.n_cells() as u128 * 4
}

/// Runs `score_block(scratch, block, out)` over blocks of [`BLOCK`] starts on `threads` rayon
/// threads, one `scratch` per worker, polling `control` per block; the records come back in
/// block order, so the output does not depend on the thread count. An error of `score_block`
/// stops the blocks after it; the error returned is that of the first failing block in order
/// (every block before it still runs), so it does not depend on the thread count either.
pub(crate) fn for_blocks<S>(
    starts: &[[f64; 2]],
    threads: Option<usize>,
    control: &Control,
    scratch: impl Fn() -> Result<S> + Sync + Send,
    score_block: impl Fn(&mut S, &[[f64; 2]], &mut Vec<Candidate>) -> Result<()> + Sync + Send,
) -> Result<Vec<Candidate>> {
    let failed = AtomicUsize::new(usize::MAX);
    let blocks: Vec<Result<Vec<Candidate>>> = with_threads(threads, || {
        starts
            .par_chunks(BLOCK)
            .enumerate()
            .map_init(&scratch, |sc, (b, block)| {
                let mut out = Vec::new();
                if control.is_cancelled() || b > failed.load(Ordering::Relaxed) {
                    return Ok(out);
                }
                let sc = sc.as_mut().map_err(|e| e.clone())?;
                match score_block(sc, block, &mut out) {
                    Ok(()) => {
                        control.advance(block.len() as u64);
                        Ok(out)
                    }
                    Err(e) => {
                        failed.fetch_min(b, Ordering::Relaxed);
                        Err(e)
                    }
                }
            })
            .collect()
    })?;
    control.check()?;
    let mut all = Vec::new();
    for block in blocks {
        all.extend(block?);
    }
    Ok(all)
}
