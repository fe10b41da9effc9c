//! Candidate sets (paper Algorithm 1): determinism across thread counts, order, the recorded
//! values, the threshold, the fixed Arnold state (docs/conventions.md#seeding), and errors.

use crate::common::{bits, paper_workplace, same_bits, start_grid};
use arnold_core::candidates::{MAX_HORIZON, MAX_SEARCH_STEPS};
use arnold_core::{
    build_candidates, ArnoldState, Candidate, Control, Error, Heading, Robot, Search,
};

/// The 21 x 21 start grid on [0, 10]^2 (step 0.5) with the paper's horizons and threshold.
fn paper_search(threads: Option<usize>) -> Vec<Candidate> {
    let ws = paper_workplace();
    build_candidates(
        &Robot::default(),
        &ws,
        &start_grid(0.0, 10.0, 21),
        &Search::paper(),
        threads,
        &Control::new(),
    )
    .unwrap()
}

#[test]
fn one_thread_equals_two_threads_bit_for_bit() {
    let one = paper_search(Some(1));
    let two = paper_search(Some(2));
    assert!(
        !one.is_empty(),
        "the 0.40 threshold keeps some starts with arnold_state=start"
    );
    assert_eq!(one.len(), two.len());
    for (a, b) in one.iter().zip(&two) {
        assert_eq!(bits(a), bits(b));
    }
    // Also against a pool with more threads than cores, where blocks interleave differently.
    let five = paper_search(Some(5));
    assert!(one.iter().zip(&five).all(|(a, b)| bits(a) == bits(b)) && one.len() == five.len());
    let kept = one.len() / 12;
    eprintln!(
        "21x21 grid, threshold 0.40: {kept} of 441 starts kept, {} records",
        one.len()
    );
}

#[test]
fn records_match_the_map_of_each_horizon() {
    let ws = paper_workplace();
    let robot = Robot::default();
    let starts = start_grid(0.0, 10.0, 21);
    let search = Search::new(vec![100, 250, 400], 0.0).unwrap();
    let cands = build_candidates(&robot, &ws, &starts, &search, Some(2), &Control::new()).unwrap();
    // Threshold 0: every start, in start order, then horizons ascending.
    assert_eq!(cands.len(), starts.len() * 3);
    for (i, c) in cands.iter().enumerate() {
        let s = starts[i / 3];
        assert!(same_bits(c.start, s));
        assert_eq!(c.n, search.horizons[i % 3]);
        let m = ws.compress(&robot.trajectory(s, c.n));
        assert!(same_bits(c.mapped_start, m[0]), "record {i}");
        assert!(same_bits(c.mapped_end, m[c.n]), "record {i}");
        assert_eq!(
            c.coverage.to_bits(),
            ws.coverage(&m).to_bits(),
            "record {i}"
        );
    }
}

#[test]
fn paper_horizon_records_match_the_map() {
    let ws = paper_workplace();
    let robot = Robot::default();
    let cands = paper_search(None);
    let search = Search::paper();
    // The first kept starts, all their horizons.
    for (i, c) in cands.iter().take(36).enumerate() {
        assert_eq!(c.n, search.horizons[i % 12]);
        let m = ws.compress(&robot.trajectory(c.start, c.n));
        assert!(same_bits(c.mapped_start, m[0]));
        assert!(same_bits(c.mapped_end, m[c.n]));
        assert_eq!(c.coverage.to_bits(), ws.coverage(&m).to_bits());
        if i % 12 == 0 {
            assert!(c.coverage >= 0.40);
        }
    }
    // Starts appear in the order of the grid.
    let grid = start_grid(0.0, 10.0, 21);
    let pos: Vec<usize> = cands
        .iter()
        .step_by(12)
        .map(|c| grid.iter().position(|s| same_bits(*s, c.start)).unwrap())
        .collect();
    assert!(pos.windows(2).all(|w| w[0] < w[1]));
}

#[test]
fn threshold_keeps_a_start_iff_its_first_horizon_reaches_it() {
    let ws = paper_workplace();
    let robot = Robot::default();
    let starts = start_grid(0.0, 10.0, 11);
    let all = build_candidates(
        &robot,
        &ws,
        &starts,
        &Search::new(vec![300, 500], 0.0).unwrap(),
        None,
        &Control::new(),
    )
    .unwrap();
    assert_eq!(all.len(), 2 * starts.len());
    let first: Vec<f64> = all.iter().step_by(2).map(|c| c.coverage).collect();
    let mut sorted = first.clone();
    sorted.sort_by(f64::total_cmp);
    // Thresholds at an attained value (kept: ">="), just above it, and a median.
    let t_eq = sorted[sorted.len() / 2];
    for t in [t_eq, t_eq + 1e-9, sorted[0], *sorted.last().unwrap(), 1.0] {
        let kept = build_candidates(
            &robot,
            &ws,
            &starts,
            &Search::new(vec![300, 500], t).unwrap(),
            None,
            &Control::new(),
        )
        .unwrap();
        let want: Vec<&Candidate> = all
            .chunks(2)
            .filter(|pair| pair[0].coverage >= t)
            .flatten()
            .collect();
        assert_eq!(kept.len(), want.len(), "threshold {t}");
        for (a, b) in kept.iter().zip(want) {
            assert_eq!(bits(a), bits(b));
        }
    }
    // The second horizon's coverage does not matter for the threshold.
    assert!(all.chunks(2).any(|p| p[1].coverage != p[0].coverage));
}

