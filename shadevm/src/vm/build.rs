//! Building a shader group: layers (a `.oso` master plus instance values), connections
//! between their parameters, one register image and one instruction vector for all of it.
//!
//! Parameter values resolve as OSL does: a connection, else the instance value, else the
//! geometry's primitive variable of that name for `lockgeom=0` parameters, else the
//! parameter's init code (`%initexpr`), else its literal default.

use std::collections::HashMap;
use std::fmt;
use std::ops::Range;
use std::sync::Arc;

use super::inst::Inst;
use super::layout::{Class, F, Regs, Slot};
use super::lower::{Lowerer, OpOrigin};
use super::prune::Folded;
use super::strings::StringTable;
use crate::closure::ClosureRegistry;
use crate::oso::{BaseType, OsoFile, SymKind, Symbol, Values};

#[derive(Clone, Debug, PartialEq)]
pub struct GroupError {
    pub message: String,
}

impl GroupError {
    pub fn new(message: impl Into<String>) -> Self {
        GroupError {
            message: message.into(),
        }
    }
}

impl fmt::Display for GroupError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for GroupError {}

/// An instance value for a parameter, flat (a color is 3 floats).
#[derive(Clone, Debug, PartialEq)]
pub enum ParamValue {
    Int(Vec<i32>),
    Float(Vec<f32>),
    Str(Vec<String>),
}

/// One layer of a group.
#[derive(Clone, Debug)]
pub struct LayerSpec {
    pub name: String,
    pub shader: Arc<OsoFile>,
    pub values: Vec<(String, ParamValue)>,
}

/// `src_layer.src_param → dst_layer.dst_param`. A parameter may name a struct field
/// (`tex.s`), an array element or a triple component (`Cout[1]`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ConnectionSpec {
    pub src_layer: String,
    pub src_param: String,
    pub dst_layer: String,
    pub dst_param: String,
}

/// A built layer.
#[derive(Clone, Debug)]
pub struct Layer {
    pub name: String,
    pub shader: Arc<OsoFile>,
    pub(crate) slots: Vec<Slot>,
    pub(crate) code: Range<u32>,
}

impl Layer {
    /// Instructions of this layer after pruning and folding.
    pub fn instruction_count(&self) -> usize {
        self.code.len()
    }
}

/// A connection as the VM runs it: run `src_layer`, then `copy`.
#[derive(Clone, Debug)]
pub(crate) struct Conn {
    pub src_layer: u32,
    pub copy: Inst,
}

/// The shared shader globals of a group: every layer's `global` symbols alias these.
#[derive(Clone, Debug)]
pub(crate) struct GlobalSlots {
    pub p: F,
    pub i: F,
    pub n: F,
    pub ng: F,
    pub u: F,
    pub v: F,
    pub dpdu: F,
    pub dpdv: F,
    pub ps: F,
    pub time: F,
    pub dtime: F,
    pub dpdtime: F,
    pub ci: u32,
    /// Where the float globals start: [`GLOBALS_LEN`] floats laid out as `global_block`
    /// says, so a shade writes them at constant offsets.
    pub block: u32,
}

/// The float globals' block: each global's value, then its d/dx and d/dy blocks, in this
/// order; the offsets [`alloc_globals`] builds the slots from and `write_globals` writes at.
pub(crate) mod global_block {
    pub const P: usize = 0;
    pub const I: usize = 9;
    pub const N: usize = 18;
    pub const NG: usize = 27;
    pub const U: usize = 36;
    pub const V: usize = 39;
    pub const DPDU: usize = 42;
    pub const DPDV: usize = 51;
    pub const PS: usize = 60;
    pub const TIME: usize = 69;
    pub const DTIME: usize = 72;
    pub const DPDTIME: usize = 75;
}

/// Floats in the globals' block.
pub(crate) const GLOBALS_LEN: usize = 84;

