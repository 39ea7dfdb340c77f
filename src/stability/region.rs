//! The exact stabilisability region of the paper's classes: the largest normalised delay
//! `θ = a·τ` for which some static gain `u = r − k·y` stabilises (issue 5, item 1).
//!
//! # Normalisation
//! Scaling time by the unstable pole `a` (`s = a·σ`) turns
//! `α/((s − a)(s² + 2ζω_n s + ω_n²))·e^(−τs)` (eq. 9) into
//! `κ/((σ − 1)(σ² + 2ζwσ + w²))·e^(−θσ)` with `w = ω_n/a`, `θ = aτ` and the scaled gain
//! `κ = kα/a³`: stabilisability depends on `(ζ, w, θ)` only. The module treats the wider class
//! `1/((σ − 1)·Π_i F_i(σ))·e^(−θσ)` with stable factors `F_i` ([`StableFactor`]): no factor is
//! the first-order class (eq. 5), one pair is eq. (9), real factors `σ + p_i` are the
//! n-real-pole class of del Muro Cuéllar et al.
//!
//! # The gain set at fixed θ (D-subdivision, specialised)
//! With `D(σ) = (σ − 1)ΠF_i`, `F(σ) = D(σ) + κe^(−θσ)` and `F(0) = κ − |D(0)|`: for
//! `κ < κ₁ = |D(0)|` there is a positive real root (`F(0) < 0`, `F(+∞) = +∞`), so every
//! stabilising gain exceeds `κ₁` (Lemma 1's and Corollary 1's `k₁`). Write
//! `L(jω) = e^(−jθω)/D(jω) = −|L|e^(jφ(ω))` with the continuous phase
//! `φ(ω) = arctan ω − Σβ_i(ω) − θω` (`β_i = arg F_i(jω)`, `φ(0) = 0`). `L(jω)` meets the
//! negative real axis exactly where `φ ∈ 2πℤ`, at `−1/κ_c` with `κ_c = |D(jω)|`. For
//! `κ > κ₁` the Nyquist criterion (one open-loop RHP pole) gives the RHP root count
//! `Z(κ) = 1 − W(κ)`, where the winding number about `−1/κ`, counted on the ray to `−∞`, is
//!
//! `W(κ) = sign φ′(0) + 2·Σ_{ω_c > 0, φ(ω_c) ∈ 2πℤ, κ_c < κ} sign φ′(ω_c)`,
//!
//! so the loop is stable iff `W(κ) = 1`. Each crossing is found exactly: the critical points
//! of φ are the positive roots of a polynomial in `x = ω²` (`φ′ = 1/(1+x) − θ − Σ n_i/d_i`
//! with `n_i/d_i` rational in x; for one pair the polynomial is a cubic), so φ is monotone on
//! the pieces between them and each level `2πm` is crossed at most once per piece (Illinois
//! method). Up-crossings (`φ′ > 0`) need `1/(1 + ω²) > θ`, so they lie below
//! `ω = √(1/θ − 1)` at level 0; beyond the largest up-crossing gain `W` only decreases, which
//! ends the search. For `θ ≥ 1`, `φ′ < 0` everywhere: no gain stabilises, so the set of
//! stabilisable θ lies in `[0, 1)`. [`scaled_gain_set`] returns the κ intervals; the tests
//! check them against the general [`crate::stability::gains::stabilizing_gains`].
//!
//! # The boundary in θ
//! In the (θ, κ) plane the crossing curves are `ω ↦ ((ψ(ω) − 2πm)/ω, |D(jω)|)` with
//! `ψ = arctan ω − Σβ_i` and the line `κ = κ₁`. The set of stabilisable θ changes only where a
//! stable cell closes:
//! - [`LimitMechanism::InterlacingAtZero`]: the first crossing frequency tends to 0, at
//!   `φ′(0) = 0`, i.e. `θ = 1 − Σβ_i′(0)` — for eq. (9) `1 − 2ζ/w`, Lemma 2's bound;
//! - [`LimitMechanism::FiniteFrequency`]: a crossing's gain reaches `κ₁` at `ω > 0`:
//!   `|D(jω)| = |D(0)|` (for eq. 9 the quadratic
//!   `x² + (1 + (4ζ² − 2)w²)x + w²(w² + 4ζ² − 2) = 0` in `x = ω²`) and
//!   `θ = (ψ(ω) − 2πm)/ω` — closed form;
//! - [`LimitMechanism::GainCoincidence`]: two finite-frequency crossings reach the same gain;
//! - [`LimitMechanism::Tangency`]: a fold `φ = 2πm`, `φ′ = 0` creates or removes a crossing
//!   pair.
//!
//! [`class_limit`] evaluates the exact predicate "some κ stabilises" on a θ grid in `[0, 1)`
//! (with the closed-form candidates and their neighbours inserted), refines every change by
//! bisection to a few ulps, subdivides grid cells whose winding-number sequence differs at the
//! ends (to find islands), and snaps each boundary to the closed-form candidate when the two
//! agree (the difference is reported as [`Boundary::equation_gap`]).
//!
//! # Results (200 × 200 grid, ζ ∈ [0, 2], w ∈ [0.2, 20]; see the tests and `delaystab region`)
//! - Where θ = 0 is stabilisable — Routh–Hurwitz on `σ³ + (2ζw − 1)σ² + (w² − 2ζw)σ + κ − w²`:
//!   `2ζw > 1` and `w > 2ζ` — the exact set is `[0, 1 − 2ζ/w)`: Lemma 2 is exact there
//!   (mechanism `InterlacingAtZero`).
//! - Where `2ζw ≤ 1 < w/(2ζ)` Lemma 2 claims `[0, 1 − 2ζ/w)` but θ = 0 is not stabilisable:
//!   either no θ is (e.g. ζ = 0.3, w = 1) or only an interval `(θ_lo, θ_hi)` away from 0
//!   (delay helps; e.g. ζ = 0.1, w = 2: `(0.5589, 0.9)`), and for lightly damped pairs
//!   (ζ ≲ 0.07, large w) a union of up to four intervals (e.g. ζ = 0.02, w = 15). The lower
//!   ends are `FiniteFrequency` boundaries; the sup equals Lemma 2's bound except for
//!   ζ ≲ 0.07, where it is a `FiniteFrequency` limit below it (by up to 0.47 at ζ = 0,
//!   w ≈ 8.3). The paper is never conservative on the grid.
//! - The first-order class gives θ* = 1 (Lemma 1) and the n-real-pole class gives exactly
//!   `1 − Σ a/p_i` (`|D(jω)|` increases in ω, so only the interlacing mechanism occurs).
//!
//! ## References
//! - L. A. Márquez-Martínez et al., *Stabilization of third-order systems with possible complex
//!   conjugate poles and time delay*, Lemmas 1–2 (see `/work/shared/paper/`, ERRATA 4).
//! - B. del Muro Cuéllar, M. Velasco Villa, O. Jiménez Ramírez, G. Fernández Anaya,
//!   J. Álvarez Ramírez, *Observer-based stabilization of unstable systems with time delay*,
//!   Int. J. Control Autom. Syst. (2009): `τ < 1/a − Σ 1/p_i` for one unstable and n stable
//!   real poles.
//! - Yu. I. Neimark, *D-subdivisions and spaces of quasi-polynomials*, Prikl. Mat. Mekh. 13
//!   (1949) 349–380; W. Michiels, S.-I. Niculescu, *Stability, Control, and Computation for
//!   Time-Delay Systems*, 2nd ed., SIAM, 2014 (Nyquist criterion with delay).
//! - M. Dowell, P. Jarratt, *A modified regula falsi method*, BIT 11 (1971) (Illinois).

