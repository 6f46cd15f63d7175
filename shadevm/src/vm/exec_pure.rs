//! The instructions that read and write registers only: no services, no strings beyond
//! copying ids, no closures. The interpreter runs them first, and the group builder runs
//! them at build time to fold ops whose inputs are all known (see `fold`).

use super::inst::{Bin, IOp, Inst, V3};
use super::layout::Regs;

/// Whether [`pure`] runs `inst`.
pub(crate) fn is_pure(inst: &Inst) -> bool {
    matches!(
        inst,
        Inst::Unary { .. }
            | Inst::UnaryS { .. }
            | Inst::Binary { .. }
            | Inst::BinaryS { .. }
            | Inst::Ternary { .. }
            | Inst::FTest { .. }
            | Inst::IUnary { .. }
            | Inst::IBinary { .. }
            | Inst::IntToFloat { .. }
            | Inst::FloatToInt { .. }
            | Inst::CmpF { .. }
            | Inst::CmpF1 { .. }
            | Inst::CmpI { .. }
            | Inst::CopyF { .. }
            | Inst::CopyF1 { .. }
            | Inst::AddS { .. }
            | Inst::SubS { .. }
            | Inst::MulS { .. }
            | Inst::DivS { .. }
            | Inst::Unary3 { .. }
            | Inst::Binary3 { .. }
            | Inst::CopyF3 { .. }
            | Inst::Diag { .. }
            | Inst::CopyI { .. }
            | Inst::CopyS { .. }
    )
}

