//! The `.oso` scanner, mirroring OSL's `osolex.l`:
//!
//! - lines matter: a newline is a token, `\` before a newline joins lines, `#` comments run to
//!   the end of the line (oslc's `# file:line` source echoes are comments);
//! - `param`, `oparam`, `local`, `temp`, `global` and `const` at the start of a line switch to
//!   declaration mode, where the type words are keywords; `code` at the start of a line
//!   switches back, so that `color` or `matrix` can be opcode names;
//! - a hint `%name{...}` is one token, scanned string-aware: a string inside it may hold `}`,
//!   `,` or `%`;
//! - `%preprocessed_source` followed by a newline ends the file (`oslc --embed-source`).
//!
//! Unlike flex, a comment does not swallow its newline, so comment-only lines become blank
//! lines (the parser skips those) and line numbers count every line of the file.

use std::sync::Arc;

use super::errors::{ErrorKind, OsoError};
use super::escape::unescape;
use super::hints::{Hint, HintArg};
use super::symbols::SymKind;
use super::types::BaseType;
use super::values::Literal;

#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Keyword {
    Closure,
    Struct,
    Type(BaseType),
}

#[derive(Clone, Debug, PartialEq)]
pub enum Tok<'a> {
    Ident(&'a str),
    Lit(Literal),
    Hint(Hint),
    /// A declaration keyword at the start of a line.
    SymType(SymKind),
    /// `code` at the start of a line.
    Code,
    /// A type word in declaration mode.
    Keyword(Keyword),
    /// Any other single byte (`[`, `]`, `:`, or something the grammar rejects).
    Punct(u8),
    Newline,
    Eof,
}

impl Tok<'_> {
    /// For messages: what the parser found instead of what it wanted.
    pub fn describe(&self) -> String {
        match self {
            Tok::Ident(s) => format!("identifier `{s}`"),
            Tok::Lit(Literal::Int(v)) => format!("integer {v}"),
            Tok::Lit(Literal::Float(v)) => format!("float {v}"),
            Tok::Lit(Literal::Str(s)) => format!("string {s:?}"),
            Tok::Hint(h) => format!("hint {}", h.text),
            Tok::SymType(k) => format!("`{}`", k.keyword()),
            Tok::Code => "`code`".to_string(),
            Tok::Keyword(Keyword::Closure) => "`closure`".to_string(),
            Tok::Keyword(Keyword::Struct) => "`struct`".to_string(),
            Tok::Keyword(Keyword::Type(t)) => format!("`{}`", t.keyword()),
            Tok::Punct(c) if c.is_ascii_graphic() => format!("`{}`", *c as char),
            Tok::Punct(c) => format!("byte 0x{c:02x}"),
            Tok::Newline => "end of line".to_string(),
            Tok::Eof => "end of file".to_string(),
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Token<'a> {
    pub tok: Tok<'a>,
    pub line: u32,
    pub col: u32,
}

pub struct Lexer<'a> {
    src: &'a [u8],
    pos: usize,
    line: u32,
    line_start: usize,
    decl: bool,
    file: Arc<str>,
    /// From the `# Compiled by oslc X.Y.Z` comment.
    pub compiled_by: Option<String>,
    /// The text after `%preprocessed_source`.
    pub embedded_source: Option<String>,
}

fn is_ident_start(b: u8) -> bool {
    b.is_ascii_alphabetic() || b == b'_' || b == b'$'
}

fn is_ident_char(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b == b'_' || b == b'$' || b == b'.'
}

fn digits(src: &[u8], from: usize) -> usize {
    src[from.min(src.len())..]
        .iter()
        .take_while(|b| b.is_ascii_digit())
        .count()
}

/// The longest number at `i` (osolex's INTEGER and FLT), as (end, is_float).
fn scan_number(src: &[u8], i: usize) -> Option<(usize, bool)> {
    let mut j = i;
    if matches!(src.get(j), Some(b'+' | b'-')) {
        j += 1;
    }
    let d1 = digits(src, j);
    let k = j + d1;
    let exponent = |at: usize| -> Option<usize> {
        if !matches!(src.get(at), Some(b'e' | b'E')) {
            return None;
        }
        let mut e = at + 1;
        if matches!(src.get(e), Some(b'+' | b'-')) {
            e += 1;
        }
        let n = digits(src, e);
        (n > 0).then_some(e + n)
    };
    if src.get(k) == Some(&b'.') {
        let d2 = digits(src, k + 1);
        if d1 > 0 || d2 > 0 {
            let m = k + 1 + d2;
            return Some((exponent(m).unwrap_or(m), true));
        }
    }
    if d1 == 0 {
        return None;
    }
    Some(match exponent(k) {
        Some(e) => (e, true),
        None => (k, false),
    })
}

