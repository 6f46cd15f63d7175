//! The registers an instruction reads or writes, for the instructions a batch runs lane by
//! lane with the one-point handlers: their lane's values are copied into that lane's own
//! registers, the handler runs there, and the same registers are copied back. Copying back
//! what was only read is harmless, so one list serves both ways.
//!
//! Only instructions whose every register is named by their operands have a footprint;
//! a group with any other instruction is shaded one point at a time.

use super::LANES;
use super::soa::{Lanes, SoaRegs};
use crate::vm::inst::{Elem, File, Inst, MatSrc, Val};
use crate::vm::layout::{F, Regs};

/// Registers, per file. Built as runs, kept as indices: a lane copies a handful of
/// registers, and a flat list copies them without a loop per run.
#[derive(Clone, Debug, Default)]
pub(crate) struct Footprint {
    f: Vec<u32>,
    i: Vec<u32>,
    s: Vec<u32>,
    c: Vec<u32>,
}

impl Footprint {
    /// The footprint of `inst`, `None` when it is not run lane by lane.
    pub fn of(inst: &Inst) -> Option<Footprint> {
        let mut p = Footprint::default();
        match inst {
            Inst::Unary { dst, a, .. } => p.fo(dst).fo(a),
            Inst::Binary { dst, a, b, .. } => p.fo(dst).fo(a).fo(b),
            Inst::Ternary { dst, a, b, c, .. } => p.fo(dst).fo(a).fo(b).fo(c),
            Inst::FTest { dst, a, .. } => p.int(*dst, 1).fo(a),
            Inst::IUnary { dst, a, .. } => p.int(*dst, 1).int(*a, 1),
            Inst::IntToFloat { dst, src } => p.fo(dst).int(*src, dst.n),
            Inst::FloatToInt { dst, src, n } => p.int(*dst, *n).fo(src),
            Inst::CmpF { dst, a, b, .. } => p.int(*dst, 1).fo(a).fo(b),
            Inst::CmpS { dst, a, b, .. } => p.int(*dst, 1).string(*a, 1).string(*b, 1),
            Inst::CopyF { dst, src } | Inst::Diag { dst, src } => p.fo(dst).fo(src),
            Inst::CheckIndex { dst, idx, .. } => p.int(*dst, 1).int(*idx, 1),
            Inst::GetF {
                dst,
                src,
                comps,
                len,
                idx,
                ..
            } => p.fo(dst).array(src, comps * len).int(*idx, 1),
            Inst::SetF {
                dst,
                src,
                comps,
                len,
                idx,
                ..
            } => p.array(dst, comps * len).fo(src).int(*idx, 1),
            Inst::Get(e) => p.elem(e, e.src, e.comps * e.len).elem(e, e.dst, e.comps),
            Inst::Set(e) => p.elem(e, e.src, e.comps).elem(e, e.dst, e.comps * e.len),
            Inst::Dot { dst, a, b }
            | Inst::Cross { dst, a, b }
            | Inst::Distance { dst, a, b }
            | Inst::MatMul { dst, a, b }
            | Inst::MatDiv { dst, a, b } => p.fo(dst).fo(a).fo(b),
            Inst::Length { dst, a }
            | Inst::Normalize { dst, a }
            | Inst::Luminance { dst, a }
            | Inst::Blackbody { dst, a }
            | Inst::Determinant { dst, a }
            | Inst::Transpose { dst, a }
            | Inst::Deriv { dst, src: a, .. }
            | Inst::FilterWidth { dst, src: a }
            | Inst::Area { dst, p: a }
            | Inst::CalculateNormal { dst, p: a } => p.fo(dst).fo(a),
            Inst::MatrixSpaces {
                dst,
                from,
                to,
                values,
            } => {
                p.fo(dst).string(*from, 1);
                if let Some(to) = to {
                    p.string(*to, 1);
                }
                if let Some(v) = values {
                    p.fo(v);
                }
                &mut p
            }
            Inst::GetMatrix {
                result,
                dst,
                from,
                to,
            } => p.int(*result, 1).fo(dst).string(*from, 1).string(*to, 1),
            Inst::Transform { dst, m, src, .. } => {
                p.fo(dst).fo(src);
                match *m {
                    MatSrc::Reg(k) => p.float(k, 16),
                    MatSrc::Spaces { from, to } => p.string(from, 1).string(to, 1),
                }
            }
            Inst::TransformC {
                dst, from, to, src, ..
            } => p.fo(dst).fo(src).string(*from, 1).string(*to, 1),
            Inst::Noise(op) => {
                p.fo(&op.dst).fo(&op.p);
                for o in [&op.t, &op.pp, &op.pt].into_iter().flatten() {
                    p.fo(o);
                }
                if let Some(n) = op.name {
                    p.string(n, 1);
                }
                &mut p
            }
            Inst::SurfaceArea { dst } => p.fo(dst),
            Inst::Closure(op) => {
                p.closure(op.dst, 1);
                if let Some(w) = &op.weight {
                    p.fo(w);
                }
                for v in op.args.iter().chain(op.keywords.iter().map(|(_, v)| v)) {
                    p.val(v);
                }
                &mut p
            }
            Inst::ClMul { dst, c, w } => p.closure(*dst, 1).closure(*c, 1).fo(w),
            Inst::ClAdd { dst, a, b } => p.closure(*dst, 1).closure(*a, 1).closure(*b, 1),
            Inst::RayType { dst, name } => p.int(*dst, 1).string(*name, 1),
            Inst::Backfacing { dst } | Inst::IsConnected { dst, .. } => p.int(*dst, 1),
            Inst::HashI { dst, src } => p.int(*dst, 1).int(*src, 1),
            Inst::HashF { dst, a, b } => {
                p.int(*dst, 1).fo(a);
                if let Some(b) = b {
                    p.fo(b);
                }
                &mut p
            }
            Inst::GetAttribute(a) => {
                p.int(a.result, 1).string(a.name, 1).val(&a.dst);
                if let Some(o) = a.object {
                    p.string(o, 1);
                }
                if let Some(i) = a.index {
                    p.int(i, 1);
                }
                &mut p
            }
            Inst::Texture(op) => {
                p.fo(&op.dst).string(op.file, 1).fo(&op.s).fo(&op.t);
                for d in op.derivs.iter().flatten() {
                    p.fo(d);
                }
                for o in op.options.iter() {
                    p.val(&o.value);
                }
                &mut p
            }
            Inst::Environment(op) => {
                p.fo(&op.dst).string(op.file, 1).fo(&op.r);
                for d in op.derivs.iter().flatten() {
                    p.fo(d);
                }
                for o in op.options.iter() {
                    p.val(&o.value);
                }
                &mut p
            }
            _ => return None,
        };
        p.dedup();
        // Copied in and out for every point: an instruction that touches a large array
        // (an element by a run-time index) would cost more than its group gains by batching.
        let size = p.f.len() + p.i.len() + p.s.len() + p.c.len();
        (size <= MAX_REGISTERS).then_some(p)
    }

