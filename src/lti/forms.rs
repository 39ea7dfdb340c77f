//! Plants from the forms a control engineer types: coefficient vectors, zeros–poles–gain and
//! state space `(A, B, C, D)`, with the delay given separately — the `tf`, `zpk` and `ss`
//! habits of MATLAB and python-control.
//!
//! - [`Plant::from_coeffs`]: `N(s)/D(s)` from coefficients, **highest power first**.
//! - [`Plant::from_zpk`]: `K·Π(s − z_i)/Π(s − p_j)`; complex values in conjugate pairs.
//! - [`Plant::from_state_space`]: `C(sI − A)⁻¹B` with `D = 0` (a nonzero feedthrough with a
//!   delay is a neutral equation, rejected as not strictly proper). The transfer function is
//!   **not** reduced: `D(s) = det(sI − A)` keeps uncontrollable and unobservable modes, which
//!   stay in the characteristic equation `det(sI − A + k BC e^(−τs)) = D(s) + k N(s)e^(−τs)` of
//!   the loop — an unstable hidden mode makes the loop unstabilisable, as it should.
//!
//! The text parsers ([`parse_real_list`], [`parse_complex_list`], [`parse_matrix`],
//! [`parse_zpk`], [`state_space_from_toml_str`]) read the command line's syntax: lists
//! separated by commas, matrix rows by semicolons, complex numbers as `-1+2j` (or `i`).
//!
//! ## References
//! - T. Kailath, *Linear Systems*, Prentice-Hall, 1980, §2.1 (transfer function of a
//!   realisation, hidden modes).
//! - The MathWorks, *Control System Toolbox*: `tf`, `zpk`, `ss` (the conventions followed).

use crate::error::Param;
use crate::error::{Error, Result};
use crate::lti::Plant;
use crate::lti::ss::StateSpace;
use crate::poly::Poly;
use faer::Mat;
use num_complex::Complex64;

impl Plant {
    /// `N(s)/D(s)·e^(−τs)` from coefficient vectors, **highest power first** (as numpy,
    /// MATLAB and python-control): `from_coeffs(&[1.0, 2.0], &[1.0, 3.0, 2.0], 0.1)` is
    /// `(s + 2)/(s² + 3s + 2)·e^(−0.1s)`. Leading zeros are ignored.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for an empty or all-zero denominator, non-finite
    /// coefficients or a bad delay; [`Error::NotStrictlyProper`] when `deg N ≥ deg D`.
    ///
    /// # Example
    /// ```
    /// use delaystab::lti::{Plant, parse_plant};
    /// let p = Plant::from_coeffs(&[1.0, 2.0], &[1.0, 3.0, 2.0], 0.1)?;
    /// assert_eq!(p, parse_plant("(s+2)/((s+1)*(s+2))*exp(-0.1*s)")?);
    /// # Ok::<(), delaystab::Error>(())
    /// ```
    pub fn from_coeffs(num: &[f64], den: &[f64], delay: f64) -> Result<Plant> {
        if den.is_empty() {
            return Err(Error::invalid(
                Param::DenCoefficients,
                "needs at least one coefficient",
            ));
        }
        for (name, v) in [("num", num), ("den", den)] {
            if let Some(i) = v.iter().position(|c| !c.is_finite()) {
                return Err(Error::invalid_input(
                    name,
                    format!("coefficient {} is not a finite number", i + 1),
                ));
            }
        }
        if den.iter().all(|&c| c == 0.0) {
            return Err(Error::invalid(Param::DenCoefficients, "must not be zero"));
        }
        Plant::new(
            Poly::from_descending(num),
            Poly::from_descending(den),
            delay,
        )
    }

