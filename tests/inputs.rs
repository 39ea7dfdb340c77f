//! Inputs besides steps: ramp, sine, piecewise-linear and measurement
//! noise, each checked against an independent closed form.

use delaystab::Error;
use delaystab::sim::model::{Input, Loop, Shape, Signal};
use delaystab::sim::run::Sample;
use num_complex::Complex64 as C;

/// A static loop `u = r − k·y_m` around `alpha/(s − a)·e^(−τs)`, or `alpha/s` when a = 0.
fn toml(alpha: f64, a: f64, tau: f64, k: f64, inputs: &str, t_end: f64, dt: f64) -> String {
    let plant = if a == 0.0 {
        format!("{alpha}/s")
    } else {
        format!("{alpha}/(s-({a}))")
    };
    format!(
        "[plant]\ntransfer = \"{plant}\"\ndelay = {tau}\n[controller]\ntype = \"static\"\n\
         gain = {k}\n{inputs}\n[simulation]\nt_end = {t_end}\noutput_step = {dt}\n\
         rtol = 1e-11\natol = 1e-13\n"
    )
}

fn run(text: &str) -> Vec<Sample> {
    Loop::from_toml_str(text)
        .unwrap()
        .simulate()
        .unwrap()
        .samples
}

/// `T(s) = αe^(−sτ)/(s − a + kαe^(−sτ))`, the closed loop r → y of the static loop.
fn t_of(alpha: f64, a: f64, tau: f64, k: f64, s: C) -> C {
    let e = (-s * tau).exp();
    alpha * e / (s - a + k * alpha * e)
}

/// Source: final-value theorem for a ramp into a type-1 loop. `2/s·e^(−0.3s)` with u = r − y:
/// E/R = s/(s + 2e^(−0.3s)), so r − y → v/2 for r = v·(t − t₀) whatever the delay.
#[test]
fn ramp_into_a_type_1_loop_leaves_the_velocity_error() {
    let v = 0.5;
    let inp = format!("[[input]]\nkind = \"reference\"\nshape = \"ramp\"\nat = 0.37\nslope = {v}");
    let s = run(&toml(2.0, 0.0, 0.3, 1.0, &inp, 40.0, 0.01));
    let last = s.last().unwrap();
    assert!((last.r - v * (40.0 - 0.37)).abs() < 1e-12);
    let e = last.r - last.y;
    assert!(
        (e - v / 2.0).abs() < 1e-7,
        "ramp error {e}, closed form {}",
        v / 2.0
    );
    // Before the ramp starts nothing moves.
    assert!(
        s.iter()
            .filter(|x| x.t < 0.37)
            .all(|x| x.y == 0.0 && x.r == 0.0)
    );
}

/// Source: Laplace asymptote of T(s)·v/s² — y(t) → v·(T(0)(t − t₀) + T′(0)) with
/// T(0) = α/(kα − a), T′(0) = α(aτ − 1)/(kα − a)² — for the unstable 2/(s − 1)·e^(−0.2s), k = 3.
#[test]
fn ramp_through_an_unstable_plant_follows_the_laplace_asymptote() {
    let (alpha, a, tau, k, v, t0) = (2.0, 1.0, 0.2, 3.0, 0.8, 1.3);
    let inp = format!("[[input]]\nkind = \"reference\"\nshape = \"ramp\"\nat = {t0}\nslope = {v}");
    let text = toml(alpha, a, tau, k, &inp, 30.0, 0.01);
    assert!(
        Loop::from_toml_str(&text)
            .unwrap()
            .spectrum()
            .unwrap()
            .spectral_abscissa
            < -0.5
    );
    let s = run(&text);
    let d = k * alpha - a;
    let (t_0, t_1) = (alpha / d, alpha * (a * tau - 1.0) / (d * d));
    for x in s.iter().filter(|x| x.t >= 25.0) {
        let want = v * (t_0 * (x.t - t0) + t_1);
        assert!((x.y - want).abs() < 1e-8, "t = {}: {} vs {want}", x.t, x.y);
    }
}

