//! The normalised unstable class and its exact per-θ decision (see [`super`]).

use super::*;
use crate::error::Param;

/// The normalised class `1/((σ − 1)·ΠF_i(σ))·e^(−θσ)`, with the polynomials of `φ′` precomputed.
#[derive(Debug, Clone)]
pub(super) struct UnstableClass {
    pub(super) factors: Vec<StableFactor>,
    /// `φ′·(1+x)Πd_i = A(x) − θ·B(x)`.
    pub(super) a_poly: Poly,
    pub(super) b_poly: Poly,
    /// Frequencies where an undamped pair's phase jumps by π.
    pub(super) jumps: Vec<f64>,
    /// `κ₁ = |D(0)|`.
    pub(super) k1: f64,
    /// `|D(jω)|² − |D(0)|²` divided by x.
    pub(super) equal_gain_poly: Poly,
    /// The critical frequencies of `|D(jω)|`, ascending.
    pub(super) gain_crit: Vec<f64>,
}

/// A falling piece of φ with at most this many levels has all its crossings computed; a
/// longer one only those that can bound a stabilising gain interval.
const FULL_LEVELS: f64 = 64.0;

/// Most closed-form finite-frequency boundaries `θ = (ψ(ω) − 2πm)/ω` one stabilisability
/// limit may scan. A pair with `2ζw < 1` has about `w/π` of them (the stabilisable set is a
/// union of about `w/(2π)` intervals), each costing some 17 exact gain-set decisions: the limit
/// (`w` up to about 1.25·10⁵, some 6 s on one core) is refused as an input error naming it.
pub const MAX_THETA_BOUNDARIES: usize = 40_000;

pub(super) fn too_many_boundaries(n: usize) -> Error {
    Error::invalid(Param::RegionWnOverA, too_many_boundaries_text(n))
}

pub(super) fn too_many_boundaries_text(n: usize) -> String {
    format!(
        "the stabilisable θ set has {n} closed-form finite-frequency boundaries \
             (about ω_n/(π·a) when 2ζω_n < a), above the limit MAX_THETA_BOUNDARIES = \
             {MAX_THETA_BOUNDARIES}"
    )
}

/// The largest m with `2πm < f` (computed levels, not the rounded quotient).
fn level_below(f: f64) -> i64 {
    let mut m = (f / TWO_PI).ceil() as i64;
    while m as f64 * TWO_PI >= f {
        m -= 1;
    }
    while (m + 1) as f64 * TWO_PI < f {
        m += 1;
    }
    m
}

