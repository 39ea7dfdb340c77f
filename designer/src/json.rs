//! The JSON shapes of docs/json.md: intervals `{lo, hi}` with `"-inf"`/`"inf"` for unbounded
//! ends, complex numbers `{re, im}`.

use delaystab::analysis::robust::RobustInterval;
use delaystab::stability::gains::GainInterval;
use serde::Serialize;
use serde_json::{Value, json};

/// `{"lo": a, "hi": b}`; an unbounded end is the string `"-inf"` / `"inf"`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Interval {
    /// Lower end.
    pub lo: Value,
    /// Upper end.
    pub hi: Value,
}

impl Interval {
    /// Both ends finite.
    pub fn finite(lo: f64, hi: f64) -> Interval {
        Interval {
            lo: json!(lo),
            hi: json!(hi),
        }
    }
}

/// `{"re": x, "im": y}`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Complex {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
}

impl From<num_complex::Complex64> for Complex {
    fn from(z: num_complex::Complex64) -> Complex {
        Complex { re: z.re, im: z.im }
    }
}

fn lo_end(x: Option<f64>) -> Value {
    x.map_or(json!("-inf"), |v| json!(v))
}

fn hi_end(x: Option<f64>) -> Value {
    x.map_or(json!("inf"), |v| json!(v))
}

/// A stabilising gain interval.
pub fn gain_interval(i: &GainInterval) -> Interval {
    Interval {
        lo: lo_end(i.lo),
        hi: hi_end(i.hi),
    }
}

/// Factor interval of a gain margin (`None` = unbounded).
pub fn factor_interval(lo: Option<f64>, hi: Option<f64>) -> Interval {
    Interval {
        lo: lo_end(lo),
        hi: hi_end(hi),
    }
}

/// A stable interval of a scanned parameter; an upper end beyond the scan is `"inf"` (stable up
/// to the end of the searched `range`).
pub fn robust_interval(i: &RobustInterval, _range: (f64, f64)) -> Interval {
    Interval {
        lo: json!(i.lo),
        hi: hi_end(i.hi),
    }
}
