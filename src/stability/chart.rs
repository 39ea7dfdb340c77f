//! The stability chart of the static loop `u = r − k·y` on `G(s)e^(−τs)` in the (τ, k) plane:
//! the delay varies, `G = N/D` is fixed.
//!
//! # D-subdivision curves
//! The characteristic function `D(s) + k N(s) e^(−τs)` has a root at `s = jω`, `ω > 0`, iff
//! `k = −e^(jωτ)/G(jω)` is real. With `φ(ω)` a **continuous** argument of `−1/G(jω)`, this is
//! `φ(ω) + ωτ = nπ` for an integer `n`, i.e. the branch
//!
//! `τ_n(ω) = (nπ − φ(ω))/ω,   k_n(ω) = (−1)ⁿ/|G(jω)|`,
//!
//! kept where `τ_n(ω) ≥ 0`. `φ` is the sum of per-root phases
//! `arg(jω − q) = atan((ω − b)/(−σ))` (`q = σ + jb` in the left half-plane) or
//! `π − atan((ω − b)/σ)` (right half-plane), so it has no 2π jumps; roots on the imaginary axis
//! split the frequency axis. The root `s = 0` gives the horizontal line `k = −1/G(0)` for every
//! τ ([`d_subdivision_curves`]); the branch with `nπ = φ(0)` ends on it at
//! `τ = −φ′(0)` (for the first-order plant α/(s − a): `τ = 1/a`, Lemma 1).
//!
//! Which branches meet the window: `φ` lies in a known band `[Φ₋, Φ₊]` (each root contributes
//! an interval of width π), so `τ_n(ω) > τ_max` for `ω < (nπ − Φ₊)/τ_max`; and
//! `1/|G(jω)| ≥ Π(ω − |p|)/(|c| Π(ω + |z|))` increases beyond the largest root modulus, which
//! gives a frequency `ω_K` past which `|k| > max |k|` of the window. Only the finitely many `n`
//! with `(nπ − Φ₊)/τ_max < ω_K` can enter the window. Each branch is sampled on a logarithmic
//! grid refined by bisection until consecutive points are closer than
//! [`ChartOptions::resolution`] of the window (in window-normalised coordinates), then clipped
//! to the window (Liang–Barsky).
//!
//! # Stable region
//! For each τ column centre, the exact stabilising gain set
//! [`stabilizing_gains`](crate::stability::gains::stabilizing_gains) (D-subdivision in k at
//! fixed τ, [`crate::stability::gains`]) is computed once; a cell is stable iff its centre gain
//! lies in a stabilising interval. Columns run in parallel (rayon). The two computations are
//! independent: the curves come from the parametric formula above, the intervals from the
//! certified crossing search of the gain module, so the interval ends must lie on the curves
//! (tested).
//!
//! ## References
//! - Yu. I. Neimark, *D-subdivisions and spaces of quasi-polynomials*, Prikl. Mat. Mekh. 13
//!   (1949) 349–380.
//! - T. Insperger, G. Stépán, *Semi-Discretization for Time-Delay Systems*, Springer, 2011,
//!   §1.2 (stability charts in parameter planes by the D-subdivision method).
//! - W. Michiels, S.-I. Niculescu, *Stability, Control, and Computation for Time-Delay
//!   Systems*, 2nd ed., SIAM, 2014, Ch. 4 (stability crossing curves).
//! - Y.-D. Liang, B. A. Barsky, *A new concept and method for line clipping*, ACM Trans.
//!   Graphics 3 (1984) 1–22.

use crate::error::Param;
use crate::error::{Error, Result};
use crate::lti::Plant;
use crate::lti::phase::PlantPhase;
use crate::stability::gains::{GainInterval, GainOptions, stabilizing_gains_with};
use crate::stability::paper::PaperCondition;
use num_complex::Complex64;
use rayon::prelude::*;
use std::f64::consts::PI;

/// The window and resolution of a stability chart.

