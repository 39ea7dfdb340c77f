//! The one JSON shape of a complex number: `{"re": …, "im": …}`.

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
}
