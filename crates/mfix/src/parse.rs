//! The deck syntax: MFiX's namelist-like `key = value` lines.
//!
//! - `key = value`, `key(i) = value`, `key(i,j) = value`; keys are case-insensitive.
//! - Several values after one `=` fill consecutive first indices: `des_en_input(1) = 0.5 0.6`
//!   sets `des_en_input(1)` and `des_en_input(2)`; commas or blanks separate values.
//! - Repeat counts: `3*0.5` is three values 0.5.
//! - Values: reals with `e`/`d` exponents (`1.0d-3`), integers, quoted strings (`'DEM'` or
//!   `"DEM"`), Fortran logicals (`.True.`, `.T.`, `.false.`, `.F.`, also bare `T`/`F`).
//! - `#` and `!` start a comment outside quotes.
//! - Lines starting with `#!MFIX-GUI` are the GUI section: `#!MFIX-GUI name = value`, the
//!   value continued on following `#!MFIX-GUI` lines that begin with blanks.
//!
//! A key set twice (same indices) is an error naming both lines.

use std::collections::BTreeMap;

use crate::DeckError;

/// One value as written.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A number (integers too).
    Number(f64),
    /// A quoted string, quotes removed.
    Text(String),
    /// A logical.
    Logical(bool),
}

impl Value {
    /// What kind of value, for messages.
    pub fn kind(&self) -> &'static str {
        match self {
            Value::Number(_) => "a number",
            Value::Text(_) => "a string",
            Value::Logical(_) => "a logical",
        }
    }
}

impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Number(x) => write!(f, "{x}"),
            Value::Text(s) => write!(f, "'{s}'"),
            Value::Logical(true) => write!(f, ".True."),
            Value::Logical(false) => write!(f, ".False."),
        }
    }
}

/// One assignment: the value and the line it is on (1-based).
#[derive(Debug, Clone, PartialEq)]
pub struct Entry {
    /// The value.
    pub value: Value,
    /// Its line in the deck.
    pub line: usize,
}

/// A parsed deck: keyword (lower case) → indices → entry, and the GUI section.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Deck {
    /// The file name for messages.
    pub file: String,
    /// `key → (indices → entry)`; scalars have no indices.
    pub keys: BTreeMap<String, BTreeMap<Vec<u32>, Entry>>,
    /// GUI section: name (as written) → (joined value, first line).
    pub gui: BTreeMap<String, (String, usize)>,
}

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Ident(String),
    Open,
    Close,
    Comma,
    Equals,
    Val(Value),
    /// `n*value` (value None: n null values).
    Repeat(u32, Option<Value>),
}

fn parse_number(s: &str) -> Option<f64> {
    let t = s.replace(['d', 'D'], "e");
    // Fortran accepts `1.`, `.5`, `1.e3`; Rust's parser accepts these too, but not `1.e3`
    // with nothing after the dot in some forms: normalise `1.e3` → `1.0e3`.
    let t = t.replace(".e", ".0e").replace(".E", ".0E");
    if t.is_empty()
        || !t
            .bytes()
            .all(|b| b.is_ascii_digit() || matches!(b, b'.' | b'e' | b'E' | b'+' | b'-'))
    {
        return None;
    }
    t.parse::<f64>().ok().filter(|x| x.is_finite())
}

fn parse_logical(s: &str) -> Option<bool> {
    let l = s.to_ascii_lowercase();
    let core = l.strip_prefix('.').unwrap_or(&l);
    let core = core.strip_suffix('.').unwrap_or(core);
    match core {
        "t" | "true" if l.starts_with('.') || l.len() == 1 => Some(true),
        "f" | "false" if l.starts_with('.') || l.len() == 1 => Some(false),
        _ => None,
    }
}

fn scalar(word: &str) -> Option<Value> {
    if let Some(x) = parse_number(word) {
        return Some(Value::Number(x));
    }
    parse_logical(word).map(Value::Logical)
}

