//! Fast mode: accuracy of the polynomial sincos, bit-identity across SIMD paths, lanes, blocks and
//! thread counts, consistency of the fused search with single trajectories, and agreement with
//! exact mode.

use std::sync::Mutex;

use crate::common::bits;
use arnold_core::fast::{self, Kernel, Path};
use arnold_core::{
    build_candidates, plan, Arnold, ArnoldState, Bounds, Candidate, Control, Error, Flow, Heading,
    Integrator, Mode, PlanOptions, Robot, Search, Workplace,
};

/// Serialises the tests that force a SIMD path (a process-global setting).
static FORCED: Mutex<()> = Mutex::new(());

/// Runs `f` with `path` forced, restoring the default afterwards.
fn forced<T>(path: Path, f: impl FnOnce() -> T) -> T {
    let _guard = FORCED.lock().unwrap_or_else(|e| e.into_inner());
    fast::set_forced_path(Some(path)).unwrap();
    let out = f();
    fast::set_forced_path(None).unwrap();
    out
}

/// xorshift64*, uniform in [0, 1).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545F4914F6CDD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn fast_robot() -> Robot {
    Robot {
        mode: Mode::Fast,
        ..Robot::default()
    }
}

fn grid_starts(step: f64, count: usize) -> Vec<[f64; 2]> {
    (0..count)
        .flat_map(|i| (0..count).map(move |j| [i as f64 * step, j as f64 * step]))
        .collect()
}

fn all_bits(cs: &[Candidate]) -> Vec<[u64; 12]> {
    cs.iter().map(bits).collect()
}

/// Every robot variant fast mode supports.
fn variants() -> Vec<Robot> {
    let mut out = Vec::new();
    for integrator in [Integrator::Heun, Integrator::Rk4, Integrator::Euler] {
        for heading in [Heading::X, Heading::Y, Heading::Z] {
            for arnold_state in [
                ArnoldState::Start,
                ArnoldState::Fixed,
                ArnoldState::Explicit([0.3, -1.2, 2.5]),
            ] {
                out.push(Robot {
                    heading,
                    integrator,
                    arnold_state,
                    mode: Mode::Fast,
                    ..Robot::default()
                });
            }
        }
    }
    out.push(Robot {
        flow: Arnold::new(0.7, 1.3, -0.4).unwrap(),
        speed: 2.5,
        step: 0.05,
        mode: Mode::Fast,
        ..Robot::default()
    });
    out
}

#[test]
fn sincos_max_error_against_std() {
    let mut rng = Rng(7);
    let mut x: Vec<f64> = (0..2_000_000).map(|_| (rng.next() - 0.5) * 20.0).collect();
    x.extend((0..1_000_000).map(|_| (rng.next() - 0.5) * 2e6));
    x.extend((0..100_000).map(|_| (rng.next() - 0.5) * 2e9));
    x.extend((0..200_000).map(|i| (i as f64 - 1e5) * std::f64::consts::FRAC_PI_4));
    x.extend((0..200_000).map(|_| (rng.next() - 0.5) * 1e-3));
    let (mut s, mut c) = (vec![0.0; x.len()], vec![0.0; x.len()]);
    for path in fast::supported_paths() {
        fast::sincos_slice_on(path, &x, &mut s, &mut c);
        let mut abs: f64 = 0.0;
        let mut rel: f64 = 0.0;
        for i in 0..x.len() {
            let (es, ec) = ((s[i] - x[i].sin()).abs(), (c[i] - x[i].cos()).abs());
            abs = abs.max(es).max(ec);
            if x[i].abs() < 1e-3 {
                rel = rel.max(es / x[i].sin().abs().max(f64::MIN_POSITIVE));
            }
        }
        // About one ulp of values below 1; measured: 1.11e-16 absolute.
        assert!(abs <= 1.2e-16, "{path}: max |error| {abs:e}");
        assert!(rel <= 2.3e-16, "{path}: max relative error near 0 {rel:e}");
    }
}

