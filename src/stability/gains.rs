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
//! so `k = 0` is then itself a boundary. Degenerate crossings (double roots, `Re ds/dk = 0`)
//! are not resolved by the derivative: the counts are then taken from the spectral method.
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
use crate::lti::plant::Conditioning;
use crate::poly::Poly;
use crate::poly::factored::RootGroup;
use crate::stability::paper::{PaperCondition, bracketed_root};
use crate::stability::roots::spectral_abscissa;
use num_complex::Complex64;
use std::f64::consts::PI;

/// An open interval `(lo, hi)` of gains; `None` is an unbounded end. Serialises as the pair
/// `[lo, hi]` with `null` for an unbounded end (the `analyze --json` contract).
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
        (self.lo, self.hi).serialize(s)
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
    /// Every crossing with `|k|` below this is known (`None` for τ = 0: all are known).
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
/// [`Error::InvalidParameter`] for a plant without dynamics; [`Error::Numerical`] if the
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

/// Phase data of `G(jω)e^(−jωτ)`.
struct Phase {
    tau: f64,
    /// Constant part: arg of N's leading coefficient.
    lead: f64,
    /// Off-axis roots `(σ, b, sign)`: sign +1 for zeros, −1 for poles.
    roots: Vec<(f64, f64, f64)>,
    /// Axis roots `(b, sign)`.
    axis: Vec<(f64, f64)>,
    evals: usize,
}

const MAX_EVALS: usize = 4_000_000;

impl Phase {
    /// Continuous phase on an interval free of axis roots; `offset` carries the axis terms.
    fn theta(&mut self, w: f64, offset: f64) -> f64 {
        self.evals += 1;
        let mut t = self.lead + offset - w * self.tau;
        for &(s, b, sg) in &self.roots {
            let x = w - b;
            // arg(jω − q), continuous in ω: atan for LHP roots, π − atan for RHP roots.
            let a = if s < 0.0 {
                (x / -s).atan()
            } else {
                PI - (x / s).atan()
            };
            t += sg * a;
        }
        t
    }

    fn dtheta(&self, w: f64) -> f64 {
        let mut d = -self.tau;
        for &(s, b, sg) in &self.roots {
            let x = w - b;
            d += sg * (-s / (s * s + x * x));
        }
        d
    }

    /// `(sup |θ'|, sup |θ''|)` on `[a, b]`.
    fn bounds(&self, a: f64, b: f64) -> (f64, f64) {
        let mut l1 = self.tau;
        let mut m2 = 0.0;
        for &(s, c, _) in &self.roots {
            let dmin = if c < a {
                a - c
            } else if c > b {
                c - b
            } else {
                0.0
            };
            let dmax = (a - c).abs().max((b - c).abs());
            let q = s * s + dmin * dmin;
            l1 += s.abs() / q;
            m2 += 2.0 * s.abs() * dmax / (q * q);
        }
        (l1, m2)
    }

    /// Axis-term constant for an interval whose midpoint is `w`.
    fn axis_offset(&self, w: f64) -> f64 {
        self.axis
            .iter()
            .map(|&(b, sg)| sg * if w > b { PI / 2.0 } else { -PI / 2.0 })
            .sum()
    }

