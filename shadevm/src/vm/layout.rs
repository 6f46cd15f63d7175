//! Where each symbol lives: every value is flattened into typed register files (floats,
//! ints, strings, closures). A float symbol that carries derivatives holds three blocks,
//! value then d/dx then d/dy, each `comps × len` floats long — OSL's `Dual2` layout, so an
//! operand is an offset plus the distance to its derivative blocks.

use super::strings::StrId;
use crate::closure::ClosureRef;
use crate::oso::BaseType;

/// Which register file a symbol lives in.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Class {
    Float,
    Int,
    Str,
    Closure,
    /// Struct placeholders: no storage (code only touches the flattened fields).
    None,
}

/// A symbol's storage.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct Slot {
    pub class: Class,
    pub base: BaseType,
    pub off: u32,
    /// Scalars per element: 1, 3 or 16.
    pub comps: u32,
    /// Elements: 1 unless an array.
    pub len: u32,
    pub array: bool,
    pub derivs: bool,
}

impl Slot {
    pub fn total(&self) -> u32 {
        self.comps * self.len
    }

    /// The whole symbol as a float operand.
    pub fn f(&self) -> F {
        F {
            off: self.off,
            n: self.total(),
            dstride: if self.derivs { self.total() } else { 0 },
        }
    }
}

/// A float operand: `n` values at `off`; when `dstride` is not 0 the x and y partials of
/// value `k` are at `off + k + dstride` and `off + k + 2·dstride`.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
pub struct F {
    pub off: u32,
    pub n: u32,
    pub dstride: u32,
}

impl F {
    pub fn has_derivs(&self) -> bool {
        self.dstride != 0
    }

    /// Component `i` as a one-value operand with the same derivative blocks.
    pub fn comp(&self, i: u32) -> F {
        F {
            off: self.off + i,
            n: 1,
            dstride: self.dstride,
        }
    }
}

/// The register files of one group (its initial image) or of one shade.
#[derive(Clone, Debug, Default)]
pub struct Regs {
    pub f: Vec<f32>,
    pub i: Vec<i32>,
    pub s: Vec<StrId>,
    pub c: Vec<ClosureRef>,
}

impl Regs {
    /// Becomes a copy of `other`, reusing this one's allocations.
    pub fn reset_from(&mut self, other: &Regs) {
        self.f.clone_from(&other.f);
        self.i.clone_from(&other.i);
        self.s.clone_from(&other.s);
        self.c.clone_from(&other.c);
    }

    /// Reserves storage for a symbol of `base` type, `len` elements.
    pub fn alloc(
        &mut self,
        class: Class,
        base: BaseType,
        len: u32,
        array: bool,
        derivs: bool,
    ) -> Slot {
        let comps = base.components() as u32;
        let total = comps * len;
        let off = match class {
            Class::Float => {
                let off = self.f.len();
                let blocks = if derivs { 3 } else { 1 };
                self.f.resize(off + (total * blocks) as usize, 0.0);
                off
            }
            Class::Int => {
                let off = self.i.len();
                self.i.resize(off + total as usize, 0);
                off
            }
            Class::Str => {
                let off = self.s.len();
                self.s.resize(off + total as usize, StrId::EMPTY);
                off
            }
            Class::Closure => {
                let off = self.c.len();
                self.c.resize(off + len as usize, ClosureRef::NULL);
                off
            }
            Class::None => 0,
        } as u32;
        Slot {
            class,
            base,
            off,
            comps: if class == Class::Closure { 1 } else { comps },
            len,
            array,
            derivs: derivs && class == Class::Float,
        }
    }
}
