//! The toolkit commands from the command line: plant forms, bode, margins (Ms, Mt, disk
//! margin, unstable loops), locus.

mod common;
use common::run;

const PAPER: &str = "0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)";

fn json(args: &[&str]) -> serde_json::Value {
    let (code, out, err) = run(args);
    assert_eq!(code, 0, "{args:?}: {err}");
    serde_json::from_str(&out).expect("stdout is one JSON object")
}

fn bad(args: &[&str]) -> String {
    let (code, out, err) = run(args);
    assert_eq!(code, 2, "{args:?}: {out} {err}");
    assert!(out.is_empty(), "{args:?} printed {out}");
    assert!(err.ends_with('\n'));
    err
}

/// Source: the expression parser — every plant form gives the same roots as the expression
/// 2/((s − 1)(s + 2))·e^(−0.3 s) = 2/(s² + s − 2)·e^(−0.3 s).
#[test]
fn every_plant_form_gives_the_same_loop() {
    let scratch = tempfile::TempDir::new().unwrap();
    let ss = scratch.path().join("plant.toml");
    std::fs::write(
        &ss,
        "a = [[0.0, 1.0], [2.0, -1.0]]\nb = [0.0, 1.0]\nc = [2.0, 0.0]\ndelay = 0.3\n",
    )
    .unwrap();
    let ss = ss.to_str().unwrap().to_string();
    let forms: Vec<Vec<&str>> = vec![
        vec!["2/((s-1)*(s+2))*exp(-0.3*s)"],
        vec!["--num", "2", "--den", "1,1,-2", "--delay", "0.3"],
        vec!["--zpk", ";1,-2;2", "--delay", "0.3"],
        vec!["--zpk-poles=1,-2", "--zpk-gain", "2", "--delay", "0.3"],
        vec!["--ss", &ss],
        vec![
            "--a", "0,1;2,-1", "--b", "0;1", "--c", "2,0", "--delay", "0.3",
        ],
    ];
    let mut reference: Option<Vec<(f64, f64)>> = None;
    for f in &forms {
        let mut args = vec!["roots"];
        args.extend(f.iter().copied());
        args.extend(["--gain", "1.5", "--count", "4", "--json"]);
        let v = json(&args);
        let roots: Vec<(f64, f64)> = v["roots"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| {
                (
                    r["value"]["re"].as_f64().unwrap(),
                    r["value"]["im"].as_f64().unwrap(),
                )
            })
            .collect();
        match &reference {
            None => reference = Some(roots),
            Some(r) => {
                assert_eq!(r.len(), roots.len(), "{f:?}");
                for (a, b) in r.iter().zip(&roots) {
                    assert!(
                        (a.0 - b.0).abs() < 1e-9 && (a.1 - b.1).abs() < 1e-9,
                        "{f:?}"
                    );
                }
            }
        }
    }
}

#[test]
fn bad_plant_forms_exit_2() {
    let scratch = tempfile::TempDir::new().unwrap();
    bad(&["analyze", "1/(s-1)", "--num", "1", "--den", "1,-1"]);
    bad(&["analyze", "1/(s-1)", "--delay", "0.1"]);
    bad(&["analyze", "--num", "1,0", "--den", "1,1"]);
    bad(&["analyze", "--zpk", ";-1+2j;1"]);
    bad(&["analyze", "--zpk", "-1;1"]);
    bad(&["analyze", "--a", "1,2;3", "--b", "1", "--c", "1"]);
    bad(&["analyze", "--a", "1", "--b", "1", "--c", "1", "--d", "1"]);
    bad(&[
        "analyze",
        "--ss",
        scratch
            .path()
            .join("missing_dir_ss")
            .join("plant.toml")
            .to_str()
            .unwrap(),
    ]);
    let e = bad(&["analyze", "--num", "1,x", "--den", "1,1"]);
    assert!(e.contains("--num"), "{e}");
}

/// Source: closed form — 1/(s − 1)e^(−0.2 s) is stable only for 1 < k < 7.1…; at k = 8 the
/// loop is unstable, so the output must say so first and report no margins.
#[test]
fn margins_of_an_unstable_loop_are_not_margins() {
    let (code, out, _) = run(&["margins", "--first-order", "1,1,0.2", "--gain", "8"]);
    assert_eq!(code, 0);
    assert!(out.starts_with("UNSTABLE"), "{out}");
    assert!(!out.contains("phase margin"), "{out}");
    let (_, raw, _) = run(&[
        "margins",
        "--first-order",
        "1,1,0.2",
        "--gain",
        "8",
        "--json",
    ]);
    assert!(
        raw.starts_with("{\n  \"stable\": false,"),
        "stable first: {raw}"
    );
    let v = json(&[
        "margins",
        "--first-order",
        "1,1,0.2",
        "--gain",
        "8",
        "--json",
    ]);
    assert_eq!(v["stable"], false);
    assert!(v["phase_margins"].as_array().unwrap().is_empty());
    for k in ["gain_margin", "delay_margin", "ms", "mt", "disk_margin"] {
        assert!(v[k].is_null(), "{k}");
    }
    let c = &v["gain_crossovers"][0];
    assert!((c["omega"].as_f64().unwrap() - 63f64.sqrt()).abs() < 1e-9);
}

