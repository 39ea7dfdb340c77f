//! Figures that hide nothing: for every chart the library draws — the
//! report's figures (Figs. 1 and 4–7, the stability chart, the root map, the region chart,
//! robustness and basin charts) and the command line's (Nyquist, roots, Bode, locus, PID
//! region, region map) — no legend or text-label box covers a plotted point, and no two boxes
//! overlap.
//!
//! The check is independent of the placement code: it maps the figure's own data to pixels
//! with the layout's plotting area and axis ranges (its own linear/log formula), samples every
//! drawn line segment at least once per pixel, and tests each sample and marker against the
//! boxes the drawing reported.

use delaystab::design::pid_region::{PidLoop, Plane, RegionOptions, pid_region};
use delaystab::freq::bode::bode;
use delaystab::lti::parse_plant;
use delaystab::plot::{
    BodeFigure, ChartLayout, ChartSpec, LineKind, PxRect, ResponseFigure, Series, Shape,
    bode_layout, chart_layout, locus_spec, time_response_layout,
};
use delaystab::report::figures::{FigureBody, NyquistData, RootMapData, nyquist_figure};
use delaystab::report::pid_section::pid_region_chart;
use delaystab::report::region_figures::{region_map_chart, region_theta_chart};
use delaystab::stability::locus::{LocusOptions, root_locus};
use delaystab::stability::region::region_sweep;

const CSTR: &str = "0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)";

/// What one panel plots: lines (polylines) and marked points, in data units.
#[derive(Default)]
struct Drawn {
    lines: Vec<Vec<(f64, f64)>>,
    marks: Vec<(f64, f64)>,
}

/// The lines and marks of a chart spec (series and annotations), as the figure draws them.
fn drawn(series: &[Series], annotations: &[delaystab::plot::Annotation], l: &ChartLayout) -> Drawn {
    let mut d = Drawn::default();
    for s in series {
        if s.style.line != LineKind::None {
            d.lines.push(s.points.clone());
        }
        if s.style.marker.is_some() {
            d.marks.extend(s.points.iter().copied());
        }
    }
    for a in annotations {
        match &a.shape {
            Shape::VLine(x) => d.lines.push(vec![(*x, l.y.lo), (*x, l.y.hi)]),
            Shape::HLine(y) => d.lines.push(vec![(l.x.lo, *y), (l.x.hi, *y)]),
            Shape::Segment(p, q) => {
                d.lines.push(vec![*p, *q]);
                if a.style.marker.is_some() {
                    d.marks.extend([*p, *q]);
                }
            }
            Shape::Point(p) => d.marks.push(*p),
            Shape::VBand(..) | Shape::Text(..) => {}
        }
    }
    d
}

/// Data → pixels of the layout's plotting area (y down), written here independently.
fn px(l: &ChartLayout, p: (f64, f64)) -> Option<(f64, f64)> {
    let t = |lo: f64, hi: f64, log: bool, v: f64| -> Option<f64> {
        if !v.is_finite() || (log && v <= 0.0) || v.abs() > 1e250 {
            return None;
        }
        Some(if log {
            (v.ln() - lo.ln()) / (hi.ln() - lo.ln())
        } else {
            (v - lo) / (hi - lo)
        })
    };
    let u = t(l.x.lo, l.x.hi, l.x.log, p.0)?;
    let v = t(l.y.lo, l.y.hi, l.y.log, p.1)?;
    Some((
        l.plot.x0 + u * (l.plot.x1 - l.plot.x0),
        l.plot.y1 - v * (l.plot.y1 - l.plot.y0),
    ))
}