/// Most cells along each side of a stability chart's raster (the chart evaluates the
/// spectral abscissa per cell row); more is refused as an input error naming this limit.
pub const MAX_RASTER_SIDE: usize = 10_000;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChartOptions {
    /// Delay range `(τ_min, τ_max)`, `0 ≤ τ_min < τ_max`.
    pub tau_range: (f64, f64),
    /// Gain range `(k_min, k_max)`, `k_min < k_max`.
    pub k_range: (f64, f64),
    /// Raster columns (along τ), ≥ 1.
    pub nx: usize,
    /// Raster rows (along k), ≥ 1.
    pub ny: usize,
    /// Run the spectral confirmation of every column's gain set (about 40× slower than the
    /// D-subdivision alone, ~0.3 s for 200 columns of the paper's plant; see
    /// [`crate::stability::gains::GainSet::confirmed`]).
    pub confirm: bool,
    /// Largest distance between consecutive curve points, as a fraction of the window
    /// (both axes normalised to 1). Default `0.002`.
    pub resolution: f64,
}

impl ChartOptions {
    /// A window with a 200 × 200 raster, spectral confirmation on, resolution 0.002.
    pub fn new(tau_range: (f64, f64), k_range: (f64, f64)) -> ChartOptions {
        ChartOptions {
            tau_range,
            k_range,
            nx: 200,
            ny: 200,
            confirm: true,
            resolution: 0.002,
        }
    }

    /// The same options without the spectral confirmation.
    pub fn unconfirmed(mut self) -> ChartOptions {
        self.confirm = false;
        self
    }

    /// The same options with an `nx × ny` raster.
    pub fn raster(mut self, nx: usize, ny: usize) -> ChartOptions {
        self.nx = nx;
        self.ny = ny;
        self
    }

    /// The ranges against the plant's scale: `τ_max·(1 + ρ)` at most
    /// [`crate::stability::gains::MAX_DELAY_SCALE`], both gain ends inside the loop-gain
    /// limits ([`Plant::check_loop_gain`]).
    fn check_scale(&self, plant: &Plant) -> Result<()> {
        let rho = plant
            .poles()?
            .iter()
            .chain(plant.zeros()?.iter())
            .map(|p| p.norm())
            .fold(0.0, f64::max);
        let t1 = self.tau_range.1;
        let max = crate::stability::gains::MAX_DELAY_SCALE;
        if t1 * (1.0 + rho) > max {
            return Err(Error::invalid(
                Param::ChartDelayRange,
                format!(
                    "τ_max = {t1:e} is beyond the limit τ·(1 + |p|max) ≤ 1e6 \
                     (for this plant τ_max ≤ {:.3e})",
                    max / (1.0 + rho)
                ),
            ));
        }
        for k in [self.k_range.0, self.k_range.1] {
            plant.check_loop_gain(k).map_err(|e| match e {
                Error::InvalidParameter { reason, .. } => {
                    Error::invalid(Param::ChartGainRange, reason)
                }
                e => e,
            })?;
        }
        Ok(())
    }

    fn validate(&self) -> Result<()> {
        let (t0, t1) = self.tau_range;
        if !(t0.is_finite() && t1.is_finite() && t0 >= 0.0 && t1 > t0) {
            return Err(Error::invalid(
                Param::ChartDelayRange,
                format!("need 0 ≤ τ_min < τ_max (finite), got ({t0}, {t1})"),
            ));
        }
        let (k0, k1) = self.k_range;
        if !(k0.is_finite() && k1.is_finite() && k1 > k0) {
            return Err(Error::invalid(
                Param::ChartGainRange,
                format!("need k-min < k-max (finite), got ({k0}, {k1})"),
            ));
        }
        if self.nx == 0 || self.ny == 0 || self.nx > MAX_RASTER_SIDE || self.ny > MAX_RASTER_SIDE {
            return Err(Error::invalid(
                Param::ChartGrid,
                format!(
                    "raster size must be 1..={MAX_RASTER_SIDE} each, got {} × {}",
                    self.nx, self.ny
                ),
            ));
        }
        if !(self.resolution.is_finite() && self.resolution >= 1e-6 && self.resolution <= 0.5) {
            return Err(Error::invalid(
                Param::ChartResolution,
                format!("must lie in [1e-6, 0.5], got {}", self.resolution),
            ));
        }
        Ok(())
    }
}

