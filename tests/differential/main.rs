//! Differential testing: seeded random problems over the whole input space, each answer of
//! the library checked against an oracle written here that cannot share its bugs
//! (docs/verification.md). `DELAYSTAB_VERIFY_CASES` (cases per family, default the CI size)
//! and `DELAYSTAB_VERIFY_SEED` choose the run; `scripts/verify` runs it long.
//!
//! A failure prints its seed, index, plant, delay, gain, the oracle's value and the library's,
//! shrunk to the simplest delay and gain that still fail, as a `[[case]]` block for
//! `tests/differential/regressions.toml`, which is replayed first.

// `!(x > 0.0)` is meant: it is true for NaN too.
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::too_many_arguments)]

mod families;
mod generate;
mod oracle;
mod predictor;
mod region;
mod regressions;
mod robust;
mod sweep;

use std::fmt::Write as _;

/// One disagreement between the library and an oracle.
#[derive(Debug, Clone)]
pub struct Failure {
    pub family: &'static str,
    pub check: &'static str,
    pub seed: u64,
    pub index: u64,
    pub expr: String,
    pub num: Vec<f64>,
    pub den: Vec<f64>,
    pub tau: f64,
    pub k: f64,
    pub expected: String,
    pub got: String,
}

impl Failure {
    /// The case as a regression block.
    pub fn toml(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "[[case]]");
        let _ = writeln!(s, "check = {:?}", self.check);
        let _ = writeln!(s, "plant = {:?}", self.expr);
        let _ = writeln!(s, "num = {:?}", self.num);
        let _ = writeln!(s, "den = {:?}", self.den);
        let _ = writeln!(s, "tau = {:e}", self.tau);
        let _ = writeln!(s, "k = {:e}", self.k);
        let _ = writeln!(s, "oracle = {:?}", self.expected);
        let _ = writeln!(s, "library = {:?}", self.got);
        s
    }
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "[{}/{}] seed {} index {}: plant {} (τ = {:e}), k = {:e}: oracle {}, library {}",
            self.family,
            self.check,
            self.seed,
            self.index,
            self.expr,
            self.tau,
            self.k,
            self.expected,
            self.got
        )
    }
}

/// Counts of one family.
#[derive(Debug, Default, Clone)]
pub struct Tally {
    pub cases: usize,
    pub checks: usize,
    /// The oracle could not decide (near a boundary, or over its budget).
    pub oracle_undecided: usize,
    /// The library refused the input as outside its documented limits.
    pub refused: usize,
    pub failures: Vec<Failure>,
    /// The slowest case: seconds and index.
    pub slowest: Option<(f64, u64)>,
    /// Library calls that took over [`SLOW_CALL`] seconds: seconds, index, call and case.
    pub slow_calls: Vec<(f64, u64, String)>,
    /// Probes a family bounded (not run) to keep a case's cost down, counted.
    pub bounded: usize,
}

/// A single library call slower than this (seconds) is reported as a performance defect.
pub const SLOW_CALL: f64 = 1.0;

impl Tally {
    pub fn merge(&mut self, o: Tally) {
        self.cases += o.cases;
        self.checks += o.checks;
        self.oracle_undecided += o.oracle_undecided;
        self.refused += o.refused;
        self.failures.extend(o.failures);
        self.slow_calls.extend(o.slow_calls);
        self.bounded += o.bounded;
        self.slowest = match (self.slowest, o.slowest) {
            (Some(a), Some(b)) => Some(if b.0 > a.0 { b } else { a }),
            (a, b) => a.or(b),
        };
    }
}

fn env_u64(name: &str, default: u64) -> u64 {
    match std::env::var(name) {
        Ok(v) => v
            .trim()
            .parse()
            .unwrap_or_else(|_| panic!("{name} = {v:?} is not a number")),
        Err(_) => default,
    }
}

/// CI size: cases per family of the fixed seed.
const CI_CASES: u64 = 20;
const CI_SEED: u64 = 20_240_917;

