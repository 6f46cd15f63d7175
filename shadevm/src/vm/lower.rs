//! Lowering one layer's code: the structured control flow the loader rebuilt becomes plain
//! jumps, and every op becomes typed instructions (the `decode_*` modules). Code of all the
//! layers of a group lands in one instruction vector; jump targets are absolute.

use std::collections::HashMap;

use super::build::GroupError;
use super::inst::Inst;
use super::layout::{Class, F, Regs, Slot};
use super::prune::Folded;
use super::strings::StringTable;
use crate::closure::ClosureRegistry;
use crate::oso::BaseType;
use crate::oso::{Block, LoopKind, Node, OsoFile, SymKind, Symbol, SymbolId};

type Label = usize;

/// Where an instruction came from, for messages at run time.
#[derive(Clone, Debug)]
pub struct OpOrigin {
    pub layer: u32,
    pub pc: u32,
}

pub struct Lowerer<'a> {
    pub file: &'a OsoFile,
    pub layer: u32,
    pub layer_name: &'a str,
    pub slots: &'a [Slot],
    pub regs: &'a mut Regs,
    pub strings: &'a mut StringTable,
    pub code: &'a mut Vec<Inst>,
    pub origins: &'a mut Vec<OpOrigin>,
    /// Connections feeding each parameter of this layer, by symbol index.
    pub connected: &'a HashMap<u32, Vec<u32>>,
    /// Value of `isconnected()` per symbol index (1 input connected, 2 output connected).
    pub connection_state: &'a HashMap<u32, i32>,
    pub registry: &'a ClosureRegistry,
    pub warnings: &'a mut Vec<String>,
    /// Ops to lower (`None`: all); see `prune`.
    pub live: Option<Vec<bool>>,
    labels: Vec<Option<u32>>,
    patches: Vec<(usize, Label)>,
    loops: Vec<(Label, Label)>,
    calls: Vec<Label>,
    section_end: Label,
    consts_i: HashMap<i32, u32>,
    consts_s: HashMap<String, u32>,
    /// Temporaries and locals whose value was computed at build time (see `fold`).
    pub known: std::collections::HashSet<u32>,
    /// Ops that emitted nothing because their result is known (see `fold`).
    pub folded: std::collections::HashSet<u32>,
    /// Ops of branches that never run: the arm an `if` on a condition known at build time
    /// does not take.
    pub skipped: std::collections::HashSet<u32>,
    /// The last op lowered and where its code starts and ends.
    last_op: Option<(u32, usize, usize)>,
    /// By the position of an `if`'s jump: where the code computing only its condition
    /// starts (see `Node::If`).
    cond_code: HashMap<usize, usize>,
    /// Parameters whose value is fixed when the group is built (instance value or literal
    /// default; no init code run, no primitive variable), by symbol index.
    pub fixed_params: std::collections::HashSet<u32>,
}

