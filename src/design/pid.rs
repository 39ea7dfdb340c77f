//! Continuous-time PID controller (the paper's Section 4, Fig. 7: "a PID action … tuned by
//! the Ziegler and Nichols rules"), written as a pure function of its state and inputs so an
//! ODE/DDE right-hand side can call it.
//!
//! ## Law
//! Parallel form with the derivative on the **measurement** (no derivative kick on steps of
//! the reference):
//!
//! `u = kp·e + ki·z − D`, `e = r − y`, `z' = e` (integral state),
//!
//! - without a filter `D = kd·y'` (the caller passes `y'`, e.g. `C A x(t − τ)` for a plant of
//!   relative degree ≥ 2);
//! - with a first-order filter of the standard `Td/N` form, `T_f = Td/N = kd/(kp·N)`,
//!   `D = kd·s/(1 + s T_f)·y`, realised with a filter state `w`, `w' = (y − w)/T_f`,
//!   `D = (kd/T_f)(y − w)`. Start `w` at the initial `y` for a bumpless start.
//!
//! Output limits `[u_min, u_max]` saturate `u`; anti-windup by **conditional integration**:
//! `z' = 0` while the unsaturated output is beyond a limit and `e` would push it further.
//!
//! ## Ziegler–Nichols
//! Classic ultimate-sensitivity table (Ziegler & Nichols 1942), from the ultimate gain `K_u`
//! and period `P_u`: P: `Kp = 0.5 K_u`; PI: `Kp = 0.45 K_u`, `Ti = P_u/1.2`; PID:
//! `Kp = 0.6 K_u`, `Ti = P_u/2`, `Td = P_u/8`; in parallel form `ki = Kp/Ti`, `kd = Kp·Td`.
//! [`ultimate_gain`] computes `K_u`, `P_u` of `1 + k G(s) e^(−τs)` exactly (delay included).
//!
//! ## References
//! - J. G. Ziegler, N. B. Nichols, "Optimum settings for automatic controllers",
//!   *Trans. ASME* 64 (1942) 759–768.
//! - K. J. Åström, T. Hägglund, *Advanced PID Control*, ISA, 2006, §3.5 (derivative filter,
//!   derivative on the measurement), §3.5 / §6 (anti-windup, conditional integration).

use crate::error::Param;
use crate::error::{DesignError, Error, Result, finite};
use crate::lti::Plant;
use crate::stability::gains::stabilizing_gains;
use num_complex::Complex64;

/// A parallel PID `kp + ki/s + kd·s` with derivative on the measurement.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Pid {
    /// Proportional gain.
    pub kp: f64,
    /// Integral gain.
    pub ki: f64,
    /// Derivative gain.
    pub kd: f64,
    /// Derivative filter divisor `N` (`T_f = kd/(kp N)`); `None` = ideal derivative.
    pub filter_n: Option<f64>,
    /// Output limits `(u_min, u_max)`; `None` = unlimited.
    pub limits: Option<(f64, f64)>,
}

/// The PID's state.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct PidState {
    /// Integral of the error, `z`.
    pub integral: f64,
    /// Derivative-filter state `w` (low-passed measurement); unused without a filter.
    pub filter: f64,
}

/// Inputs at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PidInputs {
    /// Reference `r`.
    pub r: f64,
    /// Measurement `y`.
    pub y: f64,
    /// Measurement derivative `y'` (used only by the unfiltered derivative).
    pub dy: f64,
}

/// Output at one instant.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PidOutput {
    /// Control after the limits.
    pub u: f64,
    /// Control before the limits.
    pub unsaturated: f64,
    /// True when a limit is active.
    pub saturated: bool,
}

/// Which Ziegler–Nichols controller.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ZnKind {
    /// Proportional only.
    P,
    /// Proportional–integral.
    Pi,
    /// Proportional–integral–derivative.
    Pid,
}

