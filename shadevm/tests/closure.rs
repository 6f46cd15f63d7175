//! Closures: registry, arena construction rules, OSL's printed form, flattening.

use std::collections::BTreeMap;
use std::sync::Arc;

use glam::Vec3;
use nodal_shadevm::closure::describe::write_g;
use nodal_shadevm::closure::optics::fresnel_dielectric;
use nodal_shadevm::closure::{
    ClosureArena, ClosureArg, ClosureDecl, ClosureId, ClosureKind, ClosureRef, ClosureRegistry,
    Distribution, FlattenParams, Flattened, LobeKind, MicrofacetMode, ParamType,
};
use proptest::prelude::*;

fn reg() -> Arc<ClosureRegistry> {
    ClosureRegistry::standard()
}

fn id(name: &str) -> ClosureId {
    reg()
        .lookup(name)
        .unwrap_or_else(|| panic!("{name} not registered"))
}

fn s(x: &str) -> ClosureArg {
    ClosureArg::Str(Arc::from(x))
}

fn t(x: f32, y: f32, z: f32) -> ClosureArg {
    ClosureArg::Triple(Vec3::new(x, y, z))
}

fn f(x: f32) -> ClosureArg {
    ClosureArg::Float(x)
}

fn kw(k: &str, v: ClosureArg) -> (Arc<str>, ClosureArg) {
    (Arc::from(k), v)
}

const N: ClosureArg = ClosureArg::Triple(Vec3::Z);

fn comp(a: &mut ClosureArena, name: &str, args: &[ClosureArg]) -> ClosureRef {
    let r = a.component(id(name), Vec3::ONE, args, &[]);
    assert!(!r.is_null(), "{name} rejected");
    r
}

fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).abs().max_element() <= 1e-5 + 1e-4 * a.abs().max(b.abs()).max_element()
}

// ---------------------------------------------------------------------------------------------
// Registry

#[test]
fn registry_has_every_stdosl_closure() {
    let r = reg();
    for name in [
        "emission",
        "background",
        "diffuse",
        "oren_nayar",
        "translucent",
        "phong",
        "ward",
        "microfacet",
        "reflection",
        "refraction",
        "transparent",
        "debug",
        "holdout",
        "subsurface",
        "oren_nayar_diffuse_bsdf",
        "burley_diffuse_bsdf",
        "dielectric_bsdf",
        "conductor_bsdf",
        "generalized_schlick_bsdf",
        "translucent_bsdf",
        "transparent_bsdf",
        "subsurface_bssrdf",
        "sheen_bsdf",
        "chiang_hair_bsdf",
        "uniform_edf",
        "anisotropic_vdf",
        "medium_vdf",
        "layer",
        "outputvariable",
    ] {
        let i = r.lookup(name).unwrap_or_else(|| panic!("{name}"));
        assert_eq!(r.decl(i).name, name);
    }
    assert_eq!(r.lookup("no_such_closure"), None);
    let ids: std::collections::BTreeSet<_> = r.iter().map(|(i, _)| i).collect();
    assert_eq!(ids.len(), r.len());
}

#[test]
fn registry_layouts_match_stdosl() {
    use ParamType::*;
    let r = reg();
    let d = r.decl(id("microfacet"));
    assert_eq!(
        d.params,
        &[String, Triple, Triple, Float, Float, Float, Int]
    );
    assert!(d.keywords.is_empty());
    let d = r.decl(id("dielectric_bsdf"));
    assert_eq!(
        d.params,
        &[Triple, Triple, Triple, Triple, Float, Float, Float, String]
    );
    assert_eq!(
        d.keywords,
        &[
            ("thinfilm_thickness", Float),
            ("thinfilm_ior", Float),
            ("label", String)
        ]
    );
    assert_eq!(r.decl(id("conductor_bsdf")).params.len(), 7);
    assert_eq!(r.decl(id("generalized_schlick_bsdf")).params.len(), 10);
    assert_eq!(r.decl(id("chiang_hair_bsdf")).params.len(), 14);
    assert_eq!(r.decl(id("layer")).params, &[Closure, Closure]);
    assert_eq!(
        r.decl(id("subsurface_bssrdf")).params,
        &[Triple, Triple, Triple, Float]
    );
    assert_eq!(
        r.decl(id("medium_vdf")).params,
        &[Triple, Float, Triple, Float, Float, Int]
    );
    assert_eq!(r.decl(id("outputvariable")).params, &[String, Triple]);
    assert_eq!(r.decl(id("diffuse")).keywords, &[("label", String)]);
    assert_eq!(r.decl(id("emission")).params, &[] as &[ParamType]);
    assert_eq!(
        r.decl(id("oren_nayar_diffuse_bsdf"))
            .keyword_slot("energy_compensation", Int),
        Some(1)
    );
    assert_eq!(
        r.decl(id("oren_nayar_diffuse_bsdf"))
            .keyword_slot("energy_compensation", Float),
        None
    );
    assert_eq!(r.decl(id("sheen_bsdf")).kind, ClosureKind::MxSheen);
}

#[test]
fn registry_register_adds_and_replaces() {
    let mut r = ClosureRegistry::standard_owned();
    let n = r.len();
    let new = r
        .register(ClosureDecl {
            name: "my_glow",
            params: &[ParamType::Float],
            keywords: &[],
            kind: ClosureKind::Custom,
        })
        .unwrap();
    assert_eq!(new.0 as usize, n);
    let diff = r.lookup("diffuse").unwrap();
    let again = r
        .register(ClosureDecl {
            name: "diffuse",
            params: &[ParamType::Triple],
            keywords: &[],
            kind: ClosureKind::Diffuse,
        })
        .unwrap();
    assert_eq!(again, diff);
    assert!(r.decl(diff).keywords.is_empty());
    assert_eq!(r.len(), n + 1);
}

// ---------------------------------------------------------------------------------------------
// Arena

