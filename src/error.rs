//! The crate's typed error.

use std::sync::Arc;
use thiserror::Error;

/// Everything that can go wrong in `delaystab`.
///
/// Variants name *what* is wrong so the command line can print it and exit with status 2
/// for bad input ([`Error::is_input_error`]).
#[derive(Debug, Error, Clone)]
#[non_exhaustive]
pub enum Error {
    /// A plant or other expression could not be parsed.
    #[error("parse error at position {position}: {message}")]
    Parse {
        /// 0-based character offset into the input where the problem was found.
        position: usize,
        /// What was expected or what is wrong.
        message: String,
    },
    /// A parameter is impossible (negative delay, NaN, zero denominator, ...). The
    /// [`Param`] says which; each front end names it in its own vocabulary (a flag, a
    /// keyword argument, a scenario key, a form field).
    #[error("invalid parameter `{}`: {reason}", param.name())]
    InvalidParameter {
        /// Which parameter.
        param: Param,
        /// Why it is rejected.
        reason: String,
    },
    /// An input the caller named itself is impossible: a front end's own argument, or text
    /// a generic parser ([`crate::num::grid::Grid::parse`], [`crate::lti::forms`]) was given
    /// under the caller's name, or a name the user typed (a CSTR parameter).
    #[error("invalid parameter `{name}`: {reason}")]
    InvalidInput {
        /// The caller's name for the input.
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
            (
                InvalidParameter {
                    param: a,
                    reason: b,
                },
                InvalidParameter {
                    param: c,
                    reason: d,
                },
            ) => a == c && b == d,
            (InvalidInput { name: a, reason: b }, InvalidInput { name: c, reason: d }) => {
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
    pub fn invalid(param: Param, reason: impl Into<String>) -> Self {
        Error::InvalidParameter {
            param,
            reason: reason.into(),
        }
    }

    /// Convenience constructor for [`Error::InvalidInput`].
    pub fn invalid_input(name: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::InvalidInput {
            name: name.into(),
            reason: reason.into(),
        }
    }

    /// The parameter an [`Error::InvalidParameter`] names.
    pub fn param(&self) -> Option<Param> {
        match self {
            Error::InvalidParameter { param, .. } => Some(*param),
            _ => None,
        }
    }

    /// This error with its parameter named by `name` (a front end's map), as an
    /// [`Error::InvalidInput`]; other errors, and parameters `name` does not know, unchanged.
    pub fn renamed(self, name: impl Fn(Param) -> Option<&'static str>) -> Self {
        match self {
            Error::InvalidParameter { param, reason } => match name(param) {
                Some(n) => Error::invalid_input(n, reason),
                None => Error::InvalidParameter { param, reason },
            },
            e => e,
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
            Error::InvalidParameter { param, .. } => {
                format!("invalid parameter `{}`", param.name())
            }
            Error::InvalidInput { name, .. } => format!("invalid parameter `{name}`"),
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

/// A parameter the library validates, named by [`Param::name`] in its own messages; each
/// front end maps it to its own name (a flag, a keyword argument, a scenario key, a form
/// field), so no library message speaks one front end's language.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Param {
    /// A root bracket [lo, hi].
    Bracket,
    /// A polynomial to find the roots of.
    Polynomial,
    /// The plant's numerator N(s).
    Numerator,
    /// The plant's denominator D(s).
    Denominator,
    /// Numerator coefficients (highest power first).
    NumCoefficients,
    /// Denominator coefficients (highest power first).
    DenCoefficients,
    /// A delay τ ≥ 0.
    Delay,
    /// A static loop gain k.
    Gain,
    /// The gain of a zero–pole–gain plant.
    ZpkGain,
    /// The zeros of a zero–pole–gain plant.
    Zeros,
    /// The poles of a zero–pole–gain plant.
    Poles,
    /// The state matrix A.
    StateMatrix,
    /// The input vector B.
    InputMatrix,
    /// The output vector C.
    OutputMatrix,
    /// The feedthrough D.
    Feedthrough,
    /// The input and output vectors B, C.
    InputOutputMatrices,
    /// A similarity transform T.
    Similarity,
    /// A state-space realisation.
    StateSpace,
    /// The name of a realisation.
    Realization,
    /// The paper's plant gain α.
    Alpha,
    /// The paper's unstable pole a.
    PoleA,
    /// A damping ratio ζ.
    Zeta,
    /// A natural frequency ω_n.
    Wn,
    /// The paper's real part b of the complex pole pair.
    B,
    /// The paper's imaginary part b_i of the complex pole pair.
    BImag,
    /// The paper's delay τ.
    Tau,
    /// The delay-free matrix A0 of a delay equation.
    DelayFreeMatrix,
    /// A delayed matrix A_j of a delay equation.
    DelayedMatrix,
    /// A delay τ_j of a delay equation.
    DelayedTau,
    /// The plant.
    Plant,
    /// A controller C(s).
    Controller,
    /// The proportional gain kp.
    Kp,
    /// The integral gain ki.
    Ki,
    /// The derivative gain kd.
    Kd,
    /// The derivative filter N.
    FilterN,
    /// Actuator limits [u_min, u_max].
    Limits,
    /// The ultimate gain K_u.
    UltimateGain,
    /// The ultimate period P_u.
    UltimatePeriod,
    /// A state feedback row F.
    StateFeedback,
    /// The reference gain.
    ReferenceGain,
    /// The predictor's model delay.
    ModelDelay,
    /// The horizontal range of a PID plane.
    PidRangeX,
    /// The vertical range of a PID plane.
    PidRangeY,
    /// The number of Bode frequencies.
    BodePoints,
    /// A frequency range ω_min < ω_max.
    FrequencyRange,
    /// The number of Nyquist frequencies.
    NyquistPoints,
    /// The gain range of a root locus.
    LocusGainRange,
    /// The number of gains of a root locus.
    LocusPoints,
    /// The roots tracked along a root locus.
    LocusCount,
    /// A root locus.
    Locus,
    /// The number of rightmost roots.
    RootsCount,
    /// The number of contour nodes of the root finder.
    RootsNodes,
    /// A chart's gain range.
    ChartGainRange,
    /// A chart's delay range.
    ChartDelayRange,
    /// A chart's resolution.
    ChartResolution,
    /// A chart's grid size.
    ChartGrid,
    /// A chart's frequency.
    ChartFrequency,
    /// A chart's window.
    ChartWindow,
    /// A gain scan.
    GainScan,
    /// The ratio ω_n/a of the stability region.
    RegionWnOverA,
    /// A point of the stability region.
    RegionP,
    /// An angle θ of the stability region.
    RegionTheta,
    /// The rows of a stability-region grid.
    RegionRows,
    /// The (ζ, ω_n/a) grid of a stability region.
    RegionGrid,
    /// The basin search's relative tolerance.
    BasinRelTol,
    /// The basin search's starting amplitude.
    BasinStart,
    /// The basin search's horizon.
    BasinTEnd,
    /// The number of crossing-curve points.
    CrossingPoints,
    /// A swept parameter NAME=RANGE.
    SweepParameter,
    /// The range of a robustness factor.
    FactorRange,
    /// The largest delay of a robustness scan.
    TauMax,
    /// The number of samples.
    Samples,
    /// The spread of a sample.
    Spread,
    /// The number of threads.
    Threads,
    /// A partial result (shard).
    Partial,
    /// The loop a tuning is done around.
    TuneAround,
    /// A sensitivity bound Ms.
    Ms,
    /// A tuning objective.
    Objective,
    /// An operating point.
    SteadyState,
    /// The reactor temperature T.
    CstrTemperature,
    /// The overall conductance UA.
    CstrConductance,
    /// A CSTR state.
    CstrState,
    /// A plot's output file.
    PlotFile,
    /// A plot's size.
    PlotSize,
    /// The cells of a raster.
    RasterCells,
    /// The ranges of a raster.
    RasterRange,
    /// A fixed axis range.
    AxisRange,
    /// The horizontal axis range.
    XRange,
    /// The vertical axis range.
    YRange,
    /// A figure's output file.
    FigureFile,
    /// The state a report draws.
    ReportState,
    /// A contour level.
    Level,
    /// The members of a family.
    Members,
    /// The panels of a figure.
    Panels,
    /// The runs of a figure.
    Runs,
    /// A list of gains.
    Gains,
    /// The plant's initial output.
    InitialOutput,
    /// The value of an input.
    InputValue,
    /// The output step of a solver.
    OutputStep,
    /// An absolute tolerance.
    Atol,
    /// A relative tolerance.
    Rtol,
    /// The number of states.
    Dimension,
    /// The initial history.
    History,
    /// The step limit of a solver.
    MaxSteps,
    /// An output buffer.
    OutputBuffer,
    /// A range of components.
    ComponentRange,
    /// An evaluation time.
    EvalTime,
    /// A start time.
    StartTime,
    /// An end time.
    EndTime,
    /// An initial step size.
    InitialStep,
    /// A largest step size.
    MaxStep,
    /// A delay of a delay system.
    SystemDelay,
    /// The delayed components of a delay system.
    DelayedComponents,
    /// A discontinuity time.
    Discontinuities,
    /// A scenario file.
    ScenarioFile,
    /// A KEY=VALUE override of a scenario.
    Override,
    /// An input's amplitude.
    Amplitude,
    /// An input's frequency.
    FrequencyRad,
    /// An input's phase.
    PhaseRad,
    /// An input's slope.
    Slope,
}

impl Param {
    /// Every parameter, for front ends checking that their map covers them.
    pub const ALL: &[Param] = &[
        Param::Bracket,
        Param::Polynomial,
        Param::Numerator,
        Param::Denominator,
        Param::NumCoefficients,
        Param::DenCoefficients,
        Param::Delay,
        Param::Gain,
        Param::ZpkGain,
        Param::Zeros,
        Param::Poles,
        Param::StateMatrix,
        Param::InputMatrix,
        Param::OutputMatrix,
        Param::Feedthrough,
        Param::InputOutputMatrices,
        Param::Similarity,
        Param::StateSpace,
        Param::Realization,
        Param::Alpha,
        Param::PoleA,
        Param::Zeta,
        Param::Wn,
        Param::B,
        Param::BImag,
        Param::Tau,
        Param::DelayFreeMatrix,
        Param::DelayedMatrix,
        Param::DelayedTau,
        Param::Plant,
        Param::Controller,
        Param::Kp,
        Param::Ki,
        Param::Kd,
        Param::FilterN,
        Param::Limits,
        Param::UltimateGain,
        Param::UltimatePeriod,
        Param::StateFeedback,
        Param::ReferenceGain,
        Param::ModelDelay,
        Param::PidRangeX,
        Param::PidRangeY,
        Param::BodePoints,
        Param::FrequencyRange,
        Param::NyquistPoints,
        Param::LocusGainRange,
        Param::LocusPoints,
        Param::LocusCount,
        Param::Locus,
        Param::RootsCount,
        Param::RootsNodes,
        Param::ChartGainRange,
        Param::ChartDelayRange,
        Param::ChartResolution,
        Param::ChartGrid,
        Param::ChartFrequency,
        Param::ChartWindow,
        Param::GainScan,
        Param::RegionWnOverA,
        Param::RegionP,
        Param::RegionTheta,
        Param::RegionRows,
        Param::RegionGrid,
        Param::BasinRelTol,
        Param::BasinStart,
        Param::BasinTEnd,
        Param::CrossingPoints,
        Param::SweepParameter,
        Param::FactorRange,
        Param::TauMax,
        Param::Samples,
        Param::Spread,
        Param::Threads,
        Param::Partial,
        Param::TuneAround,
        Param::Ms,
        Param::Objective,
        Param::SteadyState,
        Param::CstrTemperature,
        Param::CstrConductance,
        Param::CstrState,
        Param::PlotFile,
        Param::PlotSize,
        Param::RasterCells,
        Param::RasterRange,
        Param::AxisRange,
        Param::XRange,
        Param::YRange,
        Param::FigureFile,
        Param::ReportState,
        Param::Level,
        Param::Members,
        Param::Panels,
        Param::Runs,
        Param::Gains,
        Param::InitialOutput,
        Param::InputValue,
        Param::OutputStep,
        Param::Atol,
        Param::Rtol,
        Param::Dimension,
        Param::History,
        Param::MaxSteps,
        Param::OutputBuffer,
        Param::ComponentRange,
        Param::EvalTime,
        Param::StartTime,
        Param::EndTime,
        Param::InitialStep,
        Param::MaxStep,
        Param::SystemDelay,
        Param::DelayedComponents,
        Param::Discontinuities,
        Param::ScenarioFile,
        Param::Override,
        Param::Amplitude,
        Param::FrequencyRad,
        Param::PhaseRad,
        Param::Slope,
    ];

    /// The library's neutral name, used in [`Error`]'s messages.
    pub fn name(self) -> &'static str {
        match self {
            Param::Bracket => "bracket",
            Param::Polynomial => "polynomial",
            Param::Numerator => "numerator",
            Param::Denominator => "denominator",
            Param::NumCoefficients => "num",
            Param::DenCoefficients => "den",
            Param::Delay => "delay",
            Param::Gain => "gain",
            Param::ZpkGain => "zpk gain",
            Param::Zeros => "zeros",
            Param::Poles => "poles",
            Param::StateMatrix => "A",
            Param::InputMatrix => "B",
            Param::OutputMatrix => "C",
            Param::Feedthrough => "D",
            Param::InputOutputMatrices => "B/C",
            Param::Similarity => "T",
            Param::StateSpace => "state space",
            Param::Realization => "realization",
            Param::Alpha => "alpha",
            Param::PoleA => "a",
            Param::Zeta => "zeta",
            Param::Wn => "wn",
            Param::B => "b",
            Param::BImag => "b_i",
            Param::Tau => "tau",
            Param::DelayFreeMatrix => "A0",
            Param::DelayedMatrix => "A_j",
            Param::DelayedTau => "tau_j",
            Param::Plant => "plant",
            Param::Controller => "controller",
            Param::Kp => "kp",
            Param::Ki => "ki",
            Param::Kd => "kd",
            Param::FilterN => "N",
            Param::Limits => "limits",
            Param::UltimateGain => "K_u",
            Param::UltimatePeriod => "P_u",
            Param::StateFeedback => "F",
            Param::ReferenceGain => "reference_gain",
            Param::ModelDelay => "model_delay",
            Param::PidRangeX => "range x",
            Param::PidRangeY => "range y",
            Param::BodePoints => "bode points",
            Param::FrequencyRange => "frequency range",
            Param::NyquistPoints => "nyquist points",
            Param::LocusGainRange => "locus gain range",
            Param::LocusPoints => "locus points",
            Param::LocusCount => "locus roots",
            Param::Locus => "locus",
            Param::RootsCount => "count",
            Param::RootsNodes => "nodes",
            Param::ChartGainRange => "k_range",
            Param::ChartDelayRange => "tau_range",
            Param::ChartResolution => "resolution",
            Param::ChartGrid => "nx/ny",
            Param::ChartFrequency => "omega",
            Param::ChartWindow => "window",
            Param::GainScan => "scan",
            Param::RegionWnOverA => "wn_over_a",
            Param::RegionP => "p",
            Param::RegionTheta => "theta",
            Param::RegionRows => "rows",
            Param::RegionGrid => "zeta × wn_over_a",
            Param::BasinRelTol => "rel_tol",
            Param::BasinStart => "start",
            Param::BasinTEnd => "basin t_end",
            Param::CrossingPoints => "points",
            Param::SweepParameter => "parameter",
            Param::FactorRange => "factor_range",
            Param::TauMax => "tau_max",
            Param::Samples => "samples",
            Param::Spread => "spread",
            Param::Threads => "threads",
            Param::Partial => "partial",
            Param::TuneAround => "around",
            Param::Ms => "ms",
            Param::Objective => "objective",
            Param::SteadyState => "steady_state",
            Param::CstrTemperature => "T",
            Param::CstrConductance => "UA",
            Param::CstrState => "state",
            Param::PlotFile => "out",
            Param::PlotSize => "size",
            Param::RasterCells => "raster cells",
            Param::RasterRange => "raster range",
            Param::AxisRange => "axis range",
            Param::XRange => "x_range",
            Param::YRange => "y_range",
            Param::FigureFile => "figure file",
            Param::ReportState => "report state",
            Param::Level => "level",
            Param::Members => "members",
            Param::Panels => "panels",
            Param::Runs => "runs",
            Param::Gains => "gains",
            Param::InitialOutput => "initial_output",
            Param::InputValue => "input value",
            Param::OutputStep => "output_step",
            Param::Atol => "atol",
            Param::Rtol => "rtol",
            Param::Dimension => "dim",
            Param::History => "history",
            Param::MaxSteps => "max_steps",
            Param::OutputBuffer => "out buffer",
            Param::ComponentRange => "range",
            Param::EvalTime => "s",
            Param::StartTime => "t0",
            Param::EndTime => "t_end",
            Param::InitialStep => "h_init",
            Param::MaxStep => "h_max",
            Param::SystemDelay => "delays",
            Param::DelayedComponents => "delayed_components",
            Param::Discontinuities => "discontinuities",
            Param::ScenarioFile => "scenario file",
            Param::Override => "override",
            Param::Amplitude => "amplitude",
            Param::FrequencyRad => "frequency_rad",
            Param::PhaseRad => "phase_rad",
            Param::Slope => "slope",
        }
    }
}

impl std::fmt::Display for Param {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// `Result` with the crate's [`enum@Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// The [`Param`] of a PID gain named `kp`, `ki` or `kd`.
pub(crate) fn pid_param(name: &str) -> Param {
    match name {
        "ki" => Param::Ki,
        "kd" => Param::Kd,
        _ => Param::Kp,
    }
}

/// Checks that `x` is finite, naming it in the error.
pub(crate) fn finite(name: Param, x: f64) -> Result<f64> {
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
        assert!(Error::invalid(Param::Gain, "bad").is_input_error());
    }

    /// No library message speaks a front end's language: no parameter name is a flag
    /// (`--points`), a keyword or a scenario key, and each is named once.
    #[test]
    fn parameter_names_carry_no_flag_syntax() {
        let mut seen = std::collections::HashSet::new();
        for &p in Param::ALL {
            let e = Error::invalid(p, "must be > 0");
            let text = e.to_string();
            assert!(!text.contains("--"), "{p:?}: {text}");
            assert!(!p.name().contains('.'), "{p:?} is named by a scenario key");
            assert!(
                !p.name().chars().any(|c| c.is_ascii_uppercase()) || p.name().len() <= 3,
                "{p:?} is named like a command-line placeholder"
            );
            assert_eq!(e.param(), Some(p));
            assert_eq!(e.kind(), format!("invalid parameter `{}`", p.name()));
            seen.insert(p);
        }
        assert_eq!(seen.len(), Param::ALL.len(), "a parameter is listed twice");
    }
}
