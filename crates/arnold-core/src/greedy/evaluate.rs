//! Scoring the candidates at an end: each contracted onto it and cut where its rate of new cells
//! is best (the module documentation of [`super`] defines the cut), one at a time or in blocks of
//! the fast kernel.

use rayon::prelude::*;

use crate::candidates::Candidate;
use crate::contraction::axis_maps_at_most;
use crate::control::Control;
use crate::dynamics::{Flow, Heading, Robot};
use crate::error::Result;
use crate::fast::{block_fits, Kernel, LANES};
use crate::freespace::FreeSpace;
use crate::nearest::NearIndex;
use crate::simulate::check_state;
use crate::workplace::{Bounds, Grid, Workplace};

use super::{GreedyOptions, Robots, Scoring};

/// What covering a cell is worth to the section being scored: the score of a candidate is the
/// worth of the cells it enters for the first time (within the section) per unit of cost. A cell
/// of worth 0 adds nothing (the robot may still cross it).
pub trait Worth: Sync {
    /// The worth of cell `i` (finite, >= 0).
    fn worth(&self, i: usize) -> f64;
}

/// Coverage: an uncovered cell is worth 1, a covered one 0 (the plain greedy's score, the new
/// cells per unit of cost).
impl Worth for Grid {
    #[inline(always)]
    fn worth(&self, i: usize) -> f64 {
        if self.is_covered(i) {
            0.0
        } else {
            1.0
        }
    }
}

/// Per-cell weights on top of coverage: an uncovered cell is worth its weight, a covered one 0.
#[derive(Debug, Clone, Copy)]
pub struct Weighted<'a> {
    pub grid: &'a Grid,
    /// One weight per cell of the grid (finite, >= 0).
    pub weights: &'a [f64],
}

impl Worth for Weighted<'_> {
    #[inline(always)]
    fn worth(&self, i: usize) -> f64 {
        if self.grid.is_covered(i) {
            0.0
        } else {
            self.weights[i]
        }
    }
}

/// Buffers reused between the sections of one plan.
#[derive(Debug, Default)]
pub struct Scratch {
    pub(super) near: Vec<usize>,
    /// The bucket index of the plan's candidates, built on the first section, with the
    /// address and length of the records it was built on (rebuilt for other records).
    pub(super) index: Option<(NearIndex, usize, usize)>,
    /// Sections whose fallback search stopped at [`super::MAX_FALLBACK_K`] candidates.
    pub capped: usize,
    /// The scratch grids of [`evaluate_all`]'s workers, kept between sections.
    pub(super) grids: GridPool,
}

/// Scratch grids of the workplace's cells, lent to [`evaluate_all`]'s parallel jobs and given
/// back when a job ends, so that one plan zeroes a worker's grids once, not once per section
/// and job (on a 26,000-cell map, zeroing 17 grids per job was a fifth of the plan's time). A
/// grid is cleared (O(1)) before each candidate uses it, so a lent grid scores as a new one.
#[derive(Debug, Default)]
pub(crate) struct GridPool(std::sync::Mutex<Vec<Vec<Grid>>>);

impl GridPool {
    /// A set of grids for one job (empty, or what an earlier job of this workplace gave back).
    fn lend(&self, ws: &Workplace) -> Lease<'_> {
        let mut sets = self.0.lock().unwrap_or_else(|e| e.into_inner());
        let mut grids = sets.pop().unwrap_or_default();
        grids.retain(|g| g.n_cells() == ws.n_cells());
        Lease { pool: self, grids }
    }

    /// The sets of grids given back and not lent again.
    #[cfg(test)]
    pub(crate) fn sets(&self) -> usize {
        self.0.lock().map_or(0, |s| s.len())
    }
}

/// Grids lent by a [`GridPool`], given back when dropped.
struct Lease<'a> {
    pool: &'a GridPool,
    grids: Vec<Grid>,
}

impl Lease<'_> {
    /// The first `n` grids, made where fewer were lent.
    fn grids(&mut self, ws: &Workplace, n: usize) -> &mut [Grid] {
        while self.grids.len() < n {
            self.grids.push(Grid::new(ws));
        }
        &mut self.grids[..n]
    }
}

impl Drop for Lease<'_> {
    fn drop(&mut self) {
        let grids = std::mem::take(&mut self.grids);
        if !grids.is_empty() {
            let mut sets = self.pool.0.lock().unwrap_or_else(|e| e.into_inner());
            sets.push(grids);
        }
    }
}

