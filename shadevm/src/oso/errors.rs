//! Load errors. Every error names the `.oso` file and, when it comes from a place in the file,
//! the 1-based line and byte column, so that a broken shader can be found without a debugger.

use std::fmt;
use std::sync::Arc;

/// What went wrong, for callers (and tests) that react to the class rather than the text.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum ErrorKind {
    /// The file could not be read.
    Io,
    /// A token or line that the grammar does not allow.
    Syntax,
    /// An instruction whose opcode is not in OSL's table.
    UnknownOpcode,
    /// An instruction argument, code section or struct reference naming no symbol.
    UnknownSymbol,
    /// Two symbols with the same name: arguments would be ambiguous.
    DuplicateSymbol,
    /// A type the format does not have, or an operand of the wrong type.
    Type,
    /// Default or constant values that do not fit their symbol.
    Value,
    /// A known hint with a malformed body.
    Hint,
    /// A `code` section that is unknown, repeated or missing.
    Section,
    /// Jump targets that do not form OSL's structured control flow.
    ControlFlow,
    /// Opcodes the VM does not execute (see `OsoFile::check_supported`).
    Unsupported,
    /// A size beyond what the loader accepts (array lengths, nesting depth).
    Limit,
}

/// A load error: `file:line:col: message`.
#[derive(Clone, Debug, PartialEq)]
pub struct OsoError {
    pub file: Arc<str>,
    /// 1-based; 0 when the error is about the whole file.
    pub line: u32,
    /// 1-based byte column; 0 when a column would not help.
    pub col: u32,
    pub kind: ErrorKind,
    pub message: String,
}

impl OsoError {
    pub fn new(
        file: &Arc<str>,
        line: u32,
        col: u32,
        kind: ErrorKind,
        message: impl Into<String>,
    ) -> OsoError {
        OsoError {
            file: file.clone(),
            line,
            col,
            kind,
            message: message.into(),
        }
    }
}

impl fmt::Display for OsoError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (self.line, self.col) {
            (0, _) => write!(f, "{}: {}", self.file, self.message),
            (line, 0) => write!(f, "{}:{}: {}", self.file, line, self.message),
            (line, col) => write!(f, "{}:{}:{}: {}", self.file, line, col, self.message),
        }
    }
}

impl std::error::Error for OsoError {}
