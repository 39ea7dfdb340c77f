//! Exact PID stabilising sets of `G(s)e^(−τs)` by D-subdivision: the regions of the (ki, kd)
//! plane at fixed kp, or of the (kp, ki) plane at fixed kd, each decided by its number of
//! right-half-plane (RHP) roots; and the exact range of kp for which some (ki, kd) stabilises.
//!
//! # Method
//! With `C(s) = kp + ki/s + kd·s/(1 + s·T_f)` (`T_f = kd/(N·kp)`, or 0 unfiltered) and the loop
//! transfer `H(s)` ([`PidLoop::h`]: `G e^(−τs)` alone, or the predictor–controller's closed loop
//! from its reference), the characteristic function, up to the fixed factors of the loop, is
//! `ψ(s) = s(1 + T_f s) + c(s)·H(s)`, `c(s) = kp·s(1 + T_f s) + ki(1 + T_f s) + kd·s²`.
//! It is affine in ki. A root lies on the imaginary axis at
//! - `s = 0` iff `ki = 0` (for `H(0)` finite and nonzero);
//! - `s = ±jω`, `ω > 0`, iff `kp + kd·ω²T_f/(1 + ω²T_f²) = −Re(1/H(jω))` and
//!   `ki = ω·Im(1/H(jω)) + kd·ω²/(1 + ω²T_f²)` (real and imaginary parts of `C(jω) = −1/H(jω)`).
//!
//! So for each value `p` of the other free gain (kd in the (ki, kd) plane, kp in the (kp, ki)
//! plane) the boundary values of ki are `0` and `ki(ω_j)` at the roots `ω_j` of the first
//! equation; unfiltered and at fixed kp, the `ω_j` do not depend on kd and every boundary is a
//! straight line `ki = ω_j²·kd + ω_j·Im(1/H(jω_j))` (Silva, Datta & Bhattacharyya 2005, ch. 7:
//! at fixed kp the stabilising (ki, kd) set is a union of convex polygons). The plane is cut
//! into vertical slabs in `p` at every point where the ordering of the boundary values can
//! change (line intersections; for curved boundaries a uniform subdivision refined by
//! bisection wherever the number of boundary values changes); inside a slab each cell lies
//! between two consecutive boundary values; only the boundaries within a band around the
//! window (a quarter of its height beyond each side) are cut and ordered, a boundary passing
//! through the band splits a slab too, and a decomposition beyond [`MAX_SCAN_POINTS`] is
//! refused. Counting: a root crossing the axis at `jω` as ki
//! increases moves with `ds/dki = −(1 + T_f s)H(s)/ψ'(s)`, so the RHP count changes by `±1`
//! (ω = 0) or `±2` (ω > 0) with the sign of `Re ds/dki`. The count is known at one **reference
//! point** (the spectral method, [`PidLoop::spectral_count`]), carried along each slab's
//! midline by the crossing directions, and from slab to slab through their shared edges (a
//! cell is connected to the cell with the same index in the next slab). Cells connected in
//! this way form a region (one polygon, clipped to the window). Every region whose count is 0
//! is confirmed by the spectral method at an interior point; a region is reported `stable`
//! only when the count is 0 and the spectral abscissa there is negative.
//!
//! A spectral check whose rightmost roots cannot be certified (e.g. a large high-frequency
//! loop gain `kd·N·G` puts roots far out) falls back to the argument principle alone on the
//! right half plane ([`PidLoop::spectral_verdict`]): it decides the count (and stability)
//! without the abscissa. A check that stays undecided never aborts the plane: another
//! reference point is tried, and what remains is counted in [`PidRegion::undecided`] and
//! flagged on its region ([`Region::undecided`]).
//!
//! Neutral loops (relative degree 1 with an unfiltered derivative) are refused with
//! [`Error::Design`]: the counting argument needs a retarded equation.
//!
//! Curved boundaries are drawn as chords between slab edges (the counts are exact; the
//! polygons are exact for straight boundaries and within the chord error otherwise); a
//! region crossed by a slab where the number of boundary values changes is reported as
//! adjacent polygons with the same count.
//!
//! ## References
//! - G. J. Silva, A. Datta, S. P. Bhattacharyya, *PID Controllers for Time-Delay Systems*,
//!   Birkhäuser, 2005 (ch. 7–8: stabilising (ki, kd) sets at fixed kp are convex polygons;
//!   the kp range by sweeping kp).
//! - Yu. I. Neimark, "D-subdivisions and spaces of quasi-polynomials", *Prikl. Mat. Mekh.* 13
//!   (1949) 349–380 (D-subdivision).
//! - N. Hohenbichler, "All stabilizing PID controllers for time delay systems", *Automatica*
//!   45 (2009) 2678–2684 (the (kp, ki) boundary curves at fixed kd).

