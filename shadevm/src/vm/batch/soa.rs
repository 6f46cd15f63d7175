//! The batch's registers, lane-interleaved (register `k` of every lane side by side), and
//! the register-only instructions run on all lanes at once: one dispatch for [`LANES`]
//! points, and an operation the compiler turns into one vector instruction.
//!
//! Each lane computes exactly what the one-point interpreter computes (the same functions
//! of `math` and `exec_pure`, value by value in the same order), so a batch's results are
//! the one-point results bit for bit.

use super::LANES;
use crate::closure::ClosureRef;
use crate::vm::exec::cmp;
use crate::vm::exec_pure::int_op;
use crate::vm::inst::{Bin, Inst, Un, V3};
use crate::vm::layout::Regs;
use crate::vm::math;
use crate::vm::strings::StrId;

pub(crate) type Lf = [f32; LANES];
pub(crate) type Li = [i32; LANES];

/// One register of every lane, aligned to its size: a load of it never straddles two cache
/// lines (with the allocator's 16-byte alignment, every other register did, and a run's
/// speed depended on where its registers landed).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C, align(32))]
pub(crate) struct Lanes<T>(pub [T; LANES]);

impl<T> std::ops::Deref for Lanes<T> {
    type Target = [T; LANES];
    #[inline(always)]
    fn deref(&self) -> &[T; LANES] {
        &self.0
    }
}

impl<T> std::ops::DerefMut for Lanes<T> {
    #[inline(always)]
    fn deref_mut(&mut self) -> &mut [T; LANES] {
        &mut self.0
    }
}

/// Register files of a batch: entry `k` holds register `k` of each lane.
#[derive(Clone, Debug, Default)]
pub(crate) struct SoaRegs {
    pub f: Vec<Lanes<f32>>,
    pub i: Vec<Lanes<i32>>,
    pub s: Vec<Lanes<StrId>>,
    pub c: Vec<Lanes<ClosureRef>>,
}

impl SoaRegs {
    /// Every lane a copy of `r`.
    pub fn broadcast(r: &Regs) -> SoaRegs {
        SoaRegs {
            f: r.f.iter().map(|&x| Lanes([x; LANES])).collect(),
            i: r.i.iter().map(|&x| Lanes([x; LANES])).collect(),
            s: r.s.iter().map(|&x| Lanes([x; LANES])).collect(),
            c: r.c.iter().map(|&x| Lanes([x; LANES])).collect(),
        }
    }

    /// Becomes a copy of `other`, reusing this one's allocations.
    pub fn reset_from(&mut self, other: &SoaRegs) {
        self.f.clone_from(&other.f);
        self.i.clone_from(&other.i);
        self.s.clone_from(&other.s);
        self.c.clone_from(&other.c);
    }

    /// Lane `lane`'s registers, whole, into `r` (which has this batch's sizes).
    pub fn store_lane(&self, lane: usize, r: &mut Regs) {
        fn each<T: Copy>(from: &[Lanes<T>], to: &mut [T], lane: usize) {
            for (t, f) in to.iter_mut().zip(from) {
                *t = f[lane];
            }
        }
        each(&self.f, &mut r.f, lane);
        each(&self.i, &mut r.i, lane);
        each(&self.s, &mut r.s, lane);
        each(&self.c, &mut r.c, lane);
    }

    /// Float register `k` of every lane.
    ///
    /// # Safety
    /// `k < self.f.len()`.
    #[inline(always)]
    pub(crate) unsafe fn fa(&self, k: u32) -> Lf {
        // SAFETY: the caller's.
        unsafe { self.f.get_unchecked(k as usize).0 }
    }

    /// # Safety
    /// `k < self.f.len()`.
    #[inline(always)]
    pub(crate) unsafe fn set_fa(&mut self, k: u32, v: Lf) {
        // SAFETY: the caller's.
        unsafe { *self.f.get_unchecked_mut(k as usize) = Lanes(v) }
    }

