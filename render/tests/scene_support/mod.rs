//! Helpers of the tests that render NSI scenes: library shader paths, scratch files, a
//! render that collects what it says, and the channels of the EXR files it writes.

#![allow(dead_code)]

use exr::prelude::{FlatSamples, read_all_flat_layers_from_file};
use nodal_engine::Engine;
use nodal_nsi::ascii::read_stream;
use nodal_nsi::diagnostic::Collect;
use nodal_nsi::{Diagnostic, Level};
use nodal_render::frame::{FrameReport, Renderer};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The path of library shader `name` (`"lambert.oso"`).
pub fn shader(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shadevm/shaders")
        .join(name)
        .display()
        .to_string()
}

/// A fresh path for file `name` in the scratch directory `dir` (the file removed).
pub fn scratch(dir: &str, name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(dir);
    std::fs::create_dir_all(&dir).expect("scratch directory");
    let path = dir.join(name);
    let _ = std::fs::remove_file(&path);
    path
}

/// The warnings and errors `report` holds, taken.
pub fn problems(report: &Collect) -> Vec<Diagnostic> {
    report
        .take()
        .into_iter()
        .filter(|d| d.level >= Level::Warning)
        .collect()
}

/// Renders `nsi` once; returns the frame's report and the warnings and errors said.
pub fn render_saying(nsi: &str) -> (FrameReport, Vec<Diagnostic>) {
    let report = Arc::new(Collect::default());
    let mut engine = Engine::new(report.clone());
    read_stream(nsi.as_bytes(), "<test>", &mut engine, &*report);
    engine.synchronize();
    let frame = Renderer::new().render(&engine.snapshot(), &*report, None);
    (frame, problems(&report))
}

/// Renders `nsi`'s one view; nothing may be said.
pub fn render_quietly(nsi: &str) {
    let (frame, said) = render_saying(nsi);
    assert!(said.is_empty(), "{said:#?}");
    assert_eq!(frame.views_rendered, 1, "{frame:?}");
}

/// Every channel of a single-part EXR file, by name, as f64.
pub fn channels(path: &Path) -> BTreeMap<String, Vec<f64>> {
    let image =
        read_all_flat_layers_from_file(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut out = BTreeMap::new();
    for c in &image.layer_data[0].channel_data.list {
        let v = match &c.sample_data {
            FlatSamples::F16(v) => v.iter().map(|h| f64::from(h.to_f32())).collect(),
            FlatSamples::F32(v) => v.iter().map(|&x| f64::from(x)).collect(),
            FlatSamples::U32(_) => panic!("u32 samples"),
        };
        out.insert(c.name.to_string(), v);
    }
    out
}

/// Channel `name` of a single-part EXR file.
pub fn channel(path: &Path, name: &str) -> Vec<f64> {
    let mut all = channels(path);
    let names: Vec<String> = all.keys().cloned().collect();
    all.remove(name)
        .unwrap_or_else(|| panic!("no channel {name:?} in {names:?}"))
}

/// Every red channel of a single-part EXR file, by layer name (`""` for a channel
/// without a layer).
pub fn reds(path: &Path) -> BTreeMap<String, Vec<f64>> {
    channels(path)
        .into_iter()
        .filter_map(|(name, v)| {
            let layer = match name.rsplit_once('.') {
                Some((layer, "R" | "r")) => layer.to_string(),
                None if name == "R" || name == "r" => String::new(),
                _ => return None,
            };
            Some((layer, v))
        })
        .collect()
}

/// The red channel of layer `layer` of a single-part EXR file.
pub fn red(path: &Path, layer: &str) -> Vec<f64> {
    let mut all = reds(path);
    let names: Vec<String> = all.keys().cloned().collect();
    all.remove(layer)
        .unwrap_or_else(|| panic!("no red channel of {layer:?} in {names:?}"))
}

/// The only red channel of a single-part EXR file.
pub fn only_red(path: &Path) -> Vec<f64> {
    let all = reds(path);
    assert_eq!(all.len(), 1, "one red channel in {:?}", all.keys());
    all.into_values().next().unwrap_or_default()
}

/// A camera at the origin looking down −Z, an 8×8 screen and one layer of `variable`
/// into a `null` driver: a view that renders fast and writes nothing.
pub fn null_view(variable: &str) -> String {
    format!(
        r#"
Create "cam" "perspectivecamera"
Connect "cam" "" ".root" "objects"
Create "scr" "screen"
SetAttribute "scr" "resolution" "int[2]" 1 [8 8]
Connect "scr" "" "cam" "screens"
Create "drv" "outputdriver"
SetAttribute "drv" "drivername" "string" 1 "null"
Create "layer" "outputlayer"
SetAttribute "layer" "variablename" "string" 1 "{variable}"
Connect "drv" "" "layer" "outputdrivers"
Connect "layer" "" "scr" "outputlayers"
"#
    )
}

/// A perspective camera (fov 90°) at z = 5 looking down −Z, its screen of `res`² pixels
/// and `spp` samples each, and an EXR driver `drv` into `file`; the caller adds layers.
pub fn camera_at_z5(file: &Path, res: u32, spp: u32) -> String {
    format!(
        r#"
Create "camxf" "transform"
SetAttribute "camxf" "transformationmatrix" "doublematrix" 1 [1 0 0 0 0 1 0 0 0 0 1 0 0 0 5 1]
Connect "camxf" "" ".root" "objects"
Create "cam" "perspectivecamera"
SetAttribute "cam" "fov" "float" 1 90
Connect "cam" "" "camxf" "objects"
Create "scr" "screen"
SetAttribute "scr" "resolution" "int[2]" 1 [{res} {res}] "oversampling" "int" 1 {spp}
Connect "scr" "" "cam" "screens"
Create "drv" "outputdriver"
SetAttribute "drv" "drivername" "string" 1 "exr" "imagefilename" "string" 1 "{file}"
"#,
        file = file.display()
    )
}

/// A white Lambert quad `q` of 40 × 40 units at z = 0, facing +Z (the camera of
/// [`camera_at_z5`] sees it fill the frame).
pub fn lambert_quad() -> String {
    format!(
        r#"
Create "q" "mesh"
SetAttribute "q" "nvertices" "int" 1 4 "P" "point" 4 [ -20 -20 0  20 -20 0  20 20 0  -20 20 0 ]
Connect "q" "" ".root" "objects"
Create "lam" "shader"
SetAttribute "lam" "shaderfilename" "string" 1 "{lambert}"
Create "a" "attributes"
Connect "lam" "Ci" "a" "surfaceshader"
Connect "a" "" "q" "geometryattributes"
"#,
        lambert = shader("lambert.oso")
    )
}