/// The evaluation of one candidate contracted onto the current end.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Evaluation {
    /// Iterations kept (the cut point).
    pub used: usize,
    /// New cells of positive worth the kept prefix covers.
    pub gain: usize,
    /// Its length.
    pub length: f64,
    /// The worth of those cells (see [`Worth`]) per unit of the scoring's cost.
    pub score: f64,
    /// When nothing near adds a cell (a rectangle's fallback section, a map's approach): the
    /// smallest distance, in cells, from an allowed cut point to an uncovered cell, and the cut
    /// point reaching it.
    pub reach: Option<(u32, usize)>,
}

/// Scores the mapped trajectory `mapped` (`mapped[0]` its start) contracted onto `e` (axis
/// factors at most `max_factors`, see [`max_factors`]) against the worth of the cells (`grid`'s
/// uncovered cells for coverage);
/// `seen` is a scratch grid. See the module documentation for the cut.
/// With `dist` (per cell, the distance to the nearest uncovered cell, see [`distance_through`])
/// it also finds the allowed cut point nearest an uncovered cell. With `free` (a map, local frame)
/// the candidate ends before its first segment that is not clear for the robot.
#[allow(clippy::too_many_arguments)]
pub fn evaluate(
    ws: &Workplace,
    mapped: impl Iterator<Item = [f64; 2]>,
    e: [f64; 2],
    max_factors: [f64; 2],
    grid: &impl Worth,
    seen: &mut Grid,
    dist: Option<&[u32]>,
    free: Option<&FreeSpace>,
    opts: &GreedyOptions,
) -> Evaluation {
    let mut mapped = mapped;
    let Some(first) = mapped.next() else {
        return Evaluation::NONE;
    };
    let mut scorer = Scorer::new(ws, first, e, max_factors, free, opts);
    seen.clear();
    for p in mapped {
        if !scorer.push(p, grid, seen, dist) {
            break;
        }
    }
    scorer.finish(dist)
}

impl Evaluation {
    /// Nothing kept.
    const NONE: Evaluation = Evaluation {
        used: 0,
        gain: 0,
        length: 0.0,
        score: 0.0,
        reach: None,
    };
}

/// [`evaluate`] one point at a time: [`Scorer::push`] takes the next mapped point of the
/// candidate (the trajectory after its start) and says whether the candidate goes on;
/// [`Scorer::finish`] gives the evaluation. A candidate can be scored as its trajectory is
/// integrated, and the integration stopped where it ends.
pub(crate) struct Scorer<'a> {
    ws: &'a Workplace,
    maps: [crate::contraction::AxisMap; 2],
    free: Option<&'a FreeSpace>,
    opts: &'a GreedyOptions,
    best: Evaluation,
    last: Evaluation,
    have_best: bool,
    reach: Option<(u32, usize)>,
    gain: usize,
    value: f64,
    length: f64,
    prev: [f64; 2],
    /// On a map: a disc (centre, squared radius) every segment inside which is clear
    /// ([`FreeSpace::clear_radius`]), holding `prev`; a step that stays in it skips the exact
    /// test, which would accept it (same choices, bit for bit), and a step that leaves it is
    /// tested exactly and opens the disc around its end.
    disc: Option<([f64; 2], f64)>,
    j: usize,
}

impl<'a> Scorer<'a> {
    /// A candidate whose mapped start is `first`, contracted onto `e`; the caller clears the
    /// scratch grid `seen` it passes to [`Scorer::push`].
    pub(crate) fn new(
        ws: &'a Workplace,
        first: [f64; 2],
        e: [f64; 2],
        max_factors: [f64; 2],
        free: Option<&'a FreeSpace>,
        opts: &'a GreedyOptions,
    ) -> Self {
        Scorer {
            ws,
            maps: axis_maps_at_most(ws, first, e, max_factors),
            free,
            opts,
            best: Evaluation::NONE,
            last: Evaluation::NONE,
            have_best: false,
            reach: None,
            gain: 0,
            value: 0.0,
            length: 0.0,
            prev: e,
            disc: free.map(|f| disc_at(f, e)),
            j: 0,
        }
    }

