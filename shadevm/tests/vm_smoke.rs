//! First checks of the VM on the loader's test shaders: values derived by hand.

use std::sync::Arc;

use nodal_shadevm::closure::ClosureRegistry;
use nodal_shadevm::oso;
use nodal_shadevm::vm::{NoServices, ShaderGlobals, ShaderGroup, ShadingContext, Value};

fn load(name: &str) -> Arc<oso::OsoFile> {
    let path = format!("{}/tests/osl/{name}.oso", env!("CARGO_MANIFEST_DIR"));
    Arc::new(oso::load(&path).unwrap_or_else(|e| panic!("{e}")))
}

#[test]
fn arith_matches_a_hand_evaluation() {
    let g = ShaderGroup::single(load("arith"), vec![], ClosureRegistry::standard()).unwrap();
    let mut ctx = ShadingContext::new();
    ctx.execute(&g, &ShaderGlobals::default(), &NoServices);
    let (a, b, n) = (0.5f32, -2.25f32, 7);
    let mut x = a + b;
    x -= a * b / 3.0;
    x = -x;
    x += b.abs() + a.abs() + a % 0.3;
    x += a.min(b) + a.max(b) + a.powf(2.5) + a.sqrt();
    x += a.exp() + a.ln();
    x += a.sin() + a.cos() + a.tan() + a.asin() + a.acos() + a.atan2(b);
    x += b.floor() + b.ceil() + b.round() + -1.0;
    let t: f32 = 0.5;
    x += 1.0 + (3.0 - 2.0 * t) * t * t + (a * 0.75 + b * 0.25);
    let k = (n * 3 - 1) / 2;
    // (a == b) + (a != b) + (a < b) + (a <= b) + (a > b) + (a >= b) + k
    let iout = 3 + k;
    match ctx.value(&g, 0, "fout") {
        Some(Value::Float(v)) => assert!((v[0] - x).abs() < 1e-5, "{} vs {x}", v[0]),
        other => panic!("{other:?}"),
    }
    assert_eq!(ctx.value(&g, 0, "iout"), Some(Value::Int(vec![iout])));
}
