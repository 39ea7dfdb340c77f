//! The data behind the figures: the (τ, k) stability chart against closed forms and the
//! independent gain-set computation, and every figure builder's output (labels, CSV, PNG).

use std::f64::consts::PI;

use delaystab::lti::{Plant, parse_plant};
use delaystab::plot::ChartSpec;
use delaystab::report::figures::*;
use delaystab::sim::model::Loop;
use delaystab::stability::chart::*;
use delaystab::stability::gains::stabilizing_gains;
use delaystab::stability::paper::first_order_interval;
use delaystab::stability::roots::spectral_abscissa;
use num_complex::Complex64;

/// The paper's CSTR transfer function (Section 4).
fn cstr() -> Plant {
    parse_plant("0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)").unwrap()
}

/// The k values where the polylines cross the vertical line τ (linear interpolation).
fn curve_gains_at(curves: &[Vec<(f64, f64)>], tau: f64) -> Vec<f64> {
    let mut ks = Vec::new();
    for c in curves {
        for w in c.windows(2) {
            let (a, b) = (w[0], w[1]);
            if (a.0 - tau) * (b.0 - tau) <= 0.0 && a.0 != b.0 {
                let t = (tau - a.0) / (b.0 - a.0);
                ks.push(a.1 + t * (b.1 - a.1));
            }
        }
    }
    ks
}

/// Source: closed form — for α/(s − a) a root at jω needs k = ±√(a² + ω²)/α and
/// ωτ − arctan(ω/a) = nπ with (−1)ⁿ = sign(αk) (branch 0: τ = arctan(ω/a)/ω).
#[test]
fn first_order_curves_closed_form() {
    let (alpha, a) = (2.0, 1.5);
    let p = Plant::first_order(alpha, a, 0.0).unwrap();
    for w in [0.1, 1.0, 3.0, 20.0] {
        let bp = branch_point(&p, 0, w).unwrap();
        assert!((bp.tau - (w / a).atan() / w).abs() < 1e-12);
        assert!((bp.k - (a * a + w * w).sqrt() / alpha).abs() < 1e-12);
    }
    let opts = ChartOptions::new((0.0, 3.0), (-6.0, 6.0));
    let curves = d_subdivision_curves(&p, &opts).unwrap();
    // The ω = 0 line k = a/α.
    assert!(
        curves
            .iter()
            .any(|c| c.iter().all(|q| (q.1 - a / alpha).abs() < 1e-12))
    );
    let mut checked = 0;
    for c in &curves {
        if c.iter().all(|q| (q.1 - a / alpha).abs() < 1e-12) {
            continue;
        }
        // Interior points are exact samples (the two ends may be clipped interpolations).
        for &(tau, k) in &c[1..c.len() - 1] {
            let w = ((alpha * k).powi(2) - a * a).sqrt();
            let n = ((w * tau - (w / a).atan()) / PI).round();
            assert!(
                (w * tau - (w / a).atan() - n * PI).abs() < 1e-9 * (1.0 + w * tau),
                "({tau}, {k}) off the curve"
            );
            let sign = if (n as i64).rem_euclid(2) == 0 {
                1.0
            } else {
                -1.0
            };
            assert_eq!(sign, k.signum(), "branch sign at ({tau}, {k})");
            checked += 1;
        }
    }
    assert!(checked > 100);
    // Branch 0 ends on the ω = 0 line at τ = 1/a (Lemma 1's bound).
    assert!(
        curves
            .iter()
            .flatten()
            .any(|q| (q.0 - 1.0 / a).abs() < 1e-9 && (q.1 - a / alpha).abs() < 1e-9)
    );
}

