//! Symbols: parameters, globals, locals, temporaries and constants, one per declaration line,
//! with their values and decoded hints.

use super::hints::{Hint, Meta, find_meta};
use super::types::TypeDesc;
use super::values::Values;

/// Index into `OsoFile::symbols`; instruction arguments are resolved to these.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct SymbolId(pub u32);

impl SymbolId {
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum SymKind {
    Param,
    /// An `output` parameter.
    OutputParam,
    Local,
    Temp,
    Global,
    Const,
}

impl SymKind {
    pub fn from_keyword(word: &str) -> Option<SymKind> {
        Some(match word {
            "param" => SymKind::Param,
            "oparam" => SymKind::OutputParam,
            "local" => SymKind::Local,
            "temp" => SymKind::Temp,
            "global" => SymKind::Global,
            "const" => SymKind::Const,
            _ => return None,
        })
    }

    pub fn keyword(self) -> &'static str {
        match self {
            SymKind::Param => "param",
            SymKind::OutputParam => "oparam",
            SymKind::Local => "local",
            SymKind::Temp => "temp",
            SymKind::Global => "global",
            SymKind::Const => "const",
        }
    }

    pub fn is_param(self) -> bool {
        matches!(self, SymKind::Param | SymKind::OutputParam)
    }

    /// Only parameters and constants carry values in the file.
    pub fn has_values(self) -> bool {
        self.is_param() || self == SymKind::Const
    }
}

/// An inclusive range of op indices, from `%read{first,last}` or `%write{first,last}`.
/// oslc widens it to a whole loop when the access is inside one.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub struct OpSpan {
    pub first: u32,
    pub last: u32,
}

/// A half-open range of op indices: a code section, or a block of one.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq, Hash)]
pub struct OpRange {
    pub start: u32,
    pub end: u32,
}

impl OpRange {
    pub fn new(start: u32, end: u32) -> OpRange {
        OpRange { start, end }
    }

    pub fn len(self) -> usize {
        self.end.saturating_sub(self.start) as usize
    }

    pub fn is_empty(self) -> bool {
        self.end <= self.start
    }

    pub fn contains(self, pc: u32) -> bool {
        self.start <= pc && pc < self.end
    }

    pub fn iter(self) -> std::ops::Range<u32> {
        self.start..self.end
    }
}

/// The struct behind a placeholder symbol (`%struct`, `%structfields`, `%structfieldtypes`).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct StructLayout {
    pub name: String,
    pub fields: Vec<String>,
    /// oslc's one-letter type codes per field, e.g. `"ff"` or `"S1S1s"`.
    pub field_types: Option<String>,
}

/// What `%mystruct{parent}` and `%mystructfield{i}` say of a flattened field symbol.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StructMember {
    /// The struct variable's name; locals have no placeholder symbol, so this is a name, and
    /// `parent_symbol` is set only when a symbol of that name exists.
    pub parent: String,
    pub parent_symbol: Option<SymbolId>,
    pub field: Option<u32>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Symbol {
    pub name: String,
    pub kind: SymKind,
    pub ty: TypeDesc,
    /// Defaults of a parameter or values of a constant, as written. Trailing values that are
    /// missing are zero (OSL preallocates and fills in); `%initexpr` parameters hold zero
    /// placeholders and get their value from their init ops.
    pub values: Values,
    /// Every hint, verbatim, in order.
    pub hints: Vec<Hint>,
    pub meta: Vec<Meta>,
    /// `None` for "never" (`%read{2147483647,-1}`) or when the hint is absent.
    pub read: Option<OpSpan>,
    pub write: Option<OpSpan>,
    /// `%derivs`: the symbol needs derivatives.
    pub derivs: bool,
    /// `%initexpr`: the default is an expression computed by the init ops.
    pub initexpr: bool,
    /// Set on a struct placeholder.
    pub layout: Option<StructLayout>,
    /// Set on a flattened struct field.
    pub member_of: Option<StructMember>,
    /// The ops of the `code <name>` section of a parameter.
    pub init_ops: Option<OpRange>,
    /// Line of the declaration in the `.oso`.
    pub line: u32,
}

impl Symbol {
    pub fn is_param(&self) -> bool {
        self.kind.is_param()
    }

    pub fn is_output(&self) -> bool {
        self.kind == SymKind::OutputParam
    }

    pub fn meta(&self, name: &str) -> Option<&Meta> {
        find_meta(&self.meta, name)
    }

    /// Elements of an array (1 for a non-array). An unsized array has as many as its values
    /// hold, as OSL counts its initializers.
    pub fn array_len(&self) -> usize {
        match self.ty.fixed_len() {
            Some(n) => n as usize,
            None => self.values.len() / self.ty.components().max(1),
        }
    }

    /// The constant string of a `const string` symbol.
    pub fn const_string(&self) -> Option<&str> {
        if self.kind != SymKind::Const || self.ty.is_array() {
            return None;
        }
        self.values
            .strings()
            .and_then(|v| v.first())
            .map(String::as_str)
    }
}