/// Corollary 1's gain interval at the plant's nominal delay, for drawing on the chart.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Corollary1Mark {
    /// The nominal delay τ at which the interval is drawn.
    pub tau: f64,
    /// Lower end (ascending order, α scaling included: ERRATA 2).
    pub k1: f64,
    /// Upper end.
    pub k2: f64,
}

/// One τ column of the raster: the exact stabilising intervals at its centre.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ChartColumn {
    /// The delay at which the gain set was computed: the column centre, or a delay 10⁻⁷
    /// (relative) away when the centre is degenerate for the gain-set computation.
    pub tau: f64,
    /// The stabilising gain intervals at `tau` (ascending).
    pub intervals: Vec<GainInterval>,
    /// The spectral confirmation agreed (`None` when not run).
    pub confirmed: Option<bool>,
}

/// The data of a (τ, k) stability chart (draw it with
/// [`crate::report::figures::stability_chart_figure`]).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct StabilityChartData {
    /// Delay range of the window.
    pub tau_range: (f64, f64),
    /// Gain range of the window.
    pub k_range: (f64, f64),
    /// D-subdivision curves clipped to the window, each a polyline of `(τ, k)` points.
    pub boundaries: Vec<Vec<(f64, f64)>>,
    /// Row-major stable flags: cell `(i, j)` (τ column `i`, k row `j`) is `stable[j·nx + i]`,
    /// evaluated at the cell centre.
    pub stable: Vec<bool>,
    /// Columns (along τ).
    pub nx: usize,
    /// Rows (along k).
    pub ny: usize,
    /// The paper's delay bound for the plant's class: Lemma 1's `1/a` or Lemma 2's
    /// `τ* = 1/a − 2ζ/ω_n` (`None` outside the paper's classes).
    pub paper_tau_bound: Option<f64>,
    /// Corollary 1's (or Lemma 1's) interval at the plant's own delay, when it exists.
    pub corollary1: Option<Corollary1Mark>,
    /// The gain sets behind the raster, one per column.
    pub columns: Vec<ChartColumn>,
}

impl StabilityChartData {
    /// The stable flag of cell `(i, j)`.
    pub fn is_stable(&self, i: usize, j: usize) -> bool {
        i < self.nx && j < self.ny && self.stable[j * self.nx + i]
    }

    /// Centre delay of column `i`.
    pub fn tau_at(&self, i: usize) -> f64 {
        let (t0, t1) = self.tau_range;
        t0 + (i as f64 + 0.5) * (t1 - t0) / self.nx as f64
    }

    /// Centre gain of row `j`.
    pub fn k_at(&self, j: usize) -> f64 {
        let (k0, k1) = self.k_range;
        k0 + (j as f64 + 0.5) * (k1 - k0) / self.ny as f64
    }
}

/// A point of branch `n` of the D-subdivision curve at frequency `ω > 0`: the delay and gain
/// for which `s = jω` is a characteristic root, `τ = (nπ − φ(ω))/ω`, `k = (−1)ⁿ/|G(jω)|`
/// (module docs). `τ` may be negative (no physical delay) for some `n`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BranchPoint {
    /// Frequency ω.
    pub omega: f64,
    /// Delay τ.
    pub tau: f64,
    /// Gain k.
    pub k: f64,
}

/// The continuous phase `φ(ω) = arg(−1/G(jω)) = π − arg G(jω)` of the module docs (from the
/// crate's one unwrapped phase, [`PlantPhase`]).
#[derive(Debug, Clone)]
struct Phase {
    /// `arg G(jω)`, unwrapped.
    g: PlantPhase,
    /// Multiple of 2π subtracted so that `φ(0⁺) ∈ (−π, π]` (branch numbering).
    shift: f64,
    /// Axis roots `(b, sign)`: +1 for poles, −1 for zeros (φ = arg(−D/N)).
    axis: Vec<(f64, f64)>,
    /// Largest root modulus.
    rmax: f64,
    /// Band `[Φ₋, Φ₊]` containing φ.
    band: (f64, f64),
}

