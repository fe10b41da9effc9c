//! Runtime choice of the instruction set, on stable Rust: `is_x86_feature_detected!` once, then
//! `#[target_feature]` entry points that monomorphise a generic [`Job`] for the chosen
//! [`Simd`] token.

use std::sync::atomic::{AtomicU8, Ordering};
use std::sync::OnceLock;

use super::simd::{Scalar, Simd};
use crate::error::{Error, Result};

/// An instruction-set path of the fast kernels. Every path gives bit-identical results; they differ
/// only in speed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Path {
    /// Portable scalar code: fused multiply-adds through `f64::mul_add`, compiled to the FMA
    /// instruction where the CPU has it and otherwise a library call (exact, but then fast mode
    /// is slower than exact mode).
    Scalar,
    /// AVX2 + FMA, 4 lanes.
    Avx2,
    /// AVX-512 F/DQ/VL (+ AVX2, FMA), 8 lanes.
    Avx512,
}

impl Path {
    /// Every path, slowest first.
    pub const ALL: [Path; 3] = [Path::Scalar, Path::Avx2, Path::Avx512];

    /// Parses `"scalar"`, `"avx2"` or `"avx512"`.
    pub fn parse(s: &str) -> Result<Path> {
        match s {
            "scalar" => Ok(Path::Scalar),
            "avx2" => Ok(Path::Avx2),
            "avx512" => Ok(Path::Avx512),
            _ => Err(Error::invalid(
                "simd path",
                format!("{s:?}"),
                "one of \"scalar\", \"avx2\", \"avx512\"",
            )),
        }
    }

    pub fn as_str(self) -> &'static str {
        match self {
            Path::Scalar => "scalar",
            Path::Avx2 => "avx2",
            Path::Avx512 => "avx512",
        }
    }

    /// Whether this CPU can run the path (detected once).
    pub fn is_supported(self) -> bool {
        match self {
            Path::Scalar => true,
            Path::Avx2 => features().0,
            Path::Avx512 => features().1,
        }
    }

    /// The f64 lanes of one vector of the path.
    pub fn lanes(self) -> usize {
        match self {
            Path::Scalar => 1,
            Path::Avx2 => 4,
            Path::Avx512 => 8,
        }
    }
}

