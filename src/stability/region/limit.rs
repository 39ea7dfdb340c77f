//! The stabilisability boundary in θ: its mechanism, the scan, and the paper's classes
//! (see [`super`]).

use super::*;
use crate::error::Param;
use crate::num::root::bisect_predicate;

/// How the stabilising cell closes at a boundary θ (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LimitMechanism {
    /// The first crossing frequency tends to 0: `φ′(0) = 0`, Lemma 2's bound.
    InterlacingAtZero,
    /// A crossing's gain reaches `κ₁ = |D(0)|` at a finite frequency.
    FiniteFrequency,
    /// Two finite-frequency crossings reach the same gain.
    GainCoincidence,
    /// A fold of the phase (`φ = 2πm`, `φ′ = 0`) creates or removes a crossing pair.
    Tangency,
    /// No θ ≥ 0 is stabilisable (no boundary).
    NeverStabilizable,
}

impl LimitMechanism {
    /// A short snake-case name (CSV).
    pub fn name(&self) -> &'static str {
        match self {
            LimitMechanism::InterlacingAtZero => "interlacing_at_zero",
            LimitMechanism::FiniteFrequency => "finite_frequency",
            LimitMechanism::GainCoincidence => "gain_coincidence",
            LimitMechanism::Tangency => "tangency",
            LimitMechanism::NeverStabilizable => "never_stabilizable",
        }
    }
}

/// One end of an interval of stabilisable θ.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Boundary {
    /// The boundary θ = a·τ.
    pub theta: f64,
    /// True when stabilisability starts here (θ just above is stabilisable).
    pub rising: bool,
    /// The crossing frequency where the cell closes (normalised; 0 for interlacing).
    pub omega: f64,
    /// The scaled gain `κ = kα/a³` where the cell closes.
    pub gain: f64,
    /// The mechanism.
    pub mechanism: LimitMechanism,
    /// `|θ_equation − θ_bisection|` when a closed-form equation applies (interlacing,
    /// finite frequency); `None` otherwise.
    pub equation_gap: Option<f64>,
}

/// An interval `[lo, hi)` (closed at 0, else open) of stabilisable θ.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ThetaInterval {
    /// Lower end.
    #[serde(
        serialize_with = "crate::num::complex_json::serialize_extended",
        deserialize_with = "crate::num::complex_json::deserialize_extended"
    )]
    pub lo: f64,
    /// Upper end.
    #[serde(
        serialize_with = "crate::num::complex_json::serialize_extended",
        deserialize_with = "crate::num::complex_json::deserialize_extended"
    )]
    pub hi: f64,
}

/// The exact set of stabilisable θ of one normalised class.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ClassLimit {
    /// The stable factors `F_i` (none: first order).
    pub factors: Vec<StableFactor>,
    /// `sup` of the stabilisable θ (`None`: none is).
    pub theta_exact: Option<f64>,
    /// The interlacing bound `1 − Σβ_i′(0)`: Lemma 1's 1, Lemma 2's `1 − 2ζ/w`,
    /// del Muro's `1 − Σ a/p_i`.
    pub theta_interlacing: f64,
    /// The stabilisable θ as disjoint intervals, ascending.
    pub set: Vec<ThetaInterval>,
    /// Every boundary, ascending.
    pub boundaries: Vec<Boundary>,
    /// Number of exact gain-set decisions made.
    pub evaluations: usize,
}

impl ClassLimit {
    /// True when θ lies in the stabilisable set.
    pub fn contains(&self, theta: f64) -> bool {
        self.set
            .iter()
            .any(|i| (theta > i.lo || (i.lo == 0.0 && theta == 0.0)) && theta < i.hi)
    }

    /// The boundary at `sup` of the set.
    pub fn limit_boundary(&self) -> Option<&Boundary> {
        self.boundaries.iter().rev().find(|b| !b.rising)
    }
}

/// Grid cells in θ per unit for the first scan.
pub(super) const SCAN: usize = 32;
/// Subdivision depth for cells whose winding sequence differs at the ends.
pub(super) const DEPTH: usize = 7;

