//! Root locus in `k` of the delayed loop: the rightmost roots of `D(s) + k·N(s)e^(−τs)` traced
//! as `k` varies, with the imaginary-axis crossings at the exact stabilising-set boundaries.
//!
//! ## Method
//! - At every gain of the grid (`points` equally spaced gains from `k_min` to `k_max`, plus every
//!   crossing gain in between) the `count` rightmost roots are computed and certified by
//!   [`closed_loop_roots`] (spectral discretisation, Newton, argument principle).
//! - **Continuation** links them into branches: each root of a branch at `k_i` is predicted at
//!   `k_{i+1}` (secant in k), corrected by Newton on the quasi-polynomial at `k_{i+1}`, and
//!   matched to the certified root it converged to. Certified roots that no branch reaches start
//!   a new branch (a root entering the rightmost set from the left); branches that reach no
//!   certified root end (they left it).
//! - **Crossings** come from the exact D-subdivision ([`stabilizing_gains`]): the gains at
//!   which roots are at `±jω`, each with the signed change in the RHP root count; those that
//!   are ends of a stabilising interval are flagged as boundaries. No crossing is located from
//!   the sampled locus.
//! - [`RootLocus::roots_at`] continues the traced roots to any gain by Newton steps in k from
//!   the nearest grid gain — a second, independent route to the roots at that gain.
//!
//! ## References
//! - W. R. Evans, "Control system synthesis by root locus method", *Trans. AIEE* 69, 66–69,
//!   1950.
//! - W. Michiels, S.-I. Niculescu, *Stability, Control, and Computation for Time-Delay
//!   Systems*, 2nd ed., SIAM, 2014, §1.2 (continuity of the roots in the parameters) and Ch. 2.
//! - E. L. Allgower, K. Georg, *Introduction to Numerical Continuation Methods*, SIAM, 2003
//!   (predictor–corrector continuation).

use crate::error::Param;
use crate::error::{Error, Result};
use crate::lti::Plant;
use crate::poly::quasi::QuasiPoly;
use crate::stability::gains::stabilizing_gains;
use crate::stability::roots::{RootsOptions, closed_loop_roots};
use num_complex::Complex64;

/// An interval of gains `{lo, hi}`, unbounded ends as `"-inf"`/`"inf"` (docs/json.md).

/// Most equally spaced gains one root locus traces (each is one certified root computation);
/// more is refused as an input error naming this limit.
pub const MAX_LOCUS_GAINS: usize = 100_000;

#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Range {
    /// Lower end (`f64::NEG_INFINITY` for none).
    #[serde(serialize_with = "crate::num::complex_json::serialize_extended")]
    pub lo: f64,
    /// Upper end (`f64::INFINITY` for none).
    #[serde(serialize_with = "crate::num::complex_json::serialize_extended")]
    pub hi: f64,
}

/// Options of [`root_locus`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocusOptions {
    /// Lowest gain.
    pub k_min: f64,
    /// Highest gain.
    pub k_max: f64,
    /// Number of equally spaced gains (≥ 2); the crossing gains are added.
    pub points: usize,
    /// Rightmost roots per gain (≥ 1).
    pub count: usize,
}

/// A complex number serialised as `{re, im}`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(transparent)]
pub struct Root(#[serde(serialize_with = "crate::num::complex_json::serialize")] pub Complex64);

/// The certified rightmost roots at one gain.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LocusSample {
    /// The gain.
    pub k: f64,
    /// The roots, by decreasing real part.
    pub roots: Vec<Root>,
    /// The largest real part of all characteristic roots.
    pub spectral_abscissa: f64,
}

/// One continuous branch of the locus.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LocusBranch {
    /// Gains along the branch, ascending.
    pub k: Vec<f64>,
    /// The root at each gain.
    pub roots: Vec<Root>,
}

/// Roots on the imaginary axis at an exact crossing gain (D-subdivision).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct AxisCrossing {
    /// The gain.
    pub k: f64,
    /// The roots are at `±jω`.
    pub omega: f64,
    /// Signed change in the number of RHP roots as k increases through the gain.
    pub rhp_change: i32,
    /// The gain is an end of a stabilising interval.
    pub boundary: bool,
}