/// Source: second algorithm — the disk margin's gain range lies within the exact gain margin
/// (D-subdivision) at the paper's k = 600, and Ms ≥ 1.
#[test]
fn margins_json_has_ms_mt_and_disk_margin() {
    let v = json(&["margins", PAPER, "--gain", "600", "--json"]);
    assert_eq!(v["stable"], true);
    let ms = &v["ms"];
    assert!(ms["value"].as_f64().unwrap() >= 1.0 && ms["omega"].is_number());
    assert!(ms["upper_bound"].as_f64().unwrap() >= ms["value"].as_f64().unwrap());
    assert!(v["mt"]["value"].as_f64().unwrap() > 0.0);
    let d = &v["disk_margin"];
    let (lo, hi) = (
        d["gain_factors"]["lo"].as_f64().unwrap(),
        d["gain_factors"]["hi"].as_f64().unwrap(),
    );
    let gm = &v["gain_margin"];
    assert!(lo >= gm["factors"]["lo"].as_f64().unwrap() - 1e-9);
    assert!(hi <= gm["factors"]["hi"].as_f64().unwrap() + 1e-9);
    assert!(d["phase_deg"].as_f64().unwrap() > 0.0);
    let (_, out, _) = run(&["margins", PAPER, "--gain", "600"]);
    assert!(
        out.contains("Ms = ") && out.contains("disk margin α = "),
        "{out}"
    );
}

/// Source: closed form — k/(s + a)e^(−τs): |L| = k/√(a² + ω²), phase −atan(ω/a) − ωτ.
#[test]
fn bode_json_csv_and_svg() {
    let scratch = tempfile::TempDir::new().unwrap();
    let v = json(&[
        "bode", "--num", "3", "--den", "1,2", "--delay", "0.7", "--gain", "1", "--w-min", "0.01",
        "--w-max", "100", "--points", "50", "--json",
    ]);
    let pts = v["points"].as_array().unwrap();
    assert_eq!(pts.len(), 50);
    for p in pts {
        let w = p["omega"].as_f64().unwrap();
        let db = 20.0 * (3.0 / (4.0 + w * w).sqrt()).log10();
        assert!((p["magnitude_db"].as_f64().unwrap() - db).abs() < 1e-10);
        let ph = (-(w / 2.0).atan() - 0.7 * w).to_degrees();
        assert!((p["phase_deg"].as_f64().unwrap() - ph).abs() < 1e-8);
        assert!(p["response"]["re"].is_number() && p["response"]["im"].is_number());
    }
    let csv = scratch.path().join("bode.csv");
    let svg = scratch.path().join("bode.svg");
    let (code, out, err) = run(&[
        "bode",
        PAPER,
        "--gain",
        "600",
        "--points",
        "100",
        "--csv",
        csv.to_str().unwrap(),
        "--out",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("wrote 100 rows"));
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text.lines().count(), 101);
    assert!(text.starts_with("omega,magnitude,magnitude_db,phase_deg,re,im\n"));
    let s = std::fs::read_to_string(&svg).unwrap();
    roxmltree::Document::parse(&s).expect("valid SVG");
    bad(&["bode", PAPER, "--out", "x.pdf"]);
    let missing = scratch.path().join("missing_dir");
    let into_missing = missing.join("x.csv");
    bad(&["bode", PAPER, "--csv", into_missing.to_str().unwrap()]);
    assert!(!missing.exists(), "no folder is created");
    bad(&["bode", PAPER, "--w-min", "10", "--w-max", "1"]);
}

/// Source: second algorithm — the locus' boundary crossings are the ends of `analyze`'s exact
/// stabilising interval (533.20 < k < 926.70 for the paper's plant).
#[test]
fn locus_crossings_are_the_analyze_interval() {
    let scratch = tempfile::TempDir::new().unwrap();
    let a = json(&["analyze", PAPER, "--json"]);
    let g = &a["stabilizing_gains"][0];
    let v = json(&[
        "locus", PAPER, "--k-min", "0", "--k-max", "1200", "--points", "40", "--json",
    ]);
    let cr: Vec<f64> = v["crossings"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["boundary"] == true)
        .map(|c| c["k"].as_f64().unwrap())
        .collect();
    for end in [g["lo"].as_f64().unwrap(), g["hi"].as_f64().unwrap()] {
        assert!(
            cr.iter().any(|k| (k - end).abs() < 1e-9 * end),
            "{end} in {cr:?}"
        );
    }
    let r = &v["stabilizing_gains"][0];
    assert!(r["lo"].is_number() && r["hi"].is_number());
    assert!(v["samples"][0]["roots"][0]["re"].is_number());
    let svg = scratch.path().join("locus.svg");
    let (code, out, err) = run(&[
        "locus",
        PAPER,
        "--k-min",
        "0",
        "--k-max",
        "1200",
        "--points",
        "30",
        "--out",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("crossing at k = 533.2"), "{out}");
    roxmltree::Document::parse(&std::fs::read_to_string(&svg).unwrap()).expect("valid SVG");
    bad(&["locus", PAPER, "--k-min", "5", "--k-max", "1"]);
}
