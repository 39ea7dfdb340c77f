//! Basin limits of the nonlinear CSTR loop.
//!
//! Source: a user's report — with `examples/cstr_predictor.toml` and no feed disturbance, a
//! set-point step of 0.0005 drifts to y/r = 1.88 at 80 h, still rising, and 0.00005 settles:
//! the limit lies between them.

use delaystab::analysis::basin::{BasinOptions, basin_limit, converged, with_step};
use delaystab::models::cstr::CstrInput;
use delaystab::sim::model::{Loop, Signal};

fn cstr() -> Loop {
    Loop::from_toml_str(include_str!("../examples/cstr_predictor.toml")).unwrap()
}

#[test]
fn set_point_limit_lies_between_the_issues_runs() {
    let lp = cstr();
    // The issue's two runs, independently of the bisection.
    assert!(converged(
        &with_step(&lp, Signal::Reference, 5e-5, 80.0).run().unwrap()
    ));
    assert!(!converged(
        &with_step(&lp, Signal::Reference, 5e-4, 80.0).run().unwrap()
    ));
    let b = basin_limit(&lp, Signal::Reference, &BasinOptions::default()).unwrap();
    let fails = b.fails.unwrap();
    assert!(
        b.converges >= 5e-5 && fails <= 5e-4,
        "{} {fails}",
        b.converges
    );
    assert!(fails - b.converges <= 0.02 * fails * 1.0001);
    assert!(converged(&b.below) && !converged(b.above.as_ref().unwrap()));
}

#[test]
fn feed_temperature_limit_is_bracketed() {
    let lp = cstr();
    let sig = Signal::Reactor(CstrInput::Tf);
    let b = basin_limit(&lp, sig, &BasinOptions::default()).unwrap();
    let fails = b.fails.unwrap();
    assert!(b.converges < fails);
    // Re-run both ends independently of the bisection's bookkeeping.
    assert!(converged(
        &with_step(&lp, sig, b.converges, 80.0).run().unwrap()
    ));
    assert!(!converged(&with_step(&lp, sig, fails, 80.0).run().unwrap()));
}