/// Least-squares fit of y ≈ c₁ sin ωt + c₂ cos ωt over the samples with t ≥ from: the gain
/// and phase of the steady sinusoid (as a complex number c₁ + j c₂ relative to sin ωt).
fn fit(s: &[Sample], omega: f64, from: f64) -> C {
    let (mut ss, mut sc, mut cc, mut ys, mut yc) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for x in s.iter().filter(|x| x.t >= from) {
        let (si, co) = (omega * x.t).sin_cos();
        ss += si * si;
        sc += si * co;
        cc += co * co;
        ys += x.y * si;
        yc += x.y * co;
    }
    let det = ss * cc - sc * sc;
    C::new((ys * cc - yc * sc) / det, (yc * ss - ys * sc) / det)
}

/// Source: the exact closed-loop frequency response with the delay, evaluated here from the
/// transfer function: a sine A·sin(ωt + φ) in r comes out as A|T(jω)|·sin(ωt + φ + ∠T(jω));
/// in the measurement (y_m = y + n) as −k·T(jω) times it; in the disturbance as T(jω).
#[test]
fn sine_through_the_closed_loop_has_the_exact_gain_and_phase() {
    let (alpha, a, tau, k) = (2.0, 1.0, 0.2, 3.0);
    let (amp, omega, phase) = (0.7, 1.3, 0.4);
    let t = t_of(alpha, a, tau, k, C::new(0.0, omega));
    for (kind, gain) in [
        ("reference", t),
        ("disturbance", t),
        ("measurement", -k * t),
    ] {
        let inp = format!(
            "[[input]]\nkind = \"{kind}\"\nshape = \"sine\"\namplitude = {amp}\n\
             frequency_rad = {omega}\nphase_rad = {phase}"
        );
        let s = run(&toml(alpha, a, tau, k, &inp, 40.0, 0.01));
        let got = fit(&s, omega, 30.0);
        let want = amp * C::from_polar(1.0, phase) * gain;
        assert!(
            (got - want).norm() < 1e-7 * want.norm(),
            "{kind}: fitted {got}, exact {want} (|T| = {}, ∠T = {})",
            gain.norm(),
            gain.arg()
        );
    }
}

/// Source: a pwl signal is the sum of ramps at its points with the slope changes as slopes
/// (here 0 → 2 on [0.5, 1.5], flat to 2, down to 4 with slope −1.5, then flat): the two
/// loops are the same linear system under the same input, so the responses agree.
#[test]
fn pwl_equals_its_sum_of_ramps_and_the_csv_equals_inline_points() {
    let points = [(0.5, 0.0), (1.5, 2.0), (2.0, 2.0), (4.0, -1.0)];
    let inline: Vec<String> = points.iter().map(|(t, v)| format!("[{t}, {v}]")).collect();
    let pwl = format!(
        "[[input]]\nkind = \"reference\"\nshape = \"pwl\"\npoints = [{}]",
        inline.join(", ")
    );
    let ramps: String = [(0.5, 2.0), (1.5, -2.0), (2.0, -1.5), (4.0, 1.5)]
        .iter()
        .map(|(t, c)| {
            format!("[[input]]\nkind = \"reference\"\nshape = \"ramp\"\nat = {t}\nslope = {c}\n")
        })
        .collect();
    let a = run(&toml(2.0, 1.0, 0.2, 3.0, &pwl, 8.0, 0.01));
    let b = run(&toml(2.0, 1.0, 0.2, 3.0, &ramps, 8.0, 0.01));
    assert_eq!(a.len(), b.len());
    for (x, z) in a.iter().zip(&b) {
        assert!((x.r - z.r).abs() < 1e-12, "r at {}", x.t);
        assert!((x.y - z.y).abs() < 1e-9, "y at {}: {} vs {}", x.t, x.y, z.y);
    }
    // The same points from a CSV file next to the scenario give the same run, bit for bit.
    let scratch = tempfile::TempDir::new().unwrap();
    let dir = scratch.path();
    let rows: String = points.iter().map(|(t, v)| format!("{t},{v}\n")).collect();
    std::fs::write(dir.join("r.csv"), format!("t,value\n{rows}")).unwrap();
    let file = "[[input]]\nkind = \"reference\"\nshape = \"pwl\"\nfile = \"r.csv\"";
    std::fs::write(
        dir.join("s.toml"),
        toml(2.0, 1.0, 0.2, 3.0, file, 8.0, 0.01),
    )
    .unwrap();
    let c = Loop::from_file(&dir.join("s.toml"))
        .unwrap()
        .simulate()
        .unwrap()
        .samples;
    assert_eq!(a.len(), c.len());
    if let Some((x, z)) = a
        .iter()
        .zip(&c)
        .find(|(x, z)| (x.t, x.r, x.y) != (z.t, z.r, z.y))
    {
        panic!("CSV pwl differs from inline at t = {}: {x:?} vs {z:?}", x.t);
    }
}