#[test]
fn null_rules() {
    let mut a = ClosureArena::new();
    assert!(ClosureRef::NULL.is_null());
    assert_eq!(ClosureRef::default(), ClosureRef::NULL);
    let d = comp(&mut a, "diffuse", &[N]);
    // zero weight: no component
    assert!(a.component(id("diffuse"), Vec3::ZERO, &[N], &[]).is_null());
    // mul
    assert!(a.mul(ClosureRef::NULL, Vec3::splat(2.0)).is_null());
    assert!(a.mul(d, Vec3::ZERO).is_null());
    assert_eq!(
        a.mul(d, Vec3::ONE),
        d,
        "a weight of one returns the closure itself"
    );
    let m = a.mul(d, Vec3::new(0.0, 1.0, 0.0));
    assert!(!m.is_null(), "a partly zero weight still scales");
    // add
    assert_eq!(a.add(ClosureRef::NULL, d), d);
    assert_eq!(a.add(d, ClosureRef::NULL), d);
    assert!(a.add(ClosureRef::NULL, ClosureRef::NULL).is_null());
    assert!(a.describe(ClosureRef::NULL, &reg()).is_empty());
    let fl = a.flatten(ClosureRef::NULL, &reg());
    assert!(fl.lobes.is_empty() && fl.emission == Vec3::ZERO);
}

#[test]
fn bad_arguments_give_null_not_panic() {
    let mut a = ClosureArena::new();
    let r = reg();
    assert!(a.component(id("diffuse"), Vec3::ONE, &[], &[]).is_null());
    assert!(
        a.component(id("diffuse"), Vec3::ONE, &[f(1.0)], &[])
            .is_null()
    );
    assert!(
        a.component(id("diffuse"), Vec3::ONE, &[N, N], &[])
            .is_null()
    );
    assert!(a.component(ClosureId(60000), Vec3::ONE, &[], &[]).is_null());
    // a closure argument this arena never made
    let stale = {
        let mut other = ClosureArena::new();
        let mut c = ClosureRef::NULL;
        for _ in 0..10 {
            let e = comp(&mut other, "emission", &[]);
            c = other.add(c, e);
        }
        c
    };
    assert!(
        a.component(
            id("layer"),
            Vec3::ONE,
            &[ClosureArg::Closure(stale), ClosureArg::Closure(stale)],
            &[]
        )
        .is_null()
    );
    assert_eq!(a.stats().rejected, 5);
    assert!(a.mul(stale, Vec3::splat(2.0)).is_null());
    assert!(a.add(stale, stale).is_null());
    // int promotes to float
    let p = a.component(id("phong"), Vec3::ONE, &[N, ClosureArg::Int(20)], &[]);
    assert_eq!(
        a.describe(p, &r),
        "(1, 1, 1) * phong ((0, 0, 1), 20, \"label\", \"\")"
    );
    a.clear();
    assert!(a.is_empty());
    assert_eq!(a.stats().rejected, 0);
}

#[test]
fn typed_components_equal_checked_ones() {
    let r = reg();
    let mut a = ClosureArena::new();
    let cases: [(&str, Vec<ClosureArg>); 3] = [
        ("diffuse", vec![N]),
        (
            "microfacet",
            vec![
                s("ggx"),
                N,
                t(1.0, 0.0, 0.0),
                f(0.3),
                f(0.3),
                f(1.5),
                ClosureArg::Int(0),
            ],
        ),
        ("emission", vec![]),
    ];
    for (name, args) in &cases {
        let w = Vec3::new(0.5, 1.0, 2.0);
        let checked = a.component(id(name), w, args, &[]);
        let typed = a.component_typed(id(name), w, args.iter().cloned());
        assert!(!typed.is_null(), "{name}");
        assert_eq!(a.describe(typed, &r), a.describe(checked, &r), "{name}");
    }
    assert!(a.component_typed(id("diffuse"), Vec3::ZERO, [N]).is_null());
    assert_eq!(a.stats().rejected, 0);
    // What does not fit is rejected and counted, and leaves no arguments behind.
    let before = a.len();
    assert!(a.component_typed(id("diffuse"), Vec3::ONE, []).is_null());
    assert!(
        a.component_typed(id("diffuse"), Vec3::ONE, [f(1.0)])
            .is_null()
    );
    assert!(
        a.component_typed(id("diffuse"), Vec3::ONE, [N, N])
            .is_null()
    );
    assert!(a.component_typed(ClosureId(60000), Vec3::ONE, []).is_null());
    // A closure argument this arena never made.
    let mut other = ClosureArena::new();
    let mut far = ClosureRef::NULL;
    for _ in 0..20 {
        let e = comp(&mut other, "emission", &[]);
        far = other.add(far, e);
    }
    let stale = ClosureArg::Closure(far);
    assert!(
        a.component_typed(id("layer"), Vec3::ONE, [stale.clone(), stale])
            .is_null()
    );
    assert_eq!(a.stats().rejected, 5);
    assert_eq!(a.len(), before);
    let d = a.component_typed(id("diffuse"), Vec3::ONE, [N]);
    assert_eq!(
        a.describe(d, &r),
        "(1, 1, 1) * diffuse ((0, 0, 1), \"label\", \"\")"
    );
}

#[test]
fn weights_multiply_down_the_tree() {
    let mut a = ClosureArena::new();
    let r = reg();
    let d = a.component(id("diffuse"), Vec3::new(1.0, 2.0, 4.0), &[N], &[]);
    let m1 = a.mul(d, Vec3::splat(0.5));
    let m2 = a.mul(m1, Vec3::new(2.0, 3.0, 0.25));
    let e = comp(&mut a, "emission", &[]);
    let e = a.mul(e, Vec3::splat(3.0));
    let sum = a.add(m2, e);
    let sum = a.mul(sum, Vec3::splat(2.0));
    let fl = a.flatten(sum, &r);
    assert_eq!(fl.lobes.len(), 1);
    assert_eq!(fl.lobes[0].weight, Vec3::new(2.0, 6.0, 1.0));
    assert_eq!(fl.lobes[0].kind, LobeKind::Diffuse { n: Vec3::Z });
    assert_eq!(fl.emission, Vec3::splat(6.0));
    assert_eq!(
        a.describe(sum, &r),
        "(2, 6, 1) * diffuse ((0, 0, 1), \"label\", \"\")\n\t+ (6, 6, 6) * emission ()"
    );
}

#[test]
fn keywords_last_wins_unknown_ignored() {
    let mut a = ClosureArena::new();
    let r = reg();
    let c = a.component(
        id("diffuse"),
        Vec3::ONE,
        &[N],
        &[
            kw("label", s("first")),
            kw("label", s("second")),
            kw("bogus", f(1.0)),
            kw("label", f(3.0)),
        ],
    );
    assert_eq!(
        a.describe(c, &r),
        "(1, 1, 1) * diffuse ((0, 0, 1), \"label\", \"second\")"
    );
    assert_eq!(
        a.stats().ignored_keywords,
        2,
        "unknown key, and label of the wrong type"
    );
    // "label" is accepted by closures that do not declare it, and not printed
    let e = a.component(id("emission"), Vec3::ONE, &[], &[kw("label", s("L"))]);
    assert_eq!(a.describe(e, &r), "(1, 1, 1) * emission ()");
    assert_eq!(a.stats().ignored_keywords, 2);
    let both = a.add(c, e);
    let fl = a.flatten(both, &r);
    assert_eq!(fl.unknown.ignored_keywords, 2);
}

