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
//!
//! Layout: [`evaluate`] scores candidates at an end (the exact and the block paths),
//! [`distance`] measures how far uncovered cells are through the counted ones, and this module
//! holds the choice itself ([`choose`]).

mod distance;
mod evaluate;
#[cfg(test)]
mod tests;

use crate::candidates::Candidate;
use crate::control::Control;
use crate::dynamics::{Flow, Heading, Robot};
use crate::error::Result;
use crate::freespace::FreeSpace;
use crate::nearest::NearIndex;
use crate::workplace::{Grid, Workplace};

pub use distance::{distance_through, distance_to_free};
pub use evaluate::{evaluate, max_factors, Evaluation, Scratch, Weighted, Worth};
pub(crate) use evaluate::{evaluate_all, map_prefix};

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

/// A keyed choice among the best sections instead of the best one (a patrol's surprise): at an
/// end, the `top` best-scoring sections that add worth are drawn from with probabilities
/// proportional to `exp((score / best - 1) / temperature)`, by a draw derived from `seed` and the
/// section's number. The fallbacks (approach, transit) are unchanged.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KeyedChoice {
    pub seed: u64,
    /// How many of the best sections are drawn from (>= 1; 1 is the plain greedy choice).
    pub top: usize,
    /// The temperature (> 0): small keeps near the best, large draws the `top` nearly evenly.
    pub temperature: f64,
}

/// SplitMix64: the draw of [`KeyedChoice`] (a fixed, platform-independent mix).
pub(crate) fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl KeyedChoice {
    /// The candidate drawn among `scored` (`(candidate, evaluation)` of the sections that add
    /// worth, in the order scored) for draw number `draw`.
    fn pick(&self, scored: &mut [(usize, Evaluation)], draw: u64) -> (usize, Evaluation) {
        // Best first; ties by candidate index, so the order does not depend on the threads.
        scored.sort_by(|a, b| b.1.score.total_cmp(&a.1.score).then(a.0.cmp(&b.0)));
        let top = &scored[..self.top.clamp(1, scored.len())];
        let best = top[0].1.score;
        let w: Vec<f64> = top
            .iter()
            .map(|(_, ev)| ((ev.score / best - 1.0) / self.temperature).exp())
            .collect();
        let total: f64 = w.iter().sum();
        let u = (splitmix64(self.seed ^ splitmix64(draw)) >> 11) as f64 / (1u64 << 53) as f64;
        let mut acc = 0.0;
        for (x, wi) in top.iter().zip(&w) {
            acc += wi / total;
            if u < acc {
                return *x;
            }
        }
        top[top.len() - 1]
    }
}

/// The most candidates the rectangle's fallback scores at one end, as a multiple of
/// [`GreedyOptions::k`]: where sections stop adding cells (a robot whose sections barely move),
/// doubling `k` until every record was scored took minutes per section; past this the nearest
/// candidate is taken, and the plan counts the section ([`Scratch::capped`]). At 16 the Arnold
/// robot at `max_scale = 0.07` on 20 × 20 no longer reached 20 % within 1,000 sections (it did in
/// 123 before the cap); at 256 it plans the same 123 sections, 15,022
/// iterations and coverage as before, the cap taking 47 of them.
pub const MAX_FALLBACK_K: usize = 256;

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

/// The greedy choice at end `e`: `(candidate index, iterations to keep)`, or `None` when no
/// unused candidate is left. Sections are scored by the `worth` of the cells they enter (see
/// [`Worth`]; `grid` itself for coverage), whose cells of worth 0 must be covered in `grid` (the
/// fallbacks seek `grid`'s uncovered cells). With `choice`, a keyed draw (number `.1`) among the
/// best sections replaces the best (see [`KeyedChoice`]). Stops with [`Error::Cancelled`] within
/// [`CHECK_EVERY`](crate::control::CHECK_EVERY) steps of a cancel, and with [`Error::NonFinite`]
/// if a candidate's trajectory stops being finite.
///
/// If no candidate among the `k` nearest adds a cell, the section is a transit: the candidate
/// (cut where allowed) whose end comes nearest an uncovered cell, if nearer than `e` is; failing
/// that, `k` is doubled and the search repeated. If no unused candidate helps, the nearest is
/// taken whole; so is it once `k` reaches [`MAX_FALLBACK_K`] times `opts.k` (counted in
/// `scratch.capped`).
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
    worth: &impl Worth,
    e: [f64; 2],
    free: Option<&FreeSpace>,
    counted: Option<&[bool]>,
    opts: &GreedyOptions,
    choice: Option<(&KeyedChoice, u64)>,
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
            worth,
            e,
            dist.as_deref(),
            free,
            opts,
            &scratch.grids,
            control,
        )?;
        let mut best: Option<(usize, Evaluation)> = None;
        for (&ci, ev) in near[from..].iter().zip(&evals) {
            if ev.gain > 0 && best.is_none_or(|(_, b)| ev.score > b.score) {
                best = Some((ci, *ev));
            }
        }
        if let (Some((kc, draw)), Some(_)) = (choice, best) {
            let mut scored: Vec<(usize, Evaluation)> = near[from..]
                .iter()
                .zip(&evals)
                .filter(|(_, ev)| ev.gain > 0)
                .map(|(&ci, ev)| (ci, *ev))
                .collect();
            let (ci, ev) = kc.pick(&mut scored, draw);
            return Ok(Some(Pick::Section(ci, ev.used)));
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
        if k >= opts.k.saturating_mul(MAX_FALLBACK_K) {
            scratch.capped += 1;
            return Ok(Some(Pick::Section(first, opts.window(cands[first].n))));
        }
        from = near.len();
        k = k.saturating_mul(2);
    }
}
