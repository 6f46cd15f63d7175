//! Flattening a closure tree into what a path tracer consumes: weighted lobes, emitted and
//! background radiance, transparency, holdout and AOVs. This is OSL testrender's
//! `process_closure` (`src/testrender/shading.cpp`) with an explicit stack instead of
//! recursion, so arbitrarily deep trees (a loop of `Ci += …`) cannot overflow the stack.
//!
//! Semantics, per closure (weights are the product of every `mul` above the component and the
//! component's own weight, `cw`):
//! * `emission()`: `emission += cw`. The weight is emitted **radiance** (W·sr⁻¹·m⁻² per unit),
//!   as testrender adds it straight into `Le`; a light of power Φ over area A therefore writes
//!   `Φ / (π·A) * emission()`, which is why NSI's emitter divides by `surfacearea()`.
//!   `uniform_edf(E)` adds `cw * E` the same way.
//! * `background()`: `background += cw`, the environment radiance along the ray.
//! * `transparent()` / `transparent_bsdf()`: `transparency += cw`: the fraction of the ray
//!   that continues straight through (opacity is `1 − transparency`). Not a lobe.
//! * `holdout()`: `holdout += cw` (the matte fraction).
//! * `debug(tag)`: `debug[tag] += cw`; `outputvariable(name, value)`: `aovs[name] += cw·value`.
//!   Repeated names are summed, first appearance order kept.
//! * BSDFs become [`Lobe`]s; see [`lobe`](super::lobe) for parameter conventions.
//!   `microfacet` maps `"ggx"` → GGX and `"beckmann"`/`"default"` → Beckmann like testrender;
//!   any other name (and any MaterialX distribution other than those) → GGX with one warning
//!   per distinct name. `refract` ≤ 0 reflects, 1 refracts, ≥ 2 does both.
//! * `layer(top, base)`: `top` with `cw`, `base` with `cw · (1 − clamp(opacity(top), 0, 1))`.
//!   opacity follows testrender's `evaluate_layer_opacity`: it sums `weight × albedo` over the
//!   top's components for `reflection`, `dielectric_bsdf` and `generalized_schlick_bsdf`
//!   (opaque 1 when they transmit), `sheen_bsdf` and nested layers (top + base). Every other
//!   BSDF counts as opaque (1). Two deliberate differences from testrender: a component's own
//!   weight always scales its opacity and its layering (testrender drops it in a few branches;
//!   `closure dst w "name"` and `w * name()` should mean the same), and the non-scattering
//!   closures (emission, background, holdout, debug, outputvariable) do not hide the base.
//!   Albedo needs a view direction: [`FlattenParams::wo`]; without one, normal incidence.
//! * Unsupported, counted in [`UnknownCounts::unsupported`]: `subsurface_bssrdf` renders as a
//!   diffuse lobe of weight `cw · albedo` (testrender's fallback); legacy `subsurface`,
//!   `chiang_hair_bsdf`, `anisotropic_vdf` and `medium_vdf` render black (no volumes, no hair).
//!
//! Limits: at most [`FlattenParams::max_lobes`] lobes (identical lobes are always merged by
//! summing weights; past the cap the weakest lobe is dropped and counted), and at most
//! [`FlattenParams::visit_budget`] node visits, which bounds a DAG such as `c = c + c` repeated
//! that denotes an exponentially large tree.

use std::sync::Arc;

use glam::Vec3;

use super::arena::{ClosureArena, ClosureArg, ClosureRef, NodeView};
use super::lobe::{Distribution, Lobe, LobeKind, MicrofacetMode, ThinFilm};
use super::optics::{fresnel_dielectric, fresnel_generalized_schlick, sheen_albedo};
use super::registry::{ClosureDecl, ClosureKind, ClosureRegistry};

pub const DEFAULT_MAX_LOBES: usize = 64;
pub const DEFAULT_VISIT_BUDGET: usize = 1 << 22;

/// Options for [`ClosureArena::flatten_with`].
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct FlattenParams {
    /// Unit direction towards the viewer (`-I`), for the view-dependent albedos `layer()`
    /// uses. `None` evaluates them at normal incidence.
    pub wo: Option<Vec3>,
    pub max_lobes: usize,
    pub visit_budget: usize,
}

impl Default for FlattenParams {
    fn default() -> Self {
        FlattenParams {
            wo: None,
            max_lobes: DEFAULT_MAX_LOBES,
            visit_budget: DEFAULT_VISIT_BUDGET,
        }
    }
}