    /// Crossing frequencies in `(lo, hi)`: where θ crosses a multiple of π.
    fn crossings(&mut self, lo: f64, hi: f64, eps: f64, out: &mut Vec<f64>) -> Result<()> {
        let mut cuts = vec![lo];
        cuts.extend(self.axis.iter().map(|a| a.0).filter(|&b| b > lo && b < hi));
        cuts.push(hi);
        cuts.sort_by(f64::total_cmp);
        for w in cuts.windows(2) {
            let (a0, b0) = (w[0], w[1]);
            if b0 - a0 <= eps {
                continue;
            }
            let off = self.axis_offset(0.5 * (a0 + b0));
            let ta = self.theta(a0, off);
            let tb = self.theta(b0, off);
            let mut stack = vec![(a0, ta, b0, tb)];
            while let Some((a, ta, b, tb)) = stack.pop() {
                if self.evals > MAX_EVALS {
                    return Err(Error::Numerical(
                        "crossing search did not resolve the phase".into(),
                    ));
                }
                let w = b - a;
                let (l1, m2) = self.bounds(a, b);
                let da = self.dtheta(a);
                // Envelopes: Lipschitz from both ends, Taylor from the left end.
                let lip_lo = 0.5 * (ta + tb - l1 * w);
                let lip_hi = 0.5 * (ta + tb + l1 * w);
                let tay_lo = ta + (da * w).min(0.0) - 0.5 * m2 * w * w;
                let tay_hi = ta + (da * w).max(0.0) + 0.5 * m2 * w * w;
                let (elo, ehi) = (lip_lo.max(tay_lo), lip_hi.min(tay_hi));
                if (ehi / PI).floor() < (elo / PI).ceil() {
                    continue; // no level in the envelope
                }
                let monotone = da.abs() > m2 * w;
                if monotone || w <= eps {
                    // Levels crossed between the end values (half-open: (min, max]).
                    let (vmin, vmax) = (ta.min(tb), ta.max(tb));
                    let mut j = (vmin / PI).floor() + 1.0;
                    while j * PI <= vmax {
                        let level = j * PI;
                        let r = if w <= eps {
                            0.5 * (a + b)
                        } else {
                            let f = |x: f64| {
                                if x == a {
                                    ta - level
                                } else if x == b {
                                    tb - level
                                } else {
                                    self.theta(x, off) - level
                                }
                            };
                            bracketed_root(f, a, b, eps)?
                        };
                        out.push(r);
                        j += 1.0;
                    }
                    if monotone {
                        continue;
                    }
                    continue;
                }
                let m = 0.5 * (a + b);
                let tm = self.theta(m, off);
                stack.push((a, ta, m, tm));
                stack.push((m, tm, b, tb));
            }
        }
        Ok(())
    }
}

/// One crossing root (or conjugate pair) with its RHP membership just below / above the gain.
#[derive(Debug, Clone, Copy)]
struct CrossRoot {
    omega: f64,
    gain: f64,
    /// Roots in the RHP at `gain − δ` / `gain + δ` (0 or `mult`); `None` if degenerate.
    before_after: Option<(i64, i64)>,
}

fn crossing_direction(plant: &Plant, s0: Complex64, k0: f64, mult: i64) -> Option<(i64, i64)> {
    let tau = plant.delay();
    let e = (-s0 * tau).exp();
    let (d, dd) = plant.eval_den_d(s0);
    let (n, dn) = plant.eval_num_d(s0);
    let fs = dd + k0 * (dn - n * tau) * e;
    let scale = dd.norm() + (k0 * dn).norm() + (k0 * n * tau).norm() + d.norm() / (1.0 + s0.norm());
    if !(fs.norm() > 1e-10 * scale) {
        return None;
    }
    let dsdk = -n * e / fs;
    if !dsdk.re.is_finite() || dsdk.re.abs() <= 1e-9 * dsdk.norm() {
        return None;
    }
    Some(if dsdk.re > 0.0 { (0, mult) } else { (mult, 0) })
}

