//! The output of an `apistream` context: a file, stdout or stderr, optionally gzip.

use flate2::Compression;
use flate2::write::GzEncoder;
use nodal_nsi::ascii::Writer;
use nodal_nsi::{Code, Command, Diagnostic, Level, Report};
use std::fs::File;
use std::io::{self, BufWriter, Stderr, Stdout, Write};

enum Target {
    File(BufWriter<File>),
    Stdout(Stdout),
    Stderr(Stderr),
}

impl Write for Target {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        match self {
            Target::File(f) => f.write(buf),
            Target::Stdout(s) => s.write(buf),
            Target::Stderr(s) => s.write(buf),
        }
    }

    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        match self {
            Target::File(f) => f.write_all(buf),
            Target::Stdout(s) => s.write_all(buf),
            Target::Stderr(s) => s.write_all(buf),
        }
    }

    fn flush(&mut self) -> io::Result<()> {
        match self {
            Target::File(f) => f.flush(),
            Target::Stdout(s) => s.flush(),
            Target::Stderr(s) => s.flush(),
        }
    }
}

enum Out {
    Plain(Target),
    Gzip(GzEncoder<Target>),
}

impl Write for Out {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        match self {
            Out::Plain(t) => t.write(buf),
            Out::Gzip(g) => g.write(buf),
        }
    }

    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        match self {
            Out::Plain(t) => t.write_all(buf),
            Out::Gzip(g) => g.write_all(buf),
        }
    }

    fn flush(&mut self) -> io::Result<()> {
        match self {
            Out::Plain(t) => t.flush(),
            Out::Gzip(g) => g.flush(),
        }
    }
}

impl Out {
    /// Writes the gzip trailer, without which the stream is truncated for any reader.
    fn finish(self) -> io::Result<()> {
        match self {
            Out::Plain(mut t) => t.flush(),
            Out::Gzip(g) => g.finish()?.flush(),
        }
    }
}

/// An open stream. After the first write error it stops writing, so that a full disk
/// produces one error and not one per call.
pub(crate) struct Stream {
    name: String,
    writer: Option<Writer<Out>>,
}

impl Stream {
    /// `name` is a path, or `stdout` / `stderr`.
    pub(crate) fn open(name: &str, gzip: bool) -> io::Result<Stream> {
        let target = match name {
            "stdout" => Target::Stdout(io::stdout()),
            "stderr" => Target::Stderr(io::stderr()),
            path => Target::File(BufWriter::with_capacity(1 << 16, File::create(path)?)),
        };
        let out = if gzip {
            Out::Gzip(GzEncoder::new(target, Compression::default()))
        } else {
            Out::Plain(target)
        };
        Ok(Stream {
            name: name.to_string(),
            writer: Some(Writer::new(out)),
        })
    }

    pub(crate) fn write(&mut self, cmd: &Command, report: &dyn Report) {
        if let Some(w) = &mut self.writer
            && let Err(e) = w.write(cmd)
        {
            self.fail(e, report);
        }
    }

    /// Hands what was written so far to the file (or pipe), so that a reader following the
    /// stream sees each render control as it happens.
    pub(crate) fn flush(&mut self, report: &dyn Report) {
        if let Some(w) = &mut self.writer
            && let Err(e) = w.flush()
        {
            self.fail(e, report);
        }
    }

    pub(crate) fn finish(&mut self, report: &dyn Report) {
        if let Some(w) = self.writer.take()
            && let Err(e) = w.into_inner().finish()
        {
            self.fail(e, report);
        }
    }

    fn fail(&mut self, e: io::Error, report: &dyn Report) {
        self.writer = None;
        report.report(Diagnostic::new(
            Level::Error,
            Code::IO,
            format!(
                "apistream \"{}\": cannot write: {e}; later calls are not written",
                self.name
            ),
        ));
    }
}
