//! `region` off the tabulated range and its accounting: a fast lightly damped pair answers
//! (closed form), a set beyond the documented boundary limit is an input error naming it, and
//! the JSON counts undecided points (none here: no valid input of eq. 9 is known to fail; the
//! collection of a failing point is unit-tested in `delaystab::stability::region`).

mod common;
use common::run;

/// Source: closed form — 2ζw = 20 > 1, so the set is Lemma 2's [0, 1 − 2ζ/w) (Routh at θ = 0
/// and the interlacing bound). Exit 1 ("did not reach the gain bound") before.
#[test]
fn region_answers_far_off_the_table_and_counts_undecided_points() {
    let args = ["region", "--zeta", "1e-4", "--wn-over-a", "1e5"];
    let (code, out, err) = run(&[&args[..], &["--json"]].concat());
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let p = &v["points"][0];
    let hi = p["set"][0]["hi"].as_f64().unwrap();
    assert!((hi - (1.0 - 2e-4 / 1e5)).abs() < 1e-13, "{hi}");
    assert_eq!(v["undecided"].as_array().unwrap().len(), 0);
    assert_eq!(v["summary"]["undecided"], 0);
    assert_eq!(v["summary"]["points"], 1);
    let (code, text, _) = run(&args);
    assert_eq!(code, 0);
    assert!(!text.lines().next().unwrap().starts_with("warning:"));
}

/// The documented limit: refused at once, exit status 2, the limit named.
#[test]
fn region_beyond_the_boundary_limit_is_an_input_error() {
    let t0 = std::time::Instant::now();
    let (code, out, err) = run(&["region", "--zeta", "0", "--wn-over-a", "1e6"]);
    assert_eq!(code, 2, "{out}{err}");
    assert!(err.contains("MAX_THETA_BOUNDARIES"), "{err}");
    assert!(out.is_empty());
    assert!(t0.elapsed().as_secs_f64() < 10.0);
}