/// What the flattener met but could not fully honour.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
pub struct UnknownCounts {
    /// Registered but unsupported closures reached (subsurface, hair, volumes).
    pub unsupported: u32,
    /// Components whose declaration is `Custom` or missing from the registry given.
    pub custom: u32,
    /// Ignored keyword arguments on the components reached.
    pub ignored_keywords: u32,
    /// Lobes summed into an identical earlier lobe.
    pub merged_lobes: u32,
    /// Lobes dropped past `max_lobes`.
    pub dropped_lobes: u32,
    /// Components dropped because their accumulated weight was NaN or infinite.
    pub non_finite: u32,
    /// Nodes left unvisited when the visit budget ran out.
    pub truncated: u32,
}

/// A flattened closure. Reuse one per thread with `flatten_into` to avoid reallocating.
#[derive(Clone, Debug, Default)]
pub struct Flattened {
    pub lobes: Vec<Lobe>,
    pub emission: Vec3,
    pub background: Vec3,
    pub transparency: Vec3,
    pub holdout: Vec3,
    pub aovs: Vec<(Arc<str>, Vec3)>,
    pub debug: Vec<(Arc<str>, Vec3)>,
    pub unknown: UnknownCounts,
    /// Distinct human-readable warnings (e.g. an unknown microfacet distribution).
    pub warnings: Vec<String>,
    stack: Vec<(ClosureRef, Vec3)>,
    opacity_stack: Vec<(ClosureRef, Vec3)>,
}

impl Flattened {
    pub fn new() -> Flattened {
        Flattened::default()
    }

    /// Empties every field, keeping allocations.
    pub fn clear(&mut self) {
        self.lobes.clear();
        self.emission = Vec3::ZERO;
        self.background = Vec3::ZERO;
        self.transparency = Vec3::ZERO;
        self.holdout = Vec3::ZERO;
        self.aovs.clear();
        self.debug.clear();
        self.unknown = UnknownCounts::default();
        self.warnings.clear();
        self.stack.clear();
        self.opacity_stack.clear();
    }

    /// Sum of the lobe weights.
    pub fn lobe_weight(&self) -> Vec3 {
        self.lobes.iter().map(|l| l.weight).sum()
    }

    fn warn(&mut self, msg: String) {
        if !self.warnings.contains(&msg) {
            self.warnings.push(msg);
        }
    }

    /// Adds a lobe, merged into an equal one. The new lobe is written to its slot first and
    /// compared there (inlined: a lobe built on the stack in parts and copied whole is a
    /// store-forwarding stall).
    #[inline(always)]
    fn add_lobe(&mut self, weight: Vec3, kind: LobeKind, max_lobes: usize) {
        if weight == Vec3::ZERO {
            return;
        }
        let n = self.lobes.len();
        self.lobes.push(Lobe { weight, kind });
        let (old, new) = self.lobes.split_at_mut(n);
        if let Some(l) = old.iter_mut().find(|l| l.kind == new[0].kind) {
            l.weight += weight;
            self.unknown.merged_lobes += 1;
            self.lobes.pop();
            return;
        }
        if n < max_lobes {
            return;
        }
        let Some(lobe) = self.lobes.pop() else {
            return;
        };
        self.unknown.dropped_lobes += 1;
        let strength = |w: Vec3| w.abs().element_sum();
        let weakest = self
            .lobes
            .iter()
            .enumerate()
            .min_by(|a, b| strength(a.1.weight).total_cmp(&strength(b.1.weight)))
            .map(|(i, l)| (i, strength(l.weight)));
        if let Some((i, s)) = weakest
            && strength(lobe.weight) > s
        {
            self.lobes[i] = lobe;
        }
    }
}

fn add_named(list: &mut Vec<(Arc<str>, Vec3)>, name: &Arc<str>, w: Vec3) {
    match list.iter_mut().find(|(n, _)| n == name) {
        Some((_, v)) => *v += w,
        None => list.push((Arc::clone(name), w)),
    }
}

/// Argument accessors that never panic: a custom registry may reuse a standard kind with a
/// different layout, so missing arguments read as zero.
struct Args<'a> {
    args: &'a [ClosureArg],
    keywords: &'a [ClosureArg],
    decl: &'a ClosureDecl,
}