fn d_subdivision(plant: &Plant) -> Result<GainSet> {
    let n = plant.order();
    if n == 0 {
        return Err(Error::invalid(
            "plant",
            "has no dynamics (constant denominator)",
        ));
    }
    let tau = plant.delay();
    let poles = plant.poles()?;
    let zeros = plant.zeros()?;
    let rmax = poles
        .iter()
        .chain(zeros.iter())
        .map(|p| p.norm())
        .fold(0.0, f64::max);
    // The crossings accumulate at spacing ≈ 2π/τ: the search visits ~τ·Ω/π of them, with Ω
    // above the plant's largest pole/zero modulus. Beyond this the request is not a control
    // problem any more (the delay dwarfs every time constant) and would take unbounded time.
    if tau * (1.0 + rmax) > 1e6 {
        return Err(Error::invalid(
            "delay",
            format!(
                "τ = {tau} is {:.1e} times the plant's fastest time constant; the exact analysis \
                 supports τ·max(1, |p|) ≤ 10⁶",
                tau * (1.0 + rmax)
            ),
        ));
    }
    let axis_tol = 1e-10 * (1.0 + rmax);
    let c0 = poles.iter().filter(|p| p.re > axis_tol).count();
    let num = plant.num();

    if num.is_zero() {
        // k has no effect: stable for all k iff D is Hurwitz.
        let stable = poles.iter().all(|p| p.re < -axis_tol);
        let all = GainInterval { lo: None, hi: None };
        let count = poles.iter().filter(|p| p.re >= -axis_tol).count();
        return Ok(GainSet {
            intervals: if stable { vec![all] } else { vec![] },
            crossings: vec![],
            segments: vec![GainSegment {
                interval: all,
                rhp_roots: count,
                lower_bound: false,
                sample: 0.0,
            }],
            search_limit: 0.0,
            gain_limit: None,
            open_loop_rhp_poles: c0,
            counted_by_directions: true,
            confirmations: vec![],
            confirmed: false,
        });
    }

    let mut phase = Phase {
        tau,
        lead: if num.leading() < 0.0 { PI } else { 0.0 },
        roots: vec![],
        axis: vec![],
        evals: 0,
    };
    for (list, sg) in [(&zeros, 1.0), (&poles, -1.0)] {
        for q in list.iter() {
            if q.re.abs() <= axis_tol {
                phase.axis.push((q.im, sg));
            } else {
                phase.roots.push((q.re, q.im, sg));
            }
        }
    }

    let mut roots: Vec<CrossRoot> = Vec::new();
    // k = 0: open-loop poles on the axis (one root each, conjugates separately for ω ≠ 0).
    for p in poles
        .iter()
        .filter(|p| p.re.abs() <= axis_tol && p.im >= 0.0)
    {
        let mult = if p.im > axis_tol { 2 } else { 1 };
        let s0 = Complex64::new(0.0, p.im);
        roots.push(CrossRoot {
            omega: p.im,
            gain: 0.0,
            before_after: crossing_direction(plant, s0, 0.0, mult),
        });
    }
    // ω = 0 with D(0), N(0) ≠ 0.
    let (d0, n0) = (plant.den().coeff(0), num.coeff(0));
    let has_origin_pole = phase
        .axis
        .iter()
        .any(|a| a.0.abs() <= axis_tol && a.1 < 0.0);
    if d0 != 0.0 && n0 != 0.0 && !has_origin_pole {
        let k0 = -d0 / n0;
        roots.push(CrossRoot {
            omega: 0.0,
            gain: k0,
            before_after: crossing_direction(plant, Complex64::new(0.0, 0.0), k0, 1),
        });
    }

    let gain_at = |w: f64| -> Option<f64> {
        let s = Complex64::new(0.0, w);
        let nv = plant.eval_num_d(s).0;
        if nv.norm() == 0.0 {
            return None;
        }
        let k = -(plant.eval_den_d(s).0 * (s * tau).exp() / nv).re;
        k.is_finite().then_some(k)
    };
    let lead = num.leading().abs();
    let lower_gain = |w: f64| -> f64 {
        let mut b = 1.0 / lead;
        for p in &poles {
            b *= w - p.norm();
        }
        for z in &zeros {
            b /= w + z.norm();
        }
        b
    };
    let axis_freqs: Vec<f64> = phase.axis.iter().map(|a| a.0.abs()).collect();
    let add_freqs =
        |phase: &mut Phase, lo: f64, hi: f64, roots: &mut Vec<CrossRoot>| -> Result<()> {
            let eps = 1e-13 * hi.max(1e-300);
            let mut ws = Vec::new();
            phase.crossings(lo, hi, eps, &mut ws)?;
            ws.sort_by(f64::total_cmp);
            ws.dedup_by(|x, y| (*x - *y).abs() <= 4.0 * eps);
            for w in ws {
                if w <= 4.0 * eps
                    || axis_freqs
                        .iter()
                        .any(|&b| (w - b).abs() <= 4.0 * eps + axis_tol)
                {
                    continue;
                }
                if let Some(k) = gain_at(w) {
                    let s0 = Complex64::new(0.0, w);
                    roots.push(CrossRoot {
                        omega: w,
                        gain: k,
                        before_after: crossing_direction(plant, s0, k, 2),
                    });
                }
            }
            Ok(())
        };

    let mut gain_limit = None;
    let search_limit;
    if tau == 0.0 {
        // Crossings are the positive roots of P_i(ω) = Im N(jω)conj(D(jω)).
        let (ne, no) = num.jw_parts();
        let (de, do_) = plant.den().jw_parts();
        let pi = &(&no * &de) - &(&ne * &do_);
        let scale = num.norm1() * plant.den().norm1();
        if pi.coeffs().iter().all(|c| c.abs() <= 1e-14 * scale) {
            return Ok(symmetric_unstabilizable(c0));
        }
        // P_i is odd: divide by ω, and drop rounding-level leading coefficients.
        let big = pi.coeffs().iter().fold(0.0f64, |m, c| m.max(c.abs()));
        let g = Poly::new(
            pi.coeffs()
                .iter()
                .skip(1)
                .map(|&c| if c.abs() <= 1e-14 * big { 0.0 } else { c })
                .collect(),
        );
        let cd = g.leading().abs();
        let cauchy = 1.0
            + g.coeffs()
                .iter()
                .rev()
                .skip(1)
                .map(|c| c.abs() / cd)
                .fold(0.0, f64::max);
        let omega = cauchy.max(rmax) * 1.01;
        add_freqs(&mut phase, 0.0, omega, &mut roots)?;
        search_limit = omega;
    } else {
        let omega1 = rmax + (n + num.degree()) as f64 / tau;
        add_freqs(&mut phase, 0.0, omega1, &mut roots)?;
        // Roots that low-frequency crossings can take out of the RHP as |k| grows, per side
        // (a degenerate crossing counts as a pair).
        let out_of_rhp = |pos: bool| -> i64 {
            roots
                .iter()
                .filter(|r| if pos { r.gain > 0.0 } else { r.gain < 0.0 })
                .map(|r| match r.before_after {
                    Some((b, a)) => (if pos { b - a } else { a - b }).max(0),
                    None => 2,
                })
                .sum()
        };
        let need = [out_of_rhp(false) / 2 + 1, out_of_rhp(true) / 2 + 1];
        let mut omega = omega1;
        let mut iter = 0;
        let limits = loop {
            // Complete below b; every crossing beyond Ω₁ adds a pair as |k| grows, so after
            // `need` of them (in gain order) the count stays positive.
            let b = lower_gain(omega);
            let mut high: [Vec<f64>; 2] = [vec![], vec![]];
            for r in roots
                .iter()
                .filter(|r| r.omega > omega1 && r.gain.abs() < b)
            {
                high[usize::from(r.gain > 0.0)].push(r.gain.abs());
            }
            let mut lim = [None, None];
            for side in 0..2 {
                high[side].sort_by(f64::total_cmp);
                lim[side] = high[side].get(need[side] as usize - 1).copied();
            }
            if let [Some(kn), Some(kp)] = lim {
                gain_limit = Some(b);
                break [kn, kp];
            }
            iter += 1;
            if iter > 60 {
                return Err(Error::Numerical(
                    "gain search did not close (60 doublings)".into(),
                ));
            }
            add_freqs(&mut phase, omega, 2.0 * omega, &mut roots)?;
            omega *= 2.0;
        };
        let tol = 1e-12;
        roots.retain(|r| r.gain >= -limits[0] * (1.0 + tol) && r.gain <= limits[1] * (1.0 + tol));
        search_limit = omega;
    }
    assemble(plant, c0, roots, search_limit, gain_limit)
}