impl Phase {
    fn of(plant: &Plant) -> Result<Phase> {
        let g = PlantPhase::of(plant)?;
        let rmax = plant
            .poles()?
            .iter()
            .chain(plant.zeros()?.iter())
            .map(|q| q.norm())
            .fold(0.0, f64::max);
        let lead = PI - g.lead;
        let mut band = (lead, lead);
        // Per-root range of arg(jω − q) over ω > 0 (intervals of width π); sign +1 for poles.
        let off = g.roots.iter().map(|&(re, _, sg)| {
            (
                if re < 0.0 {
                    (-PI / 2.0, PI / 2.0)
                } else {
                    (PI / 2.0, 1.5 * PI)
                },
                -sg,
            )
        });
        let on = g.axis.iter().map(|&(_, sg)| ((-PI / 2.0, PI / 2.0), -sg));
        for ((lo, hi), sg) in off.chain(on) {
            if sg > 0.0 {
                band.0 += lo;
                band.1 += hi;
            } else {
                band.0 -= hi;
                band.1 -= lo;
            }
        }
        let axis = g.axis.iter().map(|&(b, sg)| (b, -sg)).collect();
        let mut ph = Phase {
            g,
            shift: 0.0,
            axis,
            rmax,
            band,
        };
        let phi0 = ph.phi(f64::MIN_POSITIVE);
        let shift = 2.0 * PI * ((phi0 + PI) / (2.0 * PI)).ceil() - 2.0 * PI;
        ph.shift = shift;
        ph.band = (ph.band.0 - shift, ph.band.1 - shift);
        Ok(ph)
    }

    /// φ(ω) on an interval free of axis roots (the axis terms are constant there).
    fn phi(&self, w: f64) -> f64 {
        PI - self.shift - self.g.rational(w)
    }

    /// φ′(ω) (off the axis roots).
    fn dphi(&self, w: f64) -> f64 {
        -self.g.rational_derivative(w)
    }
}

/// The point of branch `n` at frequency `omega` (see [`BranchPoint`]).
///
/// # Errors
/// [`Error::InvalidParameter`] unless `omega > 0` is finite; numerical failure of the root
/// finder for the plant's poles and zeros.
///
/// # Example
/// ```
/// use delaystab::{lti::Plant, stability::chart::branch_point};
/// // α/(s − a): τ = arctan(ω/a)/ω, k = √(a² + ω²)/α on branch 0.
/// let p = branch_point(&Plant::first_order(2.0, 1.0, 0.0).unwrap(), 0, 1.0).unwrap();
/// assert!((p.tau - std::f64::consts::FRAC_PI_4).abs() < 1e-12);
/// assert!((p.k - 2f64.sqrt() / 2.0).abs() < 1e-12);
/// ```
pub fn branch_point(plant: &Plant, n: i64, omega: f64) -> Result<BranchPoint> {
    if !(omega.is_finite() && omega > 0.0) {
        return Err(Error::invalid(
            Param::ChartFrequency,
            format!("must be finite and > 0, got {omega}"),
        ));
    }
    let ph = Phase::of(plant)?;
    Ok(point(plant, &ph, n, omega))
}

fn point(plant: &Plant, ph: &Phase, n: i64, w: f64) -> BranchPoint {
    let g = plant.g(Complex64::new(0.0, w)).norm();
    let sign = if n.rem_euclid(2) == 0 { 1.0 } else { -1.0 };
    BranchPoint {
        omega: w,
        tau: (n as f64 * PI - ph.phi(w)) / w,
        k: sign / g,
    }
}

