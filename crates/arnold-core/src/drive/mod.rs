//! Paths a real differential-drive robot can drive: the two-wheeled robot of the paper's Eqs. 4–5
//! (`v = (v_r + v_l)/2`, `ω = (v_r − v_l)/L`), a timed trajectory from a planned polyline under
//! wheel-speed and acceleration limits, closed-loop tracking of it, and the 6-D chaotic robot of
//! Eq. 4.
//!
//! - [`kinematics`]: the wheel–body relation of Eq. 5 and the exact motion of the unicycle over a
//!   step with constant wheel speeds;
//! - [`geometry`]: the plan simplified within a tolerance, corners rounded with curvature-continuous
//!   clothoid pairs or turned in place;
//! - [`timing`]: the limits turned into a time-optimal speed profile and sampled at a fixed rate;
//! - [`track`]: Kanayama's tracking controller driving the robot of Eqs. 4–5 (with seeded wheel
//!   noise) along a reference;
//! - [`chaotic`]: the 6-D chaotic robot of Eq. 4 (the Arnold flow steering θ through the wheels).
//!
//! Units are SI (m, s, rad) in the plan's frame (x right, y up, yaw counter-clockwise from +x).

pub mod chaotic;
pub mod geometry;
pub mod kinematics;
pub mod timing;
pub mod track;

pub use chaotic::{chaotic_states, ChaoticDrive};
pub use geometry::{build_reference, Corners, Move, Reference, Segment};
pub use kinematics::DiffDrive;
pub use timing::{time_reference, Timed, TimingOptions};
pub use track::{track, Gains, TrackOptions, Tracked};

use crate::error::{positive, Error, Result};

/// The limits of a differential-drive base.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Distance between the wheels `L` (m).
    pub wheel_base: f64,
    /// Largest wheel speed |v_l|, |v_r| (m/s).
    pub max_wheel_speed: f64,
    /// Largest |dv/dt| (m/s²).
    pub max_accel: f64,
    /// Largest |dω/dt| (rad/s²).
    pub max_angular_accel: f64,
    /// Smallest radius of a rounded corner (m); `None`: half the wheel base (where the inner wheel
    /// stops).
    pub min_turn_radius: Option<f64>,
}

impl Default for Limits {
    /// A TurtleBot3 Burger: wheel base 0.160 m, wheel speed 0.22 m/s; accelerations 0.5 m/s² and
    /// 2.0 rad/s² (gentle values of our choosing: the maker publishes none).
    fn default() -> Self {
        Limits {
            wheel_base: 0.160,
            max_wheel_speed: 0.22,
            max_accel: 0.5,
            max_angular_accel: 2.0,
            min_turn_radius: None,
        }
    }
}

impl Limits {
    /// Validated constructor: every value finite and > 0.
    pub fn new(
        wheel_base: f64,
        max_wheel_speed: f64,
        max_accel: f64,
        max_angular_accel: f64,
        min_turn_radius: Option<f64>,
    ) -> Result<Self> {
        Ok(Limits {
            wheel_base: positive("wheel_base", wheel_base)?,
            max_wheel_speed: positive("max_wheel_speed", max_wheel_speed)?,
            max_accel: positive("max_accel", max_accel)?,
            max_angular_accel: positive("max_angular_accel", max_angular_accel)?,
            min_turn_radius: match min_turn_radius {
                None => None,
                Some(r) => Some(positive("min_turn_radius", r)?),
            },
        })
    }

    /// The smallest radius a rounded corner may have.
    pub fn turn_radius(&self) -> f64 {
        self.min_turn_radius.unwrap_or(0.5 * self.wheel_base)
    }

    /// The base of Eq. 5 with this wheel base.
    pub fn base(&self) -> DiffDrive {
        DiffDrive {
            wheel_base: self.wheel_base,
        }
    }

    /// Fastest turn in place (rad/s): both wheels at the limit in opposite directions.
    pub fn max_spin_rate(&self) -> f64 {
        2.0 * self.max_wheel_speed / self.wheel_base
    }
}

/// Wraps an angle to (−π, π].
#[inline]
pub fn wrap_angle(a: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    let mut r = a % two_pi;
    if r <= -std::f64::consts::PI {
        r += two_pi;
    } else if r > std::f64::consts::PI {
        r -= two_pi;
    }
    r
}

pub(crate) fn check_step(name: &'static str, dt: f64) -> Result<f64> {
    positive(name, dt)
}

pub(crate) fn nonneg(name: &'static str, v: f64) -> Result<f64> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(Error::invalid(name, v, "a finite number >= 0"))
    }
}