pub(super) struct Scanner<'a> {
    class: &'a UnstableClass,
    evals: usize,
}

impl Scanner<'_> {
    fn eval(&mut self, theta: f64) -> Result<(bool, Vec<i32>)> {
        if theta >= 1.0 {
            return Ok((false, vec![]));
        }
        self.evals += 1;
        let d = self.class.decide(theta)?;
        Ok((!d.intervals.is_empty(), d.windings))
    }
}

/// The exact set of stabilisable θ for `1/((σ − 1)ΠF_i(σ))·e^(−θσ)` (see the module docs).
///
/// # Errors
/// [`Error::InvalidParameter`] for a factor with `p ≤ 0`, `ζ < 0`, `w ≤ 0` or non-finite
/// values, or a set with more than [`MAX_THETA_BOUNDARIES`] closed-form boundaries;
/// [`Error::NoConvergence`] if a crossing search fails (not expected).
///
/// # Example
/// ```
/// use delaystab::stability::region::{class_limit, StableFactor};
/// // One unstable and one stable real pole p/a = 4: del Muro's bound 1 − 1/4.
/// let l = class_limit(&[StableFactor::Real { p: 4.0 }]).unwrap();
/// assert!((l.theta_exact.unwrap() - 0.75).abs() < 1e-12);
/// ```
pub fn class_limit(factors: &[StableFactor]) -> Result<ClassLimit> {
    let class = UnstableClass::new(factors)?;
    let th_i = class.interlacing_bound();
    let ff = class.finite_frequency_candidates()?;
    let mut nodes: Vec<f64> = (0..SCAN).map(|j| j as f64 / SCAN as f64).collect();
    let delta = 1e-10 * (1.0 + th_i.abs());
    let mut specials: Vec<f64> = vec![th_i];
    specials.extend(ff.iter().map(|c| c.0));
    for &t in &specials {
        // A tight pair around the closed form: a boundary there is bisected in a few steps.
        let eps = 1e-12 * t.abs();
        for x in [t - delta, t - eps, t + eps, t + delta] {
            if (0.0..1.0).contains(&x) {
                nodes.push(x);
            }
        }
    }
    nodes.push(1.0);
    nodes.sort_by(f64::total_cmp);
    nodes.dedup();
    let mut sc = Scanner {
        class: &class,
        evals: 0,
    };
    let mut vals = Vec::with_capacity(nodes.len());
    for &t in &nodes {
        vals.push(sc.eval(t)?);
    }
    // Refine: (θ_a, P_a, sig_a, θ_b, P_b, sig_b, depth).
    let mut raw: Vec<(f64, f64, bool)> = Vec::new(); // (θ stable side, θ unstable side, rising)
    type Cell = (f64, (bool, Vec<i32>), f64, (bool, Vec<i32>), usize);
    let mut stack: Vec<Cell> = Vec::new();
    for i in (0..nodes.len() - 1).rev() {
        stack.push((
            nodes[i],
            vals[i].clone(),
            nodes[i + 1],
            vals[i + 1].clone(),
            0,
        ));
    }
    let mut cells: Vec<(f64, bool)> = vec![(0.0, vals[0].0)];
    while let Some((a, va, b, vb, depth)) = stack.pop() {
        if va.0 != vb.0 {
            // Bisection on the exact predicate, to a few ulps.
            let tol = 2.0 * f64::EPSILON * b.max(1e-300);
            let (lo, hi) = bisect_predicate(|t| Ok::<_, Error>(sc.eval(t)?.0 == va.0), a, b, tol)?;
            let rising = vb.0;
            raw.push(if rising {
                (hi, lo, true)
            } else {
                (lo, hi, false)
            });
            cells.push((b, vb.0));
        } else if va.1 != vb.1 && depth < DEPTH && b - a > 1e-12 {
            let m = 0.5 * (a + b);
            let vm = sc.eval(m)?;
            stack.push((m, vm.clone(), b, vb, depth + 1));
            stack.push((a, va, m, vm, depth + 1));
        } else {
            cells.push((b, vb.0));
        }
    }
    let mut boundaries = Vec::with_capacity(raw.len());
    for (t_stable, t_unstable, rising) in raw {
        boundaries.push(classify(&class, t_stable, t_unstable, rising, th_i, &ff)?);
    }
    boundaries.sort_by(|a, b| a.theta.total_cmp(&b.theta));
    // The set: from P(0) and the ordered boundaries.
    let mut set = Vec::new();
    let mut open: Option<f64> = if vals[0].0 { Some(0.0) } else { None };
    for b in &boundaries {
        if b.rising {
            open = Some(b.theta);
        } else if let Some(lo) = open.take() {
            set.push(ThetaInterval { lo, hi: b.theta });
        }
    }
    // A grid node exactly at a boundary can leave a zero-length interval: drop it and its ends.
    let tiny = |i: &ThetaInterval| i.hi - i.lo <= 8.0 * f64::EPSILON * i.hi.max(1.0);
    let dropped: Vec<ThetaInterval> = set.iter().copied().filter(|i| tiny(i)).collect();
    set.retain(|i| !tiny(i));
    boundaries.retain(|b| {
        !dropped
            .iter()
            .any(|i| (b.rising && b.theta == i.lo) || (!b.rising && b.theta == i.hi))
    });
    // Merge touching intervals (a falling and a rising boundary at the same θ).
    let mut merged: Vec<ThetaInterval> = Vec::with_capacity(set.len());
    for i in set {
        match merged.last_mut() {
            Some(l) if i.lo - l.hi <= 8.0 * f64::EPSILON * i.lo.max(1.0) => {
                let t = l.hi;
                boundaries.retain(|b| !(b.theta == t || b.theta == i.lo));
                l.hi = i.hi;
            }
            _ => merged.push(i),
        }
    }
    let set = merged;
    Ok(ClassLimit {
        factors: factors.to_vec(),
        theta_exact: set.last().map(|i| i.hi),
        theta_interlacing: th_i,
        set,
        boundaries,
        evaluations: sc.evals,
    })
}

