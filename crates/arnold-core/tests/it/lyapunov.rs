//! Lyapunov exponents of the flow (docs/conventions.md#model): Benettin / QR on the tangent
//! dynamics.

use arnold_core::lyapunov::MAX_LYAPUNOV_STEPS;
use arnold_core::{lyapunov_exponents, Arnold, Error, Flow, LyapunovOptions};

/// From (4, 3.5, 0) the largest exponent is +0.0955 per unit time with the default options; the ABC
/// flow is volume-preserving (zero divergence), so the three sum to about 0.
#[test]
fn arnold_exponents() {
    let opts = LyapunovOptions::default();
    let l = lyapunov_exponents(&Arnold::default(), [4.0, 3.5, 0.0], &opts).unwrap();
    eprintln!(
        "Lyapunov exponents from (4, 3.5, 0), defaults {opts:?}: {l:?}, sum {}",
        l.iter().sum::<f64>()
    );
    assert!(l[0] >= l[1] && l[1] >= l[2], "{l:?}");
    assert!((0.05..=0.12).contains(&l[0]), "largest {}", l[0]);
    assert!(l[1].abs() < 0.01, "middle {} (the flow direction)", l[1]);
    assert!(l[2] < -0.05, "smallest {}", l[2]);
    assert!(l.iter().sum::<f64>().abs() < 0.01, "sum {:?}", l);
    // The estimate does not depend on the renormalisation interval (up to statistics).
    let coarse = LyapunovOptions {
        renormalize_every: 50,
        ..opts
    };
    let m = lyapunov_exponents(&Arnold::default(), [4.0, 3.5, 0.0], &coarse).unwrap();
    assert!((m[0] - l[0]).abs() < 1e-3, "{m:?} vs {l:?}");
}

/// A flow at rest with a constant Jacobian: the tangent dynamics `Q' = J Q` have the eigenvalues of
/// `J` as exact exponents (here 0.3, 0, -0.5, with a non-normal coupling).
struct Linear;

impl Flow for Linear {
    fn rhs(&self, _u: &[f64; 3]) -> [f64; 3] {
        [0.0; 3]
    }
    fn jacobian(&self, _u: &[f64; 3]) -> [[f64; 3]; 3] {
        [[0.3, 1.0, 0.5], [0.0, 0.0, -2.0], [0.0, 0.0, -0.5]]
    }
    fn name(&self) -> &'static str {
        "linear"
    }
}

#[test]
fn known_exponents_of_a_linear_tangent_flow() {
    let opts = LyapunovOptions {
        step: 0.01,
        transient: 0.0,
        time: 200.0,
        renormalize_every: 10,
    };
    let l = lyapunov_exponents(&Linear, [0.0; 3], &opts).unwrap();
    let want = [0.3, 0.0, -0.5];
    for (a, b) in l.iter().zip(want) {
        // The non-normal part only adds an O(1/time) transient.
        assert!((a - b).abs() < 0.02, "{l:?} vs {want:?}");
    }
    assert!(
        (l.iter().sum::<f64>() - (-0.2)).abs() < 1e-9,
        "trace: {l:?}"
    );
}

#[test]
fn option_and_start_validation() {
    let d = LyapunovOptions::default();
    assert_eq!(
        (d.step, d.transient, d.time, d.renormalize_every),
        (0.01, 100.0, 2000.0, 10)
    );
    assert!(d.validate().is_ok());
    let cases: [(LyapunovOptions, &str); 11] = [
        (LyapunovOptions { step: 0.0, ..d }, "step"),
        (LyapunovOptions { step: -0.01, ..d }, "step"),
        (
            LyapunovOptions {
                step: f64::NAN,
                ..d
            },
            "step",
        ),
        (
            LyapunovOptions {
                transient: -1.0,
                ..d
            },
            "transient",
        ),
        (
            LyapunovOptions {
                transient: f64::NAN,
                ..d
            },
            "transient",
        ),
        (
            LyapunovOptions {
                transient: f64::INFINITY,
                ..d
            },
            "transient",
        ),
        (LyapunovOptions { time: 0.0, ..d }, "time"),
        (LyapunovOptions { time: -5.0, ..d }, "time"),
        (
            LyapunovOptions {
                time: f64::INFINITY,
                ..d
            },
            "time",
        ),
        (
            LyapunovOptions {
                renormalize_every: 0,
                ..d
            },
            "renormalize_every",
        ),
        (
            LyapunovOptions {
                step: f64::INFINITY,
                ..d
            },
            "step",
        ),
    ];
    for (o, name) in cases {
        let e = lyapunov_exponents(&Arnold::default(), [4.0, 3.5, 0.0], &o).unwrap_err();
        match &e {
            Error::InvalidParameter { name: n, .. } => assert_eq!(*n, name, "{o:?}"),
            other => panic!("{o:?}: {other:?}"),
        }
        assert!(e.to_string().contains(name), "{e}");
    }
    let tiny = LyapunovOptions { step: 1e-7, ..d };
    match lyapunov_exponents(&Arnold::default(), [4.0, 3.5, 0.0], &tiny) {
        Err(Error::TooLarge { limit, .. }) => assert_eq!(limit, MAX_LYAPUNOV_STEPS),
        other => panic!("{other:?}"),
    }
    for (u0, name) in [
        ([f64::NAN, 0.0, 0.0], "x0"),
        ([0.0, f64::INFINITY, 0.0], "y0"),
        ([0.0, 0.0, f64::NEG_INFINITY], "z0"),
    ] {
        let e = lyapunov_exponents(&Arnold::default(), u0, &d).unwrap_err();
        assert!(
            matches!(e, Error::InvalidParameter { name: n, .. } if n == name),
            "{e:?}"
        );
    }
    // A zero transient is allowed, and a time shorter than one renormalisation interval still
    // averages over one interval.
    let short = LyapunovOptions {
        transient: 0.0,
        time: 0.001,
        ..d
    };
    let l = lyapunov_exponents(&Arnold::default(), [4.0, 3.5, 0.0], &short).unwrap();
    assert!(l.iter().all(|v| v.is_finite()));
}
