//! The mirror-mapping baseline (paper Figs. 15–16, docs/conventions.md#mirror-mapping).

use crate::common::{in_rect, paper_workplace};
use arnold_core::{
    mirror_mapping, ArnoldState, Error, Flow, Heading, Integrator, MirrorMode, Mode, Robot,
    Workplace,
};

fn fixed_robot() -> Robot {
    Robot {
        arnold_state: ArnoldState::Fixed,
        ..Robot::default()
    }
}

/// Independent triangle-wave fold of `v` into `[0, len]`.
fn fold(v: f64, len: f64) -> f64 {
    let period = 2.0 * len;
    let m = v - period * (v / period).floor();
    if m > len {
        period - m
    } else {
        m
    }
}

/// Whether `p` lies on the boundary of `[0, w] x [0, h]`.
fn on_boundary(p: [f64; 2], w: f64, h: f64) -> bool {
    in_rect(p, w, h) && (p[0] == 0.0 || p[0] == w || p[1] == 0.0 || p[1] == h)
}

fn check_run(run: &arnold_core::MirrorRun, w: f64, h: f64) {
    assert!(run.path.iter().all(|p| in_rect(*p, w, h)));
    assert_eq!(run.reflection_steps.len(), run.reflection_points.len());
    assert!(run.reflection_steps.windows(2).all(|s| s[0] <= s[1]));
    assert!(run
        .reflection_steps
        .iter()
        .all(|&i| i >= 1 && i < run.path.len()));
    for p in &run.reflection_points {
        assert!(
            on_boundary(*p, w, h),
            "reflection point {p:?} not on the boundary"
        );
    }
}

/// Position mode, fixed Arnold state, start (10, 10), until the 20th reflection (the paper's
/// Fig. 16a setting). The path itself is checked against an independent NumPy reference in
/// `tests/test_planner.py`; here, that `until_reflections` stops at the step of the 20th and
/// that a longer run without it shares that prefix.
#[test]
fn position_mode_twentieth_reflection() {
    let ws = paper_workplace();
    let run = mirror_mapping(
        &ws,
        &fixed_robot(),
        [10.0, 10.0],
        5000,
        MirrorMode::Position,
        Some(20),
    )
    .unwrap();
    check_run(&run, 20.0, 20.0);
    assert!(run.reflection_steps.len() >= 20);
    let n20 = run.reflection_steps[19];
    eprintln!(
        "position mode: 20th reflection at n = {n20}, coverage {}",
        ws.coverage(&run.path[..=n20])
    );
    // until_reflections stops the run at the step of the 20th reflection.
    assert_eq!(run.path.len() - 1, n20);
    let full = mirror_mapping(
        &ws,
        &fixed_robot(),
        [10.0, 10.0],
        5000,
        MirrorMode::Position,
        None,
    )
    .unwrap();
    assert_eq!(full.path[..=n20], run.path[..]);
    assert_eq!(full.reflection_steps[..20], run.reflection_steps[..20]);
}

#[test]
fn position_mode_hugs_the_wall() {
    let ws = paper_workplace();
    let run = mirror_mapping(
        &ws,
        &fixed_robot(),
        [10.0, 10.0],
        3000,
        MirrorMode::Position,
        None,
    )
    .unwrap();
    check_run(&run, 20.0, 20.0);
    assert_eq!(run.path.len(), 3001);
    let rate = run.reflection_steps.len() as f64 / 3000.0;
    let cov = ws.coverage(&run.path);
    eprintln!(
        "position mode, 3000 steps: {} reflections ({rate:.3} per step), coverage {cov}",
        run.reflection_steps.len()
    );
    // About 0.2 reflections per step (docs/conventions.md#mirror-mapping).
    assert!((0.1..=0.3).contains(&rate), "{rate} reflections per step");
}

