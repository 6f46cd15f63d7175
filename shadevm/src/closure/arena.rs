//! The per-shade closure arena: OSL's closure tree (components, weighted by `Mul` nodes and
//! joined by `Add` nodes), stored as indices into one vector so a shade allocates nothing once
//! the arena has warmed up.
//!
//! The constructors follow `src/liboslexec/opclosure.cpp`:
//! * `osl_allocate_weighted_closure_component` returns NULL for a zero weight;
//! * `osl_mul_closure_color` / `_float` return NULL for a NULL closure or a zero weight, and
//!   the closure itself for a weight of exactly one;
//! * `osl_add_closure_closure` returns the other operand when one is NULL.
//!
//! A node's children always have smaller indices than the node (they existed when it was
//! made), so the tree is acyclic by construction. It can still be a DAG (`c + c`), which the
//! flattener and printer walk as the tree it denotes, with a visit budget against `c = c + c`
//! doubling loops.

use std::sync::Arc;

use glam::Vec3;

use super::registry::{ClosureDecl, ClosureId, ClosureRegistry, ParamType};

/// A handle to a closure in a [`ClosureArena`]; 0 is the null closure. Only meaningful for the
/// arena (and shade) that made it.
#[derive(Copy, Clone, PartialEq, Eq, Debug, Default, Hash)]
pub struct ClosureRef(u32);

impl ClosureRef {
    pub const NULL: ClosureRef = ClosureRef(0);

    pub fn is_null(self) -> bool {
        self.0 == 0
    }

    fn index(self) -> usize {
        self.0 as usize - 1
    }
}

/// One closure argument value.
#[derive(Clone, Debug, PartialEq)]
pub enum ClosureArg {
    Float(f32),
    Int(i32),
    Triple(Vec3),
    Str(Arc<str>),
    Closure(ClosureRef),
}

impl ClosureArg {
    pub fn param_type(&self) -> ParamType {
        match self {
            ClosureArg::Float(_) => ParamType::Float,
            ClosureArg::Int(_) => ParamType::Int,
            ClosureArg::Triple(_) => ParamType::Triple,
            ClosureArg::Str(_) => ParamType::String,
            ClosureArg::Closure(_) => ParamType::Closure,
        }
    }

    /// The value an unset keyword reads as: OSL zero-fills the parameter struct.
    pub fn zero(ty: ParamType) -> ClosureArg {
        match ty {
            ParamType::Float => ClosureArg::Float(0.0),
            ParamType::Int => ClosureArg::Int(0),
            ParamType::Triple => ClosureArg::Triple(Vec3::ZERO),
            ParamType::String => ClosureArg::Str(empty_str()),
            ParamType::Closure => ClosureArg::Closure(ClosureRef::NULL),
        }
    }

    pub fn as_float(&self) -> f32 {
        match *self {
            ClosureArg::Float(f) => f,
            ClosureArg::Int(i) => i as f32,
            _ => 0.0,
        }
    }

    pub fn as_int(&self) -> i32 {
        match *self {
            ClosureArg::Int(i) => i,
            ClosureArg::Float(f) => f as i32,
            _ => 0,
        }
    }

    pub fn as_triple(&self) -> Vec3 {
        match *self {
            ClosureArg::Triple(v) => v,
            ClosureArg::Float(f) => Vec3::splat(f),
            _ => Vec3::ZERO,
        }
    }

    pub fn as_str(&self) -> &str {
        match self {
            ClosureArg::Str(s) => s,
            _ => "",
        }
    }

    pub fn as_closure(&self) -> ClosureRef {
        match *self {
            ClosureArg::Closure(c) => c,
            _ => ClosureRef::NULL,
        }
    }
}

/// One shared empty string, so zero-filled string keywords do not allocate.
fn empty_str() -> Arc<str> {
    empty_str_ref().clone()
}

pub(crate) fn empty_str_ref() -> &'static Arc<str> {
    static EMPTY: std::sync::OnceLock<Arc<str>> = std::sync::OnceLock::new();
    EMPTY.get_or_init(|| Arc::from(""))
}