use crate::error::{Error, Result};
use crate::stability::paper::bracketed_root;
use rayon::prelude::*;
use std::f64::consts::PI;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

const TWO_PI: f64 = 2.0 * PI;

/// A stable factor of the normalised denominator `(σ − 1)·ΠF_i(σ)`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub enum StableFactor {
    /// `σ + p`, `p > 0` (a stable real pole at `−p`, in units of a).
    Real {
        /// The pole's magnitude `p_i/a`.
        p: f64,
    },
    /// `σ² + 2ζwσ + w²`, `ζ ≥ 0`, `w > 0` (the pair of eq. 9 with `w = ω_n/a`).
    Pair {
        /// Damping ratio ζ.
        zeta: f64,
        /// Normalised natural frequency `ω_n/a`.
        w: f64,
    },
}

impl StableFactor {
    fn check(&self) -> Result<()> {
        match *self {
            StableFactor::Real { p } => {
                if !(p.is_finite() && p > 0.0) {
                    return Err(Error::invalid(
                        "p",
                        format!("stable pole must be > 0, got {p}"),
                    ));
                }
            }
            StableFactor::Pair { zeta, w } => {
                if !(zeta.is_finite() && zeta >= 0.0) {
                    return Err(Error::invalid("zeta", format!("must be ≥ 0, got {zeta}")));
                }
                if !(w.is_finite() && w > 0.0) {
                    return Err(Error::invalid(
                        "wn_over_a",
                        format!("ω_n/a must be > 0, got {w}"),
                    ));
                }
            }
        }
        Ok(())
    }

