//! Figures: every kind writes well-formed SVG with its labels, PNG with the right signature
//! and size, and bad data (NaN, ±∞, empty) never panics.

use delaystab::Error;
use delaystab::plot::*;
use num_complex::Complex64;

/// A minimal XML well-formedness check: balanced, properly nested tags, quoted attributes,
/// one root element, only whitespace outside it.
fn assert_well_formed(xml: &str) {
    let mut stack: Vec<String> = Vec::new();
    let mut roots = 0;
    let mut rest = xml;
    while let Some(lt) = rest.find('<') {
        let text = &rest[..lt];
        assert!(!text.contains('>'), "stray '>' in text {text:?}");
        if stack.is_empty() {
            assert!(text.trim().is_empty(), "text outside the root: {text:?}");
        }
        rest = &rest[lt..];
        if rest.starts_with("<?") {
            let e = rest.find("?>").expect("unterminated <?");
            rest = &rest[e + 2..];
            continue;
        }
        if rest.starts_with("<!--") {
            let e = rest.find("-->").expect("unterminated comment");
            rest = &rest[e + 3..];
            continue;
        }
        // Find the closing '>' outside quotes.
        let mut quote = None;
        let mut end = None;
        for (i, ch) in rest.char_indices().skip(1) {
            match (quote, ch) {
                (None, '"' | '\'') => quote = Some(ch),
                (Some(q), c) if c == q => quote = None,
                (None, '>') => {
                    end = Some(i);
                    break;
                }
                (None, '<') => panic!("'<' inside a tag"),
                _ => {}
            }
        }
        let end = end.expect("unterminated tag");
        let tag = &rest[1..end];
        rest = &rest[end + 1..];
        if let Some(name) = tag.strip_prefix('/') {
            let open = stack.pop().expect("closing tag without opening");
            assert_eq!(open, name.trim(), "mis-nested tags");
        } else {
            let name: String = tag
                .chars()
                .take_while(|c| !c.is_whitespace() && *c != '/')
                .collect();
            assert!(!name.is_empty(), "empty tag name");
            if stack.is_empty() {
                roots += 1;
            }
            if !tag.ends_with('/') {
                stack.push(name);
            }
        }
    }
    assert!(stack.is_empty(), "unclosed tags {stack:?}");
    assert!(rest.trim().is_empty(), "trailing text");
    assert_eq!(roots, 1, "exactly one root element");
}

fn check_svg(svg: &str, expect: &[&str]) {
    assert!(svg.len() > 1000, "SVG suspiciously small");
    assert_well_formed(svg);
    for e in expect {
        assert!(svg.contains(e), "SVG lacks {e:?}");
    }
}

