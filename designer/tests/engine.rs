//! The designer's answers against independent sources: closed forms (Lemma 1, a delay-free
//! first-order response, the delay bound of a static first-order loop), the separation of the
//! predictor's spectrum (paper eq. 15) checked against the scalar quasi-polynomial, and the
//! scenario export read back by the library.

use delaystab_designer::engine::{self, Uncached};
use delaystab_designer::input::*;

const CSTR: &str = "0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)";

fn design(form: PlantForm, text: &str, kind: ControllerKind, k: f64) -> DesignInput {
    DesignInput {
        plant: PlantInput {
            form,
            text: text.into(),
        },
        controller: ControllerInput {
            kind,
            gain: k,
            poles: vec![],
            model_delay: None,
            pid: None,
        },
        delay: None,
        horizon: None,
        disturbance: None,
        seq: None,
        nyquist_key: None,
        grid_key: None,
    }
}

fn num(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or(f64::NAN)
}

/// Source: the paper's Lemma 1 for α/(s − a)·e^(−τs): a/α < k < √(a² + ω²)/α with
/// tan(ωτ) = ω/a, ω ∈ (0, π/(2τ)); solved here by bisection.
#[test]
fn gain_track_is_lemma_1_for_a_first_order_plant() {
    let (alpha, a, tau) = (2.0, 1.0, 0.5);
    let (mut lo, mut hi) = (1e-9, std::f64::consts::FRAC_PI_2 / tau - 1e-12);
    for _ in 0..200 {
        let w = 0.5 * (lo + hi);
        if (w * tau).tan() - w / a < 0.0 {
            lo = w;
        } else {
            hi = w;
        }
    }
    let w = 0.5 * (lo + hi);
    let k_hi = (a * a + w * w).sqrt() / alpha;
    let i = design(
        PlantForm::FirstOrder,
        "2,1,0.5",
        ControllerKind::Static,
        1.0,
    );
    let d = engine::design(&i).unwrap();
    let e = engine::evaluate(&d, None, &Uncached).unwrap();
    assert_eq!(e.gain_set.len(), 1);
    assert!((num(&e.gain_set[0].lo) - a / alpha).abs() < 1e-9);
    assert!((num(&e.gain_set[0].hi) - k_hi).abs() < 1e-9 * k_hi);
    // The gain margin (second request) is the set over k, as factors.
    let gm = engine::robustness(&d, None)
        .unwrap()
        .margins
        .gain_margin
        .unwrap();
    assert!((num(&gm.hi) - k_hi).abs() < 1e-9 * k_hi);
    assert!(e.verdict.unwrap().stable);
}

/// Source: 1/(s − 1) with u = r − 2y is stable iff τ < arccos(1/2)/√3 = π/(3√3) (the
/// characteristic equation s − 1 + 2e^(−sτ) = 0 at s = jω: cos ωτ = 1/2, ω = √3).
#[test]
fn delay_range_is_the_closed_form_bound() {
    let i = design(
        PlantForm::FirstOrder,
        "1,1,0.1",
        ControllerKind::Static,
        2.0,
    );
    let d = engine::design(&i).unwrap();
    let bound = std::f64::consts::PI / (3.0 * 3f64.sqrt());
    // The slider track: the delay scan.
    let rb = engine::robustness(&d, Some(3)).unwrap();
    let r = rb.delay_range.unwrap();
    assert!((num(&r.hi) - bound).abs() < 1e-9, "{r:?}");
    assert_eq!(num(&r.lo), 0.0);
    assert_eq!(rb.seq, Some(3));
    // The verdict line: the frequency-domain delay margin.
    assert_eq!(rb.margins.basis, "static_loop");
    let dm = rb.margins.delay_margin.unwrap().as_f64().unwrap();
    assert!((dm - (bound - 0.1)).abs() < 1e-9);
}

/// Source: closed form y(t) = 1 − e^(−t) of y' = y + (1 − 2y) (1/(s − 1), k = 2, no delay).
#[test]
fn step_response_matches_the_closed_form() {
    let mut i = design(
        PlantForm::Expression,
        "1/(s-1)",
        ControllerKind::Static,
        2.0,
    );
    i.horizon = Some(5.0);
    let e = engine::evaluate(&engine::design(&i).unwrap(), None, &Uncached).unwrap();
    let r = e.response.as_ref().unwrap();
    let t = r.t.as_ref().unwrap();
    assert_eq!(t.len(), engine::RESPONSE_SAMPLES + 1);
    let worst = t
        .iter()
        .zip(&r.y)
        .map(|(t, y)| (y - (1.0 - (-t).exp())).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-5, "{worst}");
    assert!((e.verdict.as_ref().unwrap().spectral_abscissa + 1.0).abs() < 1e-12);
}

