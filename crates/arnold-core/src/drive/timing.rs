//! The limits turned into a time-optimal speed profile along the reference, sampled at a fixed
//! rate.
//!
//! Each drive is cut into intervals of at most `ds` and the profile holds `u = v²` linear in arc
//! length on each interval, i.e. a constant acceleration `a`. On an interval the curvature κ is
//! linear in arc length too, so `dω/dt = κ' v² + κ a` is linear and its extremes sit at the ends;
//! the wheel speeds `v (1 ± κL/2)` are bounded by the interval's largest speed and curvature. All
//! limits are therefore linear constraints on the two end values of `u`, enforced exactly: a
//! backward pass computes the largest `u` from which the robot can still stop at the end
//! (projecting each interval's constraint polygon by Fourier–Motzkin elimination), and a forward
//! pass accelerates as hard as those bounds allow. Turns in place follow a trapezoidal (or
//! triangular) ω profile at the wheel-speed and angular-acceleration limits. The continuous profile
//! meets every limit, so do the samples and their finite differences.

use super::geometry::{Move, Reference, Segment};
use super::{check_step, wrap_angle, Limits};
use crate::control::Control;
use crate::error::{within_limit, Error, Result};

/// Options of [`time_reference`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimingOptions {
    /// Longest interval of the speed profile (m).
    pub ds: f64,
    /// Sampling period of the output (s).
    pub dt: f64,
    /// Largest number of profile points or output samples.
    pub max_samples: u64,
}

impl Default for TimingOptions {
    fn default() -> Self {
        TimingOptions {
            ds: 0.01,
            dt: 0.05,
            max_samples: 20_000_000,
        }
    }
}

/// A timed trajectory: rows `(t, x, y, yaw, v, ω, v_l, v_r)` every `dt` from 0 to `duration`
/// (the last row at `duration` exactly); yaw wrapped to (−π, π].
#[derive(Debug, Clone, PartialEq)]
pub struct Timed {
    pub samples: Vec<[f64; 8]>,
    /// For each sample, the plan index of the last simplified vertex at or before it.
    pub plan_index: Vec<usize>,
    pub duration: f64,
    pub reference: Reference,
}

/// One point of a drive's profile grid.
#[derive(Debug, Clone, Copy)]
struct GridPoint {
    seg: usize,
    /// Arc length from the segment's start.
    s: f64,
    pose: [f64; 3],
    k: f64,
}

/// A drive with its grid and speed profile.
struct DriveProfile<'a> {
    segs: &'a [Segment],
    grid: Vec<GridPoint>,
    u: Vec<f64>,
    /// Start time of each interval (relative to the drive) and the drive's duration at the end.
    t: Vec<f64>,
}

/// Half-plane `a·p + b·q ≤ c` in the end values `(p, q) = (u_i, u_{i+1})` of an interval.
type Row = (f64, f64, f64);

fn interval_rows(h: f64, kp: f64, k0: f64, k1: f64, lim: &Limits) -> [Row; 6] {
    let g = 0.5 / h;
    let (am, al) = (lim.max_accel, lim.max_angular_accel);
    [
        (-g, g, am),
        (g, -g, am),
        // dω/dt at the start: κ' p + κ0 (q − p)/(2h).
        (kp - k0 * g, k0 * g, al),
        (-(kp - k0 * g), -k0 * g, al),
        // dω/dt at the end: κ' q + κ1 (q − p)/(2h).
        (-k1 * g, kp + k1 * g, al),
        (k1 * g, -(kp + k1 * g), al),
    ]
}

/// A row whose `q` coefficient is negligible next to its `p` coefficient constrains `p` alone:
/// dividing by that coefficient would only amplify rounding (at a clothoid's end `κ' + κ/(2h)`
/// cancels to a few ulps).
fn q_free(&(a, b, _): &Row) -> bool {
    b.abs() <= 1e-9 * a.abs()
}

/// Largest `p ∈ [0, p_max]` such that some `q ∈ [0, q_max]` satisfies all rows (Fourier–Motzkin).
/// `(0, 0)` is always feasible, so the feasible `p` form an interval `[0, result]`.
fn max_start(rows: &[Row; 6], p_max: f64, q_max: f64) -> f64 {
    let mut all: [Row; 8] = [(0.0, 1.0, q_max); 8];
    for (a, r) in all.iter_mut().zip(rows) {
        *a = if q_free(r) { (r.0, 0.0, r.2) } else { *r };
    }
    all[7] = (0.0, -1.0, 0.0);
    let mut best = p_max;
    for &(a, b, c) in &all {
        if b == 0.0 && a > 0.0 {
            best = best.min(c / a);
        }
    }
    for &(aj, bj, cj) in all.iter().filter(|r| r.1 > 0.0) {
        for &(ak, bk, ck) in all.iter().filter(|r| r.1 < 0.0) {
            let coef = aj / bj - ak / bk;
            if coef > 0.0 {
                best = best.min((cj / bj - ck / bk) / coef);
            }
        }
    }
    best.max(0.0)
}