// ---------------------------------------------------------------------------------------------
// describe(): OSL's printf "%s"

/// testsuite/closure/test.osl, step by step, against the `"\n\t+ "` format of
/// liboslexec/closure.cpp print_closure and testshade's registration (diffuse and phong carry
/// a "label" keyword).
#[test]
fn describe_matches_osl_testsuite_closure() {
    let mut a = ClosureArena::new();
    let r = reg();
    let d = a.component(
        id("diffuse"),
        Vec3::ONE,
        &[N],
        &[kw("label", s("first")), kw("label", s("second"))],
    );
    let mut ci = a.mul(d, Vec3::splat(0.5));
    assert_eq!(
        a.describe(ci, &r),
        "(0.5, 0.5, 0.5) * diffuse ((0, 0, 1), \"label\", \"second\")"
    );

    let p = a.component(
        id("phong"),
        Vec3::ONE,
        &[N, f(20.0)],
        &[kw("label", s("one"))],
    );
    let spec = a.mul(p, Vec3::splat(0.5));
    ci = a.add(ci, spec);
    assert_eq!(
        a.describe(ci, &r),
        "(0.5, 0.5, 0.5) * diffuse ((0, 0, 1), \"label\", \"second\")\n\
         \t+ (0.5, 0.5, 0.5) * phong ((0, 0, 1), 20, \"label\", \"one\")"
    );

    let opacity = Vec3::splat(0.5);
    let tr = comp(&mut a, "transparent", &[]);
    let lhs = a.mul(ci, opacity);
    let rhs = a.mul(tr, Vec3::ONE - opacity);
    ci = a.add(lhs, rhs);
    let e = comp(&mut a, "emission", &[]);
    ci = a.add(ci, e);
    let dbg = comp(&mut a, "debug", &[s("MyAOV")]);
    let dbg = a.mul(dbg, Vec3::splat(0.25));
    ci = a.add(ci, dbg);
    let h = comp(&mut a, "holdout", &[]);
    let h = a.mul(h, Vec3::splat(0.5));
    ci = a.add(ci, h);
    assert_eq!(
        a.describe(ci, &r),
        "(0.25, 0.25, 0.25) * diffuse ((0, 0, 1), \"label\", \"second\")\n\
         \t+ (0.25, 0.25, 0.25) * phong ((0, 0, 1), 20, \"label\", \"one\")\n\
         \t+ (0.5, 0.5, 0.5) * transparent ()\n\
         \t+ (1, 1, 1) * emission ()\n\
         \t+ (0.25, 0.25, 0.25) * debug (\"MyAOV\")\n\
         \t+ (0.5, 0.5, 0.5) * holdout ()"
    );

    let fl = a.flatten(ci, &r);
    assert_eq!(fl.lobes.len(), 2);
    assert_eq!(fl.lobes[0].weight, Vec3::splat(0.25));
    assert_eq!(
        fl.lobes[1].kind,
        LobeKind::Phong {
            n: Vec3::Z,
            exponent: 20.0
        }
    );
    assert_eq!(fl.transparency, Vec3::splat(0.5));
    assert_eq!(fl.emission, Vec3::ONE);
    assert_eq!(fl.holdout, Vec3::splat(0.5));
    assert_eq!(fl.debug, vec![(Arc::from("MyAOV"), Vec3::splat(0.25))]);
}

/// The keyword half of testsuite/closure-parameters: every keyword type prints as
/// `"key", value`, after the positionals, in declaration order.
#[test]
fn describe_parameter_types() {
    use ParamType::*;
    let mut r = ClosureRegistry::standard_owned();
    let pt = r
        .register(ClosureDecl {
            name: "parameter_test",
            params: &[Int, Float, Triple, Triple, String],
            keywords: &[
                ("int_key", Int),
                ("float_key", Float),
                ("color_key", Triple),
                ("vector_key", Triple),
                ("string_key", String),
            ],
            kind: ClosureKind::Custom,
        })
        .unwrap();
    let r = Arc::new(r);
    let mut a = ClosureArena::with_registry(r.clone());
    let c = a.component(
        pt,
        Vec3::ONE,
        &[
            ClosureArg::Int(30),
            f(31.0),
            t(32.0, 33.0, 34.0),
            t(35.0, 36.0, 37.0),
            s("testString"),
        ],
        &[
            kw("int_key", ClosureArg::Int(38)),
            kw("float_key", f(39.0)),
            kw("color_key", t(40.0, 41.0, 42.0)),
            kw("vector_key", t(43.0, 44.0, 45.0)),
            kw("string_key", s("keywordTestString")),
        ],
    );
    assert_eq!(
        a.describe(c, &r),
        "(1, 1, 1) * parameter_test (30, 31, (32, 33, 34), (35, 36, 37), \"testString\", \
         \"int_key\", 38, \"float_key\", 39, \"color_key\", (40, 41, 42), \"vector_key\", \
         (43, 44, 45), \"string_key\", \"keywordTestString\")"
    );
    // unset keywords print zero values, as OSL's zero-filled parameter struct does
    let c = a.component(
        pt,
        Vec3::ONE,
        &[
            ClosureArg::Int(0),
            f(0.0),
            t(0.0, 0.0, 0.3),
            t(0.2, 0.0, 0.0),
            s("0.000000"),
        ],
        &[],
    );
    assert_eq!(
        a.describe(c, &r),
        "(1, 1, 1) * parameter_test (0, 0, (0, 0, 0.3), (0.2, 0, 0), \"0.000000\", \
         \"int_key\", 0, \"float_key\", 0, \"color_key\", (0, 0, 0), \"vector_key\", (0, 0, 0), \
         \"string_key\", \"\")"
    );
    // a custom closure flattens to nothing, counted
    let fl = a.flatten(c, &r);
    assert!(fl.lobes.is_empty());
    assert_eq!(fl.unknown.custom, 1);
}

