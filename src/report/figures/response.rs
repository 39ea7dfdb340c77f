//! Time responses (Figs. 5–7).

use super::{Figure, FigureBody, fmt_g, minus};
use crate::error::Param;
use crate::error::{Error, Result};
use crate::plot::{Annotation, Panel, ResponseFigure, Rgb, Series, Style};
use crate::sim::run::Sample;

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
        return Err(Error::invalid(Param::Runs, "give at least one run"));
    }
    if !(opts.output || opts.input || opts.error) {
        return Err(Error::invalid(Param::Panels, "select at least one panel"));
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
            Param::Panels,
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