impl Args<'_> {
    fn f(&self, i: usize) -> f32 {
        self.args.get(i).map_or(0.0, ClosureArg::as_float)
    }
    fn i(&self, i: usize) -> i32 {
        self.args.get(i).map_or(0, ClosureArg::as_int)
    }
    fn t(&self, i: usize) -> Vec3 {
        self.args.get(i).map_or(Vec3::ZERO, ClosureArg::as_triple)
    }
    fn s(&self, i: usize) -> &str {
        self.args.get(i).map_or("", ClosureArg::as_str)
    }
    fn c(&self, i: usize) -> ClosureRef {
        self.args
            .get(i)
            .map_or(ClosureRef::NULL, ClosureArg::as_closure)
    }
    fn kw(&self, name: &str) -> Option<&ClosureArg> {
        let slot = self.decl.keywords.iter().position(|&(k, _)| k == name)?;
        self.keywords.get(slot)
    }
    fn thin_film(&self) -> ThinFilm {
        ThinFilm {
            thickness: self
                .kw("thinfilm_thickness")
                .map_or(0.0, ClosureArg::as_float),
            ior: self.kw("thinfilm_ior").map_or(0.0, ClosureArg::as_float),
        }
    }
}

/// cos(normal, wo) for albedo estimates; normal incidence without a view or a normal.
fn cos_view(n: Vec3, wo: Option<Vec3>) -> f32 {
    match (wo, n.try_normalize()) {
        (Some(wo), Some(n)) => n.dot(wo),
        _ => 1.0,
    }
}

fn distribution(name: &str, legacy: bool, out: &mut Flattened) -> Distribution {
    match name {
        "ggx" => Distribution::Ggx,
        "beckmann" => Distribution::Beckmann,
        // testrender's microfacet() treats "default" as Beckmann.
        "default" if legacy => Distribution::Beckmann,
        _ => {
            out.warn(format!(
                "unknown microfacet distribution \"{name}\": using GGX"
            ));
            Distribution::Ggx
        }
    }
}

impl ClosureArena {
    /// Flattens `root` with default parameters into a new [`Flattened`].
    pub fn flatten(&self, root: ClosureRef, registry: &ClosureRegistry) -> Flattened {
        let mut out = Flattened::new();
        self.flatten_into(root, registry, &mut out);
        out
    }

    /// Flattens `root` with default parameters into `out`, reusing its allocations.
    pub fn flatten_into(&self, root: ClosureRef, registry: &ClosureRegistry, out: &mut Flattened) {
        self.flatten_with(root, registry, &FlattenParams::default(), out);
    }

    /// Flattens `root` into `out` (which is cleared first).
    pub fn flatten_with(
        &self,
        root: ClosureRef,
        registry: &ClosureRegistry,
        params: &FlattenParams,
        out: &mut Flattened,
    ) {
        out.clear();
        let mut budget = params.visit_budget;
        let mut stack = std::mem::take(&mut out.stack);
        if !root.is_null() {
            stack.push((root, Vec3::ONE));
        }
        while let Some((r, w)) = stack.pop() {
            if budget == 0 {
                out.unknown.truncated += 1 + stack.len() as u32;
                stack.clear();
                break;
            }
            budget -= 1;
            match self.step(r, w, &mut stack) {
                None | Some(NodeView::Mul { .. } | NodeView::Add { .. }) => {}
                Some(NodeView::Component {
                    id,
                    weight,
                    args,
                    keywords,
                    ignored_keywords,
                }) => {
                    let cw = w * weight;
                    out.unknown.ignored_keywords += u32::from(ignored_keywords);
                    if !cw.is_finite() {
                        out.unknown.non_finite += 1;
                        continue;
                    }
                    if cw == Vec3::ZERO {
                        continue;
                    }
                    let Some(decl) = registry.get(id) else {
                        out.unknown.custom += 1;
                        continue;
                    };
                    let a = Args {
                        args,
                        keywords,
                        decl,
                    };
                    self.flatten_component(
                        &a,
                        cw,
                        (registry, params),
                        &mut budget,
                        &mut stack,
                        out,
                    );
                }
            }
        }
        out.stack = stack;
    }

