//! Reading one point's registers wherever they are: a one-point register file, or one lane
//! of a batch's. The handlers a batch runs lane by lane on its own registers (closure
//! construction) are written once, against this.

use glam::Vec3;

use super::layout::{F, Regs};
use super::strings::StrId;
use crate::closure::ClosureRef;

pub(crate) trait RegView {
    fn f(&self, k: u32) -> f32;
    fn i(&self, k: u32) -> i32;
    fn s(&self, k: u32) -> StrId;
    fn c(&self, k: u32) -> ClosureRef;

    /// Value `k` of `o` (a one-value operand broadcasts), as `access::get`.
    #[inline(always)]
    fn get(&self, o: F, k: u32) -> f32 {
        self.f(o.off + if o.n == 1 { 0 } else { k })
    }

    #[inline(always)]
    fn get3(&self, o: F) -> Vec3 {
        Vec3::new(self.get(o, 0), self.get(o, 1), self.get(o, 2))
    }

    /// A colour or vector operand; a one-value operand as a grey.
    #[inline(always)]
    fn triple(&self, o: F) -> Vec3 {
        if o.n >= 3 {
            self.get3(o)
        } else {
            Vec3::splat(self.get(o, 0))
        }
    }
}

impl RegView for Regs {
    #[inline(always)]
    fn f(&self, k: u32) -> f32 {
        self.f[k as usize]
    }
    #[inline(always)]
    fn i(&self, k: u32) -> i32 {
        self.i[k as usize]
    }
    #[inline(always)]
    fn s(&self, k: u32) -> StrId {
        self.s[k as usize]
    }
    #[inline(always)]
    fn c(&self, k: u32) -> ClosureRef {
        self.c[k as usize]
    }
}