mod geometry;
mod pid_loop;
mod scan;

pub use pid_loop::{MAX_FILTER_N, PidLoop, SpectralVerdict, Structure};
pub use scan::MAX_SCAN_POINTS;

use crate::error::{Error, Result};
use geometry::{clip_to_rect, polygon_area};
use scan::Scanner;

/// The plane of a PID set and the gain held fixed.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(tag = "plane", rename_all = "snake_case")]
pub enum Plane {
    /// The (ki, kd) plane at fixed kp (x = ki, y = kd).
    KiKd {
        /// The fixed proportional gain.
        kp: f64,
    },
    /// The (kp, ki) plane at fixed kd (x = kp, y = ki).
    KpKi {
        /// The fixed derivative gain.
        kd: f64,
    },
}

impl Plane {
    /// Axis names, x then y.
    pub fn axes(&self) -> [&'static str; 2] {
        match self {
            Plane::KiKd { .. } => ["ki", "kd"],
            Plane::KpKi { .. } => ["kp", "ki"],
        }
    }

    /// The fixed gain's name and value.
    pub fn fixed(&self) -> (&'static str, f64) {
        match *self {
            Plane::KiKd { kp } => ("kp", kp),
            Plane::KpKi { kd } => ("kd", kd),
        }
    }

    /// `(kp, ki, kd)` of the point `(x, y)` of this plane.
    pub fn gains(&self, x: f64, y: f64) -> (f64, f64, f64) {
        match *self {
            Plane::KiKd { kp } => (kp, x, y),
            Plane::KpKi { kd } => (x, y, kd),
        }
    }

    /// `(kp, kd)` at slab coordinate `p`.
    fn pk(&self, p: f64) -> (f64, f64) {
        match *self {
            Plane::KiKd { kp } => (kp, p),
            Plane::KpKi { kd } => (p, kd),
        }
    }

    /// Plane point of slab coordinates `(p, ki)`.
    fn xy(&self, p: f64, q: f64) -> [f64; 2] {
        match self {
            Plane::KiKd { .. } => [q, p],
            Plane::KpKi { .. } => [p, q],
        }
    }

    fn p_range(&self, w: &Window) -> (f64, f64) {
        match self {
            Plane::KiKd { .. } => w.y,
            Plane::KpKi { .. } => w.x,
        }
    }

    fn q_range(&self, w: &Window) -> (f64, f64) {
        match self {
            Plane::KiKd { .. } => w.x,
            Plane::KpKi { .. } => w.y,
        }
    }
}

/// A rectangle of the plane, `x = (lo, hi)`, `y = (lo, hi)` (JSON `{"x": {lo, hi}, "y": {lo,
/// hi}}`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Window {
    /// Range along the plane's x axis.
    #[serde(serialize_with = "crate::num::interval::serialize_pair")]
    pub x: (f64, f64),
    /// Range along the plane's y axis.
    #[serde(serialize_with = "crate::num::interval::serialize_pair")]
    pub y: (f64, f64),
}

impl Window {
    /// A validated window.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a non-finite or empty range.
    pub fn new(x: (f64, f64), y: (f64, f64)) -> Result<Window> {
        for (name, r) in [
            (crate::error::Param::PidRangeX, x),
            (crate::error::Param::PidRangeY, y),
        ] {
            if !(r.0.is_finite() && r.1.is_finite() && r.1 > r.0) {
                return Err(Error::invalid(
                    name,
                    format!("must be finite with low < high, got {}:{}", r.0, r.1),
                ));
            }
        }
        Ok(Window { x, y })
    }

    fn expanded(&self, f: f64) -> Window {
        let e = |r: (f64, f64)| {
            let d = (r.1 - r.0) * f;
            (r.0 - d, r.1 + d)
        };
        Window {
            x: e(self.x),
            y: e(self.y),
        }
    }
}

/// One region of the D-subdivision inside the window.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Region {
    /// Number of closed-loop roots with `Re s > 0` (D-subdivision count).
    pub rhp_roots: usize,
    /// Count 0 and confirmed by a negative spectral abscissa at `sample`.
    pub stable: bool,
    /// Closed polygon (first vertex not repeated) in the plane's coordinates, clipped to the
    /// window.
    pub boundary: Vec<[f64; 2]>,
    /// An interior point (where the spectral check ran).
    pub sample: [f64; 2],
    /// Spectral abscissa at `sample` (checked for every region with count 0; `null` when not
    /// computed, or when only the argument principle decided the point).
    pub spectral_abscissa: Option<f64>,
    /// A spectral check of this region could not be decided (its reference count, or the
    /// confirmation at `sample`): `stable` is false and the count unconfirmed (0 and
    /// meaningless when the reference count itself was undecided).
    pub undecided: bool,
}

