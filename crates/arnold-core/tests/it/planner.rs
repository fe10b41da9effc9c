//! The complete-coverage planner (paper §6, docs/conventions.md#planner).

use std::sync::OnceLock;

use crate::common::{in_rect, paper_workplace, same_bits, start_grid};
use arnold_core::planner::path_length;
use arnold_core::planner::DEFAULT_MIN_FACTOR;
use arnold_core::{
    build_candidates, plan, Candidate, Control, Error, Plan, PlanOptions, Robot, Search, StopReason,
};

/// The paper's setting on a coarser grid: Robot::default() (arnold_state = start), a 0.5-step start
/// grid on [0, 10]^2, the paper's horizons and 40 % threshold. Built once for all tests of this
/// file.
fn paper_candidates() -> &'static [Candidate] {
    static CANDS: OnceLock<Vec<Candidate>> = OnceLock::new();
    CANDS.get_or_init(|| {
        build_candidates(
            &Robot::default(),
            &paper_workplace(),
            &start_grid(0.0, 10.0, 21),
            &Search::paper(),
            None,
            &Control::new(),
        )
        .unwrap()
    })
}

fn run(cands: &[Candidate], opts: &PlanOptions) -> Plan {
    plan(
        &paper_workplace(),
        &Robot::default(),
        [10.0, 10.0],
        cands,
        opts,
        &Control::new(),
    )
    .unwrap()
}

/// Every structural invariant of a plan.
fn check_plan(p: &Plan, cands: &[Candidate], start: [f64; 2], opts: &PlanOptions) {
    let ws = paper_workplace();
    let robot = Robot::default();
    assert!(same_bits(p.path[0], start));
    assert_eq!(p.iterations, p.path.len() - 1);
    assert_eq!(p.iterations, p.sections.iter().map(|s| s.n).sum::<usize>());
    assert!(p.path.iter().all(|q| in_rect(*q, 20.0, 20.0)));
    assert_eq!(p.coverage, ws.coverage(&p.path));
    let mut used = vec![false; cands.len()];
    let mut end = start;
    let mut prev_cov = ws.coverage(&[start]);
    for (k, s) in p.sections.iter().enumerate() {
        // Continuity: the section starts exactly where the path so far ended.
        assert!(same_bits(s.target, end), "section {k}");
        assert!(same_bits(p.path[s.first_index], end), "section {k}");
        // The chosen candidate was the nearest unused one (ties: higher coverage) in the best
        // tier: 0 = contracted end off the walls and both factors >= min_factor, 1 = end off the
        // walls, 2 = any (tiers 0 and 1 merge when avoid_walls is off).
        let c = &cands[s.candidate];
        assert!(same_bits(s.start, c.start) && s.n == c.n);
        assert!(same_bits(s.mapped_start, c.mapped_start));
        let d = |m: [f64; 2]| (m[0] - end[0]).powi(2) + (m[1] - end[1]).powi(2);
        let tier = |o: &Candidate| {
            let one = arnold_core::contract(&ws, &[o.mapped_start, o.mapped_end], end).unwrap();
            let q = one.path[1];
            let walled = q[0] <= 0.0 || q[0] >= 20.0 || q[1] <= 0.0 || q[1] >= 20.0;
            let small = one.factors.iter().any(|&f| f < opts.min_factor);
            match (opts.avoid_walls && walled, small) {
                (false, false) => 0,
                (false, true) => 1,
                (true, _) => 2,
            }
        };
        let (best_tier, best) = (tier(c), d(c.mapped_start));
        for (j, o) in cands.iter().enumerate() {
            if !used[j] && j != s.candidate {
                let t = tier(o);
                assert!(
                    t > best_tier
                        || (t == best_tier
                            && (d(o.mapped_start) > best
                                || (d(o.mapped_start) == best && o.coverage <= c.coverage))),
                    "section {k}: candidate {j} is nearer than {}",
                    s.candidate
                );
            }
        }
        if !opts.allow_reuse {
            assert!(!used[s.candidate], "candidate {} reused", s.candidate);
            used[s.candidate] = true;
        }
        // The section is the candidate's mapped trajectory contracted onto the previous end.
        let next = p
            .sections
            .get(k + 1)
            .map_or(p.path.len() - 1, |s| s.first_index);
        assert_eq!(next - s.first_index, s.n);
        let mapped = ws.compress(&robot.trajectory(s.start, s.n));
        let contracted = arnold_core::contract(&ws, &mapped, end).unwrap();
        assert_eq!(contracted.factors, s.factors);
        assert_eq!(&contracted.path[..], &p.path[s.first_index..=next]);
        assert!(s.factors.iter().all(|f| (0.0..=1.0).contains(f)));
        // Coverage after each section is that of the path so far, never decreasing.
        assert_eq!(s.coverage_after, ws.coverage(&p.path[..=next]));
        assert!(s.coverage_after >= prev_cov);
        prev_cov = s.coverage_after;
        end = p.path[next];
    }
    match p.reached_at {
        Some(i) => {
            assert!(ws.coverage(&p.path[..=i]) >= opts.target);
            assert!(i == 0 || ws.coverage(&p.path[..i]) < opts.target);
        }
        None => assert!(p.coverage < opts.target),
    }
}

