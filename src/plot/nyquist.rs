//! Nyquist diagrams of a loop `L(jω) = k·G(jω)` (the paper's Figs. 1 and 4).

use std::path::Path;

use num_complex::Complex64;

use super::draw::{self, check_range};
use super::{Annotation, ChartSpec, LegendPos, LineKind, Marker, Rgb, Series, Style};
use crate::Result;

/// One Nyquist curve: the loop's frequency response at positive frequencies.
#[derive(Debug, Clone, PartialEq)]
pub struct NyquistCurve {
    /// Legend text, e.g. `"k = 600"` or `"β = 2"`.
    pub label: String,
    /// `(ω, L(jω))` in order of increasing ω > 0, with `L = k·G` already multiplied in.
    pub points: Vec<(f64, Complex64)>,
    /// Style (the colour defaults to the palette; arrows default to 3 if left at 0).
    pub style: Style,
}

impl NyquistCurve {
    /// A curve with the default style.
    pub fn new(label: impl Into<String>, points: Vec<(f64, Complex64)>) -> NyquistCurve {
        NyquistCurve {
            label: label.into(),
            points,
            style: Style::line(),
        }
    }
}

/// Options of a Nyquist diagram.
#[derive(Debug, Clone, PartialEq)]
pub struct NyquistOptions {
    /// Title.
    pub title: String,
    /// Draw the mirror image (ω < 0) dashed and lighter.
    pub mirror: bool,
    /// Direction arrows per curve (increasing ω); the mirror gets as many, lighter.
    pub arrows: usize,
    /// Fixed real-axis range; `None` for automatic.
    pub x_range: Option<(f64, f64)>,
    /// Fixed imaginary-axis range; `None` for automatic.
    pub y_range: Option<(f64, f64)>,
    /// Automatic limits ignore points farther than `clip_factor × median |L|` from the origin
    /// (at least 2.5), so poles on the imaginary axis do not squash the picture.
    pub clip_factor: f64,
    /// Legend position.
    pub legend: LegendPos,
    /// Size in pixels.
    pub size: (u32, u32),
}

impl Default for NyquistOptions {
    fn default() -> Self {
        NyquistOptions {
            title: "Nyquist diagram".into(),
            mirror: true,
            arrows: 3,
            x_range: None,
            y_range: None,
            clip_factor: 4.0,
            legend: LegendPos::Best,
            size: super::DEFAULT_SIZE,
        }
    }
}

/// The chart of a Nyquist diagram (to adjust before drawing with [`super::chart`]).
///
/// Automatic limits: the box around every finite point with `|L| ≤ R`,
/// `R = max(2.5, clip_factor · median |L|)`, together with the origin and −1, padded by 8 %;
/// the rest is clipped at the axes.
///
/// # Errors
/// [`crate::Error::InvalidParameter`] for an invalid fixed range.
pub fn nyquist_spec(curves: &[NyquistCurve], opts: &NyquistOptions) -> Result<ChartSpec> {
    let mut spec = ChartSpec::new(opts.title.clone(), "Re L(jω)", "Im L(jω)");
    spec.legend = opts.legend;
    spec.size = opts.size;
    let mut pts: Vec<Vec<(f64, f64)>> = Vec::new();
    // Mirrors first so the ω > 0 curves are drawn on top; the mirror's legend entry last.
    let mut mirrors = Vec::new();
    let mut mains = Vec::new();
    for (i, c) in curves.iter().enumerate() {
        let color = c.style.color.unwrap_or(Rgb::palette(i));
        let xy: Vec<(f64, f64)> = c.points.iter().map(|(_, l)| (l.re, l.im)).collect();
        pts.push(xy.clone());
        let arrows = if c.style.arrows == 0 {
            opts.arrows
        } else {
            c.style.arrows
        };
        // For ω < 0 the curve is the conjugate, travelled from ω = −∞ towards 0.
        let m: Vec<(f64, f64)> = xy.iter().rev().map(|&(x, y)| (x, -y)).collect();
        let mstyle = Style {
            color: Some(color.lighten(0.5)),
            line: LineKind::Dashed,
            arrows,
            marker: None,
            ..c.style.clone()
        };
        mirrors.push(Series::new("", m, mstyle));
        mains.push(Series::new(
            c.label.clone(),
            xy,
            Style {
                color: Some(color),
                arrows,
                ..c.style.clone()
            },
        ));
    }
    if opts.mirror {
        let legend = mirrors.first().map(|m| Series {
            label: "mirror image, ω < 0".into(),
            points: Vec::new(),
            ..m.clone()
        });
        spec.series.extend(mirrors);
        spec.series.extend(mains);
        spec.series.extend(legend);
    } else {
        spec.series.extend(mains);
    }
    spec.annotations
        .push(Annotation::hline(0.0, "").styled(Style::line().width(1).color(Rgb::GREY)));
    spec.annotations
        .push(Annotation::vline(0.0, "").styled(Style::line().width(1).color(Rgb::GREY)));
    spec.annotations.push(
        Annotation::point((-1.0, 0.0), "critical point −1").styled(Style {
            marker_size: 7,
            width: 3,
            ..Style::markers(Marker::Plus).color(Rgb::RED)
        }),
    );
    let (x_auto, y_auto) = nyquist_limits(&pts, opts.clip_factor);
    spec.x_range = Some(match opts.x_range {
        Some(r) => check_range(crate::error::Param::XRange, r, false)?,
        None => x_auto,
    });
    spec.y_range = Some(match opts.y_range {
        Some(r) => check_range(crate::error::Param::YRange, r, false)?,
        None => y_auto,
    });
    Ok(spec)
}

