//! The plant expression parser: `G(s)·e^(−τs)` written as on paper or in MATLAB.
//!
//! [`parse_plant`] reads an expression such as
//! `0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)` (the paper's CSTR plant, Section 4)
//! into a [`Plant`]: the rational part is expanded with [`Poly`] arithmetic into `N(s)/D(s)`,
//! and one delay factor `exp(−T·s)` gives τ = T. [`parse_first_order`] and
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

use crate::error::{Error, Result};
use crate::lti::Plant;
use crate::poly::Poly;
use crate::poly::factored::Factored;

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
    let plant = Plant::new(v.num, v.den, v.delay.map_or(0.0, |d| d.tau))?;
    Ok(plant.with_factored(v.fac))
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
/// assert!(matches!(e, delaystab::Error::InvalidParameter { ref name, .. } if name == "WN"));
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
            return Err(Error::invalid(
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
    match e {
        Error::InvalidParameter { name, reason } => {
            let field = match name.as_str() {
                "alpha" => "ALPHA",
                "a" => "A",
                "zeta" => "ZETA",
                "wn" => "WN",
                "delay" | "tau" => "TAU",
                other => other,
            };
            Error::InvalidParameter {
                name: field.to_string(),
                reason,
            }
        }
        other => other,
    }
}

// ---------------------------------------------------------------- lexer

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Num(f64),
    Ident(String),
    Plus,
    Minus,
    Star,
    Slash,
    Caret,
    Open(char),
    Close(char),
    End,
}

#[derive(Debug, Clone)]
struct Token {
    kind: Tok,
    /// 0-based character position.
    pos: usize,
    /// Source text (for messages).
    text: String,
}

fn closing(open: char) -> char {
    match open {
        '[' => ']',
        '{' => '}',
        _ => ')',
    }
}

/// The ASCII digit or minus a superscript character stands for.
fn superscript(c: char) -> Option<char> {
    match c {
        '⁰' => Some('0'),
        '¹' => Some('1'),
        '²' => Some('2'),
        '³' => Some('3'),
        '⁴'..='⁹' => char::from_digit(c as u32 - '⁰' as u32, 10),
        '⁻' => Some('-'),
        _ => None,
    }
}

fn lex(input: &str) -> Result<Vec<Token>> {
    let c: Vec<char> = input.chars().collect();
    let mut toks = Vec::new();
    let mut i = 0;
    while i < c.len() {
        let ch = c[i];
        let start = i;
        let simple = match ch {
            '+' => Some(Tok::Plus),
            '-' | '\u{2212}' => Some(Tok::Minus),
            '*' if c.get(i + 1) == Some(&'*') => {
                i += 1;
                Some(Tok::Caret)
            }
            '*' | '\u{b7}' | '\u{22c5}' | '\u{d7}' => Some(Tok::Star),
            '/' => Some(Tok::Slash),
            '^' => Some(Tok::Caret),
            '(' | '[' | '{' => Some(Tok::Open(ch)),
            ')' | ']' | '}' => Some(Tok::Close(ch)),
            _ => None,
        };
        if let Some(kind) = simple {
            i += 1;
            toks.push(Token {
                kind,
                pos: start,
                text: c[start..i].iter().collect(),
            });
            continue;
        }
        if ch.is_whitespace() {
            i += 1;
        } else if ch.is_ascii_digit()
            || (ch == '.' && c.get(i + 1).is_some_and(|d| d.is_ascii_digit()))
        {
            while i < c.len() && c[i].is_ascii_digit() {
                i += 1;
            }
            if i < c.len() && c[i] == '.' {
                i += 1;
                while i < c.len() && c[i].is_ascii_digit() {
                    i += 1;
                }
            }
            // Exponent only when digits follow: `2e-3` is a number, `2e^(-s)` is 2·e^(−s).
            if i < c.len() && (c[i] == 'e' || c[i] == 'E') {
                let mut j = i + 1;
                if j < c.len() && (c[j] == '+' || c[j] == '-') {
                    j += 1;
                }
                if j < c.len() && c[j].is_ascii_digit() {
                    i = j;
                    while i < c.len() && c[i].is_ascii_digit() {
                        i += 1;
                    }
                }
            }
            let text: String = c[start..i].iter().collect();
            let x: f64 = text
                .parse()
                .map_err(|_| perr(start, format!("malformed number '{text}'")))?;
            if !x.is_finite() {
                return Err(perr(
                    start,
                    format!("number '{text}' is out of range (not a finite f64)"),
                ));
            }
            toks.push(Token {
                kind: Tok::Num(x),
                pos: start,
                text,
            });
        } else if ch.is_alphabetic() || ch == '_' {
            while i < c.len() && (c[i].is_alphabetic() || c[i].is_ascii_digit() || c[i] == '_') {
                i += 1;
            }
            let text: String = c[start..i].iter().collect();
            toks.push(Token {
                kind: Tok::Ident(text.clone()),
                pos: start,
                text,
            });
        } else if superscript(ch).is_some() {
            // `s²`, `s⁻¹`: a power written with superscripts is `^` and an integer.
            let mut text = String::new();
            while let Some(d) = c.get(i).and_then(|&x| superscript(x)) {
                text.push(d);
                i += 1;
            }
            let src: String = c[start..i].iter().collect();
            let n: f64 = text
                .parse()
                .map_err(|_| perr(start, format!("malformed superscript exponent '{src}'")))?;
            toks.push(Token {
                kind: Tok::Caret,
                pos: start,
                text: src.clone(),
            });
            toks.push(Token {
                kind: Tok::Num(n),
                pos: start,
                text: src,
            });
        } else {
            return Err(perr(start, format!("unexpected character '{ch}'")));
        }
    }
    toks.push(Token {
        kind: Tok::End,
        pos: c.len(),
        text: "end of input".into(),
    });
    Ok(toks)
}

