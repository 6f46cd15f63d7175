//! The interpreter: one shade of a group on one point, from a per-thread context that keeps
//! its allocations between shades.

use std::collections::HashSet;
use std::sync::Arc;

use super::access::{D, get, getd, putd};
use super::build::{GLOBALS_LEN, ShaderGroup};
use super::globals::{MessageKind, ServicesShim, ShaderGlobals};
use super::inst::{Cmp, File, Inst};
use super::layout::{F, Regs};
use super::strings::{ShadeStrings, StrId};
use crate::closure::{ClosureArena, ClosureRef};

/// Per-thread shading state: registers, the closure arena and strings of the current shade.
/// Create one per thread and reuse it; [`execute`](Self::execute) resets what it needs.
pub struct ShadingContext {
    pub(crate) regs: Regs,
    pub(crate) arena: ClosureArena,
    pub(crate) strings: ShadeStrings,
    pub(crate) ran: Vec<bool>,
    /// Ops that already reported a run-time problem in this context (reported once each).
    pub(crate) reported: HashSet<u32>,
    /// A batch lane's messages, kept (with their once-per-op keys) for the batch to say in
    /// point order; `None`: said at once.
    pub(crate) deferred: Option<Vec<(Option<u32>, MessageKind, String)>>,
    pub(crate) scratch: Scratch,
    pub(crate) space_memo: super::exec_geom::SpaceMemo,
    group_id: usize,
}

/// The instructions of each handler, as patterns: the interpreter's loop names them all
/// (one jump table over the whole enum), and `impure` routes the same families.
macro_rules! simple_insts {
    () => {
        Inst::CmpS { .. }
            | Inst::CopyC { .. }
            | Inst::NullC { .. }
            | Inst::CheckIndex { .. }
            | Inst::GetF { .. }
            | Inst::SetF { .. }
            | Inst::Get(_)
            | Inst::Set(_)
    };
}

macro_rules! geometry_insts {
    () => {
        Inst::Dot { .. }
            | Inst::Cross { .. }
            | Inst::Length { .. }
            | Inst::Distance { .. }
            | Inst::Normalize { .. }
            | Inst::Luminance { .. }
            | Inst::Blackbody { .. }
            | Inst::MatMul { .. }
            | Inst::MatDiv { .. }
            | Inst::Determinant { .. }
            | Inst::Transpose { .. }
            | Inst::MatrixSpaces { .. }
            | Inst::GetMatrix { .. }
            | Inst::Transform { .. }
            | Inst::TransformC { .. }
            | Inst::Deriv { .. }
            | Inst::FilterWidth { .. }
            | Inst::Area { .. }
            | Inst::CalculateNormal { .. }
            | Inst::SurfaceArea { .. }
    };
}

/// Named in the loop; `impure` reaches them through its wildcard (naming them there split
/// its jump table).
macro_rules! query_insts {
    () => {
        Inst::Printf(_)
            | Inst::Concat { .. }
            | Inst::Strlen { .. }
            | Inst::StartsWith { .. }
            | Inst::Substr { .. }
            | Inst::Stoi { .. }
            | Inst::Stof { .. }
            | Inst::Getchar { .. }
            | Inst::HashI { .. }
            | Inst::HashF { .. }
            | Inst::Split { .. }
            | Inst::Spline(_)
            | Inst::TextureInfo(_)
            | Inst::RayType { .. }
            | Inst::Backfacing { .. }
            | Inst::IsConnected { .. }
            | Inst::GetAttribute(_)
            | Inst::Texture(_)
            | Inst::Environment(_)
    };
}

/// Reused buffers of the instructions that need temporary storage.
#[derive(Default)]
pub(crate) struct Scratch {
    pub args: Vec<crate::closure::ClosureArg>,
    pub keywords: Vec<(Arc<str>, crate::closure::ClosureArg)>,
    pub floats: Vec<f32>,
}

impl Default for ShadingContext {
    fn default() -> Self {
        Self::new()
    }
}

impl ShadingContext {
    pub fn new() -> Self {
        ShadingContext {
            regs: Regs::default(),
            arena: ClosureArena::new(),
            strings: ShadeStrings::default(),
            ran: Vec::new(),
            reported: HashSet::new(),
            deferred: None,
            scratch: Scratch::default(),
            space_memo: Default::default(),
            group_id: 0,
        }
    }