/// The regions of a PID plane.
#[derive(Debug, Clone, PartialEq)]
pub struct PidRegion {
    /// The plane and fixed gain.
    pub plane: Plane,
    /// The window the regions are clipped to.
    pub window: Window,
    /// All regions, by increasing RHP count.
    pub regions: Vec<Region>,
    /// The exact kp range for which some (ki, kd) stabilises (computed on request).
    pub kp_range: Option<(f64, f64)>,
    /// Every count-0 region agreed with the spectral method and every reference count was
    /// consistent (no negative counts).
    pub confirmed: bool,
    /// Boundary frequencies were searched on `(0, omega_max]`.
    pub omega_max: f64,
    /// Spectral checks that could not be decided (neither the rightmost roots nor the
    /// argument-principle count certified): reference points, count changes across degenerate
    /// boundaries, confirmations. Nonzero makes `confirmed` false; the plane is still returned.
    pub undecided: usize,
}

impl PidRegion {
    /// True when some region is stable.
    pub fn stabilizable(&self) -> bool {
        self.regions.iter().any(|r| r.stable)
    }

    /// The region containing the plane point `(x, y)`, if any.
    pub fn region_at(&self, x: f64, y: f64) -> Option<&Region> {
        self.regions
            .iter()
            .find(|r| geometry::contains(&r.boundary, [x, y]))
    }
}

impl serde::Serialize for PidRegion {
    /// `{"plane": [x, y], "fixed": {name: value}, "kp_range": {lo, hi} | null, "window":
    /// {"x": {lo, hi}, "y": {lo, hi}}, "regions": [...], "undecided": n}` (the `pid-region
    /// --json` contract; a region's `boundary` and `sample` are points `[x, y]`).
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let (name, v) = self.plane.fixed();
        let mut fixed = serde_json::Map::new();
        fixed.insert(name.into(), serde_json::json!(v));
        let mut st = s.serialize_struct("PidRegion", 6)?;
        st.serialize_field("plane", &self.plane.axes())?;
        st.serialize_field("fixed", &fixed)?;
        st.serialize_field(
            "kp_range",
            &self.kp_range.map(crate::num::IntervalJson::from),
        )?;
        st.serialize_field("window", &self.window)?;
        st.serialize_field("regions", &self.regions)?;
        st.serialize_field("undecided", &self.undecided)?;
        st.end()
    }
}

/// Options of [`pid_region`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RegionOptions {
    /// The window; `None` = automatic (around the stable regions when there are any).
    pub window: Option<Window>,
    /// Also compute the exact kp range ([`kp_range`]).
    pub kp_range: bool,
    /// Number of uniform slabs for curved boundaries (refined where needed).
    pub slabs: usize,
}

impl Default for RegionOptions {
    fn default() -> Self {
        RegionOptions {
            window: None,
            kp_range: false,
            slabs: 160,
        }
    }
}

/// The regions of the D-subdivision of a PID plane, each with its RHP root count (module
/// docs).
///
/// # Errors
/// [`Error::Design`] for a neutral loop (relative degree 1, unfiltered derivative, kd ≠ 0 in
/// the plane); [`Error::InvalidParameter`] for non-finite gains, a derivative filter with
/// `kp ≤ 0`, a window whose decomposition exceeds [`MAX_SCAN_POINTS`];
/// [`Error::NoConvergence`] when no frequency bounds the boundary search. An
/// undecided spectral check is not an error ([`PidRegion::undecided`]).
///
/// # Example
/// ```
/// use delaystab::{design::pid_region::{pid_region, PidLoop, Plane, RegionOptions}, lti::Plant};
/// // 1/(s − 1)·e^(−0.2s) with PI control at kp = 2: stable for 0 < ki < ki_max.
/// let lp = PidLoop::alone(&Plant::first_order(1.0, 1.0, 0.2).unwrap()).unwrap();
/// let set = pid_region(&lp, Plane::KpKi { kd: 0.0 }, &RegionOptions::default()).unwrap();
/// assert!(set.stabilizable());
/// let r = set.region_at(2.0, 0.5).unwrap();
/// assert!(r.stable && r.rhp_roots == 0);
/// ```
pub fn pid_region(lp: &PidLoop, plane: Plane, opts: &RegionOptions) -> Result<PidRegion> {
    let (name, v) = plane.fixed();
    crate::error::finite(crate::error::pid_param(name), v)?;
    check_pid_gain(lp, name, v)?;
    if let Some(w) = opts.window {
        let [x, y] = plane.axes();
        for (axis, r) in [(x, w.x), (y, w.y)] {
            check_pid_gain(lp, axis, r.0)?;
            check_pid_gain(lp, axis, r.1)?;
        }
    }
    if lp.neutral_with_derivative() && !matches!(plane, Plane::KpKi { kd } if kd == 0.0) {
        return Err(PidLoop::neutral_error());
    }
    let window = match opts.window {
        Some(w) => w,
        None => auto_window(lp, plane, opts)?,
    };
    let mut set = regions_in(lp, plane, window, opts.slabs)?;
    if opts.kp_range {
        set.kp_range = kp_range(lp, plane)?;
    }
    Ok(set)
}