/// A compiled shader network, immutable and shared by every thread that shades with it.
#[derive(Clone, Debug)]
pub struct ShaderGroup {
    pub(crate) layers: Vec<Layer>,
    pub(crate) conns: Vec<Conn>,
    pub(crate) code: Vec<Inst>,
    pub(crate) init: Regs,
    pub(crate) strings: StringTable,
    pub(crate) globals: GlobalSlots,
    pub(crate) origins: Vec<OpOrigin>,
    /// Layers run before the entry layer whatever is read: those nothing is connected from.
    pub(crate) eager: Vec<u32>,
    pub(crate) registry: Arc<ClosureRegistry>,
    /// The ids of the built-in space names among `strings`.
    pub(crate) spaces: super::exec_geom::SpaceIds,
    warnings: Vec<String>,
    /// How a batch runs the group, made on first use (`None`: one point at a time).
    pub(crate) batch: std::sync::OnceLock<Option<super::batch::Plan>>,
    /// The group's name in run-time messages (OSL's `ShaderGroupBegin` name); empty
    /// when unnamed.
    name: String,
}

impl ShaderGroup {
    /// Builds a group. The last layer is the entry; connections must go from a layer to a
    /// later one.
    pub fn build(
        layers: &[LayerSpec],
        connections: &[ConnectionSpec],
        registry: Arc<ClosureRegistry>,
    ) -> Result<ShaderGroup, GroupError> {
        Builder::new(layers, connections, registry)?.build(false)
    }

    /// [`build`](Self::build) for a renderer: a layer that feeds others computes only what
    /// its connected outputs need (its other outputs are left at their defaults, so they
    /// must not be read back), the entry layer only its output parameters and the globals
    /// it writes (`Ci`): its locals must not be read back either. Layers nothing is
    /// connected from run in full.
    pub fn build_pruned(
        layers: &[LayerSpec],
        connections: &[ConnectionSpec],
        registry: Arc<ClosureRegistry>,
    ) -> Result<ShaderGroup, GroupError> {
        Builder::new(layers, connections, registry)?.build(true)
    }

    /// A single-layer group.
    pub fn single(
        shader: Arc<OsoFile>,
        values: Vec<(String, ParamValue)>,
        registry: Arc<ClosureRegistry>,
    ) -> Result<ShaderGroup, GroupError> {
        let name = shader.name.clone();
        Self::build(
            &[LayerSpec {
                name,
                shader,
                values,
            }],
            &[],
            registry,
        )
    }

    pub fn layers(&self) -> &[Layer] {
        &self.layers
    }

    pub fn layer_index(&self, name: &str) -> Option<usize> {
        self.layers.iter().position(|l| l.name == name)
    }

    /// The name run-time messages give the group (`<unnamed group>` when empty).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Names the group, as OSL's `ShaderGroupBegin(name)`.
    pub fn set_name(&mut self, name: impl Into<String>) {
        self.name = name.into();
    }

    /// Load-time warnings (unknown closures, ignored options, unknown parameters), each once.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    pub fn registry(&self) -> &Arc<ClosureRegistry> {
        &self.registry
    }

    /// Instructions in the whole group (a size measure for tests and benchmarks).
    pub fn instruction_count(&self) -> usize {
        self.code.len()
    }
}

struct Builder<'a> {
    specs: &'a [LayerSpec],
    conns: Vec<(u32, String, u32, String)>,
    registry: Arc<ClosureRegistry>,
}

/// `name`, `name[3]` → ("name", Some(3)).
fn split_index(param: &str) -> (&str, Option<u32>) {
    if let Some(open) = param.rfind('[')
        && param.ends_with(']')
        && let Ok(i) = param[open + 1..param.len() - 1].parse::<u32>()
    {
        return (&param[..open], Some(i));
    }
    (param, None)
}

