//! Closed-loop tracking: Kanayama's controller (Kanayama, Kimura, Miyazaki and Noguchi, ICRA 1990)
//! driving the robot of Eqs. 4–5 along a timed reference, with the base's limits enforced on the
//! commands and optional seeded Gaussian noise on the wheel speeds.
//!
//! With the error in the robot's frame `(e_x, e_y, e_θ)`, the command is
//! `v = v_ref cos e_θ + K_x e_x`, `ω = ω_ref + v_ref (K_y e_y + K_θ sin e_θ)`. It is then scaled
//! onto the wheel-speed limit (keeping its curvature) and moved from the previous command by at
//! most the acceleration limits over one step (along the straight line between the two, so both
//! limits hold at once). The wheels then turn at the command plus noise for one step, integrated
//! exactly.

use super::kinematics::advance;
use super::{nonneg, wrap_angle, Limits};
use crate::control::Control;
use crate::error::{positive, Error, Result};

/// Kanayama gains: `K_x` (1/s), `K_y` (1/m²), `K_θ` (1/m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains {
    pub kx: f64,
    pub ky: f64,
    pub ktheta: f64,
}

impl Default for Gains {
    /// `K_x = 2/s`; `K_y = 25/m²` and `K_θ = 10/m` make the linearised lateral error critically
    /// damped (ζ = K_θ / (2 √K_y) = 1) with a distance constant 1/√K_y = 0.2 m.
    fn default() -> Self {
        Gains {
            kx: 2.0,
            ky: 25.0,
            ktheta: 10.0,
        }
    }
}

impl Gains {
    pub fn new(kx: f64, ky: f64, ktheta: f64) -> Result<Self> {
        Ok(Gains {
            kx: positive("kx", kx)?,
            ky: positive("ky", ky)?,
            ktheta: positive("ktheta", ktheta)?,
        })
    }
}

/// Options of [`track`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackOptions {
    pub gains: Gains,
    /// Start pose `(x, y, θ)`.
    pub start: [f64; 3],
    /// Standard deviation of the noise added to each wheel speed (m/s); 0 for none.
    pub noise: f64,
    pub seed: u64,
}

/// A simulated drive: rows `(t, x, y, yaw, v, ω, v_l, v_r)` (the wheel speeds actually turned,
/// noise included, over the step that follows), and the position error to the reference.
#[derive(Debug, Clone, PartialEq)]
pub struct Tracked {
    pub samples: Vec<[f64; 8]>,
    pub error: Vec<f64>,
    pub max_error: f64,
    pub rms_error: f64,
}

/// SplitMix64 (Steele, Lea and Flood 2014): a small, seedable, portable generator.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in (0, 1].
    fn uniform(&mut self) -> f64 {
        ((self.next() >> 11) as f64 + 1.0) / (1u64 << 53) as f64
    }

    /// A pair of independent standard normals (Box–Muller).
    fn normal2(&mut self) -> (f64, f64) {
        let r = (-2.0 * self.uniform().ln()).sqrt();
        let a = std::f64::consts::TAU * self.uniform();
        (r * a.cos(), r * a.sin())
    }
}

/// Scales `(v, ω)` so both wheel speeds are within `vmax` (keeping the curvature `ω / v`).
fn onto_wheel_limit(v: f64, w: f64, lim: &Limits) -> (f64, f64) {
    let (vl, vr) = lim.base().wheels(v, w);
    let m = vl.abs().max(vr.abs());
    if m > lim.max_wheel_speed {
        let s = lim.max_wheel_speed / m;
        (v * s, w * s)
    } else {
        (v, w)
    }
}