fn symmetric_unstabilizable(c0: usize) -> GainSet {
    GainSet {
        intervals: vec![],
        crossings: vec![],
        segments: vec![],
        search_limit: 0.0,
        gain_limit: None,
        open_loop_rhp_poles: c0,
        counted_by_directions: true,
        confirmations: vec![],
        confirmed: false,
    }
}

/// Groups crossing roots by gain (relative tolerance) and returns the group gains, the moved
/// counts and the segment counts (one more than the groups), or `None` if a crossing is
/// degenerate or a count would go negative.
fn segment_counts(c0: usize, roots: &[CrossRoot]) -> Option<(Vec<(f64, i64)>, Vec<i64>)> {
    let mut rs: Vec<CrossRoot> = roots.to_vec();
    rs.sort_by(|a, b| a.gain.total_cmp(&b.gain));
    let kscale = rs.iter().map(|r| r.gain.abs()).fold(0.0, f64::max);
    let mut groups: Vec<(f64, i64, i64)> = Vec::new(); // gain, before, after
    for r in &rs {
        let (bf, af) = r.before_after?;
        match groups.last_mut() {
            Some(g) if (r.gain - g.0).abs() <= 1e-12 * kscale || (g.0 == 0.0 && r.gain == 0.0) => {
                g.1 += bf;
                g.2 += af;
            }
            _ => groups.push((r.gain, bf, af)),
        }
    }
    let c0 = c0 as i64;
    let mut counts = vec![0i64; groups.len() + 1];
    let zero = groups.iter().position(|g| g.0 == 0.0);
    let (start, c_start) = match zero {
        Some(z) => {
            counts[z] = c0 + groups[z].1;
            counts[z + 1] = c0 + groups[z].2;
            (z, c0 + groups[z].1)
        }
        None => {
            let i0 = groups.iter().filter(|g| g.0 < 0.0).count();
            counts[i0] = c0;
            (i0, c0)
        }
    };
    let _ = c_start;
    let right_from = if zero.is_some() { start + 1 } else { start };
    for j in right_from..groups.len() {
        counts[j + 1] = counts[j] + groups[j].2 - groups[j].1;
    }
    for j in (0..start).rev() {
        counts[j] = counts[j + 1] - (groups[j].2 - groups[j].1);
    }
    if counts.iter().any(|&c| c < 0) {
        return None;
    }
    Some((groups.iter().map(|g| (g.0, g.2 - g.1)).collect(), counts))
}