#[test]
fn sincos_is_bit_identical_on_every_path() {
    let mut rng = Rng(11);
    let x: Vec<f64> = (0..100_003)
        .map(|i| (rng.next() - 0.5) * 10f64.powi(i % 9 - 2))
        .collect();
    let reference = {
        let (mut s, mut c) = (vec![0.0; x.len()], vec![0.0; x.len()]);
        fast::sincos_slice_on(Path::Scalar, &x, &mut s, &mut c);
        (s, c)
    };
    for path in fast::supported_paths() {
        let (mut s, mut c) = (vec![0.0; x.len()], vec![0.0; x.len()]);
        fast::sincos_slice_on(path, &x, &mut s, &mut c);
        assert!(s
            .iter()
            .zip(&reference.0)
            .all(|(a, b)| a.to_bits() == b.to_bits()));
        assert!(c
            .iter()
            .zip(&reference.1)
            .all(|(a, b)| a.to_bits() == b.to_bits()));
    }
}

#[test]
fn trajectories_are_bit_identical_on_every_path_lane_and_block() {
    let starts: Vec<[f64; 2]> = (0..16)
        .map(|i| [0.37 * i as f64, 9.1 - 0.53 * i as f64])
        .collect();
    let n = 300;
    for robot in variants() {
        let k = Kernel::of(&robot).unwrap();
        let mut reference = Vec::new();
        k.trajectory_into_on(Path::Scalar, starts[5], n, &mut reference);
        assert_eq!(reference.len(), n + 1);
        for path in fast::supported_paths() {
            // Alone.
            let mut t = Vec::new();
            k.trajectory_into_on(path, starts[5], n, &mut t);
            assert_eq!(t, reference, "{path} {robot:?}");
            // Through the robot (forced path), states and advance.
            let (traj, states) = forced(path, || {
                (robot.trajectory(starts[5], n), robot.states(starts[5], n))
            });
            assert_eq!(traj, reference);
            let mut s = robot.initial_state(starts[5]);
            for (i, row) in states.iter().enumerate() {
                assert_eq!(*row, s, "step {i}");
                assert_eq!([row[3], row[4]], reference[i]);
                k.advance_on(path, &mut s);
            }
            // As a lane of blocks, at several positions and with other neighbours.
            let (mut xs, mut ys) = (Vec::new(), Vec::new());
            for (block, lane) in [(&starts[..], 5), (&starts[5..6], 0), (&starts[2..9], 3)] {
                let stride = k.block_into_on(path, block, n, &mut xs, &mut ys).unwrap();
                for (i, p) in reference.iter().enumerate() {
                    assert_eq!([xs[lane * stride + i], ys[lane * stride + i]], *p);
                }
            }
        }
    }
}

#[test]
fn fast_and_exact_agree_at_short_horizons() {
    for robot in variants() {
        let exact = Robot {
            mode: Mode::Exact,
            ..robot.clone()
        };
        for start in [[0.0, 0.0], [3.3, 7.1], [10.0, 4.2]] {
            let (a, b) = (exact.states(start, 100), robot.states(start, 100));
            let worst = a
                .iter()
                .zip(&b)
                .flat_map(|(p, q)| {
                    p.iter()
                        .zip(q)
                        .map(|(u, v)| (u - v).abs() / u.abs().max(1.0))
                })
                .fold(0.0, f64::max);
            assert!(worst < 1e-12, "{robot:?} from {start:?}: {worst:e}");
            assert_ne!(a, b, "fast mode must not silently be exact");
        }
    }
}