#[test]
fn describe_materialx_and_nested_layer() {
    let mut a = ClosureArena::new();
    let r = reg();
    let coat = a.component(
        id("dielectric_bsdf"),
        Vec3::ONE,
        &[
            N,
            t(1.0, 0.0, 0.0),
            t(1.0, 1.0, 1.0),
            t(0.0, 0.0, 0.0),
            f(0.1),
            f(0.1),
            f(1.5),
            s("ggx"),
        ],
        &[kw("thinfilm_thickness", f(10.0)), kw("label", s("coat"))],
    );
    let base = a.component(
        id("burley_diffuse_bsdf"),
        Vec3::ONE,
        &[N, t(0.8, 0.5, 0.25), f(0.5)],
        &[],
    );
    let base = a.mul(base, Vec3::splat(0.5));
    let l = a.component(
        id("layer"),
        Vec3::ONE,
        &[ClosureArg::Closure(coat), ClosureArg::Closure(base)],
        &[],
    );
    assert_eq!(
        a.describe(l, &r),
        "(1, 1, 1) * layer ((1, 1, 1) * dielectric_bsdf ((0, 0, 1), (1, 0, 0), (1, 1, 1), \
         (0, 0, 0), 0.1, 0.1, 1.5, \"ggx\", \"thinfilm_thickness\", 10, \"thinfilm_ior\", 0, \
         \"label\", \"coat\"), (0.5, 0.5, 0.5) * burley_diffuse_bsdf ((0, 0, 1), (0.8, 0.5, 0.25), \
         0.5, \"label\", \"\"))"
    );
    let empty_top = a.component(
        id("layer"),
        Vec3::ONE,
        &[
            ClosureArg::Closure(ClosureRef::NULL),
            ClosureArg::Closure(base),
        ],
        &[],
    );
    assert!(
        a.describe(empty_top, &r)
            .starts_with("(1, 1, 1) * layer (, (0.5, 0.5, 0.5) * burley")
    );
}

#[test]
fn float_printing_is_cpp_ostream_g() {
    let cases: &[(f64, &str)] = &[
        (0.5, "0.5"),
        (20.0, "20"),
        (f64::from(std::f32::consts::FRAC_PI_2), "1.5708"),
        (f64::from(0.1f32), "0.1"),
        (1.0 / 3.0, "0.333333"),
        (2.0 / 3.0, "0.666667"),
        (0.0001, "0.0001"),
        (0.00001, "1e-05"),
        (123456.0, "123456"),
        (1234567.0, "1.23457e+06"),
        (1e6, "1e+06"),
        (999999.5, "1e+06"),
        (9.9999995, "10"),
        (123456789.0, "1.23457e+08"),
        (1e-300, "1e-300"),
        (-2.5, "-2.5"),
        (0.0, "0"),
        (-0.0, "-0"),
        (f64::INFINITY, "inf"),
        (f64::NEG_INFINITY, "-inf"),
        (f64::NAN, "nan"),
        (100.0, "100"),
        (0.30000001192092896, "0.3"),
    ];
    for &(x, want) in cases {
        let mut got = String::new();
        write_g(&mut got, x);
        assert_eq!(got, want, "{x:e}");
    }
}

// ---------------------------------------------------------------------------------------------
// flatten()

#[test]
fn flatten_emission_background_aovs() {
    let mut a = ClosureArena::new();
    let r = reg();
    let e = a.component(id("emission"), Vec3::splat(2.0), &[], &[]);
    let edf = comp(&mut a, "uniform_edf", &[t(1.0, 2.0, 3.0)]);
    let edf = a.mul(edf, Vec3::splat(0.5));
    let bg = a.component(id("background"), Vec3::new(0.1, 0.2, 0.3), &[], &[]);
    let ov = comp(&mut a, "outputvariable", &[s("albedo"), t(0.5, 1.0, 2.0)]);
    let ov = a.mul(ov, Vec3::splat(2.0));
    let ov2 = comp(&mut a, "outputvariable", &[s("albedo"), t(1.0, 1.0, 1.0)]);
    let ov3 = comp(&mut a, "outputvariable", &[s("mask"), t(1.0, 0.0, 0.0)]);
    let tb = a.component(id("transparent_bsdf"), Vec3::splat(0.25), &[], &[]);
    let mut ci = ClosureRef::NULL;
    for c in [e, edf, bg, ov, ov2, ov3, tb] {
        ci = a.add(ci, c);
    }
    let fl = a.flatten(ci, &r);
    assert_eq!(fl.emission, Vec3::new(2.5, 3.0, 3.5));
    assert_eq!(fl.background, Vec3::new(0.1, 0.2, 0.3));
    assert_eq!(fl.transparency, Vec3::splat(0.25));
    assert_eq!(
        fl.aovs,
        vec![
            (Arc::from("albedo"), Vec3::new(2.0, 3.0, 5.0)),
            (Arc::from("mask"), Vec3::X)
        ]
    );
    assert!(fl.lobes.is_empty());
    assert_eq!(fl.unknown, Default::default());
}