/// Source: second algorithm — the interval ends of the certified gain-set search
/// (`stabilizing_gains` at fixed τ) lie on the parametric D-subdivision curves.
#[test]
fn cstr_interval_ends_on_curves() {
    let p = cstr();
    let opts = ChartOptions::new((0.0, 0.8), (0.0, 2500.0));
    let curves = d_subdivision_curves(&p, &opts).unwrap();
    for tau in [0.05, 0.15, 0.25, 0.35, 0.45] {
        let set = stabilizing_gains(&p.with_delay(tau).unwrap()).unwrap();
        assert!(!set.intervals.is_empty(), "τ = {tau}");
        let ks = curve_gains_at(&curves, tau);
        for iv in &set.intervals {
            for end in [iv.lo, iv.hi].into_iter().flatten() {
                let best = ks
                    .iter()
                    .map(|k| (k - end).abs())
                    .fold(f64::INFINITY, f64::min);
                assert!(best < 1e-4 * 2500.0, "τ = {tau}: end {end}, curves {ks:?}");
                // The exact branch point: solve τ_0(ω) = τ by bisection.
                if (end - 533.2).abs() > 1.0 {
                    let (mut lo, mut hi) = (1e-6, 20.0);
                    for _ in 0..200 {
                        let m = 0.5 * (lo + hi);
                        if branch_point(&p, 0, m).unwrap().tau > tau {
                            lo = m;
                        } else {
                            hi = m;
                        }
                    }
                    let k = branch_point(&p, 0, 0.5 * (lo + hi)).unwrap().k;
                    assert!((k - end).abs() < 1e-7 * end, "τ = {tau}: {k} vs {end}");
                }
            }
        }
    }
}

/// Source: ERRATA 2 (τ* = 0.4903; Corollary 1 with α: 533.20 < k < 926.70) — the chart's
/// annotations, and the exact set at τ = 0.25 equals Corollary 1's interval here.
#[test]
fn cstr_chart_annotations() {
    let p = cstr();
    let d = stability_chart_data(
        &p,
        &ChartOptions::new((0.0, 0.8), (0.0, 1500.0)).raster(8, 6),
    )
    .unwrap();
    assert!((d.paper_tau_bound.unwrap() - 0.4903).abs() < 5e-5);
    let c = d.corollary1.unwrap();
    assert_eq!(c.tau, 0.25);
    assert!((c.k1 - 533.20).abs() < 0.01 && (c.k2 - 926.70).abs() < 0.01);
    assert_eq!(d.stable.len(), 48);
    assert!(d.columns.iter().all(|c| c.confirmed == Some(true)));
}

/// Source: closed form (Lemma 1 / Silva et al.) — first-order plant: stable iff τ < 1/a and
/// a/α < k < √(a² + ω²)/α with ωτ = arctan(ω/a); cells near the boundary are skipped.
#[test]
fn first_order_raster_matches_lemma1() {
    let (alpha, a) = (1.0, 1.0);
    let p = Plant::first_order(alpha, a, 0.4).unwrap();
    let opts = ChartOptions::new((0.0, 1.4), (0.0, 3.0))
        .raster(14, 15)
        .unconfirmed();
    let d = stability_chart_data(&p, &opts).unwrap();
    let mut compared = 0;
    for i in 0..d.nx {
        let tau = d.tau_at(i);
        let iv = first_order_interval(alpha, a, tau).unwrap();
        for j in 0..d.ny {
            let k = d.k_at(j);
            let want = iv.is_some_and(|iv| k > iv.k1 && k < iv.k2);
            let margin = iv.map_or(f64::INFINITY, |iv| (k - iv.k1).abs().min((k - iv.k2).abs()));
            if (tau - 1.0).abs() > 0.02 && margin > 0.02 {
                assert_eq!(d.is_stable(i, j), want, "τ = {tau}, k = {k}");
                compared += 1;
            }
        }
    }
    assert!(compared > 150);
}

/// Source: second algorithm — the raster's verdict against the sign of the spectral abscissa
/// (spectral discretisation) on a coarse CSTR grid.
#[test]
fn cstr_raster_matches_spectrum() {
    let p = cstr();
    let opts = ChartOptions::new((0.0, 0.7), (0.0, 1400.0))
        .raster(5, 5)
        .unconfirmed();
    let d = stability_chart_data(&p, &opts).unwrap();
    for i in 0..d.nx {
        for j in 0..d.ny {
            let a = spectral_abscissa(&p.with_delay(d.tau_at(i)).unwrap(), d.k_at(j)).unwrap();
            if a.abs() > 1e-6 {
                assert_eq!(d.is_stable(i, j), a < 0.0, "cell ({i}, {j}): abscissa {a}");
            }
        }
    }
    assert!(d.stable.iter().any(|&s| s) && d.stable.iter().any(|&s| !s));
}