fn args_fit(decl: &ClosureDecl, args: &[ClosureArg], valid: impl Fn(ClosureRef) -> bool) -> bool {
    args.len() == decl.params.len()
        && args.iter().zip(decl.params).all(|(a, &ty)| match (a, ty) {
            (ClosureArg::Closure(c), ParamType::Closure) => valid(*c),
            (ClosureArg::Int(_), ParamType::Float) => true,
            _ => a.param_type() == ty,
        })
}

#[derive(Copy, Clone, Debug)]
enum Node {
    /// `start` indexes `ClosureArena::args`: the positionals, then one slot per declared
    /// keyword.
    Comp {
        id: ClosureId,
        weight: Vec3,
        start: u32,
        ignored_keywords: u16,
    },
    Mul {
        weight: Vec3,
        child: ClosureRef,
    },
    Add {
        a: ClosureRef,
        b: ClosureRef,
    },
}

/// A read-only view of one arena node.
#[derive(Copy, Clone, Debug)]
pub enum NodeView<'a> {
    Component {
        id: ClosureId,
        weight: Vec3,
        /// Positional arguments, as the declaration orders them.
        args: &'a [ClosureArg],
        /// One value per declared keyword, in declaration order (zero when not given).
        keywords: &'a [ClosureArg],
        /// Keywords given that the declaration does not have (OSL warns and ignores them).
        ignored_keywords: u16,
    },
    Mul {
        weight: Vec3,
        child: ClosureRef,
    },
    Add {
        a: ClosureRef,
        b: ClosureRef,
    },
}

/// Arena statistics since the last `clear()`.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
pub struct ArenaStats {
    /// `component` calls rejected (unknown id, argument count or type mismatch, stale closure
    /// argument). They returned NULL.
    pub rejected: u32,
    /// Keyword arguments ignored because the closure declares no such keyword of that type.
    pub ignored_keywords: u32,
}

/// A closure argument as the VM hands it over: a string by reference, so that [`Args`]
/// clones it only when its slot does not hold that text already.
#[derive(Clone, Copy, Debug)]
pub(crate) enum ArgRef<'a> {
    Float(f32),
    Int(i32),
    Triple(Vec3),
    Str(&'a Arc<str>),
    Closure(ClosureRef),
}

/// The components' arguments. Clearing keeps the values, so the next shade overwrites
/// them in place: a string argument whose slot holds the same shared text (a material's
/// `"ggx"`, shade after shade) is not written, and a shade's strings cost no atomic
/// reference counting, neither the clone nor the drop.
#[derive(Clone, Default)]
struct Args {
    v: Vec<ClosureArg>,
    len: usize,
}

impl std::fmt::Debug for Args {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.live()).finish()
    }
}

impl Args {
    #[inline(always)]
    fn live(&self) -> &[ClosureArg] {
        &self.v[..self.len]
    }

    #[inline(always)]
    fn len(&self) -> usize {
        self.len
    }

    #[inline(always)]
    fn clear(&mut self) {
        self.len = 0;
    }

    #[inline(always)]
    fn truncate(&mut self, n: usize) {
        self.len = self.len.min(n);
    }

    #[inline(always)]
    fn push(&mut self, a: ClosureArg) {
        match self.v.get_mut(self.len) {
            Some(slot) => *slot = a,
            None => self.v.push(a),
        }
        self.len += 1;
    }

    /// [`push`](Self::push) of a value whose slot, most shades, holds one of the same
    /// kind: then only the payload is written, field by field from registers (building
    /// the whole value first goes through memory, stored in parts and reloaded whole).
    #[inline(always)]
    fn push_in_place(&mut self, a: ArgRef<'_>) -> bool {
        let Some(slot) = self.v.get_mut(self.len) else {
            return false;
        };
        match (slot, a) {
            (ClosureArg::Float(x), ArgRef::Float(f)) => *x = f,
            (ClosureArg::Int(x), ArgRef::Int(i)) => *x = i,
            (ClosureArg::Triple(v), ArgRef::Triple(t)) => {
                v.x = t.x;
                v.y = t.y;
                v.z = t.z;
            }
            (ClosureArg::Closure(x), ArgRef::Closure(c)) => *x = c,
            (ClosureArg::Str(old), ArgRef::Str(s)) if Arc::ptr_eq(old, s) => {}
            _ => return false,
        }
        self.len += 1;
        true
    }