/// The path length is the sum of the segment lengths (3-4-5 and 0-6 triangles: exact in f64);
/// a path without segments has length +0 (not the -0.0 of an empty f64 sum, which prints "-0").
#[test]
fn path_length_sums_the_segments() {
    for p in [&[][..], &[[1.0, 2.0]][..]] {
        let l = path_length(p);
        assert!(l == 0.0 && l.is_sign_positive(), "{l:?}");
    }
    assert_eq!(
        path_length(&[[0.0, 0.0], [3.0, 4.0], [3.0, 10.0], [3.0, 10.0]]),
        11.0
    );
}

#[test]
fn reaches_ninety_percent_from_the_centre() {
    let cands = paper_candidates();
    let opts = PlanOptions::default();
    assert_eq!(opts.target, 0.90);
    let p = run(cands, &opts);
    eprintln!(
        "plan: {} sections, n = {}, coverage {:.4}, reached at {:?}, length {:.1}",
        p.sections.len(),
        p.iterations,
        p.coverage,
        p.reached_at,
        p.length()
    );
    assert_eq!(p.reason, StopReason::TargetReached);
    assert!(p.coverage >= 0.90);
    assert!(p.reached_at.is_some());
    // Broadly that measurement; the exact count is chaos-sensitive across builds.
    assert!(
        (5..=20).contains(&p.sections.len()),
        "{} sections",
        p.sections.len()
    );
    check_plan(&p, cands, [10.0, 10.0], &opts);
}

#[test]
fn unreachable_target_stops_at_max_sections() {
    let cands = paper_candidates();
    let opts = PlanOptions::new(1.0, 2, 1_000_000, false, DEFAULT_MIN_FACTOR, true).unwrap();
    let p = run(cands, &opts);
    assert_eq!(p.reason, StopReason::MaxSections);
    assert_eq!(p.sections.len(), 2);
    assert_eq!(p.reached_at, None);
    assert!(p.coverage < 1.0);
    check_plan(&p, cands, [10.0, 10.0], &opts);
}

#[test]
fn max_iterations_stops_after_the_section_that_crosses_it() {
    let cands = paper_candidates();
    let opts = PlanOptions::new(1.0, 100, 2000, false, DEFAULT_MIN_FACTOR, true).unwrap();
    let p = run(cands, &opts);
    assert_eq!(p.reason, StopReason::MaxIterations);
    assert!(p.iterations >= 2000);
    let before_last = p.iterations - p.sections.last().unwrap().n;
    assert!(before_last < 2000);
    check_plan(&p, cands, [10.0, 10.0], &opts);
}

