//! Root maps: characteristic roots in the complex plane.

use std::path::Path;

use num_complex::Complex64;

use super::{Annotation, ChartSpec, LegendPos, Marker, Rgb, Series, Style};
use crate::Result;

/// A labelled set of roots (e.g. "k = 600", "PID of See et al.").
#[derive(Debug, Clone, PartialEq)]
pub struct RootSet {
    /// Legend text.
    pub label: String,
    /// The roots; non-finite ones are skipped.
    pub roots: Vec<Complex64>,
    /// Style; `marker: None` takes the marker cycle (×, ●, ▲, ■, +) and the line is ignored.
    pub style: Style,
}

impl RootSet {
    /// A root set with the default style.
    pub fn new(label: impl Into<String>, roots: Vec<Complex64>) -> RootSet {
        RootSet {
            label: label.into(),
            roots,
            style: Style::default(),
        }
    }
}

/// Options of a root map.
#[derive(Debug, Clone, PartialEq)]
pub struct RootMapOptions {
    /// Title.
    pub title: String,
    /// Real-axis label with units, e.g. `"Re s [1/h]"`.
    pub x_label: String,
    /// Imaginary-axis label with units.
    pub y_label: String,
    /// Draws a dashed vertical line at this spectral abscissa, labelled with its value.
    pub spectral_abscissa: Option<f64>,
    /// Fixed real-axis range; `None`: the roots, 0 and the abscissa, padded.
    pub x_range: Option<(f64, f64)>,
    /// Fixed imaginary-axis range.
    pub y_range: Option<(f64, f64)>,
    /// Legend position.
    pub legend: LegendPos,
    /// Size in pixels.
    pub size: (u32, u32),
}

impl Default for RootMapOptions {
    fn default() -> Self {
        RootMapOptions {
            title: "Characteristic roots".into(),
            x_label: "Re s".into(),
            y_label: "Im s".into(),
            spectral_abscissa: None,
            x_range: None,
            y_range: None,
            legend: LegendPos::Best,
            size: super::DEFAULT_SIZE,
        }
    }
}

/// The chart of a root map: markers per set, the imaginary axis drawn thick, the real axis
/// thin, the spectral abscissa dashed.
///
/// # Errors
/// Never for data; invalid fixed ranges are reported when drawing.
pub fn root_map_spec(sets: &[RootSet], opts: &RootMapOptions) -> Result<ChartSpec> {
    let mut spec = ChartSpec::new(
        opts.title.clone(),
        opts.x_label.clone(),
        opts.y_label.clone(),
    );
    spec.legend = opts.legend;
    spec.size = opts.size;
    spec.x_range = opts.x_range;
    spec.y_range = opts.y_range;
    spec.annotations
        .push(Annotation::hline(0.0, "").styled(Style::line().width(1).color(Rgb::GREY)));
    spec.annotations.push(
        Annotation::vline(0.0, "imaginary axis").styled(Style::line().width(2).color(Rgb::BLACK)),
    );
    for (i, s) in sets.iter().enumerate() {
        let marker = s.style.marker.unwrap_or(Marker::cycle(i));
        let style = Style {
            line: super::LineKind::None,
            marker: Some(marker),
            marker_size: s.style.marker_size.max(5),
            arrows: 0,
            ..s.style.clone()
        };
        let pts = s
            .roots
            .iter()
            .filter(|z| z.re.is_finite() && z.im.is_finite())
            .map(|z| (z.re, z.im))
            .collect();
        spec.series.push(Series::new(s.label.clone(), pts, style));
    }
    if let Some(a) = opts.spectral_abscissa.filter(|a| a.is_finite()) {
        spec.annotations.push(
            Annotation::vline(a, format!("spectral abscissa {:.4}", a))
                .styled(Style::dashed().color(Rgb::RED)),
        );
    }
    Ok(spec)
}

/// Draws a root map into `out` (`.png` → PNG, else SVG).
///
/// # Errors
/// [`crate::Error::InvalidParameter`] for an invalid fixed range; [`crate::Error::Io`] when
/// the file cannot be written.
///
/// # Example
/// ```
/// use delaystab::plot::{root_map_svg, RootMapOptions, RootSet};
/// use num_complex::Complex64;
/// let set = RootSet::new("k = 600", vec![Complex64::new(-0.5, 2.0), Complex64::new(-0.5, -2.0)]);
/// let opts = RootMapOptions { spectral_abscissa: Some(-0.5), ..Default::default() };
/// assert!(root_map_svg(&[set], &opts).unwrap().contains("k = 600"));
/// ```
pub fn root_map(sets: &[RootSet], opts: &RootMapOptions, out: &Path) -> Result<()> {
    super::chart(&root_map_spec(sets, opts)?, out)
}

/// [`root_map`] as an SVG string.
///
/// # Errors
/// As [`root_map`], without the I/O.
pub fn root_map_svg(sets: &[RootSet], opts: &RootMapOptions) -> Result<String> {
    super::chart_svg(&root_map_spec(sets, opts)?)
}