#[test]
fn chart_rejects_bad_windows() {
    let p = cstr();
    for o in [
        ChartOptions::new((0.5, 0.1), (0.0, 1.0)),
        ChartOptions::new((-1.0, 1.0), (0.0, 1.0)),
        ChartOptions::new((0.0, f64::NAN), (0.0, 1.0)),
        ChartOptions::new((0.0, 1.0), (2.0, 2.0)),
        ChartOptions::new((0.0, 1.0), (0.0, 1.0)).raster(0, 5),
    ] {
        assert!(stability_chart_data(&p, &o).is_err(), "{o:?}");
    }
    assert!(branch_point(&p, 0, 0.0).is_err());
    let ((t0, t1), (k0, k1)) = default_window(&p).unwrap();
    assert!(t0 == 0.0 && t1 > 0.49 && k0 <= 0.0 && k1 > 926.7);
}

/// The sampled series of a Nyquist chart whose label starts with `prefix`.
fn series<'a>(spec: &'a ChartSpec, prefix: &str) -> &'a [(f64, f64)] {
    &spec
        .series
        .iter()
        .find(|s| s.label.starts_with(prefix))
        .unwrap_or_else(|| panic!("no series {prefix}"))
        .points
}

/// Where a polyline crosses the real axis with Re < 0 (linear interpolation).
fn negative_axis_crossings(pts: &[(f64, f64)]) -> Vec<f64> {
    pts.windows(2)
        .filter(|w| w[0].1 != 0.0 && w[0].1.signum() != w[1].1.signum())
        .map(|w| {
            let t = w[0].1 / (w[0].1 - w[1].1);
            w[0].0 + t * (w[1].0 - w[0].0)
        })
        .filter(|x| *x < 0.0)
        .collect()
}

/// Source: ERRATA 2 (G's real-axis crossings 0.0018755 and 0.0010791) and the exact gain set
/// (second algorithm): the Fig. 4 curve 600·G(jω)e^(−0.25jω) crosses the negative real axis at
/// −600/k_i for the crossing gains k_i.
#[test]
fn fig4_crossings_are_minus_k_over_ki() {
    let scratch = tempfile::TempDir::new().unwrap();
    let p = cstr();
    let fig = nyquist_figure(&NyquistData::compute(&p, 600.0, None).unwrap()).unwrap();
    let FigureBody::Chart(spec) = &fig.body else {
        panic!("chart expected")
    };
    let pts = series(spec, "k = 600");
    // The ω → 0 end lies on the axis (the crossing at ω = 0), the others are sign changes.
    let mut xs = negative_axis_crossings(pts);
    assert!(pts[0].1.abs() < 1e-2 * pts[0].0.abs());
    xs.push(pts[0].0);
    let set = stabilizing_gains(&p).unwrap();
    let want: Vec<f64> = set
        .crossings
        .iter()
        .filter(|c| c.gain > 0.0)
        .map(|c| -600.0 / c.gain)
        .collect();
    assert!(want.len() >= 2);
    for w in &want {
        // Crossings too close to the origin to be resolved by the plot are not compared.
        if w.abs() < 1e-3 {
            continue;
        }
        assert!(
            xs.iter().any(|x| (x - w).abs() < 1e-4 * w.abs()),
            "{w} not among {xs:?}"
        );
    }
    for published in [-600.0 * 0.0018755, -600.0 * 0.0010791] {
        assert!(xs.iter().any(|x| (x - published).abs() < 1e-3), "{xs:?}");
    }
    let svg = fig.svg().unwrap();
    for label in [
        "k = 600",
        "critical point",
        "real-axis crossings",
        "-1.125",
        "-0.647",
    ] {
        assert!(
            svg.contains(label) || svg.contains(&label.replace('-', "−")),
            "{label}"
        );
    }
    assert!(fig.caption.contains("closed-loop stable"));
    fig.write(&scratch.path().join("fig4.png")).unwrap();
    let csv = fig.csv();
    assert!(csv.starts_with("panel,series,x,y\n") && csv.lines().count() > 4000);
}

