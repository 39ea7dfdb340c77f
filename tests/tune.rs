//! Tuning over exact stabilising sets (`analysis::tune`): every optimum against a brute-force
//! grid of the same objective (the optimum must be at least as good as the best grid point),
//! and the certificates against independent computations.

use delaystab::analysis::tune::{ControllerKind, Objective, TuneOptions, Tuned, tune};
use delaystab::design::pid_region::PidLoop;
use delaystab::lti::{Plant, parse_plant};
use delaystab::stability::gains::{best_gain, stabilizing_gains};
use num_complex::Complex64;

fn fopdt() -> Plant {
    Plant::first_order(1.0, 1.0, 0.2).unwrap()
}

fn no_step() -> TuneOptions {
    TuneOptions {
        step: false,
        ..TuneOptions::default()
    }
}

fn pid_of(t: &Tuned) -> (f64, f64, f64) {
    match *t {
        Tuned::P { k } => (k, 0.0, 0.0),
        Tuned::Pid { kp, ki, kd } => (kp, ki, kd),
        Tuned::Predictor { .. } => panic!("not a PID"),
    }
}

/// Spectral abscissa at a gain triple, +∞ when it cannot be computed.
fn abscissa(lp: &PidLoop, kp: f64, ki: f64, kd: f64) -> f64 {
    lp.spectral_count(kp, ki, kd).map_or(f64::INFINITY, |c| c.1)
}

/// Ms by brute force on a dense linear grid, straight from G(jω)e^(−jωτ) (not the tuner's
/// frequency grid or refinement).
fn ms_brute(plant: &Plant, kp: f64, ki: f64, kd: f64) -> f64 {
    let mut m: f64 = 0.0;
    for i in 1..200_000 {
        let w = i as f64 * 1e-3;
        let s = Complex64::new(0.0, w);
        let l = (kp + ki / s + kd * s) * plant.g(s) * (-s * plant.delay()).exp();
        m = m.max(1.0 / (1.0 + l).norm());
    }
    m
}

/// Source: `stability::gains::best_gain` (golden section on the exact P gain set, a second
/// implementation) and a 400-point spectral grid over the exact interval.
#[test]
fn p_abscissa_at_least_as_good_as_grid_and_best_gain() {
    let plant = parse_plant("0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)").unwrap();
    let t = tune(&plant, ControllerKind::P, Objective::Abscissa, &no_step()).unwrap();
    let gs = stabilizing_gains(&plant).unwrap();
    let b = best_gain(&plant, &gs).unwrap().unwrap();
    assert!(
        t.spectral_abscissa <= b.spectral_abscissa + 1e-6,
        "{} vs {}",
        t.spectral_abscissa,
        b.spectral_abscissa
    );
    let lp = PidLoop::alone(&plant).unwrap();
    let iv = gs.intervals[0];
    let (lo, hi) = (iv.lo.unwrap(), iv.hi.unwrap());
    let grid = (1..400)
        .map(|i| abscissa(&lp, lo + (hi - lo) * i as f64 / 400.0, 0.0, 0.0))
        .fold(f64::INFINITY, f64::min);
    assert!(
        t.spectral_abscissa <= grid + 1e-9,
        "{} vs grid {grid}",
        t.spectral_abscissa
    );
}

/// Source: brute-force 30 × 30 spectral grid over a box containing the PI stable set.
#[test]
fn pi_abscissa_at_least_as_good_as_grid() {
    let plant = fopdt();
    let t = tune(&plant, ControllerKind::Pi, Objective::Abscissa, &no_step()).unwrap();
    let lp = PidLoop::alone(&plant).unwrap();
    let mut grid = f64::INFINITY;
    for i in 0..30 {
        for j in 0..30 {
            let kp = 1.0 + 6.0 * (i as f64 + 0.5) / 30.0;
            let ki = 6.0 * (j as f64 + 0.5) / 30.0;
            grid = grid.min(abscissa(&lp, kp, ki, 0.0));
        }
    }
    assert!(grid < 0.0);
    assert!(
        t.spectral_abscissa <= grid + 1e-9,
        "{} vs grid {grid}",
        t.spectral_abscissa
    );
    assert!(t.value == t.spectral_abscissa);
}