    /// `arg F(jω)`, continuous for ω ≥ 0 (an undamped pair jumps from 0 to π at ω = w; `right`
    /// selects the right limit there).
    fn phase(&self, om: f64, right: bool) -> f64 {
        match *self {
            StableFactor::Real { p } => (om / p).atan(),
            StableFactor::Pair { zeta, w } => {
                if zeta == 0.0 {
                    if om > w || (om == w && right) {
                        PI
                    } else {
                        0.0
                    }
                } else {
                    (2.0 * zeta * w * om).atan2(w * w - om * om)
                }
            }
        }
    }

    /// `|F(jω)|²` with `x = ω²`.
    fn mag2(&self, x: f64) -> f64 {
        match *self {
            StableFactor::Real { p } => p * p + x,
            StableFactor::Pair { zeta, w } => {
                let w2 = w * w;
                (w2 - x) * (w2 - x) + 4.0 * zeta * zeta * w2 * x
            }
        }
    }

    /// `dβ/dω = n(x)/d(x)` as polynomials in `x` (ascending); an undamped pair gives `0/1`.
    fn rational(&self) -> (Vec<f64>, Vec<f64>) {
        match *self {
            StableFactor::Real { p } => (vec![p], vec![p * p, 1.0]),
            StableFactor::Pair { zeta, w } => {
                if zeta == 0.0 {
                    (vec![0.0], vec![1.0])
                } else {
                    let w2 = w * w;
                    (
                        vec![2.0 * zeta * w * w2, 2.0 * zeta * w],
                        vec![w2 * w2, (4.0 * zeta * zeta - 2.0) * w2, 1.0],
                    )
                }
            }
        }
    }

    /// `|F(j·0)|²` as a polynomial in x (for the `|D(jω)| = |D(0)|` equation).
    fn mag2_poly(&self) -> Vec<f64> {
        match *self {
            StableFactor::Real { p } => vec![p * p, 1.0],
            StableFactor::Pair { zeta, w } => {
                let w2 = w * w;
                vec![w2 * w2, (4.0 * zeta * zeta - 2.0) * w2, 1.0]
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Small polynomial helpers (ascending coefficients in x).

fn pmul(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut c = vec![0.0; a.len() + b.len() - 1];
    for (i, &x) in a.iter().enumerate() {
        for (j, &y) in b.iter().enumerate() {
            c[i + j] += x * y;
        }
    }
    c
}

fn padd(a: &[f64], b: &[f64], s: f64) -> Vec<f64> {
    let n = a.len().max(b.len());
    (0..n)
        .map(|i| a.get(i).copied().unwrap_or(0.0) + s * b.get(i).copied().unwrap_or(0.0))
        .collect()
}

fn peval(c: &[f64], x: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, &ci| acc * x + ci)
}

/// Positive real roots of a real polynomial, ascending: the roots of the derivative split
/// `(0, B]` (B the Cauchy bound) into monotone pieces, each sign change is refined by the
/// Illinois method. Double roots (no sign change) are not reported.
fn positive_roots(c: &[f64]) -> Vec<f64> {
    let mut n = c.len();
    while n > 0 && c[n - 1] == 0.0 {
        n -= 1;
    }
    let c = &c[..n];
    if n <= 1 {
        return vec![];
    }
    let lead = c[n - 1];
    if n == 2 {
        let r = -c[0] / lead;
        return if r > 0.0 { vec![r] } else { vec![] };
    }
    if n == 3 {
        let (a, b, cc) = (c[2], c[1], c[0]);
        let disc = b * b - 4.0 * a * cc;
        if disc < 0.0 {
            return vec![];
        }
        let q = -0.5 * (b + b.signum() * disc.sqrt());
        let mut r: Vec<f64> = [q / a, if q != 0.0 { cc / q } else { f64::NAN }]
            .into_iter()
            .filter(|&x| x.is_finite() && x > 0.0)
            .collect();
        if disc == 0.0 {
            r.clear(); // a double root does not change sign
        }
        r.sort_by(f64::total_cmp);
        r.dedup();
        return r;
    }
    let bound = 1.0
        + c[..n - 1]
            .iter()
            .map(|x| (x / lead).abs())
            .fold(0.0, f64::max);
    let d: Vec<f64> = c
        .iter()
        .enumerate()
        .skip(1)
        .map(|(i, &x)| i as f64 * x)
        .collect();
    let mut cuts = vec![0.0];
    cuts.extend(positive_roots(&d).into_iter().filter(|&x| x < bound));
    cuts.push(bound);
    let mut out = Vec::new();
    for w in cuts.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (fa, fb) = (peval(c, a), peval(c, b));
        if fa == 0.0 && a > 0.0 {
            if out.last() != Some(&a) {
                out.push(a);
            }
            continue;
        }
        if fa * fb < 0.0
            && let Ok(r) = bracketed_root(|x| peval(c, x), a, b, 4.0 * f64::EPSILON * b)
        {
            out.push(r);
        }
    }
    out
}

// ---------------------------------------------------------------------------------------------
// The class and its per-θ decision.

/// The normalised class `1/((σ − 1)·ΠF_i(σ))·e^(−θσ)`, with the polynomials of `φ′` precomputed.
#[derive(Debug, Clone)]
struct UnstableClass {
    factors: Vec<StableFactor>,
    /// `φ′·(1+x)Πd_i = A(x) − θ·B(x)`.
    a_poly: Vec<f64>,
    b_poly: Vec<f64>,
    /// Frequencies where an undamped pair's phase jumps by π.
    jumps: Vec<f64>,
    /// `κ₁ = |D(0)|`.
    k1: f64,
    /// Beyond this ω, `|D(jω)|` increases.
    omega_mono: f64,
    /// `|D(jω)|² − |D(0)|²` divided by x.
    equal_gain_poly: Vec<f64>,
}

/// One axis crossing of the normalised loop: `L(jω)` on the negative real axis.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ScaledCrossing {
    /// Crossing frequency ω > 0 (normalised, `ω_true = a·ω`).
    pub omega: f64,
    /// The scaled gain `κ = kα/a³` at which `±jω` are closed-loop roots.
    pub gain: f64,
    /// The level: `φ(ω) = 2π·level`.
    pub level: i64,
    /// φ increases through the level (the crossing adds one to W's half-count).
    pub up: bool,
}

/// A stabilising interval of scaled gains with the crossings bounding it.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ScaledGainInterval {
    /// Lower end (`κ₁ = |D(0)|` or a crossing gain).
    pub lo: f64,
    /// Upper end (`None`: unbounded, only without delay).
    pub hi: Option<f64>,
    /// The crossing at the lower end (`None`: the ω = 0 crossing `κ₁`).
    pub lo_crossing: Option<ScaledCrossing>,
    /// The crossing at the upper end.
    pub hi_crossing: Option<ScaledCrossing>,
}

