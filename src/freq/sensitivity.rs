//! Sensitivity peaks and disk margins of the delayed loop `L(jω) = k·G(jω)e^(−jωτ)`, exact
//! with the delay and certified.
//!
//! - `Ms = sup_ω |S(jω)|`, `S = 1/(1 + L)`; `Mt = sup_ω |T(jω)|`, `T = L/(1 + L)`.
//! - The **balanced disk margin** (Seiler, Packard & Gahinet 2020, skew σ = 0):
//!   `α_max = 1/‖S − ½‖∞ = 2/sup_ω |1 − L|/|1 + L|` (since `S − ½ = (1 − L)/(2(1 + L))`).
//!   The loop stays stable for every multiplicative perturbation `L → f·L` with
//!   `f = (1 + δ/2)/(1 − δ/2)`, `|δ| < α_max`; restricted to real `f` this is the gain range
//!   `((1 − α/2)/(1 + α/2), (1 + α/2)/(1 − α/2))` (unbounded above for α ≥ 2), restricted to
//!   `|f| = 1` the phase range `±2·atan(α/2)`. Both hold **simultaneously** with the disk, and
//!   only for a nominally stable loop.
//!
//! ## The certified search
//! Each supremum is found by branch and bound on `[0, Ω]` plus a bound on the tail `ω > Ω`:
//! - *Tail.* With `c` the numerator's leading coefficient and `Ω > max|p|`,
//!   `|L(jω)| ≤ U(Ω) = |k c| Π(Ω + |z|)/Π(Ω − |p|)` for every `ω ≥ Ω` (each factor is monotone;
//!   `n > m`). With `U < 1`: `|S| ≤ 1/(1 − U)`, `|T| ≤ U/(1 − U)`,
//!   `|1 − L|/|1 + L| ≤ (1 + U)/(1 − U)`. Ω doubles until the tail bound is below the best value
//!   found (within `RTOL`).
//! - *Intervals.* On `[a, b]`, with `d_min(q)`, `d_max(q)` the distances from a pole or zero q
//!   to the segment `j[a, b]`: `|L| ∈ [L_min, L_max]` from the products of those distances,
//!   `|dL/dω| ≤ L_max·(τ + Σ_q 1/d_min(q))` (the logarithmic derivative), and the same for
//!   `1/L`. Hence `min |1 + L| ≥ max((g(a) + g(b) − M(b − a))/2, L_min − 1, 1 − L_max)`
//!   (Lipschitz, `g = |1 + L|`), similarly for `|1 + 1/L|`, and each objective has an upper
//!   bound on the interval (`|S| ≤ 1/min|1 + L|`, `|T| ≤ min(L_max/min|1 + L|, 1/min|1 + 1/L|)`,
//!   `|1 − L|/|1 + L| ≤ max|1 − L|/min|1 + L|` with a Lipschitz upper bound on `|1 − L|`, and
//!   the same in `1/L`). The interval with the largest bound is bisected until every bound is within `RTOL`
//!   of the best sample; the best sample is then polished by golden-section search.
//!
//! [`Peak::upper_bound`] is the certificate: `value ≤ sup ≤ upper_bound`. If the evaluation
//! budget runs out first, the bound is still valid, only looser.
//!
//! ## References
//! - P. Seiler, A. Packard, P. Gahinet, "An Introduction to Disk Margins", *IEEE Control
//!   Systems Magazine* 40(5), 78–95, 2020 (balanced disk margin, eqs. for the gain and phase
//!   ranges).
//! - J. D. Blight, R. L. Dailey, D. Gangsaas, "Practical control law design for aircraft using
//!   multivariable techniques", *Int. J. Control* 59(1), 93–137, 1994 (disk margins).
//! - K. J. Åström, R. M. Murray, *Feedback Systems*, 2nd ed., 2021, §12.2 (Ms, Mt).
//! - S. A. Piyavskii, "An algorithm for finding the absolute extremum of a function", *USSR
//!   Comput. Math. Math. Phys.* 12(4), 57–67, 1972 (Lipschitz branch and bound).

