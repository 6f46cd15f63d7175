//! Folding at build time: an op whose inputs are all known when the group is built —
//! constants, parameters with a fixed value (an instance value or a literal default, not
//! connected, not a primitive variable, never written by code), and temporaries folded
//! before — and whose only output is a temporary or local written by no other op, is run
//! once on the group's register image and not emitted. Shader networks are mostly
//! parameter arithmetic (`roughness * roughness`, Fresnel at a fixed IOR), so this removes
//! a good share of the work of every shade.
//!
//! OSL widens the `%write` range of a symbol written inside a loop to the whole loop, so
//! loop-carried values never count as singly written.

use super::exec_pure::{is_pure, pure};
use super::layout::Slot;
use super::lower::Lowerer;
use crate::oso::{SymKind, SymbolId};

impl Lowerer<'_> {
    fn is_known(&self, id: SymbolId) -> bool {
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
        if self.code.len() == start || !self.code[start..].iter().all(is_pure) {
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
        let sym = self.sym(out);
        let single = sym.write.is_some_and(|w| w.first == pc && w.last == pc);
        if !matches!(sym.kind, SymKind::Temp | SymKind::Local)
            || !single
            || ins.args.iter().filter(|a| **a == out).count() > 1
        {
            return;
        }
        let insts: Vec<_> = self.code.drain(start..).collect();
        for inst in &insts {
            let ran = pure(self.regs, inst);
            debug_assert!(ran, "checked pure above");
        }
        self.known.insert(out.0);
    }
}
