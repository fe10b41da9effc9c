//! The integrators (paper Eq. 7): convergence order on closed-form systems, the robot's 5-D
//! stepping, the exact operation order of Heun, and parameter validation.

use crate::common::log_log_slope;
use arnold_core::{Arnold, ArnoldState, Error, Flow, Heading, Integrator, Mode, Rhs, Robot};

/// Harmonic oscillator `x' = v`, `v' = -ω² x`: `x = cos ωt`, `v = -ω sin ωt` from (1, 0).
struct Oscillator {
    omega: f64,
}

impl Rhs<2> for Oscillator {
    fn eval(&self, s: &[f64; 2], out: &mut [f64; 2]) {
        out[0] = s[1];
        out[1] = -self.omega * self.omega * s[0];
    }
}

/// Nonlinear scalar `y' = -y²`: `y = y0 / (1 + y0 t)`.
struct Riccati;

impl Rhs<1> for Riccati {
    fn eval(&self, s: &[f64; 1], out: &mut [f64; 1]) {
        out[0] = -s[0] * s[0];
    }
}

/// Integrates `n` steps of size `t / n`.
fn solve<const D: usize, R: Rhs<D>>(
    m: Integrator,
    rhs: &R,
    s0: [f64; D],
    t: f64,
    n: usize,
) -> [f64; D] {
    let h = t / n as f64;
    let mut s = s0;
    for _ in 0..n {
        m.step(rhs, &mut s, h);
    }
    s
}

const STEPS: [usize; 4] = [20, 40, 80, 160];

/// Global errors at the final time `t` for each number of steps, and the fitted order.
fn fitted_order<const D: usize, R: Rhs<D>>(
    m: Integrator,
    rhs: &R,
    s0: [f64; D],
    t: f64,
    exact: [f64; D],
) -> f64 {
    let hs: Vec<f64> = STEPS.iter().map(|&n| t / n as f64).collect();
    let errs: Vec<f64> = STEPS
        .iter()
        .map(|&n| {
            let s = solve(m, rhs, s0, t, n);
            s.iter()
                .zip(&exact)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
        })
        .collect();
    for w in errs.windows(2) {
        assert!(w[1] < w[0], "{m:?}: error must fall with h: {errs:?}");
    }
    log_log_slope(&hs, &errs)
}

#[test]
fn order_on_harmonic_oscillator() {
    let omega: f64 = 1.7;
    let t = 2.0;
    let exact = [(omega * t).cos(), -omega * (omega * t).sin()];
    for m in [Integrator::Euler, Integrator::Heun, Integrator::Rk4] {
        let p = fitted_order(m, &Oscillator { omega }, [1.0, 0.0], t, exact);
        assert!(
            (p - m.order() as f64).abs() <= 0.3,
            "{m:?}: fitted order {p}, expected {}",
            m.order()
        );
    }
}

#[test]
fn order_on_nonlinear_scalar() {
    let t = 3.0;
    let y0 = 1.0;
    let exact = [y0 / (1.0 + y0 * t)];
    for m in [Integrator::Euler, Integrator::Heun, Integrator::Rk4] {
        let p = fitted_order(m, &Riccati, [y0], t, exact);
        assert!(
            (p - m.order() as f64).abs() <= 0.3,
            "{m:?}: fitted order {p}, expected {}",
            m.order()
        );
    }
}

/// A flow whose heading variable turns at a constant rate `w`: the robot then runs on a circle
/// with a closed-form position.
struct Spin {
    w: f64,
    axis: usize,
}

impl Flow for Spin {
    fn rhs(&self, _u: &[f64; 3]) -> [f64; 3] {
        let mut d = [0.0; 3];
        d[self.axis] = self.w;
        d
    }
    fn jacobian(&self, _u: &[f64; 3]) -> [[f64; 3]; 3] {
        [[0.0; 3]; 3]
    }
    fn name(&self) -> &'static str {
        "spin"
    }
}

