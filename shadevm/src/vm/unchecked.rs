//! Register access without bounds checks, for the interpreter's most frequent
//! instructions, and the check that makes it sound.
//!
//! A checked access loads the file's length (again after every store through `&mut self`),
//! compares and branches: a tenth of the instructions of a shade went to that (callgrind,
//! `shade_profile`). So the frequent register-only instructions — one-value arithmetic,
//! three-value arithmetic and copies, comparisons, the fused branches, runs of copies —
//! are checked once instead, when their group is built: [`in_bounds`] of every instruction
//! of a group (its code and its connections' copies) against the group's register image,
//! and a shade's registers are a copy of that image that nothing resizes. [`pure`]
//! (`exec_pure`), which the group builder also runs on a partial image, checks each
//! instruction itself.
//!
//! [`pure`]: super::exec_pure::pure

use super::inst::{Inst, V3};
use super::layout::Regs;

/// Whether every register that the unchecked arms of `inst` read or write is within
/// `regs`. Instructions run with checked accesses pass.
pub(crate) fn in_bounds(inst: &Inst, regs: &Regs) -> bool {
    let f = |i: u32| (i as usize) < regs.f.len();
    let i = |k: u32| (k as usize) < regs.i.len();
    let c = |k: u32| (k as usize) < regs.c.len();
    // A three-value operand's last value is its furthest (steps are never negative).
    let v3 = |o: V3| o.off.checked_add(o.step.saturating_mul(2)).is_some_and(f);
    let f3 = |d: u32| d.checked_add(2).is_some_and(f);
    match *inst {
        Inst::UnaryS { dst, a, .. } | Inst::CopyF1 { dst, src: a } => f(dst) && f(a),
        Inst::AddS { dst, a, b }
        | Inst::SubS { dst, a, b }
        | Inst::MulS { dst, a, b }
        | Inst::DivS { dst, a, b }
        | Inst::BinaryS { dst, a, b, .. } => f(dst) && f(a) && f(b),
        Inst::Unary3 { dst, a, .. } | Inst::CopyF3 { dst, src: a } => f3(dst) && v3(a),
        Inst::Binary3 { dst, a, b, .. } => f3(dst) && v3(a) && v3(b),
        Inst::CmpF1 { dst, a, b, .. } | Inst::BranchCmpF1 { dst, a, b, .. } => {
            i(dst) && f(a) && f(b)
        }
        Inst::CmpI { dst, a, b, .. }
        | Inst::IBinary { dst, a, b, .. }
        | Inst::BranchCmpI { dst, a, b, .. }
        | Inst::IBinaryJump { dst, a, b, .. } => i(dst) && i(a) && i(b),
        Inst::JumpIfZero { cond, .. } => i(cond),
        Inst::CopyF1s { ref pairs, .. } => pairs.iter().all(|&(d, s)| f(d) && f(s)),
        Inst::CopyCs { ref pairs, .. } => pairs.iter().all(|&(d, s)| c(d) && c(s)),
        _ => true,
    }
}

impl Regs {
    /// Float register `k`.
    ///
    /// # Safety
    /// `k < self.f.len()`.
    #[inline(always)]
    pub(crate) unsafe fn f_at(&self, k: u32) -> f32 {
        // SAFETY: the caller's.
        unsafe { *self.f.get_unchecked(k as usize) }
    }

    /// Stores float register `k`.
    ///
    /// # Safety
    /// `k < self.f.len()`.
    #[inline(always)]
    pub(crate) unsafe fn set_f(&mut self, k: u32, v: f32) {
        // SAFETY: the caller's.
        unsafe { *self.f.get_unchecked_mut(k as usize) = v }
    }

    /// Int register `k`.
    ///
    /// # Safety
    /// `k < self.i.len()`.
    #[inline(always)]
    pub(crate) unsafe fn i_at(&self, k: u32) -> i32 {
        // SAFETY: the caller's.
        unsafe { *self.i.get_unchecked(k as usize) }
    }

    /// Stores int register `k`.
    ///
    /// # Safety
    /// `k < self.i.len()`.
    #[inline(always)]
    pub(crate) unsafe fn set_i(&mut self, k: u32, v: i32) {
        // SAFETY: the caller's.
        unsafe { *self.i.get_unchecked_mut(k as usize) = v }
    }

    /// Copies closure register `s` to `d`.
    ///
    /// # Safety
    /// `d < self.c.len()` and `s < self.c.len()`.
    #[inline(always)]
    pub(crate) unsafe fn copy_c(&mut self, d: u32, s: u32) {
        // SAFETY: the caller's.
        unsafe {
            let v = *self.c.get_unchecked(s as usize);
            *self.c.get_unchecked_mut(d as usize) = v;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vm::inst::Bin;

    fn regs(f: usize, i: usize) -> Regs {
        Regs {
            f: vec![0.0; f],
            i: vec![0; i],
            ..Regs::default()
        }
    }

    #[test]
    fn every_operand_is_checked() {
        let r = regs(10, 4);
        let v = |off, step| V3 { off, step };
        let ok = [
            Inst::MulS { dst: 9, a: 0, b: 1 },
            Inst::Binary3 {
                f: Bin::Add,
                dst: 7,
                a: v(0, 1),
                b: v(9, 0),
            },
            Inst::BranchCmpF1 {
                op: crate::vm::inst::Cmp::Lt,
                dst: 3,
                a: 9,
                b: 9,
                target: 0,
            },
            Inst::CopyF1s {
                pairs: vec![(0, 9), (9, 0)].into(),
                skip: 1,
            },
        ];
        for inst in &ok {
            assert!(in_bounds(inst, &r), "{inst:?}");
        }
        let bad = [
            Inst::MulS {
                dst: 10,
                a: 0,
                b: 1,
            },
            Inst::AddS {
                dst: 0,
                a: 0,
                b: 10,
            },
            Inst::Binary3 {
                f: Bin::Add,
                dst: 8,
                a: v(0, 1),
                b: v(0, 1),
            },
            Inst::Binary3 {
                f: Bin::Add,
                dst: 0,
                a: v(6, 2),
                b: v(0, 0),
            },
            Inst::Binary3 {
                f: Bin::Add,
                dst: 0,
                a: v(u32::MAX, 0),
                b: v(0, u32::MAX),
            },
            Inst::BranchCmpF1 {
                op: crate::vm::inst::Cmp::Lt,
                dst: 4,
                a: 0,
                b: 0,
                target: 0,
            },
            Inst::JumpIfZero { cond: 4, target: 0 },
            Inst::CopyF1s {
                pairs: vec![(0, 1), (1, 10)].into(),
                skip: 1,
            },
            Inst::CopyCs {
                pairs: vec![(0, 0)].into(),
                skip: 0,
            },
        ];
        for inst in &bad {
            assert!(!in_bounds(inst, &r), "{inst:?}");
        }
    }
}
