//! Nyquist figures: Fig. 4 (`k·G(jω)e^(−jωτ)`) and Fig. 1 (the family as β grows).

use super::{Figure, FigureBody, fmt_g, minus, plant_label};
use crate::error::Param;
use crate::error::{Error, Result};
use crate::freq::nyquist::nyquist_points;
use crate::lti::Plant;
use crate::plot::{
    Annotation, LegendPos, Marker, NyquistCurve, NyquistOptions, Rgb, Style, nyquist_spec,
};
use crate::stability::gains::{GainSet, stabilizing_gains};
use crate::stability::paper::beta;
use num_complex::Complex64;
use std::fmt::Write as _;

/// Number of Nyquist samples: dense enough that the delay's rotation `ωτ` per step stays
/// small where the curve is still visible.
const NYQUIST_POINTS: usize = 4000;

/// Crossings of `k·L(jω)` with the negative real axis for `k > 0` (or the positive one for
/// `k < 0`): `L(jω_i) = −1/k_i` for every crossing gain `k_i` of the exact gain set with the
/// sign of `k`, so the crossing point is `−k/k_i`.
fn axis_crossings(set: &GainSet, k: f64) -> Vec<(f64, f64)> {
    set.crossings
        .iter()
        .filter(|c| c.gain != 0.0 && c.gain.signum() == k.signum())
        .map(|c| (c.omega, -k / c.gain))
        .collect()
}

/// What the Nyquist figure draws: the plant (for its label), the gain, the sampled curve
/// `(ω, k·G(jω)e^(−jωτ))` and the exact gain set (for the axis crossings and the verdict).
#[derive(Debug, Clone, PartialEq)]
pub struct NyquistData {
    /// The plant.
    pub plant: Plant,
    /// The gain k.
    pub k: f64,
    /// `(ω, k·L(jω))`, ω increasing.
    pub points: Vec<(f64, Complex64)>,
    /// The exact stabilising gain set of the plant.
    pub gains: GainSet,
}

impl NyquistData {
    /// Samples the curve on `band` (default: [`crate::freq::nyquist::default_band`]) and
    /// computes the exact gain set.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for `k = 0` or non-finite, or an invalid band; errors of the
    /// gain-set computation.
    pub fn compute(plant: &Plant, k: f64, band: Option<(f64, f64)>) -> Result<NyquistData> {
        if !(k.is_finite() && k != 0.0) {
            return Err(Error::invalid(
                Param::Gain,
                format!("must be finite and nonzero, got {k}"),
            ));
        }
        let (w0, w1) = match band {
            Some(b) => b,
            None => crate::freq::nyquist::default_band(plant)?,
        };
        Ok(NyquistData {
            plant: plant.clone(),
            k,
            points: nyquist_points(plant, k, w0, w1, NYQUIST_POINTS)?,
            gains: stabilizing_gains(plant)?,
        })
    }
}

/// Fig. 4 (and any plant): the Nyquist diagram of `k·G(jω)e^(−jωτ)` for ω > 0 (mirror dashed),
/// with −1 and the points where the curve meets the real axis on the side of −1, at
/// `−k/k_i` for the exact crossing gains `k_i` (the ends of the stabilising intervals).
///
/// # Errors
/// Errors of the chart layout (an empty curve).
///
/// # Example
/// ```
/// use delaystab::{lti::parse_plant, report::figures::nyquist_figure};
/// let p = parse_plant("0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)").unwrap();
/// use delaystab::report::figures::NyquistData;
/// let fig = nyquist_figure(&NyquistData::compute(&p, 600.0, None).unwrap()).unwrap();
/// assert!(fig.svg().unwrap().contains("k = 600"));
/// ```
pub fn nyquist_figure(d: &NyquistData) -> Result<Figure> {
    let (plant, k, set) = (&d.plant, d.k, &d.gains);
    let pts = d.points.clone();
    let stable = set.contains(k);
    let label = format!("k = {}: L(jω) = k·G(jω)e^(−jωτ), ω > 0", fmt_g(k));
    let opts = NyquistOptions {
        title: format!(
            "Nyquist diagram, k = {}, τ = {}",
            fmt_g(k),
            fmt_g(plant.delay())
        ),
        ..NyquistOptions::default()
    };
    let mut spec = nyquist_spec(&[NyquistCurve::new(label, pts)], &opts)?;
    spec.x_label = "Re L(jω) [-]".into();
    spec.y_label = "Im L(jω) [-]".into();
    let cross = axis_crossings(set, k);
    let mut caption = format!(
        "Nyquist diagram of k·G(jω)e^(−jωτ) for G(s)e^(−τs) = {}, k = {}. ",
        plant_label(plant),
        fmt_g(k)
    );
    let (x_lo, x_hi) = spec.x_range.unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
    let mut shown = Vec::new();
    for (i, &(w, x)) in cross.iter().enumerate() {
        if x < x_lo || x > x_hi {
            continue;
        }
        let lbl = if i == 0 {
            "real-axis crossings −k/k_i (exact gain set)"
        } else {
            ""
        };
        spec.annotations
            .push(Annotation::point((x, 0.0), lbl).styled(Style {
                marker_size: 6,
                ..Style::markers(Marker::Circle).color(Rgb::BLACK)
            }));
        shown.push(format!("{} (ω = {:.4})", minus(&format!("{x:.4}")), w));
    }
    // Text labels of the crossings, staggered above the axis.
    let (y_lo, y_hi) = spec.y_range.unwrap_or((-1.0, 1.0));
    let dy = 0.06 * (y_hi - y_lo);
    let dx = 0.012 * (x_hi - x_lo);
    for (i, &(_, x)) in cross
        .iter()
        .filter(|c| c.1 >= x_lo && c.1 <= x_hi)
        .enumerate()
    {
        spec.annotations.push(Annotation::text(
            (x + dx, -(1.0 + i as f64) * dy),
            minus(&format!("{:.3}", x)),
        ));
    }
    if !shown.is_empty() {
        let _ = write!(
            caption,
            "The curve meets the real axis on the side of −1 at {} — that is at −k/k_i for the \
             crossing gains k_i of the exact stabilising set. ",
            shown.join(", ")
        );
    }
    let _ = write!(
        caption,
        "The loop is {} at this gain ({} open-loop pole(s) in the right half-plane).",
        if stable {
            "closed-loop stable"
        } else {
            "closed-loop unstable"
        },
        set.open_loop_rhp_poles
    );
    Ok(Figure {
        body: FigureBody::Chart(spec),
        caption,
    })
}