/// Source: the nominal predictor scheme's spectrum is eig(A − BF) ∪ roots of the static loop
/// with k (paper eq. 15); the designer computes it from the probed delay equation of the
/// whole loop, compared here with the scalar quasi-polynomial of the static loop.
#[test]
fn predictor_spectrum_separates() {
    let mut i = design(
        PlantForm::Expression,
        CSTR,
        ControllerKind::Predictor,
        600.0,
    );
    i.controller.poles = [-1.0, -3.0, -5.0]
        .iter()
        .map(|&re| Pole { re, im: 0.0 })
        .collect();
    let e = engine::evaluate(&engine::design(&i).unwrap(), None, &Uncached).unwrap();
    let p = delaystab::lti::parse_plant(CSTR).unwrap();
    let s = delaystab::stability::roots::spectral_abscissa(&p, 600.0).unwrap();
    assert!(s > -1.0);
    assert!(
        (e.verdict.as_ref().unwrap().spectral_abscissa - s).abs() < 1e-7,
        "{} vs {s}",
        e.verdict.as_ref().unwrap().spectral_abscissa
    );
    for pole in [-1.0, -3.0, -5.0] {
        assert!(
            e.roots
                .iter()
                .any(|r| (r.re - pole).abs() < 1e-6 && r.im.abs() < 1e-6)
                || e.roots.iter().filter(|r| r.re > pole).count() >= engine::LOOP_ROOT_COUNT,
            "pole {pole} missing"
        );
    }
    assert_eq!(e.feedback_gain.as_ref().map(Vec::len), Some(3));
    assert_eq!(e.chart_point, Some([0.25, 600.0]));
}

/// The verdict flips where the exact set ends (README: 533.202353 < k < 926.697179), and the
/// rightmost root moves right as k leaves the set.
#[test]
fn paper_plant_verdict_flips_at_the_set() {
    let at = |k| {
        let i = design(PlantForm::Expression, CSTR, ControllerKind::Static, k);
        engine::evaluate(&engine::design(&i).unwrap(), None, &Uncached).unwrap()
    };
    let (a, b) = (at(600.0), at(1000.0));
    let (va, vb) = (a.verdict.unwrap(), b.verdict.unwrap());
    assert!(va.stable && !vb.stable);
    assert!(vb.spectral_abscissa > va.spectral_abscissa);
    assert!((num(&a.gain_set[0].lo) - 533.202353).abs() < 1e-5);
    assert!((num(&a.gain_set[0].hi) - 926.697179).abs() < 1e-5);
    let i = design(PlantForm::Expression, CSTR, ControllerKind::Static, 1000.0);
    let rb = engine::robustness(&engine::design(&i).unwrap(), None).unwrap();
    assert!(rb.margins.gain_margin.is_none());
}

/// Source: Lemma 1 for 2/(3s − 1)e^(−0.8s) = (2/3)/(s − 1/3)e^(−0.8s): the set starts at
/// a/α = 0.5; the best gain is compared with a 200-point scan of the spectral abscissa over
/// the set (a second algorithm: no golden section).
#[test]
fn plant_view_carries_the_best_gain() {
    let p = delaystab::lti::parse_plant("2/(3*s-1)*exp(-0.8*s)").unwrap();
    let v = engine::plant_view(&p).unwrap();
    let b = v.best_gain.unwrap();
    assert!((num(&v.stabilizing_gains[0].lo) - 0.5).abs() < 1e-9);
    let hi = num(&v.stabilizing_gains[0].hi);
    assert!(b.k > 0.5 && b.k < hi);
    let sa = |k| delaystab::stability::roots::spectral_abscissa(&p, k).unwrap();
    let scan = (1..200)
        .map(|j| sa(0.5 + (hi - 0.5) * j as f64 / 200.0))
        .fold(f64::INFINITY, f64::min);
    assert!(b.spectral_abscissa <= scan + 1e-6, "{b:?} vs scan {scan}");
    assert!((sa(b.k) - b.spectral_abscissa).abs() < 1e-9);
    // No static gain stabilises 1/(s − 1)e^(−2s) (Lemma 1: τ ≥ 1/a): no best gain.
    let q = delaystab::lti::parse_plant("1/(s-1)*exp(-2*s)").unwrap();
    let w = engine::plant_view(&q).unwrap();
    assert!(!w.stabilizable && w.best_gain.is_none());
}