    fn flatten_component(
        &self,
        a: &Args<'_>,
        cw: Vec3,
        (registry, params): (&ClosureRegistry, &FlattenParams),
        budget: &mut usize,
        stack: &mut Vec<(ClosureRef, Vec3)>,
        out: &mut Flattened,
    ) {
        let max = params.max_lobes;
        match a.decl.kind {
            ClosureKind::Emission => out.emission += cw,
            ClosureKind::MxUniformEdf => out.emission += cw * a.t(0),
            ClosureKind::Background => out.background += cw,
            ClosureKind::Transparent | ClosureKind::MxTransparent => out.transparency += cw,
            ClosureKind::Holdout => out.holdout += cw,
            ClosureKind::Debug => {
                if let Some(ClosureArg::Str(tag)) = a.args.first() {
                    add_named(&mut out.debug, tag, cw);
                }
            }
            ClosureKind::OutputVariable => {
                if let Some(ClosureArg::Str(name)) = a.args.first() {
                    add_named(&mut out.aovs, name, cw * a.t(1));
                }
            }
            ClosureKind::Diffuse => out.add_lobe(cw, LobeKind::Diffuse { n: a.t(0) }, max),
            ClosureKind::OrenNayar => {
                let kind = LobeKind::OrenNayar {
                    n: a.t(0),
                    sigma: a.f(1),
                    energy_compensation: false,
                };
                out.add_lobe(cw, kind, max);
            }
            ClosureKind::Translucent => out.add_lobe(cw, LobeKind::Translucent { n: a.t(0) }, max),
            ClosureKind::Phong => {
                out.add_lobe(
                    cw,
                    LobeKind::Phong {
                        n: a.t(0),
                        exponent: a.f(1),
                    },
                    max,
                );
            }
            ClosureKind::Ward => {
                let kind = LobeKind::Ward {
                    n: a.t(0),
                    t: a.t(1),
                    ax: a.f(2),
                    ay: a.f(3),
                };
                out.add_lobe(cw, kind, max);
            }
            ClosureKind::Microfacet => {
                let kind = LobeKind::Microfacet {
                    distribution: distribution(a.s(0), true, out),
                    n: a.t(1),
                    u: a.t(2),
                    alpha_x: a.f(3),
                    alpha_y: a.f(4),
                    eta: a.f(5),
                    mode: match a.i(6) {
                        i32::MIN..=0 => MicrofacetMode::Reflect,
                        1 => MicrofacetMode::Refract,
                        _ => MicrofacetMode::Both,
                    },
                };
                out.add_lobe(cw, kind, max);
            }
            ClosureKind::Reflection => {
                out.add_lobe(
                    cw,
                    LobeKind::Reflection {
                        n: a.t(0),
                        eta: a.f(1),
                    },
                    max,
                );
            }
            ClosureKind::Refraction => {
                out.add_lobe(
                    cw,
                    LobeKind::Refraction {
                        n: a.t(0),
                        eta: a.f(1),
                    },
                    max,
                );
            }
            ClosureKind::MxOrenNayarDiffuse => {
                let ec = a.kw("energy_compensation").is_some_and(|v| v.as_int() != 0);
                let kind = LobeKind::OrenNayar {
                    n: a.t(0),
                    sigma: a.f(2),
                    energy_compensation: ec,
                };
                out.add_lobe(cw * a.t(1), kind, max);
            }
            ClosureKind::MxBurleyDiffuse => {
                out.add_lobe(
                    cw * a.t(1),
                    LobeKind::Burley {
                        n: a.t(0),
                        roughness: a.f(2),
                    },
                    max,
                );
            }
            ClosureKind::MxDielectric => {
                let kind = LobeKind::Dielectric {
                    distribution: distribution(a.s(7), false, out),
                    n: a.t(0),
                    u: a.t(1),
                    reflection_tint: a.t(2),
                    transmission_tint: a.t(3),
                    alpha_x: a.f(4),
                    alpha_y: a.f(5),
                    ior: a.f(6),
                    thin_film: a.thin_film(),
                };
                out.add_lobe(cw, kind, max);
            }
            ClosureKind::MxConductor => {
                let kind = LobeKind::Conductor {
                    distribution: distribution(a.s(6), false, out),
                    n: a.t(0),
                    u: a.t(1),
                    alpha_x: a.f(2),
                    alpha_y: a.f(3),
                    ior: a.t(4),
                    extinction: a.t(5),
                    thin_film: a.thin_film(),
                };
                out.add_lobe(cw, kind, max);
            }
            ClosureKind::MxGeneralizedSchlick => {
                let kind = LobeKind::GeneralizedSchlick {
                    distribution: distribution(a.s(9), false, out),
                    n: a.t(0),
                    u: a.t(1),
                    reflection_tint: a.t(2),
                    transmission_tint: a.t(3),
                    alpha_x: a.f(4),
                    alpha_y: a.f(5),
                    f0: a.t(6),
                    f90: a.t(7),
                    exponent: a.f(8),
                    thin_film: a.thin_film(),
                };
                out.add_lobe(cw, kind, max);
            }
            ClosureKind::MxTranslucent => {
                out.add_lobe(cw * a.t(1), LobeKind::Translucent { n: a.t(0) }, max);
            }
            ClosureKind::MxSheen => {
                out.add_lobe(
                    cw * a.t(1),
                    LobeKind::Sheen {
                        n: a.t(0),
                        roughness: a.f(2),
                    },
                    max,
                );
            }
            ClosureKind::MxSubsurface => {
                out.unknown.unsupported += 1;
                out.add_lobe(cw * a.t(1), LobeKind::Diffuse { n: a.t(0) }, max);
            }
            ClosureKind::Subsurface
            | ClosureKind::MxChiangHair
            | ClosureKind::MxAnisotropicVdf
            | ClosureKind::MxMediumVdf => out.unknown.unsupported += 1,
            ClosureKind::MxLayer => {
                let (top, base) = (a.c(0), a.c(1));
                let opacity = self.opacity(top, registry, params.wo, budget, out);
                let base_w = cw * (Vec3::ONE - opacity.clamp(Vec3::ZERO, Vec3::ONE));
                if !base.is_null() && base_w != Vec3::ZERO {
                    stack.push((base, base_w));
                }
                if !top.is_null() {
                    stack.push((top, cw));
                }
            }
            ClosureKind::Custom => out.unknown.custom += 1,
        }
    }