    /// Takes the next mapped point `p`; false when the candidate ended before it (its step is
    /// not clear): no point after it counts.
    #[inline]
    pub(crate) fn push(
        &mut self,
        p: [f64; 2],
        grid: &impl Worth,
        seen: &mut Grid,
        dist: Option<&[u32]>,
    ) -> bool {
        let (ws, opts) = (self.ws, self.opts);
        let (w, h) = (ws.width(), ws.height());
        self.j += 1;
        let j = self.j;
        let q = [self.maps[0].apply(p[0], w), self.maps[1].apply(p[1], h)];
        let prev = self.prev;
        if let (Some(f), Some((c, r2))) = (self.free, self.disc) {
            let (dx, dy) = (q[0] - c[0], q[1] - c[1]);
            let d2 = dx * dx + dy * dy;
            if d2.is_nan() || d2 >= r2 {
                if !f.segment_clear(prev, q) {
                    // On a map the candidate ends at its first collision.
                    return false;
                }
                self.disc = Some(disc_at(f, q));
            }
        }
        // sqrt of the sum of squares, not hypot: the points are inside the workplace, so
        // neither overflows nor underflows matter, and libm's correctly rounded hypot was a
        // quarter of a plan's time.
        let (dx, dy) = (q[0] - prev[0], q[1] - prev[1]);
        self.length += (dx * dx + dy * dy).sqrt();
        self.prev = q;
        let cell = ws.cell_index(q);
        if let Some(i) = cell {
            let w = grid.worth(i);
            if w > 0.0 && seen.visit_index(i) {
                self.gain += 1;
                // For coverage a sum of ones: exactly `gain`, so the score keeps its bits.
                self.value += w;
            }
        }
        let length = self.length;
        let denom = match opts.scoring {
            Scoring::Length => length,
            Scoring::Iterations => j as f64,
            Scoring::Mixed(cost) => length + cost * j as f64,
        };
        self.last = Evaluation {
            used: j,
            gain: self.gain,
            length,
            score: if denom > 0.0 { self.value / denom } else { 0.0 },
            reach: None,
        };
        let inside = q[0] >= opts.margin
            && q[0] <= w - opts.margin
            && q[1] >= opts.margin
            && q[1] <= h - opts.margin;
        if opts.cut && j >= opts.min_section && inside {
            if !self.have_best || self.last.score > self.best.score {
                self.best = self.last;
                self.have_best = true;
            }
            if let (Some(d), Some(i)) = (dist, cell) {
                if self.reach.is_none_or(|(r, _)| d[i] < r) {
                    self.reach = Some((d[i], j));
                }
            }
        }
        true
    }

    /// The evaluation of the points taken.
    pub(crate) fn finish(self, dist: Option<&[u32]>) -> Evaluation {
        let (mut best, mut reach) = (self.best, self.reach);
        if !self.have_best {
            // Uncut, or shorter than min_section: the whole candidate.
            best = self.last;
            if let (Some(d), Some(i)) = (dist, self.ws.cell_index(self.prev)) {
                reach = Some((d[i], self.last.used));
            }
        }
        best.reach = reach;
        best
    }
}

/// The clear disc around `c` of [`Scorer`]: its centre and squared radius (negative: none).
#[inline]
fn disc_at(f: &FreeSpace, c: [f64; 2]) -> ([f64; 2], f64) {
    let r = f.clear_radius(c);
    (c, if r > 0.0 { r * r } else { -1.0 })
}