/// The match that runs the pure instructions on registers `$regs`, whose operands must pass
/// [`in_bounds`](super::unchecked::in_bounds) for `$regs` (the frequent ones access them
/// unchecked), followed by `$arms`, the
/// arms of every other instruction. The interpreter's loop puts its own dispatch there, an arm
/// for each of the others, so the compiler makes one jump table of the whole enum (a second
/// match after this one cost a second dispatch per instruction; a wildcard arm, a range check
/// per dispatch); [`pure`] puts `_ => return false` there.
macro_rules! pure_match {
    ($regs:expr, $inst:expr, { $($arms:tt)* }) => {{
        #[allow(unused_imports)]
        use $crate::vm::access::{D, get, getd, putd};
        #[allow(unused_imports)]
        use $crate::vm::exec::{cmp, copy_f};
        #[allow(unused_imports)]
        use $crate::vm::exec_pure::{binary3, binary_s, int_op};
        #[allow(unused_imports)]
        use $crate::vm::inst::{Bin, Cmp, FTest, IUn, Inst};
        let r: &mut $crate::vm::layout::Regs = $regs;
        match $inst {
            Inst::Unary { f, dst, a } => {
                let ff = &mut r.f;
                if dst.dstride == 0 {
                    for k in 0..dst.n {
                        let v = $crate::vm::math::unary(*f, get(ff, *a, k));
                        ff[(dst.off + k) as usize] = v;
                    }
                } else {
                    for k in 0..dst.n {
                        let v = $crate::vm::math::unary_d(*f, getd(ff, *a, k));
                        putd(ff, *dst, k, v);
                    }
                }
            }
            // SAFETY (every `unsafe` below): the operands pass `unchecked::in_bounds`, which
            // the caller ensured (see `pure_match`).
            Inst::UnaryS { f, dst, a } => unsafe {
                r.set_f(*dst, $crate::vm::math::unary_fast(*f, r.f_at(*a)));
            },
            Inst::BinaryS { f, dst, a, b } => unsafe { binary_s(r, *f, *dst, *a, *b) },
            Inst::AddS { dst, a, b } => unsafe { binary_s(r, Bin::Add, *dst, *a, *b) },
            Inst::SubS { dst, a, b } => unsafe { binary_s(r, Bin::Sub, *dst, *a, *b) },
            Inst::MulS { dst, a, b } => unsafe { binary_s(r, Bin::Mul, *dst, *a, *b) },
            Inst::DivS { dst, a, b } => unsafe { binary_s(r, Bin::Div, *dst, *a, *b) },
            Inst::CopyF1 { dst, src } => unsafe { r.set_f(*dst, r.f_at(*src)) },
            // Value by value in order, as the general forms go, so a destination overlapping
            // an operand reads what they would.
            Inst::Unary3 { f, dst, a } => {
                for k in 0..3 {
                    unsafe { r.set_f(*dst + k, $crate::vm::math::unary(*f, r.f_at(a.at(k)))) };
                }
            }
            Inst::Binary3 { f, dst, a, b } => unsafe { binary3(r, *f, *dst, *a, *b) },
            Inst::CopyF3 { dst, src } => {
                for k in 0..3 {
                    unsafe { r.set_f(*dst + k, r.f_at(src.at(k))) };
                }
            }
            Inst::Binary { f, dst, a, b } => {
                let ff = &mut r.f;
                if dst.dstride == 0 {
                    for k in 0..dst.n {
                        let v = $crate::vm::math::binary(*f, get(ff, *a, k), get(ff, *b, k));
                        ff[(dst.off + k) as usize] = v;
                    }
                } else {
                    for k in 0..dst.n {
                        let v = $crate::vm::math::binary_d(*f, getd(ff, *a, k), getd(ff, *b, k));
                        putd(ff, *dst, k, v);
                    }
                }
            }
            Inst::Ternary { f, dst, a, b, c } => {
                let ff = &mut r.f;
                if dst.dstride == 0 {
                    for k in 0..dst.n {
                        let v = $crate::vm::math::ternary(
                            *f,
                            get(ff, *a, k),
                            get(ff, *b, k),
                            get(ff, *c, k),
                        );
                        ff[(dst.off + k) as usize] = v;
                    }
                } else {
                    for k in 0..dst.n {
                        let v = $crate::vm::math::ternary_d(
                            *f,
                            getd(ff, *a, k),
                            getd(ff, *b, k),
                            getd(ff, *c, k),
                        );
                        putd(ff, *dst, k, v);
                    }
                }
            }
            Inst::FTest { f, dst, a } => {
                let any = (0..a.n).any(|k| {
                    let x = get(&r.f, *a, k);
                    match f {
                        FTest::Nan => x.is_nan(),
                        FTest::Inf => x.is_infinite(),
                        FTest::Finite => !x.is_finite(),
                    }
                });
                let v = if *f == FTest::Finite { !any } else { any };
                r.i[*dst as usize] = v as i32;
            }
            Inst::IUnary { f, dst, a } => {
                let x = r.i[*a as usize];
                r.i[*dst as usize] = match f {
                    IUn::Neg => x.wrapping_neg(),
                    IUn::Abs => x.wrapping_abs(),
                    IUn::Compl => !x,
                    IUn::Sign => x.signum(),
                };
            }
            Inst::IBinary { f, dst, a, b } => unsafe {
                r.set_i(*dst, int_op(*f, r.i_at(*a), r.i_at(*b)));
            },
            Inst::IntToFloat { dst, src } => {
                for k in 0..dst.n {
                    let v = r.i[(*src + k) as usize] as f32;
                    putd(&mut r.f, *dst, k, D::constant(v));
                }
            }
            Inst::FloatToInt { dst, src, n } => {
                for k in 0..*n {
                    r.i[(*dst + k) as usize] = get(&r.f, *src, k) as i32;
                }
            }
            Inst::CmpF { op, dst, a, b } => {
                let n = a.n.max(b.n);
                let f = &r.f;
                let v = match op {
                    Cmp::Eq => (0..n).all(|k| get(f, *a, k) == get(f, *b, k)),
                    Cmp::Neq => (0..n).any(|k| get(f, *a, k) != get(f, *b, k)),
                    _ => (0..n).all(|k| cmp(*op, get(f, *a, k), get(f, *b, k))),
                };
                r.i[*dst as usize] = v as i32;
            }
            Inst::CmpF1 { op, dst, a, b } => unsafe {
                r.set_i(*dst, cmp(*op, r.f_at(*a), r.f_at(*b)) as i32);
            },
            Inst::CmpI { op, dst, a, b } => unsafe {
                r.set_i(*dst, cmp(*op, r.i_at(*a), r.i_at(*b)) as i32);
            },
            Inst::CopyF { dst, src } => copy_f(&mut r.f, *dst, *src),
            Inst::Diag { dst, src } => {
                let d = get(&r.f, *src, 0);
                for k in 0..16 {
                    $crate::vm::access::put_plain(
                        &mut r.f,
                        *dst,
                        k,
                        if k % 5 == 0 { d } else { 0.0 },
                    );
                }
            }
            Inst::CopyI { dst, src, n } => {
                let (d, s, n) = (*dst as usize, *src as usize, *n as usize);
                r.i.copy_within(s..s + n, d);
            }
            Inst::CopyS { dst, src, n } => {
                let (d, s, n) = (*dst as usize, *src as usize, *n as usize);
                r.s.copy_within(s..s + n, d);
            }
            $($arms)*
        }
    }};
}
pub(crate) use pure_match;