/// Problems of one panel: a box over a plotted pixel, or two boxes overlapping.
fn problems(name: &str, d: &Drawn, l: &ChartLayout) -> Vec<String> {
    let boxes: Vec<PxRect> = l.boxes();
    let mut out = Vec::new();
    let on_plot = |q: (f64, f64)| l.plot.contains(q, 0.0);
    let hit = |q: (f64, f64)| boxes.iter().position(|b| b.contains(q, 0.0));
    let mut report = |what: String| {
        if out.len() < 5 {
            out.push(format!("{name}: {what}"));
        }
    };
    for line in &d.lines {
        for w in line.windows(2) {
            let (Some(a), Some(b)) = (px(l, w[0]), px(l, w[1])) else {
                continue;
            };
            let n = ((b.0 - a.0).hypot(b.1 - a.1).ceil() as usize).clamp(1, 20_000);
            for k in 0..=n {
                let t = k as f64 / n as f64;
                let q = (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
                if on_plot(q)
                    && let Some(i) = hit(q)
                {
                    report(format!("box {i} {:?} covers the line at {q:?}", boxes[i]));
                    break;
                }
            }
        }
    }
    for m in &d.marks {
        if let Some(q) = px(l, *m)
            && on_plot(q)
            && let Some(i) = hit(q)
        {
            report(format!("box {i} {:?} covers the marker at {q:?}", boxes[i]));
        }
    }
    for (i, a) in boxes.iter().enumerate() {
        for b in &boxes[i + 1..] {
            if a.intersects(b) {
                report(format!("boxes {a:?} and {b:?} overlap"));
            }
        }
    }
    out
}

fn check_chart(name: &str, spec: &ChartSpec) -> Vec<String> {
    let l = chart_layout(spec).unwrap();
    let d = drawn(&spec.series, &spec.annotations, &l);
    let mut p = problems(name, &d, &l);
    // Every label whose anchor is inside the axes got a box.
    let texts = spec
        .annotations
        .iter()
        .filter(|a| match &a.shape {
            Shape::Text(q, _) => px(&l, *q).is_some_and(|q| l.plot.contains(q, 0.5)),
            _ => false,
        })
        .count();
    if l.labels.len() != texts {
        p.push(format!(
            "{name}: {} labels drawn of {texts}",
            l.labels.len()
        ));
    }
    let labelled = spec.series.iter().any(|s| !s.label.is_empty());
    if labelled && l.legend.is_none() && spec.legend != delaystab::plot::LegendPos::Hidden {
        p.push(format!("{name}: no legend"));
    }
    p
}

fn check_response(name: &str, fig: &ResponseFigure) -> Vec<String> {
    let ls = time_response_layout(fig).unwrap();
    assert_eq!(ls.len(), fig.panels.len().max(1));
    fig.panels
        .iter()
        .zip(&ls)
        .enumerate()
        .flat_map(|(i, (p, l))| {
            problems(
                &format!("{name} panel {i}"),
                &drawn(&p.series, &p.annotations, l),
                l,
            )
        })
        .collect()
}

#[test]
fn report_figures_hide_no_data() {
    let r = delaystab::report::reproduce::compute().unwrap();
    let mut bad = Vec::new();
    let mut checked = 0;
    for f in &r.figures {
        let name = f.file.svg.as_str();
        match &f.figure.body {
            FigureBody::Chart(spec) => bad.extend(check_chart(name, spec)),
            FigureBody::Response(fig) => bad.extend(check_response(name, fig)),
            FigureBody::Svg(_) => continue,
        }
        checked += 1;
    }
    assert!(checked >= 12, "only {checked} figures checked");
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

#[test]
fn command_line_figures_hide_no_data() {
    let p = parse_plant(CSTR).unwrap();
    let mut bad = Vec::new();
    // Nyquist at the paper's gain.
    if let FigureBody::Chart(s) = nyquist_figure(&NyquistData::compute(&p, 600.0, None).unwrap())
        .unwrap()
        .body
    {
        bad.extend(check_chart("nyquist", &s));
    }
    // Root map at three gains.
    let rm = RootMapData::compute(&p, &[400.0, 600.0, 900.0], 8).unwrap();
    if let FigureBody::Chart(s) = delaystab::report::figures::root_map_figure(&rm)
        .unwrap()
        .body
    {
        bad.extend(check_chart("roots", &s));
    }
    // Root locus with its crossing labels.
    let l = root_locus(
        &p,
        &LocusOptions {
            k_min: 0.0,
            k_max: 1500.0,
            points: 120,
            count: 6,
        },
    )
    .unwrap();
    bad.extend(check_chart("locus", &locus_spec(&l, "Root locus").unwrap()));
    // Bode: both panels, from the data the figure is built from.
    let b = bode(&p, 600.0, 0.01, 100.0, 300).unwrap();
    let fig = BodeFigure::new("Bode", &b);
    let ls = bode_layout(&fig).unwrap();
    assert_eq!(ls.len(), 2);
    let mag: Vec<(f64, f64)> = b.points.iter().map(|q| (q.omega, q.magnitude_db)).collect();
    let ph: Vec<(f64, f64)> = b.points.iter().map(|q| (q.omega, q.phase_deg)).collect();
    for (i, (curve, level)) in [(mag, 0.0), (ph, -180.0)].into_iter().enumerate() {
        let d = Drawn {
            lines: vec![curve, vec![(ls[i].x.lo, level), (ls[i].x.hi, level)]],
            marks: Vec::new(),
        };
        bad.extend(problems(&format!("bode panel {i}"), &d, &ls[i]));
    }
    // The exact PID region of the paper's plant at kp = 108 (Fig. 7's PID).
    let lp = PidLoop::alone(&p).unwrap();
    let set = pid_region(&lp, Plane::KiKd { kp: 108.0 }, &RegionOptions::default()).unwrap();
    bad.extend(check_chart(
        "pid region",
        &pid_region_chart(&set, "PID region", &[("Fig. 7", [0.3, 0.8])]).unwrap(),
    ));
    // Region charts of a small grid (the θ chart with its ω_n/a labels, and the map).
    let g = region_sweep(0.0..=1.5, 1.0..=10.0, 31, 4, &|_, _| {}).unwrap();
    bad.extend(check_chart(
        "region",
        &region_theta_chart(&g).unwrap().spec(),
    ));
    bad.extend(check_chart(
        "region map",
        &region_map_chart(&g).unwrap().spec(),
    ));
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

/// A chart whose curves fill every corner: the legend goes under the plotting area, not on
/// the data (the case of Fig. 6 before).
#[test]
fn a_full_chart_puts_its_legend_outside() {
    let mut spec = ChartSpec::new("full", "x", "y");
    for k in 0..12 {
        let pts = (0..=400)
            .map(|i| {
                let x = i as f64 / 400.0;
                (
                    x,
                    ((k as f64 + 1.0) * 7.0 * x).sin() * 0.5 + k as f64 / 11.0,
                )
            })
            .collect();
        spec.series.push(Series::new(
            format!("a long legend entry for curve number {k}"),
            pts,
            delaystab::plot::Style::line(),
        ));
    }
    let l = chart_layout(&spec).unwrap();
    let legend = l.legend.expect("a legend");
    assert!(legend.y0 >= l.plot.y1, "{legend:?} vs {:?}", l.plot);
    assert!(check_chart("full", &spec).is_empty());
}

/// The checker itself finds a box laid over a line and two overlapping boxes (so the tests
/// above can fail).
#[test]
fn the_checker_sees_a_covered_line() {
    use delaystab::plot::AxisLayout;
    let l = ChartLayout {
        plot: PxRect::at(50.0, 20.0, 400.0, 300.0),
        x: AxisLayout {
            lo: 0.0,
            hi: 1.0,
            log: false,
        },
        y: AxisLayout {
            lo: 0.0,
            hi: 1.0,
            log: false,
        },
        legend: Some(PxRect::at(300.0, 30.0, 140.0, 60.0)),
        labels: vec![PxRect::at(60.0, 250.0, 50.0, 20.0)],
    };
    // y = x passes through pixel (50 + 400·0.85, 320 − 300·0.85) = (390, 65), in the legend;
    // the marker (0.05, 0.2) is at pixel (70, 260), in the label.
    let d = Drawn {
        lines: vec![vec![(0.0, 0.0), (1.0, 1.0)]],
        marks: vec![(0.05, 0.2)],
    };
    let p = problems("synthetic", &d, &l);
    assert!(p.iter().any(|m| m.contains("covers the line")), "{p:?}");
    assert!(p.iter().any(|m| m.contains("covers the marker")), "{p:?}");
    let clear = Drawn {
        lines: vec![vec![(0.0, 0.5), (0.5, 0.5)]],
        marks: Vec::new(),
    };
    assert!(problems("clear", &clear, &l).is_empty());
}