/// Ultimate gain and period of `1 + k G(s) e^(−τs)`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct UltimateGain {
    /// Ultimate gain `K_u`.
    pub ku: f64,
    /// Crossing frequency `ω_u` (rad/time).
    pub wu: f64,
    /// Ultimate period `P_u = 2π/ω_u`.
    pub pu: f64,
}

impl Pid {
    /// A PID without filter or limits.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for non-finite gains.
    pub fn new(kp: f64, ki: f64, kd: f64) -> Result<Pid> {
        Pid {
            kp,
            ki,
            kd,
            filter_n: None,
            limits: None,
        }
        .validated()
    }

    /// With a derivative filter `T_f = kd/(kp·N)`.
    ///
    /// # Errors
    /// `N ≤ 0`, or `kp ≤ 0` with `kd ≠ 0` (then `T_f` is undefined).
    pub fn with_filter(mut self, n: f64) -> Result<Pid> {
        self.filter_n = Some(n);
        self.validated()
    }

    /// With output limits.
    ///
    /// # Errors
    /// `u_min ≥ u_max` or non-finite limits.
    pub fn with_limits(mut self, u_min: f64, u_max: f64) -> Result<Pid> {
        self.limits = Some((u_min, u_max));
        self.validated()
    }

    fn validated(self) -> Result<Pid> {
        finite(Param::Kp, self.kp)?;
        finite(Param::Ki, self.ki)?;
        finite(Param::Kd, self.kd)?;
        if let Some(n) = self.filter_n {
            if !(n.is_finite() && n > 0.0) {
                return Err(Error::invalid(
                    Param::FilterN,
                    format!("derivative filter N must be > 0, got {n}"),
                ));
            }
            if self.kd != 0.0 && self.kp <= 0.0 {
                return Err(Error::invalid(
                    Param::Kp,
                    "the filter T_f = kd/(kp·N) needs kp > 0",
                ));
            }
        }
        if let Some((lo, hi)) = self.limits
            && !(lo.is_finite() && hi.is_finite() && lo < hi)
        {
            return Err(Error::invalid(
                Param::Limits,
                format!("need u_min < u_max, got [{lo}, {hi}]"),
            ));
        }
        Ok(self)
    }

    /// Filter time constant `T_f = kd/(kp·N)`, `None` without a filter or with `kd = 0`.
    pub fn filter_time(&self) -> Option<f64> {
        match self.filter_n {
            Some(n) if self.kd != 0.0 && self.kp > 0.0 => Some(self.kd / (self.kp * n)),
            _ => None,
        }
    }

    /// The output `u` at the given state and inputs.
    pub fn output(&self, st: &PidState, inp: &PidInputs) -> PidOutput {
        let e = inp.r - inp.y;
        let d = match self.filter_time() {
            Some(tf) => self.kd / tf * (inp.y - st.filter),
            None => self.kd * inp.dy,
        };
        let v = self.kp * e + self.ki * st.integral - d;
        match self.limits {
            Some((_, hi)) if v > hi => PidOutput {
                u: hi,
                unsaturated: v,
                saturated: true,
            },
            Some((lo, _)) if v < lo => PidOutput {
                u: lo,
                unsaturated: v,
                saturated: true,
            },
            _ => PidOutput {
                u: v,
                unsaturated: v,
                saturated: false,
            },
        }
    }

    /// State derivatives `(z', w')` (conditional integration when saturated).
    pub fn state_derivative(&self, st: &PidState, inp: &PidInputs) -> PidState {
        let e = inp.r - inp.y;
        let out = self.output(st, inp);
        let mut dz = e;
        if out.saturated {
            // Stop integrating when the integral term would push further into the limit.
            let pushes = (out.unsaturated > out.u && self.ki * e > 0.0)
                || (out.unsaturated < out.u && self.ki * e < 0.0);
            if pushes {
                dz = 0.0;
            }
        }
        let dw = match self.filter_time() {
            Some(tf) => (inp.y - st.filter) / tf,
            None => 0.0,
        };
        PidState {
            integral: dz,
            filter: dw,
        }
    }