/// A connection, or — between two struct parameters — one per field, as OSL's
/// `ConnectShaders` does when the structs are equivalent (the same field types in order,
/// whatever their names; nested structs field by field; arrays of the same length).
fn expand_struct(
    specs: &[LayerSpec],
    (s, sp): (u32, &str),
    (d, dp): (u32, &str),
    out: &mut Vec<(u32, String, u32, String)>,
) -> Result<(), GroupError> {
    let find = |l: u32, name: &str| {
        let f = &specs[l as usize].shader;
        f.find(name).map(|id| f.symbol(id))
    };
    let (Some(src), Some(dst)) = (find(s, sp), find(d, dp)) else {
        out.push((s, sp.to_string(), d, dp.to_string()));
        return Ok(());
    };
    let is_struct = |sym: &Symbol| sym.ty.base == BaseType::Struct && !sym.ty.closure;
    if !is_struct(src) && !is_struct(dst) {
        out.push((s, sp.to_string(), d, dp.to_string()));
        return Ok(());
    }
    let mismatch = || {
        GroupError::new(format!(
            "cannot connect {}.{sp} to {}.{dp}: the struct types do not match",
            specs[s as usize].name, specs[d as usize].name
        ))
    };
    let (Some(sl), Some(dl)) = (&src.layout, &dst.layout) else {
        return Err(mismatch());
    };
    if !is_struct(src)
        || !is_struct(dst)
        || sl.fields.len() != dl.fields.len()
        || src.ty.arraylen != dst.ty.arraylen
    {
        return Err(mismatch());
    }
    for (sf, df) in sl.fields.iter().zip(&dl.fields) {
        let (sname, dname) = (format!("{sp}.{sf}"), format!("{dp}.{df}"));
        let (Some(a), Some(b)) = (find(s, &sname), find(d, &dname)) else {
            return Err(mismatch());
        };
        if !is_struct(a) && !is_struct(b) && !equivalent(&a.ty, &b.ty) {
            return Err(mismatch());
        }
        expand_struct(specs, (s, &sname), (d, &dname), out)?;
    }
    Ok(())
}

/// OIIO's `equivalent` of two simple types: the same base kind (all triples alike), the
/// same array length; closures only with closures.
fn equivalent(a: &crate::oso::TypeDesc, b: &crate::oso::TypeDesc) -> bool {
    let kind = |t: &crate::oso::TypeDesc| match t.base {
        BaseType::Int => (0, 1),
        BaseType::String => (2, 1),
        BaseType::Struct => (3, 0),
        b => (1, b.components()),
    };
    a.closure == b.closure && (a.closure || kind(a) == kind(b)) && a.arraylen == b.arraylen
}

fn class_of(sym: &Symbol) -> Class {
    if sym.ty.closure {
        Class::Closure
    } else {
        match sym.ty.base {
            BaseType::Int => Class::Int,
            BaseType::String => Class::Str,
            BaseType::Struct => Class::None,
            _ => Class::Float,
        }
    }
}

fn is_interpolated(sym: &Symbol) -> bool {
    sym.meta("lockgeom").and_then(|m| m.int()) == Some(0)
        || sym.meta("interpolated").and_then(|m| m.int()) == Some(1)
}

impl<'a> Builder<'a> {
    fn new(
        specs: &'a [LayerSpec],
        connections: &[ConnectionSpec],
        registry: Arc<ClosureRegistry>,
    ) -> Result<Self, GroupError> {
        if specs.is_empty() {
            return Err(GroupError::new("a shader group needs at least one layer"));
        }
        let index = |name: &str| -> Result<u32, GroupError> {
            specs
                .iter()
                .position(|l| l.name == name)
                .map(|i| i as u32)
                .ok_or_else(|| GroupError::new(format!("no layer named \"{name}\"")))
        };
        let mut conns = Vec::new();
        for c in connections {
            let (s, d) = (index(&c.src_layer)?, index(&c.dst_layer)?);
            if s >= d {
                return Err(GroupError::new(format!(
                    "connection {}.{} -> {}.{}: a layer can only feed a later layer",
                    c.src_layer, c.src_param, c.dst_layer, c.dst_param
                )));
            }
            expand_struct(specs, (s, &c.src_param), (d, &c.dst_param), &mut conns)?;
        }
        Ok(Builder {
            specs,
            conns,
            registry,
        })
    }