/// A root locus in k (module docs).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RootLocus {
    /// The plant's delay.
    pub delay: f64,
    /// The certified roots at every gain of the grid, by ascending k.
    pub samples: Vec<LocusSample>,
    /// The continuation branches.
    pub branches: Vec<LocusBranch>,
    /// The exact axis crossings in `[k_min, k_max]`.
    pub crossings: Vec<AxisCrossing>,
    /// The exact stabilising gain intervals (all of them, also outside the range).
    pub stabilizing_gains: Vec<Range>,
}

/// Newton on `Q(s) = D(s) + k N(s) e^(−τs)` from `s0`; `None` without convergence.
fn newton(q: &QuasiPoly, s0: Complex64) -> Option<Complex64> {
    let mut s = s0;
    for _ in 0..60 {
        let (v, d) = q.eval_d(s);
        let step = v / d;
        if !(step.re.is_finite() && step.im.is_finite()) {
            return None;
        }
        s -= step;
        if step.norm() <= 1e-15 * (1.0 + s.norm()) {
            break;
        }
    }
    let r = q.eval(s).norm() / q.scale_at(s);
    (r <= 1e-10 && s.re.is_finite() && s.im.is_finite()).then_some(s)
}

fn quasi(plant: &Plant, k: f64) -> QuasiPoly {
    QuasiPoly::closed_loop(plant.den(), plant.num(), k, plant.delay())
}

/// Continues a root from gain `k0` to `k1` in `steps` Newton-corrected steps.
fn continue_root(plant: &Plant, s: Complex64, k0: f64, k1: f64, steps: usize) -> Option<Complex64> {
    let mut z = s;
    let mut prev: Option<(Complex64, f64)> = None;
    let mut k = k0;
    for i in 1..=steps {
        let kn = k0 + (k1 - k0) * i as f64 / steps as f64;
        // Secant predictor in k.
        let guess = match prev {
            Some((zp, kp)) if kp != k => z + (z - zp) * ((kn - k) / (k - kp)),
            _ => z,
        };
        let zn = newton(&quasi(plant, kn), guess).or_else(|| newton(&quasi(plant, kn), z))?;
        prev = Some((z, k));
        z = zn;
        k = kn;
    }
    Some(z)
}

/// The root locus of `D(s) + k·N(s)e^(−τs)` over `[k_min, k_max]` (module docs).
///
/// # Errors
/// [`Error::InvalidParameter`] unless `k_min < k_max` are finite, `points ≥ 2` and
/// `count ≥ 1` (and at most 10⁵ gains); errors of [`closed_loop_roots`] and
/// [`stabilizing_gains`].
///
/// # Example
/// ```
/// use delaystab::{lti::Plant, stability::locus::{root_locus, LocusOptions}};
/// // 1/(s − 1)e^(−0.5 s): stable for 1 < k < 2.54…; the locus crosses the axis at both ends.
/// let p = Plant::first_order(1.0, 1.0, 0.5)?;
/// let l = root_locus(&p, &LocusOptions { k_min: 0.0, k_max: 3.0, points: 31, count: 4 })?;
/// assert!(l.crossings.iter().filter(|c| c.boundary).count() == 2);
/// # Ok::<(), delaystab::Error>(())
/// ```
pub fn root_locus(plant: &Plant, opts: &LocusOptions) -> Result<RootLocus> {
    let LocusOptions {
        k_min,
        k_max,
        points,
        count,
    } = *opts;
    if !(k_min.is_finite() && k_max.is_finite() && k_min < k_max) {
        return Err(Error::invalid(
            Param::LocusGainRange,
            format!("need finite k-min < k-max, got {k_min}, {k_max}"),
        ));
    }
    if !(2..=MAX_LOCUS_GAINS).contains(&points) {
        return Err(Error::invalid(
            Param::LocusPoints,
            format!("need 2 to {MAX_LOCUS_GAINS} gains, got {points}"),
        ));
    }
    if count == 0 {
        return Err(Error::invalid(Param::LocusCount, "must be at least 1"));
    }
    let set = stabilizing_gains(plant)?;
    let ends: Vec<f64> = set
        .intervals
        .iter()
        .flat_map(|i| [i.lo, i.hi])
        .flatten()
        .collect();
    let crossings: Vec<AxisCrossing> = set
        .crossings
        .iter()
        .filter(|c| c.gain >= k_min && c.gain <= k_max)
        .map(|c| AxisCrossing {
            k: c.gain,
            omega: c.omega,
            rhp_change: c.roots_moved,
            boundary: ends
                .iter()
                .any(|&e| (e - c.gain).abs() <= 1e-12 * (1.0 + e.abs())),
        })
        .collect();
    let mut ks: Vec<f64> = (0..points)
        .map(|i| k_min + (k_max - k_min) * i as f64 / (points - 1) as f64)
        .chain(crossings.iter().map(|c| c.k))
        .collect();
    ks.sort_by(f64::total_cmp);
    ks.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * (1.0 + b.abs()));
    let ropts = RootsOptions { count, nodes: None };
    let mut samples = Vec::with_capacity(ks.len());
    for &k in &ks {
        let r = closed_loop_roots(plant, k, &ropts)?;
        samples.push(LocusSample {
            k,
            roots: r.roots.iter().map(|c| Root(c.s)).collect(),
            spectral_abscissa: r.spectral_abscissa,
        });
    }
    let branches = link(plant, &samples);
    let stabilizing_gains = set
        .intervals
        .iter()
        .map(|i| Range {
            lo: i.lo.unwrap_or(f64::NEG_INFINITY),
            hi: i.hi.unwrap_or(f64::INFINITY),
        })
        .collect();
    Ok(RootLocus {
        delay: plant.delay(),
        samples,
        branches,
        crossings,
        stabilizing_gains,
    })
}

