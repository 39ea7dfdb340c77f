//! The values the parser computes: `N(s)/D(s)` with an optional delay factor, and their
//! arithmetic.

use super::{MAX_DEGREE, perr};
use crate::error::Result;
use crate::poly::Poly;
use crate::poly::factored::Factored;

/// The delay factor `e^(−τs)` and where it was written.
#[derive(Debug, Clone, Copy)]
pub(super) struct Delay {
    pub(super) tau: f64,
    pub(super) pos: usize,
}

/// A rational function `num/den`, possibly times a delay factor, with the same function in
/// the factored form the user wrote (`fac`; a sum becomes one new factor).
#[derive(Debug, Clone)]
pub(super) struct Value {
    pub(super) num: Poly,
    pub(super) den: Poly,
    pub(super) delay: Option<Delay>,
    pub(super) fac: Factored,
}

impl Value {
    pub(super) fn constant(x: f64) -> Value {
        Value {
            num: Poly::constant(x),
            den: Poly::constant(1.0),
            delay: None,
            fac: Factored::constant(x),
        }
    }

    /// `Some(c)` when the value is a constant without delay.
    pub(super) fn as_constant(&self) -> Option<f64> {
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
pub(super) fn add(a: Value, b: Value, minus: bool, pos: usize) -> Result<Value> {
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

pub(super) fn mul(a: Value, b: Value, pos: usize) -> Result<Value> {
    Ok(Value {
        num: poly_mul(&a.num, &b.num, pos)?,
        den: poly_mul(&a.den, &b.den, pos)?,
        delay: merge_delays(a.delay, b.delay),
        fac: a.fac.mul(&b.fac),
    })
}

/// `a / b`; `pos` is where the divisor starts.
pub(super) fn div(a: Value, b: Value, pos: usize) -> Result<Value> {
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
pub(super) fn pow(base: Value, n: i64, pos: usize, exp_pos: usize) -> Result<Value> {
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
pub(super) fn delay_factor(arg: Value, arg_pos: usize, pos: usize) -> Result<Value> {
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
