//! Unit tests of the fast kernels' internals, on every path this CPU supports.

use super::dispatch::{dispatch, parse_env, supported_paths, Job, Path};
use super::search::{score_lane_for_tests, SMALL_GRID};
use super::simd::Simd;
use crate::records::{score, Candidate, Search};
use crate::workplace::{Grid, Workplace};

/// A small deterministic generator (xorshift64*), uniform in [0, 1).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545F4914F6CDD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[test]
fn transpose_matches_the_naive_one_on_every_path() {
    struct J;
    impl Job for J {
        type Out = ();
        #[inline(always)]
        fn run<S: Simd>(self, s: S) {
            let l = S::LANES;
            let (ss, ds) = (13, 11);
            let src: Vec<f64> = (0..l * ss).map(|i| i as f64 * 0.5 - 3.0).collect();
            let mut dst = vec![f64::NAN; l * ds];
            let mut dst32 = vec![f32::NAN; l * ds];
            s.transpose(&src, ss, &mut dst, &mut [], ds);
            s.transpose(&src, ss, &mut dst, &mut dst32, ds);
            for i in 0..l {
                for j in 0..l {
                    assert_eq!(dst[j * ds + i].to_bits(), src[i * ss + j].to_bits());
                    assert_eq!(
                        dst32[j * ds + i].to_bits(),
                        (src[i * ss + j] as f32).to_bits()
                    );
                }
            }
        }
    }
    for p in supported_paths() {
        dispatch(p, J);
    }
}

#[test]
fn sincos_special_values() {
    for p in supported_paths() {
        let x = [
            0.0,
            -0.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            1e-300,
            -1e-300,
        ];
        let (mut s, mut c) = ([0.0; 7], [0.0; 7]);
        super::sincos_slice_on(p, &x, &mut s, &mut c);
        assert_eq!((s[0], c[0]), (0.0, 1.0), "{p}");
        assert_eq!((s[1], c[1]), (0.0, 1.0), "{p}");
        for k in 2..5 {
            assert!(s[k].is_nan() && c[k].is_nan(), "{p}: {}", x[k]);
        }
        assert_eq!((s[5], c[5]), (1e-300, 1.0), "{p}");
        assert_eq!((s[6], c[6]), (-1e-300, 1.0), "{p}");
    }
}

#[test]
fn env_values() {
    assert_eq!(parse_env(None), None);
    assert_eq!(parse_env(Some("auto")), None);
    assert_eq!(parse_env(Some("bogus")), None);
    assert_eq!(parse_env(Some(" scalar ")), Some(Path::Scalar));
    for p in Path::ALL {
        assert_eq!(parse_env(Some(p.as_str())), p.is_supported().then_some(p));
    }
}

/// Scores `traj` with the fast per-lane code on `path` (`None` if it defers to the reference)
/// and with the reference code.
fn both(
    path: Path,
    ws: &Workplace,
    search: &Search,
    traj: &[[f64; 2]],
) -> (Option<Vec<Candidate>>, Vec<Candidate>) {
    let mut reference = Vec::new();
    score(
        ws,
        search,
        traj,
        &mut Grid::new(ws),
        &mut reference,
        crate::control::never(),
    )
    .unwrap();
    (score_lane_for_tests(path, ws, search, traj), reference)
}

/// Trajectories whose points sit exactly on, or one ulp beside, the cell boundaries of the Map:
/// the flagged points must be resolved exactly.
fn adversarial(ws: &Workplace, rng: &mut Rng, n: usize) -> Vec<[f64; 2]> {
    let lo = [rng.next() * 10.0 - 5.0, rng.next() * 3.0];
    let span = [1.0 + rng.next() * 50.0, 0.5 + rng.next() * 20.0];
    let mut t = vec![
        [lo[0], lo[1] + span[1] * 0.3],
        [lo[0] + span[0], lo[1] + span[1]],
    ];
    t.push([lo[0] + span[0] * 0.5, lo[1]]);
    while t.len() <= n {
        let mut p = [0.0; 2];
        for (a, q) in p.iter_mut().enumerate() {
            let cells = if a == 0 { ws.nx() } else { ws.ny() } as f64;
            let len = if a == 0 { ws.width() } else { ws.height() };
            *q = match (rng.next() * 4.0) as u32 {
                // Exactly at a boundary j · cell in mapped space, pulled back.
                0 => lo[a] + ((rng.next() * cells).floor() * ws.cell()) / len * span[a],
                // One ulp beside.
                1 => {
                    let v = lo[a] + ((rng.next() * cells).floor() * ws.cell()) / len * span[a];
                    if rng.next() < 0.5 {
                        v.next_up()
                    } else {
                        v.next_down()
                    }
                }
                _ => lo[a] + rng.next() * span[a],
            }
            .clamp(lo[a], lo[a] + span[a]);
        }
        t.push(p);
    }
    t
}

