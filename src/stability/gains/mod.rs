//! The exact set of stabilising static gains, by D-subdivision, confirmed spectrally.
//!
//! For `u = r − k·y` on `G(s)e^(−τs)`, `G = N/D` strictly proper (D monic, `n = deg D`,
//! `m = deg N < n`), the closed-loop characteristic function is the retarded quasi-polynomial
//! `F(s, k) = D(s) + k N(s) e^(−τs)`. [`stabilizing_gains`] returns every open interval of
//! real `k` (positive and negative) on which all roots of `F(·, k)` have `Re s < 0`.
//!
//! # Method (D-subdivision)
//! Roots depend continuously on `k` and, the equation being retarded, cannot come from
//! `Re s = +∞`; so the number of right-half-plane (RHP) roots changes only at gains where a root
//! lies on the imaginary axis: `k = −1/G(0)` (root `s = 0`), `k = −1/(G(jω)e^(−jωτ))` at each
//! `ω > 0` where `G(jω)e^(−jωτ)` is real and nonzero (a conjugate pair `±jω`), and `k = 0` when
//! `D` has roots on the axis. Between consecutive crossing gains the count is constant. It is
//! known at `k = 0` (the open-loop RHP poles, from [`Plant::poles`]) and carried across each
//! crossing by the crossing direction: at a simple root `s₀ = jω`,
//! `ds/dk = −N e^(−τs₀) / ∂F/∂s`, and the count changes by `+1` (ω = 0) or `+2` (ω > 0) per
//! root with `Re ds/dk > 0` as `k` increases. Axis poles at `k = 0` are treated the same way,
//! so `k = 0` is then itself a boundary. A pole of multiplicity `m ≥ 2` at the origin
//! (`D = sᵐD₁`) is one cluster, carried across `k = 0` by its Puiseux expansion
//! `sᵐ ≈ −k N(0)/D₁(0)` (and the next term for a root leaving along the axis). Other degenerate
//! crossings (double roots, `Re ds/dk = 0`) are not resolved by the derivative: the counts are
//! then taken from the spectral method.
//!
//! # Finding the crossing frequencies
//! `G(jω)e^(−jωτ)` is real iff its phase `θ(ω) = arg N(jω) − arg D(jω) − ωτ ∈ πℤ`, the same
//! condition as `P_i(ω)cos ωτ − P_r(ω) sin ωτ = 0` with `P = N(jω)·conj D(jω)`
//! ([`Poly::jw_parts`]). θ is evaluated as a **continuous** sum of per-root phases
//! (`arg(jω − q)`, q a pole or zero off the axis, `dθ_q/dω = −Re q/|jω − q|²`), with
//! rigorous bounds on `|θ'|` and `|θ''|` over any interval `[ω_a, ω_b]` from the distances of
//! the roots to it. An interval is
//! - **discarded** when the Lipschitz and Taylor envelopes of θ contain no multiple of π;
//! - **solved** when `|θ'(ω_a)| > sup|θ''|·(ω_b − ω_a)` (θ is then monotone there): each level
//!   between `θ(ω_a)` and `θ(ω_b)` is one crossing, refined by the Illinois method;
//! - otherwise **bisected**, down to a width of `10⁻¹³·Ω`; at that width a level crossed by the
//!   end values is recorded, one merely touched is not (a tangential touch does not change the
//!   count: the root locus stays on one side of the axis; two crossings closer than `10⁻¹³Ω`
//!   bound a gain sliver of relative width ~10⁻¹³ that is ignored).
//!
//! No crossing can be missed by sampling, since no sampling step is chosen: every discarded
//! interval is certified free of crossings by the bounds. Roots exactly on the axis split the
//! search (their phase jumps by π there); axis zeros give no crossing (`G = 0`).
//!
//! # Where the frequency search may stop
//! *τ > 0.* At a crossing `s = jω` with gain `k`, `k N e^(−τs) = −D`, so
//! `∂F/∂s = D′ + k(N′ − τN)e^(−τs) = D·(D′/D − N′/N + τ)` and `−N e^(−τs)/D = 1/k`, hence
//! `ds/dk = 1 / (k·(R(jω) + τ))` with `R = D′/D − N′/N = Σ_p 1/(s − p) − Σ_z 1/(s − z)`.
//! For `ω > Ω₁ = max(|p|, |z|) + (n + m)/τ` every `|jω − q| ≥ ω − |q| > (n+m)/τ`, so
//! `|R(jω)| < τ`, `Re(R + τ) > 0`, and `sign Re(ds/dk) = sign k`: **every crossing beyond Ω₁
//! moves a pair into the RHP as |k| grows.** Moreover `|k(ω)| = |D(jω)|/|N(jω)| ≥ B(ω) =
//! Π(ω − |p|)/(|c_m| Π(ω + |z|))`, which increases for `ω > max|p|` (`n > m`). Hence, after
//! searching `[0, Ω]` with `Ω ≥ Ω₁`, every crossing with `|k| < B(Ω)` is known. If `B(Ω)`
//! exceeds the largest `|k|` of the crossings with `ω ≤ Ω₁` (on each sign of k), every crossing
//! with a larger `|k|` lies beyond Ω₁ and only adds RHP roots: once the count on the outermost
//! known segment is positive it stays positive for all larger `|k|`, and no stabilising
//! interval exists beyond. The search doubles Ω until both signs satisfy this (it always
//! terminates: beyond Ω₁ the phase decreases without bound, so crossings of both signs of k
//! recur). The outermost segments' counts are then lower bounds.
//!
//! *τ = 0.* The crossings are the positive real roots of the polynomial `P_i(ω)`; the search
//! covers `[0, Ω]` with Ω the Cauchy bound of `P_i(ω)/ω`, so it is complete and the outermost
//! intervals are unbounded (`None` ends). If `P_i ≡ 0`, `G(s) = G(−s)` and the closed-loop roots
//! are symmetric about the imaginary axis: no gain stabilises.
//!
//! # Confirmation
//! Each stabilising interval is checked at an interior point by the spectral method
//! ([`spectral_abscissa`] < 0), and a few unstable segments (> 0); the result is in
//! [`GainSet::confirmations`] and [`GainSet::confirmed`].
//!
//! # Best gain
//! [`best_gain`] minimises the spectral abscissa over the stabilising set. The abscissa is a
//! continuous, nonsmooth (max of root branches), not necessarily unimodal function of `k`:
//! a coarse scan of each interval locates the best sample, then golden-section search on the
//! neighbouring samples' bracket refines it (golden section needs no derivatives and converges
//! on the V-shaped minima where two branches tie).
//!
//! ## References
//! - Yu. I. Neimark, *D-subdivisions and spaces of quasi-polynomials*, Prikl. Mat. Mekh. 13
//!   (1949) 349–380.
//! - W. Michiels, S.-I. Niculescu, *Stability, Control, and Computation for Time-Delay
//!   Systems*, 2nd ed., SIAM, 2014 (Ch. 1–2: continuity of roots, crossing directions).
//! - K. L. Cooke, P. van den Driessche, *On zeroes of some transcendental equations*,
//!   Funkcialaj Ekvacioj 29 (1986) 77–90 (crossing direction at `s = jω`).
//! - D. Breda, S. Maset, R. Vermiglio, *Pseudospectral approximation of eigenvalues of
//!   derivative operators with non-local boundary conditions*, Appl. Numer. Math. 56 (2006).
//! - J. Kiefer, *Sequential minimax search for a maximum*, Proc. AMS 4 (1953) (golden section).