fn assemble(
    plant: &Plant,
    c0: usize,
    mut roots: Vec<CrossRoot>,
    search_limit: f64,
    gain_limit: Option<f64>,
) -> Result<GainSet> {
    roots.sort_by(|a, b| a.gain.total_cmp(&b.gain).then(a.omega.total_cmp(&b.omega)));
    let tau_pos = plant.delay() > 0.0;
    let kscale = roots.iter().map(|r| r.gain.abs()).fold(0.0, f64::max);
    let kscale = if kscale > 0.0 { kscale } else { 1.0 };
    let (groups, counts, by_directions) = match segment_counts(c0, &roots) {
        Some((g, c)) => (g, c, true),
        None => {
            // Degenerate: group by gain without directions, count spectrally per segment.
            let mut g: Vec<(f64, i64)> = Vec::new();
            for r in &roots {
                match g.last() {
                    Some(x) if (r.gain - x.0).abs() <= 1e-12 * kscale => {}
                    _ => g.push((r.gain, 0)),
                }
            }
            let mut c = Vec::with_capacity(g.len() + 1);
            for j in 0..=g.len() {
                let iv = GainInterval {
                    lo: (j > 0).then(|| g[j - 1].0),
                    hi: g.get(j).map(|x| x.0),
                };
                // Only the verdict matters here (0 = stable, 1 = at least one RHP root): one
                // rightmost root is cheap even far out in k, where a full count is not. A segment
                // the spectral method cannot certify (e.g. a sliver between almost coincident
                // crossings at a double root s = 0, τ exactly at the stabilisability limit) is not
                // claimed stable: the degenerate case is conservative.
                let count = match spectral_abscissa(plant, iv.interior_point(kscale)) {
                    Ok(a) if a < 0.0 => 0,
                    _ => 1,
                };
                c.push(count);
            }
            for j in 0..g.len() {
                g[j].1 = c[j + 1] - c[j];
            }
            (g, c, false)
        }
    };
    let crossings: Vec<Crossing> = if by_directions {
        roots
            .iter()
            .map(|r| {
                let (b, a) = r.before_after.unwrap_or((0, 0));
                Crossing {
                    omega: r.omega,
                    gain: r.gain,
                    roots_moved: (a - b) as i32,
                }
            })
            .collect()
    } else {
        roots
            .iter()
            .map(|r| Crossing {
                omega: r.omega,
                gain: r.gain,
                roots_moved: 0,
            })
            .collect()
    };
    let mut segments = Vec::with_capacity(counts.len());
    let glim = gain_limit.unwrap_or(f64::INFINITY);
    for (j, &c) in counts.iter().enumerate() {
        let lo = (j > 0).then(|| groups[j - 1].0);
        let hi = groups.get(j).map(|g| g.0);
        let interval = GainInterval { lo, hi };
        let outer = tau_pos && (lo.is_none() || hi.is_none());
        let sample = match (lo, hi) {
            (Some(l), None) if tau_pos => l + 0.5 * (glim - l).min(l.abs().max(kscale)),
            (None, Some(h)) if tau_pos => h - 0.5 * (h + glim).min(h.abs().max(kscale)),
            _ => interval.interior_point(kscale),
        };
        segments.push(GainSegment {
            interval,
            rhp_roots: c.max(0) as usize,
            lower_bound: outer,
            sample,
        });
    }
    let intervals = segments
        .iter()
        .filter(|s| s.rhp_roots == 0 && !s.lower_bound)
        .map(|s| s.interval)
        .collect();
    Ok(GainSet {
        intervals,
        crossings,
        segments,
        search_limit,
        gain_limit,
        open_loop_rhp_poles: c0,
        counted_by_directions: by_directions,
        confirmations: vec![],
        confirmed: false,
    })
}

