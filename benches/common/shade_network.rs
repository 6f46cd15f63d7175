//! The `shade` bench's network, shared with `shadevm/examples/shade_profile.rs` (its
//! profiling driver) so both measure the same shaders.

use nodal_shadevm::closure::ClosureRegistry;
use nodal_shadevm::vm::{ConnectionSpec, LayerSpec, ParamValue, ShaderGroup};

/// fbm → standardsurface.specular_roughness, checker → standardsurface.base_color.
pub fn network() -> ShaderGroup {
    let lib = |n: &str| nodal_shadevm::library::get(n).expect("a library shader");
    let layers = [
        LayerSpec {
            name: "noise".into(),
            shader: lib("fbm"),
            values: vec![
                ("scale".into(), ParamValue::Float(vec![6.0])),
                ("octaves".into(), ParamValue::Int(vec![4])),
            ],
        },
        LayerSpec {
            name: "check".into(),
            shader: lib("checker"),
            values: vec![
                ("scale".into(), ParamValue::Float(vec![16.0])),
                ("color1".into(), ParamValue::Float(vec![0.8, 0.2, 0.1])),
                ("color2".into(), ParamValue::Float(vec![0.9, 0.9, 0.85])),
            ],
        },
        LayerSpec {
            name: "material".into(),
            shader: lib("standardsurface"),
            values: vec![("coat".into(), ParamValue::Float(vec![0.0]))],
        },
    ];
    let conn = |sl: &str, sp: &str, dl: &str, dp: &str| ConnectionSpec {
        src_layer: sl.into(),
        src_param: sp.into(),
        dst_layer: dl.into(),
        dst_param: dp.into(),
    };
    let group = ShaderGroup::build_pruned(
        &layers,
        &[
            conn("noise", "Fout", "material", "specular_roughness"),
            conn("check", "Cout", "material", "base_color"),
        ],
        ClosureRegistry::standard(),
    )
    .expect("the network builds");
    assert!(group.warnings().is_empty(), "{:?}", group.warnings());
    group
}
