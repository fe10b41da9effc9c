//! Coverage-aware candidate selection: look at the `k` candidates whose mapped start is nearest the
//! current end, contract each onto it, and take the one that adds the most new cells per unit of
//! path length (or per iteration), cut short where its marginal gain falls.
//!
//! The cut: along a contracted candidate `q_0 = e, q_1, …, q_n`, let `G(j)` be the cells that
//! `q_1..=q_j` cover for the first time and `L(j)` the length of `q_0..=q_j`. The section keeps the
//! prefix `j*` that maximises the average rate `G(j) / L(j)` over `j ≥ min_section`; there the
//! marginal rate has fallen to the average, and beyond it every further stretch of the candidate
//! would lower the average. `q_{j*}` is the next end, so the path stays continuous. Cut points
//! closer than `margin` to a wall are not allowed. Without cutting, `j* = n`.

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

pub use crate::selection::{
    GreedyOptions, Scoring, Selection, DEFAULT_ITERATION_COST, DEFAULT_K, DEFAULT_MAP_MAX_SCALE,
    DEFAULT_MARGIN, DEFAULT_MAX_SECTION, DEFAULT_MIN_SECTION,
};

/// One robot per heading variable, all otherwise equal to a base robot: the planner regenerates
/// each record with the heading that scored it.
#[derive(Debug, Clone)]
pub struct Robots<F: Flow> {
    by_heading: [Robot<F>; 3],
}

impl<F: Flow + Clone> Robots<F> {
    pub fn new(base: &Robot<F>) -> Self {
        let with = |heading| Robot {
            heading,
            ..base.clone()
        };
        Robots {
            by_heading: [with(Heading::X), with(Heading::Y), with(Heading::Z)],
        }
    }
}

impl<F: Flow> Robots<F> {
    pub fn get(&self, heading: Heading) -> &Robot<F> {
        &self.by_heading[heading.index()]
    }
}

/// Buffers reused between the sections of one plan.
#[derive(Debug, Default)]
pub struct Scratch {
    near: Vec<usize>,
    /// The bucket index of the plan's candidates, built on the first section, with the
    /// address and length of the records it was built on (rebuilt for other records).
    index: Option<(NearIndex, usize, usize)>,
}

/// The evaluation of one candidate contracted onto the current end.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Evaluation {
    /// Iterations kept (the cut point).
    pub used: usize,
    /// New cells the kept prefix covers.
    pub gain: usize,
    /// Its length.
    pub length: f64,
    /// `gain` per unit of the scoring's cost.
    pub score: f64,
    /// When nothing near adds a cell (a rectangle's fallback section, a map's approach): the
    /// smallest distance, in cells, from an allowed cut point to an uncovered cell, and the cut
    /// point reaching it.
    pub reach: Option<(u32, usize)>,
}