/// One member of a [`BetaFamily`]: the stable pair's damping and natural frequency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BetaMember {
    /// Damping ratio ζ.
    pub zeta: f64,
    /// Natural frequency ω_n.
    pub wn: f64,
}

/// A family of third-order plants `α/((s − a)(s² + 2ζω_n s + ω_n²))e^(−τs)` (eq. 9) with `a`,
/// `τ`, `α` fixed and the pair varied so that `β(ω) = arg(ω_n² − ω² + 2jζω_nω)` grows (paper,
/// Fig. 1). Each curve is drawn at the gain that puts its ω = 0 point at `−level`
/// (`k = level·a·ω_n²/α`), so the loops can be compared: the loop around −1 is the part
/// between `−level` and the next crossing of the negative real axis, at `−level·k₁/k_c`.
#[derive(Debug, Clone, PartialEq)]
pub struct BetaFamily {
    /// Numerator gain α.
    pub alpha: f64,
    /// Unstable pole a.
    pub a: f64,
    /// Delay τ.
    pub tau: f64,
    /// The pairs, in order of growing β.
    pub members: Vec<BetaMember>,
    /// Where each curve starts on the negative real axis (`L(0) = −level`, > 1).
    pub level: f64,
}

impl BetaFamily {
    /// The sequence drawn for Fig. 1: the CSTR's `a = 1.1772`, `τ = 0.25`, `ζ = 0.97`
    /// (Section 4), with `ω_n` decreasing from the CSTR's 5.41 to 3.0, which makes β(ω) grow
    /// at every ω. The loop vanishes where `τ = 1/a − 2ζ/ω_n`, i.e. `ω_n ≈ 3.236`.
    pub fn fig1() -> BetaFamily {
        BetaFamily {
            alpha: 0.0646,
            a: 1.1772,
            tau: 0.25,
            members: [29.26f64.sqrt(), 4.4, 3.8, 3.45, 3.0]
                .iter()
                .map(|&wn| BetaMember { zeta: 0.97, wn })
                .collect(),
            level: 1.3,
        }
    }
}

/// One curve of a [`BetaFamilyData`]: a member's plant, its gain, the sampled `k·L(jω)` and
/// where its loop closes.
#[derive(Debug, Clone, PartialEq)]
pub struct BetaCurve {
    /// The member (ζ, ω_n).
    pub member: BetaMember,
    /// The gain `k = level·a·ω_n²/α` (so that `k·L(0) = −level`).
    pub k: f64,
    /// `(ω, k·L(jω))` from `10⁻³·min(a, ω_n)` to `10²·max(a, ω_n)`, ω increasing.
    pub points: Vec<(f64, Complex64)>,
    /// The first crossing of the negative real axis after ω = 0 (from the exact gain set).
    pub closes_at: Option<f64>,
    /// `τ < 1/a − 2ζ/ω_n` (Lemma 2): the loop around −1 exists.
    pub loop_exists: bool,
}

/// What Fig. 1 draws: the family and one computed curve per member.
#[derive(Debug, Clone, PartialEq)]
pub struct BetaFamilyData {
    /// The family.
    pub family: BetaFamily,
    /// One curve per member, in order.
    pub curves: Vec<BetaCurve>,
}