/// Runs `inst` if it is pure; `false` (and nothing done) otherwise.
/// An instruction with registers out of `r`'s range does nothing (a group whose code has
/// one fails to build, so only the builder's folding can meet one, and it checks first).
#[inline(always)]
pub(crate) fn pure(r: &mut Regs, inst: &Inst) -> bool {
    if !super::unchecked::in_bounds(inst, r) {
        return is_pure(inst);
    }
    pure_match!(r, inst, { _ => return false });
    true
}

/// One-value `f`; inlined, so a constant `f` leaves just its operation.
///
/// # Safety
/// `dst`, `a` and `b` are float registers of `r`.
#[inline(always)]
pub(crate) unsafe fn binary_s(r: &mut Regs, f: Bin, dst: u32, a: u32, b: u32) {
    // SAFETY: the caller's.
    unsafe { r.set_f(dst, super::math::binary(f, r.f_at(a), r.f_at(b))) };
}

/// Three-value `f`, its operation chosen once for the three values (`math::binary` is not
/// inlined, so each value paid a call and a match), value by value in order as the general
/// form goes: a destination overlapping an operand reads what it would.
///
/// # Safety
/// The three values of `dst`, `a` and `b` are float registers of `r`.
#[inline(always)]
pub(crate) unsafe fn binary3(r: &mut Regs, f: Bin, dst: u32, a: V3, b: V3) {
    #[inline(always)]
    fn each(r: &mut Regs, dst: u32, a: V3, b: V3, op: impl Fn(f32, f32) -> f32) {
        for k in 0..3 {
            // SAFETY: `binary3`'s caller's.
            unsafe { r.set_f(dst + k, op(r.f_at(a.at(k)), r.f_at(b.at(k)))) };
        }
    }
    match f {
        Bin::Add => each(r, dst, a, b, |x, y| x + y),
        Bin::Sub => each(r, dst, a, b, |x, y| x - y),
        Bin::Mul => each(r, dst, a, b, |x, y| x * y),
        f => each(r, dst, a, b, |x, y| super::math::binary(f, x, y)),
    }
}