#[test]
fn binning_equals_the_exact_map_on_every_path() {
    let workplaces = [
        Workplace::new(20.0, 20.0, 1.0).unwrap(),
        Workplace::new(20.5, 13.0, 0.7).unwrap(),
        Workplace::new(1.0, 1.0, 1.0).unwrap(),
        Workplace::new(100.0, 100.0, 1.0).unwrap(),
        Workplace::new(3.0, 7.0, 0.1).unwrap(),
    ];
    let search = Search::new(vec![3, 7, 8, 9, 40, 41, 150, 300], 0.0).unwrap();
    let mut rng = Rng(0x1234_5678_9abc_def1);
    for ws in &workplaces {
        assert!(ws.n_cells() <= SMALL_GRID);
        for trial in 0..40 {
            let traj = if trial % 2 == 0 {
                adversarial(ws, &mut rng, 300)
            } else {
                // A smooth random walk with long flat stretches (equal bounds across horizons).
                let mut p = [rng.next(), rng.next()];
                (0..=300)
                    .map(|i| {
                        if i % 50 < 25 {
                            p[0] += rng.next() - 0.5;
                            p[1] += 0.3 * (rng.next() - 0.5);
                        }
                        p
                    })
                    .collect()
            };
            for path in supported_paths() {
                let (fast, reference) = both(path, ws, &search, &traj);
                let fast = fast.expect("finite, non-degenerate lanes are scored fast");
                assert_eq!(fast.len(), reference.len());
                for (f, r) in fast.iter().zip(&reference) {
                    assert_eq!(f.n, r.n);
                    assert_eq!(f.coverage.to_bits(), r.coverage.to_bits(), "{path} {ws:?}");
                    assert_eq!(
                        f.mapped_start.map(f64::to_bits),
                        r.mapped_start.map(f64::to_bits)
                    );
                    assert_eq!(
                        f.mapped_end.map(f64::to_bits),
                        r.mapped_end.map(f64::to_bits)
                    );
                    assert_eq!(f.start.map(f64::to_bits), r.start.map(f64::to_bits));
                }
            }
        }
    }
}

#[test]
fn degenerate_and_signed_zero_lanes() {
    let ws = Workplace::new(20.0, 20.0, 1.0).unwrap();
    let search = Search::new(vec![10, 20], 0.0).unwrap();
    // A constant y: the fast code defers to the reference.
    let flat: Vec<[f64; 2]> = (0..=20).map(|i| [i as f64 * 0.1, 2.0]).collect();
    // Signed zeros on the bounds: the records must still be bit-identical.
    let zeros: Vec<[f64; 2]> = (0..=20)
        .map(|i| {
            let z = if i % 2 == 0 { 0.0 } else { -0.0 };
            [
                if i < 3 { z } else { i as f64 },
                if i > 15 { z } else { 1.0 + i as f64 },
            ]
        })
        .collect();
    for path in supported_paths() {
        let (fast, _) = both(path, &ws, &search, &flat);
        assert!(fast.is_none());
        let (fast, reference) = both(path, &ws, &search, &zeros);
        let fast = fast.unwrap();
        assert_eq!(fast.len(), reference.len());
        for (f, r) in fast.iter().zip(&reference) {
            assert_eq!(
                f.mapped_start.map(f64::to_bits),
                r.mapped_start.map(f64::to_bits)
            );
            assert_eq!(
                f.mapped_end.map(f64::to_bits),
                r.mapped_end.map(f64::to_bits)
            );
            assert_eq!(f.coverage.to_bits(), r.coverage.to_bits());
        }
    }
}