    /// Shades one point: resets the registers to the group's image, writes the globals, runs
    /// the layers nothing is connected from, then the entry layer (upstream layers run when
    /// their outputs are first read). Read the results with the accessors afterwards.
    pub fn execute(&mut self, g: &ShaderGroup, sg: &ShaderGlobals, svc: &dyn super::Services) {
        self.begin(g);
        self.regs.reset_from(&g.init);
        let start = g.globals.block as usize;
        let Ok(block) =
            <&mut [f32; GLOBALS_LEN]>::try_from(&mut self.regs.f[start..start + GLOBALS_LEN])
        else {
            unreachable!("the block is {GLOBALS_LEN} floats long");
        };
        write_globals(block, sg);
        let shim = ServicesShim(svc);
        for &l in &g.eager {
            self.run_layer(g, l as usize, sg, &shim);
        }
        if let Some(entry) = g.layers.len().checked_sub(1) {
            self.run_layer(g, entry, sg, &shim);
        }
    }

    /// Everything a shade of `g` resets but the registers: the closure arena (and its
    /// registry), the shade's strings, which layers ran, and the once-per-op reports when
    /// the group changed.
    pub(crate) fn begin(&mut self, g: &ShaderGroup) {
        let id = g as *const ShaderGroup as usize;
        if !Arc::ptr_eq(self.arena.registry(), &g.registry) {
            self.arena = ClosureArena::with_registry(g.registry.clone());
        }
        if id != self.group_id {
            self.reported.clear();
            self.group_id = id;
        }
        self.strings.reset(&g.strings);
        self.arena.clear();
        self.ran.clear();
        self.ran.resize(g.layers.len(), false);
    }

    pub(crate) fn run_layer(
        &mut self,
        g: &ShaderGroup,
        layer: usize,
        sg: &ShaderGlobals,
        svc: &ServicesShim<'_>,
    ) {
        if self.ran[layer] {
            return;
        }
        self.ran[layer] = true;
        self.run_from(g, layer, 0, sg, svc);
    }

    /// Runs `layer` from instruction `start` (counted from the layer's first, as jump
    /// targets are) to its end.
    pub(crate) fn run_from(
        &mut self,
        g: &ShaderGroup,
        layer: usize,
        start: usize,
        sg: &ShaderGlobals,
        svc: &ServicesShim<'_>,
    ) {
        let range = g.layers[layer].code.clone();
        // The layer's instructions; `pc` counts from its start, as jump targets do, so one
        // bounds check ends the layer and guards the fetch.
        let code = &g.code[range.start as usize..range.end as usize];
        let mut pc = start;
        while let Some(inst) = code.get(pc) {
            pc += 1;
            // One match for every instruction: the pure ones inline, then control flow, then
            // the handlers of the others. SAFETY (for the macro and the `unsafe` arms): the
            // group's builder checked every instruction with `unchecked::in_bounds` against
            // `g.init`, which `execute` copied into `self.regs`, and nothing resizes them.
            super::exec_pure::pure_match!(&mut self.regs, inst, {
                Inst::Jump(t) => pc = *t as usize,
                Inst::JumpIfZero { cond, target } => {
                    if unsafe { self.regs.i_at(*cond) } == 0 {
                        pc = *target as usize;
                    }
                }
                Inst::BranchCmpI {
                    op,
                    dst,
                    a,
                    b,
                    target,
                } => {
                    let r = &mut self.regs;
                    let v = unsafe { cmp(*op, r.i_at(*a), r.i_at(*b)) };
                    unsafe { r.set_i(*dst, v as i32) };
                    if v {
                        pc += 1;
                    } else {
                        pc = *target as usize;
                    }
                }
                Inst::BranchCmpF1 {
                    op,
                    dst,
                    a,
                    b,
                    target,
                } => {
                    let r = &mut self.regs;
                    let v = unsafe { cmp(*op, r.f_at(*a), r.f_at(*b)) };
                    unsafe { r.set_i(*dst, v as i32) };
                    if v {
                        pc += 1;
                    } else {
                        pc = *target as usize;
                    }
                }
                Inst::CopyF1s { pairs, skip } => {
                    let r = &mut self.regs;
                    for &(d, s) in pairs.iter() {
                        unsafe { r.set_f(d, r.f_at(s)) };
                    }
                    pc += *skip as usize;
                }
                Inst::CopyCs { pairs, skip } => {
                    for &(d, s) in pairs.iter() {
                        unsafe { self.regs.copy_c(d, s) };
                    }
                    pc += *skip as usize;
                }
                Inst::IBinaryJump {
                    f,
                    dst,
                    a,
                    b,
                    target,
                } => {
                    let r = &mut self.regs;
                    let v = unsafe { super::exec_pure::int_op(*f, r.i_at(*a), r.i_at(*b)) };
                    unsafe { r.set_i(*dst, v) };
                    pc = *target as usize;
                }
                Inst::Exit => return,
                Inst::UseParam { conn } => {
                    let c = &g.conns[*conn as usize];
                    self.run_layer(g, c.src_layer as usize, sg, svc);
                    self.step(g, &c.copy, sg, svc);
                }
                // The others by name, as `impure` sends them, without its wildcard.
                simple_insts!() => self.simple(g, inst, svc),
                geometry_insts!() => self.geometry(g, inst, sg, svc),
                Inst::Noise(op) => self.noise(g, op, svc),
                Inst::Closure(_) | Inst::ClMul { .. } | Inst::ClAdd { .. } => self.closure(g, inst),
                query_insts!() => self.query(g, inst, sg, svc),
            })
        }
    }