/// Global position error of the robot on the circle, and the fitted order, for each heading.
#[test]
fn order_on_the_five_dimensional_robot() {
    let (w, v, theta0, t): (f64, f64, f64, f64) = (1.3, 1.5, 0.3, 2.0);
    let start = [2.0, 3.0];
    for heading in [Heading::X, Heading::Y, Heading::Z] {
        let axis = heading.index();
        let mut u0 = [0.0; 3];
        u0[axis] = theta0;
        let theta = theta0 + w * t;
        let exact = [
            start[0] + v / w * (theta.sin() - theta0.sin()),
            start[1] - v / w * (theta.cos() - theta0.cos()),
        ];
        for m in [Integrator::Euler, Integrator::Heun, Integrator::Rk4] {
            let mut hs = Vec::new();
            let mut errs = Vec::new();
            for &n in &STEPS {
                let robot = Robot::new(
                    Spin { w, axis },
                    heading,
                    v,
                    t / n as f64,
                    m,
                    ArnoldState::Explicit(u0),
                    Mode::Exact,
                )
                .unwrap();
                let end = *robot.trajectory(start, n).last().unwrap();
                // The heading itself has a constant derivative: every method integrates it exactly
                // up to rounding.
                let s = robot.states(start, n);
                assert!((s[n][axis] - theta).abs() < 1e-12);
                hs.push(robot.step);
                errs.push((end[0] - exact[0]).hypot(end[1] - exact[1]));
            }
            let p = log_log_slope(&hs, &errs);
            assert!(
                (p - m.order() as f64).abs() <= 0.3,
                "{heading:?} {m:?}: fitted order {p}, errors {errs:?}"
            );
        }
    }
}

/// Heun (docs/conventions.md#model) is `k1 = h f(s)`, `k2 = h f(s + k1)`, `s ← s + (k1 + k2)/2` on
/// the whole 5-D state, in this operation order (the NumPy reference depends on it bit for bit).
#[test]
fn heun_operation_order_is_bit_exact() {
    let robot = Robot {
        arnold_state: ArnoldState::Fixed,
        mode: Mode::Exact,
        ..Robot::default()
    };
    let (a, b, c, v, h) = (1.0f64, 0.5f64, 0.5f64, 1.0f64, 0.1f64);
    let f = |s: &[f64; 5]| -> [f64; 5] {
        [
            a * s[2].sin() + c * s[1].cos(),
            b * s[0].sin() + a * s[2].cos(),
            c * s[1].sin() + b * s[0].cos(),
            v * s[2].cos(),
            v * s[2].sin(),
        ]
    };
    let start = [10.0, 10.0];
    let got = robot.states(start, 200);
    let mut s = [4.0, 3.5, 0.0, 10.0, 10.0];
    assert_eq!(got[0], s);
    for row in &got[1..] {
        let f1 = f(&s);
        let k1 = f1.map(|d| h * d);
        let s1: [f64; 5] = std::array::from_fn(|i| s[i] + k1[i]);
        let f2 = f(&s1);
        for i in 0..5 {
            s[i] += (k1[i] + h * f2[i]) / 2.0;
        }
        for i in 0..5 {
            assert_eq!(row[i].to_bits(), s[i].to_bits(), "component {i}");
        }
    }
}

