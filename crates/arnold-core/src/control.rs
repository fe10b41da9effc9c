//! Cancellation and progress for long computations, shared between the worker threads and the
//! caller (the Python bindings poll it to honour Ctrl-C and to show progress).

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use crate::error::{Error, Result};

/// Steps of work between two cancellation checks in the inner loops (integration steps of one
/// trajectory, reflections, Lyapunov steps): an atomic load every 4,096 steps, well under a
/// millisecond of work on any path, so a cancel is seen within about a millisecond of a worker's
/// time whatever the shape of the work.
pub const CHECK_EVERY: usize = 4096;

/// A cancel flag plus a progress counter `done / total` (units are the computation's own: starts
/// for the candidate search, sections for the planner, steps for long integrations).
#[derive(Debug, Default)]
pub struct Control {
    cancelled: AtomicBool,
    done: AtomicU64,
    total: AtomicU64,
}

impl Control {
    pub fn new() -> Self {
        Self::default()
    }

    /// Asks the computation to stop at its next check (within [`CHECK_EVERY`] steps of work).
    pub fn cancel(&self) {
        self.cancelled.store(true, Ordering::Relaxed);
    }

    pub fn is_cancelled(&self) -> bool {
        self.cancelled.load(Ordering::Relaxed)
    }

    /// `Err(Error::Cancelled)` once [`Control::cancel`] was called.
    #[inline]
    pub fn check(&self) -> Result<()> {
        if self.is_cancelled() {
            Err(Error::Cancelled)
        } else {
            Ok(())
        }
    }

    /// [`Control::check`] at every [`CHECK_EVERY`]-th value of the step counter `i` (cheap enough
    /// for any inner loop).
    #[inline(always)]
    pub fn check_at(&self, i: usize) -> Result<()> {
        if i.is_multiple_of(CHECK_EVERY) {
            self.check()
        } else {
            Ok(())
        }
    }

    pub fn set_total(&self, total: u64) {
        self.total.store(total, Ordering::Relaxed);
    }

    pub fn advance(&self, by: u64) {
        self.done.fetch_add(by, Ordering::Relaxed);
    }

    /// `(done, total)`.
    pub fn progress(&self) -> (u64, u64) {
        (
            self.done.load(Ordering::Relaxed),
            self.total.load(Ordering::Relaxed),
        )
    }
}

/// A control nobody cancels, for the infallible entry points.
#[cfg(test)]
pub(crate) fn never() -> &'static Control {
    static NEVER: Control = Control {
        cancelled: AtomicBool::new(false),
        done: AtomicU64::new(0),
        total: AtomicU64::new(0),
    };
    &NEVER
}