/// Spectral confirmation: every stable segment and up to `unstable` unstable ones (those next
/// to stable segments first).
fn confirm(plant: &Plant, set: &mut GainSet, unstable: usize) {
    let mut picks: Vec<(f64, bool)> = Vec::new();
    let segs = &set.segments;
    for (j, s) in segs.iter().enumerate() {
        if s.rhp_roots == 0 && !s.lower_bound {
            picks.push((s.sample, true));
        }
        let _ = j;
    }
    let mut unst: Vec<(usize, f64)> = segs
        .iter()
        .enumerate()
        .filter(|(_, s)| s.rhp_roots > 0)
        .map(|(j, s)| {
            let near_stable = segs
                .get(j.wrapping_sub(1))
                .is_some_and(|x| x.rhp_roots == 0)
                || segs.get(j + 1).is_some_and(|x| x.rhp_roots == 0);
            (
                j,
                if near_stable {
                    0.0
                } else {
                    1.0 + s.sample.abs()
                },
            )
        })
        .collect();
    unst.sort_by(|a, b| a.1.total_cmp(&b.1));
    for &(j, _) in unst.iter().take(unstable) {
        picks.push((segs[j].sample, false));
    }
    if segs.is_empty() {
        // Symmetric (G(s) = G(−s)) case: check a few gains are not stable.
        for k in [-1.0, 0.0, 1.0] {
            picks.push((k, false));
        }
    }
    let mut all = !picks.is_empty();
    set.confirmations = picks
        .into_iter()
        .map(|(k, stable)| {
            let a = spectral_abscissa(plant, k).unwrap_or(f64::NAN);
            let agrees = if stable {
                a < 0.0
            } else {
                a > 0.0 || (segs.is_empty() && a > -1e-8)
            };
            all &= agrees;
            Confirmation {
                k,
                predicted_stable: stable,
                spectral_abscissa: a,
                agrees,
            }
        })
        .collect();
    set.confirmed = all;
}

/// The best stabilising gain: minimal spectral abscissa (fastest guaranteed decay).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct BestGain {
    /// The gain.
    pub k: f64,
    /// The spectral abscissa at `k` (< 0).
    pub spectral_abscissa: f64,
}