use crate::error::{Error, Result};
use crate::lti::Plant;
use crate::lti::phase::PlantPhase;
use crate::num::bracketed_root;
use crate::num::{Complex64Json, golden_section, tol};
use crate::poly::Poly;
use crate::stability::paper::PaperCondition;
use crate::stability::roots::spectral_abscissa;
use num_complex::Complex64;
use std::f64::consts::PI;

mod best;
mod confirm;
mod dsubdivision;

pub use best::{BestGain, best_gain};

/// Largest `τ·(1 + ρ)` (ρ the largest pole/zero modulus) the exact gain-set analysis accepts:
/// the imaginary-axis crossings accumulate at spacing ≈ 2π/τ, so the search visits about
/// `τ·ρ/π` of them; beyond 10⁶ the delay dwarfs every time constant and the search would be
/// unbounded, so the request is refused as an input error naming this limit.
pub const MAX_DELAY_SCALE: f64 = 1e6;
use confirm::*;
use dsubdivision::*;

/// An open interval `(lo, hi)` of gains; `None` is an unbounded end. Serialises as
/// `{"lo", "hi"}` with `"-inf"` / `"inf"` for an unbounded end (docs/json.md).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GainInterval {
    /// Lower end (`None` = −∞).
    pub lo: Option<f64>,
    /// Upper end (`None` = +∞).
    pub hi: Option<f64>,
}

