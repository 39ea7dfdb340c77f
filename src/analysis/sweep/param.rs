//! Which parameters a sweep varies and how: `NAME=DIST` specifications.
//!
//! ## Names
//! - `plant.<p>` for a plant parameter of the module docs' parametrisation (`alpha`, `a`,
//!   `2zeta_wn`, `wn2`, `tau` — alias `delay` — or `n<i>`/`d<i>` for a general plant);
//! - `controller.gain` (the static gain k, or the predictor's injection gain k),
//!   `controller.model_delay` (the predictor's τ̂), `controller.pid.kp`, `.ki`, `.kd` (the PID,
//!   alone or outside the predictor) — the scenario's keys.
//!
//! ## Distributions
//! - `uniform:LO:HI` — uniform on `[LO, HI]`;
//! - `normal:MEAN:SD` — Gaussian (Box–Muller from the sample's stream);
//! - `uniform±P%` (or `uniform+-P%`) — uniform on `nominal·[1 − P/100, 1 + P/100]`;
//! - `normal±P%` — Gaussian with mean the nominal value and SD `P/100·|nominal|`.
//!
//! Without any specification every plant parameter is uniform within `±spread` of its
//! nominal value (the default sweep). With specifications only the named parameters vary.

use crate::error::Param;
use crate::error::{Error, Result};
use crate::sim::model::{Controller, Loop};
use serde::{Deserialize, Serialize};

/// The law of a varied parameter.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Distribution {
    /// Uniform on `[lo, hi]`.
    Uniform {
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
    },
    /// Gaussian.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation.
        sd: f64,
    },
}

/// A distribution as written, possibly relative to the nominal value.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Spread {
    /// An absolute law.
    Absolute {
        /// The law.
        law: Distribution,
    },
    /// Uniform on `nominal·[1 − r, 1 + r]`.
    UniformRelative {
        /// r (0.16 for `±16%`).
        r: f64,
    },
    /// Gaussian, mean nominal, SD `r·|nominal|`.
    NormalRelative {
        /// r.
        r: f64,
    },
}

impl Spread {
    /// The law around `nominal`.
    pub fn law(&self, nominal: f64) -> Distribution {
        match *self {
            Spread::Absolute { law } => law,
            Spread::UniformRelative { r } => {
                let (a, b) = (nominal * (1.0 - r), nominal * (1.0 + r));
                Distribution::Uniform {
                    lo: a.min(b),
                    hi: a.max(b),
                }
            }
            Spread::NormalRelative { r } => Distribution::Normal {
                mean: nominal,
                sd: r * nominal.abs(),
            },
        }
    }
}

/// One `NAME=DIST` specification.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParamSpread {
    /// `plant.<p>` or `controller.<key>` (module docs).
    pub name: String,
    /// Its law.
    pub spread: Spread,
}