pub(crate) fn int_op(f: IOp, x: i32, y: i32) -> i32 {
    match f {
        IOp::Add => x.wrapping_add(y),
        IOp::Sub => x.wrapping_sub(y),
        IOp::Mul => x.wrapping_mul(y),
        // OSL's safe division: by zero gives 0.
        IOp::Div => {
            if y == 0 {
                0
            } else {
                x.wrapping_div(y)
            }
        }
        IOp::Mod => {
            if y == 0 {
                0
            } else {
                x.wrapping_rem(y)
            }
        }
        IOp::BitAnd => x & y,
        IOp::BitOr => x | y,
        IOp::Xor => x ^ y,
        IOp::Shl => x.wrapping_shl(y as u32),
        IOp::Shr => x.wrapping_shr(y as u32),
        IOp::Min => x.min(y),
        IOp::Max => x.max(y),
        IOp::And => (x != 0 && y != 0) as i32,
        IOp::Or => (x != 0 || y != 0) as i32,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vm::inst::{Bin, Un};
    use crate::vm::layout::F;

    fn f(off: u32, n: u32, dstride: u32) -> F {
        F { off, n, dstride }
    }

    /// The specialised forms leave the registers as the general ones do, bit for bit, on
    /// broadcasts, operands with partials and destinations overlapping an operand.
    #[test]
    fn specialised_forms_equal_the_general_ones() {
        let image = Regs {
            f: (0..64).map(|k| (k as f32 * 0.37).sin() * 3.0).collect(),
            ..Regs::default()
        };
        let v = |off| f(off, 3, 0);
        let cases = [
            Inst::Unary {
                f: Un::Neg,
                dst: v(40),
                a: v(0),
            },
            Inst::Unary {
                f: Un::Sqrt,
                dst: v(40),
                a: f(3, 3, 3),
            },
            Inst::Unary {
                f: Un::Abs,
                dst: v(1),
                a: v(0),
            },
            Inst::Unary {
                f: Un::Floor,
                dst: f(40, 1, 0),
                a: f(5, 3, 3),
            },
            Inst::Binary {
                f: Bin::Mul,
                dst: v(40),
                a: v(0),
                b: f(7, 1, 0),
            },
            Inst::Binary {
                f: Bin::Mul,
                dst: v(0),
                a: v(0),
                b: f(1, 1, 0),
            },
            Inst::Binary {
                f: Bin::Div,
                dst: v(2),
                a: f(3, 1, 0),
                b: v(0),
            },
            // Three-value adds and subtractions, each overlapping an operand.
            Inst::Binary {
                f: Bin::Add,
                dst: v(1),
                a: v(0),
                b: f(9, 1, 0),
            },
            Inst::Binary {
                f: Bin::Sub,
                dst: v(0),
                a: f(5, 1, 0),
                b: v(1),
            },
            Inst::Binary {
                f: Bin::Fmod,
                dst: v(40),
                a: f(9, 3, 3),
                b: v(20),
            },
            Inst::Binary {
                f: Bin::Sub,
                dst: f(40, 1, 0),
                a: f(9, 1, 1),
                b: v(20),
            },
            Inst::Binary {
                f: Bin::Add,
                dst: f(40, 1, 0),
                a: f(3, 1, 0),
                b: f(4, 1, 0),
            },
            Inst::Binary {
                f: Bin::Mul,
                dst: f(3, 1, 0),
                a: f(3, 1, 0),
                b: f(6, 3, 3),
            },
            // f[0] is zero: OSL's safe division gives 0.
            Inst::Binary {
                f: Bin::Div,
                dst: f(40, 1, 0),
                a: f(3, 1, 0),
                b: f(0, 1, 0),
            },
            Inst::Binary {
                f: Bin::Max,
                dst: f(40, 1, 0),
                a: f(3, 1, 0),
                b: f(5, 1, 0),
            },
            Inst::CopyF {
                dst: v(40),
                src: f(2, 1, 0),
            },
            Inst::CopyF {
                dst: v(1),
                src: v(0),
            },
            Inst::CopyF {
                dst: v(40),
                src: f(10, 3, 3),
            },
            Inst::CopyF {
                dst: f(40, 1, 0),
                src: f(10, 1, 1),
            },
        ];
        for general in cases {
            let special = general.clone().specialised();
            assert!(
                !matches!(
                    special,
                    Inst::Unary { .. } | Inst::Binary { .. } | Inst::CopyF { .. }
                ),
                "{general:?} has a specialised form"
            );
            let (mut a, mut b) = (image.clone(), image.clone());
            assert!(pure(&mut a, &general) && pure(&mut b, &special));
            let bits = |r: &Regs| r.f.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&a), bits(&b), "{general:?} as {special:?}");
        }
    }
}

#[cfg(test)]
mod cmp_tests {
    use super::*;
    use crate::vm::inst::Cmp;
    use crate::vm::layout::F;

    /// One-value float compares give the general form's ints, NaN and signed zeros included.
    #[test]
    fn cmpf1_equals_cmpf() {
        let vals = [0.0f32, -0.0, 1.0, -2.5, f32::NAN, f32::INFINITY, 1.0];
        let image = Regs {
            f: vals.iter().chain(vals.iter()).copied().collect(),
            i: vec![7; 4],
            ..Regs::default()
        };
        let ops = [Cmp::Eq, Cmp::Neq, Cmp::Lt, Cmp::Le, Cmp::Gt, Cmp::Ge];
        for op in ops {
            for a in 0..vals.len() as u32 {
                for b in 0..vals.len() as u32 {
                    // `a` with partials after it (dstride 7), as a global's value would be.
                    let general = Inst::CmpF {
                        op,
                        dst: 1,
                        a: F {
                            off: a,
                            n: 1,
                            dstride: 7,
                        },
                        b: F {
                            off: b,
                            n: 1,
                            dstride: 0,
                        },
                    };
                    let special = general.clone().specialised();
                    assert!(matches!(special, Inst::CmpF1 { .. }), "{special:?}");
                    let (mut x, mut y) = (image.clone(), image.clone());
                    assert!(pure(&mut x, &general) && pure(&mut y, &special));
                    assert_eq!(x.i, y.i, "{general:?}");
                }
            }
        }
    }
}
