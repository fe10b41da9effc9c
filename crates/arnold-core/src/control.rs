//! Cancellation and progress for long computations, shared between the worker threads and the
//! caller (the Python bindings poll it to honour Ctrl-C and to show progress).

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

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

    /// Asks the computation to stop at its next check (within one block of work).
    pub fn cancel(&self) {
        self.cancelled.store(true, Ordering::Relaxed);
    }

    pub fn is_cancelled(&self) -> bool {
        self.cancelled.load(Ordering::Relaxed)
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
