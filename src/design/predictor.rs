//! The predictor–controller of the paper's Fig. 2 (Section 3.2–3.3, eqs. (10)–(15), Lemma 3,
//! Theorem 1), its exact closed-loop spectrum, and the PID loops of Fig. 7.
//!
//! ## The scheme
//! Plant `x' = A x + B (u + d)`, measurement `y(t) = C x(t − τ)`. Predictor (eq. (13) with
//! the model delay `τ̂`, which may differ from `τ`):
//!
//! `x̂' = A x̂ + B u + B k (y(t) − C x̂(t − τ̂))`, control `u = N̄·v − F x̂`.
//!
//! With `e = x̂ − x` and `τ̂ = τ` the error obeys eq. (15), `e' = A e − B k C e(t − τ) − B d`,
//! the static loop's dynamics (eq. (12)); `x' = (A − BF) x − BF e + B N̄ v + B d`. So the
//! spectrum of the whole scheme is `eig(A − BF) ∪ {roots of D(s) + k N(s) e^(−τs)}`.
//!
//! ## Closed-loop delay equation (derived here)
//! With the true plant `(A_p, B_p, C_p)` (order m; the model `(A, B, C)` of order n need not
//! equal it) and state `[x_p; x̂]`:
//!
//! ```text
//! [x_p]'   [A_p  −B_p F ] [x_p]   [ 0       0] [x_p](t−τ)   [0     0 ] [x_p](t−τ̂)
//! [x̂  ]  = [0    A − BF ] [x̂  ] + [B k C_p  0] [x̂  ]      + [0  −B k C] [x̂  ]
//! ```
//!
//! (the paper's eq. (13) has `u` as an input; here the loop is closed). With `v = 0`, `d = 0`
//! the spectrum decides stability, exactly, for any delay or parameter mismatch.
//!
//! ## PID structures (ERRATA 8)
//! (a) PID alone, `u = PID(r − y)`; (b) outer PID, `v = PID(r − y)` is the predictor–
//! controller's reference. Derivative on the measurement: unfiltered it needs
//! `y'(t) = C_p A_p x_p(t − τ)`, valid when `C_p B_p = 0` (relative degree ≥ 2; otherwise the
//! loop would be a neutral equation, rejected); with the filter `T_f` a state `w`,
//! `w' = (y − w)/T_f`, keeps the loop retarded for any relative degree. States are appended
//! as `[…; z; w]` (integral, filter). Limits/anti-windup are nonlinear and not part of the
//! linear spectrum (valid while unsaturated).
//!
//! ## The paper's F (ERRATA 7)
//! The printed `F = [−3.33 −5.88 40.43]` does not place {−1, −3, −5} in any of the
//! realisations of [`Realization`]. It matches MATLAB's `tf2ss` ordering with the poles
//! {−1, −2, −3}: there `F = [−3.3328, −5.8876, 40.4449]` (the last entry is 0.015 off the
//! printed one), and `eig(A − B F_printed)` = {−0.990, −2.019, −2.994}. The project places
//! the poles the paper states; the input–output behaviour does not depend on the realisation.
//!
//! ## References
//! - L. A. Márquez-Martínez et al., *Stabilization of third-order systems with possible
//!   complex conjugate poles and time delay* (the paper): Fig. 2, eqs. (10)–(15), Lemma 3,
//!   Theorem 1, Section 4.
//! - D. Breda, S. Maset, R. Vermiglio, *Stability of Linear Delay Differential Equations*,
//!   Springer, 2015 (spectra of delay equations, used through [`crate::stability::roots`]).

use crate::design::pid::Pid;
use crate::design::place::{PlacementMethod, closed_loop_matrix, place, reference_gain};
use crate::error::Param;
use crate::error::{Error, Result, finite};
use crate::lti::DelayEquation;
use crate::lti::Plant;
use crate::lti::ss::{Realization, StateSpace, eigenvalues, mat_vec};
use crate::stability::gains::stabilizing_gains;
use crate::stability::paper::PaperCondition;
use crate::stability::roots::{RightmostRoots, RootsOptions, rightmost_roots};
use faer::Mat;
use num_complex::Complex64;
use std::str::FromStr;

/// Reference scaling of the inner loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ReferenceScaling {
    /// `u = v − F x̂` (the paper's `u = r − F x̂`).
    None,
    /// `u = N̄ v − F x̂` with `N̄ = 1/(C(BF − A)⁻¹B)` (unit DC gain of the nominal loop).
    UnityDc,
}