    /// Every instruction but control flow. The register-only ones, most of a shade, run
    /// here in the loop; the others go straight to their handler.
    #[inline(always)]
    pub(crate) fn step(
        &mut self,
        g: &ShaderGroup,
        inst: &Inst,
        sg: &ShaderGlobals,
        svc: &ServicesShim<'_>,
    ) {
        if !super::exec_pure::pure(&mut self.regs, inst) {
            self.impure(g, inst, sg, svc);
        }
    }

    /// The instructions that are neither pure nor control flow, each to its handler.
    #[inline(always)]
    fn impure(&mut self, g: &ShaderGroup, inst: &Inst, sg: &ShaderGlobals, svc: &ServicesShim<'_>) {
        match inst {
            simple_insts!() => self.simple(g, inst, svc),
            geometry_insts!() => self.geometry(g, inst, sg, svc),
            // The frequent ones to handlers of their own (the others' frame is large).
            Inst::Noise(op) => self.noise(g, op, svc),
            Inst::Closure(_) | Inst::ClMul { .. } | Inst::ClAdd { .. } => self.closure(g, inst),
            _ => self.query(g, inst, sg, svc),
        }
    }

    /// Comparisons of strings, closure copies and array element accesses.
    fn simple(&mut self, g: &ShaderGroup, inst: &Inst, svc: &ServicesShim<'_>) {
        let r = &mut self.regs;
        match inst {
            Inst::CmpS { op, dst, a, b } => {
                let (x, y) = (r.s[*a as usize], r.s[*b as usize]);
                let v = match op {
                    Cmp::Eq => x == y,
                    Cmp::Neq => x != y,
                    _ => {
                        let xs = self.strings.resolve(&g.strings, x);
                        let ys = self.strings.resolve(&g.strings, y);
                        cmp(*op, xs, ys)
                    }
                };
                r.i[*dst as usize] = v as i32;
            }
            Inst::CopyC { dst, src, n } => {
                let (d, s, n) = (*dst as usize, *src as usize, *n as usize);
                r.c.copy_within(s..s + n, d);
            }
            Inst::NullC { dst, n } => {
                let d = *dst as usize;
                r.c[d..d + *n as usize].fill(ClosureRef::NULL);
            }
            Inst::CheckIndex { dst, idx, len, op } => {
                let k = self.index(g, svc, *idx, *len, *op);
                self.regs.i[*dst as usize] = k as i32;
            }
            Inst::GetF {
                dst,
                src,
                comps,
                len,
                idx,
                op,
            } => {
                let k = self.index(g, svc, *idx, *len, *op);
                let r = &mut self.regs;
                for c in 0..*comps {
                    let v = getd(&r.f, src.comp(k * comps + c), 0);
                    putd(&mut r.f, *dst, c, v);
                }
            }
            Inst::SetF {
                dst,
                src,
                comps,
                len,
                idx,
                op,
            } => {
                let k = self.index(g, svc, *idx, *len, *op);
                let r = &mut self.regs;
                for c in 0..*comps {
                    let v = getd(&r.f, *src, c);
                    putd(&mut r.f, dst.comp(k * comps + c), 0, v);
                }
            }
            Inst::Get(e) | Inst::Set(e) => {
                let k = self.index(g, svc, e.idx, e.len, e.op);
                let at = k * e.comps;
                // Get reads element k of src; Set writes element k of dst.
                let (from, to) = match inst {
                    Inst::Get(_) => (e.src + at, e.dst),
                    _ => (e.src, e.dst + at),
                };
                let (from, to, n) = (from as usize, to as usize, e.comps as usize);
                match e.file {
                    File::Int => self.regs.i.copy_within(from..from + n, to),
                    File::Str => self.regs.s.copy_within(from..from + n, to),
                    File::Closure => self.regs.c.copy_within(from..from + n, to),
                }
            }
            other => unreachable!("{other:?} is not dispatched here"),
        }
    }