impl<'a> Lexer<'a> {
    pub fn new(src: &'a [u8], file: Arc<str>) -> Lexer<'a> {
        Lexer {
            src,
            pos: 0,
            line: 1,
            line_start: 0,
            decl: false,
            file,
            compiled_by: None,
            embedded_source: None,
        }
    }

    fn col(&self, at: usize) -> u32 {
        u32::try_from(at - self.line_start + 1).unwrap_or(u32::MAX)
    }

    fn err(&self, at: usize, message: String) -> OsoError {
        OsoError::new(
            &self.file,
            self.line,
            self.col(at),
            ErrorKind::Syntax,
            message,
        )
    }

    fn text(&self, from: usize, to: usize) -> &'a str {
        // Only called on identifier and number spans, which are ASCII.
        std::str::from_utf8(&self.src[from..to]).unwrap_or("")
    }

    fn newline_at(&mut self, after: usize) {
        self.line = self.line.saturating_add(1);
        self.line_start = after;
    }

    pub fn next_token(&mut self) -> Result<Token<'a>, OsoError> {
        loop {
            while matches!(
                self.src.get(self.pos),
                Some(b' ' | b'\t' | b'\x0b' | b'\x0c' | b'\r')
            ) {
                self.pos += 1;
            }
            let start = self.pos;
            let (line, col) = (self.line, self.col(start));
            let tok = |tok| Ok(Token { tok, line, col });
            let Some(&c) = self.src.get(start) else {
                return tok(Tok::Eof);
            };
            match c {
                b'\\'
                    if self.src[start + 1..].starts_with(b"\n")
                        || self.src[start + 1..].starts_with(b"\r\n") =>
                {
                    let nl = start + 1 + usize::from(self.src[start + 1] == b'\r');
                    self.pos = nl + 1;
                    self.newline_at(self.pos);
                }
                b'#' => {
                    let end = memchr_newline(self.src, start);
                    let text = String::from_utf8_lossy(&self.src[start + 1..end]);
                    if self.compiled_by.is_none()
                        && let Some(v) = text.trim().strip_prefix("Compiled by ")
                    {
                        self.compiled_by = Some(v.trim().to_string());
                    }
                    self.pos = end;
                }
                b'\n' => {
                    self.pos += 1;
                    self.newline_at(self.pos);
                    return tok(Tok::Newline);
                }
                b'"' => {
                    let (s, end) = self.scan_string(start)?;
                    self.pos = end;
                    return tok(Tok::Lit(Literal::Str(s)));
                }
                b'%' => return self.hint(start).map(|t| Token { tok: t, line, col }),
                _ if is_ident_start(c) => {
                    let end = start
                        + self.src[start..]
                            .iter()
                            .take_while(|b| is_ident_char(**b))
                            .count();
                    self.pos = end;
                    let word = self.text(start, end);
                    return tok(self.classify(word, start == self.line_start));
                }
                b'0'..=b'9' | b'+' | b'-' | b'.' => match scan_number(self.src, start) {
                    Some((end, is_float)) => {
                        self.pos = end;
                        return tok(Tok::Lit(self.number(start, end, is_float)?));
                    }
                    None => {
                        self.pos += 1;
                        return tok(Tok::Punct(c));
                    }
                },
                _ => {
                    self.pos += 1;
                    return tok(Tok::Punct(c));
                }
            }
        }
    }

    fn classify(&mut self, word: &'a str, at_line_start: bool) -> Tok<'a> {
        if at_line_start {
            if let Some(kind) = SymKind::from_keyword(word) {
                self.decl = true;
                return Tok::SymType(kind);
            }
            if word == "code" {
                self.decl = false;
                return Tok::Code;
            }
        }
        if self.decl {
            match word {
                "closure" => return Tok::Keyword(Keyword::Closure),
                "struct" => return Tok::Keyword(Keyword::Struct),
                _ => {
                    if let Some(t) = BaseType::from_keyword(word) {
                        return Tok::Keyword(Keyword::Type(t));
                    }
                }
            }
        }
        Tok::Ident(word)
    }

    fn number(&self, start: usize, end: usize, is_float: bool) -> Result<Literal, OsoError> {
        let text = self.text(start, end);
        if is_float {
            text.parse::<f32>()
                .map(Literal::Float)
                .map_err(|_| self.err(start, format!("bad float literal `{text}`")))
        } else {
            text.parse::<i64>()
                .map(Literal::Int)
                .map_err(|_| self.err(start, format!("integer literal `{text}` is out of range")))
        }
    }

    /// A double-quoted string at `start`; escapes may not continue it onto the next line.
    fn scan_string(&self, start: usize) -> Result<(String, usize), OsoError> {
        let mut i = start + 1;
        loop {
            match self.src.get(i) {
                Some(b'"') => return Ok((unescape(&self.src[start + 1..i]), i + 1)),
                Some(b'\\') if !matches!(self.src.get(i + 1), None | Some(b'\n')) => i += 2,
                None | Some(b'\n') => {
                    return Err(self.err(start, "unterminated string".to_string()));
                }
                Some(_) => i += 1,
            }
        }
    }

    fn hint(&mut self, start: usize) -> Result<Tok<'a>, OsoError> {
        let name_start = start + 1;
        if !self.src.get(name_start).is_some_and(|b| is_ident_start(*b)) {
            self.pos = start + 1;
            return Ok(Tok::Punct(b'%'));
        }
        let name_end = name_start
            + self.src[name_start..]
                .iter()
                .take_while(|b| is_ident_char(**b))
                .count();
        let name = self.text(name_start, name_end);
        let rest = &self.src[name_end..];
        if name == "preprocessed_source"
            && (rest.is_empty() || rest.starts_with(b"\n") || rest.starts_with(b"\r\n"))
        {
            let body = rest
                .iter()
                .position(|b| *b == b'\n')
                .map_or(&[][..], |i| &rest[i + 1..]);
            self.embedded_source = Some(String::from_utf8_lossy(body).into_owned());
            self.pos = self.src.len();
            return Ok(Tok::Eof);
        }
        let mut args = None;
        let mut end = name_end;
        if rest.starts_with(b"{") {
            let (items, e) = self.hint_body(name, name_end)?;
            args = Some(items);
            end = e;
        }
        self.pos = end;
        Ok(Tok::Hint(Hint {
            name: name.to_string(),
            args,
            text: String::from_utf8_lossy(&self.src[start..end]).into_owned(),
            line: self.line,
            col: self.col(start),
        }))
    }

    /// The `{...}` of a hint at `open`: literals or identifiers (with an optional `[n]`),
    /// separated by commas, with no spaces — osolex's HINTPATTERN.
    fn hint_body(&self, name: &str, open: usize) -> Result<(Vec<HintArg>, usize), OsoError> {
        let mut items = Vec::new();
        let mut i = open + 1;
        if self.src.get(i) == Some(&b'}') {
            return Ok((items, i + 1));
        }
        let bad = |at: usize, what: &str| {
            let found = match self.src.get(at) {
                None => "end of file".to_string(),
                Some(b'\n') => "end of line".to_string(),
                Some(b) if b.is_ascii_graphic() => format!("`{}`", *b as char),
                Some(b) => format!("byte 0x{b:02x}"),
            };
            self.err(
                at,
                format!("malformed hint %{name}: expected {what}, found {found}"),
            )
        };
        loop {
            let c = self.src.get(i).copied();
            match c {
                Some(b'"') => {
                    let (s, e) = self.scan_string(i)?;
                    items.push(HintArg::Literal(Literal::Str(s)));
                    i = e;
                }
                Some(c) if is_ident_start(c) => {
                    let mut e = i + self.src[i..]
                        .iter()
                        .take_while(|b| is_ident_char(**b))
                        .count();
                    if self.src.get(e) == Some(&b'[') {
                        let mut k = e + 1;
                        if matches!(self.src.get(k), Some(b'+' | b'-')) {
                            k += 1;
                        }
                        let n = digits(self.src, k);
                        if (n > 0 || k == e + 1) && self.src.get(k + n) == Some(&b']') {
                            e = k + n + 1;
                        }
                    }
                    items.push(HintArg::Ident(self.text(i, e).to_string()));
                    i = e;
                }
                Some(b'0'..=b'9' | b'+' | b'-' | b'.') => match scan_number(self.src, i) {
                    Some((e, is_float)) => {
                        items.push(HintArg::Literal(self.number(i, e, is_float)?));
                        i = e;
                    }
                    None => return Err(bad(i, "a literal or identifier")),
                },
                _ => return Err(bad(i, "a literal or identifier")),
            }
            match self.src.get(i) {
                Some(b',') => i += 1,
                Some(b'}') => return Ok((items, i + 1)),
                _ => return Err(bad(i, "`,` or `}`")),
            }
        }
    }
}