fn noise_csv(seed: u64, gain: f64) -> String {
    let inp = format!(
        "[[input]]\nkind = \"reference\"\nat = 0.0\nvalue = 1.0\n[[input]]\n\
         kind = \"measurement\"\nshape = \"noise\"\nstd = 0.05\nsample_time = 0.01\nseed = {seed}"
    );
    let lp = Loop::from_toml_str(&toml(1.0, -1.0, 0.1, gain, &inp, 200.0, 0.01)).unwrap();
    delaystab::report::csv::simulation(&lp.run().unwrap())
}

fn column(csv: &str, name: &str) -> Vec<f64> {
    let mut lines = csv.lines();
    let j = lines
        .next()
        .unwrap()
        .split(',')
        .position(|h| h == name)
        .unwrap();
    lines
        .map(|l| l.split(',').nth(j).unwrap().parse().unwrap())
        .collect()
}

/// Source: the definition of the noise input (σ = 0.05, one N(0, σ²) sample per row): the
/// sample standard deviation of 20 000 samples is σ within ~0.5 % (standard error
/// σ/√(2n)); the seed alone decides the run.
#[test]
fn noise_is_seeded_and_has_the_asked_std() {
    let a = noise_csv(1, 0.5);
    assert_eq!(a, noise_csv(1, 0.5), "same seed, same CSV");
    let b = noise_csv(2, 0.5);
    assert_ne!(a, b, "another seed, another CSV");
    let n = column(&a, "n");
    assert_eq!(n.len(), 20_001);
    let m = n.iter().sum::<f64>() / n.len() as f64;
    let sd = (n.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n.len() - 1) as f64).sqrt();
    assert!((sd / 0.05 - 1.0).abs() < 0.03, "sample std {sd}");
    assert!(
        m.abs() < 3.0 * 0.05 / (n.len() as f64).sqrt() * 2.0,
        "mean {m}"
    );
}

/// Source: the structure y_m = y + n. With k = 0 the controller ignores the measurement, so
/// the plant output is that of the noiseless loop (noise is not added to y), up to the
/// integrator's tolerance; with k ≠ 0 the noise moves it.
#[test]
fn noise_enters_the_measurement_not_the_plant_output() {
    let quiet = |gain: f64| {
        let inp = "[[input]]\nkind = \"reference\"\nat = 0.0\nvalue = 1.0";
        let lp = Loop::from_toml_str(&toml(1.0, -1.0, 0.1, gain, inp, 200.0, 0.01)).unwrap();
        delaystab::report::csv::simulation(&lp.run().unwrap())
    };
    let (noisy, plain) = (column(&noise_csv(1, 0.0), "y"), column(&quiet(0.0), "y"));
    assert_eq!(noisy.len(), plain.len());
    let worst = noisy
        .iter()
        .zip(&plain)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    // Only the integrator's steps differ (the noise samples are breaking points).
    assert!(worst < 1e-10, "k = 0: y moved by {worst}");
    let (noisy, plain) = (column(&noise_csv(1, 0.5), "y"), column(&quiet(0.5), "y"));
    let moved = noisy
        .iter()
        .zip(&plain)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(moved > 1e-3, "k = 0.5: y moved by only {moved}");
}