impl FromStr for ReferenceScaling {
    type Err = Error;
    /// Parses `none` or `unity-dc`.
    fn from_str(s: &str) -> Result<Self> {
        match s.trim() {
            "none" => Ok(ReferenceScaling::None),
            "unity-dc" => Ok(ReferenceScaling::UnityDc),
            o => Err(Error::invalid(
                Param::ReferenceGain,
                format!("`{o}`: expected none|unity-dc"),
            )),
        }
    }
}

/// The predictor–controller of Fig. 2 / eq. (13).
#[derive(Debug, Clone, PartialEq)]
pub struct PredictorController {
    /// The model `(A, B, C)` used by the predictor (and to place `F`).
    pub ss: StateSpace,
    /// Injection gain `k` (the static-feedback gain of Lemma 2 / Corollary 1).
    pub k: f64,
    /// State feedback `F` (`u = N̄ v − F x̂`).
    pub f: Vec<f64>,
    /// The predictor's delay `τ̂`.
    pub model_delay: f64,
    /// `N̄`, or 1 without reference scaling.
    pub reference_gain: f64,
}

/// Lemma 3 / Theorem 1 as code: the paper's condition and the exact answers.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Existence {
    /// The paper's condition `τ̂ < 1/a − 2ζ/ω_n` (Lemma 2/3, Theorem 1) on the model.
    pub paper: PaperCondition,
    /// Exact: some `k` stabilises the static loop at `τ̂`, i.e. some predictor gain makes
    /// the error dynamics (15) stable.
    pub gain_exists: bool,
    /// Exact: this `k` lies in the stabilising set (from [`stabilizing_gains`]).
    pub k_in_stabilizing_set: bool,
    /// Spectral abscissa of the error dynamics (15) with this `k` (from the spectrum).
    pub error_spectral_abscissa: f64,
    /// Largest real part of `eig(A − BF)`.
    pub state_feedback_abscissa: f64,
    /// The nominal scheme (`τ̂ = τ`, model = plant) is stable: error dynamics and `A − BF`.
    pub nominal_stable: bool,
}

/// Rightmost roots of a closed loop and the verdict.
#[derive(Debug, Clone)]
pub struct LoopSpectrum {
    /// Rightmost characteristic roots.
    pub rightmost: RightmostRoots,
    /// `spectral_abscissa < 0`.
    pub stable: bool,
}

impl PredictorController {
    /// Builds a predictor–controller from its parts.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a non-finite `k` or `N̄`, a negative `τ̂`, or `F` of the
    /// wrong length.
    pub fn new(
        ss: StateSpace,
        k: f64,
        f: Vec<f64>,
        model_delay: f64,
        reference_gain: f64,
    ) -> Result<PredictorController> {
        finite(Param::Gain, k)?;
        finite(Param::ReferenceGain, reference_gain)?;
        let model_delay = finite(Param::ModelDelay, model_delay)?;
        if model_delay < 0.0 {
            return Err(Error::invalid(
                Param::ModelDelay,
                format!("must be ≥ 0, got {model_delay}"),
            ));
        }
        if f.len() != ss.order() || f.iter().any(|x| !x.is_finite()) {
            return Err(Error::invalid(
                Param::StateFeedback,
                format!("needs {} finite entries", ss.order()),
            ));
        }
        Ok(PredictorController {
            ss,
            k,
            f,
            model_delay,
            reference_gain,
        })
    }

    /// Designs the scheme for a plant model: realises `G`, places `eig(A − BF)` at `poles`,
    /// uses `τ̂ = plant.delay()` and the chosen reference scaling.
    ///
    /// # Errors
    /// Realisation errors, [`Error::Design`] from pole placement (uncontrollable, poles not
    /// conjugate-closed) or from `N̄`.
    ///
    /// # Example
    /// ```
    /// use delaystab::{lti::Plant, lti::ss::Realization};
    /// use delaystab::design::predictor::{PredictorController, ReferenceScaling};
    /// use num_complex::Complex64;
    /// let p = Plant::first_order(1.0, 0.5, 0.2).unwrap();
    /// let pc = PredictorController::design(&p, Realization::Controllable, 2.0,
    ///     &[Complex64::new(-1.0, 0.0)], ReferenceScaling::UnityDc).unwrap();
    /// assert!((pc.f[0] - 1.5).abs() < 1e-12 && (pc.reference_gain - 1.0).abs() < 1e-12);
    /// ```
    pub fn design(
        plant: &Plant,
        realization: Realization,
        k: f64,
        poles: &[Complex64],
        scaling: ReferenceScaling,
    ) -> Result<PredictorController> {
        let ss = StateSpace::from_plant(plant, realization)?;
        let f = place(&ss, poles, PlacementMethod::Auto)?.f;
        let nbar = match scaling {
            ReferenceScaling::None => 1.0,
            ReferenceScaling::UnityDc => reference_gain(&ss, &f)?,
        };
        PredictorController::new(ss, k, f, plant.delay(), nbar)
    }

