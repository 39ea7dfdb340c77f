//! `docs/scenario.md`, generated: the key tables from [`SCENARIO_KEYS`] and the prose
//! around them.

use super::keys::{SCENARIO_KEYS, Shape, children, leaf};

/// Before the tables.
pub const INTRO: &str = r#"# Scenario files

<!-- Generated from `SCENARIO_KEYS` in src/sim/scenario/keys.rs by `reference_markdown()`;
     do not edit by hand. Regenerate: DELAYSTAB_BLESS=1 cargo test --release --test scenario_keys -->

A scenario is one TOML file describing a closed-loop experiment: the plant, the controller, the
input events and the simulation horizon. `delaystab simulate`, `robust`, `sweep` and
`plot response` read it; `--set KEY=VALUE` overrides any key below from the command line.

```toml
[plant]
transfer = "0.0646/((s-1.1772)*(s^2+10.51*s+29.26))"
delay = 0.28

[controller]
type = "predictor"
gain = 600.0
poles = [-1.0, -3.0, -5.0]
model_delay = 0.25

[[input]]
kind = "reference"
at = 0.0
value = 1.0

[simulation]
t_end = 15.0
```

Units: times are in the plant's time unit (the paper's examples are in hours), frequencies and
poles in its inverse. Unknown keys are errors; every error names the key path
(`controller.pid.kq`, `input[1].at`).
"#;

/// After the tables.
pub const OUTRO: &str = r#"
## Inputs

Every `[[input]]` has a `kind`, the signal it acts on: `"reference"`, `"disturbance"` (added
to the plant input) or `"measurement"` (added to the measured y the controller sees, not to the
plant output), and a `shape`, `"step"` by default:

| shape | keys (unit) | signal, zero before its start |
|---|---|---|
| `step` | `at`, `value` | `value` from `at` |
| `ramp` | `at` (default 0), `slope` (per time unit) | `slope·(t − at)` |
| `sine` | `at` (default 0), `amplitude`, `frequency_rad` (rad per time unit), `phase_rad` (rad, default 0) | `amplitude·sin(frequency_rad·(t − at) + phase_rad)` |
| `pwl` | `points = [[t, v], ...]` or `file = "r.csv"` (columns `t,value`, relative to the scenario file) | linear between the points (t strictly increasing, ≥ 0), the last value after them |
| `noise` | `at` (default 0), `std`, `sample_time` (default `output_step`), `seed` (default 0) | white Gaussian samples held for `sample_time`; the same seed gives the same run |

```toml
[[input]]
kind = "reference"
shape = "ramp"
at = 1.0
slope = 0.5

[[input]]
kind = "measurement"
shape = "noise"
std = 0.01
seed = 7
```

Every kink and jump (the start, a pwl's points, each noise sample) is a breaking point of the
integrator, which lands its steps on them. Step-response figures (settling time, overshoot,
`events`) are measured for **step** inputs only: a ramp, sine or pwl input has no final value,
so an event whose window one acts in is not measured ("step-response figures: none"); noise
keeps the events. Two noise inputs with the same seed get the same samples. A key of another
shape, a missing or malformed CSV, times that are not strictly increasing, a negative `std` or an
unknown `shape`/`kind` is an error naming the key (exit 2). The CSV of `simulate --csv` has
the columns `t, r, y, u, d` (r and d sum every input acting on them), a column `n` (the
measurement offset) when a measurement input exists, and a `d_<input>` column per reactor input
of a CSTR scenario.

## Plant forms

Exactly one form per plant; two forms (say `transfer` and `num`) are an error naming both.
The delay is always `plant.delay`. The same plant four ways, 2/((s − 1)(s + 4))·e^(−0.3s):

```toml
transfer = "2/((s-1)*(s+4))"                       # expression
num = [2.0]                                        # coefficients, highest power first
den = [1.0, 3.0, -4.0]
zeros = []                                         # zeros–poles–gain
poles = [1.0, -4.0]
gain = 2.0
a = [[0.0, 1.0], [4.0, -3.0]]                      # state space (by rows), d = 0
b = [0.0, 1.0]
c = [2.0, 0.0]
```

## Complex numbers

A complex number is an inline table `{re = -2.0, im = 1.0}`; a real one may be a plain number.
Complex poles and zeros come in conjugate pairs:
`poles = [-1.0, {re = -2.0, im = 1.5}, {re = -2.0, im = -1.5}]`.
(The JSON output writes complex numbers the same way, `{"re": …, "im": …}`.)

## Defaults

- `controller.reference_gain`: a predictor **without** an outer PID defaults to `"unity-dc"`, the
  exact N̄ = 1/(C(BF − A)⁻¹B) for which the nominal loop (τ̂ = τ, G_m = G) has DC gain 1 from r
  to y, so y tracks a reference step. (Before, the default was N̄ = 1, and y settled at
  C(BF − A)⁻¹B = N(0)/Π(−p_i) times the step.) With `[controller.pid]` the default stays
  `"none"` (N̄ = 1): the outer PID's integral action sets the DC gain, and N̄ would only scale
  its gains (the paper's Fig. 7). Write the key to choose either explicitly.
- `controller.model_delay` defaults to the plant's delay (no mismatch), `controller.model_transfer`
  to the plant's G(s).

## Overrides on the command line

`--set KEY=VALUE` (repeatable) changes the TOML document before it is read, with the key paths
of the tables above: `--set simulation.t_end=60 --set controller.gain=700`,
`--set controller.poles=[-1,-2,-3]`, `--set input[1].value=-1`, `--set controller.pid.kp=90`
(a missing table is created). VALUE is read as a TOML value (number, array, inline table,
`true`) and otherwise taken as a string (`--set plant.transfer=1/(s-1)`). An unknown key is
an error (exit status 2) naming it.
"#;

/// `docs/scenario.md`: the reference page of the scenario format, generated from
/// [`SCENARIO_KEYS`] (and checked against the committed page by `tests/scenario_keys.rs`).
pub fn reference_markdown() -> String {
    let mut o = String::from(INTRO);
    let sections = SCENARIO_KEYS
        .iter()
        .filter(|d| matches!(d.shape, Shape::Table | Shape::ArrayOfTables | Shape::Map));
    for s in sections {
        let head = match s.shape {
            Shape::ArrayOfTables => format!("[[{}]]", s.key),
            _ => format!("[{}]", s.key),
        };
        let need = if s.required {
            "required".to_string()
        } else {
            "optional".to_string()
        };
        o += &format!("\n## `{head}` ({need})\n\n{}\n", s.doc);
        if s.shape == Shape::ArrayOfTables && !s.default.is_empty() {
            o += &format!("Default: {}.\n", s.default);
        }
        if !s.allowed.is_empty() {
            let what = if s.shape == Shape::Map {
                "Allowed"
            } else {
                "Contains"
            };
            o += &format!("{what}: {}.\n", s.allowed);
        }
        o += "\n| key | type | unit | default | allowed values | meaning |\n";
        o += "| --- | --- | --- | --- | --- | --- |\n";
        for d in children(s.key) {
            let default = if d.required {
                "**required**"
            } else if d.default.is_empty() {
                "—"
            } else {
                d.default
            };
            let unit = if d.unit.is_empty() { "—" } else { d.unit };
            o += &format!(
                "| `{}` | {} | {unit} | {default} | {} | {} |\n",
                leaf(d.key),
                d.ty,
                cell(d.allowed),
                cell(d.doc)
            );
        }
    }
    o += OUTRO;
    o
}

/// A table cell: `|` escaped.
fn cell(s: &str) -> String {
    s.replace('|', "\\|")
}
