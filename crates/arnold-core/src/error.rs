//! The one error type of the core: every variant carries the data a user needs to act on it.

use std::fmt;

/// Errors raised by the core. `Display` is a sentence that names the parameter, the value and what
/// is accepted, so the bindings can pass it to the user unchanged.
#[derive(Debug, Clone, PartialEq)]
pub enum Error {
    /// A parameter outside its accepted range.
    InvalidParameter {
        name: &'static str,
        value: String,
        expected: String,
    },
    /// A request whose output or working memory would exceed a stated limit. `what` names the
    /// quantity and, where a caller can raise the limit, how (the message advises nothing else).
    TooLarge {
        what: &'static str,
        requested: u128,
        limit: u128,
    },
    /// The integration produced a non-finite state (cannot happen for the bounded Arnold flow with
    /// finite inputs, but other systems may blow up).
    NonFinite { step: usize },
    /// No candidate is left to extend the path with.
    EmptyCandidates,
    /// The caller asked for the work to stop (Ctrl-C from Python).
    Cancelled,
    /// A malformed input file (a map's YAML or image): names the file, the field and the problem.
    InvalidFile {
        file: String,
        field: String,
        problem: String,
    },
    /// A file that cannot be read (`not_found` when it does not exist).
    Io {
        file: String,
        message: String,
        not_found: bool,
    },
}

impl Error {
    /// Shorthand for [`Error::InvalidParameter`].
    pub fn invalid(
        name: &'static str,
        value: impl fmt::Display,
        expected: impl Into<String>,
    ) -> Self {
        Error::InvalidParameter {
            name,
            value: value.to_string(),
            expected: expected.into(),
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::InvalidParameter {
                name,
                value,
                expected,
            } => write!(f, "invalid {name} = {value}: expected {expected}"),
            Error::TooLarge {
                what,
                requested,
                limit,
            } => write!(f, "{what} = {requested} exceeds the limit of {limit}"),
            Error::NonFinite { step } => {
                write!(
                    f,
                    "the integration produced a non-finite state at step {step}"
                )
            }
            // The binding says why (it knows the set's threshold and seeding) before this is
            // reached; the core has nothing to advise.
            Error::EmptyCandidates => write!(f, "the candidate set is empty"),
            Error::Cancelled => write!(f, "the computation was cancelled"),
            Error::InvalidFile {
                file,
                field,
                problem,
            } => write!(f, "invalid map file {file}: {field}: {problem}"),
            Error::Io { file, message, .. } => write!(f, "cannot read {file}: {message}"),
        }
    }
}

impl std::error::Error for Error {}

impl Error {
    /// Shorthand for [`Error::InvalidFile`].
    pub fn file(file: &std::path::Path, field: &str, problem: impl Into<String>) -> Self {
        Error::InvalidFile {
            file: file.display().to_string(),
            field: field.to_string(),
            problem: problem.into(),
        }
    }

    /// [`Error::Io`] from an I/O error on `file`.
    pub fn io(file: &std::path::Path, e: &std::io::Error) -> Self {
        Error::Io {
            file: file.display().to_string(),
            message: e.to_string(),
            not_found: e.kind() == std::io::ErrorKind::NotFound,
        }
    }
}
/// The most points one trajectory, mirror run or plan returns unless the caller raises the limit.
pub const DEFAULT_MAX_POINTS: u64 = 50_000_000;

/// Result alias of the core.
pub type Result<T> = std::result::Result<T, Error>;

/// Checks that `value` is finite and strictly positive.
pub fn positive(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(Error::invalid(name, value, "a finite number > 0"))
    }
}

/// Checks that `value` is finite.
pub fn finite(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(Error::invalid(name, value, "a finite number"))
    }
}

/// Checks that `value` lies in [0, 1].
pub fn unit_interval(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && (0.0..=1.0).contains(&value) {
        Ok(value)
    } else {
        Err(Error::invalid(name, value, "a number in [0, 1]"))
    }
}

/// Checks that an integer from an outside caller (signed, so a negative value gets this message
/// rather than an overflow) is at least `minimum`, and returns it as a count.
pub fn count(name: &'static str, value: i64, minimum: usize) -> Result<usize> {
    match usize::try_from(value) {
        Ok(v) if v >= minimum => Ok(v),
        _ => Err(Error::invalid(
            name,
            value,
            format!("an integer >= {minimum}"),
        )),
    }
}

/// [`count`] for a value already held as `usize` (Rust callers of validated structs).
pub fn count_usize(name: &'static str, value: usize, minimum: usize) -> Result<usize> {
    count(name, i64::try_from(value).unwrap_or(i64::MAX), minimum).map(|_| value)
}

/// Checks that `requested <= limit`.
pub fn within_limit(what: &'static str, requested: u128, limit: u128) -> Result<()> {
    if requested <= limit {
        Ok(())
    } else {
        Err(Error::TooLarge {
            what,
            requested,
            limit,
        })
    }
}