    fn param<'s>(
        &self,
        layer: u32,
        param: &'s str,
    ) -> Result<(&'a Symbol, usize, Option<u32>), GroupError> {
        let spec = &self.specs[layer as usize];
        let (name, index) = match spec.shader.find(param) {
            Some(_) => (param, None),
            None => split_index(param),
        };
        let id = spec.shader.find(name).ok_or_else(|| {
            GroupError::new(format!(
                "layer \"{}\" (shader {}) has no parameter \"{name}\"",
                spec.name, spec.shader.name
            ))
        })?;
        let sym = spec.shader.symbol(id);
        if !sym.is_param() {
            return Err(GroupError::new(format!(
                "\"{name}\" of layer \"{}\" is not a parameter",
                spec.name
            )));
        }
        Ok((sym, id.index(), index))
    }

    /// Lowers layer `l` into `out`, only the ops `live` marks when given; returns what it
    /// decided at build time.
    fn lower_layer(
        &self,
        l: usize,
        slots: &[Slot],
        connected: &HashMap<u32, Vec<u32>>,
        state: &HashMap<u32, i32>,
        live: Option<Vec<bool>>,
        out: &mut LayerOut<'_>,
    ) -> Result<Folded, GroupError> {
        let spec = &self.specs[l];
        let file = &*spec.shader;
        let mut low = Lowerer::new(
            file,
            l as u32,
            &spec.name,
            slots,
            out.regs,
            out.strings,
            out.code,
            out.origins,
            connected,
            state,
            &self.registry,
            out.warnings,
        );
        low.live = live;
        low.fixed_params = file
            .params()
            .filter(|(id, sym)| {
                let has_value = spec.values.iter().any(|(k, _)| *k == sym.name);
                !connected.contains_key(&id.0)
                    && (has_value || (file.flow.init(*id).is_none() && !is_interpolated(sym)))
            })
            .map(|(id, _)| id.0)
            .collect();
        for (id, sym) in file.params() {
            let has_value = spec.values.iter().any(|(k, _)| *k == sym.name);
            if has_value || connected.contains_key(&id.0) || sym.ty.is_struct() {
                continue;
            }
            let section = file.flow.init(id);
            if !is_interpolated(sym) {
                if let Some(s) = section {
                    low.section(&s.body)?;
                }
                continue;
            }
            // A primitive variable of the parameter's name wins over its default.
            let found = low.tmp_i(1);
            let name = low.const_s(&sym.name);
            let slot = slots[id.index()];
            low.emit(Inst::GetAttribute(Box::new(super::inst::GetAttr {
                result: found,
                object: None,
                name,
                index: None,
                dst: slot_val(slot),
            })));
            if let Some(s) = section {
                let missing = low.tmp_i(1);
                let zero = low.const_i(0);
                low.emit(Inst::CmpI {
                    op: super::inst::Cmp::Eq,
                    dst: missing,
                    a: found,
                    b: zero,
                });
                low.section_guarded(missing, &s.body)?;
            }
        }
        if let Some(main) = file.flow.main() {
            low.section(&main.body)?;
        }
        Ok(low.finish())
    }

    fn build(self, prune: bool) -> Result<ShaderGroup, GroupError> {
        let n = self.specs.len();
        let mut regs = Regs::default();
        let mut strings = StringTable::default();
        let mut warnings = Vec::new();
        let globals = alloc_globals(&mut regs);

        // Resolve connection endpoints and decide which layers need derivatives throughout.
        let mut ends = Vec::new();
        for (s, sp, d, dp) in &self.conns {
            let src = self.param(*s, sp)?;
            let dst = self.param(*d, dp)?;
            if !src.0.is_output() {
                warnings.push(format!(
                    "connection from \"{}.{sp}\", which is not an output parameter",
                    self.specs[*s as usize].name
                ));
            }
            ends.push((src, dst));
        }
        let mut all_derivs = vec![false; n];
        for l in (0..n).rev() {
            let wants = self
                .conns
                .iter()
                .zip(&ends)
                .any(|((s, _, d, _), (_, dst))| {
                    *s as usize == l && (dst.0.derivs || all_derivs[*d as usize])
                });
            all_derivs[l] = wants;
        }

        // Storage for every layer.
        let mut layers = Vec::with_capacity(n);
        for (l, spec) in self.specs.iter().enumerate() {
            let mut slots = Vec::with_capacity(spec.shader.symbols.len());
            let values: HashMap<&str, &ParamValue> =
                spec.values.iter().map(|(k, v)| (k.as_str(), v)).collect();
            for (name, _) in &spec.values {
                match spec.shader.find(name) {
                    Some(id) if spec.shader.symbol(id).is_param() => {}
                    _ => warnings.push(format!(
                        "layer \"{}\" (shader {}) has no parameter \"{name}\": value ignored",
                        spec.name, spec.shader.name
                    )),
                }
            }
            for sym in &spec.shader.symbols {
                if sym.kind == SymKind::Global {
                    slots.push(global_slot(
                        &globals,
                        &mut regs,
                        sym,
                        &mut warnings,
                        &spec.name,
                    ));
                    continue;
                }
                let class = class_of(sym);
                let inst = if sym.is_param() {
                    values.get(sym.name.as_str()).copied()
                } else {
                    None
                };
                let comps = sym.ty.base.components().max(1);
                let len = match (sym.ty.is_unsized_array(), inst) {
                    (true, Some(v)) => (param_len(v) / comps).max(1),
                    _ => sym.array_len().max(if sym.ty.is_array() { 0 } else { 1 }),
                } as u32;
                let derivs = class == Class::Float && (sym.derivs || all_derivs[l]);
                let slot = regs.alloc(class, sym.ty.base, len, sym.ty.is_array(), derivs);
                let init = inst
                    .map(|v| v.as_values())
                    .unwrap_or_else(|| sym.values.clone());
                if let Some(v) = inst {
                    check_value(spec, sym, v, &slot)?;
                }
                write_values(&mut regs, &mut strings, &slot, &init);
                slots.push(slot);
            }
            layers.push(Layer {
                name: spec.name.clone(),
                shader: spec.shader.clone(),
                slots,
                code: 0..0,
            });
        }

        // Connections become copies run after the source layer.
        let mut conns = Vec::new();
        let mut connected: Vec<HashMap<u32, Vec<u32>>> = vec![HashMap::new(); n];
        let mut state: Vec<HashMap<u32, i32>> = vec![HashMap::new(); n];
        for ((s, sp, d, dp), ((_, si, sidx), (_, di, didx))) in self.conns.iter().zip(&ends) {
            let src = narrow(layers[*s as usize].slots[*si], *sidx, sp)?;
            let dst = narrow(layers[*d as usize].slots[*di], *didx, dp)?;
            let copy = copy_inst(src, dst).ok_or_else(|| {
                GroupError::new(format!(
                    "cannot connect {}.{sp} to {}.{dp}: the types do not match",
                    self.specs[*s as usize].name, self.specs[*d as usize].name
                ))
            })?;
            connected[*d as usize]
                .entry(*di as u32)
                .or_default()
                .push(conns.len() as u32);
            *state[*d as usize].entry(*di as u32).or_default() |= 1;
            *state[*s as usize].entry(*si as u32).or_default() |= 2;
            conns.push(Conn {
                src_layer: *s,
                copy,
            });
        }

        // Code.
        let mut code = Vec::new();
        let mut origins = Vec::new();
        for (l, spec) in self.specs.iter().enumerate() {
            let file = &*spec.shader;
            file.check_supported()
                .map_err(|e| GroupError::new(format!("layer \"{}\": {e}", spec.name)))?;
            let start = code.len() as u32;
            let slots = layers[l].slots.clone();
            let mut out = LayerOut {
                regs: &mut regs,
                strings: &mut strings,
                code: &mut code,
                origins: &mut origins,
                warnings: &mut warnings,
            };
            // What a pruned layer must compute: its connected outputs when it feeds others,
            // every output of the entry layer. Layers nothing is connected from run in full.
            let needed: Vec<u32> = if l + 1 < n {
                self.conns
                    .iter()
                    .zip(&ends)
                    .filter(|((s, ..), _)| *s as usize == l)
                    .map(|(_, ((_, si, _), _))| *si as u32)
                    .collect()
            } else {
                file.params()
                    .filter(|(_, sym)| sym.is_output())
                    .map(|(id, _)| id.0)
                    .collect()
            };
            if prune && (l + 1 == n || !needed.is_empty()) {
                // Build-time knowledge (a zero weight) can leave more ops dead than the
                // code shows, so lower once, and again without them when it did.
                let live = super::prune::live_ops(file, &needed, None);
                let mark = out.mark();
                let built = self.lower_layer(
                    l,
                    &slots,
                    &connected[l],
                    &state[l],
                    Some(live.clone()),
                    &mut out,
                )?;
                let fewer = super::prune::live_ops(file, &needed, Some(&built));
                if fewer != live {
                    out.reset(mark);
                    self.lower_layer(l, &slots, &connected[l], &state[l], Some(fewer), &mut out)?;
                }
            } else {
                self.lower_layer(l, &slots, &connected[l], &state[l], None, &mut out)?;
            }
            layers[l].code = start..code.len() as u32;
        }

        for inst in code.iter_mut().chain(conns.iter_mut().map(|c| &mut c.copy)) {
            *inst = inst.clone().specialised();
        }
        for l in &layers {
            let layer = &mut code[l.code.start as usize..l.code.end as usize];
            super::inst::fuse_branches(layer);
            super::inst::fuse_copies(layer);
            super::inst::relative_jumps(layer, l.code.start);
        }
        // The interpreter accesses the frequent instructions' registers unchecked.
        let all = code.iter().chain(conns.iter().map(|c| &c.copy));
        if let Some(bad) = all
            .into_iter()
            .find(|i| !super::unchecked::in_bounds(i, &regs))
        {
            return Err(GroupError::new(format!(
                "internal error: {bad:?} addresses registers past the group's {} floats, {} ints and {} closures",
                regs.f.len(),
                regs.i.len(),
                regs.c.len()
            )));
        }
        let eager = (0..n as u32 - 1)
            .filter(|l| !conns.iter().any(|c| c.src_layer == *l))
            .collect();
        let mut seen = std::collections::HashSet::new();
        warnings.retain(|w| seen.insert(w.clone()));
        Ok(ShaderGroup {
            layers,
            conns,
            code,
            init: regs,
            spaces: super::exec_geom::SpaceIds::find(&strings),
            strings,
            globals,
            origins,
            eager,
            registry: self.registry,
            warnings,
            batch: Default::default(),
            name: String::new(),
        })
    }
}