/// Position mode mirrors the position only: each step is the raw step (the heading does not
/// depend on the position), then mirrored into Ω.
#[test]
fn position_mode_replays_the_raw_steps_in_mirrors() {
    let ws = Workplace::new(4.0, 3.0, 0.5).unwrap();
    let robot = Robot::default();
    let start = [2.0, 1.5];
    let n = 400;
    let raw = robot.trajectory(start, n);
    let run = mirror_mapping(&ws, &robot, start, n, MirrorMode::Position, None).unwrap();
    check_run(&run, 4.0, 3.0);
    let mirror = |mut v: f64, len: f64, count: &mut usize| {
        while !(0.0..=len).contains(&v) {
            v = if v < 0.0 { -v } else { 2.0 * len - v };
            *count += 1;
        }
        v
    };
    let mut p = start;
    let mut count = 0;
    for i in 1..=n {
        let d = [raw[i][0] - raw[i - 1][0], raw[i][1] - raw[i - 1][1]];
        p = [
            mirror(p[0] + d[0], 4.0, &mut count),
            mirror(p[1] + d[1], 3.0, &mut count),
        ];
        assert!(
            (p[0] - run.path[i][0]).abs() < 1e-9 && (p[1] - run.path[i][1]).abs() < 1e-9,
            "step {i}: {p:?} vs {:?}",
            run.path[i]
        );
    }
    assert_eq!(count, run.reflection_steps.len());
    assert!(count > 10, "test needs reflections: {count}");
}

/// Fold mode: the path is the raw path seen in the mirrors, one reflection per wall crossing.
#[test]
fn fold_mode_is_the_triangle_wave_of_the_raw_path() {
    let ws = Workplace::new(4.0, 3.0, 0.5).unwrap();
    let robot = Robot::default();
    let start = [2.0, 1.5];
    let n = 800;
    let raw = robot.trajectory(start, n);
    let run = mirror_mapping(&ws, &robot, start, n, MirrorMode::Fold, None).unwrap();
    check_run(&run, 4.0, 3.0);
    assert_eq!(run.path.len(), n + 1);
    for (i, (q, r)) in run.path.iter().zip(&raw).enumerate() {
        let want = [fold(r[0], 4.0), fold(r[1], 3.0)];
        assert!(
            (q[0] - want[0]).abs() < 1e-12 && (q[1] - want[1]).abs() < 1e-12,
            "step {i}: {q:?} vs {want:?}"
        );
    }
    let crossings: usize = raw
        .windows(2)
        .map(|w| {
            [(0, 4.0), (1, 3.0)]
                .iter()
                .map(|&(k, len): &(usize, f64)| {
                    ((w[1][k] / len).floor() - (w[0][k] / len).floor()).abs() as usize
                })
                .sum::<usize>()
        })
        .sum();
    assert_eq!(run.reflection_steps.len(), crossings);
    assert!(crossings > 10, "test needs reflections: {crossings}");
    // In the paper's 20 x 20 fold mode keeps the robot in Ω too.
    let big = mirror_mapping(
        &paper_workplace(),
        &fixed_robot(),
        [10.0, 10.0],
        2000,
        MirrorMode::Fold,
        None,
    )
    .unwrap();
    check_run(&big, 20.0, 20.0);
}

#[test]
fn until_reflections_stops_the_run() {
    let ws = Workplace::new(4.0, 3.0, 0.5).unwrap();
    let robot = Robot::default();
    for mode in [MirrorMode::Position, MirrorMode::Fold] {
        let full = mirror_mapping(&ws, &robot, [2.0, 1.5], 800, mode, None).unwrap();
        assert!(full.reflection_steps.len() > 12);
        for r in [1, 5, 12] {
            let run = mirror_mapping(&ws, &robot, [2.0, 1.5], 800, mode, Some(r)).unwrap();
            check_run(&run, 4.0, 3.0);
            assert!(run.reflection_steps.len() >= r);
            let last = *run.reflection_steps.last().unwrap();
            // Stops right at the step of the r-th reflection, and agrees with the full run.
            assert_eq!(run.reflection_steps[r - 1], last);
            assert_eq!(run.path.len() - 1, last);
            assert_eq!(&run.path[..], &full.path[..run.path.len()]);
        }
        let none = mirror_mapping(&ws, &robot, [2.0, 1.5], 800, mode, Some(0)).unwrap();
        assert_eq!(none.path, vec![[2.0, 1.5]]);
        // More reflections than the horizon holds: runs to n.
        let all = mirror_mapping(&ws, &robot, [2.0, 1.5], 800, mode, Some(1_000_000)).unwrap();
        assert_eq!(all, full);
    }
}