impl<'a> Lowerer<'a> {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        file: &'a OsoFile,
        layer: u32,
        layer_name: &'a str,
        slots: &'a [Slot],
        regs: &'a mut Regs,
        strings: &'a mut StringTable,
        code: &'a mut Vec<Inst>,
        origins: &'a mut Vec<OpOrigin>,
        connected: &'a HashMap<u32, Vec<u32>>,
        connection_state: &'a HashMap<u32, i32>,
        registry: &'a ClosureRegistry,
        warnings: &'a mut Vec<String>,
    ) -> Self {
        Lowerer {
            file,
            layer,
            layer_name,
            slots,
            regs,
            strings,
            code,
            origins,
            connected,
            connection_state,
            registry,
            warnings,
            live: None,
            labels: Vec::new(),
            patches: Vec::new(),
            loops: Vec::new(),
            calls: Vec::new(),
            section_end: 0,
            consts_i: HashMap::new(),
            consts_s: HashMap::new(),
            known: std::collections::HashSet::new(),
            folded: std::collections::HashSet::new(),
            skipped: std::collections::HashSet::new(),
            last_op: None,
            cond_code: HashMap::new(),
            fixed_params: std::collections::HashSet::new(),
        }
    }

    /// Lowers a code section (a parameter's init ops or `___main___`).
    pub fn section(&mut self, body: &Block) -> Result<(), GroupError> {
        self.section_end = self.new_label();
        self.block(body)?;
        let end = self.section_end;
        self.place(end);
        Ok(())
    }

    /// Lowers a section that runs only when int register `cond` is non-zero.
    pub fn section_guarded(&mut self, cond: u32, body: &Block) -> Result<(), GroupError> {
        let skip = self.new_label();
        self.jump_if_zero(cond, skip);
        self.section(body)?;
        self.place(skip);
        Ok(())
    }

    /// Resolves every jump; call once the layer is lowered.
    pub fn finish(self) -> Folded {
        for (at, label) in self.patches {
            let target = self.labels[label].expect("every label is placed");
            match &mut self.code[at] {
                Inst::Jump(t) | Inst::JumpIfZero { target: t, .. } => *t = target,
                _ => unreachable!("patches point at jumps"),
            }
        }
        Folded {
            ops: self.folded,
            syms: self.known,
            skipped: self.skipped,
        }
    }

    fn new_label(&mut self) -> Label {
        self.labels.push(None);
        self.labels.len() - 1
    }

    /// Places `l` at the end of the code. Jumps that would land on the next instruction go:
    /// pruning and folding often leave an arm or a function tail empty, and such a jump
    /// still costs a dispatch per shade.
    fn place(&mut self, l: Label) {
        self.labels[l] = Some(self.code.len() as u32);
        while self.drop_trailing_jump() {}
    }

    pub fn jump(&mut self, l: Label) {
        self.patches.push((self.code.len(), l));
        self.code.push(Inst::Jump(u32::MAX));
    }

    /// Removes the last instruction when it is a jump to the position right after it, and
    /// moves the labels placed there onto the code that now follows; `true` if it did.
    fn drop_trailing_jump(&mut self) -> bool {
        let end = self.code.len();
        let Some(&(at, label)) = self.patches.last() else {
            return false;
        };
        if at + 1 != end || self.labels[label] != Some(end as u32) {
            return false;
        }
        self.patches.pop();
        self.code.pop();
        for l in self.labels.iter_mut().filter(|l| **l == Some(end as u32)) {
            *l = Some(at as u32);
        }
        // A branch's condition, computed only for it, goes too.
        if let Some(start) = self.cond_code.remove(&at)
            && self.patches.last().is_none_or(|&(p, _)| p < start)
        {
            self.truncate_to(start);
        }
        self.cond_code.retain(|&p, _| p < self.code.len());
        true
    }

    /// Drops the code from `at` on, which holds no jump, moving the labels placed there
    /// to `at`.
    fn truncate_to(&mut self, at: usize) {
        debug_assert!(self.patches.iter().all(|&(p, _)| p < at));
        self.code.truncate(at);
        for l in self.labels.iter_mut().flatten() {
            if *l as usize > at {
                *l = at as u32;
            }
        }
    }

    fn jump_if_zero(&mut self, cond: u32, l: Label) {
        self.patches.push((self.code.len(), l));
        self.code.push(Inst::JumpIfZero {
            cond,
            target: u32::MAX,
        });
    }

    /// Emits "jump to `l` when `cond` is zero", with `cond` read as a truth value (ints as
    /// they are, floats and other types compared with zero).
    pub fn branch_unless(&mut self, pc: u32, cond: SymbolId, l: Label) -> Result<(), GroupError> {
        let s = self.slot(cond);
        let c = match s.class {
            Class::Int => s.off,
            Class::Float => {
                let t = self.tmp_i(1);
                let zero = self.tmp_f_const(&[0.0]);
                self.emit(Inst::CmpF {
                    op: super::inst::Cmp::Neq,
                    dst: t,
                    a: s.f(),
                    b: zero,
                });
                t
            }
            _ => return Err(self.err(pc, "a condition must be an int or a float")),
        };
        self.jump_if_zero(c, l);
        Ok(())
    }

    fn block(&mut self, b: &Block) -> Result<(), GroupError> {
        for n in &b.nodes {
            self.node(n)?;
        }
        Ok(())
    }

    fn node(&mut self, n: &Node) -> Result<(), GroupError> {
        match n {
            Node::Op(pc) => {
                if self.live.as_ref().is_some_and(|l| !l[*pc as usize]) {
                    return Ok(());
                }
                let start = self.code.len();
                self.op(*pc)?;
                self.last_op = Some((*pc, start, self.code.len()));
                Ok(())
            }
            Node::If {
                pc,
                cond,
                then_block,
                else_block,
            } => {
                // A condition known at build time: only the arm it takes.
                if let Some(taken) = self.known_truth(*cond) {
                    let (run, skip) = if taken {
                        (then_block, else_block)
                    } else {
                        (else_block, then_block)
                    };
                    self.skipped.extend(skip.ops.start..skip.ops.end);
                    return self.block(run);
                }
                let before = self.code.len();
                // The op just before that computed the condition, if it emitted the code
                // right before this.
                let cond_op = self
                    .last_op
                    .filter(|&(p, _, end)| p + 1 == *pc && end == before);
                let (l_else, l_end) = (self.new_label(), self.new_label());
                self.use_params(*pc, &[*cond]);
                self.branch_unless(*pc, *cond, l_else)?;
                let branch_end = self.code.len();
                // When both arms come out empty, the branch's jump is dropped as a jump to
                // the next instruction (maybe only once the function's end is placed): then
                // its condition's code goes with it, if nothing else reads the condition.
                if branch_end > before
                    && self.code[before..branch_end - 1]
                        .iter()
                        .all(super::exec_pure::is_pure)
                {
                    let sym = self.sym(*cond);
                    let only_here = sym.kind == SymKind::Temp
                        && sym.read.is_some_and(|r| r.first == *pc && r.last == *pc)
                        && sym
                            .write
                            .is_some_and(|w| w.first + 1 == *pc && w.last + 1 == *pc);
                    let start = match cond_op {
                        Some((_, start, _))
                            if only_here
                                && self.code[start..before]
                                    .iter()
                                    .all(super::exec_pure::is_pure) =>
                        {
                            start
                        }
                        _ => before,
                    };
                    self.cond_code.insert(branch_end - 1, start);
                }
                self.block(then_block)?;
                if !else_block.nodes.is_empty() {
                    self.jump(l_end);
                }
                self.place(l_else);
                self.block(else_block)?;
                self.place(l_end);
                Ok(())
            }
            Node::Loop {
                pc,
                kind,
                cond,
                init,
                test,
                body,
                step,
            } => {
                let l_cond = self.new_label();
                let l_body = self.new_label();
                let l_step = self.new_label();
                let l_done = self.new_label();
                self.block(init)?;
                if *kind == LoopKind::DoWhile {
                    self.jump(l_body);
                }
                self.place(l_cond);
                self.block(test)?;
                self.use_params(*pc, &[*cond]);
                self.branch_unless(*pc, *cond, l_done)?;
                self.place(l_body);
                self.loops.push((l_step, l_done));
                self.block(body)?;
                self.loops.pop();
                self.place(l_step);
                self.block(step)?;
                self.jump(l_cond);
                self.place(l_done);
                Ok(())
            }
            Node::Call { body, .. } => {
                let l_end = self.new_label();
                self.calls.push(l_end);
                self.block(body)?;
                self.calls.pop();
                self.place(l_end);
                Ok(())
            }
            Node::Break { pc, .. } => {
                let Some(&(_, done)) = self.loops.last() else {
                    return Err(self.err(*pc, "break outside a loop"));
                };
                self.jump(done);
                Ok(())
            }
            Node::Continue { pc, .. } => {
                let Some(&(step, _)) = self.loops.last() else {
                    return Err(self.err(*pc, "continue outside a loop"));
                };
                self.jump(step);
                Ok(())
            }
            Node::Return { .. } => {
                let target = self.calls.last().copied().unwrap_or(self.section_end);
                self.jump(target);
                Ok(())
            }
        }
    }

    // ---- helpers shared by the decoders ----

    pub fn sym(&self, id: SymbolId) -> &'a Symbol {
        self.file.symbol(id)
    }

    pub fn slot(&self, id: SymbolId) -> Slot {
        self.slots[id.index()]
    }

    pub fn emit(&mut self, i: Inst) {
        self.code.push(i);
    }

    /// An index into the group's op origins for `pc`, for run-time messages.
    pub fn origin(&mut self, pc: u32) -> u32 {
        self.origins.push(OpOrigin {
            layer: self.layer,
            pc,
        });
        (self.origins.len() - 1) as u32
    }

    pub fn err(&self, pc: u32, msg: impl std::fmt::Display) -> GroupError {
        let ins = &self.file.code[pc as usize];
        GroupError::new(format!(
            "{}:{} ({}), layer \"{}\", op {}: {msg}",
            self.file.path, ins.line, ins.source, self.layer_name, ins.opcode
        ))
    }

    pub fn warn(&mut self, pc: u32, msg: impl std::fmt::Display) {
        let ins = &self.file.code[pc as usize];
        self.warnings.push(format!(
            "{}:{} ({}), layer \"{}\": {msg}",
            self.file.path, ins.line, ins.source, self.layer_name
        ));
    }

    /// Emits the upstream runs for any connected parameter among `args`, before they are read.
    pub fn use_params(&mut self, _pc: u32, args: &[SymbolId]) {
        let mut seen: Vec<u32> = Vec::new();
        for a in args {
            if let Some(conns) = self.connected.get(&a.0) {
                for &c in conns {
                    if !seen.contains(&c) {
                        seen.push(c);
                        self.emit(Inst::UseParam { conn: c });
                    }
                }
            }
        }
    }

    pub fn tmp_f(&mut self, n: u32, derivs: bool) -> F {
        let off = self.regs.f.len() as u32;
        let blocks = if derivs { 3 } else { 1 };
        self.regs
            .f
            .resize(self.regs.f.len() + (n * blocks) as usize, 0.0);
        F {
            off,
            n,
            dstride: if derivs { n } else { 0 },
        }
    }

    /// A float register preset to `v` (never written by code).
    pub fn tmp_f_const(&mut self, v: &[f32]) -> F {
        let f = self.tmp_f(v.len() as u32, false);
        self.regs.f[f.off as usize..(f.off + f.n) as usize].copy_from_slice(v);
        f
    }

    pub fn tmp_i(&mut self, n: u32) -> u32 {
        let off = self.regs.i.len() as u32;
        self.regs.i.resize(self.regs.i.len() + n as usize, 0);
        off
    }

    pub fn const_i(&mut self, v: i32) -> u32 {
        if let Some(&o) = self.consts_i.get(&v) {
            return o;
        }
        let o = self.tmp_i(1);
        self.regs.i[o as usize] = v;
        self.consts_i.insert(v, o);
        o
    }

    pub fn const_s(&mut self, s: &str) -> u32 {
        if let Some(&o) = self.consts_s.get(s) {
            return o;
        }
        let id = self.strings.intern(s);
        let o = self.regs.s.len() as u32;
        self.regs.s.push(id);
        self.consts_s.insert(s.to_string(), o);
        o
    }

    /// `s` as a float operand: ints are converted into a temporary first.
    pub fn fl(&mut self, pc: u32, s: Slot) -> Result<F, GroupError> {
        match s.class {
            Class::Float => Ok(s.f()),
            Class::Int => {
                if self.is_known_slot(s) {
                    // Converted once, into the register image, rather than on every shade.
                    let (o, n) = (s.off as usize, s.total() as usize);
                    let v: Vec<f32> = self.regs.i[o..o + n].iter().map(|&i| i as f32).collect();
                    return Ok(self.tmp_f_const(&v));
                }
                let t = self.tmp_f(s.total(), false);
                self.emit(Inst::IntToFloat { dst: t, src: s.off });
                Ok(t)
            }
            _ => Err(self.err(pc, "expected a number")),
        }
    }

    pub fn is_string(&self, id: SymbolId) -> bool {
        self.slot(id).class == Class::Str
    }

    pub fn base(&self, id: SymbolId) -> BaseType {
        self.sym(id).ty.base
    }
}

