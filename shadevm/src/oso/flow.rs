//! Structured control flow, rebuilt from jump targets (OSL's `llvm_gen_if`, `llvm_gen_loop_op`,
//! `llvm_gen_loopmod_op`, `llvm_gen_functioncall`; `pc` is the control op's own index):
//!
//! - `if cond ELSE END`: then `[pc+1, ELSE)`, else `[ELSE, END)`, continue at END;
//! - `for|while|dowhile cond COND BODY STEP DONE`: init `[pc+1, COND)`, condition code
//!   `[COND, BODY)` computing `cond`, body `[BODY, STEP)`, step `[STEP, DONE)`, exit to DONE;
//!   `for`/`while` test first, `dowhile` runs the body first;
//! - `functioncall name END`: an inlined body `[pc+1, END)`;
//! - `break` jumps to DONE and `continue` to STEP of the innermost loop; `return` to the END
//!   of the innermost functioncall (or, outside any, to the end of the code section).
//!
//! Every block must lie inside its parent, so the tree is the proof that the targets nest; the
//! VM lowers it to plain jumps (scalar) or keeps it for lane masks (batched). As in OSL, the
//! innermost loop of a `break` is found across inlined-function boundaries.

use std::sync::Arc;

use super::errors::{ErrorKind, OsoError};
use super::file::CodeSection;
use super::instructions::Instruction;
use super::opcodes::Opcode;
use super::symbols::{OpRange, Symbol, SymbolId};

/// Deeper nesting is refused, so that no input can exhaust the stack. Real shaders, with
/// every function inlined, stay far below it.
pub const MAX_NESTING: usize = 256;

#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum LoopKind {
    For,
    While,
    DoWhile,
}

/// A contiguous run of ops and the statements they form.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Block {
    pub ops: OpRange,
    pub nodes: Vec<Node>,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Node {
    /// Any op without jump targets (including `exit` and `end`).
    Op(u32),
    If {
        pc: u32,
        cond: SymbolId,
        then_block: Block,
        else_block: Block,
    },
    Loop {
        pc: u32,
        kind: LoopKind,
        /// Computed by `test`, read by the loop op.
        cond: SymbolId,
        init: Block,
        test: Block,
        body: Block,
        step: Block,
    },
    /// `functioncall` (or the optimizer's `functioncall_nr`, which has no early return).
    Call {
        pc: u32,
        /// The function's name, from the constant string argument.
        function: Option<String>,
        body: Block,
    },
    Break {
        pc: u32,
        /// DONE of the innermost loop.
        target: u32,
    },
    Continue {
        pc: u32,
        /// STEP of the innermost loop.
        target: u32,
    },
    Return {
        pc: u32,
        /// END of the innermost functioncall, or the end of the section.
        target: u32,
    },
}

impl Node {
    /// The index of the op the node starts at.
    pub fn pc(&self) -> u32 {
        match *self {
            Node::Op(pc)
            | Node::If { pc, .. }
            | Node::Loop { pc, .. }
            | Node::Call { pc, .. }
            | Node::Break { pc, .. }
            | Node::Continue { pc, .. }
            | Node::Return { pc, .. } => pc,
        }
    }

    /// The blocks nested in this node, in op order.
    pub fn blocks(&self) -> Vec<&Block> {
        match self {
            Node::If {
                then_block,
                else_block,
                ..
            } => vec![then_block, else_block],
            Node::Loop {
                init,
                test,
                body,
                step,
                ..
            } => vec![init, test, body, step],
            Node::Call { body, .. } => vec![body],
            _ => Vec::new(),
        }
    }
}

impl Block {
    /// Visits every node, outer before inner, in op order.
    pub fn visit<'a>(&'a self, f: &mut impl FnMut(&'a Node)) {
        for n in &self.nodes {
            f(n);
            for b in n.blocks() {
                b.visit(f);
            }
        }
    }
}

/// The tree of one code section.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SectionFlow {
    pub name: String,
    /// The parameter of an init section; `None` for `___main___`.
    pub symbol: Option<SymbolId>,
    pub body: Block,
}

#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ControlFlow {
    /// In the order of `OsoFile::sections`.
    pub sections: Vec<SectionFlow>,
}

impl ControlFlow {
    pub fn main(&self) -> Option<&SectionFlow> {
        self.sections.iter().find(|s| s.symbol.is_none())
    }

    pub fn init(&self, param: SymbolId) -> Option<&SectionFlow> {
        self.sections.iter().find(|s| s.symbol == Some(param))
    }
}

struct Walker<'a> {
    file: &'a Arc<str>,
    symbols: &'a [Symbol],
    ops: &'a [Instruction],
    /// (STEP, DONE) of the enclosing loops.
    loops: Vec<(u32, u32)>,
    /// END of the enclosing functioncalls.
    calls: Vec<u32>,
    section_end: u32,
}

pub(super) fn build(
    file: &Arc<str>,
    symbols: &[Symbol],
    ops: &[Instruction],
    sections: &[CodeSection],
) -> Result<ControlFlow, OsoError> {
    let mut flow = ControlFlow::default();
    for s in sections {
        let mut w = Walker {
            file,
            symbols,
            ops,
            loops: Vec::new(),
            calls: Vec::new(),
            section_end: s.ops.end,
        };
        flow.sections.push(SectionFlow {
            name: s.name.clone(),
            symbol: s.symbol,
            body: w.block(s.ops, 0)?,
        });
    }
    Ok(flow)
}