    /// An index read from int register `idx`, clamped into `0..len` with a report (once per
    /// op) when it is out of range, as OSL does.
    fn index(
        &mut self,
        g: &ShaderGroup,
        svc: &ServicesShim<'_>,
        idx: u32,
        len: u32,
        op: u32,
    ) -> u32 {
        let i = self.regs.i[idx as usize];
        if i >= 0 && (i as u32) < len {
            return i as u32;
        }
        if self.reported.insert(op) {
            self.say(
                svc,
                Some(op),
                MessageKind::Error,
                &range_error(g, op, i, len),
            );
        }
        if i < 0 { 0 } else { len.saturating_sub(1) }
    }

    /// Says `text` through `svc`, or keeps it when this is a batch lane (`key`: the
    /// once-per-op key it was reported under, which the batch applies across its points).
    pub(crate) fn say(
        &mut self,
        svc: &ServicesShim<'_>,
        key: Option<u32>,
        kind: MessageKind,
        text: &str,
    ) {
        match &mut self.deferred {
            Some(kept) => kept.push((key, kind, text.to_string())),
            None => svc.message(kind, text),
        }
    }

    // ---- results ----

    /// `Ci` after [`execute`](Self::execute).
    pub fn ci(&self, g: &ShaderGroup) -> ClosureRef {
        self.regs.c[g.globals.ci as usize]
    }

    /// The closure the entry layer produced: `Ci`, or — for shaders that do not write `Ci`,
    /// such as MaterialX's — its first closure output parameter.
    pub fn result_closure(&self, g: &ShaderGroup) -> ClosureRef {
        result_closure(g, |k| self.regs.c[k as usize])
    }

    pub fn arena(&self) -> &ClosureArena {
        &self.arena
    }

    /// The value of a symbol of a layer after the shade (any parameter, or any symbol by
    /// name), `None` when there is no such symbol.
    pub fn value(&self, g: &ShaderGroup, layer: usize, name: &str) -> Option<super::Value> {
        use super::layout::Class;
        let l = g.layers.get(layer)?;
        let id = l.shader.find(name)?;
        let s = l.slots[id.index()];
        let (o, n) = (s.off as usize, s.total() as usize);
        Some(match s.class {
            Class::Float => super::Value::Float(self.regs.f[o..o + n].to_vec()),
            Class::Int => super::Value::Int(self.regs.i[o..o + n].to_vec()),
            Class::Str => super::Value::Str(
                self.regs.s[o..o + n]
                    .iter()
                    .map(|id| self.strings.resolve(&g.strings, *id).to_string())
                    .collect(),
            ),
            Class::Closure => super::Value::Closure(
                self.regs.c[o..o + s.len as usize]
                    .iter()
                    .map(|c| self.arena.describe(*c, &g.registry))
                    .collect(),
            ),
            Class::None => return None,
        })
    }