#[test]
fn flatten_lobe_kinds() {
    let mut a = ClosureArena::new();
    let r = reg();
    let u = t(1.0, 0.0, 0.0);
    let parts = [
        comp(&mut a, "oren_nayar", &[N, f(0.3)]),
        comp(&mut a, "translucent", &[N]),
        comp(&mut a, "ward", &[N, u.clone(), f(0.1), f(0.2)]),
        comp(&mut a, "reflection", &[N, f(0.0)]),
        comp(&mut a, "refraction", &[N, f(1.5)]),
        comp(
            &mut a,
            "microfacet",
            &[
                s("beckmann"),
                N,
                u.clone(),
                f(0.2),
                f(0.3),
                f(1.5),
                ClosureArg::Int(2),
            ],
        ),
        comp(
            &mut a,
            "microfacet",
            &[
                s("default"),
                N,
                u.clone(),
                f(0.2),
                f(0.2),
                f(1.5),
                ClosureArg::Int(1),
            ],
        ),
        a.component(
            id("oren_nayar_diffuse_bsdf"),
            Vec3::ONE,
            &[N, t(0.5, 0.5, 0.5), f(0.4)],
            &[kw("energy_compensation", ClosureArg::Int(1))],
        ),
        // another normal, or it would merge with the `translucent` lobe above
        comp(
            &mut a,
            "translucent_bsdf",
            &[t(0.0, 1.0, 0.0), t(0.2, 0.4, 0.6)],
        ),
        comp(&mut a, "sheen_bsdf", &[N, t(1.0, 0.5, 0.0), f(0.3)]),
        comp(
            &mut a,
            "conductor_bsdf",
            &[
                N,
                u.clone(),
                f(0.1),
                f(0.1),
                t(0.2, 0.9, 1.1),
                t(3.9, 2.4, 2.2),
                s("ggx"),
            ],
        ),
        a.component(
            id("generalized_schlick_bsdf"),
            Vec3::ONE,
            &[
                N,
                u,
                t(1.0, 1.0, 1.0),
                t(0.0, 0.0, 0.0),
                f(0.2),
                f(0.2),
                t(0.04, 0.04, 0.04),
                t(1.0, 1.0, 1.0),
                f(5.0),
                s("ggx"),
            ],
            &[
                kw("thinfilm_thickness", f(500.0)),
                kw("thinfilm_ior", f(1.3)),
            ],
        ),
    ];
    let mut ci = ClosureRef::NULL;
    for p in parts {
        assert!(!p.is_null());
        ci = a.add(ci, p);
    }
    let fl = a.flatten(ci, &r);
    let names: Vec<_> = fl.lobes.iter().map(|l| l.kind.name()).collect();
    assert_eq!(
        names,
        [
            "oren_nayar",
            "translucent",
            "ward",
            "reflection",
            "refraction",
            "microfacet",
            "microfacet",
            "oren_nayar",
            "translucent",
            "sheen",
            "conductor",
            "generalized_schlick"
        ]
    );
    match fl.lobes[5].kind {
        LobeKind::Microfacet {
            distribution,
            mode,
            alpha_x,
            alpha_y,
            ..
        } => {
            assert_eq!(
                (distribution, mode),
                (Distribution::Beckmann, MicrofacetMode::Both)
            );
            assert_eq!((alpha_x, alpha_y), (0.2, 0.3));
        }
        k => panic!("{k:?}"),
    }
    match fl.lobes[6].kind {
        LobeKind::Microfacet {
            distribution, mode, ..
        } => {
            assert_eq!(
                (distribution, mode),
                (Distribution::Beckmann, MicrofacetMode::Refract)
            );
        }
        k => panic!("{k:?}"),
    }
    assert_eq!(
        fl.lobes[7].kind,
        LobeKind::OrenNayar {
            n: Vec3::Z,
            sigma: 0.4,
            energy_compensation: true
        }
    );
    assert_eq!(
        fl.lobes[7].weight,
        Vec3::splat(0.5),
        "albedo folds into the weight"
    );
    assert_eq!(fl.lobes[8].weight, Vec3::new(0.2, 0.4, 0.6));
    assert_eq!(fl.lobes[9].weight, Vec3::new(1.0, 0.5, 0.0));
    match fl.lobes[11].kind {
        LobeKind::GeneralizedSchlick {
            thin_film,
            exponent,
            ..
        } => {
            assert_eq!(
                (thin_film.thickness, thin_film.ior, exponent),
                (500.0, 1.3, 5.0)
            );
        }
        k => panic!("{k:?}"),
    }
    assert!(fl.warnings.is_empty());
    assert_eq!(fl.unknown, Default::default());
}

#[test]
fn unknown_distribution_is_ggx_with_one_warning() {
    let mut a = ClosureArena::new();
    let r = reg();
    let mut ci = ClosureRef::NULL;
    for i in 0..3 {
        let m = comp(
            &mut a,
            "microfacet",
            &[
                s("ashikhmin"),
                N,
                t(0.0, 0.0, 0.0),
                f(0.1 + i as f32),
                f(0.1),
                f(1.5),
                ClosureArg::Int(0),
            ],
        );
        ci = a.add(ci, m);
    }
    let fl = a.flatten(ci, &r);
    assert_eq!(fl.lobes.len(), 3);
    for l in &fl.lobes {
        assert!(matches!(
            l.kind,
            LobeKind::Microfacet {
                distribution: Distribution::Ggx,
                mode: MicrofacetMode::Reflect,
                ..
            }
        ));
    }
    assert_eq!(fl.warnings.len(), 1, "{:?}", fl.warnings);
    assert!(fl.warnings[0].contains("ashikhmin"));
}

#[test]
fn unsupported_closures_are_counted() {
    let mut a = ClosureArena::new();
    let r = reg();
    let sss = comp(
        &mut a,
        "subsurface_bssrdf",
        &[N, t(0.8, 0.4, 0.2), t(1.0, 0.5, 0.25), f(0.0)],
    );
    let legacy = comp(
        &mut a,
        "subsurface",
        &[f(1.3), f(0.0), t(1.0, 1.0, 1.0), t(0.5, 0.5, 0.5)],
    );
    let vdf = comp(
        &mut a,
        "anisotropic_vdf",
        &[t(0.5, 0.5, 0.5), t(1.0, 1.0, 1.0), f(0.0)],
    );
    let mvdf = comp(
        &mut a,
        "medium_vdf",
        &[
            t(0.5, 0.5, 0.5),
            f(1.0),
            t(1.0, 1.0, 1.0),
            f(0.0),
            f(1.5),
            ClosureArg::Int(0),
        ],
    );
    let hair_args: Vec<ClosureArg> = vec![
        N,
        t(0.0, 1.0, 0.0),
        t(1.0, 1.0, 1.0),
        t(1.0, 1.0, 1.0),
        t(1.0, 1.0, 1.0),
        f(1.55),
        f(0.1),
        f(0.1),
        f(0.1),
        f(0.1),
        f(0.1),
        f(0.1),
        f(0.5),
        t(0.2, 0.3, 0.4),
    ];
    let hair = comp(&mut a, "chiang_hair_bsdf", &hair_args);
    let mut ci = ClosureRef::NULL;
    for c in [sss, legacy, vdf, mvdf, hair] {
        ci = a.add(ci, c);
    }
    let fl = a.flatten(ci, &r);
    assert_eq!(fl.unknown.unsupported, 5);
    assert_eq!(
        fl.lobes.len(),
        1,
        "only subsurface_bssrdf falls back to a lobe"
    );
    assert_eq!(fl.lobes[0].kind, LobeKind::Diffuse { n: Vec3::Z });
    assert_eq!(fl.lobes[0].weight, Vec3::new(0.8, 0.4, 0.2));
}