/// Source: brute-force grid of the MIGO objective (max ki with a stable loop and Ms ≤ 1.8 — 1.4 is infeasible for this unstable plant,
/// Ms by the dense grid of `ms_brute`); and the certificate's Ms against `ms_brute`.
#[test]
fn pi_ki_ms_at_least_as_good_as_grid() {
    let plant = fopdt();
    let t = tune(&plant, ControllerKind::Pi, Objective::KiMs(1.8), &no_step()).unwrap();
    let (kp, ki, _) = pid_of(&t.controller);
    let ms = ms_brute(&plant, kp, ki, 0.0);
    assert!(
        (ms - t.margins.ms.unwrap().value).abs() < 1e-3 * ms,
        "Ms {ms} vs {}",
        t.margins.ms.unwrap().value
    );
    assert!(t.margins.ms.unwrap().value <= 1.8 + 1e-9 && t.spectral_abscissa < 0.0);
    let lp = PidLoop::alone(&plant).unwrap();
    let mut grid: f64 = 0.0;
    for i in 0..16 {
        for j in 0..16 {
            let kp = 1.0 + 3.0 * (i as f64 + 0.5) / 16.0;
            let ki = 2.0 * (j as f64 + 0.5) / 16.0;
            if ki > grid && abscissa(&lp, kp, ki, 0.0) < 0.0 && ms_brute_fast(&plant, kp, ki) <= 1.8
            {
                grid = ki;
            }
        }
    }
    assert!(grid > 0.0);
    assert!(ki >= grid * (1.0 - 1e-3), "ki {ki} vs grid {grid}");
}

fn ms_brute_fast(plant: &Plant, kp: f64, ki: f64) -> f64 {
    let mut m: f64 = 0.0;
    for i in 1..20_000 {
        let w = i as f64 * 1e-2;
        let s = Complex64::new(0.0, w);
        let l = (kp + ki / s) * plant.g(s) * (-s * plant.delay()).exp();
        m = m.max(1.0 / (1.0 + l).norm());
    }
    m
}

/// Source: `freq::margins::margins` (the static loop's exact delay margin, a separate
/// implementation) at the tuned gain, and a grid over the exact gain interval.
#[test]
fn p_delay_margin_matches_freq_margins_and_beats_grid() {
    let plant = parse_plant("0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)").unwrap();
    let t = tune(
        &plant,
        ControllerKind::P,
        Objective::DelayMargin,
        &no_step(),
    )
    .unwrap();
    let (k, _, _) = pid_of(&t.controller);
    let m = delaystab::freq::margins::margins(&plant, k).unwrap();
    let dm = m.delay_margin.unwrap().delay.unwrap();
    assert!((dm - t.value).abs() < 1e-6 * dm, "{dm} vs {}", t.value);
    let iv = stabilizing_gains(&plant).unwrap().intervals[0];
    let (lo, hi) = (iv.lo.unwrap(), iv.hi.unwrap());
    let grid = (1..200)
        .filter_map(|i| {
            let k = lo + (hi - lo) * i as f64 / 200.0;
            delaystab::freq::margins::margins(&plant, k)
                .ok()?
                .delay_margin?
                .delay
        })
        .fold(0.0, f64::max);
    assert!(t.value >= grid * (1.0 - 1e-6), "{} vs grid {grid}", t.value);
}

/// Source: brute-force 3-D spectral grid; the tuned PID is at least as good.
#[test]
fn pid_abscissa_at_least_as_good_as_grid() {
    let plant = parse_plant("1/((s-1)*(s+2)*(s+3))*exp(-0.1*s)").unwrap();
    let t = tune(&plant, ControllerKind::Pid, Objective::Abscissa, &no_step()).unwrap();
    let lp = PidLoop::alone(&plant).unwrap();
    let mut grid = f64::INFINITY;
    for i in 0..8 {
        for j in 0..8 {
            for l in 0..8 {
                let kp = 6.0 + 60.0 * (i as f64 + 0.5) / 8.0;
                let ki = 60.0 * (j as f64 + 0.5) / 8.0;
                let kd = 20.0 * (l as f64 + 0.5) / 8.0;
                grid = grid.min(abscissa(&lp, kp, ki, kd));
            }
        }
    }
    assert!(grid < 0.0);
    assert!(
        t.spectral_abscissa <= grid + 1e-9,
        "{} vs grid {grid}",
        t.spectral_abscissa
    );
}