#[test]
fn candidates_exhausted_and_reuse() {
    let few = &paper_candidates()[..3];
    let opts = PlanOptions::new(1.0, 100, 1_000_000, false, DEFAULT_MIN_FACTOR, true).unwrap();
    let p = run(few, &opts);
    assert_eq!(p.reason, StopReason::CandidatesExhausted);
    assert_eq!(p.sections.len(), 3);
    let mut idx: Vec<usize> = p.sections.iter().map(|s| s.candidate).collect();
    idx.sort();
    assert_eq!(idx, vec![0, 1, 2]);
    check_plan(&p, few, [10.0, 10.0], &opts);

    let reuse = PlanOptions::new(1.0, 7, 1_000_000, true, DEFAULT_MIN_FACTOR, true).unwrap();
    let p = run(few, &reuse);
    assert_eq!(p.reason, StopReason::MaxSections);
    assert_eq!(p.sections.len(), 7);
    check_plan(&p, few, [10.0, 10.0], &reuse);
}

#[test]
fn trivial_target_is_reached_at_the_start() {
    let cands = paper_candidates();
    let opts = PlanOptions::new(0.0, 10, 1000, false, DEFAULT_MIN_FACTOR, true).unwrap();
    let p = run(cands, &opts);
    assert_eq!(p.reason, StopReason::TargetReached);
    assert_eq!(p.reached_at, Some(0));
    assert!(p.sections.is_empty());
    assert_eq!(p.path, vec![[10.0, 10.0]]);
    assert_eq!(p.iterations, 0);
}

#[test]
fn other_starts_and_walls() {
    let cands = paper_candidates();
    let opts = PlanOptions::new(0.6, 50, 100_000, false, DEFAULT_MIN_FACTOR, true).unwrap();
    for start in [[0.0, 0.0], [0.0, 20.0], [10.0, 0.0], [3.3, 17.1]] {
        let p = plan(
            &paper_workplace(),
            &Robot::default(),
            start,
            cands,
            &opts,
            &Control::new(),
        )
        .unwrap();
        assert_eq!(p.reason, StopReason::TargetReached, "start {start:?}");
        check_plan(&p, cands, start, &opts);
    }
    // On the far walls no candidate's mapped start has x == W, so every contraction collapses x
    // onto the wall (docs/conventions.md#contraction) and the plan stalls there (measured: 50
    // sections, 5 %); whatever it does, the invariants hold and it returns a result, never an
    // error.
    for start in [[20.0, 20.0], [20.0, 0.0]] {
        let p = plan(
            &paper_workplace(),
            &Robot::default(),
            start,
            cands,
            &opts,
            &Control::new(),
        )
        .unwrap();
        check_plan(&p, cands, start, &opts);
    }
}

#[test]
fn errors() {
    let ws = paper_workplace();
    let robot = Robot::default();
    let opts = PlanOptions::default();
    let e = plan(&ws, &robot, [10.0, 10.0], &[], &opts, &Control::new()).unwrap_err();
    assert_eq!(e, Error::EmptyCandidates);
    assert!(e.to_string().contains("empty"));
    let cands = &paper_candidates()[..12];
    for start in [
        [-0.5, 1.0],
        [1.0, 20.5],
        [f64::NAN, 1.0],
        [f64::INFINITY, 1.0],
    ] {
        let e = plan(&ws, &robot, start, cands, &opts, &Control::new()).unwrap_err();
        assert!(
            matches!(e, Error::InvalidParameter { name: "start", .. }),
            "{e:?}"
        );
    }
    let control = Control::new();
    control.cancel();
    assert_eq!(
        plan(&ws, &robot, [10.0, 10.0], cands, &opts, &control),
        Err(Error::Cancelled)
    );
    for (t, s, i) in [
        (1.5, 1, 1),
        (f64::NAN, 1, 1),
        (-0.1, 1, 1),
        (0.9, 0, 1),
        (0.9, 1, 0),
    ] {
        let e = PlanOptions::new(t, s, i, false, DEFAULT_MIN_FACTOR, true).unwrap_err();
        let name = match e {
            Error::InvalidParameter { name, .. } => name,
            other => panic!("{other:?}"),
        };
        let want = if !(0.0..=1.0).contains(&t) {
            "target"
        } else if s == 0 {
            "max_sections"
        } else {
            "max_iterations"
        };
        assert_eq!(name, want);
    }
}