/// Links the samples into branches by continuation (module docs).
fn link(plant: &Plant, samples: &[LocusSample]) -> Vec<LocusBranch> {
    let mut done: Vec<LocusBranch> = Vec::new();
    let mut open: Vec<LocusBranch> = Vec::new();
    let close = |a: Complex64, b: Complex64| (a - b).norm() <= 1e-6 * (1.0 + b.norm());
    for (i, smp) in samples.iter().enumerate() {
        let mut taken = vec![false; smp.roots.len()];
        let mut still = Vec::new();
        for mut br in open.drain(..) {
            let (s, k0) = (
                br.roots.last().expect("branch").0,
                *br.k.last().expect("branch"),
            );
            let pred = match (br.roots.len(), i) {
                (n, _) if n >= 2 => {
                    let (sp, kp) = (br.roots[n - 2].0, br.k[n - 2]);
                    s + (s - sp) * ((smp.k - k0) / (k0 - kp))
                }
                _ => s,
            };
            let target = newton(&quasi(plant, smp.k), pred)
                .or_else(|| continue_root(plant, s, k0, smp.k, 8));
            let hit = target.and_then(|t| {
                (0..smp.roots.len()).find(|&j| !taken[j] && close(smp.roots[j].0, t))
            });
            match hit {
                Some(j) => {
                    taken[j] = true;
                    br.k.push(smp.k);
                    br.roots.push(smp.roots[j]);
                    still.push(br);
                }
                None => done.push(br),
            }
        }
        for (j, r) in smp.roots.iter().enumerate() {
            if !taken[j] {
                still.push(LocusBranch {
                    k: vec![smp.k],
                    roots: vec![*r],
                });
            }
        }
        open = still;
    }
    done.extend(open);
    done
}

impl RootLocus {
    /// The roots of the branches alive at the grid gain nearest to `k`, continued to `k` by
    /// Newton steps in k (module docs), by decreasing real part.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a non-finite `k`; [`Error::NoConvergence`] when a
    /// continuation step does not converge.
    pub fn roots_at(&self, plant: &Plant, k: f64) -> Result<Vec<Complex64>> {
        if !k.is_finite() {
            return Err(Error::invalid(
                Param::Gain,
                format!("must be finite, got {k}"),
            ));
        }
        let nearest = self
            .samples
            .iter()
            .min_by(|a, b| (a.k - k).abs().total_cmp(&(b.k - k).abs()))
            .ok_or_else(|| Error::invalid(Param::Locus, "has no samples"))?;
        let mut out = Vec::with_capacity(nearest.roots.len());
        for r in &nearest.roots {
            let z = continue_root(plant, r.0, nearest.k, k, 16).ok_or_else(|| {
                Error::NoConvergence {
                    method: "root-locus continuation",
                    detail: format!("the root {} from k = {} to {k}", r.0, nearest.k),
                }
            })?;
            out.push(z);
        }
        out.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
        Ok(out)
    }
}