/// Source: the spectrum of the predictor scheme is eig(A − BF) ∪ {roots of D + kN e^(−τs)}
/// (eq. (15)); the optimum is the static loop's best gain (`best_gain`), better than the
/// paper's k = 600 with {−1, −3, −5}; and the tolerated-delay optimum is at least the paper's.
#[test]
fn predictor_versus_paper_design() {
    let plant = parse_plant("0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)").unwrap();
    let t = tune(
        &plant,
        ControllerKind::Predictor,
        Objective::Abscissa,
        &no_step(),
    )
    .unwrap();
    let b = best_gain(&plant, &stabilizing_gains(&plant).unwrap())
        .unwrap()
        .unwrap();
    assert!((t.spectral_abscissa - b.spectral_abscissa).abs() < 1e-6);
    // The paper's design: max(−1, abscissa of the k = 600 loop = −0.342920).
    let paper = delaystab::stability::roots::spectral_abscissa(&plant, 600.0).unwrap();
    assert!(t.spectral_abscissa < paper.max(-1.0));
    let d = tune(
        &plant,
        ControllerKind::Predictor,
        Objective::DelayMargin,
        &no_step(),
    )
    .unwrap();
    let pc = delaystab::design::predictor::PredictorController::design(
        &plant,
        delaystab::lti::ss::Realization::Controllable,
        600.0,
        &[-1.0, -3.0, -5.0].map(|p| Complex64::new(p, 0.0)),
        delaystab::design::predictor::ReferenceScaling::UnityDc,
    )
    .unwrap();
    let ss = delaystab::lti::ss::StateSpace::from_plant(
        &plant,
        delaystab::lti::ss::Realization::Controllable,
    )
    .unwrap();
    let tol = d.delay_tolerated.unwrap();
    // Independent check of the tolerated delay: stable just below, unstable just above.
    let (_, poles) = match &d.controller {
        Tuned::Predictor { k, poles } => (*k, poles.clone()),
        _ => unreachable!(),
    };
    let (k, _) = match &d.controller {
        Tuned::Predictor { k, poles } => (*k, poles.len()),
        _ => unreachable!(),
    };
    let pcd = delaystab::design::predictor::PredictorController::design(
        &plant,
        delaystab::lti::ss::Realization::Controllable,
        k,
        &poles
            .iter()
            .map(|&p| Complex64::new(p, 0.0))
            .collect::<Vec<_>>(),
        delaystab::design::predictor::ReferenceScaling::UnityDc,
    )
    .unwrap();
    assert!(pcd.spectrum(&ss, tol * 0.999, 2).unwrap().stable);
    assert!(!pcd.spectrum(&ss, tol * 1.001, 2).unwrap().stable);
    // At least as far as the paper's design tolerates.
    let mut t_paper = 0.25;
    while pc.spectrum(&ss, t_paper + 0.001, 2).unwrap().stable {
        t_paper += 0.001;
    }
    assert!(tol >= t_paper, "{tol} vs paper {t_paper}");
}

/// Bad requests are typed errors (exit 2 in the CLI): ki-ms for a P, a neutral PID.
#[test]
fn inapplicable_objectives_are_errors() {
    let p = fopdt();
    assert!(tune(&p, ControllerKind::P, Objective::KiMs(1.8), &no_step()).is_err());
    let e = tune(&p, ControllerKind::Pid, Objective::Abscissa, &no_step()).unwrap_err();
    assert!(
        tune(&p, ControllerKind::Pi, Objective::KiMs(1.4), &no_step())
            .unwrap_err()
            .to_string()
            .contains("Ms")
    );
    assert!(e.to_string().contains("neutral"), "{e}");
    assert!(Objective::parse("ki-ms", 0.9).is_err());
}

/// The step certificate: a simulated unit step of a tuned PI settles to 1 (integral action).
/// Source: the final-value theorem (a stable loop with an integrator tracks a step exactly).
#[test]
fn step_certificate_tracks_the_reference() {
    let p = fopdt();
    let t = tune(
        &p,
        ControllerKind::Pi,
        Objective::KiMs(1.8),
        &TuneOptions::default(),
    )
    .unwrap();
    assert!(
        (t.step.final_value - 1.0).abs() < 1e-2,
        "{}",
        t.step.final_value
    );
    assert!(t.step.settling_time.is_some());
}

/// Source: a measurement reported by a user of the paper's Fig. 7 loop (PID 108/0.3/0.8 around the
/// predictor k = 600, {−1, −3, −5}): "an integral mode near −0.0009". The report section puts
/// that point in the exact set's stable region, and the tuned PID and predictor beat the
/// paper's designs on their objectives.
#[test]
fn paper_section_numbers_and_figures() {
    let s = delaystab::report::pid_section::paper_section().unwrap();
    assert!(s.paper_pid_stable);
    assert!(
        (s.paper_pid_abscissa + 0.0009).abs() < 0.0001,
        "{}",
        s.paper_pid_abscissa
    );
    assert!(s.tuned_pid.spectral_abscissa < s.paper_pid_abscissa);
    assert!(s.tuned_predictor.0.spectral_abscissa < s.paper_predictor.0);
    assert!(s.tuned_predictor.1.delay_tolerated.unwrap() >= s.paper_predictor.1);
    for svg in [&s.set_svg, &s.pid_runs_svg, &s.predictor_runs_svg] {
        roxmltree::Document::parse(svg).unwrap();
    }
    assert!(s.summary.contains("108/0.3/0.8"));
}