    /// The registers a native instruction (`soa::run`, or the batch loop's control flow)
    /// writes.
    pub fn written(inst: &Inst) -> Footprint {
        let mut p = Footprint::default();
        match *inst {
            Inst::UnaryS { dst, .. }
            | Inst::BinaryS { dst, .. }
            | Inst::AddS { dst, .. }
            | Inst::SubS { dst, .. }
            | Inst::MulS { dst, .. }
            | Inst::DivS { dst, .. }
            | Inst::CopyF1 { dst, .. } => p.float(dst, 1),
            Inst::Unary3 { dst, .. } | Inst::Binary3 { dst, .. } | Inst::CopyF3 { dst, .. } => {
                p.float(dst, 3)
            }
            Inst::CmpF1 { dst, .. }
            | Inst::CmpI { dst, .. }
            | Inst::IBinary { dst, .. }
            | Inst::BranchCmpI { dst, .. }
            | Inst::BranchCmpF1 { dst, .. }
            | Inst::IBinaryJump { dst, .. } => p.int(dst, 1),
            Inst::CopyI { dst, n, .. } => p.int(dst, n),
            Inst::CopyS { dst, n, .. } => p.string(dst, n),
            Inst::CopyC { dst, n, .. } | Inst::NullC { dst, n } => p.closure(dst, n),
            Inst::CopyF1s { ref pairs, .. } => {
                for &(d, _) in pairs.iter() {
                    p.float(d, 1);
                }
                &mut p
            }
            Inst::CopyCs { ref pairs, .. } => {
                for &(d, _) in pairs.iter() {
                    p.closure(d, 1);
                }
                &mut p
            }
            _ => &mut p,
        };
        p
    }

