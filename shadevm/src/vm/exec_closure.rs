//! Closure construction: `closure`, `mul` and `add` into a shade's arena, from one point's
//! registers (a one-point shade's, or a lane of a batch's).

use glam::Vec3;

use super::build::ShaderGroup;
use super::exec::{Scratch, ShadingContext};
use super::inst::{Inst, Val};
use super::regview::RegView;
use super::strings::ShadeStrings;
use crate::closure::arena::ArgRef;
use crate::closure::{ClosureArena, ClosureArg, ClosureRef, ParamType};

impl ShadingContext {
    /// The closure instructions: components, products and sums.
    pub(crate) fn closure(&mut self, g: &ShaderGroup, inst: &Inst) {
        let (dst, c) = build(
            &mut self.arena,
            &self.strings,
            &mut self.scratch,
            g,
            inst,
            &self.regs,
        );
        self.regs.c[dst as usize] = c;
    }
}

/// The closure `inst` (a `Closure`, `ClMul` or `ClAdd`) makes from registers `r` in
/// `arena`, and the closure register it goes to.
#[inline(always)]
pub(crate) fn build<R: RegView>(
    arena: &mut ClosureArena,
    strings: &ShadeStrings,
    scratch: &mut Scratch,
    g: &ShaderGroup,
    inst: &Inst,
    r: &R,
) -> (u32, ClosureRef) {
    match inst {
        Inst::Closure(op) if op.keywords.is_empty() => {
            let w = op.weight.map_or(Vec3::ONE, |w| r.triple(w));
            let start = arena.args_len();
            for (v, ty) in op.args.iter().zip(g.registry.decl(op.id).params) {
                match (*v, *ty) {
                    // The frequent kinds by value, straight into their slots.
                    (Val::F { f: o, .. }, ParamType::Triple) => {
                        let k = |i: u32| r.f(o.off + if o.n >= 3 { i } else { 0 });
                        arena.push_triple(k(0), k(1), k(2));
                    }
                    (Val::F { f: o, .. }, ParamType::Float) => arena.push_float(r.get(o, 0)),
                    (v, ty) => arena.push_arg(arg_ref(r, strings, g, v, ty)),
                }
            }
            (op.dst, arena.component_pushed(op.id, w, start))
        }
        Inst::Closure(op) => {
            let w = op.weight.map_or(Vec3::ONE, |w| r.triple(w));
            let decl = g.registry.decl(op.id);
            let mut args = std::mem::take(&mut scratch.args);
            let mut kws = std::mem::take(&mut scratch.keywords);
            args.clear();
            kws.clear();
            for (v, ty) in op.args.iter().zip(decl.params.iter()) {
                args.push(arg(r, strings, g, *v, Some(*ty)));
            }
            for (k, v) in op.keywords.iter() {
                kws.push((k.clone(), arg(r, strings, g, *v, None)));
            }
            let c = arena.component(op.id, w, &args, &kws);
            scratch.args = args;
            scratch.keywords = kws;
            (op.dst, c)
        }
        Inst::ClMul { dst, c, w } => (*dst, arena.mul(r.c(*c), r.triple(*w))),
        Inst::ClAdd { dst, a, b } => (*dst, arena.add(r.c(*a), r.c(*b))),
        other => unreachable!("{other:?} is not a closure instruction"),
    }
}

/// [`arg`] of a positional argument (of parameter type `ty`), a string by reference; built
/// directly, not through a `ClosureArg` (each move of one through memory reloads in one
/// piece what was stored in parts, a stall).
#[inline(always)]
fn arg_ref<'a, R: RegView>(
    r: &R,
    strings: &'a ShadeStrings,
    g: &'a ShaderGroup,
    v: Val,
    ty: ParamType,
) -> ArgRef<'a> {
    match (v, ty) {
        (Val::F { f: o, .. }, ParamType::Triple) => ArgRef::Triple(r.triple(o)),
        (Val::F { f: o, .. }, ParamType::Int) => ArgRef::Int(r.get(o, 0) as i32),
        (Val::F { f: o, .. }, _) => ArgRef::Float(r.get(o, 0)),
        (Val::I { off, .. }, ParamType::Float) => ArgRef::Float(r.i(off) as f32),
        (Val::I { off, .. }, ParamType::Triple) => ArgRef::Triple(Vec3::splat(r.i(off) as f32)),
        (Val::I { off, .. }, _) => ArgRef::Int(r.i(off)),
        (Val::S { off, .. }, _) => ArgRef::Str(strings.resolve_shared(&g.strings, r.s(off))),
        (Val::C { off, .. }, _) => ArgRef::Closure(r.c(off)),
    }
}

/// A closure argument from its register, converted to the parameter type `ty` (`None`: a
/// keyword, typed by the value). Inlined: returned through memory, a value is stored in
/// parts and reloaded whole, a store-forwarding stall per argument.
#[inline(always)]
fn arg<R: RegView>(
    r: &R,
    strings: &ShadeStrings,
    g: &ShaderGroup,
    v: Val,
    ty: Option<ParamType>,
) -> ClosureArg {
    match (v, ty) {
        (Val::F { f: o, .. }, Some(ParamType::Triple)) => ClosureArg::Triple(r.triple(o)),
        (Val::F { f: o, .. }, Some(ParamType::Int)) => ClosureArg::Int(r.get(o, 0) as i32),
        (Val::F { f: o, .. }, None) if o.n == 3 => ClosureArg::Triple(r.get3(o)),
        (Val::F { f: o, .. }, _) => ClosureArg::Float(r.get(o, 0)),
        (Val::I { off, .. }, Some(ParamType::Float)) => ClosureArg::Float(r.i(off) as f32),
        (Val::I { off, .. }, Some(ParamType::Triple)) => {
            ClosureArg::Triple(Vec3::splat(r.i(off) as f32))
        }
        (Val::I { off, .. }, _) => ClosureArg::Int(r.i(off)),
        (Val::S { off, .. }, _) => ClosureArg::Str(strings.resolve_arc(&g.strings, r.s(off))),
        (Val::C { off, .. }, _) => ClosureArg::Closure(r.c(off)),
    }
}
