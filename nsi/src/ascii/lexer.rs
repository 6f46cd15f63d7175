//! Byte-level scanning of an ASCII stream, reading incrementally from any `Read`.
//!
//! The buffer keeps every byte from `pos` on: a token being scanned is never dropped by a
//! refill, and the buffer grows only when one token is longer than it (a huge string).

use std::io::{self, Read};

const CHUNK: usize = 1 << 18;

/// Line and column (1-based, columns in bytes) of a byte.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub(crate) struct Pos {
    pub line: u32,
    pub column: u32,
}

/// A failure to read a string token.
pub(crate) enum StringError {
    /// No closing quote before the end of the input. The lexer has skipped to the line after
    /// the opening quote, so that the commands that follow can still be read.
    Unterminated,
}

/// Bytes that end a bare token (number or word).
static DELIMITER: [bool; 256] = {
    let mut t = [false; 256];
    let ds = b" \t\r\n\x0b\x0c[]\"#";
    let mut i = 0;
    while i < ds.len() {
        t[ds[i] as usize] = true;
        i += 1;
    }
    t
};

pub(crate) struct Lexer<'r> {
    src: Box<dyn Read + 'r>,
    buf: Vec<u8>,
    pos: usize,
    end: usize,
    eof: bool,
    /// Absolute offset of `buf[0]` in the stream.
    base: u64,
    line: u32,
    /// Absolute offset of the first byte of the current line.
    line_start: u64,
    io_error: Option<io::Error>,
}

