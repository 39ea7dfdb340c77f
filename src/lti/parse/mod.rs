//! The plant expression parser: `G(s)·e^(−τs)` written as on paper or in MATLAB.
//!
//! [`parse_plant`] reads an expression such as
//! `0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)` (the paper's CSTR plant, Section 4)
//! into a [`Plant`]: the rational part is expanded with [`Poly`](crate::poly::Poly) arithmetic
//! into `N(s)/D(s)`, and one delay factor `exp(−T·s)` gives τ = T. [`parse_first_order`] and
//! [`parse_third_order`] read the command line's parametric forms `ALPHA,A,TAU` (eq. 5) and
//! `ALPHA,A,ZETA,WN,TAU` (eq. 4 with the sign of eq. 9).
//!
//! ## Grammar (EBNF)
//!
//! ```text
//! plant     = expr , END ;
//! expr      = term , { ( "+" | "-" ) , term } ;
//! term      = product , { ( "*" | "/" ) , product | delay-product } ;
//! product   = signed , { power } ;            (* juxtaposition = implicit "*"          *)
//! delay-product = delay , [ "^" , exponent ] , { power } ;  (* juxtaposed: acts as "*" *)
//! signed    = ( "+" | "-" ) , signed | power ;
//! power     = primary , [ "^" , exponent ] ;  (* one "^" only: s^2^3 is rejected       *)
//! exponent  = { "+" | "-" } , ( number | open , expr , close ) ;  (* a constant integer *)
//! primary   = number | "s" | open , expr , close | delay ;
//! delay     = "exp" , open , expr , close | "e" , "^" , open , expr , close ;
//! open      = "(" | "[" | "{" ;   close = the matching ")" | "]" | "}" ;
//! number    = ( digits , [ "." , [ digits ] ] | "." , digits ) ,
//!             [ ( "e" | "E" ) , [ "+" | "-" ] , digits ] ;
//! ```
//!
//! In `product`, a juxtaposed `power` must not start with a number (`s 2`, `(s+1)2` and
//! `1.2.3` are errors: a missing operator), nor with a delay (see below). Aliases: `**` is
//! `^`; superscripts are powers (`s²` is `s^2`, `s⁻¹` is `s^-1`); `−` (U+2212) is `-`;
//! `·` (U+00B7), `⋅` (U+22C5) and `×` are `*`. Any Unicode white
//! space separates tokens. Identifiers are `s`, `exp` and `e`; everything else is an error.
//!
//! ## Meaning
//!
//! - **Precedence**, loosest first: `+ -`; `* /` (left to right); juxtaposition; unary sign;
//!   `^`. So implicit multiplication binds *tighter* than `/`, as on paper: `1/s(s+1)` is
//!   `1/(s(s+1))`, `1/2s` is `1/(2s)`, and `-s^2` is `-(s^2)`.
//! - **The delay factor** `exp(arg)` or `e^(arg)`: `arg` must evaluate to `−T·s` with a
//!   constant `T ≥ 0` (`exp(-(0.2+0.05)*s)`, `exp(-s/4)`, `e^(-0.25s)` are all τ = 0.25).
//!   It may stand anywhere in the top-level product, including a numerator product or at
//!   the front. A juxtaposed delay multiplies the whole quotient before it, as `*` would:
//!   `1/(s+1) e^(-s)` is `e^(-s)/(s+1)` (a delay can never sit in a denominator, so this is
//!   the only meaningful reading). Several delay factors in one product are merged into one
//!   (`exp(-a s)·exp(-b s) = exp(-(a+b) s)`), and `exp(-T s)^n` is `exp(-nT s)` for `n ≥ 0`.
//! - `^` takes a constant integer exponent (`s^2`, `s^-1` = `1/s`, `(s+1)^(1+1)`, `s^2.0`).
//! - Sums of fractions are brought to a common denominator (the product of the two
//!   denominators, or the shared one when they are identical). **No cancellation** is done:
//!   `s/(s(s+1))` keeps its pole at 0, because a cancelled unstable pole is a hidden mode the
//!   stability analysis must see. So `s^2/(s(s+1))` is rejected as not strictly proper.
//! - The result goes to [`Plant::new`], which normalises `D` to be monic and rejects
//!   `deg N ≥ deg D` with [`Error::NotStrictlyProper`].
//!
//! ## Rejected (all [`Error::Parse`] with a 0-based **character** position)
//!
//! Empty input; unknown identifiers (`x`, `τ`, `S`, `tau`); `nan`/`inf` literals and numbers
//! out of range (`1e400`); unbalanced or mismatched brackets; trailing input; a missing
//! operator before a number; non-integer or non-constant powers and chained powers; a delay
//! inside a sum, in a denominator or raised to a negative power (pointing at the `exp`/`e`);
//! a delay argument that is not `−T·s` or is a time advance `exp(+T s)` (pointing at the
//! argument); division by the zero polynomial (pointing at the divisor); the zero transfer
//! function; degrees above [`MAX_DEGREE`]; nesting deeper than [`MAX_DEPTH`]; coefficients that
//! overflow to infinity.
//!
//! `Plant`'s `Display` form `(N)/(D)*exp(-T*s)` is read back to the same `N`, `D` and τ:
//! Rust prints each `f64` with the shortest digits that round-trip, and the parser's
//! arithmetic on that form (monomials with disjoint powers, multiplication by 1) is exact.
//! Only [`Plant::new`]'s re-normalisation can move coefficients by an ulp, when the stored
//! leading coefficient `l·(1/l)` is not exactly 1 (tested to 1e-12 relative).
//!
//! ## References
//! - L. A. Márquez-Martínez et al., *Stabilization of third-order systems with possible complex
//!   conjugate poles and time delay*, Section 4 (the CSTR plant used in the examples).
//! - ISO/IEC 14977:1996, *Extended BNF* (the grammar notation above).