    /// Int register `k` of every lane.
    ///
    /// # Safety
    /// `k < self.i.len()`.
    #[inline(always)]
    pub(crate) unsafe fn ia(&self, k: u32) -> Li {
        // SAFETY: the caller's.
        unsafe { self.i.get_unchecked(k as usize).0 }
    }

    /// # Safety
    /// `k < self.i.len()`.
    #[inline(always)]
    pub(crate) unsafe fn set_ia(&mut self, k: u32, v: Li) {
        // SAFETY: the caller's.
        unsafe { *self.i.get_unchecked_mut(k as usize) = Lanes(v) }
    }

    /// `op` of float registers `a` and `b` on every lane, as ints (0 or 1).
    ///
    /// # Safety
    /// `a` and `b` are float registers.
    #[inline(always)]
    pub(crate) unsafe fn cmp_f(&self, op: crate::vm::inst::Cmp, a: u32, b: u32) -> Li {
        // SAFETY: the caller's.
        let (x, y) = unsafe { (self.fa(a), self.fa(b)) };
        lanes(|l| cmp(op, x[l], y[l]) as i32)
    }

    /// `op` of int registers `a` and `b` on every lane, as ints (0 or 1).
    ///
    /// # Safety
    /// `a` and `b` are int registers.
    #[inline(always)]
    pub(crate) unsafe fn cmp_i(&self, op: crate::vm::inst::Cmp, a: u32, b: u32) -> Li {
        // SAFETY: the caller's.
        let (x, y) = unsafe { (self.ia(a), self.ia(b)) };
        lanes(|l| cmp(op, x[l], y[l]) as i32)
    }

    /// `f` of int registers `a` and `b` on every lane.
    ///
    /// # Safety
    /// `a` and `b` are int registers.
    #[inline(always)]
    pub(crate) unsafe fn int_op(&self, f: crate::vm::inst::IOp, a: u32, b: u32) -> Li {
        // SAFETY: the caller's.
        let (x, y) = unsafe { (self.ia(a), self.ia(b)) };
        lanes(|l| int_op(f, x[l], y[l]))
    }
}

/// One lane of a batch's registers, read as one point's.
pub(crate) struct Lane<'a> {
    pub soa: &'a SoaRegs,
    pub lane: usize,
}

impl crate::vm::regview::RegView for Lane<'_> {
    #[inline(always)]
    fn f(&self, k: u32) -> f32 {
        self.soa.f[k as usize][self.lane]
    }
    #[inline(always)]
    fn i(&self, k: u32) -> i32 {
        self.soa.i[k as usize][self.lane]
    }
    #[inline(always)]
    fn s(&self, k: u32) -> StrId {
        self.soa.s[k as usize][self.lane]
    }
    #[inline(always)]
    fn c(&self, k: u32) -> ClosureRef {
        self.soa.c[k as usize][self.lane]
    }
}

/// Whether [`run`] runs `inst` on all lanes at once.
pub(crate) fn is_native(inst: &Inst) -> bool {
    matches!(
        inst,
        Inst::UnaryS { .. }
            | Inst::BinaryS { .. }
            | Inst::AddS { .. }
            | Inst::SubS { .. }
            | Inst::MulS { .. }
            | Inst::DivS { .. }
            | Inst::CopyF1 { .. }
            | Inst::Unary3 { .. }
            | Inst::Binary3 { .. }
            | Inst::CopyF3 { .. }
            | Inst::CmpF1 { .. }
            | Inst::CmpI { .. }
            | Inst::IBinary { .. }
            | Inst::CopyI { .. }
            | Inst::CopyS { .. }
            | Inst::CopyC { .. }
            | Inst::NullC { .. }
            | Inst::CopyF1s { .. }
            | Inst::CopyCs { .. }
    )
}

