//! The package's rayon thread pool, safe across `fork`.
//!
//! A forked child inherits the memory of the parent's thread pool but none of its threads, so the
//! first parallel call in the child would wait forever for workers that do not exist (Python's
//! `multiprocessing` forks by default on Linux). The pool is therefore owned here, tagged with the
//! id of the process that built it: a process whose id differs (a forked child) builds its own
//! pool on first use and never touches the inherited one (which is leaked, not dropped, as
//! dropping it would signal threads that are not there). Results do not depend on the pool: every
//! parallel computation of the crate gives the same bits for any thread count.

use std::sync::atomic::{AtomicPtr, Ordering};

use rayon::{ThreadPool, ThreadPoolBuilder};

use crate::error::{Error, Result};

/// A pool and the id of the process that built it.
struct Owned {
    pid: u32,
    pool: ThreadPool,
}

/// The current pool (leaked, so a `&'static` to it stays valid).
static POOL: AtomicPtr<Owned> = AtomicPtr::new(std::ptr::null_mut());

/// The pool of this process (default size: `RAYON_NUM_THREADS`, else the number of CPUs), built
/// on first use and again in a forked child.
pub fn current() -> Result<&'static ThreadPool> {
    let pid = std::process::id();
    let seen = POOL.load(Ordering::Acquire);
    // SAFETY: every pointer stored in POOL comes from `Box::leak` and is never freed.
    if let Some(owned) = unsafe { seen.as_ref() } {
        if owned.pid == pid {
            return Ok(&owned.pool);
        }
    }
    let pool = ThreadPoolBuilder::new()
        .build()
        .map_err(|e| Error::invalid("threads", "None", format!("a usable thread pool ({e})")))?;
    let fresh: *mut Owned = Box::leak(Box::new(Owned { pid, pool }));
    match POOL.compare_exchange(seen, fresh, Ordering::AcqRel, Ordering::Acquire) {
        // SAFETY: as above.
        Ok(_) => Ok(unsafe { &(*fresh).pool }),
        Err(other) => {
            // Another thread of this process installed a pool first: use it (a pool built and
            // never used is dropped here, in the process that owns its threads).
            // SAFETY: `fresh` was leaked above and never shared.
            drop(unsafe { Box::from_raw(fresh) });
            // SAFETY: as above.
            match unsafe { other.as_ref() } {
                Some(owned) if owned.pid == pid => Ok(&owned.pool),
                _ => current(),
            }
        }
    }
}

/// Runs `f` on a pool of `threads` threads (`None`: the process's pool, see [`current`]).
pub fn install<T: Send>(threads: Option<usize>, f: impl FnOnce() -> T + Send) -> Result<T> {
    match threads {
        None => Ok(current()?.install(f)),
        Some(0) => Err(Error::invalid("threads", 0, "an integer >= 1 or None")),
        Some(t) => {
            let pool = ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .map_err(|e| {
                    Error::invalid("threads", t, format!("a usable thread count ({e})"))
                })?;
            Ok(pool.install(f))
        }
    }
}