impl GainInterval {
    /// True when `k` lies strictly inside.
    pub fn contains(&self, k: f64) -> bool {
        self.lo.is_none_or(|l| k > l) && self.hi.is_none_or(|h| k < h)
    }

    /// An interior point: the midpoint, or for a half-line a point one `scale` (at least the
    /// end's magnitude) inside it, or 0 for the whole line.
    pub fn interior_point(&self, scale: f64) -> f64 {
        match (self.lo, self.hi) {
            (Some(l), Some(h)) => 0.5 * (l + h),
            (Some(l), None) => l + l.abs().max(scale),
            (None, Some(h)) => h - h.abs().max(scale),
            (None, None) => 0.0,
        }
    }
}

impl serde::Serialize for GainInterval {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        crate::num::IntervalJson {
            lo: self.lo.unwrap_or(f64::NEG_INFINITY),
            hi: self.hi.unwrap_or(f64::INFINITY),
        }
        .serialize(s)
    }
}

/// A crossing of the imaginary axis by characteristic roots.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Crossing {
    /// Crossing frequency ω ≥ 0 (roots at `±jω`).
    pub omega: f64,
    /// The gain at which the roots are on the axis.
    pub gain: f64,
    /// Signed change in the RHP root count as k increases through `gain`.
    pub roots_moved: i32,
}

/// A maximal open gain interval with a constant number of RHP roots.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct GainSegment {
    /// The segment between two consecutive crossing gains.
    pub interval: GainInterval,
    /// Number of closed-loop roots with `Re s > 0` on it.
    pub rhp_roots: usize,
    /// True for the outermost segments when τ > 0: `rhp_roots` is exact up to the gain limit
    /// and a lower bound beyond.
    pub lower_bound: bool,
    /// An interior point (used for the spectral confirmation).
    pub sample: f64,
}

/// One spectral check of the D-subdivision verdict.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Confirmation {
    /// Gain checked.
    pub k: f64,
    /// D-subdivision verdict: stable at `k`.
    pub predicted_stable: bool,
    /// Spectral abscissa at `k` (NaN if the spectral method failed).
    pub spectral_abscissa: f64,
    /// The sign of the abscissa agrees with the verdict.
    pub agrees: bool,
}

/// The exact stabilising gain set and how it was obtained.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct GainSet {
    /// Stabilising open intervals, ascending.
    pub intervals: Vec<GainInterval>,
    /// Axis crossings with `|gain|` below the gain limit, by ascending gain.
    pub crossings: Vec<Crossing>,
    /// All segments between crossing gains with their RHP counts, ascending.
    pub segments: Vec<GainSegment>,
    /// The frequency up to which crossings were searched (Ω in the module docs).
    pub search_limit: f64,
    /// Every crossing with `|k|` below this is known (`None` for τ = 0: all are known; JSON
    /// `"inf"`).
    #[serde(serialize_with = "crate::num::interval::serialize_upper_end")]
    pub gain_limit: Option<f64>,
    /// Open-loop poles with `Re p > 0`.
    pub open_loop_rhp_poles: usize,
    /// The counts were carried by crossing directions (true) or taken from the spectral method
    /// because a crossing was degenerate (false).
    pub counted_by_directions: bool,
    /// Spectral checks of the verdict.
    pub confirmations: Vec<Confirmation>,
    /// All checks agree (false also when no check was run).
    pub confirmed: bool,
}