/// `f` of each lane index. A plain loop: `array::from_fn` was left a call per use.
#[inline(always)]
pub(crate) fn lanes<T: Copy + Default>(f: impl Fn(usize) -> T) -> [T; LANES] {
    let mut out = [T::default(); LANES];
    for (l, o) in out.iter_mut().enumerate() {
        *o = f(l);
    }
    out
}

#[inline(always)]
pub(crate) fn map1(x: Lf, f: impl Fn(f32) -> f32) -> Lf {
    lanes(|l| f(x[l]))
}

#[inline(always)]
fn map2(x: Lf, y: Lf, f: impl Fn(f32, f32) -> f32) -> Lf {
    lanes(|l| f(x[l], y[l]))
}

/// `f` on every lane, its operation chosen once for the lanes (the frequent ones known
/// inside the loop, so `math::unary_fast` folds to them).
#[inline(always)]
pub(crate) fn unary(f: Un, x: Lf) -> Lf {
    match f {
        Un::Neg => map1(x, |v| math::unary_fast(Un::Neg, v)),
        Un::Abs => map1(x, |v| math::unary_fast(Un::Abs, v)),
        Un::Floor => map1(x, |v| math::unary_fast(Un::Floor, v)),
        Un::Sqrt => map1(x, |v| math::unary_fast(Un::Sqrt, v)),
        f => map1(x, |v| math::unary_fast(f, v)),
    }
}

/// `f` on every lane, its operation chosen once for the lanes.
#[inline(always)]
pub(crate) fn binary(f: Bin, x: Lf, y: Lf) -> Lf {
    // Each arm with its operation known, so `math::binary` folds to it inside the loop.
    match f {
        Bin::Add => map2(x, y, |a, b| a + b),
        Bin::Sub => map2(x, y, |a, b| a - b),
        Bin::Mul => map2(x, y, |a, b| a * b),
        Bin::Div => map2(x, y, |a, b| math::binary(Bin::Div, a, b)),
        Bin::Min => map2(x, y, |a, b| math::binary(Bin::Min, a, b)),
        Bin::Max => map2(x, y, |a, b| math::binary(Bin::Max, a, b)),
        f => map2(x, y, |a, b| math::binary(f, a, b)),
    }
}

/// Copies `n` entries from `src` to `dst` within one file; a range outside it copies
/// nothing (a group whose code has one fails to build).
pub(crate) fn copy_run<T: Copy>(file: &mut [T], dst: u32, src: u32, n: u32) {
    let (d, s, n) = (dst as usize, src as usize, n as usize);
    if s + n <= file.len() && d + n <= file.len() {
        file.copy_within(s..s + n, d);
    }
}