use crate::error::Param;
use crate::error::{Error, Result};
use crate::lti::Plant;
use crate::lti::phase::PlantPhase;
use num_complex::Complex64;
use std::collections::BinaryHeap;
use std::f64::consts::PI;

/// Relative tolerance of the certificate: the search stops when every bound is below
/// `best·(1 + RTOL)`.
pub const RTOL: f64 = 1e-6;
/// Evaluation budget of one search.
const MAX_EVALS: usize = 400_000;

/// The supremum of a frequency-response magnitude over `ω ≥ 0`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Peak {
    /// The largest value found (a lower bound on the supremum, attained at `omega`).
    pub value: f64,
    /// Where: a frequency, or `"inf"` when the supremum is the limit `ω → ∞`.
    #[serde(serialize_with = "crate::num::complex_json::serialize_extended")]
    pub omega: f64,
    /// Certified upper bound on the supremum.
    pub upper_bound: f64,
}

/// Ms and Mt of the loop.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SensitivityPeaks {
    /// `Ms = sup |1/(1 + L(jω))|`.
    pub ms: Peak,
    /// `Mt = sup |L/(1 + L)|`.
    pub mt: Peak,
}

/// An interval `{lo, hi}` whose `hi` may be `"inf"` (docs/json.md).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Range {
    /// Lower end.
    #[serde(serialize_with = "crate::num::complex_json::serialize_extended")]
    pub lo: f64,
    /// Upper end (`f64::INFINITY` → `"inf"`).
    #[serde(serialize_with = "crate::num::complex_json::serialize_extended")]
    pub hi: f64,
}

/// The balanced (σ = 0) disk margin (module docs).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct DiskMargin {
    /// `α_max = 1/‖S − ½‖∞`.
    pub alpha: f64,
    /// Certified lower bound on α (from the certified upper bound on `‖S − ½‖∞`).
    pub alpha_lower_bound: f64,
    /// Frequency of the worst case (`"inf"` when it is the limit ω → ∞).
    #[serde(serialize_with = "crate::num::complex_json::serialize_extended")]
    pub omega: f64,
    /// Gain factors `f` tolerated: `((1 − α/2)/(1 + α/2), (1 + α/2)/(1 − α/2))`.
    pub gain_factors: Range,
    /// The same in dB (`"-inf"`/`"inf"` for α ≥ 2).
    pub gain_db: Range,
    /// Phase variation tolerated, ± this many degrees: `2·atan(α/2)`.
    pub phase_deg: f64,
}

impl DiskMargin {
    /// The gain and phase ranges of the balanced disk of size `alpha` (Seiler et al. 2020).
    pub fn from_alpha(alpha: f64, alpha_lower_bound: f64, omega: f64) -> DiskMargin {
        let (lo, hi) = if alpha >= 2.0 {
            (0.0, f64::INFINITY)
        } else {
            (
                (1.0 - alpha / 2.0) / (1.0 + alpha / 2.0),
                (1.0 + alpha / 2.0) / (1.0 - alpha / 2.0),
            )
        };
        DiskMargin {
            alpha,
            alpha_lower_bound,
            omega,
            gain_factors: Range { lo, hi },
            gain_db: Range {
                lo: 20.0 * lo.log10(),
                hi: 20.0 * hi.log10(),
            },
            phase_deg: (2.0 * (alpha / 2.0).atan()).to_degrees(),
        }
    }
}

/// Which magnitude is maximised.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Objective {
    /// `|1/(1 + L)|`.
    S,
    /// `|L/(1 + L)|`.
    T,
    /// `|1 − L|/|1 + L| = 2|S − ½|`.
    Disk,
}

impl Objective {
    /// The value as ω → ∞ (L → 0).
    fn limit(self) -> f64 {
        match self {
            Objective::S | Objective::Disk => 1.0,
            Objective::T => 0.0,
        }
    }

