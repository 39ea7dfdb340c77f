//! The scenario format's keys as data: one row per key ([`SCENARIO_KEYS`]) with its type,
//! unit, default, allowed values and meaning. The same table drives the structural check of a
//! document (unknown keys, missing required keys and tables, [`check_document`]), the
//! `--set KEY=VALUE` overrides ([`super::overrides`]) and the reference page
//! `docs/scenario.md` ([`super::reference_markdown`]); `tests/scenario_keys.rs` regenerates the page
//! and probes the typed parser so that the table, the parser and the page cannot drift.
//!
//! **Adding a key**: add the field to its `*Spec` struct in `scenario.rs` and one [`KeyDoc`]
//! row here (after its table's row), then regenerate the page with
//! `DELAYSTAB_BLESS=1 cargo test --release --test scenario_keys`.

use crate::error::{Error, Result};

/// What a key holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    /// A table `[name]` whose keys are rows of their own.
    Table,
    /// An array of tables `[[name]]`; its entries' keys are rows `name.key`.
    ArrayOfTables,
    /// A table whose keys are free names (documented by one row `name.<name>`).
    Map,
    /// A value (number, string, array, inline table such as `{re, im}`).
    Value,
}

/// One documented scenario key.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct KeyDoc {
    /// Dotted path without array indices: `controller.pid.kp`, `input.at`,
    /// `plant.cstr.<name>` (a free name).
    pub key: &'static str,
    /// Table, array of tables, free map or value.
    pub shape: Shape,
    /// TOML type of the value, as a reader would say it.
    pub ty: &'static str,
    /// Unit (empty: dimensionless or not a quantity).
    pub unit: &'static str,
    /// Required whenever its table is present (checked before typed parsing).
    pub required: bool,
    /// Default when absent (empty: no default; see `required` and `doc`).
    pub default: &'static str,
    /// Allowed values; for a table, what it must contain.
    pub allowed: &'static str,
    /// Meaning.
    pub doc: &'static str,
}

const fn table(
    key: &'static str,
    required: bool,
    allowed: &'static str,
    doc: &'static str,
) -> KeyDoc {
    KeyDoc {
        key,
        shape: Shape::Table,
        ty: "table",
        unit: "",
        required,
        default: "",
        allowed,
        doc,
    }
}

#[allow(clippy::too_many_arguments)]
const fn value(
    key: &'static str,
    ty: &'static str,
    unit: &'static str,
    required: bool,
    default: &'static str,
    allowed: &'static str,
    doc: &'static str,
) -> KeyDoc {
    KeyDoc {
        key,
        shape: Shape::Value,
        ty,
        unit,
        required,
        default,
        allowed,
        doc,
    }
}

/// The time unit of the plant (the paper's examples are in hours).
const TIME: &str = "time";