// ---------------------------------------------------------------- values

/// The delay factor `e^(−τs)` and where it was written.
#[derive(Debug, Clone, Copy)]
struct Delay {
    tau: f64,
    pos: usize,
}

/// A rational function `num/den`, possibly times a delay factor, with the same function in
/// the factored form the user wrote (`fac`; a sum becomes one new factor).
#[derive(Debug, Clone)]
struct Value {
    num: Poly,
    den: Poly,
    delay: Option<Delay>,
    fac: Factored,
}

impl Value {
    fn constant(x: f64) -> Value {
        Value {
            num: Poly::constant(x),
            den: Poly::constant(1.0),
            delay: None,
            fac: Factored::constant(x),
        }
    }

    /// `Some(c)` when the value is a constant without delay.
    fn as_constant(&self) -> Option<f64> {
        (self.delay.is_none() && self.num.degree() == 0 && self.den.degree() == 0)
            .then(|| self.num.coeff(0) / self.den.coeff(0))
    }
}

fn poly_mul(a: &Poly, b: &Poly, pos: usize) -> Result<Poly> {
    if a.is_zero() || b.is_zero() {
        return Ok(Poly::zero());
    }
    if a.degree() + b.degree() > MAX_DEGREE {
        return Err(perr(
            pos,
            format!("polynomial degree would exceed the limit of {MAX_DEGREE}"),
        ));
    }
    Ok(a * b)
}

fn no_delay_in_sum(v: &Value) -> Result<()> {
    match v.delay {
        Some(d) => Err(perr(
            d.pos,
            "a delay factor cannot be part of a sum: exp(-T*s) must multiply the whole transfer function",
        )),
        None => Ok(()),
    }
}

/// `a + b` (or `a − b` when `minus`).
fn add(a: Value, b: Value, minus: bool, pos: usize) -> Result<Value> {
    no_delay_in_sum(&a)?;
    no_delay_in_sum(&b)?;
    let combine = |x: &Poly, y: &Poly| if minus { x - y } else { x + y };
    // The sum's numerator is a new factor; the denominators keep theirs.
    let with_den = |num: Poly, den: Poly, den_fac: Factored| {
        let fac = Factored::from_poly(&num)
            .mul(&den_fac)
            .mul(&Factored::constant(1.0 / den.leading()));
        Value {
            num,
            den,
            delay: None,
            fac,
        }
    };
    if a.den == b.den {
        let den_fac = a.fac.reciprocal_denominator();
        return Ok(with_den(combine(&a.num, &b.num), a.den, den_fac));
    }
    let num = combine(
        &poly_mul(&a.num, &b.den, pos)?,
        &poly_mul(&b.num, &a.den, pos)?,
    );
    let den_fac = a
        .fac
        .reciprocal_denominator()
        .mul(&b.fac.reciprocal_denominator());
    Ok(with_den(num, poly_mul(&a.den, &b.den, pos)?, den_fac))
}