impl ParamSpread {
    /// Parses `NAME=DIST` (module docs).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] (`--param`) naming what is wrong.
    ///
    /// # Example
    /// ```
    /// use delaystab::analysis::sweep::{ParamSpread, Spread, Distribution};
    /// let p = ParamSpread::parse("plant.delay=uniform:0.2:0.3")?;
    /// assert_eq!(p.spread, Spread::Absolute { law: Distribution::Uniform { lo: 0.2, hi: 0.3 } });
    /// let q = ParamSpread::parse("controller.gain=normal±5%")?;
    /// assert_eq!(q.spread, Spread::NormalRelative { r: 0.05 });
    /// # Ok::<(), delaystab::Error>(())
    /// ```
    pub fn parse(spec: &str) -> Result<ParamSpread> {
        let bad = |why: String| Error::invalid(Param::SweepParameter, format!("`{spec}`: {why}"));
        let (name, dist) = spec
            .split_once('=')
            .ok_or_else(|| bad("expected NAME=DIST, e.g. plant.delay=uniform:0.2:0.3".into()))?;
        let name = name.trim();
        if !(name.starts_with("plant.") || name.starts_with("controller.")) {
            return Err(bad(format!(
                "`{name}` is not `plant.<parameter>` or `controller.<key>`"
            )));
        }
        let dist = dist.trim();
        let num = |t: &str| -> Result<f64> {
            let x: f64 = t
                .trim()
                .parse()
                .map_err(|_| bad(format!("`{t}` is not a number")))?;
            if x.is_finite() {
                Ok(x)
            } else {
                Err(bad(format!("`{t}` is not finite")))
            }
        };
        let relative = |rest: &str| -> Result<Option<f64>> {
            let Some(p) = rest.strip_prefix('±').or_else(|| rest.strip_prefix("+-")) else {
                return Ok(None);
            };
            let p = p
                .strip_suffix('%')
                .ok_or_else(|| bad("a relative spread ends with % (e.g. ±16%)".into()))?;
            let r = num(p)? / 100.0;
            if r < 0.0 {
                return Err(bad("a relative spread must be ≥ 0".into()));
            }
            Ok(Some(r))
        };
        let spread = if let Some(rest) = dist.strip_prefix("uniform") {
            if let Some(r) = relative(rest)? {
                Spread::UniformRelative { r }
            } else {
                let parts: Vec<&str> = rest.split(':').collect();
                let [_, lo, hi] = parts.as_slice() else {
                    return Err(bad("expected uniform:LO:HI or uniform±P%".into()));
                };
                let (lo, hi) = (num(lo)?, num(hi)?);
                if lo > hi {
                    return Err(bad(format!("needs LO ≤ HI, got {lo}:{hi}")));
                }
                Spread::Absolute {
                    law: Distribution::Uniform { lo, hi },
                }
            }
        } else if let Some(rest) = dist.strip_prefix("normal") {
            if let Some(r) = relative(rest)? {
                Spread::NormalRelative { r }
            } else {
                let parts: Vec<&str> = rest.split(':').collect();
                let [_, mean, sd] = parts.as_slice() else {
                    return Err(bad("expected normal:MEAN:SD or normal±P%".into()));
                };
                let (mean, sd) = (num(mean)?, num(sd)?);
                if sd < 0.0 {
                    return Err(bad(format!("SD must be ≥ 0, got {sd}")));
                }
                Spread::Absolute {
                    law: Distribution::Normal { mean, sd },
                }
            }
        } else {
            return Err(bad(
                "the distribution is uniform:LO:HI, normal:MEAN:SD, uniform±P% or normal±P%".into(),
            ));
        };
        Ok(ParamSpread {
            name: name.to_string(),
            spread,
        })
    }
}

/// A controller parameter a sweep can vary.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum ControllerKey {
    Gain,
    ModelDelay,
    Kp,
    Ki,
    Kd,
}

impl ControllerKey {
    pub(super) fn parse(name: &str) -> Option<ControllerKey> {
        Some(match name {
            "controller.gain" => ControllerKey::Gain,
            "controller.model_delay" => ControllerKey::ModelDelay,
            "controller.pid.kp" => ControllerKey::Kp,
            "controller.pid.ki" => ControllerKey::Ki,
            "controller.pid.kd" => ControllerKey::Kd,
            _ => return None,
        })
    }

    fn slot<'a>(&self, c: &'a mut Controller) -> Option<&'a mut f64> {
        let pid = |c: &'a mut Controller| match c {
            Controller::Pid(p) => Some(p),
            Controller::Predictor(p) => p.outer.as_mut(),
            Controller::Static { .. } => None,
        };
        match self {
            ControllerKey::Gain => match c {
                Controller::Static { k } => Some(k),
                Controller::Predictor(p) => Some(&mut p.k),
                Controller::Pid(_) => None,
            },
            ControllerKey::ModelDelay => match c {
                Controller::Predictor(p) => Some(&mut p.model_delay),
                _ => None,
            },
            ControllerKey::Kp => pid(c).map(|p| &mut p.kp),
            ControllerKey::Ki => pid(c).map(|p| &mut p.ki),
            ControllerKey::Kd => pid(c).map(|p| &mut p.kd),
        }
    }

    /// The value in `lp`'s controller (None if this controller has no such parameter).
    pub(super) fn get(&self, lp: &Loop) -> Option<f64> {
        let mut c = lp.controller.clone();
        self.slot(&mut c).map(|v| *v)
    }

    /// Sets the value (`model_delay` clamped at 0).
    pub(super) fn set(&self, lp: &mut Loop, v: f64) {
        let v = if *self == ControllerKey::ModelDelay {
            v.max(0.0)
        } else {
            v
        };
        if let Some(s) = self.slot(&mut lp.controller) {
            *s = v;
        }
    }
}

/// A draw from `law` with the sample's generator (uniform: one number; normal: two, by
/// Box–Muller, `u₁ ∈ (0, 1]`).
pub(super) fn draw(law: &Distribution, rng: &mut super::SplitMix64) -> f64 {
    match *law {
        Distribution::Uniform { lo, hi } => lo + (hi - lo) * rng.next_f64(),
        Distribution::Normal { mean, sd } => {
            let u1 = 1.0 - rng.next_f64();
            let u2 = rng.next_f64();
            mean + sd * (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
        }
    }
}