    /// The same controller with another model delay `τ̂`.
    ///
    /// # Errors
    /// Negative or non-finite `τ̂`.
    pub fn with_model_delay(mut self, tau_hat: f64) -> Result<PredictorController> {
        let t = finite(Param::ModelDelay, tau_hat)?;
        if t < 0.0 {
            return Err(Error::invalid(
                Param::ModelDelay,
                format!("must be ≥ 0, got {t}"),
            ));
        }
        self.model_delay = t;
        Ok(self)
    }

    /// Control law `u = N̄ v − F x̂`.
    pub fn control(&self, xhat: &[f64], v: f64) -> f64 {
        self.reference_gain * v - dot(&self.f, xhat)
    }

    /// Predicted output `ŷ = C x̂(t − τ̂)`, given the delayed predictor state.
    pub fn output_estimate(&self, xhat_delayed: &[f64]) -> f64 {
        dot(&self.ss.c, xhat_delayed)
    }

    /// Right-hand side of the predictor, eq. (13):
    /// `x̂' = A x̂ + B u + B k (y − ŷ)` with `ŷ = C x̂(t − τ̂)`.
    pub fn predictor_derivative(&self, xhat: &[f64], u: f64, y: f64, y_hat: f64) -> Vec<f64> {
        let ax = mat_vec(&self.ss.a, xhat);
        let inj = u + self.k * (y - y_hat);
        ax.iter()
            .zip(&self.ss.b)
            .map(|(a, b)| a + b * inj)
            .collect()
    }

    /// The model as a plant `C(sI − A)⁻¹B·e^(−τ̂ s)`.
    ///
    /// # Errors
    /// As [`StateSpace::to_plant`].
    pub fn model_plant(&self) -> Result<Plant> {
        self.ss.to_plant(self.model_delay)
    }

    /// Lemma 3 / Theorem 1: the paper's condition and the exact answers for this design.
    /// The exact criterion: with `τ̂ = τ` the scheme is stable iff `k` is in the stabilising
    /// set of the static loop at `τ̂` (error dynamics (15)) and `A − BF` is Hurwitz.
    ///
    /// # Errors
    /// Errors of [`stabilizing_gains`], the spectrum and the eigenvalue solver.
    pub fn existence(&self) -> Result<Existence> {
        let model = self.model_plant()?;
        let paper = PaperCondition::of(&model)?;
        let set = stabilizing_gains(&model)?;
        let error_spectral_abscissa =
            rightmost_roots(&self.error_dynamics()?, &opts(1))?.spectral_abscissa;
        let state_feedback_abscissa = eigenvalues(&closed_loop_matrix(&self.ss, &self.f))?
            .first()
            .map(|z| z.re)
            .unwrap_or(f64::NEG_INFINITY);
        Ok(Existence {
            paper,
            gain_exists: set.stabilizable(),
            k_in_stabilizing_set: set.contains(self.k),
            error_spectral_abscissa,
            state_feedback_abscissa,
            nominal_stable: error_spectral_abscissa < 0.0 && state_feedback_abscissa < 0.0,
        })
    }

    /// The error dynamics (15), `e' = A e − B k C e(t − τ̂)`.
    ///
    /// # Errors
    /// As [`DelayEquation::new`].
    pub fn error_dynamics(&self) -> Result<DelayEquation> {
        let n = self.ss.order();
        let bkc = Mat::<f64>::from_fn(n, n, |i, j| -self.ss.b[i] * self.k * self.ss.c[j]);
        DelayEquation::new(self.ss.a.clone(), vec![(self.model_delay, bkc)])
    }

    /// Closed loop of the scheme on a true plant `plant` with true delay `tau` (state
    /// `[x_p; x̂]`, see the module docs). `plant` may differ from the model (parameter
    /// mismatch); one combined delayed term when `tau == τ̂`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a negative delay; errors of [`DelayEquation::new`].
    pub fn closed_loop(&self, plant: &StateSpace, tau: f64) -> Result<DelayEquation> {
        let lp = self.loop_blocks(plant, tau, None)?;
        lp.into_equation()
    }