#[test]
fn differential() {
    let cases = env_u64("DELAYSTAB_VERIFY_CASES", CI_CASES);
    let seed = env_u64("DELAYSTAB_VERIFY_SEED", CI_SEED);
    let strict = std::env::var("DELAYSTAB_VERIFY_STRICT").is_ok_and(|v| v == "1");
    let known = regressions::known_defects();
    let started = std::time::Instant::now();

    let mut report = String::new();
    let mut failing = 0usize;
    let mut known_count = 0usize;

    // Replayed regression cases first.
    let replay = regressions::replay();
    let _ = writeln!(report, "regressions: {} cases replayed", replay.cases);
    for (f, defect) in &replay.results {
        match defect {
            Some(d) if !strict => {
                known_count += 1;
                let _ = writeln!(report, "  KNOWN {d}: {f}");
            }
            _ => {
                failing += 1;
                let _ = writeln!(report, "  FAIL {f}");
            }
        }
    }
    for d in &replay.fixed {
        let _ = writeln!(report, "  passes now (remove its known_defect mark): {d}");
    }

    let _ = writeln!(report, "families (seed {seed}, {cases} cases each):");
    let only = std::env::var("DELAYSTAB_VERIFY_FAMILY").ok();
    for fam in families::ALL {
        if only
            .as_deref()
            .is_some_and(|o| !o.split(',').any(|n| n.trim() == fam.name))
        {
            continue;
        }
        let t0 = std::time::Instant::now();
        let t = (fam.run)(seed, cases);
        let mut fam_known = 0;
        let mut fam_fail = Vec::new();
        for f in &t.failures {
            match known
                .iter()
                .find(|k| k.family == f.family && k.check == f.check)
            {
                Some(k) if !strict => {
                    fam_known += 1;
                    let _ = k;
                }
                _ => fam_fail.push(f),
            }
        }
        let _ = writeln!(
            report,
            "  {:<14} {:>6} cases {:>7} checks  {:>4} failed  {:>4} known-defect  {:>4} oracle-undecided  {:>4} refused  {:>4} bounded  {:.1} s",
            fam.name,
            t.cases,
            t.checks,
            fam_fail.len(),
            fam_known,
            t.oracle_undecided,
            t.refused,
            t.bounded,
            t0.elapsed().as_secs_f64()
        );
        let mut slow = t.slow_calls.clone();
        slow.sort_by(|a, b| b.0.total_cmp(&a.0));
        if !slow.is_empty() {
            let _ = writeln!(
                report,
                "    {} library calls over {SLOW_CALL} s; slowest:",
                slow.len()
            );
        }
        for (secs, i, what) in slow.iter().take(5) {
            let _ = writeln!(report, "      {secs:.2} s  index {i}: {what}");
        }
        if let Some((secs, i)) = t.slowest {
            let _ = writeln!(report, "    slowest case: index {i}, {secs:.2} s");
        }
        let mut shown = 0;
        for f in &t.failures {
            let mark = known
                .iter()
                .find(|k| k.family == f.family && k.check == f.check);
            if shown < 12 {
                let tag = match mark {
                    Some(k) if !strict => format!("KNOWN {}", k.defect),
                    _ => "FAIL".into(),
                };
                let _ = writeln!(report, "    {tag} {f}");
                shown += 1;
            }
        }
        if t.failures.len() > shown {
            let _ = writeln!(report, "    … {} more", t.failures.len() - shown);
        }
        // The first shrunk failure of each check, as a block to commit.
        let mut seen = std::collections::HashSet::new();
        for f in &t.failures {
            if seen.insert(f.check) {
                let s = families::shrink(f);
                let _ = writeln!(report, "    shrunk:\n{}", indent(&s.toml(), 6));
            }
        }
        failing += fam_fail.len();
        known_count += fam_known;
    }
    let _ = writeln!(
        report,
        "total: {failing} failing, {known_count} known-defect, {:.1} s",
        started.elapsed().as_secs_f64()
    );
    println!("{report}");
    assert!(failing == 0, "{failing} differential failures:\n{report}");
}

fn indent(s: &str, n: usize) -> String {
    let pad = " ".repeat(n);
    s.lines().map(|l| format!("{pad}{l}\n")).collect()
}