#[test]
fn layer_attenuates_the_base() {
    let mut a = ClosureArena::new();
    let r = reg();
    let base = comp(&mut a, "diffuse", &[N]);
    let clear_coat = |a: &mut ClosureArena, tt: f32| {
        comp(
            a,
            "dielectric_bsdf",
            &[
                N,
                t(0.0, 0.0, 0.0),
                t(1.0, 1.0, 1.0),
                t(tt, tt, tt),
                f(0.05),
                f(0.05),
                f(1.5),
                s("ggx"),
            ],
        )
    };
    let layer = |a: &mut ClosureArena, top: ClosureRef, base: ClosureRef| {
        a.component(
            id("layer"),
            Vec3::ONE,
            &[ClosureArg::Closure(top), ClosureArg::Closure(base)],
            &[],
        )
    };

    // A reflective coat at normal incidence hides F(0) = 0.04 of the base.
    let coat = clear_coat(&mut a, 0.0);
    let l = layer(&mut a, coat, base);
    let fl = a.flatten(l, &r);
    assert_eq!(fl.lobes.len(), 2);
    assert_eq!(fl.lobes[0].kind.name(), "dielectric");
    assert_eq!(fl.lobes[0].weight, Vec3::ONE);
    let f0 = fresnel_dielectric(1.0, 1.5);
    assert!((f0 - 0.04).abs() < 1e-6);
    assert!(close(fl.lobes[1].weight, Vec3::splat(1.0 - f0)));

    // With a view direction the albedo is the Fresnel term at that angle.
    let wo = Vec3::new(0.8, 0.0, 0.6);
    let params = FlattenParams {
        wo: Some(wo),
        ..FlattenParams::default()
    };
    let mut out = Flattened::new();
    a.flatten_with(l, &r, &params, &mut out);
    assert!(close(
        out.lobes[1].weight,
        Vec3::splat(1.0 - fresnel_dielectric(0.6, 1.5))
    ));

    // A transmissive coat is opaque: the base is gone.
    let glass = clear_coat(&mut a, 1.0);
    let l = layer(&mut a, glass, base);
    let fl = a.flatten(l, &r);
    assert_eq!(fl.lobes.len(), 1);

    // An ordinary BSDF on top is opaque in proportion to its weight.
    let top = comp(&mut a, "diffuse", &[t(0.0, 1.0, 0.0)]);
    let top = a.mul(top, Vec3::new(0.25, 0.5, 1.0));
    let l = layer(&mut a, top, base);
    let l = a.mul(l, Vec3::splat(2.0));
    let fl = a.flatten(l, &r);
    assert_eq!(fl.lobes[0].weight, Vec3::new(0.5, 1.0, 2.0));
    assert_eq!(
        fl.lobes.len(),
        2,
        "the blue channel is fully hidden, the others are not"
    );
    assert_eq!(fl.lobes[1].weight, Vec3::new(1.5, 1.0, 0.0));

    // Sheen over diffuse: base scaled by 1 − albedo·fit; emission in the top hides nothing.
    let sheen = comp(&mut a, "sheen_bsdf", &[N, t(1.0, 1.0, 1.0), f(0.5)]);
    let glow = comp(&mut a, "emission", &[]);
    let top = a.add(sheen, glow);
    let l = layer(&mut a, top, base);
    let fl = a.flatten(l, &r);
    let sheen_albedo = nodal_shadevm::closure::optics::sheen_albedo(1.0, 0.5);
    assert!(sheen_albedo > 0.0 && sheen_albedo < 1.0);
    assert_eq!(fl.emission, Vec3::ONE);
    assert!(close(fl.lobes[1].weight, Vec3::splat(1.0 - sheen_albedo)));

    // Nested layers: the inner layer's opacity is its top's plus its base's.
    let inner = layer(&mut a, coat, base);
    let outer_base = comp(&mut a, "translucent", &[N]);
    let l = layer(&mut a, inner, outer_base);
    let fl = a.flatten(l, &r);
    assert_eq!(
        fl.lobes.len(),
        2,
        "diffuse under the coat is opaque, so the translucent is gone"
    );

    // Null top: the base is untouched; null base: only the top.
    let l = layer(&mut a, ClosureRef::NULL, base);
    assert_eq!(a.flatten(l, &r).lobes[0].weight, Vec3::ONE);
    let l = layer(&mut a, coat, ClosureRef::NULL);
    assert_eq!(a.flatten(l, &r).lobes.len(), 1);
}

#[test]
fn albedo_estimates() {
    let refl = LobeKind::Reflection {
        n: Vec3::Z,
        eta: 0.0,
    };
    assert_eq!(refl.albedo(0.5), Vec3::ONE, "eta 0: no Fresnel");
    let refl = LobeKind::Reflection {
        n: Vec3::Z,
        eta: 1.5,
    };
    assert!((refl.albedo(1.0).x - 0.04).abs() < 1e-6);
    let refr = LobeKind::Refraction {
        n: Vec3::Z,
        eta: 1.5,
    };
    assert!((refr.albedo(1.0).x - 0.96).abs() < 1e-6);
    let mf = |mode| LobeKind::Microfacet {
        distribution: Distribution::Ggx,
        n: Vec3::Z,
        u: Vec3::ZERO,
        alpha_x: 0.1,
        alpha_y: 0.1,
        eta: 1.5,
        mode,
    };
    assert!((mf(MicrofacetMode::Reflect).albedo(1.0).x - 0.04).abs() < 1e-6);
    assert!((mf(MicrofacetMode::Refract).albedo(1.0).x - 0.96).abs() < 1e-6);
    assert_eq!(mf(MicrofacetMode::Both).albedo(1.0), Vec3::ONE);
    assert_eq!(LobeKind::Diffuse { n: Vec3::Z }.albedo(0.3), Vec3::ONE);
    let gold = LobeKind::Conductor {
        distribution: Distribution::Ggx,
        n: Vec3::Z,
        u: Vec3::ZERO,
        alpha_x: 0.1,
        alpha_y: 0.1,
        ior: Vec3::new(0.18, 0.42, 1.37),
        extinction: Vec3::new(3.42, 2.35, 1.77),
        thin_film: Default::default(),
    };
    let g = gold.albedo(1.0);
    assert!(g.x > g.z && g.x > 0.8 && g.z < 0.5, "{g}");
    // normal-incidence conductor Fresnel: ((n-1)^2 + k^2) / ((n+1)^2 + k^2)
    let n = 0.18f32;
    let k = 3.42f32;
    let want = ((n - 1.0).powi(2) + k * k) / ((n + 1.0).powi(2) + k * k);
    assert!((g.x - want).abs() < 1e-4, "{} vs {want}", g.x);
}