/// Checks one PID gain against the loop-gain limit [`crate::lti::MAX_LOOP_GAIN`], in the
/// plant's units: `|kp|·g`, `|ki|·g/ρ` and `|kd|·g·ρ` at most `MAX_LOOP_GAIN`, with `g` the
/// plant's gain scale ([`crate::lti::Plant::gain_scale`]) and ρ = max(1, its root modulus) —
/// the terms' gains at the plant's root scale. Beyond it the boundary search leaves double
/// precision: an input error naming the limit, not a numerical failure.
fn check_pid_gain(lp: &PidLoop, name: &str, v: f64) -> Result<()> {
    let p = lp.plant();
    let g = p.gain_scale()?;
    let rho = p
        .poles()?
        .iter()
        .chain(p.zeros()?.iter())
        .map(|z| z.norm())
        .fold(1.0, f64::max);
    let unit = match name {
        "ki" => g / rho,
        "kd" => g * rho,
        _ => g,
    };
    let limit = crate::lti::MAX_LOOP_GAIN / unit;
    if v.abs() > limit {
        return Err(Error::invalid(
            crate::error::pid_param(name),
            format!(
                "{v:e} is beyond the loop-gain limit 1e8 in the plant's units \
                 (for this plant |{name}| ≤ {limit:.3e})"
            ),
        ));
    }
    Ok(())
}

/// The exact range of kp for which some (ki, kd) stabilises (some ki with kd = 0 for a loop
/// where a derivative would make it neutral; some ki at the plane's kd in the (kp, ki) plane),
/// by D-subdivision in kp: the stabilisable kp form an interval found by scanning kp and
/// bisecting its ends (to about `10⁻⁵` relative: near an end the region is a sliver whose spectral checks sit next to a double root) (Silva, Datta & Bhattacharyya 2005, ch. 8, sweep
/// kp). `None` when no kp stabilises.
///
/// # Errors
/// As [`pid_region`].
pub fn kp_range(lp: &PidLoop, plane: Plane) -> Result<Option<(f64, f64)>> {
    let kd_fixed = match plane {
        Plane::KpKi { kd } => Some(kd),
        Plane::KiKd { .. } if lp.neutral_with_derivative() => Some(0.0),
        Plane::KiKd { .. } => None,
    };
    let test_exact = |kp: f64| -> Result<bool> {
        if kp <= 0.0 && lp.filter_n().is_some() && kd_fixed != Some(0.0) {
            return Ok(false);
        }
        let opts = RegionOptions {
            slabs: 60,
            ..RegionOptions::default()
        };
        let set = match kd_fixed {
            Some(kd) => line_set(lp, kp, kd)?,
            // The PI segment kd = 0 first: exact in 1-D, it also catches the corners where a
            // 2-D region shrinks below the polygon resolution onto the kd = 0 axis.
            None => {
                line_set(lp, kp, 0.0)? || {
                    let plane = Plane::KiKd { kp };
                    let w = Scanner::new(lp, plane)?.initial_window()?;
                    regions_in(lp, plane, w, opts.slabs)?.stabilizable()
                }
            }
        };
        Ok(set)
    };
    // A kp whose set cannot be certified (the spectral method fails) counts as not
    // stabilisable: conservative.
    let test = |kp: f64| -> Result<bool> {
        match test_exact(kp) {
            Err(Error::NoConvergence { .. } | Error::NotCertified { .. }) => Ok(false),
            r => r,
        }
    };
    let k0 = scan::kp_scale(lp)?;
    let n = 40;
    let (lo, hi) = (-1.5 * k0, 4.0 * k0);
    let grid: Vec<f64> = (0..=n)
        .map(|i| lo + (hi - lo) * i as f64 / n as f64)
        .collect();
    let mut flags = Vec::with_capacity(grid.len());
    for &k in &grid {
        flags.push(test(k)?);
    }
    let Some(first) = flags.iter().position(|&f| f) else {
        return Ok(None);
    };
    let last = flags.iter().rposition(|&f| f).unwrap_or(first);
    let bisect = |mut good: f64, mut bad: f64| -> Result<f64> {
        for _ in 0..60 {
            if (good - bad).abs() <= 1e-6 * k0 {
                break;
            }
            let m = 0.5 * (good + bad);
            if test(m)? {
                good = m;
            } else {
                bad = m;
            }
        }
        Ok(0.5 * (good + bad))
    };
    // Still stabilisable at an end of the scan: extend it (doubling, a few times).
    let extend = |mut good: f64, dir: f64| -> Result<(f64, Option<f64>)> {
        let mut step = hi - lo;
        for _ in 0..6 {
            let t = good + dir * step;
            if !test(t)? {
                return Ok((good, Some(t)));
            }
            good = t;
            step *= 2.0;
        }
        Ok((good, None))
    };
    let a = if first == 0 {
        match extend(grid[0], -1.0)? {
            (g, Some(b)) => bisect(g, b)?,
            (g, None) => g,
        }
    } else {
        bisect(grid[first], grid[first - 1])?
    };
    let b = if last == n {
        match extend(grid[n], 1.0)? {
            (g, Some(b)) => bisect(g, b)?,
            (g, None) => g,
        }
    } else {
        bisect(grid[last], grid[last + 1])?
    };
    Ok(Some((a, b)))
}