/// Largest `q ≤ q_max` with `(p, q)` satisfying all rows (at least the largest lower bound, so
/// rounding never leaves the feasible set by more than an ulp).
fn max_end(rows: &[Row], p: f64, q_max: f64) -> f64 {
    let (mut hi, mut lo) = (q_max, 0.0f64);
    for &(a, b, c) in rows.iter().filter(|r| !q_free(r)) {
        if b > 0.0 {
            hi = hi.min((c - a * p) / b);
        } else if b < 0.0 {
            lo = lo.max((c - a * p) / b);
        }
    }
    hi.max(lo).max(0.0)
}

fn profile_drive<'a>(segs: &'a [Segment], lim: &Limits, ds: f64) -> DriveProfile<'a> {
    let mut grid = Vec::new();
    for (j, seg) in segs.iter().enumerate() {
        let n = ((seg.length / ds).ceil() as usize).max(2);
        let h = seg.length / n as f64;
        let mut pose = seg.start;
        if j == 0 {
            grid.push(GridPoint {
                seg: 0,
                s: 0.0,
                pose,
                k: seg.k0,
            });
        }
        for i in 1..=n {
            let (a, b) = (
                (i - 1) as f64 * h,
                if i == n { seg.length } else { i as f64 * h },
            );
            pose = seg.advance(pose, a, b);
            grid.push(GridPoint {
                seg: j,
                s: b,
                pose,
                k: seg.curvature(b),
            });
        }
    }
    let m = grid.len() - 1;
    // Speed limit at each point from the wheels, with the largest |κ| of the adjacent intervals.
    let half_l = 0.5 * lim.wheel_base;
    let mut ulim = vec![f64::INFINITY; m + 1];
    for i in 0..m {
        let kk = grid[i].k.abs().max(grid[i + 1].k.abs());
        let vl = lim.max_wheel_speed / (1.0 + kk * half_l);
        let ul = vl * vl;
        ulim[i] = ulim[i].min(ul);
        ulim[i + 1] = ulim[i + 1].min(ul);
    }
    let rows: Vec<[Row; 6]> = (0..m)
        .map(|i| {
            let seg = &segs[grid[i + 1].seg];
            let h = grid[i + 1].s
                - if grid[i].seg == grid[i + 1].seg {
                    grid[i].s
                } else {
                    0.0
                };
            interval_rows(h, seg.sharpness(), grid[i].k, grid[i + 1].k, lim)
        })
        .collect();
    // Backward: the largest u at each point from which the end can still be reached at rest.
    let mut back = vec![0.0; m + 1];
    for i in (0..m).rev() {
        back[i] = max_start(&rows[i], ulim[i], back[i + 1]);
    }
    back[0] = 0.0;
    // Forward: as fast as allowed, starting at rest.
    let mut u = vec![0.0; m + 1];
    for i in 0..m {
        u[i + 1] = if i + 1 == m {
            0.0
        } else {
            max_end(&rows[i], u[i], back[i + 1].min(ulim[i + 1]))
        };
    }
    let mut t = Vec::with_capacity(m + 1);
    let mut now = 0.0;
    t.push(0.0);
    for i in 0..m {
        let h = interval_len(&grid, i);
        let vs = u[i].sqrt() + u[i + 1].sqrt();
        now += 2.0 * h / vs;
        t.push(now);
    }
    DriveProfile { segs, grid, u, t }
}

fn interval_len(grid: &[GridPoint], i: usize) -> f64 {
    grid[i + 1].s
        - if grid[i].seg == grid[i + 1].seg {
            grid[i].s
        } else {
            0.0
        }
}