impl std::fmt::Display for Path {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// `(avx2 + fma + popcnt, avx512 f/dq/vl + the former, fma)`, detected once.
fn features() -> (bool, bool, bool) {
    static F: OnceLock<(bool, bool, bool)> = OnceLock::new();
    *F.get_or_init(|| {
        #[cfg(target_arch = "x86_64")]
        {
            let avx2 = is_x86_feature_detected!("avx2")
                && is_x86_feature_detected!("fma")
                && is_x86_feature_detected!("popcnt");
            let avx512 = avx2
                && is_x86_feature_detected!("avx512f")
                && is_x86_feature_detected!("avx512dq")
                && is_x86_feature_detected!("avx512vl");
            (avx2, avx512, is_x86_feature_detected!("fma"))
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            (false, false, false)
        }
    })
}

/// The fastest path this CPU supports.
pub fn detected_path() -> Path {
    match features() {
        (_, true, _) => Path::Avx512,
        (true, false, _) => Path::Avx2,
        _ => Path::Scalar,
    }
}

/// Every path this CPU supports, slowest first.
pub fn supported_paths() -> Vec<Path> {
    Path::ALL.into_iter().filter(|p| p.is_supported()).collect()
}

/// 0: not forced; otherwise 1 + index in [`Path::ALL`].
static FORCED: AtomicU8 = AtomicU8::new(0);

fn encode(p: Option<Path>) -> u8 {
    match p {
        None => 0,
        Some(Path::Scalar) => 1,
        Some(Path::Avx2) => 2,
        Some(Path::Avx512) => 3,
    }
}

fn decode(v: u8) -> Option<Path> {
    match v {
        1 => Some(Path::Scalar),
        2 => Some(Path::Avx2),
        3 => Some(Path::Avx512),
        _ => None,
    }
}

/// The path named by the environment variable `ARNOLD_SIMD` (`scalar`, `avx2`, `avx512`; `auto`
/// or unset: none), read once. A value that is unknown or not supported by this CPU is ignored.
pub fn env_path() -> Option<Path> {
    static ENV: OnceLock<Option<Path>> = OnceLock::new();
    *ENV.get_or_init(|| parse_env(std::env::var("ARNOLD_SIMD").ok().as_deref()))
}

/// The meaning of a value of `ARNOLD_SIMD` (see [`env_path`]).
pub(crate) fn parse_env(value: Option<&str>) -> Option<Path> {
    value
        .and_then(|v| Path::parse(v.trim()).ok())
        .filter(|p| p.is_supported())
}

/// Forces every later fast-mode computation of the process onto `path` (`None`: back to
/// `ARNOLD_SIMD`, else the detected path). Fails, changing nothing, if the CPU lacks the path.
///
/// This is process-global (meant for tests and benchmarks): a computation already running keeps
/// the path it started with.
pub fn set_forced_path(path: Option<Path>) -> Result<()> {
    if let Some(p) = path {
        check(p)?;
    }
    FORCED.store(encode(path), Ordering::SeqCst);
    Ok(())
}

/// An error unless this CPU supports `path`.
pub(crate) fn check(path: Path) -> Result<()> {
    if path.is_supported() {
        return Ok(());
    }
    Err(Error::invalid(
        "simd path",
        path.as_str(),
        format!(
            "a path this CPU supports ({})",
            supported_paths()
                .iter()
                .map(|p| p.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    ))
}

/// The path set by [`set_forced_path`], if any.
pub fn forced_path() -> Option<Path> {
    decode(FORCED.load(Ordering::SeqCst))
}

/// The path fast mode uses now: forced, else `ARNOLD_SIMD`, else detected.
pub fn active_path() -> Path {
    forced_path()
        .or_else(env_path)
        .unwrap_or_else(detected_path)
}

/// A computation generic over the instruction set.
pub(crate) trait Job {
    type Out;
    /// Implementations must be `#[inline(always)]`, so that the body is compiled with the target
    /// features of the dispatching function.
    fn run<S: Simd>(self, s: S) -> Self::Out;
}

/// Runs `job` on `path`. Panics if the CPU does not support `path` (public entry points check).
#[inline]
pub(crate) fn dispatch<J: Job>(path: Path, job: J) -> J::Out {
    assert!(path.is_supported(), "simd path {path} is not supported");
    match path {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: fma was detected. (The same code, with `f64::mul_add` inlined as an instruction
        // rather than a call of the library's fma: the same results, faster.)
        Path::Scalar if features().2 => unsafe { x86::run_scalar_fma(job) },
        Path::Scalar => job.run(Scalar),
        #[cfg(target_arch = "x86_64")]
        // SAFETY: the assert above checked avx2 and fma.
        Path::Avx2 => unsafe { x86::run_avx2(job) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: the assert above checked avx512f/dq/vl, avx2 and fma.
        Path::Avx512 => unsafe { x86::run_avx512(job) },
        #[cfg(not(target_arch = "x86_64"))]
        _ => unreachable!("only the scalar path exists off x86_64"),
    }
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::Job;
    use crate::fast::simd::{Avx2, Avx512, Scalar};

    #[target_feature(enable = "fma")]
    pub(super) fn run_scalar_fma<J: Job>(job: J) -> J::Out {
        job.run(Scalar)
    }

    #[target_feature(enable = "avx2,fma,popcnt")]
    pub(super) fn run_avx2<J: Job>(job: J) -> J::Out {
        // SAFETY: this function is only callable where avx2 and fma are enabled.
        job.run(unsafe { Avx2::new_unchecked() })
    }

    #[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2,fma,popcnt")]
    pub(super) fn run_avx512<J: Job>(job: J) -> J::Out {
        // SAFETY: this function is only callable where the avx512 features are enabled.
        job.run(unsafe { Avx512::new_unchecked() })
    }
}