/// Width and height from a PNG's IHDR chunk, after checking the signature.
fn png_size(path: &std::path::Path) -> (u32, u32) {
    let b = std::fs::read(path).unwrap();
    assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    assert_eq!(&b[12..16], b"IHDR");
    let w = u32::from_be_bytes(b[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(b[20..24].try_into().unwrap());
    (w, h)
}

/// The paper's CSTR loop, k·G(jω) with G(s) = 0.0646 e^(−0.25 s)/((s − 1.1772)(s² + 10.51 s + 29.26))
/// (Section 4), and the class's loop with other delays for a Fig. 1-like family.
fn cstr_loop(k: f64, tau: f64) -> Vec<(f64, Complex64)> {
    (0..600)
        .map(|i| {
            let w = 10f64.powf(-3.0 + 5.0 * i as f64 / 599.0);
            let s = Complex64::new(0.0, w);
            let g = 0.0646 * (-tau * s).exp() / ((s - 1.1772) * (s * s + 10.51 * s + 29.26));
            (w, k * g)
        })
        .collect()
}

#[test]
fn nyquist_fig4_svg_and_png() {
    let scratch = tempfile::TempDir::new().unwrap();
    let curves = [NyquistCurve::new("k = 600", cstr_loop(600.0, 0.25))];
    let opts = NyquistOptions {
        title: "Nyquist diagram, k = 600 (Fig. 4)".into(),
        ..Default::default()
    };
    let svg = nyquist_svg(&curves, &opts).unwrap();
    check_svg(
        &svg,
        &[
            "k = 600",
            "critical point",
            "mirror image",
            "Re L(jω)",
            "Im L(jω)",
            "Fig. 4",
        ],
    );
    let png = scratch.path().join("nyquist_fig4.png");
    nyquist(&curves, &opts, &png).unwrap();
    assert_eq!(png_size(&png), (800, 500));
    let svgp = scratch.path().join("nyquist_fig4.svg");
    nyquist(&curves, &opts, &svgp).unwrap();
    assert_well_formed(&std::fs::read_to_string(&svgp).unwrap());
}

#[test]
fn nyquist_family_and_pole_on_axis() {
    let scratch = tempfile::TempDir::new().unwrap();
    // Fig. 1-like: the loop around −1 shrinks as the delay grows.
    let curves: Vec<NyquistCurve> = [0.1, 0.25, 0.4, 0.55]
        .iter()
        .map(|&t| NyquistCurve::new(format!("τ = {t}"), cstr_loop(600.0, t)))
        .collect();
    let svg = nyquist_svg(&curves, &NyquistOptions::default()).unwrap();
    check_svg(&svg, &["τ = 0.1", "τ = 0.55"]);
    nyquist(
        &curves,
        &NyquistOptions {
            title: "Fig. 1-like family".into(),
            ..Default::default()
        },
        &scratch.path().join("nyquist_family.png"),
    )
    .unwrap();
    // An integrator: |L| → ∞ as ω → 0; the view must stay near −1, not at 1e6.
    let pts: Vec<(f64, Complex64)> = (0..400)
        .map(|i| {
            let w = 10f64.powf(-6.0 + 8.0 * i as f64 / 399.0);
            let s = Complex64::new(0.0, w);
            (w, 2.0 * (-0.5 * s).exp() / (s * (s + 1.0)))
        })
        .collect();
    let spec = nyquist_spec(
        &[NyquistCurve::new("integrator", pts.clone())],
        &NyquistOptions::default(),
    )
    .unwrap();
    let (x0, x1) = spec.x_range.unwrap();
    let (y0, y1) = spec.y_range.unwrap();
    assert!(
        x0 < -1.0 && x1 > 0.0 && x1 - x0 < 100.0,
        "x range {x0}..{x1}"
    );
    assert!(y1 - y0 < 100.0, "y range {y0}..{y1}");
    nyquist(
        &[NyquistCurve::new("2e^(−0.5s)/(s(s+1))", pts)],
        &NyquistOptions::default(),
        &scratch.path().join("nyquist_integrator.png"),
    )
    .unwrap();
    // Caller limits are honoured, bad ones rejected.
    let o = NyquistOptions {
        x_range: Some((-3.0, 1.0)),
        y_range: Some((-2.0, 2.0)),
        ..Default::default()
    };
    assert_eq!(
        nyquist_spec(&curves, &o).unwrap().x_range,
        Some((-3.0, 1.0))
    );
    let bad = NyquistOptions {
        x_range: Some((1.0, -1.0)),
        ..Default::default()
    };
    assert!(matches!(
        nyquist_svg(&curves, &bad),
        Err(Error::InvalidParameter { .. })
    ));
}

#[test]
fn time_response_panels() {
    let scratch = tempfile::TempDir::new().unwrap();
    let t: Vec<f64> = (0..=1000).map(|i| i as f64 * 0.1).collect();
    let y = Series::new(
        "y, nominal",
        t.iter()
            .map(|&t| (t, 1.0 - (-t / 10.0).exp() * (t / 3.0).cos()))
            .collect(),
        Style::line(),
    );
    let r = Series::new(
        "r",
        t.iter().map(|&t| (t, 1.0)).collect(),
        Style::dashed().color(Rgb::BLACK),
    );
    let u = Series::new(
        "u",
        t.iter().map(|&t| (t, 30.0 * (-t / 8.0).exp())).collect(),
        Style::line(),
    );
    let mut p2 = Panel::new("T_jf deviation [°F]", vec![u]);
    p2.annotations
        .push(Annotation::vline(50.0, "disturbance at 50 h"));
    let fig = ResponseFigure::new(
        "Control performance (Fig. 7)",
        "t [h]",
        vec![Panel::new("C_A [lbmol/ft³]", vec![y, r]), p2],
    );
    let svg = time_response_svg(&fig).unwrap();
    check_svg(
        &svg,
        &[
            "y, nominal",
            "C_A [lbmol/ft³]",
            "T_jf deviation [°F]",
            "t [h]",
            "disturbance at 50 h",
        ],
    );
    let png = scratch.path().join("response.png");
    time_response(&fig, &png).unwrap();
    time_response(&fig, &scratch.path().join("response.svg")).unwrap();
    assert_eq!(png_size(&png), (800, 640));
    // One panel: default size.
    let one = ResponseFigure::new("Error ŷ − y (Fig. 5)", "t [h]", vec![fig.panels[0].clone()]);
    let png1 = scratch.path().join("response1.png");
    time_response(&one, &png1).unwrap();
    assert_eq!(png_size(&png1), (800, 500));
}

#[test]
fn root_map_with_abscissa() {
    let scratch = tempfile::TempDir::new().unwrap();
    let a: Vec<Complex64> = (0..12)
        .flat_map(|i| {
            let z = Complex64::new(-0.4 - 0.6 * (i as f64 + 1.0).ln(), 2.0 + 6.0 * i as f64);
            [z, z.conj()]
        })
        .collect();
    let b: Vec<Complex64> = a.iter().map(|z| z + Complex64::new(-0.7, 0.5)).collect();
    let opts = RootMapOptions {
        title: "Rightmost roots".into(),
        x_label: "Re s [1/h]".into(),
        y_label: "Im s [rad/h]".into(),
        spectral_abscissa: Some(-0.4),
        ..Default::default()
    };
    let sets = [RootSet::new("k = 600", a), RootSet::new("k = 800", b)];
    let svg = root_map_svg(&sets, &opts).unwrap();
    check_svg(
        &svg,
        &[
            "k = 600",
            "k = 800",
            "spectral abscissa -0.4000",
            "Re s [1/h]",
            "imaginary axis",
        ],
    );
    root_map(&sets, &opts, &scratch.path().join("roots.png")).unwrap();
}

/// Exact stable gains of the CSTR loop at τ = 0.25 are 531.9 < k < 925.9 (paper, Corollary 1);
/// here only a stand-in shape is drawn — the test checks the drawing, not the numbers.
fn stability_chart_data() -> StabilityChart {
    let lower: Vec<(f64, f64)> = (0..=100)
        .map(|i| (i as f64 * 0.006, 453.0 + 400.0 * (i as f64 * 0.006).powi(2)))
        .collect();
    let upper: Vec<(f64, f64)> = (0..=100)
        .map(|i| (i as f64 * 0.006, 2000.0 - 2500.0 * i as f64 * 0.006))
        .collect();
    let f_lo = |t: f64| 453.0 + 400.0 * t * t;
    let f_hi = |t: f64| 2000.0 - 2500.0 * t;
    let stable = Raster::from_fn(
        "stable region",
        (0.0, 0.6),
        (0.0, 2500.0),
        120,
        100,
        |t, k| k > f_lo(t) && k < f_hi(t),
    )
    .unwrap();
    StabilityChart {
        title: "Stability chart of the CSTR loop".into(),
        x_label: "delay τ [h]".into(),
        y_label: "gain k [-]".into(),
        boundaries: vec![lower, upper],
        stable: Some(stable),
        annotations: vec![
            Annotation::vline(0.49, "paper's bound τ* = 0.49")
                .styled(Style::dashed().color(Rgb::RED)),
            Annotation::interval(0.25, 531.915, 925.926, "Corollary 1: 531.9 < k < 925.9").styled(
                Style {
                    color: Some(Rgb::palette(0)),
                    ..Annotation::interval(0.0, 0.0, 1.0, "").style
                },
            ),
        ],
        ..Default::default()
    }
}

#[test]
fn stability_chart_shaded() {
    let scratch = tempfile::TempDir::new().unwrap();
    let c = stability_chart_data();
    let svg = stability_chart_svg(&c).unwrap();
    check_svg(
        &svg,
        &[
            "stable region",
            "D-subdivision curves",
            "τ* = 0.49",
            "Corollary 1",
            "delay τ [h]",
            "gain k [-]",
        ],
    );
    stability_chart(&c, &scratch.path().join("stability.png")).unwrap();
    stability_chart(&c, &scratch.path().join("stability.svg")).unwrap();
    // Cells are merged into few rectangles, not one per cell.
    assert!(
        svg.matches("<rect").count() < 1000,
        "{} rects",
        svg.matches("<rect").count()
    );
    // A raster whose flags do not match its size is an error, not a panic.
    let mut bad = c.clone();
    bad.stable.as_mut().unwrap().cells.pop();
    assert!(matches!(
        stability_chart_svg(&bad),
        Err(Error::InvalidParameter { .. })
    ));
}

#[test]
fn region_chart_shaded() {
    let scratch = tempfile::TempDir::new().unwrap();
    let exact: Vec<(f64, f64)> = (0..=50)
        .map(|i| {
            (
                i as f64 * 0.02,
                1.0 - 0.8 * i as f64 * 0.02 + 0.1 * (i as f64 * 0.1).sin(),
            )
        })
        .collect();
    let paper: Vec<(f64, f64)> = (0..=50)
        .map(|i| (i as f64 * 0.02, 1.0 - 0.8 * i as f64 * 0.02))
        .collect();
    let differ = Raster::from_fn(
        "paper and exact disagree",
        (0.0, 1.0),
        (0.0, 1.2),
        100,
        60,
        |z, at| {
            let p = 1.0 - 0.8 * z;
            let e = p + 0.1 * (5.0 * z).sin();
            at > p.min(e) && at < p.max(e)
        },
    )
    .unwrap()
    .color(Rgb::palette(3));
    let c = RegionChart {
        exact: vec![exact],
        paper: vec![paper],
        shaded: vec![differ],
        x_label: "ζ [-]".into(),
        y_label: "a·τ [-]".into(),
        ..Default::default()
    };
    let svg = region_chart_svg(&c).unwrap();
    check_svg(
        &svg,
        &["exact boundary", "paper&apos;s bound", "disagree", "ζ [-]"],
    );
    region_chart(&c, &scratch.path().join("region.png")).unwrap();
}

#[test]
fn line_chart_log_axes() {
    let scratch = tempfile::TempDir::new().unwrap();
    let mut spec = ChartSpec::new("Error decay", "t [h]", "|ŷ − y| [-]");
    spec.y_log = true;
    spec.series.push(Series::new(
        "|e(t)|",
        (0..200)
            .map(|i| (i as f64 * 0.1, (-(i as f64) * 0.1).exp() + 1e-9))
            .collect(),
        Style::line(),
    ));
    spec.series.push(Series::new(
        "bound",
        (0..200)
            .map(|i| (i as f64 * 0.1, 2.0 * (-(i as f64) * 0.08).exp()))
            .collect(),
        Style::dotted(),
    ));
    let svg = chart_svg(&spec).unwrap();
    check_svg(&svg, &["Error decay", "|e(t)|", "bound"]);
    chart(&spec, &scratch.path().join("line_log.png")).unwrap();
    let mut lin = ChartSpec::new("Spectral abscissa", "delay mismatch Δτ [h]", "α [1/h]");
    lin.series.push(Series::new(
        "α(Δτ)",
        (0..50)
            .map(|i| {
                (
                    i as f64 * 0.01 - 0.25,
                    -0.5 + (i as f64 * 0.01 - 0.25).powi(2) * 8.0,
                )
            })
            .collect(),
        Style::line().marker(Marker::Circle),
    ));
    lin.annotations
        .push(Annotation::hline(0.0, "stability limit α = 0"));
    chart(&lin, &scratch.path().join("line.png")).unwrap();
    chart(&lin, &scratch.path().join("line.svg")).unwrap();
    // Log axis with a non-positive fixed range is rejected.
    spec.y_range = Some((0.0, 1.0));
    assert!(matches!(
        chart_svg(&spec),
        Err(Error::InvalidParameter { .. })
    ));
}

#[test]
fn bad_data_never_panics() {
    let scratch = tempfile::TempDir::new().unwrap();
    let nan = f64::NAN;
    let inf = f64::INFINITY;
    // Empty inputs: an empty chart with a note.
    let svg = nyquist_svg(&[], &NyquistOptions::default()).unwrap();
    assert_well_formed(&svg);
    let svg = chart_svg(&ChartSpec::new("empty", "x", "y")).unwrap();
    check_svg(&svg, &["no finite data to plot"]);
    assert_well_formed(&time_response_svg(&ResponseFigure::new("none", "t [h]", vec![])).unwrap());
    assert_well_formed(&root_map_svg(&[], &RootMapOptions::default()).unwrap());
    assert_well_formed(&stability_chart_svg(&StabilityChart::default()).unwrap());
    // NaN and infinities inside the data are skipped.
    let pts = vec![
        (0.1, Complex64::new(nan, 0.0)),
        (1.0, Complex64::new(inf, -inf)),
        (2.0, Complex64::new(-0.5, -0.2)),
        (3.0, Complex64::new(-0.2, -0.1)),
    ];
    assert_well_formed(
        &nyquist_svg(&[NyquistCurve::new("nan", pts)], &NyquistOptions::default()).unwrap(),
    );
    let mut spec = ChartSpec::new("nan", "x", "y");
    spec.series.push(Series::new(
        "s",
        vec![
            (nan, 1.0),
            (0.0, inf),
            (1.0, 2.0),
            (2.0, nan),
            (3.0, 1e300),
            (4.0, -1e300),
            (5.0, 1.0),
        ],
        Style::line().arrows(2),
    ));
    spec.series.push(Series::new(
        "all nan",
        vec![(nan, nan)],
        Style::markers(Marker::Square),
    ));
    assert_well_formed(&chart_svg(&spec).unwrap());
    spec.x_log = true;
    spec.series.push(Series::new(
        "negative",
        vec![(-1.0, 1.0), (0.0, 2.0)],
        Style::line(),
    ));
    assert_well_formed(&chart_svg(&spec).unwrap());
    let roots = RootSet::new(
        "nan",
        vec![Complex64::new(nan, 1.0), Complex64::new(-1.0, inf)],
    );
    assert_well_formed(
        &root_map_svg(
            &[roots],
            &RootMapOptions {
                spectral_abscissa: Some(nan),
                ..Default::default()
            },
        )
        .unwrap(),
    );
    // An unwritable path is an I/O error.
    let file = scratch.path().join("not_a_dir.txt");
    std::fs::write(&file, "x").unwrap();
    assert!(matches!(
        chart(&ChartSpec::new("t", "x", "y"), &file.join("x.svg")),
        Err(Error::Io { .. })
    ));
    // A zero-size figure is rejected.
    let mut tiny = ChartSpec::new("t", "x", "y");
    tiny.size = (0, 10);
    assert!(matches!(
        chart_svg(&tiny),
        Err(Error::InvalidParameter { .. })
    ));
}