impl<'r> Lexer<'r> {
    pub fn new(src: Box<dyn Read + 'r>) -> Lexer<'r> {
        Lexer {
            src,
            buf: vec![0; CHUNK],
            pos: 0,
            end: 0,
            eof: false,
            base: 0,
            line: 1,
            line_start: 0,
            io_error: None,
        }
    }

    /// An I/O error met while reading, taken once.
    pub fn take_io_error(&mut self) -> Option<io::Error> {
        self.io_error.take()
    }

    /// The bytes the buffer holds: 256 KiB, or the longest token seen if that is longer.
    pub fn capacity(&self) -> usize {
        self.buf.capacity()
    }

    /// Bytes consumed so far.
    pub fn offset(&self) -> u64 {
        self.base + self.pos as u64
    }

    pub fn pos(&self) -> Pos {
        Pos {
            line: self.line,
            column: (self.offset() - self.line_start + 1) as u32,
        }
    }

    /// Reads more input, keeping `buf[pos..end]`. Returns false when nothing more came.
    fn fill(&mut self) -> bool {
        if self.eof {
            return false;
        }
        if self.pos > 0 {
            self.buf.copy_within(self.pos..self.end, 0);
            self.base += self.pos as u64;
            self.end -= self.pos;
            self.pos = 0;
        }
        if self.end == self.buf.len() {
            let n = self.buf.len() * 2;
            self.buf.resize(n, 0);
        }
        loop {
            match self.src.read(&mut self.buf[self.end..]) {
                Ok(0) => {
                    self.eof = true;
                    return false;
                }
                Ok(n) => {
                    self.end += n;
                    return true;
                }
                Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
                Err(e) => {
                    self.io_error = Some(e);
                    self.eof = true;
                    return false;
                }
            }
        }
    }

    fn newline_at(&mut self, i: usize) {
        self.line += 1;
        self.line_start = self.base + i as u64 + 1;
    }

    /// Skips whitespace and `#` comments; then returns the next byte without consuming it,
    /// or `None` at the end of the input.
    pub fn peek(&mut self) -> Option<u8> {
        loop {
            if self.pos == self.end && !self.fill() {
                return None;
            }
            let b = self.buf[self.pos];
            match b {
                b' ' | b'\t' | b'\r' | 0x0b | 0x0c => self.pos += 1,
                b'\n' => {
                    self.newline_at(self.pos);
                    self.pos += 1;
                }
                b'#' => loop {
                    if let Some(k) = memchr::memchr(b'\n', &self.buf[self.pos..self.end]) {
                        self.pos += k;
                        break;
                    }
                    self.pos = self.end;
                    if !self.fill() {
                        return None;
                    }
                },
                _ => return Some(b),
            }
        }
    }

    /// Consumes one byte (after `peek` returned it).
    pub fn bump(&mut self) {
        self.pos += 1;
    }

    /// The end index of the bare token at `pos`, reading more input as needed.
    fn bare_end(&mut self) -> usize {
        let mut i = self.pos;
        loop {
            while i < self.end {
                if DELIMITER[self.buf[i] as usize] {
                    return i;
                }
                i += 1;
            }
            let off = i - self.pos;
            if !self.fill() {
                return self.end;
            }
            i = self.pos + off;
        }
    }

    /// The bare token at `pos`, not consumed.
    pub fn peek_bare(&mut self) -> &[u8] {
        let e = self.bare_end();
        &self.buf[self.pos..e]
    }

    /// Consumes the bare token at `pos` and hands its bytes to `f`.
    pub fn bare<T>(&mut self, f: impl FnOnce(&[u8]) -> T) -> T {
        let e = self.bare_end();
        let r = f(&self.buf[self.pos..e]);
        self.pos = e;
        r
    }

    /// The bulk of a long list of numbers, in one tight loop: parses whitespace-separated
    /// numbers at `pos` with `prefix` (which returns the longest number at the start of its
    /// input and the bytes it used) and appends them to `out` while it holds fewer than
    /// `limit`. Returns how many numbers were consumed, kept or not.
    ///
    /// It stops, consuming nothing of it, at the first token that is not exactly a number
    /// followed by a delimiter in the buffer: `]`, a comment, junk after digits, a token
    /// cut by the end of the buffer. The caller takes it from there with `peek` and `bare`,
    /// so this loop carries no refill, comment or error handling.
    #[inline]
    pub fn numbers<T>(
        &mut self,
        out: &mut Vec<T>,
        limit: usize,
        prefix: impl Fn(&[u8]) -> Option<(T, usize)>,
    ) -> usize {
        let buf = &self.buf[..self.end];
        let mut i = self.pos;
        let mut count = 0;
        loop {
            while let Some(&b) = buf.get(i) {
                match b {
                    b' ' | b'\t' | b'\r' | 0x0b | 0x0c => {}
                    b'\n' => {
                        self.line += 1;
                        self.line_start = self.base + i as u64 + 1;
                    }
                    _ => break,
                }
                i += 1;
            }
            let rest = &buf[i..];
            let Some((v, n)) = prefix(rest) else { break };
            match rest.get(n) {
                Some(&d) if n > 0 && DELIMITER[d as usize] => {}
                _ => break,
            }
            if out.len() < limit {
                out.push(v);
            }
            count += 1;
            i += n;
        }
        self.pos = i;
        count
    }

    /// Reads the quoted string at `pos` (which is `"`) and returns its raw body, escapes not
    /// yet decoded.
    pub fn string_raw(&mut self) -> Result<Vec<u8>, StringError> {
        let mut i = self.pos + 1;
        loop {
            let found = if i < self.end {
                memchr::memchr2(b'"', b'\\', &self.buf[i..self.end])
            } else {
                None
            };
            match found {
                Some(k) if self.buf[i + k] == b'\\' => i += k + 2,
                Some(k) => {
                    let close = i + k;
                    let body = self.buf[self.pos + 1..close].to_vec();
                    let region = &self.buf[self.pos..close];
                    let lines = memchr::memchr_iter(b'\n', region).count() as u32;
                    if let Some(last) = memchr::memrchr(b'\n', region) {
                        self.line += lines - 1;
                        self.newline_at(self.pos + last);
                    }
                    self.pos = close + 1;
                    return Ok(body);
                }
                None => {
                    let off = i - self.pos;
                    if !self.fill() {
                        let open = self.pos;
                        self.pos = match memchr::memchr(b'\n', &self.buf[open..self.end]) {
                            Some(k) => open + k,
                            None => self.end,
                        };
                        return Err(StringError::Unterminated);
                    }
                    i = self.pos + off;
                }
            }
        }
    }
}
