//! `delaystab reproduce` end to end: every promised file exists, is non-empty and parses;
//! every claim has a verdict; the numbers in `summary.json` are what the library computes
//! through its public API.

use std::process::Command;

#[test]
fn reproduce_writes_a_well_formed_report() {
    let scratch = tempfile::TempDir::new().unwrap();
    let dir = scratch.path().join("report");
    let out = Command::new(env!("CARGO_BIN_EXE_delaystab"))
        .args(["reproduce", "--out", dir.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let html = std::fs::read_to_string(dir.join("index.html")).unwrap();
    let doc = roxmltree::Document::parse_with_options(
        &html,
        roxmltree::ParsingOptions {
            allow_dtd: true,
            ..Default::default()
        },
    )
    .expect("index.html is well-formed");
    // Every referenced file exists and parses.
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let figures = summary["figures"].as_array().unwrap();
    assert!(figures.len() >= 7);
    for f in figures {
        let svg = std::fs::read_to_string(dir.join(f["svg"].as_str().unwrap())).unwrap();
        roxmltree::Document::parse(&svg).expect("SVG parses as XML");
        let csv = std::fs::read_to_string(dir.join(f["csv"].as_str().unwrap())).unwrap();
        let mut lines = csv.lines();
        let header = lines.next().expect("CSV header");
        assert!(header.contains(','), "{header}");
        let cols = header.split(',').count();
        let first = lines.next().expect("CSV has data");
        assert_eq!(first.split(',').count(), cols);
    }
    for img in doc.descendants().filter(|n| n.has_tag_name("img")) {
        assert!(dir.join(img.attribute("src").unwrap()).exists());
    }
    // One row per claim, each with a verdict.
    let claims = summary["claims"].as_array().unwrap();
    for id in [
        "tau_bound",
        "corollary1",
        "exact_gain_set",
        "F",
        "fig5",
        "fig6_delay",
        "fig6_params",
        "fig7",
        "cstr_linearisation",
    ] {
        assert!(claims.iter().any(|c| c["id"] == id), "missing claim {id}");
    }
    let rows = doc.descendants().filter(|n| n.has_tag_name("tr")).count();
    assert!(rows > claims.len());
    // Source: ERRATA 2 — 533.20 < k < 926.70 with the α scaling.
    let c1 = summary["numbers"]["corollary1"].as_array().unwrap();
    assert!(
        (c1[0].as_f64().unwrap() - 533.20).abs() < 0.01
            && (c1[1].as_f64().unwrap() - 926.70).abs() < 0.01
    );
    check_verdicts(claims);
    check_numbers(&summary["numbers"]);
}

/// Every claims row has a known verdict and a computed value.
fn check_verdicts(claims: &[serde_json::Value]) {
    const VERDICTS: [&str; 5] = [
        "holds",
        "holds_with_correction",
        "differs",
        "not_reproducible",
        "beyond",
    ];
    assert!(!claims.is_empty());
    for c in claims {
        let v = c["verdict"].as_str().unwrap_or_default();
        assert!(VERDICTS.contains(&v), "claim {}: verdict {v:?}", c["id"]);
        assert!(
            !c["computed"].as_str().unwrap_or_default().is_empty(),
            "claim {} has no computed value",
            c["id"]
        );
    }
}

fn close(json: &serde_json::Value, want: f64, what: &str) {
    let got = json
        .as_f64()
        .unwrap_or_else(|| panic!("{what}: not a number: {json}"));
    assert!(
        (got - want).abs() <= 1e-12 * want.abs().max(1.0),
        "{what}: summary.json {got} vs library {want}"
    );
}

/// The report's numbers against the library's public API, called here independently.
fn check_numbers(n: &serde_json::Value) {
    use delaystab::analysis::robust::{RobustOptions, delay_robustness};
    use delaystab::report::reproduce::{FIG6_DELAY12, FIG6_NOMINAL, PAPER_DELAY, PAPER_TRANSFER};
    use delaystab::sim::model::Loop;
    let plant = delaystab::lti::parse_plant(PAPER_TRANSFER)
        .unwrap()
        .with_delay(PAPER_DELAY)
        .unwrap();
    // The exact stabilising gain set (D-subdivision), serialised as `{lo, hi}` (docs/json.md).
    let set = delaystab::stability::gains::stabilizing_gains(&plant)
        .unwrap()
        .intervals;
    let js = n["exact_stabilizing_gains"].as_array().unwrap();
    assert_eq!(js.len(), set.len());
    for (j, iv) in js.iter().zip(&set) {
        close(&j["lo"], iv.lo.unwrap(), "gain interval lo");
        close(&j["hi"], iv.hi.unwrap(), "gain interval hi");
    }
    // The robust delay interval of the Fig. 6 design.
    let lp = Loop::from_toml_str(FIG6_NOMINAL).unwrap();
    let d = delay_robustness(&lp, &RobustOptions::default()).unwrap();
    let iv = d.nominal_interval.unwrap();
    let jd = &n["robustness"]["stable_sets"]["delay"]["nominal_interval"];
    close(&jd["lo"], iv.lo, "robust delay lo");
    close(&jd["hi"], iv.hi.unwrap(), "robust delay hi");
    // Source: ERRATA 9 / the paper's Fig. 6 — the 12 % longer delay is inside the interval.
    assert!(iv.contains(0.28) && iv.contains(0.22));
    // The spectrum reported for the 12 % run is the loop's.
    let plus = Loop::from_toml_str(FIG6_DELAY12)
        .unwrap()
        .spectrum()
        .unwrap();
    close(
        &n["fig6_delay_plus12"]["spectral_abscissa"],
        plus.spectral_abscissa,
        "fig6 +12 % spectral abscissa",
    );
}