/// Where lowering writes, shared by the layers of a group.
struct LayerOut<'a> {
    regs: &'a mut Regs,
    strings: &'a mut StringTable,
    code: &'a mut Vec<Inst>,
    origins: &'a mut Vec<OpOrigin>,
    warnings: &'a mut Vec<String>,
}

/// A [`LayerOut`] as it was before a layer's lowering.
struct Mark {
    regs: Regs,
    strings: StringTable,
    code: usize,
    origins: usize,
    warnings: usize,
}

impl LayerOut<'_> {
    fn mark(&self) -> Mark {
        Mark {
            regs: self.regs.clone(),
            strings: self.strings.clone(),
            code: self.code.len(),
            origins: self.origins.len(),
            warnings: self.warnings.len(),
        }
    }

    /// Undoes everything written since `m`.
    fn reset(&mut self, m: Mark) {
        *self.regs = m.regs;
        *self.strings = m.strings;
        self.code.truncate(m.code);
        self.origins.truncate(m.origins);
        self.warnings.truncate(m.warnings);
    }
}

impl ParamValue {
    fn as_values(&self) -> Values {
        match self {
            ParamValue::Int(v) => Values::Int(v.clone()),
            ParamValue::Float(v) => Values::Float(v.clone()),
            ParamValue::Str(v) => Values::String(v.clone()),
        }
    }
}

