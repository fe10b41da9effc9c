//! Candidate sets (paper Algorithm 1, docs/conventions.md#candidates): which raw starts give mapped
//! trajectories of high coverage, with the mapped start of every horizon. Parallel over blocks of
//! starts with rayon, integration and coverage fused per block, output independent of the thread
//! count.

use crate::control::Control;
use crate::dynamics::{Flow, Robot};
use crate::error::{within_limit, Error, Result};
use crate::records::{for_blocks, score};
use crate::workplace::{Grid, Workplace};

pub use crate::records::{
    validate_records, with_threads, Candidate, Search, BLOCK, DEFAULT_MAX_RECORDS, MAX_HORIZON,
    MAX_SEARCH_STEPS,
};

/// Algorithm 1: records, in the order of `starts` then of the horizons, every (start, horizon) of
/// each start whose first-horizon mapped coverage reaches the threshold.
///
/// `control` is polled once per block of [`BLOCK`] starts; a cancel returns [`Error::Cancelled`].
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
    control.set_total(starts.len() as u64);
    if let Some(kernel) = robot.fast_kernel() {
        return crate::fast::search(&kernel, ws, starts, search, threads, control);
    }
    for_blocks(
        starts,
        threads,
        control,
        || (Grid::new(ws), Vec::with_capacity(n_max + 1)),
        |(grid, traj), block, out| {
            for &s in block {
                robot.trajectory_into(s, n_max, traj);
                score(ws, search, traj, grid, out);
            }
        },
    )
}
