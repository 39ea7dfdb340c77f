//! The one-parameter families of loops `p ↦ Δ(s; p)` (delay, pole factor, gain factor) and the
//! bound τ\* beyond which the loop is provably unstable (module docs of [`super`]).

use super::Mismatch;
use super::crossing::{char_rows, residual};
use crate::error::{Error, Result};
use crate::lti::DelayEquation;
use crate::lti::Plant;
use crate::num::ComplexLu as Lu;
use crate::poly::Poly;
use crate::sim::model::Loop;
use faer::Mat;
use num_complex::Complex64;

/// A one-parameter family of loops `p ↦ Δ(s; p)`.
pub(super) enum Family {
    Delay {
        a0: Mat<f64>,
        a_tau: Mat<f64>,
        hat: Option<(f64, Mat<f64>)>,
    },
    Plant {
        base: Box<Loop>,
        mismatch: Mismatch,
        num: Poly,
        den: Poly,
        /// `D(s)/(s − a)` and `a` (pole family).
        deflated: Option<(Poly, f64)>,
    },
    /// Any named parameter (absolute value).
    Named(Box<crate::analysis::sweep::ParameterFamily>),
}

impl Family {
    pub(super) fn equation(&self, p: f64) -> Result<DelayEquation> {
        match self {
            Family::Delay { a0, a_tau, hat } => {
                let mut terms = vec![(p, a_tau.clone())];
                if let Some((t, a)) = hat {
                    terms.push((*t, a.clone()));
                }
                DelayEquation::new(a0.clone(), terms)
            }
            Family::Plant {
                base,
                mismatch,
                num,
                den,
                deflated,
            } => {
                let (n, d) = match (mismatch, deflated) {
                    (Mismatch::Gain, _) => (num.scale(p), den.clone()),
                    (Mismatch::Pole, Some((q, a))) => (num.clone(), den + &q.scale(a * (1.0 - p))),
                    _ => {
                        return Err(Error::NotCertified {
                            what: "pole family",
                            detail: "the family has no deflated pole".into(),
                        });
                    }
                };
                let mut lp = (**base).clone();
                lp.set_transfer(Plant::new(n, d, 0.0)?)?;
                lp.assemble()?.loop_equation()
            }
            Family::Named(f) => f.at(p)?.assemble()?.loop_equation(),
        }
    }

    /// `∂Δ/∂p (s)`, row-major.
    pub(super) fn dchar(&self, p: f64, s: Complex64) -> Result<Vec<Complex64>> {
        match self {
            Family::Delay { a_tau, .. } => {
                let d = a_tau.nrows();
                let e = s * (-s * p).exp();
                Ok((0..d * d).map(|k| e * a_tau[(k / d, k % d)]).collect())
            }
            Family::Plant { .. } | Family::Named(_) => {
                let h = 1e-6 * p.abs().max(1.0);
                let hi = self.equation(p + h)?.char_matrix(s);
                let lo = self.equation(p - h)?.char_matrix(s);
                let d = hi.nrows();
                Ok((0..d * d)
                    .map(|k| (hi[(k / d, k % d)] - lo[(k / d, k % d)]) / (2.0 * h))
                    .collect())
            }
        }
    }

    /// Smallest admissible parameter (τ ≥ 0).
    pub(super) fn min_param(&self) -> f64 {
        match self {
            Family::Delay { .. } => 0.0,
            Family::Plant { .. } | Family::Named(_) => f64::NEG_INFINITY,
        }
    }
}

