//! VM conformance, part 5: shader networks — connections between layers (whole parameters,
//! components, struct fields, float → colour), parameter priority, lazy upstream layers,
//! isconnected, and the exact build errors.

mod vm_harness;

use nodal_shadevm::closure::ClosureRegistry;
use nodal_shadevm::vm::{ConnectionSpec, GroupError, LayerSpec, ParamValue, ShaderGroup};
use vm_harness::*;

fn layer(name: &str, shader: &str, values: Vec<(&str, ParamValue)>) -> LayerSpec {
    LayerSpec {
        name: name.into(),
        shader: load(shader),
        values: values.into_iter().map(|(k, v)| (k.into(), v)).collect(),
    }
}

fn conn(src: &str, dst: &str) -> ConnectionSpec {
    let (sl, sp) = src.split_once('.').unwrap();
    let (dl, dp) = dst.split_once('.').unwrap();
    ConnectionSpec {
        src_layer: sl.into(),
        src_param: sp.into(),
        dst_layer: dl.into(),
        dst_param: dp.into(),
    }
}

fn build(layers: &[LayerSpec], conns: &[ConnectionSpec]) -> Result<ShaderGroup, GroupError> {
    ShaderGroup::build(layers, conns, ClosureRegistry::standard())
}

fn abc(b_values: Vec<(&str, ParamValue)>) -> Vec<LayerSpec> {
    vec![
        layer("A", "vm_net_a", vec![]),
        layer("B", "vm_net_b", b_values),
        layer("C", "vm_net_c", vec![]),
    ]
}

#[test]
fn three_layers_with_every_kind_of_connection_and_priority() {
    let layers = abc(vec![
        ("x", fv(&[0.75])), // instance value beats the init code `x = u`
        ("z", fv(&[50.0])), // … but a connection beats the instance value
        ("w", fv(&[60.0])), // instance value beats the default 6
    ]);
    let conns = [
        conn("A.fout", "B.fin"),
        conn("A.Cout[1]", "B.z"),
        conn("A.fout", "B.cin"), // float → colour
        conn("A.pair.s", "B.pin.s"),
        conn("A.pair.t", "B.pin.t"),
        conn("B.fout", "C.fin"),
        conn("B.Cout", "C.cin"),
    ];
    let g = build(&layers, &conns).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(g.warnings(), &[] as &[String]);
    let sg = grid(1, 0, 3, 3); // u = 0.5, v = 0
    let (ctx, svc) = shade(&g, &sg);
    // A (scale 2): fout = u·2 = 1, Cout = (2, 4 + u, 6), pair = (20, 40).
    close(&floats(&ctx, &g, 0, "fout"), &[1.0], 0.0);
    // B: fin 1 (connected), x 0.75 (instance), y = v + 1 (init code), z = Cout[1] = 4.5,
    // w 60, pin = (20, 40).
    close(
        &floats(&ctx, &g, 1, "report"),
        &[1.0, 0.75, 1.0, 4.5, 60.0, 20.0, 40.0, 0.0],
        0.0,
    );
    close(&floats(&ctx, &g, 1, "Cout"), &[1.0, 1.0, 1.0], 0.0);
    // C: result = B.fout = fin + x; cres = B.Cout.
    close(&floats(&ctx, &g, 2, "result"), &[1.75], 0.0);
    close(&floats(&ctx, &g, 2, "cres"), &[1.0, 1.0, 1.0], 0.0);
    // Each layer runs once, when its output is first read: after the reader's printf.
    assert_eq!(svc.out(), "C ran\nB ran\nA ran\n");
}

#[test]
fn init_code_defaults_read_the_globals() {
    // Nothing set on B: x = u, y = v + 1; z and w keep their defaults.
    let g = build(&abc(vec![]), &[conn("B.fout", "C.fin")]).unwrap();
    let (ctx, svc) = shade(&g, &grid(2, 1, 5, 3)); // u = 0.5, v = 0.5
    close(
        &floats(&ctx, &g, 1, "report"),
        &[0.0, 0.5, 1.5, 5.0, 6.0, 0.0, 0.0, 0.0],
        0.0,
    );
    close(&floats(&ctx, &g, 2, "result"), &[0.5], 0.0);
    // A feeds nothing, so it runs first as an unconnected layer would in OSL's group.
    assert!(svc.out().ends_with("C ran\nB ran\n"), "{:?}", svc.out());
}