/// The exact stabilising set of the normalised loop at one θ.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ScaledGainSet {
    /// θ = a·τ.
    pub theta: f64,
    /// `κ₁ = |D(0)|` (every stabilising κ exceeds it).
    pub k1: f64,
    /// `sign φ′(0)` (+1 when θ is below the interlacing bound).
    pub s0: i32,
    /// Crossings found, ascending in gain (complete below the largest up-crossing gain, plus
    /// the next one).
    pub crossings: Vec<ScaledCrossing>,
    /// Stabilising intervals, ascending.
    pub intervals: Vec<ScaledGainInterval>,
    /// Winding numbers W of the gain segments above κ₁ (the decision's signature).
    pub windings: Vec<i32>,
}

impl UnstableClass {
    fn new(factors: &[StableFactor]) -> Result<Self> {
        for f in factors {
            f.check()?;
        }
        // d_0 = 1 + x, n_0 = 1.
        let mut ds: Vec<Vec<f64>> = vec![vec![1.0, 1.0]];
        let mut ns: Vec<Vec<f64>> = vec![vec![1.0]];
        for f in factors {
            let (n, d) = f.rational();
            ns.push(n);
            ds.push(d);
        }
        let prod_except = |skip: Option<usize>| {
            ds.iter()
                .enumerate()
                .filter(|(i, _)| Some(*i) != skip)
                .fold(vec![1.0], |acc, (_, d)| pmul(&acc, d))
        };
        let b_poly = prod_except(None);
        let mut a_poly = pmul(&ns[0], &prod_except(Some(0)));
        for (i, n) in ns.iter().enumerate().skip(1) {
            a_poly = padd(&a_poly, &pmul(n, &prod_except(Some(i))), -1.0);
        }
        let jumps = factors
            .iter()
            .filter_map(|f| match *f {
                StableFactor::Pair { zeta: 0.0, w } => Some(w),
                _ => None,
            })
            .collect();
        let k1 = factors.iter().map(|f| f.mag2(0.0)).product::<f64>().sqrt();
        let omega_mono = factors
            .iter()
            .map(|f| match *f {
                StableFactor::Real { .. } => 0.0,
                StableFactor::Pair { w, .. } => w,
            })
            .fold(1.0, f64::max);
        let mut full = vec![1.0, 1.0];
        for f in factors {
            full = pmul(&full, &f.mag2_poly());
        }
        full[0] -= k1 * k1;
        let equal_gain_poly = full[1..].to_vec();
        Ok(UnstableClass {
            factors: factors.to_vec(),
            a_poly,
            b_poly,
            jumps,
            k1,
            omega_mono,
            equal_gain_poly,
        })
    }

