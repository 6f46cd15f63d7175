//! The `.oso` loader: OSL bytecode files (as written by `oslc`) into an owned, typed and
//! validated [`OsoFile`].
//!
//! There is no prose specification of `.oso`; OSL's `osolex.l`, `osogram.y` and the loader
//! `loadshader.cpp` are the specification, and this module follows them
//! (`shared/reference/osl-vm.md` §1). On top of what OSL checks, the loader resolves every
//! operand to a symbol, types defaults and constants, decodes the hints the VM needs, and
//! rebuilds the structured control flow so that the VM never meets a jump it cannot place.
//! Any input gives either a file or an [`OsoError`] with file, line and column; none panics.
//!
//! ```no_run
//! let shader = nodal_shadevm::oso::load("shaders/matte.oso")?;
//! shader.check_supported()?; // names each opcode the VM cannot run, once
//! for (id, p) in shader.params() {
//!     println!("{:?} {} {} = {:?}", id, p.ty, p.name, p.values);
//! }
//! # Ok::<(), nodal_shadevm::oso::OsoError>(())
//! ```

mod code;
mod declare;
mod errors;
mod escape;
mod file;
mod flow;
mod hints;
mod instructions;
mod lexer;
mod opcodes;
mod parser;
mod support;
mod symbols;
mod types;
mod values;

use std::path::Path;
use std::sync::Arc;

pub use errors::{ErrorKind, OsoError};
pub use escape::unescape;
pub use file::{CodeSection, OsoFile, ParamInit, ShaderType, Version};
pub use flow::{Block, ControlFlow, LoopKind, MAX_NESTING, Node, SectionFlow};
pub use hints::{Hint, HintArg, Meta};
pub use instructions::{ArgAccess, Instruction, SourceLoc};
pub use opcodes::{Opcode, SUPPORTED};
pub use parser::parse;
pub use support::UnsupportedOpcode;
pub use symbols::{OpRange, OpSpan, StructLayout, StructMember, SymKind, Symbol, SymbolId};
pub use types::{ArrayLen, BaseType, MAX_ARRAY_LEN, TypeDesc};
pub use values::{Literal, Values};

/// Reads and parses the `.oso` file at `path`.
pub fn load(path: impl AsRef<Path>) -> Result<OsoFile, OsoError> {
    let path = path.as_ref();
    let name = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| {
        OsoError::new(
            &Arc::from(name.as_str()),
            0,
            0,
            ErrorKind::Io,
            format!("cannot read: {e}"),
        )
    })?;
    parse(&bytes, &name)
}