/// Some ki stabilises at `(kp, kd)`: the 1-D D-subdivision along ki, counted from the
/// spectral count in the cell just above ki = 0 (or the lowest cell when no boundary).
fn line_set(lp: &PidLoop, kp: f64, kd: f64) -> Result<bool> {
    let sc = Scanner::new(lp, Plane::KpKi { kd })?;
    // ki is searched within |ki| ≤ K = 5·k₀·ω_s (k₀, ω_s the loop's gain and frequency
    // scales): far beyond every stabilising ki of the loops tested.
    let k_max = 5.0 * scan::kp_scale(lp)? * lp.omega_scale();
    let wmax = sc.omega_max_for(kp.abs(), k_max, kd.abs())?;
    let br = sc.branches(kp, wmax)?;
    let qs: Vec<f64> = br.iter().map(|b| b.q).collect();
    let scale = qs.iter().fold(1e-9_f64, |a, q| a.max(q.abs()));
    // A point of cell j near its lower end (at most 1 % of K inside): small gains keep the
    // spectral method cheap and well conditioned.
    let d = 0.01 * k_max;
    let probe = |j: usize| -> f64 {
        match (j, qs.len()) {
            (_, 0) => 0.0,
            (0, _) => qs[0] - d.min(0.1 * scale),
            (j, l) if j == l => qs[l - 1] + d.min(0.1 * scale),
            (j, _) => qs[j - 1] + (0.5 * (qs[j] - qs[j - 1])).min(d),
        }
    };
    let r = qs.iter().position(|&q| q > 0.0).unwrap_or(qs.len());
    let (nr, _) = lp.spectral_count(kp, probe(r), kd)?;
    let mut counts = vec![0i64; qs.len() + 1];
    counts[r] = nr as i64;
    for j in r + 1..=qs.len() {
        counts[j] = counts[j - 1] + i64::from(br[j - 1].delta);
    }
    for j in (0..r).rev() {
        counts[j] = counts[j + 1] - i64::from(br[j].delta);
    }
    for (j, &c) in counts.iter().enumerate() {
        if c == 0 && probe(j).abs() <= k_max && lp.spectral_count(kp, probe(j), kd)?.1 < 0.0 {
            return Ok(true);
        }
    }
    Ok(false)
}

/// A trapezoid of a slab: `[pa, pb]`, bounds at both edges and at the midline.
struct Cell {
    pa: f64,
    pb: f64,
    lo: (f64, f64),
    hi: (f64, f64),
    mid: (f64, f64),
    /// `None`: the run's reference count was undecided.
    count: Option<i64>,
}