impl Walker<'_> {
    fn err(&self, pc: u32, msg: String) -> OsoError {
        let line = self.ops.get(pc as usize).map_or(0, |i| i.line);
        OsoError::new(self.file, line, 0, ErrorKind::ControlFlow, msg)
    }

    fn block(&mut self, ops: OpRange, depth: usize) -> Result<Block, OsoError> {
        if depth > MAX_NESTING {
            return Err(self.err(
                ops.start,
                format!("control flow nested more than {MAX_NESTING} deep"),
            ));
        }
        let mut nodes = Vec::new();
        let mut pc = ops.start;
        while pc < ops.end {
            let (node, next) = self.node(pc, ops, depth)?;
            nodes.push(node);
            pc = next;
        }
        Ok(Block { ops, nodes })
    }

    fn shape(&self, pc: u32, ins: &Instruction, nargs: usize, what: &str) -> Result<(), OsoError> {
        let njumps = what.split_whitespace().count();
        if ins.args.len() != nargs || ins.jumps.len() != njumps {
            return Err(self.err(
                pc,
                format!(
                    "`{}` at op {pc} needs {nargs} argument(s) and {njumps} jump target(s){}, has {} and {}",
                    ins.opcode,
                    if what.is_empty() { String::new() } else { format!(" ({what})") },
                    ins.args.len(),
                    ins.jumps.len()
                ),
            ));
        }
        Ok(())
    }

    /// Checks `pc+1 <= t0 <= t1 <= ... <= parent.end`.
    fn nested(&self, pc: u32, ins: &Instruction, parent: OpRange) -> Result<(), OsoError> {
        let mut prev = pc + 1;
        for &t in &ins.jumps {
            if t < prev || t > parent.end {
                return Err(self.err(
                    pc,
                    format!(
                        "jump targets {:?} of `{}` at op {pc} do not nest: they must rise from {} \
                         and stay within the enclosing block [{}, {})",
                        ins.jumps,
                        ins.opcode,
                        pc + 1,
                        parent.start,
                        parent.end
                    ),
                ));
            }
            prev = t;
        }
        Ok(())
    }

    fn condition(&self, pc: u32, ins: &Instruction) -> Result<SymbolId, OsoError> {
        let cond = ins.args[0];
        let sym = &self.symbols[cond.index()];
        if !sym.ty.is_scalar_number() {
            return Err(self.err(
                pc,
                format!(
                    "condition `{}` of `{}` at op {pc} is a {}; expected an int or a float",
                    sym.name, ins.opcode, sym.ty
                ),
            ));
        }
        Ok(cond)
    }

    fn node(&mut self, pc: u32, parent: OpRange, depth: usize) -> Result<(Node, u32), OsoError> {
        let ops = self.ops;
        let ins = &ops[pc as usize];
        let range = |a: u32, b: u32| OpRange::new(a, b);
        Ok(match ins.opcode {
            Opcode::If => {
                self.shape(pc, ins, 1, "else end")?;
                self.nested(pc, ins, parent)?;
                let cond = self.condition(pc, ins)?;
                let (els, end) = (ins.jumps[0], ins.jumps[1]);
                let then_block = self.block(range(pc + 1, els), depth + 1)?;
                let else_block = self.block(range(els, end), depth + 1)?;
                (
                    Node::If {
                        pc,
                        cond,
                        then_block,
                        else_block,
                    },
                    end,
                )
            }
            Opcode::For | Opcode::While | Opcode::Dowhile => {
                self.shape(pc, ins, 1, "cond body step done")?;
                self.nested(pc, ins, parent)?;
                let cond = self.condition(pc, ins)?;
                let [c, b, s, d] = [ins.jumps[0], ins.jumps[1], ins.jumps[2], ins.jumps[3]];
                let kind = match ins.opcode {
                    Opcode::For => LoopKind::For,
                    Opcode::While => LoopKind::While,
                    _ => LoopKind::DoWhile,
                };
                let init = self.block(range(pc + 1, c), depth + 1)?;
                self.loops.push((s, d));
                let test = self.block(range(c, b), depth + 1);
                let body = test.and_then(|t| Ok((t, self.block(range(b, s), depth + 1)?)));
                let step = body.and_then(|tb| Ok((tb, self.block(range(s, d), depth + 1)?)));
                self.loops.pop();
                let ((test, body), step) = step?;
                (
                    Node::Loop {
                        pc,
                        kind,
                        cond,
                        init,
                        test,
                        body,
                        step,
                    },
                    d,
                )
            }
            Opcode::Functioncall | Opcode::FunctioncallNr => {
                self.shape(pc, ins, 1, "end")?;
                self.nested(pc, ins, parent)?;
                let end = ins.jumps[0];
                let function = self.symbols[ins.args[0].index()]
                    .const_string()
                    .map(str::to_string);
                self.calls.push(end);
                let body = self.block(range(pc + 1, end), depth + 1);
                self.calls.pop();
                (
                    Node::Call {
                        pc,
                        function,
                        body: body?,
                    },
                    end,
                )
            }
            Opcode::Break | Opcode::Continue => {
                self.shape(pc, ins, 0, "")?;
                let Some(&(step, done)) = self.loops.last() else {
                    return Err(self.err(
                        pc,
                        format!("`{}` at op {pc} is outside any loop", ins.opcode),
                    ));
                };
                let node = if ins.opcode == Opcode::Break {
                    Node::Break { pc, target: done }
                } else {
                    Node::Continue { pc, target: step }
                };
                (node, pc + 1)
            }
            Opcode::Return => {
                self.shape(pc, ins, 0, "")?;
                let target = self.calls.last().copied().unwrap_or(self.section_end);
                (Node::Return { pc, target }, pc + 1)
            }
            _ => {
                if !ins.jumps.is_empty() {
                    return Err(self.err(
                        pc,
                        format!(
                            "`{}` at op {pc} has jump targets {:?} but is not a control op",
                            ins.opcode, ins.jumps
                        ),
                    ));
                }
                (Node::Op(pc), pc + 1)
            }
        })
    }
}