/// The D-subdivision curves of the (τ, k) plane clipped to the window
/// `tau_range × k_range`: every branch `τ_n(ω), k_n(ω)` (module docs), the line
/// `k = −1/G(0)` (root at `s = 0`), and `k = 0` when `D` has roots on the imaginary axis.
/// The plant's own delay is ignored.
///
/// # Errors
/// [`Error::InvalidParameter`] for an invalid window or resolution (see [`ChartOptions`]);
/// numerical failure of the pole/zero computation.
///
/// # Example
/// ```
/// use delaystab::{lti::Plant, stability::chart::{d_subdivision_curves, ChartOptions}};
/// let p = Plant::first_order(1.0, 1.0, 0.0).unwrap();
/// let curves = d_subdivision_curves(&p, &ChartOptions::new((0.0, 1.5), (0.0, 5.0))).unwrap();
/// // The line k = 1 (root at 0) and branch 0, which ends on it at τ = 1/a = 1.
/// assert!(curves.iter().any(|c| c.iter().all(|p| (p.1 - 1.0).abs() < 1e-12)));
/// ```
pub fn d_subdivision_curves(plant: &Plant, opts: &ChartOptions) -> Result<Vec<Vec<(f64, f64)>>> {
    opts.validate()?;
    opts.check_scale(plant)?;
    if plant.order() == 0 || plant.num().is_zero() {
        return Err(Error::invalid(
            Param::Plant,
            "needs a nonzero numerator and a denominator of degree ≥ 1",
        ));
    }
    let ph = Phase::of(plant)?;
    let (t0, t1) = opts.tau_range;
    let (k0, k1) = opts.k_range;
    let win = Window {
        t0,
        t1,
        k0,
        k1,
        h: opts.resolution,
    };
    let mut out = Vec::new();

    // The root s = 0: k = −1/G(0) = −D(0)/N(0), for every τ.
    let (d0, n0) = (plant.den().coeff(0), plant.num().coeff(0));
    if n0 != 0.0 {
        let kz = -d0 / n0;
        if kz >= k0 && kz <= k1 {
            out.push(vec![(t0, kz), (t1, kz)]);
        }
    }
    // Axis poles jb (b ≠ 0) are roots at k = 0 for every τ.
    if d0 != 0.0 && ph.axis.iter().any(|&(b, sg)| sg > 0.0 && b != 0.0) && k0 <= 0.0 && k1 >= 0.0 {
        out.push(vec![(t0, 0.0), (t1, 0.0)]);
    }

    let kmax = k0.abs().max(k1.abs());
    let w_k = gain_frequency(plant, ph.rmax, kmax);
    let w_tiny = 1e-7 * if ph.rmax > 0.0 { ph.rmax } else { 1.0 };
    // Frequency cuts at axis roots with b > 0.
    let mut cuts: Vec<f64> = ph.axis.iter().map(|a| a.0).filter(|&b| b > 0.0).collect();
    cuts.sort_by(f64::total_cmp);
    let n_min = (ph.band.0 / PI).floor() as i64;
    let n_max = ((w_k * t1 + ph.band.1) / PI).ceil() as i64;
    if n_max - n_min > 2000 {
        return Err(Error::invalid(
            Param::ChartWindow,
            format!(
                "{} curve branches would cross it; narrow τ or k",
                n_max - n_min
            ),
        ));
    }
    let phi0 = ph.phi(f64::MIN_POSITIVE);
    for n in n_min..=n_max {
        let w_lo = ((n as f64 * PI - ph.band.1) / t1).max(w_tiny);
        if w_lo >= w_k {
            continue;
        }
        // The branch that ends at ω = 0 on the line k = −1/G(0): τ(0) = −φ′(0).
        let ends_at_zero =
            n0 != 0.0 && d0 != 0.0 && ph.axis.is_empty() && (n as f64 * PI - phi0).abs() < 1e-9;
        let mut bounds = vec![w_lo];
        bounds.extend(cuts.iter().copied().filter(|&c| c > w_lo && c < w_k));
        bounds.push(w_k);
        for (si, seg) in bounds.windows(2).enumerate() {
            let (a, b) = (seg[0], seg[1]);
            // Stay off the axis roots by a relative hair.
            let a = if si > 0 { a * (1.0 + 1e-9) } else { a };
            let b = if si + 2 < bounds.len() {
                b * (1.0 - 1e-9)
            } else {
                b
            };
            if b <= a {
                continue;
            }
            let mut pts = sample_branch(plant, &ph, n, a, b, &win);
            if si == 0 && ends_at_zero && w_lo <= w_tiny {
                let kz = -d0 / n0;
                pts.insert(0, (-ph.dphi(0.0), kz));
            }
            out.extend(win.clip(&pts));
        }
    }
    Ok(out)
}