    /// `ψ(ω) = arctan ω − Σβ_i(ω)`.
    fn psi(&self, om: f64, right: bool) -> f64 {
        om.atan() - self.factors.iter().map(|f| f.phase(om, right)).sum::<f64>()
    }

    fn gain(&self, om: f64) -> f64 {
        let x = om * om;
        ((1.0 + x) * self.factors.iter().map(|f| f.mag2(x)).product::<f64>()).sqrt()
    }

    /// Lemma 2's (generalised) bound: `φ′(0) = 0` at `θ = 1 − Σβ_i′(0)`.
    fn interlacing_bound(&self) -> f64 {
        1.0 - self
            .factors
            .iter()
            .map(|f| match *f {
                StableFactor::Real { p } => 1.0 / p,
                StableFactor::Pair { zeta, w } => 2.0 * zeta / w,
            })
            .sum::<f64>()
    }

    /// Closed-form `FiniteFrequency` candidates `(θ, ω)` in `[0, 1)`.
    fn finite_frequency_candidates(&self) -> Vec<(f64, f64)> {
        let mut out = Vec::new();
        for x in positive_roots(&self.equal_gain_poly) {
            let om = x.sqrt();
            for right in [false, true] {
                let p = self.psi(om, right);
                // θ = (ψ − 2πm)/ω ∈ [0, 1): m from ceil((ψ − ω)/2π) to floor(ψ/2π).
                let m_hi = (p / TWO_PI).floor() as i64;
                let m_lo = ((p - om) / TWO_PI).ceil() as i64;
                for m in m_lo..=m_hi {
                    let th = (p - TWO_PI * m as f64) / om;
                    if (0.0..1.0).contains(&th) {
                        out.push((th, om));
                    }
                }
                if !self.jumps.contains(&om) {
                    break;
                }
            }
        }
        out
    }

