//! Candidate sets (paper Algorithm 1, docs/conventions.md#candidates): which raw starts give mapped
//! trajectories of high coverage, with the mapped start of every horizon. Parallel over blocks of
//! starts with rayon, integration and coverage fused per block, output independent of the thread
//! count.

use crate::control::Control;
use crate::dynamics::{Flow, Robot};
use crate::error::{within_limit, Error, Result};
use crate::records::{for_blocks, score, trajectory_bytes};
use crate::workplace::{Grid, Workplace};

pub use crate::records::{
    validate_records, with_threads, Candidate, Search, BLOCK, DEFAULT_MAX_RECORDS, MAX_HORIZON,
    MAX_SEARCH_STEPS,
};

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
        "search steps (starts x largest horizon; a fixed limit)",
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
