//! The PID loop as a value: the plant, the structure (PID alone, or outer loop around the
//! predictor–controller), the optional derivative filter; its loop transfer `H(s)` (delay
//! included), and its exact spectrum.
//!
//! `H(s)` is the transfer from the PID's output to the measurement with the loop otherwise
//! closed: `G(s)e^(−τs)` alone; around the predictor–controller (ERRATA 8: the PID's output is
//! the predictor–controller's reference `v`) it is read off the inner loop's delay equation,
//! `H(s) = e^(−τs)·C_p·[Δ(s)⁻¹ b_v]_(x_p)` with `b_v = N̄·[B_p; B]`, so a model-delay mismatch
//! `τ̂ ≠ τ` is exact too. With `τ̂ = τ` and model = plant, `H = N̄·N(s)/D_F(s)·e^(−τs)`
//! (`D_F` the placed polynomial) and the error dynamics (15) are a fixed factor of the
//! characteristic function that does not depend on the PID.

use crate::design::pid::Pid;
use crate::design::predictor::{PredictorController, pid_closed_loop};
use crate::error::{Error, Result, finite};
use crate::lti::DelayEquation;
use crate::lti::Plant;
use crate::lti::ss::{Realization, StateSpace};
use crate::num::ComplexLu;
use crate::stability::roots::{RootsOptions, rightmost_roots, roots_right_of};
use num_complex::Complex64;

/// Largest derivative-filter ratio N of `kd·s/(1 + s·kd/(N·kp))` (and 1/it the smallest):
/// beyond it the filter pole `N·kp/kd` leaves the plant's scale by more than the loop-gain
/// limit and the loop is numerically neutral; an input error naming this limit.
pub const MAX_FILTER_N: f64 = 1e8;

/// One spectral check of the PID loop ([`PidLoop::spectral_verdict`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SpectralVerdict {
    /// The rightmost roots certified: the number with `Re s > 0` and the spectral abscissa.
    Roots {
        /// Roots with `Re s > 0`.
        rhp_roots: usize,
        /// Largest real part.
        abscissa: f64,
    },
    /// The roots with `Re s > 0` counted by the argument principle alone (no abscissa).
    Count {
        /// Roots with `Re s > 0`.
        rhp_roots: usize,
    },
    /// Neither the roots nor the count could be certified.
    Undecided,
}

impl SpectralVerdict {
    /// The number of roots with `Re s > 0`, when decided.
    pub fn rhp_roots(&self) -> Option<usize> {
        match *self {
            SpectralVerdict::Roots { rhp_roots, .. } | SpectralVerdict::Count { rhp_roots } => {
                Some(rhp_roots)
            }
            SpectralVerdict::Undecided => None,
        }
    }

    /// The spectral abscissa, when the roots were certified.
    pub fn abscissa(&self) -> Option<f64> {
        match *self {
            SpectralVerdict::Roots { abscissa, .. } => Some(abscissa),
            _ => None,
        }
    }

    /// Stable (every root in `Re s < 0`), when decided: a negative abscissa, or a count of 0
    /// along a contour on the imaginary axis that resolved (no root on it).
    pub fn stable(&self) -> Option<bool> {
        match *self {
            SpectralVerdict::Roots {
                rhp_roots,
                abscissa,
            } => Some(rhp_roots == 0 && abscissa < 0.0),
            SpectralVerdict::Count { rhp_roots } => Some(rhp_roots == 0),
            SpectralVerdict::Undecided => None,
        }
    }
}

/// Where the PID sits.
#[derive(Debug, Clone, PartialEq)]
pub enum Structure {
    /// `u = PID(r − y)` on the plant (structure (a) of Fig. 7).
    Alone,
    /// `v = PID(r − y)` is the reference of the predictor–controller (structure (b), Fig. 7).
    AroundPredictor(PredictorController),
}

/// A PID loop `C(s)·H(s)`, `C = kp + ki/s + kd·s/(1 + s·T_f)`, `T_f = kd/(N·kp)` (or `T_f = 0`).
#[derive(Debug, Clone)]
pub struct PidLoop {
    plant: Plant,
    plant_ss: StateSpace,
    structure: Structure,
    filter_n: Option<f64>,
    inner: Option<DelayEquation>,
    input: Vec<f64>,
}