    /// The exact stabilising κ set at θ.
    fn decide(&self, theta: f64) -> Result<ScaledGainSet> {
        let crit: Vec<f64> = padd(&self.a_poly, &self.b_poly, -theta);
        let s0v = crit[0];
        let s0 = if s0v > 0.0 { 1 } else { -1 };
        let mut splits: Vec<f64> = positive_roots(&crit).into_iter().map(f64::sqrt).collect();
        splits.extend(self.jumps.iter().copied());
        splits.sort_by(f64::total_cmp);
        splits.dedup();
        let phi = |om: f64, right: bool| self.psi(om, right) - theta * om;
        let mut cr: Vec<ScaledCrossing> = Vec::new();
        let push_levels = |lo: f64, flo: f64, hi: f64, fhi: f64, cr: &mut Vec<ScaledCrossing>| {
            let (vmin, vmax) = (flo.min(fhi), flo.max(fhi));
            let up = fhi > flo;
            let mut m = (vmin / TWO_PI).floor() as i64 + 1;
            while (m as f64) * TWO_PI < vmax {
                let level = m as f64 * TWO_PI;
                if level > vmin {
                    let r = bracketed_root(
                        |x| {
                            if x == lo {
                                flo - level
                            } else if x == hi {
                                fhi - level
                            } else {
                                phi(x, false) - level
                            }
                        },
                        lo,
                        hi,
                        4.0 * f64::EPSILON * hi,
                    )?;
                    cr.push(ScaledCrossing {
                        omega: r,
                        gain: self.gain(r),
                        level: m,
                        up,
                    });
                }
                m += 1;
            }
            Ok::<(), Error>(())
        };
        let mut lo = 0.0;
        let mut flo = 0.0;
        for &b in &splits {
            let fb = phi(b, false);
            push_levels(lo, flo, b, fb, &mut cr)?;
            let fr = phi(b, true);
            if self.jumps.contains(&b) && fr != fb {
                // Undamped pair: φ drops by π at ω = w; levels inside cross at gain 0.
                let mut m = (fr / TWO_PI).floor() as i64 + 1;
                while (m as f64) * TWO_PI < fb {
                    cr.push(ScaledCrossing {
                        omega: b,
                        gain: 0.0,
                        level: m,
                        up: false,
                    });
                    m += 1;
                }
            }
            lo = b;
            flo = fr;
        }
        // Last, unbounded piece: monotone.
        let k_cap = cr
            .iter()
            .filter(|c| c.up)
            .map(|c| c.gain)
            .fold(self.k1, f64::max);
        let mut g_stop = None;
        if theta > 0.0 {
            // Decreasing to −∞: levels below flo, until past ω_mono and above k_cap.
            let mut m = (flo / TWO_PI).ceil() as i64 - 1;
            let mut a = lo;
            let mut fa = flo;
            for _ in 0..10_000 {
                let level = m as f64 * TWO_PI;
                let mut b = (2.0 * a).max(a + 1.0);
                let mut fb = phi(b, true);
                while fb > level {
                    a = b;
                    fa = fb;
                    b *= 2.0;
                    fb = phi(b, true);
                    if !b.is_finite() {
                        return Err(Error::Numerical("region: crossing search diverged".into()));
                    }
                }
                let (aa, faa) = (a, fa);
                let r = bracketed_root(
                    |x| {
                        if x == aa {
                            faa - level
                        } else if x == b {
                            fb - level
                        } else {
                            phi(x, true) - level
                        }
                    },
                    aa,
                    b,
                    4.0 * f64::EPSILON * b,
                )?;
                let g = self.gain(r);
                cr.push(ScaledCrossing {
                    omega: r,
                    gain: g,
                    level: m,
                    up: false,
                });
                a = r;
                fa = level;
                m -= 1;
                if r > self.omega_mono && g > k_cap {
                    g_stop = Some(g);
                    break;
                }
            }
            if g_stop.is_none() {
                return Err(Error::Numerical(
                    "region: crossing search did not reach the gain bound".into(),
                ));
            }
        } else {
            // θ = 0: φ tends to π/2 − Σ(π/2 per real pole, π per pair).
            let finf = PI / 2.0
                - self
                    .factors
                    .iter()
                    .map(|f| match f {
                        StableFactor::Real { .. } => PI / 2.0,
                        StableFactor::Pair { .. } => PI,
                    })
                    .sum::<f64>();
            let (vmin, vmax) = (flo.min(finf), flo.max(finf));
            let mut m = (vmin / TWO_PI).floor() as i64 + 1;
            while (m as f64) * TWO_PI < vmax {
                let level = m as f64 * TWO_PI;
                if level > vmin && level != flo {
                    let mut b = (2.0 * lo).max(lo + 1.0);
                    while (phi(b, true) - level).signum() == (flo - level).signum() {
                        b *= 2.0;
                        if !b.is_finite() {
                            return Err(Error::Numerical("region: θ = 0 search diverged".into()));
                        }
                    }
                    let r = bracketed_root(
                        |x| phi(x, true) - level,
                        lo.max(f64::MIN_POSITIVE),
                        b,
                        4.0 * f64::EPSILON * b,
                    )?;
                    cr.push(ScaledCrossing {
                        omega: r,
                        gain: self.gain(r),
                        level: m,
                        up: finf > flo,
                    });
                }
                m += 1;
            }
        }
        if let Some(g_stop) = g_stop {
            // Crossings above the last one found on the unbounded piece may be incomplete.
            cr.retain(|c| c.gain <= g_stop);
        }
        cr.sort_by(|a, b| a.gain.total_cmp(&b.gain).then(a.omega.total_cmp(&b.omega)));
        // Winding numbers of the segments above κ₁.
        let dir = |c: &ScaledCrossing| if c.up { 2 } else { -2 };
        let mut wnum = s0
            + cr.iter()
                .filter(|c| c.gain <= self.k1)
                .map(dir)
                .sum::<i32>();
        let above: Vec<ScaledCrossing> = cr.iter().copied().filter(|c| c.gain > self.k1).collect();
        let mut intervals = Vec::new();
        let mut windings = Vec::new();
        let mut lo_g = self.k1;
        let mut lo_c: Option<ScaledCrossing> = None;
        for c in above.iter().copied().map(Some).chain(std::iter::once(None)) {
            if lo_g <= k_cap {
                windings.push(wnum);
            }
            let hi_g = c.map_or(f64::INFINITY, |c| c.gain);
            // Slivers of relative width below 1e-14 (degenerate, coincident crossings) are ignored.
            if wnum == 1 && hi_g - lo_g > 1e-14 * hi_g.min(1e300) {
                intervals.push(ScaledGainInterval {
                    lo: lo_g,
                    hi: c.map(|c| c.gain),
                    lo_crossing: lo_c,
                    hi_crossing: c,
                });
            }
            match c {
                Some(c) => {
                    wnum += dir(&c);
                    lo_g = c.gain;
                    lo_c = Some(c);
                }
                None => break,
            }
        }
        Ok(ScaledGainSet {
            theta,
            k1: self.k1,
            s0,
            crossings: cr,
            intervals,
            windings,
        })
    }
}

// ---------------------------------------------------------------------------------------------
// The boundary in θ.