/// Minimises the spectral abscissa over the stabilising set (coarse scan of 16 points per
/// interval, then golden section on the best sample's bracket; unbounded intervals are mapped
/// to a bounded parameter `t ∈ (0, 1)` by `k = lo + c·t/(1 − t)`). `None` if the set is empty.
///
/// # Errors
/// Numerical failure of the spectral method.
///
/// # Example
/// ```
/// use delaystab::{lti::Plant, stability::gains::{best_gain, stabilizing_gains}};
/// let p = Plant::first_order(1.0, 1.0, 0.5).unwrap();
/// let b = best_gain(&p, &stabilizing_gains(&p).unwrap()).unwrap().unwrap();
/// assert!(b.spectral_abscissa < 0.0 && b.k > 1.0);
/// ```
pub fn best_gain(plant: &Plant, set: &GainSet) -> Result<Option<BestGain>> {
    let mut best: Option<BestGain> = None;
    let kscale = set
        .crossings
        .iter()
        .map(|c| c.gain.abs())
        .fold(0.0, f64::max)
        .max(1e-300);
    let kscale = if kscale > 1e-300 { kscale } else { 1.0 };
    for iv in &set.intervals {
        // Parameter map t ∈ (0, 1) → k.
        let map = |t: f64| -> f64 {
            match (iv.lo, iv.hi) {
                (Some(l), Some(h)) => l + (h - l) * t,
                (Some(l), None) => l + l.abs().max(kscale) * t / (1.0 - t),
                (None, Some(h)) => h - h.abs().max(kscale) * (1.0 - t) / t,
                (None, None) => kscale * (t - 0.5) / (t * (1.0 - t)),
            }
        };
        let f = |t: f64| spectral_abscissa(plant, map(t));
        const M: usize = 16;
        let ts: Vec<f64> = (0..M).map(|i| (i as f64 + 0.5) / M as f64).collect();
        let mut vals = Vec::with_capacity(M);
        for &t in &ts {
            vals.push(f(t)?);
        }
        let (ib, _) = vals
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(b.1))
            .ok_or_else(|| Error::Numerical("empty scan".into()))?;
        let (mut a, mut b) = (
            if ib == 0 { 1e-6 } else { ts[ib - 1] },
            if ib + 1 == M { 1.0 - 1e-6 } else { ts[ib + 1] },
        );
        // Golden section on [a, b].
        let g = 0.5 * (5f64.sqrt() - 1.0);
        let mut x1 = b - g * (b - a);
        let mut x2 = a + g * (b - a);
        let (mut f1, mut f2) = (f(x1)?, f(x2)?);
        while b - a > 1e-7 * (1.0 + a.abs()) {
            if f1 <= f2 {
                b = x2;
                x2 = x1;
                f2 = f1;
                x1 = b - g * (b - a);
                f1 = f(x1)?;
            } else {
                a = x1;
                x1 = x2;
                f1 = f2;
                x2 = a + g * (b - a);
                f2 = f(x2)?;
            }
        }
        let (t, v) = [(ts[ib], vals[ib]), (x1, f1), (x2, f2)]
            .into_iter()
            .min_by(|p, q| p.1.total_cmp(&q.1))
            .unwrap_or((ts[ib], vals[ib]));
        if v < 0.0 && best.is_none_or(|bg| v < bg.spectral_abscissa) {
            best = Some(BestGain {
                k: map(t),
                spectral_abscissa: v,
            });
        }
    }
    Ok(best)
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
    /// Poles as `[re, im]`, by decreasing real part.
    pub poles: Vec<[f64; 2]>,
    /// Zeros as `[re, im]`.
    pub zeros: Vec<[f64; 2]>,
    /// Poles with positive real part.
    pub unstable_poles: usize,
    /// `G(0)` (`None` with a pole at the origin).
    pub dc_gain: Option<f64>,
    /// Distinct poles with their multiplicities (structural when the plant was written in
    /// factors, [`Plant::pole_groups`]).
    pub distinct_poles: Vec<RootGroup>,
    /// How trustworthy the poles and zeros are ([`Plant::conditioning`]).
    pub conditioning: Conditioning,
}

impl PlantSummary {
    /// Summarises `plant`.
    ///
    /// # Errors
    /// Numerical failure of the root finder.
    pub fn of(plant: &Plant) -> Result<PlantSummary> {
        let ri = |v: Vec<Complex64>| v.into_iter().map(|z| [z.re, z.im]).collect::<Vec<_>>();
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
    /// The paper's gain interval equals an exact interval (relative tolerance 10⁻⁶); `None`
    /// when the paper gives no interval.
    pub interval_agrees: Option<bool>,
    /// Human-readable explanation of any disagreement (empty when they agree).
    pub note: String,
}

/// The whole analysis printed by `delaystab analyze` (its `--json` contract:
/// `stabilizable`, `stabilizing_gains`, `paper_condition`, `best_gain`, plus details).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Analysis {
    /// The plant.
    pub plant: PlantSummary,
    /// Some gain stabilises the loop (exact).
    pub stabilizable: bool,
    /// The exact stabilising intervals as `[lo, hi]` pairs (`null` = unbounded).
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
    let interval_agrees = paper.gain_interval.map(|[k1, k2]| {
        !paper.interval_empty
            && exact.intervals.len() == 1
            && close(exact.intervals[0].lo, k1)
            && close(exact.intervals[0].hi, k2)
    });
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