#[test]
fn identical_lobes_merge_and_the_cap_drops_the_weakest() {
    let mut a = ClosureArena::new();
    let r = reg();
    let d = comp(&mut a, "diffuse", &[N]);
    let ci = a.add(d, d);
    let fl = a.flatten(ci, &r);
    assert_eq!(fl.lobes.len(), 1);
    assert_eq!(fl.lobes[0].weight, Vec3::splat(2.0));
    assert_eq!(fl.unknown.merged_lobes, 1);

    let mut ci = ClosureRef::NULL;
    for i in 0..100 {
        let p = comp(&mut a, "phong", &[N, f(i as f32)]);
        let p = a.mul(p, Vec3::splat(1.0 + i as f32));
        ci = a.add(ci, p);
    }
    let fl = a.flatten(ci, &r);
    assert_eq!(fl.lobes.len(), 64);
    assert_eq!(fl.unknown.dropped_lobes, 36);
    let min = fl
        .lobes
        .iter()
        .map(|l| l.weight.x)
        .fold(f32::INFINITY, f32::min);
    assert_eq!(min, 37.0, "the 64 strongest lobes survive");

    let params = FlattenParams {
        max_lobes: 4,
        ..FlattenParams::default()
    };
    let mut out = Flattened::new();
    a.flatten_with(ci, &r, &params, &mut out);
    assert_eq!(out.lobes.len(), 4);
}

#[test]
fn non_finite_weights_are_dropped() {
    let mut a = ClosureArena::new();
    let r = reg();
    let d = comp(&mut a, "diffuse", &[N]);
    let bad = a.mul(d, Vec3::new(f32::NAN, 1.0, 1.0));
    let e = a.component(id("emission"), Vec3::splat(f32::INFINITY), &[], &[]);
    let ci = a.add(bad, e);
    let ci = a.add(ci, d);
    let fl = a.flatten(ci, &r);
    assert_eq!(fl.unknown.non_finite, 2);
    assert_eq!(fl.lobes.len(), 1);
    assert_eq!(fl.emission, Vec3::ZERO);
    assert!(a.describe(bad, &r).starts_with("(nan, 1, 1) * diffuse"));
}

#[test]
fn flatten_into_reuses_and_resets() {
    let mut a = ClosureArena::new();
    let r = reg();
    let mut out = Flattened::new();
    let d = comp(&mut a, "diffuse", &[N]);
    let e = comp(&mut a, "emission", &[]);
    let ci = a.add(d, e);
    a.flatten_into(ci, &r, &mut out);
    assert_eq!(out.lobes.len(), 1);
    assert_eq!(out.emission, Vec3::ONE);
    a.clear();
    let h = comp(&mut a, "holdout", &[]);
    a.flatten_into(h, &r, &mut out);
    assert!(out.lobes.is_empty());
    assert_eq!(out.emission, Vec3::ZERO);
    assert_eq!(out.holdout, Vec3::ONE);
}

// ---------------------------------------------------------------------------------------------
// Deep and shared trees

#[test]
fn hundred_thousand_nested_adds() {
    let mut a = ClosureArena::new();
    let r = reg();
    let n = 100_000;
    // left-deep: Ci = Ci + emission * w, as a shader loop writes it
    let mut ci = ClosureRef::NULL;
    for _ in 0..n {
        let e = a.component(id("emission"), Vec3::splat(0.5), &[], &[]);
        ci = a.add(ci, e);
    }
    let fl = a.flatten(ci, &r);
    assert_eq!(fl.emission, Vec3::splat(0.5 * n as f32));
    // right-deep, with a diffuse at the bottom of a long mul chain
    let mut c = comp(&mut a, "diffuse", &[N]);
    for _ in 0..n {
        c = a.mul(c, Vec3::splat(1.0001));
    }
    for _ in 0..n {
        let e = comp(&mut a, "emission", &[]);
        c = a.add(e, c);
    }
    let fl = a.flatten(c, &r);
    assert_eq!(fl.emission, Vec3::splat(n as f32));
    assert_eq!(fl.lobes.len(), 1);
    assert!(fl.lobes[0].weight.x > 1.0);
    let text = a.describe(c, &r);
    assert_eq!(text.matches("\n\t+ ").count(), n);
    assert!(text.ends_with("* diffuse ((0, 0, 1), \"label\", \"\")"));
    // deeply nested layers
    let mut l = comp(&mut a, "diffuse", &[N]);
    for _ in 0..10_000 {
        let top = comp(&mut a, "emission", &[]);
        l = a.component(
            id("layer"),
            Vec3::ONE,
            &[ClosureArg::Closure(top), ClosureArg::Closure(l)],
            &[],
        );
    }
    let fl = a.flatten(l, &r);
    assert_eq!(fl.emission, Vec3::splat(10_000.0));
    assert_eq!(fl.lobes.len(), 1);
    assert!(
        a.describe(l, &r).contains("..."),
        "nesting past 64 is elided"
    );
}

#[test]
fn exponential_dag_is_bounded() {
    let mut a = ClosureArena::new();
    let r = reg();
    let mut c = comp(&mut a, "emission", &[]);
    for _ in 0..64 {
        c = a.add(c, c); // 2^64 leaves
    }
    let fl = a.flatten(c, &r);
    assert!(fl.unknown.truncated > 0);
    assert!(fl.emission.x > 1000.0);
    let text = a.describe(c, &r);
    assert!(text.ends_with("..."));
    // a small DAG is walked exactly
    let mut c = comp(&mut a, "diffuse", &[N]);
    for _ in 0..10 {
        c = a.add(c, c);
    }
    let fl = a.flatten(c, &r);
    assert_eq!(fl.unknown.truncated, 0);
    assert_eq!(fl.lobes[0].weight, Vec3::splat(1024.0));
}

// ---------------------------------------------------------------------------------------------
// Property: the flattener agrees with a naive recursive evaluation of the same tree.

#[derive(Clone, Debug)]
enum Tree {
    Null,
    /// (which closure, its component weight, a parameter)
    Leaf(u8, [f32; 3], f32),
    Mul(Box<Tree>, [f32; 3]),
    Add(Box<Tree>, Box<Tree>),
    Layer(Box<Tree>, Box<Tree>),
}

fn weight() -> impl Strategy<Value = [f32; 3]> {
    prop_oneof![
        1 => Just([0.0, 0.0, 0.0]),
        1 => Just([1.0, 1.0, 1.0]),
        6 => prop::array::uniform3(-2.0f32..2.0),
    ]
}

fn tree() -> impl Strategy<Value = Tree> {
    let leaf = prop_oneof![
        1 => Just(Tree::Null),
        8 => (0u8..7, weight(), 0.0f32..1.0).prop_map(|(k, w, p)| Tree::Leaf(k, w, p)),
    ];
    leaf.prop_recursive(6, 48, 2, |inner| {
        prop_oneof![
            3 => (inner.clone(), weight()).prop_map(|(t, w)| Tree::Mul(Box::new(t), w)),
            4 => (inner.clone(), inner.clone()).prop_map(|(a, b)| Tree::Add(Box::new(a), Box::new(b))),
            2 => (inner.clone(), inner).prop_map(|(a, b)| Tree::Layer(Box::new(a), Box::new(b))),
        ]
    })
}

