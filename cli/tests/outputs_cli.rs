//! Files only where asked, errors that name the user's flags, readable numbers: figures in the
//! format their extension names or refused, no folders created for
//! output files, no internal parameter names in messages, no 48-digit fixed point.

mod common;
use common::run;

use std::path::Path;

const PAPER: &str = "0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)";

/// Exit status 2, nothing on stdout, the message on stderr ending with a newline.
fn bad(args: &[&str]) -> String {
    let (code, out, err) = run(args);
    assert_eq!(code, 2, "{args:?}: {out} {err}");
    assert!(out.is_empty(), "{args:?} printed {out}");
    assert!(err.ends_with('\n'), "{err:?}");
    err
}

fn example(name: &str) -> String {
    format!("{}/../examples/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Source: the PNG specification (ISO/IEC 15948, §5.2: the 8-byte signature and the IHDR
/// chunk first) and the SVG namespace — `.png` writes a PNG, `.svg` an SVG document.
#[test]
fn the_extension_names_the_format() {
    let scratch = tempfile::TempDir::new().unwrap();
    let png = scratch.path().join("nyq.png");
    let (code, _, err) = run(&["plot", "nyquist", PAPER, "--gain", "600", "--out", s(&png)]);
    assert_eq!(code, 0, "{err}");
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    assert_eq!(&bytes[12..16], b"IHDR");
    let (w, h) = (
        u32::from_be_bytes(bytes[16..20].try_into().unwrap()),
        u32::from_be_bytes(bytes[20..24].try_into().unwrap()),
    );
    assert!(w >= 100 && h >= 100, "{w}×{h}");
    let svg = scratch.path().join("bode.svg");
    let (code, _, err) = run(&["bode", PAPER, "--gain", "600", "--out", s(&svg)]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&svg).unwrap();
    let doc = roxmltree::Document::parse(&text).expect("well-formed SVG");
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    assert_eq!(
        doc.root_element().tag_name().namespace(),
        Some("http://www.w3.org/2000/svg")
    );
}

/// Source: docs/json.md — an extension the plot backends cannot write is refused, with
/// nothing written (no SVG bytes in a `.pdf`).
#[test]
fn an_unsupported_extension_is_refused() {
    let scratch = tempfile::TempDir::new().unwrap();
    for (args, file) in [
        (vec!["plot", "nyquist", PAPER, "--gain", "600"], "nyq.pdf"),
        (vec!["plot", "roots", PAPER, "--gain", "600"], "roots.jpg"),
        (vec!["bode", PAPER, "--gain", "600"], "bode.pdf"),
        (vec!["locus", PAPER], "locus.eps"),
        (vec!["plot", "nyquist", PAPER, "--gain", "600"], "noext"),
    ] {
        let out = scratch.path().join(file);
        let _ = std::fs::remove_file(&out);
        let mut a = args.clone();
        a.extend(["--out", s(&out)]);
        let err = bad(&a);
        assert!(err.contains("--out"), "{err}");
        assert!(
            err.contains("unsupported extension") || err.contains("no extension"),
            "{err}"
        );
        assert!(!out.exists(), "{file} was written");
    }
}

/// Source: docs/json.md — an output file in a folder that does not exist fails with exit 2
/// naming the path, and no folder is created.
#[test]
fn a_missing_folder_is_not_created() {
    let scratch = tempfile::TempDir::new().unwrap();
    let root = scratch.path().join("missing_root");
    let csv = root.join("dir").join("x.csv");
    let fig6 = example("fig6_nominal.toml");
    for args in [
        vec!["simulate", &fig6, "--csv", s(&csv)],
        vec!["bode", PAPER, "--csv", s(&csv)],
    ] {
        let err = bad(&args);
        assert!(err.contains("--csv") && err.contains(s(&csv)), "{err}");
    }
    let svg = root.join("dir").join("x.svg");
    let err = bad(&["plot", "nyquist", PAPER, "--gain", "600", "--out", s(&svg)]);
    assert!(err.contains(s(&svg)), "{err}");
    let err = bad(&[
        "robust",
        &fig6,
        "--points",
        "11",
        "--out",
        s(&root.join("a").join("b")),
    ]);
    assert!(err.contains("--out"), "{err}");
    assert!(!root.exists(), "a folder was created: {}", root.display());
}

/// Source: the flags in `--help` — error messages name them, never the library's internal
/// parameter names (`w_min`, `tau_range`, `range x`, `MAX_LOOP_GAIN`).
#[test]
fn errors_name_the_flags() {
    let scratch = tempfile::TempDir::new().unwrap();
    let svg = scratch.path().join("e.svg");
    let cases: Vec<(Vec<&str>, &str, &str)> = vec![
        (
            vec![
                "plot",
                "nyquist",
                PAPER,
                "--gain",
                "600",
                "--w-min",
                "3",
                "--w-max",
                "1",
                "--out",
                s(&svg),
            ],
            "--w-min",
            "w_min",
        ),
        (
            vec!["plot", "chart", PAPER, "--tau-max", "-1", "--out", s(&svg)],
            "--tau-max",
            "tau_range",
        ),
        (
            vec!["pid-region", PAPER, "--kp", "700", "--range", "1:0,0:1"],
            "--range",
            "range x",
        ),
        (
            vec!["roots", PAPER, "--gain", "600", "--count", "0"],
            "`--count`",
            "`count`",
        ),
        (
            vec!["roots", PAPER, "--gain", "600", "--nodes", "1"],
            "`--nodes`",
            "`nodes`",
        ),
        (
            vec!["margins", PAPER, "--gain", "1e300"],
            "`--gain`",
            "MAX_LOOP_GAIN",
        ),
        (
            vec![
                "design",
                PAPER,
                "--gain",
                "600",
                "--poles=-1,-3,-5",
                "--realization",
                "x",
            ],
            "`--realization`",
            "`realization`",
        ),
        (
            vec![
                "tune",
                PAPER,
                "--controller",
                "pid",
                "--objective",
                "ki-ms",
                "--ms",
                "0.5",
            ],
            "`--ms`",
            "`ms`",
        ),
    ];
    for (args, want, never) in cases {
        let err = bad(&args);
        assert!(err.contains(want), "{args:?}: {err}");
        assert!(!err.contains(never), "{args:?}: {err}");
    }
}

/// Source: closed form — for α/(s − 1)e^(−τs) the lowest stabilising gain is
/// k₁ = |D(0)|/α = 1/α, here 10⁵⁰: the text prints it in scientific notation, and no number
/// in the report is a run of 20 or more digits.
#[test]
fn huge_and_tiny_numbers_print_in_scientific_notation() {
    let (code, out, err) = run(&["analyze", "1e-50/(s-1)*exp(-0.1*s)"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("1e-50"), "{out}");
    assert!(out.contains("1.000000e50 < k <"), "{out}");
    let longest = out
        .split(|c: char| !c.is_ascii_digit())
        .map(str::len)
        .max()
        .unwrap_or(0);
    assert!(longest < 20, "a {longest}-digit number in:\n{out}");
    let (code, out, err) = run(&["margins", "1e-50/(s-1)*exp(-0.1*s)", "--gain", "3e50"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("k = 3e50"), "{out}");
    let longest = out
        .split(|c: char| !c.is_ascii_digit())
        .map(str::len)
        .max()
        .unwrap_or(0);
    assert!(longest < 20, "a {longest}-digit number in:\n{out}");
}