/// Split one line (comment removed) into tokens.
fn lex_line(text: &str, line: usize, file: &str) -> Result<Vec<Tok>, DeckError> {
    let err = |msg: String| DeckError::Syntax {
        file: file.to_owned(),
        line,
        msg,
    };
    let b: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        match c {
            ' ' | '\t' | '\r' => i += 1,
            '#' | '!' => break,
            '(' => {
                out.push(Tok::Open);
                i += 1;
            }
            ')' => {
                out.push(Tok::Close);
                i += 1;
            }
            ',' => {
                out.push(Tok::Comma);
                i += 1;
            }
            '=' => {
                out.push(Tok::Equals);
                i += 1;
            }
            '\'' | '"' => {
                let q = c;
                let mut s = String::new();
                i += 1;
                loop {
                    match b.get(i) {
                        None => return Err(err(format!("unterminated string (opened with {q})"))),
                        // Fortran doubles a quote to write it inside a string.
                        Some(&ch) if ch == q && b.get(i + 1) == Some(&q) => {
                            s.push(q);
                            i += 2;
                        }
                        Some(&ch) if ch == q => {
                            i += 1;
                            break;
                        }
                        Some(&ch) => {
                            s.push(ch);
                            i += 1;
                        }
                    }
                }
                out.push(Tok::Val(Value::Text(s)));
            }
            _ => {
                let start = i;
                while i < b.len() && !" \t\r()=,'\"#!".contains(b[i]) {
                    i += 1;
                }
                let word: String = b[start..i].iter().collect();
                if let Some((n, v)) = word.split_once('*') {
                    let n: u32 = n
                        .parse()
                        .ok()
                        .filter(|n| *n > 0)
                        .ok_or_else(|| err(format!("bad repeat count in `{word}`")))?;
                    let v = if v.is_empty() {
                        // `3*'text'`: the value follows as a string token.
                        if matches!(b.get(i), Some('\'' | '"')) {
                            out.push(Tok::Repeat(n, None));
                            continue;
                        }
                        None
                    } else {
                        Some(scalar(v).ok_or_else(|| {
                            err(format!("`{v}` in `{word}` is not a number or logical"))
                        })?)
                    };
                    out.push(Tok::Repeat(n, v));
                } else if let Some(v) = scalar(&word) {
                    out.push(Tok::Val(v));
                } else if word.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
                    && word.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
                {
                    out.push(Tok::Ident(word.to_ascii_lowercase()));
                } else {
                    return Err(err(format!(
                        "`{word}` is neither a keyword nor a value (numbers, 'strings', .True./.False.)"
                    )));
                }
            }
        }
    }
    // `3*'DEM'`: fold the string into the repeat.
    let mut folded = Vec::with_capacity(out.len());
    let mut it = out.into_iter().peekable();
    while let Some(t) = it.next() {
        if let Tok::Repeat(n, None) = t
            && let Some(Tok::Val(Value::Text(_))) = it.peek()
        {
            if let Some(Tok::Val(v)) = it.next() {
                folded.push(Tok::Repeat(n, Some(v)));
            }
            continue;
        }
        folded.push(t);
    }
    Ok(folded)
}