    fn of(self, l: Complex64) -> f64 {
        if !(l.re.is_finite() && l.im.is_finite()) {
            // At a pole of L on the axis: S = 0, T = 1, (1 − L)/(1 + L) → −1.
            return match self {
                Objective::S => 0.0,
                Objective::T | Objective::Disk => 1.0,
            };
        }
        let one = Complex64::new(1.0, 0.0);
        let d = (one + l).norm();
        match self {
            Objective::S => 1.0 / d,
            Objective::T => l.norm() / d,
            Objective::Disk => (one - l).norm() / d,
        }
    }

    /// Bound with `|L| ≤ u < 1` (the tail).
    fn tail(self, u: f64) -> f64 {
        match self {
            Objective::S => 1.0 / (1.0 - u),
            Objective::T => u / (1.0 - u),
            Objective::Disk => (1.0 + u) / (1.0 - u),
        }
    }
}

/// `a/b` for bounds (`a ≥ 0`): `+∞` when `b ≤ 0`, `a = ∞` or either is NaN; 0 for `b = ∞`.
fn div(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() || b <= 0.0 || a.is_infinite() {
        f64::INFINITY
    } else if b.is_infinite() {
        0.0
    } else {
        a / b
    }
}

/// The loop's factors, for bounds.
struct Factors {
    plant: Plant,
    k: f64,
    /// `|k·c|`, c the numerator's leading coefficient.
    kc: f64,
    zeros: Vec<Complex64>,
    poles: Vec<Complex64>,
    tau: f64,
    /// The loop phase's off-axis roots, for `sup |d arg L/dω|` (axis roots: Re q = 0 exactly).
    phase: PlantPhase,
    evals: usize,
}

/// One sample: ω, L(jω).
#[derive(Clone, Copy)]
struct Sample {
    w: f64,
    l: Complex64,
}

/// A pending interval, ordered by its upper bound.
struct Pending {
    ub: f64,
    a: Sample,
    b: Sample,
}

impl PartialEq for Pending {
    fn eq(&self, o: &Self) -> bool {
        self.ub.total_cmp(&o.ub).is_eq()
    }
}
impl Eq for Pending {}
impl PartialOrd for Pending {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Pending {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.ub.total_cmp(&o.ub)
    }
}

impl Factors {
    fn new(plant: &Plant, k: f64) -> Result<Factors> {
        let (zeros, poles) = (plant.zeros()?, plant.poles()?);
        let phase = PlantPhase::from_roots(&poles, &zeros, false, plant.delay(), 0.0);
        Ok(Factors {
            plant: plant.clone(),
            k,
            kc: (k * plant.num().leading()).abs(),
            zeros,
            poles,
            tau: plant.delay(),
            phase,
            evals: 0,
        })
    }

    /// `[min, max]` of `cos arg L(jω)` on `[a, b]`: the phase lies within `θ'·(ω − ω_end)` of
    /// each finite nonzero end value (`θ' = sup |d arg L/dω|`, [`PlantPhase::derivative_bounds`]),
    /// the two ends' phases tied by the principal difference when `θ'·(b − a) < π`. An axis
    /// root inside `(a, b)` (a phase jump of π) gives `[−1, 1]`.
    fn cos_range(&self, a: &Sample, b: &Sample) -> (f64, f64) {
        let (wa, wb) = (a.w, b.w);
        let none = (-1.0, 1.0);
        if self.phase.axis.iter().any(|&(q, _)| q > wa && q < wb) {
            return none;
        }
        let l1 = self.phase.derivative_bounds(wa, wb).0;
        let w = wb - wa;
        let ok = |z: Complex64| z.re.is_finite() && z.im.is_finite() && z.norm() > 0.0;
        let (lo, hi) = match (ok(a.l), ok(b.l)) {
            (true, true) if l1 * w < PI => {
                let pa = a.l.arg();
                let mut dp = b.l.arg() - pa;
                dp -= 2.0 * PI * (dp / (2.0 * PI)).round();
                let pb = pa + dp;
                (0.5 * (pa + pb - l1 * w), 0.5 * (pa + pb + l1 * w))
            }
            (true, _) => (a.l.arg() - l1 * w, a.l.arg() + l1 * w),
            (_, true) => (b.l.arg() - l1 * w, b.l.arg() + l1 * w),
            _ => return none,
        };
        // Also rejects NaN.
        if (hi - lo).partial_cmp(&(2.0 * PI)) != Some(std::cmp::Ordering::Less) {
            return none;
        }
        // Extremes of cos on [lo, hi]: the ends, or a multiple of π inside.
        let (ca, cb) = (lo.cos(), hi.cos());
        let mut cmin = ca.min(cb);
        let mut cmax = ca.max(cb);
        if (hi / (2.0 * PI)).floor() >= (lo / (2.0 * PI)).ceil() {
            cmax = 1.0;
        }
        if ((hi - PI) / (2.0 * PI)).floor() >= ((lo - PI) / (2.0 * PI)).ceil() {
            cmin = -1.0;
        }
        (cmin, cmax)
    }

