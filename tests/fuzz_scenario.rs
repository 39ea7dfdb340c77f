//! Fuzzed scenario documents: random TOML built from a grammar of the
//! scenario's real keys with random values and types, plus garbage, never panics in
//! [`Scenario::from_toml_str`] and always gives `Ok` or [`Error::Scenario`] naming a key.

use delaystab::Error;
use delaystab::sim::scenario::Scenario;
use proptest::prelude::*;

/// A TOML value of a random type, valid or not for the key it lands on.
fn arb_value() -> impl Strategy<Value = String> {
    prop_oneof![
        (-1e3..1e3f64).prop_map(|x| format!("{x:?}")),
        prop::sample::select(vec![
            "0.0",
            "-0.0",
            "1e308",
            "-1e308",
            "1e-320",
            "nan",
            "inf",
            "-inf",
            "+inf",
            "0",
            "-1",
            "3",
            "100000000000",
            "1_000",
            "0x10",
            "1e400",
        ])
        .prop_map(String::from),
        any::<bool>().prop_map(|b| b.to_string()),
        prop::sample::select(vec![
            "\"static\"",
            "\"predictor\"",
            "\"pid\"",
            "\"cstr\"",
            "\"none\"",
            "\"unity-dc\"",
            "\"reference\"",
            "\"disturbance\"",
            "\"controllable\"",
            "\"observable\"",
            "\"modal\"",
            "\"Tf\"",
            "\"1/(s-1)\"",
            "\"0.0646/((s-1.1772)*(s^2+10.51*s+29.26))\"",
            "\"1/(s-1\"",
            "\"s/(s+1)\"",
            "\"1/(s-1)^60\"",
            "\"\"",
            "\"τ\"",
        ])
        .prop_map(String::from),
        prop::collection::vec(-10.0..10.0f64, 0..4).prop_map(|v| format!("{v:?}")),
        Just("[-1.0, [-2.0, 1.5], [-2.0, -1.5]]".to_string()),
        Just("[-1.0, {re = -2.0, im = 1.5}, {re = -2.0, im = -1.5}]".to_string()),
        Just("{re = -2.0, im = 1.5, x = 1}".to_string()),
        Just("[[0.0, 1.0], [2.0, -1.0]]".to_string()),
        Just("[[1.0, 2.0, 3.0]]".to_string()),
        Just("[\"a\", 1]".to_string()),
        Just("{ kp = 1.0 }".to_string()),
        Just("{}".to_string()),
        Just("1979-05-27T07:32:00Z".to_string()),
        prop::sample::select(vec![
            "\"unterminated",
            "[1, 2",
            "{ a = ",
            "=",
            "1.2.3",
            "'''",
            ""
        ])
        .prop_map(String::from),
    ]
}

const TABLES: &[(&str, &[&str])] = &[
    (
        "[plant]",
        &[
            "transfer",
            "model",
            "num",
            "den",
            "zeros",
            "poles",
            "gain",
            "a",
            "b",
            "c",
            "d",
            "delay",
            "initial_output",
            "steady_state",
        ],
    ),
    ("[plant.cstr]", &["Tjf", "Tf", "F", "V", "k0", "bogus"]),
    (
        "[controller]",
        &[
            "type",
            "gain",
            "poles",
            "model_delay",
            "model_transfer",
            "reference_gain",
            "realization",
        ],
    ),
    (
        "[controller.pid]",
        &["kp", "ki", "kd", "filter", "u_min", "u_max"],
    ),
    ("[[input]]", &["kind", "at", "value", "input"]),
    ("[simulation]", &["t_end", "output_step", "rtol", "atol"]),
    ("[bogus]", &["x"]),
];

/// One `key = value` line: a real key of the table, a garbage key, or a garbage line.
fn arb_line(keys: &'static [&'static str]) -> impl Strategy<Value = String> {
    prop_oneof![
        6 => (prop::sample::select(keys.to_vec()), arb_value())
            .prop_map(|(k, v)| format!("{k} = {v}")),
        1 => (prop::sample::select(vec!["gian", "\"quoted key\"", "a.b", "τ", "delay"]), arb_value())
            .prop_map(|(k, v)| format!("{k} = {v}")),
        1 => "\\PC{0,20}",
    ]
}

fn arb_section() -> impl Strategy<Value = String> {
    (0..TABLES.len())
        .prop_flat_map(|i| {
            let (head, keys) = TABLES[i];
            (Just(head), prop::collection::vec(arb_line(keys), 0..7))
        })
        .prop_map(|(head, lines)| format!("{head}\n{}\n", lines.join("\n")))
}