impl PidLoop {
    /// The PID alone on `plant`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a plant without dynamics or with a pole on the
    /// imaginary axis (its frequency response is undefined there).
    ///
    /// # Example
    /// ```
    /// use delaystab::{design::pid_region::PidLoop, lti::Plant};
    /// let lp = PidLoop::alone(&Plant::first_order(1.0, 1.0, 0.2).unwrap()).unwrap();
    /// assert_eq!(lp.relative_degree(), 1);
    /// ```
    pub fn alone(plant: &Plant) -> Result<PidLoop> {
        Self::build(plant, Structure::Alone)
    }

    /// The PID as the outer loop around `pc` (its model may differ from `plant`).
    ///
    /// # Errors
    /// As [`PidLoop::alone`].
    pub fn around_predictor(plant: &Plant, pc: &PredictorController) -> Result<PidLoop> {
        Self::build(plant, Structure::AroundPredictor(pc.clone()))
    }

    fn build(plant: &Plant, structure: Structure) -> Result<PidLoop> {
        if plant.order() == 0 {
            return Err(Error::invalid(
                crate::error::Param::Plant,
                "has no dynamics",
            ));
        }
        let poles = plant.poles()?;
        let scale = poles.iter().map(|p| p.norm()).fold(1.0, f64::max);
        if poles.iter().any(|p| p.re.abs() <= 1e-12 * scale) {
            return Err(Error::invalid(
                crate::error::Param::Plant,
                "a pole on the imaginary axis (e.g. an integrator) is not supported by the PID sets",
            ));
        }
        let plant_ss = StateSpace::from_plant(plant, Realization::Controllable)?;
        let (inner, input) = match &structure {
            Structure::Alone => (None, Vec::new()),
            Structure::AroundPredictor(pc) => {
                let eq = pc.closed_loop(&plant_ss, plant.delay())?;
                let mut input: Vec<f64> =
                    plant_ss.b.iter().map(|b| pc.reference_gain * b).collect();
                input.extend(pc.ss.b.iter().map(|b| pc.reference_gain * b));
                (Some(eq), input)
            }
        };
        Ok(PidLoop {
            plant: plant.clone(),
            plant_ss,
            structure,
            filter_n: None,
            inner,
            input,
        })
    }

    /// The same loop with the derivative filter `1/(1 + s·kd/(N·kp))`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for `N ≤ 0` or non-finite.
    pub fn with_filter(mut self, n: f64) -> Result<PidLoop> {
        let n = finite(crate::error::Param::FilterN, n)?;
        if n <= 0.0 {
            return Err(Error::invalid(
                crate::error::Param::FilterN,
                format!("must be > 0, got {n}"),
            ));
        }
        if !(1.0 / MAX_FILTER_N..=MAX_FILTER_N).contains(&n) {
            return Err(Error::invalid(
                crate::error::Param::FilterN,
                format!("{n:e} is outside [1e-8, 1e8]"),
            ));
        }
        self.filter_n = Some(n);
        Ok(self)
    }

    /// The plant.
    pub fn plant(&self) -> &Plant {
        &self.plant
    }

    /// The structure.
    pub fn structure(&self) -> &Structure {
        &self.structure
    }

    /// The filter divisor `N`, if any.
    pub fn filter_n(&self) -> Option<f64> {
        self.filter_n
    }

    /// Relative degree of `H` (that of the plant: the predictor–controller keeps it).
    pub fn relative_degree(&self) -> usize {
        self.plant.den().degree() - self.plant.num().degree()
    }

    /// True when `kd ≠ 0` makes the loop a neutral delay equation (relative degree 1,
    /// unfiltered derivative).
    pub fn neutral_with_derivative(&self) -> bool {
        self.relative_degree() == 1 && self.filter_n.is_none()
    }

    /// A typed refusal of a neutral loop.
    pub(crate) fn neutral_error() -> Error {
        crate::error::DesignError::NeutralPidLoop.into()
    }