    /// `K·Π(s − z_i)/Π(s − p_j)·e^(−τs)` (MATLAB's `zpk`). Complex zeros and poles must come
    /// in conjugate pairs (matched to a relative `1e-9`; each pair is then made exactly
    /// conjugate), repeated values are listed as often as they occur.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a zero or non-finite gain, non-finite values, or a
    /// complex value without its conjugate; [`Error::NotStrictlyProper`] unless there are
    /// more poles than zeros.
    ///
    /// # Example
    /// ```
    /// use delaystab::lti::{Plant, parse_plant};
    /// use num_complex::Complex64 as C;
    /// let p = Plant::from_zpk(&[], &[C::new(1.0, 0.0), C::new(-2.0, 1.0), C::new(-2.0, -1.0)], 3.0, 0.2)?;
    /// assert_eq!(p.order(), 3);
    /// assert!((p.num().coeff(0) - 3.0).abs() < 1e-15 && (p.den().coeff(0) + 5.0).abs() < 1e-14);
    /// # Ok::<(), delaystab::Error>(())
    /// ```
    pub fn from_zpk(
        zeros: &[Complex64],
        poles: &[Complex64],
        gain: f64,
        delay: f64,
    ) -> Result<Plant> {
        if !gain.is_finite() || gain == 0.0 {
            return Err(Error::invalid(
                Param::ZpkGain,
                format!("must be a finite nonzero number, got {gain}"),
            ));
        }
        let z = conjugate_closed(Param::Zeros, zeros)?;
        let p = conjugate_closed(Param::Poles, poles)?;
        Plant::new(
            Poly::from_roots(&z).scale(gain),
            Poly::from_roots(&p),
            delay,
        )
    }

    /// `C(sI − A)⁻¹B·e^(−τs)` from a state-space model, `a` given by rows. The denominator is
    /// `det(sI − A)`, not reduced (module docs).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for an empty or non-square `A`, `B`/`C` lengths that do not
    /// match it, or non-finite entries; [`Error::NotStrictlyProper`] for `d ≠ 0`.
    ///
    /// # Example
    /// ```
    /// use delaystab::lti::Plant;
    /// // x' = [[0, 1], [2, -1]] x + [0, 1]ᵀ u, y = [1, 0] x: 1/(s² + s − 2).
    /// let p = Plant::from_state_space(&[vec![0.0, 1.0], vec![2.0, -1.0]], &[0.0, 1.0], &[1.0, 0.0], 0.0, 0.3)?;
    /// assert_eq!(p.den().coeffs(), &[-2.0, 1.0, 1.0]);
    /// assert!((p.num().coeff(0) - 1.0).abs() < 1e-14 && p.num().degree() == 0);
    /// # Ok::<(), delaystab::Error>(())
    /// ```
    pub fn from_state_space(
        a: &[Vec<f64>],
        b: &[f64],
        c: &[f64],
        d: f64,
        delay: f64,
    ) -> Result<Plant> {
        let n = a.len();
        if n == 0 {
            return Err(Error::invalid(
                Param::StateMatrix,
                "must have at least one row",
            ));
        }
        if let Some((i, r)) = a.iter().enumerate().find(|(_, r)| r.len() != n) {
            return Err(Error::invalid(
                Param::StateMatrix,
                format!(
                    "must be square: {n} rows but row {} has {} entries",
                    i + 1,
                    r.len()
                ),
            ));
        }
        if b.len() != n {
            return Err(Error::invalid(
                Param::InputMatrix,
                format!("has {} entries, A is {n}×{n}", b.len()),
            ));
        }
        if c.len() != n {
            return Err(Error::invalid(
                Param::OutputMatrix,
                format!("has {} entries, A is {n}×{n}", c.len()),
            ));
        }
        if !d.is_finite() {
            return Err(Error::invalid(
                Param::Feedthrough,
                format!("must be finite, got {d}"),
            ));
        }
        if d != 0.0 {
            return Err(Error::NotStrictlyProper {
                num_degree: n,
                den_degree: n,
            });
        }
        let m = Mat::<f64>::from_fn(n, n, |i, j| a[i][j]);
        let ss = StateSpace::new(m, b.to_vec(), c.to_vec(), 0.0)?;
        ss.to_plant(delay)
    }
}

/// The values with every complex one paired to its conjugate (made exact); errors name `what`.
fn conjugate_closed(what: Param, v: &[Complex64]) -> Result<Vec<Complex64>> {
    if v.iter().any(|c| !(c.re.is_finite() && c.im.is_finite())) {
        return Err(Error::invalid(what, "values must be finite"));
    }
    let mut out = Vec::with_capacity(v.len());
    let mut used = vec![false; v.len()];
    for i in 0..v.len() {
        if used[i] {
            continue;
        }
        used[i] = true;
        let c = v[i];
        if c.im == 0.0 {
            out.push(c);
            continue;
        }
        let tol = 1e-9 * (1.0 + c.norm());
        let partner = (0..v.len())
            .find(|&j| !used[j] && (v[j].re - c.re).abs() <= tol && (v[j].im + c.im).abs() <= tol);
        match partner {
            Some(j) => {
                used[j] = true;
                let re = 0.5 * (c.re + v[j].re);
                let im = 0.5 * (c.im.abs() + v[j].im.abs());
                out.push(Complex64::new(re, im));
                out.push(Complex64::new(re, -im));
            }
            None => {
                return Err(Error::invalid(
                    what,
                    format!(
                        "{} has no conjugate {}: complex values must come in conjugate pairs",
                        fmt_complex(c),
                        fmt_complex(c.conj())
                    ),
                ));
            }
        }
    }
    Ok(out)
}