impl BetaFamilyData {
    /// Samples each member's Nyquist curve and finds where its loop closes.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for an empty family or invalid parameters (see
    /// [`Plant::third_order`]); `level ≤ 0`; errors of the gain-set computation.
    pub fn compute(fam: &BetaFamily) -> Result<BetaFamilyData> {
        if fam.members.is_empty() {
            return Err(Error::invalid(Param::Members, "the family is empty"));
        }
        if !(fam.level.is_finite() && fam.level > 0.0) {
            return Err(Error::invalid(
                Param::Level,
                format!("must be > 0, got {}", fam.level),
            ));
        }
        let mut curves = Vec::with_capacity(fam.members.len());
        for m in &fam.members {
            let p = Plant::third_order(fam.alpha, fam.a, m.zeta, m.wn, fam.tau)?;
            let k = fam.level * fam.a * m.wn * m.wn / fam.alpha;
            let (w0, w1) = (1e-3 * fam.a.min(m.wn), 1e2 * fam.a.max(m.wn));
            let points = nyquist_points(&p, k, w0, w1, NYQUIST_POINTS)?;
            let set = stabilizing_gains(&p)?;
            // The loop closes at the first ω > 0 crossing on the negative real axis.
            let closes_at = set
                .crossings
                .iter()
                .filter(|c| c.omega > 0.0 && c.gain.signum() == k.signum())
                .min_by(|a, b| a.omega.total_cmp(&b.omega))
                .map(|c| -k / c.gain);
            let tau_star = 1.0 / fam.a - 2.0 * m.zeta / m.wn;
            curves.push(BetaCurve {
                member: *m,
                k,
                points,
                closes_at,
                loop_exists: fam.tau < tau_star,
            });
        }
        Ok(BetaFamilyData {
            family: fam.clone(),
            curves,
        })
    }
}

/// Fig. 1: Nyquist diagrams of a [`BetaFamily`], the loop around −1 shrinking to extinction as
/// β grows ([`beta_family_figure`] of [`BetaFamilyData::compute`]).
///
/// # Errors
/// Those of [`BetaFamilyData::compute`] and [`beta_family_figure`].
///
/// # Example
/// ```
/// use delaystab::report::figures::{beta_family_nyquist, BetaFamily};
/// let fig = beta_family_nyquist(&BetaFamily::fig1()).unwrap();
/// assert!(fig.caption.contains("ω_n"));
/// ```
pub fn beta_family_nyquist(fam: &BetaFamily) -> Result<Figure> {
    beta_family_figure(&BetaFamilyData::compute(fam)?)
}

/// Draws Fig. 1 from computed curves. Each legend entry gives `ω_n`, `ζ`, `β(a)` and where the
/// loop closes.
///
/// # Errors
/// [`Error::InvalidParameter`] for data without curves; drawing errors of [`crate::plot`].
pub fn beta_family_figure(data: &BetaFamilyData) -> Result<Figure> {
    let fam = &data.family;
    if data.curves.is_empty() {
        return Err(Error::invalid(Param::Members, "the family is empty"));
    }
    let mut curves = Vec::new();
    let mut notes = Vec::new();
    for (i, bc) in data.curves.iter().enumerate() {
        let m = &bc.member;
        let what = match bc.closes_at {
            Some(x) if bc.loop_exists && x > -1.0 => {
                format!("loop closes at {}, −1 inside", minus(&format!("{x:.2}")))
            }
            Some(x) if bc.loop_exists => {
                format!("loop closes at {}, −1 outside", minus(&format!("{x:.2}")))
            }
            _ => "no loop".to_string(),
        };
        let label = format!(
            "ω_n = {:.2}, β(a) = {:.2} rad: {what}",
            m.wn,
            beta(m.zeta, m.wn, fam.a)
        );
        notes.push(format!("ω_n = {:.3} ({what})", m.wn));
        let mut c = NyquistCurve::new(label, bc.points.clone());
        c.style = Style::line().color(Rgb::palette(i));
        curves.push(c);
    }
    let opts = NyquistOptions {
        title: "Nyquist diagrams as β grows (ζ fixed, ω_n decreasing)".into(),
        x_range: Some((-1.1 * fam.level, 0.08 * fam.level)),
        y_range: Some((-0.3 * fam.level, 0.56 * fam.level)),
        arrows: 2,
        legend: LegendPos::UpperLeft,
        ..NyquistOptions::default()
    };
    let mut spec = nyquist_spec(&curves, &opts)?;
    spec.x_label = "Re L(jω) [-]".into();
    spec.y_label = "Im L(jω) [-]".into();
    spec.size = (900, 560);
    let caption = format!(
        "Fig. 1 re-drawn: L(jω) = k·α e^(−jωτ)/((jω − a)((jω)² + 2ζω_n jω + ω_n²)) with a = {}, \
         τ = {}, α = {}, ζ = {}, and ω_n decreasing, so that β(ω) grows at every ω; each k is \
         chosen so that L(0) = −{} (k = {}·aω_n²/α). The counterclockwise loop around −1 \
         (needed for stability, one RHP pole) shrinks and vanishes where τ = 1/a − 2ζ/ω_n: {}. \
         Dashed: the mirror image for ω < 0.",
        fam.a,
        fam.tau,
        fam.alpha,
        fam.members[0].zeta,
        fam.level,
        fam.level,
        notes.join("; ")
    );
    Ok(Figure {
        body: FigureBody::Chart(spec),
        caption,
    })
}