    /// Derivative filter time constant `T_f = kd/(N·kp)` (0 without a filter or with `kd = 0`).
    pub fn filter_time(&self, kp: f64, kd: f64) -> f64 {
        match self.filter_n {
            Some(n) if kd != 0.0 && kp != 0.0 => kd / (n * kp),
            _ => 0.0,
        }
    }

    /// The controller with these gains (and this loop's filter).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] from [`Pid`] (e.g. a filter with `kp ≤ 0` and `kd ≠ 0`).
    pub fn pid(&self, kp: f64, ki: f64, kd: f64) -> Result<Pid> {
        let pid = Pid::new(kp, ki, kd)?;
        match self.filter_n {
            Some(n) if kd != 0.0 => pid.with_filter(n),
            _ => Ok(pid),
        }
    }

    /// `H(s)`: PID output → measurement, delay included.
    pub fn h(&self, s: Complex64) -> Complex64 {
        match &self.inner {
            None => self.plant.g(s) * (-s * self.plant.delay()).exp(),
            Some(eq) => {
                let d = eq.dim();
                let m = eq.char_matrix(s);
                let buf: Vec<Complex64> = (0..d * d).map(|k| m[(k / d, k % d)]).collect();
                let Some(lu) = ComplexLu::new(buf, d, 0.0) else {
                    return Complex64::new(f64::INFINITY, 0.0);
                };
                let b: Vec<Complex64> =
                    self.input.iter().map(|&v| Complex64::new(v, 0.0)).collect();
                let x = lu.solve(&b);
                let y: Complex64 = self.plant_ss.c.iter().zip(&x).map(|(c, xi)| xi * *c).sum();
                y * (-s * self.plant.delay()).exp()
            }
        }
    }

    /// `H'(s)`: analytic for the PID alone, central difference (step `10⁻⁶·max(1, |s|)`)
    /// around the predictor.
    pub fn dh(&self, s: Complex64) -> Complex64 {
        match &self.inner {
            None => {
                let (n, dn) = self.plant.num().eval_c_d(s);
                let (d, dd) = self.plant.den().eval_c_d(s);
                let tau = self.plant.delay();
                ((dn * d - n * dd) / (d * d) - tau * n / d) * (-s * tau).exp()
            }
            Some(_) => {
                let h = 1e-6 * s.norm().max(1.0);
                let e = Complex64::new(h, 0.0);
                (self.h(s + e) - self.h(s - e)) / (2.0 * h)
            }
        }
    }

    /// The closed loop's delay equation (derivative on the measurement, as simulated).
    ///
    /// # Errors
    /// [`Error::Design`] for a neutral loop; errors of [`Pid`] and of the loop builders.
    pub fn delay_equation(&self, kp: f64, ki: f64, kd: f64) -> Result<DelayEquation> {
        if kd != 0.0 && self.neutral_with_derivative() {
            return Err(Self::neutral_error());
        }
        let pid = self.pid(kp, ki, kd)?;
        match &self.structure {
            Structure::Alone => pid_closed_loop(&pid, &self.plant_ss, self.plant.delay()),
            Structure::AroundPredictor(pc) => {
                pc.closed_loop_with_pid(&pid, &self.plant_ss, self.plant.delay())
            }
        }
    }

