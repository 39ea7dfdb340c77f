//! `simulate --basin`: the largest step for which a nonlinear loop still
//! converges, by bisection with simulation, against a closed form.

mod common;
use common::run;

/// P control u = sat(2(r − y)), |u| ≤ 1, of the unstable 1/(s − 1).
const SATURATED: &str = "[plant]\ntransfer = \"1/(s-1)\"\ndelay = 0.0\n[controller]\n\
    type = \"pid\"\n[controller.pid]\nkp = 2.0\nki = 0.0\nkd = 0.0\nu_min = -1.0\nu_max = 1.0\n\
    [[input]]\nkind = \"reference\"\nat = 0.0\nvalue = 0.1\n[simulation]\nt_end = 30.0\n";

/// Source: closed form. With ẏ = y + u and u = 2(v − y), the equilibrium is y = 2v with
/// u = −2v, admissible only for |2v| ≤ 1; below v = 1/2 the run from y = 0 stays unsaturated
/// (u goes from 2v to −2v) and converges with time constant 1; above it u pins at −1 once
/// y > 1 and ẏ = y − 1 > 0 diverges. So the reference-step limit is exactly 1/2.
#[test]
fn reference_step_limit_of_a_saturated_unstable_loop_is_one_half() {
    let dir = tempfile::TempDir::new().unwrap();
    let sc = dir.path().join("sat.toml");
    std::fs::write(&sc, SATURATED).unwrap();
    let sc = sc.to_string_lossy().into_owned();
    let (code, out, err) = run(&[
        "simulate",
        &sc,
        "--basin",
        "reference",
        "--basin-t-end",
        "30",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let lo = v["converges"].as_f64().unwrap();
    let hi = v["fails"].as_f64().unwrap();
    assert!(lo < 0.5 && 0.5 < hi, "bracket [{lo}, {hi}] must hold 1/2");
    assert!(
        hi / lo < 1.03,
        "bracket [{lo}, {hi}] wider than the 2 % asked"
    );
    assert_eq!(v["signal"], "reference");

    let (code, text, _) = run(&[
        "simulate",
        &sc,
        "--basin",
        "reference",
        "--basin-t-end",
        "30",
    ]);
    assert_eq!(code, 0);
    assert!(text.contains("does not converge for"), "{text}");
    assert!(text.contains("convergence test"), "{text}");

    for bad in [
        vec!["--basin", "pressure"],
        vec!["--basin", "reference", "--basin-t-end", "-1"],
        vec!["--basin", "reference", "--basin-start", "0"],
        vec!["--basin", "reference", "--csv", "x.csv"],
    ] {
        let mut args = vec!["simulate", sc.as_str()];
        args.extend(bad.iter().copied());
        let (code, out, err) = run(&args);
        assert_eq!(code, 2, "{bad:?}: {err}");
        assert!(out.is_empty(), "{bad:?}: stdout {out}");
        assert!(err.ends_with('\n'), "{bad:?}: {err:?}");
    }
    let (_, _, err) = run(&[
        "simulate",
        &sc,
        "--basin",
        "reference",
        "--basin-t-end",
        "-1",
    ]);
    assert!(err.contains("--basin-t-end"), "{err}");
}
