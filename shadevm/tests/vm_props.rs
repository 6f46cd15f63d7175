//! VM conformance, part 6: properties over random parameter values — a fixed expression
//! agrees with the same formula in Rust (f32), and no value (NaN, ±inf, huge, any index,
//! any string) makes a shader panic.

mod vm_harness;

use nodal_shadevm::vm::ParamValue;
use proptest::prelude::*;
use vm_harness::*;

/// vm_expr.osl's formula, operation for operation.
fn expr(a: f32, b: f32, c: f32, k: i32) -> (f32, i32) {
    let r =
        (a * b - c) / (1.0 + a * a) + a.min(c) * b.max(-c) - b.abs() * k as f32 + c.floor() * 0.5;
    (r, k * 3 - k / 2 + k % 3)
}

fn any_f32() -> impl Strategy<Value = f32> {
    prop_oneof![
        Just(f32::NAN),
        Just(f32::INFINITY),
        Just(f32::NEG_INFINITY),
        Just(f32::MAX),
        Just(-f32::MAX),
        Just(f32::MIN_POSITIVE),
        Just(0.0f32),
        Just(-0.0f32),
        -1e3f32..1e3f32,
        any::<u32>().prop_map(f32::from_bits),
    ]
}

fn run(shader: &str, values: Vec<(&str, ParamValue)>) {
    let g = single(shader, values);
    for (x, y) in [(0, 0), (2, 1)] {
        let (ctx, _) = shade(&g, &grid(x, y, 3, 3));
        for l in 0..g.layers().len() {
            for (_, s) in g.layers()[l].shader.params() {
                let _ = ctx.value(&g, l, &s.name);
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn a_fixed_expression_matches_rust(
        a in -1e3f32..1e3,
        b in -1e3f32..1e3,
        c in -1e3f32..1e3,
        k in -1_000_000i32..1_000_000,
    ) {
        let g = single("vm_expr", vec![
            ("a", fv(&[a])), ("b", fv(&[b])), ("c", fv(&[c])), ("k", iv(&[k])),
        ]);
        let (ctx, _) = shade(&g, &grid(0, 0, 2, 2));
        let (r, ri) = expr(a, b, c, k);
        let got = floats(&ctx, &g, 0, "r")[0];
        prop_assert!((got - r).abs() <= 1e-5 * r.abs().max(1.0), "{got} vs {r}");
        prop_assert_eq!(ints(&ctx, &g, 0, "ri"), vec![ri]);
    }

    #[test]
    fn no_float_value_panics(
        f in prop::collection::vec(any_f32(), 16),
        i in prop::collection::vec(any::<i32>(), 4),
    ) {
        run("vm_expr", vec![("a", fv(&f[..1])), ("b", fv(&f[1..2])), ("c", fv(&f[2..3])),
            ("k", iv(&i[..1]))]);
        run("vm_math", vec![("a", fv(&f[..1])), ("b", fv(&f[1..2])), ("big", fv(&f[2..3]))]);
        run("vm_arith", vec![("ia", iv(&i[..1])), ("ib", iv(&i[1..2])), ("zero", iv(&i[2..3])),
            ("fa", fv(&f[..1])), ("fz", fv(&f[1..2])), ("ca", fv(&f[2..5]))]);
        run("vm_access", vec![("idx", iv(&i[..1])), ("bad", iv(&i[1..2])),
            ("arr", fv(&f[..4]))]);
        run("vm_matrix", vec![("p", fv(&f[..3])), ("xf", fv(&f[..16]))]);
        run("vm_color", vec![("c", fv(&f[..3])), ("kelvin", fv(&f[3..4]))]);
        run("vm_noise", vec![("scale", fv(&f[..1]))]);
        run("vm_flow", vec![("n", iv(&[i[0] % 64])), ("stop", iv(&i[1..2])),
            ("x", fv(&f[..1]))]);
        run("vm_closures", vec![("w", fv(&f[..1]))]);
        run("vm_query", vec![("linked", fv(&f[..1]))]);
    }

    #[test]
    fn no_string_value_panics(s in ".{0,12}", num in ".{0,6}", fnum in "[-+0-9.eExn]{0,8}") {
        run("vm_strings", vec![
            ("s", ParamValue::Str(vec![s])),
            ("num", ParamValue::Str(vec![num])),
            ("fnum", ParamValue::Str(vec![fnum])),
        ]);
    }
}