fn regions_in(lp: &PidLoop, plane: Plane, window: Window, slabs: usize) -> Result<PidRegion> {
    let sc = Scanner::new(lp, plane)?;
    let (p_lo, p_hi) = plane.p_range(&window);
    let (q_lo, q_hi) = plane.q_range(&window);
    let span = q_hi - q_lo;
    let (kp_max, kd_max) = match plane {
        Plane::KiKd { kp } => (kp.abs(), p_lo.abs().max(p_hi.abs())),
        Plane::KpKi { kd } => (p_lo.abs().max(p_hi.abs()), kd.abs()),
    };
    let wmax = sc.omega_max_for(kp_max, q_lo.abs().max(q_hi.abs()), kd_max)?;
    let slab_list = sc.slabs(p_lo, p_hi, q_lo, q_hi, wmax, slabs)?;
    // Unbounded cells end on a horizontal line beyond every boundary value and the window
    // (clipped away). Finite boundary values are never clamped: moving a chord's end moves the
    // chord inside the window too (a line leaving the window between two slab edges).
    let (mut b_lo, mut b_hi) = (q_lo, q_hi);
    for s in &slab_list {
        for b in s.left.iter().chain(&s.right).chain(&s.mid) {
            if b.q.is_finite() {
                b_lo = b_lo.min(b.q);
                b_hi = b_hi.max(b.q);
            }
        }
    }
    let clamp = |v: f64| v.clamp(b_lo - span, b_hi + span);
    let bound = |vals: &[f64], j: usize| -> (f64, f64) {
        let lo = if j == 0 {
            f64::NEG_INFINITY
        } else {
            vals[j - 1]
        };
        let hi = if j == vals.len() {
            f64::INFINITY
        } else {
            vals[j]
        };
        (clamp(lo), clamp(hi))
    };
    // Slabs sharing an edge (or across a refinement gap, where the number of boundaries
    // changes): their cells join where they overlap one-to-one at the edge with equal counts.
    let gap = 2e-9 * (p_hi - p_lo);
    let touching: Vec<bool> = (0..slab_list.len())
        .map(|i| {
            i > 0
                && slab_list[i].pa - slab_list[i - 1].pb <= gap
                && sc.barrier() != Some(slab_list[i].pa)
                && sc.barrier() != Some(slab_list[i - 1].pb)
        })
        .collect();
    // Runs of slabs with the same boundaries across shared edges share their bottom count;
    // each run is counted at one reference point, in the slab nearest the origin (cheapest
    // and best conditioned for the spectral method) among those at least a quarter as wide as
    // the widest. A crossing direction that flips (a multiple root on the axis at the shared
    // edge, e.g. s = 0 at kp = −1/H(0)) starts a new run with its own reference.
    let linked: Vec<bool> = (0..slab_list.len())
        .map(|i| {
            touching[i]
                && slab_list[i - 1].pb == slab_list[i].pa
                && by_frequency(&slab_list[i - 1].mid) == by_frequency(&slab_list[i].mid)
                && scan::identities(&slab_list[i - 1].mid) == scan::identities(&slab_list[i].mid)
        })
        .collect();
    let mut bottom: Vec<Option<i64>> = vec![None; slab_list.len()];
    let mut undecided = 0;
    let mut start = 0;
    while start < slab_list.len() {
        let mut end = start + 1;
        while end < slab_list.len() && linked[end] {
            end += 1;
        }
        // Not a sliver slab: those sit next to a multiple root on the axis (a fold of a
        // boundary curve, a flip of a crossing direction), where the spectral count is
        // ill-conditioned.
        let width = |i: usize| slab_list[i].pb - slab_list[i].pa;
        let widest = (start..end).map(width).fold(0.0, f64::max);
        let mut order: Vec<usize> = (start..end)
            .filter(|&i| width(i) >= 0.25 * widest)
            .collect();
        let centre = |i: usize| (0.5 * (slab_list[i].pa + slab_list[i].pb)).abs();
        order.sort_by(|&a, &b| centre(a).total_cmp(&centre(b)));
        // An undecided reference point: the next slab's (a few tries); none decided leaves the
        // run's counts undecided.
        for &r in order.iter().take(4) {
            match reference_count(lp, plane, &slab_list[r], q_lo, q_hi)? {
                Some(c0) => {
                    bottom[start..end].fill(Some(c0));
                    break;
                }
                None => undecided += 1,
            }
        }
        start = end;
    }
    let mut consistent = true;
    let mut chains: Vec<Vec<Cell>> = Vec::new();
    // The previous slab: (pb, chain ids, counts, right values).
    type Prev = (f64, Vec<usize>, Vec<Option<i64>>, Vec<f64>);
    let mut prev: Option<Prev> = None;
    for (si, slab) in slab_list.iter().enumerate() {
        let left: Vec<f64> = slab.left.iter().map(|b| b.q).collect();
        let right: Vec<f64> = slab.right.iter().map(|b| b.q).collect();
        let mid: Vec<f64> = slab.mid.iter().map(|b| b.q).collect();
        let ncell = mid.len() + 1;
        let c0 = bottom[si];
        let mut counts = Vec::with_capacity(ncell);
        let mut c = c0;
        for j in 0..ncell {
            if j > 0 {
                c = c.map(|c| c + i64::from(slab.mid[j - 1].delta));
            }
            if c.is_some_and(|c| c < 0) {
                consistent = false;
            }
            counts.push(c);
        }
        // Overlaps at the shared edge, previous slab's cells (at its right edge) against this
        // slab's (at its left edge): both partition the line, so one sweep finds them.
        let mut pair = vec![(0usize, usize::MAX); ncell]; // (overlaps of j, the last k)
        let mut of_k = vec![];
        if let Some((_, _, pc, pr)) = prev.as_ref() {
            of_k = vec![0usize; pc.len()];
            let (mut k, mut j) = (0, 0);
            while k < pc.len() && j < ncell {
                let (lk, hk) = bound(pr, k);
                let (lj, hj) = bound(&left, j);
                if hk.min(hj) - lk.max(lj) > 1e-9 * span {
                    of_k[k] += 1;
                    pair[j] = (pair[j].0 + 1, k);
                }
                if hk < hj { k += 1 } else { j += 1 }
            }
        }
        let mut ids = Vec::with_capacity(ncell);
        for j in 0..ncell {
            let (la, ha) = bound(&left, j);
            let cell = Cell {
                pa: slab.pa,
                pb: slab.pb,
                lo: (la, bound(&right, j).0),
                hi: (ha, bound(&right, j).1),
                mid: bound(&mid, j),
                count: counts[j],
            };
            let link = prev.as_ref().and_then(|(_, pids, pc, _)| {
                let (n, k) = pair[j];
                let one_to_one = n == 1 && of_k[k] == 1;
                let same = one_to_one && pc[k].is_some() && pc[k] == counts[j];
                (touching[si] && ha - la > 1e-9 * span && same).then(|| pids[k])
            });
            match link {
                Some(id) => {
                    chains[id].push(cell);
                    ids.push(id);
                }
                None => {
                    chains.push(vec![cell]);
                    ids.push(chains.len() - 1);
                }
            }
        }
        prev = Some((slab.pb, ids, counts, right));
    }
    let mut regions = Vec::new();
    let mut confirmed = consistent;
    for chain in &chains {
        let mut poly: Vec<[f64; 2]> = Vec::with_capacity(4 * chain.len());
        for c in chain {
            poly.push([c.pa, c.lo.0]);
            poly.push([c.pb, c.lo.1]);
        }
        for c in chain.iter().rev() {
            poly.push([c.pb, c.hi.1]);
            poly.push([c.pa, c.hi.0]);
        }
        poly.dedup();
        let clipped = clip_to_rect(&poly, (p_lo, p_hi), (q_lo, q_hi));
        if clipped.len() < 3 || polygon_area(&clipped) <= 1e-12 * (p_hi - p_lo) * span {
            continue;
        }
        // Interior sample: the middle of the clipped midline segment farthest (relative to the
        // window) from its cell's edges, so not in a sliver slab next to a multiple root.
        let mut best = (f64::NEG_INFINITY, 0.0, 0.0);
        let (mut score, mut tallest) = (f64::NEG_INFINITY, 0.0_f64);
        for c in chain {
            let (lo, hi) = (c.mid.0.max(q_lo), c.mid.1.min(q_hi));
            let (pa, pb) = (c.pa.max(p_lo), c.pb.min(p_hi));
            let sc = ((hi - lo) / span).min((pb - pa) / (p_hi - p_lo));
            tallest = tallest.max(hi - lo);
            if sc > score {
                score = sc;
                best = (hi - lo, 0.5 * (pa + pb), 0.5 * (lo + hi));
            }
        }
        // Slivers below the resolution (e.g. at a corner where a boundary emerges from
        // ω = 0) are not reported: their samples sit on a boundary.
        let width: f64 = chain.iter().map(|c| c.pb - c.pa).sum();
        if tallest <= 1e-6 * span || width <= 1e-6 * (p_hi - p_lo) {
            continue;
        }
        let sample = plane.xy(best.1, best.2);
        let mut abscissa = None;
        let mut stable = false;
        let mut region_undecided = chain[0].count.is_none();
        let count = chain[0].count.unwrap_or(0).max(0) as usize;
        if region_undecided {
            confirmed = false;
        } else if count == 0 {
            let (kp, ki, kd) = plane.gains(sample[0], sample[1]);
            let v = lp.spectral_verdict(kp, ki, kd)?;
            abscissa = v.abscissa();
            match (v.stable(), v.rhp_roots()) {
                (Some(st), Some(n)) => {
                    stable = st;
                    if n != 0 || !st {
                        confirmed = false;
                    }
                }
                _ => {
                    region_undecided = true;
                    undecided += 1;
                    confirmed = false;
                }
            }
        }
        regions.push(Region {
            rhp_roots: count,
            stable,
            boundary: clipped.iter().map(|v| plane.xy(v[0], v[1])).collect(),
            sample,
            spectral_abscissa: abscissa,
            undecided: region_undecided,
        });
    }
    regions.sort_by_key(|r| (r.undecided, r.rhp_roots));
    let undecided = undecided + sc.undecided.get();
    Ok(PidRegion {
        plane,
        window,
        regions,
        kp_range: None,
        confirmed: confirmed && undecided == 0,
        omega_max: wmax,
        undecided,
    })
}

