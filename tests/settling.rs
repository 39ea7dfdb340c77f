//! Settling and final values against the loop's exact equilibrium, per event window, with a
//! rule that does not depend on where the next event is; the same in `tune`'s certificate.

use delaystab::sim::model::Loop;
use delaystab::sim::stepinfo::FinalValueBasis;

/// `1/(s + 1)` (no delay) under `ctrl`, a unit reference step at 0 and a zero disturbance step
/// at `next` (an event that changes nothing: it only ends the reference's window).
fn first_order(ctrl: &str, next: f64, t_end: f64) -> Loop {
    Loop::from_toml_str(&format!(
        "[plant]\ntransfer = \"1/(s+1)\"\ndelay = 0.0\n[controller]\ntype = \"pid\"\n\
         [controller.pid]\n{ctrl}\n[[input]]\nkind = \"reference\"\nat = 0.0\nvalue = 1.0\n\
         [[input]]\nkind = \"disturbance\"\nat = {next}\nvalue = 0.0\n\
         [simulation]\nt_end = {t_end}\noutput_step = 0.001\nrtol = 1e-10\natol = 1e-13\n"
    ))
    .unwrap()
}

/// Source: closed form. P gain k on 1/(s+1): y = k/(1+k)·(1 − e^{−(1+k)t}), so the final
/// value is k/(1+k) and |y − y_f| ≤ 2 % of it from t = ln 50/(1 + k) on.
#[test]
fn p_loop_settles_at_the_closed_form_whatever_the_next_event() {
    let k = 3.0;
    let (yf, ts) = (k / (1.0 + k), 50f64.ln() / (1.0 + k));
    for next in [1.2, 2.0, 3.5, 6.0] {
        let s = first_order(&format!("kp = {k}"), next, 8.0)
            .simulate()
            .unwrap()
            .summary;
        let e = &s.events[0];
        assert_eq!(e.final_value_basis, FinalValueBasis::Equilibrium);
        assert!((e.final_value - yf).abs() < 1e-14, "{}", e.final_value);
        assert!(e.settled, "next event at {next}");
        let got = e.settling_time.unwrap();
        assert!((got - ts).abs() < 1e-5, "next {next}: {got} vs {ts}");
        // r − y_f = 1 − k/(1 + k) = 1/(1 + k), exact: the equilibrium, not y(t_end).
        assert!((e.steady_state_error.unwrap() - 1.0 / (1.0 + k)).abs() < 1e-14);
        if next < 4.0 {
            // The zero step's own window settles too (its change 0.75·e^{−4·next} is still
            // above the integrator's accuracy; at next = 6 it is 3e−11, below it).
            assert!(s.settled && s.events[1].settled);
            assert_eq!(s.settling_time, Some(got));
        }
    }
    // The window ends before y enters the band: not settled, nothing reported.
    let s = first_order(&format!("kp = {k}"), 0.9 * ts, 8.0)
        .simulate()
        .unwrap()
        .summary;
    assert!(!s.events[0].settled && s.events[0].settling_time.is_none());
    assert!(!s.settled && s.settling_time.is_none() && s.steady_state_error.is_none());
}

/// Source: closed form. PI kp = ki = 1 on 1/(s+1): L = 1/s, y = 1 − e^{−t}; the equilibrium
/// is exactly the reference (integral action) and the settling time ln 50.
#[test]
fn pi_loop_equilibrium_is_the_reference_and_settling_is_ln50() {
    let s = first_order("kp = 1.0\nki = 1.0", 20.0, 30.0)
        .simulate()
        .unwrap()
        .summary;
    let e = &s.events[0];
    assert!((e.final_value - 1.0).abs() < 1e-15, "{}", e.final_value);
    assert!((e.settling_time.unwrap() - 50f64.ln()).abs() < 1e-5);
    assert!(s.steady_state_error.unwrap().abs() < 1e-15);
    // Too short a horizon: not settled, and then no steady-state error either.
    let s = first_order("kp = 1.0\nki = 1.0", 1.0, 3.0)
        .simulate()
        .unwrap()
        .summary;
    assert!(!s.settled && s.settling_time.is_none());
    assert!(s.steady_state_error.is_none());
}

/// The PID with derivative filter on `(s+0.5)/((s−1)(s+2)(s+3))·e^{−0.3s}`: the reference's
/// settled verdict and settling time are the same whether the disturbance comes at 20 or 30
/// (y is in the band from its last entry on in both windows), and agree with a sample-level
/// recount (last sample outside the band, to one output step).
#[test]
fn pid_reference_settling_does_not_depend_on_the_disturbance_time() {
    let lp = |at: f64| {
        Loop::from_toml_str(&format!(
            "[plant]\ntransfer = \"(s+0.5)/((s-1)*(s+2)*(s+3))\"\ndelay = 0.3\n\
             [controller]\ntype = \"pid\"\n[controller.pid]\nkp = 12.0\nki = 7.0\nkd = 1.0\n\
             filter = 10.0\n[[input]]\nkind = \"reference\"\nat = 0.0\nvalue = 1.0\n\
             [[input]]\nkind = \"disturbance\"\nat = {at}\nvalue = 1.0\n\
             [simulation]\nt_end = 40.0\noutput_step = 0.01\n"
        ))
        .unwrap()
    };
    let mut got = Vec::new();
    for at in [20.0, 30.0] {
        let r = lp(at).simulate().unwrap();
        let e = &r.summary.events[0];
        assert!(e.settled, "disturbance at {at}");
        // Integral action: the equilibrium is the reference.
        assert!((e.final_value - 1.0).abs() < 1e-12);
        let n = r.samples.partition_point(|s| s.t <= at);
        let last_out = r.samples[..n]
            .iter()
            .rposition(|s| (s.y - 1.0).abs() > 0.02)
            .unwrap();
        let t_out = r.samples[last_out].t;
        let ts = e.settling_time.unwrap();
        assert!(ts >= t_out && ts <= t_out + 0.01 + 1e-12, "{ts} vs {t_out}");
        got.push(ts);
    }
    assert_eq!(got[0], got[1]);
}

/// `tune`'s step certificate reads the equilibrium (exactly 1 under integral action), not
/// y(t_end), and reports a settling time only when settled.
#[test]
fn tune_certificate_final_value_is_the_equilibrium() {
    use delaystab::analysis::tune::{ControllerKind, Objective, TuneOptions, tune};
    use delaystab::lti::Plant;
    let plant = Plant::first_order(1.0, 1.0, 0.2).unwrap();
    let t = tune(
        &plant,
        ControllerKind::Pi,
        Objective::KiMs(2.0),
        &TuneOptions::default(),
    )
    .unwrap();
    let st = &t.step;
    assert_eq!(st.final_value_basis, Some(FinalValueBasis::Equilibrium));
    assert!((st.final_value - 1.0).abs() < 1e-12, "{}", st.final_value);
    assert_eq!(st.settled, st.settling_time.is_some());
    let ts = st
        .settling_time
        .expect("a Ms ≤ 2 PI loop settles within 8/|σ|");
    assert!(ts < st.t_end);
    // Sample-level recount against the exact equilibrium 1 (to one output step).
    let last_out = st
        .samples
        .iter()
        .rposition(|s| (s.1 - 1.0).abs() > 0.02)
        .unwrap();
    let dt = st.samples[1].0 - st.samples[0].0;
    assert!((ts - st.samples[last_out].0).abs() <= dt + 1e-12);
}