#[test]
fn errors_and_parsing() {
    let ws = paper_workplace();
    for start in [[-1.0, 1.0], [1.0, 21.0], [f64::NAN, 1.0]] {
        let e =
            mirror_mapping(&ws, &Robot::default(), start, 10, MirrorMode::Fold, None).unwrap_err();
        assert!(
            matches!(e, Error::InvalidParameter { name: "start", .. }),
            "{e:?}"
        );
    }
    let r = mirror_mapping(
        &ws,
        &Robot::default(),
        [1.0, 1.0],
        0,
        MirrorMode::Fold,
        None,
    )
    .unwrap();
    assert_eq!(r.path, vec![[1.0, 1.0]]);
    assert!(r.reflection_steps.is_empty());
    for m in [MirrorMode::Position, MirrorMode::Fold] {
        assert_eq!(MirrorMode::parse(m.as_str()).unwrap(), m);
    }
    assert!(MirrorMode::parse("bounce").is_err());
}

/// A flow at rest: the heading keeps its initial value and the robot runs in a straight line.
struct Still;

impl Flow for Still {
    fn rhs(&self, _u: &[f64; 3]) -> [f64; 3] {
        [0.0; 3]
    }
    fn jacobian(&self, _u: &[f64; 3]) -> [[f64; 3]; 3] {
        [[0.0; 3]; 3]
    }
    fn name(&self) -> &'static str {
        "still"
    }
}

/// A step that passes a corner crosses both walls; each reflection point must lie on the boundary
/// of Ω where the mirrored path meets it (the y wall first, then the x wall folded back).
#[test]
fn corner_step_reports_points_on_the_boundary() {
    let ws = Workplace::new(4.0, 3.0, 0.5).unwrap();
    let theta = std::f64::consts::FRAC_PI_4;
    let robot = Robot::new(
        Still,
        Heading::Z,
        1.0,
        0.1,
        Integrator::Heun,
        ArnoldState::Explicit([0.0, 0.0, theta]),
        Mode::Exact,
    )
    .unwrap();
    let start = [3.93, 2.94];
    let d = 0.1 * theta.cos();
    for mode in [MirrorMode::Position, MirrorMode::Fold] {
        let run = mirror_mapping(&ws, &robot, start, 1, mode, None).unwrap();
        check_run(&run, 4.0, 3.0);
        assert_eq!(run.reflection_steps, vec![1, 1], "{mode:?}");
        let want = [2.0 * 4.0 - (start[0] + d), 2.0 * 3.0 - (start[1] + d)];
        assert!(
            (run.path[1][0] - want[0]).abs() < 1e-12 && (run.path[1][1] - want[1]).abs() < 1e-12
        );
        // x wall met at t = 0.07 / d, where the raw y is past the y wall and folds back.
        let t = (4.0 - start[0]) / d;
        let y = 2.0 * 3.0 - (start[1] + t * d);
        let px = run.reflection_points[0];
        assert!(
            px[0] == 4.0 && (px[1] - y).abs() < 1e-12,
            "{mode:?}: {px:?}"
        );
        let ty = (3.0 - start[1]) / d;
        let py = run.reflection_points[1];
        assert!(
            py[1] == 3.0 && (py[0] - (start[0] + ty * d)).abs() < 1e-12,
            "{mode:?}: {py:?}"
        );
    }
}

/// A step longer than the workplace is mirrored repeatedly, one reflection per wall, each met in
/// order along the step.
#[test]
fn long_step_reflects_off_both_walls() {
    let ws = Workplace::new(0.05, 0.05, 0.01).unwrap();
    let robot = Robot::new(
        Still,
        Heading::Z,
        1.0,
        0.1,
        Integrator::Euler,
        ArnoldState::Explicit([0.0, 0.0, 0.0]),
        Mode::Exact,
    )
    .unwrap();
    for mode in [MirrorMode::Position, MirrorMode::Fold] {
        let run = mirror_mapping(&ws, &robot, [0.02, 0.01], 1, mode, None).unwrap();
        check_run(&run, 0.05, 0.05);
        assert_eq!(run.reflection_steps, vec![1, 1], "{mode:?}");
        assert!((run.path[1][0] - 0.02).abs() < 1e-12 && run.path[1][1] == 0.01);
        let [a, b] = [run.reflection_points[0], run.reflection_points[1]];
        assert!(
            a == [0.05, 0.01] && (b[0].abs() < 1e-12 && b[1] == 0.01),
            "{mode:?}: {a:?} {b:?}"
        );
    }
}
