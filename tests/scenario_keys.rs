//! The scenario reference cannot drift from the parser: `docs/scenario.md`
//! is regenerated from `SCENARIO_KEYS` and compared; every table's keys in `SCENARIO_KEYS` are
//! exactly the fields the typed parser accepts (probed through serde's own list of expected
//! fields, bypassing the table-driven check); the documented defaults are the parsed ones;
//! every key can be `--set`.
//!
//! Regenerate the page after changing the table:
//! `DELAYSTAB_BLESS=1 cargo test --release --test scenario_keys`.

use delaystab::Error;
use delaystab::models::cstr::CstrParams;
use delaystab::sim::scenario::{
    KeyDoc, Override, SCENARIO_KEYS, Scenario, Shape, keys, overrides, reference_markdown,
};
use std::collections::BTreeSet;

#[test]
fn reference_page_is_generated_from_the_table() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/scenario.md");
    let page = reference_markdown();
    if std::env::var_os("DELAYSTAB_BLESS").is_some() {
        std::fs::write(&path, &page).unwrap();
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == page,
        "docs/scenario.md is out of date: run DELAYSTAB_BLESS=1 cargo test --release --test \
         scenario_keys"
    );
    for d in SCENARIO_KEYS {
        let leaf = d.key.rsplit('.').next().unwrap();
        let shown = match d.shape {
            Shape::Table | Shape::Map if !d.key.contains('.') => format!("`[{}]`", d.key),
            Shape::ArrayOfTables => format!("`[[{}]]`", d.key),
            _ => format!("`{leaf}`"),
        };
        assert!(page.contains(&shown), "{} not on the page", d.key);
    }
}

/// The field names serde lists in its "unknown field `zz_probe`, expected one of …" error.
fn serde_fields(doc: &str) -> BTreeSet<String> {
    let err = match toml::from_str::<Scenario>(doc) {
        Err(e) => e.message().to_string(),
        Ok(_) => panic!("probe accepted: {doc}"),
    };
    assert!(err.contains("unknown field `zz_probe`"), "{doc}: {err}");
    let tail = &err[err.find("expected").expect("expected list")..];
    tail.split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_string)
        .collect()
}

fn table_fields(parent: &str) -> BTreeSet<String> {
    keys::children(parent)
        .map(|d: &KeyDoc| d.key.rsplit('.').next().unwrap().to_string())
        .collect()
}

#[test]
fn every_table_lists_exactly_the_fields_the_parser_accepts() {
    assert_eq!(serde_fields("zz_probe = 1\n"), table_fields(""));
    let mut probed = 0;
    for d in SCENARIO_KEYS {
        let head = match d.shape {
            Shape::Table => format!("[{}]", d.key),
            Shape::ArrayOfTables => format!("[[{}]]", d.key),
            Shape::Map | Shape::Value => continue,
        };
        let doc = format!("{head}\nzz_probe = 1\n");
        assert_eq!(serde_fields(&doc), table_fields(d.key), "{}", d.key);
        probed += 1;
    }
    assert_eq!(
        probed, 5,
        "plant, controller, controller.pid, input, simulation"
    );
}

#[test]
fn the_cstr_names_are_the_model_parameters() {
    let row = keys::lookup("plant.cstr.<name>").unwrap();
    let listed: Vec<&str> = row
        .allowed
        .trim_start_matches("names ")
        .split(", ")
        .collect();
    assert_eq!(listed, CstrParams::NAMES);
    assert_eq!(
        keys::lookup("plant.cstr.Tf").map(|d| d.key),
        Some("plant.cstr.<name>")
    );
}

const MINIMAL: &str = "[plant]\ntransfer = \"1/(s-1)\"\ndelay = 0.1\n[controller]\n\
    type = \"pid\"\n[controller.pid]\nkp = 3.0\n[[input]]\nkind = \"reference\"\nat = 0.0\n\
    value = 1.0\n[simulation]\nt_end = 5.0\n";

/// Each documented numeric default is the value the parser fills in.
#[test]
fn documented_defaults_are_the_parsed_defaults() {
    let s = Scenario::from_toml_str(MINIMAL).unwrap();
    let pid = s.controller.pid.unwrap();
    let parsed = [
        ("simulation.output_step", s.simulation.output_step),
        ("simulation.rtol", s.simulation.rtol),
        ("simulation.atol", s.simulation.atol),
        ("controller.pid.ki", pid.ki),
        ("controller.pid.kd", pid.kd),
        ("plant.initial_output", s.plant.initial_output),
    ];
    for (key, v) in parsed {
        let doc: f64 = keys::lookup(key).unwrap().default.parse().unwrap();
        assert_eq!(doc, v, "{key}");
    }
    // Rows whose default is a number are all covered above (plant.d and steady_state are
    // resolved later: 0 and index 0).
    let numeric: Vec<&str> = SCENARIO_KEYS
        .iter()
        .filter(|d| d.default.parse::<f64>().is_ok())
        .map(|d| d.key)
        .collect();
    for k in &numeric {
        assert!(
            parsed.iter().any(|p| p.0 == *k)
                || [
                    "plant.d",
                    "plant.steady_state",
                    "input.phase_rad",
                    "input.seed"
                ]
                .contains(k),
            "{k}: default not checked"
        );
    }
}