#[test]
fn fast_mode_of_other_flows_is_exact() {
    /// The Arnold flow under another name: no fast kernel.
    #[derive(Debug, Clone, PartialEq)]
    struct Other(Arnold);
    impl Flow for Other {
        fn rhs(&self, u: &[f64; 3]) -> [f64; 3] {
            self.0.rhs(u)
        }
        fn jacobian(&self, u: &[f64; 3]) -> [[f64; 3]; 3] {
            self.0.jacobian(u)
        }
        fn name(&self) -> &'static str {
            "other"
        }
    }
    let exact = Robot {
        mode: Mode::Exact,
        ..Robot::default()
    };
    let other = Robot {
        flow: Other(Arnold::default()),
        heading: exact.heading,
        speed: exact.speed,
        step: exact.step,
        integrator: exact.integrator,
        arnold_state: exact.arnold_state,
        mode: Mode::Fast,
    };
    assert!(other.fast_kernel().is_none());
    assert_eq!(
        other.trajectory([1.0, 2.0], 500),
        exact.trajectory([1.0, 2.0], 500)
    );
    let ws = Workplace::new(20.0, 20.0, 1.0).unwrap();
    let search = Search::new(vec![100, 200], 0.1).unwrap();
    let starts = grid_starts(0.7, 5);
    let c = Control::new();
    assert_eq!(
        build_candidates(&other, &ws, &starts, &search, Some(1), &c).unwrap(),
        build_candidates(&exact, &ws, &starts, &search, Some(1), &c).unwrap()
    );
}

/// A small Algorithm 1: 100 starts, paper horizons scaled down.
fn small_search() -> (Workplace, Vec<[f64; 2]>, Search) {
    (
        Workplace::new(20.0, 20.0, 1.0).unwrap(),
        grid_starts(1.0, 10),
        Search::new(vec![200, 250, 300, 301, 400], 0.3).unwrap(),
    )
}

#[test]
fn search_is_bit_identical_on_every_path_and_thread_count() {
    let (ws, starts, search) = small_search();
    let c = Control::new();
    let mut reference: Option<Vec<[u64; 12]>> = None;
    for robot in [
        fast_robot(),
        variants().swap_remove(12),
        variants().swap_remove(27),
    ] {
        reference = None;
        for path in fast::supported_paths() {
            for threads in [1, 2, 3] {
                let got = forced(path, || {
                    build_candidates(&robot, &ws, &starts, &search, Some(threads), &c).unwrap()
                });
                let got = all_bits(&got);
                match &reference {
                    None => reference = Some(got),
                    Some(r) => assert_eq!(&got, r, "{path}, {threads} threads"),
                }
            }
        }
    }
    assert!(!reference.unwrap().is_empty());
}

#[test]
fn fast_one_thread_equals_two_threads() {
    let (ws, starts, search) = small_search();
    let robot = fast_robot();
    let c = Control::new();
    let one = build_candidates(&robot, &ws, &starts, &search, Some(1), &c).unwrap();
    let two = build_candidates(&robot, &ws, &starts, &search, Some(2), &c).unwrap();
    assert!(!one.is_empty());
    assert_eq!(all_bits(&one), all_bits(&two));
}

/// Every record of a fast search equals the Map and coverage of the fast single trajectory.
fn check_against_single(robot: &Robot, ws: &Workplace, starts: &[[f64; 2]], search: &Search) {
    let cands = build_candidates(robot, ws, starts, search, None, &Control::new()).unwrap();
    assert!(!cands.is_empty());
    let mut expected = Vec::new();
    for &s in starts {
        let traj = robot.trajectory(s, search.n_max());
        let first = ws.coverage(&ws.compress(&traj[..=search.horizons[0]]));
        if first < search.threshold {
            continue;
        }
        for &n in &search.horizons {
            let mapped = ws.compress(&traj[..=n]);
            expected.push(Candidate {
                start: s,
                n,
                mapped_start: mapped[0],
                mapped_end: mapped[n],
                coverage: ws.coverage(&mapped),
                raw_bounds: Some(Bounds::of(&traj[..=n])),
            });
        }
    }
    assert_eq!(all_bits(&cands), all_bits(&expected));
}

#[test]
fn search_records_equal_the_single_fast_trajectories() {
    let (ws, starts, search) = small_search();
    check_against_single(&fast_robot(), &ws, &starts, &search);
    let everything = Search::new(search.horizons.clone(), 0.0).unwrap();
    for robot in variants() {
        check_against_single(&robot, &ws, &starts[..20], &everything);
    }
    // Partial cells, another workplace, the paper's threshold.
    let ws = Workplace::new(13.5, 7.0, 0.6).unwrap();
    check_against_single(
        &fast_robot(),
        &ws,
        &grid_starts(0.37, 9),
        &Search::new(vec![150, 500], 0.2).unwrap(),
    );
    // Over the fused code's grid limit: the reference code scores the fast trajectories.
    let ws = Workplace::new(200.0, 100.0, 1.0).unwrap();
    check_against_single(
        &fast_robot(),
        &ws,
        &grid_starts(1.3, 4),
        &Search::new(vec![100, 300], 0.0).unwrap(),
    );
}

