//! The `[[input]]` entries of a scenario file: their keys per shape, their checks, and the
//! pwl CSV files. The shapes themselves are defined in
//! [`crate::sim::waveform`].
//!
//! | key | shapes | meaning (unit) | default |
//! |---|---|---|---|
//! | `kind` | all | `"reference"`, `"disturbance"` (added to the plant input) or `"measurement"` (added to the measured y the controller sees, not to the plant output) | required |
//! | `shape` | — | `"step"`, `"ramp"`, `"sine"`, `"pwl"`, `"noise"` | `"step"` |
//! | `at` | step, ramp, sine, noise | start time (time units, ≥ 0) | required for a step, else 0 |
//! | `value` | step | size of the step | required |
//! | `slope` | ramp | slope (signal units per time unit) | required |
//! | `amplitude` | sine | amplitude A | required |
//! | `frequency_rad` | sine | angular frequency ω (rad per time unit) | required |
//! | `phase_rad` | sine | phase φ at `at` (rad) | 0 |
//! | `points` | pwl | `[[t, value], ...]`, t strictly increasing, ≥ 0 | one of `points`, `file` |
//! | `file` | pwl | CSV with the header `t,value` (path relative to the scenario file) | one of `points`, `file` |
//! | `std` | noise | standard deviation σ (≥ 0) | required |
//! | `sample_time` | noise | hold time Δ of each sample (> 0) | `simulation.output_step` |
//! | `seed` | noise | seed of the random stream (integer ≥ 0) | 0 |
//! | `input` | step (CSTR disturbances) | which reactor input (`Tjf`, `F`, `Fjf`, `CAf`, `Tf`) | `Tjf` |
//!
//! A key of another shape is an error naming it (`input[2].slope: only with shape =
//! "ramp"`), as are a missing or unreadable CSV file, times that are not strictly
//! increasing, a negative `std` and an unknown `shape` or `kind`.
//!
//! # Example
//! ```
//! use delaystab::sim::model::{Loop, Shape, Signal};
//! let lp = Loop::from_toml_str(r#"
//! [plant]
//! transfer = "1/(s+1)"
//! delay = 0.1
//! [controller]
//! type = "static"
//! gain = 1.0
//! [[input]]
//! kind = "reference"
//! shape = "ramp"
//! at = 1.0
//! slope = 0.5
//! [[input]]
//! kind = "measurement"
//! shape = "noise"
//! std = 0.01
//! seed = 7
//! [simulation]
//! t_end = 5.0
//! "#)?;
//! assert_eq!(lp.inputs[0].shape, Shape::Ramp { slope: 0.5 });
//! assert_eq!(lp.inputs[1].signal, Signal::Measurement);
//! assert_eq!(lp.signal_value(Signal::Reference, 3.0), 1.0);
//! # Ok::<(), delaystab::Error>(())
//! ```

use std::path::Path;

use crate::error::{Error, Result};
use crate::sim::model::{Input, Signal};
use crate::sim::scenario::{InputShape, InputStep};
use crate::sim::waveform::{MAX_NOISE_SAMPLES, Shape, check_points};

impl InputShape {
    /// The name in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            InputShape::Step => "step",
            InputShape::Ramp => "ramp",
            InputShape::Sine => "sine",
            InputShape::Pwl => "pwl",
            InputShape::Noise => "noise",
        }
    }
}