/// Scores the mapped trajectory `mapped` (`mapped[0]` its start) contracted onto `e` (axis
/// factors at most `max_factors`, see [`max_factors`]) against the covered cells of `grid`;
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
    grid: &Grid,
    seen: &mut Grid,
    dist: Option<&[u32]>,
    free: Option<&FreeSpace>,
    opts: &GreedyOptions,
) -> Evaluation {
    let mut mapped = mapped;
    let mut best = Evaluation {
        used: 0,
        gain: 0,
        length: 0.0,
        score: 0.0,
        reach: None,
    };
    let Some(first) = mapped.next() else {
        return best;
    };
    let maps = axis_maps_at_most(ws, first, e, max_factors);
    let (w, h) = (ws.width(), ws.height());
    seen.clear();
    let (mut gain, mut length, mut prev) = (0usize, 0.0f64, e);
    let (mut have_best, mut reach) = (false, None::<(u32, usize)>);
    let mut last = best;
    for (j, p) in mapped.enumerate() {
        let j = j + 1;
        let q = [maps[0].apply(p[0], w), maps[1].apply(p[1], h)];
        if free.is_some_and(|f| !f.segment_clear(prev, q)) {
            // On a map the candidate ends at its first collision.
            break;
        }
        // sqrt of the sum of squares, not hypot: the points are inside the workplace, so
        // neither overflows nor underflows matter, and libm's correctly rounded hypot was a
        // quarter of a plan's time.
        let (dx, dy) = (q[0] - prev[0], q[1] - prev[1]);
        length += (dx * dx + dy * dy).sqrt();
        prev = q;
        let cell = ws.cell_index(q);
        if let Some(i) = cell {
            if !grid.is_covered(i) && seen.visit_index(i) {
                gain += 1;
            }
        }
        let denom = match opts.scoring {
            Scoring::Length => length,
            Scoring::Iterations => j as f64,
            Scoring::Mixed(cost) => length + cost * j as f64,
        };
        last = Evaluation {
            used: j,
            gain,
            length,
            score: if denom > 0.0 {
                gain as f64 / denom
            } else {
                0.0
            },
            reach: None,
        };
        let inside = q[0] >= opts.margin
            && q[0] <= w - opts.margin
            && q[1] >= opts.margin
            && q[1] <= h - opts.margin;
        if opts.cut && j >= opts.min_section && inside {
            if !have_best || last.score > best.score {
                best = last;
                have_best = true;
            }
            if let (Some(d), Some(i)) = (dist, cell) {
                if reach.is_none_or(|(r, _)| d[i] < r) {
                    reach = Some((d[i], j));
                }
            }
        }
    }
    if !have_best {
        // Uncut, or shorter than min_section: the whole candidate.
        best = last;
        if let (Some(d), Some(i)) = (dist, ws.cell_index(prev)) {
            reach = Some((d[i], last.used));
        }
    }
    best.reach = reach;
    best
}

/// The greedy choice at an end.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pick {
    /// Append candidate `.0`'s first `.1` iterations, contracted onto the end.
    Section(usize, usize),
    /// No candidate adds a cell without a collision: drive a transit (maps only).
    Transit,
    /// On a map, when no candidate adds a cell: append candidate `.0`'s first `.1` iterations,
    /// which bring the end nearer (along the counted cells) to an uncovered cell.
    Approach(usize, usize),
}

/// Per cell, the distance (in cells, 8-neighbour steps, i.e. Chebyshev) to the nearest uncovered
/// cell of `grid`; `u32::MAX` everywhere if every cell is covered.
pub fn distance_to_free(ws: &Workplace, grid: &Grid) -> Vec<u32> {
    distance_through(ws, grid, None)
}

/// [`distance_to_free`] through the cells of `through` only (all cells without it): on a map,
/// the counted cells, so that the distance follows the free space instead of crossing walls.
pub fn distance_through(ws: &Workplace, grid: &Grid, through: Option<&[bool]>) -> Vec<u32> {
    let (nx, ny) = (ws.nx(), ws.ny());
    let mut dist = vec![u32::MAX; nx * ny];
    let mut queue = std::collections::VecDeque::new();
    for (i, d) in dist.iter_mut().enumerate() {
        if !grid.is_covered(i) {
            *d = 0;
            queue.push_back(i);
        }
    }
    while let Some(i) = queue.pop_front() {
        let (ix, iy) = (i % nx, i / nx);
        for jy in iy.saturating_sub(1)..=(iy + 1).min(ny - 1) {
            for jx in ix.saturating_sub(1)..=(ix + 1).min(nx - 1) {
                let j = jy * nx + jx;
                if dist[j] == u32::MAX && through.is_none_or(|t| t[j]) {
                    dist[j] = dist[i] + 1;
                    queue.push_back(j);
                }
            }
        }
    }
    dist
}