/// The crossing directions in order of frequency (a boundary's identity across slabs).
fn by_frequency(br: &[scan::Branch]) -> Vec<i32> {
    let mut v: Vec<(f64, i32)> = br.iter().map(|b| (b.omega, b.delta)).collect();
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    v.into_iter().map(|x| x.1).collect()
}

/// Bottom-cell count of a slab from a reference point: the spectral count at the midline
/// point of the in-window cell whose middle is nearest ki = 0 (`None` when undecided).
fn reference_count(
    lp: &PidLoop,
    plane: Plane,
    slab: &scan::Slab,
    q_lo: f64,
    q_hi: f64,
) -> Result<Option<i64>> {
    let pm = 0.5 * (slab.pa + slab.pb);
    let mid: Vec<f64> = slab.mid.iter().map(|b| b.q).collect();
    let mut best: Option<(f64, usize, f64)> = None;
    for j in 0..=mid.len() {
        let lo = if j == 0 { q_lo } else { mid[j - 1].max(q_lo) };
        let hi = if j == mid.len() {
            q_hi
        } else {
            mid[j].min(q_hi)
        };
        if hi - lo <= 1e-6 * (q_hi - q_lo) {
            continue;
        }
        let c = 0.5 * (lo + hi);
        if best.is_none_or(|b| c.abs() < b.0) {
            best = Some((c.abs(), j, c));
        }
    }
    let (_, j, q) = best.unwrap_or((0.0, 0, 0.5 * (q_lo + q_hi)));
    let (kp, kd) = plane.pk(pm);
    let Some(n) = lp.spectral_verdict(kp, q, kd)?.rhp_roots() else {
        return Ok(None);
    };
    let below: i64 = slab.mid[..j].iter().map(|b| i64::from(b.delta)).sum();
    Ok(Some(n as i64 - below))
}

