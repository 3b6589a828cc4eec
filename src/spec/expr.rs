//! A tiny arithmetic language for numbers written as strings: `"pi/4"`, `"-2*pi/3"`.
//!
//! Grammar (whitespace allowed between tokens):
//!
//! ```text
//! expr   = term (("+" | "-") term)*
//! term   = unary (("*" | "/") unary)*
//! unary  = ("-" | "+") unary | atom
//! atom   = number | "pi" | "(" expr ")"
//! number = digits ["." digits] [("e" | "E") ["+" | "-"] digits]   (also ".5", "5.")
//! ```
//!
//! At most [`MAX_DEPTH`] parentheses and signs may nest; the next one is an error that
//! points at it (the parser recurses once per level, so this bounds its stack).

use std::ops::Range;

/// Why an expression failed, with the byte range inside the string.
#[derive(Debug, Clone, PartialEq)]
pub struct ExprError {
    /// What is wrong.
    pub message: String,
    /// Byte range within the expression text.
    pub span: Range<usize>,
}

/// Deepest nesting of parentheses and unary signs accepted (keeps the recursion of this
/// descent parser bounded: four calls per level, so a few kilobytes of stack at most).
pub const MAX_DEPTH: usize = 64;

/// Evaluates an expression. The result is finite or an error.
pub fn eval(text: &str) -> Result<f64, ExprError> {
    let mut p = Parser {
        text,
        bytes: text.as_bytes(),
        pos: 0,
        depth: 0,
    };
    p.skip_ws();
    if p.pos == p.bytes.len() {
        return Err(ExprError {
            message: "empty expression".into(),
            span: 0..text.len(),
        });
    }
    let v = p.expr()?;
    p.skip_ws();
    if p.pos < p.bytes.len() {
        let span = p.token_span();
        let what = &text[span.clone()];
        let message = if what == ")" {
            "unmatched `)`".to_string()
        } else {
            format!("unexpected `{what}` after a complete expression")
        };
        return Err(ExprError { message, span });
    }
    if !v.is_finite() {
        return Err(ExprError {
            message: "the value is not a finite number".into(),
            span: 0..text.len(),
        });
    }
    Ok(v)
}

struct Parser<'a> {
    text: &'a str,
    bytes: &'a [u8],
    pos: usize,
    depth: usize,
}

