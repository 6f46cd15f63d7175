//! The loaded shader: what one `.oso` file says, owned, typed and resolved.

use std::sync::Arc;

use super::flow::ControlFlow;
use super::hints::{Hint, Meta, find_meta};
use super::instructions::Instruction;
use super::symbols::{OpRange, Symbol, SymbolId};

#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum ShaderType {
    /// `shader` (or the old spelling `generic`).
    Generic,
    Surface,
    Displacement,
    Volume,
    Light,
}

impl ShaderType {
    pub fn from_name(name: &str) -> Option<ShaderType> {
        Some(match name {
            "shader" | "generic" => ShaderType::Generic,
            "surface" => ShaderType::Surface,
            "displacement" => ShaderType::Displacement,
            "volume" => ShaderType::Volume,
            "light" => ShaderType::Light,
            _ => return None,
        })
    }

    pub fn name(self) -> &'static str {
        match self {
            ShaderType::Generic => "shader",
            ShaderType::Surface => "surface",
            ShaderType::Displacement => "displacement",
            ShaderType::Volume => "volume",
            ShaderType::Light => "light",
        }
    }
}

/// The file format version of the first line. It has been `1.00` since 2010 and new opcodes
/// arrive without a bump, so it is recorded, never gated on.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub struct Version {
    pub major: u32,
    pub minor: u32,
}

/// A `code NAME` section: `___main___`, or the init ops of the parameter `NAME`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CodeSection {
    pub name: String,
    /// The parameter an init section computes; `None` for `___main___`.
    pub symbol: Option<SymbolId>,
    pub ops: OpRange,
    /// Line of the `code` marker in the `.oso`.
    pub line: u32,
}

/// The init ops that compute a parameter's default when it has neither a connection nor an
/// instance value.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct ParamInit {
    pub symbol: SymbolId,
    pub ops: OpRange,
}

#[derive(Clone, Debug, PartialEq)]
pub struct OsoFile {
    /// The name used in messages (the path it was loaded from).
    pub path: Arc<str>,
    pub version: Version,
    /// From the `# Compiled by oslc X.Y.Z` comment, e.g. `oslc 1.14.7.0`.
    pub compiled_by: Option<String>,
    pub shader_type: ShaderType,
    pub name: String,
    /// Shader-line hints, verbatim.
    pub hints: Vec<Hint>,
    /// Shader-level `%meta`.
    pub meta: Vec<Meta>,
    /// Parameters first, in declaration order, then globals, locals, temps and constants.
    pub symbols: Vec<Symbol>,
    /// All ops of all sections; jump targets and `%read`/`%write` index this.
    pub code: Vec<Instruction>,
    /// In file order.
    pub sections: Vec<CodeSection>,
    /// One per parameter with init ops, in file order.
    pub param_init: Vec<ParamInit>,
    /// The `___main___` ops.
    pub main: OpRange,
    /// The structured control flow of every section, validated.
    pub flow: ControlFlow,
    /// The source after `%preprocessed_source` (`oslc --embed-source`).
    pub embedded_source: Option<String>,
}

impl OsoFile {
    pub fn symbol(&self, id: SymbolId) -> &Symbol {
        &self.symbols[id.index()]
    }

    /// Looks a symbol up by name (names are unique; the loader checks).
    pub fn find(&self, name: &str) -> Option<SymbolId> {
        self.symbols
            .iter()
            .position(|s| s.name == name)
            .map(|i| SymbolId(i as u32))
    }

    /// Parameters and output parameters, in declaration order (struct placeholders included).
    pub fn params(&self) -> impl Iterator<Item = (SymbolId, &Symbol)> {
        self.symbols
            .iter()
            .enumerate()
            .filter(|(_, s)| s.is_param())
            .map(|(i, s)| (SymbolId(i as u32), s))
    }

    pub fn main_start(&self) -> u32 {
        self.main.start
    }

    /// Shader-level metadata by name.
    pub fn meta(&self, name: &str) -> Option<&Meta> {
        find_meta(&self.meta, name)
    }

    /// The instruction at `pc`, if any.
    pub fn op(&self, pc: u32) -> Option<&Instruction> {
        self.code.get(pc as usize)
    }
}
