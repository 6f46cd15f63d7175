//! Inputs and diagnostics shared by the subcommands.

use nodal_nsi::{Diagnostic, Level, Report};
use std::fs::File;
use std::io::{self, Read, Write};
use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// The path that names standard input (and, for `cat -o`, standard output).
pub const STDIO: &str = "-";

/// How diagnostics name standard input.
pub const STDIN_NAME: &str = "<stdin>";

/// Prints every diagnostic to standard error as it arrives, and counts them by level so
/// that the exit status and the summary can be decided at the end.
#[derive(Default, Debug)]
pub struct StderrReport {
    errors: AtomicUsize,
    warnings: AtomicUsize,
}

impl StderrReport {
    pub fn errors(&self) -> usize {
        self.errors.load(Ordering::Relaxed)
    }

    pub fn warnings(&self) -> usize {
        self.warnings.load(Ordering::Relaxed)
    }

    /// Reports a problem with a whole file (it cannot be opened, written...), which has no
    /// line or column: `file: level: message`.
    pub fn file_error(&self, file: &str, message: impl std::fmt::Display) {
        self.errors.fetch_add(1, Ordering::Relaxed);
        // A closed stderr leaves no better place to say so.
        let _ = writeln!(io::stderr().lock(), "{file}: error: {message}");
    }
}

impl Report for StderrReport {
    fn report(&self, d: Diagnostic) {
        match d.level {
            Level::Error => self.errors.fetch_add(1, Ordering::Relaxed),
            Level::Warning => self.warnings.fetch_add(1, Ordering::Relaxed),
            Level::Info | Level::Message => 0,
        };
        let _ = writeln!(io::stderr().lock(), "{d}");
    }
}

/// Opens an input: `-` is standard input. Returns the stream and the name diagnostics
/// use for it.
pub fn open_input(path: &Path) -> io::Result<(Box<dyn Read>, String)> {
    if path.as_os_str() == STDIO {
        return Ok((Box::new(io::stdin().lock()), STDIN_NAME.to_owned()));
    }
    let f = File::open(path)?;
    Ok((Box::new(f), path.display().to_string()))
}

/// `1 file`, `2 files`.
pub fn plural(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

/// Set once a write to standard output found its reader gone.
static STDOUT_CLOSED: AtomicBool = AtomicBool::new(false);

/// Standard output for every subcommand's results. A reader that went away
/// (`nodal shade … | head -1`: EPIPE, as Rust ignores SIGPIPE) ends the output quietly: that
/// write and every later one succeed without writing, and [`stdout_closed`] tells loops they
/// may stop. `print!` would panic there. Other errors are returned as they are.
pub struct Stdout(io::StdoutLock<'static>);

/// Locks standard output (re-entrantly, so nested holders are fine).
pub fn stdout() -> Stdout {
    Stdout(io::stdout().lock())
}

/// Whether standard output's reader has gone (a write found a broken pipe).
pub fn stdout_closed() -> bool {
    STDOUT_CLOSED.load(Ordering::Relaxed)
}

impl Stdout {
    fn quiet(&self, r: io::Result<()>) -> io::Result<()> {
        match r {
            Err(e) if e.kind() == io::ErrorKind::BrokenPipe => {
                STDOUT_CLOSED.store(true, Ordering::Relaxed);
                Ok(())
            }
            r => r,
        }
    }
}

impl Write for Stdout {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        if stdout_closed() {
            return Ok(buf.len());
        }
        match self.0.write(buf) {
            Err(e) if e.kind() == io::ErrorKind::BrokenPipe => {
                STDOUT_CLOSED.store(true, Ordering::Relaxed);
                Ok(buf.len())
            }
            r => r,
        }
    }

    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        if stdout_closed() {
            return Ok(());
        }
        let r = self.0.write_all(buf);
        self.quiet(r)
    }

    fn flush(&mut self) -> io::Result<()> {
        if stdout_closed() {
            return Ok(());
        }
        let r = self.0.flush();
        self.quiet(r)
    }
}

/// `println!` through [`stdout`]: quiet on a closed pipe, other write errors ignored (there
/// is nowhere better to report them).
#[macro_export]
macro_rules! outln {
    ($($arg:tt)*) => {{
        use ::std::io::Write as _;
        let _ = writeln!($crate::cli::io::stdout(), $($arg)*);
    }};
}

/// `print!` through [`stdout`], as [`outln!`].
#[macro_export]
macro_rules! out {
    ($($arg:tt)*) => {{
        use ::std::io::Write as _;
        let _ = write!($crate::cli::io::stdout(), $($arg)*);
    }};
}

/// `eprintln!` that ignores a closed or broken standard error instead of panicking.
#[macro_export]
macro_rules! errln {
    ($($arg:tt)*) => {{
        use ::std::io::Write as _;
        let _ = writeln!(::std::io::stderr().lock(), $($arg)*);
    }};
}
