//! The crate's typed error.

use std::sync::Arc;
use thiserror::Error;

/// Everything that can go wrong in `delaystab`.
///
/// Variants name *what* is wrong so the command line can print it and exit with status 2
/// for bad input ([`Error::is_input_error`]).
#[derive(Debug, Error, Clone)]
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
    /// An iterative method did not converge.
    #[error("numerical failure: {method} did not converge: {detail}")]
    NoConvergence {
        /// The method (e.g. `"Illinois"`, `"Newton"`, `"QR iteration"`).
        method: &'static str,
        /// Where and how it failed.
        detail: String,
    },
    /// A result could not be certified (e.g. the argument-principle count disagrees with the
    /// roots found), so it is not returned.
    #[error("numerical failure: {what} not certified: {detail}")]
    NotCertified {
        /// What was to be certified.
        what: &'static str,
        /// Why the certificate failed.
        detail: String,
    },
    /// A matrix that must be invertible is (numerically) singular.
    #[error("numerical failure: {matrix} is singular{}", at.map(|s| format!(" at s = {s}")).unwrap_or_default())]
    Singular {
        /// The matrix, e.g. `"sI − A"`.
        matrix: &'static str,
        /// The complex frequency where it is singular, if it depends on one.
        at: Option<num_complex::Complex64>,
    },
    /// *Transitional*: a numerical failure still described by a message only, kept while the
    /// modules owned by other branches (sim, robust, report) migrate to the variants above.
    #[error("numerical failure: {0}")]
    Numerical(String),
    /// Reading or writing a file failed.
    #[error("cannot access {}: {source}", path.display())]
    Io {
        /// The file or folder (empty when unknown: the transitional `From<io::Error>`).
        path: std::path::PathBuf,
        /// The operating system's error (shared, so that `Error` stays `Clone`).
        #[source]
        source: Arc<std::io::Error>,
    },
}

impl PartialEq for Error {
    /// Structural equality; two [`Error::Io`] are equal when path and
    /// [`std::io::ErrorKind`] agree.
    fn eq(&self, other: &Self) -> bool {
        use Error::*;
        match (self, other) {
            (
                Parse {
                    position: a,
                    message: b,
                },
                Parse {
                    position: c,
                    message: d,
                },
            ) => a == c && b == d,
            (InvalidParameter { name: a, reason: b }, InvalidParameter { name: c, reason: d }) => {
                a == c && b == d
            }
            (
                NotStrictlyProper {
                    num_degree: a,
                    den_degree: b,
                },
                NotStrictlyProper {
                    num_degree: c,
                    den_degree: d,
                },
            ) => a == c && b == d,
            (Scenario { key: a, message: b }, Scenario { key: c, message: d }) => a == c && b == d,
            (Design(a), Design(b)) | (Numerical(a), Numerical(b)) => a == b,
            (
                NoConvergence {
                    method: a,
                    detail: b,
                },
                NoConvergence {
                    method: c,
                    detail: d,
                },
            ) => a == c && b == d,
            (NotCertified { what: a, detail: b }, NotCertified { what: c, detail: d }) => {
                a == c && b == d
            }
            (Singular { matrix: a, at: b }, Singular { matrix: c, at: d }) => a == c && b == d,
            (Io { path: a, source: b }, Io { path: c, source: d }) => {
                a == c && b.kind() == d.kind()
            }
            _ => false,
        }
    }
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

    /// Convenience constructor for [`Error::Io`].
    pub fn io(path: impl Into<std::path::PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source: Arc::new(source),
        }
    }

    /// True when the error is the user's input (exit status 2), false for internal failures
    /// (numerical failures and i/o).
    pub fn is_input_error(&self) -> bool {
        !matches!(
            self,
            Error::Numerical(_)
                | Error::NoConvergence { .. }
                | Error::NotCertified { .. }
                | Error::Singular { .. }
                | Error::Io { .. }
        )
    }
}

/// *Transitional*: an i/o error without its path (for modules not yet migrated to
/// [`Error::io`]).
impl From<std::io::Error> for Error {
    fn from(e: std::io::Error) -> Self {
        Error::io(std::path::PathBuf::new(), e)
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

#[cfg(test)]
mod tests {
    use super::*;
    use std::error::Error as _;

    #[test]
    fn io_error_keeps_its_source_and_path() {
        let e = Error::io(
            "out/x.svg",
            std::io::Error::new(std::io::ErrorKind::NotFound, "gone"),
        );
        assert!(!e.is_input_error());
        assert_eq!(e.to_string(), "cannot access out/x.svg: gone");
        assert_eq!(e.source().map(|s| s.to_string()), Some("gone".into()));
        assert_eq!(e.clone(), e);
        let s = Error::Singular {
            matrix: "sI − A",
            at: Some(num_complex::Complex64::new(0.0, 1.0)),
        };
        assert!(!s.is_input_error() && s.to_string().ends_with("at s = 0+1i"));
        assert!(Error::invalid("k", "bad").is_input_error());
    }
}
