//! Tests of the greedy selection against a plain reference.

use super::evaluate::GridPool;
use super::*;
use crate::candidates::{build_candidates, Search};
use crate::contraction::axis_maps_at_most;
use crate::control::Control;
use crate::error::Error;
use crate::planner::{plan, plan_with, PlanOptions};
use crate::selection::Selection;
use crate::workplace::Bounds;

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
        &GridPool::default(),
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
                let key = |v: &Evaluation| (v.used, v.gain, v.length.to_bits(), v.score.to_bits());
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
        crate::contraction::contract_into(&ws, &mapped[..=s.used], s.target, &maps, &mut expect);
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

/// A plan with per-cell weights (and optionally a keyed choice), through [`plan_job`].
fn weighted_plan(
    weights: Option<&[f64]>,
    choice: Option<KeyedChoice>,
    target: f64,
) -> crate::planner::Plan {
    let (ws, robot, cands, heads) = setup();
    let opts = PlanOptions {
        target,
        max_sections: 400,
        max_iterations: 100_000,
        ..PlanOptions::default()
    };
    let sel = Selection::Greedy(GreedyOptions::default());
    let job = crate::planner::Job::new(&ws, &robot, [10.0, 10.0], &cands, &opts, &sel)
        .headings(Some(&heads))
        .weights(weights)
        .choice(choice);
    crate::planner::plan_job(&job, None, &Control::new()).unwrap()
}

#[test]
fn weights_that_encode_coverage_give_the_plain_plan_bit_for_bit() {
    let (ws, robot, cands, heads) = setup();
    let opts = PlanOptions {
        target: 0.9,
        max_sections: 400,
        max_iterations: 100_000,
        ..PlanOptions::default()
    };
    let sel = Selection::Greedy(GreedyOptions::default());
    let plain = plan_with(
        &ws,
        &robot,
        [10.0, 10.0],
        &cands,
        Some(&heads),
        &opts,
        &sel,
        &Control::new(),
    )
    .unwrap();
    let ones = vec![1.0; ws.n_cells()];
    let weighted = weighted_plan(Some(&ones), None, 0.9);
    let bits = |p: &crate::planner::Plan| -> Vec<u64> {
        p.path.iter().flat_map(|q| q.map(f64::to_bits)).collect()
    };
    assert_eq!(bits(&plain), bits(&weighted));
    assert_eq!(plain.sections, weighted.sections);
    assert_eq!(plain.coverage.to_bits(), weighted.coverage.to_bits());
    // A candidate evaluated against `Weighted` ones and against the grid: the same bits.
    let mut grid = Grid::new(&ws);
    for i in (0..ws.n_cells()).step_by(3) {
        grid.visit_index(i);
    }
    let w = Weighted {
        grid: &grid,
        weights: &ones,
    };
    let mut seen = Grid::new(&ws);
    let traj = robot.trajectory(cands[5].start, cands[5].n);
    let b = Bounds::of(&traj);
    let o = GreedyOptions::default();
    let mapped = || traj.iter().map(|&p| ws.map_point(&b, p));
    let e = [9.3, 10.7];
    let by_grid = evaluate(&ws, mapped(), e, NO_LIMIT, &grid, &mut seen, None, None, &o);
    let by_weights = evaluate(&ws, mapped(), e, NO_LIMIT, &w, &mut seen, None, None, &o);
    assert!(by_grid.gain > 0);
    assert_eq!(by_grid.score.to_bits(), by_weights.score.to_bits());
    assert_eq!(by_grid, by_weights);
}

#[test]
fn cells_of_weight_zero_do_not_count_and_weights_steer_the_plan() {
    // Only the left half counts: the plan reaches its target over the left half, and its
    // coverage is the left half's (counted here from the path).
    let ws = Workplace::new(20.0, 20.0, 1.0).unwrap();
    let left: Vec<f64> = (0..ws.n_cells())
        .map(|i| if i % ws.nx() < ws.nx() / 2 { 1.0 } else { 0.0 })
        .collect();
    let p = weighted_plan(Some(&left), None, 0.95);
    assert_eq!(p.reason, crate::planner::StopReason::TargetReached);
    let mut seen = vec![false; ws.n_cells()];
    for &q in &p.path {
        if let Some(i) = ws.cell_index(q) {
            seen[i] = true;
        }
    }
    let counted = left.iter().filter(|&&x| x > 0.0).count();
    let hit = (0..ws.n_cells())
        .filter(|&i| seen[i] && left[i] > 0.0)
        .count();
    assert_eq!(p.coverage, hit as f64 / counted as f64);
    assert!(p.coverage >= 0.95);
    // Bad weights are refused before any work.
    let (ws, robot, cands, _) = setup();
    let opts = PlanOptions::default();
    let sel = Selection::Greedy(GreedyOptions::default());
    for bad in [
        vec![1.0; 3],
        vec![f64::NAN; ws.n_cells()],
        vec![-1.0; ws.n_cells()],
    ] {
        let job = crate::planner::Job::new(&ws, &robot, [10.0, 10.0], &cands, &opts, &sel)
            .weights(Some(&bad));
        let err = crate::planner::plan_job(&job, None, &Control::new()).unwrap_err();
        assert!(err.to_string().contains("weights"), "{err}");
    }
}

