//! Replay of `regressions.toml`: each case is re-run through the check that found it; a case
//! marked `known_defect` (a defect found on a branch where it is not yet fixed) is reported
//! but fails only under `DELAYSTAB_VERIFY_STRICT=1`.

use crate::Failure;
use crate::families::{
    Outcome, PredictorCase, pid_recheck, plane_recheck, predictor_recheck, recheck,
};

#[derive(serde::Deserialize)]
struct File {
    #[serde(default)]
    known: Vec<Known>,
    #[serde(default)]
    case: Vec<Case>,
}

/// A family/check whose random failures are a recorded, not yet fixed defect.
#[derive(serde::Deserialize, Clone)]
pub struct Known {
    pub defect: String,
    pub family: String,
    pub check: String,
}

#[derive(serde::Deserialize)]
struct Case {
    check: String,
    plant: String,
    num: Vec<f64>,
    den: Vec<f64>,
    tau: f64,
    k: f64,
    oracle: String,
    #[serde(default)]
    known_defect: Option<String>,
    /// Check `plane_count`: the plane (`ki_kd` or `kp_ki`), its fixed gain, the derivative
    /// filter's N (absent: unfiltered) and the point `[x, y]` (absent: every region's sample).
    #[serde(default)]
    plane: Option<String>,
    #[serde(default)]
    fixed: f64,
    #[serde(default)]
    filter_n: Option<f64>,
    #[serde(default)]
    point: Option<[f64; 2]>,
    /// Check `pid_count`: the gains `[kp, ki, kd]` (with `filter_n`).
    #[serde(default)]
    pid: Option<[f64; 3]>,
    /// Checks `predictor_matched` / `predictor_mismatch`: the model (`num`, `den`, `tau`) is
    /// realised as `realization` with the placed `poles` (`[re, im]`, both of a pair) and gain
    /// `k`; the mismatched true plant is `true_num/true_den e^(−true_tau s)`.
    #[serde(default)]
    realization: Option<String>,
    #[serde(default)]
    poles: Vec<[f64; 2]>,
    #[serde(default)]
    true_num: Option<Vec<f64>>,
    #[serde(default)]
    true_den: Option<Vec<f64>>,
    #[serde(default)]
    true_tau: Option<f64>,
}

fn load() -> File {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/differential/regressions.toml"
    );
    let text = std::fs::read_to_string(path).expect("regressions.toml");
    toml::from_str(&text).expect("regressions.toml parses")
}

pub fn known_defects() -> Vec<Known> {
    load().known
}

pub struct Replay {
    pub cases: usize,
    /// Failing cases with their `known_defect` mark.
    pub results: Vec<(Failure, Option<String>)>,
    /// Marked cases that pass now.
    pub fixed: Vec<String>,
}

pub fn replay() -> Replay {
    let file = load();
    let mut out = Replay {
        cases: file.case.len(),
        results: Vec::new(),
        fixed: Vec::new(),
    };
    for c in &file.case {
        let check: &'static str = Box::leak(c.check.clone().into_boxed_str());
        let fail = |expected: String, got: String| Failure {
            family: "regression",
            check,
            seed: 0,
            index: 0,
            expr: c.plant.clone(),
            num: c.num.clone(),
            den: c.den.clone(),
            tau: c.tau,
            k: c.k,
            expected,
            got,
        };
        let outcome = match (c.plane.as_deref(), c.pid) {
            _ if c.check.starts_with("predictor_") => {
                let true_plant = match (&c.true_num, &c.true_den, c.true_tau) {
                    (Some(n), Some(d), Some(t)) => Some((n.as_slice(), d.as_slice(), t)),
                    _ => None,
                };
                let pc = PredictorCase {
                    realization: c.realization.as_deref().unwrap_or("Controllable"),
                    poles: &c.poles,
                    true_plant,
                };
                predictor_recheck(&c.num, &c.den, c.tau, c.k, &pc)
            }
            (Some(plane), _) => {
                plane_recheck(&c.num, &c.den, c.tau, c.filter_n, plane, c.fixed, c.point)
            }
            (None, Some(g)) => pid_recheck(&c.num, &c.den, c.tau, c.filter_n, g),
            (None, None) => recheck(&c.check, &c.num, &c.den, c.tau, c.k),
        };
        match outcome {
            Outcome::Pass => {
                if let Some(d) = &c.known_defect {
                    out.fixed
                        .push(format!("{d}: {} (τ = {:e}, k = {:e})", c.plant, c.tau, c.k));
                }
            }
            Outcome::Fail { got, .. } => out
                .results
                .push((fail(c.oracle.clone(), got), c.known_defect.clone())),
            Outcome::OracleUndecided => out.results.push((
                fail(
                    c.oracle.clone(),
                    "the oracle is undecided on a committed case".into(),
                ),
                None,
            )),
            Outcome::Refused => out.results.push((
                fail(c.oracle.clone(), "refused as an input error".into()),
                c.known_defect.clone(),
            )),
        }
    }
    out
}
