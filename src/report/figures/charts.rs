//! Charts over a parameter: the (τ, k) stability chart and the spectral abscissa against a
//! mismatch.

use super::{Figure, FigureBody, fmt_g};
use crate::error::Result;
use crate::plot::{
    Annotation, ChartSpec, LegendPos, Marker, Raster, Rgb, Series, StabilityChart, Style,
};
use crate::stability::chart::StabilityChartData;
use std::fmt::Write as _;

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
/// [`Error::InvalidParameter`](crate::error::Error::InvalidParameter) when the data's raster
/// sizes disagree.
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

/// Spectral abscissa against one mismatch: the curve, σ = 0, the nominal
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
        Mismatch::Parameter => {
            let n = p.name.as_deref().unwrap_or("parameter");
            (format!("Spectral abscissa against {n}"), n.to_string(), n)
        }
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
            t.row([
                p.name
                    .clone()
                    .unwrap_or_else(|| p.parameter.name().to_string()),
                x.to_string(),
                s.to_string(),
            ]);
        }
    }
    t.into_string()
}