impl DriveProfile<'_> {
    fn duration(&self) -> f64 {
        *self.t.last().unwrap()
    }

    /// `(x, y, θ, v, ω, plan_index)` at time `tau` in interval `i` (advanced by the caller).
    fn eval(&self, i: usize, tau: f64) -> ([f64; 5], usize) {
        let (g0, g1) = (&self.grid[i], &self.grid[i + 1]);
        let h = interval_len(&self.grid, i);
        let (v0, v1) = (self.u[i].sqrt(), self.u[i + 1].sqrt());
        let a = (self.u[i + 1] - self.u[i]) / (2.0 * h);
        let dur = self.t[i + 1] - self.t[i];
        let tau = tau.clamp(0.0, dur);
        let v = (v0 + a * tau).clamp(v0.min(v1), v0.max(v1));
        let ds = (v0 * tau + 0.5 * a * tau * tau).clamp(0.0, h);
        // The interval lies on the segment of its end point.
        let seg = &self.segs[g1.seg];
        let (s0, p0) = if g0.seg == g1.seg {
            (g0.s, g0.pose)
        } else {
            (0.0, seg.start)
        };
        let p = seg.advance(p0, s0, s0 + ds);
        let w = seg.curvature(s0 + ds) * v;
        ([p[0], p[1], p[2], v, w], seg.plan_index)
    }
}

/// A turn in place of `by` radians at the limits: `(duration, t_acc, peak ω)`.
fn spin_profile(by: f64, lim: &Limits) -> (f64, f64, f64) {
    let (wm, al) = (lim.max_spin_rate(), lim.max_angular_accel);
    let th = by.abs();
    if th >= wm * wm / al {
        let ta = wm / al;
        (2.0 * ta + (th - wm * wm / al) / wm, ta, wm)
    } else {
        let wp = (th * al).sqrt();
        (2.0 * wp / al, wp / al, wp)
    }
}

/// Angle turned and ω at time `t` of a spin profile.
fn spin_eval(t: f64, (dur, ta, wp): (f64, f64, f64), al: f64) -> (f64, f64) {
    let t = t.clamp(0.0, dur);
    if t <= ta {
        (0.5 * al * t * t, (al * t).min(wp))
    } else if t <= dur - ta {
        (0.5 * al * ta * ta + wp * (t - ta), wp)
    } else {
        let r = dur - t;
        let total = al * ta * ta + wp * (dur - 2.0 * ta);
        (total - 0.5 * al * r * r, (al * r).min(wp))
    }
}

enum Profile<'a> {
    Drive(DriveProfile<'a>),
    Spin {
        at: [f64; 2],
        from: f64,
        sign: f64,
        by: f64,
        shape: (f64, f64, f64),
        plan_index: usize,
    },
}

impl Profile<'_> {
    fn duration(&self) -> f64 {
        match self {
            Profile::Drive(d) => d.duration(),
            Profile::Spin { shape, .. } => shape.0,
        }
    }
}

/// Times `reference` under `limits` and samples it every `opts.dt`.
pub fn time_reference(
    reference: Reference,
    limits: &Limits,
    opts: &TimingOptions,
    control: &Control,
) -> Result<Timed> {
    check_step("ds", opts.ds)?;
    check_step("dt", opts.dt)?;
    if reference.moves.is_empty() {
        return Err(Error::invalid(
            "reference",
            "no moves",
            "a reference with a drive or a turn",
        ));
    }
    let points: f64 = reference
        .moves
        .iter()
        .map(|m| match m {
            Move::Drive(segs) => segs
                .iter()
                .map(|s| (s.length / opts.ds).ceil().max(2.0) + 1.0)
                .sum(),
            Move::Spin { .. } => 1.0,
        })
        .sum();
    within_limit(
        "profile points (length / ds)",
        points.min(1e30) as u128,
        opts.max_samples as u128,
    )?;
    control.set_total(reference.moves.len() as u64 + 1);
    let mut profiles = Vec::with_capacity(reference.moves.len());
    for m in &reference.moves {
        if control.is_cancelled() {
            return Err(Error::Cancelled);
        }
        profiles.push(match m {
            Move::Drive(segs) => Profile::Drive(profile_drive(segs, limits, opts.ds)),
            &Move::Spin {
                at,
                from,
                by,
                plan_index,
            } => Profile::Spin {
                at,
                from,
                sign: by.signum(),
                by,
                shape: spin_profile(by, limits),
                plan_index,
            },
        });
        control.advance(1);
    }
    let duration: f64 = profiles.iter().map(Profile::duration).sum();
    let n = (duration / opts.dt).floor();
    within_limit(
        "samples (duration / dt)",
        (n + 2.0).min(1e30) as u128,
        opts.max_samples as u128,
    )?;
    let n = n as usize;
    let mut times: Vec<f64> = (0..=n).map(|k| k as f64 * opts.dt).collect();
    if duration - n as f64 * opts.dt > 1e-9 * opts.dt {
        times.push(duration);
    }
    let base = limits.base();
    let mut samples = Vec::with_capacity(times.len());
    let mut plan_index = Vec::with_capacity(times.len());
    let (mut mi, mut start, mut ii) = (0usize, 0.0f64, 0usize);
    for (k, &t) in times.iter().enumerate() {
        if k % 65_536 == 65_535 && control.is_cancelled() {
            return Err(Error::Cancelled);
        }
        // Advance to the move holding t (the last one for t == duration).
        while mi + 1 < profiles.len() && t > start + profiles[mi].duration() {
            start += profiles[mi].duration();
            mi += 1;
            ii = 0;
        }
        let local = t - start;
        let (state, pi) = match &profiles[mi] {
            Profile::Drive(d) => {
                while ii + 1 < d.t.len() - 1 && local > d.t[ii + 1] {
                    ii += 1;
                }
                d.eval(ii, local - d.t[ii])
            }
            Profile::Spin {
                at,
                from,
                sign,
                by,
                shape,
                plan_index,
            } => {
                let (ang, w) = spin_eval(local, *shape, limits.max_angular_accel);
                let ang = if local >= shape.0 { by.abs() } else { ang };
                (
                    [at[0], at[1], from + sign * ang, 0.0, sign * w],
                    *plan_index,
                )
            }
        };
        let (vl, vr) = base.wheels(state[3], state[4]);
        samples.push([
            t,
            state[0],
            state[1],
            wrap_angle(state[2]),
            state[3],
            state[4],
            vl,
            vr,
        ]);
        plan_index.push(pi);
    }
    control.advance(1);
    Ok(Timed {
        samples,
        plan_index,
        duration,
        reference,
    })
}