/// Source: Lemma 2's derivative condition — the loop from L(0) = −level closes again on the
/// negative axis while τ < 1/a − 2ζ/ω_n, closer to −level as β grows, and vanishes beyond.
#[test]
fn fig1_loop_shrinks_to_extinction() {
    let scratch = tempfile::TempDir::new().unwrap();
    let fam = BetaFamily::fig1();
    let fig = beta_family_nyquist(&fam).unwrap();
    let FigureBody::Chart(spec) = &fig.body else {
        panic!("chart expected")
    };
    let mut prev = f64::INFINITY;
    for m in &fam.members {
        let pts = series(spec, &format!("ω_n = {:.2}", m.wn));
        assert!((pts[0].0 + fam.level).abs() < 1e-3 && pts[0].1.abs() < 1e-2);
        // First crossing after the start, near the start's scale.
        let first = negative_axis_crossings(&pts[1..]).into_iter().next();
        let tau_star = 1.0 / fam.a - 2.0 * m.zeta / m.wn;
        if fam.tau < tau_star {
            let x = first.expect("a loop");
            assert!(x < prev && x > -fam.level, "ω_n = {}: {x}", m.wn);
            prev = x;
        } else {
            // No loop: the next crossing (if any) is far inside, at the delay's spiral.
            assert!(first.is_none_or(|x| x > -0.5 * fam.level), "{first:?}");
        }
    }
    let svg = fig.svg().unwrap();
    for label in [
        "as β grows",
        "ω_n = 5.41",
        "no loop",
        "−1 inside",
        "critical point",
    ] {
        assert!(svg.contains(label), "{label}");
    }
    fig.write(&scratch.path().join("fig1.png")).unwrap();
}

/// Source: the characteristic equation — every plotted root satisfies
/// |D(s) + k N(s)e^(−τs)| ≈ 0 relative to its terms.
#[test]
fn root_map_roots_are_roots() {
    let scratch = tempfile::TempDir::new().unwrap();
    let p = cstr();
    let fig = root_map_figure(&RootMapData::compute(&p, &[600.0, 1000.0], 8).unwrap()).unwrap();
    let FigureBody::Chart(spec) = &fig.body else {
        panic!("chart expected")
    };
    for (k, prefix) in [(600.0, "k = 600"), (1000.0, "k = 1000")] {
        let pts = series(spec, prefix);
        assert!(pts.len() >= 8);
        for &(re, im) in pts {
            let s = Complex64::new(re, im);
            let (d, n) = (p.den().eval_c(s), p.num().eval_c(s) * k * (-0.25 * s).exp());
            assert!((d + n).norm() < 1e-8 * (d.norm() + n.norm()), "{s}");
        }
    }
    let svg = fig.svg().unwrap();
    for label in [
        "k = 600 (stable)",
        "k = 1000 (unstable)",
        "spectral abscissa",
        "Re s",
    ] {
        assert!(svg.contains(label), "{label}");
    }
    fig.write(&scratch.path().join("roots.png")).unwrap();
}

#[test]
fn stability_chart_figure_labels() {
    let scratch = tempfile::TempDir::new().unwrap();
    let p = cstr();
    let d = stability_chart_data(
        &p,
        &ChartOptions::new((0.0, 0.8), (0.0, 1600.0)).raster(40, 40),
    )
    .unwrap();
    let opts = ChartFigureOptions {
        operating_point: Some((0.25, 600.0)),
        tau_label: "delay τ [h]".into(),
        ..Default::default()
    };
    let fig = stability_chart_figure(&d, &opts).unwrap();
    let svg = fig.svg().unwrap();
    std::fs::write(scratch.path().join("chart.svg"), &svg).unwrap();
    for label in [
        "bound τ* = 0.4903",
        "interval: 533.20 &lt; k &lt; 926.70",
        "exactly stable",
        "D-subdivision curves",
        "(τ, k) = (0.25, 600)",
        "delay τ [h]",
    ] {
        assert!(svg.contains(label), "{label}");
    }
    assert!(fig.caption.contains("40 of 40 columns agree"));
    fig.write(&scratch.path().join("chart.png")).unwrap();
}