    /// One step of the iterative walks: a product or a sum pushes its children (a sum's
    /// second first, so that lobes come out in source order); the node is returned for the
    /// caller to handle components.
    #[inline(always)]
    fn step(
        &self,
        r: ClosureRef,
        w: Vec3,
        stack: &mut Vec<(ClosureRef, Vec3)>,
    ) -> Option<NodeView<'_>> {
        let node = self.node(r)?;
        match node {
            NodeView::Mul { weight, child } => stack.push((child, w * weight)),
            NodeView::Add { a, b } => {
                stack.push((b, w));
                stack.push((a, w));
            }
            NodeView::Component { .. } => {}
        }
        Some(node)
    }

    /// testrender's `evaluate_layer_opacity`, iteratively (see the module docs).
    fn opacity(
        &self,
        top: ClosureRef,
        registry: &ClosureRegistry,
        wo: Option<Vec3>,
        budget: &mut usize,
        out: &mut Flattened,
    ) -> Vec3 {
        let mut stack = std::mem::take(&mut out.opacity_stack);
        stack.clear();
        let mut sum = Vec3::ZERO;
        if !top.is_null() {
            stack.push((top, Vec3::ONE));
        }
        while let Some((r, w)) = stack.pop() {
            if *budget == 0 {
                // Out of budget: call what is left opaque, the conservative answer.
                out.unknown.truncated += 1 + stack.len() as u32;
                sum += w;
                stack.clear();
                break;
            }
            *budget -= 1;
            match self.step(r, w, &mut stack) {
                None | Some(NodeView::Mul { .. } | NodeView::Add { .. }) => {}
                Some(NodeView::Component {
                    id,
                    weight,
                    args,
                    keywords,
                    ..
                }) => {
                    let cw = w * weight;
                    let Some(decl) = registry.get(id) else {
                        sum += cw;
                        continue;
                    };
                    let a = Args {
                        args,
                        keywords,
                        decl,
                    };
                    let cos = cos_view(a.t(0), wo);
                    sum += match decl.kind {
                        ClosureKind::MxLayer => {
                            stack.push((a.c(1), cw));
                            stack.push((a.c(0), cw));
                            Vec3::ZERO
                        }
                        ClosureKind::Reflection => {
                            cw * LobeKind::Reflection {
                                n: a.t(0),
                                eta: a.f(1),
                            }
                            .albedo(cos)
                        }
                        ClosureKind::MxDielectric if a.t(3) == Vec3::ZERO => {
                            cw * a.t(2) * fresnel_dielectric(cos, a.f(6))
                        }
                        ClosureKind::MxGeneralizedSchlick if a.t(3) == Vec3::ZERO => {
                            cw * a.t(2) * fresnel_generalized_schlick(cos, a.t(6), a.t(7), a.f(8))
                        }
                        ClosureKind::MxSheen => {
                            cw * (a.t(1) * sheen_albedo(cos, a.f(2))).clamp(Vec3::ZERO, Vec3::ONE)
                        }
                        ClosureKind::Emission
                        | ClosureKind::MxUniformEdf
                        | ClosureKind::Background
                        | ClosureKind::Holdout
                        | ClosureKind::Debug
                        | ClosureKind::OutputVariable => Vec3::ZERO,
                        _ => cw,
                    };
                }
            }
        }
        out.opacity_stack = stack;
        sum
    }
}
