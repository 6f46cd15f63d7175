//! Applying stream files to a scene, as `check` and `render` both do.

use super::io::{StderrReport, open_input, plural};
use nodal_engine::Engine;
use nodal_nsi::ascii::read_stream;
use nodal_nsi::evaluate::NsidirSink;
use std::path::PathBuf;
use std::sync::Arc;

/// What applying a set of files did.
#[derive(Debug)]
pub struct Applied {
    pub files: usize,
    pub commands: usize,
    pub errors: usize,
    pub warnings: usize,
}

impl Applied {
    /// `2 files, 41 commands: 0 errors, 1 warning`.
    pub fn summary(&self) -> String {
        format!(
            "{}, {}: {}, {}",
            plural(self.files, "file", "files"),
            plural(self.commands, "command", "commands"),
            plural(self.errors, "error", "errors"),
            plural(self.warnings, "warning", "warnings"),
        )
    }
}

/// Reads every file, in order, into one scene (a scene may be split across files), then
/// synchronizes it so that the engine's own diagnostics are reported too. A file that
/// cannot be opened is reported and skipped; the others still apply.
pub fn apply(files: &[PathBuf]) -> Applied {
    load(files).0
}

/// Like [`apply`], and hands over the synchronized scene.
pub fn load(files: &[PathBuf]) -> (Applied, Engine) {
    let report = Arc::new(StderrReport::default());
    let mut engine = Engine::new(report.clone());
    let mut commands = 0;
    for path in files {
        match open_input(path) {
            Ok((src, name)) => {
                let mut sink = NsidirSink::new(&name, &mut engine);
                commands += read_stream(src, &name, &mut sink, &*report).commands;
            }
            Err(e) => report.file_error(&path.display().to_string(), format!("cannot open: {e}")),
        }
    }
    engine.synchronize();
    let applied = Applied {
        files: files.len(),
        commands,
        errors: report.errors(),
        warnings: report.warnings(),
    };
    (applied, engine)
}