impl GainSet {
    /// True when some gain stabilises the loop.
    pub fn stabilizable(&self) -> bool {
        !self.intervals.is_empty()
    }

    /// True when `k` lies in a stabilising interval.
    pub fn contains(&self, k: f64) -> bool {
        self.intervals.iter().any(|i| i.contains(k))
    }

    /// The stabilising interval containing `k`.
    pub fn interval_containing(&self, k: f64) -> Option<GainInterval> {
        self.intervals.iter().copied().find(|i| i.contains(k))
    }
}

/// Options of [`stabilizing_gains_with`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GainOptions {
    /// Run the spectral confirmation.
    pub confirm: bool,
    /// How many unstable segments to check spectrally (besides every stable one).
    pub unstable_checks: usize,
}

impl Default for GainOptions {
    fn default() -> Self {
        GainOptions {
            confirm: true,
            unstable_checks: 3,
        }
    }
}

/// The exact stabilising gain set of `u = r − k·y` (see the module docs), confirmed
/// spectrally.
///
/// # Errors
/// [`Error::InvalidParameter`] for a plant without dynamics; [`Error::NoConvergence`] if the
/// crossing search does not resolve (not expected) or the pole computation fails.
///
/// # Example
/// ```
/// use delaystab::{lti::Plant, stability::gains::stabilizing_gains};
/// // 1/(s − 1)·e^(−0.5 s): 1 < k < √(1 + ω²), ω·0.5 = arctan ω (Lemma 1).
/// let g = stabilizing_gains(&Plant::first_order(1.0, 1.0, 0.5).unwrap()).unwrap();
/// assert_eq!(g.intervals.len(), 1);
/// assert!((g.intervals[0].lo.unwrap() - 1.0).abs() < 1e-9 && g.confirmed);
/// ```
pub fn stabilizing_gains(plant: &Plant) -> Result<GainSet> {
    stabilizing_gains_with(plant, &GainOptions::default())
}

/// [`stabilizing_gains`] with options (e.g. without the spectral confirmation).
///
/// # Errors
/// As [`stabilizing_gains`].
pub fn stabilizing_gains_with(plant: &Plant, opts: &GainOptions) -> Result<GainSet> {
    let mut set = d_subdivision(plant)?;
    if opts.confirm {
        confirm(plant, &mut set, opts.unstable_checks);
    }
    Ok(set)
}

/// A short description of the plant for reports.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PlantSummary {
    /// The plant as a re-parseable expression.
    pub expression: String,
    /// Degree of the denominator.
    pub order: usize,
    /// Delay τ.
    pub delay: f64,
    /// Poles as `{re, im}`, by decreasing real part.
    pub poles: Vec<Complex64Json>,
    /// Zeros as `{re, im}`.
    pub zeros: Vec<Complex64Json>,
    /// Poles with positive real part.
    pub unstable_poles: usize,
    /// `G(0)` (`None` with a pole at the origin).
    pub dc_gain: Option<f64>,
    /// Distinct poles with their multiplicities (structural when the plant was written in
    /// factors, [`Plant::pole_groups`]).
    pub distinct_poles: Vec<crate::poly::factored::RootGroup>,
    /// How trustworthy the poles and zeros are ([`Plant::conditioning`]).
    pub conditioning: crate::lti::plant::Conditioning,
}

impl PlantSummary {
    /// Summarises `plant`.
    ///
    /// # Errors
    /// Numerical failure of the root finder.
    pub fn of(plant: &Plant) -> Result<PlantSummary> {
        let ri = |v: Vec<Complex64>| v.into_iter().map(Complex64Json::from).collect::<Vec<_>>();
        let poles = plant.poles()?;
        Ok(PlantSummary {
            expression: plant.to_string(),
            order: plant.order(),
            delay: plant.delay(),
            unstable_poles: poles.iter().filter(|p| p.re > 0.0).count(),
            poles: ri(poles),
            zeros: ri(plant.zeros()?),
            dc_gain: plant.dc_gain(),
            distinct_poles: plant.pole_groups()?,
            conditioning: plant.conditioning()?,
        })
    }
}