fn memchr_newline(src: &[u8], from: usize) -> usize {
    src[from..]
        .iter()
        .position(|b| *b == b'\n')
        .map_or(src.len(), |i| from + i)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lex(src: &str) -> Vec<Tok<'_>> {
        let mut lx = Lexer::new(src.as_bytes(), Arc::from("t.oso"));
        let mut out = Vec::new();
        loop {
            let t = lx.next_token().unwrap();
            if t.tok == Tok::Eof {
                return out;
            }
            out.push(t.tok);
        }
    }

    fn lex_err(src: &str) -> OsoError {
        let mut lx = Lexer::new(src.as_bytes(), Arc::from("t.oso"));
        loop {
            match lx.next_token() {
                Ok(t) if t.tok == Tok::Eof => panic!("no error in {src:?}"),
                Ok(_) => {}
                Err(e) => return e,
            }
        }
    }

    #[test]
    fn numbers_take_the_longest_match() {
        use Literal::*;
        assert_eq!(
            lex("1 -2 +3 1.5 .5 1. 2e3 -1.5e-2 1e"),
            vec![
                Tok::Lit(Int(1)),
                Tok::Lit(Int(-2)),
                Tok::Lit(Int(3)),
                Tok::Lit(Float(1.5)),
                Tok::Lit(Float(0.5)),
                Tok::Lit(Float(1.0)),
                Tok::Lit(Float(2000.0)),
                Tok::Lit(Float(-0.015)),
                Tok::Lit(Int(1)),
                Tok::Ident("e"),
            ]
        );
        assert_eq!(lex("- ."), vec![Tok::Punct(b'-'), Tok::Punct(b'.')]);
    }

    #[test]
    fn identifiers_allow_dollar_and_dot() {
        assert_eq!(
            lex("$tmp3 ___345_i SS_out.bsdf"),
            vec![
                Tok::Ident("$tmp3"),
                Tok::Ident("___345_i"),
                Tok::Ident("SS_out.bsdf")
            ]
        );
    }

    #[test]
    fn declaration_mode_switches_at_line_starts() {
        let toks = lex("param color c\n\tcolor x\ncode m\n\tcolor $t\n");
        assert_eq!(
            toks,
            vec![
                Tok::SymType(SymKind::Param),
                Tok::Keyword(Keyword::Type(BaseType::Color)),
                Tok::Ident("c"),
                Tok::Newline,
                Tok::Keyword(Keyword::Type(BaseType::Color)),
                Tok::Ident("x"),
                Tok::Newline,
                Tok::Code,
                Tok::Ident("m"),
                Tok::Newline,
                Tok::Ident("color"),
                Tok::Ident("$t"),
                Tok::Newline,
            ]
        );
        // Not at the start of a line, or not the whole word: plain identifiers.
        assert_eq!(lex(" param"), vec![Tok::Ident("param")]);
        assert_eq!(lex("params"), vec![Tok::Ident("params")]);
        assert_eq!(lex("code.x"), vec![Tok::Ident("code.x")]);
    }

    #[test]
    fn comments_and_continuations() {
        let mut lx = Lexer::new(
            b"# Compiled by oslc 1.14.7.0\na \\\n b # c\nd",
            Arc::from("t"),
        );
        let mut toks = Vec::new();
        loop {
            let t = lx.next_token().unwrap();
            if t.tok == Tok::Eof {
                break;
            }
            toks.push((t.tok, t.line, t.col));
        }
        assert_eq!(
            toks,
            vec![
                (Tok::Newline, 1, 28),
                (Tok::Ident("a"), 2, 1),
                (Tok::Ident("b"), 3, 2),
                (Tok::Newline, 3, 7),
                (Tok::Ident("d"), 4, 1),
            ]
        );
        assert_eq!(lx.compiled_by.as_deref(), Some("oslc 1.14.7.0"));
    }

    #[test]
    fn strings_unescape() {
        assert_eq!(
            lex(r#""a\"b" "%d}" "100\%""#),
            vec![
                Tok::Lit(Literal::Str("a\"b".into())),
                Tok::Lit(Literal::Str("%d}".into())),
                Tok::Lit(Literal::Str("100\\%".into())),
            ]
        );
        let e = lex_err("x \"abc\ndef\"");
        assert_eq!((e.line, e.col), (1, 3));
        assert!(e.message.contains("unterminated string"), "{e}");
    }

    #[test]
    fn hints_are_string_aware() {
        let toks = lex(r#"%meta{string,help,"a } b, %d"} %read{2147483647,-1} %derivs %x{}"#);
        let Tok::Hint(h) = &toks[0] else { panic!() };
        assert_eq!(h.name, "meta");
        assert_eq!(h.text, r#"%meta{string,help,"a } b, %d"}"#);
        assert_eq!(
            h.args,
            Some(vec![
                HintArg::Ident("string".into()),
                HintArg::Ident("help".into()),
                HintArg::Literal(Literal::Str("a } b, %d".into())),
            ])
        );
        let Tok::Hint(r) = &toks[1] else { panic!() };
        assert_eq!(r.int_pair(), Ok((2147483647, -1)));
        let Tok::Hint(d) = &toks[2] else { panic!() };
        assert_eq!((d.name.as_str(), &d.args), ("derivs", &None));
        let Tok::Hint(x) = &toks[3] else { panic!() };
        assert_eq!(x.args, Some(vec![]));
    }

    #[test]
    fn hint_identifiers_keep_array_suffixes() {
        let toks = lex("%meta{float[3],v,1,2,3} %meta{string[],s,\"a\"}");
        let Tok::Hint(h) = &toks[0] else { panic!() };
        assert_eq!(
            h.args.as_ref().unwrap()[0],
            HintArg::Ident("float[3]".into())
        );
        let Tok::Hint(h) = &toks[1] else { panic!() };
        assert_eq!(
            h.args.as_ref().unwrap()[0],
            HintArg::Ident("string[]".into())
        );
    }

    #[test]
    fn malformed_hints_say_where() {
        let e = lex_err("  %read{1, 2}");
        assert_eq!((e.line, e.col), (1, 11));
        assert!(e.message.contains("malformed hint %read"), "{e}");
        let e = lex_err("%argrw{\"rw\"");
        assert!(
            e.message.contains("expected `,` or `}`, found end of file"),
            "{e}"
        );
        assert_eq!(lex("% x"), vec![Tok::Punct(b'%'), Tok::Ident("x")]);
    }

    #[test]
    fn preprocessed_source_ends_the_file() {
        let mut lx = Lexer::new(
            b"end\n%preprocessed_source\nshader a() {}\n",
            Arc::from("t"),
        );
        assert_eq!(lx.next_token().unwrap().tok, Tok::Ident("end"));
        assert_eq!(lx.next_token().unwrap().tok, Tok::Newline);
        assert_eq!(lx.next_token().unwrap().tok, Tok::Eof);
        assert_eq!(lx.embedded_source.as_deref(), Some("shader a() {}\n"));
        // With a body it is an ordinary hint.
        let toks = lex("%preprocessed_source{1}");
        assert!(matches!(&toks[0], Tok::Hint(h) if h.name == "preprocessed_source"));
    }

    #[test]
    fn integer_overflow_is_an_error() {
        let e = lex_err("99999999999999999999");
        assert!(e.message.contains("out of range"), "{e}");
    }
}
