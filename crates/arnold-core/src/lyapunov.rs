//! Lyapunov exponents of a flow by the Benettin / QR method on the tangent dynamics: the flow and
//! a 3 × 3 tangent matrix are integrated together with RK4 and re-orthonormalised by QR; the
//! exponents are the time averages of `ln |R_ii|`.

use nalgebra::Matrix3;

use crate::control::Control;
use crate::dynamics::Flow;
use crate::error::{finite, positive, Error, Result};
use crate::integrate::{Integrator, Rhs};
use crate::simulate::check_state;

/// Settings of the estimate. Defaults: step 0.01, transient 100, averaging time 2000,
/// re-orthonormalisation every 10 steps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LyapunovOptions {
    pub step: f64,
    pub transient: f64,
    pub time: f64,
    pub renormalize_every: usize,
}

impl Default for LyapunovOptions {
    fn default() -> Self {
        LyapunovOptions {
            step: 0.01,
            transient: 100.0,
            time: 2000.0,
            renormalize_every: 10,
        }
    }
}

/// The largest number of RK4 steps one estimate may take.
pub const MAX_LYAPUNOV_STEPS: u128 = 1_000_000_000;

impl LyapunovOptions {
    pub fn validate(&self) -> Result<()> {
        positive("step", self.step)?;
        finite("transient", self.transient)?;
        if self.transient < 0.0 {
            return Err(Error::invalid(
                "transient",
                self.transient,
                "a finite number >= 0",
            ));
        }
        positive("time", self.time)?;
        if self.renormalize_every < 1 {
            return Err(Error::invalid(
                "renormalize_every",
                self.renormalize_every,
                "an integer >= 1",
            ));
        }
        crate::error::within_limit(
            "Lyapunov steps (transient / step + time / step; a fixed limit)",
            self.work().min(1e30) as u128,
            MAX_LYAPUNOV_STEPS,
        )?;
        Ok(())
    }

    /// Steps of the transient (`transient / step`, rounded).
    fn transient_steps(&self) -> f64 {
        (self.transient / self.step).round()
    }

    /// Steps of the average: `time / step` rounded, at least one. A `renormalize_every` longer
    /// than the run renormalises once, at its end (the run is not stretched to the interval).
    fn average_steps(&self) -> f64 {
        (self.time / self.step).round().max(1.0)
    }

    /// The RK4 steps an estimate takes: what the step limit counts.
    fn work(&self) -> f64 {
        self.transient_steps() + self.average_steps()
    }
}

/// The flow together with its variational equation `Q' = J(u) Q`, as one 12-D system.
struct Tangent<'a, F: Flow>(&'a F);

impl<F: Flow> Rhs<12> for Tangent<'_, F> {
    fn eval(&self, s: &[f64; 12], out: &mut [f64; 12]) {
        let u = [s[0], s[1], s[2]];
        let f = self.0.rhs(&u);
        let j = self.0.jacobian(&u);
        out[..3].copy_from_slice(&f);
        // Q is stored row-major in s[3..12].
        for r in 0..3 {
            for c in 0..3 {
                out[3 + 3 * r + c] = (0..3).map(|k| j[r][k] * s[3 + 3 * k + c]).sum();
            }
        }
    }
}

/// The three Lyapunov exponents of `flow` from `u0`, largest first, per unit time.
pub fn lyapunov_exponents<F: Flow>(
    flow: &F,
    u0: [f64; 3],
    opts: &LyapunovOptions,
) -> Result<[f64; 3]> {
    lyapunov_exponents_with(flow, u0, opts, &Control::new())
}

/// [`lyapunov_exponents`] polling `control` every
/// [`CHECK_EVERY`](crate::control::CHECK_EVERY) steps (cancel; progress in steps).
pub fn lyapunov_exponents_with<F: Flow>(
    flow: &F,
    u0: [f64; 3],
    opts: &LyapunovOptions,
    control: &Control,
) -> Result<[f64; 3]> {
    opts.validate()?;
    for (name, v) in ["x0", "y0", "z0"].into_iter().zip(u0) {
        finite(name, v)?;
    }
    let rhs = Tangent(flow);
    let mut s = [0.0; 12];
    s[..3].copy_from_slice(&u0);
    let mut u = s;
    // Both counts are within MAX_LYAPUNOV_STEPS (validated), so they fit a usize.
    let transient_steps = opts.transient_steps() as usize;
    for i in 0..transient_steps {
        control.check_at(i)?;
        Integrator::Rk4.step(&rhs, &mut u, opts.step);
        check_state(i + 1, &u)?;
    }
    s[..3].copy_from_slice(&u[..3]);
    for i in 0..3 {
        s[3 + 4 * i] = 1.0;
    }
    let steps = opts.average_steps() as usize;
    control.set_total(steps as u64);
    let mut sums = [0.0; 3];
    let mut elapsed = 0.0;
    let mut done = 0;
    while done < steps {
        let chunk = opts.renormalize_every.min(steps - done);
        for i in done..done + chunk {
            control.check_at(i)?;
            Integrator::Rk4.step(&rhs, &mut s, opts.step);
            let step = transient_steps + i + 1;
            check_state(step, &[s[0], s[1], s[2]])?;
            if !s[3..].iter().all(|v| v.is_finite()) {
                // The orbit is finite, so the tangent vectors overflowed between renormalisations.
                return Err(Error::invalid(
                    "renormalize_every",
                    opts.renormalize_every,
                    format!(
                        "fewer steps between re-orthonormalisations: the tangent vectors overflowed \
                         {} steps after the last one",
                        i + 1 - done
                    ),
                ));
            }
        }
        done += chunk;
        elapsed += chunk as f64 * opts.step;
        control.advance(chunk as u64);
        if control.is_cancelled() {
            return Err(Error::Cancelled);
        }
        let q = Matrix3::from_row_slice(&s[3..12]);
        let qr = q.qr();
        let (qm, r) = (qr.q(), qr.r());
        for i in 0..3 {
            sums[i] += r[(i, i)].abs().ln();
        }
        // Keep the signs consistent with |R_ii| so Q stays a rotation of the tangent frame.
        for c in 0..3 {
            let sign = if r[(c, c)] < 0.0 { -1.0 } else { 1.0 };
            for rr in 0..3 {
                s[3 + 3 * rr + c] = sign * qm[(rr, c)];
            }
        }
        check_state(transient_steps + done, &s)?;
    }
    let mut out = sums.map(|v| v / elapsed);
    out.sort_by(|a, b| b.total_cmp(a));
    Ok(out)
}