/// Parse deck text. `file` names it in messages.
///
/// # Errors
/// [`DeckError::Syntax`] naming the line, [`DeckError::Duplicate`] for a key set twice.
pub fn parse_deck(text: &str, file: &str) -> Result<Deck, DeckError> {
    let mut deck = Deck {
        file: file.to_owned(),
        ..Deck::default()
    };
    // Tokens with their lines; the GUI section apart.
    let mut toks: Vec<(Tok, usize)> = Vec::new();
    let mut gui_open: Option<String> = None;
    for (k, raw) in text.lines().enumerate() {
        let line = k + 1;
        if let Some(rest) = raw.strip_prefix("#!MFIX-GUI") {
            if rest.starts_with("  ")
                && let Some(name) = &gui_open
            {
                if let Some(e) = deck.gui.get_mut(name) {
                    e.0.push(' ');
                    e.0.push_str(rest.trim());
                }
                continue;
            }
            if let Some((name, value)) = rest.split_once('=') {
                let name = name.trim().to_owned();
                deck.gui
                    .insert(name.clone(), (value.trim().to_owned(), line));
                gui_open = Some(name);
            }
            continue;
        }
        gui_open = None;
        for t in lex_line(raw, line, file)? {
            toks.push((t, line));
        }
    }
    // Statements: IDENT [ ( int {, int} ) ] = values…, ended by the next IDENT that starts
    // a statement.
    let mut i = 0;
    let syntax = |line: usize, msg: String| DeckError::Syntax {
        file: file.to_owned(),
        line,
        msg,
    };
    while i < toks.len() {
        let (Tok::Ident(key), line) = &toks[i] else {
            return Err(syntax(
                toks[i].1,
                "expected a keyword (`name = value`) here".to_owned(),
            ));
        };
        let (key, line) = (key.clone(), *line);
        i += 1;
        let mut index: Vec<u32> = Vec::new();
        if matches!(toks.get(i), Some((Tok::Open, _))) {
            i += 1;
            loop {
                match toks.get(i) {
                    Some((Tok::Val(Value::Number(x)), _))
                        if x.fract() == 0.0 && *x >= 0.0 && *x < 1e9 =>
                    {
                        index.push(*x as u32);
                        i += 1;
                    }
                    _ => {
                        return Err(syntax(
                            line,
                            format!("`{key}(`: indices must be non-negative integers"),
                        ));
                    }
                }
                match toks.get(i) {
                    Some((Tok::Comma, _)) => i += 1,
                    Some((Tok::Close, _)) => {
                        i += 1;
                        break;
                    }
                    _ => return Err(syntax(line, format!("`{key}(`: missing `)`"))),
                }
            }
        }
        if !matches!(toks.get(i), Some((Tok::Equals, _))) {
            return Err(syntax(
                line,
                format!("`{key}`: expected `=` after the keyword"),
            ));
        }
        i += 1;
        let mut values: Vec<(Value, usize)> = Vec::new();
        while let Some((t, l)) = toks.get(i) {
            match t {
                Tok::Val(v) => values.push((v.clone(), *l)),
                Tok::Repeat(n, Some(v)) => {
                    values.extend(std::iter::repeat_n((v.clone(), *l), *n as usize));
                }
                Tok::Repeat(_, None) => {
                    return Err(syntax(
                        *l,
                        format!("`{key}`: null repeats (`n*`) are not supported; give the values"),
                    ));
                }
                Tok::Comma => {}
                Tok::Ident(_) => break,
                Tok::Open | Tok::Close | Tok::Equals => {
                    return Err(syntax(*l, format!("`{key}`: unexpected `(`, `)` or `=`")));
                }
            }
            i += 1;
        }
        if values.is_empty() {
            return Err(syntax(line, format!("`{key}` has no value")));
        }
        let slots = deck.keys.entry(key.clone()).or_default();
        for (k, (value, l)) in values.into_iter().enumerate() {
            let mut idx = index.clone();
            match idx.first_mut() {
                Some(first) => *first += k as u32,
                None if k > 0 => {
                    return Err(syntax(
                        l,
                        format!("`{key}` takes one value (got more; did you mean `{key}(1) = …`?)"),
                    ));
                }
                None => {}
            }
            if let Some(prev) = slots.get(&idx) {
                return Err(DeckError::Duplicate {
                    file: file.to_owned(),
                    key: crate::display_key(&key, &idx),
                    first: prev.line,
                    second: l,
                });
            }
            slots.insert(idx, Entry { value, line: l });
        }
    }
    Ok(deck)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(d: &Deck, key: &str, idx: &[u32]) -> Value {
        d.keys[key][idx].value.clone()
    }

    #[test]
    fn every_value_form_reads() {
        let d = parse_deck(
            "KN = 1.0d3 ! comment\n\
             des_en_input(1) = 3*0.5  # three\n\
             ic_ep_s(2,1) = 0.01 ic_des_lattice(2) = 'CUBIC'\n\
             energy_eq = .F.  x = .True. y = T\n\
             z_max = 1.25E-1\n\
             description = \"it's # not a comment\"\n\
             d_p0(1) = 2e-3, 4e-3\n",
            "t.mfx",
        )
        .unwrap();
        assert_eq!(v(&d, "kn", &[]), Value::Number(1000.0));
        for k in 1..=3 {
            assert_eq!(v(&d, "des_en_input", &[k]), Value::Number(0.5));
        }
        assert_eq!(v(&d, "ic_ep_s", &[2, 1]), Value::Number(0.01));
        assert_eq!(v(&d, "ic_des_lattice", &[2]), Value::Text("CUBIC".into()));
        assert_eq!(v(&d, "energy_eq", &[]), Value::Logical(false));
        assert_eq!(v(&d, "x", &[]), Value::Logical(true));
        assert_eq!(v(&d, "y", &[]), Value::Logical(true));
        assert_eq!(v(&d, "z_max", &[]), Value::Number(0.125));
        assert_eq!(
            v(&d, "description", &[]),
            Value::Text("it's # not a comment".into())
        );
        assert_eq!(v(&d, "d_p0", &[2]), Value::Number(4e-3));
        assert_eq!(d.keys["d_p0"][&vec![2]].line, 7);
    }

    #[test]
    fn gui_lines_join_and_stay_out_of_the_keys() {
        let d = parse_deck(
            "kn = 1 #!MFIX-GUI eq{float(2/7)}\n#!MFIX-GUI psd = {\"a\":\n#!MFIX-GUI   1}\n#!MFIX-GUI author = me\n",
            "t.mfx",
        )
        .unwrap();
        assert_eq!(d.gui["psd"].0, "{\"a\": 1}");
        assert_eq!(d.gui["author"].0, "me");
        assert_eq!(d.keys.len(), 1);
    }

    #[test]
    fn errors_name_the_line() {
        let e = parse_deck("kn = 1\nkt_fac = \n", "t.mfx").unwrap_err();
        assert!(e.to_string().contains("t.mfx:2"), "{e}");
        let e = parse_deck("kn = 1\n\nkn = 2\n", "t.mfx").unwrap_err();
        assert!(e.to_string().contains("lines 1 and 3"), "{e}");
        let e = parse_deck("mew = 0.5\nd_p0(1 = 2\n", "t.mfx").unwrap_err();
        assert!(e.to_string().contains("t.mfx:2"), "{e}");
        let e = parse_deck("a = 'open\n", "t.mfx").unwrap_err();
        assert!(e.to_string().contains("unterminated"), "{e}");
        let e = parse_deck("kn = 1.0q3\n", "t.mfx").unwrap_err();
        assert!(e.to_string().contains("1.0q3"), "{e}");
    }
}