    /// [`push`](Self::push) of `a`, a string only cloned when its slot holds other text.
    #[inline(always)]
    fn push_ref(&mut self, a: ArgRef<'_>) {
        if self.push_in_place(a) {
            return;
        }
        let v = match a {
            ArgRef::Float(f) => ClosureArg::Float(f),
            ArgRef::Int(i) => ClosureArg::Int(i),
            ArgRef::Triple(t) => ClosureArg::Triple(t),
            ArgRef::Closure(c) => ClosureArg::Closure(c),
            ArgRef::Str(s) => {
                if let Some(ClosureArg::Str(old)) = self.v.get(self.len)
                    && Arc::ptr_eq(old, s)
                {
                    self.len += 1;
                    return;
                }
                ClosureArg::Str(s.clone())
            }
        };
        self.push(v);
    }

    /// The value an unset keyword of type `ty` reads as ([`ClosureArg::zero`]), the empty
    /// string by reference.
    #[inline(always)]
    fn push_zero(&mut self, ty: ParamType) {
        match ty {
            ParamType::String => self.push_ref(ArgRef::Str(empty_str_ref())),
            ty => self.push(ClosureArg::zero(ty)),
        }
    }

    #[inline(always)]
    fn set(&mut self, i: usize, a: ClosureArg) {
        self.v[..self.len][i] = a;
    }
}

/// The closure tree of one shade. `clear()` between shades keeps the allocations.
#[derive(Clone, Debug)]
pub struct ClosureArena {
    registry: Arc<ClosureRegistry>,
    nodes: Vec<Node>,
    args: Args,
    stats: ArenaStats,
}

impl Default for ClosureArena {
    fn default() -> Self {
        Self::new()
    }
}

impl ClosureArena {
    /// An arena over the standard registry.
    pub fn new() -> ClosureArena {
        Self::with_registry(ClosureRegistry::standard())
    }

    /// An arena over a custom registry. `component` validates against it, so pass the same
    /// registry to `describe` and `flatten`.
    pub fn with_registry(registry: Arc<ClosureRegistry>) -> ClosureArena {
        ClosureArena {
            registry,
            nodes: Vec::new(),
            args: Args::default(),
            stats: ArenaStats::default(),
        }
    }

    pub fn registry(&self) -> &Arc<ClosureRegistry> {
        &self.registry
    }

    /// Forgets every closure; all `ClosureRef`s handed out so far become invalid.
    pub fn clear(&mut self) {
        self.nodes.clear();
        self.args.clear();
        self.stats = ArenaStats::default();
    }

    /// Number of nodes (components, muls and adds).
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    pub fn stats(&self) -> ArenaStats {
        self.stats
    }

    /// Whether `c` is null or a node of this arena (as of now).
    fn valid(&self, c: ClosureRef) -> bool {
        c.0 as usize <= self.nodes.len()
    }

    #[inline(always)]
    fn push(&mut self, n: Node) -> ClosureRef {
        // u32::MAX nodes would be ~100 GB; saturate to NULL rather than wrap.
        match u32::try_from(self.nodes.len() + 1) {
            Ok(r) => {
                self.nodes.push(n);
                ClosureRef(r)
            }
            Err(_) => ClosureRef::NULL,
        }
    }