impl Parser<'_> {
    fn skip_ws(&mut self) {
        while self.pos < self.bytes.len() && self.bytes[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
    }

    fn peek(&mut self) -> Option<u8> {
        self.skip_ws();
        self.bytes.get(self.pos).copied()
    }

    /// The span of the token (or character) at the current position.
    fn token_span(&self) -> Range<usize> {
        let start = self.pos.min(self.bytes.len());
        if start == self.bytes.len() {
            return start..start;
        }
        let rest = &self.text[start..];
        let first = rest.chars().next().map_or(1, char::len_utf8);
        let mut end = start + first;
        if rest.as_bytes()[0].is_ascii_alphanumeric() || rest.as_bytes()[0] == b'_' {
            end = start
                + rest
                    .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_' || c == '.'))
                    .unwrap_or(rest.len());
        }
        start..end
    }

    fn error(&self, message: impl Into<String>, span: Range<usize>) -> ExprError {
        ExprError {
            message: message.into(),
            span,
        }
    }

    /// One level deeper, for the `(` or sign at the current position (which the error
    /// points at when it is one level too many).
    fn enter(&mut self) -> Result<(), ExprError> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err(self.error(
                format!(
                    "the expression is nested more than {MAX_DEPTH} levels deep (parentheses and signs)"
                ),
                self.pos..self.pos + 1,
            ));
        }
        Ok(())
    }

    fn expr(&mut self) -> Result<f64, ExprError> {
        let mut v = self.term()?;
        while let Some(op @ (b'+' | b'-')) = self.peek() {
            self.pos += 1;
            let rhs = self.term()?;
            v = if op == b'+' { v + rhs } else { v - rhs };
        }
        Ok(v)
    }

    fn term(&mut self) -> Result<f64, ExprError> {
        let mut v = self.unary()?;
        while let Some(op @ (b'*' | b'/')) = self.peek() {
            let op_span = self.pos..self.pos + 1;
            self.pos += 1;
            let start = self.pos;
            let rhs = self.unary()?;
            if op == b'*' {
                v *= rhs;
            } else {
                if rhs == 0.0 {
                    let end = self.pos;
                    return Err(self.error("division by zero", op_span.start..end.max(start)));
                }
                v /= rhs;
            }
        }
        Ok(v)
    }

    fn unary(&mut self) -> Result<f64, ExprError> {
        match self.peek() {
            Some(b'-') => {
                self.enter()?;
                self.pos += 1;
                let v = -self.unary()?;
                self.depth -= 1;
                Ok(v)
            }
            Some(b'+') => {
                self.enter()?;
                self.pos += 1;
                let v = self.unary()?;
                self.depth -= 1;
                Ok(v)
            }
            _ => self.atom(),
        }
    }

    fn atom(&mut self) -> Result<f64, ExprError> {
        let Some(c) = self.peek() else {
            let end = self.bytes.len();
            return Err(self.error(
                "the expression ends where a number, `pi` or `(` was expected",
                end..end,
            ));
        };
        match c {
            b'(' => {
                let open = self.pos;
                self.enter()?;
                self.pos += 1;
                let v = self.expr()?;
                self.depth -= 1;
                if self.peek() == Some(b')') {
                    self.pos += 1;
                    Ok(v)
                } else {
                    Err(self.error("this `(` is never closed", open..open + 1))
                }
            }
            b'0'..=b'9' | b'.' => self.number(),
            c if c.is_ascii_alphabetic() || c == b'_' => {
                let span = self.token_span();
                let word = &self.text[span.clone()];
                self.pos = span.end;
                match word {
                    "pi" | "PI" | "π" => Ok(std::f64::consts::PI),
                    _ => {
                        let help = if word.eq_ignore_ascii_case("pi") {
                            " (write `pi`)"
                        } else {
                            ""
                        };
                        Err(self.error(
                            format!("unknown name `{word}`; only `pi` is known{help}"),
                            span,
                        ))
                    }
                }
            }
            _ => {
                let span = self.token_span();
                let what = &self.text[span.clone()];
                Err(self.error(
                    format!("expected a number, `pi` or `(`, found `{what}`"),
                    span,
                ))
            }
        }
    }

    fn number(&mut self) -> Result<f64, ExprError> {
        let start = self.pos;
        let b = self.bytes;
        let digits = |p: &mut usize| {
            let s = *p;
            while *p < b.len() && b[*p].is_ascii_digit() {
                *p += 1;
            }
            *p - s
        };
        let mut p = self.pos;
        let int = digits(&mut p);
        let mut frac = 0;
        if p < b.len() && b[p] == b'.' {
            p += 1;
            frac = digits(&mut p);
        }
        if int + frac == 0 {
            return Err(self.error("a lone `.` is not a number", start..p));
        }
        if p < b.len() && (b[p] == b'e' || b[p] == b'E') {
            let mut q = p + 1;
            if q < b.len() && (b[q] == b'+' || b[q] == b'-') {
                q += 1;
            }
            if digits(&mut q) == 0 {
                return Err(self.error("the exponent has no digits", start..q));
            }
            p = q;
        }
        self.pos = p;
        let lit = &self.text[start..p];
        lit.parse::<f64>()
            .map_err(|_| self.error(format!("`{lit}` is not a number"), start..p))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn evaluates() {
        let cases = [
            ("pi/4", PI / 4.0),
            ("-2*pi/3", -2.0 * PI / 3.0),
            ("0.7*pi", 0.7 * PI),
            ("(1 + 2) * 3", 9.0),
            ("1 - 2 - 3", -4.0),
            ("8 / 2 / 2", 2.0),
            ("--1", 1.0),
            (".5", 0.5),
            ("1e-3", 1e-3),
            ("-(pi)", -PI),
        ];
        for (text, want) in cases {
            assert_eq!(eval(text).unwrap(), want, "{text}");
        }
    }

    #[test]
    fn errors_point_inside() {
        let e = eval("pi/").unwrap_err();
        assert_eq!(e.span, 3..3, "{e:?}");
        let e = eval("2*pj").unwrap_err();
        assert_eq!(e.span, 2..4);
        let e = eval("(1+2").unwrap_err();
        assert_eq!(e.span, 0..1);
        let e = eval("1/0").unwrap_err();
        assert!(e.message.contains("division by zero"));
        let e = eval("1 2").unwrap_err();
        assert_eq!(e.span, 2..3);
        assert!(eval("").is_err());
        assert!(eval(&"(".repeat(10_000)).is_err());
        assert!(eval(&"-".repeat(10_000)).is_err());
        // the 65th level is refused, and the error points at its `(` or sign
        for deep in ["(".repeat(20_000), "-(".repeat(10_000), "+".repeat(100_000)] {
            let e = eval(&deep).unwrap_err();
            assert_eq!(e.span, MAX_DEPTH..MAX_DEPTH + 1, "{}", e.message);
            assert!(e.message.contains("more than 64 levels"), "{}", e.message);
        }
        let at_limit = format!("{}1{}", "(".repeat(MAX_DEPTH), ")".repeat(MAX_DEPTH));
        assert_eq!(eval(&at_limit), Ok(1.0));
        assert_eq!(eval(&format!("{}1", "-".repeat(MAX_DEPTH))), Ok(1.0));
        assert!(eval("1e999").is_err());
        assert!(eval("é").is_err());
    }
}