fn fmt_complex(c: Complex64) -> String {
    if c.im < 0.0 {
        format!("{}-{}j", c.re, -c.im)
    } else {
        format!("{}+{}j", c.re, c.im)
    }
}

/// `"1, -2.5, 3e-2"` → `[1, −2.5, 0.03]`; an empty string is the empty list. `name` is the
/// flag or key named in errors.
///
/// # Errors
/// [`Error::InvalidParameter`] naming the entry that is not a finite number.
///
/// # Example
/// ```
/// use delaystab::lti::forms::parse_real_list;
/// assert_eq!(parse_real_list("--num", "1, 2.5,-3")?, vec![1.0, 2.5, -3.0]);
/// # Ok::<(), delaystab::Error>(())
/// ```
pub fn parse_real_list(name: &str, text: &str) -> Result<Vec<f64>> {
    if text.trim().is_empty() {
        return Ok(vec![]);
    }
    text.split(',')
        .enumerate()
        .map(|(i, item)| {
            let t = item.trim();
            t.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    Error::invalid_input(
                        name,
                        format!("entry {} ({t:?}) is not a finite number", i + 1),
                    )
                })
        })
        .collect()
}

/// One complex number: `2`, `-1.5`, `-1+2j`, `3-0.5i`, `2j`, `-j`, `1e-3+2e1j`.
///
/// # Errors
/// [`Error::InvalidParameter`] naming `name` when the text is not a finite complex number.
pub fn parse_complex(name: &str, text: &str) -> Result<Complex64> {
    let t: String = text.chars().filter(|c| !c.is_whitespace()).collect();
    let bad = || {
        Error::invalid_input(
            name,
            format!("{text:?} is not a number or RE±IMj (e.g. -1+2j)"),
        )
    };
    let num = |s: &str| -> Result<f64> { s.parse::<f64>().map_err(|_| bad()) };
    let z = if let Some(body) = t.strip_suffix(['j', 'i']) {
        // The sign that separates the real and imaginary parts (not an exponent's sign).
        let split = body
            .char_indices()
            .skip(1)
            .filter(|&(k, c)| (c == '+' || c == '-') && !body[..k].ends_with(['e', 'E']))
            .map(|(k, _)| k)
            .last();
        let imag = |s: &str| -> Result<f64> {
            match s {
                "" | "+" => Ok(1.0),
                "-" => Ok(-1.0),
                s => num(s),
            }
        };
        match split {
            Some(k) => Complex64::new(num(&body[..k])?, imag(&body[k..])?),
            None => Complex64::new(0.0, imag(body)?),
        }
    } else {
        Complex64::new(num(&t)?, 0.0)
    };
    if !(z.re.is_finite() && z.im.is_finite()) {
        return Err(bad());
    }
    Ok(z)
}

/// `"-1+2j, -1-2j, -3"` → three complex numbers; an empty string is the empty list.
///
/// # Errors
/// [`Error::InvalidParameter`] naming `name` and the entry that does not parse.
///
/// # Example
/// ```
/// use delaystab::lti::forms::parse_complex_list;
/// let v = parse_complex_list("--zpk-poles", "-1+2j,-1-2j,-3")?;
/// assert_eq!((v[0].re, v[0].im, v[2].re), (-1.0, 2.0, -3.0));
/// # Ok::<(), delaystab::Error>(())
/// ```
pub fn parse_complex_list(name: &str, text: &str) -> Result<Vec<Complex64>> {
    if text.trim().is_empty() {
        return Ok(vec![]);
    }
    text.split(',')
        .enumerate()
        .map(|(i, item)| {
            parse_complex(name, item).map_err(|_| {
                Error::invalid_input(
                    name,
                    format!(
                        "entry {} ({:?}) is not a number or RE±IMj (e.g. -1+2j)",
                        i + 1,
                        item.trim()
                    ),
                )
            })
        })
        .collect()
}