    /// The partials (d/dx, d/dy) of a float symbol, when it carries them.
    pub fn derivs(
        &self,
        g: &ShaderGroup,
        layer: usize,
        name: &str,
    ) -> Option<(Vec<f32>, Vec<f32>)> {
        let l = g.layers.get(layer)?;
        let s = l.slots[l.shader.find(name)?.index()];
        if !s.derivs {
            return None;
        }
        let (o, n) = (s.off as usize, s.total() as usize);
        Some((
            self.regs.f[o + n..o + 2 * n].to_vec(),
            self.regs.f[o + 2 * n..o + 3 * n].to_vec(),
        ))
    }

    pub(crate) fn string<'a>(&'a self, g: &'a ShaderGroup, id: StrId) -> &'a str {
        self.strings.resolve(&g.strings, id)
    }

    pub(crate) fn intern(&mut self, g: &ShaderGroup, s: &str) -> StrId {
        self.strings.intern(&g.strings, s)
    }
}

/// The closure `g`'s entry layer produced, read through `c` (closure register → value):
/// `Ci`, or — for shaders that do not write `Ci`, such as MaterialX's — its first closure
/// output parameter.
pub(crate) fn result_closure(g: &ShaderGroup, c: impl Fn(u32) -> ClosureRef) -> ClosureRef {
    let ci = c(g.globals.ci);
    if !ci.is_null() {
        return ci;
    }
    // A group has layers (`ShaderGroup::build` refuses none).
    let Some(entry) = g.layers.last() else {
        return ClosureRef::NULL;
    };
    entry
        .shader
        .params()
        .find(|(_, s)| s.is_output() && s.ty.closure && !s.ty.is_array())
        .map(|(id, _)| c(entry.slots[id.index()].off))
        .unwrap_or(ClosureRef::NULL)
}

/// Writes the float globals of `sg` into their block (laid out as `global_block` says).
pub(crate) fn write_globals(b: &mut [f32; GLOBALS_LEN], sg: &ShaderGlobals) {
    use super::build::global_block as at;
    use crate::noise::Dual2;
    use glam::Vec3;
    // The whole block as one array: its offsets are constants, so the stores below need no
    // bounds checks and no branches on strides.
    let mut put3d = |at: usize, v: Dual2<Vec3>| {
        b[at..at + 3].copy_from_slice(&v.val.to_array());
        b[at + 3..at + 6].copy_from_slice(&v.dx.to_array());
        b[at + 6..at + 9].copy_from_slice(&v.dy.to_array());
    };
    let c3 = Dual2::<Vec3>::constant;
    put3d(at::P, sg.p);
    put3d(at::I, sg.i);
    put3d(at::N, c3(sg.n));
    put3d(at::NG, c3(sg.ng));
    put3d(at::DPDU, c3(sg.dpdu));
    put3d(at::DPDV, c3(sg.dpdv));
    put3d(at::PS, sg.ps);
    put3d(at::DPDTIME, c3(sg.dpdtime));
    for (at, v) in [
        (at::U, sg.u),
        (at::V, sg.v),
        (at::TIME, D::constant(sg.time)),
        (at::DTIME, D::constant(sg.dtime)),
    ] {
        b[at] = v.val;
        b[at + 1] = v.dx;
        b[at + 2] = v.dy;
    }
}

pub(crate) fn cmp<T: PartialOrd>(op: Cmp, a: T, b: T) -> bool {
    match op {
        Cmp::Eq => a == b,
        Cmp::Neq => a != b,
        Cmp::Lt => a < b,
        Cmp::Le => a <= b,
        Cmp::Gt => a > b,
        Cmp::Ge => a >= b,
    }
}

/// `dst = src` (broadcast from one value); partials copied, or cleared when `src` has none.
pub(crate) fn copy_f(f: &mut [f32], dst: F, src: F) {
    if dst.dstride == 0 {
        for k in 0..dst.n {
            f[(dst.off + k) as usize] = get(f, src, k);
        }
    } else {
        for k in 0..dst.n {
            let v = getd(f, src, k);
            putd(f, dst, k, v);
        }
    }
}