/// Evaluates the candidates `idx` in parallel (the output order is `idx`'s, whatever the threads).
///
/// In fast mode the trajectories are integrated [`LANES`] at a time by the block kernel (the
/// candidates grouped by heading and horizon), which gives the same bits as one at a time
/// (the fast module's tests hold the block search to the scalar reference) at a fraction of the
/// cost.
#[allow(clippy::too_many_arguments)]
pub(crate) fn evaluate_all<F: Flow>(
    ws: &Workplace,
    robots: &Robots<F>,
    cands: &[Candidate],
    heading_of: &(dyn Fn(usize) -> Heading + Sync),
    idx: &[usize],
    grid: &impl Worth,
    e: [f64; 2],
    dist: Option<&[u32]>,
    free: Option<&FreeSpace>,
    opts: &GreedyOptions,
    pool: &GridPool,
    control: &Control,
) -> Result<Vec<Evaluation>> {
    // `traj`: the raw positions, at least to the candidate's window.
    let eval = |c: &Candidate, traj: &[[f64; 2]], seen: &mut Grid| {
        let b = c.raw_bounds.unwrap_or_else(|| Bounds::of(traj));
        let mapped = traj[..=opts.window(c.n)]
            .iter()
            .map(|&p| ws.map_point(&b, p));
        let caps = max_factors(ws, &b, opts.max_scale_on(free.is_some()));
        evaluate(ws, mapped, e, caps, grid, seen, dist, free, opts)
    };
    if let Some(blocks) = fast_blocks(robots, cands, heading_of, idx, opts) {
        let done: Vec<Result<Vec<(usize, Evaluation)>>> = blocks
            .par_iter()
            .map_init(
                || (Vec::new(), Vec::new(), Vec::new(), pool.lend(ws)),
                |(xs, ys, traj, lease), (kernel, n, members)| {
                    control.check()?;
                    let starts: Vec<[f64; 2]> =
                        members.iter().map(|&(_, ci)| cands[ci].start).collect();
                    if free.is_some()
                        && members
                            .iter()
                            .all(|&(_, ci)| cands[ci].raw_bounds.is_some())
                    {
                        // On a map most candidates end at a collision within a few dozen
                        // steps: the block is integrated in pieces, each lane scored as its
                        // piece arrives, until every lane has ended.
                        return score_in_pieces(
                            ws,
                            kernel,
                            *n,
                            members,
                            &starts,
                            cands,
                            grid,
                            e,
                            dist,
                            free,
                            opts,
                            (xs, ys),
                            lease.grids(ws, LANES),
                        );
                    }
                    let stride = kernel.block_into(&starts, *n, xs, ys)?;
                    let seen = &mut lease.grids(ws, 1)[0];
                    members
                        .iter()
                        .enumerate()
                        .map(|(l, &(pos, ci))| {
                            traj.clear();
                            let o = l * stride;
                            traj.extend((0..=*n).map(|i| [xs[o + i], ys[o + i]]));
                            for (i, p) in traj.iter().enumerate() {
                                check_state(i, p)?;
                            }
                            Ok((pos, eval(&cands[ci], traj, seen)))
                        })
                        .collect()
                },
            )
            .collect();
        // The first failing block in order, whatever the thread count.
        let mut out = vec![None; idx.len()];
        for block in done {
            for (pos, ev) in block? {
                out[pos] = Some(ev);
            }
        }
        return Ok(out
            .into_iter()
            .map(|x| x.expect("every candidate evaluated"))
            .collect());
    }
    idx.par_iter()
        .map_init(
            || (Vec::new(), pool.lend(ws)),
            |(traj, lease), &ci| {
                let c = &cands[ci];
                let seen = &mut lease.grids(ws, 1)[0];
                robots.get(heading_of(ci)).try_trajectory_into(
                    c.start,
                    steps_needed(c, opts.window(c.n)),
                    control,
                    traj,
                )?;
                Ok(eval(c, traj, seen))
            },
        )
        .collect()
}

/// Steps of a block integrated at a time by [`score_in_pieces`] (a multiple of 8).
const PIECE: usize = 32;

/// The block `members` (one heading, `n` steps, every record with its raw bounds) integrated
/// [`PIECE`] steps at a time, each lane scored by a [`Scorer`] as its piece arrives, until every
/// lane has ended or `n` steps are done: the same evaluations, bit for bit, as integrating the
/// whole block first (the kernel's pieces give the whole block's bits), with the integration of
/// the steps after every lane's end saved. Positions are checked as they arrive.
#[allow(clippy::too_many_arguments)]
fn score_in_pieces(
    ws: &Workplace,
    kernel: &Kernel,
    n: usize,
    members: &[(usize, usize)],
    starts: &[[f64; 2]],
    cands: &[Candidate],
    grid: &impl Worth,
    e: [f64; 2],
    dist: Option<&[u32]>,
    free: Option<&FreeSpace>,
    opts: &GreedyOptions,
    (xs, ys): (&mut Vec<f64>, &mut Vec<f64>),
    seens: &mut [Grid],
) -> Result<Vec<(usize, Evaluation)>> {
    let max_scale = opts.max_scale_on(free.is_some());
    let bounds: Vec<Bounds> = members
        .iter()
        .map(|&(_, ci)| cands[ci].raw_bounds.expect("records with raw bounds"))
        .collect();
    let mut scorers: Vec<Option<Scorer>> = (0..members.len()).map(|_| None).collect();
    let mut alive = vec![true; members.len()];
    let mut state = kernel.block_states(starts)?;
    let mut from = 0;
    while from <= n && alive.contains(&true) {
        let to = (from + PIECE - 1).min(n);
        let stride = kernel.block_piece(&mut state, from, to, xs, ys)?;
        for (l, b) in bounds.iter().enumerate() {
            if !alive[l] {
                continue;
            }
            for i in from..=to {
                let o = l * stride + i - from;
                let p = [xs[o], ys[o]];
                check_state(i, &p)?;
                let q = ws.map_point(b, p);
                match &mut scorers[l] {
                    None => {
                        let caps = max_factors(ws, b, max_scale);
                        scorers[l] = Some(Scorer::new(ws, q, e, caps, free, opts));
                        seens[l].clear();
                    }
                    Some(sc) => {
                        if !sc.push(q, grid, &mut seens[l], dist) {
                            alive[l] = false;
                            break;
                        }
                    }
                }
            }
        }
        from = to + 1;
    }
    Ok(members
        .iter()
        .zip(scorers)
        .map(|(&(pos, _), sc)| (pos, sc.expect("every lane started").finish(dist)))
        .collect())
}