#[test]
fn trajectory_shape_and_seeding() {
    let robot = Robot::default();
    let start = [3.25, 7.5];
    let t = robot.trajectory(start, 50);
    assert_eq!(t.len(), 51);
    assert_eq!(t[0], start);
    // A longer run extends a shorter one exactly (the integration is deterministic).
    let longer = robot.trajectory(start, 80);
    assert_eq!(&longer[..51], &t[..]);
    let states = robot.states(start, 50);
    assert_eq!(states.len(), 51);
    for (s, p) in states.iter().zip(&t) {
        assert_eq!([s[3], s[4]], *p);
    }
    // trajectory_into clears its buffer first.
    let mut buf = vec![[9.0, 9.0]; 7];
    robot.trajectory_into(start, 50, &mut buf);
    assert_eq!(buf, t);
    // n = 0 is the start alone.
    assert_eq!(robot.trajectory(start, 0), vec![start]);

    assert_eq!(robot.initial_state(start), [3.25, 7.5, 0.0, 3.25, 7.5]);
    let fixed = Robot {
        arnold_state: ArnoldState::Fixed,
        ..Robot::default()
    };
    assert_eq!(fixed.initial_state(start), [4.0, 3.5, 0.0, 3.25, 7.5]);
    let explicit = Robot {
        arnold_state: ArnoldState::explicit([1.0, 2.0, 3.0]).unwrap(),
        ..Robot::default()
    };
    assert_eq!(explicit.initial_state(start), [1.0, 2.0, 3.0, 3.25, 7.5]);
}

/// The robot moves at speed v: every Heun step of the position has length close to v·h (exactly
/// v·h for Euler).
#[test]
fn robot_moves_at_its_speed() {
    for (m, tol) in [(Integrator::Euler, 1e-12), (Integrator::Heun, 5e-3)] {
        let robot = Robot {
            integrator: m,
            speed: 2.0,
            ..Robot::default()
        };
        let t = robot.trajectory([5.0, 5.0], 300);
        for w in t.windows(2) {
            let d = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
            assert!((d - 0.2).abs() <= tol * 0.2, "{m:?}: step length {d}");
        }
    }
}

/// The paper's robot through the validated constructor.
fn arnold_robot(speed: f64, step: f64) -> arnold_core::Result<Robot> {
    Robot::new(
        Arnold::default(),
        Heading::Z,
        speed,
        step,
        Integrator::Heun,
        ArnoldState::Start,
        Mode::Fast,
    )
}

#[test]
fn parameter_validation() {
    for v in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        for (name, r) in [
            ("speed", arnold_robot(v, 0.1)),
            ("step", arnold_robot(1.0, v)),
        ] {
            let e = r.unwrap_err();
            assert!(
                matches!(e, Error::InvalidParameter { name: n, .. } if n == name),
                "{e:?}"
            );
            assert!(e.to_string().contains(name), "{e}");
        }
    }
    assert_eq!(arnold_robot(1.0, 0.1).unwrap(), Robot::default());

    assert!(matches!(
        Arnold::new(1.0, f64::NAN, 0.5),
        Err(Error::InvalidParameter { name: "b", .. })
    ));
    assert_eq!(Arnold::new(1.0, 0.5, 0.5).unwrap(), Arnold::default());
    assert!(matches!(
        ArnoldState::explicit([0.0, 0.0, f64::INFINITY]),
        Err(Error::InvalidParameter {
            name: "arnold_state[2]",
            ..
        })
    ));

    for (s, m) in [
        ("heun", Integrator::Heun),
        ("rk4", Integrator::Rk4),
        ("euler", Integrator::Euler),
    ] {
        assert_eq!(Integrator::parse(s).unwrap(), m);
        assert_eq!(m.as_str(), s);
    }
    let e = Integrator::parse("rk2").unwrap_err();
    assert!(
        e.to_string().contains("integrator") && e.to_string().contains("rk2"),
        "{e}"
    );
    for (s, h) in [("x", Heading::X), ("y", Heading::Y), ("z", Heading::Z)] {
        assert_eq!(Heading::parse(s).unwrap(), h);
        assert_eq!(h.as_str(), s);
    }
    assert!(Heading::parse("theta").is_err());
    assert_eq!(Mode::parse("fast").unwrap(), Mode::Fast);
    assert_eq!(Mode::parse("exact").unwrap(), Mode::Exact);
    assert!(Mode::parse("quick").is_err());
}
