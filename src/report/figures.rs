//! Figure builders: the data behind each figure of the paper (and the ones it leaves out),
//! turned into drawable [`Figure`]s with captions. Library code: nothing is printed, every
//! plant, gain and data set is a parameter, so `delaystab reproduce` and `delaystab plot`
//! call the same functions.
//!
//! | figure | builder | data |
//! |---|---|---|
//! | Fig. 1: Nyquist as β grows | [`beta_family_nyquist`] ([`BetaFamily::fig1`]) | [`crate::freq::nyquist::nyquist_points`], crossings from [`stabilizing_gains`] |
//! | Fig. 4: Nyquist of `k·G(jω)e^(−jωτ)` | [`nyquist_figure`] | the same |
//! | root map | [`root_map_figure`] | [`closed_loop_roots`] |
//! | (τ, k) stability chart | [`stability_chart_figure`] | [`crate::stability::chart`] |
//! | Figs. 5–7: time responses | [`response_figure`] | [`Sample`]s of the scenario runner |
//!
//! A [`Figure`] draws to SVG ([`Figure::svg`]), to a file (`.png` → PNG, else SVG,
//! [`Figure::write`]) and exports its plotted data as CSV ([`Figure::csv`]).
//!
//! ## References
//! - L. A. Márquez-Martínez et al., *Stabilization of third-order systems with possible complex
//!   conjugate poles and time delay*, Figs. 1, 4–7 and Section 4 (see `/work/shared/paper/`
//!   and `ERRATA.md`).
//! - H. Nyquist, *Regeneration theory*, Bell Syst. Tech. J. 11 (1932) 126–147.

use std::fmt::Write as _;
use std::path::Path;

use crate::error::{Error, Result};
use crate::freq::nyquist::nyquist_points;
use crate::lti::Plant;
use crate::plot::{
    Annotation, ChartSpec, LegendPos, Marker, NyquistCurve, NyquistOptions, Panel, Raster,
    ResponseFigure, Rgb, RootMapOptions, RootSet, Series, StabilityChart, Style, chart, chart_svg,
    nyquist_spec, root_map_spec, time_response, time_response_svg,
};
use crate::report::csv::Table;
use crate::sim::run::Sample;
use crate::stability::chart::StabilityChartData;
use crate::stability::gains::{GainSet, stabilizing_gains};
use crate::stability::paper::beta;
use crate::stability::roots::{RightmostRoots, RootsOptions, closed_loop_roots};
use num_complex::Complex64;

/// What is drawn: one chart, or stacked time-response panels.
#[derive(Debug, Clone, PartialEq)]
pub enum FigureBody {
    /// A single chart (Nyquist, root map, stability chart, ...).
    Chart(ChartSpec),
    /// Time-response panels on a shared t axis.
    Response(ResponseFigure),
    /// Drawn elsewhere with the plot module (e.g. [`crate::report::pid_section`]): the SVG
    /// text; no PNG and no curve CSV.
    Svg(String),
}

/// A figure with its caption (what it shows and how it was made).
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// The drawing.
    pub body: FigureBody,
    /// One or two sentences for the report, saying which data and parameters are shown.
    pub caption: String,
}

impl Figure {
    /// The figure as an SVG document.
    ///
    /// # Errors
    /// Drawing errors of [`crate::plot`] (invalid ranges).
    pub fn svg(&self) -> Result<String> {
        match &self.body {
            FigureBody::Chart(s) => chart_svg(s),
            FigureBody::Response(r) => time_response_svg(r),
            FigureBody::Svg(s) => Ok(s.clone()),
        }
    }

    /// Writes the figure to `out`: PNG when the name ends in `.png`, SVG otherwise.
    ///
    /// # Errors
    /// Drawing errors; [`Error::Io`] when the file cannot be written.
    pub fn write(&self, out: &Path) -> Result<()> {
        match &self.body {
            FigureBody::Chart(s) => chart(s, out),
            FigureBody::Response(r) => time_response(r, out),
            FigureBody::Svg(s) => {
                if out
                    .extension()
                    .is_some_and(|e| e.eq_ignore_ascii_case("png"))
                {
                    return Err(Error::invalid(
                        "--out",
                        "this figure is drawn as SVG only; use a .svg file name",
                    ));
                }
                std::fs::write(out, s).map_err(|e| Error::io(out, e))
            }
        }
    }