fn param_len(v: &ParamValue) -> usize {
    match v {
        ParamValue::Int(v) => v.len(),
        ParamValue::Float(v) => v.len(),
        ParamValue::Str(v) => v.len(),
    }
}

fn check_value(
    spec: &LayerSpec,
    sym: &Symbol,
    v: &ParamValue,
    slot: &Slot,
) -> Result<(), GroupError> {
    let fits = matches!(
        (slot.class, v),
        (Class::Float, ParamValue::Float(_) | ParamValue::Int(_))
            | (Class::Int, ParamValue::Int(_))
            | (Class::Str, ParamValue::Str(_))
    );
    let n = param_len(v) as u32;
    if !fits || !(n == slot.total() || (n == 1 && slot.comps > 1 && !slot.array)) {
        return Err(GroupError::new(format!(
            "layer \"{}\": parameter \"{}\" is {} but was given {n} {} value(s)",
            spec.name,
            sym.name,
            sym.ty,
            match v {
                ParamValue::Int(_) => "int",
                ParamValue::Float(_) => "float",
                ParamValue::Str(_) => "string",
            }
        )));
    }
    Ok(())
}

/// Writes defaults or instance values into a slot: a single float fills a triple, or a
/// matrix's diagonal.
fn write_values(regs: &mut Regs, strings: &mut StringTable, slot: &Slot, values: &Values) {
    let total = slot.total() as usize;
    let off = slot.off as usize;
    match (slot.class, values) {
        (Class::Float, Values::Float(_) | Values::Int(_)) => {
            let v: Vec<f32> = match values {
                Values::Float(v) => v.clone(),
                Values::Int(v) => v.iter().map(|&i| i as f32).collect(),
                _ => unreachable!(),
            };
            let dst = &mut regs.f[off..off + total];
            if v.len() == 1 && slot.comps == 16 && !slot.array {
                for k in 0..4 {
                    dst[k * 5] = v[0];
                }
            } else if v.len() == 1 {
                dst.fill(v[0]);
            } else {
                for (d, s) in dst.iter_mut().zip(&v) {
                    *d = *s;
                }
            }
        }
        (Class::Int, Values::Int(v)) => {
            for (d, s) in regs.i[off..off + total].iter_mut().zip(v) {
                *d = *s;
            }
        }
        (Class::Int, Values::Float(v)) => {
            for (d, s) in regs.i[off..off + total].iter_mut().zip(v) {
                *d = *s as i32;
            }
        }
        (Class::Str, Values::String(v)) => {
            for (d, s) in regs.s[off..off + total].iter_mut().zip(v) {
                *d = strings.intern(s);
            }
        }
        _ => {}
    }
}