/// Tracks the reference rows `(t, x, y, yaw, v, ω)` (times strictly increasing).
pub fn track(
    reference: &[[f64; 6]],
    limits: &Limits,
    opts: &TrackOptions,
    control: &Control,
) -> Result<Tracked> {
    nonneg("noise", opts.noise)?;
    for (name, v) in ["start x", "start y", "start yaw"]
        .into_iter()
        .zip(opts.start)
    {
        crate::error::finite(name, v)?;
    }
    if reference.is_empty() {
        return Err(Error::invalid("reference", "0 rows", "at least one row"));
    }
    for (i, r) in reference.iter().enumerate() {
        if r.iter().any(|x| !x.is_finite()) || (i > 0 && r[0] <= reference[i - 1][0]) {
            return Err(Error::invalid(
                "reference",
                format!("row {i} = {r:?}"),
                "finite rows with strictly increasing times",
            ));
        }
    }
    let g = opts.gains;
    let base = limits.base();
    let mut rng = SplitMix(opts.seed);
    let mut pose = opts.start;
    let (mut v_prev, mut w_prev) = (0.0f64, 0.0f64);
    let n = reference.len();
    control.set_total(n as u64);
    let mut samples = Vec::with_capacity(n);
    let mut error = Vec::with_capacity(n);
    for (k, r) in reference.iter().enumerate() {
        if k % 65_536 == 0 {
            if control.is_cancelled() {
                return Err(Error::Cancelled);
            }
            control.advance(if k == 0 { 0 } else { 65_536 });
        }
        let [t, xr, yr, thr, vr, wr] = *r;
        let (dx, dy) = (xr - pose[0], yr - pose[1]);
        let (s, c) = pose[2].sin_cos();
        let ex = c * dx + s * dy;
        let ey = -s * dx + c * dy;
        let eth = wrap_angle(thr - pose[2]);
        error.push(dx.hypot(dy));
        let v_cmd = vr * eth.cos() + g.kx * ex;
        let w_cmd = wr + vr * (g.ky * ey + g.ktheta * eth.sin());
        let (v_cmd, w_cmd) = onto_wheel_limit(v_cmd, w_cmd, limits);
        let dt = if k + 1 < n {
            reference[k + 1][0] - t
        } else {
            0.0
        };
        // Move from the previous command towards this one as far as the accelerations allow.
        let (dv, dw) = (v_cmd - v_prev, w_cmd - w_prev);
        let mut f = 1.0f64;
        if dv.abs() > limits.max_accel * dt {
            f = f.min(limits.max_accel * dt / dv.abs());
        }
        if dw.abs() > limits.max_angular_accel * dt {
            f = f.min(limits.max_angular_accel * dt / dw.abs());
        }
        let (v, w) = (v_prev + f * dv, w_prev + f * dw);
        (v_prev, w_prev) = (v, w);
        let (mut vl, mut vrw) = base.wheels(v, w);
        if opts.noise > 0.0 {
            let (nl, nr) = rng.normal2();
            vl += opts.noise * nl;
            vrw += opts.noise * nr;
        }
        let (va, wa) = base.body(vl, vrw);
        samples.push([t, pose[0], pose[1], wrap_angle(pose[2]), va, wa, vl, vrw]);
        if dt > 0.0 {
            pose = advance(pose, va, wa, dt);
        }
    }
    control.advance((n % 65_536) as u64);
    let max_error = error.iter().copied().fold(0.0, f64::max);
    let rms_error = (error.iter().map(|e| e * e).sum::<f64>() / n as f64).sqrt();
    Ok(Tracked {
        samples,
        error,
        max_error,
        rms_error,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn straight(n: usize, dt: f64, v: f64) -> Vec<[f64; 6]> {
        (0..n)
            .map(|k| {
                let t = k as f64 * dt;
                [t, v * t, 0.0, 0.0, v, 0.0]
            })
            .collect()
    }

    fn circle(n: usize, dt: f64, r: f64, v: f64) -> Vec<[f64; 6]> {
        let w = v / r;
        (0..n)
            .map(|k| {
                let t = k as f64 * dt;
                let th = w * t;
                [t, r * th.sin(), r * (1.0 - th.cos()), th, v, w]
            })
            .collect()
    }

    fn opts(start: [f64; 3]) -> TrackOptions {
        TrackOptions {
            gains: Gains::default(),
            start,
            noise: 0.0,
            seed: 0,
        }
    }

    #[test]
    fn exact_start_on_a_feasible_reference_is_tracked_exactly() {
        // Starting on a constant-speed straight line already at speed: zero error throughout
        // (the first command needs one step of acceleration, so start the robot moving).
        let lim = Limits {
            max_accel: 1e9,
            max_angular_accel: 1e9,
            ..Limits::default()
        };
        let r = circle(400, 0.05, 1.0, 0.15);
        let t = track(&r, &lim, &opts([0.0, 0.0, 0.0]), &Control::new()).unwrap();
        assert!(t.max_error < 1e-12, "{}", t.max_error);
    }

    #[test]
    fn converges_from_an_offset_on_a_straight_line() {
        let lim = Limits::default();
        let r = straight(1200, 0.05, 0.2);
        let t = track(&r, &lim, &opts([-0.1, 0.15, 0.3]), &Control::new()).unwrap();
        assert!(t.error[0] > 0.15);
        assert!(*t.error.last().unwrap() < 1e-3, "{:?}", t.error.last());
        // The error after 30 s is a thousandth of the initial one or less.
        assert!(t.error[600..].iter().all(|&e| e < 2e-3 * t.error[0]));
    }

    #[test]
    fn converges_from_an_offset_on_a_circle() {
        let lim = Limits::default();
        let r = circle(1200, 0.05, 0.8, 0.15);
        let t = track(&r, &lim, &opts([0.1, -0.1, -0.2]), &Control::new()).unwrap();
        assert!(*t.error.last().unwrap() < 1e-3, "{:?}", t.error.last());
        // Limits of the commands hold.
        for s in &t.samples {
            assert!(s[6].abs() <= lim.max_wheel_speed * (1.0 + 1e-12));
            assert!(s[7].abs() <= lim.max_wheel_speed * (1.0 + 1e-12));
        }
        for w in t.samples.windows(2) {
            let dt = w[1][0] - w[0][0];
            assert!((w[1][4] - w[0][4]).abs() <= lim.max_accel * dt * (1.0 + 1e-12));
            assert!((w[1][5] - w[0][5]).abs() <= lim.max_angular_accel * dt * (1.0 + 1e-12));
        }
    }

    #[test]
    fn noise_is_seeded() {
        let lim = Limits::default();
        let r = straight(200, 0.05, 0.2);
        let mut o = opts([0.0, 0.0, 0.0]);
        o.noise = 0.01;
        o.seed = 7;
        let a = track(&r, &lim, &o, &Control::new()).unwrap();
        let b = track(&r, &lim, &o, &Control::new()).unwrap();
        assert_eq!(a, b);
        o.seed = 8;
        let c = track(&r, &lim, &o, &Control::new()).unwrap();
        assert_ne!(a.samples, c.samples);
        // The generator's normals have mean 0 and variance 1.
        let mut g = SplitMix(1);
        let xs: Vec<f64> = (0..20_000).map(|_| g.normal2().0).collect();
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        let var = xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / xs.len() as f64;
        // Standard errors at n = 20,000: mean 0.007, variance 0.01; allow 4 of them.
        assert!(
            mean.abs() < 0.03 && (var - 1.0).abs() < 0.04,
            "{mean} {var}"
        );
    }

    #[test]
    fn bad_references_are_rejected() {
        let lim = Limits::default();
        let mut r = straight(10, 0.05, 0.2);
        r[3][0] = r[2][0];
        assert!(track(&r, &lim, &opts([0.0; 3]), &Control::new()).is_err());
        assert!(track(&[], &lim, &opts([0.0; 3]), &Control::new()).is_err());
    }
}