/// Identifies the closing cell just inside the stable side and snaps to the closed form.
pub(super) fn classify(
    class: &UnstableClass,
    t_stable: f64,
    t_unstable: f64,
    rising: bool,
    th_i: f64,
    ff: &[(f64, f64)],
) -> Result<Boundary> {
    let d = class.decide(t_stable)?;
    // The narrowest stabilising interval is the one that closes.
    let iv = d
        .intervals
        .iter()
        .min_by(|a, b| {
            let w = |i: &ScaledGainInterval| i.hi.map_or(f64::INFINITY, |h| (h - i.lo) / h);
            w(a).total_cmp(&w(b))
        })
        .copied();
    let t_b = 0.5 * (t_stable + t_unstable);
    let tol = 1e-8 * (1.0 + t_b.abs());
    let mut out = Boundary {
        theta: t_b,
        rising,
        omega: iv.and_then(|i| i.hi_crossing).map_or(f64::NAN, |c| c.omega),
        gain: iv.map_or(f64::NAN, |i| i.lo),
        mechanism: LimitMechanism::GainCoincidence,
        equation_gap: None,
    };
    let Some(iv) = iv else {
        return Ok(out);
    };
    match (iv.lo_crossing, iv.hi_crossing) {
        (None, hi) => {
            if (t_b - th_i).abs() <= tol {
                out.theta = th_i;
                out.omega = 0.0;
                out.gain = class.k1;
                out.mechanism = LimitMechanism::InterlacingAtZero;
                out.equation_gap = Some((t_b - th_i).abs());
            } else {
                out.mechanism = LimitMechanism::FiniteFrequency;
                out.gain = class.k1;
                let om = hi.map_or(f64::NAN, |c| c.omega);
                if let Some(&(t, w)) = ff
                    .iter()
                    .filter(|c| (c.0 - t_b).abs() <= tol)
                    .min_by(|a, b| (a.1 - om).abs().total_cmp(&(b.1 - om).abs()))
                {
                    out.equation_gap = Some((t - t_b).abs());
                    out.theta = t;
                    out.omega = w;
                }
            }
        }
        (Some(l), Some(h)) => {
            out.gain = 0.5 * (l.gain + h.gain);
            if (l.omega - h.omega).abs() <= 1e-3 * h.omega.max(l.omega) {
                out.mechanism = LimitMechanism::Tangency;
                out.omega = 0.5 * (l.omega + h.omega);
            } else {
                out.mechanism = LimitMechanism::GainCoincidence;
                out.omega = h.omega;
            }
        }
        (Some(l), None) => {
            out.gain = l.gain;
            out.omega = l.omega;
        }
    }
    Ok(out)
}