    /// Upper bound of `|1 − L|/|1 + L|` on `[a, b]` from the box `|L| ∈ [l_min, l_max]`,
    /// `cos arg L ∈ [c_min, c_max]`: with `x = 2|L|/(1 + |L|²)` and `y = x·cos arg L`,
    /// `(|1 − L|/|1 + L|)² = (1 − y)/(1 + y)`, decreasing in y; `x` rises to 1 at `|L| = 1` and
    /// falls beyond. Tight where `|L|` is far from 1 and the loop's phase is slow (small loop
    /// gains), where the Lipschitz bound on `|1 ± L|` separately is not.
    fn disk_box(&self, a: &Sample, b: &Sample, lmin: f64, lmax: f64) -> f64 {
        let (cmin, _) = self.cos_range(a, b);
        let x = |r: f64| {
            if r.is_infinite() {
                0.0
            } else if r > 1.0 {
                2.0 / (r + 1.0 / r)
            } else {
                2.0 * r / (1.0 + r * r)
            }
        };
        let (xa, xb) = (x(lmin), x(lmax));
        let ymin = if cmin < 0.0 {
            let xmax = if lmin <= 1.0 && lmax >= 1.0 {
                1.0
            } else {
                xa.max(xb)
            };
            xmax * cmin
        } else {
            xa.min(xb) * cmin
        };
        div(1.0 - ymin, 1.0 + ymin).sqrt()
    }

    fn sample(&mut self, w: f64) -> Sample {
        self.evals += 1;
        Sample {
            w,
            l: self.plant.freq_response(w) * self.k,
        }
    }

    /// `U(Ω)` of the module docs (`∞` unless Ω > max|p|).
    fn tail_bound(&self, omega: f64) -> f64 {
        let mut u = self.kc;
        for z in &self.zeros {
            u *= omega + z.norm();
        }
        for p in &self.poles {
            let d = omega - p.norm();
            if d <= 0.0 {
                return f64::INFINITY;
            }
            u /= d;
        }
        u
    }

