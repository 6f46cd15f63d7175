//! Decoding data access and geometry: components, arrays, constructors, matrices,
//! transforms, vector math and derivatives.

use super::build::GroupError;
use super::inst::{Elem, File, IOp, Inst, MatSrc, TripleKind};
use super::layout::{Class, Slot};
use super::lower::Lowerer;
use crate::oso::Opcode;

impl Lowerer<'_> {
    pub fn decode_data(&mut self, pc: u32) -> Result<(), GroupError> {
        use Opcode::*;
        let ins = &self.file.code[pc as usize];
        let a = ins.args.clone();
        if a.is_empty() {
            return Err(self.err(pc, "needs arguments"));
        }
        let n = a.len();
        let op = self.origin(pc);
        match ins.opcode {
            Compref => {
                self.arity(pc, 3)?;
                let (d, s, i) = (self.slot(a[0]), self.slot(a[1]), self.slot(a[2]));
                let dst = self.as_float_dst(pc, d)?;
                match self.known_index(a[2], s.total()) {
                    Some(k) => self.emit(Inst::CopyF {
                        dst,
                        src: s.f().comp(k),
                    }),
                    None => self.emit(Inst::GetF {
                        dst,
                        src: s.f(),
                        comps: 1,
                        len: s.total(),
                        idx: i.off,
                        op,
                    }),
                }
                self.finish_float_dst(d, dst);
                Ok(())
            }
            Compassign => {
                self.arity(pc, 3)?;
                let (d, i, v) = (self.slot(a[0]), self.slot(a[1]), self.slot(a[2]));
                let src = self.fl(pc, v)?;
                match self.known_index(a[1], d.total()) {
                    Some(k) => self.emit(Inst::CopyF {
                        dst: d.f().comp(k),
                        src,
                    }),
                    None => self.emit(Inst::SetF {
                        dst: d.f(),
                        src,
                        comps: 1,
                        len: d.total(),
                        idx: i.off,
                        op,
                    }),
                }
                Ok(())
            }
            Mxcompref | Mxcompassign => {
                let (m, r, c, v) = if ins.opcode == Mxcompref {
                    self.arity(pc, 4)?;
                    (a[1], a[2], a[3], a[0])
                } else {
                    self.arity(pc, 4)?;
                    (a[0], a[1], a[2], a[3])
                };
                // OSL checks the row, then the column, each against 0..4 and clamped.
                let (ms, vs) = (self.slot(m), self.slot(v));
                let known = self.known_index(r, 4).zip(self.known_index(c, 4));
                let (src, len, idx) = match known {
                    Some((kr, kc)) => (ms.f().comp(kr * 4 + kc), 1, None),
                    None => {
                        let idx = self.tmp_i(1);
                        let col = self.tmp_i(1);
                        let (rs, cs) = (self.slot(r), self.slot(c));
                        self.emit(Inst::CheckIndex {
                            dst: idx,
                            idx: rs.off,
                            len: 4,
                            op,
                        });
                        let op = self.origin(pc); // the column reports on its own
                        self.emit(Inst::CheckIndex {
                            dst: col,
                            idx: cs.off,
                            len: 4,
                            op,
                        });
                        let four = self.const_i(4);
                        self.emit(Inst::IBinary {
                            f: IOp::Mul,
                            dst: idx,
                            a: idx,
                            b: four,
                        });
                        self.emit(Inst::IBinary {
                            f: IOp::Add,
                            dst: idx,
                            a: idx,
                            b: col,
                        });
                        (ms.f(), 16, Some(idx))
                    }
                };
                if ins.opcode == Mxcompref {
                    let dst = self.as_float_dst(pc, vs)?;
                    match idx {
                        None => self.emit(Inst::CopyF { dst, src }),
                        Some(idx) => self.emit(Inst::GetF {
                            dst,
                            src,
                            comps: 1,
                            len,
                            idx,
                            op,
                        }),
                    }
                    self.finish_float_dst(vs, dst);
                } else {
                    let val = self.fl(pc, vs)?;
                    match idx {
                        None => self.emit(Inst::CopyF { dst: src, src: val }),
                        Some(idx) => self.emit(Inst::SetF {
                            dst: src,
                            src: val,
                            comps: 1,
                            len,
                            idx,
                            op,
                        }),
                    }
                }
                Ok(())
            }
            Aref => {
                self.arity(pc, 3)?;
                let (d, s, i) = (self.slot(a[0]), self.slot(a[1]), self.slot(a[2]));
                let known = self.known_index(a[2], s.len);
                self.array_get(pc, d, s, i.off, known, op)
            }
            Aassign => {
                self.arity(pc, 3)?;
                let (d, i, v) = (self.slot(a[0]), self.slot(a[1]), self.slot(a[2]));
                let known = self.known_index(a[1], d.len);
                self.array_set(pc, d, i.off, known, v, op)
            }
            Arraylength => {
                self.arity(pc, 2)?;
                let (d, s) = (self.slot(a[0]), self.slot(a[1]));
                let c = self.const_i(s.len as i32);
                self.emit(Inst::CopyI {
                    dst: d.off,
                    src: c,
                    n: 1,
                });
                Ok(())
            }
            Arraycopy => {
                self.arity(pc, 2)?;
                self.assign(pc, self.slot(a[0]), self.slot(a[1]))
            }
            Color | Point | Vector | Normal => self.construct_triple(pc, ins.opcode, &a),
            Matrix => self.construct_matrix(pc, &a),
            Getmatrix => {
                self.arity(pc, 4)?;
                let (r, from, to, m) = (
                    self.slot(a[0]),
                    self.slot(a[1]),
                    self.slot(a[2]),
                    self.slot(a[3]),
                );
                self.emit(Inst::GetMatrix {
                    result: r.off,
                    dst: m.f(),
                    from: from.off,
                    to: to.off,
                });
                Ok(())
            }
            Transform | Transformv | Transformn => {
                let kind = match ins.opcode {
                    Transform => TripleKind::Point,
                    Transformv => TripleKind::Vector,
                    _ => TripleKind::Normal,
                };
                self.arity(pc, 3)?;
                let d = self.slot(a[0]);
                let (m, src) = match n {
                    3 => {
                        let m = self.slot(a[1]);
                        if m.class == Class::Str {
                            let common = self.const_s("common");
                            (
                                MatSrc::Spaces {
                                    from: common,
                                    to: m.off,
                                },
                                a[2],
                            )
                        } else {
                            (MatSrc::Reg(m.off), a[2])
                        }
                    }
                    _ => (
                        MatSrc::Spaces {
                            from: self.slot(a[1]).off,
                            to: self.slot(a[2]).off,
                        },
                        a[3],
                    ),
                };
                let src = self.fl(pc, self.slot(src))?;
                self.emit(Inst::Transform {
                    kind,
                    dst: d.f(),
                    m,
                    src,
                });
                Ok(())
            }
            Transformc => {
                self.arity(pc, 3)?;
                let d = self.slot(a[0]);
                let (from, to, c) = if n == 3 {
                    (self.const_s("rgb"), self.slot(a[1]).off, a[2])
                } else {
                    (self.slot(a[1]).off, self.slot(a[2]).off, a[3])
                };
                let src = self.fl(pc, self.slot(c))?;
                self.emit(Inst::TransformC {
                    dst: d.f(),
                    from,
                    to,
                    src,
                    op,
                });
                Ok(())
            }
            Dot | Cross | Distance => {
                self.arity(pc, 3)?;
                let d = self.slot(a[0]);
                let x = self.fl(pc, self.slot(a[1]))?;
                let y = self.fl(pc, self.slot(a[2]))?;
                let dst = d.f();
                self.emit(match ins.opcode {
                    Dot => Inst::Dot { dst, a: x, b: y },
                    Cross => Inst::Cross { dst, a: x, b: y },
                    _ => Inst::Distance { dst, a: x, b: y },
                });
                Ok(())
            }
            Length | Normalize | Luminance | Blackbody | Determinant | Transpose => {
                self.arity(pc, 2)?;
                let d = self.slot(a[0]);
                let x = self.fl(pc, self.slot(a[1]))?;
                let dst = d.f();
                self.emit(match ins.opcode {
                    Length => Inst::Length { dst, a: x },
                    Normalize => Inst::Normalize { dst, a: x },
                    Luminance => Inst::Luminance { dst, a: x },
                    Blackbody => Inst::Blackbody { dst, a: x },
                    Determinant => Inst::Determinant { dst, a: x },
                    _ => Inst::Transpose { dst, a: x },
                });
                Ok(())
            }
            Dx | Dy | Dz => {
                self.arity(pc, 2)?;
                let d = self.slot(a[0]);
                let src = self.fl(pc, self.slot(a[1]))?;
                if ins.opcode == Dz {
                    let zero = self.tmp_f_const(&[0.0]);
                    self.emit(Inst::CopyF {
                        dst: d.f(),
                        src: zero,
                    });
                } else {
                    self.emit(Inst::Deriv {
                        y: ins.opcode == Dy,
                        dst: d.f(),
                        src,
                    });
                }
                Ok(())
            }
            Filterwidth => {
                self.arity(pc, 2)?;
                let d = self.slot(a[0]);
                let src = self.fl(pc, self.slot(a[1]))?;
                self.emit(Inst::FilterWidth { dst: d.f(), src });
                Ok(())
            }
            Area | Calculatenormal => {
                self.arity(pc, 2)?;
                let d = self.slot(a[0]);
                let p = self.fl(pc, self.slot(a[1]))?;
                self.emit(if ins.opcode == Area {
                    Inst::Area { dst: d.f(), p }
                } else {
                    Inst::CalculateNormal { dst: d.f(), p }
                });
                Ok(())
            }
            _ => self.decode_query(pc),
        }
    }

    /// A float destination for an op that writes floats; an int destination gets a float
    /// temporary that [`finish_float_dst`](Self::finish_float_dst) truncates into it.
    fn as_float_dst(&mut self, pc: u32, d: Slot) -> Result<super::layout::F, GroupError> {
        match d.class {
            Class::Float => Ok(d.f()),
            Class::Int => Ok(self.tmp_f(d.total(), false)),
            _ => Err(self.err(pc, "the result must be a number")),
        }
    }

    fn finish_float_dst(&mut self, d: Slot, t: super::layout::F) {
        if d.class == Class::Int {
            self.emit(Inst::FloatToInt {
                dst: d.off,
                src: t,
                n: d.total(),
            });
        }
    }

    fn array_get(
        &mut self,
        pc: u32,
        d: Slot,
        s: Slot,
        idx: u32,
        known: Option<u32>,
        op: u32,
    ) -> Result<(), GroupError> {
        // The array is `arr`; a Set overrides `src` with the value's register.
        let elem = |file: File, dst: u32, arr: &Slot| Elem {
            file,
            dst,
            src: arr.off,
            comps: arr.comps,
            len: arr.len,
            idx,
            op,
        };
        // Element `k` of an index known at build time: a copy.
        if let Some(k) = known {
            let (n, from) = (s.comps, s.off + k * s.comps);
            match (s.class, d.class) {
                (Class::Float, Class::Float) if d.total() == s.comps => {
                    let f = s.f();
                    let src = super::layout::F {
                        off: f.off + k * s.comps,
                        n: s.comps,
                        dstride: f.dstride,
                    };
                    self.emit(Inst::CopyF { dst: d.f(), src });
                    return Ok(());
                }
                (Class::Int, Class::Int) => {
                    self.emit(Inst::CopyI {
                        dst: d.off,
                        src: from,
                        n,
                    });
                    return Ok(());
                }
                (Class::Str, Class::Str) => {
                    self.emit(Inst::CopyS {
                        dst: d.off,
                        src: from,
                        n,
                    });
                    return Ok(());
                }
                (Class::Closure, Class::Closure) => {
                    self.emit(Inst::CopyC {
                        dst: d.off,
                        src: from,
                        n,
                    });
                    return Ok(());
                }
                _ => {}
            }
        }
        match (s.class, d.class) {
            (Class::Float, Class::Float) => self.emit(Inst::GetF {
                dst: d.f(),
                src: s.f(),
                comps: s.comps,
                len: s.len,
                idx,
                op,
            }),
            (Class::Int, Class::Int) => self.emit(Inst::Get(elem(File::Int, d.off, &s))),
            (Class::Int, Class::Float) => {
                let t = self.tmp_i(s.comps);
                self.emit(Inst::Get(elem(File::Int, t, &s)));
                self.emit(Inst::IntToFloat { dst: d.f(), src: t });
            }
            (Class::Str, Class::Str) => self.emit(Inst::Get(elem(File::Str, d.off, &s))),
            (Class::Closure, Class::Closure) => {
                self.emit(Inst::Get(elem(File::Closure, d.off, &s)))
            }
            _ => return Err(self.err(pc, "array element of another type")),
        }
        Ok(())
    }

    fn array_set(
        &mut self,
        pc: u32,
        d: Slot,
        idx: u32,
        known: Option<u32>,
        v: Slot,
        op: u32,
    ) -> Result<(), GroupError> {
        // The array is `arr`; a Set overrides `src` with the value's register.
        let elem = |file: File, dst: u32, arr: &Slot| Elem {
            file,
            dst,
            src: arr.off,
            comps: arr.comps,
            len: arr.len,
            idx,
            op,
        };
        // Element `k` of an index known at build time: a copy.
        if let Some(k) = known {
            let (n, to) = (d.comps, d.off + k * d.comps);
            let copy = match (d.class, v.class) {
                (Class::Int, Class::Int) => Some(Inst::CopyI {
                    dst: to,
                    src: v.off,
                    n,
                }),
                (Class::Str, Class::Str) => Some(Inst::CopyS {
                    dst: to,
                    src: v.off,
                    n,
                }),
                (Class::Closure, Class::Closure) => Some(Inst::CopyC {
                    dst: to,
                    src: v.off,
                    n,
                }),
                _ => None,
            };
            if let Some(c) = copy {
                self.emit(c);
                return Ok(());
            }
        }
        match (d.class, v.class) {
            (Class::Float, Class::Float | Class::Int) => {
                let mut src = self.fl(pc, v)?;
                if src.n == 1 && d.comps > 1 {
                    let t = self.tmp_f(d.comps, src.has_derivs());
                    self.emit(Inst::CopyF { dst: t, src });
                    src = t;
                }
                if let Some(k) = known {
                    let f = d.f();
                    let dst = super::layout::F {
                        off: f.off + k * d.comps,
                        n: d.comps,
                        dstride: f.dstride,
                    };
                    self.emit(Inst::CopyF { dst, src });
                    return Ok(());
                }
                self.emit(Inst::SetF {
                    dst: d.f(),
                    src,
                    comps: d.comps,
                    len: d.len,
                    idx,
                    op,
                });
            }
            (Class::Int, Class::Int) => self.emit(Inst::Set(Elem {
                src: v.off,
                ..elem(File::Int, d.off, &d)
            })),
            (Class::Int, Class::Float) => {
                let t = self.tmp_i(1);
                self.emit(Inst::FloatToInt {
                    dst: t,
                    src: v.f(),
                    n: 1,
                });
                self.emit(Inst::Set(Elem {
                    src: t,
                    comps: 1,
                    ..elem(File::Int, d.off, &d)
                }));
            }
            (Class::Str, Class::Str) => self.emit(Inst::Set(Elem {
                src: v.off,
                ..elem(File::Str, d.off, &d)
            })),
            (Class::Closure, Class::Closure) => self.emit(Inst::Set(Elem {
                src: v.off,
                ..elem(File::Closure, d.off, &d)
            })),
            _ => return Err(self.err(pc, "array element of another type")),
        }
        Ok(())
    }

    fn construct_triple(
        &mut self,
        pc: u32,
        opcode: Opcode,
        a: &[crate::oso::SymbolId],
    ) -> Result<(), GroupError> {
        let d = self.slot(a[0]);
        let has_space = a.len() > 1 && self.is_string(a[1]);
        let comps = &a[if has_space { 2 } else { 1 }..];
        let dst = d.f();
        match comps.len() {
            1 => {
                let s = self.fl(pc, self.slot(comps[0]))?;
                self.emit(Inst::CopyF { dst, src: s });
            }
            3 => {
                // Into a temporary first: a component may alias the destination.
                let t = self.tmp_f(3, dst.has_derivs());
                for (k, c) in comps.iter().enumerate() {
                    let s = self.fl(pc, self.slot(*c))?;
                    self.emit(Inst::CopyF {
                        dst: t.comp(k as u32),
                        src: s,
                    });
                }
                self.emit(Inst::CopyF { dst, src: t });
            }
            k => return Err(self.err(pc, format!("a triple takes 1 or 3 values, not {k}"))),
        }
        if has_space {
            let space = self.slot(a[1]).off;
            if opcode == Opcode::Color {
                let rgb = self.const_s("rgb");
                let op = self.origin(pc);
                self.emit(Inst::TransformC {
                    dst,
                    from: space,
                    to: rgb,
                    src: dst,
                    op,
                });
            } else {
                let kind = match opcode {
                    Opcode::Point => TripleKind::Point,
                    Opcode::Vector => TripleKind::Vector,
                    _ => TripleKind::Normal,
                };
                let common = self.const_s("common");
                self.emit(Inst::Transform {
                    kind,
                    dst,
                    m: MatSrc::Spaces {
                        from: space,
                        to: common,
                    },
                    src: dst,
                });
            }
        }
        Ok(())
    }

    fn construct_matrix(&mut self, pc: u32, a: &[crate::oso::SymbolId]) -> Result<(), GroupError> {
        let d = self.slot(a[0]);
        let dst = d.f();
        let strings = a[1..].iter().take_while(|s| self.is_string(**s)).count();
        let values = &a[1 + strings..];
        let vals = match values.len() {
            0 => None,
            1 => {
                let s = self.fl(pc, self.slot(values[0]))?;
                let t = self.tmp_f(16, false);
                self.emit(Inst::Diag { dst: t, src: s });
                Some(t)
            }
            16 => {
                let t = self.tmp_f(16, false);
                for (k, c) in values.iter().enumerate() {
                    let s = self.fl(pc, self.slot(*c))?;
                    self.emit(Inst::CopyF {
                        dst: t.comp(k as u32),
                        src: s,
                    });
                }
                Some(t)
            }
            k => return Err(self.err(pc, format!("a matrix takes 1 or 16 values, not {k}"))),
        };
        match (strings, vals) {
            (0, Some(t)) => self.emit(Inst::CopyF { dst, src: t }),
            (1, values) => self.emit(Inst::MatrixSpaces {
                dst,
                from: self.slot(a[1]).off,
                to: None,
                values,
            }),
            (2, values) => self.emit(Inst::MatrixSpaces {
                dst,
                from: self.slot(a[1]).off,
                to: Some(self.slot(a[2]).off),
                values,
            }),
            _ => return Err(self.err(pc, "unrecognised matrix constructor")),
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use crate::closure::ClosureRegistry;
    use crate::vm::{AttrDest, ShaderGlobals, ShaderGroup, ShadingContext, Value};

    struct St(f32, f32);

    impl crate::vm::Services for St {
        fn get_attribute(
            &self,
            _: &ShaderGlobals,
            _: Option<&str>,
            name: &str,
            _: Option<usize>,
            dest: AttrDest<'_>,
        ) -> bool {
            match dest {
                AttrDest::Float { value, .. } if name == "st" && value.len() == 2 => {
                    value.copy_from_slice(&[self.0, self.1]);
                    true
                }
                _ => false,
            }
        }
    }

    /// Element accesses at indices known when the group is built (`st[0]`, `uvw[1]`) are
    /// copies, and shade as the accesses did.
    #[test]
    fn known_indices_are_copies() {
        use super::Inst;
        let g = ShaderGroup::single(
            crate::library::get("checker").expect("a library shader"),
            vec![],
            ClosureRegistry::standard(),
        )
        .expect("the shader builds");
        assert!(
            !g.code.iter().any(|i| matches!(
                i,
                Inst::GetF { .. } | Inst::SetF { .. } | Inst::Get(_) | Inst::Set(_)
            )),
            "{:?}",
            g.code
        );
        let mut ctx = ShadingContext::new();
        for (s, t) in [(0.05, 0.05), (0.2, 0.05), (0.2, 0.3), (0.95, 0.6)] {
            ctx.execute(&g, &ShaderGlobals::default(), &St(s, t));
            let cell = ((s * 8.0f32).floor() + (t * 8.0f32).floor()) % 2.0;
            // color1 = 1, color2 = 0.
            let want = 1.0 - cell.abs();
            assert_eq!(ctx.value(&g, 0, "Cout"), Some(Value::Float(vec![want; 3])));
            assert_eq!(
                ctx.value(&g, 0, "Fout"),
                Some(Value::Float(vec![cell.abs()]))
            );
        }
    }
}