/// OSL's `osl_range_check` message for index `i` of op `op` outside `0..len`:
/// `Index [5] out of range array[0..4]: test.osl:15 (group <unnamed group>, layer 0
/// <unnamed layer>, shader test)`, naming the indexed symbol as the source does.
fn range_error(g: &ShaderGroup, op: u32, i: i32, len: u32) -> String {
    use crate::oso::Opcode;
    let o = &g.origins[op as usize];
    let layer = &g.layers[o.layer as usize];
    let ins = &layer.shader.code[o.pc as usize];
    // The indexed operand: the source of a read, the destination of a write.
    let arg = match ins.opcode {
        Opcode::Aref | Opcode::Compref | Opcode::Mxcompref => 1,
        _ => 0,
    };
    let sym = ins
        .args
        .get(arg)
        .map(|a| unmangled(&layer.shader.symbols[a.index()].name))
        .unwrap_or_default();
    let or = |s: &str, unnamed: &'static str| -> String {
        if s.is_empty() {
            unnamed.into()
        } else {
            s.into()
        }
    };
    format!(
        "Index [{i}] out of range {sym}[0..{}]: {} (group {}, layer {} {}, shader {})",
        len.saturating_sub(1),
        ins.source,
        or(g.name(), "<unnamed group>"),
        o.layer,
        or(&layer.name, "<unnamed layer>"),
        layer.shader.name
    )
}