/// How the stabilising cell closes at a boundary θ (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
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
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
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
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ThetaInterval {
    /// Lower end.
    pub lo: f64,
    /// Upper end.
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
const SCAN: usize = 32;
/// Subdivision depth for cells whose winding sequence differs at the ends.
const DEPTH: usize = 7;

struct Scanner<'a> {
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
/// values; [`Error::Numerical`] if a crossing search fails (not expected).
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
    let ff = class.finite_frequency_candidates();
    let mut nodes: Vec<f64> = (0..SCAN).map(|j| j as f64 / SCAN as f64).collect();
    let delta = 1e-10 * (1.0 + th_i.abs());
    let mut specials: Vec<f64> = vec![th_i];
    specials.extend(ff.iter().map(|c| c.0));
    for &t in &specials {
        for x in [t - delta, t, t + delta] {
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
            let (mut lo, mut hi) = (a, b);
            for _ in 0..80 {
                if hi - lo <= 2.0 * f64::EPSILON * hi.max(1e-300) {
                    break;
                }
                let mid = 0.5 * (lo + hi);
                if mid <= lo || mid >= hi {
                    break;
                }
                if sc.eval(mid)?.0 == va.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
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
fn classify(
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
            "theta",
            format!("a·τ must be ≥ 0, got {theta}"),
        ));
    }
    UnstableClass::new(&[StableFactor::Pair { zeta, w }])?.decide(theta)
}

/// The exact stabilisability limit of eq. (9) at one `(ζ, w = ω_n/a)`, beside Lemma 2's bound.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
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
/// [`Error::InvalidParameter`] for `ζ < 0`, `w ≤ 0` or non-finite values;
/// [`Error::Numerical`] if a crossing search fails.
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
/// [`Error::Numerical`] if a crossing search fails (not expected).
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

// ---------------------------------------------------------------------------------------------
// Sweeps.

/// Nodes of an inclusive range: `n` evenly spaced points from `lo` to `hi` (`lo` for n = 1).
fn nodes(r: &std::ops::RangeInclusive<f64>, n: usize) -> Vec<f64> {
    let (lo, hi) = (*r.start(), *r.end());
    if n == 1 {
        return vec![lo];
    }
    (0..n)
        .map(|i| {
            if i + 1 == n {
                hi
            } else {
                lo + (hi - lo) * i as f64 / (n - 1) as f64
            }
        })
        .collect()
}

fn check_range(name: &str, r: &std::ops::RangeInclusive<f64>, n: usize) -> Result<()> {
    let (lo, hi) = (*r.start(), *r.end());
    if !(lo.is_finite() && hi.is_finite()) {
        return Err(Error::invalid(name, "range ends must be finite"));
    }
    if n == 0 {
        return Err(Error::invalid(name, "needs at least one point (N ≥ 1)"));
    }
    if n > 1 && lo >= hi {
        return Err(Error::invalid(
            name,
            format!("needs LO < HI, got {lo}:{hi}"),
        ));
    }
    Ok(())
}

/// The most optimistic or conservative point of a sweep.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Extreme {
    /// `θ_paper − θ_exact` there.
    pub difference: f64,
    /// ζ.
    pub zeta: f64,
    /// `ω_n/a`.
    pub w: f64,
}

/// Where and by how much Lemma 2 differs from the exact region over a sweep.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RegionSummary {
    /// Number of points.
    pub points: usize,
    /// Points where the sup agrees with `max(1 − 2ζ/w, 0)` to 1e-12.
    pub sup_agrees: usize,
    /// Points where the paper's sup is larger (it claims delays no gain stabilises).
    pub optimistic: usize,
    /// Points where the exact sup is larger.
    pub conservative: usize,
    /// Points where the paper claims some θ but none is stabilisable.
    pub paper_claims_but_never: usize,
    /// Points whose exact set is not one interval `[0, θ*)`.
    pub not_interval_from_zero: usize,
    /// Points whose θ sets disagree somewhere (symmetric difference > 1e-12).
    pub any_disagreement: usize,
    /// Largest `θ_paper − θ_exact`.
    pub max_optimistic: Option<Extreme>,
    /// Most negative `θ_paper − θ_exact`.
    pub max_conservative: Option<Extreme>,
    /// Largest length of the θ set where they disagree.
    pub max_disagreement: Option<Extreme>,
    /// Points by mechanism at the limit, in [`LimitMechanism`] order.
    pub by_mechanism: Vec<(LimitMechanism, usize)>,
}

/// A (ζ, w) grid of [`RegionPoint`]s, `points[iw * zeta.len() + iz]`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RegionGrid {
    /// ζ nodes.
    pub zeta: Vec<f64>,
    /// `ω_n/a` nodes.
    pub w: Vec<f64>,
    /// The points, w-major.
    pub points: Vec<RegionPoint>,
    /// Wall-clock time of the sweep in seconds.
    pub seconds: f64,
    /// Worker threads used.
    pub threads: usize,
}