fn merge_delays(a: Option<Delay>, b: Option<Delay>) -> Option<Delay> {
    match (a, b) {
        (Some(x), Some(y)) => Some(Delay {
            tau: x.tau + y.tau,
            pos: x.pos,
        }),
        (x, None) => x,
        (None, y) => y,
    }
}

fn mul(a: Value, b: Value, pos: usize) -> Result<Value> {
    Ok(Value {
        num: poly_mul(&a.num, &b.num, pos)?,
        den: poly_mul(&a.den, &b.den, pos)?,
        delay: merge_delays(a.delay, b.delay),
        fac: a.fac.mul(&b.fac),
    })
}

/// `a / b`; `pos` is where the divisor starts.
fn div(a: Value, b: Value, pos: usize) -> Result<Value> {
    if let Some(d) = b.delay {
        return Err(perr(
            d.pos,
            "a delay factor in a denominator would be a time advance e^(+Ts), not a delay; \
             move exp(-T*s) to the numerator",
        ));
    }
    if b.num.is_zero() {
        return Err(perr(
            pos,
            "division by zero: the divisor is the zero polynomial",
        ));
    }
    Ok(Value {
        num: poly_mul(&a.num, &b.den, pos)?,
        den: poly_mul(&a.den, &b.num, pos)?,
        delay: a.delay,
        fac: a.fac.div(&b.fac),
    })
}

/// `base^n`; `pos` is where the base starts, `exp_pos` where the exponent starts.
fn pow(base: Value, n: i64, pos: usize, exp_pos: usize) -> Result<Value> {
    if n == 0 {
        return Ok(Value::constant(1.0));
    }
    let base = if n < 0 {
        if let Some(d) = base.delay {
            return Err(perr(
                d.pos,
                "a delay factor raised to a negative power would be a time advance, not a delay",
            ));
        }
        if base.num.is_zero() {
            return Err(perr(
                pos,
                "division by zero: negative power of the zero polynomial",
            ));
        }
        Value {
            num: base.den,
            den: base.num,
            delay: None,
            fac: base.fac.powi(-1),
        }
    } else {
        base
    };
    let m = n.unsigned_abs();
    let tau = base.delay.map(|d| Delay {
        tau: d.tau * m as f64,
        pos: d.pos,
    });
    if base.num.degree() == 0 && base.den.degree() == 0 {
        let e = m as i32; // m ≤ MAX_CONST_EXPONENT
        return Ok(Value {
            num: Poly::constant(base.num.coeff(0).powi(e)),
            den: Poly::constant(base.den.coeff(0).powi(e)),
            delay: tau,
            fac: base.fac.powi(m as i64),
        });
    }
    let d = base.num.degree().max(base.den.degree()) as u64;
    if d.saturating_mul(m) > MAX_DEGREE as u64 {
        return Err(perr(
            exp_pos,
            format!("polynomial degree would exceed the limit of {MAX_DEGREE}"),
        ));
    }
    let (mut num, mut den) = (Poly::constant(1.0), Poly::constant(1.0));
    for _ in 0..m {
        num = poly_mul(&num, &base.num, exp_pos)?;
        den = poly_mul(&den, &base.den, exp_pos)?;
    }
    Ok(Value {
        num,
        den,
        delay: tau,
        fac: base.fac.powi(m as i64),
    })
}

/// Turns the argument of `exp` into a delay factor; `arg_pos` is where the argument starts,
/// `pos` where the `exp`/`e` is.
fn delay_factor(arg: Value, arg_pos: usize, pos: usize) -> Result<Value> {
    const SHAPE: &str = "the argument of exp must be -T*s with a constant T >= 0 (a pure delay)";
    if let Some(d) = arg.delay {
        return Err(perr(d.pos, format!("{SHAPE}; found a nested exp")));
    }
    if arg.den.degree() != 0 {
        return Err(perr(
            arg_pos,
            format!("{SHAPE}; found a rational function of s"),
        ));
    }
    if arg.num.degree() > 1 {
        return Err(perr(
            arg_pos,
            format!("{SHAPE}; found a polynomial of degree {}", arg.num.degree()),
        ));
    }
    let d0 = arg.den.coeff(0);
    let c0 = arg.num.coeff(0) / d0;
    if c0 != 0.0 {
        return Err(perr(
            arg_pos,
            format!("{SHAPE}; found a constant term {c0}"),
        ));
    }
    let tau = -arg.num.coeff(1) / d0 + 0.0; // + 0.0 turns −0 into 0
    if !tau.is_finite() {
        return Err(perr(arg_pos, format!("{SHAPE}; T = {tau} is not finite")));
    }
    if tau < 0.0 {
        return Err(perr(
            arg_pos,
            format!(
                "exp({}*s) is a time advance (T = {tau} < 0), not causal; expected exp(-T*s) with T >= 0",
                -tau
            ),
        ));
    }
    Ok(Value {
        num: Poly::constant(1.0),
        den: Poly::constant(1.0),
        delay: Some(Delay { tau, pos }),
        fac: Factored::constant(1.0),
    })
}