#[test]
fn degenerate_robots_defer_to_the_reference_and_non_finite_ones_fail() {
    let ws = Workplace::new(20.0, 20.0, 1.0).unwrap();
    let search = Search::new(vec![50, 60], 0.0).unwrap();
    let starts = grid_starts(0.9, 4);
    // B = C = 0 with heading z: z stays 0, so yr never moves (degenerate y axis).
    let flat = Robot {
        flow: Arnold::new(1.0, 0.0, 0.0).unwrap(),
        mode: Mode::Fast,
        ..Robot::default()
    };
    check_against_single(&flat, &ws, &starts, &search);
    // Robots whose states must overflow: huge coefficients with a long step (h f(u) is
    // 10 * 1e308 = inf in the first stage, so x is inf, sin x NaN, and the heading and position
    // follow within two steps), and a huge speed (h v = 1e309 = inf moves the position to inf
    // or NaN at the first step). The search fails with the step at which the first start's
    // position stops being finite, in either mode and on every thread count.
    let wild_robots = [
        Robot {
            flow: Arnold::new(1e308, 1e308, 1e308).unwrap(),
            step: 10.0,
            ..Robot::default()
        },
        Robot {
            speed: 1e308,
            step: 10.0,
            ..Robot::default()
        },
    ];
    for (mode, base) in [Mode::Fast, Mode::Exact]
        .into_iter()
        .flat_map(|m| wild_robots.iter().map(move |r| (m, r)))
    {
        let wild = Robot {
            mode,
            ..base.clone()
        };
        let traj = wild.trajectory(starts[0], 60);
        let bad = traj
            .iter()
            .position(|p| !(p[0].is_finite() && p[1].is_finite()))
            .expect("overflows");
        for threads in [Some(1), Some(2)] {
            let got = build_candidates(&wild, &ws, &starts, &search, threads, &Control::new());
            assert_eq!(got, Err(Error::NonFinite { step: bad }), "{mode:?}");
        }
    }
}

#[test]
fn planner_regenerates_fast_candidates_exactly() {
    let ws = Workplace::new(20.0, 20.0, 1.0).unwrap();
    let robot = fast_robot();
    let search = Search::new(vec![400, 600, 800], 0.35).unwrap();
    let cands = build_candidates(
        &robot,
        &ws,
        &grid_starts(0.5, 21),
        &search,
        None,
        &Control::new(),
    )
    .unwrap();
    let opts = PlanOptions {
        target: 0.8,
        ..PlanOptions::default()
    };
    let p = plan(&ws, &robot, [10.0, 10.0], &cands, &opts, &Control::new()).unwrap();
    assert!(!p.sections.is_empty());
    for s in &p.sections {
        let c = &cands[s.candidate];
        assert_eq!((s.start, s.n), (c.start, c.n));
        assert_eq!(
            s.mapped_start.map(f64::to_bits),
            c.mapped_start.map(f64::to_bits)
        );
    }
}

/// The fraction of (start, horizon) coverage values that differ between fast and exact mode
/// (threshold 0, so every start is scored at every horizon).
fn changed_fraction(starts: &[[f64; 2]], horizons: Vec<usize>) -> (usize, usize) {
    let ws = Workplace::new(20.0, 20.0, 1.0).unwrap();
    let search = Search::new(horizons, 0.0).unwrap();
    let c = Control::new();
    let exact_robot = Robot {
        mode: Mode::Exact,
        ..Robot::default()
    };
    let exact = build_candidates(&exact_robot, &ws, starts, &search, None, &c).unwrap();
    let fast = build_candidates(&fast_robot(), &ws, starts, &search, None, &c).unwrap();
    assert_eq!(exact.len(), starts.len() * search.horizons.len());
    assert_eq!(exact.len(), fast.len());
    let changed = exact
        .iter()
        .zip(&fast)
        .filter(|(e, f)| {
            assert_eq!((e.start, e.n), (f.start, f.n));
            e.coverage != f.coverage
        })
        .count();
    (changed, exact.len())
}