/// A gain set the library cannot certify makes the answer undecided (no verdict, the reason
/// given), not an HTTP error and not a verdict.
#[test]
fn an_uncertified_gain_set_is_undecided() {
    struct Failing;
    impl engine::GainSets for Failing {
        fn gains(
            &self,
            _: &delaystab::lti::Plant,
        ) -> Result<std::sync::Arc<delaystab::stability::gains::GainSet>, delaystab::Error>
        {
            Err(delaystab::Error::NotCertified {
                what: "gain set",
                detail: "test".into(),
            })
        }
    }
    let i = design(PlantForm::Expression, CSTR, ControllerKind::Static, 600.0);
    let e = engine::evaluate(&engine::design(&i).unwrap(), None, &Failing).unwrap();
    assert!(e.verdict.is_none());
    assert_eq!(e.undecided.len(), 1);
    assert_eq!(e.undecided[0].part, "gain_set");
    assert!(e.undecided[0].reason.contains("not certified"));
    // The roots are still shown.
    assert!(!e.roots.is_empty());
}

/// The page draws k times the unit-gain curve: compared with the loop's frequency response
/// k·G(jω)e^(−jωτ) evaluated directly; a request that names the curve (and the response grid)
/// it holds gets no points (and no grid).
#[test]
fn nyquist_curve_is_sent_once_and_scales_with_k() {
    let mut i = design(PlantForm::Expression, CSTR, ControllerKind::Static, 600.0);
    let e = engine::evaluate(&engine::design(&i).unwrap(), None, &Uncached).unwrap();
    let n = e.nyquist.unwrap();
    let pts = n.unit_points.unwrap();
    assert_eq!(pts.len(), engine::NYQUIST_SAMPLES);
    let p = delaystab::lti::parse_plant(CSTR).unwrap();
    let (lo, hi) = delaystab::freq::nyquist::default_band(&p).unwrap();
    for (j, q) in pts.iter().enumerate().step_by(37) {
        let w = (lo.ln() + (hi.ln() - lo.ln()) * j as f64 / (pts.len() - 1) as f64).exp();
        let want = 600.0 * p.freq_response(w);
        let got = num_complex::Complex64::new(600.0 * q[0], 600.0 * q[1]);
        assert!(
            (got - want).norm() < 1e-9 * want.norm().max(1.0),
            "{j}: {got} vs {want}"
        );
    }
    i.nyquist_key = Some(n.key.clone());
    let r = e.response.unwrap();
    i.grid_key = Some(r.grid_key.clone());
    i.controller.gain = 700.0;
    let e2 = engine::evaluate(&engine::design(&i).unwrap(), None, &Uncached).unwrap();
    let n2 = e2.nyquist.unwrap();
    assert!(n2.unit_points.is_none() && n2.key == n.key && n2.k == 700.0);
    // The time grid and reference do not change with k: not sent again; y does.
    let r2 = e2.response.unwrap();
    assert!(r2.t.is_none() && r2.r.is_none() && r2.grid_key == r.grid_key);
    assert_eq!(r2.y.len(), r.t.unwrap().len());
    assert_ne!(r2.y, r.y);
}

#[test]
fn export_reads_back_to_the_same_loop() {
    for kind in [
        ControllerKind::Static,
        ControllerKind::Predictor,
        ControllerKind::Pid,
        ControllerKind::PidPredictor,
    ] {
        let mut i = design(
            PlantForm::ThirdOrder,
            "0.0646,1.1772,0.97,5.4,0.25",
            kind,
            600.0,
        );
        i.disturbance = Some(-2.0);
        if kind.has_predictor() {
            i.controller.poles = vec![
                Pole { re: -2.0, im: 1.0 },
                Pole { re: -2.0, im: -1.0 },
                Pole { re: -4.0, im: 0.0 },
            ];
            i.controller.model_delay = Some(0.25);
        }
        if kind.has_pid() {
            i.controller.pid = Some(PidGains {
                kp: 108.0,
                ki: 0.3,
                kd: 0.8,
            });
        }
        let d = engine::design(&i).unwrap();
        let text = engine::scenario_toml(&d).unwrap();
        let back = delaystab::sim::model::Loop::from_toml_str(&text).unwrap();
        let mut lp = d.lp.clone();
        lp.options.rtol = 1e-9;
        lp.options.atol = 1e-12;
        assert_eq!(back, lp, "{kind:?}\n{text}");
        let cli = engine::cli_command(&d);
        assert!(cli.starts_with("delaystab "), "{cli}");
    }
}

