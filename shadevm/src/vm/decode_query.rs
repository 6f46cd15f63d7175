//! Decoding noise, closures, messages, strings, textures and renderer queries.

use std::sync::Arc;

use super::build::GroupError;
use super::inst::{
    ClosureOp, EnvironmentOp, GetAttr, Inst, Message, NoiseOp, SplineOp, TexOption, TextureInfoOp,
    TextureOp, Val,
};
use super::layout::{Class, F};
use super::lower::Lowerer;
use crate::closure::ParamType;
use crate::noise::{NameSource, NoiseKind};
use crate::oso::{Opcode, SymbolId};

impl Lowerer<'_> {
    pub fn decode_query(&mut self, pc: u32) -> Result<(), GroupError> {
        use Opcode::*;
        let ins = &self.file.code[pc as usize];
        let a = ins.args.clone();
        match ins.opcode {
            Noise | Snoise | Pnoise | Psnoise | Cellnoise | Hashnoise => {
                self.noise(pc, ins.opcode, &a)
            }
            Closure => self.closure(pc, &a),
            Printf | Warning | Error | Format => {
                let (kind, rest) = match ins.opcode {
                    Printf => (Message::Printf, &a[..]),
                    Warning => (Message::Warning, &a[..]),
                    Error => (Message::Error, &a[..]),
                    _ => {
                        if a.is_empty() {
                            return Err(self.err(pc, "format needs a result"));
                        }
                        (Message::Format(self.slot(a[0]).off), &a[1..])
                    }
                };
                let Some((&fmt, args)) = rest.split_first() else {
                    return Err(self.err(pc, "needs a format string"));
                };
                if !self.is_string(fmt) {
                    return Err(self.err(pc, "the format must be a string"));
                }
                let args = args.iter().map(|s| self.val(*s)).collect::<Vec<_>>();
                self.emit(Inst::Printf(Box::new(super::inst::Printf {
                    kind,
                    fmt: self.slot(fmt).off,
                    args: args.into(),
                    shader: Arc::from(self.file.name.as_str()),
                })));
                Ok(())
            }
            Concat => {
                let parts = a[1..].iter().map(|s| self.slot(*s).off).collect::<Vec<_>>();
                self.emit(Inst::Concat {
                    dst: self.slot(a[0]).off,
                    parts: parts.into(),
                });
                Ok(())
            }
            Strlen | Stoi if a.len() == 2 && self.is_string(a[1]) => {
                let (d, s) = (self.slot(a[0]).off, self.slot(a[1]).off);
                self.emit(if ins.opcode == Strlen {
                    Inst::Strlen { dst: d, s }
                } else {
                    Inst::Stoi { dst: d, s }
                });
                Ok(())
            }
            Stof if a.len() == 2 => {
                let d = self.slot(a[0]);
                self.emit(Inst::Stof {
                    dst: d.f(),
                    s: self.slot(a[1]).off,
                });
                Ok(())
            }
            Startswith | Endswith if a.len() == 3 => {
                self.emit(Inst::StartsWith {
                    dst: self.slot(a[0]).off,
                    s: self.slot(a[1]).off,
                    sub: self.slot(a[2]).off,
                    ends: ins.opcode == Endswith,
                });
                Ok(())
            }
            Substr if a.len() == 4 => {
                self.emit(Inst::Substr {
                    dst: self.slot(a[0]).off,
                    s: self.slot(a[1]).off,
                    start: self.slot(a[2]).off,
                    len: self.slot(a[3]).off,
                });
                Ok(())
            }
            Getchar if a.len() == 3 => {
                self.emit(Inst::Getchar {
                    dst: self.slot(a[0]).off,
                    s: self.slot(a[1]).off,
                    idx: self.slot(a[2]).off,
                });
                Ok(())
            }
            Surfacearea if !a.is_empty() => {
                let d = self.slot(a[0]);
                self.emit(Inst::SurfaceArea { dst: d.f() });
                Ok(())
            }
            Raytype if a.len() == 2 => {
                self.emit(Inst::RayType {
                    dst: self.slot(a[0]).off,
                    name: self.slot(a[1]).off,
                });
                Ok(())
            }
            Backfacing if !a.is_empty() => {
                self.emit(Inst::Backfacing {
                    dst: self.slot(a[0]).off,
                });
                Ok(())
            }
            Isconnected if a.len() == 2 => {
                let value = self.connection_state.get(&a[1].0).copied().unwrap_or(0);
                self.emit(Inst::IsConnected {
                    dst: self.slot(a[0]).off,
                    value,
                });
                Ok(())
            }
            Hash if (2..=3).contains(&a.len()) => {
                let (d, x) = (self.slot(a[0]), self.slot(a[1]));
                if a.len() == 2 && x.class == Class::Int {
                    self.emit(Inst::HashI {
                        dst: d.off,
                        src: x.off,
                    });
                    return Ok(());
                }
                let xa = self.fl(pc, x)?;
                let b = match a.get(2) {
                    Some(&y) => {
                        let ys = self.slot(y);
                        Some(self.fl(pc, ys)?)
                    }
                    None => None,
                };
                self.emit(Inst::HashF {
                    dst: d.off,
                    a: xa,
                    b,
                });
                Ok(())
            }
            Split if (3..=5).contains(&a.len()) => {
                let r = self.slot(a[2]);
                if r.class != Class::Str || !r.array {
                    return Err(self.err(pc, "split needs a string array"));
                }
                self.emit(Inst::Split {
                    dst: self.slot(a[0]).off,
                    s: self.slot(a[1]).off,
                    results: r.off,
                    len: r.len,
                    sep: a.get(3).map(|s| self.slot(*s).off),
                    maxsplit: a.get(4).map(|s| self.slot(*s).off),
                });
                Ok(())
            }
            Isconstant if a.len() == 2 => {
                // OSL answers for what its optimiser knows; here, what the build knows.
                let known = self.is_known(a[1]);
                let c = self.const_i(known as i32);
                self.emit(Inst::CopyI {
                    dst: self.slot(a[0]).off,
                    src: c,
                    n: 1,
                });
                Ok(())
            }
            Spline | Splineinverse if (4..=5).contains(&a.len()) => {
                self.spline(pc, ins.opcode == Splineinverse, &a)
            }
            // The s, t of the UDIM form only pick a tile; no UDIM files are read here.
            Gettextureinfo if a.len() == 4 || a.len() == 6 => {
                let (file, name) = (a[1], a[a.len() - 2]);
                let result = self.slot(a[0]);
                if !self.is_string(file) || !self.is_string(name) || result.class != Class::Int {
                    return Err(self.err(pc, "needs an int result, a file name and a data name"));
                }
                let op = self.origin(pc);
                self.emit(Inst::TextureInfo(Box::new(TextureInfoOp {
                    result: result.off,
                    file: self.slot(file).off,
                    name: self.slot(name).off,
                    dest: self.val(a[a.len() - 1]),
                    op,
                })));
                Ok(())
            }
            Getattribute => self.getattribute(pc, &a),
            Texture => self.texture(pc, &a),
            Environment => self.environment(pc, &a),
            op => Err(self.err(pc, format!("the VM cannot run {op} with these arguments"))),
        }
    }

    /// Any symbol as a message or closure argument.
    pub fn val(&self, s: SymbolId) -> Val {
        let slot = self.slot(s);
        match slot.class {
            Class::Float => Val::F {
                f: slot.f(),
                base: slot.base,
            },
            Class::Int => Val::I {
                off: slot.off,
                n: slot.total(),
            },
            Class::Str => Val::S {
                off: slot.off,
                n: slot.total(),
            },
            Class::Closure => Val::C {
                off: slot.off,
                n: slot.len,
            },
            Class::None => Val::I { off: 0, n: 0 },
        }
    }

    fn const_string(&self, s: SymbolId) -> Option<&str> {
        self.sym(s).const_string()
    }

    fn noise(&mut self, pc: u32, opcode: Opcode, a: &[SymbolId]) -> Result<(), GroupError> {
        if a.len() < 2 {
            return Err(self.err(pc, "needs a result and a position"));
        }
        let d = self.slot(a[0]);
        let named = self.is_string(a[1]);
        let rest = &a[if named { 2 } else { 1 }..];
        let periodic = matches!(opcode, Opcode::Pnoise | Opcode::Psnoise);
        let default = match opcode {
            Opcode::Noise | Opcode::Pnoise => NoiseKind::UPerlin,
            Opcode::Snoise | Opcode::Psnoise => NoiseKind::Perlin,
            Opcode::Cellnoise => NoiseKind::Cell,
            _ => NoiseKind::Hash,
        };
        let (kind, name) = if named {
            match self.const_string(a[1]) {
                Some(n) => match NoiseKind::resolve(n, periodic, NameSource::Constant) {
                    Ok(k) => (Some(k), None),
                    Err(e) => return Err(self.err(pc, e)),
                },
                None => (None, Some(self.slot(a[1]).off)),
            }
        } else {
            (Some(default), None)
        };
        let mut f = Vec::new();
        for s in rest {
            f.push(self.fl(pc, self.slot(*s))?);
        }
        let (p, t, pp, pt) = match (periodic, f.len()) {
            (false, 1) => (f[0], None, None, None),
            (false, 2) => (f[0], Some(f[1]), None, None),
            (true, 2) => (f[0], None, Some(f[1]), None),
            (true, 4) => (f[0], Some(f[1]), Some(f[2]), Some(f[3])),
            _ => return Err(self.err(pc, "unexpected noise arguments")),
        };
        let dst = match d.class {
            Class::Float => d.f(),
            _ => return Err(self.err(pc, "noise gives a float or a triple")),
        };
        self.emit(Inst::Noise(Box::new(NoiseOp {
            kind,
            name,
            periodic,
            dst,
            p,
            t,
            pp,
            pt,
        })));
        Ok(())
    }

    fn closure(&mut self, pc: u32, a: &[SymbolId]) -> Result<(), GroupError> {
        if a.len() < 2 {
            return Err(self.err(pc, "needs a result and a name"));
        }
        let d = self.slot(a[0]);
        let weighted = !self.is_string(a[1]);
        let (weight, name_at) = if weighted {
            (Some(self.fl(pc, self.slot(a[1]))?), 2)
        } else {
            (None, 1)
        };
        let Some(name) = a.get(name_at).and_then(|s| self.const_string(*s)) else {
            return Err(self.err(pc, "the closure name must be a constant string"));
        };
        let Some(id) = self.registry.lookup(name) else {
            self.warn(
                pc,
                format!("unknown closure \"{name}\": it contributes black"),
            );
            self.emit(Inst::NullC { dst: d.off, n: 1 });
            return Ok(());
        };
        let decl = self.registry.decl(id);
        let nparams = decl.params.len();
        let rest = &a[name_at + 1..];
        if rest.len() < nparams {
            return Err(self.err(
                pc,
                format!(
                    "closure \"{name}\" takes {nparams} arguments, {} given",
                    rest.len()
                ),
            ));
        }
        let mut args = Vec::with_capacity(nparams);
        for (k, (s, ty)) in rest.iter().zip(decl.params.iter()).enumerate() {
            let v = self.val(*s);
            let ok = matches!(
                (ty, v),
                (ParamType::Float, Val::F { .. } | Val::I { .. })
                    | (ParamType::Int, Val::I { .. } | Val::F { .. })
                    | (ParamType::Triple, Val::F { .. } | Val::I { .. })
                    | (ParamType::String, Val::S { .. })
                    | (ParamType::Closure, Val::C { .. })
            );
            if !ok {
                return Err(self.err(
                    pc,
                    format!("closure \"{name}\": argument {} has the wrong type", k + 1),
                ));
            }
            args.push(v);
        }
        let kw = &rest[nparams..];
        if !kw.len().is_multiple_of(2) {
            return Err(self.err(pc, format!("closure \"{name}\": a keyword has no value")));
        }
        let mut keywords = Vec::new();
        for pair in kw.chunks(2) {
            let Some(k) = self.const_string(pair[0]) else {
                return Err(self.err(
                    pc,
                    format!("closure \"{name}\": keywords must be constant strings"),
                ));
            };
            keywords.push((Arc::<str>::from(k), self.val(pair[1])));
        }
        self.emit(Inst::Closure(Box::new(ClosureOp {
            dst: d.off,
            weight,
            id,
            args: args.into(),
            keywords: keywords.into(),
        })));
        Ok(())
    }

    fn getattribute(&mut self, pc: u32, a: &[SymbolId]) -> Result<(), GroupError> {
        // getattribute res [object] name [index] dest
        let (object, name, index, dest) = match a.len() {
            3 => (None, a[1], None, a[2]),
            4 if self.is_string(a[2]) => (Some(a[1]), a[2], None, a[3]),
            4 => (None, a[1], Some(a[2]), a[3]),
            5 => (Some(a[1]), a[2], Some(a[3]), a[4]),
            _ => return Err(self.err(pc, "unexpected getattribute arguments")),
        };
        self.emit(Inst::GetAttribute(Box::new(GetAttr {
            result: self.slot(a[0]).off,
            object: object.map(|o| self.slot(o).off),
            name: self.slot(name).off,
            index: index.map(|i| self.slot(i).off),
            dst: self.val(dest),
        })));
        Ok(())
    }

    /// `spline dst basis x [count] knots` / `splineinverse …`: float or triple knots
    /// (float only for the inverse), the result of the knots' type.
    fn spline(&mut self, pc: u32, inverse: bool, a: &[SymbolId]) -> Result<(), GroupError> {
        let (d, basis, k) = (self.slot(a[0]), a[1], self.slot(a[a.len() - 1]));
        if !self.is_string(basis) {
            return Err(self.err(pc, "the spline basis must be a string"));
        }
        let triple = k.comps == 3 && !inverse;
        if k.class != Class::Float || !k.array || (k.comps != 1 && !triple) {
            return Err(self.err(pc, "the knots must be a float or triple array"));
        }
        if d.class != Class::Float || d.array || d.comps != k.comps {
            return Err(self.err(pc, "the result must be of the knots' type"));
        }
        let xs = self.slot(a[2]);
        let x = self.fl(pc, xs)?;
        if x.n != 1 {
            return Err(self.err(pc, "x must be a float"));
        }
        let count = match a.len() {
            5 => {
                let c = self.slot(a[3]);
                if c.class != Class::Int || c.array {
                    return Err(self.err(pc, "the knot count must be an int"));
                }
                Some(c.off)
            }
            _ => None,
        };
        let (dst, knots) = (d.f(), k.f());
        let duals = dst.has_derivs() && (x.has_derivs() || (!inverse && knots.has_derivs()));
        self.emit(Inst::Spline(Box::new(SplineOp {
            dst,
            basis: self.slot(basis).off,
            x,
            knots,
            comps: k.comps,
            len: k.len,
            count,
            inverse,
            duals,
        })));
        Ok(())
    }

    fn texture(&mut self, pc: u32, a: &[SymbolId]) -> Result<(), GroupError> {
        if a.len() < 4 {
            return Err(self.err(pc, "needs a result, a file name, s and t"));
        }
        let d = self.slot(a[0]);
        let file = self.slot(a[1]).off;
        let s = self.fl(pc, self.slot(a[2]))?;
        let t = self.fl(pc, self.slot(a[3]))?;
        let mut rest = &a[4..];
        let derivs = self.explicit_derivs::<4>(pc, &mut rest)?;
        let (options, op) = self.lookup_tail(pc, rest, d, "texture")?;
        self.emit(Inst::Texture(Box::new(TextureOp {
            dst: d.f(),
            file,
            s,
            t,
            derivs,
            options,
            op,
        })));
        Ok(())
    }

    /// `environment dst file R [dRdx dRdy] {"option" value}…`.
    fn environment(&mut self, pc: u32, a: &[SymbolId]) -> Result<(), GroupError> {
        if a.len() < 3 {
            return Err(self.err(pc, "needs a result, a file name and a direction"));
        }
        let d = self.slot(a[0]);
        let file = self.slot(a[1]).off;
        let r = self.fl(pc, self.slot(a[2]))?;
        let mut rest = &a[3..];
        let derivs = self.explicit_derivs::<2>(pc, &mut rest)?;
        if r.n != 3 || derivs.is_some_and(|d| d.iter().any(|f| f.n != 3)) {
            return Err(self.err(pc, "the direction and its derivatives must be vectors"));
        }
        let (options, op) = self.lookup_tail(pc, rest, d, "environment")?;
        self.emit(Inst::Environment(Box::new(EnvironmentOp {
            dst: d.f(),
            file,
            r,
            derivs,
            options,
            op,
        })));
        Ok(())
    }

    /// A lookup's `N` explicit derivative operands after its coordinates, taken from the
    /// front of `rest` when they are there (the options start with a string name).
    fn explicit_derivs<const N: usize>(
        &mut self,
        pc: u32,
        rest: &mut &[SymbolId],
    ) -> Result<Option<[F; N]>, GroupError> {
        if rest.len() < N || self.is_string(rest[0]) {
            return Ok(None);
        }
        let mut f = [F::default(); N];
        for (k, x) in rest[..N].iter().enumerate() {
            f[k] = self.fl(pc, self.slot(*x))?;
        }
        *rest = &rest[N..];
        Ok(Some(f))
    }

    /// What a texture lookup (`what`) has after its coordinates: its options, a check of
    /// its result `d`, and its origin for messages.
    fn lookup_tail(
        &mut self,
        pc: u32,
        rest: &[SymbolId],
        d: super::layout::Slot,
        what: &str,
    ) -> Result<(Box<[TexOption]>, u32), GroupError> {
        let options = self.tex_options(pc, rest)?;
        if d.class != Class::Float {
            return Err(self.err(pc, format!("{what} gives a float or a color")));
        }
        Ok((options, self.origin(pc)))
    }

    /// The `{"option" value}…` pairs of a texture lookup; unknown names warn and are
    /// dropped.
    fn tex_options(&mut self, pc: u32, rest: &[SymbolId]) -> Result<Box<[TexOption]>, GroupError> {
        if !rest.len().is_multiple_of(2) {
            return Err(self.err(pc, "a texture option has no value"));
        }
        let mut options = Vec::new();
        for pair in rest.chunks(2) {
            let Some(name) = self.const_string(pair[0]) else {
                return Err(self.err(pc, "texture option names must be constant strings"));
            };
            const KNOWN: &[&str] = &[
                "wrap",
                "swrap",
                "twrap",
                "interp",
                "blur",
                "sblur",
                "tblur",
                "width",
                "swidth",
                "twidth",
                "firstchannel",
                "missingcolor",
                "missingalpha",
                "fill",
                "alpha",
                "subimage",
                "colorspace",
                "time",
            ];
            if !KNOWN.contains(&name) {
                self.warn(pc, format!("texture option \"{name}\" is ignored"));
                continue;
            }
            options.push(TexOption {
                name: Arc::from(name),
                value: self.val(pair[1]),
            });
        }
        Ok(options.into())
    }
}