    /// Upper bound of `obj` on `[a, b]`.
    fn bound(&self, obj: Objective, a: &Sample, b: &Sample) -> f64 {
        let (wa, wb) = (a.w, b.w);
        let dist = |q: &Complex64| {
            let below = if q.im < wa {
                wa - q.im
            } else if q.im > wb {
                q.im - wb
            } else {
                0.0
            };
            let above = (wa - q.im).abs().max((wb - q.im).abs());
            (q.re.hypot(below), q.re.hypot(above))
        };
        let (mut lmin, mut lmax, mut logd) = (self.kc, self.kc, self.tau);
        for z in &self.zeros {
            let (dn, dx) = dist(z);
            lmin *= dn;
            lmax *= dx;
            logd += 1.0 / dn;
        }
        for p in &self.poles {
            let (dn, dx) = dist(p);
            lmin /= dx;
            lmax = div(lmax, dn);
            logd += 1.0 / dn;
        }
        let w = wb - wa;
        let one = Complex64::new(1.0, 0.0);
        let finite = |z: Complex64| z.re.is_finite() && z.im.is_finite();
        // min |1 + L|.
        let lip = if finite(a.l) && finite(b.l) && lmax.is_finite() && logd.is_finite() {
            0.5 * ((one + a.l).norm() + (one + b.l).norm() - lmax * logd * w)
        } else {
            f64::NEG_INFINITY
        };
        let lb1p = lip.max(lmin - 1.0).max(1.0 - lmax);
        // max |1 − L| (for the disk objective; the same Lipschitz constant).
        let ub1m = if lip.is_finite() {
            (0.5 * ((one - a.l).norm() + (one - b.l).norm() + lmax * logd * w)).min(1.0 + lmax)
        } else {
            1.0 + lmax
        };
        // min |1 + 1/L|.
        let inv = |z: Complex64| one / z;
        let lip_inv = if finite(a.l)
            && finite(b.l)
            && a.l.norm() > 0.0
            && b.l.norm() > 0.0
            && lmin > 0.0
            && logd.is_finite()
        {
            0.5 * ((one + inv(a.l)).norm() + (one + inv(b.l)).norm() - logd / lmin * w)
        } else {
            f64::NEG_INFINITY
        };
        let ub1m_inv = if lip_inv.is_finite() {
            (0.5 * ((one - inv(a.l)).norm() + (one - inv(b.l)).norm() + logd / lmin * w))
                .min(1.0 + div(1.0, lmin))
        } else {
            1.0 + div(1.0, lmin)
        };
        let lbinv = lip_inv.max(div(1.0, lmax) - 1.0).max(1.0 - div(1.0, lmin));
        match obj {
            Objective::S => div(1.0, lb1p),
            Objective::T => div(lmax, lb1p).min(div(1.0, lbinv)),
            Objective::Disk => div(ub1m, lb1p)
                .min(div(ub1m_inv, lbinv))
                .min(self.disk_box(a, b, lmin, lmax)),
        }
    }

    /// `sup_{ω ≥ 0} obj(L(jω))` with its certificate (module docs).
    fn peak(&mut self, obj: Objective) -> Peak {
        self.search(obj, None).0
    }