/// The match that runs the native instructions on registers `$r` (a `&mut SoaRegs`),
/// every lane, followed by `$arms`, the arms of every other instruction — so the batch loop
/// dispatches once per instruction, as `exec_pure::pure_match` lets the one-point loop do.
/// The runs of copies (`CopyF1s`, `CopyCs`) are left to `$arms`: the loop steps over the
/// copies they fuse.
///
/// Safety: the instruction passes [`in_bounds`](crate::vm::unchecked::in_bounds) for
/// registers of `$r`'s sizes (the group builder checks every instruction against the
/// group's image, which `$r` is a copy of).
macro_rules! native_match {
    ($r:expr, $inst:expr, { $($arms:tt)* }) => {{
        #[allow(unused_imports)]
        use $crate::vm::batch::soa::{binary, binary3, copy_run, map1};
        #[allow(unused_imports)]
        use $crate::vm::inst::{Bin, Inst};
        let r: &mut $crate::vm::batch::soa::SoaRegs = $r;
        // SAFETY (each `unsafe`): see the macro's documentation.
        match *$inst {
            Inst::UnaryS { f, dst, a } => unsafe { r.set_fa(dst, $crate::vm::batch::soa::unary(f, r.fa(a))) },
            Inst::BinaryS { f, dst, a, b } => unsafe { r.set_fa(dst, binary(f, r.fa(a), r.fa(b))) },
            Inst::AddS { dst, a, b } => unsafe { r.set_fa(dst, binary(Bin::Add, r.fa(a), r.fa(b))) },
            Inst::SubS { dst, a, b } => unsafe { r.set_fa(dst, binary(Bin::Sub, r.fa(a), r.fa(b))) },
            Inst::MulS { dst, a, b } => unsafe { r.set_fa(dst, binary(Bin::Mul, r.fa(a), r.fa(b))) },
            Inst::DivS { dst, a, b } => unsafe { r.set_fa(dst, binary(Bin::Div, r.fa(a), r.fa(b))) },
            Inst::CopyF1 { dst, src } => unsafe { r.set_fa(dst, r.fa(src)) },
            // Value by value in order, as the one-point forms go, so a destination
            // overlapping an operand reads what they would.
            Inst::Unary3 { f, dst, a } => {
                for k in 0..3 {
                    unsafe { r.set_fa(dst + k, map1(r.fa(a.at(k)), |x| $crate::vm::math::unary(f, x))) };
                }
            }
            Inst::Binary3 { f, dst, a, b } => unsafe { binary3(r, f, dst, a, b) },
            Inst::CopyF3 { dst, src } => {
                for k in 0..3 {
                    unsafe { r.set_fa(dst + k, r.fa(src.at(k))) };
                }
            }
            Inst::CmpF1 { op, dst, a, b } => unsafe { r.set_ia(dst, r.cmp_f(op, a, b)) },
            Inst::CmpI { op, dst, a, b } => unsafe { r.set_ia(dst, r.cmp_i(op, a, b)) },
            Inst::IBinary { f, dst, a, b } => unsafe { r.set_ia(dst, r.int_op(f, a, b)) },
            Inst::CopyI { dst, src, n } => copy_run(&mut r.i, dst, src, n),
            Inst::CopyS { dst, src, n } => copy_run(&mut r.s, dst, src, n),
            Inst::CopyC { dst, src, n } => copy_run(&mut r.c, dst, src, n),
            Inst::NullC { dst, n } => {
                let (d, n) = (dst as usize, n as usize);
                if let Some(run) = r.c.get_mut(d..d + n) {
                    run.fill($crate::vm::batch::soa::Lanes(
                        [$crate::closure::ClosureRef::NULL; $crate::vm::batch::LANES],
                    ));
                }
            }
            $($arms)*
        }
    }};
}
pub(crate) use native_match;

/// Runs the native instruction `inst` (see [`is_native`]) on every lane.
///
/// # Safety
/// As for [`native_match`].
#[inline(always)]
pub(crate) unsafe fn run(r: &mut SoaRegs, inst: &Inst) {
    native_match!(r, inst, {
        // SAFETY: the caller's.
        Inst::CopyF1s { ref pairs, .. } => unsafe { copy_pairs(&mut r.f, pairs) },
        Inst::CopyCs { ref pairs, .. } => unsafe { copy_pairs(&mut r.c, pairs) },
        _ => unreachable!("{inst:?} is not a native batch instruction"),
    })
}

/// A run of copies, `(dst, src)` register pairs of one file, in order.
///
/// # Safety
/// Every register of `pairs` is within `file`.
#[inline(always)]
pub(crate) unsafe fn copy_pairs<T: Copy>(file: &mut [T], pairs: &[(u32, u32)]) {
    for &(d, s) in pairs {
        // SAFETY: the caller's.
        unsafe {
            let v = *file.get_unchecked(s as usize);
            *file.get_unchecked_mut(d as usize) = v;
        }
    }
}

/// # Safety
/// The three values of `dst`, `a` and `b` are float registers of `r`.
#[inline(always)]
pub(crate) unsafe fn binary3(r: &mut SoaRegs, f: Bin, dst: u32, a: V3, b: V3) {
    for k in 0..3 {
        // SAFETY: the caller's.
        unsafe { r.set_fa(dst + k, binary(f, r.fa(a.at(k)), r.fa(b.at(k)))) };
    }
}
