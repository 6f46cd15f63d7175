//! Decoding arithmetic, math builtins, comparisons and assignment; and the per-op dispatch.

use super::build::GroupError;
use super::inst::{Bin, Cmp, FTest, IOp, IUn, Inst, Tern, Un};
use super::layout::{Class, Slot};
use super::lower::Lowerer;
use crate::oso::{BaseType, Opcode, SymbolId};

impl Lowerer<'_> {
    pub fn op(&mut self, pc: u32) -> Result<(), GroupError> {
        let ins = &self.file.code[pc as usize];
        let reads: Vec<SymbolId> = ins
            .args
            .iter()
            .enumerate()
            .filter(|(i, _)| ins.access(*i).reads())
            .map(|(_, a)| *a)
            .collect();
        self.use_params(pc, &reads);
        let start = self.code.len();
        self.decode(pc)?;
        self.fold(pc, start);
        Ok(())
    }

    fn decode(&mut self, pc: u32) -> Result<(), GroupError> {
        use Opcode::*;
        let ins = &self.file.code[pc as usize];
        let a = ins.args.clone();
        match ins.opcode {
            End | Nop | Useparam => Ok(()),
            Exit => {
                self.emit(Inst::Exit);
                Ok(())
            }
            Assign => {
                self.arity(pc, 2)?;
                self.assign(pc, self.slot(a[0]), self.slot(a[1]))
            }
            Add | Sub | Mul | Div | Mod | Fmod => {
                self.arity(pc, 3)?;
                self.arith(pc, ins.opcode, a[0], a[1], a[2])
            }
            Neg | Abs | Fabs | Sign => {
                self.arity(pc, 2)?;
                let f = match ins.opcode {
                    Neg => Un::Neg,
                    Sign => Un::Sign,
                    _ => Un::Abs,
                };
                let (d, s) = (self.slot(a[0]), self.slot(a[1]));
                if d.class == Class::Int && s.class == Class::Int {
                    let f = match f {
                        Un::Neg => IUn::Neg,
                        Un::Sign => IUn::Sign,
                        _ => IUn::Abs,
                    };
                    self.emit(Inst::IUnary {
                        f,
                        dst: d.off,
                        a: s.off,
                    });
                    return Ok(());
                }
                self.unary(pc, f, d, s)
            }
            Compl => {
                self.arity(pc, 2)?;
                let (d, s) = (self.slot(a[0]), self.slot(a[1]));
                self.int_only(pc, &[d, s])?;
                self.emit(Inst::IUnary {
                    f: IUn::Compl,
                    dst: d.off,
                    a: s.off,
                });
                Ok(())
            }
            Sin | Cos | Tan | Asin | Acos | Atan | Sinh | Cosh | Tanh | Exp | Exp2 | Expm1
            | Log | Log2 | Log10 | Logb | Sqrt | Inversesqrt | Cbrt | Floor | Ceil | Round
            | Trunc | Erf | Erfc | Degrees | Radians => {
                self.arity(pc, 2)?;
                let f = match ins.opcode {
                    Sin => Un::Sin,
                    Cos => Un::Cos,
                    Tan => Un::Tan,
                    Asin => Un::Asin,
                    Acos => Un::Acos,
                    Atan => Un::Atan,
                    Sinh => Un::Sinh,
                    Cosh => Un::Cosh,
                    Tanh => Un::Tanh,
                    Exp => Un::Exp,
                    Exp2 => Un::Exp2,
                    Expm1 => Un::Expm1,
                    Log => Un::Log,
                    Log2 => Un::Log2,
                    Log10 => Un::Log10,
                    Logb => Un::Logb,
                    Sqrt => Un::Sqrt,
                    Inversesqrt => Un::InverseSqrt,
                    Cbrt => Un::Cbrt,
                    Floor => Un::Floor,
                    Ceil => Un::Ceil,
                    Round => Un::Round,
                    Trunc => Un::Trunc,
                    Erf => Un::Erf,
                    Erfc => Un::Erfc,
                    Degrees => Un::Degrees,
                    _ => Un::Radians,
                };
                // `log(x, base)` is the two-argument form.
                if ins.opcode == Log && a.len() == 3 {
                    let d = self.slot(a[0]);
                    let x = self.fl(pc, self.slot(a[1]))?;
                    let b = self.fl(pc, self.slot(a[2]))?;
                    let lx = self.tmp_f(x.n, x.has_derivs() || d.derivs);
                    let lb = self.tmp_f(b.n, b.has_derivs() || d.derivs);
                    self.emit(Inst::Unary {
                        f: Un::Log,
                        dst: lx,
                        a: x,
                    });
                    self.emit(Inst::Unary {
                        f: Un::Log,
                        dst: lb,
                        a: b,
                    });
                    return self.float_result(pc, d, |dst| Inst::Binary {
                        f: Bin::Div,
                        dst,
                        a: lx,
                        b: lb,
                    });
                }
                self.unary(pc, f, self.slot(a[0]), self.slot(a[1]))
            }
            Sincos => {
                self.arity(pc, 3)?;
                let x = self.slot(a[0]);
                self.unary(pc, Un::Sin, self.slot(a[1]), x)?;
                self.unary(pc, Un::Cos, self.slot(a[2]), x)
            }
            Min | Max => {
                self.arity(pc, 3)?;
                let (d, x, y) = (self.slot(a[0]), self.slot(a[1]), self.slot(a[2]));
                if d.class == Class::Int && x.class == Class::Int && y.class == Class::Int {
                    let f = if ins.opcode == Min {
                        IOp::Min
                    } else {
                        IOp::Max
                    };
                    self.emit(Inst::IBinary {
                        f,
                        dst: d.off,
                        a: x.off,
                        b: y.off,
                    });
                    return Ok(());
                }
                let f = if ins.opcode == Min {
                    Bin::Min
                } else {
                    Bin::Max
                };
                self.binary(pc, f, d, x, y)
            }
            Pow | Atan2 | Step => {
                self.arity(pc, 3)?;
                let f = match ins.opcode {
                    Pow => Bin::Pow,
                    Atan2 => Bin::Atan2,
                    _ => Bin::Step,
                };
                self.binary(pc, f, self.slot(a[0]), self.slot(a[1]), self.slot(a[2]))
            }
            Mix | Smoothstep | Clamp => {
                self.arity(pc, 4)?;
                let f = match ins.opcode {
                    Mix => Tern::Mix,
                    Smoothstep => Tern::Smoothstep,
                    _ => Tern::Clamp,
                };
                let d = self.slot(a[0]);
                let x = self.fl(pc, self.slot(a[1]))?;
                let y = self.fl(pc, self.slot(a[2]))?;
                let z = self.fl(pc, self.slot(a[3]))?;
                self.float_result(pc, d, |dst| Inst::Ternary {
                    f,
                    dst,
                    a: x,
                    b: y,
                    c: z,
                })
            }
            Select => {
                // select(a, b, cond): b where cond is non-zero, else a.
                self.arity(pc, 4)?;
                let (d, x, y, c) = (
                    self.slot(a[0]),
                    self.slot(a[1]),
                    self.slot(a[2]),
                    self.slot(a[3]),
                );
                let x = self.fl(pc, x)?;
                let y = self.fl(pc, y)?;
                let c = self.fl(pc, c)?;
                // mix with a 0/1 weight is exact: a·(1−0) + b·0 = a and a·0 + b·1 = b.
                let w = self.tmp_f(c.n, false);
                let zero = self.tmp_f_const(&[0.0]);
                let ci = self.tmp_i(c.n);
                for k in 0..c.n {
                    self.emit(Inst::CmpF {
                        op: Cmp::Neq,
                        dst: ci + k,
                        a: c.comp(k),
                        b: zero,
                    });
                }
                self.emit(Inst::IntToFloat { dst: w, src: ci });
                self.float_result(pc, d, |dst| Inst::Ternary {
                    f: Tern::Mix,
                    dst,
                    a: x,
                    b: y,
                    c: w,
                })
            }
            Isnan | Isinf | Isfinite => {
                self.arity(pc, 2)?;
                let f = match ins.opcode {
                    Isnan => FTest::Nan,
                    Isinf => FTest::Inf,
                    _ => FTest::Finite,
                };
                let d = self.slot(a[0]);
                let x = self.fl(pc, self.slot(a[1]))?;
                self.emit(Inst::FTest {
                    f,
                    dst: d.off,
                    a: x,
                });
                Ok(())
            }
            Eq | Neq | Lt | Le | Gt | Ge => {
                self.arity(pc, 3)?;
                let op = match ins.opcode {
                    Eq => Cmp::Eq,
                    Neq => Cmp::Neq,
                    Lt => Cmp::Lt,
                    Le => Cmp::Le,
                    Gt => Cmp::Gt,
                    _ => Cmp::Ge,
                };
                self.compare(pc, op, self.slot(a[0]), self.slot(a[1]), self.slot(a[2]))
            }
            Bitand | Bitor | Xor | Shl | Shr | And | Or => {
                self.arity(pc, 3)?;
                let f = match ins.opcode {
                    Bitand => IOp::BitAnd,
                    Bitor => IOp::BitOr,
                    Xor => IOp::Xor,
                    Shl => IOp::Shl,
                    Shr => IOp::Shr,
                    And => IOp::And,
                    _ => IOp::Or,
                };
                let (d, x, y) = (self.slot(a[0]), self.slot(a[1]), self.slot(a[2]));
                self.int_only(pc, &[d, x, y])?;
                self.emit(Inst::IBinary {
                    f,
                    dst: d.off,
                    a: x.off,
                    b: y.off,
                });
                Ok(())
            }
            _ => self.decode_data(pc),
        }
    }

    /// An error unless op `pc` has at least `k` arguments.
    pub fn arity(&self, pc: u32, k: usize) -> Result<(), GroupError> {
        let n = self.file.code[pc as usize].args.len();
        if n < k {
            Err(self.err(pc, format!("needs {k} arguments, has {n}")))
        } else {
            Ok(())
        }
    }

    fn int_only(&self, pc: u32, s: &[Slot]) -> Result<(), GroupError> {
        if s.iter().all(|s| s.class == Class::Int) {
            Ok(())
        } else {
            Err(self.err(pc, "takes ints only"))
        }
    }

    /// Emits a float-producing instruction into `d`, going through a float temporary and
    /// a truncation when `d` is an int.
    pub fn float_result(
        &mut self,
        pc: u32,
        d: Slot,
        make: impl FnOnce(super::layout::F) -> Inst,
    ) -> Result<(), GroupError> {
        match d.class {
            Class::Float => {
                self.emit(make(d.f()));
                Ok(())
            }
            Class::Int => {
                let t = self.tmp_f(d.total(), false);
                self.emit(make(t));
                self.emit(Inst::FloatToInt {
                    dst: d.off,
                    src: t,
                    n: d.total(),
                });
                Ok(())
            }
            _ => Err(self.err(pc, "the result must be a number")),
        }
    }

    fn unary(&mut self, pc: u32, f: Un, d: Slot, s: Slot) -> Result<(), GroupError> {
        let x = self.fl(pc, s)?;
        self.float_result(pc, d, |dst| Inst::Unary { f, dst, a: x })
    }

    fn binary(&mut self, pc: u32, f: Bin, d: Slot, x: Slot, y: Slot) -> Result<(), GroupError> {
        let x = self.fl(pc, x)?;
        let y = self.fl(pc, y)?;
        self.float_result(pc, d, |dst| Inst::Binary { f, dst, a: x, b: y })
    }

    fn arith(
        &mut self,
        pc: u32,
        op: Opcode,
        d: SymbolId,
        x: SymbolId,
        y: SymbolId,
    ) -> Result<(), GroupError> {
        let (ds, xs, ys) = (self.slot(d), self.slot(x), self.slot(y));
        if ds.class == Class::Closure {
            if self.fold_closure(pc, op, d, x, y) {
                return Ok(());
            }
            return match (op, xs.class, ys.class) {
                (Opcode::Add, Class::Closure, Class::Closure) => {
                    self.emit(Inst::ClAdd {
                        dst: ds.off,
                        a: xs.off,
                        b: ys.off,
                    });
                    Ok(())
                }
                (Opcode::Mul, Class::Closure, _) => {
                    let w = self.fl(pc, ys)?;
                    self.emit(Inst::ClMul {
                        dst: ds.off,
                        c: xs.off,
                        w,
                    });
                    Ok(())
                }
                (Opcode::Mul, _, Class::Closure) => {
                    let w = self.fl(pc, xs)?;
                    self.emit(Inst::ClMul {
                        dst: ds.off,
                        c: ys.off,
                        w,
                    });
                    Ok(())
                }
                (Opcode::Div, Class::Closure, _) => {
                    // closure / w is closure · (1/w).
                    let w = self.fl(pc, ys)?;
                    let one = self.tmp_f_const(&[1.0]);
                    let inv = self.tmp_f(w.n, false);
                    self.emit(Inst::Binary {
                        f: Bin::Div,
                        dst: inv,
                        a: one,
                        b: w,
                    });
                    self.emit(Inst::ClMul {
                        dst: ds.off,
                        c: xs.off,
                        w: inv,
                    });
                    Ok(())
                }
                _ => Err(self.err(pc, "unsupported closure arithmetic")),
            };
        }
        if ds.class == Class::Int && xs.class == Class::Int && ys.class == Class::Int {
            let f = match op {
                Opcode::Add => IOp::Add,
                Opcode::Sub => IOp::Sub,
                Opcode::Mul => IOp::Mul,
                Opcode::Div => IOp::Div,
                _ => IOp::Mod,
            };
            self.emit(Inst::IBinary {
                f,
                dst: ds.off,
                a: xs.off,
                b: ys.off,
            });
            return Ok(());
        }
        let (xm, ym) = (
            self.base(x) == BaseType::Matrix,
            self.base(y) == BaseType::Matrix,
        );
        if ds.base == BaseType::Matrix && ds.class == Class::Float {
            let a = self.fl(pc, xs)?;
            let b = self.fl(pc, ys)?;
            if op == Opcode::Mul && xm && ym {
                self.emit(Inst::MatMul { dst: ds.f(), a, b });
                return Ok(());
            }
            if op == Opcode::Div && ym {
                self.emit(Inst::MatDiv { dst: ds.f(), a, b });
                return Ok(());
            }
        }
        let f = match op {
            Opcode::Add => Bin::Add,
            Opcode::Sub => Bin::Sub,
            Opcode::Mul => Bin::Mul,
            Opcode::Div => Bin::Div,
            Opcode::Mod => Bin::Mod,
            _ => Bin::Fmod,
        };
        self.binary(pc, f, ds, xs, ys)
    }

    fn compare(&mut self, pc: u32, op: Cmp, d: Slot, x: Slot, y: Slot) -> Result<(), GroupError> {
        if d.class != Class::Int {
            return Err(self.err(pc, "a comparison gives an int"));
        }
        match (x.class, y.class) {
            (Class::Int, Class::Int) => self.emit(Inst::CmpI {
                op,
                dst: d.off,
                a: x.off,
                b: y.off,
            }),
            (Class::Str, Class::Str) => self.emit(Inst::CmpS {
                op,
                dst: d.off,
                a: x.off,
                b: y.off,
            }),
            (Class::Float | Class::Int, Class::Float | Class::Int) => {
                let a = self.fl(pc, x)?;
                let b = self.fl(pc, y)?;
                self.emit(Inst::CmpF {
                    op,
                    dst: d.off,
                    a,
                    b,
                });
            }
            _ => return Err(self.err(pc, "cannot compare these types")),
        }
        Ok(())
    }

    /// `d = s` with OSL's conversions: int ↔ float, a float broadcast into a triple or onto
    /// a matrix's diagonal, int 0 into a closure (the null closure).
    pub fn assign(&mut self, pc: u32, d: Slot, s: Slot) -> Result<(), GroupError> {
        match (d.class, s.class) {
            (Class::Float, Class::Float | Class::Int) => {
                let src = self.fl(pc, s)?;
                if d.base == BaseType::Matrix && src.n == 1 && !d.array {
                    self.emit(Inst::Diag { dst: d.f(), src });
                } else if src.n == d.total() || src.n == 1 {
                    self.emit(Inst::CopyF { dst: d.f(), src });
                } else {
                    return Err(self.err(pc, "assignment between values of different sizes"));
                }
            }
            (Class::Int, Class::Int) => self.emit(Inst::CopyI {
                dst: d.off,
                src: s.off,
                n: d.total().min(s.total()),
            }),
            (Class::Int, Class::Float) => self.emit(Inst::FloatToInt {
                dst: d.off,
                src: s.f(),
                n: d.total().min(s.total()),
            }),
            (Class::Str, Class::Str) => self.emit(Inst::CopyS {
                dst: d.off,
                src: s.off,
                n: d.total().min(s.total()),
            }),
            (Class::Closure, Class::Closure) => self.emit(Inst::CopyC {
                dst: d.off,
                src: s.off,
                n: d.len.min(s.len),
            }),
            (Class::Closure, Class::Int | Class::Float) => self.emit(Inst::NullC {
                dst: d.off,
                n: d.len,
            }),
            (Class::None, _) | (_, Class::None) => {}
            _ => return Err(self.err(pc, "cannot assign between these types")),
        }
        Ok(())
    }
}
