//! The flows beyond the Arnold flow: Jacobians against finite differences, the integrators'
//! order on the robot over each flow, Lyapunov spectra against the literature and against the
//! exact invariant Σλ = ⟨div f⟩, bounded seeding, and thread-count independence.

use arnold_core::flows::{Chen, Chua, Lorenz, Lu, Rossler, Scaled, Sprott};
use arnold_core::{
    build_candidates, lyapunov_exponents, Arnold, ArnoldState, Control, Error, Flow, Integrator,
    LyapunovOptions, Mode, Robot, Search, Workplace,
};

use std::sync::Arc;

use crate::common::{bits, log_log_slope, start_grid};

/// Every shipped flow at its standard chaotic parameters.
fn all_flows() -> Vec<Arc<dyn Flow>> {
    vec![
        Arc::new(Arnold::default()),
        Arc::new(Lorenz::default()),
        Arc::new(Chen::default()),
        Arc::new(Lu::default()),
        Arc::new(Rossler::default()),
        Arc::new(Chua::double_scroll()),
        Arc::new(Chua::cubic()),
        Arc::new(Sprott::B),
        Arc::new(Sprott::C),
    ]
}

/// The robot over `flow` at its default heading and time scale, exact mode.
fn robot<F: Flow + Clone>(flow: &F, integrator: Integrator, step: f64) -> Robot<Scaled<F>> {
    Robot::new(
        Scaled::new(flow.clone(), flow.default_time_scale()).unwrap(),
        flow.default_heading(),
        1.0,
        step,
        integrator,
        ArnoldState::Start,
        Mode::Exact,
    )
    .unwrap()
}

fn trace(j: &[[f64; 3]; 3]) -> f64 {
    j[0][0] + j[1][1] + j[2][2]
}

#[test]
fn jacobians_match_central_differences() {
    // Points off the piecewise-linear diode's breakpoints |x| = 1.
    let points = [
        [0.3, -0.7, 0.2],
        [2.5, 1.5, -3.0],
        [-4.0, 6.0, 20.0],
        [-1.7, 0.4, 8.0],
    ];
    for f in all_flows() {
        for u in points {
            let j = f.jacobian(&u);
            for k in 0..3 {
                let h = 1e-6 * u[k].abs().max(1.0);
                let (mut up, mut dn) = (u, u);
                up[k] += h;
                dn[k] -= h;
                let (fp, fm) = (f.rhs(&up), f.rhs(&dn));
                for i in 0..3 {
                    let fd = (fp[i] - fm[i]) / (2.0 * h);
                    let scale = 1.0 + j[i][k].abs();
                    assert!(
                        (fd - j[i][k]).abs() < 1e-6 * scale,
                        "{}: J[{i}][{k}] at {u:?} = {} but finite differences give {fd}",
                        f.name(),
                        j[i][k]
                    );
                }
            }
        }
    }
}

#[test]
fn scaled_flow_multiplies_field_and_jacobian() {
    let f = Lorenz::default();
    let s = Scaled::new(f, 0.25).unwrap();
    let u = [1.0, 2.0, 3.0];
    assert_eq!(s.rhs(&u), f.rhs(&u).map(|v| 0.25 * v));
    assert_eq!(s.jacobian(&u)[1][0], 0.25 * f.jacobian(&u)[1][0]);
    assert!(matches!(
        Scaled::new(f, 0.0),
        Err(Error::InvalidParameter {
            name: "time_scale",
            ..
        })
    ));
    // A scaled Arnold flow is not the paper's robot: no fast path.
    assert!(Scaled::new(Arnold::default(), 1.0)
        .unwrap()
        .as_arnold()
        .is_none());
}

/// The robot's 5-D state after robot time `t` with `n` steps of `integrator`.
fn robot_state<F: Flow + Clone>(flow: &F, integrator: Integrator, t: f64, n: usize) -> [f64; 5] {
    let r = robot(flow, integrator, t / n as f64);
    *r.states([2.0, 3.0], n).last().unwrap()
}

#[test]
fn integrators_converge_at_their_order_on_every_flow() {
    for f in all_flows() {
        // Robot time over which the flow advances half a unit of its own time.
        let t = 0.5 / f.default_time_scale();
        let reference = robot_state(&f, Integrator::Rk4, t, 1 << 16);
        for (m, order) in [
            (Integrator::Euler, 1.0),
            (Integrator::Heun, 2.0),
            (Integrator::Rk4, 4.0),
        ] {
            // Halve the step from 1/8 of the run and fit the steps whose error is in the
            // asymptotic regime (below 0.5) and above rounding (1e-10).
            let (mut hs, mut errs) = (Vec::new(), Vec::new());
            for k in 3..20 {
                if hs.len() == 4 {
                    break;
                }
                let n = 1usize << k;
                let s = robot_state(&f, m, t, n);
                let e = s
                    .iter()
                    .zip(&reference)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                if e < 0.5 && e > 1e-10 {
                    hs.push(t / n as f64);
                    errs.push(e);
                }
            }
            assert!(hs.len() >= 3, "{} with {m:?}: errors {errs:?}", f.name());
            let p = log_log_slope(&hs, &errs);
            assert!(
                (p - order).abs() < 0.3,
                "{} with {m:?}: fitted order {p} (errors {errs:?}), expected {order}",
                f.name()
            );
        }
    }
}