mod lexer;
mod parser;
mod value;

use crate::error::{Error, Param, Result};
use crate::lti::Plant;

use lexer::{Tok, lex};
use parser::Parser;

/// Largest polynomial degree the parser builds (a guard against `(s+1)^200^…`-style blow-up).
pub const MAX_DEGREE: usize = 200;

/// Deepest nesting of brackets and unary signs the parser follows (a guard for the stack).
pub const MAX_DEPTH: usize = 64;

/// Largest |n| accepted in `x^n` when `x` is a constant (polynomials are bounded by
/// [`MAX_DEGREE`]).
const MAX_CONST_EXPONENT: f64 = 10_000.0;

/// Parses a plant expression into a [`Plant`]; see the [module docs](self) for the grammar.
///
/// # Errors
/// [`Error::Parse`] with the 0-based character position and what was expected;
/// [`Error::NotStrictlyProper`] (from [`Plant::new`]) when `deg N ≥ deg D`.
///
/// # Example
/// ```
/// use delaystab::lti::parse_plant;
/// let p = parse_plant("0.0646/(s-1.1772)(s^2+10.51s+29.26) e^(-0.25s)").unwrap();
/// assert_eq!(p.den().coeffs().len(), 4); // cubic, monic
/// assert_eq!(p.delay(), 0.25);
/// let e = parse_plant("1/(s+1)*exp(0.5*s)").unwrap_err();
/// assert!(matches!(e, delaystab::Error::Parse { position: 12, .. }));
/// ```
pub fn parse_plant(input: &str) -> Result<Plant> {
    let v = parse_expression(input)?;
    let plant = Plant::new(v.num, v.den, v.delay.map_or(0.0, |d| d.tau))?;
    Ok(plant.with_factored(v.fac))
}

/// Parses a controller's transfer function `C(s) = N_c(s)/D_c(s)` (the same grammar, no
/// delay factor, `deg N_c ≤ deg D_c + 1` so that a PD or lead term is accepted; whether the
/// loop `C·G` is strictly proper is checked where it is built,
/// [`crate::lti::Plant::series`]). Returns `(N_c, D_c)`, `D_c` monic, nothing cancelled.
///
/// # Errors
/// [`Error::Parse`] as [`parse_plant`], and for a delay factor (pointing at it) or a degree
/// of `N_c` above `deg D_c + 1`.
///
/// # Example
/// ```
/// use delaystab::lti::parse::parse_controller;
/// let (n, d) = parse_controller("2*(s+1)/(0.1*s+1)").unwrap();
/// assert_eq!((n.coeffs(), d.coeffs()), (&[20.0, 20.0][..], &[10.0, 1.0][..]));
/// assert!(parse_controller("exp(-s)/(s+1)").is_err());
/// ```
pub fn parse_controller(input: &str) -> Result<(crate::poly::Poly, crate::poly::Poly)> {
    let v = parse_expression(input)?;
    if let Some(d) = v.delay {
        return Err(perr(
            d.pos,
            "a controller has no delay factor (the loop's delay is the plant's)",
        ));
    }
    if v.num.degree() > v.den.degree() + 1 {
        return Err(perr(
            0,
            format!(
                "C(s) has numerator degree {} over denominator degree {}: at most one more",
                v.num.degree(),
                v.den.degree()
            ),
        ));
    }
    let lead = v.den.leading();
    Ok((v.num.scale(1.0 / lead), v.den.scale(1.0 / lead)))
}

