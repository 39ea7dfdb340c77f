//! The one JSON shape of an interval: `{"lo": a, "hi": b}`, an unbounded end as the string
//! `"-inf"` / `"inf"` (never `null`, which means "no value"; docs/json.md).

use crate::num::complex_json::serialize_extended;

/// An interval `[lo, hi]` for JSON output: `{"lo", "hi"}`, infinite ends as `"-inf"`/`"inf"`.
///
/// # Example
/// ```
/// use delaystab::num::IntervalJson;
/// let i = IntervalJson { lo: 1.0, hi: f64::INFINITY };
/// assert_eq!(serde_json::to_string(&i).unwrap(), r#"{"lo":1.0,"hi":"inf"}"#);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct IntervalJson {
    /// Lower end (`−∞` allowed).
    #[serde(serialize_with = "serialize_extended")]
    pub lo: f64,
    /// Upper end (`+∞` allowed).
    #[serde(serialize_with = "serialize_extended")]
    pub hi: f64,
}

impl From<(f64, f64)> for IntervalJson {
    fn from((lo, hi): (f64, f64)) -> Self {
        IntervalJson { lo, hi }
    }
}

impl From<[f64; 2]> for IntervalJson {
    fn from([lo, hi]: [f64; 2]) -> Self {
        IntervalJson { lo, hi }
    }
}

/// Serializes `(lo, hi)` as `{"lo", "hi"}`: `#[serde(serialize_with = "…::serialize_pair")]`.
///
/// # Errors
/// Those of the serializer.
pub fn serialize_pair<S: serde::Serializer>(v: &(f64, f64), s: S) -> Result<S::Ok, S::Error> {
    serde::Serialize::serialize(&IntervalJson::from(*v), s)
}

/// Serializes `[lo, hi]` as `{"lo", "hi"}`.
///
/// # Errors
/// Those of the serializer.
pub fn serialize_array<S: serde::Serializer>(v: &[f64; 2], s: S) -> Result<S::Ok, S::Error> {
    serde::Serialize::serialize(&IntervalJson::from(*v), s)
}

/// Serializes `Option<(lo, hi)>` as `{"lo", "hi"}` or `null`.
///
/// # Errors
/// Those of the serializer.
pub fn serialize_opt_pair<S: serde::Serializer>(
    v: &Option<(f64, f64)>,
    s: S,
) -> Result<S::Ok, S::Error> {
    serde::Serialize::serialize(&v.map(IntervalJson::from), s)
}

/// Serializes `Option<[lo, hi]>` as `{"lo", "hi"}` or `null`.
///
/// # Errors
/// Those of the serializer.
pub fn serialize_opt_array<S: serde::Serializer>(
    v: &Option<[f64; 2]>,
    s: S,
) -> Result<S::Ok, S::Error> {
    serde::Serialize::serialize(&v.map(IntervalJson::from), s)
}

/// Serializes a slice of `(lo, hi)` as a list of `{"lo", "hi"}`.
///
/// # Errors
/// Those of the serializer.
pub fn serialize_pairs<S: serde::Serializer>(v: &[(f64, f64)], s: S) -> Result<S::Ok, S::Error> {
    s.collect_seq(v.iter().map(|&p| IntervalJson::from(p)))
}

/// Serializes an upper end that may be unbounded: `None` as `"inf"`.
///
/// # Errors
/// Those of the serializer.
pub fn serialize_upper_end<S: serde::Serializer>(v: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
    serialize_extended(&v.unwrap_or(f64::INFINITY), s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interval_shapes() {
        #[derive(serde::Serialize)]
        struct T {
            #[serde(serialize_with = "serialize_pair")]
            a: (f64, f64),
            #[serde(serialize_with = "serialize_opt_array")]
            b: Option<[f64; 2]>,
            #[serde(serialize_with = "serialize_opt_pair")]
            c: Option<(f64, f64)>,
            #[serde(serialize_with = "serialize_pairs")]
            d: Vec<(f64, f64)>,
        }
        let t = T {
            a: (f64::NEG_INFINITY, 2.0),
            b: Some([0.5, f64::INFINITY]),
            c: None,
            d: vec![(1.0, 2.0)],
        };
        #[derive(serde::Serialize)]
        struct U(#[serde(serialize_with = "serialize_upper_end")] Option<f64>);
        assert_eq!(serde_json::to_string(&U(None)).unwrap(), r#""inf""#);
        assert_eq!(serde_json::to_string(&U(Some(2.5))).unwrap(), "2.5");
        assert_eq!(
            serde_json::to_string(&t).unwrap(),
            r#"{"a":{"lo":"-inf","hi":2.0},"b":{"lo":0.5,"hi":"inf"},"c":null,"d":[{"lo":1.0,"hi":2.0}]}"#
        );
    }
}
