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
use crate::lti::phase::PlantPhase;
use crate::num::bracketed_root;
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

/// All crossings of the negative real axis by `G(jω)e^(−jωτ)` for `ω > 0`, as gains
/// `k = 1/|G(jω)|` with their frequencies, by increasing gain. Each is a gain at which a pair
/// of roots of `1 + k G e^(−τs)` lies on the imaginary axis at `±jω`.
///
/// The phase `arg G(jω) − ωτ` is unwrapped analytically from the poles and zeros
/// ([`PlantPhase`]), so every
/// crossing up to a frequency where `1/|G|` exceeds `k_max` (or `1e6·` the smallest gain) is
/// found; each is refined by the Illinois method ([`bracketed_root`]).
///
/// # Errors
/// [`Error::InvalidParameter`] for a plant with a pole or zero on the imaginary axis (phase
/// undefined), [`Error::NoConvergence`] on root-finding failure.
pub fn phase_crossings(plant: &Plant, k_max: Option<f64>) -> Result<Vec<UltimateGain>> {
    let poles = plant.poles()?;
    let zeros = plant.zeros()?;
    let tau = plant.delay();
    let scale = poles
        .iter()
        .chain(&zeros)
        .map(|z| z.norm())
        .fold(1e-3, f64::max);
    for z in poles.iter().chain(&zeros) {
        if z.re.abs() <= 1e-12 * scale {
            return Err(Error::invalid(
                Param::Plant,
                "a pole or zero on the imaginary axis: phase undefined",
            ));
        }
    }
    // The crate's unwrapped phase arg G(jω) − ωτ (continuous: no axis roots here).
    let ph = PlantPhase::from_roots(&poles, &zeros, plant.num().leading() < 0.0, tau, 0.0);
    let phase = |w: f64| ph.at(w);
    let mag = |w: f64| plant.g(Complex64::new(0.0, w)).norm();
    // Frequency range: well beyond every pole/zero and many delay periods.
    let w_hi = 1e3 * scale.max(if tau > 0.0 { 1.0 / tau } else { 0.0 });
    let w_lo = 1e-6 * scale;
    let mut out: Vec<UltimateGain> = Vec::new();
    let npts = 4000usize;
    let ratio = (w_hi / w_lo).powf(1.0 / npts as f64);
    let dw_max = if tau > 0.0 { 0.25 / tau } else { f64::INFINITY };
    let mut w0 = w_lo;
    let mut p0 = phase(w0);
    let pi = std::f64::consts::PI;
    let level = |p: f64| ((p + pi) / (2.0 * pi)).floor(); // crossing when this changes
    let mut best = f64::INFINITY;
    while w0 < w_hi {
        let w1 = (w0 * ratio).min(w0 + dw_max);
        let p1 = phase(w1);
        if level(p0) != level(p1) {
            // Bisection on the phase for the odd multiple of π between p0 and p1.
            let target = (level(p0.max(p1)) * 2.0 - 1.0) * pi;
            let wc = bracketed_root(|w| phase(w) - target, w0, w1, 1e-15 * w1)?;
            let w = refine_crossing(plant, wc);
            let k = 1.0 / mag(w);
            best = best.min(k);
            out.push(UltimateGain {
                ku: k,
                wu: w,
                pu: 2.0 * pi / w,
            });
        }
        let limit = k_max.unwrap_or(1e6 * best);
        if 1.0 / mag(w1) > limit && mag_decreasing(&mag, w1) {
            break;
        }
        w0 = w1;
        p0 = p1;
    }
    out.sort_by(|a, b| a.ku.total_cmp(&b.ku));
    Ok(out)
}

/// Polishes a crossing with the exact frequency response: bisection on
/// `arg(−G(jω)e^(−jωτ))`, which is smooth and near 0 there (the pole/zero phase above can be
/// off for clustered roots).
fn refine_crossing(plant: &Plant, w: f64) -> f64 {
    let h = |w: f64| (-plant.freq_response(w)).arg();
    let (a, b) = (w * (1.0 - 1e-3), w * (1.0 + 1e-3));
    let (ha, hb) = (h(a), h(b));
    if !(ha * hb < 0.0 && ha.abs() < 1.0 && hb.abs() < 1.0) {
        return w;
    }
    bracketed_root(h, a, b, 4.0 * f64::EPSILON * b).unwrap_or(w)
}

fn mag_decreasing(mag: &impl Fn(f64) -> f64, w: f64) -> bool {
    mag(w * 1.01) < mag(w)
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
/// Stability of candidate intervals is decided from the spectrum
/// ([`crate::stability::roots::spectral_abscissa`]) at interval midpoints.
///
/// # Errors
/// [`Error::Design`] if no positive gain stabilises the loop or the stabilising interval is
/// not bounded by a pair crossing; errors of [`phase_crossings`].
pub fn ultimate_gain(plant: &Plant) -> Result<UltimateGain> {
    let crossings = phase_crossings(plant, None)?;
    // Candidate breakpoints: 0, the real-axis crossing −1/G(0) if positive, the pair crossings.
    let mut cuts: Vec<(f64, Option<UltimateGain>)> = vec![(0.0, None)];
    if let Some(g0) = plant.dc_gain()
        && g0 < 0.0
    {
        cuts.push((-1.0 / g0, None));
    }
    cuts.extend(crossings.iter().map(|c| (c.ku, Some(*c))));
    cuts.sort_by(|a, b| a.0.total_cmp(&b.0));
    for w in cuts.windows(2) {
        let (lo, hi) = (w[0].0, w[1].0);
        if hi - lo <= 1e-12 * hi {
            continue;
        }
        let mid = 0.5 * (lo + hi);
        let sa = crate::stability::roots::spectral_abscissa(plant, mid)?;
        if sa < 0.0 {
            return match w[1].1 {
                Some(c) => Ok(c),
                None => Err(DesignError::NonOscillatoryBoundary.into()),
            };
        }
    }
    Err(DesignError::NoUltimateGain.into())
}
