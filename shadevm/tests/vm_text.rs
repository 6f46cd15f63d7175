//! VM conformance, part 3: string builtins, printf/format of every type, closures (weights,
//! sums, OSL's `%s` form, unknown closures).

mod vm_harness;

use vm_harness::*;

#[test]
fn string_builtins() {
    let g = single("vm_strings", vec![]);
    let (ctx, svc) = shade(&g, &grid(0, 0, 2, 2));
    assert_eq!(
        strings(&ctx, &g, 0, "sout"),
        ["hello world!42", "wor", "7-x-0.12"]
    );
    // strlen 11; startswith "hell"; not endswith "word"; stoi "42"; 'o' = 111; stoi of a
    // non-number is 0; substr from -5 is the last 5 characters; every string starts with "".
    assert_eq!(ints(&ctx, &g, 0, "iout"), [11, 1, 0, 42, 111, 0, 5, 1]);
    // stof reads the longest numeric prefix, as strtod does.
    close(&floats(&ctx, &g, 0, "fout"), &[-25.0], 0.0);
    let want = "i=3 f=0.25 s=hello world c=0.5 1 2 p=0 0 1\n\
                m=1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16\n\
                arr=1 -2 3 farr=0.5 1.5\n\
                cl=(0.5, 0.5, 0.5) * diffuse ((0, 0, 1), \"label\", \"\")\n\t+ (1, 1, 1) * emission () none=\n \
                3.14|5   |0042|ff|FF|10|1.234500e+03|%\n\
                sub=[hello world!42] [wor] [7-x-0.12]\n";
    assert_eq!(svc.out(), want);
    assert_eq!(svc.errors(), "");
}

#[test]
fn closure_weights_sums_and_printing() {
    let g = single("vm_closures", vec![]);
    // The shader declares a closure the registry does not know: one load-time warning.
    let unknown: Vec<&String> = g
        .warnings()
        .iter()
        .filter(|w| w.contains("nodal_unknown_bsdf"))
        .collect();
    assert_eq!(unknown.len(), 1, "{:?}", g.warnings());
    let (ctx, svc) = shade(&g, &grid(0, 0, 2, 2));
    let diffuse = |w: &str| format!("({w}) * diffuse ((0, 0, 1), \"label\", \"\")");
    // d = (0.5, 0.25, 1)·diffuse; (d + 0.25·emission)·2; the unknown closure is null and
    // 0·e has zero weight, so their sum is null and prints nothing.
    let parts = vec![
        diffuse("0.5, 0.25, 1"),
        format!(
            "{}\n\t+ (0.5, 0.5, 0.5) * emission ()",
            diffuse("1, 0.5, 2")
        ),
        String::new(),
    ];
    assert_eq!(
        ctx.value(&g, 0, "parts"),
        Some(nodal_shadevm::vm::Value::Closure(parts.clone()))
    );
    assert_eq!(
        svc.out(),
        format!("d={}\nsum={}\nunknown={}\n", parts[0], parts[1], parts[2])
    );
    // Ci = parts[1]·(1, 0.5, 2) + 0.5·oren_nayar: weights multiply per channel.
    let ci = ctx.arena().describe(ctx.ci(&g), g.registry());
    assert_eq!(
        ci,
        format!(
            "{}\n\t+ (0.5, 0.25, 1) * emission ()\n\t+ (0.5, 0.5, 0.5) * oren_nayar ((0, 0, 1), 0.3)",
            diffuse("1, 0.25, 4")
        )
    );
}