/// A frequency beyond which `1/|G(jω)| > kmax` (module docs): `ω ≥ r_max` with the lower bound
/// `Π(ω − |p|)/(|c| Π(ω + |z|))` above `kmax`, found by doubling.
fn gain_frequency(plant: &Plant, rmax: f64, kmax: f64) -> f64 {
    let (den, num) = (plant.den(), plant.num());
    let c = num.leading().abs();
    let (n, m) = (den.degree() as i32, num.degree() as i32);
    // |D(jω)| ≥ (ω − r)^n, |N(jω)| ≤ |c|(ω + r)^m with r the largest root modulus.
    let bound = |w: f64| (w - rmax).powi(n) / (c * (w + rmax).powi(m));
    let mut w = 2.0 * rmax + 1e-3;
    for _ in 0..2000 {
        if bound(w) > kmax * 1.5 {
            break;
        }
        w *= 1.5;
    }
    w
}

/// The chart window in data coordinates and the normalised resolution.
struct Window {
    t0: f64,
    t1: f64,
    k0: f64,
    k1: f64,
    h: f64,
}

impl Window {
    fn norm(&self, p: (f64, f64)) -> (f64, f64) {
        (
            (p.0 - self.t0) / (self.t1 - self.t0),
            (p.1 - self.k0) / (self.k1 - self.k0),
        )
    }

    /// The segment's bounding box meets the window enlarged by `h`.
    fn near(&self, a: (f64, f64), b: (f64, f64)) -> bool {
        let (a, b) = (self.norm(a), self.norm(b));
        let m = self.h;
        a.0.min(b.0) <= 1.0 + m
            && a.0.max(b.0) >= -m
            && a.1.min(b.1) <= 1.0 + m
            && a.1.max(b.1) >= -m
    }

    fn dist(&self, a: (f64, f64), b: (f64, f64)) -> f64 {
        let (a, b) = (self.norm(a), self.norm(b));
        (a.0 - b.0).hypot(a.1 - b.1)
    }

    /// Liang–Barsky clipping of a polyline: the pieces inside the window.
    fn clip(&self, pts: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
        let mut pieces = Vec::new();
        let mut cur: Vec<(f64, f64)> = Vec::new();
        for w in pts.windows(2) {
            let (a, b) = (w[0], w[1]);
            let Some((u0, u1)) = self.clip_segment(a, b) else {
                if cur.len() >= 2 {
                    pieces.push(std::mem::take(&mut cur));
                }
                cur.clear();
                continue;
            };
            let at = |u: f64| (a.0 + u * (b.0 - a.0), a.1 + u * (b.1 - a.1));
            let (p, q) = (at(u0), at(u1));
            if cur.is_empty() || u0 > 0.0 {
                if cur.len() >= 2 {
                    pieces.push(std::mem::take(&mut cur));
                }
                cur.clear();
                cur.push(p);
            }
            cur.push(q);
            if u1 < 1.0 {
                if cur.len() >= 2 {
                    pieces.push(std::mem::take(&mut cur));
                }
                cur.clear();
            }
        }
        if cur.len() >= 2 {
            pieces.push(cur);
        }
        pieces
    }

    fn clip_segment(&self, a: (f64, f64), b: (f64, f64)) -> Option<(f64, f64)> {
        if !(a.0.is_finite() && a.1.is_finite() && b.0.is_finite() && b.1.is_finite()) {
            return None;
        }
        crate::num::clip_segment(a, b, (self.t0, self.t1), (self.k0, self.k1))
    }
}