#[cfg(test)]
mod tests {
    use crate::closure::ClosureRegistry;
    use crate::vm::inst::Inst;
    use crate::vm::{ConnectionSpec, LayerSpec, ParamValue, ShaderGroup};

    /// standardsurface without coat, pruned, leaves arms empty (the closures it would build
    /// are gone); none of its jumps may land on the instruction after it.
    #[test]
    fn no_jump_lands_on_the_next_instruction() {
        let lib = |n: &str| crate::library::get(n).expect("a library shader");
        let layers = [
            LayerSpec {
                name: "noise".into(),
                shader: lib("fbm"),
                values: vec![],
            },
            LayerSpec {
                name: "material".into(),
                shader: lib("standardsurface"),
                values: vec![("coat".into(), ParamValue::Float(vec![0.0]))],
            },
        ];
        let conn = ConnectionSpec {
            src_layer: "noise".into(),
            src_param: "Fout".into(),
            dst_layer: "material".into(),
            dst_param: "specular_roughness".into(),
        };
        let g = ShaderGroup::build_pruned(&layers, &[conn], ClosureRegistry::standard())
            .expect("the network builds");
        for (pc, inst) in g.code.iter().enumerate() {
            if let Inst::Jump(t) | Inst::JumpIfZero { target: t, .. } = inst {
                assert_ne!(*t as usize, pc + 1, "{pc}: {inst:?}");
            }
        }
    }
}