    /// The float registers a native instruction reads.
    pub fn read_native(inst: &Inst) -> Footprint {
        let mut p = Footprint::default();
        match *inst {
            Inst::UnaryS { a, .. } | Inst::CopyF1 { src: a, .. } => p.float(a, 1),
            Inst::BinaryS { a, b, .. }
            | Inst::AddS { a, b, .. }
            | Inst::SubS { a, b, .. }
            | Inst::MulS { a, b, .. }
            | Inst::DivS { a, b, .. }
            | Inst::CmpF1 { a, b, .. }
            | Inst::BranchCmpF1 { a, b, .. } => p.float(a, 1).float(b, 1),
            Inst::Unary3 { a, .. } | Inst::CopyF3 { src: a, .. } => {
                (0..3).fold(&mut p, |p, k| p.float(a.at(k), 1))
            }
            Inst::Binary3 { a, b, .. } => {
                (0..3).fold(&mut p, |p, k| p.float(a.at(k), 1).float(b.at(k), 1))
            }
            Inst::CopyF1s { ref pairs, .. } => {
                for &(_, s) in pairs.iter() {
                    p.float(s, 1);
                }
                &mut p
            }
            _ => &mut p,
        };
        p
    }

    /// The float registers.
    pub fn floats(&self) -> &[u32] {
        &self.f
    }

    /// Adds `other`'s registers.
    pub fn merge(&mut self, other: &Footprint) {
        for (to, from) in [
            (&mut self.f, &other.f),
            (&mut self.i, &other.i),
            (&mut self.s, &other.s),
            (&mut self.c, &other.c),
        ] {
            to.extend_from_slice(from);
        }
    }

    /// Sorted, each register once.
    pub fn dedup(&mut self) {
        for v in [&mut self.f, &mut self.i, &mut self.s, &mut self.c] {
            v.sort_unstable();
            v.dedup();
        }
    }

    /// The footprint's registers with their values in `image`: what [`Resets::apply`]
    /// puts back. `None` unless [`within`](Self::within) `image`.
    pub fn resets(&self, image: &Regs) -> Option<Resets> {
        if !self.within(image) {
            return None;
        }
        fn each<T: Copy>(regs: &[u32], from: &[T]) -> Box<[(u32, T)]> {
            regs.iter().map(|&k| (k, from[k as usize])).collect()
        }
        Some(Resets {
            f: each(&self.f, &image.f),
            i: each(&self.i, &image.i),
            s: each(&self.s, &image.s),
            c: each(&self.c, &image.c),
        })
    }

    /// Whether every register is within registers of `r`'s sizes: what [`load`] and
    /// [`store`] rely on.
    ///
    /// [`load`]: Self::load
    /// [`store`]: Self::store
    pub fn within(&self, r: &Regs) -> bool {
        let ok = |regs: &[u32], len: usize| regs.iter().all(|&k| (k as usize) < len);
        ok(&self.f, r.f.len())
            && ok(&self.i, r.i.len())
            && ok(&self.s, r.s.len())
            && ok(&self.c, r.c.len())
    }

    /// Lane `lane`'s values of the footprint into `r`.
    ///
    /// # Safety
    /// [`within`](Self::within) holds for `r`'s sizes, and `soa` has the same sizes.
    #[inline]
    pub unsafe fn load(&self, soa: &SoaRegs, lane: usize, r: &mut Regs) {
        #[inline(always)]
        unsafe fn each<T: Copy>(regs: &[u32], from: &[Lanes<T>], to: &mut [T], lane: usize) {
            for &k in regs {
                let k = k as usize;
                // SAFETY: the caller's.
                unsafe { *to.get_unchecked_mut(k) = *from.get_unchecked(k).get_unchecked(lane) };
            }
        }
        // SAFETY: the caller's.
        unsafe {
            each(&self.f, &soa.f, &mut r.f, lane);
            each(&self.i, &soa.i, &mut r.i, lane);
            each(&self.s, &soa.s, &mut r.s, lane);
            each(&self.c, &soa.c, &mut r.c, lane);
        }
    }