/// Every key of the scenario format, tables first within each section, in the page's order.
pub const SCENARIO_KEYS: &[KeyDoc] = &[
    table(
        "plant",
        true,
        "`delay` and exactly one plant form",
        "The true process G(s)·e^(−τs), given in exactly one form: `transfer`; `num`/`den`; \
         `zeros`/`poles`/`gain`; `a`/`b`/`c`(/`d`); or `model`.",
    ),
    value(
        "plant.transfer",
        "string",
        "",
        false,
        "",
        "a strictly proper expression in s without a delay factor",
        "Expression form of the delay-free G(s), e.g. `\"0.0646/((s-1.1772)*(s^2+10.51*s+29.26))\"` \
         (the syntax of `delaystab analyze`).",
    ),
    value(
        "plant.num",
        "array of numbers",
        "",
        false,
        "",
        "finite; with `den`, fewer nonzero powers than `den`",
        "Numerator coefficients of G(s), highest power first (MATLAB `tf`, numpy order).",
    ),
    value(
        "plant.den",
        "array of numbers",
        "",
        false,
        "",
        "finite, not all zero; with `num`",
        "Denominator coefficients of G(s), highest power first.",
    ),
    value(
        "plant.zeros",
        "array of complex",
        "1/time",
        false,
        "`[]`",
        "numbers or `{re = …, im = …}`, in conjugate pairs",
        "Zeros z_i of G(s) = gain·Π(s − z_i)/Π(s − p_j) (MATLAB `zpk`).",
    ),
    value(
        "plant.poles",
        "array of complex",
        "1/time",
        false,
        "",
        "numbers or `{re = …, im = …}`, in conjugate pairs; more than the zeros",
        "Poles p_j of the zeros–poles–gain form (with `gain`).",
    ),
    value(
        "plant.gain",
        "number",
        "",
        false,
        "",
        "finite, ≠ 0",
        "Gain K of the zeros–poles–gain form (with `poles`).",
    ),
    value(
        "plant.a",
        "array of arrays of numbers",
        "1/time",
        false,
        "",
        "n rows of n finite numbers",
        "State matrix A by rows of the state-space form G(s) = C(sI − A)⁻¹B (with `b`, `c`); \
         the denominator det(sI − A) is not reduced, hidden modes stay in the loop.",
    ),
    value(
        "plant.b",
        "array of numbers",
        "",
        false,
        "",
        "n finite numbers",
        "Input vector B of the state-space form.",
    ),
    value(
        "plant.c",
        "array of numbers",
        "",
        false,
        "",
        "n finite numbers",
        "Output vector C of the state-space form.",
    ),
    value(
        "plant.d",
        "number",
        "",
        false,
        "0",
        "0 (a feedthrough with a delay is a neutral equation)",
        "Feedthrough D of the state-space form.",
    ),
    value(
        "plant.model",
        "string",
        "",
        false,
        "",
        "`\"cstr\"`",
        "A built-in nonlinear model instead of G(s): the CSTR of the paper's Section 4, run in \
         deviation variables around `steady_state`.",
    ),
    value(
        "plant.delay",
        "number",
        TIME,
        true,
        "",
        "finite, ≥ 0",
        "The true delay τ.",
    ),
    value(
        "plant.initial_output",
        "number",
        "unit of y",
        false,
        "0",
        "finite; linear plants only",
        "Constant initial history of the plant state, chosen so that y equals this value.",
    ),
    value(
        "plant.steady_state",
        "integer",
        "",
        false,
        "0",
        "index of an existing steady state; `model = \"cstr\"` only",
        "Which steady state (0-based, by increasing T) is the operating point.",
    ),
    KeyDoc {
        key: "plant.cstr",
        shape: Shape::Map,
        ty: "table",
        unit: "",
        required: false,
        default: "",
        allowed: "`model = \"cstr\"` only",
        doc: "Overrides of the CSTR's parameters and inputs (`[plant.cstr]`).",
    },
    value(
        "plant.cstr.<name>",
        "number",
        "Table 1 units",
        false,
        "Table 1 and Table 2 values",
        "names V, E, U, dH, A, k0, R, Vj, rho_cp, rhoj_cpj, CAf, F, Fjf, Tf, Tjf",
        "One CSTR parameter or input, as in `delaystab cstr --set NAME=VALUE`.",
    ),
    table(
        "controller",
        true,
        "`type` and the settings of that type",
        "The controller.",
    ),
    value(
        "controller.type",
        "string",
        "",
        true,
        "",
        "`\"static\"` · `\"predictor\"` · `\"pid\"`",
        "Static feedback u = r − k·y; the predictor–controller of the paper's Fig. 2 (with an \
         outer PID when `[controller.pid]` is given, Fig. 7); or a PID alone u = PID(r − y).",
    ),
    value(
        "controller.gain",
        "number",
        "1/(unit of G)",
        false,
        "",
        "finite; required for `static` and `predictor`",
        "k: the static feedback gain, or the predictor's injection gain.",
    ),
    value(
        "controller.poles",
        "array of complex",
        "1/time",
        false,
        "",
        "numbers or `{re = …, im = …}`, conjugate-closed, one per plant state; `predictor` only \
         (required there)",
        "Closed-loop poles placed by the state feedback F.",
    ),
    value(
        "controller.model_delay",
        "number",
        TIME,
        false,
        "`plant.delay`",
        "finite, ≥ 0; `predictor` only",
        "The predictor's model delay τ̂.",
    ),
    value(
        "controller.model_transfer",
        "string",
        "",
        false,
        "the plant's G(s)",
        "an expression like `plant.transfer`, same order as the plant; `predictor` only",
        "The predictor's model G_m(s), for a parameter mismatch.",
    ),
    value(
        "controller.reference_gain",
        "string",
        "",
        false,
        "`\"unity-dc\"`; `\"none\"` with `[controller.pid]`",
        "`\"none\"` · `\"unity-dc\"`; used by `predictor` only",
        "Reference scaling N̄ in u = N̄·v − F·x̂: `\"unity-dc\"` is N̄ = 1/(C(BF − A)⁻¹B), unit DC \
         gain from r to y of the nominal loop; `\"none\"` is N̄ = 1. See *Defaults* below.",
    ),
    value(
        "controller.realization",
        "string",
        "",
        false,
        "`\"controllable\"`",
        "`\"controllable\"` · `\"observable\"` · `\"modal\"`; `predictor` only",
        "State-space realisation of the predictor's model (and of a linear true plant).",
    ),
    table(
        "controller.pid",
        false,
        "`kp` (the table itself is required for `type = \"pid\"`)",
        "Parallel PID kp + ki/s + kd·s with the derivative on the measurement: the controller \
         of `type = \"pid\"`, or the outer loop around the predictor (its output is the \
         predictor's reference v).",
    ),
    value(
        "controller.pid.kp",
        "number",
        "",
        true,
        "",
        "finite",
        "Proportional gain.",
    ),
    value(
        "controller.pid.ki",
        "number",
        "1/time",
        false,
        "0",
        "finite",
        "Integral gain.",
    ),
    value(
        "controller.pid.kd",
        "number",
        TIME,
        false,
        "0",
        "finite",
        "Derivative gain.",
    ),
    value(
        "controller.pid.filter",
        "number",
        "",
        false,
        "none (no filter)",
        "finite, > 0; needs kp > 0 when kd ≠ 0",
        "Derivative filter N: time constant T_f = kd/(kp·N). Required for kd ≠ 0 on a plant \
         of relative degree 1.",
    ),
    value(
        "controller.pid.u_min",
        "number",
        "unit of u",
        false,
        "none (−∞)",
        "finite, below `u_max`",
        "Lower output limit (anti-windup by conditional integration).",
    ),
    value(
        "controller.pid.u_max",
        "number",
        "unit of u",
        false,
        "none (+∞)",
        "finite, above `u_min`",
        "Upper output limit.",
    ),
    KeyDoc {
        key: "input",
        shape: Shape::ArrayOfTables,
        ty: "array of tables",
        unit: "",
        required: false,
        default: "none (all signals 0)",
        allowed: "`kind` in each entry, and the keys of its `shape` (see Inputs below)",
        doc: "`[[input]]`, one entry per input: a step, ramp, sine, piecewise-linear or noise \
              signal acting on the reference r, on the plant input (disturbance) or on the \
              measured y.",
    },
    value(
        "input.kind",
        "string",
        "",
        true,
        "",
        "`\"reference\"` · `\"disturbance\"` · `\"measurement\"`",
        "Which signal the input acts on (r, the plant input, or the measured y).",
    ),
    value(
        "input.shape",
        "string",
        "",
        false,
        "`\"step\"`",
        "`\"step\"` · `\"ramp\"` · `\"sine\"` · `\"pwl\"` · `\"noise\"`",
        "Time course of the input.",
    ),
    value(
        "input.at",
        "number",
        TIME,
        false,
        "0 (ramp, sine, noise)",
        "finite, ≥ 0; required for a step, not with pwl",
        "Start time (right-continuous).",
    ),
    value(
        "input.value",
        "number",
        "unit of the signal",
        false,
        "",
        "finite; step only (required there)",
        "Size of the step, added to the signal's previous value.",
    ),
    value(
        "input.slope",
        "number",
        "unit/time",
        false,
        "",
        "finite; ramp only",
        "Slope of the ramp.",
    ),
    value(
        "input.amplitude",
        "number",
        "unit of the signal",
        false,
        "",
        "finite; sine only",
        "Amplitude of the sine.",
    ),
    value(
        "input.frequency_rad",
        "number",
        "rad/time",
        false,
        "",
        "finite; sine only",
        "Angular frequency ω of the sine.",
    ),
    value(
        "input.phase_rad",
        "number",
        "rad",
        false,
        "0",
        "finite; sine only",
        "Phase φ at the start.",
    ),
    value(
        "input.points",
        "array of [t, value] pairs",
        "",
        false,
        "",
        "t strictly increasing, ≥ 0; pwl only",
        "Points of the piecewise-linear input.",
    ),
    value(
        "input.file",
        "string",
        "",
        false,
        "",
        "CSV with columns t,value; pwl only",
        "File of points, relative to the scenario file.",
    ),
    value(
        "input.std",
        "number",
        "unit of the signal",
        false,
        "",
        "finite, ≥ 0; noise only",
        "Standard deviation σ of the noise.",
    ),
    value(
        "input.sample_time",
        "number",
        TIME,
        false,
        "`simulation.output_step`",
        "finite, > 0; noise only",
        "Hold time of each noise sample.",
    ),
    value(
        "input.seed",
        "integer",
        "",
        false,
        "0",
        "≥ 0; noise only",
        "Seed of the noise's random stream.",
    ),
    value(
        "input.input",
        "string",
        "",
        false,
        "`\"Tjf\"` (the manipulated input)",
        "`\"Tjf\"` · `\"F\"` · `\"Fjf\"` · `\"CAf\"` · `\"Tf\"`; `kind = \"disturbance\"` with \
         `model = \"cstr\"` only",
        "Which reactor input the disturbance steps.",
    ),
    table(
        "simulation",
        true,
        "`t_end`, the end time of the run",
        "Horizon, output grid and integrator tolerances.",
    ),
    value(
        "simulation.t_end",
        "number",
        TIME,
        true,
        "",
        "finite, > 0",
        "End time of the run (it starts at 0).",
    ),
    value(
        "simulation.output_step",
        "number",
        TIME,
        false,
        "0.01",
        "finite, > 0, at most 10⁷ rows",
        "Step of the output grid (CSV rows, figures of merit).",
    ),
    value(
        "simulation.rtol",
        "number",
        "",
        false,
        "1e-9",
        "finite, > 0",
        "Relative tolerance of the integrator.",
    ),
    value(
        "simulation.atol",
        "number",
        "",
        false,
        "1e-12",
        "finite, > 0",
        "Absolute tolerance of the integrator.",
    ),
];