    /// Closed loop with an outer PID, `v = PID(r − y)` (structure (b), Fig. 7): state
    /// `[x_p; x̂; z; w]` (`w` only with a derivative filter).
    ///
    /// # Errors
    /// [`Error::Design`] for an unfiltered derivative on a plant of relative degree 1;
    /// otherwise as [`PredictorController::closed_loop`].
    pub fn closed_loop_with_pid(
        &self,
        pid: &Pid,
        plant: &StateSpace,
        tau: f64,
    ) -> Result<DelayEquation> {
        self.loop_blocks(plant, tau, Some(pid))?.into_equation()
    }

    /// Rightmost roots of [`PredictorController::closed_loop`].
    ///
    /// # Errors
    /// As [`PredictorController::closed_loop`] and [`rightmost_roots`].
    ///
    /// # Example
    /// ```
    /// use delaystab::{lti::Plant, lti::ss::{Realization, StateSpace}};
    /// use delaystab::design::predictor::{PredictorController, ReferenceScaling};
    /// use num_complex::Complex64;
    /// let p = Plant::first_order(1.0, 0.5, 0.2).unwrap();
    /// let pc = PredictorController::design(&p, Realization::Controllable, 2.0,
    ///     &[Complex64::new(-1.0, 0.0)], ReferenceScaling::None).unwrap();
    /// let sp = pc.spectrum(&pc.ss, 0.2, 4).unwrap();
    /// assert!(sp.stable);
    /// ```
    pub fn spectrum(&self, plant: &StateSpace, tau: f64, count: usize) -> Result<LoopSpectrum> {
        loop_spectrum(&self.closed_loop(plant, tau)?, count)
    }

    /// Rightmost roots of [`PredictorController::closed_loop_with_pid`].
    ///
    /// # Errors
    /// As [`PredictorController::closed_loop_with_pid`] and [`rightmost_roots`].
    pub fn spectrum_with_pid(
        &self,
        pid: &Pid,
        plant: &StateSpace,
        tau: f64,
        count: usize,
    ) -> Result<LoopSpectrum> {
        loop_spectrum(&self.closed_loop_with_pid(pid, plant, tau)?, count)
    }

    fn loop_blocks(&self, plant: &StateSpace, tau: f64, pid: Option<&Pid>) -> Result<Blocks> {
        let n = self.ss.order();
        let m = plant.order();
        check_delay(tau)?;
        let extra = pid.map(pid_states).transpose()?.unwrap_or(0);
        let mut bl = Blocks::new(m + n + extra, tau, self.model_delay);
        bl.plant(plant, 0);
        let (xp, xh) = (0, m);
        for i in 0..m {
            for j in 0..n {
                bl.a0[(xp + i, xh + j)] -= plant.b[i] * self.f[j];
            }
        }
        let acl = closed_loop_matrix(&self.ss, &self.f);
        for i in 0..n {
            for j in 0..n {
                bl.a0[(xh + i, xh + j)] += acl[(i, j)];
                bl.a_hat[(xh + i, xh + j)] -= self.ss.b[i] * self.k * self.ss.c[j];
            }
            for j in 0..m {
                bl.a_tau[(xh + i, xp + j)] += self.ss.b[i] * self.k * plant.c[j];
            }
        }
        if let Some(pid) = pid {
            // v enters the plant through N̄ B_p and the predictor through N̄ B.
            let mut input = vec![0.0; m + n + extra];
            for i in 0..m {
                input[xp + i] = self.reference_gain * plant.b[i];
            }
            for i in 0..n {
                input[xh + i] = self.reference_gain * self.ss.b[i];
            }
            bl.pid(pid, plant, m + n, &input)?;
        }
        Ok(bl)
    }
}

/// Closed loop of PID alone on the plant, `u = PID(r − y)`, `y = C_p x_p(t − τ)` (structure
/// (a), Fig. 7): state `[x_p; z; w]`.
///
/// # Errors
/// [`Error::Design`] for an unfiltered derivative on a plant of relative degree 1; a negative
/// delay; errors of [`DelayEquation::new`].
pub fn pid_closed_loop(pid: &Pid, plant: &StateSpace, tau: f64) -> Result<DelayEquation> {
    check_delay(tau)?;
    let m = plant.order();
    let extra = pid_states(pid)?;
    let mut bl = Blocks::new(m + extra, tau, tau);
    bl.plant(plant, 0);
    let mut input = vec![0.0; m + extra];
    input[..m].copy_from_slice(&plant.b);
    bl.pid(pid, plant, m, &input)?;
    bl.into_equation()
}