fn estimate<F: Flow>(flow: &F, time: f64) -> [f64; 3] {
    let opts = LyapunovOptions {
        time,
        ..LyapunovOptions::default()
    };
    lyapunov_exponents(flow, flow.fixed_state(), &opts).unwrap()
}

/// The time average of the divergence along the orbit the estimator follows (RK4, its step, its
/// transient): Σλ must equal it (Liouville), however long the run.
fn mean_divergence<F: Flow>(flow: &F, time: f64) -> f64 {
    struct Field<'a, F>(&'a F);
    impl<F: Flow> arnold_core::Rhs<3> for Field<'_, F> {
        fn eval(&self, s: &[f64; 3], out: &mut [f64; 3]) {
            *out = self.0.rhs(s);
        }
    }
    let o = LyapunovOptions::default();
    let mut u = flow.fixed_state();
    for _ in 0..(o.transient / o.step).round() as usize {
        Integrator::Rk4.step(&Field(flow), &mut u, o.step);
    }
    let n = (time / o.step).round() as usize;
    // Trapezoid rule over the steps, matching RK4's accuracy on the smooth flows.
    let mut sum = 0.5 * trace(&flow.jacobian(&u));
    for i in 0..n {
        Integrator::Rk4.step(&Field(flow), &mut u, o.step);
        let w = if i + 1 == n { 0.5 } else { 1.0 };
        sum += w * trace(&flow.jacobian(&u));
    }
    sum / n as f64
}

#[test]
fn lyapunov_spectra_match_the_literature() {
    // (flow, λ₁ from the literature, tolerance). Literature: Sprott, Chaos and Time-Series
    // Analysis (2003) for Lorenz (0.9056) and Rössler (0.0714); Lü & Chen (2002) for Chen (2.03);
    // Sprott, Phys. Rev. E 50 (1994) for cases B (0.210) and C (0.163). The tolerances are about
    // three times the spread of 1000-time-unit estimates from different initial states.
    let cases: Vec<(Arc<dyn Flow>, f64, f64)> = vec![
        (Arc::new(Lorenz::default()), 0.9056, 0.03),
        (Arc::new(Chen::default()), 2.03, 0.06),
        (Arc::new(Rossler::default()), 0.0714, 0.006),
        (Arc::new(Sprott::B), 0.210, 0.01),
        (Arc::new(Sprott::C), 0.163, 0.01),
    ];
    for (f, want, tol) in cases {
        let l = estimate(&f, 1000.0);
        assert!(
            (l[0] - want).abs() < tol,
            "{}: λ₁ = {} vs {want}",
            f.name(),
            l[0]
        );
        // The flow direction gives a zero exponent.
        assert!(l[1].abs() < 0.01, "{}: λ₂ = {}", f.name(), l[1]);
    }
}

#[test]
fn lyapunov_sums_are_the_divergence() {
    // Closed forms where the divergence is constant.
    let l = Lorenz::default();
    let s: f64 = estimate(&l, 200.0).iter().sum();
    assert!(
        (s + (l.sigma + 1.0 + l.beta)).abs() < 2e-3,
        "Lorenz Σλ = {s}"
    );
    let c = Chen::default();
    let s: f64 = estimate(&c, 200.0).iter().sum();
    assert!((s - (c.c - c.a - c.b)).abs() < 2e-3, "Chen Σλ = {s}");
    let lu = Lu::default();
    let s: f64 = estimate(&lu, 200.0).iter().sum();
    assert!((s - (lu.c - lu.a - lu.b)).abs() < 2e-3, "Lü Σλ = {s}");
    for f in [Sprott::B, Sprott::C] {
        let s: f64 = estimate(&f, 200.0).iter().sum();
        assert!((s + 1.0).abs() < 1e-4, "{} Σλ = {s}", f.name());
    }
    // State-dependent divergence: the orbit's own average. Every flow is dissipative (Σλ < 0)
    // and chaotic (λ₁ > 0.05).
    let varying: Vec<Arc<dyn Flow>> = vec![
        Arc::new(Rossler::default()),
        Arc::new(Chua::double_scroll()),
        Arc::new(Chua::cubic()),
    ];
    for f in varying {
        let l = estimate(&f, 300.0);
        let div = mean_divergence(&f, 300.0);
        let s: f64 = l.iter().sum();
        assert!(
            (s - div).abs() < 0.02 * div.abs(),
            "{}: Σλ = {s}, ⟨div⟩ = {div}",
            f.name()
        );
        assert!(s < 0.0 && l[0] > 0.05, "{}: {l:?}", f.name());
    }
}