    /// The plotted curves as CSV, long format with the header `panel,series,x,y` (one row per
    /// point; rasters and annotations are not included), written by [`crate::report::csv`]
    /// (labels quoted where RFC 4180 needs it).
    pub fn csv(&self) -> String {
        let mut out = Table::new(&["panel", "series", "x", "y"]);
        let mut rows = |panel: &str, series: &[Series]| {
            for (i, s) in series.iter().enumerate() {
                let name = if s.label.is_empty() {
                    format!("series {i}")
                } else {
                    s.label.clone()
                };
                for &(x, y) in &s.points {
                    out.row([
                        panel.to_string(),
                        name.clone(),
                        x.to_string(),
                        y.to_string(),
                    ]);
                }
            }
        };
        match &self.body {
            FigureBody::Chart(s) => rows(&s.title, &s.series),
            FigureBody::Response(r) => {
                for p in &r.panels {
                    rows(&p.y_label, &p.series);
                }
            }
            FigureBody::Svg(_) => {}
        }
        out.into_string()
    }
}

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
                "gain",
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
            return Err(Error::invalid("members", "the family is empty"));
        }
        if !(fam.level.is_finite() && fam.level > 0.0) {
            return Err(Error::invalid(
                "level",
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
        return Err(Error::invalid("members", "the family is empty"));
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

/// What the root map draws: the plant (for its labels) and the rightmost roots at each gain.
#[derive(Debug, Clone)]
pub struct RootMapData {
    /// The plant.
    pub plant: Plant,
    /// `(k, rightmost roots of D + k N e^(−τs))`, in the order given.
    pub maps: Vec<(f64, RightmostRoots)>,
    /// How many roots were asked for at each gain.
    pub count: usize,
}

impl RootMapData {
    /// The `count` rightmost roots at every gain ([`closed_loop_roots`]).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for an empty or non-finite gain list or `count = 0`; errors
    /// of [`closed_loop_roots`].
    pub fn compute(plant: &Plant, gains: &[f64], count: usize) -> Result<RootMapData> {
        if gains.is_empty() {
            return Err(Error::invalid("gains", "give at least one gain"));
        }
        if let Some(k) = gains.iter().find(|k| !k.is_finite()) {
            return Err(Error::invalid("gains", format!("must be finite, got {k}")));
        }
        let opts = RootsOptions {
            count,
            ..RootsOptions::default()
        };
        let maps = gains
            .iter()
            .map(|&k| closed_loop_roots(plant, k, &opts).map(|r| (k, r)))
            .collect::<Result<_>>()?;
        Ok(RootMapData {
            plant: plant.clone(),
            maps,
            count,
        })
    }
}

/// A root map of the static loop `u = r − k·y`: the `count` rightmost characteristic roots
/// for each gain in `gains`, and the spectral abscissa of the first gain as a dashed line.
///
/// # Errors
/// Errors of the chart layout.
///
/// # Example
/// ```
/// use delaystab::{lti::Plant, report::figures::root_map_figure};
/// let p = Plant::first_order(1.0, 1.0, 0.5).unwrap();
/// use delaystab::report::figures::RootMapData;
/// let fig = root_map_figure(&RootMapData::compute(&p, &[1.5], 6).unwrap()).unwrap();
/// assert!(fig.svg().unwrap().contains("k = 1.5"));
/// ```
pub fn root_map_figure(d: &RootMapData) -> Result<Figure> {
    let (plant, count) = (&d.plant, d.count);
    let mut sets = Vec::new();
    let mut first_abscissa: Option<(f64, f64)> = None;
    let mut notes = Vec::new();
    for (k, r) in &d.maps {
        let k = *k;
        first_abscissa.get_or_insert((k, r.spectral_abscissa));
        let verdict = if r.spectral_abscissa < 0.0 {
            "stable"
        } else {
            "unstable"
        };
        notes.push(format!(
            "k = {}: spectral abscissa {} ({verdict})",
            fmt_g(k),
            minus(&format!("{:.4}", r.spectral_abscissa))
        ));
        sets.push(RootSet::new(
            format!("k = {} ({verdict})", fmt_g(k)),
            r.roots.iter().map(|c| c.s).collect(),
        ));
    }
    let ropts = RootMapOptions {
        title: format!(
            "Rightmost characteristic roots of D(s) + k·N(s)e^(−{}s)",
            fmt_g(plant.delay())
        ),
        x_label: "Re s [1/time]".into(),
        y_label: "Im s [rad/time]".into(),
        ..RootMapOptions::default()
    };
    let mut spec = root_map_spec(&sets, &ropts)?;
    if let Some((k, a)) = first_abscissa.filter(|p| p.1.is_finite()) {
        spec.annotations.push(
            Annotation::vline(
                a,
                format!(
                    "spectral abscissa at k = {}: {}",
                    fmt_g(k),
                    minus(&format!("{a:.4}"))
                ),
            )
            .styled(Style::dashed().color(Rgb::RED)),
        );
    }
    let caption = format!(
        "The {count} rightmost roots of the closed-loop characteristic quasi-polynomial \
         D(s) + k·N(s)e^(−τs) for G(s)e^(−τs) = {} (spectral discretisation refined by \
         Newton). {}.",
        plant_label(plant),
        notes.join("; ")
    );
    Ok(Figure {
        body: FigureBody::Chart(spec),
        caption,
    })
}

/// Labels and extras of [`stability_chart_figure`].
#[derive(Debug, Clone, PartialEq)]
pub struct ChartFigureOptions {
    /// Title.
    pub title: String,
    /// τ-axis label with units.
    pub tau_label: String,
    /// k-axis label with units.
    pub k_label: String,
    /// A marked operating point `(τ, k)`, e.g. the paper's `(0.25, 600)`.
    pub operating_point: Option<(f64, f64)>,
}

impl Default for ChartFigureOptions {
    fn default() -> Self {
        ChartFigureOptions {
            title: "Stability chart of u = r − k·y in the (τ, k) plane".into(),
            tau_label: "delay τ".into(),
            k_label: "gain k".into(),
            operating_point: None,
        }
    }
}

/// The (τ, k) stability chart: the exactly stable cells shaded, the D-subdivision curves, the
/// paper's delay bound as a vertical line and Corollary 1's gain interval at the nominal delay.
///
/// # Errors
/// [`Error::InvalidParameter`] when the data's raster sizes disagree.
///
/// # Example
/// ```
/// use delaystab::{lti::Plant, report::figures::{stability_chart_figure, ChartFigureOptions}};
/// use delaystab::stability::chart::{stability_chart_data, ChartOptions};
/// let p = Plant::first_order(1.0, 1.0, 0.3).unwrap();
/// let d = stability_chart_data(&p, &ChartOptions::new((0.0, 1.5), (0.0, 4.0)).raster(20, 20)).unwrap();
/// let fig = stability_chart_figure(&d, &ChartFigureOptions::default()).unwrap();
/// assert!(fig.svg().unwrap().contains("exactly stable"));
/// ```
pub fn stability_chart_figure(
    data: &StabilityChartData,
    opts: &ChartFigureOptions,
) -> Result<Figure> {
    let raster = Raster::new(
        "exactly stable (gain set per τ)",
        data.tau_range,
        data.k_range,
        data.nx,
        data.ny,
        data.stable.clone(),
    )?;
    let mut ann = Vec::new();
    let mut caption = format!(
        "Shaded: the (τ, k) cells whose centre gain lies in the exact stabilising set at that \
         delay ({} × {} cells, one D-subdivision in k per τ column). Black: the D-subdivision \
         curves, where a root is on the imaginary axis (k = (−1)ⁿ/|G(jω)|, \
         τ = (nπ − arg(−1/G(jω)))/ω, and k = −1/G(0)).",
        data.nx, data.ny
    );
    let checked = data
        .columns
        .iter()
        .filter(|c| c.confirmed.is_some())
        .count();
    let failed = data
        .columns
        .iter()
        .filter(|c| c.confirmed == Some(false))
        .count();
    if checked > 0 {
        let _ = write!(
            caption,
            " Spectral check of the gain sets: {} of {checked} columns agree.",
            checked - failed
        );
    }
    let in_tau = |t: f64| t >= data.tau_range.0 && t <= data.tau_range.1;
    if let Some(b) = data.paper_tau_bound {
        if in_tau(b) {
            ann.push(
                Annotation::vline(b, format!("paper's bound τ* = {b:.4}"))
                    .styled(Style::dashed().width(2).color(Rgb::RED)),
            );
        }
        let _ = write!(
            caption,
            " Red dashed: the paper's delay bound τ* = {b:.4} (Lemma 1/2)."
        );
    }
    if let Some(c) = data.corollary1
        && in_tau(c.tau)
    {
        ann.push(
            Annotation::interval(
                c.tau,
                c.k1,
                c.k2,
                format!("paper's interval: {:.2} < k < {:.2}", c.k1, c.k2),
            )
            .styled(Style {
                width: 4,
                marker: Some(Marker::Circle),
                marker_size: 5,
                ..Style::line().color(Rgb::palette(0))
            }),
        );
        let _ = write!(
            caption,
            " Blue: the paper's gain interval {:.3} < k < {:.3} at τ = {} (Corollary 1, or \
             Lemma 1 for a first-order plant; α scaling included, ERRATA 2).",
            c.k1,
            c.k2,
            fmt_g(c.tau)
        );
    }
    if let Some(p) = opts.operating_point {
        ann.push(
            Annotation::point(p, format!("(τ, k) = ({}, {})", fmt_g(p.0), fmt_g(p.1))).styled(
                Style {
                    marker_size: 7,
                    width: 3,
                    ..Style::markers(Marker::Cross).color(Rgb::palette(3))
                },
            ),
        );
    }
    let sc = StabilityChart {
        title: opts.title.clone(),
        x_label: opts.tau_label.clone(),
        y_label: opts.k_label.clone(),
        boundaries: data.boundaries.clone(),
        boundary_label: "D-subdivision curves (root on the imaginary axis)".into(),
        stable: Some(raster),
        annotations: ann,
        legend: LegendPos::Best,
        size: (900, 560),
    };
    Ok(Figure {
        body: FigureBody::Chart(sc.spec()),
        caption,
    })
}

/// One simulated run of a time-response figure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResponseRun<'a> {
    /// Legend text, e.g. `"nominal"`, `"τ + 12 %"`, `"PID of See et al."`.
    pub label: &'a str,
    /// The samples of the scenario runner.
    pub samples: &'a [Sample],
}

/// Which panels and labels a time-response figure has.
#[derive(Debug, Clone, PartialEq)]
pub struct ResponseOptions {
    /// Title.
    pub title: String,
    /// t label with units.
    pub t_label: String,
    /// Output panel label (y, r, ŷ).
    pub y_label: String,
    /// Input panel label.
    pub u_label: String,
    /// Prediction-error panel label.
    pub e_label: String,
    /// Draw the output panel (y, r and, when available, ŷ).
    pub output: bool,
    /// Draw ŷ in the output panel (when the run has a predictor).
    pub prediction: bool,
    /// Draw the input panel.
    pub input: bool,
    /// Draw the prediction-error panel `e_y = ŷ − y` (runs without a predictor are skipped).
    pub error: bool,
}

impl Default for ResponseOptions {
    fn default() -> Self {
        ResponseOptions {
            title: "Closed-loop response".into(),
            t_label: "t".into(),
            y_label: "output y".into(),
            u_label: "input u".into(),
            e_label: "prediction error ŷ − y".into(),
            output: true,
            prediction: true,
            input: true,
            error: false,
        }
    }
}

/// Time responses (Figs. 5–7): y, r and ŷ in one panel, u in another, `e_y` optional; one
/// colour per run; a dotted vertical line where the disturbance of the first run steps.
///
/// # Errors
/// [`Error::InvalidParameter`] when there is no run or no panel is selected.
///
/// # Example
/// ```
/// use delaystab::report::figures::{response_figure, ResponseOptions, ResponseRun};
/// use delaystab::sim::run::Sample;
/// let s: Vec<Sample> = (0..50).map(|i| { let t = i as f64 * 0.1;
///     Sample { t, r: 1.0, y: 1.0 - (-t).exp(), u: (-t).exp(), d: 0.0, y_hat: f64::NAN, e_y: f64::NAN } }).collect();
/// let fig = response_figure(&[ResponseRun { label: "nominal", samples: &s }], &ResponseOptions::default()).unwrap();
/// assert!(fig.svg().unwrap().contains("input u"));
/// ```
pub fn response_figure(runs: &[ResponseRun<'_>], opts: &ResponseOptions) -> Result<Figure> {
    if runs.is_empty() {
        return Err(Error::invalid("runs", "give at least one run"));
    }
    if !(opts.output || opts.input || opts.error) {
        return Err(Error::invalid("panels", "select at least one panel"));
    }
    let finite = |v: &[(f64, f64)]| v.iter().any(|p| p.1.is_finite());
    let col = |s: &[Sample], f: fn(&Sample) -> f64| -> Vec<(f64, f64)> {
        s.iter().map(|x| (x.t, f(x))).collect()
    };
    let many = runs.len() > 1;
    let name = |base: &str, run: &ResponseRun| {
        if many {
            format!("{base}, {}", run.label)
        } else {
            base.to_string()
        }
    };
    let mut panels = Vec::new();
    if opts.output {
        let mut series = Vec::new();
        // The reference once when all runs share it.
        let r0 = col(runs[0].samples, |x| x.r);
        let shared_r = runs.iter().all(|r| col(r.samples, |x| x.r) == r0);
        for (i, run) in runs.iter().enumerate() {
            let c = Rgb::palette(i);
            series.push(Series::new(
                name("y", run),
                col(run.samples, |x| x.y),
                Style::line().color(c),
            ));
            let yh = col(run.samples, |x| x.y_hat);
            if opts.prediction && finite(&yh) {
                let lbl = if many {
                    name("ŷ", run)
                } else {
                    "ŷ (predictor output)".to_string()
                };
                series.push(Series::new(lbl, yh, Style::dotted().color(c.lighten(0.3))));
            }
            if !shared_r || i == 0 {
                let lbl = if shared_r {
                    "r".to_string()
                } else {
                    name("r", run)
                };
                series.push(Series::new(
                    lbl,
                    col(run.samples, |x| x.r),
                    Style::dashed().width(1).color(Rgb::GREY),
                ));
            }
        }
        panels.push(Panel::new(opts.y_label.clone(), series));
    }
    if opts.input {
        let series = runs
            .iter()
            .enumerate()
            .map(|(i, run)| {
                Series::new(
                    name("u", run),
                    col(run.samples, |x| x.u),
                    Style::line().color(Rgb::palette(i)),
                )
            })
            .collect();
        panels.push(Panel::new(opts.u_label.clone(), series));
    }
    if opts.error {
        let series: Vec<Series> = runs
            .iter()
            .enumerate()
            .map(|(i, run)| {
                Series::new(
                    name("e_y = ŷ − y", run),
                    col(run.samples, |x| x.e_y),
                    Style::line().color(Rgb::palette(i)),
                )
            })
            .filter(|s| finite(&s.points))
            .collect();
        if !series.is_empty() {
            panels.push(Panel::new(opts.e_label.clone(), series));
        }
    }
    // Disturbance steps of the first run (none marked when d changes at more than a few
    // samples: a ramp, sine or noise disturbance, not steps).
    let mut steps: Vec<(f64, f64)> = runs[0]
        .samples
        .windows(2)
        .filter(|w| w[1].d != w[0].d)
        .map(|w| (w[1].t, w[1].d))
        .collect();
    if steps.len() > 8 {
        steps.clear();
    }
    for (pi, p) in panels.iter_mut().enumerate() {
        for (i, &(t, d)) in steps.iter().enumerate() {
            let lbl = if i == 0 && pi == 0 {
                format!("disturbance step to d = {}", minus(&fmt_g(d)))
            } else {
                String::new()
            };
            p.annotations
                .push(Annotation::vline(t, lbl).styled(Style::dotted().width(1).color(Rgb::BLACK)));
        }
    }
    if panels.is_empty() {
        return Err(Error::invalid(
            "panels",
            "no run has a predictor, so there is no prediction error to draw",
        ));
    }
    let labels: Vec<&str> = runs.iter().map(|r| r.label).collect();
    let caption = format!(
        "{} Runs: {}. Panels: {}.",
        opts.title,
        labels.join(", "),
        panels
            .iter()
            .map(|p| p.y_label.as_str())
            .collect::<Vec<_>>()
            .join("; ")
    );
    Ok(Figure {
        body: FigureBody::Response(ResponseFigure::new(
            opts.title.clone(),
            opts.t_label.clone(),
            panels,
        )),
        caption,
    })
}

/// `N(s)/D(s)·e^(−τs)` with 6 significant digits, descending powers.
pub fn plant_label(plant: &Plant) -> String {
    let poly = |c: &[f64]| -> String {
        let mut out = String::new();
        for (i, &a) in c.iter().enumerate().rev() {
            if a == 0.0 {
                continue;
            }
            let mag = fmt_g(a.abs());
            let sign = if a < 0.0 {
                "−"
            } else if out.is_empty() {
                ""
            } else {
                "+"
            };
            let term = match (i, mag.as_str()) {
                (0, m) => m.to_string(),
                (1, "1") => "s".to_string(),
                (1, m) => format!("{m}s"),
                (_, "1") => format!("s^{i}"),
                (_, m) => format!("{m}s^{i}"),
            };
            if out.is_empty() {
                out = format!("{sign}{term}");
            } else {
                out = format!("{out} {sign} {term}");
            }
        }
        if out.is_empty() { "0".into() } else { out }
    };
    let (n, d) = (plant.num().coeffs(), plant.den().coeffs());
    let num = poly(n);
    let num = if n.iter().filter(|c| **c != 0.0).count() > 1 {
        format!("({num})")
    } else {
        num
    };
    let delay = if plant.delay() > 0.0 {
        format!("·e^(−{}s)", fmt_g(plant.delay()))
    } else {
        String::new()
    };
    format!("{num}/({}){delay}", poly(d))
}

/// A label with typographic minus signs.
fn minus(s: &str) -> String {
    s.replace('-', "−")
}

/// Compact number for labels: up to 6 significant digits, no trailing zeros.
fn fmt_g(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let d = (6 - 1 - x.abs().log10().floor() as i32).clamp(0, 12) as usize;
    let s = format!("{x:.d$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// Spectral abscissa against one mismatch (issue 5, item 2): the curve, σ = 0, the nominal
/// value and every exact boundary with its crossing frequency.
pub fn robustness_chart(
    p: &crate::analysis::robust::ParameterRobustness,
    tau_hat: f64,
) -> ChartSpec {
    use crate::analysis::robust::Mismatch;
    let (title, xl, sym) = match p.parameter {
        Mismatch::Delay => (
            format!("Spectral abscissa against the true delay (τ̂ = {tau_hat})"),
            "true delay τ".to_string(),
            "τ",
        ),
        Mismatch::Pole => (
            "Spectral abscissa against a factor on the unstable pole".to_string(),
            "pole factor a/a₀".to_string(),
            "a/a₀",
        ),
        Mismatch::Gain => (
            "Spectral abscissa against a factor on the plant gain".to_string(),
            "gain factor α/α₀".to_string(),
            "α/α₀",
        ),
    };
    let mut spec = ChartSpec::new(title, xl, "spectral abscissa σ");
    spec.series
        .push(Series::new("σ", p.curve.clone(), Style::line().width(2)));
    spec.annotations.push(Annotation::hline(0.0, ""));
    spec.annotations.push(
        Annotation::vline(p.nominal, format!("nominal {sym} = {:.4}", p.nominal))
            .styled(Style::dotted()),
    );
    for b in &p.boundaries {
        spec.annotations.push(Annotation::vline(
            b.value,
            format!("{sym} = {:.6} (ω = {:.4})", b.value, b.omega),
        ));
    }
    spec
}

/// The curves of [`robustness_chart`] as CSV: `parameter,value,spectral_abscissa`.
pub fn robustness_csv(parts: &[&crate::analysis::robust::ParameterRobustness]) -> String {
    let mut t = crate::report::csv::Table::new(&["parameter", "value", "spectral_abscissa"]);
    for p in parts {
        for (x, s) in &p.curve {
            t.row([p.parameter.name().to_string(), x.to_string(), s.to_string()]);
        }
    }
    t.into_string()
}