/// The row of a dotted path without indices (`input.at`), matching free names of a
/// [`Shape::Map`] (`plant.cstr.Tf` → `plant.cstr.<name>`).
pub fn lookup(pattern: &str) -> Option<&'static KeyDoc> {
    SCENARIO_KEYS.iter().find(|d| d.key == pattern).or_else(|| {
        let (parent, _) = pattern.rsplit_once('.')?;
        let map = SCENARIO_KEYS
            .iter()
            .find(|d| d.key == parent && d.shape == Shape::Map)?;
        SCENARIO_KEYS.iter().find(|d| {
            d.key
                .strip_prefix(map.key)
                .is_some_and(|r| r.starts_with(".<"))
        })
    })
}

/// The direct children of a table path (`""` for the top level).
pub fn children(parent: &str) -> impl Iterator<Item = &'static KeyDoc> + '_ {
    SCENARIO_KEYS
        .iter()
        .filter(move |d| parent_of(d.key) == parent)
}

fn parent_of(key: &str) -> &str {
    key.rsplit_once('.').map_or("", |(p, _)| p)
}

pub(super) fn leaf(key: &str) -> &str {
    key.rsplit_once('.').map_or(key, |(_, l)| l)
}

fn join(parent: &str, key: &str) -> String {
    if parent.is_empty() {
        key.to_string()
    } else {
        format!("{parent}.{key}")
    }
}

