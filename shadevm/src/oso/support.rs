//! Which opcodes of a shader the VM cannot run. A shader with such an op must be reported,
//! never half-run: the check names each missing opcode once, with where it is first used.

use super::errors::{ErrorKind, OsoError};
use super::file::OsoFile;
use super::instructions::SourceLoc;
use super::opcodes::Opcode;

/// One opcode outside [`SUPPORTED`](super::opcodes::SUPPORTED).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnsupportedOpcode {
    pub opcode: Opcode,
    /// How many ops use it.
    pub uses: usize,
    /// The first op using it.
    pub first_pc: u32,
    /// Its OSL source position (`%filename`/`%line`).
    pub source: SourceLoc,
    /// Its line in the `.oso`.
    pub line: u32,
}

impl OsoFile {
    /// The unsupported opcodes, each once, in order of first use.
    pub fn unsupported_opcodes(&self) -> Vec<UnsupportedOpcode> {
        let mut out: Vec<UnsupportedOpcode> = Vec::new();
        for (pc, ins) in self.code.iter().enumerate() {
            if ins.opcode.is_supported() {
                continue;
            }
            match out.iter_mut().find(|u| u.opcode == ins.opcode) {
                Some(u) => u.uses += 1,
                None => out.push(UnsupportedOpcode {
                    opcode: ins.opcode,
                    uses: 1,
                    first_pc: pc as u32,
                    source: ins.source.clone(),
                    line: ins.line,
                }),
            }
        }
        out
    }

    /// An error naming the shader and every unsupported opcode, or `Ok` when the VM can run
    /// all of it. The error's line is the `.oso` line of the first unsupported op.
    pub fn check_supported(&self) -> Result<(), OsoError> {
        let missing = self.unsupported_opcodes();
        let Some(first) = missing.first() else {
            return Ok(());
        };
        let list = missing
            .iter()
            .map(|u| {
                let uses = if u.uses == 1 {
                    String::new()
                } else {
                    format!(", {} uses", u.uses)
                };
                format!("{} (at {}{uses})", u.opcode, u.source)
            })
            .collect::<Vec<_>>()
            .join(", ");
        Err(OsoError::new(
            &self.path,
            first.line,
            0,
            ErrorKind::Unsupported,
            format!(
                "shader \"{}\" uses {} opcode{} the VM does not support: {list}",
                self.name,
                missing.len(),
                if missing.len() == 1 { "" } else { "s" }
            ),
        ))
    }
}