// ---------------------------------------------------------------------------------------------
// The paper's classes.

/// The exact stabilising set of scaled gains `κ = kα/a³` of eq. (9) normalised, at `θ = aτ`
/// (the gains of the original plant are `k = κa³/α`).
///
/// # Errors
/// [`Error::InvalidParameter`] for `ζ < 0`, `w ≤ 0`, `θ < 0` or non-finite values.
///
/// # Example
/// ```
/// use delaystab::stability::region::scaled_gain_set;
/// let g = scaled_gain_set(1.0, 4.0, 0.2).unwrap();
/// assert_eq!(g.intervals.len(), 1);
/// assert_eq!(g.intervals[0].lo, 16.0); // κ₁ = w²
/// ```
pub fn scaled_gain_set(zeta: f64, w: f64, theta: f64) -> Result<ScaledGainSet> {
    if !(theta.is_finite() && theta >= 0.0) {
        return Err(Error::invalid(
            Param::RegionTheta,
            format!("a·τ must be ≥ 0, got {theta}"),
        ));
    }
    UnstableClass::new(&[StableFactor::Pair { zeta, w }])?.decide(theta)
}

/// The exact stabilisability limit of eq. (9) at one `(ζ, w = ω_n/a)`, beside Lemma 2's bound.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RegionPoint {
    /// Damping ratio ζ.
    pub zeta: f64,
    /// `w = ω_n/a`.
    pub w: f64,
    /// The largest stabilisable `a·τ` (sup of the set; `None`: no θ ≥ 0 is stabilisable).
    pub theta_exact: Option<f64>,
    /// Lemma 2's bound `1 − 2ζ/w` (no θ ≥ 0 when ≤ 0).
    pub theta_paper: f64,
    /// `max(θ_paper, 0) − θ_exact` (0 for an empty set): positive where the paper is
    /// optimistic (claims delays that no gain stabilises), negative where conservative.
    pub difference: f64,
    /// Length of the θ set where the paper's claim and the exact answer differ (the symmetric
    /// difference of `[0, θ_paper)` and the exact set; ≥ |difference|).
    pub disagreement: f64,
    /// The crossing frequency at the limit (normalised, `ω = a·ω̃`; 0 for interlacing).
    pub omega_at_limit: Option<f64>,
    /// The scaled gain `κ = kα/a³` at the limit.
    pub gain_at_limit: Option<f64>,
    /// How stabilisability is lost at the limit.
    pub mechanism: LimitMechanism,
    /// The stabilisable θ as intervals (one `[0, θ*)` in the common case).
    pub set: Vec<ThetaInterval>,
    /// True when the set is one interval starting at 0.
    pub is_interval_from_zero: bool,
    /// All boundaries with their mechanisms.
    pub boundaries: Vec<Boundary>,
    /// Number of exact gain-set decisions made.
    pub evaluations: usize,
}