#[test]
fn a_keyed_choice_is_reproducible_and_its_seed_matters() {
    let choice = |seed| {
        Some(KeyedChoice {
            seed,
            top: 8,
            temperature: 0.5,
        })
    };
    let a = weighted_plan(None, choice(1), 0.6);
    let b = weighted_plan(None, choice(1), 0.6);
    let c = weighted_plan(None, choice(2), 0.6);
    assert_eq!(a.path, b.path);
    assert_ne!(a.path, c.path);
    // top = 1 is the best section, as without a choice (ties aside: the first scored wins
    // without a choice, the lowest index with one; the plain plan has no exact ties here).
    let one = weighted_plan(
        None,
        Some(KeyedChoice {
            seed: 9,
            top: 1,
            temperature: 1.0,
        }),
        0.6,
    );
    assert_eq!(one.path, weighted_plan(None, None, 0.6).path);
}

/// On a map the block path integrates in pieces and scores each lane as its piece arrives:
/// every evaluation equals, bit for bit, the one-at-a-time evaluation of the whole window
/// against the same free space; candidates end at collisions within the first piece, between
/// pieces and not at all, so each way a lane ends is exercised.
#[test]
fn block_evaluation_in_pieces_on_a_map_gives_the_same_bits_as_one_at_a_time() {
    use crate::freespace::{FreeSpace, FREE, OCCUPIED};
    let (ws, robot, cands, heads) = setup();
    let robots = Robots::new(&robot);
    let heading_of = |i: usize| heads[i];
    // 20 x 20 m at 0.1 m pixels: a few walls and pillars, one 0.6 m east of the end (9.3, 10.7).
    let (nx, ny) = (200, 200);
    let class: Vec<u8> = (0..nx * ny)
        .map(|i| {
            let (x, y) = ((i % nx) as f64 * 0.1, (i / nx) as f64 * 0.1);
            let wall = (4.0..4.3).contains(&x) && y < 14.0 || (15.0..15.2).contains(&y) && x > 6.0;
            let pillar = (12.0..13.0).contains(&x) && (5.0..6.5).contains(&y)
                || (9.9..10.3).contains(&x) && (10.0..11.5).contains(&y);
            if wall || pillar {
                OCCUPIED
            } else {
                FREE
            }
        })
        .collect();
    let f = FreeSpace::new(nx, ny, 0.1, [0.0, 0.0], 0.2, class).unwrap();
    let mut grid = Grid::new(&ws);
    for i in (0..ws.n_cells()).step_by(3) {
        grid.visit_index(i);
    }
    let idx: Vec<usize> = (0..cands.len()).collect();
    let o = GreedyOptions::default();
    let e = [9.3, 10.7];
    assert!(f.point_clear(e));
    assert!(cands.iter().all(|c| c.raw_bounds.is_some()));
    // The scratch grids are lent from a pool an evaluation at another end, on an empty grid,
    // has already used (as the sections of one plan share it): what they held must not count.
    let pool = GridPool::default();
    let other = evaluate_all(
        &ws,
        &robots,
        &cands,
        &heading_of,
        &idx,
        &Grid::new(&ws),
        [2.0, 2.0],
        None,
        Some(&f),
        &o,
        &pool,
        &Control::new(),
    )
    .unwrap();
    assert!(other.iter().any(|ev| ev.gain > 0));
    assert!(pool.sets() > 0, "the jobs gave their grids back");
    let got = evaluate_all(
        &ws,
        &robots,
        &cands,
        &heading_of,
        &idx,
        &grid,
        e,
        None,
        Some(&f),
        &o,
        &pool,
        &Control::new(),
    )
    .unwrap();
    let mut seen = Grid::new(&ws);
    let (mut early, mut later, mut whole) = (0, 0, 0);
    for (&ci, ev) in idx.iter().zip(&got) {
        let c = &cands[ci];
        let m = o.window(c.n);
        let traj = robots.get(heads[ci]).trajectory(c.start, m);
        let b = c.raw_bounds.unwrap();
        let mapped = traj[..=m].iter().map(|&p| ws.map_point(&b, p));
        let caps = max_factors(&ws, &b, o.max_scale_on(true));
        let want = evaluate(&ws, mapped, e, caps, &grid, &mut seen, None, Some(&f), &o);
        assert_eq!(
            (
                ev.used,
                ev.gain,
                ev.length.to_bits(),
                ev.score.to_bits(),
                ev.reach
            ),
            (
                want.used,
                want.gain,
                want.length.to_bits(),
                want.score.to_bits(),
                want.reach
            ),
            "candidate {ci}"
        );
        // Where the lane's last point was taken (the cut may keep less).
        let ended = (1..=m).find(|&j| {
            let q = |k: usize| {
                let maps = axis_maps_at_most(&ws, ws.map_point(&b, traj[0]), e, caps);
                let p = ws.map_point(&b, traj[k]);
                [
                    maps[0].apply(p[0], ws.width()),
                    maps[1].apply(p[1], ws.height()),
                ]
            };
            !f.segment_clear(if j == 1 { e } else { q(j - 1) }, q(j))
        });
        match ended {
            Some(j) if j < 32 => early += 1,
            Some(_) => later += 1,
            None => whole += 1,
        }
    }
    assert!(
        early > 0 && later > 0 && whole > 0,
        "{early} / {later} / {whole}"
    );
}