/// Source: static loop algebra. A measurement bias step b gives u = −k(y + b) on
/// α/(s − a), so y → −kαb/(kα − a) (here −3·2·0.1/5 = −0.12); stepinfo's exact final value
/// of that event is the same number.
#[test]
fn measurement_step_is_a_sensor_bias() {
    let inp = "[[input]]\nkind = \"measurement\"\nat = 1.0\nvalue = 0.1";
    let lp = Loop::from_toml_str(&toml(2.0, 1.0, 0.2, 3.0, inp, 30.0, 0.01)).unwrap();
    let run = lp.run().unwrap();
    let want = -3.0 * 2.0 * 0.1 / (3.0 * 2.0 - 1.0);
    let last = run.result.samples.last().unwrap();
    assert!((last.y - want).abs() < 1e-9, "{}", last.y);
    let ev = &run.result.summary.events[0];
    assert_eq!(ev.event, "measurement");
    assert!((ev.final_value - want).abs() < 1e-12);
}

/// Step-response figures are measured for step events only: none for a ramp or a sine, and
/// a step event whose window a sine acts in is not measured; noise keeps the event.
#[test]
fn stepinfo_only_for_step_events() {
    let ramp = "[[input]]\nkind = \"reference\"\nshape = \"ramp\"\nslope = 1.0";
    let run = Loop::from_toml_str(&toml(2.0, 0.0, 0.3, 1.0, ramp, 20.0, 0.01))
        .unwrap()
        .run()
        .unwrap();
    let s = run.summary();
    assert!(s.events.is_empty() && s.settling_time.is_none() && s.steady_state_error.is_none());
    assert!(
        run.report().stable,
        "a stable loop tracking a ramp is not called unstable"
    );
    let mixed = "[[input]]\nkind = \"reference\"\nat = 0.0\nvalue = 1.0\n[[input]]\n\
                 kind = \"reference\"\nat = 10.0\nvalue = 1.0\n[[input]]\nkind = \"disturbance\"\n\
                 shape = \"sine\"\nat = 12.0\namplitude = 0.1\nfrequency_rad = 2.0";
    let lp = Loop::from_toml_str(&toml(2.0, 1.0, 0.2, 3.0, mixed, 30.0, 0.01)).unwrap();
    let ev = lp.run().unwrap().result.summary.events;
    assert_eq!(
        ev.len(),
        1,
        "the step at 10 shares its window with the sine"
    );
    assert!(ev[0].at == 0.0 && ev[0].settled, "{:?}", ev[0]);
    // T(0) = α/(kα − a) = 2/5: the exact final value of the first step.
    assert!((ev[0].final_value - 0.4).abs() < 1e-12);
}

fn key_of(text: &str) -> String {
    match Loop::from_toml_str(text) {
        Err(Error::Scenario { key, .. }) => key,
        other => panic!("expected a scenario error, got {other:?}"),
    }
}