/// Automatic window: a first window from the boundary's low-frequency geometry, then zoomed to
/// the stable regions (expanded by 25 %, always including ki = 0).
fn auto_window(lp: &PidLoop, plane: Plane, opts: &RegionOptions) -> Result<Window> {
    let sc = Scanner::new(lp, plane)?;
    let w0 = sc.initial_window()?;
    let set = regions_in(lp, plane, w0, opts.slabs.min(80))?;
    let stable: Vec<&Region> = set.regions.iter().filter(|r| r.stable).collect();
    if stable.is_empty() {
        return Ok(w0);
    }
    let mut x = (f64::INFINITY, f64::NEG_INFINITY);
    let mut y = x;
    for r in &stable {
        for v in &r.boundary {
            x = (x.0.min(v[0]), x.1.max(v[0]));
            y = (y.0.min(v[1]), y.1.max(v[1]));
        }
    }
    let ki = match plane {
        Plane::KiKd { .. } => &mut x,
        Plane::KpKi { .. } => &mut y,
    };
    *ki = (ki.0.min(0.0), ki.1.max(0.0));
    let mut w = Window::new(x, y)?.expanded(0.25);
    // A derivative filter kd/(N·kp) needs kp > 0: the (kp, ki) window stays right of 0, as
    // the first one does.
    if lp.filter_n().is_some() && matches!(plane, Plane::KpKi { .. }) {
        w.x.0 = w.x.0.max(w0.x.0);
    }
    Ok(w)
}