#[test]
fn an_upstream_layer_read_only_in_an_untaken_branch_does_not_run() {
    let layers = |take: i32| {
        vec![
            layer("D", "vm_net_d", vec![]),
            layer("C", "vm_net_c", vec![("take", iv(&[take]))]),
        ]
    };
    let conns = [conn("D.fout", "C.lazy")];
    let g = build(&layers(0), &conns).unwrap();
    let (ctx, svc) = shade(&g, &grid(0, 0, 2, 2));
    assert_eq!(svc.out(), "C ran\n");
    close(&floats(&ctx, &g, 1, "result"), &[0.0], 0.0);

    let g = build(&layers(1), &conns).unwrap();
    let (ctx, svc) = shade(&g, &grid(0, 0, 2, 2));
    assert_eq!(svc.out(), "C ran\nD ran\n");
    close(&floats(&ctx, &g, 1, "result"), &[100.0], 0.0);
}

#[test]
fn isconnected_sees_connections() {
    let layers = [
        layer("D", "vm_net_d", vec![]),
        layer("Q", "vm_query", vec![]),
    ];
    let g = build(&layers, &[conn("D.fout", "Q.linked")]).unwrap();
    let (ctx, _) = shade(&g, &grid(0, 0, 2, 2));
    // isconnected(linked) + 2·isconnected(unlinked)
    assert_eq!(ints(&ctx, &g, 1, "iout")[9], 1);
}

#[test]
fn build_errors_name_the_problem() {
    let err = |layers: &[LayerSpec], conns: &[ConnectionSpec]| {
        build(layers, conns).expect_err("should not build").message
    };
    let l = abc(vec![]);
    assert_eq!(
        err(&l, &[conn("Nope.fout", "C.fin")]),
        "no layer named \"Nope\""
    );
    assert_eq!(
        err(&l, &[conn("A.bogus", "C.fin")]),
        "layer \"A\" (shader vm_net_a) has no parameter \"bogus\""
    );
    assert_eq!(
        err(&l, &[conn("C.result", "A.scale")]),
        "connection C.result -> A.scale: a layer can only feed a later layer"
    );
    assert_eq!(
        err(&abc(vec![("x", ParamValue::Str(vec!["s".into()]))]), &[]),
        "layer \"B\": parameter \"x\" is float but was given 1 string value(s)"
    );
    assert_eq!(
        err(&abc(vec![("cin", fv(&[1.0, 2.0]))]), &[]),
        "layer \"B\": parameter \"cin\" is color but was given 2 float value(s)"
    );
    let q = [
        layer("Q", "vm_query", vec![]),
        layer("C", "vm_net_c", vec![]),
    ];
    assert_eq!(
        err(&q, &[conn("Q.sout", "C.fin")]),
        "cannot connect Q.sout to C.fin: the types do not match"
    );
    assert_eq!(
        err(&l, &[conn("A.Cout[3]", "C.fin")]),
        "\"Cout[3]\": index 3 is out of range"
    );
}

#[test]
fn derivatives_flow_through_connections() {
    let layers = [
        layer("A", "vm_net_a", vec![]),
        layer("E", "vm_net_e", vec![]),
    ];
    let conns = [
        conn("A.fout", "E.fin"),     // u·2
        conn("A.fout", "E.cin"),     // float → colour: every channel u·2
        conn("A.Cout[1]", "E.comp"), // 4 + u, one component
    ];
    let g = build(&layers, &conns).unwrap();
    let (ctx, _) = shade(&g, &grid(1, 1, 5, 5)); // du/dx = 0.25
    close(&floats(&ctx, &g, 1, "dout"), &[0.5, 0.5, 0.25], 1e-6);
}
