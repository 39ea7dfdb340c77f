//! Inputs besides steps from the command line: `simulate` with ramp, sine,
//! pwl and noise inputs, the CSV columns, `plot response` overlaying several scenarios, and
//! bad inputs (exit 2, nothing on stdout, the key named on stderr).

mod common;
use common::run;

/// A scratch folder, removed when dropped.
struct Dir(tempfile::TempDir);

impl Dir {
    fn new() -> Dir {
        Dir(tempfile::TempDir::new().unwrap())
    }

    /// Writes a static-loop scenario on 2/(s − 1)·e^(−0.2s), k = 3, with `inputs`.
    fn scenario(&self, name: &str, inputs: &str) -> String {
        let text = format!(
            "[plant]\ntransfer = \"2/(s-1)\"\ndelay = 0.2\n[controller]\ntype = \"static\"\n\
             gain = 3.0\n{inputs}\n[simulation]\nt_end = 10.0\noutput_step = 0.05\n"
        );
        self.file(name, &text)
    }

    fn file(&self, name: &str, text: &str) -> String {
        let p = self.0.path().join(name);
        std::fs::write(&p, text).unwrap();
        p.to_string_lossy().into_owned()
    }
}

#[test]
fn simulate_ramp_sine_pwl_noise_and_their_columns() {
    let d = Dir::new();
    d.file("ref.csv", "t,value\n0,0\n2,1\n5,1\n");
    let sc = d.scenario(
        "all.toml",
        "[[input]]\nkind = \"reference\"\nshape = \"pwl\"\nfile = \"ref.csv\"\n\
         [[input]]\nkind = \"disturbance\"\nshape = \"sine\"\namplitude = 0.1\nfrequency_rad = 3.0\n\
         [[input]]\nkind = \"measurement\"\nshape = \"noise\"\nstd = 0.01\nseed = 4\n\
         [[input]]\nkind = \"disturbance\"\nshape = \"ramp\"\nat = 8.0\nslope = 0.01",
    );
    let csv = d.0.path().join("out.csv");
    let (code, out, err) = run(&["simulate", &sc, "--csv", csv.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("closed loop: stable"), "{out}");
    assert!(out.contains("step-response figures: none"), "{out}");
    assert!(!out.contains("settling time (2 %)"), "{out}");
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text.lines().next(), Some("t,r,y,u,d,n"));
    // r at t = 1 is the pwl's 0.5 (the CSV was read relative to the scenario file).
    let row = text.lines().find(|l| l.starts_with("1,")).unwrap();
    assert_eq!(row.split(',').nth(1), Some("0.5"), "{row}");
    let (code, json, _) = run(&["simulate", &sc, "--json"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["events"].as_array().map(Vec::len), Some(0));
    assert!(v["settling_time"].is_null());
}

#[test]
fn plot_response_overlays_several_scenarios() {
    let d = Dir::new();
    let a = d.scenario(
        "nominal.toml",
        "[[input]]\nkind = \"reference\"\nat = 0.0\nvalue = 1.0",
    );
    let b = d.scenario(
        "sine_ref.toml",
        "[[input]]\nkind = \"reference\"\nshape = \"sine\"\namplitude = 1.0\nfrequency_rad = 1.0",
    );
    let out = d.0.path().join("both.svg");
    let (code, stdout, err) = run(&["plot", "response", &a, &b, "--out", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("Runs: nominal, sine_ref"), "{stdout}");
    let svg = std::fs::read_to_string(&out).unwrap();
    for label in ["y, nominal", "y, sine_ref", "u, nominal", "u, sine_ref"] {
        assert!(svg.contains(label), "legend lacks {label}");
    }
}

#[test]
fn bad_inputs_exit_2_naming_the_key() {
    let d = Dir::new();
    d.file("back.csv", "t,value\n0,0\n2,1\n1,1\n");
    let cases = [
        ("shape = \"pwl\"\nfile = \"missing.csv\"", "input[0].file"),
        ("shape = \"pwl\"\nfile = \"back.csv\"", "input[0].file"),
        (
            "shape = \"pwl\"\npoints = [[0.0, 0.0], [0.0, 1.0]]",
            "input[0].points",
        ),
        ("shape = \"noise\"\nstd = -1.0", "input[0].std"),
        ("shape = \"triangle\"", "input.shape"),
        (
            "shape = \"sine\"\namplitude = 1.0\nslope = 1.0",
            "input[0].slope",
        ),
    ];
    let good = d.scenario("good.toml", "");
    let svg = d.0.path().join("x.svg");
    for (i, (body, key)) in cases.iter().enumerate() {
        let sc = d.scenario(
            &format!("bad{i}.toml"),
            &format!("[[input]]\nkind = \"reference\"\n{body}"),
        );
        for args in [
            vec!["simulate", sc.as_str()],
            vec![
                "plot",
                "response",
                good.as_str(),
                sc.as_str(),
                "--out",
                svg.to_str().unwrap(),
            ],
        ] {
            let (code, out, err) = run(&args);
            assert_eq!(code, 2, "{body}: {err}");
            assert!(out.is_empty(), "{body}: stdout {out}");
            assert!(err.contains(key) && err.ends_with('\n'), "{body}: {err}");
        }
    }
    let sc = d.scenario(
        "kind.toml",
        "[[input]]\nkind = \"sensor\"\nat = 0.0\nvalue = 1.0",
    );
    let (code, out, err) = run(&["simulate", &sc]);
    assert!(
        code == 2 && out.is_empty() && err.contains("input.kind"),
        "{err}"
    );
    assert!(!svg.exists(), "no figure written for bad input");
}