impl RegionPoint {
    fn from_limit(zeta: f64, w: f64, l: ClassLimit) -> RegionPoint {
        let theta_paper = 1.0 - 2.0 * zeta / w;
        let p = theta_paper.clamp(0.0, 1.0);
        let exact = l.theta_exact.unwrap_or(0.0);
        // Symmetric difference of [0, p) and the set.
        let inside: f64 = l
            .set
            .iter()
            .map(|i| (i.hi.min(p) - i.lo.min(p)).max(0.0))
            .sum();
        let total: f64 = l.set.iter().map(|i| i.hi - i.lo).sum();
        let disagreement = (p - inside) + (total - inside);
        let lb = l.limit_boundary().copied();
        RegionPoint {
            zeta,
            w,
            theta_exact: l.theta_exact,
            theta_paper,
            difference: p - exact,
            disagreement,
            omega_at_limit: lb.map(|b| b.omega),
            gain_at_limit: lb.map(|b| b.gain),
            mechanism: lb.map_or(LimitMechanism::NeverStabilizable, |b| b.mechanism),
            is_interval_from_zero: l.set.len() == 1 && l.set[0].lo == 0.0,
            set: l.set,
            boundaries: l.boundaries,
            evaluations: l.evaluations,
        }
    }
}

/// The exact largest `θ = aτ` for which a static gain stabilises
/// `α/((s − a)(s² + 2ζω_n s + ω_n²))·e^(−τs)` with `w = ω_n/a`, and the whole stabilisable
/// set, against Lemma 2's `θ < 1 − 2ζ/w` (see the module docs for the method).
///
/// # Errors
/// [`Error::InvalidParameter`] for `ζ < 0`, `w ≤ 0` or non-finite values, or when
/// `2ζw < 1` and w is so large that the set has more than [`MAX_THETA_BOUNDARIES`]
/// boundaries (about `w/π`; w up to about 1.25·10⁵ is accepted); [`Error::NoConvergence`] if a
/// crossing search fails (not expected).
///
/// # Example
/// ```
/// use delaystab::stability::region::{stabilizability_limit, LimitMechanism};
/// // Strongly damped, fast pair: Lemma 2 is exact.
/// let p = stabilizability_limit(1.0, 4.0).unwrap();
/// assert_eq!(p.mechanism, LimitMechanism::InterlacingAtZero);
/// assert!((p.theta_exact.unwrap() - 0.5).abs() < 1e-15);
/// // ζ = 0.1, w = 2: 2ζw < 1, so θ = 0 is not stabilisable (Routh), yet Lemma 2 claims
/// // every θ < 0.9; the exact set is an interval away from 0.
/// let q = stabilizability_limit(0.1, 2.0).unwrap();
/// assert!(!q.is_interval_from_zero && q.set.len() == 1 && q.set[0].lo > 0.5);
/// assert_eq!(q.boundaries[0].mechanism, LimitMechanism::FiniteFrequency);
/// ```
pub fn stabilizability_limit(zeta: f64, w: f64) -> Result<RegionPoint> {
    let l = class_limit(&[StableFactor::Pair { zeta, w }])?;
    Ok(RegionPoint::from_limit(zeta, w, l))
}

/// Lemma 1's class `α/(s − a)·e^(−τs)` by the same machinery (exact answer: θ* = 1).
///
/// # Errors
/// [`Error::NoConvergence`] if a crossing search fails (not expected).
///
/// # Example
/// ```
/// let l = delaystab::stability::region::first_order_limit().unwrap();
/// assert!((l.theta_exact.unwrap() - 1.0).abs() < 1e-12);
/// ```
pub fn first_order_limit() -> Result<ClassLimit> {
    class_limit(&[])
}

/// One unstable pole a and stable real poles `−p_i` (given as `p_i/a > 0`), by the same
/// machinery; compare with del Muro et al.'s `θ < 1 − Σ a/p_i` ([`ClassLimit::theta_interlacing`]).
///
/// # Errors
/// [`Error::InvalidParameter`] for a non-positive or non-finite `p_i/a`.
///
/// # Example
/// ```
/// let l = delaystab::stability::region::real_poles_limit(&[3.0, 6.0]).unwrap();
/// assert!((l.theta_exact.unwrap() - 0.5).abs() < 1e-12);
/// ```
pub fn real_poles_limit(p_over_a: &[f64]) -> Result<ClassLimit> {
    let f: Vec<StableFactor> = p_over_a.iter().map(|&p| StableFactor::Real { p }).collect();
    class_limit(&f)
}