/// Evaluates the candidates `idx` in parallel (the output order is `idx`'s, whatever the threads).
///
/// In fast mode the trajectories are integrated [`LANES`] at a time by the block kernel (the
/// candidates grouped by heading and horizon), which gives the same bits as one at a time
/// (the fast module's tests hold the block search to the scalar reference) at a fraction of the
/// cost.
#[allow(clippy::too_many_arguments)]
fn evaluate_all<F: Flow>(
    ws: &Workplace,
    robots: &Robots<F>,
    cands: &[Candidate],
    heading_of: &(dyn Fn(usize) -> Heading + Sync),
    idx: &[usize],
    grid: &Grid,
    e: [f64; 2],
    dist: Option<&[u32]>,
    free: Option<&FreeSpace>,
    opts: &GreedyOptions,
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
                || (Vec::new(), Vec::new(), Vec::new(), Grid::new(ws)),
                |(xs, ys, traj, seen), (kernel, n, members)| {
                    control.check()?;
                    let starts: Vec<[f64; 2]> =
                        members.iter().map(|&(_, ci)| cands[ci].start).collect();
                    let stride = kernel.block_into(&starts, *n, xs, ys)?;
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
            || (Vec::new(), Grid::new(ws)),
            |(traj, seen), &ci| {
                let c = &cands[ci];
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

/// The greedy choice at end `e`: `(candidate index, iterations to keep)`, or `None` when no
/// unused candidate is left. Stops with [`Error::Cancelled`] within
/// [`CHECK_EVERY`](crate::control::CHECK_EVERY) steps of a cancel, and with [`Error::NonFinite`]
/// if a candidate's trajectory stops being finite.
///
/// If no candidate among the `k` nearest adds a cell, the section is a transit: the candidate
/// (cut where allowed) whose end comes nearest an uncovered cell, if nearer than `e` is; failing
/// that, `k` is doubled and the search repeated. If no unused candidate helps, the nearest is
/// taken whole.
///
/// On a map (`free`, with `counted` its counted cells) the distance runs through the counted
/// cells only ([`distance_through`]), and when none of the `k` adds a cell the choice is
/// [`Pick::Approach`] (the candidate whose allowed cut comes nearest an uncovered cell, if
/// nearer than `e` is) or else [`Pick::Transit`]; `k` is not doubled. A run of approaches ends:
/// none adds a cell, so the distances stay the same and each approach ends strictly nearer.
/// Why approaches: a transit is a straight, shortest route that an observer extrapolates well;
/// on the shipped maps approaches took the transit share from 17–38 % to 3–16 % (one start per
/// map) and the adversary's hit rate down by 18–41 % (5 starts; docs/planning-on-maps.md#approach).
#[allow(clippy::too_many_arguments)]
pub fn choose<F: Flow>(
    ws: &Workplace,
    robots: &Robots<F>,
    cands: &[Candidate],
    heading_of: &(dyn Fn(usize) -> Heading + Sync),
    used: &[bool],
    grid: &Grid,
    e: [f64; 2],
    free: Option<&FreeSpace>,
    counted: Option<&[bool]>,
    opts: &GreedyOptions,
    scratch: &mut Scratch,
    control: &Control,
) -> Result<Option<Pick>> {
    let mut k = opts.k;
    let mut from = 0usize;
    let mut dist: Option<Vec<u32>> = None;
    loop {
        let key = (cands.as_ptr() as usize, cands.len());
        if scratch
            .index
            .as_ref()
            .is_none_or(|&(_, p, n)| (p, n) != key)
        {
            scratch.index = Some((NearIndex::new(cands), key.0, key.1));
        }
        let (index, _, _) = scratch.index.as_ref().expect("built above");
        index.k_nearest(cands, used, e, k, &mut scratch.near);
        let near = &scratch.near;
        let Some(&first) = near.first() else {
            return Ok(None);
        };
        let evals = evaluate_all(
            ws,
            robots,
            cands,
            heading_of,
            &near[from..],
            grid,
            e,
            dist.as_deref(),
            free,
            opts,
            control,
        )?;
        let mut best: Option<(usize, Evaluation)> = None;
        for (&ci, ev) in near[from..].iter().zip(&evals) {
            if ev.gain > 0 && best.is_none_or(|(_, b)| ev.score > b.score) {
                best = Some((ci, *ev));
            }
        }
        if let Some((ci, ev)) = best {
            return Ok(Some(Pick::Section(ci, ev.used)));
        }
        let Some(d) = &dist else {
            // Nothing near adds a cell: score the same candidates again for how near to an
            // uncovered cell they get.
            dist = Some(distance_through(ws, grid, counted));
            continue;
        };
        let here = ws.cell_index(e).map_or(u32::MAX, |i| d[i]);
        let mut nearer: Option<(u32, usize, usize)> = None;
        for (&ci, ev) in near[from..].iter().zip(&evals) {
            if let Some((r, j)) = ev.reach {
                if r < here && nearer.is_none_or(|(nr, _, _)| r < nr) {
                    nearer = Some((r, ci, j));
                }
            }
        }
        match (nearer, free.is_some()) {
            (Some((_, ci, j)), false) => return Ok(Some(Pick::Section(ci, j))),
            // On a map: a chaotic approach to uncovered space if one gets nearer along the
            // counted cells, else a transit along the free space.
            (Some((_, ci, j)), true) => return Ok(Some(Pick::Approach(ci, j))),
            (None, true) => return Ok(Some(Pick::Transit)),
            (None, false) => {}
        }
        if near.len() < k {
            // Every unused candidate was scored and none helps: the nearest, as much of it as a
            // section may keep.
            return Ok(Some(Pick::Section(first, opts.window(cands[first].n))));
        }
        from = near.len();
        k = k.saturating_mul(2);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::candidates::{build_candidates, Search};
    use crate::control::Control;
    use crate::error::Error;
    use crate::planner::{plan, plan_with, PlanOptions};

    fn line() -> Vec<[f64; 2]> {
        vec![[0.5, 0.5], [1.5, 0.5], [2.5, 0.5], [3.5, 0.5]]
    }

    fn opts(scoring: Scoring, min_section: usize, cut: bool, margin: f64) -> GreedyOptions {
        GreedyOptions {
            k: 10,
            min_section,
            scoring,
            cut,
            max_section: DEFAULT_MAX_SECTION,
            margin,
            max_scale: None,
        }
    }

    const NO_LIMIT: [f64; 2] = [f64::INFINITY; 2];

    /// A 4 × 1 strip with the first `covered` cells covered.
    fn strip(covered: usize) -> (Workplace, Grid, Grid) {
        let ws = Workplace::new(4.0, 1.0, 1.0).unwrap();
        let mut grid = Grid::new(&ws);
        for i in 0..covered {
            grid.visit_index(i);
        }
        let seen = Grid::new(&ws);
        (ws, grid, seen)
    }

    /// [`evaluate`] of the straight line `line()` from (0.5, 0.5) on `strip(covered)`.
    fn eval_line(covered: usize, o: &GreedyOptions) -> Evaluation {
        let (ws, grid, mut seen) = strip(covered);
        evaluate(
            &ws,
            line().into_iter(),
            [0.5, 0.5],
            NO_LIMIT,
            &grid,
            &mut seen,
            None,
            None,
            o,
        )
    }

    #[test]
    fn evaluate_keeps_the_prefix_with_the_best_rate() {
        // Cells 0 and 1 covered: G(j) = 0, 1, 2 and L(j) = 1, 2, 3 → rates 0, 1/2, 2/3.
        let o = opts(Scoring::Length, 1, true, 0.0);
        let ev = eval_line(2, &o);
        assert_eq!((ev.used, ev.gain), (3, 2));
        assert!((ev.length - 3.0).abs() < 1e-12);
        assert!((ev.score - 2.0 / 3.0).abs() < 1e-12);
        // Only cell 0 covered: rates 1, 1, 1; the earliest best is kept.
        let ev = eval_line(1, &o);
        assert_eq!((ev.used, ev.gain), (1, 1));
        // min_section 2: the best allowed prefix is j = 2.
        let ev = eval_line(1, &opts(Scoring::Length, 2, true, 0.0));
        assert_eq!((ev.used, ev.gain), (2, 2));
    }

    #[test]
    fn evaluate_scorings_and_whole_sections() {
        // Mixed(1): cost L + j = 2j → rates 0, 1/4, 1/3.
        let ev = eval_line(2, &opts(Scoring::Mixed(1.0), 1, true, 0.0));
        assert_eq!(ev.used, 3);
        assert!((ev.score - 1.0 / 3.0).abs() < 1e-12);
        let ev = eval_line(2, &opts(Scoring::Iterations, 1, true, 0.0));
        assert!((ev.score - 2.0 / 3.0).abs() < 1e-12);
        // No cut, or no cut point far enough from the walls (y = 0.5 < 0.6): the whole candidate.
        for o in [
            opts(Scoring::Length, 1, false, 0.0),
            opts(Scoring::Length, 1, true, 0.6),
        ] {
            let ev = eval_line(1, &o);
            assert_eq!((ev.used, ev.gain), (3, 3));
        }
    }

    #[test]
    fn evaluate_counts_a_cell_once_and_finds_the_reach() {
        let (ws, grid, mut seen) = strip(1);
        let back = vec![[0.5, 0.5], [1.5, 0.5], [1.6, 0.5], [0.5, 0.5], [2.5, 0.5]];
        let dist = [0, 1, 2, 3];
        let o = opts(Scoring::Iterations, 1, true, 0.0);
        let ev = evaluate(
            &ws,
            back.into_iter(),
            [0.5, 0.5],
            NO_LIMIT,
            &grid,
            &mut seen,
            Some(&dist),
            None,
            &o,
        );
        // Gains 1, 1, 1, 2 over j = 1..=4: best rate 1 at j = 1; the cut nearest a free cell
        // (distance 0) is j = 3, back in cell 0.
        assert_eq!((ev.used, ev.gain), (1, 1));
        assert_eq!(ev.reach, Some((0, 3)));
    }

    #[test]
    fn distance_to_free_is_chebyshev() {
        let ws = Workplace::new(3.0, 3.0, 1.0).unwrap();
        let mut grid = Grid::new(&ws);
        for i in 0..9 {
            if i != 0 {
                grid.visit_index(i);
            }
        }
        assert_eq!(
            distance_to_free(&ws, &grid),
            vec![0, 1, 2, 1, 1, 2, 2, 2, 2]
        );
        grid.visit_index(0);
        assert!(distance_to_free(&ws, &grid).iter().all(|&d| d == u32::MAX));
    }

    #[test]
    fn distance_through_goes_round_the_cells_it_may_not_cross() {
        // 4 x 3, only cell 0 uncovered; the middle column's lower two cells do not count, so
        // the distance to the right of them goes over the top row.
        //   row 2:  8  9 10 11
        //   row 1:  4  x  6  7
        //   row 0:  0  x  2  3
        let ws = Workplace::new(4.0, 3.0, 1.0).unwrap();
        let mut grid = Grid::new(&ws);
        (1..12).for_each(|i| {
            grid.visit_index(i);
        });
        let mut through = vec![true; 12];
        through[1] = false;
        through[5] = false;
        let d = distance_through(&ws, &grid, Some(&through));
        let m = u32::MAX;
        assert_eq!(d, vec![0, m, 4, 4, 1, m, 3, 4, 2, 2, 3, 4]);
        // Without the mask: Chebyshev, straight through.
        assert_eq!(
            distance_through(&ws, &grid, None),
            distance_to_free(&ws, &grid)
        );
        assert_eq!(distance_to_free(&ws, &grid)[2], 2);
    }

    #[test]
    fn block_evaluation_gives_the_same_bits_as_one_at_a_time() {
        let (ws, robot, cands, heads) = setup();
        assert!(robot.fast_kernel().is_some());
        let robots = Robots::new(&robot);
        let heading_of = |i: usize| heads[i];
        let mut grid = Grid::new(&ws);
        for i in (0..ws.n_cells()).step_by(3) {
            grid.visit_index(i);
        }
        let idx: Vec<usize> = (0..cands.len()).step_by(7).collect();
        let o = GreedyOptions::default();
        let e = [9.3, 10.7];
        let got = evaluate_plain(&ws, &robots, &cands, &heading_of, &idx, &grid, e, &o);
        let mut seen = Grid::new(&ws);
        for (&ci, ev) in idx.iter().zip(&got) {
            let traj = robots
                .get(heads[ci])
                .trajectory(cands[ci].start, cands[ci].n);
            let b = Bounds::of(&traj);
            let mapped = traj[..=o.window(cands[ci].n)]
                .iter()
                .map(|&p| ws.map_point(&b, p));
            let want = evaluate(&ws, mapped, e, NO_LIMIT, &grid, &mut seen, None, None, &o);
            assert_eq!(
                (ev.used, ev.gain, ev.length.to_bits(), ev.score.to_bits()),
                (
                    want.used,
                    want.gain,
                    want.length.to_bits(),
                    want.score.to_bits()
                )
            );
        }
    }

    /// [`evaluate_all`] on a rectangle (no transit distances, no map), never cancelled.
    #[allow(clippy::too_many_arguments)]
    fn evaluate_plain(
        ws: &Workplace,
        robots: &Robots<crate::dynamics::Arnold>,
        cands: &[Candidate],
        heading_of: &(dyn Fn(usize) -> Heading + Sync),
        idx: &[usize],
        grid: &Grid,
        e: [f64; 2],
        o: &GreedyOptions,
    ) -> Vec<Evaluation> {
        evaluate_all(
            ws,
            robots,
            cands,
            heading_of,
            idx,
            grid,
            e,
            None,
            None,
            o,
            &Control::new(),
        )
        .expect("finite candidates, not cancelled")
    }

    /// A small mixed-heading candidate set on the paper's workplace.
    fn setup() -> (Workplace, Robot, Vec<Candidate>, Vec<Heading>) {
        setup_for(Robot::default())
    }

    /// [`setup`] built by `robot` (and its variants in heading).
    fn setup_for(robot: Robot) -> (Workplace, Robot, Vec<Candidate>, Vec<Heading>) {
        let ws = Workplace::new(20.0, 20.0, 1.0).unwrap();
        let starts: Vec<[f64; 2]> = (0..11)
            .flat_map(|i| (0..11).map(move |j| [i as f64, j as f64]))
            .collect();
        let search = Search::new(vec![100, 200, 300], 0.0).unwrap();
        let (mut cands, mut heads) = (Vec::new(), Vec::new());
        for h in [Heading::Z, Heading::X] {
            let r = Robot {
                heading: h,
                ..robot.clone()
            };
            let c = build_candidates(&r, &ws, &starts, &search, Some(1), &Control::new()).unwrap();
            heads.extend(std::iter::repeat_n(h, c.len()));
            cands.extend(c);
        }
        (ws, robot, cands, heads)
    }

    #[test]
    fn a_window_scores_the_prefix_of_the_whole_candidate() {
        // Fast mode (block kernel) and exact mode (one trajectory at a time), records with the
        // raw bounds the search stored and without (made by hand, integrated to the horizon):
        // each candidate is scored on the first `max_section` points of its whole record's Map.
        use crate::integrate::Mode;
        for mode in [Mode::Fast, Mode::Exact] {
            let (ws, robot, cands, heads) = setup_for(Robot {
                mode,
                ..Robot::default()
            });
            assert!(cands.iter().all(|c| c.raw_bounds.is_some()));
            let stripped: Vec<Candidate> = cands
                .iter()
                .map(|c| Candidate {
                    raw_bounds: None,
                    ..*c
                })
                .collect();
            let robots = Robots::new(&robot);
            let heading_of = |i: usize| heads[i];
            let mut grid = Grid::new(&ws);
            for i in (0..ws.n_cells()).step_by(4) {
                grid.visit_index(i);
            }
            let idx: Vec<usize> = (0..cands.len()).step_by(5).collect();
            let e = [9.3, 10.7];
            let mut seen = Grid::new(&ws);
            for window in [10, 57, 150, 1000] {
                let o = GreedyOptions {
                    max_section: window,
                    ..GreedyOptions::default()
                };
                let run = |cs: &[Candidate]| {
                    evaluate_plain(&ws, &robots, cs, &heading_of, &idx, &grid, e, &o)
                };
                let (got, by_hand) = (run(&cands), run(&stripped));
                for ((&ci, ev), hand) in idx.iter().zip(&got).zip(&by_hand) {
                    let c = &cands[ci];
                    let traj = robots.get(heads[ci]).trajectory(c.start, c.n);
                    let b = Bounds::of(&traj);
                    assert_eq!(c.raw_bounds, Some(b));
                    let m = window.min(c.n);
                    let mapped = traj[..=m].iter().map(|&p| ws.map_point(&b, p));
                    let want = evaluate(&ws, mapped, e, NO_LIMIT, &grid, &mut seen, None, None, &o);
                    let key =
                        |v: &Evaluation| (v.used, v.gain, v.length.to_bits(), v.score.to_bits());
                    assert_eq!(key(ev), key(&want), "{mode:?}, window {window}");
                    assert_eq!(key(hand), key(&want), "{mode:?}, window {window}");
                    assert!(ev.used <= m);
                }
            }
        }
    }

    #[test]
    fn greedy_sections_are_at_most_max_section_long() {
        let (_, _, _, heads) = setup();
        for max_section in [10, 25] {
            let sel = Selection::Greedy(GreedyOptions {
                k: 60,
                max_section,
                ..GreedyOptions::default()
            });
            let p = run([10.0, 10.0], 0.7, Some(&heads), &sel).unwrap();
            assert!(p.sections.len() > 5);
            assert!(p.sections.iter().all(|s| s.used <= max_section));
            assert!(p.sections.iter().any(|s| s.used == max_section));
        }
        // Shorter than min_section is refused, naming the option.
        let bad = GreedyOptions {
            max_section: 5,
            ..GreedyOptions::default()
        };
        assert!(matches!(
            bad.validate(),
            Err(Error::InvalidParameter {
                name: "max_section",
                ..
            })
        ));
    }

    /// Plans on the set of [`setup`] from `start` to `target` with `sel`.
    fn run(
        start: [f64; 2],
        target: f64,
        heads: Option<&[Heading]>,
        sel: &Selection,
    ) -> Result<crate::planner::Plan> {
        let (ws, robot, cands, _) = setup();
        let opts = PlanOptions {
            target,
            max_sections: 200,
            max_iterations: 100_000,
            ..PlanOptions::default()
        };
        plan_with(
            &ws,
            &robot,
            start,
            &cands,
            heads,
            &opts,
            sel,
            &Control::new(),
        )
    }

    fn greedy(k: usize) -> Selection {
        Selection::Greedy(GreedyOptions {
            k,
            ..GreedyOptions::default()
        })
    }

    #[test]
    fn greedy_plans_are_continuous_inside_and_join_exactly() {
        // Without a scale limit (the default on a rectangle) and with one that binds.
        for max_scale in [None, Some(0.7)] {
            check_greedy_plan(max_scale);
        }
    }

    fn check_greedy_plan(max_scale: Option<f64>) {
        let (ws, robot, _, heads) = setup();
        let opts = GreedyOptions {
            k: 60,
            max_scale,
            ..GreedyOptions::default()
        };
        let p = run([10.0, 10.0], 0.8, Some(&heads), &Selection::Greedy(opts)).unwrap();
        assert!(p.reached_at.is_some(), "{:?}", p.reason);
        assert_eq!(p.path[0], [10.0, 10.0]);
        assert!(p.path.iter().all(|&q| ws.contains(q)));
        assert_eq!(p.iterations + 1, p.path.len());
        assert_eq!(
            p.sections.iter().map(|s| s.used).sum::<usize>(),
            p.iterations
        );
        assert!(
            p.sections.iter().any(|s| s.used < s.n),
            "no section was cut"
        );
        let mut prev_cov = 0.0;
        for (k, s) in p.sections.iter().enumerate() {
            // Joins are exact: the section starts on the previous end, bit for bit.
            assert_eq!(p.path[s.first_index], s.target);
            let end = s.first_index + s.used;
            if let Some(next) = p.sections.get(k + 1) {
                assert_eq!(next.first_index, end);
                assert_eq!(next.target, p.path[end]);
                // A cut end keeps its distance from the walls.
                if s.used < s.n {
                    let q = p.path[end];
                    assert!(q[0] >= 0.5 && q[0] <= 19.5 && q[1] >= 0.5 && q[1] <= 19.5);
                }
            }
            assert!(s.coverage_after >= prev_cov);
            prev_cov = s.coverage_after;
            // The section is the record regenerated with its own heading, Mapped and contracted.
            assert_eq!(s.heading, heads[s.candidate]);
            let r = Robot {
                heading: s.heading,
                ..robot.clone()
            };
            let raw = r.trajectory(s.start, s.n);
            let mapped = ws.compress(&raw);
            let b = Bounds::of(&raw);
            let caps = max_factors(&ws, &b, opts.max_scale_on(false));
            let maps = axis_maps_at_most(&ws, mapped[0], s.target, caps);
            let mut expect = Vec::new();
            crate::contraction::contract_into(
                &ws,
                &mapped[..=s.used],
                s.target,
                &maps,
                &mut expect,
            );
            assert_eq!(&p.path[s.first_index..=end], &expect[..]);
            // Continuity: each step is at most the robot's step v·h, stretched by the Map and
            // shrunk by the contraction, per axis (and at most max_scale · v·h).
            let vh = robot.speed * robot.step;
            if let Some(m) = max_scale {
                assert!(s.factors[0] * 20.0 / (b.max[0] - b.min[0]) <= m * (1.0 + 1e-12));
                assert!(s.factors[1] * 20.0 / (b.max[1] - b.min[1]) <= m * (1.0 + 1e-12));
            }
            let lim = [
                s.factors[0] * vh * 20.0 / (b.max[0] - b.min[0]) + 1e-9,
                s.factors[1] * vh * 20.0 / (b.max[1] - b.min[1]) + 1e-9,
            ];
            for w in p.path[s.first_index..=end].windows(2) {
                assert!((w[1][0] - w[0][0]).abs() <= lim[0]);
                assert!((w[1][1] - w[0][1]).abs() <= lim[1]);
            }
        }
        assert_eq!(prev_cov, p.coverage);
        // The coverage curve of the path never decreases.
        let curve = ws.coverage_curve(&p.path);
        assert!(curve.windows(2).all(|w| w[1] >= w[0]));
        assert_eq!(*curve.last().unwrap(), p.coverage);
    }

    #[test]
    fn nearest_through_plan_with_is_the_paper_planner() {
        let (ws, robot, cands, _) = setup();
        let opts = PlanOptions {
            target: 0.6,
            max_sections: 200,
            max_iterations: 100_000,
            ..PlanOptions::default()
        };
        let a = plan(&ws, &robot, [10.0, 10.0], &cands, &opts, &Control::new()).unwrap();
        let heads = vec![robot.heading; cands.len()];
        let b = run([10.0, 10.0], 0.6, Some(&heads), &Selection::Nearest).unwrap();
        assert_eq!(a, b);
        assert!(a.sections.iter().all(|s| s.used == s.n));
    }

    #[test]
    fn headings_must_match_the_records() {
        let r = run([10.0, 10.0], 0.9, Some(&[Heading::Z; 3]), &greedy(10));
        assert!(matches!(
            r,
            Err(Error::InvalidParameter {
                name: "headings",
                ..
            })
        ));
    }

    #[test]
    fn a_start_on_a_wall_does_not_stall_the_greedy_planner() {
        // From a corner every nearby contraction collapses both axes; the transit and the
        // doubling of k must still find a way out.
        let (_, _, _, heads) = setup();
        let p = run([20.0, 20.0], 0.5, Some(&heads), &greedy(20)).unwrap();
        assert!(p.reached_at.is_some(), "{:?} at {}", p.reason, p.coverage);
    }
}