    /// The same branch and bound, and with `stop = Some(M)` the decision `sup ≤ M`: it ends
    /// as soon as a sample exceeds M (`Some(false)`) or every bound is at most M
    /// (`Some(true)`); `None` when the budget ran out undecided.
    fn search(&mut self, obj: Objective, stop: Option<f64>) -> (Peak, Option<bool>) {
        let exceeded = |best: f64| stop.is_some_and(|m| best > m);
        self.evals = 0;
        let rmax = self
            .poles
            .iter()
            .chain(self.zeros.iter())
            .map(|q| q.norm())
            .fold(0.0, f64::max);
        let mut omega = 2.0 * rmax.max(1e-3);
        while self.tail_bound(omega) >= 0.5 && omega < 1e300 {
            omega *= 2.0;
        }
        // Initial grid: ω = 0, then log-spaced, with spacing at most ~0.5/τ.
        let n = ((omega * self.tau * 2.0) as usize).clamp(200, 20_000);
        let lo = omega * 1e-6;
        let mut grid = vec![0.0];
        grid.extend((0..n).map(|i| lo * (omega / lo).powf(i as f64 / (n - 1) as f64)));
        let mut samples: Vec<Sample> = Vec::with_capacity(grid.len());
        let mut best = (obj.limit(), f64::INFINITY, 0.0f64); // (value, ω, bracket half-width)
        for &w in &grid {
            let s = self.sample(w);
            let v = obj.of(s.l);
            if v > best.0 {
                let h = samples.last().map_or(0.0, |p: &Sample| p.w.max(0.0));
                best = (v, s.w, (s.w - h).max(1e-300));
            }
            samples.push(s);
            if exceeded(best.0) {
                return (self.found(best), Some(false));
            }
        }
        let mut heap = BinaryHeap::new();
        for w in samples.windows(2) {
            let ub = self.bound(obj, &w[0], &w[1]);
            heap.push(Pending {
                ub,
                a: w[0],
                b: w[1],
            });
        }
        samples.clear();
        let mut bound;
        loop {
            if exceeded(best.0) {
                return (self.found(best), Some(false));
            }
            let tail = obj.tail(self.tail_bound(omega));
            let target = stop.unwrap_or(best.0 * (1.0 + RTOL) + 1e-300);
            match heap.peek() {
                Some(top) if top.ub > target && self.evals < MAX_EVALS => {
                    let p = heap.pop().expect("peeked");
                    let m = 0.5 * (p.a.w + p.b.w);
                    if m <= p.a.w || m >= p.b.w {
                        // Cannot split further: its bound stands.
                        bound = p.ub.max(tail);
                        break;
                    }
                    let s = self.sample(m);
                    let v = obj.of(s.l);
                    if v > best.0 {
                        best = (v, m, 0.5 * (p.b.w - p.a.w));
                    }
                    for (a, b) in [(p.a, s), (s, p.b)] {
                        let ub = self.bound(obj, &a, &b);
                        heap.push(Pending { ub, a, b });
                    }
                }
                _ if tail > target && self.evals < MAX_EVALS && omega < 1e300 => {
                    let a = self.sample(omega);
                    omega *= 2.0;
                    let b = self.sample(omega);
                    let v = obj.of(b.l);
                    if v > best.0 {
                        best = (v, b.w, 0.5 * omega);
                    }
                    let ub = self.bound(obj, &a, &b);
                    heap.push(Pending { ub, a, b });
                }
                _ => {
                    bound = heap.peek().map_or(0.0, |p| p.ub).max(tail);
                    break;
                }
            }
        }
        bound = bound.max(best.0);
        if let Some(m) = stop
            && m.is_finite()
        {
            let decided = (bound <= m).then_some(true);
            let mut p = self.found(best);
            p.upper_bound = bound;
            return (p, decided);
        }
        // Polish the best sample by golden-section search on its bracket.
        let (mut value, mut at) = (best.0, best.1);
        if at.is_finite() {
            let (mut a, mut b) = ((at - best.2).max(0.0), at + best.2);
            let g = 0.5 * (5f64.sqrt() - 1.0);
            let f = |s: &mut Factors, w: f64| obj.of(s.sample(w).l);
            let (mut x1, mut x2) = (b - g * (b - a), a + g * (b - a));
            let (mut f1, mut f2) = (f(self, x1), f(self, x2));
            for _ in 0..80 {
                if f1 > f2 {
                    b = x2;
                    x2 = x1;
                    f2 = f1;
                    x1 = b - g * (b - a);
                    f1 = f(self, x1);
                } else {
                    a = x1;
                    x1 = x2;
                    f1 = f2;
                    x2 = a + g * (b - a);
                    f2 = f(self, x2);
                }
            }
            for (x, fx) in [(x1, f1), (x2, f2)] {
                if fx > value {
                    (value, at) = (fx, x);
                }
            }
        }
        (
            Peak {
                value,
                omega: at,
                upper_bound: bound.max(value),
            },
            None,
        )
    }

    /// The best sample as a peak without a bound (the search ended early).
    fn found(&self, best: (f64, f64, f64)) -> Peak {
        Peak {
            value: best.0,
            omega: best.1,
            upper_bound: f64::INFINITY,
        }
    }
}

/// The largest `|1/(1 + L(jω))|` on the certified search's initial grid, polished by golden
/// section: a lower bound on Ms without a certificate, for ranking candidates in a search
/// (decide with [`ms_at_most`]).
///
/// # Errors
/// As [`sensitivity_peaks`].
pub fn ms_sampled(plant: &Plant, k: f64) -> Result<f64> {
    check_k(k)?;
    if k == 0.0 {
        return Ok(1.0);
    }
    let mut f = Factors::new(plant, k)?;
    Ok(f.search(Objective::S, Some(f64::INFINITY)).0.value)
}

