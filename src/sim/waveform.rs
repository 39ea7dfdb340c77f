//! The shapes an input signal can take: a step, a ramp, a sine, a
//! piecewise-linear signal and seeded measurement-style noise. Each shape is a function of
//! time that is zero before its start, so every input is the offset of its signal from its
//! initial value; an [`crate::sim::model::Input`] pairs a shape with the signal it acts on.
//!
//! Definitions (`t₀` = the input's `at`, `H` = Heaviside, right-continuous):
//! - **step** of size `v`: `v·H(t − t₀)`;
//! - **ramp** of slope `c`: `c·(t − t₀)·H(t − t₀)` (a kink at `t₀`);
//! - **sine**: `A·sin(ω(t − t₀) + φ)·H(t − t₀)`, `ω` in rad per time unit, `φ` in rad (a
//!   jump of `A sin φ` at `t₀`);
//! - **pwl** through `(t₁, v₁), …, (t_m, v_m)` with `t₁ < … < t_m`: 0 before `t₁` (a jump of
//!   `v₁` there), linear between the points, `v_m` after `t_m`; `t₀ = t₁`;
//! - **noise** of standard deviation `σ` and sample time `Δ`: `σ·z_k` on
//!   `[t₀ + kΔ, t₀ + (k+1)Δ)` (a zero-order hold of white Gaussian samples, flat spectrum
//!   `σ²Δ` to about `1/(2Δ)` cycles per time unit), `z_k` = deviate `k` of the stream `seed`
//!   ([`crate::num::rng::standard_normal`]): the same seed gives the same noise.
//!
//! Every kink and jump is a **breaking point** of the integrator ([`Shape::breaks`]: `t₀`,
//! the points of a pwl, every noise sample time), so the steps land on them and the method
//! keeps its order. Only steps are step-response events ([`crate::sim::stepinfo`]): a ramp,
//! a sine or a pwl has no settling time, and none is reported.

use crate::error::{Error, Result};
use crate::num::rng::standard_normal;

/// The time course of one input (module docs for the definitions).
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Shape {
    /// A step of the input's `value`.
    #[default]
    Step,
    /// A ramp from the input's `at`.
    Ramp {
        /// Slope (signal units per time unit).
        slope: f64,
    },
    /// A sine from the input's `at`.
    Sine {
        /// Amplitude A.
        amplitude: f64,
        /// Angular frequency ω in rad per time unit.
        omega: f64,
        /// Phase φ at the start, in rad.
        phase: f64,
    },
    /// Piecewise linear through `(t, value)` points, times strictly increasing and ≥ 0.
    Pwl {
        /// The points.
        points: Vec<(f64, f64)>,
    },
    /// Zero-order-held white Gaussian noise.
    Noise {
        /// Standard deviation σ (≥ 0).
        std: f64,
        /// Hold time Δ of each sample (> 0).
        sample_time: f64,
        /// Stream seed.
        seed: u64,
    },
}

impl Shape {
    /// The name used in scenario files (`shape = "..."`).
    pub fn name(&self) -> &'static str {
        match self {
            Shape::Step => "step",
            Shape::Ramp { .. } => "ramp",
            Shape::Sine { .. } => "sine",
            Shape::Pwl { .. } => "pwl",
            Shape::Noise { .. } => "noise",
        }
    }

    /// A step (the only shape with step-response figures of merit).
    pub fn is_step(&self) -> bool {
        matches!(self, Shape::Step)
    }

    /// The value at `t` of this shape started at `at` (`size`: a step's size).
    ///
    /// # Example
    /// ```
    /// use delaystab::sim::waveform::Shape;
    /// let pwl = Shape::Pwl { points: vec![(1.0, 0.0), (3.0, 2.0)] };
    /// assert_eq!(pwl.value(1.0, 0.0, 2.5), 1.5);
    /// assert_eq!(Shape::Ramp { slope: 2.0 }.value(1.0, 0.0, 0.5), 0.0);
    /// ```
    pub fn value(&self, at: f64, size: f64, t: f64) -> f64 {
        match self {
            Shape::Pwl { points } => pwl(points, t).0,
            _ if t < at => 0.0,
            Shape::Step => size,
            Shape::Ramp { slope } => slope * (t - at),
            Shape::Sine {
                amplitude,
                omega,
                phase,
            } => amplitude * (omega * (t - at) + phase).sin(),
            Shape::Noise {
                std,
                sample_time,
                seed,
            } => std * standard_normal(*seed, sample_index(at, *sample_time, t)),
        }
    }

    /// The right derivative at `t` (0 for a step and for the held noise samples): what an
    /// unfiltered derivative of a measurement offset sees.
    pub fn derivative(&self, at: f64, t: f64) -> f64 {
        match self {
            Shape::Pwl { points } => pwl(points, t).1,
            _ if t < at => 0.0,
            Shape::Step | Shape::Noise { .. } => 0.0,
            Shape::Ramp { slope } => *slope,
            Shape::Sine {
                amplitude,
                omega,
                phase,
            } => amplitude * omega * (omega * (t - at) + phase).cos(),
        }
    }

    /// The kinks and jumps in `[at, t_end]`: the start, a pwl's points, every noise sample time.
    pub fn breaks(&self, at: f64, t_end: f64) -> Vec<f64> {
        match self {
            Shape::Pwl { points } => points.iter().map(|p| p.0).filter(|&t| t <= t_end).collect(),
            Shape::Noise { sample_time, .. } => (0u64..)
                .map(|k| at + k as f64 * sample_time)
                .take_while(|&t| t <= t_end)
                .collect(),
            _ => vec![at],
        }
    }

    /// The checks of a shape built in code; `key` is the scenario entry (`input[i]`).
    ///
    /// # Errors
    /// [`Error::Scenario`] naming the key: a non-finite parameter, a negative `std`, a
    /// non-positive `sample_time`, an empty pwl, pwl times that are negative or not strictly
    /// increasing.
    pub fn check(&self, key: &str) -> Result<()> {
        let finite = |k: &str, x: f64| {
            if x.is_finite() {
                Ok(())
            } else {
                Err(Error::scenario(
                    format!("{key}.{k}"),
                    format!("must be finite, got {x}"),
                ))
            }
        };
        match self {
            Shape::Step => Ok(()),
            Shape::Ramp { slope } => finite("slope", *slope),
            Shape::Sine {
                amplitude,
                omega,
                phase,
            } => {
                finite("amplitude", *amplitude)?;
                finite("frequency_rad", *omega)?;
                finite("phase_rad", *phase)
            }
            Shape::Pwl { points } => check_points(points, &format!("{key}.points")),
            Shape::Noise {
                std, sample_time, ..
            } => {
                if !(std.is_finite() && *std >= 0.0) {
                    return Err(Error::scenario(
                        format!("{key}.std"),
                        format!("must be a finite number ≥ 0, got {std}"),
                    ));
                }
                if !(sample_time.is_finite() && *sample_time > 0.0) {
                    return Err(Error::scenario(
                        format!("{key}.sample_time"),
                        format!("must be a finite number > 0, got {sample_time}"),
                    ));
                }
                Ok(())
            }
        }
    }
}