/// The smallest m with `2πm > f` (`≥ f` when `closed`).
fn level_above(f: f64, closed: bool) -> i64 {
    let above = |m: i64| {
        let l = m as f64 * TWO_PI;
        l > f || (closed && l == f)
    };
    let mut m = (f / TWO_PI).floor() as i64;
    while !above(m) {
        m += 1;
    }
    while above(m - 1) {
        m -= 1;
    }
    m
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
    /// Upper end (`None`: unbounded, only without delay; JSON `"inf"`).
    #[serde(serialize_with = "crate::num::interval::serialize_upper_end")]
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
    pub(super) fn new(factors: &[StableFactor]) -> Result<Self> {
        for f in factors {
            f.check()?;
        }
        // d_0 = 1 + x, n_0 = 1.
        let mut ds: Vec<Poly> = vec![Poly::new(vec![1.0, 1.0])];
        let mut ns: Vec<Poly> = vec![Poly::constant(1.0)];
        for f in factors {
            let (n, d) = f.rational();
            ns.push(Poly::new(n));
            ds.push(Poly::new(d));
        }
        let prod_except = |skip: Option<usize>| {
            ds.iter()
                .enumerate()
                .filter(|(i, _)| Some(*i) != skip)
                .fold(Poly::constant(1.0), |acc, (_, d)| &acc * d)
        };
        let b_poly = prod_except(None);
        let mut a_poly = &ns[0] * &prod_except(Some(0));
        for (i, n) in ns.iter().enumerate().skip(1) {
            a_poly = &a_poly - &(n * &prod_except(Some(i)));
        }
        let jumps = factors
            .iter()
            .filter_map(|f| match *f {
                StableFactor::Pair { zeta: 0.0, w } => Some(w),
                _ => None,
            })
            .collect();
        let k1 = factors.iter().map(|f| f.mag2(0.0)).product::<f64>().sqrt();
        let mut full = Poly::new(vec![1.0, 1.0]);
        for f in factors {
            full = &full * &Poly::new(f.mag2_poly());
        }
        // (|D(jω)|² − |D(0)|²)/x: drop the constant term, shift down.
        let equal_gain_poly = Poly::new(full.coeffs()[1..].to_vec());
        let gain_crit = full
            .derivative()
            .positive_roots()
            .into_iter()
            .map(f64::sqrt)
            .collect();
        Ok(UnstableClass {
            factors: factors.to_vec(),
            a_poly,
            b_poly,
            jumps,
            k1,
            equal_gain_poly,
            gain_crit,
        })
    }

    /// `ψ(ω) = arctan ω − Σβ_i(ω)`.
    pub(super) fn psi(&self, om: f64, right: bool) -> f64 {
        om.atan() - self.factors.iter().map(|f| f.phase(om, right)).sum::<f64>()
    }

    pub(super) fn gain(&self, om: f64) -> f64 {
        let x = om * om;
        ((1.0 + x) * self.factors.iter().map(|f| f.mag2(x)).product::<f64>()).sqrt()
    }

    /// Lemma 2's (generalised) bound: `φ′(0) = 0` at `θ = 1 − Σβ_i′(0)`.
    pub(super) fn interlacing_bound(&self) -> f64 {
        1.0 - self
            .factors
            .iter()
            .map(|f| match *f {
                StableFactor::Real { p } => 1.0 / p,
                StableFactor::Pair { zeta, w } => 2.0 * zeta / w,
            })
            .sum::<f64>()
    }

    /// A root of `|D(jω)| = κ₁` from the expanded polynomial, refined on the factored gain
    /// (the expanded form loses digits for a fast lightly damped pair); unchanged when no
    /// sign change is found within a relative 1e-6.
    fn polish_equal_gain(&self, om: f64) -> f64 {
        let g = |x: f64| self.gain(x) - self.k1;
        let mut h = 1e-14 * om;
        while h <= 1e-6 * om {
            let (a, b) = (om - h, om + h);
            if g(a) * g(b) < 0.0 {
                return bracketed_root(g, a, b, 2.0 * f64::EPSILON * b).unwrap_or(om);
            }
            h *= 16.0;
        }
        om
    }

    /// The equal-gain frequencies with their phases `ψ` and level ranges: `θ = (ψ − 2πm)/ω`
    /// lies in `[0, 1)` for m from `ceil((ψ − ω)/2π)` to `floor(ψ/2π)`.
    fn finite_frequency_branches(&self) -> Vec<(f64, f64, i64, i64)> {
        let mut out = Vec::new();
        for x in self.equal_gain_poly.positive_roots() {
            let om = self.polish_equal_gain(x.sqrt());
            for right in [false, true] {
                let p = self.psi(om, right);
                out.push((
                    om,
                    p,
                    ((p - om) / TWO_PI).ceil() as i64,
                    (p / TWO_PI).floor() as i64,
                ));
                if !self.jumps.contains(&om) {
                    break;
                }
            }
        }
        out
    }

    /// The number of closed-form `FiniteFrequency` candidates (one per branch and level).
    pub(super) fn finite_frequency_count(&self) -> usize {
        self.finite_frequency_branches()
            .iter()
            .map(|&(_, _, lo, hi)| (hi - lo + 1).max(0) as usize)
            .sum()
    }

    /// Closed-form `FiniteFrequency` candidates `(θ, ω)` in `[0, 1)`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] (`wn_over_a`) for more than [`MAX_THETA_BOUNDARIES`].
    pub(super) fn finite_frequency_candidates(&self) -> Result<Vec<(f64, f64)>> {
        let n = self.finite_frequency_count();
        if n > MAX_THETA_BOUNDARIES {
            return Err(too_many_boundaries(n));
        }
        let mut out = Vec::with_capacity(n);
        for (om, p, m_lo, m_hi) in self.finite_frequency_branches() {
            for m in m_lo..=m_hi {
                let th = (p - TWO_PI * m as f64) / om;
                if (0.0..1.0).contains(&th) {
                    out.push((th, om));
                }
            }
        }
        Ok(out)
    }

    /// Every crossing of the levels `2πm` strictly between `fa` and `fb` on the monotone piece
    /// `[a, b]` (and the level `fb` itself when `close_b`: `b` splits a piece).
    #[allow(clippy::too_many_arguments)]
    fn levels(
        &self,
        phi: &impl Fn(f64, bool) -> f64,
        a: f64,
        fa: f64,
        b: f64,
        fb: f64,
        close_b: bool,
        cr: &mut Vec<ScaledCrossing>,
    ) -> Result<()> {
        let (vmin, vmax) = (fa.min(fb), fa.max(fb));
        let up = fb > fa;
        let mut m = (vmin / TWO_PI).floor() as i64;
        while (m as f64) * TWO_PI <= vmax {
            let level = m as f64 * TWO_PI;
            let inside = level > vmin && level < vmax;
            if inside || (close_b && level == fb && fa != fb) {
                let r = self.level_root(phi, a, fa, b, fb, level)?;
                cr.push(ScaledCrossing {
                    omega: r,
                    gain: self.gain(r),
                    level: m,
                    up,
                });
            }
            m += 1;
        }
        Ok(())
    }

    /// The root of `φ = level` in `[a, b]` (`φ(a) = fa`, `φ(b) = fb` bracket it; `b = ∞`:
    /// φ falls to −∞).
    fn level_root(
        &self,
        phi: &impl Fn(f64, bool) -> f64,
        a: f64,
        fa: f64,
        b: f64,
        fb: f64,
        level: f64,
    ) -> Result<f64> {
        let (mut a, mut fa, mut b, mut fb) = (a, fa, b, fb);
        if b.is_infinite() {
            b = (2.0 * a).max(a + 1.0);
            fb = phi(b, true);
            while fb > level {
                a = b;
                fa = fb;
                b *= 2.0;
                fb = phi(b, true);
                if !b.is_finite() {
                    return Err(Error::NoConvergence {
                        method: "region crossing search",
                        detail: "diverged".into(),
                    });
                }
            }
        }
        bracketed_root(
            |x| {
                if x == a {
                    fa - level
                } else if x == b {
                    fb - level
                } else {
                    phi(x, false) - level
                }
            },
            a,
            b,
            4.0 * f64::EPSILON * b,
        )
    }

    /// `0`, the critical frequencies of `|D(jω)|` and the frequencies where it equals `cap`,
    /// ascending: between consecutive ones (and beyond the last) `|D(jω)|` is monotone and on
    /// one side of `cap`.
    fn gain_splits(&self, cap: f64) -> Result<Vec<f64>> {
        let mut nodes = Vec::with_capacity(self.gain_crit.len() + 1);
        nodes.push(0.0);
        nodes.extend(self.gain_crit.iter().copied());
        let mut out = nodes.clone();
        let g = |x: f64| self.gain(x) - cap;
        for (i, &a) in nodes.iter().enumerate() {
            let ga = g(a);
            if let Some(&b) = nodes.get(i + 1) {
                if ga * g(b) < 0.0 {
                    out.push(bracketed_root(g, a, b, 4.0 * f64::EPSILON * b)?);
                }
            } else if ga < 0.0 {
                let mut b = (2.0 * a).max(a + 1.0);
                while g(b) <= 0.0 {
                    b *= 2.0;
                    if !b.is_finite() {
                        return Err(Error::NoConvergence {
                            method: "region crossing search",
                            detail: "gain bound search diverged".into(),
                        });
                    }
                }
                out.push(bracketed_root(g, a, b, 4.0 * f64::EPSILON * b)?);
            }
        }
        out.sort_by(f64::total_cmp);
        out.dedup();
        Ok(out)
    }

    /// On a falling piece `(lo, φ(lo+), hi, φ(hi−))` (`hi = ∞`: the last piece): every
    /// crossing with gain ≤ `cap`, and on each stretch where the gain is monotone and above
    /// `cap` the one nearest its low-gain end (the lowest gain there). Cost: the number of
    /// crossings below `cap` plus the stretches, not the number of levels.
    fn capped_levels(
        &self,
        phi: &impl Fn(f64, bool) -> f64,
        (lo, flo, hi, fhi): (f64, f64, f64, f64),
        gsplit: &[f64],
        cap: f64,
        cr: &mut Vec<ScaledCrossing>,
    ) -> Result<()> {
        let n = gsplit.len();
        for i in 0..n {
            let v = gsplit.get(i + 1).copied().unwrap_or(f64::INFINITY);
            let (a, b) = (gsplit[i].max(lo), v.min(hi));
            if b <= a {
                continue;
            }
            let fa = if a == lo { flo } else { phi(a, false) };
            let mut push = |m: i64, r: f64| {
                cr.push(ScaledCrossing {
                    omega: r,
                    gain: self.gain(r),
                    level: m,
                    up: false,
                })
            };
            if b.is_infinite() {
                // The gain rises to ∞ above cap: the levels below φ(a) until one's gain is
                // above cap (the first, unless it sits at a).
                let mut m = level_below(fa);
                let (mut x, mut fx) = (a, fa);
                loop {
                    let level = m as f64 * TWO_PI;
                    let r = self.level_root(phi, x, fx, b, f64::NEG_INFINITY, level)?;
                    push(m, r);
                    if self.gain(r) > cap {
                        break;
                    }
                    (x, fx, m) = (r, level, m - 1);
                }
                continue;
            }
            let fb = if b == hi { fhi } else { phi(b, false) };
            let close_b = b < hi;
            let (ga, gm, gb) = (self.gain(a), self.gain(0.5 * (a + b)), self.gain(b));
            let monotone = gm >= ga.min(gb) * (1.0 - 1e-12) && gm <= ga.max(gb) * (1.0 + 1e-12);
            if gm <= cap || !monotone {
                self.levels(phi, a, fa, b, fb, close_b, cr)?;
                continue;
            }
            // Monotone gain above cap: from the low-gain end, the levels until one's gain is
            // above cap (the first, unless it sits at that end).
            let rising = ga <= gb;
            let mut m = if rising {
                level_below(fa)
            } else {
                level_above(fb, close_b)
            };
            loop {
                let level = m as f64 * TWO_PI;
                let inside = level < fa && (level > fb || (close_b && level == fb));
                if !inside {
                    break;
                }
                let r = self.level_root(phi, a, fa, b, fb, level)?;
                push(m, r);
                if self.gain(r) > cap {
                    break;
                }
                m += if rising { -1 } else { 1 };
            }
        }
        Ok(())
    }

    /// The exact stabilising κ set at θ.
    pub(super) fn decide(&self, theta: f64) -> Result<ScaledGainSet> {
        let crit = &self.a_poly - &self.b_poly.scale(theta);
        let s0v = crit.coeff(0);
        let s0 = if s0v > 0.0 { 1 } else { -1 };
        let mut splits: Vec<f64> = crit.positive_roots().into_iter().map(f64::sqrt).collect();
        splits.extend(self.jumps.iter().copied());
        splits.sort_by(f64::total_cmp);
        splits.dedup();
        let phi = |om: f64, right: bool| self.psi(om, right) - theta * om;
        let mut cr: Vec<ScaledCrossing> = Vec::new();
        // Monotone pieces of φ on bounded intervals: (lo, φ(lo+), hi, φ(hi−)).
        let mut pieces: Vec<(f64, f64, f64, f64)> = Vec::with_capacity(splits.len() + 1);
        let mut lo = 0.0;
        let mut flo = 0.0;
        for &b in &splits {
            let fb = phi(b, false);
            pieces.push((lo, flo, b, fb));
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
        // Every level of the rising pieces and of the short falling ones; a long falling piece
        // (many levels: a fast lightly damped pair) waits for the gain cap.
        let mut long: Vec<(f64, f64, f64, f64)> = Vec::new();
        for &(a, fa, b, fb) in &pieces {
            if fb > fa || (fa - fb) / TWO_PI <= FULL_LEVELS {
                self.levels(&phi, a, fa, b, fb, false, &mut cr)?;
            } else {
                long.push((a, fa, b, fb));
            }
        }
        let k_cap = cr
            .iter()
            .filter(|c| c.up)
            .map(|c| c.gain)
            .fold(self.k1, f64::max);
        let mut g_stop = None;
        if theta > 0.0 {
            // The last piece falls to −∞. Beyond k_cap, W only decreases: only the crossings
            // with gain ≤ k_cap and the lowest one above it matter.
            long.push((lo, flo, f64::INFINITY, f64::NEG_INFINITY));
            let gsplit = self.gain_splits(k_cap)?;
            for &(a, fa, b, fb) in &long {
                self.capped_levels(&phi, (a, fa, b, fb), &gsplit, k_cap, &mut cr)?;
            }
            g_stop = cr
                .iter()
                .map(|c| c.gain)
                .filter(|&g| g > k_cap)
                .min_by(f64::total_cmp);
            if g_stop.is_none() {
                return Err(Error::NoConvergence {
                    method: "region crossing search",
                    detail: "no crossing above the gain bound".into(),
                });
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
                            return Err(Error::NoConvergence {
                                method: "region crossing search",
                                detail: "θ = 0 search diverged".into(),
                            });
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