// ---------------------------------------------------------------- parser

struct Parser {
    toks: Vec<Token>,
    i: usize,
    depth: usize,
}

/// `'x'` for a token, `end of input` for the end.
fn found(t: &Token) -> String {
    if t.kind == Tok::End {
        t.text.clone()
    } else {
        format!("'{}'", t.text)
    }
}

impl Parser {
    fn peek(&self) -> &Token {
        // The token list always ends with `End`, and `i` never passes it.
        &self.toks[self.i.min(self.toks.len() - 1)]
    }

    fn bump(&mut self) -> Token {
        let t = self.peek().clone();
        if t.kind != Tok::End {
            self.i += 1;
        }
        t
    }

    fn enter(&mut self) -> Result<()> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err(perr(
                self.peek().pos,
                format!("expression nested too deeply (more than {MAX_DEPTH} levels)"),
            ));
        }
        Ok(())
    }

    fn starts_delay(&self) -> bool {
        matches!(&self.peek().kind, Tok::Ident(n) if n == "exp" || n == "e")
    }

    fn expr(&mut self) -> Result<Value> {
        self.enter()?;
        let mut v = self.term()?;
        loop {
            let t = self.peek().clone();
            let minus = match t.kind {
                Tok::Plus => false,
                Tok::Minus => true,
                _ => break,
            };
            self.bump();
            let rhs = self.term()?;
            v = add(v, rhs, minus, t.pos)?;
        }
        self.depth -= 1;
        Ok(v)
    }

    fn term(&mut self) -> Result<Value> {
        let mut v = self.product()?;
        loop {
            let t = self.peek().clone();
            match t.kind {
                Tok::Star => {
                    self.bump();
                    let rhs = self.product()?;
                    v = mul(v, rhs, t.pos)?;
                }
                Tok::Slash => {
                    self.bump();
                    let at = self.peek().pos;
                    let rhs = self.product()?;
                    v = div(v, rhs, at)?;
                }
                _ if self.starts_delay() => {
                    let rhs = self.product()?;
                    v = mul(v, rhs, t.pos)?;
                }
                _ => break,
            }
        }
        Ok(v)
    }

    fn product(&mut self) -> Result<Value> {
        let mut v = self.signed()?;
        loop {
            let t = self.peek().clone();
            match t.kind {
                Tok::Num(_) => {
                    return Err(perr(
                        t.pos,
                        format!("expected an operator before the number '{}'", t.text),
                    ));
                }
                Tok::Ident(_) if self.starts_delay() => break,
                Tok::Ident(_) | Tok::Open(_) => {
                    let rhs = self.power()?;
                    v = mul(v, rhs, t.pos)?;
                }
                _ => break,
            }
        }
        Ok(v)
    }

    fn signed(&mut self) -> Result<Value> {
        let t = self.peek().clone();
        match t.kind {
            Tok::Plus | Tok::Minus => {
                self.bump();
                self.enter()?;
                let v = self.signed()?;
                self.depth -= 1;
                if t.kind == Tok::Minus {
                    Ok(Value {
                        num: -&v.num,
                        fac: v.fac.neg(),
                        ..v
                    })
                } else {
                    Ok(v)
                }
            }
            _ => self.power(),
        }
    }

    fn power(&mut self) -> Result<Value> {
        let pos = self.peek().pos;
        let (base, was_power) = self.primary()?;
        if self.peek().kind != Tok::Caret {
            return Ok(base);
        }
        if was_power {
            return Err(perr(
                self.peek().pos,
                "chained powers are ambiguous: add parentheses, e.g. (e^(-s))^2",
            ));
        }
        self.bump();
        let exp_pos = self.peek().pos;
        let n = self.exponent()?;
        if self.peek().kind == Tok::Caret {
            return Err(perr(
                self.peek().pos,
                "chained powers are ambiguous: add parentheses, e.g. (s^2)^3",
            ));
        }
        pow(base, n, pos, exp_pos)
    }

    /// A constant integer exponent after `^`.
    fn exponent(&mut self) -> Result<i64> {
        let start = self.peek().pos;
        let mut sign = 1.0;
        while matches!(self.peek().kind, Tok::Plus | Tok::Minus) {
            if self.bump().kind == Tok::Minus {
                sign = -sign;
            }
        }
        let t = self.peek().clone();
        let x = match t.kind {
            Tok::Num(x) => {
                self.bump();
                x
            }
            Tok::Open(_) => {
                let v = self.bracketed()?;
                v.as_constant().ok_or_else(|| {
                    perr(
                        start,
                        "the exponent must be a constant integer, not an expression in s",
                    )
                })?
            }
            _ => {
                return Err(perr(
                    t.pos,
                    format!(
                        "expected an integer exponent after '^', found {}",
                        found(&t)
                    ),
                ));
            }
        };
        let n = sign * x;
        if !n.is_finite() || n.fract() != 0.0 {
            return Err(perr(
                start,
                format!("non-integer power {n}: only integer powers are allowed"),
            ));
        }
        if n.abs() > MAX_CONST_EXPONENT {
            return Err(perr(start, format!("exponent {n} is too large")));
        }
        Ok(n as i64)
    }

    /// `open expr close`, with the matching closing bracket.
    fn bracketed(&mut self) -> Result<Value> {
        let open = self.bump();
        let Tok::Open(oc) = open.kind else {
            return Err(perr(
                open.pos,
                format!("expected '(', found '{}'", open.text),
            ));
        };
        let v = self.expr()?;
        let close = self.peek().clone();
        let want = closing(oc);
        if close.kind != Tok::Close(want) {
            return Err(perr(
                close.pos,
                format!(
                    "expected '{want}' to close '{oc}' at {}, found {}",
                    open.pos,
                    found(&close)
                ),
            ));
        }
        self.bump();
        Ok(v)
    }

    /// A primary; the flag is true for `e^(…)`, which already is a power.
    fn primary(&mut self) -> Result<(Value, bool)> {
        let t = self.peek().clone();
        match &t.kind {
            Tok::Num(x) => {
                self.bump();
                Ok((Value::constant(*x), false))
            }
            Tok::Open(_) => Ok((self.bracketed()?, false)),
            Tok::Ident(name) => {
                self.bump();
                match name.as_str() {
                    "s" => Ok((
                        Value {
                            num: Poly::s(),
                            den: Poly::constant(1.0),
                            delay: None,
                            fac: Factored::from_poly(&Poly::s()),
                        },
                        false,
                    )),
                    "exp" => {
                        if !matches!(self.peek().kind, Tok::Open(_)) {
                            return Err(perr(
                                self.peek().pos,
                                "expected '(' after 'exp': write exp(-T*s)",
                            ));
                        }
                        let arg_pos = self.toks[self.i + 1].pos;
                        let arg = self.bracketed()?;
                        Ok((delay_factor(arg, arg_pos, t.pos)?, false))
                    }
                    "e" => {
                        if self.peek().kind != Tok::Caret {
                            return Err(perr(
                                self.peek().pos,
                                "expected '^' after 'e' (e is only allowed in the delay e^(-T*s))",
                            ));
                        }
                        self.bump();
                        if !matches!(self.peek().kind, Tok::Open(_)) {
                            return Err(perr(
                                self.peek().pos,
                                "expected '(' after 'e^': write e^(-T*s)",
                            ));
                        }
                        let arg_pos = self.toks[self.i + 1].pos;
                        let arg = self.bracketed()?;
                        Ok((delay_factor(arg, arg_pos, t.pos)?, true))
                    }
                    other => {
                        let lower = other.to_lowercase();
                        if ["inf", "infinity", "nan"].contains(&lower.as_str()) {
                            Err(perr(
                                t.pos,
                                format!("non-finite literal '{other}' is not allowed"),
                            ))
                        } else {
                            Err(perr(
                                t.pos,
                                format!("unknown identifier '{other}'; the variable is 's'"),
                            ))
                        }
                    }
                }
            }
            Tok::End => Err(perr(
                t.pos,
                "expected a number, 's', '(' or exp(...), found end of input",
            )),
            _ => Err(perr(
                t.pos,
                format!(
                    "expected a number, 's', '(' or exp(...), found '{}'",
                    t.text
                ),
            )),
        }
    }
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