/// A matrix by rows: `"0, 1; -2, -3"` → `[[0, 1], [−2, −3]]` (rows separated by `;`).
///
/// # Errors
/// [`Error::InvalidParameter`] naming `name` for an entry that is not a finite number (row
/// lengths are checked by the constructor that uses the matrix).
pub fn parse_matrix(name: &str, text: &str) -> Result<Vec<Vec<f64>>> {
    text.split(';')
        .enumerate()
        .map(|(i, row)| parse_real_list(&format!("{name} (row {})", i + 1), row))
        .collect()
}

/// A vector written as one row (`"0, 1"`) or one column (`"0; 1"`).
///
/// # Errors
/// As [`parse_matrix`], plus a matrix with several rows *and* columns is rejected.
pub fn parse_vector(name: &str, text: &str) -> Result<Vec<f64>> {
    let m = parse_matrix(name, text)?;
    if m.len() == 1 {
        return Ok(m.into_iter().next().unwrap_or_default());
    }
    if m.iter().all(|r| r.len() == 1) {
        return Ok(m.into_iter().map(|r| r[0]).collect());
    }
    Err(Error::invalid_input(
        name,
        "must be a vector: one row (a, b, c) or one column (a; b; c)",
    ))
}

/// `"ZEROS;POLES;GAIN"`, e.g. `";-1+2j,-1-2j,0.5;3"` (no zeros) → `(zeros, poles, gain)`.
///
/// # Errors
/// [`Error::InvalidParameter`] naming `name` unless there are exactly three `;`-separated
/// fields with valid lists and a number.
pub fn parse_zpk(name: &str, text: &str) -> Result<(Vec<Complex64>, Vec<Complex64>, f64)> {
    let parts: Vec<&str> = text.split(';').collect();
    if parts.len() != 3 {
        return Err(Error::invalid_input(
            name,
            format!(
                "expected \"ZEROS;POLES;GAIN\" (three fields separated by ';'), got {} field(s)",
                parts.len()
            ),
        ));
    }
    let zeros = parse_complex_list(&format!("{name} zeros"), parts[0])?;
    let poles = parse_complex_list(&format!("{name} poles"), parts[1])?;
    let g = parts[2].trim();
    let gain = g
        .parse::<f64>()
        .ok()
        .filter(|x| x.is_finite())
        .ok_or_else(|| {
            Error::invalid_input(format!("{name} gain"), format!("{g:?} is not a number"))
        })?;
    Ok((zeros, poles, gain))
}

/// A state-space plant from TOML:
///
/// ```toml
/// a = [[0.0, 1.0], [2.0, -1.0]]   # by rows
/// b = [0.0, 1.0]
/// c = [1.0, 0.0]
/// d = 0.0                        # optional, must be 0
/// delay = 0.3                    # optional, default 0
/// ```
///
/// `delay_override` (the command line's `--delay`) replaces the file's delay when given.
///
/// # Errors
/// [`Error::Scenario`] naming the key for malformed TOML, missing or unknown keys; the errors
/// of [`Plant::from_state_space`].
///
/// # Example
/// ```
/// use delaystab::lti::forms::state_space_from_toml_str;
/// let p = state_space_from_toml_str("a = [[-1.0]]\nb = [1.0]\nc = [2.0]\ndelay = 0.5", None)?;
/// assert_eq!((p.den().coeffs(), p.num().coeffs(), p.delay()), (&[1.0, 1.0][..], &[2.0][..], 0.5));
/// # Ok::<(), delaystab::Error>(())
/// ```
pub fn state_space_from_toml_str(text: &str, delay_override: Option<f64>) -> Result<Plant> {
    #[derive(serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct SsFile {
        a: Vec<Vec<f64>>,
        b: Vec<f64>,
        c: Vec<f64>,
        #[serde(default)]
        d: f64,
        #[serde(default)]
        delay: f64,
    }
    let f: SsFile = toml::from_str(text).map_err(|e| {
        Error::scenario(
            "state space",
            e.message().to_string()
                + &e.span()
                    .map(|s| format!(" (at byte {})", s.start))
                    .unwrap_or_default(),
        )
    })?;
    Plant::from_state_space(&f.a, &f.b, &f.c, f.d, delay_override.unwrap_or(f.delay))
}