/// The expression's value: `N/D` expanded, its delay and factors.
fn parse_expression(input: &str) -> Result<value::Value> {
    let toks = lex(input)?;
    if toks.len() == 1 {
        return Err(perr(
            0,
            "empty input: expected a transfer function such as 1/(s+1)*exp(-0.5*s)",
        ));
    }
    let mut p = Parser {
        toks,
        i: 0,
        depth: 0,
    };
    let v = p.expr()?;
    let t = p.peek();
    match &t.kind {
        Tok::End => {}
        Tok::Close(c) => {
            return Err(perr(
                t.pos,
                format!("unmatched '{c}': no bracket is open here"),
            ));
        }
        _ => {
            return Err(perr(
                t.pos,
                format!("unexpected '{}' after a complete expression", t.text),
            ));
        }
    }
    if v.num.is_zero() {
        return Err(perr(0, "the transfer function is identically zero"));
    }
    if v.num
        .coeffs()
        .iter()
        .chain(v.den.coeffs())
        .any(|c| !c.is_finite())
    {
        return Err(perr(
            0,
            "coefficients overflow: the expanded N(s)/D(s) has non-finite coefficients",
        ));
    }
    Ok(v)
}

/// Parses the command line's first-order form `"ALPHA,A,TAU"`: `α/(s − a)·e^(−τs)`, eq. (5).
///
/// # Errors
/// [`Error::Parse`] (position of the offending field) for a wrong field count or a field that
/// is not a number; [`Error::InvalidParameter`] naming the field (`"ALPHA"`, `"A"`, `"TAU"`)
/// for non-finite values, α = 0 or τ < 0.
///
/// # Example
/// ```
/// use delaystab::lti::parse::parse_first_order;
/// let p = parse_first_order("2, 1.5, 0.1").unwrap();
/// assert_eq!((p.num().coeffs(), p.den().coeffs(), p.delay()), (&[2.0][..], &[-1.5, 1.0][..], 0.1));
/// ```
pub fn parse_first_order(spec: &str) -> Result<Plant> {
    let f = parse_fields(spec, &["ALPHA", "A", "TAU"])?;
    Plant::first_order(f[0], f[1], f[2]).map_err(rename_fields)
}

/// Parses the command line's third-order form `"ALPHA,A,ZETA,WN,TAU"`:
/// `α/((s − a)(s² + 2ζω_n s + ω_n²))·e^(−τs)`, eq. (4) with the sign of eq. (9) (ERRATA 1).
///
/// # Errors
/// As [`parse_first_order`]; field names `"ALPHA"`, `"A"`, `"ZETA"`, `"WN"` (must be > 0),
/// `"TAU"`.
///
/// # Example
/// ```
/// use delaystab::lti::parse::parse_third_order;
/// let p = parse_third_order("0.0646,1.1772,0.97,5.4,0.25").unwrap();
/// assert_eq!(p.order(), 3);
/// let e = parse_third_order("1,1,0.5,0,0.1").unwrap_err();
/// assert!(matches!(e, delaystab::Error::InvalidInput { ref name, .. } if name == "WN"));
/// ```
pub fn parse_third_order(spec: &str) -> Result<Plant> {
    let f = parse_fields(spec, &["ALPHA", "A", "ZETA", "WN", "TAU"])?;
    Plant::third_order(f[0], f[1], f[2], f[3], f[4]).map_err(rename_fields)
}

fn perr(position: usize, message: impl Into<String>) -> Error {
    Error::Parse {
        position,
        message: message.into(),
    }
}

// ---------------------------------------------------------------- parametric forms