    /// Ziegler–Nichols settings from `K_u`, `P_u` (classic table, see the module docs).
    ///
    /// Source: Ziegler & Nichols (1942), Table II (ultimate sensitivity method).
    ///
    /// # Errors
    /// Non-finite or non-positive `K_u`, `P_u`.
    ///
    /// # Example
    /// ```
    /// use delaystab::design::pid::{Pid, ZnKind};
    /// let p = Pid::ziegler_nichols(ZnKind::Pid, 10.0, 2.0).unwrap();
    /// assert_eq!((p.kp, p.ki, p.kd), (6.0, 6.0, 1.5));
    /// ```
    pub fn ziegler_nichols(kind: ZnKind, ku: f64, pu: f64) -> Result<Pid> {
        for (name, x) in [(Param::UltimateGain, ku), (Param::UltimatePeriod, pu)] {
            if !(x.is_finite() && x > 0.0) {
                return Err(Error::invalid(
                    name,
                    format!("must be a positive number, got {x}"),
                ));
            }
        }
        let (kp, ki, kd) = match kind {
            ZnKind::P => (0.5 * ku, 0.0, 0.0),
            ZnKind::Pi => {
                let kp = 0.45 * ku;
                (kp, kp / (pu / 1.2), 0.0)
            }
            ZnKind::Pid => {
                let kp = 0.6 * ku;
                (kp, kp / (pu / 2.0), kp * pu / 8.0)
            }
        };
        Pid::new(kp, ki, kd)
    }

    /// Transfer function `C(s)` of the linear (unsaturated) law from `e` when the derivative
    /// acts on the error (the loop's characteristic equation is the same: `1 + C G e^(−τs)`).
    pub fn eval(&self, s: Complex64) -> Complex64 {
        let d = match self.filter_time() {
            Some(tf) => self.kd * s / (1.0 + s * tf),
            None => self.kd * s,
        };
        self.kp + self.ki / s + d
    }
}

/// Ultimate gain `K_u` and period `P_u = 2π/ω_u` of the static loop `u = −k y` (delay
/// included, exact up to root refinement).
///
/// Definition used: the gain at the **upper end** of the stabilising interval of `k > 0` that
/// contains the smallest stabilising gains, where a pair crosses at `±jω_u`. For an
/// open-loop-stable plant this is the classic "smallest gain at which the loop oscillates";
/// for an open-loop-unstable plant (the paper's class) the loop is unstable for small `k`, and
/// `K_u` is the upper end of the stabilising interval `(k₁, k₂)` (ZN's rules were derived for
/// stable plants: use them with care).
///
/// Read off the exact stabilising set ([`stabilizing_gains`]): the first interval reaching
/// into `k > 0`, and the axis crossing at its upper end.
///
/// # Errors
/// [`Error::Design`] if no positive gain stabilises the loop, or the interval is unbounded or
/// ends at a real root crossing s = 0 (no oscillation); errors of [`stabilizing_gains`].
pub fn ultimate_gain(plant: &Plant) -> Result<UltimateGain> {
    let set = stabilizing_gains(plant)?;
    let Some(iv) = set.intervals.iter().find(|i| i.hi.is_none_or(|h| h > 0.0)) else {
        return Err(DesignError::NoUltimateGain.into());
    };
    let Some(ku) = iv.hi else {
        return Err(DesignError::NonOscillatoryBoundary.into());
    };
    // The interval's end is a crossing gain; the pair at ±jω_u (ω_u > 0) ends it.
    let end = set
        .crossings
        .iter()
        .filter(|c| (c.gain - ku).abs() <= 1e-12 * ku)
        .max_by(|a, b| a.omega.total_cmp(&b.omega));
    match end {
        Some(c) if c.omega > 0.0 => Ok(UltimateGain {
            ku,
            wu: c.omega,
            pu: 2.0 * std::f64::consts::PI / c.omega,
        }),
        _ => Err(DesignError::NonOscillatoryBoundary.into()),
    }
}