/// The names allowed directly under `parent`, for error messages.
fn known_under(parent: &str) -> String {
    let names: Vec<&str> = children(parent).map(|d| leaf(d.key)).collect();
    names.join(", ")
}

/// Checks a parsed document against [`SCENARIO_KEYS`]: every key is known (the error names
/// its full path and the keys allowed there), every required table and key is present.
/// Value types and meanings are left to the typed parser.
///
/// # Errors
/// [`Error::Scenario`] naming the key path (`input[1].at`, `controller.pid.kq`).
pub fn check_document(doc: &toml::Table) -> Result<()> {
    check_table(doc, "", "")
}

fn check_table(t: &toml::Table, pattern: &str, shown: &str) -> Result<()> {
    for (k, v) in t {
        let pat = join(pattern, k);
        let here = join(shown, k);
        let Some(row) = lookup(&pat) else {
            let place = match lookup(pattern).map(|d| d.shape) {
                None => "at the top level".to_string(),
                Some(Shape::ArrayOfTables) => format!("in [[{pattern}]]"),
                Some(_) => format!("in [{pattern}]"),
            };
            return Err(Error::scenario(
                here,
                format!(
                    "unknown field `{k}`; the keys {place} are: {}",
                    known_under(pattern)
                ),
            ));
        };
        match (row.shape, v) {
            (Shape::Table, toml::Value::Table(sub)) => check_table(sub, &pat, &here)?,
            (Shape::ArrayOfTables, toml::Value::Array(items)) => {
                for (i, item) in items.iter().enumerate() {
                    if let toml::Value::Table(sub) = item {
                        check_table(sub, &pat, &format!("{here}[{i}]"))?;
                    }
                }
            }
            _ => {}
        }
    }
    for row in children(pattern).filter(|d| d.required) {
        let name = leaf(row.key);
        if t.contains_key(name) {
            continue;
        }
        let here = join(shown, name);
        let msg = match row.shape {
            Shape::Table => format!(
                "scenario has no [{}] table (needs {})",
                row.key, row.allowed
            ),
            _ => format!("missing field `{name}` ({})", sentence(row.doc)),
        };
        return Err(Error::scenario(here, msg));
    }
    Ok(())
}

/// The first sentence of a doc string, lower-cased first letter, without the final period.
fn sentence(doc: &str) -> String {
    let first = doc.split(". ").next().unwrap_or(doc).trim_end_matches('.');
    let mut c = first.chars();
    match c.next() {
        Some(f) => f.to_lowercase().collect::<String>() + c.as_str(),
        None => String::new(),
    }
}