/// Decides `Ms = sup |1/(1 + L(jω))| ≤ bound` for `L = k·G(jω)e^(−jωτ)` by the certified search
/// of [`sensitivity_peaks`], ended as soon as the answer is known: `Some(false)` when a sample
/// exceeds the bound, `Some(true)` when the certified upper bound is at most it, `None` when
/// the evaluation budget ran out first (undecided; never counted as either).
///
/// # Errors
/// As [`sensitivity_peaks`].
///
/// # Example
/// ```
/// use delaystab::{freq::sensitivity::ms_at_most, lti::parse_plant};
/// // L = 1/(s(s + 1)): |S(jω)|² = ω²(1 + ω²)/((1 − ω²)² + ω²), whose maximum is
/// // Ms = 1.46789 at ω = 1.1688 (and |S(j)| = √2 already exceeds 1.4).
/// let p = parse_plant("1/(s*(s+1))")?;
/// assert_eq!(ms_at_most(&p, 1.0, 1.47)?, Some(true));
/// assert_eq!(ms_at_most(&p, 1.0, 1.4)?, Some(false));
/// # Ok::<(), delaystab::Error>(())
/// ```
pub fn ms_at_most(plant: &Plant, k: f64, bound: f64) -> Result<Option<bool>> {
    check_k(k)?;
    if k == 0.0 {
        return Ok(Some(1.0 <= bound));
    }
    let mut f = Factors::new(plant, k)?;
    Ok(f.search(Objective::S, Some(bound)).1)
}

fn check_k(k: f64) -> Result<()> {
    if !k.is_finite() {
        return Err(Error::invalid(
            Param::Gain,
            format!("must be a finite number, got {k}"),
        ));
    }
    Ok(())
}

/// Ms and Mt of `L = k·G(jω)e^(−jωτ)`, certified (module docs). They are properties of the
/// frequency response; as robustness measures they mean something only for a stable loop
/// ([`crate::freq::margins::margins`] reports them only then).
///
/// # Errors
/// [`Error::InvalidParameter`] for a non-finite `k`; failure of the root finder.
///
/// # Example
/// ```
/// use delaystab::{freq::sensitivity::sensitivity_peaks, lti::parse_plant};
/// // L = 1/(s(s + 1)), T = 1/(s² + s + 1): ζ = ½, Mt = 1/(2ζ√(1 − ζ²)) = 2/√3.
/// let p = sensitivity_peaks(&parse_plant("1/(s*(s+1))")?, 1.0)?;
/// assert!((p.mt.value - 2.0 / 3f64.sqrt()).abs() < 1e-9);
/// assert!((p.mt.omega - 0.5f64.sqrt()).abs() < 1e-6);
/// # Ok::<(), delaystab::Error>(())
/// ```
pub fn sensitivity_peaks(plant: &Plant, k: f64) -> Result<SensitivityPeaks> {
    check_k(k)?;
    if k == 0.0 {
        let at_zero = |v| Peak {
            value: v,
            omega: 0.0,
            upper_bound: v,
        };
        return Ok(SensitivityPeaks {
            ms: at_zero(1.0),
            mt: at_zero(0.0),
        });
    }
    let mut f = Factors::new(plant, k)?;
    Ok(SensitivityPeaks {
        ms: f.peak(Objective::S),
        mt: f.peak(Objective::T),
    })
}

/// The balanced disk margin of `L = k·G(jω)e^(−jωτ)` (module docs). Valid as a margin only for
/// a stable closed loop (the caller checks; [`crate::freq::margins::margins`] does).
///
/// # Errors
/// As [`sensitivity_peaks`].
///
/// # Example
/// ```
/// use delaystab::{freq::sensitivity::disk_margin, lti::parse_plant};
/// // L = 2/s: S − ½ = (s − 2)/(2(s + 2)) has modulus ½ everywhere, so α = 2: gains (0, ∞)
/// // and ±90° of phase.
/// let d = disk_margin(&parse_plant("1/s")?, 2.0)?;
/// assert!((d.alpha - 2.0).abs() < 1e-9 && (d.phase_deg - 90.0).abs() < 1e-6);
/// # Ok::<(), delaystab::Error>(())
/// ```
pub fn disk_margin(plant: &Plant, k: f64) -> Result<DiskMargin> {
    check_k(k)?;
    if k == 0.0 {
        return Ok(DiskMargin::from_alpha(2.0, 2.0, 0.0));
    }
    let mut f = Factors::new(plant, k)?;
    let q = f.peak(Objective::Disk);
    Ok(DiskMargin::from_alpha(
        2.0 / q.value,
        2.0 / q.upper_bound,
        q.omega,
    ))
}