impl InputStep {
    /// The optional keys that are present, each with the shapes it belongs to.
    fn present_keys(&self) -> Vec<(&'static str, &'static [InputShape])> {
        use InputShape::*;
        let mut v: Vec<(&'static str, &'static [InputShape])> = Vec::new();
        let mut key = |name, present: bool, shapes: &'static [InputShape]| {
            if present {
                v.push((name, shapes));
            }
        };
        key("at", self.at.is_some(), &[Step, Ramp, Sine, Noise]);
        key("value", self.value.is_some(), &[Step]);
        key("slope", self.slope.is_some(), &[Ramp]);
        key("amplitude", self.amplitude.is_some(), &[Sine]);
        key("frequency_rad", self.frequency_rad.is_some(), &[Sine]);
        key("phase_rad", self.phase_rad.is_some(), &[Sine]);
        key("points", self.points.is_some(), &[Pwl]);
        key("file", self.file.is_some(), &[Pwl]);
        key("std", self.std.is_some(), &[Noise]);
        key("sample_time", self.sample_time.is_some(), &[Noise]);
        key("seed", self.seed.is_some(), &[Noise]);
        key("input", self.input.is_some(), &[Step]);
        v
    }

    /// The checks of entry `i` (module docs); `t_end` bounds the number of noise samples.
    ///
    /// # Errors
    /// [`Error::Scenario`] naming `input[i].KEY`.
    pub fn validate(&self, i: usize, t_end: f64) -> Result<()> {
        let key = |k: &str| format!("input[{i}].{k}");
        for (name, shapes) in self.present_keys() {
            if !shapes.contains(&self.shape) {
                let names: Vec<String> =
                    shapes.iter().map(|s| format!("\"{}\"", s.name())).collect();
                return Err(Error::scenario(
                    key(name),
                    format!(
                        "only with shape = {} (this input has shape = \"{}\")",
                        names.join(" or "),
                        self.shape.name()
                    ),
                ));
            }
        }
        let required = |name: &str, v: Option<f64>| -> Result<f64> {
            let x = v.ok_or_else(|| {
                Error::scenario(
                    key(name),
                    format!("missing: shape = \"{}\" needs `{name}`", self.shape.name()),
                )
            })?;
            if x.is_finite() {
                Ok(x)
            } else {
                Err(Error::scenario(
                    key(name),
                    format!("must be finite, got {x}"),
                ))
            }
        };
        if let Some(at) = self.at
            && !(at.is_finite() && at >= 0.0)
        {
            return Err(Error::scenario(
                key("at"),
                format!("must be a finite number ≥ 0, got {at}"),
            ));
        }
        match self.shape {
            InputShape::Step => {
                required("at", self.at)?;
                required("value", self.value)?;
            }
            InputShape::Ramp => {
                required("slope", self.slope)?;
            }
            InputShape::Sine => {
                required("amplitude", self.amplitude)?;
                required("frequency_rad", self.frequency_rad)?;
                if self.phase_rad.is_some() {
                    required("phase_rad", self.phase_rad)?;
                }
            }
            InputShape::Pwl => match (&self.points, &self.file) {
                (None, None) => {
                    return Err(Error::scenario(
                        key("points"),
                        "missing: shape = \"pwl\" needs `points = [[t, value], ...]` or `file`",
                    ));
                }
                (Some(_), Some(_)) => {
                    return Err(Error::scenario(
                        key("file"),
                        "give either `points` or `file`, not both",
                    ));
                }
                (Some(p), None) => {
                    let p: Vec<(f64, f64)> = p.iter().map(|q| (q[0], q[1])).collect();
                    check_points(&p, &key("points"))?;
                }
                (None, Some(_)) => {
                    check_points(self.file_points.as_deref().unwrap_or(&[]), &key("file"))?;
                }
            },
            InputShape::Noise => {
                let std = required("std", self.std)?;
                if std < 0.0 {
                    return Err(Error::scenario(
                        key("std"),
                        format!("must be ≥ 0, got {std}"),
                    ));
                }
                if let Some(dt) = self.sample_time {
                    if !(dt.is_finite() && dt > 0.0) {
                        return Err(Error::scenario(
                            key("sample_time"),
                            format!("must be a finite number > 0, got {dt}"),
                        ));
                    }
                    if (t_end - self.at.unwrap_or(0.0)) / dt > MAX_NOISE_SAMPLES {
                        return Err(Error::scenario(
                            key("sample_time"),
                            format!(
                                "too small: more than {MAX_NOISE_SAMPLES:e} noise samples up to \
                                 t_end (each is a breaking point of the integrator)"
                            ),
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    /// The typed input on `signal` (after [`InputStep::validate`]); `output_step` is the
    /// default noise sample time.
    pub fn to_input(&self, signal: Signal, output_step: f64) -> Input {
        let at = self.at.unwrap_or(0.0);
        match self.shape {
            InputShape::Step => Input::step(signal, at, self.value.unwrap_or(0.0)),
            InputShape::Ramp => Input::ramp(signal, at, self.slope.unwrap_or(0.0)),
            InputShape::Sine => Input::sine(
                signal,
                at,
                self.amplitude.unwrap_or(0.0),
                self.frequency_rad.unwrap_or(0.0),
                self.phase_rad.unwrap_or(0.0),
            ),
            InputShape::Pwl => {
                let points = match (&self.points, &self.file_points) {
                    (Some(p), _) => p.iter().map(|q| (q[0], q[1])).collect(),
                    (None, Some(p)) => p.clone(),
                    (None, None) => Vec::new(),
                };
                Input::pwl(signal, points)
            }
            InputShape::Noise => Input {
                at,
                value: 0.0,
                signal,
                shape: Shape::Noise {
                    std: self.std.unwrap_or(0.0),
                    sample_time: self.sample_time.unwrap_or(output_step),
                    seed: self.seed.unwrap_or(0),
                },
            },
        }
    }
}

/// Reads the CSV file of every pwl input (`file`, relative to `base` when given) into its
/// `file_points`.
///
/// # Errors
/// [`Error::Scenario`] naming `input[i].file`: the file cannot be read, a row is not two
/// numbers, or the header is not `t,value`.
pub fn read_files(inputs: &mut [InputStep], base: Option<&Path>) -> Result<()> {
    for (i, inp) in inputs.iter_mut().enumerate() {
        if inp.shape != InputShape::Pwl {
            continue;
        }
        let Some(file) = &inp.file else { continue };
        let path = match base {
            Some(b) if Path::new(file).is_relative() => b.join(file),
            _ => Path::new(file).to_path_buf(),
        };
        inp.file_points = Some(read_pwl_csv(&path, &format!("input[{i}].file"))?);
    }
    Ok(())
}

/// A `t,value` CSV file (header `t,value`, one point per row).
///
/// # Errors
/// [`Error::Scenario`] with `key`.
pub fn read_pwl_csv(path: &Path, key: &str) -> Result<Vec<(f64, f64)>> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::scenario(key, format!("cannot read {}: {e}", path.display())))?;
    let mut rd = csv::ReaderBuilder::new()
        .has_headers(true)
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(text.as_bytes());
    let bad = |msg: String| Error::scenario(key, format!("{}: {msg}", path.display()));
    let header = rd
        .headers()
        .map_err(|e| bad(e.to_string()))?
        .iter()
        .map(str::to_string)
        .collect::<Vec<_>>();
    if header != ["t", "value"] {
        return Err(bad(format!(
            "the first line must be the header `t,value`, found `{}`",
            header.join(",")
        )));
    }
    let mut points = Vec::new();
    for (row, rec) in rd.records().enumerate() {
        let rec = rec.map_err(|e| bad(e.to_string()))?;
        let num = |j: usize| -> Option<f64> { rec.get(j)?.parse().ok() };
        match (rec.len(), num(0), num(1)) {
            (2, Some(t), Some(v)) => points.push((t, v)),
            _ => {
                return Err(bad(format!(
                    "row {} is not two numbers t,value: `{}`",
                    row + 2,
                    rec.iter().collect::<Vec<_>>().join(",")
                )));
            }
        }
    }
    Ok(points)
}