/// Bad inputs are typed errors naming the key.
#[test]
fn bad_inputs_name_their_key() {
    let t = |inp: &str| toml(2.0, 1.0, 0.2, 3.0, inp, 5.0, 0.01);
    let cases = [
        (
            "shape = \"pwl\"\nfile = \"/nonexistent/r.csv\"",
            "input[0].file",
        ),
        (
            "shape = \"pwl\"\npoints = [[0.0, 1.0], [2.0, 0.0], [1.0, 3.0]]",
            "input[0].points",
        ),
        ("shape = \"pwl\"\npoints = [[-1.0, 1.0]]", "input[0].points"),
        (
            "shape = \"pwl\"\nat = 1.0\npoints = [[0.0, 1.0]]",
            "input[0].at",
        ),
        ("shape = \"pwl\"", "input[0].points"),
        ("shape = \"noise\"\nstd = -0.1", "input[0].std"),
        (
            "shape = \"noise\"\nstd = 0.1\nsample_time = 0.0",
            "input[0].sample_time",
        ),
        (
            "shape = \"noise\"\nstd = 0.1\nsample_time = 1e-9",
            "input[0].sample_time",
        ),
        ("shape = \"noise\"", "input[0].std"),
        ("shape = \"ramp\"\nvalue = 1.0", "input[0].value"),
        ("shape = \"ramp\"", "input[0].slope"),
        (
            "shape = \"sine\"\namplitude = 1.0",
            "input[0].frequency_rad",
        ),
        ("at = 0.0\nvalue = 1.0\nslope = 2.0", "input[0].slope"),
        ("shape = \"square\"", "input.shape"),
    ];
    for (body, key) in cases {
        let got = key_of(&t(&format!("[[input]]\nkind = \"reference\"\n{body}")));
        assert_eq!(got, key, "{body}");
    }
    assert_eq!(
        key_of(&t("[[input]]\nkind = \"sensor\"\nat = 0.0\nvalue = 1.0")),
        "input.kind"
    );
    // A bad CSV row and header name the file key too.
    let scratch = tempfile::TempDir::new().unwrap();
    let dir = scratch.path();
    for (name, body) in [("h.csv", "time,v\n0,1\n"), ("r.csv", "t,value\n0,1\n1,x\n")] {
        std::fs::write(dir.join(name), body).unwrap();
        let inp = format!("[[input]]\nkind = \"reference\"\nshape = \"pwl\"\nfile = \"{name}\"");
        std::fs::write(dir.join("s.toml"), t(&inp)).unwrap();
        match Loop::from_file(&dir.join("s.toml")) {
            Err(Error::Scenario { key, .. }) => assert_eq!(key, "input[0].file"),
            other => panic!("{name}: {other:?}"),
        }
    }
    // Loops built in code are checked too.
    let lp = Loop::from_toml_str(&t("")).unwrap();
    let bad = lp
        .clone()
        .with_input(Input::pwl(Signal::Reference, vec![(1.0, 0.0), (0.5, 1.0)]));
    assert!(matches!(bad.assemble(), Err(Error::Scenario { key, .. }) if key == "input[0].points"));
    let bad = lp.with_input(Input::noise(Signal::Measurement, 0.0, f64::NAN, 0.1, 1));
    assert!(matches!(bad.assemble(), Err(Error::Scenario { key, .. }) if key == "input[0].std"));
    assert_eq!(Shape::default(), Shape::Step);
}

/// Every kink and jump is declared to the integrator as a breaking point: a ramp's and a
/// sine's start, each pwl point, each noise sample time up to t_end.
#[test]
fn kinks_and_jumps_are_breaking_points() {
    use delaystab::sim::dde::DdeSystem;
    let lp = Loop::from_toml_str(&toml(2.0, 1.0, 0.2, 3.0, "", 1.0, 0.01))
        .unwrap()
        .with_input(Input::ramp(Signal::Reference, 0.37, 1.0))
        .with_input(Input::sine(Signal::Disturbance, 0.61, 1.0, 2.0, 0.0))
        .with_input(Input::pwl(Signal::Reference, vec![(0.1, 0.0), (0.45, 1.0)]))
        .with_input(Input::noise(Signal::Measurement, 0.5, 0.1, 0.25, 3));
    let mut b = lp.assemble().unwrap().discontinuities();
    b.sort_by(f64::total_cmp);
    assert_eq!(b, vec![0.1, 0.37, 0.45, 0.5, 0.61, 0.75, 1.0]);
}