/// Branch `n` sampled on `[a, b]`: a logarithmic grid, bisected (geometric midpoints) where
/// consecutive points near the window are farther apart than the resolution.
fn sample_branch(
    plant: &Plant,
    ph: &Phase,
    n: i64,
    a: f64,
    b: f64,
    win: &Window,
) -> Vec<(f64, f64)> {
    const GRID: usize = 256;
    const DEPTH: u32 = 24;
    const MAX_POINTS: usize = 200_000;
    let p = |w: f64| {
        let q = point(plant, ph, n, w);
        (q.tau, q.k)
    };
    let (la, lb) = (a.ln(), b.ln());
    let ws: Vec<f64> = (0..GRID)
        .map(|i| {
            if i + 1 == GRID {
                b
            } else {
                (la + (lb - la) * i as f64 / (GRID - 1) as f64).exp()
            }
        })
        .collect();
    let mut out = vec![p(ws[0])];
    for w in ws.windows(2) {
        // Depth-first bisection keeps the points in frequency order.
        let mut stack = vec![(w[0], w[1], out[out.len() - 1], p(w[1]), 0u32)];
        while let Some((wa, wb, pa, pb, d)) = stack.pop() {
            if d < DEPTH && out.len() < MAX_POINTS && win.near(pa, pb) && win.dist(pa, pb) > win.h {
                let wm = (wa * wb).sqrt();
                let pm = p(wm);
                stack.push((wm, wb, pm, pb, d + 1));
                stack.push((wa, wm, pa, pm, d + 1));
            } else {
                out.push(pb);
            }
        }
    }
    out
}

/// The (τ, k) stability chart of `plant` (its own delay ignored): D-subdivision curves, the
/// stable raster from one exact gain set per τ column, the paper's delay bound and
/// Corollary 1's interval at the plant's delay.
///
/// # Errors
/// [`Error::InvalidParameter`] for an invalid window (see [`ChartOptions`]) or a plant without
/// dynamics; errors of [`crate::stability::gains::stabilizing_gains`] for a column.
///
/// # Example
/// ```
/// use delaystab::{lti::Plant, stability::chart::{stability_chart_data, ChartOptions}};
/// // α/(s − a): stable iff a/α < k < √(a² + ω²)/α with ωτ = arctan(ω/a), τ < 1/a.
/// let p = Plant::first_order(1.0, 1.0, 0.3).unwrap();
/// let d = stability_chart_data(&p, &ChartOptions::new((0.0, 1.5), (0.0, 4.0)).raster(6, 8)).unwrap();
/// assert_eq!(d.paper_tau_bound, Some(1.0));
/// assert!(d.is_stable(0, 2)); // τ = 0.125, k = 1.25
/// assert!(!d.is_stable(5, 2)); // τ = 1.375 > 1/a
/// ```
pub fn stability_chart_data(plant: &Plant, opts: &ChartOptions) -> Result<StabilityChartData> {
    let boundaries = d_subdivision_curves(plant, opts)?;
    let (nx, ny) = (opts.nx, opts.ny);
    let (t0, t1) = opts.tau_range;
    let gopts = GainOptions {
        confirm: opts.confirm,
        ..GainOptions::default()
    };
    // The delay of the double root at s = 0 (τ = −φ′(0), the end of the branch on the
    // line k = −1/G(0)).
    let ph = Phase::of(plant)?;
    let (d0, n0) = (plant.den().coeff(0), plant.num().coeff(0));
    let tau_double = (d0 != 0.0 && n0 != 0.0 && ph.axis.is_empty()).then(|| -ph.dphi(0.0));
    let columns: Vec<ChartColumn> = (0..nx)
        .into_par_iter()
        .map(|i| {
            let center = t0 + (i as f64 + 0.5) * (t1 - t0) / nx as f64;
            // A degenerate crossing exactly at the center (e.g. a double root at s = 0 when
            // τ = τ*) can defeat the gain-set computation; a delay 10⁻⁷ (relative) away is
            // then used — still inside the cell.
            // The known one is where the branch ending at ω = 0 meets k = −1/G(0): avoid it
            // up front (the failing attempt is slow).
            let center = match tau_double {
                Some(td) if (center - td).abs() <= 1e-9 * td.abs().max(1e-300) => {
                    center * (1.0 + 1e-7)
                }
                _ => center,
            };
            let mut last = None;
            let mut found = None;
            for tau in [center, center * (1.0 + 1e-7), center * (1.0 - 1e-7)] {
                match stabilizing_gains_with(&plant.with_delay(tau)?, &gopts) {
                    Ok(set) => {
                        found = Some((tau, set));
                        break;
                    }
                    Err(e) => last = Some(e),
                }
            }
            let Some((tau, set)) = found else {
                return Err(last.unwrap_or_else(|| Error::NoConvergence {
                    method: "D-subdivision",
                    detail: format!("no gain set near τ = {center}"),
                }));
            };
            Ok(ChartColumn {
                tau,
                intervals: set.intervals,
                confirmed: opts.confirm.then_some(set.confirmed),
            })
        })
        .collect::<Result<_>>()?;
    let mut data = StabilityChartData {
        tau_range: opts.tau_range,
        k_range: opts.k_range,
        boundaries,
        stable: vec![false; nx * ny],
        nx,
        ny,
        paper_tau_bound: None,
        corollary1: None,
        columns,
    };
    for j in 0..ny {
        let k = data.k_at(j);
        for i in 0..nx {
            data.stable[j * nx + i] = data.columns[i].intervals.iter().any(|iv| iv.contains(k));
        }
    }
    let paper = PaperCondition::of(plant)?;
    data.paper_tau_bound = paper.tau_bound;
    data.corollary1 = paper
        .gain_interval
        .filter(|g| g[0].is_finite() && g[1].is_finite() && !paper.interval_empty)
        .map(|g| Corollary1Mark {
            tau: plant.delay(),
            k1: g[0],
            k2: g[1],
        });
    Ok(data)
}

