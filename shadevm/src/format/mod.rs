//! OSL's `printf`/`format`/`warning`/`error`/`fprintf` formatter.
//!
//! OSL does not interpret the format string itself. Its code generator
//! (`llvm_gen_printf` in OSL's `src/liboslexec/llvm_gen.cpp`, the same logic
//! as oslc's `typecheck_printf_args` and the batched backend) rewrites it and
//! hands it, with the argument components as C varargs, to the C library
//! (`osl_format` in `opstring.cpp` calls `Strutil::vsprintf`). This module
//! does the same in two passes:
//!
//! 1. **OSL's rewrite** (here): `%%` stays a literal percent. Any other `%`
//!    starts a spec that runs to the first of OSL's conversion characters
//!    `c d e f g i m n o p s u v x X` — everything in between (flags, width,
//!    precision, length modifiers, even other text) is kept verbatim. The
//!    conversion character is then "doctored" to fit the argument's type:
//!    a string (or closure, described as a string) always gets `s`; an int
//!    keeps `d i o u x X` and otherwise gets `d`; a float keeps
//!    `c e f g m n p v` and otherwise gets `f` (so `%d` of 1.5 prints
//!    `1.500000` and `%s` of 5 prints `5`). The spec is then repeated once per component — triples,
//!    matrices and arrays print every component, separated by one space.
//!    Floats are promoted to double, as C varargs do.
//! 2. **C's printf** (`cfmt.rs`, floats in `float.rs`) interprets the
//!    rewritten string exactly as glibc does.
//!
//! Choices where OSL's behaviour is undefined or not expressible:
//! * Too few arguments: OSL refuses to compile the op ("Mismatch between
//!   format string and arguments"); here it is a [`FormatError`] with that text.
//!   Extra arguments are ignored, as OSL's code generator does.
//! * A spec with no conversion character before the end of the string (e.g.
//!   a trailing `%`, or `%E` which is not one of OSL's characters): OSL reads
//!   past the string's end; here it is an error.
//! * A float reaching C's `%c %m %n %p` or the non-C `%v` (OSL keeps those
//!   letters for floats and oslc accepts them; C's behaviour is undefined):
//!   printed as `%f` with the same flags, the conversion OSL itself
//!   substitutes for floats. The letter stays in the rewritten string, so in
//!   `"%E and"` C still sees `%E` followed by the text `and`, as in OSL.
//! * Whatever C cannot print from the rewritten string — a value of the wrong
//!   type for the conversion C sees, `*` widths, `%n`, unknown conversions —
//!   is an error (see `cfmt.rs`); length modifiers other than `h`/`hh` are
//!   ignored.
//! * Widths are clamped to [`MAX_WIDTH`] and precisions to [`MAX_PRECISION`].
//! * The format string and string arguments end at a NUL, as C strings do.
//!   `%.Ns` cuts at a char boundary at or before N bytes (C cuts bytes).
//!
//! * Closures arrive already described, as [`FormatArg::Str`]. (OSL prints
//!   the elements of a closure array without separating spaces; a caller
//!   that cares can join them into one string.)
//!
//! `warning`/`error` prefix `"Shader <op> [<shadername>]: "`; that is the
//! caller's business, as is sending the result anywhere.
//!
//! OSL 1.13+ routes `printf`/`warning`/`error`/`fprintf` through a journal
//! that formats with fmtlib after converting the specs; `format` still uses
//! C's `vsprintf`. This module follows the C path for all of them.

mod cfmt;
mod float;
#[cfg(test)]
mod tests;

use cfmt::CValue;

/// Widths above this are clamped (C would pad to any width).
pub const MAX_WIDTH: usize = 4096;
/// Precisions above this are clamped.
pub const MAX_PRECISION: usize = 4096;

/// One argument of a printf-family op: all the components of one OSL value, flat
/// (a color is 3 floats, a matrix 16, an array all its elements concatenated).
#[derive(Debug, Clone, Copy)]
pub enum FormatArg<'a> {
    Int(&'a [i32]),
    Float(&'a [f32]),
    Str(&'a [&'a str]),
}

/// Why a format string could not be formatted with its arguments.
#[derive(Debug, Clone, PartialEq)]
pub struct FormatError {
    pub message: String,
}

impl std::fmt::Display for FormatError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for FormatError {}

