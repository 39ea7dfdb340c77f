//! `delaystab reproduce` end to end: every promised file exists, is non-empty and parses.

use std::process::Command;

#[test]
fn reproduce_writes_a_well_formed_report() {
    let dir = std::env::temp_dir().join(format!("delaystab-reproduce-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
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
    let _ = std::fs::remove_dir_all(&dir);
}
