//! Instructions: an opcode, argument symbols, jump targets and per-op hints.

use std::fmt;
use std::sync::Arc;

use super::hints::Hint;
use super::opcodes::Opcode;
use super::symbols::SymbolId;

/// One character of `%argrw{"..."}`.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum ArgAccess {
    /// `r`
    Read,
    /// `w`
    Write,
    /// `W`: read and written.
    ReadWrite,
    /// `-`
    Neither,
}

impl ArgAccess {
    pub fn from_char(c: char) -> Option<ArgAccess> {
        Some(match c {
            'r' => ArgAccess::Read,
            'w' => ArgAccess::Write,
            'W' => ArgAccess::ReadWrite,
            '-' => ArgAccess::Neither,
            _ => return None,
        })
    }

    pub fn reads(self) -> bool {
        matches!(self, ArgAccess::Read | ArgAccess::ReadWrite)
    }

    pub fn writes(self) -> bool {
        matches!(self, ArgAccess::Write | ArgAccess::ReadWrite)
    }
}

/// Where an op came from in the OSL source: `%filename` and `%line` are written only when they
/// change, so every op carries the values in force at it (the file resets at each `code`).
#[derive(Clone, Debug, Default, PartialEq, Eq, Hash)]
pub struct SourceLoc {
    pub file: Option<Arc<str>>,
    /// 0 when no `%line` has been seen.
    pub line: u32,
}

impl fmt::Display for SourceLoc {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (&self.file, self.line) {
            (Some(file), 0) => write!(f, "{file}"),
            (Some(file), line) => write!(f, "{file}:{line}"),
            (None, 0) => f.write_str("<unknown source>"),
            (None, line) => write!(f, "line {line}"),
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Instruction {
    pub opcode: Opcode,
    pub args: Vec<SymbolId>,
    /// Absolute op indices (0-based, global across code sections).
    pub jumps: Vec<u32>,
    /// From `%argrw`, one per argument; `None` when the hint is absent.
    pub access: Option<Vec<ArgAccess>>,
    /// From `%argderivs`: arguments whose derivatives the op uses.
    pub arg_derivs: Vec<u32>,
    /// Every hint, verbatim, in order.
    pub hints: Vec<Hint>,
    pub source: SourceLoc,
    /// The optional `N:` label (the grammar has them; oslc never writes them).
    pub label: Option<i64>,
    /// Line of the instruction in the `.oso`.
    pub line: u32,
}

impl Instruction {
    /// How the op uses argument `i`: `%argrw` when present, else OSL's default (the first
    /// argument is written, the others read).
    pub fn access(&self, i: usize) -> ArgAccess {
        match &self.access {
            Some(a) => a.get(i).copied().unwrap_or(ArgAccess::Neither),
            None if i == 0 => ArgAccess::Write,
            None => ArgAccess::Read,
        }
    }

    pub fn takes_derivs(&self, i: usize) -> bool {
        self.arg_derivs.iter().any(|&a| a as usize == i)
    }
}
