//! The 6-D chaotic robot of Eq. 4: the Arnold flow `(x, y, z)`, the position `(x_r, y_r)` and the
//! heading θ of a two-wheeled robot whose wheel speeds (Eq. 5) steer θ onto the flow's heading
//! variable.
//!
//! Eq. 4 writes the position rates with `cos z`, `sin z` and adds `θ̇ = ω`; read as a robot whose
//! heading is steered by the flow, the wheels are commanded with `v` and
//! `ω = ż + k · wrap(z − θ)` (z: the heading variable; k: a heading gain), so θ follows z. The
//! wheel speeds `v ∓ ωL/2` are then scaled onto the wheel-speed limit keeping their ratio, and the
//! position moves along θ. While the limit does not bind and θ starts at z, θ equals z to the
//! last bit and the path is that of Eq. 6; where it binds, θ lags the flow and the path departs
//! from Eq. 6. Evaluated with std sin/cos (the exact mode of Eq. 6) whatever the robot's mode.

use super::kinematics::DiffDrive;
use super::wrap_angle;
use crate::dynamics::{Flow, Robot};
use crate::error::{positive, Result};
use crate::integrate::Rhs;

/// The wheels of the 6-D robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChaoticDrive {
    /// `L` (the robot's length unit).
    pub wheel_base: f64,
    /// Largest wheel speed (length units per time unit).
    pub max_wheel_speed: f64,
    /// Heading gain k (1 / time unit).
    pub gain: f64,
}

impl ChaoticDrive {
    pub fn new(wheel_base: f64, max_wheel_speed: f64, gain: f64) -> Result<Self> {
        Ok(ChaoticDrive {
            wheel_base: positive("wheel_base", wheel_base)?,
            max_wheel_speed: positive("max_wheel_speed", max_wheel_speed)?,
            gain: positive("gain", gain)?,
        })
    }

    /// Wheel speeds `(v_l, v_r)` and the body speeds `(v, ω)` they give in state `s`.
    #[inline]
    fn command(&self, f_heading: f64, z: f64, theta: f64, speed: f64) -> ([f64; 2], f64, f64) {
        let wd = f_heading + self.gain * wrap_angle(z - theta);
        let base = DiffDrive {
            wheel_base: self.wheel_base,
        };
        let (vl, vr) = base.wheels(speed, wd);
        let m = vl.abs().max(vr.abs());
        let scale = if m > self.max_wheel_speed {
            self.max_wheel_speed / m
        } else {
            1.0
        };
        ([scale * vl, scale * vr], scale * speed, scale * wd)
    }
}

struct Rhs6<'a, F: Flow> {
    flow: &'a F,
    heading: usize,
    speed: f64,
    drive: &'a ChaoticDrive,
}

impl<F: Flow> Rhs<6> for Rhs6<'_, F> {
    #[inline(always)]
    fn eval(&self, s: &[f64; 6], out: &mut [f64; 6]) {
        let f = self.flow.rhs(&[s[0], s[1], s[2]]);
        let (_, v, w) = self
            .drive
            .command(f[self.heading], s[self.heading], s[5], self.speed);
        out[0] = f[0];
        out[1] = f[1];
        out[2] = f[2];
        out[3] = v * s[5].cos();
        out[4] = v * s[5].sin();
        out[5] = w;
    }
}

/// States `(x, y, z, x_r, y_r, θ)` for `n` steps of the robot's integrator and step (`n + 1`
/// rows; θ starts at the heading variable) and the wheel speeds `(v_l, v_r)` at each state.
pub fn chaotic_states<F: Flow>(
    robot: &Robot<F>,
    drive: &ChaoticDrive,
    start: [f64; 2],
    n: usize,
) -> (Vec<[f64; 6]>, Vec<[f64; 2]>) {
    let h = robot.heading.index();
    let s5 = robot.initial_state(start);
    let mut s = [s5[0], s5[1], s5[2], s5[3], s5[4], s5[h]];
    let rhs = Rhs6 {
        flow: &robot.flow,
        heading: h,
        speed: robot.speed,
        drive,
    };
    let wheels_at = |s: &[f64; 6]| {
        let f = robot.flow.rhs(&[s[0], s[1], s[2]]);
        drive.command(f[h], s[h], s[5], robot.speed).0
    };
    let mut states = Vec::with_capacity(n + 1);
    let mut wheels = Vec::with_capacity(n + 1);
    states.push(s);
    wheels.push(wheels_at(&s));
    for _ in 0..n {
        robot.integrator.step(&rhs, &mut s, robot.step);
        states.push(s);
        wheels.push(wheels_at(&s));
    }
    (states, wheels)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::Heading;
    use crate::integrate::Mode;

    #[test]
    fn loose_wheels_give_eq6_bit_for_bit() {
        for heading in [Heading::X, Heading::Y, Heading::Z] {
            let robot = Robot {
                heading,
                mode: Mode::Exact,
                ..Robot::default()
            };
            let drive = ChaoticDrive::new(0.5, 100.0, 10.0).unwrap();
            let (s6, _) = chaotic_states(&robot, &drive, [1.0, 2.0], 3000);
            let s5 = robot.states([1.0, 2.0], 3000);
            for (a, b) in s6.iter().zip(&s5) {
                assert_eq!(&a[..5], &b[..]);
                assert_eq!(a[5], a[heading.index()]);
            }
        }
    }

    #[test]
    fn tight_wheels_respect_the_limit_and_lag() {
        let robot = Robot::default();
        // |ż| ≤ 1, so |ω| L/2 reaches 0.25 and v + ωL/2 = 1.25 > 1.1 at times.
        let drive = ChaoticDrive::new(0.5, 1.1, 10.0).unwrap();
        let (s6, wh) = chaotic_states(&robot, &drive, [1.0, 2.0], 2000);
        assert!(wh
            .iter()
            .all(|w| w[0].abs() <= 1.1 * (1.0 + 1e-15) && w[1].abs() <= 1.1 * (1.0 + 1e-15)));
        let bound = wh
            .iter()
            .filter(|w| w[1].abs().max(w[0].abs()) > 1.1 - 1e-12);
        assert!(bound.count() > 0);
        let lag = s6.iter().map(|s| (s[5] - s[2]).abs()).fold(0.0, f64::max);
        assert!(lag > 1e-6, "{lag}");
        // Eq. 5 holds for the recorded wheels: v = (v_r + v_l)/2 never exceeds the nominal speed.
        assert!(wh
            .iter()
            .all(|w| 0.5 * (w[0] + w[1]) <= robot.speed + 1e-15));
    }
}