    /// The `closure` op: a component of closure `id` with `weight` (pass `Vec3::ONE` for the
    /// unweighted form). `args` are the positionals; `keywords` the `"key", value` pairs, the
    /// last of a repeated key winning. Returns NULL for a zero weight or for arguments that do
    /// not fit the declaration (an int is accepted for a float, as a promotion). Keywords the
    /// declaration lacks are ignored and counted; `"label"` is accepted by every closure.
    pub fn component(
        &mut self,
        id: ClosureId,
        weight: Vec3,
        args: &[ClosureArg],
        keywords: &[(Arc<str>, ClosureArg)],
    ) -> ClosureRef {
        if weight == Vec3::ZERO {
            return ClosureRef::NULL;
        }
        let nodes_len = self.nodes.len();
        let valid = |c: ClosureRef| c.0 as usize <= nodes_len;
        // Borrow the registry field alone, so the pushes below may borrow `args`.
        let Some(decl) = self.registry.get(id) else {
            self.stats.rejected += 1;
            return ClosureRef::NULL;
        };
        if !args_fit(decl, args, valid) {
            self.stats.rejected += 1;
            return ClosureRef::NULL;
        }
        let Ok(start) = u32::try_from(self.args.len()) else {
            return ClosureRef::NULL;
        };
        for (a, &ty) in args.iter().zip(decl.params) {
            self.args.push(match (a, ty) {
                (ClosureArg::Int(i), ParamType::Float) => ClosureArg::Float(*i as f32),
                _ => a.clone(),
            });
        }
        let kw_start = self.args.len();
        for &(_, ty) in decl.keywords {
            self.args.push_zero(ty);
        }
        let mut ignored = 0u16;
        for (key, value) in keywords {
            let ok_closure = !matches!(value, ClosureArg::Closure(c) if !valid(*c));
            match decl.keyword_slot(key, value.param_type()) {
                Some(slot) if ok_closure => self.args.set(kw_start + slot, value.clone()),
                _ if &**key == "label" && matches!(value, ClosureArg::Str(_)) => {}
                _ => ignored = ignored.saturating_add(1),
            }
        }
        self.stats.ignored_keywords += u32::from(ignored);
        self.finish_component(id, weight, start, ignored)
    }

    /// [`component`](Self::component) without keywords, the positionals given in order and
    /// already of the declared types (an int promoted for a float parameter) — what the VM
    /// decoder checks once per group. They are written straight into the arena; arguments
    /// that do not fit are still rejected, as `component` rejects them.
    pub fn component_typed(
        &mut self,
        id: ClosureId,
        weight: Vec3,
        args: impl IntoIterator<Item = ClosureArg>,
    ) -> ClosureRef {
        if weight == Vec3::ZERO {
            return ClosureRef::NULL;
        }
        let start = self.args.len();
        for a in args {
            self.args.push(a);
        }
        self.component_pushed(id, weight, start)
    }

    /// The next argument of a component the VM writes in place ([`component_pushed`]
    /// makes it): each value goes straight to its slot, not through an iterator's item or
    /// an enum, which are stored in parts and reloaded whole (a stall per argument).
    ///
    /// [`component_pushed`]: Self::component_pushed
    #[inline(always)]
    pub(crate) fn push_arg(&mut self, a: ArgRef<'_>) {
        self.args.push_ref(a);
    }

    /// [`push_arg`](Self::push_arg) of a triple, from its three values.
    #[inline(always)]
    pub(crate) fn push_triple(&mut self, x: f32, y: f32, z: f32) {
        let a = &mut self.args;
        if let Some(ClosureArg::Triple(v)) = a.v.get_mut(a.len) {
            v.x = x;
            v.y = y;
            v.z = z;
            a.len += 1;
        } else {
            a.push(ClosureArg::Triple(Vec3::new(x, y, z)));
        }
    }

    /// [`push_arg`](Self::push_arg) of a float.
    #[inline(always)]
    pub(crate) fn push_float(&mut self, f: f32) {
        let a = &mut self.args;
        if let Some(ClosureArg::Float(v)) = a.v.get_mut(a.len) {
            *v = f;
            a.len += 1;
        } else {
            a.push(ClosureArg::Float(f));
        }
    }

