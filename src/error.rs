//! The crate's typed error.

use thiserror::Error;

/// Everything that can go wrong in `delaystab`.
///
/// Variants name *what* is wrong so the command line can print it and exit with status 2
/// for bad input ([`Error::is_input_error`]).
#[derive(Debug, Error, Clone, PartialEq)]
pub enum Error {
    /// A plant or other expression could not be parsed.
    #[error("parse error at position {position}: {message}")]
    Parse {
        /// 0-based character offset into the input where the problem was found.
        position: usize,
        /// What was expected or what is wrong.
        message: String,
    },
    /// A parameter is impossible (negative delay, NaN, zero denominator, ...).
    #[error("invalid parameter `{name}`: {reason}")]
    InvalidParameter {
        /// The parameter's name as the user wrote it.
        name: String,
        /// Why it is rejected.
        reason: String,
    },
    /// The transfer function is not strictly proper.
    #[error(
        "transfer function is not strictly proper (numerator degree {num_degree}, denominator degree {den_degree}){}",
        if num_degree == den_degree { ": a biproper G(s)e^(-τs) gives a neutral delay equation, which is not supported" } else { "" }
    )]
    NotStrictlyProper {
        /// Degree of the numerator.
        num_degree: usize,
        /// Degree of the denominator.
        den_degree: usize,
    },
    /// A scenario (TOML) file is invalid; `key` names the offending entry.
    #[error("scenario: `{key}`: {message}")]
    Scenario {
        /// Dotted key path, e.g. `controller.poles`.
        key: String,
        /// What is wrong with it.
        message: String,
    },
    /// A design problem has no solution (uncontrollable pair, poles not conjugate-closed, ...).
    #[error("design: {0}")]
    Design(String),
    /// A numerical method failed (no convergence, singular matrix, ...).
    #[error("numerical failure: {0}")]
    Numerical(String),
    /// Reading or writing a file failed.
    #[error("i/o: {0}")]
    Io(String),
}

impl Error {
    /// Convenience constructor for [`Error::InvalidParameter`].
    pub fn invalid(name: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::InvalidParameter {
            name: name.into(),
            reason: reason.into(),
        }
    }

    /// Convenience constructor for [`Error::Scenario`].
    pub fn scenario(key: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Scenario {
            key: key.into(),
            message: message.into(),
        }
    }

    /// True when the error is the user's input (exit status 2), false for internal failures.
    pub fn is_input_error(&self) -> bool {
        !matches!(self, Error::Numerical(_) | Error::Io(_))
    }
}

impl From<std::io::Error> for Error {
    fn from(e: std::io::Error) -> Self {
        Error::Io(e.to_string())
    }
}

/// `Result` with the crate's [`enum@Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Checks that `x` is finite, naming it in the error.
pub(crate) fn finite(name: &str, x: f64) -> Result<f64> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(Error::invalid(
            name,
            format!("must be a finite number, got {x}"),
        ))
    }
}