/// A symbol's name without oslc's scope prefix (`___325_i` → `i`), as OSL's
/// `Symbol::unmangled`.
fn unmangled(name: &str) -> &str {
    match name.strip_prefix("___") {
        Some(rest) => {
            let rest = rest.trim_start_matches(|c: char| c.is_ascii_digit());
            rest.strip_prefix('_').unwrap_or(rest)
        }
        None => name,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::closure::ClosureRegistry;
    use crate::vm::{NoServices, ParamValue, Value};

    /// Runs of copies fused into one instruction shade as the copies one by one, in a
    /// network (checker's st and uvw copies, fbm's loop set-up, the material's closure
    /// assignments).
    #[test]
    fn fused_copies_run_as_the_copies_they_replace() {
        use crate::vm::{ConnectionSpec, LayerSpec};
        let lib = |n: &str| crate::library::get(n).expect("a library shader");
        let layers = [
            LayerSpec {
                name: "noise".into(),
                shader: lib("fbm"),
                values: vec![("scale".into(), ParamValue::Float(vec![6.0]))],
            },
            LayerSpec {
                name: "check".into(),
                shader: lib("checker"),
                values: vec![("scale".into(), ParamValue::Float(vec![16.0]))],
            },
            LayerSpec {
                name: "material".into(),
                shader: lib("standardsurface"),
                values: vec![],
            },
        ];
        let conn = |sl: &str, sp: &str, dp: &str| ConnectionSpec {
            src_layer: sl.into(),
            src_param: sp.into(),
            dst_layer: "material".into(),
            dst_param: dp.into(),
        };
        let conns = [
            conn("noise", "Fout", "specular_roughness"),
            conn("check", "Cout", "base_color"),
        ];
        for pruned in [false, true] {
            let build = if pruned {
                ShaderGroup::build_pruned
            } else {
                ShaderGroup::build
            };
            let fused = build(&layers, &conns, ClosureRegistry::standard()).expect("builds");
            // Unfused: each run keeps only its first instruction's copies and skips
            // nothing, so the copies after it run from their own slots.
            let mut plain = fused.clone();
            let mut runs = 0;
            let width = |i: &Inst| match i {
                Inst::CopyF3 { .. } => 3,
                _ => 1,
            };
            for k in 0..plain.code.len() {
                let (pairs, skip) = match &plain.code[k] {
                    Inst::CopyF1s { pairs, skip } | Inst::CopyCs { pairs, skip } => {
                        (pairs.clone(), *skip as usize)
                    }
                    _ => continue,
                };
                let rest: usize = plain.code[k + 1..=k + skip].iter().map(width).sum();
                let first: Box<[(u32, u32)]> = pairs[..pairs.len() - rest].into();
                plain.code[k] = match plain.code[k] {
                    Inst::CopyF1s { .. } => Inst::CopyF1s {
                        pairs: first,
                        skip: 0,
                    },
                    _ => Inst::CopyCs {
                        pairs: first,
                        skip: 0,
                    },
                };
                runs += 1;
            }
            assert!(runs >= 3, "{runs} runs");
            // transmission_lobe's `if (alpha > 0)` has both arms pruned (transmission is 0):
            // its condition is not computed either, so no compare is left unfused.
            if pruned {
                assert!(
                    !fused.code.iter().any(|i| matches!(i, Inst::CmpF1 { .. })),
                    "{:?}",
                    fused.code
                );
            }
            let mut ctx = ShadingContext::new();
            let mut diffuse = 0;
            for k in 0..40 {
                let t = k as f32 * 0.173;
                let sg = ShaderGlobals {
                    p: crate::noise::Dual2::<glam::Vec3>::constant(glam::Vec3::new(
                        t.sin(),
                        t.cos(),
                        0.3 * t,
                    )),
                    // Seen obliquely, so the base colour (the checker) weights a lobe.
                    i: crate::noise::Dual2::<glam::Vec3>::constant(
                        glam::Vec3::new(0.3, 0.2, -1.0).normalize(),
                    ),
                    u: crate::noise::Dual2::<f32>::constant(t.fract()),
                    v: crate::noise::Dual2::<f32>::constant((0.37 * t).fract()),
                    ..ShaderGlobals::default()
                };
                // Lobes by Debug: floats printed to round trip, so equal text is equal bits.
                let mut out = |g: &ShaderGroup| {
                    ctx.execute(g, &sg, &NoServices);
                    let flat = ctx.arena().flatten(ctx.result_closure(g), g.registry());
                    format!("{:?}", flat.lobes)
                };
                let lobes = out(&fused);
                // On the checker's color1 cells the base colour weights a diffuse lobe.
                diffuse += lobes.contains("Diffuse") as u32;
                assert_eq!(lobes, out(&plain), "point {k}");
            }
            assert!(diffuse > 5, "{diffuse} points with a diffuse lobe");
        }
    }

    /// A group whose compares and branches run fused shades as the same code with the
    /// compare and the `JumpIfZero` run one after the other.
    #[test]
    fn fused_branches_run_as_the_pairs_they_replace() {
        for octaves in [0, 1, 3, 5] {
            let fused = ShaderGroup::single(
                crate::library::get("fbm").expect("a library shader"),
                vec![("octaves".into(), ParamValue::Int(vec![octaves]))],
                ClosureRegistry::standard(),
            )
            .expect("fbm builds");
            let mut plain = fused.clone();
            let mut n = 0;
            for inst in &mut plain.code {
                *inst = match *inst {
                    Inst::BranchCmpI { op, dst, a, b, .. } => Inst::CmpI { op, dst, a, b },
                    Inst::BranchCmpF1 { op, dst, a, b, .. } => Inst::CmpF1 { op, dst, a, b },
                    Inst::IBinaryJump { f, dst, a, b, .. } => Inst::IBinary { f, dst, a, b },
                    _ => continue,
                };
                n += 1;
            }
            assert!(
                n >= 3,
                "the loop's step and jump, its and the if's conditions are fused"
            );
            let mut ctx = ShadingContext::new();
            for k in 0..50 {
                let sg = ShaderGlobals {
                    p: crate::noise::Dual2::<glam::Vec3>::constant(glam::Vec3::new(
                        k as f32 * 0.37 - 3.0,
                        k as f32 * 0.11,
                        -(k as f32) * 0.05,
                    )),
                    ..ShaderGlobals::default()
                };
                let mut out = |g: &ShaderGroup| {
                    ctx.execute(g, &sg, &NoServices);
                    let bits = |v: Option<Value>| match v {
                        Some(Value::Float(f)) => f.iter().map(|x| x.to_bits()).collect(),
                        other => panic!("{other:?}"),
                    };
                    let b: Vec<u32> = bits(ctx.value(g, 0, "Fout"));
                    (b, bits(ctx.value(g, 0, "Cout")))
                };
                assert_eq!(out(&fused), out(&plain), "octaves {octaves}, point {k}");
            }
        }
    }
}