#[test]
fn bad_input_names_the_field_with_the_library_message() {
    let i = design(
        PlantForm::Expression,
        "0.0646/((s-1.1772",
        ControllerKind::Static,
        600.0,
    );
    let r = engine::design(&i).unwrap_err();
    let lib = delaystab::lti::parse_plant("0.0646/((s-1.1772").unwrap_err();
    assert_eq!(r.field, "plant");
    assert_eq!(r.error, lib.to_string());
    assert!(
        matches!(lib, delaystab::Error::Parse { position, .. } if Some(position) == r.position)
    );
    assert!(r.input_error);
    let i = design(PlantForm::ThirdOrder, "1,2,3", ControllerKind::Static, 1.0);
    let r = engine::design(&i).unwrap_err();
    assert_eq!(
        r.error,
        delaystab::lti::parse::parse_third_order("1,2,3")
            .unwrap_err()
            .to_string()
    );
    let mut i = design(
        PlantForm::Expression,
        CSTR,
        ControllerKind::Predictor,
        600.0,
    );
    i.controller.poles = vec![
        Pole { re: -1.0, im: 1.0 },
        Pole { re: -1.0, im: 0.0 },
        Pole { re: -3.0, im: 0.0 },
    ];
    assert_eq!(engine::design(&i).unwrap_err().field, "poles");
    let mut i = design(PlantForm::Expression, CSTR, ControllerKind::Static, 1e300);
    assert_eq!(engine::design(&i).unwrap_err().field, "gain");
    i.controller.gain = 600.0;
    i.delay = Some(-1.0);
    assert_eq!(engine::design(&i).unwrap_err().field, "delay");
    i.delay = None;
    i.horizon = Some(1e9);
    assert_eq!(engine::design(&i).unwrap_err().field, "horizon");
    let long = format!("1/(s-1){}", "+0".repeat(300));
    let i = design(PlantForm::Expression, &long, ControllerKind::Static, 1.0);
    assert_eq!(engine::design(&i).unwrap_err().field, "plant");
}

/// The PID alone has no static-gain Nyquist curve and no gain track; its verdict is the
/// spectrum of the loop `delaystab simulate` builds (paper's Fig. 7 PID alone: unstable,
/// README).
#[test]
fn pid_alone_is_unstable_as_the_readme_says() {
    let mut i = design(PlantForm::Expression, CSTR, ControllerKind::Pid, 0.0);
    i.controller.pid = Some(PidGains {
        kp: 69.0,
        ki: 0.3973,
        kd: 0.4,
    });
    let d = engine::design(&i).unwrap();
    let e = engine::evaluate(&d, None, &Uncached).unwrap();
    assert!(!e.verdict.as_ref().unwrap().stable);
    assert!(e.nyquist.is_none() && e.gain_set.is_empty());
    // The exact (ki, kd) set agrees with the spectrum: the point lies in an unstable region.
    let panel = e.pid_region.as_ref().unwrap();
    assert!(
        panel.available && panel.point_stable == Some(false),
        "{panel:?}"
    );
    assert!(panel.point_rhp_roots.unwrap() > 0);
    let run = engine::reference_run(&d).unwrap();
    assert!(
        (run.spectrum.spectral_abscissa - e.verdict.as_ref().unwrap().spectral_abscissa).abs()
            < 1e-9
    );
}

/// An unstable loop whose response overflows before the horizon keeps its verdict (compared
/// with the library's spectral abscissa); only the response panel is missing, with the reason.
#[test]
fn overflowing_response_keeps_the_verdict() {
    let mut i = design(PlantForm::Expression, CSTR, ControllerKind::Static, 5000.0);
    i.horizon = Some(10_000.0);
    let e = engine::evaluate(&engine::design(&i).unwrap(), None, &Uncached).unwrap();
    let p = delaystab::lti::parse_plant(CSTR).unwrap();
    let s = delaystab::stability::roots::spectral_abscissa(&p, 5000.0).unwrap();
    assert!(s > 0.0 && !e.verdict.as_ref().unwrap().stable);
    assert!((e.verdict.as_ref().unwrap().spectral_abscissa - s).abs() < 1e-9 * s.abs().max(1.0));
    assert!(e.response.is_none());
    assert!(e.response_error.unwrap().contains("numerical failure"));
}