#[cfg(test)]
mod tests {
    use super::super::geometry::{build_reference, Corners, ReferenceOptions};
    use super::*;

    fn timed(plan: &[[f64; 2]], corners: Corners, lim: &Limits) -> Timed {
        let o = ReferenceOptions {
            corners,
            tolerance: 0.1,
            turn_in_place: true,
            pinned: vec![],
        };
        let r = build_reference(plan, lim, &o).unwrap();
        time_reference(r, lim, &TimingOptions::default(), &Control::new()).unwrap()
    }

    /// Checks every limit on the samples (and finite differences) with a relative slack of 1e-9.
    pub(crate) fn assert_within_limits(tr: &Timed, lim: &Limits) {
        let tol = 1e-9;
        let s = &tr.samples;
        for r in s {
            assert!(r[6].abs() <= lim.max_wheel_speed * (1.0 + tol), "{r:?}");
            assert!(r[7].abs() <= lim.max_wheel_speed * (1.0 + tol), "{r:?}");
        }
        for w in s.windows(2) {
            let dt = w[1][0] - w[0][0];
            assert!(dt > 0.0);
            let a = (w[1][4] - w[0][4]) / dt;
            let al = (w[1][5] - w[0][5]) / dt;
            assert!(
                a.abs() <= lim.max_accel * (1.0 + tol) + 1e-9,
                "a = {a} at {w:?}"
            );
            assert!(
                al.abs() <= lim.max_angular_accel * (1.0 + tol) + 1e-9,
                "dω/dt = {al} at {w:?}"
            );
        }
    }

    #[test]
    fn straight_line_is_a_trapezoid() {
        let lim = Limits::default();
        let tr = timed(&[[0.0, 0.0], [3.0, 0.0]], Corners::Round, &lim);
        // Accelerate at a to vmax, cruise, brake: T = L/v + v/a in continuous time. The profile
        // is piecewise constant in acceleration on a grid of ds, so each of its two switches can
        // cost at most the time of one interval at cruise speed, ds / v.
        let (v, a) = (lim.max_wheel_speed, lim.max_accel);
        let opt = 3.0 / v + v / a;
        let ds = TimingOptions::default().ds;
        assert!(
            tr.duration >= opt - 1e-12 && tr.duration <= opt + 2.0 * ds / v,
            "{}",
            tr.duration
        );
        let last = tr.samples.last().unwrap();
        assert!((last[1] - 3.0).abs() < 1e-12 && last[4].abs() < 1e-12);
        assert_within_limits(&tr, &lim);
        // Cruising at the wheel limit in the middle.
        let mid = tr.samples[tr.samples.len() / 2];
        assert!((mid[4] - v).abs() < 1e-12 && mid[6] == mid[7]);
    }