pub(super) fn delay_family(lp: &Loop) -> Result<(Family, f64)> {
    let tau_hat = lp.model_delay();
    let predictor = matches!(lp.controller, crate::sim::model::Controller::Predictor(_));
    // A probe delay distinct from τ̂ and > 0, so that A_τ and A_τ̂ come out separately.
    let probe = 1.0 + 2.0 * tau_hat.max(lp.delay()) + 0.123_456_789;
    let mut b = lp.unforced()?;
    b.set_delay(probe)?;
    let eq = b.assemble()?.loop_equation()?;
    let d = eq.dim();
    let mut a_tau = Mat::<f64>::zeros(d, d);
    let mut hat = None;
    for (t, a) in eq.delayed() {
        if *t == probe {
            a_tau = a.clone();
        } else if predictor && *t == tau_hat {
            hat = Some((tau_hat, a.clone()));
        } else {
            return Err(Error::NotCertified {
                what: "delay family",
                detail: format!("unexpected delay {t} in the assembled loop"),
            });
        }
    }
    Ok((
        Family::Delay {
            a0: eq.a0().clone(),
            a_tau,
            hat,
        },
        tau_hat,
    ))
}

/// The true plant's rational part `(N, D)`, D monic.
pub(super) fn true_plant(lp: &Loop) -> Result<(Poly, Poly)> {
    let p = lp.linear_plant()?;
    Ok((p.num().clone(), p.den().clone()))
}

/// The rightmost real pole `a > 0` of `D` (Newton-polished) and `D/(s − a)`.
pub(super) fn unstable_real_pole(den: &Poly) -> Result<Option<(f64, Poly)>> {
    let roots = den.roots()?;
    let scale = 1.0 + roots.iter().map(|z| z.norm()).fold(0.0, f64::max);
    let Some(mut a) = roots
        .iter()
        .filter(|z| z.im.abs() <= 1e-8 * scale && z.re > 0.0)
        .map(|z| z.re)
        .reduce(f64::max)
    else {
        return Ok(None);
    };
    let dd = den.derivative();
    for _ in 0..4 {
        let g = dd.eval(a);
        if g != 0.0 {
            a -= den.eval(a) / g;
        }
    }
    // Synthetic division: D(s) = (s − a) Q(s) + remainder.
    let c = den.coeffs();
    let n = c.len() - 1;
    let mut q = vec![0.0; n];
    let mut acc = 0.0;
    for i in (1..=n).rev() {
        acc = c[i] + a * acc;
        q[i - 1] = acc;
    }
    Ok(Some((a, Poly::new(q))))
}

/// τ\* of the module docs: the loop is unstable for every τ ≥ τ\* (None if the true plant has
/// no unstable pole or the bound cannot be established).
pub(super) fn unstable_tail(fam: &Family, lp: &Loop) -> Result<Option<f64>> {
    let Family::Delay { a0, a_tau, hat } = fam else {
        return Ok(None);
    };
    let (_, den) = true_plant(lp)?;
    let Some(pstar) = den
        .roots()?
        .into_iter()
        .filter(|z| z.re > 0.0)
        .max_by(|x, y| x.re.total_cmp(&y.re))
    else {
        return Ok(None);
    };
    // M(s) = sI − A0 − A_τ̂ e^(−sτ̂): the loop with the measurement path cut.
    let m_eq = DelayEquation::new(a0.clone(), hat.iter().cloned().collect())?;
    let d = m_eq.dim();
    if residual(&m_eq, pstar) > 1e-8 {
        return Ok(None); // p* is not a zero of det M: the argument does not apply
    }
    let at: Vec<Complex64> = (0..d * d)
        .map(|k| Complex64::new(a_tau[(k / d, k % d)], 0.0))
        .collect();
    let mut best: Option<f64> = None;
    for div in [2.0, 4.0, 8.0] {
        let r = pstar.re / div;
        let mut tstar = 0.0f64;
        let mut ok = true;
        for k in 0..720 {
            let th = 2.0 * std::f64::consts::PI * k as f64 / 720.0;
            let s = pstar + Complex64::from_polar(r, th);
            let Some(lu) = Lu::new(char_rows(&m_eq, s), d, 0.0) else {
                ok = false;
                break;
            };
            let nrm = 1.5 * lu.solve_norm(&at);
            if !nrm.is_finite() {
                ok = false;
                break;
            }
            tstar = tstar.max(nrm.ln() / s.re);
        }
        if ok {
            best = Some(best.map_or(tstar, |b: f64| b.min(tstar)));
        }
    }
    Ok(best)
}
