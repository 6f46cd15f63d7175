//! Inputs and diagnostics shared by the subcommands.

use nodal_nsi::{Diagnostic, Level, Report};
use std::fs::File;
use std::io::{self, Read, Write};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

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
