//! The recursive-descent parser of the grammar in the [module docs](super).

use super::lexer::{Tok, Token, closing};
use super::value::{Value, add, delay_factor, div, mul, pow};
use super::{MAX_CONST_EXPONENT, MAX_DEPTH, perr};
use crate::error::Result;
use crate::poly::Poly;
use crate::poly::factored::Factored;

pub(super) struct Parser {
    pub(super) toks: Vec<Token>,
    pub(super) i: usize,
    pub(super) depth: usize,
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
    pub(super) fn peek(&self) -> &Token {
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

    pub(super) fn expr(&mut self) -> Result<Value> {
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