    /// Spectral verdict at one gain triple: the number of characteristic roots with
    /// `Re s > 0` and the spectral abscissa (spectral method, [`rightmost_roots`]). When every
    /// rightmost root found lies right of the axis, the count is the argument principle's on
    /// the right half plane ([`roots_right_of`]) rather than more and more rightmost roots
    /// (those stay the fallback, up to [`crate::stability::roots::MAX_ROOTS`]).
    ///
    /// # Errors
    /// As [`PidLoop::delay_equation`] and [`rightmost_roots`].
    pub fn spectral_count(&self, kp: f64, ki: f64, kd: f64) -> Result<(usize, f64)> {
        let eq = self.delay_equation(kp, ki, kd)?;
        // Few roots first: certifying many rightmost roots needs a much finer discretisation.
        // With ki = 0 the integral state is decoupled (z' = −y feeds nothing): its root s = 0
        // is not part of the loop and is dropped.
        let scale = eq.a0().norm_max().max(1.0);
        let mut count = 2;
        loop {
            let r = rightmost_roots(&eq, &RootsOptions { count, nodes: None })?;
            // Each root as often as its multiplicity: with ki = 0 a loop root next to the
            // integral state's s = 0 is merged with it into one double root, and dropping
            // the pair would hide the loop's own rightmost root.
            let mut roots: Vec<Complex64> = r
                .roots
                .iter()
                .flat_map(|c| std::iter::repeat_n(c.s, c.multiplicity.max(1)))
                .collect();
            if ki == 0.0 {
                if let Some(i) = (0..roots.len())
                    .filter(|&i| roots[i].norm() <= 1e-9 * scale)
                    .min_by(|&a, &b| roots[a].norm().total_cmp(&roots[b].norm()))
                {
                    roots.remove(i);
                }
            }
            let n = roots.iter().filter(|s| s.re > 0.0).count();
            let sa = roots.iter().map(|s| s.re).fold(f64::NEG_INFINITY, f64::max);
            if n < roots.len() && !roots.is_empty() {
                return Ok((n, sa));
            }
            if let Some(m) = Self::rhp_by_contour(&eq, ki).filter(|&m| m >= n) {
                return Ok((m, sa));
            }
            let max = crate::stability::roots::MAX_ROOTS;
            if count >= max {
                return Err(Error::NotCertified {
                    what: "PID loop's right-half-plane roots",
                    detail: format!("more than {n} roots right of the axis"),
                });
            }
            count = (r.roots.len() + 2).min(max);
        }
    }

    /// The roots with `Re s > 0` by the argument principle alone; the contour runs just right
    /// of s = 0 when ki = 0 (the decoupled integral state's root).
    fn rhp_by_contour(eq: &DelayEquation, ki: f64) -> Option<usize> {
        let sigma = if ki == 0.0 {
            1e-9 * eq.a0().norm_max().max(1.0)
        } else {
            0.0
        };
        roots_right_of(eq, sigma)
    }

    /// [`PidLoop::spectral_count`] that does not fail when the rightmost roots cannot all be
    /// certified (a large high-frequency loop gain `kd·N·G`, roots far out): the number of
    /// roots with `Re s > 0` is then counted by the argument principle alone
    /// ([`roots_right_of`]; a contour just right of s = 0 when ki = 0, whose decoupled integral
    /// state has the root 0), without the abscissa; [`SpectralVerdict::Undecided`] when that
    /// contour does not resolve either.
    ///
    /// # Errors
    /// As [`PidLoop::delay_equation`] (input errors, never a numerical failure).
    pub fn spectral_verdict(&self, kp: f64, ki: f64, kd: f64) -> Result<SpectralVerdict> {
        match self.spectral_count(kp, ki, kd) {
            Ok((rhp_roots, abscissa)) => Ok(SpectralVerdict::Roots {
                rhp_roots,
                abscissa,
            }),
            Err(Error::NoConvergence { .. } | Error::NotCertified { .. }) => {
                let eq = self.delay_equation(kp, ki, kd)?;
                Ok(match Self::rhp_by_contour(&eq, ki) {
                    Some(rhp_roots) => SpectralVerdict::Count { rhp_roots },
                    None => SpectralVerdict::Undecided,
                })
            }
            Err(e) => Err(e),
        }
    }

    /// A frequency scale of the loop: the largest pole/zero modulus (plant and placed
    /// poles), at least `1/τ`'s tenth and 10⁻³.
    pub(crate) fn omega_scale(&self) -> f64 {
        let mut w: f64 = 1e-3;
        for p in self.plant.poles().unwrap_or_default() {
            w = w.max(p.norm());
        }
        for z in self.plant.zeros().unwrap_or_default() {
            w = w.max(z.norm());
        }
        if let Structure::AroundPredictor(pc) = &self.structure {
            let a = crate::design::place::closed_loop_matrix(&pc.ss, &pc.f);
            for p in crate::lti::ss::eigenvalues(&a).unwrap_or_default() {
                w = w.max(p.norm());
            }
        }
        let tau = self.plant.delay();
        if tau > 0.0 {
            w = w.max(0.1 / tau);
        }
        w
    }
}