/// Splits `spec` at commas into exactly `names.len()` finite numbers.
fn parse_fields(spec: &str, names: &[&str]) -> Result<Vec<f64>> {
    let chars: Vec<char> = spec.chars().collect();
    // (start char index, text) of each field.
    let mut fields: Vec<(usize, String)> = vec![(0, String::new())];
    let mut commas = Vec::new();
    for (i, &c) in chars.iter().enumerate() {
        if c == ',' {
            commas.push(i);
            fields.push((i + 1, String::new()));
        } else if let Some(f) = fields.last_mut() {
            f.1.push(if c == '\u{2212}' { '-' } else { c });
        }
    }
    let form = names.join(",");
    if fields.len() != names.len() {
        let pos = if fields.len() > names.len() {
            commas[names.len() - 1]
        } else {
            chars.len()
        };
        return Err(perr(
            pos,
            format!(
                "expected {} comma-separated numbers {form}, found {}",
                names.len(),
                fields.len()
            ),
        ));
    }
    let mut out = Vec::with_capacity(names.len());
    for ((start, text), name) in fields.iter().zip(names) {
        let lead = text.chars().take_while(|c| c.is_whitespace()).count();
        let t = text.trim();
        if t.is_empty() {
            return Err(perr(
                start + lead,
                format!("missing value for {name} in {form}"),
            ));
        }
        let x: f64 = t.parse().map_err(|_| {
            perr(
                start + lead,
                format!("{name}: expected a number, found '{t}'"),
            )
        })?;
        if !x.is_finite() {
            return Err(Error::invalid_input(
                *name,
                format!("must be a finite number, got '{t}'"),
            ));
        }
        out.push(x);
    }
    Ok(out)
}

/// Maps [`Plant`] constructor parameter names to the command line's field names.
fn rename_fields(e: Error) -> Error {
    e.renamed(|p| match p {
        Param::Alpha => Some("ALPHA"),
        Param::PoleA => Some("A"),
        Param::Zeta => Some("ZETA"),
        Param::Wn => Some("WN"),
        Param::Delay | Param::Tau => Some("TAU"),
        _ => None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pos(input: &str) -> usize {
        match parse_plant(input) {
            Err(Error::Parse { position, .. }) => position,
            other => panic!("{input}: expected a parse error, got {other:?}"),
        }
    }

    #[test]
    fn lexes_scientific_notation_and_e() {
        let k: Vec<Tok> = lex("2e-3 2e^(1) 2.5E+2 .5 5.")
            .unwrap()
            .into_iter()
            .map(|t| t.kind)
            .collect();
        assert_eq!(k[0], Tok::Num(2e-3));
        assert_eq!(k[1], Tok::Num(2.0));
        assert_eq!(k[2], Tok::Ident("e".into()));
        assert_eq!(k[7], Tok::Num(250.0));
        assert_eq!(k[8], Tok::Num(0.5));
        assert_eq!(k[9], Tok::Num(5.0));
    }

    #[test]
    fn positions_are_characters_not_bytes() {
        // 'τ' is two bytes in UTF-8; the error must point at character 6.
        assert_eq!(pos("1/(s+1)τ"), 7);
        assert_eq!(pos("−1/(s+τ)"), 6);
    }

    /// Source: closed form — (s+1)² = s² + 2s + 1.
    #[test]
    fn power_expands() {
        let p = parse_plant("1/(s+1)^2").unwrap();
        assert_eq!(p.den().coeffs(), &[1.0, 2.0, 1.0]);
    }

    #[test]
    fn depth_and_degree_limits() {
        let deep = format!("{}s{}", "(".repeat(10_000), ")".repeat(10_000));
        assert!(pos(&deep) > 0);
        assert!(pos(&"-".repeat(10_000)) > 0);
        assert!(pos("1/((s+1)^100)^100") > 0);
        assert!(pos("1/(s+1)^1000000000000") > 0);
    }

    /// The deepest accepted nesting fits in a quarter of a test thread's 2 MiB stack, even in
    /// a debug build.
    #[test]
    fn max_depth_fits_a_small_stack() {
        let n = MAX_DEPTH / 2 - 1; // each "-(" level costs two depth units
        let input = format!("1/({}s+1{})", "-(".repeat(n), ")".repeat(n));
        let h = std::thread::Builder::new()
            .stack_size(512 * 1024)
            .spawn(move || parse_plant(&input).map(|p| p.order()))
            .unwrap();
        assert_eq!(h.join().unwrap(), Ok(1));
    }
}
