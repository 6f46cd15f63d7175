//! The closure registry: every closure name a shader may call, with its positional parameter
//! layout and its keyword parameters.
//!
//! OSL leaves the closure set to the renderer (`ShadingSystem::register_closure`); a `.oso`
//! `closure` op names a closure that must be registered, or the shader fails to run. The
//! standard table here follows what OSL's own test programs register, so that printed closures
//! match OSL's testsuite output:
//!
//! * the legacy `stdosl.h` closures as `src/testshade/simplerend.cpp` registers them (`diffuse`
//!   and `phong` carry a `"label"` keyword there, the others none; `debug` and `holdout` too);
//! * the MaterialX closures as `src/testrender/shading.cpp` registers them (`"label"` on all but
//!   `layer` and `transparent_bsdf`; `"thinfilm_thickness"`/`"thinfilm_ior"` on the three
//!   microfacet ones; `"energy_compensation"` on `oren_nayar_diffuse_bsdf`);
//! * positional layouts from `stdosl.h` of OSL 1.14 (the `oslc` this project compiles with), e.g.
//!   the 4-argument `subsurface_bssrdf(N, albedo, radius, anisotropy)`;
//! * Nodal extras: legacy `subsurface(eta, g, mfp, albedo)`, `chiang_hair_bsdf`, `medium_vdf`
//!   (declared by `stdosl.h`, so shaders load) and 3Delight's `outputvariable(name, value)`.

use std::collections::HashMap;
use std::sync::{Arc, OnceLock};

/// Index of a closure in its [`ClosureRegistry`].
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ClosureId(pub u16);

/// The type of one closure parameter. Point, vector, normal and color are all `Triple`: OSL's
/// closure parameter matching only distinguishes them for printing, and prints them alike.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum ParamType {
    Float,
    Int,
    Triple,
    String,
    Closure,
}

/// What a closure means to the flattener. A registry entry added by an embedder with `Custom`
/// loads and prints but flattens to nothing (counted as unknown).
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ClosureKind {
    Emission,
    Background,
    Diffuse,
    OrenNayar,
    Translucent,
    Phong,
    Ward,
    Microfacet,
    Reflection,
    Refraction,
    Transparent,
    Debug,
    Holdout,
    OutputVariable,
    /// Legacy `subsurface(eta, g, mfp, albedo)`: no normal, so it cannot even fall back to a
    /// diffuse lobe; dropped and counted.
    Subsurface,
    MxOrenNayarDiffuse,
    MxBurleyDiffuse,
    MxDielectric,
    MxConductor,
    MxGeneralizedSchlick,
    MxTranslucent,
    MxTransparent,
    MxSubsurface,
    MxSheen,
    MxChiangHair,
    MxUniformEdf,
    MxAnisotropicVdf,
    MxMediumVdf,
    MxLayer,
    Custom,
}

/// One registered closure.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ClosureDecl {
    pub name: &'static str,
    /// Positional parameters, in call order.
    pub params: &'static [ParamType],
    /// Keyword parameters (`"key", value` after the positionals). Unset ones read as zero /
    /// empty string, because OSL zero-fills the closure's parameter struct before copying.
    pub keywords: &'static [(&'static str, ParamType)],
    pub kind: ClosureKind,
}

impl ClosureDecl {
    /// The slot of keyword `key` whose declared type is `ty`, if any. Both must match, as in
    /// OSL's `llvm_gen_keyword_fill` (name and type equivalence).
    pub fn keyword_slot(&self, key: &str, ty: ParamType) -> Option<usize> {
        self.keywords.iter().position(|&(k, t)| k == key && t == ty)
    }
}

/// Name → closure declaration. `standard()` is shared and immutable; build a custom one with
/// `standard_owned()` plus `register`.
#[derive(Clone, Debug)]
pub struct ClosureRegistry {
    decls: Vec<ClosureDecl>,
    by_name: HashMap<&'static str, ClosureId>,
}

use ParamType::{Closure as C, Float as F, Int as I, String as S, Triple as T};

const LABEL: &[(&str, ParamType)] = &[("label", S)];
const THINFILM_LABEL: &[(&str, ParamType)] =
    &[("thinfilm_thickness", F), ("thinfilm_ior", F), ("label", S)];

const fn decl(
    name: &'static str,
    params: &'static [ParamType],
    keywords: &'static [(&'static str, ParamType)],
    kind: ClosureKind,
) -> ClosureDecl {
    ClosureDecl {
        name,
        params,
        keywords,
        kind,
    }
}

