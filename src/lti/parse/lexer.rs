//! The lexer: characters to tokens, with 0-based character positions.

use super::perr;
use crate::error::Result;

#[derive(Debug, Clone, PartialEq)]
pub(super) enum Tok {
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
pub(super) struct Token {
    pub(super) kind: Tok,
    /// 0-based character position.
    pub(super) pos: usize,
    /// Source text (for messages).
    pub(super) text: String,
}

pub(super) fn closing(open: char) -> char {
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

pub(super) fn lex(input: &str) -> Result<Vec<Token>> {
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