fn alloc_globals(regs: &mut Regs) -> GlobalSlots {
    use global_block as at;
    let block = regs.f.len();
    regs.f.resize(block + GLOBALS_LEN, 0.0);
    // A global of `n` values with its partials, as `Regs::alloc` would place it.
    let f = |off: usize, n: u32| F {
        off: (block + off) as u32,
        n,
        dstride: n,
    };
    let ci = regs
        .alloc(Class::Closure, BaseType::Color, 1, false, false)
        .off;
    GlobalSlots {
        p: f(at::P, 3),
        i: f(at::I, 3),
        n: f(at::N, 3),
        ng: f(at::NG, 3),
        u: f(at::U, 1),
        v: f(at::V, 1),
        dpdu: f(at::DPDU, 3),
        dpdv: f(at::DPDV, 3),
        ps: f(at::PS, 3),
        time: f(at::TIME, 1),
        dtime: f(at::DTIME, 1),
        dpdtime: f(at::DPDTIME, 3),
        ci,
        block: block as u32,
    }
}

fn global_slot(
    g: &GlobalSlots,
    regs: &mut Regs,
    sym: &Symbol,
    warnings: &mut Vec<String>,
    layer: &str,
) -> Slot {
    let f = match sym.name.as_str() {
        "P" => Some(g.p),
        "I" => Some(g.i),
        "N" => Some(g.n),
        "Ng" => Some(g.ng),
        "u" => Some(g.u),
        "v" => Some(g.v),
        "dPdu" => Some(g.dpdu),
        "dPdv" => Some(g.dpdv),
        "Ps" => Some(g.ps),
        "time" => Some(g.time),
        "dtime" => Some(g.dtime),
        "dPdtime" => Some(g.dpdtime),
        _ => None,
    };
    match (f, sym.name.as_str()) {
        (Some(f), _) => Slot {
            class: Class::Float,
            base: sym.ty.base,
            off: f.off,
            comps: f.n,
            len: 1,
            array: false,
            derivs: true,
        },
        (None, "Ci") => Slot {
            class: Class::Closure,
            base: BaseType::Color,
            off: g.ci,
            comps: 1,
            len: 1,
            array: false,
            derivs: false,
        },
        _ => {
            warnings.push(format!(
                "layer \"{layer}\": unknown global \"{}\" reads as zero",
                sym.name
            ));
            regs.alloc(Class::Float, sym.ty.base, 1, false, false)
        }
    }
}