/// Leaf kinds: 0 diffuse, 1 phong, 2 emission, 3 GGX microfacet, 4 coat (dielectric, no
/// transmission), 5 sheen (albedo = param), 6 transparent.
fn build(a: &mut ClosureArena, node: &Tree) -> ClosureRef {
    match node {
        Tree::Null => ClosureRef::NULL,
        Tree::Leaf(k, w, p) => {
            let w = Vec3::from_array(*w);
            let (name, args): (&str, Vec<ClosureArg>) = match k {
                0 => ("diffuse", vec![N]),
                1 => ("phong", vec![N, f(10.0 * p)]),
                2 => ("emission", vec![]),
                3 => (
                    "microfacet",
                    vec![
                        s("ggx"),
                        N,
                        t(0.0, 0.0, 0.0),
                        f(*p),
                        f(*p),
                        f(1.5),
                        ClosureArg::Int(0),
                    ],
                ),
                4 => (
                    "dielectric_bsdf",
                    vec![
                        N,
                        t(0.0, 0.0, 0.0),
                        t(1.0, 1.0, 1.0),
                        t(0.0, 0.0, 0.0),
                        f(*p),
                        f(*p),
                        f(1.0 + p),
                        s("ggx"),
                    ],
                ),
                5 => ("sheen_bsdf", vec![N, t(*p, *p, *p), f(0.5)]),
                _ => ("transparent", vec![]),
            };
            a.component(id(name), w, &args, &[])
        }
        Tree::Mul(c, w) => {
            let c = build(a, c);
            a.mul(c, Vec3::from_array(*w))
        }
        Tree::Add(x, y) => {
            let x = build(a, x);
            let y = build(a, y);
            a.add(x, y)
        }
        Tree::Layer(top, base) => {
            let top = build(a, top);
            let base = build(a, base);
            a.component(
                id("layer"),
                Vec3::ONE,
                &[ClosureArg::Closure(top), ClosureArg::Closure(base)],
                &[],
            )
        }
    }
}

#[derive(Default, Debug)]
struct Totals {
    lobes: BTreeMap<&'static str, Vec3>,
    emission: Vec3,
    transparency: Vec3,
}

/// Opacity at normal incidence, recursively (the flattener's rules, written plainly).
fn ref_opacity(t: &Tree, w: Vec3) -> Vec3 {
    match t {
        Tree::Null => Vec3::ZERO,
        Tree::Leaf(k, cw, p) => {
            let cw = w * Vec3::from_array(*cw);
            match k {
                2 => Vec3::ZERO,
                4 => cw * fresnel_dielectric(1.0, 1.0 + p),
                5 => {
                    cw * (Vec3::splat(*p) * nodal_shadevm::closure::optics::sheen_albedo(1.0, 0.5))
                        .clamp(Vec3::ZERO, Vec3::ONE)
                }
                _ => cw,
            }
        }
        Tree::Mul(c, m) => ref_opacity(c, w * Vec3::from_array(*m)),
        Tree::Add(x, y) => ref_opacity(x, w) + ref_opacity(y, w),
        Tree::Layer(top, base) => ref_opacity(top, w) + ref_opacity(base, w),
    }
}

fn reference(t: &Tree, w: Vec3, out: &mut Totals) {
    match t {
        Tree::Null => {}
        Tree::Leaf(k, cw, p) => {
            let cw = w * Vec3::from_array(*cw);
            let (name, lw) = match k {
                0 => ("diffuse", cw),
                1 => ("phong", cw),
                2 => {
                    out.emission += cw;
                    return;
                }
                3 => ("microfacet", cw),
                4 => ("dielectric", cw),
                5 => ("sheen", cw * *p),
                _ => {
                    out.transparency += cw;
                    return;
                }
            };
            *out.lobes.entry(name).or_default() += lw;
        }
        Tree::Mul(c, m) => reference(c, w * Vec3::from_array(*m), out),
        Tree::Add(x, y) => {
            reference(x, w, out);
            reference(y, w, out);
        }
        Tree::Layer(top, base) => {
            reference(top, w, out);
            let op = ref_opacity(top, Vec3::ONE).clamp(Vec3::ZERO, Vec3::ONE);
            reference(base, w * (Vec3::ONE - op), out);
        }
    }
}

fn scale(t: &Tree) -> f32 {
    // Largest |weight| product along any path, to scale the tolerance.
    match t {
        Tree::Null => 0.0,
        Tree::Leaf(_, w, _) => w.iter().fold(1.0f32, |m, x| m.max(x.abs())),
        Tree::Mul(c, w) => scale(c) * w.iter().fold(1.0f32, |m, x| m.max(x.abs())),
        Tree::Add(x, y) | Tree::Layer(x, y) => scale(x) + scale(y),
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn flatten_matches_naive_recursion(t in tree()) {
        let r = reg();
        let mut a = ClosureArena::new();
        let root = build(&mut a, &t);
        let fl = a.flatten(root, &r);
        let mut want = Totals::default();
        reference(&t, Vec3::ONE, &mut want);

        let mut got: BTreeMap<&'static str, Vec3> = BTreeMap::new();
        for l in &fl.lobes {
            *got.entry(l.kind.name()).or_default() += l.weight;
        }
        let tol = 1e-4 * (1.0 + scale(&t));
        let near = |x: Vec3, y: Vec3| (x - y).abs().max_element() <= tol;
        for (k, w) in &want.lobes {
            let g = got.get(k).copied().unwrap_or(Vec3::ZERO);
            prop_assert!(near(g, *w), "{}: got {} want {}", k, g, w);
        }
        for (k, g) in &got {
            prop_assert!(want.lobes.contains_key(k), "unexpected lobe {} {}", k, g);
        }
        prop_assert!(near(fl.emission, want.emission), "{} vs {}", fl.emission, want.emission);
        prop_assert!(near(fl.transparency, want.transparency));
        prop_assert_eq!(fl.unknown.dropped_lobes, 0);
        prop_assert_eq!(fl.unknown.truncated, 0);
        // and describe() names one line per reachable non-null component
        let text = a.describe(root, &r);
        prop_assert_eq!(text.is_empty(), root.is_null());
    }
}
