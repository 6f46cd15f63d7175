//! The ASCII stream reader: tokens to [`Command`]s, with diagnostics and recovery.
//!
//! Recovery policy: an error inside one parameter's values (unknown type, bad number, wrong
//! count, `pointer` data) drops that parameter only; an error in the command's structure
//! (a missing handle, an unexpected token, a missing `]`) drops the command. Either way the
//! reader carries on at the next command keyword, so everything before and after applies.

use super::escape::unescape;
use super::lexer::{Lexer, Pos, StringError};
use super::typespec::parse_typespec;
use crate::arg::{Arg, Values, expected_len, layout_text};
use crate::command::{Command, CommandSink};
use crate::diagnostic::{Code, Diagnostic, Level, Location, Report};
use crate::input::{Encoding, decompressed};
use crate::nsi_str::NsiStr;
use crate::types::{Scalar, Type};
use std::fmt::Display;
use std::io::Read;
use std::sync::Arc;

/// Counts of what a read produced.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
pub struct ReadSummary {
    pub commands: usize,
    pub errors: usize,
    pub warnings: usize,
}

#[derive(Copy, Clone, PartialEq, Eq)]
enum Keyword {
    Begin,
    End,
    Create,
    Delete,
    Rename,
    SetAttribute,
    SetAttributeAtTime,
    DeleteAttribute,
    Connect,
    Disconnect,
    Evaluate,
    RenderControl,
}

fn keyword(word: &[u8]) -> Option<Keyword> {
    Some(match word {
        b"Begin" => Keyword::Begin,
        b"End" => Keyword::End,
        b"Create" => Keyword::Create,
        b"Delete" => Keyword::Delete,
        b"Rename" => Keyword::Rename,
        b"SetAttribute" => Keyword::SetAttribute,
        b"SetAttributeAtTime" => Keyword::SetAttributeAtTime,
        b"DeleteAttribute" => Keyword::DeleteAttribute,
        b"Connect" => Keyword::Connect,
        b"Disconnect" => Keyword::Disconnect,
        b"Evaluate" => Keyword::Evaluate,
        b"RenderControl" => Keyword::RenderControl,
        _ => return None,
    })
}

/// The command is dropped; the reader resynchronises.
struct Dropped;

/// Parsing of one scalar from a bare token.
trait Number: Sized + Copy {
    const KIND: &'static str;
    fn parse(s: &[u8]) -> Option<Self>;
    /// The number at the start of `s` and the bytes it takes. `parse(t)` succeeds exactly
    /// when `parse_prefix(t)` uses all of `t`, and then gives the same value.
    fn parse_prefix(s: &[u8]) -> Option<(Self, usize)>;
    /// Whether the value is an infinity (what a decimal beyond the type's range parses to).
    fn is_infinite(self) -> bool {
        false
    }
}

impl Number for f32 {
    const KIND: &'static str = "a number";
    fn parse(s: &[u8]) -> Option<f32> {
        fast_float2::parse(s).ok()
    }
    #[inline]
    fn parse_prefix(s: &[u8]) -> Option<(f32, usize)> {
        super::number::f32_prefix(s)
    }
    fn is_infinite(self) -> bool {
        f32::is_infinite(self)
    }
}

impl Number for f64 {
    const KIND: &'static str = "a number";
    fn parse(s: &[u8]) -> Option<f64> {
        fast_float2::parse(s).ok()
    }
    #[inline]
    fn parse_prefix(s: &[u8]) -> Option<(f64, usize)> {
        super::number::f64_prefix(s)
    }
    fn is_infinite(self) -> bool {
        f64::is_infinite(self)
    }
}

/// Whether a number token is written as a decimal (not `inf`, `nan` or `infinity`).
fn written_finite(s: &[u8]) -> bool {
    let digits = s.strip_prefix(b"-").or(s.strip_prefix(b"+")).unwrap_or(s);
    matches!(digits.first(), Some(b'0'..=b'9' | b'.'))
}

fn parse_int(s: &[u8]) -> Option<i64> {
    parse_int_prefix(s)
        .filter(|&(_, n)| n == s.len())
        .map(|(v, _)| v)
}