/// "download figures": the library's drawings of the same design, SVG with their CSV data.
#[test]
fn figures_are_the_library_drawings_with_data() {
    let i = design(
        PlantForm::FirstOrder,
        "1,1,0.3",
        ControllerKind::Static,
        1.5,
    );
    let d = engine::design(&i).unwrap();
    let view = engine::plant_view(&d.plant).unwrap();
    let files = engine::figures(&d, &view).unwrap();
    let names: Vec<&str> = files.iter().map(|f| f.0.as_str()).collect();
    for n in ["nyquist", "roots", "chart", "response"] {
        assert!(names.contains(&format!("{n}.svg").as_str()), "{names:?}");
        assert!(names.contains(&format!("{n}.csv").as_str()), "{names:?}");
    }
    for (name, body) in &files {
        if name.ends_with(".svg") {
            assert!(svg_closed(body), "{name}");
        } else {
            assert!(body.starts_with("panel,series,x,y\n"), "{name}");
        }
    }
}

/// Well-formed enough: one root `<svg` element, closed.
fn svg_closed(svg: &str) -> bool {
    svg.contains("<svg") && svg.trim_end().ends_with("</svg>")
}

/// The paper's Fig. 7 design (predictor k = 600, poles −1, −3, −5, τ̂ = τ = 0.25) with the outer PID.
fn paper_pid_around_predictor(kp: f64, ki: f64, kd: f64) -> DesignInput {
    let mut i = design(
        PlantForm::Expression,
        CSTR,
        ControllerKind::PidPredictor,
        600.0,
    );
    i.controller.poles = [-1.0, -3.0, -5.0].map(|re| Pole { re, im: 0.0 }).to_vec();
    i.controller.model_delay = Some(0.25);
    i.controller.pid = Some(PidGains { kp, ki, kd });
    i
}

/// Source: a measurement reported by a user — the paper's PID 108/0.3/0.8 around the predictor is
/// stable; checked here twice: the region panel (D-subdivision counts) puts the point in a
/// stable region, and the spectral method on the assembled loop (`Loop::spectrum`) agrees.
#[test]
fn region_panel_holds_the_papers_pid_around_the_predictor() {
    let d = engine::design(&paper_pid_around_predictor(108.0, 0.3, 0.8)).unwrap();
    let e = engine::evaluate(&d, None, &Uncached).unwrap();
    let panel = e.pid_region.as_ref().unwrap();
    assert!(panel.available, "{panel:?}");
    assert_eq!(panel.point_stable, Some(true), "{panel:?}");
    assert_eq!(panel.point_rhp_roots, Some(0));
    let region = panel.region.as_ref().unwrap();
    assert!(region.region_at(0.3, 0.8).unwrap().stable);
    let spectrum = d.lp.spectrum().unwrap();
    assert!(spectrum.spectral_abscissa < 0.0);
    assert!(e.verdict.as_ref().unwrap().stable);
    // A point of an unstable region of the same panel is unstable by the spectrum too.
    let bad = region.regions.iter().find(|r| !r.stable).unwrap();
    let (_, ki, kd) = region.plane.gains(bad.sample[0], bad.sample[1]);
    let d2 = engine::design(&paper_pid_around_predictor(108.0, ki, kd)).unwrap();
    assert!(
        d2.lp.spectrum().unwrap().spectral_abscissa > 0.0,
        "ki {ki} kd {kd}"
    );
}

/// The tune button's answer, applied to the design, is stable by the spectral method of the
/// assembled loop (`Loop::spectrum`, a second algorithm from tune's own counting), and its
/// reported abscissa is that loop's.
#[test]
fn tune_answer_is_stable_by_the_loop_spectrum() {
    let input = paper_pid_around_predictor(108.0, 0.3, 0.8);
    let d = engine::design(&input).unwrap();
    let t = engine::tune(&d, "abscissa", None).unwrap();
    let tuned = engine::design(&delaystab_designer::pid::apply(&input, &t.tuning)).unwrap();
    let s = tuned.lp.spectrum().unwrap().spectral_abscissa;
    assert!(s < 0.0, "{:?}", t.tuning.controller);
    assert!(
        (s - t.tuning.spectral_abscissa).abs() < 1e-6 * s.abs().max(1.0),
        "{s} vs {}",
        t.tuning.spectral_abscissa
    );
    // An objective name the library does not know is an input error naming the field.
    let r = engine::tune(&d, "fastest", None).unwrap_err();
    assert_eq!(r.field, "objective");
}
