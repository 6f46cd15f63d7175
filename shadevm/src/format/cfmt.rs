//! A C `printf` interpreter (glibc's behaviour) over the flat list of values
//! OSL pushes through varargs: `int`s, `double`s (promoted `float`s) and
//! `char*`s.
//!
//! OSL hands the rewritten format string straight to `vsnprintf`, so the
//! output is whatever C makes of it. Where C's behaviour is undefined (a value
//! of the wrong type for a conversion, too few values, `*` widths OSL never
//! passes, `%n`, ...) this returns a [`FormatError`] instead of guessing.

use super::{FormatError, MAX_PRECISION, MAX_WIDTH, float};

/// One vararg as C would receive it.
#[derive(Debug, Clone, Copy)]
pub(super) enum CValue<'a> {
    Int(i32),
    Double(f64),
    Str(&'a str),
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Length {
    Default,
    /// `h`: the int is printed as a `short` (C converts it; well defined).
    Short,
    /// `hh`: printed as a `char`.
    Char,
    /// `l ll L q j z Z t`: OSL still passes a 32-bit int or a double. C's
    /// behaviour would be undefined; the modifier is ignored (and `l` on a
    /// double is a no-op in C99 anyway).
    Ignored,
}

#[derive(Debug, Clone, Copy)]
struct Spec {
    minus: bool,
    plus: bool,
    space: bool,
    alt: bool,
    zero: bool,
    width: usize,
    prec: Option<usize>,
    len: Length,
    conv: u8,
}

fn err(message: String) -> FormatError {
    FormatError { message }
}

/// The text of the conversion spec `fmt[start..end]`, widened to a char
/// boundary so that a non-ASCII "conversion character" cannot split a char.
fn spec_text(fmt: &str, start: usize, mut end: usize) -> &str {
    end = end.min(fmt.len());
    while !fmt.is_char_boundary(end) {
        end += 1;
    }
    &fmt[start..end]
}

/// Parses the conversion spec starting at the `%` at `fmt[start]`; returns it
/// and the index just past its conversion character.
fn parse_spec(fmt: &str, start: usize) -> Result<(Spec, usize), FormatError> {
    let b = fmt.as_bytes();
    let mut i = start + 1;
    let mut s = Spec {
        minus: false,
        plus: false,
        space: false,
        alt: false,
        zero: false,
        width: 0,
        prec: None,
        len: Length::Default,
        conv: 0,
    };
    while let Some(&c) = b.get(i) {
        match c {
            b'-' => s.minus = true,
            b'+' => s.plus = true,
            b' ' => s.space = true,
            b'#' => s.alt = true,
            b'0' => s.zero = true,
            // Thousands grouping and locale digits: no-ops in the C locale.
            b'\'' | b'I' => {}
            _ => break,
        }
        i += 1;
    }
    let star = |i: usize| {
        err(format!(
            "'*' in format conversion '{}' is not supported: OSL passes no argument for it",
            spec_text(fmt, start, i + 1)
        ))
    };
    if b.get(i) == Some(&b'*') {
        return Err(star(i));
    }
    let (width, after) = parse_number(b, i);
    if b.get(after) == Some(&b'$') {
        return Err(err(format!(
            "positional argument in format conversion '{}' is not supported",
            spec_text(fmt, start, after + 1)
        )));
    }
    // Huge widths and precisions are clamped rather than allocating
    // gigabytes of padding for a shader's printf.
    s.width = width.min(MAX_WIDTH);
    i = after;
    if b.get(i) == Some(&b'.') {
        i += 1;
        if b.get(i) == Some(&b'*') {
            return Err(star(i));
        }
        let (prec, after) = parse_number(b, i);
        s.prec = Some(prec.min(MAX_PRECISION));
        i = after;
    }
    let rest = &b[i.min(b.len())..];
    let (len, skip) = match rest {
        [b'h', b'h', ..] => (Length::Char, 2),
        [b'h', ..] => (Length::Short, 1),
        [b'l', b'l', ..] => (Length::Ignored, 2),
        [b'l' | b'L' | b'q' | b'j' | b'z' | b'Z' | b't', ..] => (Length::Ignored, 1),
        _ => (Length::Default, 0),
    };
    s.len = len;
    i += skip;
    match b.get(i) {
        Some(&c) => {
            s.conv = c;
            Ok((s, i + 1))
        }
        None => Err(err(format!(
            "unterminated format conversion '{}' at the end of the format string",
            spec_text(fmt, start, i)
        ))),
    }
}

/// Decimal digits at `b[i..]`, saturating; returns the value and the index
/// after the digits.
fn parse_number(b: &[u8], mut i: usize) -> (usize, usize) {
    let mut n = 0usize;
    while let Some(&c) = b.get(i) {
        if !c.is_ascii_digit() {
            break;
        }
        n = n.saturating_mul(10).saturating_add(usize::from(c - b'0'));
        i += 1;
    }
    (n, i)
}

/// Formats `fmt` with `values` as glibc's `snprintf` does, appending to `out`.
pub(super) fn render(
    out: &mut String,
    fmt: &str,
    values: &[CValue<'_>],
) -> Result<(), FormatError> {
    let b = fmt.as_bytes();
    let mut i = 0;
    let mut next = 0;
    while i < b.len() {
        let Some(off) = fmt[i..].find('%') else {
            out.push_str(&fmt[i..]);
            break;
        };
        out.push_str(&fmt[i..i + off]);
        let start = i + off;
        let (spec, end) = parse_spec(fmt, start)?;
        let text = spec_text(fmt, start, end);
        i = start + text.len(); // a char boundary even after a bad conversion
        if spec.conv == b'%' {
            // glibc prints a '%' for "%%" even with flags or a width, and
            // takes no argument.
            out.push('%');
            continue;
        }
        let Some(&value) = values.get(next) else {
            return Err(err(format!(
                "Mismatch between format string and arguments: no value left for '{text}'"
            )));
        };
        next += 1;
        let wrong = |want: &str| {
            let got = match value {
                CValue::Int(_) => "an int",
                CValue::Double(_) => "a float",
                CValue::Str(_) => "a string",
            };
            err(format!(
                "format conversion '{text}' needs {want} but is given {got}"
            ))
        };
        match (spec.conv, value) {
            (b'd' | b'i', CValue::Int(v)) => int(out, &spec, v, true),
            (b'o' | b'u' | b'x' | b'X', CValue::Int(v)) => int(out, &spec, v, false),
            (b'd' | b'i' | b'o' | b'u' | b'x' | b'X', _) => return Err(wrong("an int")),
            (b'e' | b'E' | b'f' | b'F' | b'g' | b'G' | b'a' | b'A', CValue::Double(v)) => {
                double(out, &spec, v)
            }
            (b'e' | b'E' | b'f' | b'F' | b'g' | b'G' | b'a' | b'A', _) => {
                return Err(wrong("a float"));
            }
            (b'c' | b'm' | b'n' | b'p' | b'v', CValue::Double(v)) => {
                // OSL lets floats through with these letters; C's result
                // would be undefined, so they print as %f (see mod.rs).
                double(out, &Spec { conv: b'f', ..spec }, v)
            }
            (b's', CValue::Str(v)) => string(out, &spec, v),
            (b's', _) => return Err(wrong("a string")),
            (b'c' | b'C' | b'S' | b'p' | b'n' | b'm', _) => {
                return Err(err(format!(
                    "format conversion '{text}' is not supported for OSL values"
                )));
            }
            _ => {
                return Err(err(format!("unknown format conversion '{text}'")));
            }
        }
    }
    Ok(())
}

/// Writes `prefix` (sign, `0x`) and `body` padded to the spec's width: spaces
/// on the left, spaces on the right for `-`, or zeros between prefix and body.
fn pad(out: &mut String, spec: &Spec, prefix: &str, body: &str, zero_ok: bool) {
    let len = prefix.len() + body.len();
    let fill = spec.width.saturating_sub(len);
    if spec.minus {
        out.push_str(prefix);
        out.push_str(body);
        out.extend(std::iter::repeat_n(' ', fill));
    } else if spec.zero && zero_ok {
        out.push_str(prefix);
        out.extend(std::iter::repeat_n('0', fill));
        out.push_str(body);
    } else {
        out.extend(std::iter::repeat_n(' ', fill));
        out.push_str(prefix);
        out.push_str(body);
    }
}

fn sign(spec: &Spec, negative: bool) -> &'static str {
    if negative {
        "-"
    } else if spec.plus {
        "+"
    } else if spec.space {
        " "
    } else {
        ""
    }
}

fn int(out: &mut String, spec: &Spec, v: i32, signed: bool) {
    let (negative, mag) = if signed {
        let x = match spec.len {
            Length::Short => i64::from(v as i16),
            Length::Char => i64::from(v as i8),
            _ => i64::from(v),
        };
        (x < 0, x.unsigned_abs())
    } else {
        // C reinterprets the int as unsigned: -1 prints as ffffffff.
        let x = match spec.len {
            Length::Short => u64::from(v as u16),
            Length::Char => u64::from(v as u8),
            _ => u64::from(v as u32),
        };
        (false, x)
    };
    let mut digits = match spec.conv {
        b'o' => format!("{mag:o}"),
        b'x' => format!("{mag:x}"),
        b'X' => format!("{mag:X}"),
        _ => mag.to_string(),
    };
    if spec.prec == Some(0) && mag == 0 {
        digits.clear(); // "%.0d" of 0 prints nothing
    }
    if let Some(p) = spec.prec
        && digits.len() < p
    {
        digits.insert_str(0, &"0".repeat(p - digits.len()));
    }
    if spec.alt && spec.conv == b'o' && !digits.starts_with('0') {
        digits.insert(0, '0');
    }
    let prefix = match spec.conv {
        b'd' | b'i' => sign(spec, negative),
        b'x' if spec.alt && mag != 0 => "0x",
        b'X' if spec.alt && mag != 0 => "0X",
        _ => "",
    };
    // A precision turns the '0' flag off for integers.
    pad(out, spec, prefix, &digits, spec.prec.is_none());
}

fn double(out: &mut String, spec: &Spec, v: f64) {
    let upper = spec.conv.is_ascii_uppercase();
    // glibc prints the sign of NaNs too ("-nan").
    let sign = sign(spec, v.is_sign_negative());
    if !v.is_finite() {
        let body = match (v.is_nan(), upper) {
            (true, false) => "nan",
            (true, true) => "NAN",
            (false, false) => "inf",
            (false, true) => "INF",
        };
        pad(out, spec, sign, body, false);
        return;
    }
    let a = v.abs();
    let mut body = String::new();
    let mut prefix = sign.to_string();
    match spec.conv {
        b'e' | b'E' => float::exponential(&mut body, a, spec.prec.unwrap_or(6), spec.alt, upper),
        b'f' | b'F' => float::fixed(&mut body, a, spec.prec.unwrap_or(6), spec.alt),
        b'g' | b'G' => float::general(&mut body, a, spec.prec.unwrap_or(6), spec.alt, upper),
        _ => {
            prefix.push_str(if upper { "0X" } else { "0x" });
            float::hex(&mut body, a, spec.prec, spec.alt, upper);
        }
    }
    pad(out, spec, &prefix, &body, true);
}

fn string(out: &mut String, spec: &Spec, v: &str) {
    let mut s = v;
    if let Some(p) = spec.prec
        && p < s.len()
    {
        // C cuts at a byte count; a Rust string cannot hold half a char, so
        // the cut moves back to the char boundary.
        let mut cut = p;
        while !s.is_char_boundary(cut) {
            cut -= 1;
        }
        s = &s[..cut];
    }
    // glibc ignores '0', '+', ' ' and '#' for %s; width counts bytes.
    pad(out, spec, "", s, false);
}