/// The automatic limits of [`nyquist_spec`]: the scale of a curve is the largest |Re L| at
/// which it meets the real axis (gentle crossings only, so jumps through poles on the
/// imaginary axis do not count; the ω → 0 end counts when it lies on the axis), else the
/// median |L|.
fn nyquist_limits(curves: &[Vec<(f64, f64)>], clip_factor: f64) -> ((f64, f64), (f64, f64)) {
    let finite = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite();
    let cf = if clip_factor.is_finite() && clip_factor > 0.0 {
        clip_factor
    } else {
        4.0
    };
    let mut scale = 0.0f64;
    let mut any_cross = false;
    let mut mags: Vec<f64> = Vec::new();
    for c in curves {
        mags.extend(c.iter().filter(|p| finite(p)).map(|p| p.0.hypot(p.1)));
        if let Some(first) = c.iter().find(|p| finite(p))
            && first.1.abs() <= 1e-3 * first.0.abs()
        {
            scale = scale.max(first.0.abs());
            any_cross = true;
        }
        for w in c.windows(2) {
            let (a, b) = (w[0], w[1]);
            if !(finite(&a) && finite(&b)) || a.1.signum() == b.1.signum() || a.1 == b.1 {
                continue;
            }
            let gentle = |p: (f64, f64)| p.1.abs() <= 10.0 * p.0.abs().max(1.0);
            if gentle(a) && gentle(b) {
                let t = a.1 / (a.1 - b.1);
                scale = scale.max((a.0 + t * (b.0 - a.0)).abs());
                any_cross = true;
            }
        }
    }
    if !any_cross {
        mags.sort_by(|a, b| a.total_cmp(b));
        scale = if mags.is_empty() {
            1.0
        } else {
            mags[mags.len() / 2]
        };
    }
    let r = (cf * scale).max(2.5);
    let mut xs = vec![-1.0, 0.0];
    let mut ys = vec![0.0];
    for &(x, y) in curves
        .iter()
        .flatten()
        .filter(|p| finite(p) && p.0.hypot(p.1) <= r)
    {
        xs.push(x);
        ys.push(y);
        ys.push(-y);
    }
    let x = draw::auto_range(&xs, false, 0.08).unwrap_or((-2.0, 1.0));
    let y = draw::auto_range(&ys, false, 0.08).unwrap_or((-1.0, 1.0));
    (x, y)
}

/// Draws a Nyquist diagram into `out` (`.png` → PNG, else SVG): each curve with arrows in the
/// direction of increasing ω, its mirror image for ω < 0 dashed and lighter, the axes, and
/// the critical point −1.
///
/// # Errors
/// As [`nyquist_spec`]; [`crate::Error::Io`] when the file cannot be written.
///
/// # Example
/// ```
/// use delaystab::plot::{nyquist_svg, NyquistCurve, NyquistOptions};
/// use num_complex::Complex64;
/// // L(s) = 2/(s + 1): a circle through 2 and 0.
/// let pts = (0..200).map(|i| {
///     let w = 10f64.powf(-2.0 + 4.0 * i as f64 / 199.0);
///     (w, Complex64::new(2.0, 0.0) / Complex64::new(1.0, w))
/// }).collect();
/// let svg = nyquist_svg(&[NyquistCurve::new("k = 2", pts)], &NyquistOptions::default()).unwrap();
/// assert!(svg.contains("k = 2"));
/// ```
pub fn nyquist(curves: &[NyquistCurve], opts: &NyquistOptions, out: &Path) -> Result<()> {
    super::chart(&nyquist_spec(curves, opts)?, out)
}

/// [`nyquist`] as an SVG string.
///
/// # Errors
/// As [`nyquist_spec`].
pub fn nyquist_svg(curves: &[NyquistCurve], opts: &NyquistOptions) -> Result<String> {
    super::chart_svg(&nyquist_spec(curves, opts)?)
}