/// Rightmost roots of [`pid_closed_loop`].
///
/// # Errors
/// As [`pid_closed_loop`] and [`rightmost_roots`].
pub fn pid_spectrum(pid: &Pid, plant: &StateSpace, tau: f64, count: usize) -> Result<LoopSpectrum> {
    loop_spectrum(&pid_closed_loop(pid, plant, tau)?, count)
}

/// Rightmost roots and verdict of any delay equation.
///
/// # Errors
/// As [`rightmost_roots`].
pub fn loop_spectrum(eq: &DelayEquation, count: usize) -> Result<LoopSpectrum> {
    let rightmost = rightmost_roots(eq, &opts(count))?;
    let stable = rightmost.spectral_abscissa < 0.0;
    Ok(LoopSpectrum { rightmost, stable })
}

fn opts(count: usize) -> RootsOptions {
    RootsOptions {
        count: count.max(1),
        nodes: None,
    }
}

fn check_delay(tau: f64) -> Result<()> {
    if !(tau.is_finite() && tau >= 0.0) {
        return Err(Error::invalid(
            Param::Delay,
            format!("must be finite and ≥ 0, got {tau}"),
        ));
    }
    Ok(())
}

fn pid_states(pid: &Pid) -> Result<usize> {
    Ok(1 + usize::from(pid.filter_time().is_some()))
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// `x' = A0 x + A_τ x(t − τ) + A_τ̂ x(t − τ̂)` under construction.
struct Blocks {
    a0: Mat<f64>,
    a_tau: Mat<f64>,
    a_hat: Mat<f64>,
    tau: f64,
    tau_hat: f64,
}

impl Blocks {
    fn new(dim: usize, tau: f64, tau_hat: f64) -> Blocks {
        Blocks {
            a0: Mat::zeros(dim, dim),
            a_tau: Mat::zeros(dim, dim),
            a_hat: Mat::zeros(dim, dim),
            tau,
            tau_hat,
        }
    }

    fn plant(&mut self, p: &StateSpace, at: usize) {
        for i in 0..p.order() {
            for j in 0..p.order() {
                self.a0[(at + i, at + j)] += p.a[(i, j)];
            }
        }
    }

    /// Appends the PID (r = 0) at state index `at` (z, then w); `input` maps v to the states.
    /// The plant state occupies indices 0..m.
    fn pid(&mut self, pid: &Pid, p: &StateSpace, at: usize, input: &[f64]) -> Result<()> {
        let m = p.order();
        let (z, w) = (at, at + 1);
        // v = g_z z + g_w w − h · x_p(t − τ)
        let mut h: Vec<f64> = p.c.iter().map(|c| pid.kp * c).collect();
        let mut g_w = 0.0;
        match pid.filter_time() {
            Some(tf) => {
                for (x, c) in h.iter_mut().zip(&p.c) {
                    *x += pid.kd / tf * c;
                }
                g_w = pid.kd / tf;
                // w' = (C_p x_p(t − τ) − w)/T_f
                self.a0[(w, w)] -= 1.0 / tf;
                for j in 0..m {
                    self.a_tau[(w, j)] += p.c[j] / tf;
                }
            }
            None if pid.kd != 0.0 => {
                let cb = dot(&p.c, &p.b);
                let scale = p.c.iter().map(|x| x.abs()).sum::<f64>()
                    * p.b.iter().map(|x| x.abs()).sum::<f64>();
                if cb.abs() > 1e-12 * scale {
                    return Err(crate::error::DesignError::NeutralPidLoop.into());
                }
                // y' = C_p A_p x_p(t − τ)
                for (j, hj) in h.iter_mut().enumerate() {
                    *hj += pid.kd * (0..m).map(|i| p.c[i] * p.a[(i, j)]).sum::<f64>();
                }
            }
            None => {}
        }
        // z' = −C_p x_p(t − τ)
        for j in 0..m {
            self.a_tau[(z, j)] -= p.c[j];
        }
        for (i, &bi) in input.iter().enumerate() {
            if bi == 0.0 {
                continue;
            }
            self.a0[(i, z)] += bi * pid.ki;
            if pid.filter_time().is_some() {
                self.a0[(i, w)] += bi * g_w;
            }
            for (j, hj) in h.iter().enumerate() {
                self.a_tau[(i, j)] -= bi * hj;
            }
        }
        Ok(())
    }

    fn into_equation(self) -> Result<DelayEquation> {
        if self.tau == self.tau_hat {
            let sum = &self.a_tau + &self.a_hat;
            DelayEquation::new(self.a0, vec![(self.tau, sum)])
        } else {
            DelayEquation::new(
                self.a0,
                vec![(self.tau, self.a_tau), (self.tau_hat, self.a_hat)],
            )
        }
    }
}