/// An optional sign and decimal digits at the start of `s`: the value and the bytes used.
#[inline]
fn parse_int_prefix(s: &[u8]) -> Option<(i64, usize)> {
    let (neg, start) = match s.first() {
        Some(b'-') => (true, 1),
        Some(b'+') => (false, 1),
        _ => (false, 0),
    };
    // The magnitude is accumulated unsigned so that i64::MIN, whose magnitude is no i64,
    // parses; the checked arithmetic bounds the width, so leading zeros do not count.
    let mut v: u64 = 0;
    let mut end = start;
    while let Some(&d) = s.get(end).filter(|d| d.is_ascii_digit()) {
        v = v.checked_mul(10)?.checked_add(u64::from(d - b'0'))?;
        end += 1;
    }
    if end == start {
        return None;
    }
    let v = if neg {
        0i64.checked_sub_unsigned(v)
    } else {
        i64::try_from(v).ok()
    }?;
    Some((v, end))
}

impl Number for i32 {
    const KIND: &'static str = "an integer";
    fn parse(s: &[u8]) -> Option<i32> {
        parse_int(s).and_then(|v| i32::try_from(v).ok())
    }
    #[inline]
    fn parse_prefix(s: &[u8]) -> Option<(i32, usize)> {
        parse_int_prefix(s).and_then(|(v, n)| Some((i32::try_from(v).ok()?, n)))
    }
}

impl Number for i64 {
    const KIND: &'static str = "an integer";
    fn parse(s: &[u8]) -> Option<i64> {
        parse_int(s)
    }
    #[inline]
    fn parse_prefix(s: &[u8]) -> Option<(i64, usize)> {
        parse_int_prefix(s)
    }
}

/// Whether a token starting with `b` may be a number. Keywords start with a letter, so a
/// token that passes cannot be the next command: the keyword lookup can be skipped.
#[inline]
fn starts_number(b: u8) -> bool {
    b.is_ascii_digit() || matches!(b, b'-' | b'+' | b'.')
}

/// Reads commands from an ASCII (or gzip-compressed ASCII) stream, one at a time.
pub struct Reader<'r> {
    lex: Lexer<'r>,
    source: Arc<str>,
    report: &'r dyn Report,
    summary: ReadSummary,
}

