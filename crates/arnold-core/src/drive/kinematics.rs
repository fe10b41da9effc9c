//! The two-wheeled robot of Eqs. 4–5: `v = (v_r + v_l)/2`, `ω = (v_r − v_l)/L`, and the unicycle
//! `ẋ = v cos θ`, `ẏ = v sin θ`, `θ̇ = ω` integrated exactly over a step with constant wheel speeds.

/// A differential-drive base of wheel base `L` (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiffDrive {
    pub wheel_base: f64,
}

impl DiffDrive {
    /// Eq. 5: body speeds `(v, ω)` from wheel speeds `(v_l, v_r)`.
    #[inline]
    pub fn body(&self, vl: f64, vr: f64) -> (f64, f64) {
        (0.5 * (vr + vl), (vr - vl) / self.wheel_base)
    }

    /// Eq. 5 inverted: wheel speeds `(v_l, v_r)` from `(v, ω)`.
    #[inline]
    pub fn wheels(&self, v: f64, w: f64) -> (f64, f64) {
        let half = 0.5 * w * self.wheel_base;
        (v - half, v + half)
    }

    /// The pose `(x, y, θ)` after `dt` at constant wheel speeds: a straight line if `ω = 0`, else
    /// an arc of radius `v/ω` (a turn in place if `v = 0`). Exact, not a numerical integration.
    #[inline]
    pub fn step(&self, pose: [f64; 3], vl: f64, vr: f64, dt: f64) -> [f64; 3] {
        let (v, w) = self.body(vl, vr);
        advance(pose, v, w, dt)
    }
}

/// The unicycle moved for `dt` at constant `(v, ω)`, exactly. For small `ω dt` the arc formula
/// loses digits, so it is written with `sinc`-like factors that stay accurate down to `ω = 0`.
#[inline]
pub fn advance(pose: [f64; 3], v: f64, w: f64, dt: f64) -> [f64; 3] {
    let [x, y, th] = pose;
    let dth = w * dt;
    // Chord length v dt · sin(dθ/2)/(dθ/2), along the mid heading θ + dθ/2.
    let half = 0.5 * dth;
    let f = if half.abs() < 1e-4 {
        1.0 - half * half / 6.0
    } else {
        half.sin() / half
    };
    let chord = v * dt * f;
    let mid = th + half;
    [x + chord * mid.cos(), y + chord * mid.sin(), th + dth]
}

#[cfg(test)]
mod tests {
    use super::*;

    const L: f64 = 0.16;

    #[test]
    fn eq5_round_trip() {
        let b = DiffDrive { wheel_base: L };
        let (vl, vr) = b.wheels(0.2, 1.5);
        let (v, w) = b.body(vl, vr);
        assert!((v - 0.2).abs() < 1e-15 && (w - 1.5).abs() < 1e-14);
        assert!((vr - vl - 1.5 * L).abs() < 1e-15);
    }

    #[test]
    fn straight_line_closed_form() {
        let b = DiffDrive { wheel_base: L };
        let th = 0.7;
        let mut p = [1.0, 2.0, th];
        for _ in 0..100 {
            p = b.step(p, 0.2, 0.2, 0.05);
        }
        // 100 steps of 0.05 s at 0.2 m/s: 1 m along θ.
        assert!((p[0] - (1.0 + th.cos())).abs() < 1e-12);
        assert!((p[1] - (2.0 + th.sin())).abs() < 1e-12);
        assert_eq!(p[2], th);
    }

    #[test]
    fn circle_of_known_radius() {
        // v_r, v_l = ω (R ± L/2): a circle of radius R about the centre left of the start.
        let b = DiffDrive { wheel_base: L };
        let (r, w) = (0.5, 0.4);
        let (vl, vr) = (w * (r - L / 2.0), w * (r + L / 2.0));
        let mut p = [0.0, 0.0, 0.0];
        let dt = 0.01;
        let n = 1000;
        for k in 1..=n {
            p = b.step(p, vl, vr, dt);
            let t = k as f64 * dt;
            let (ex, ey) = (r * (w * t).sin(), r * (1.0 - (w * t).cos()));
            assert!(
                (p[0] - ex).abs() < 1e-12 && (p[1] - ey).abs() < 1e-12,
                "step {k}"
            );
            // Distance to the centre (0, R) stays R.
            assert!((p[0].hypot(p[1] - r) - r).abs() < 1e-12);
        }
        assert!((p[2] - w * n as f64 * dt).abs() < 1e-12);
    }

    #[test]
    fn turn_in_place() {
        let b = DiffDrive { wheel_base: L };
        let mut p = [3.0, -1.0, 0.1];
        for _ in 0..50 {
            p = b.step(p, -0.1, 0.1, 0.02);
        }
        assert_eq!([p[0], p[1]], [3.0, -1.0]);
        // ω = 0.2 / L for 1 s.
        assert!((p[2] - (0.1 + 0.2 / L)).abs() < 1e-12);
    }

    #[test]
    fn small_turn_rates_join_the_straight_line() {
        for w in [1e-9, 1e-6, 1e-5, 1e-3] {
            let a = advance([0.0, 0.0, 0.3], 0.2, w, 0.05);
            let (r, th) = (0.2 / w, 0.3);
            let ex = r * ((th + w * 0.05).sin() - th.sin());
            let ey = -r * ((th + w * 0.05).cos() - th.cos());
            // The reference formula cancels badly at small ω; tolerate its own rounding.
            let tol = 1e-15 * r + 1e-15;
            assert!(
                (a[0] - ex).abs() <= tol && (a[1] - ey).abs() <= tol,
                "w = {w}"
            );
        }
    }
}