    /// Where the next component's arguments start (see [`push_arg`](Self::push_arg)).
    pub(crate) fn args_len(&self) -> usize {
        self.args.len()
    }

    /// The component of closure `id` whose positionals were pushed from `start` on:
    /// checked against the declaration, its keywords zero-filled (NULL for a zero weight
    /// or arguments that do not fit, which are dropped). [`component_typed`] is this after
    /// pushing its arguments.
    ///
    /// [`component_typed`]: Self::component_typed
    #[inline(always)]
    pub(crate) fn component_pushed(
        &mut self,
        id: ClosureId,
        weight: Vec3,
        start: usize,
    ) -> ClosureRef {
        if weight == Vec3::ZERO {
            self.args.truncate(start);
            return ClosureRef::NULL;
        }
        let Some(decl) = self.registry.get(id) else {
            self.args.truncate(start);
            self.stats.rejected += 1;
            return ClosureRef::NULL;
        };
        let Ok(start32) = u32::try_from(start) else {
            self.args.truncate(start);
            return ClosureRef::NULL;
        };
        let nodes_len = self.nodes.len();
        let given = &self.args.live()[start..];
        let fits = given.len() == decl.params.len()
            && given.iter().zip(decl.params).all(|(a, &ty)| match a {
                ClosureArg::Closure(c) => ty == ParamType::Closure && c.0 as usize <= nodes_len,
                _ => a.param_type() == ty,
            });
        if !fits {
            self.args.truncate(start);
            self.stats.rejected += 1;
            return ClosureRef::NULL;
        }
        for &(_, ty) in decl.keywords {
            self.args.push_zero(ty);
        }
        self.finish_component(id, weight, start32, 0)
    }

    /// The node of a component whose arguments are in place from `start`.
    #[inline(always)]
    fn finish_component(
        &mut self,
        id: ClosureId,
        weight: Vec3,
        start: u32,
        ignored: u16,
    ) -> ClosureRef {
        let r = self.push(Node::Comp {
            id,
            weight,
            start,
            ignored_keywords: ignored,
        });
        if r.is_null() {
            self.args.truncate(start as usize);
        }
        r
    }

    /// `mul`: closure × color (a float weight is `Vec3::splat(f)`). NULL for a NULL or stale
    /// closure or a zero weight; `c` itself for a weight of one.
    pub fn mul(&mut self, c: ClosureRef, w: Vec3) -> ClosureRef {
        if c.is_null() || !self.valid(c) || w == Vec3::ZERO {
            return ClosureRef::NULL;
        }
        if w == Vec3::ONE {
            return c;
        }
        self.push(Node::Mul {
            weight: w,
            child: c,
        })
    }

    /// `add`: closure + closure; NULL (or stale) operands drop out.
    pub fn add(&mut self, a: ClosureRef, b: ClosureRef) -> ClosureRef {
        let a = if self.valid(a) { a } else { ClosureRef::NULL };
        let b = if self.valid(b) { b } else { ClosureRef::NULL };
        if a.is_null() {
            return b;
        }
        if b.is_null() {
            return a;
        }
        self.push(Node::Add { a, b })
    }

