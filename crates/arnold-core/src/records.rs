//! The records of Algorithm 1 and what scores them: a (start, horizon) record, the validated search
//! parameters, the scoring of one trajectory's horizons and the block driver that both the exact
//! and the fast search run on (so the fast search depends on this module, not on
//! [`crate::candidates`], which dispatches to it).

use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;

use crate::control::{Control, CHECK_EVERY};
use crate::error::{unit_interval, within_limit, Error, Result, DEFAULT_MAX_MEMORY};
use crate::workplace::{Bounds, Grid, Workplace};

/// Starts handed to one rayon task (docs/conventions.md#performance).
pub const BLOCK: usize = 16;

/// The largest number of integration steps one search may do by default.
pub const MAX_SEARCH_STEPS: u128 = 20_000_000_000;

/// The most records one candidate set may hold unless the caller raises the limit (104 bytes each:
/// 20 M records are 2.1 GB).
pub const DEFAULT_MAX_RECORDS: u64 = 20_000_000;

/// The longest horizon a search or a candidate record may have.
pub const MAX_HORIZON: usize = 100_000_000;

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
    /// Bounds of the raw trajectory's positions over the whole horizon (`0..=n`), which the Map
    /// of this record uses: with them a prefix of the record is Mapped exactly as in the whole
    /// record without integrating the rest. `None` for records made by hand, whose trajectory
    /// is then integrated to the horizon to find them.
    pub raw_bounds: Option<Bounds>,
}

const HORIZONS_RULE: &str = "strictly increasing integers >= 1";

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
                HORIZONS_RULE,
            ));
        }
        within_limit(
            "horizons[-1] (a fixed limit)",
            *horizons.last().expect("checked non-empty") as u128,
            MAX_HORIZON as u128,
        )?;
        unit_interval("threshold", threshold)?;
        Ok(Search {
            horizons,
            threshold,
            max_memory: DEFAULT_MAX_MEMORY,
        })
    }

    /// [`Search::new`] for horizons from an outside caller (signed, so a negative horizon is named
    /// with the same rule instead of overflowing).
    pub fn from_signed(horizons: &[i64], threshold: f64) -> Result<Self> {
        match horizons.iter().map(|&h| usize::try_from(h)).collect() {
            Ok(hs) => Search::new(hs, threshold),
            Err(_) => Err(Error::invalid(
                "horizons",
                format!("{horizons:?}"),
                HORIZONS_RULE,
            )),
        }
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

/// Checks records that did not come from [`crate::candidates::build_candidates`] (a hand-made or edited set): raw
/// starts finite, horizons in `1..=MAX_HORIZON`, mapped starts and ends in `ws`, coverage in
/// [0, 1]. The first bad record is named.
pub fn validate_records(ws: &Workplace, records: &[Candidate]) -> Result<()> {
    for (i, c) in records.iter().enumerate() {
        let pair = |p: [f64; 2]| format!("record {i}: ({}, {})", p[0], p[1]);
        if !(c.start[0].is_finite() && c.start[1].is_finite()) {
            return Err(Error::invalid(
                "starts",
                pair(c.start),
                "finite coordinates",
            ));
        }
        if c.n < 1 {
            return Err(Error::invalid(
                "horizons",
                format!("record {i}: {}", c.n),
                "an integer >= 1",
            ));
        }
        if c.n > MAX_HORIZON {
            return Err(Error::TooLarge {
                what: "horizons[]",
                requested: c.n as u128,
                limit: MAX_HORIZON as u128,
            });
        }
        for (name, p) in [
            ("mapped_starts", c.mapped_start),
            ("mapped_ends", c.mapped_end),
        ] {
            if !ws.contains(p) {
                return Err(Error::invalid(
                    name,
                    pair(p),
                    format!("a point in [0, {}] x [0, {}]", ws.width(), ws.height()),
                ));
            }
        }
        if !(0.0..=1.0).contains(&c.coverage) {
            return Err(Error::invalid(
                "coverage",
                format!("record {i}: {}", c.coverage),
                "a number in [0, 1]",
            ));
        }
    }
    Ok(())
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
            raw_bounds: Some(bounds),
        });
    }
    Ok(())
}

/// Runs `f` on a rayon pool of `threads` threads (`None`: the process's pool, which is fork-safe:
/// see [`crate::pool`]).
pub fn with_threads<T: Send>(threads: Option<usize>, f: impl FnOnce() -> T + Send) -> Result<T> {
    crate::pool::install(threads, f)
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

/// Working memory of one worker that scores one trajectory at a time: its positions and a grid.
pub(crate) fn trajectory_bytes(ws: &Workplace, search: &Search) -> u128 {
    (search.n_max() as u128 + 1) * 16 + ws.n_cells() as u128 * 4
}