#[test]
fn fast_changes_few_coverages_small() {
    // 441 starts on [0, 10]² step 0.5, the paper's horizons.
    let starts = grid_starts(0.5, 21);
    let (changed, total) = changed_fraction(&starts, (800..=1900).step_by(100).collect());
    eprintln!("fast vs exact: {changed} of {total} coverage values changed");
    assert!(
        changed * 200 <= total,
        "{changed} of {total} coverages changed"
    );
}

/// The paper's Algorithm 1 in full (10,201 starts, both modes): the README's claim that fast mode
/// changes at most 0.5 % of the paper's coverages. A few seconds in the release test run
/// (`cargo test --release`); a debug build skips it (minutes there) unless given `--ignored`.
#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "the full paper search; runs in release builds"
)]
fn fast_changes_few_coverages_paper() {
    let starts: Vec<[f64; 2]> = (0..=100)
        .flat_map(|i| (0..=100).map(move |j| [i as f64 * 0.1, j as f64 * 0.1]))
        .collect();
    let (changed, total) = changed_fraction(&starts, (800..=1900).step_by(100).collect());
    eprintln!(
        "fast vs exact: {changed} of {total} coverage values changed ({:.3} %)",
        100.0 * changed as f64 / total as f64
    );
    assert!(changed * 200 <= total);
}

#[test]
fn forcing_a_path_is_checked() {
    let _guard = FORCED.lock().unwrap_or_else(|e| e.into_inner());
    for p in Path::ALL {
        assert_eq!(fast::set_forced_path(Some(p)).is_ok(), p.is_supported());
        if p.is_supported() {
            assert_eq!(fast::active_path(), p);
        }
    }
    fast::set_forced_path(None).unwrap();
    assert_eq!(fast::forced_path(), None);
    assert!(fast::supported_paths().contains(&Path::Scalar));
    assert!(fast::detected_path().is_supported());
}

/// Every record of the paper's full fast search equals the Map and coverage of its fast single
/// trajectory. Runs in the release test run; a debug build skips it unless given `--ignored`.
#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "the full paper search; runs in release builds"
)]
fn search_records_equal_the_single_fast_trajectories_paper() {
    let starts: Vec<[f64; 2]> = (0..=100)
        .flat_map(|i| (0..=100).map(move |j| [i as f64 * 0.1, j as f64 * 0.1]))
        .collect();
    let ws = Workplace::new(20.0, 20.0, 1.0).unwrap();
    check_against_single(&fast_robot(), &ws, &starts, &Search::paper());
}