    /// The footprint of `r` back into lane `lane`.
    ///
    /// # Safety
    /// As for [`load`](Self::load).
    #[inline]
    pub unsafe fn store(&self, r: &Regs, lane: usize, soa: &mut SoaRegs) {
        #[inline(always)]
        unsafe fn each<T: Copy>(regs: &[u32], from: &[T], to: &mut [Lanes<T>], lane: usize) {
            for &k in regs {
                let k = k as usize;
                // SAFETY: the caller's.
                unsafe {
                    *to.get_unchecked_mut(k).get_unchecked_mut(lane) = *from.get_unchecked(k)
                };
            }
        }
        // SAFETY: the caller's.
        unsafe {
            each(&self.f, &r.f, &mut soa.f, lane);
            each(&self.i, &r.i, &mut soa.i, lane);
            each(&self.s, &r.s, &mut soa.s, lane);
            each(&self.c, &r.c, &mut soa.c, lane);
        }
    }

    fn float(&mut self, start: u32, n: u32) -> &mut Self {
        push(&mut self.f, start, n);
        self
    }

    fn int(&mut self, start: u32, n: u32) -> &mut Self {
        push(&mut self.i, start, n);
        self
    }

    fn string(&mut self, start: u32, n: u32) -> &mut Self {
        push(&mut self.s, start, n);
        self
    }

    fn closure(&mut self, start: u32, n: u32) -> &mut Self {
        push(&mut self.c, start, n);
        self
    }

    /// A float operand: its values, and its partials' blocks when it has them.
    fn fo(&mut self, o: &F) -> &mut Self {
        self.array(o, o.n)
    }

    /// A float operand of at least `n` values (an array element access reaches past the
    /// operand's first element).
    fn array(&mut self, o: &F, n: u32) -> &mut Self {
        let n = n.max(o.n);
        self.float(o.off, n);
        if o.dstride != 0 {
            self.float(o.off.saturating_add(o.dstride), n);
            self.float(o.off.saturating_add(o.dstride.saturating_mul(2)), n);
        }
        self
    }

    fn elem(&mut self, e: &Elem, start: u32, n: u32) -> &mut Self {
        match e.file {
            File::Int => self.int(start, n),
            File::Str => self.string(start, n),
            File::Closure => self.closure(start, n),
        }
        .int(e.idx, 1)
    }

    fn val(&mut self, v: &Val) -> &mut Self {
        match *v {
            Val::F { ref f, .. } => self.fo(f),
            Val::I { off, n } => self.int(off, n),
            Val::S { off, n } => self.string(off, n),
            Val::C { off, n } => self.closure(off, n),
        }
    }
}

/// The most registers an instruction run lane by lane may touch.
const MAX_REGISTERS: usize = 96;

/// Adds registers `start..start + n` (an overflowing run adds an index no file holds, so
/// `within` refuses it). A run past [`MAX_REGISTERS`] is cut there: the footprint is
/// refused anyway.
fn push(regs: &mut Vec<u32>, start: u32, n: u32) {
    let n = n.min(MAX_REGISTERS as u32 + 1);
    regs.extend((0..n).map(|k| start.saturating_add(k)));
}

/// Registers and the values a shade starts them at, packed (a few hundred bytes read per
/// shade, rather than the lane-wide image).
#[derive(Clone, Debug, Default)]
pub(crate) struct Resets {
    f: Box<[(u32, f32)]>,
    i: Box<[(u32, i32)]>,
    s: Box<[(u32, crate::vm::strings::StrId)]>,
    c: Box<[(u32, crate::closure::ClosureRef)]>,
}

impl Resets {
    /// Every register back to its value, on every lane.
    ///
    /// # Safety
    /// `soa` has the sizes of the image the resets were taken from.
    pub unsafe fn apply(&self, soa: &mut SoaRegs) {
        #[inline(always)]
        unsafe fn each<T: Copy>(resets: &[(u32, T)], to: &mut [Lanes<T>]) {
            for &(k, v) in resets {
                // SAFETY: the caller's (`resets` checked the registers against the image).
                unsafe { *to.get_unchecked_mut(k as usize) = Lanes([v; LANES]) };
            }
        }
        // SAFETY: the caller's.
        unsafe {
            each(&self.f, &mut soa.f);
            each(&self.i, &mut soa.i);
            each(&self.s, &mut soa.s);
            each(&self.c, &mut soa.c);
        }
    }
}