#[test]
fn scalar_code_without_the_fma_instruction_gives_the_same_bits() {
    use super::simd::Scalar;
    // `Scalar` run directly, outside any `#[target_feature]` function: `f64::mul_add` is the
    // library's fma here, the FMA instruction under the dispatcher.
    struct J<'a>(&'a [f64], &'a mut Vec<f64>);
    impl Job for J<'_> {
        type Out = ();
        #[inline(always)]
        fn run<S: Simd>(self, s: S) {
            for &x in self.0 {
                let mut v = [0.0; 8];
                let (a, b) = super::math::sincos(s, s.splat(x));
                s.store(a, &mut v[..]);
                self.1.push(v[0]);
                s.store(b, &mut v[..]);
                self.1.push(v[0]);
            }
        }
    }
    let mut rng = Rng(5);
    let x: Vec<f64> = (0..20_000).map(|_| (rng.next() - 0.5) * 1e4).collect();
    let (mut plain, mut dispatched) = (Vec::new(), Vec::new());
    J(&x, &mut plain).run(Scalar);
    dispatch(Path::Scalar, J(&x, &mut dispatched));
    assert!(plain
        .iter()
        .zip(&dispatched)
        .all(|(a, b)| a.to_bits() == b.to_bits()));

    let robot = crate::dynamics::Robot::default();
    let k = super::Kernel::of(&robot).unwrap();
    let mut u = k.initial_state([2.0, 3.0]);
    let mut v = u;
    let p = k.params();
    for _ in 0..500 {
        super::kernel::advance::<Scalar, { super::kernel::HEUN }, 2>(Scalar, &p, &mut u);
        k.advance_on(Path::Scalar, &mut v);
        assert_eq!(u.map(f64::to_bits), v.map(f64::to_bits));
    }
}

/// A block integrated in pieces of 8, 16, 24 or 32 steps (the last shorter) has the bits of the
/// block integrated whole, on every path this CPU supports, with horizons that are and are not
/// multiples of 8; a piece starting off the 8-step grid is refused.
#[test]
fn a_block_in_pieces_has_the_whole_blocks_bits_on_every_path() {
    let kernel = crate::dynamics::Robot::default().fast_kernel().unwrap();
    let mut rng = Rng(0x9E3779B97F4A7C15);
    for path in supported_paths() {
        for &(n, piece) in &[(7usize, 8usize), (40, 8), (150, 32), (151, 24), (97, 16)] {
            let starts: Vec<[f64; 2]> = (0..11)
                .map(|_| [rng.next() * 6.0, rng.next() * 6.0])
                .collect();
            let (mut xs, mut ys) = (Vec::new(), Vec::new());
            let stride = kernel
                .block_into_on(path, &starts, n, &mut xs, &mut ys)
                .unwrap();
            let mut state = kernel.block_states(&starts).unwrap();
            let (mut px, mut py) = (Vec::new(), Vec::new());
            let mut from = 0;
            while from <= n {
                let to = (from + piece - 1).min(n);
                let s = kernel
                    .block_piece_on(path, &mut state, from, to, &mut px, &mut py)
                    .unwrap();
                for l in 0..crate::fast::LANES {
                    for i in from..=to {
                        assert_eq!(
                            (
                                px[l * s + i - from].to_bits(),
                                py[l * s + i - from].to_bits()
                            ),
                            (xs[l * stride + i].to_bits(), ys[l * stride + i].to_bits()),
                            "{path:?}: n {n}, piece {piece}, lane {l}, step {i}"
                        );
                    }
                }
                from = to + 1;
            }
        }
        let mut state = kernel.block_states(&[[1.0, 2.0]]).unwrap();
        let (mut px, mut py) = (Vec::new(), Vec::new());
        assert!(kernel
            .block_piece_on(path, &mut state, 4, 20, &mut px, &mut py)
            .is_err());
    }
}
