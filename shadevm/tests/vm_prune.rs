//! Pruned groups: an upstream layer computes only what its connected outputs need, with
//! the same results.

mod vm_harness;

use nodal_shadevm::closure::ClosureRegistry;
use nodal_shadevm::library;
use nodal_shadevm::vm::{ConnectionSpec, LayerSpec, ParamValue, ShaderGroup, Value};
use vm_harness::{grid, shade};

/// fbm's `Fout` feeding parameter `param` of library material `material` (given `values`).
fn fed(material: &str, param: &str, values: Vec<(String, ParamValue)>, prune: bool) -> ShaderGroup {
    let layers = [
        LayerSpec {
            name: "noise".into(),
            shader: library::get("fbm").unwrap(),
            values: vec![],
        },
        LayerSpec {
            name: "mat".into(),
            shader: library::get(material).unwrap(),
            values,
        },
    ];
    let conns = [ConnectionSpec {
        src_layer: "noise".into(),
        src_param: "Fout".into(),
        dst_layer: "mat".into(),
        dst_param: param.into(),
    }];
    let build = if prune {
        ShaderGroup::build_pruned
    } else {
        ShaderGroup::build
    };
    build(&layers, &conns, ClosureRegistry::standard()).unwrap()
}

fn network(prune: bool) -> ShaderGroup {
    fed("lambert", "Kd", vec![], prune)
}

#[test]
fn pruning_drops_unconnected_outputs_and_keeps_the_result() {
    let (full, pruned) = (network(false), network(true));
    // fbm's colour output (three more noises per octave) is not connected.
    assert!(
        pruned.instruction_count() * 10 < full.instruction_count() * 8,
        "{} vs {}",
        pruned.instruction_count(),
        full.instruction_count()
    );
    for (x, y) in [(0, 0), (3, 1), (7, 7)] {
        let sg = grid(x, y, 8, 8);
        let (a, _) = shade(&full, &sg);
        let (b, _) = shade(&pruned, &sg);
        let ca = a.arena().describe(a.result_closure(&full), full.registry());
        let cb = b
            .arena()
            .describe(b.result_closure(&pruned), pruned.registry());
        assert_eq!(ca, cb);
        assert_eq!(a.value(&full, 0, "Fout"), b.value(&pruned, 0, "Fout"));
    }
}

#[test]
fn lobes_weighted_by_a_fixed_zero_are_never_built() {
    // standardsurface at its defaults (no metal, no transmission, opaque) with a varying
    // roughness: the conductor, transmission and transparent() closures are weighted by
    // zero. Pruned, they are not made at all; with metal and transmission given, they are.
    for (values, dead) in [
        (vec![], true),
        (
            vec![
                ("metalness".to_string(), ParamValue::Float(vec![0.5])),
                ("transmission".to_string(), ParamValue::Float(vec![0.25])),
            ],
            false,
        ),
    ] {
        let full = fed(
            "standardsurface",
            "specular_roughness",
            values.clone(),
            false,
        );
        let pruned = fed("standardsurface", "specular_roughness", values, true);
        let (nf, np) = (
            full.layers()[1].instruction_count(),
            pruned.layers()[1].instruction_count(),
        );
        assert_eq!(np + 10 < nf, dead, "{np} vs {nf}");
        for (x, y) in [(0, 0), (3, 1), (7, 7)] {
            let sg = grid(x, y, 8, 8);
            let (a, _) = shade(&full, &sg);
            let (b, _) = shade(&pruned, &sg);
            let ca = a.arena().describe(a.result_closure(&full), full.registry());
            let cb = b
                .arena()
                .describe(b.result_closure(&pruned), pruned.registry());
            assert_eq!(ca, cb);
            // The full group makes the three dead components and drops their products.
            assert_eq!(b.arena().len() + 3 <= a.arena().len(), dead);
        }
    }
}

#[test]
fn parameter_arithmetic_is_folded_at_build_time() {
    // lambert: Ci = (Kd * Cs) * diffuse(Nf). With Kd and Cs fixed, Kd·Cs is computed when
    // the group is built; connected, it must run per shade.
    let lambert = library::get("lambert").unwrap();
    let fixed = ShaderGroup::single(lambert.clone(), vec![], ClosureRegistry::standard()).unwrap();
    let fed = network(true);
    let (alone, connected) = (
        fixed.layers()[0].instruction_count(),
        fed.layers()[1].instruction_count(),
    );
    // Connected: the multiply stays, and the connection's copy is added before it.
    assert_eq!(connected, alone + 2, "{alone} vs {connected}");
    // The folded value is right: the closure weight is Kd·Cs = 0.8 · (1, 1, 1).
    let (ctx, _) = shade(&fixed, &grid(0, 0, 2, 2));
    let text = ctx
        .arena()
        .describe(ctx.result_closure(&fixed), fixed.registry());
    assert!(text.starts_with("(0.8, 0.8, 0.8) * diffuse"), "{text}");
}

