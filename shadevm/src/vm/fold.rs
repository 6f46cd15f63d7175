//! Folding at build time: an op whose inputs are all known when the group is built —
//! constants, parameters with a fixed value (an instance value or a literal default, not
//! connected, not a primitive variable, never written by code), and temporaries folded
//! before — and whose only output is a temporary or local written by no other op, is run
//! once on the group's register image and not emitted. Shader networks are mostly
//! parameter arithmetic (`roughness * roughness`, Fresnel at a fixed IOR), so this removes
//! a good share of the work of every shade.
//!
//! Closure arithmetic folds the same way, by the arena's rules: a closure value known at
//! build time is always the null closure (the register image's, or an unconnected closure
//! parameter's), a product with a known zero weight or a null closure is null, a product
//! with a known weight of one is its closure, and a sum drops a null operand. Materials
//! weight most of their lobes by parameters (`transmission * transmission_lobe(…)`), so a
//! zero parameter leaves a closure nothing reads, which the entry layer's pruning removes.
//!
//! OSL widens the `%write` range of a symbol written inside a loop to the whole loop, so
//! loop-carried values never count as singly written.

use super::exec_pure::{is_pure, pure};
use super::inst::Inst;
use super::layout::{Class, Slot};
use super::lower::Lowerer;
use crate::oso::{Opcode, SymKind, SymbolId};

/// A closure operation's result, when build-time knowledge decides it.
enum ClosureFold {
    Null,
    Copy(SymbolId),
}

impl Lowerer<'_> {
    pub fn is_known(&self, id: SymbolId) -> bool {
        let s = self.sym(id);
        match s.kind {
            SymKind::Const => true,
            SymKind::Param => {
                s.write.is_none()
                    && !self.connected.contains_key(&id.0)
                    && self.fixed_params.contains(&id.0)
            }
            SymKind::Temp | SymKind::Local => self.known.contains(&id.0),
            _ => false,
        }
    }

    /// Whether condition `c` is true, when it is known at build time: as `branch_unless`
    /// reads it (an int's first value; a float's values, any not zero).
    pub fn known_truth(&self, c: SymbolId) -> Option<bool> {
        if !self.is_known(c) {
            return None;
        }
        let s = self.slot(c);
        let (o, n) = (s.off as usize, s.total().max(1) as usize);
        match s.class {
            Class::Int => Some(self.regs.i[o] != 0),
            Class::Float => Some(self.regs.f[o..o + n].iter().any(|v| *v != 0.0)),
            _ => None,
        }
    }

    /// The value of index `i` when it is an int known at build time and within `0..len`:
    /// an element access through it is then a copy (out of range, the access stays, to
    /// report and clamp when it runs).
    pub fn known_index(&self, i: SymbolId, len: u32) -> Option<u32> {
        let s = self.slot(i);
        if s.class != Class::Int || !self.is_known(i) {
            return None;
        }
        let v = self.regs.i[s.off as usize];
        (v >= 0 && (v as u32) < len).then_some(v as u32)
    }

    /// Whether the storage `s` holds a value known at build time: every symbol it belongs
    /// to is (and there is one).
    pub fn is_known_slot(&self, s: Slot) -> bool {
        let mut owners = (0..self.slots.len() as u32)
            .map(SymbolId)
            .filter(|id| self.slots[id.index()] == s)
            .peekable();
        owners.peek().is_some() && owners.all(|id| self.is_known(id))
    }

    /// Folds op `pc`, whose instructions start at `start`, when it qualifies.
    pub fn fold(&mut self, pc: u32, start: usize) {
        // Out of range, an instruction would not run here (see `pure`); the group's
        // check reports it.
        let runs = |i: &Inst| is_pure(i) && super::unchecked::in_bounds(i, self.regs);
        if self.code.len() == start || !self.code[start..].iter().all(runs) {
            return;
        }
        let ins = &self.file.code[pc as usize];
        let mut out = None;
        for (i, a) in ins.args.iter().enumerate() {
            let access = ins.access(i);
            if access.writes() {
                if out.is_some() || access.reads() {
                    return;
                }
                out = Some(*a);
            } else if access.reads() && !self.is_known(*a) {
                return;
            }
        }
        let Some(out) = out else { return };
        if !self.foldable_output(pc, out) {
            return;
        }
        let insts: Vec<_> = self.code.drain(start..).collect();
        for inst in &insts {
            let ran = pure(self.regs, inst);
            debug_assert!(ran, "checked pure above");
        }
        self.known.insert(out.0);
        self.folded.insert(pc);
    }

    /// Whether `out` may take a value computed at build time for op `pc`: a temporary or
    /// local that only `pc` writes, and only once.
    fn foldable_output(&self, pc: u32, out: SymbolId) -> bool {
        let sym = self.sym(out);
        let single = sym.write.is_some_and(|w| w.first == pc && w.last == pc);
        matches!(sym.kind, SymKind::Temp | SymKind::Local)
            && single
            && self.file.code[pc as usize]
                .args
                .iter()
                .filter(|a| **a == out)
                .count()
                == 1
    }

    /// The value of a known int or float symbol, every component equal to `v`.
    fn known_all(&self, id: SymbolId, v: f32) -> bool {
        if !self.is_known(id) {
            return false;
        }
        let s = self.slot(id);
        let (o, n) = (s.off as usize, s.comps as usize);
        match s.class {
            Class::Float => self.regs.f[o..o + n].iter().all(|x| *x == v),
            Class::Int => self.regs.i[o..o + n].iter().all(|x| *x as f32 == v),
            _ => false,
        }
    }

    /// Closure `op` (`d = x op y`, `x` or `y` a closure) folded at build time when the
    /// operands decide it; `false` when it must run.
    pub fn fold_closure(
        &mut self,
        pc: u32,
        op: Opcode,
        d: SymbolId,
        x: SymbolId,
        y: SymbolId,
    ) -> bool {
        let closure = |id: SymbolId| self.slot(id).class == Class::Closure;
        let null = |id: SymbolId| closure(id) && self.is_known(id);
        // Operand types the decoder rejects are left to it.
        let result = match op {
            Opcode::Add if !(closure(x) && closure(y)) => return false,
            Opcode::Add if null(x) && null(y) => ClosureFold::Null,
            Opcode::Add if null(x) => ClosureFold::Copy(y),
            Opcode::Add if null(y) => ClosureFold::Copy(x),
            Opcode::Mul if closure(x) != closure(y) => {
                let (c, w) = if closure(x) { (x, y) } else { (y, x) };
                if null(c) || self.known_all(w, 0.0) {
                    ClosureFold::Null
                } else if self.known_all(w, 1.0) {
                    ClosureFold::Copy(c)
                } else {
                    return false;
                }
            }
            _ => return false,
        };
        let dst = self.slot(d).off;
        match result {
            ClosureFold::Null if self.foldable_output(pc, d) => {
                self.known.insert(d.0);
                self.folded.insert(pc);
            }
            ClosureFold::Null => self.emit(Inst::NullC { dst, n: 1 }),
            ClosureFold::Copy(s) => {
                let src = self.slot(s).off;
                if src != dst {
                    self.emit(Inst::CopyC { dst, src, n: 1 });
                }
            }
        }
        true
    }
}