impl RegionGrid {
    /// The point at `(iz, iw)`.
    pub fn point(&self, iz: usize, iw: usize) -> Option<&RegionPoint> {
        if iz < self.zeta.len() {
            self.points.get(iw * self.zeta.len() + iz)
        } else {
            None
        }
    }

    /// Where and by how much Lemma 2 differs.
    pub fn summary(&self) -> RegionSummary {
        let tol = 1e-12;
        let mut s = RegionSummary {
            points: self.points.len(),
            sup_agrees: 0,
            optimistic: 0,
            conservative: 0,
            paper_claims_but_never: 0,
            not_interval_from_zero: 0,
            any_disagreement: 0,
            max_optimistic: None,
            max_conservative: None,
            max_disagreement: None,
            by_mechanism: Vec::new(),
        };
        let all = [
            LimitMechanism::InterlacingAtZero,
            LimitMechanism::FiniteFrequency,
            LimitMechanism::GainCoincidence,
            LimitMechanism::Tangency,
            LimitMechanism::NeverStabilizable,
        ];
        let mut counts = [0usize; 5];
        for p in &self.points {
            let e = Extreme {
                difference: p.difference,
                zeta: p.zeta,
                w: p.w,
            };
            if p.difference > tol {
                s.optimistic += 1;
                if s.max_optimistic.is_none_or(|m| p.difference > m.difference) {
                    s.max_optimistic = Some(e);
                }
            } else if p.difference < -tol {
                s.conservative += 1;
                if s.max_conservative
                    .is_none_or(|m| p.difference < m.difference)
                {
                    s.max_conservative = Some(e);
                }
            } else {
                s.sup_agrees += 1;
            }
            if p.theta_exact.is_none() && p.theta_paper > 0.0 {
                s.paper_claims_but_never += 1;
            }
            if !p.is_interval_from_zero && p.theta_exact.is_some() {
                s.not_interval_from_zero += 1;
            }
            if p.disagreement > tol {
                s.any_disagreement += 1;
                if s.max_disagreement
                    .is_none_or(|m| p.disagreement > m.difference)
                {
                    s.max_disagreement = Some(Extreme {
                        difference: p.disagreement,
                        ..e
                    });
                }
            }
            if let Some(i) = all.iter().position(|m| *m == p.mechanism) {
                counts[i] += 1;
            }
        }
        s.by_mechanism = all.into_iter().zip(counts).collect();
        s
    }
}

/// Exact limits over a (ζ, w) grid (inclusive ranges, `nz × nw` nodes), in parallel (rayon).
/// `progress(done, total)` is called as points finish (from worker threads); pass `&|_, _| {}`
/// for none. Deterministic: each point is computed independently of the scheduling.
///
/// # Errors
/// [`Error::InvalidParameter`] for an empty or non-finite range (LO < HI unless N = 1),
/// N = 0, ζ < 0 or w ≤ 0; [`Error::Numerical`] from a point.
///
/// # Example
/// ```
/// use delaystab::stability::region::region_sweep;
/// let g = region_sweep(0.5..=1.5, 3.0..=6.0, 3, 2, &|_, _| {}).unwrap();
/// assert_eq!(g.points.len(), 6);
/// assert!(g.summary().points == 6);
/// ```
pub fn region_sweep(
    zeta: std::ops::RangeInclusive<f64>,
    w: std::ops::RangeInclusive<f64>,
    nz: usize,
    nw: usize,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<RegionGrid> {
    check_range("zeta", &zeta, nz)?;
    check_range("wn_over_a", &w, nw)?;
    if *zeta.start() < 0.0 {
        return Err(Error::invalid("zeta", "damping must be ≥ 0"));
    }
    if *w.start() <= 0.0 {
        return Err(Error::invalid("wn_over_a", "ω_n/a must be > 0"));
    }
    let zs = nodes(&zeta, nz);
    let ws = nodes(&w, nw);
    let total = nz * nw;
    let done = AtomicUsize::new(0);
    let t0 = Instant::now();
    let points: Result<Vec<RegionPoint>> = (0..total)
        .into_par_iter()
        .map(|i| {
            let p = stabilizability_limit(zs[i % nz], ws[i / nz]);
            let d = done.fetch_add(1, Ordering::Relaxed) + 1;
            progress(d, total);
            p
        })
        .collect();
    Ok(RegionGrid {
        zeta: zs,
        w: ws,
        points: points?,
        seconds: t0.elapsed().as_secs_f64(),
        threads: rayon::current_num_threads(),
    })
}