/// How many steps of record `c` must be integrated to Map its first `m` iterations: `m` with
/// its stored raw bounds, its whole horizon without (a hand-made record).
pub(crate) fn steps_needed(c: &Candidate, m: usize) -> usize {
    if c.raw_bounds.is_some() {
        m
    } else {
        c.n
    }
}

/// Per axis, the largest contraction factor that keeps a section of a trajectory with raw
/// bounds `b` at most `max_scale` times its raw size ([`GreedyOptions::max_scale`]): the Map
/// stretches an axis by `W / span`, so the factor is at most `max_scale · span / W` (infinite
/// without a limit; 0 on a degenerate axis, which the Map sends to one point anyway).
pub fn max_factors(ws: &Workplace, b: &Bounds, max_scale: f64) -> [f64; 2] {
    if max_scale == f64::INFINITY {
        return [f64::INFINITY; 2];
    }
    let axis = |k: usize, len: f64| {
        let span = b.max[k] - b.min[k];
        if span > 0.0 {
            max_scale * span / len
        } else {
            0.0
        }
    };
    [axis(0, ws.width()), axis(1, ws.height())]
}

/// The Map of the first `m + 1` points of record `c`'s trajectory (`m <= c.n`) into `mapped`,
/// `raw` holding the raw positions integrated by `robot` (see [`steps_needed`]). Bit for bit the
/// prefix of the whole record's Map. Returns the bounds the Map used.
pub(crate) fn map_prefix<F: Flow>(
    ws: &Workplace,
    robot: &Robot<F>,
    c: &Candidate,
    m: usize,
    control: &Control,
    raw: &mut Vec<[f64; 2]>,
    mapped: &mut Vec<[f64; 2]>,
) -> Result<Bounds> {
    robot.try_trajectory_into(c.start, steps_needed(c, m), control, raw)?;
    let b = c.raw_bounds.unwrap_or_else(|| Bounds::of(raw));
    mapped.clear();
    mapped.extend(raw[..=m].iter().map(|&p| ws.map_point(&b, p)));
    Ok(b)
}

/// A block of candidates integrated together: the kernel of their heading, the steps to
/// integrate and `(position in idx, candidate)` of each (at most [`LANES`]).
type Block = (Kernel, usize, Vec<(usize, usize)>);

/// The candidates `idx` in blocks of one heading and number of steps, in a fixed order (`None`
/// unless the robot is in fast mode).
fn fast_blocks<F: Flow>(
    robots: &Robots<F>,
    cands: &[Candidate],
    heading_of: &(dyn Fn(usize) -> Heading + Sync),
    idx: &[usize],
    opts: &GreedyOptions,
) -> Option<Vec<Block>> {
    let kernels = [Heading::X, Heading::Y, Heading::Z].map(|h| robots.get(h).fast_kernel());
    let mut groups: std::collections::BTreeMap<(usize, usize), Vec<(usize, usize)>> =
        std::collections::BTreeMap::new();
    for (pos, &ci) in idx.iter().enumerate() {
        let h = heading_of(ci).index();
        kernels[h].as_ref()?;
        let c = &cands[ci];
        let steps = steps_needed(c, opts.window(c.n));
        if !block_fits(steps) {
            // Too long for a block's memory: one trajectory at a time instead.
            return None;
        }
        groups.entry((h, steps)).or_default().push((pos, ci));
    }
    let mut blocks = Vec::new();
    for ((h, n), members) in groups {
        let kernel = kernels[h].as_ref().expect("checked above");
        for chunk in members.chunks(LANES) {
            blocks.push((kernel.clone(), n, chunk.to_vec()));
        }
    }
    Some(blocks)
}