/// A default chart window for `plant`: τ up to 1.6× the paper's bound (else 1.6/Σ Re p over
/// the unstable poles, else 10/max|p|), and k covering `−1/G(0)`, 0 and the finite ends of
/// the exact stabilising sets at τ_max/8 and τ_max/2, padded by 25 %.
///
/// # Errors
/// Errors of the gain-set computation.
pub fn default_window(plant: &Plant) -> Result<((f64, f64), (f64, f64))> {
    let paper = PaperCondition::of(plant)?;
    let poles = plant.poles()?;
    let unstable: f64 = poles.iter().filter(|p| p.re > 0.0).map(|p| p.re).sum();
    let rmax = poles.iter().map(|p| p.norm()).fold(0.0, f64::max);
    let tau_max = match paper.tau_bound.filter(|b| *b > 0.0) {
        Some(b) => 1.6 * b,
        None if unstable > 0.0 => 1.6 / unstable,
        None if rmax > 0.0 => 10.0 / rmax,
        None => 1.0,
    };
    let mut ks = vec![0.0];
    if let Some(g0) = plant.dc_gain().filter(|g| *g != 0.0) {
        ks.push(-1.0 / g0);
    }
    for f in [0.125, 0.5] {
        let set = stabilizing_gains_with(
            &plant.with_delay(f * tau_max)?,
            &GainOptions {
                confirm: false,
                ..GainOptions::default()
            },
        )?;
        for iv in &set.intervals {
            ks.extend(iv.lo);
            ks.extend(iv.hi);
        }
    }
    let lo = ks.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = ks.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let span = if hi > lo { hi - lo } else { lo.abs().max(1.0) };
    let lo = if lo < 0.0 { lo - 0.25 * span } else { lo };
    Ok(((0.0, tau_max), (lo, hi + 0.25 * span)))
}