/// Every required key: removing it is an error naming its path (from the table-driven
/// check), and serde requires it too (no serde default hides a documented requirement).
#[test]
fn required_keys_are_required() {
    for (key, line) in [
        ("plant.delay", "delay = 0.1\n"),
        ("controller.type", "type = \"pid\"\n"),
        ("controller.pid.kp", "kp = 3.0\n"),
        ("input[0].kind", "kind = \"reference\"\n"),
        ("simulation.t_end", "t_end = 5.0\n"),
    ] {
        let doc = MINIMAL.replace(line, "");
        match Scenario::from_toml_str(&doc) {
            Err(Error::Scenario { key: k, message }) => {
                assert_eq!(k, key);
                assert!(message.contains("missing field"), "{key}: {message}");
            }
            other => panic!("{key}: {other:?}"),
        }
        assert!(toml::from_str::<Scenario>(&doc).is_err(), "{key}");
    }
    let required: Vec<&str> = SCENARIO_KEYS
        .iter()
        .filter(|d| d.required && d.shape == Shape::Value)
        .map(|d| d.key)
        .collect();
    assert_eq!(
        required,
        [
            "plant.delay",
            "controller.type",
            "controller.pid.kp",
            "input.kind",
            "simulation.t_end"
        ]
    );
}

#[test]
fn missing_tables_say_so() {
    let no_sim = MINIMAL.replace("[simulation]\nt_end = 5.0\n", "");
    let e = Scenario::from_toml_str(&no_sim).unwrap_err().to_string();
    assert!(
        e.contains("scenario has no [simulation] table (needs `t_end`"),
        "{e}"
    );
    assert!(!e.contains("`plant`"), "{e}");
    let no_ctl = "[plant]\ntransfer = \"1/(s-1)\"\ndelay = 0.1\n[simulation]\nt_end = 5.0\n";
    let e = Scenario::from_toml_str(no_ctl).unwrap_err().to_string();
    assert!(e.contains("scenario has no [controller] table"), "{e}");
}

#[test]
fn unknown_keys_are_named_by_their_full_path() {
    let two = MINIMAL.to_string()
        + "[[input]]\nkind = \"disturbance\"\nat = 1.0\nvalue = 1.0\nvalu = 2\n";
    let cases = [
        (two.clone(), "input[1].valu"),
        (
            MINIMAL.replace("kp = 3.0", "kp = 3.0\nkq = 1"),
            "controller.pid.kq",
        ),
        (
            MINIMAL.replace("delay = 0.1", "delay = 0.1\ndelai = 1"),
            "plant.delai",
        ),
        (MINIMAL.to_string() + "[bogus]\nx = 1\n", "bogus"),
    ];
    for (doc, key) in cases {
        match Scenario::from_toml_str(&doc) {
            Err(Error::Scenario { key: k, message }) => {
                assert_eq!(k, key);
                assert!(message.contains("unknown field"), "{message}");
            }
            other => panic!("{key}: {other:?}"),
        }
    }
}

/// Every key of the table can be given to `--set` (the path is accepted; its value may
/// still be rejected by the parser), and a key that is not in the table cannot.
#[test]
fn every_key_can_be_set_and_no_other() {
    for d in SCENARIO_KEYS {
        let key = d
            .key
            .replacen("input.", "input[0].", 1)
            .replace("<name>", "Tf");
        let value = match d.shape {
            Shape::Table | Shape::Map => "{}",
            Shape::ArrayOfTables => "[]",
            Shape::Value => "1",
        };
        let key = if d.shape == Shape::ArrayOfTables {
            key + "[0]"
        } else {
            key
        };
        let mut doc = toml::Table::new();
        let o = Override::parse(&format!("{key}={value}")).unwrap();
        assert!(overrides::apply(&mut doc, &o).is_ok(), "{key}");
    }
    for key in [
        "controller.gian",
        "simulation.tend",
        "plant.cstr.Tf.x",
        "inputs[0].at",
        "zz",
    ] {
        let mut doc = toml::Table::new();
        let o = Override::parse(&format!("{key}=1")).unwrap();
        match overrides::apply(&mut doc, &o) {
            Err(Error::Scenario { key: k, .. }) => assert_eq!(k, key),
            other => panic!("{key}: {other:?}"),
        }
    }
}

#[test]
fn overrides_change_the_document_before_it_is_read() {
    let sets: Vec<Override> = [
        "simulation.t_end=60",
        "controller.pid.kp=700",
        "controller.pid.filter=10",
        "input[0].value=-2.5",
        "input[1].kind=disturbance",
        "input[1].at=3",
        "input[1].value=0.5",
        "plant.transfer=2/(s-1)",
    ]
    .iter()
    .map(|s| Override::parse(s).unwrap())
    .collect();
    let s = Scenario::from_toml_str_with(MINIMAL, &sets).unwrap();
    let edited = MINIMAL
        .replace("t_end = 5.0", "t_end = 60.0")
        .replace("kp = 3.0", "kp = 700.0\nfilter = 10.0")
        .replace("value = 1.0", "value = -2.5")
        .replace("\"1/(s-1)\"", "\"2/(s-1)\"")
        + "[[input]]\nkind = \"disturbance\"\nat = 3.0\nvalue = 0.5\n";
    assert_eq!(s, Scenario::from_toml_str(&edited).unwrap());
    // A later override wins; a value that is not TOML is a string.
    let s = Scenario::from_toml_str_with(
        MINIMAL,
        &[
            Override::parse("simulation.t_end=7").unwrap(),
            Override::parse("simulation.t_end=8").unwrap(),
        ],
    )
    .unwrap();
    assert_eq!(s.simulation.t_end, 8.0);
    // Errors from overridden values still name the key.
    let e =
        Scenario::from_toml_str_with(MINIMAL, &[Override::parse("simulation.t_end=abc").unwrap()]);
    assert!(
        matches!(e, Err(Error::Scenario { ref key, .. }) if key == "simulation.t_end"),
        "{e:?}"
    );
    let e = Scenario::from_toml_str_with(MINIMAL, &[Override::parse("input[5].at=1").unwrap()]);
    assert!(
        matches!(e, Err(Error::Scenario { ref key, .. }) if key == "input[5].at"),
        "{e:?}"
    );
}