fn scenario(controller: &str) -> Loop {
    Loop::from_toml_str(&format!(
        r#"
[plant]
transfer = "0.0646/((s-1.1772)*(s^2+10.51*s+29.26))"
delay = 0.25
initial_output = 0.2
[controller]
{controller}
[[input]]
kind = "reference"
at = 0.0
value = 1.0
[[input]]
kind = "disturbance"
at = 6.0
value = -2.0
[simulation]
t_end = 10.0
output_step = 0.02
"#
    ))
    .unwrap()
}

#[test]
fn response_figures_from_samples() {
    let scratch = tempfile::TempDir::new().unwrap();
    let pred = scenario(
        "type = \"predictor\"\ngain = 600.0\npoles = [-1.0, -3.0, -5.0]\nreference_gain = \"unity-dc\"",
    )
    .simulate()
    .unwrap();
    let stat = scenario("type = \"static\"\ngain = 600.0")
        .simulate()
        .unwrap();
    let runs = [
        ResponseRun {
            label: "predictor",
            samples: &pred.samples,
        },
        ResponseRun {
            label: "static k = 600",
            samples: &stat.samples,
        },
    ];
    let opts = ResponseOptions {
        title: "Predictor vs static".into(),
        t_label: "t [h]".into(),
        error: true,
        ..Default::default()
    };
    let fig = response_figure(&runs, &opts).unwrap();
    let FigureBody::Response(r) = &fig.body else {
        panic!("response expected")
    };
    // y & r & ŷ, u, and e_y (the static run has no predictor, so one e_y series).
    assert_eq!(r.panels.len(), 3);
    assert_eq!(r.panels[2].series.len(), 1);
    let svg = fig.svg().unwrap();
    for label in [
        "y, predictor",
        "ŷ, predictor",
        "u, static k = 600",
        "e_y = ŷ − y, predictor",
        "disturbance step to d = −2",
        "t [h]",
    ] {
        assert!(svg.contains(label), "{label}");
    }
    let csv = fig.csv();
    assert!(csv.lines().count() > 5 * 500);
    fig.write(&scratch.path().join("response.png")).unwrap();
    // Only the error panel, as in Fig. 5; and an error when nothing can be drawn.
    let e_only = ResponseOptions {
        output: false,
        input: false,
        error: true,
        ..Default::default()
    };
    assert!(response_figure(&runs[..1], &e_only).is_ok());
    assert!(response_figure(&runs[1..], &e_only).is_err());
    assert!(response_figure(&[], &ResponseOptions::default()).is_err());
}

/// A column centred exactly on τ* = 1/a − 2ζ/ω_n (a double root at s = 0 for k = −1/G(0)):
/// the chart still comes out, evaluated a hair away. Source: ERRATA 2 (τ* = 0.4903).
#[test]
fn chart_survives_a_column_at_tau_star() {
    let p = cstr();
    let ts = 1.0 / 1.1772 - 10.51 / 29.26;
    let d = stability_chart_data(
        &p,
        &ChartOptions::new((0.0, 1.6 * ts), (0.0, 1500.0))
            .raster(20, 4)
            .unconfirmed(),
    )
    .unwrap();
    assert!((d.columns[12].tau - ts).abs() < 1e-6 * ts);
}

/// Source: the paper's printed transfer function (Section 4), expanded by hand.
#[test]
fn plant_labels_are_compact() {
    assert_eq!(
        plant_label(&cstr()),
        "0.0646/(s^3 + 9.3328s^2 + 16.8876s − 34.4449)·e^(−0.25s)"
    );
    assert_eq!(
        plant_label(&Plant::first_order(2.0, 1.0, 0.0).unwrap()),
        "2/(s − 1)"
    );
}