#[test]
fn int_literals_read_as_floats_are_converted_at_build_time() {
    // `above = x > 2; y = x + 2` with an int literal 2: two instructions, no conversion
    // run per shade, and the same results for a fixed and for a given x.
    let path = format!("{}/tests/oso/intliteral.oso", env!("CARGO_MANIFEST_DIR"));
    let file = std::sync::Arc::new(nodal_shadevm::oso::load(&path).unwrap());
    for (x, above, y) in [(None, 0, 2.5), (Some(3.0), 1, 5.0)] {
        let values = x
            .map(|x| vec![("x".to_string(), ParamValue::Float(vec![x]))])
            .unwrap_or_default();
        let g = ShaderGroup::single(file.clone(), values, ClosureRegistry::standard()).unwrap();
        assert_eq!(g.instruction_count(), 2);
        let (ctx, _) = shade(&g, &grid(0, 0, 2, 2));
        assert_eq!(ctx.value(&g, 0, "above"), Some(Value::Int(vec![above])));
        assert_eq!(ctx.value(&g, 0, "y"), Some(Value::Float(vec![y])));
    }
}

/// standardsurface with `coat` fed by `coat` (a constant at every point, but only known
/// when shading: a black checker's `Cout[0]` for 0, fbm of no octaves for 0.5) and fbm's
/// `Fout` feeding `specular_roughness`.
fn coat_fed(coat: f32, prune: bool) -> ShaderGroup {
    let (source, out) = if coat == 0.0 {
        (
            LayerSpec {
                name: "coat".into(),
                shader: library::get("checker").unwrap(),
                values: vec![
                    ("color1".into(), ParamValue::Float(vec![0.0; 3])),
                    ("color2".into(), ParamValue::Float(vec![0.0; 3])),
                ],
            },
            "Cout[0]",
        )
    } else {
        assert_eq!(coat, 0.5);
        (
            LayerSpec {
                name: "coat".into(),
                shader: library::get("fbm").unwrap(),
                values: vec![("octaves".into(), ParamValue::Int(vec![0]))],
            },
            "Fout",
        )
    };
    let layers = [
        LayerSpec {
            name: "noise".into(),
            shader: library::get("fbm").unwrap(),
            values: vec![],
        },
        source,
        LayerSpec {
            name: "mat".into(),
            shader: library::get("standardsurface").unwrap(),
            values: vec![],
        },
    ];
    let conn = |sl: &str, sp: &str, dp: &str| ConnectionSpec {
        src_layer: sl.into(),
        src_param: sp.into(),
        dst_layer: "mat".into(),
        dst_param: dp.into(),
    };
    let conns = [
        conn("noise", "Fout", "specular_roughness"),
        conn("coat", out, "coat"),
    ];
    let build = if prune {
        ShaderGroup::build_pruned
    } else {
        ShaderGroup::build
    };
    build(&layers, &conns, ClosureRegistry::standard()).unwrap()
}

#[test]
fn branches_on_known_conditions_lower_only_the_arm_taken() {
    // coat fixed: `if (coat > 0)` is decided when the group is built and only the arm
    // taken is lowered (none at 0); fed the same value through a connection, the branch
    // runs per shade. Both shade alike.
    for (coat, skipped) in [(0.0, true), (0.5, false)] {
        for prune in [false, true] {
            let fixed = fed(
                "standardsurface",
                "specular_roughness",
                vec![("coat".into(), ParamValue::Float(vec![coat]))],
                prune,
            );
            let connected = coat_fed(coat, prune);
            let (nf, nc) = (
                fixed.layers()[1].instruction_count(),
                connected.layers()[2].instruction_count(),
            );
            if skipped {
                assert!(nf + 20 < nc, "{nf} vs {nc}");
            }
            for (x, y) in [(0, 0), (3, 1), (7, 7)] {
                let sg = grid(x, y, 8, 8);
                let (a, _) = shade(&fixed, &sg);
                let (b, _) = shade(&connected, &sg);
                let ca = a
                    .arena()
                    .describe(a.result_closure(&fixed), fixed.registry());
                let cb = b
                    .arena()
                    .describe(b.result_closure(&connected), connected.registry());
                assert_eq!(ca, cb, "coat {coat}, pruned {prune}");
            }
        }
    }
}