/// Formats `fmt` with `args` as OSL's printf does, appending to `out`.
/// On error `out` is left as it was.
pub fn format_into(out: &mut String, fmt: &str, args: &[FormatArg<'_>]) -> Result<(), FormatError> {
    let (cfmt, values) = rewrite(c_str(fmt), args)?;
    let mark = out.len();
    let result = cfmt::render(out, &cfmt, &values);
    if result.is_err() {
        out.truncate(mark);
    }
    result
}

/// Formats `fmt` with `args` as OSL's printf does.
pub fn format(fmt: &str, args: &[FormatArg<'_>]) -> Result<String, FormatError> {
    let mut out = String::new();
    format_into(&mut out, fmt, args)?;
    Ok(out)
}

/// The part of `s` a C string would see.
fn c_str(s: &str) -> &str {
    s.split('\0').next().unwrap_or("")
}

/// OSL's conversion characters: a spec runs from `%` to the first of these.
fn is_osl_conversion(c: u8) -> bool {
    matches!(
        c,
        b'c' | b'd'
            | b'e'
            | b'f'
            | b'g'
            | b'i'
            | b'm'
            | b'n'
            | b'o'
            | b'p'
            | b's'
            | b'u'
            | b'v'
            | b'x'
            | b'X'
    )
}

/// OSL's rewrite: the C format string and the varargs it would pass.
fn rewrite<'a>(
    fmt: &str,
    args: &[FormatArg<'a>],
) -> Result<(String, Vec<CValue<'a>>), FormatError> {
    let b = fmt.as_bytes();
    let mut s = String::with_capacity(fmt.len() + 16);
    let mut values = Vec::new();
    let mut next_arg = 0;
    let mut i = 0;
    while i < b.len() {
        let Some(off) = fmt[i..].find('%') else {
            s.push_str(&fmt[i..]);
            break;
        };
        s.push_str(&fmt[i..i + off]);
        let start = i + off;
        if b.get(start + 1) == Some(&b'%') {
            s.push_str("%%");
            i = start + 2;
            continue;
        }
        let conv_at = (start + 1..b.len()).find(|&j| is_osl_conversion(b[j]));
        let Some(arg) = args.get(next_arg) else {
            return Err(FormatError {
                message: format!(
                    "Mismatch between format string and arguments: no argument for '{}'",
                    &fmt[start..conv_at.map_or(b.len(), |j| j + 1)]
                ),
            });
        };
        let Some(conv_at) = conv_at else {
            return Err(FormatError {
                message: format!(
                    "format conversion '{}' has no conversion character (one of cdefgimnopsuvxX)",
                    &fmt[start..]
                ),
            });
        };
        next_arg += 1;
        // Everything up to the conversion character is kept verbatim.
        let head = &fmt[start..conv_at];
        let conv = doctor(arg, b[conv_at]);
        let mut emit = |k: usize, v: CValue<'a>| {
            if k > 0 {
                s.push(' ');
            }
            s.push_str(head);
            s.push(char::from(conv));
            values.push(v);
        };
        match *arg {
            FormatArg::Int(xs) => xs
                .iter()
                .enumerate()
                .for_each(|(k, &x)| emit(k, CValue::Int(x))),
            FormatArg::Float(xs) => {
                xs.iter()
                    .enumerate()
                    .for_each(|(k, &x)| emit(k, CValue::Double(promote(x))));
            }
            FormatArg::Str(xs) => xs
                .iter()
                .enumerate()
                .for_each(|(k, &x)| emit(k, CValue::Str(c_str(x)))),
        }
        i = conv_at + 1;
    }
    Ok((s, values))
}

/// OSL's fix-up of the conversion character for the argument's type.
fn doctor(arg: &FormatArg<'_>, conv: u8) -> u8 {
    match arg {
        FormatArg::Str(_) => b's',
        FormatArg::Int(_) if matches!(conv, b'd' | b'i' | b'o' | b'u' | b'x' | b'X') => conv,
        FormatArg::Int(_) => b'd',
        // c m n p v are OSL's old point/vector/normal/matrix letters; C
        // cannot print a double with them (cfmt.rs prints them as %f).
        FormatArg::Float(_)
            if matches!(conv, b'c' | b'e' | b'f' | b'g' | b'm' | b'n' | b'p' | b'v') =>
        {
            conv
        }
        FormatArg::Float(_) => b'f',
    }
}

/// C's float-to-double vararg promotion, keeping a NaN's sign (glibc prints
/// "-nan") regardless of how the conversion treats NaN payloads.
fn promote(x: f32) -> f64 {
    let d = f64::from(x);
    if x.is_nan() {
        f64::NAN.copysign(if x.is_sign_negative() { -1.0 } else { 1.0 })
    } else {
        d
    }
}
