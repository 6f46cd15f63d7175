//! Diagnostics: every message has a level, a numeric code and, when it comes from a stream,
//! the source, line and column it refers to.

use std::fmt;
use std::sync::Arc;

/// `NSIErrorLevel`.
#[derive(Copy, Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[repr(i32)]
pub enum Level {
    Message = 0,
    Info = 1,
    Warning = 2,
    Error = 3,
}

impl Level {
    pub fn from_id(id: i32) -> Option<Level> {
        [Level::Message, Level::Info, Level::Warning, Level::Error]
            .into_iter()
            .find(|l| *l as i32 == id)
    }

    pub fn name(self) -> &'static str {
        match self {
            Level::Message => "message",
            Level::Info => "info",
            Level::Warning => "warning",
            Level::Error => "error",
        }
    }
}

impl fmt::Display for Level {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Numeric message ids, so that handlers and `.global` `hidemessages` can filter them.
/// 1xxx: stream syntax; 2xxx: call arguments; 3xxx: scene semantics; 4xxx: I/O;
/// 5xxx: rendering.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub struct Code(pub i32);

impl Code {
    pub const NONE: Code = Code(0);
    pub const UNTERMINATED_STRING: Code = Code(1001);
    pub const UNKNOWN_COMMAND: Code = Code(1002);
    pub const UNKNOWN_TYPE: Code = Code(1003);
    pub const BAD_COUNT: Code = Code(1004);
    pub const MISSING_VALUES: Code = Code(1005);
    pub const EXTRA_VALUES: Code = Code(1006);
    pub const BAD_NUMBER: Code = Code(1007);
    pub const UNEXPECTED_TOKEN: Code = Code(1008);
    pub const UNEXPECTED_END: Code = Code(1009);
    pub const POINTER_IN_STREAM: Code = Code(1010);
    pub const BAD_ESCAPE: Code = Code(1011);
    pub const UNSUPPORTED_FORMAT: Code = Code(1012);
    pub const INVALID_ARGUMENT: Code = Code(2001);
    pub const MISSING_ARGUMENT: Code = Code(2002);
    pub const UNKNOWN_VALUE: Code = Code(2003);
    pub const NOT_AVAILABLE: Code = Code(2004);
    pub const UNKNOWN_NODE: Code = Code(3001);
    pub const NODE_EXISTS: Code = Code(3002);
    pub const PROTECTED_NODE: Code = Code(3003);
    pub const UNKNOWN_NODE_TYPE: Code = Code(3004);
    pub const CYCLE: Code = Code(3005);
    pub const INVALID_ATTRIBUTE: Code = Code(3006);
    pub const INVALID_GEOMETRY: Code = Code(3007);
    pub const BAD_CONNECTION: Code = Code(3008);
    pub const IGNORED_COMMAND: Code = Code(3009);
    pub const IO: Code = Code(4001);
    /// No camera with a screen under `.root`: the render has nothing to do.
    pub const NOTHING_TO_RENDER: Code = Code(5001);
    /// A view, layer or driver that cannot render as set up (broken chain, bad value).
    pub const RENDER_SETUP: Code = Code(5002);
    /// Something the scene asks for that this renderer does not do yet.
    pub const RENDER_UNSUPPORTED: Code = Code(5003);
    /// A render that failed while running (threads, driver writes).
    pub const RENDER_FAILED: Code = Code(5004);
}

/// A position in a named source (a file path, `<stdin>`, `<buffer>`). Lines and columns
/// count from 1; columns count bytes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Location {
    pub source: Arc<str>,
    pub line: u32,
    pub column: u32,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.source, self.line, self.column)
    }
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostic {
    pub level: Level,
    pub code: Code,
    pub message: String,
    pub location: Option<Location>,
}

impl Diagnostic {
    pub fn new(level: Level, code: Code, message: impl Into<String>) -> Diagnostic {
        Diagnostic {
            level,
            code,
            message: message.into(),
            location: None,
        }
    }

    pub fn at(mut self, location: Option<&Location>) -> Diagnostic {
        self.location = location.cloned();
        self
    }

    /// The message with its location prefixed (`file:line:col: message`), as handed to an
    /// NSI error handler, which receives neither the level nor the code in the text.
    pub fn located_message(&self) -> String {
        match &self.location {
            Some(l) => format!("{l}: {}", self.message),
            None => self.message.clone(),
        }
    }
}

/// `file:line:col: level: message`, the form `nodal check` prints.
impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(l) = &self.location {
            write!(f, "{l}: ")?;
        }
        write!(f, "{}: {}", self.level, self.message)
    }
}

/// Receives diagnostics. Implemented by the context's error handler and by collectors.
pub trait Report {
    fn report(&self, diagnostic: Diagnostic);
}

impl<F: Fn(Diagnostic)> Report for F {
    fn report(&self, diagnostic: Diagnostic) {
        self(diagnostic)
    }
}

/// A reporter that keeps every diagnostic, for tools and tests.
#[derive(Default, Debug)]
pub struct Collect(pub std::sync::Mutex<Vec<Diagnostic>>);

impl Collect {
    pub fn take(&self) -> Vec<Diagnostic> {
        std::mem::take(&mut *self.0.lock().unwrap_or_else(|e| e.into_inner()))
    }
}

impl Report for Collect {
    fn report(&self, diagnostic: Diagnostic) {
        self.0
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .push(diagnostic);
    }
}