    /// The node behind `c`; `None` for NULL or a ref this arena did not make. Inlined: a
    /// view returned through memory is stored in parts and reloaded whole, a stall.
    #[inline(always)]
    pub fn node(&self, c: ClosureRef) -> Option<NodeView<'_>> {
        if c.is_null() {
            return None;
        }
        Some(match *self.nodes.get(c.index())? {
            Node::Comp {
                id,
                weight,
                start,
                ignored_keywords,
            } => {
                let decl = self.registry.get(id)?;
                let s = start as usize;
                let np = decl.params.len();
                let nk = decl.keywords.len();
                NodeView::Component {
                    id,
                    weight,
                    args: &self.args.live()[s..s + np],
                    keywords: &self.args.live()[s + np..s + np + nk],
                    ignored_keywords,
                }
            }
            Node::Mul { weight, child } => NodeView::Mul { weight, child },
            Node::Add { a, b } => NodeView::Add { a, b },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A component as the VM pushes one: triples and floats by value, the rest by
    /// reference.
    fn component_refs<'a>(
        a: &mut ClosureArena,
        id: ClosureId,
        w: Vec3,
        args: impl IntoIterator<Item = ArgRef<'a>>,
    ) -> ClosureRef {
        let start = a.args_len();
        for x in args {
            match x {
                ArgRef::Triple(t) => a.push_triple(t.x, t.y, t.z),
                ArgRef::Float(f) => a.push_float(f),
                x => a.push_arg(x),
            }
        }
        a.component_pushed(id, w, start)
    }

    fn args_of(a: &ClosureArena, c: ClosureRef) -> Vec<ClosureArg> {
        match a.node(c) {
            Some(NodeView::Component { args, .. }) => args.to_vec(),
            other => panic!("{other:?}"),
        }
    }

    /// Arguments written over a cleared arena read as given, whatever the previous shades
    /// left in their slots, and a string already in its slot is not cloned again.
    #[test]
    fn arguments_over_a_cleared_arena_read_as_given() {
        let reg = ClosureRegistry::standard();
        let mf = reg.lookup("microfacet").expect("microfacet");
        let diffuse = reg.lookup("diffuse").expect("diffuse");
        let mut a = ClosureArena::with_registry(reg);
        let (ggx, beckmann): (Arc<str>, Arc<str>) = (Arc::from("ggx"), Arc::from("beckmann"));
        let n = Vec3::Z;
        fn micro(d: &Arc<str>, n: Vec3) -> Vec<ArgRef<'_>> {
            vec![
                ArgRef::Str(d),
                ArgRef::Triple(n),
                ArgRef::Triple(Vec3::X),
                ArgRef::Float(0.3),
                ArgRef::Float(0.3),
                ArgRef::Float(1.5),
                ArgRef::Int(0),
            ]
        }
        let want = |d: &Arc<str>| {
            vec![
                ClosureArg::Str(d.clone()),
                ClosureArg::Triple(n),
                ClosureArg::Triple(Vec3::X),
                ClosureArg::Float(0.3),
                ClosureArg::Float(0.3),
                ClosureArg::Float(1.5),
                ClosureArg::Int(0),
            ]
        };
        let c = component_refs(&mut a, mf, Vec3::ONE, micro(&ggx, n));
        assert_eq!(args_of(&a, c), want(&ggx));
        let held = Arc::strong_count(&ggx);
        for _ in 0..3 {
            a.clear();
            let c = component_refs(&mut a, mf, Vec3::ONE, micro(&ggx, n));
            assert_eq!(args_of(&a, c), want(&ggx));
            assert_eq!(Arc::strong_count(&ggx), held, "the slot's clone is kept");
        }
        a.clear();
        let c = component_refs(&mut a, mf, Vec3::ONE, micro(&beckmann, n));
        assert_eq!(args_of(&a, c), want(&beckmann));
        assert_eq!(Arc::strong_count(&ggx), held - 1, "the old text is dropped");
        // Other types over the strings' slots, and a rejected component that leaves
        // nothing behind.
        a.clear();
        let d = component_refs(&mut a, diffuse, Vec3::ONE, [ArgRef::Triple(n)]);
        assert_eq!(args_of(&a, d), vec![ClosureArg::Triple(n)]);
        let live = a.args.live().to_vec();
        let bad = component_refs(&mut a, diffuse, Vec3::ONE, [ArgRef::Float(1.0)]);
        assert!(bad.is_null());
        assert_eq!(a.args.live(), &live[..]);
        assert_eq!(format!("{:?}", a.args), format!("{live:?}"));
        // The typed and the by-reference forms agree.
        let typed = a.component_typed(mf, Vec3::ONE, want(&ggx));
        let refs = component_refs(&mut a, mf, Vec3::ONE, micro(&ggx, n));
        assert_eq!(args_of(&a, typed), args_of(&a, refs));
    }
}