/// A document from the grammar: random sections of real and garbage keys.
fn arb_document() -> impl Strategy<Value = String> {
    prop::collection::vec(arb_section(), 0..7).prop_map(|v| v.concat())
}

const BASE: &str = "[plant]\ntransfer = \"0.0646/((s-1.1772)*(s^2+10.51*s+29.26))\"\n\
        delay = 0.25\n[controller]\ntype = \"predictor\"\ngain = 600.0\n\
        poles = [-1.0, {re = -2.0, im = 1.5}, {re = -2.0, im = -1.5}]\nreference_gain = \"unity-dc\"\n\
        [controller.pid]\nkp = 1.0\nki = 0.1\n[[input]]\nkind = \"reference\"\nat = 1.0\n\
        value = 1.0\n[simulation]\nt_end = 5.0\noutput_step = 0.05\n";

/// A valid scenario with one line's value replaced: exercises the meaning checks.
fn arb_mutated() -> impl Strategy<Value = String> {
    let n = BASE.lines().count();
    (0..n, arb_value(), any::<bool>()).prop_map(move |(i, v, drop)| {
        BASE.lines()
            .enumerate()
            .filter_map(|(j, l)| {
                if j != i || l.starts_with('[') {
                    return Some(l.to_string());
                }
                if drop {
                    return None;
                }
                let key = l.split('=').next().unwrap_or("").trim();
                Some(format!("{key} = {v}"))
            })
            .collect::<Vec<_>>()
            .join("\n")
    })
}

fn check(doc: &str) -> Result<(), TestCaseError> {
    match Scenario::from_toml_str(doc) {
        Ok(_) => Ok(()),
        Err(Error::Scenario { key, message }) => {
            prop_assert!(!key.is_empty(), "empty key: {message}\n{doc}");
            prop_assert!(!message.is_empty(), "empty message for {key}\n{doc}");
            Ok(())
        }
        Err(e) => Err(TestCaseError::fail(format!("untyped error {e:?}\n{doc}"))),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn grammar_documents_never_panic(doc in arb_document()) {
        check(&doc)?;
    }

    #[test]
    fn mutated_valid_scenarios_never_panic(doc in arb_mutated()) {
        check(&doc)?;
    }

    #[test]
    fn arbitrary_text_never_panics(doc in "\\PC{0,200}") {
        check(&doc)?;
    }
}

/// The unmutated base document is accepted (so the mutations start from a valid scenario).
#[test]
fn base_document_is_valid() {
    assert_eq!(Scenario::from_toml_str(BASE).err(), None);
}

/// A `--set` key: a documented path (with an index for `[[input]]`), or garbage.
fn arb_set_key() -> impl Strategy<Value = String> {
    let documented: Vec<String> = delaystab::sim::scenario::SCENARIO_KEYS
        .iter()
        .map(|d| {
            d.key
                .replacen("input.", "input[0].", 1)
                .replace("<name>", "Tf")
        })
        .collect();
    prop_oneof![
        4 => prop::sample::select(documented),
        1 => prop::sample::select(vec![
            "input[1].at", "input[9].at", "input.at", "input[x].at", "plant..delay", "",
            "controller.pid.kp.x", "simulation[0].t_end", "plant.cstr", "zz",
        ]).prop_map(String::from),
        1 => "\\PC{0,12}",
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    /// Random overrides of the valid base document never panic and only give scenario errors
    /// naming a key (or a `--set` syntax error).
    #[test]
    fn random_overrides_never_panic(
        sets in prop::collection::vec((arb_set_key(), arb_value()), 1..4)
    ) {
        use delaystab::sim::scenario::Override;
        let mut parsed = Vec::new();
        for (k, v) in &sets {
            match Override::parse(&format!("{k}={v}")) {
                Ok(o) => parsed.push(o),
                Err(Error::InvalidParameter { param, .. }) => {
                    prop_assert_eq!(param, delaystab::Param::Override)
                }
                Err(e) => return Err(TestCaseError::fail(format!("{e:?}"))),
            }
        }
        match Scenario::from_toml_str_with(BASE, &parsed) {
            Ok(_) => {}
            Err(Error::Scenario { key, message }) => {
                prop_assert!(!key.is_empty() && !message.is_empty(), "{key}: {message}");
            }
            Err(e) => return Err(TestCaseError::fail(format!("untyped error {e:?} for {sets:?}"))),
        }
    }
}
