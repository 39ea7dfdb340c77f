//! The one JSON shape of a complex number: `{"re": …, "im": …}`, and of a real that may be
//! infinite (an interval's open end): a number, `"inf"`, `"-inf"`, or `null` for NaN
//! (docs/json.md).

use num_complex::Complex64;

/// A complex number as `{re, im}` for JSON output.
///
/// # Example
/// ```
/// use delaystab::num::Complex64Json;
/// let z: Complex64Json = num_complex::Complex64::new(1.0, -2.0).into();
/// assert_eq!(serde_json::to_string(&z).unwrap(), r#"{"re":1.0,"im":-2.0}"#);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Complex64Json {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
}

impl From<Complex64> for Complex64Json {
    fn from(z: Complex64) -> Self {
        Complex64Json { re: z.re, im: z.im }
    }
}

impl From<Complex64Json> for Complex64 {
    fn from(z: Complex64Json) -> Self {
        Complex64::new(z.re, z.im)
    }
}

/// Serializes a `Complex64` as `{re, im}`: `#[serde(serialize_with = "…::serialize")]`.
///
/// # Errors
/// Those of the serializer.
pub fn serialize<S: serde::Serializer>(z: &Complex64, s: S) -> Result<S::Ok, S::Error> {
    serde::Serialize::serialize(&Complex64Json::from(*z), s)
}

/// Serializes a slice of `Complex64` as a list of `{re, im}`.
///
/// # Errors
/// Those of the serializer.
pub fn serialize_slice<S: serde::Serializer>(z: &[Complex64], s: S) -> Result<S::Ok, S::Error> {
    s.collect_seq(z.iter().map(|&z| Complex64Json::from(z)))
}

/// Serializes a real that may be infinite: a number, `"inf"`, `"-inf"`, or `null` for NaN
/// (`#[serde(serialize_with = "…::serialize_extended")]`).
///
/// # Errors
/// Those of the serializer.
pub fn serialize_extended<S: serde::Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
    if x.is_finite() {
        s.serialize_f64(*x)
    } else if x.is_nan() {
        s.serialize_none()
    } else if *x > 0.0 {
        s.serialize_str("inf")
    } else {
        s.serialize_str("-inf")
    }
}

/// Reads what [`serialize_extended`] writes: a number, `"inf"`, `"-inf"`, or `null` (NaN).
///
/// # Errors
/// Any other value.
pub fn deserialize_extended<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    #[derive(serde::Deserialize)]
    #[serde(untagged)]
    enum Extended {
        Number(f64),
        Text(String),
        Null(()),
    }
    match <Extended as serde::Deserialize>::deserialize(d)? {
        Extended::Number(x) => Ok(x),
        Extended::Null(()) => Ok(f64::NAN),
        Extended::Text(t) => match t.as_str() {
            "inf" => Ok(f64::INFINITY),
            "-inf" => Ok(f64::NEG_INFINITY),
            _ => Err(serde::de::Error::custom(format!(
                "expected a number, \"inf\" or \"-inf\", got \"{t}\""
            ))),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn complex_json_shape() {
        #[derive(serde::Serialize)]
        struct T {
            #[serde(serialize_with = "serialize")]
            z: Complex64,
            #[serde(serialize_with = "serialize_slice")]
            v: Vec<Complex64>,
        }
        let t = T {
            z: Complex64::new(0.5, 2.0),
            v: vec![Complex64::new(-1.0, 0.0)],
        };
        assert_eq!(
            serde_json::to_string(&t).unwrap(),
            r#"{"z":{"re":0.5,"im":2.0},"v":[{"re":-1.0,"im":0.0}]}"#
        );
    }

    #[test]
    fn extended_reals_round_trip() {
        #[derive(serde::Serialize, serde::Deserialize)]
        struct T(
            #[serde(
                serialize_with = "serialize_extended",
                deserialize_with = "deserialize_extended"
            )]
            f64,
        );
        for x in [0.25, -3.0, f64::INFINITY, f64::NEG_INFINITY] {
            let text = serde_json::to_string(&T(x)).unwrap();
            let back: T = serde_json::from_str(&text).unwrap();
            assert_eq!(back.0, x, "{text}");
        }
        let nan: T = serde_json::from_str("null").unwrap();
        assert!(nan.0.is_nan());
        assert!(serde_json::from_str::<T>("\"infinity\"").is_err());
    }

    #[test]
    fn extended_reals() {
        #[derive(serde::Serialize)]
        struct T(#[serde(serialize_with = "serialize_extended")] f64);
        let j = |x| serde_json::to_string(&T(x)).unwrap();
        assert_eq!(j(1.5), "1.5");
        assert_eq!(j(f64::INFINITY), r#""inf""#);
        assert_eq!(j(f64::NEG_INFINITY), r#""-inf""#);
        assert_eq!(j(f64::NAN), "null");
    }
}