#[test]
fn sincos_is_accurate_for_every_finite_argument() {
    // Arguments from every exponent (random bit patterns of finite doubles), subnormals, signed
    // zeros, and neighbours of multiples of pi/2 near and far beyond the polynomial's range.
    let mut rng = Rng(2019);
    let mut x: Vec<f64> = (0..400_000)
        .map(|_| {
            let bits =
                ((rng.next() * 2f64.powi(32)) as u64) << 32 | (rng.next() * 2f64.powi(32)) as u64;
            f64::from_bits(bits)
        })
        .filter(|v| v.is_finite())
        .collect();
    x.extend([
        0.0,
        -0.0,
        5e-324,
        -5e-324,
        2.2e-308,
        f64::MAX,
        -f64::MAX,
        1e9,
        -1e9,
    ]);
    x.extend([1e9 + 1.0, 3e15, 1e16, 1e18, 1e22, 1e300]);
    for k in [1.0, 3.0, 1e3, 1e6, 6.3e8, 1e12, 1e15, 1e20] {
        let m = (k * std::f64::consts::FRAC_PI_2).round() / std::f64::consts::FRAC_PI_2;
        let c = m * std::f64::consts::FRAC_PI_2;
        let mut v = c;
        for _ in 0..20 {
            x.extend([v, -v]);
            v = f64::from_bits(v.to_bits() + 1);
        }
    }
    let (mut s, mut c) = (vec![0.0; x.len()], vec![0.0; x.len()]);
    for path in fast::supported_paths() {
        fast::sincos_slice_on(path, &x, &mut s, &mut c);
        for i in 0..x.len() {
            let (es, ec) = (x[i].sin(), x[i].cos());
            if x[i].abs() <= 1e9 {
                // About one ulp of values below 1 (the polynomial's range).
                assert!((s[i] - es).abs() <= 1.2e-16, "{path}: sin({:e})", x[i]);
                assert!((c[i] - ec).abs() <= 1.2e-16, "{path}: cos({:e})", x[i]);
                // And std's sign (near multiples of pi/2 the error bound alone allows a flip).
                assert_eq!(
                    s[i].is_sign_negative(),
                    es.is_sign_negative(),
                    "{path}: sign of sin({:e})",
                    x[i]
                );
            } else {
                // Beyond it, std's values exactly.
                assert_eq!(s[i].to_bits(), es.to_bits(), "{path}: sin({:e})", x[i]);
                assert_eq!(c[i].to_bits(), ec.to_bits(), "{path}: cos({:e})", x[i]);
            }
            // Odd and even: sin keeps the sign of a zero (sin(-0) = -0) and tiny arguments.
            if x[i].abs() < 1e-8 {
                assert_eq!(s[i], x[i], "{path}: sin({:e})", x[i]);
                assert_eq!(s[i].is_sign_negative(), x[i].is_sign_negative());
                assert_eq!(c[i], 1.0);
            }
        }
    }
    let (mut s, mut c) = ([0.0; 3], [0.0; 3]);
    fast::sincos_slice(
        &[f64::INFINITY, f64::NEG_INFINITY, f64::NAN],
        &mut s,
        &mut c,
    );
    assert!(s.iter().chain(&c).all(|v| v.is_nan()));
}

#[test]
fn huge_flow_states_use_std_trig_in_every_lane_and_block_alike() {
    // Lanes beyond the polynomial's range switch to std sin/cos; each lane keeps the bits it has
    // alone, whatever shares its block.
    let robot = fast_robot();
    let k = Kernel::of(&robot).unwrap();
    let starts: Vec<[f64; 2]> = (0..16)
        .map(|i| match i % 4 {
            0 => [1e18, 0.5 + i as f64],
            1 => [-3e15, 7.0],
            2 => [1e9 - 3.0 * i as f64, 1.0],
            _ => [1.0 + i as f64, 2.0],
        })
        .collect();
    let n = 300;
    for path in fast::supported_paths() {
        let (mut xs, mut ys) = (Vec::new(), Vec::new());
        let stride = k.block_into_on(path, &starts, n, &mut xs, &mut ys).unwrap();
        for (l, &s) in starts.iter().enumerate() {
            let mut alone = Vec::new();
            k.trajectory_into_on(Path::Scalar, s, n, &mut alone);
            for (i, p) in alone.iter().enumerate() {
                assert_eq!(
                    xs[l * stride + i].to_bits(),
                    p[0].to_bits(),
                    "{path} lane {l}"
                );
                assert_eq!(
                    ys[l * stride + i].to_bits(),
                    p[1].to_bits(),
                    "{path} lane {l}"
                );
            }
            // Every step moves the robot at most v h, up to the rounding of the stored positions:
            // a coordinate of magnitude m is kept to half an ulp of m (1.2e-7 / 2 at 1e9), so the
            // bound on each displacement component grows by the ulps of both ends.
            let ulp = |v: f64| f64::from_bits(v.abs().to_bits() + 1) - v.abs();
            for w in alone.windows(2) {
                let d = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
                let slack = (ulp(w[0][0]) + ulp(w[1][0])).hypot(ulp(w[0][1]) + ulp(w[1][1]));
                assert!(
                    d <= robot.speed * robot.step * (1.0 + 1e-12) + slack,
                    "lane {l}: {d}"
                );
            }
        }
    }
}