/// How the paper's condition compares with the exact set.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Agreement {
    /// The paper's verdict on existence (`None` outside its class).
    pub paper_stabilizable: Option<bool>,
    /// The exact verdict.
    pub exact_stabilizable: bool,
    /// The verdicts agree (`None` outside the paper's class).
    pub existence_agrees: Option<bool>,
    /// The paper's gain interval equals an exact interval (relative tolerance 10⁻⁶), or is
    /// empty and so is the exact set; `None` when the paper gives no interval.
    pub interval_agrees: Option<bool>,
    /// Human-readable explanation of any disagreement (empty when they agree; JSON `null`).
    #[serde(serialize_with = "ser_note")]
    pub note: String,
}

fn ser_note<S: serde::Serializer>(note: &str, s: S) -> std::result::Result<S::Ok, S::Error> {
    if note.is_empty() {
        s.serialize_none()
    } else {
        s.serialize_str(note)
    }
}

/// The whole analysis printed by `delaystab analyze` (its `--json` contract:
/// `stabilizable`, `stabilizing_gains`, `paper_condition`, `best_gain`, plus details).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Analysis {
    /// The plant.
    pub plant: PlantSummary,
    /// Some gain stabilises the loop (exact).
    pub stabilizable: bool,
    /// The exact stabilising intervals as `{lo, hi}` (`"-inf"`/`"inf"` = unbounded).
    pub stabilizing_gains: Vec<GainInterval>,
    /// The paper's conditions (Lemma 1/2, Corollary 1).
    pub paper_condition: PaperCondition,
    /// The gain with the smallest spectral abscissa.
    pub best_gain: Option<BestGain>,
    /// Paper versus exact.
    pub agreement: Agreement,
    /// The D-subdivision details (crossings, segments, confirmation).
    pub exact: GainSet,
}

/// Runs the paper's conditions, the exact gain set and the best gain on `plant`.
///
/// # Errors
/// As [`stabilizing_gains`] and [`best_gain`].
///
/// # Example
/// ```
/// use delaystab::{lti::Plant, stability::gains::analyze};
/// let a = analyze(&Plant::first_order(1.0, 1.0, 2.0).unwrap()).unwrap();
/// assert!(!a.stabilizable && a.agreement.existence_agrees == Some(true));
/// ```
pub fn analyze(plant: &Plant) -> Result<Analysis> {
    let paper = PaperCondition::of(plant)?;
    let exact = stabilizing_gains(plant)?;
    let best = best_gain(plant, &exact)?;
    let agreement = compare(&paper, &exact);
    Ok(Analysis {
        plant: PlantSummary::of(plant)?,
        stabilizable: exact.stabilizable(),
        stabilizing_gains: exact.intervals.clone(),
        paper_condition: paper,
        best_gain: best,
        agreement,
        exact,
    })
}

/// Compares the paper's condition with the exact set.
pub fn compare(paper: &PaperCondition, exact: &GainSet) -> Agreement {
    let exact_st = exact.stabilizable();
    let paper_st = paper.satisfied;
    let existence_agrees = paper_st.map(|p| p == exact_st);
    let close = |a: Option<f64>, b: f64| match a {
        Some(a) => (a - b).abs() <= 1e-6 * a.abs().max(b.abs()),
        None => b.is_infinite(),
    };
    // An empty Corollary 1 interval agrees exactly when no gain stabilises.
    let empty = paper.interval_empty.then_some(!exact_st);
    let interval_agrees = empty.or(paper.gain_interval.map(|[k1, k2]| {
        exact.intervals.len() == 1
            && close(exact.intervals[0].lo, k1)
            && close(exact.intervals[0].hi, k2)
    }));
    let mut note = String::new();
    if existence_agrees == Some(false) {
        note = if exact_st {
            "the paper's delay bound says no gain stabilises, but the exact set is not empty".into()
        } else {
            "the paper's delay bound says a gain exists, but no gain stabilises (exact set empty)"
                .into()
        };
    } else if interval_agrees == Some(false) {
        note = "the paper's gain interval differs from the exact stabilising set".into();
    }
    Agreement {
        paper_stabilizable: paper_st,
        exact_stabilizable: exact_st,
        existence_agrees,
        interval_agrees,
        note,
    }
}