    #[test]
    fn turn_in_place_is_a_trapezoid_in_omega() {
        let lim = Limits::default();
        let tr = timed(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]], Corners::Turn, &lim);
        assert_within_limits(&tr, &lim);
        let (wm, al) = (lim.max_spin_rate(), lim.max_angular_accel);
        let th = std::f64::consts::FRAC_PI_2;
        let spin = if th >= wm * wm / al {
            th / wm + wm / al
        } else {
            2.0 * (th / al).sqrt()
        };
        let (v, a) = (lim.max_wheel_speed, lim.max_accel);
        // The spin is exact; each of the two drives may lose 2 ds / v (see the straight line).
        let opt = 2.0 * (1.0 / v + v / a) + spin;
        let ds = TimingOptions::default().ds;
        assert!(tr.duration >= opt - 1e-12 && tr.duration <= opt + 4.0 * ds / v);
        // During the spin the robot stays at the corner, wheels opposite.
        let sp: Vec<_> = tr.samples.iter().filter(|r| r[5].abs() > 1e-9).collect();
        assert!(!sp.is_empty());
        for r in sp {
            assert!((r[1] - 1.0).abs() < 1e-12 && r[2].abs() < 1e-12 && r[6] == -r[7]);
        }
        let last = tr.samples.last().unwrap();
        assert!((last[3] - th).abs() < 1e-12);
    }

    #[test]
    fn rounded_corner_respects_every_limit() {
        let lim = Limits::default();
        let tr = timed(&[[0.0, 0.0], [2.0, 0.0], [2.0, 2.0]], Corners::Round, &lim);
        assert_within_limits(&tr, &lim);
        let last = tr.samples.last().unwrap();
        assert!((last[1] - 2.0).abs() < 1e-9 && (last[2] - 2.0).abs() < 1e-9);
        // ω never jumps: it changes by at most α dt between samples (checked above) and peaks
        // inside the corner.
        assert!(tr.samples.iter().any(|r| r[5] > 0.1));
    }

    #[test]
    fn limits_are_checked_before_allocating() {
        let lim = Limits::default();
        let r = build_reference(
            &[[0.0, 0.0], [1e6, 0.0]],
            &lim,
            &ReferenceOptions {
                corners: Corners::Round,
                tolerance: 0.1,
                turn_in_place: true,
                pinned: vec![],
            },
        )
        .unwrap();
        let e = time_reference(r, &lim, &TimingOptions::default(), &Control::new()).unwrap_err();
        assert!(matches!(e, Error::TooLarge { .. }), "{e}");
    }

    #[test]
    fn random_walks_respect_every_limit() {
        // Random polylines (steps 0.02–0.5 m, any direction), both corner modes, three bases.
        let mut x = 12345u64;
        let mut rnd = || {
            x = x
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (x >> 11) as f64 / (1u64 << 53) as f64
        };
        let bases = [
            Limits::default(),
            Limits::new(0.287, 0.26, 2.5, 3.2, None).unwrap(),
            Limits::new(0.5, 1.0, 0.2, 0.5, Some(0.3)).unwrap(),
        ];
        for trial in 0..12 {
            let mut p = [0.0f64, 0.0];
            let mut plan = vec![p];
            for _ in 0..60 {
                let (a, l) = (rnd() * std::f64::consts::TAU, 0.02 + 0.48 * rnd());
                p = [p[0] + l * a.cos(), p[1] + l * a.sin()];
                plan.push(p);
            }
            let lim = &bases[trial % 3];
            let corners = if trial % 2 == 0 {
                Corners::Round
            } else {
                Corners::Turn
            };
            let tr = timed(&plan, corners, lim);
            assert_within_limits(&tr, lim);
            let last = tr.samples.last().unwrap();
            assert!((last[1] - p[0]).abs() < 1e-9 && (last[2] - p[1]).abs() < 1e-9);
        }
    }

    #[test]
    fn a_cancelled_control_stops_the_work() {
        let lim = Limits::default();
        let o = ReferenceOptions {
            corners: Corners::Round,
            tolerance: 0.1,
            turn_in_place: true,
            pinned: vec![],
        };
        let r = build_reference(&[[0.0, 0.0], [1.0, 0.0]], &lim, &o).unwrap();
        let c = Control::new();
        c.cancel();
        let e = time_reference(r, &lim, &TimingOptions::default(), &c).unwrap_err();
        assert_eq!(e, Error::Cancelled);
    }
}