impl<'r> Reader<'r> {
    /// `source` names the input in diagnostics (a path, `<stdin>`, `<buffer>`).
    pub fn new(src: impl Read + 'r, source: &str, report: &'r dyn Report) -> Reader<'r> {
        let source: Arc<str> = Arc::from(source);
        let reader = |lex| Reader {
            lex,
            source: source.clone(),
            report,
            summary: ReadSummary::default(),
        };
        match decompressed(src) {
            Ok((Encoding::Binary, _)) => {
                let mut r = reader(Lexer::new(Box::new(std::io::empty())));
                r.error_at(
                    Pos { line: 1, column: 1 },
                    Code::UNSUPPORTED_FORMAT,
                    "this is a binary NSI stream (it starts with 0xcc); Nodal reads ASCII and gzip streams only so far".into(),
                );
                r
            }
            Ok((_, read)) => reader(Lexer::new(read)),
            Err(e) => {
                let mut r = reader(Lexer::new(Box::new(std::io::empty())));
                r.error_at(
                    Pos { line: 1, column: 1 },
                    Code::IO,
                    format!("cannot read: {e}"),
                );
                r
            }
        }
    }

    pub fn summary(&self) -> ReadSummary {
        self.summary
    }

    /// The size of the read buffer in bytes. It stays at 256 KiB whatever the stream's
    /// size, unless one token (a huge string) is longer; tests use this to prove that a
    /// stream is never loaded whole.
    pub fn buffer_capacity(&self) -> usize {
        self.lex.capacity()
    }

    fn location(&self, p: Pos) -> Location {
        Location {
            source: self.source.clone(),
            line: p.line,
            column: p.column,
        }
    }

    fn diag(&mut self, level: Level, p: Pos, code: Code, message: String) {
        match level {
            Level::Error => self.summary.errors += 1,
            Level::Warning => self.summary.warnings += 1,
            _ => {}
        }
        let loc = self.location(p);
        self.report
            .report(Diagnostic::new(level, code, message).at(Some(&loc)));
    }

    fn error_at(&mut self, p: Pos, code: Code, message: String) {
        self.diag(Level::Error, p, code, message);
    }

    /// The position of the next token, past whitespace and comments: where a diagnostic
    /// about that token must point.
    fn next_pos(&mut self) -> Pos {
        self.lex.peek();
        self.lex.pos()
    }

    fn error(&mut self, code: Code, message: String) {
        let p = self.lex.pos();
        self.error_at(p, code, message);
    }

    /// Describes the token at the cursor, for "expected X, found Y" messages.
    fn describe_next(&mut self) -> String {
        match self.lex.peek() {
            None => "the end of the input".into(),
            Some(b'"') => "a string".into(),
            Some(b'[') => "'['".into(),
            Some(b']') => "']'".into(),
            Some(_) => {
                let w = self.lex.peek_bare();
                let shown: Vec<u8> = w.iter().copied().take(40).collect();
                format!("'{}'", String::from_utf8_lossy(&shown).escape_debug())
            }
        }
    }

    fn next_is_keyword(&mut self) -> bool {
        match self.lex.peek() {
            None | Some(b'"' | b'[' | b']') => false,
            Some(_) => keyword(self.lex.peek_bare()).is_some(),
        }
    }

    /// Reads a string token at the cursor (which is `"`). Reports an unterminated string.
    fn string_token(&mut self) -> Result<NsiStr, Dropped> {
        let start = self.lex.pos();
        match self.lex.string_raw() {
            Ok(raw) => {
                // Most strings have no escapes: they need no second copy.
                if memchr::memchr(b'\\', &raw).is_none() {
                    return Ok(NsiStr::from(raw));
                }
                let (s, unknown) = unescape(&raw);
                if !unknown.is_empty() {
                    self.diag(
                        Level::Warning,
                        start,
                        Code::BAD_ESCAPE,
                        format!("unknown escape sequence in string: the escaped byte is kept ({} time(s))", unknown.len()),
                    );
                }
                Ok(NsiStr::from(s))
            }
            Err(StringError::Unterminated) => {
                self.error_at(
                    start,
                    Code::UNTERMINATED_STRING,
                    "unterminated string (no closing '\"')".into(),
                );
                Err(Dropped)
            }
        }
    }

    /// `what` is only formatted for an error, so that callers can pass `format_args!`.
    fn expect_string(&mut self, command: &str, what: impl Display) -> Result<NsiStr, Dropped> {
        if self.lex.peek() == Some(b'"') {
            return self.string_token();
        }
        let found = self.describe_next();
        self.error(
            Code::UNEXPECTED_TOKEN,
            format!("{command}: expected {what} (a quoted string), found {found}"),
        );
        Err(Dropped)
    }

    fn expect_number<T: Number>(
        &mut self,
        command: &str,
        what: impl Display,
    ) -> Result<T, Dropped> {
        match self.lex.peek() {
            Some(b)
                if !matches!(b, b'"' | b'[' | b']')
                    && (starts_number(b) || !self.next_is_keyword()) =>
            {
                let p = self.lex.pos();
                let v = self
                    .lex
                    .bare(|s| T::parse(s).ok_or_else(|| String::from_utf8_lossy(s).into_owned()));
                v.map_err(|text| {
                    self.error_at(
                        p,
                        Code::BAD_NUMBER,
                        format!("{command}: {what} must be {}, found '{text}'", T::KIND),
                    );
                    Dropped
                })
            }
            _ => {
                let found = self.describe_next();
                self.error(
                    Code::UNEXPECTED_TOKEN,
                    format!("{command}: expected {what}, found {found}"),
                );
                Err(Dropped)
            }
        }
    }

    /// Skips tokens up to the next command keyword (or the end of the input).
    fn resync(&mut self) {
        loop {
            match self.lex.peek() {
                None => return,
                Some(b'"') => {
                    // An unterminated string here is reported: it may explain what follows.
                    let _ = self.string_token();
                }
                Some(b'[' | b']') => self.lex.bump(),
                Some(_) => {
                    if self.next_is_keyword() {
                        return;
                    }
                    self.lex.bare(|_| ());
                }
            }
        }
    }

    /// The next command, or `None` at the end of the input. Errors are reported to the
    /// reporter and skipped.
    pub fn next_command(&mut self) -> Option<(Command, Location)> {
        loop {
            let b = match self.lex.peek() {
                Some(b) => b,
                None => {
                    if let Some(e) = self.lex.take_io_error() {
                        self.error(Code::IO, format!("read error: {e}"));
                    }
                    return None;
                }
            };
            let at = self.lex.pos();
            if matches!(b, b'"' | b'[' | b']') {
                let found = self.describe_next();
                self.error_at(
                    at,
                    Code::UNEXPECTED_TOKEN,
                    format!("expected a command, found {found}"),
                );
                if b == b'"' {
                    let _ = self.string_token();
                } else {
                    self.lex.bump();
                }
                self.resync();
                continue;
            }
            let word = self.lex.bare(|w| w.to_vec());
            let Some(kw) = keyword(&word) else {
                let shown: Vec<u8> = word.iter().copied().take(40).collect();
                self.error_at(
                    at,
                    Code::UNKNOWN_COMMAND,
                    format!(
                        "unknown command '{}'",
                        String::from_utf8_lossy(&shown).escape_debug()
                    ),
                );
                self.resync();
                continue;
            };
            match self.command_body(kw, &word) {
                Ok(c) => {
                    self.summary.commands += 1;
                    return Some((c, self.location(at)));
                }
                Err(Dropped) => self.resync(),
            }
        }
    }

    fn command_body(&mut self, kw: Keyword, word: &[u8]) -> Result<Command, Dropped> {
        let name = String::from_utf8_lossy(word).into_owned();
        let n = name.as_str();
        Ok(match kw {
            Keyword::Begin => Command::Begin {
                args: self.params(n)?,
            },
            Keyword::End => Command::End,
            Keyword::Create => Command::Create {
                handle: self.expect_string(n, "the handle")?,
                node_type: self.expect_string(n, "the node type")?,
                args: self.params(n)?,
            },
            Keyword::Delete => Command::Delete {
                handle: self.expect_string(n, "the handle")?,
                args: self.params(n)?,
            },
            Keyword::Rename => Command::Rename {
                from: self.expect_string(n, "the old handle")?,
                to: self.expect_string(n, "the new handle")?,
                args: self.params(n)?,
            },
            Keyword::SetAttribute => Command::SetAttribute {
                handle: self.expect_string(n, "the handle")?,
                args: self.params(n)?,
            },
            Keyword::SetAttributeAtTime => Command::SetAttributeAtTime {
                handle: self.expect_string(n, "the handle")?,
                time: self.expect_number::<f64>(n, "the time")?,
                args: self.params(n)?,
            },
            Keyword::DeleteAttribute => Command::DeleteAttribute {
                handle: self.expect_string(n, "the handle")?,
                name: self.expect_string(n, "the attribute name")?,
            },
            Keyword::Connect => Command::Connect {
                from: self.expect_string(n, "the source handle")?,
                from_attr: self.expect_string(n, "the source attribute")?,
                to: self.expect_string(n, "the destination handle")?,
                to_attr: self.expect_string(n, "the destination attribute")?,
                args: self.params(n)?,
            },
            Keyword::Disconnect => Command::Disconnect {
                from: self.expect_string(n, "the source handle")?,
                from_attr: self.expect_string(n, "the source attribute")?,
                to: self.expect_string(n, "the destination handle")?,
                to_attr: self.expect_string(n, "the destination attribute")?,
            },
            Keyword::Evaluate => Command::Evaluate {
                args: self.params(n)?,
            },
            Keyword::RenderControl => Command::RenderControl {
                args: self.params(n)?,
            },
        })
    }

    /// Parameter triples, up to the first token that is not a quoted string: the next
    /// command, or something the command loop then reports.
    fn params(&mut self, command: &str) -> Result<Vec<Arg>, Dropped> {
        let mut args = Vec::new();
        while self.lex.peek() == Some(b'"') {
            if let Some(a) = self.param(command)? {
                args.push(a);
            }
        }
        Ok(args)
    }

    /// One `"name" "type" count values` triple. `Ok(None)`: reported and dropped.
    fn param(&mut self, command: &str) -> Result<Option<Arg>, Dropped> {
        let name = self.string_token()?;
        let shown = name.lossy().into_owned();
        let type_at = self.next_pos();
        let typestr = self.expect_string(command, format_args!("the type of \"{shown}\""))?;
        let count_at = self.next_pos();
        let count = self.expect_number::<i64>(command, format_args!("the count of \"{shown}\""));
        let spec = parse_typespec(typestr.as_bytes());
        let (spec, count) = match (spec, count) {
            (Err(msg), _) => {
                self.error_at(
                    type_at,
                    Code::UNKNOWN_TYPE,
                    format!("parameter \"{shown}\": {msg}; parameter ignored"),
                );
                self.skip_values(&shown)?;
                return Ok(None);
            }
            (Ok(_), Err(Dropped)) => {
                self.skip_values(&shown)?;
                return Ok(None);
            }
            (Ok(spec), Ok(c)) if c < 0 => {
                let _ = spec;
                self.error_at(
                    count_at,
                    Code::BAD_COUNT,
                    format!("parameter \"{shown}\": negative count {c}"),
                );
                self.skip_values(&shown)?;
                return Ok(None);
            }
            (Ok(spec), Ok(c)) => (spec, c as u64),
        };
        if spec.ty == Type::Pointer {
            self.error_at(
                type_at,
                Code::POINTER_IN_STREAM,
                format!("parameter \"{shown}\": pointer data cannot be carried by a stream; parameter ignored"),
            );
            self.skip_values(&shown)?;
            return Ok(None);
        }
        let al = spec.array_length.unwrap_or(1);
        let layout = layout_text(spec.ty, count as usize, spec.array_length);
        let Some(expected) = usize::try_from(count)
            .ok()
            .and_then(|c| expected_len(spec.ty, c, al))
        else {
            self.error_at(
                count_at,
                Code::BAD_COUNT,
                format!("parameter \"{shown}\": count {count} is too large"),
            );
            self.skip_values(&shown)?;
            return Ok(None);
        };
        let values_at = self.next_pos();
        let values = match spec.ty.scalar() {
            Scalar::F32 => self
                .values::<f32>(expected, &shown)?
                .map(|v| Values::F32(v.into())),
            Scalar::F64 => self
                .values::<f64>(expected, &shown)?
                .map(|v| Values::F64(v.into())),
            Scalar::I32 => self
                .values::<i32>(expected, &shown)?
                .map(|v| Values::I32(v.into())),
            Scalar::I64 => self
                .values::<i64>(expected, &shown)?
                .map(|v| Values::I64(v.into())),
            Scalar::String => self
                .strings(expected, &shown)?
                .map(|v| Values::String(v.into())),
            Scalar::Pointer => unreachable!("pointer types are rejected above"),
        };
        let Some(values) = values else {
            return Ok(None);
        };
        if values.len() < expected {
            self.error_at(
                values_at,
                Code::MISSING_VALUES,
                format!(
                    "parameter \"{shown}\": declared {layout}, which needs {expected} values, but {} were given; parameter ignored",
                    values.len()
                ),
            );
            return Ok(None);
        }
        match Arg::with_layout(
            name,
            spec.ty,
            count as usize,
            spec.array_length,
            spec.flags,
            values,
        ) {
            Ok(a) => Ok(Some(a)),
            Err(e) => {
                self.error_at(
                    values_at,
                    Code::INVALID_ARGUMENT,
                    format!("{e}; parameter ignored"),
                );
                Ok(None)
            }
        }
    }

    fn extra_values(&mut self, at: Pos, shown: &str, expected: usize, found: usize) {
        self.diag(
            Level::Warning,
            at,
            Code::EXTRA_VALUES,
            format!("parameter \"{shown}\": {found} values given but the declared count needs {expected}; the extra values are ignored"),
        );
    }

    /// Numeric values (`None`: reported, the parameter is dropped): a bracketed list, or bare numbers (one, or up to `expected`).
    fn values<T: Number>(
        &mut self,
        expected: usize,
        shown: &str,
    ) -> Result<Option<Vec<T>>, Dropped> {
        let at = self.next_pos();
        let mut out: Vec<T> = Vec::with_capacity(expected.min(1 << 16));
        let mut bad = false;
        let mut found = 0usize;
        // Decimals too large for the type: they parse to infinity, which is said once.
        let overflowed = std::cell::Cell::new(0usize);
        let note = |s: &[u8], v: &T| {
            if v.is_infinite() && written_finite(s) {
                overflowed.set(overflowed.get() + 1);
            }
        };
        let prefix = |s: &[u8]| {
            let r = T::parse_prefix(s);
            if let Some((v, n)) = &r {
                note(&s[..*n], v);
            }
            r
        };
        let parse = |s: &[u8]| {
            let r = T::parse(s);
            if let Some(v) = &r {
                note(s, v);
            }
            r.ok_or_else(|| String::from_utf8_lossy(s).into_owned())
        };
        match self.lex.peek() {
            Some(b'[') => {
                self.lex.bump();
                loop {
                    found += self.lex.numbers(&mut out, expected, prefix);
                    match self.lex.peek() {
                        Some(b']') => {
                            self.lex.bump();
                            break;
                        }
                        Some(b'[' | b'"') | None => return self.unclosed(shown),
                        Some(b) => {
                            if !starts_number(b) && self.next_is_keyword() {
                                return self.unclosed(shown);
                            }
                            let p = self.lex.pos();
                            let v = self.lex.bare(parse);
                            found += 1;
                            match v {
                                Ok(v) if out.len() < expected => out.push(v),
                                Ok(_) => {}
                                Err(text) => {
                                    if !bad {
                                        self.error_at(
                                            p,
                                            Code::BAD_NUMBER,
                                            format!("parameter \"{shown}\": expected {}, found '{text}'; parameter ignored", T::KIND),
                                        );
                                    }
                                    bad = true;
                                }
                            }
                        }
                    }
                }
            }
            Some(b) if b != b'"' && b != b']' && (starts_number(b) || !self.next_is_keyword()) => {
                // Bare values: 3Delight writes a lone scalar without brackets.
                while found < expected.max(1) {
                    match self.lex.peek() {
                        Some(b)
                            if b != b'"'
                                && b != b'['
                                && b != b']'
                                && (starts_number(b) || !self.next_is_keyword()) => {}
                        _ => break,
                    }
                    let p = self.lex.pos();
                    match self.lex.bare(parse) {
                        Ok(v) => {
                            // A count of 0 still takes one bare value, as an extra.
                            if out.len() < expected {
                                out.push(v);
                            }
                            found += 1;
                        }
                        Err(text) => {
                            self.error_at(
                                p,
                                Code::BAD_NUMBER,
                                format!("parameter \"{shown}\": expected {}, found '{text}'; parameter ignored", T::KIND),
                            );
                            return Ok(None);
                        }
                    }
                }
            }
            _ => {
                let what = self.describe_next();
                self.error(
                    Code::UNEXPECTED_TOKEN,
                    format!("parameter \"{shown}\": expected values, found {what}"),
                );
                return Err(Dropped);
            }
        }
        if bad {
            return Ok(None);
        }
        if found > expected {
            self.extra_values(at, shown, expected, found);
        }
        if overflowed.get() > 0 {
            self.diag(
                Level::Warning,
                at,
                Code::BAD_NUMBER,
                format!(
                    "parameter \"{shown}\": {} value(s) beyond the range of the type (such as 1e40 for a float), read as infinity",
                    overflowed.get()
                ),
            );
        }
        Ok(Some(out))
    }

    /// String values: a bracketed list or one bare string.
    fn strings(&mut self, expected: usize, shown: &str) -> Result<Option<Vec<NsiStr>>, Dropped> {
        let at = self.next_pos();
        let mut out = Vec::with_capacity(expected.min(1 << 12));
        let mut found = 0usize;
        let mut bad = false;
        match self.lex.peek() {
            Some(b'"') => {
                let s = self.string_token()?;
                if expected > 0 {
                    out.push(s);
                }
                found = 1;
            }
            Some(b'[') => {
                self.lex.bump();
                loop {
                    match self.lex.peek() {
                        Some(b']') => {
                            self.lex.bump();
                            break;
                        }
                        Some(b'"') => {
                            let s = self.string_token()?;
                            found += 1;
                            if out.len() < expected {
                                out.push(s);
                            }
                        }
                        Some(b'[') | None => return self.unclosed(shown),
                        Some(_) => {
                            if self.next_is_keyword() {
                                return self.unclosed(shown);
                            }
                            let p = self.lex.pos();
                            let text = self.lex.bare(|s| String::from_utf8_lossy(s).into_owned());
                            if !bad {
                                self.error_at(
                                    p,
                                    Code::UNEXPECTED_TOKEN,
                                    format!("parameter \"{shown}\": expected a quoted string, found '{text}'; parameter ignored"),
                                );
                            }
                            bad = true;
                        }
                    }
                }
            }
            Some(b) if b != b']' && !self.next_is_keyword() => {
                // A bare number or word: like a bad number, it drops this parameter only.
                let p = self.lex.pos();
                let text = self.lex.bare(|s| String::from_utf8_lossy(s).into_owned());
                self.error_at(
                    p,
                    Code::UNEXPECTED_TOKEN,
                    format!("parameter \"{shown}\": expected a quoted string, found '{text}'; parameter ignored"),
                );
                return Ok(None);
            }
            _ => {
                let what = self.describe_next();
                self.error(
                    Code::UNEXPECTED_TOKEN,
                    format!("parameter \"{shown}\": expected string values, found {what}"),
                );
                return Err(Dropped);
            }
        }
        if bad {
            return Ok(None);
        }
        if found > expected {
            self.extra_values(at, shown, expected, found);
        }
        Ok(Some(out))
    }

    fn unclosed<T>(&mut self, shown: &str) -> Result<T, Dropped> {
        // A '[' inside a list is more likely a nested list than a missing ']'.
        if self.lex.peek() == Some(b'[') {
            self.error(
                Code::UNEXPECTED_TOKEN,
                format!("parameter \"{shown}\": '[' inside a value list (lists do not nest); command dropped"),
            );
            return Err(Dropped);
        }
        let found = self.describe_next();
        self.error(
            Code::UNEXPECTED_END,
            format!("parameter \"{shown}\": missing ']' before {found}; command dropped"),
        );
        Err(Dropped)
    }

    /// Skips the values of a parameter that is being ignored.
    fn skip_values(&mut self, shown: &str) -> Result<(), Dropped> {
        match self.lex.peek() {
            Some(b'[') => {
                self.lex.bump();
                loop {
                    match self.lex.peek() {
                        Some(b']') => {
                            self.lex.bump();
                            return Ok(());
                        }
                        Some(b'"') => {
                            self.string_token()?;
                        }
                        Some(b'[') | None => return self.unclosed(shown),
                        Some(_) => {
                            if self.next_is_keyword() {
                                return self.unclosed(shown);
                            }
                            self.lex.bare(|_| ());
                        }
                    }
                }
            }
            Some(b'"') => self.string_token().map(|_| ()),
            Some(b']') | None => Ok(()),
            Some(_) => {
                if !self.next_is_keyword() {
                    self.lex.bare(|_| ());
                }
                Ok(())
            }
        }
    }
}

impl Iterator for Reader<'_> {
    type Item = (Command, Location);
    fn next(&mut self) -> Option<(Command, Location)> {
        self.next_command()
    }
}

/// Reads a whole stream into `sink`, reporting diagnostics to `report`.
pub fn read_stream(
    src: impl Read,
    source: &str,
    sink: &mut dyn CommandSink,
    report: &dyn Report,
) -> ReadSummary {
    let mut reader = Reader::new(src, source, report);
    while let Some((cmd, loc)) = reader.next_command() {
        sink.command(cmd, Some(&loc));
    }
    reader.summary()
}