fn slot_val(s: Slot) -> super::inst::Val {
    use super::inst::Val;
    match s.class {
        Class::Float => Val::F {
            f: s.f(),
            base: s.base,
        },
        Class::Int => Val::I {
            off: s.off,
            n: s.total(),
        },
        Class::Str => Val::S {
            off: s.off,
            n: s.total(),
        },
        Class::Closure => Val::C {
            off: s.off,
            n: s.len,
        },
        Class::None => Val::I { off: 0, n: 0 },
    }
}

/// The part of a slot a connection names: one array element or one component. The float
/// operand of a narrowed part keeps the derivative blocks of the whole symbol (its partials
/// sit `total` floats after each value), so derivatives flow through `Cout[1]` connections.
fn narrow(s: Slot, index: Option<u32>, name: &str) -> Result<(Slot, F), GroupError> {
    let Some(i) = index else {
        return Ok((s, s.f()));
    };
    let (comps, count) = if s.array {
        (s.comps, s.len)
    } else {
        (1, s.comps)
    };
    if i >= count {
        return Err(GroupError::new(format!(
            "\"{name}\": index {i} is out of range"
        )));
    }
    if s.class == Class::Closure {
        let part = Slot {
            off: s.off + i,
            len: 1,
            array: false,
            ..s
        };
        return Ok((part, part.f()));
    }
    let part = Slot {
        off: s.off + i * comps,
        comps,
        len: 1,
        array: false,
        base: if comps == 1 { BaseType::Float } else { s.base },
        ..s
    };
    let f = F {
        off: part.off,
        n: comps,
        dstride: s.f().dstride,
    };
    Ok((part, f))
}

/// The copy a connection runs; float ends are given as operands (see [`narrow`]).
fn copy_inst((src, sf): (Slot, F), (dst, df): (Slot, F)) -> Option<Inst> {
    Some(match (src.class, dst.class) {
        (Class::Float, Class::Float) => {
            if sf.n != df.n && sf.n != 1 {
                return None;
            }
            Inst::CopyF { dst: df, src: sf }
        }
        (Class::Int, Class::Float) => Inst::IntToFloat {
            dst: df,
            src: src.off,
        },
        (Class::Float, Class::Int) if src.total() == dst.total() => Inst::FloatToInt {
            dst: dst.off,
            src: sf,
            n: dst.total(),
        },
        (Class::Int, Class::Int) if src.total() == dst.total() => Inst::CopyI {
            dst: dst.off,
            src: src.off,
            n: dst.total(),
        },
        (Class::Str, Class::Str) => Inst::CopyS {
            dst: dst.off,
            src: src.off,
            n: dst.total().min(src.total()),
        },
        (Class::Closure, Class::Closure) => Inst::CopyC {
            dst: dst.off,
            src: src.off,
            n: dst.len.min(src.len),
        },
        _ => return None,
    })
}