/// Most noise samples one input may hold over a run (each is a breaking point).
pub const MAX_NOISE_SAMPLES: f64 = 1e6;

/// The pwl checks: at least one point, finite, times ≥ 0 and strictly increasing.
///
/// # Errors
/// [`Error::Scenario`] with `key`, naming the offending point (1-based row).
pub fn check_points(points: &[(f64, f64)], key: &str) -> Result<()> {
    if points.is_empty() {
        return Err(Error::scenario(key, "needs at least one (t, value) point"));
    }
    for (i, &(t, v)) in points.iter().enumerate() {
        if !t.is_finite() || !v.is_finite() {
            return Err(Error::scenario(
                key,
                format!("point {} ({t}, {v}) is not finite", i + 1),
            ));
        }
        if t < 0.0 {
            return Err(Error::scenario(
                key,
                format!("point {}: time {t} is negative (times are ≥ 0)", i + 1),
            ));
        }
        if i > 0 && t <= points[i - 1].0 {
            return Err(Error::scenario(
                key,
                format!(
                    "t must be strictly increasing: point {} has t = {t} after t = {}",
                    i + 1,
                    points[i - 1].0
                ),
            ));
        }
    }
    Ok(())
}

/// Value and right slope of a pwl at `t`.
fn pwl(points: &[(f64, f64)], t: f64) -> (f64, f64) {
    let j = points.partition_point(|p| p.0 <= t);
    match j {
        0 => (0.0, 0.0),
        j if j == points.len() => (points[j - 1].1, 0.0),
        j => {
            let ((t0, v0), (t1, v1)) = (points[j - 1], points[j]);
            let c = (v1 - v0) / (t1 - t0);
            (v0 + c * (t - t0), c)
        }
    }
}

/// The index `k` of the noise sample held at `t ≥ at`: the largest `k` with
/// `at + kΔ ≤ t`, computed exactly as the breaking points are (so the jump is at the point).
fn sample_index(at: f64, dt: f64, t: f64) -> u64 {
    let mut k = ((t - at) / dt).floor().max(0.0) as u64;
    if at + (k + 1) as f64 * dt <= t {
        k += 1;
    } else if k > 0 && at + k as f64 * dt > t {
        k -= 1;
    }
    k
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The noise jumps exactly at its breaking points and is constant between them.
    #[test]
    fn noise_is_held_between_its_breaks() {
        let s = Shape::Noise {
            std: 1.0,
            sample_time: 0.1,
            seed: 3,
        };
        let b = s.breaks(0.05, 1.0);
        assert_eq!(b.len(), 10);
        for w in b.windows(2) {
            let left = s.value(0.05, 0.0, w[1] - 1e-12);
            assert_eq!(s.value(0.05, 0.0, w[0]), left);
            assert_ne!(s.value(0.05, 0.0, w[1]), left);
        }
        assert_eq!(s.value(0.05, 0.0, 0.0), 0.0);
    }

    /// Source: the sum of ramps c·(t − tᵢ)H(t − tᵢ) with the pwl's slope changes.
    #[test]
    fn pwl_is_a_sum_of_ramps() {
        let p = Shape::Pwl {
            points: vec![(0.5, 0.0), (1.5, 2.0), (2.0, 2.0), (4.0, -1.0)],
        };
        for i in 0..=500 {
            let t = i as f64 * 0.01;
            let r = |t0: f64, c: f64| if t >= t0 { c * (t - t0) } else { 0.0 };
            let want = r(0.5, 2.0) + r(1.5, -2.0) + r(2.0, -1.5) + r(4.0, 1.5);
            assert!((p.value(0.0, 0.0, t) - want).abs() < 1e-12, "t = {t}");
        }
    }
}