/// The standard table. Order is the `ClosureId` order; append only, so ids stay stable.
const STANDARD: &[ClosureDecl] = &[
    decl("emission", &[], &[], ClosureKind::Emission),
    decl("background", &[], &[], ClosureKind::Background),
    decl("diffuse", &[T], LABEL, ClosureKind::Diffuse),
    decl("oren_nayar", &[T, F], &[], ClosureKind::OrenNayar),
    decl("translucent", &[T], &[], ClosureKind::Translucent),
    decl("phong", &[T, F], LABEL, ClosureKind::Phong),
    decl("ward", &[T, T, F, F], &[], ClosureKind::Ward),
    // microfacet(string distribution, N, U, xalpha, yalpha, eta, int refract)
    decl(
        "microfacet",
        &[S, T, T, F, F, F, I],
        &[],
        ClosureKind::Microfacet,
    ),
    // reflection(N) is a stdosl.h wrapper for reflection(N, 0.0), so only this one is emitted.
    decl("reflection", &[T, F], &[], ClosureKind::Reflection),
    decl("refraction", &[T, F], &[], ClosureKind::Refraction),
    decl("transparent", &[], &[], ClosureKind::Transparent),
    decl("debug", &[S], &[], ClosureKind::Debug),
    decl("holdout", &[], &[], ClosureKind::Holdout),
    decl("subsurface", &[F, F, T, T], &[], ClosureKind::Subsurface),
    // --- MaterialX (stdosl.h MATERIALX_CLOSURES) ---
    decl(
        "oren_nayar_diffuse_bsdf",
        &[T, T, F],
        &[("label", S), ("energy_compensation", I)],
        ClosureKind::MxOrenNayarDiffuse,
    ),
    decl(
        "burley_diffuse_bsdf",
        &[T, T, F],
        LABEL,
        ClosureKind::MxBurleyDiffuse,
    ),
    // dielectric_bsdf(N, U, reflection_tint, transmission_tint, roughness_x, roughness_y, ior,
    //                 distribution)
    decl(
        "dielectric_bsdf",
        &[T, T, T, T, F, F, F, S],
        THINFILM_LABEL,
        ClosureKind::MxDielectric,
    ),
    // conductor_bsdf(N, U, roughness_x, roughness_y, ior, extinction, distribution)
    decl(
        "conductor_bsdf",
        &[T, T, F, F, T, T, S],
        THINFILM_LABEL,
        ClosureKind::MxConductor,
    ),
    // generalized_schlick_bsdf(N, U, reflection_tint, transmission_tint, roughness_x,
    //                          roughness_y, f0, f90, exponent, distribution)
    decl(
        "generalized_schlick_bsdf",
        &[T, T, T, T, F, F, T, T, F, S],
        THINFILM_LABEL,
        ClosureKind::MxGeneralizedSchlick,
    ),
    decl(
        "translucent_bsdf",
        &[T, T],
        LABEL,
        ClosureKind::MxTranslucent,
    ),
    decl("transparent_bsdf", &[], &[], ClosureKind::MxTransparent),
    // subsurface_bssrdf(N, albedo, radius, anisotropy): the OSL >= 1.14 layout.
    decl(
        "subsurface_bssrdf",
        &[T, T, T, F],
        LABEL,
        ClosureKind::MxSubsurface,
    ),
    decl("sheen_bsdf", &[T, T, F], LABEL, ClosureKind::MxSheen),
    // chiang_hair_bsdf(N, curve_direction, tint_R, tint_TT, tint_TRT, ior, 3 longitudinal and
    //                  3 azimuthal roughnesses, cuticle_angle, absorption_coefficient)
    decl(
        "chiang_hair_bsdf",
        &[T, T, T, T, T, F, F, F, F, F, F, F, F, T],
        LABEL,
        ClosureKind::MxChiangHair,
    ),
    decl("uniform_edf", &[T], LABEL, ClosureKind::MxUniformEdf),
    decl(
        "anisotropic_vdf",
        &[T, T, F],
        LABEL,
        ClosureKind::MxAnisotropicVdf,
    ),
    // medium_vdf(albedo, transmission_depth, transmission_color, anisotropy, ior, int priority)
    decl(
        "medium_vdf",
        &[T, F, T, F, F, I],
        LABEL,
        ClosureKind::MxMediumVdf,
    ),
    decl("layer", &[C, C], &[], ClosureKind::MxLayer),
    // --- Nodal / 3Delight extras ---
    decl("outputvariable", &[S, T], &[], ClosureKind::OutputVariable),
];

impl ClosureRegistry {
    /// The shared standard registry (see the module docs for its contents).
    pub fn standard() -> Arc<ClosureRegistry> {
        static STD: OnceLock<Arc<ClosureRegistry>> = OnceLock::new();
        STD.get_or_init(|| Arc::new(Self::standard_owned())).clone()
    }

    /// A fresh copy of the standard table, to extend with [`register`](Self::register).
    pub fn standard_owned() -> ClosureRegistry {
        let mut r = ClosureRegistry {
            decls: Vec::new(),
            by_name: HashMap::new(),
        };
        for d in STANDARD {
            r.register(d.clone());
        }
        r
    }

    /// Adds `decl`, or replaces the declaration of the same name (keeping its id), as a
    /// renderer re-registering a closure would expect. Returns `None` past `u16::MAX` entries.
    pub fn register(&mut self, decl: ClosureDecl) -> Option<ClosureId> {
        if let Some(&id) = self.by_name.get(decl.name) {
            self.decls[id.0 as usize] = decl;
            return Some(id);
        }
        let id = ClosureId(u16::try_from(self.decls.len()).ok()?);
        self.by_name.insert(decl.name, id);
        self.decls.push(decl);
        Some(id)
    }

    pub fn lookup(&self, name: &str) -> Option<ClosureId> {
        self.by_name.get(name).copied()
    }

    /// The declaration of `id`. Panics on an id from another registry that is out of range;
    /// use [`get`](Self::get) where ids are untrusted.
    pub fn decl(&self, id: ClosureId) -> &ClosureDecl {
        &self.decls[id.0 as usize]
    }

    pub fn get(&self, id: ClosureId) -> Option<&ClosureDecl> {
        self.decls.get(id.0 as usize)
    }

    pub fn len(&self) -> usize {
        self.decls.len()
    }

    pub fn is_empty(&self) -> bool {
        self.decls.is_empty()
    }

    /// All declarations with their ids, in id order.
    pub fn iter(&self) -> impl Iterator<Item = (ClosureId, &ClosureDecl)> {
        self.decls
            .iter()
            .enumerate()
            .map(|(i, d)| (ClosureId(i as u16), d))
    }
}
