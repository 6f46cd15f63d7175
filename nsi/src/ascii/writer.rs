//! The ASCII stream writer. Floats are written in their shortest form that parses back to
//! the same bits (ryu), so reading a written stream returns identical commands.

use super::escape::escape_into;
use super::typespec::format_typespec;
use crate::arg::{Arg, Values};
use crate::command::{Command, CommandSink};
use crate::diagnostic::Location;
use std::io::{self, Write};

/// Scalars per line inside a long bracketed list.
const PER_LINE: usize = 12;

/// Writes commands to any `Write`. As a [`CommandSink`] it keeps the first I/O error, which
/// [`Writer::take_error`] hands over; later commands are then discarded.
pub struct Writer<W: Write> {
    out: W,
    buf: Vec<u8>,
    error: Option<io::Error>,
}

impl<W: Write> Writer<W> {
    pub fn new(out: W) -> Writer<W> {
        Writer {
            out,
            buf: Vec::with_capacity(1 << 16),
            error: None,
        }
    }

    /// Writes one command (and a trailing newline).
    pub fn write(&mut self, cmd: &Command) -> io::Result<()> {
        self.buf.clear();
        format_command(&mut self.buf, cmd);
        self.out.write_all(&self.buf)
    }

    pub fn flush(&mut self) -> io::Result<()> {
        self.out.flush()
    }

    pub fn take_error(&mut self) -> Option<io::Error> {
        self.error.take()
    }

    pub fn into_inner(self) -> W {
        self.out
    }
}

impl<W: Write> CommandSink for Writer<W> {
    fn command(&mut self, command: Command, _origin: Option<&Location>) {
        if self.error.is_none()
            && let Err(e) = self.write(&command)
        {
            self.error = Some(e);
        }
    }
}

/// Writes every command to `out` and flushes.
pub fn write_commands<'a>(
    out: impl Write,
    cmds: impl IntoIterator<Item = &'a Command>,
) -> io::Result<()> {
    let mut w = Writer::new(out);
    for c in cmds {
        w.write(c)?;
    }
    w.flush()
}

fn word(out: &mut Vec<u8>, s: &[u8]) {
    out.push(b' ');
    escape_into(out, s);
}

/// Appends one command in stream syntax.
pub fn format_command(out: &mut Vec<u8>, cmd: &Command) {
    out.extend_from_slice(cmd.keyword().as_bytes());
    match cmd {
        Command::Begin { .. }
        | Command::End
        | Command::Evaluate { .. }
        | Command::RenderControl { .. } => {}
        Command::Create {
            handle, node_type, ..
        } => {
            word(out, handle.as_bytes());
            word(out, node_type.as_bytes());
        }
        Command::Delete { handle, .. } | Command::SetAttribute { handle, .. } => {
            word(out, handle.as_bytes())
        }
        Command::Rename { from, to, .. } => {
            word(out, from.as_bytes());
            word(out, to.as_bytes());
        }
        Command::SetAttributeAtTime { handle, time, .. } => {
            word(out, handle.as_bytes());
            out.push(b' ');
            push_f64(out, *time);
        }
        Command::DeleteAttribute { handle, name } => {
            word(out, handle.as_bytes());
            word(out, name.as_bytes());
        }
        Command::Connect {
            from,
            from_attr,
            to,
            to_attr,
            ..
        }
        | Command::Disconnect {
            from,
            from_attr,
            to,
            to_attr,
        } => {
            for s in [from, from_attr, to, to_attr] {
                word(out, s.as_bytes());
            }
        }
    }
    for a in cmd.args() {
        out.extend_from_slice(b"\n  ");
        format_arg(out, a);
    }
    out.push(b'\n');
}

fn push_f32(out: &mut Vec<u8>, v: f32) {
    // ryu writes every NaN as `NaN`; the sign is kept as `-NaN`, which the reader (like
    // C's strtod) reads back. NaN payloads have no spelling and become the quiet NaN.
    if v.is_nan() && v.is_sign_negative() {
        out.push(b'-');
    }
    let mut b = ryu::Buffer::new();
    let s = b.format(v);
    out.extend_from_slice(s.strip_suffix(".0").unwrap_or(s).as_bytes());
}

fn push_f64(out: &mut Vec<u8>, v: f64) {
    // See push_f32 for NaN.
    if v.is_nan() && v.is_sign_negative() {
        out.push(b'-');
    }
    let mut b = ryu::Buffer::new();
    let s = b.format(v);
    out.extend_from_slice(s.strip_suffix(".0").unwrap_or(s).as_bytes());
}

fn push_list<T>(out: &mut Vec<u8>, vs: &[T], mut one: impl FnMut(&mut Vec<u8>, &T)) {
    out.push(b'[');
    for (i, v) in vs.iter().enumerate() {
        out.extend_from_slice(if i > 0 && i % PER_LINE == 0 {
            b"\n    "
        } else {
            b" "
        });
        one(out, v);
    }
    out.extend_from_slice(b" ]");
}

/// Appends `"name" "type" count values`. A lone scalar is written bare, as 3Delight does.
pub fn format_arg(out: &mut Vec<u8>, a: &Arg) {
    escape_into(out, a.name().as_bytes());
    out.push(b' ');
    let spec = format_typespec(a.ty(), a.is_array().then_some(a.array_length()), a.flags());
    escape_into(out, spec.as_bytes());
    out.push(b' ');
    out.extend_from_slice(itoa::Buffer::new().format(a.count()).as_bytes());
    out.push(b' ');
    let bare = a.values().len() == 1 && !a.is_array();
    macro_rules! emit {
        ($vs:expr, $f:expr) => {
            if bare {
                $f(out, &$vs[0])
            } else {
                push_list(out, $vs, $f)
            }
        };
    }
    match a.values() {
        Values::F32(v) => emit!(v, |o: &mut Vec<u8>, x: &f32| push_f32(o, *x)),
        Values::F64(v) => emit!(v, |o: &mut Vec<u8>, x: &f64| push_f64(o, *x)),
        Values::I32(v) => emit!(v, |o: &mut Vec<u8>, x: &i32| o
            .extend_from_slice(itoa::Buffer::new().format(*x).as_bytes())),
        Values::I64(v) => emit!(v, |o: &mut Vec<u8>, x: &i64| o
            .extend_from_slice(itoa::Buffer::new().format(*x).as_bytes())),
        Values::String(v) => emit!(v, |o: &mut Vec<u8>, x: &crate::NsiStr| escape_into(
            o,
            x.as_bytes()
        )),
        // Streams cannot carry pointers; 3Delight writes their address, which no reader can
        // use. We write the count of them as zeros so the stream stays well-formed, and the
        // reader rejects the parameter with a clear error.
        Values::Pointer(v) => emit!(v, |o: &mut Vec<u8>, _x: &crate::Pointer| o.push(b'0')),
    }
}
