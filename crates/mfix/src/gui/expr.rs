//! The GUI's equations (`{"__type__": "equation", "eq": "float(2.5*cm)"}`): arithmetic on
//! numbers and the project's parameters (`cm`, `mm`, `xmax`, user names), with `float`,
//! `int`, `abs`, `sqrt`, `sin`, `cos`, `tan`, `exp`, `log` and `pi`, `e`.

use std::collections::BTreeMap;

/// Evaluate `text` with `params`; the error says what is wrong.
pub fn eval(text: &str, params: &BTreeMap<String, f64>) -> Result<f64, String> {
    let toks = lex(text)?;
    let mut p = Parser {
        toks: &toks,
        at: 0,
        params,
    };
    let v = p.expr()?;
    if p.at != toks.len() {
        return Err(format!("unexpected `{}` in `{text}`", toks[p.at].show()));
    }
    Ok(v)
}

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Num(f64),
    Name(String),
    Op(char),
    Pow,
}

impl Tok {
    fn show(&self) -> String {
        match self {
            Tok::Num(x) => x.to_string(),
            Tok::Name(n) => n.clone(),
            Tok::Op(c) => c.to_string(),
            Tok::Pow => "**".into(),
        }
    }
}

fn lex(s: &str) -> Result<Vec<Tok>, String> {
    let b: Vec<char> = s.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if c.is_whitespace() {
            i += 1;
        } else if c.is_ascii_digit() || c == '.' {
            let start = i;
            while i < b.len()
                && (b[i].is_ascii_digit()
                    || b[i] == '.'
                    || ((b[i] == 'e' || b[i] == 'E')
                        && i + 1 < b.len()
                        && (b[i + 1].is_ascii_digit() || b[i + 1] == '-' || b[i + 1] == '+')))
            {
                if b[i] == 'e' || b[i] == 'E' {
                    i += 2;
                } else {
                    i += 1;
                }
            }
            let w: String = b[start..i].iter().collect();
            out.push(Tok::Num(
                w.parse().map_err(|_| format!("`{w}` is not a number"))?,
            ));
        } else if c.is_alphabetic() || c == '_' {
            let start = i;
            while i < b.len() && (b[i].is_alphanumeric() || b[i] == '_') {
                i += 1;
            }
            out.push(Tok::Name(b[start..i].iter().collect()));
        } else if c == '*' && b.get(i + 1) == Some(&'*') {
            out.push(Tok::Pow);
            i += 2;
        } else if "+-*/(),".contains(c) {
            out.push(Tok::Op(c));
            i += 1;
        } else {
            return Err(format!("`{c}` cannot appear in an equation"));
        }
    }
    Ok(out)
}

struct Parser<'a> {
    toks: &'a [Tok],
    at: usize,
    params: &'a BTreeMap<String, f64>,
}

impl Parser<'_> {
    fn peek(&self) -> Option<&Tok> {
        self.toks.get(self.at)
    }
    fn eat(&mut self, c: char) -> bool {
        if self.peek() == Some(&Tok::Op(c)) {
            self.at += 1;
            true
        } else {
            false
        }
    }
    fn expr(&mut self) -> Result<f64, String> {
        let mut v = self.term()?;
        loop {
            if self.eat('+') {
                v += self.term()?;
            } else if self.eat('-') {
                v -= self.term()?;
            } else {
                return Ok(v);
            }
        }
    }
    fn term(&mut self) -> Result<f64, String> {
        let mut v = self.unary()?;
        loop {
            if self.eat('*') {
                v *= self.unary()?;
            } else if self.eat('/') {
                v /= self.unary()?;
            } else {
                return Ok(v);
            }
        }
    }
    fn unary(&mut self) -> Result<f64, String> {
        if self.eat('-') {
            return Ok(-self.unary()?);
        }
        if self.eat('+') {
            return self.unary();
        }
        let base = self.primary()?;
        if self.peek() == Some(&Tok::Pow) {
            self.at += 1;
            return Ok(base.powf(self.unary()?));
        }
        Ok(base)
    }
    fn primary(&mut self) -> Result<f64, String> {
        match self.peek().cloned() {
            Some(Tok::Num(x)) => {
                self.at += 1;
                Ok(x)
            }
            Some(Tok::Op('(')) => {
                self.at += 1;
                let v = self.expr()?;
                if !self.eat(')') {
                    return Err("missing `)`".into());
                }
                Ok(v)
            }
            Some(Tok::Name(n)) => {
                self.at += 1;
                if self.eat('(') {
                    let v = self.expr()?;
                    if !self.eat(')') {
                        return Err(format!("missing `)` after {n}("));
                    }
                    return match n.as_str() {
                        "float" => Ok(v),
                        "int" => Ok(v.trunc()),
                        "abs" => Ok(v.abs()),
                        "sqrt" => Ok(v.sqrt()),
                        "sin" => Ok(v.sin()),
                        "cos" => Ok(v.cos()),
                        "tan" => Ok(v.tan()),
                        "exp" => Ok(v.exp()),
                        "log" => Ok(v.ln()),
                        _ => Err(format!("unknown function `{n}`")),
                    };
                }
                match n.as_str() {
                    "pi" => Ok(std::f64::consts::PI),
                    "e" => Ok(std::f64::consts::E),
                    _ => self
                        .params
                        .get(&n)
                        .copied()
                        .ok_or_else(|| format!("unknown parameter `{n}`")),
                }
            }
            Some(t) => Err(format!("unexpected `{}`", t.show())),
            None => Err("the equation ends early".into()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equations_evaluate_with_parameters() {
        let mut p = BTreeMap::new();
        p.insert("cm".to_owned(), 0.01);
        p.insert("height".to_owned(), 20.0);
        let e = |s: &str| eval(s, &p).unwrap();
        assert_eq!(e("float(2.5*cm)"), 2.5 * 0.01);
        assert_eq!(e("float(-(15-.1)*cm)"), -(15.0 - 0.1) * 0.01);
        assert_eq!(e("float(height/2*cm)"), 20.0 / 2.0 * 0.01);
        assert_eq!(e("2**3 + 1e-3"), 8.001);
        assert_eq!(e("-2**2"), -4.0);
        assert!(eval("float(rad)", &p).unwrap_err().contains("rad"));
        assert!(eval("1 +", &p).is_err() && eval("(1", &p).is_err() && eval("1 $ 2", &p).is_err());
    }
}