/// With `arnold_state = fixed` every start is a translation of one base trajectory, the Map
/// erases the translation, so every start has the base trajectory's coverage; at n = 800 on
/// 20 x 20 that is below 40 % for every heading, so the paper's threshold keeps nothing.
#[test]
fn fixed_arnold_state_gives_one_coverage_for_every_start() {
    let ws = paper_workplace();
    let starts = start_grid(0.0, 10.0, 5);
    for heading in [Heading::Z, Heading::X, Heading::Y] {
        let robot = Robot {
            heading,
            arnold_state: ArnoldState::Fixed,
            ..Robot::default()
        };
        let base = robot.trajectory([0.0, 0.0], 800);
        for &s in &starts {
            let t = robot.trajectory(s, 800);
            assert!(t.iter().zip(&base).all(
                |(p, q)| (p[0] - s[0] - q[0]).abs() < 1e-9 && (p[1] - s[1] - q[1]).abs() < 1e-9
            ));
        }
        let base_cov = ws.coverage(&ws.compress(&base));
        let cands = build_candidates(
            &robot,
            &ws,
            &starts,
            &Search::new(vec![800], 0.0).unwrap(),
            Some(2),
            &Control::new(),
        )
        .unwrap();
        assert_eq!(cands.len(), starts.len());
        eprintln!("fixed, heading {heading:?}: coverage {base_cov}");
        for c in &cands {
            assert_eq!(
                c.coverage, base_cov,
                "heading {heading:?}, start {:?}",
                c.start
            );
            assert!((c.mapped_start[0] - cands[0].mapped_start[0]).abs() < 1e-9);
            assert!((c.mapped_start[1] - cands[0].mapped_start[1]).abs() < 1e-9);
        }
        // So the paper's 40 % threshold keeps all or nothing; here, nothing.
        assert!(base_cov < 0.40, "heading {heading:?}: {base_cov}");
        let none = build_candidates(
            &robot,
            &ws,
            &starts,
            &Search::new(vec![800], 0.40).unwrap(),
            Some(2),
            &Control::new(),
        )
        .unwrap();
        assert!(none.is_empty());
    }
}

#[test]
fn search_validation() {
    let bad: [(Vec<usize>, f64); 8] = [
        (vec![], 0.4),
        (vec![0, 10], 0.4),
        (vec![10, 10], 0.4),
        (vec![20, 10], 0.4),
        (vec![10], -0.1),
        (vec![10], 1.1),
        (vec![10], f64::NAN),
        (vec![10], f64::INFINITY),
    ];
    for (h, t) in bad {
        let e = Search::new(h.clone(), t).unwrap_err();
        let name = match e {
            Error::InvalidParameter { name, .. } => name,
            ref other => panic!("{h:?}, {t}: {other:?}"),
        };
        let want = if h.len() == 1 {
            "threshold"
        } else {
            "horizons"
        };
        assert_eq!(name, want, "{h:?}, {t}");
        assert!(e.to_string().contains(want));
    }
    let s = Search::new(vec![1, 5, 9], 0.0).unwrap();
    assert_eq!(s.n_max(), 9);
    assert!(Search::new(vec![1], 1.0).is_ok());
    let p = Search::paper();
    assert_eq!(p.horizons.len(), 12);
    assert_eq!((p.horizons[0], p.n_max(), p.threshold), (800, 1900, 0.40));
    assert_eq!(Search::new(p.horizons.clone(), 0.40).unwrap(), p);
}

#[test]
fn build_errors_cancel_and_progress() {
    let ws = paper_workplace();
    let robot = Robot::default();
    let search = Search::new(vec![50], 0.0).unwrap();
    let starts = start_grid(0.0, 10.0, 6);

    let control = Control::new();
    control.cancel();
    let r = build_candidates(&robot, &ws, &starts, &search, Some(2), &control);
    assert_eq!(r, Err(Error::Cancelled));

    let control = Control::new();
    let r = build_candidates(&robot, &ws, &starts, &search, Some(1), &control).unwrap();
    assert_eq!(r.len(), 36);
    assert_eq!(control.progress(), (36, 36));

    let mut bad = starts.clone();
    bad[7] = [f64::NAN, 1.0];
    let e = build_candidates(&robot, &ws, &bad, &search, None, &Control::new()).unwrap_err();
    assert!(
        matches!(e, Error::InvalidParameter { name: "starts", .. }),
        "{e:?}"
    );
    assert!(e.to_string().contains("row 7"), "{e}");

    let e = build_candidates(&robot, &ws, &starts, &search, Some(0), &Control::new()).unwrap_err();
    assert!(
        matches!(
            e,
            Error::InvalidParameter {
                name: "threads",
                ..
            }
        ),
        "{e:?}"
    );

    // The longest horizon is bounded, and so is the work starts x horizon.
    let e = Search::new(vec![MAX_HORIZON + 1], 0.0).unwrap_err();
    assert!(matches!(e, Error::TooLarge { .. }), "{e:?}");
    let huge = Search::new(vec![MAX_HORIZON], 0.0).unwrap();
    let many = vec![[1.0, 1.0]; (MAX_SEARCH_STEPS / MAX_HORIZON as u128) as usize + 1];
    let e = build_candidates(&robot, &ws, &many, &huge, None, &Control::new()).unwrap_err();
    assert!(matches!(e, Error::TooLarge { .. }), "{e:?}");

    let empty = build_candidates(&robot, &ws, &[], &search, None, &Control::new()).unwrap();
    assert!(empty.is_empty());
}