#[test]
fn renormalize_every_longer_than_the_run_renormalises_once() {
    let opts = LyapunovOptions {
        step: 0.01,
        transient: 0.0,
        time: 0.01,
        renormalize_every: 1_000_000_000,
    };
    // The run is time / step = 1 step, renormalised once at its end (it used to be stretched to
    // 10⁹ steps, until the tangent overflowed): finite, and the Lorenz sum is the divergence.
    for f in [
        Arc::new(Lorenz::default()) as Arc<dyn Flow>,
        Arc::new(Arnold::default()),
    ] {
        let l = lyapunov_exponents(&f, [1.0, 1.0, 1.0], &opts).unwrap();
        assert!(l.iter().all(|v| v.is_finite()), "{}: {l:?}", f.name());
    }
    let l = lyapunov_exponents(&Lorenz::default(), [1.0, 1.0, 1.0], &opts).unwrap();
    assert!(
        (l.iter().sum::<f64>() + 13.0 + 2.0 / 3.0).abs() < 1e-3,
        "{l:?}"
    );
    // One interval of 1000 time units grows the Lorenz tangent like e^(0.9 × 1000), past f64.
    let opts = LyapunovOptions {
        step: 0.01,
        transient: 0.0,
        time: 1000.0,
        renormalize_every: 100_000,
    };
    let err = lyapunov_exponents(&Lorenz::default(), [1.0, 1.0, 1.0], &opts).unwrap_err();
    assert!(
        matches!(
            err,
            Error::InvalidParameter {
                name: "renormalize_every",
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn every_seed_stays_bounded_and_keeps_turning() {
    // Seeds read the start as angles: a grid over one period covers every seed.
    let starts = start_grid(0.0, std::f64::consts::TAU, 12);
    for f in all_flows() {
        let r = robot(&f, Integrator::Heun, 0.1);
        let h = r.heading.index();
        for &s in &starts {
            let states = r.states(s, 20_000);
            let tail = &states[10_000..];
            // The Arnold flow is periodic, not bounded: its state wanders, the others' must not.
            assert!(
                f.as_arnold().is_some()
                    || tail
                        .iter()
                        .all(|st| st[..3].iter().all(|v| v.is_finite() && v.abs() < 1e3)),
                "{} from {s:?} left the attractor",
                f.name()
            );
            let (lo, hi) = tail
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), st| {
                    (a.min(st[h]), b.max(st[h]))
                });
            assert!(
                hi - lo > 0.5,
                "{} from {s:?}: the heading settled ({lo}..{hi})",
                f.name()
            );
        }
    }
}

#[test]
fn seeding_generalises_the_arnold_states() {
    let l = Lorenz::default();
    let r = robot(&l, Integrator::Heun, 0.1);
    let s = r.initial_state([0.5, 2.0]);
    assert_eq!(
        s,
        [
            1.0 + 10.0 * 0.5f64.sin(),
            1.0 + 10.0 * 2.0f64.sin(),
            1.0,
            0.5,
            2.0
        ]
    );
    let fixed = Robot {
        arnold_state: ArnoldState::Fixed,
        ..r.clone()
    };
    assert_eq!(fixed.initial_state([0.5, 2.0])[..3], l.fixed_state());
    // The Arnold flow keeps the paper's seeding.
    assert_eq!(
        Robot::default().initial_state([0.5, 2.0]),
        [0.5, 2.0, 0.0, 0.5, 2.0]
    );
}

#[test]
fn candidates_over_other_flows_do_not_depend_on_the_thread_count() {
    let ws = Workplace::new(20.0, 20.0, 1.0).unwrap();
    let starts = start_grid(0.0, 20.0, 9);
    let search = Search::new(vec![200, 400], 0.0).unwrap();
    for f in [
        Arc::new(Lorenz::default()) as Arc<dyn Flow>,
        Arc::new(Chua::double_scroll()),
    ] {
        let mut r = robot(&f, Integrator::Heun, 0.1);
        r.mode = Mode::Fast; // fast mode over a non-Arnold flow is the exact path
        let one = build_candidates(&r, &ws, &starts, &search, Some(1), &Control::new()).unwrap();
        let two = build_candidates(&r, &ws, &starts, &search, Some(2), &Control::new()).unwrap();
        assert_eq!(one.len(), starts.len() * 2);
        assert!(
            one.iter().zip(&two).all(|(a, b)| bits(a) == bits(b)),
            "{}",
            f.name()
        );
        let exact = Robot {
            mode: Mode::Exact,
            ..r.clone()
        };
        let e = build_candidates(&exact, &ws, &starts, &search, Some(2), &Control::new()).unwrap();
        assert!(
            one.iter().zip(&e).all(|(a, b)| bits(a) == bits(b)),
            "{}",
            f.name()
        );
    }
}
