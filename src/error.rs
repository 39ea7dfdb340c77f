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
    /// A design problem has no solution (uncontrollable pair, poles not conjugate-closed, ...);
    /// the [`DesignError`] says which.
    #[error("design: {0}")]
    Design(#[from] DesignError),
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
    /// Reading or writing a file failed.
    #[error("cannot access {}: {source}", path.display())]
    Io {
        /// The file or folder.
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
            (Design(a), Design(b)) => a == b,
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
            Error::NoConvergence { .. }
                | Error::NotCertified { .. }
                | Error::Singular { .. }
                | Error::Io { .. }
        )
    }

    /// The kind of the error without its case-specific detail, to group failures by (e.g.
    /// `"numerical failure: argument principle not certified"`).
    pub fn kind(&self) -> String {
        match self {
            Error::NoConvergence { method, .. } => {
                format!("numerical failure: {method} did not converge")
            }
            Error::NotCertified { what, .. } => format!("numerical failure: {what} not certified"),
            Error::Singular { matrix, .. } => format!("numerical failure: {matrix} is singular"),
            Error::Parse { .. } => "parse error".into(),
            Error::InvalidParameter { name, .. } => format!("invalid parameter `{name}`"),
            Error::Scenario { key, .. } => format!("scenario: `{key}`"),
            Error::Io { .. } => "i/o error".into(),
            other => other.to_string(),
        }
    }
}

/// Why a design problem (pole placement, reference gain, PID) has no solution.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum DesignError {
    /// A requested closed-loop pole is NaN or infinite.
    #[error("closed-loop poles must be finite")]
    NonFinitePole,
    /// The requested poles are not closed under conjugation (a real `F` cannot place them).
    #[error("closed-loop poles are not conjugate-closed: {pole} has no partner {}", pole.conj())]
    UnpairedPole {
        /// The pole without a conjugate partner.
        pole: num_complex::Complex64,
    },
    /// The number of requested poles differs from the order of the system.
    #[error("{given} poles given for a system of order {order}")]
    PoleCount {
        /// Poles given.
        given: usize,
        /// Order of the realisation.
        order: usize,
    },
    /// `(A, B)` is not controllable; the evidence says which test found it.
    #[error("(A, B) is not controllable: {evidence}")]
    Uncontrollable {
        /// The test that failed.
        evidence: Uncontrollability,
    },
    /// `A − BF` is singular (a closed-loop pole at s = 0): no reference gain exists.
    #[error("A − BF is singular (closed-loop pole at s = 0): no reference gain")]
    ClosedLoopPoleAtOrigin,
    /// The closed loop has a zero at s = 0: no reference gain gives unit DC gain.
    #[error(
        "the closed loop has a zero at s = 0 (DC gain 0): no reference gain gives unit DC gain"
    )]
    ZeroDcGain,
    /// A derivative action without filter on a plant of relative degree 1 makes the loop neutral.
    #[error(
        "kd ≠ 0 on a plant of relative degree 1 without a derivative filter gives a neutral delay \
         equation (roots may accumulate at the imaginary axis); give a filter N or keep kd = 0"
    )]
    NeutralPidLoop,
    /// The static loop's stabilising interval ends where a real root crosses s = 0, so there is
    /// no oscillation and no ultimate period (Ziegler–Nichols needs one).
    #[error("the stabilising interval ends at a real root crossing s = 0, not an oscillation")]
    NonOscillatoryBoundary,
    /// The modal realisation needs distinct poles.
    #[error(
        "modal realisation needs distinct poles; {pole} is repeated (use controllable or observable)"
    )]
    RepeatedPoleModal {
        /// The repeated pole.
        pole: num_complex::Complex64,
    },
    /// No stabilising PID reaches the sensitivity bound of a constrained tuning objective.
    #[error("no stabilising controller has Ms ≤ {ms_max} (smallest found {smallest:.4})")]
    SensitivityBoundUnreachable {
        /// The bound asked for.
        ms_max: f64,
        /// The smallest Ms found among the stabilising starting points.
        smallest: f64,
    },
    /// No stabilising controller satisfies the tuning objective's constraint.
    #[error("no stabilising controller satisfies the objective's constraint")]
    ConstraintInfeasible,
    /// The exact stabilising set of the PID loop is empty.
    #[error("the exact stabilising set is empty: nothing to tune{}", if *no_kp { " (no kp admits a stabilising (ki, kd))" } else { "" })]
    EmptyStabilizingSet {
        /// True when no proportional gain admits any stabilising (ki, kd).
        no_kp: bool,
    },
    /// No static gain stabilises the predictor's error dynamics (eq. 15).
    #[error("no static gain stabilises the error dynamics (15)")]
    ErrorDynamicsUnstabilizable,
    /// No stabilising gain interval is bounded, so no margin-centred gain exists.
    #[error("no bounded stabilising gain interval")]
    NoBoundedGainInterval,
    /// No positive gain stabilises the static loop below the last crossing: no ultimate gain.
    #[error(
        "no positive gain stabilises the static loop below the last crossing: no ultimate gain"
    )]
    NoUltimateGain,
}

/// The controllability test that failed, in [`DesignError::Uncontrollable`].
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Uncontrollability {
    /// The controllability matrix has numerical rank below the order.
    Rank {
        /// Numerical rank found.
        rank: usize,
        /// Order of the system.
        order: usize,
        /// σ_min / σ_max of the controllability matrix.
        relative_sigma_min: f64,
    },
    /// The controllability matrix could not be inverted.
    SingularControllabilityMatrix,
    /// A subdiagonal entry `h[row, col]` (1-based) of the controller-Hessenberg form vanished.
    HessenbergSubdiagonal {
        /// Row (1-based).
        row: usize,
        /// Column (1-based).
        col: usize,
    },
    /// The input matrix is zero.
    ZeroInput,
}

impl std::fmt::Display for Uncontrollability {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Uncontrollability::Rank {
                rank,
                order,
                relative_sigma_min,
            } => write!(
                f,
                "numerical rank {rank} < order {order} (σ_min/σ_max = {relative_sigma_min:.3e})"
            ),
            Uncontrollability::SingularControllabilityMatrix => {
                write!(f, "singular controllability matrix")
            }
            Uncontrollability::HessenbergSubdiagonal { row, col } => {
                write!(f, "controller-Hessenberg subdiagonal h[{row},{col}] ≈ 0")
            }
            Uncontrollability::ZeroInput => write!(f, "B = 0"),
        }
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
