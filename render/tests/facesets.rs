//! Facesets (spec E.6): a faceset's attributes nodes shade its faces. A two-face mesh seen
//! straight on, its right face in a faceset with an emitter: that half shows the emitter's
//! radiance (its power spread over the faceset's own area, `surfacearea()`), the left half
//! the mesh's black material; a faceset light lights another object, as a light of the
//! faceset's faces only; and edits of the faceset show in the next frame.

mod scene_support;

use nodal_engine::Engine;
use nodal_nsi::ascii::read_stream;
use nodal_nsi::diagnostic::Collect;
use nodal_render::frame::Renderer;
use scene_support::{only_red as red, problems, scratch, shader};
use std::path::{Path, PathBuf};
use std::sync::Arc;

fn out(name: &str) -> PathBuf {
    scratch("facesets", name)
}

fn check(report: &Collect) {
    let said = problems(report);
    assert!(said.is_empty(), "{said:#?}");
}

const RES: usize = 32;

/// An orthographic camera looking down −Z at [-10, 10]², one float `Ci` layer into
/// `file`; the mesh `m` of faces 0 (x < 0) and 1 (x > 0), 20 × 10 each, black; faceset
/// `fs` of face 1 with an emitter of power 2π·100 (radiance 1 over its 200 units²).
fn scene(file: &Path) -> String {
    format!(
        r#"
Create "camxf" "transform"
SetAttribute "camxf" "transformationmatrix" "doublematrix" 1 [1 0 0 0 0 1 0 0 0 0 1 0 0 0 5 1]
Connect "camxf" "" ".root" "objects"
Create "cam" "orthographiccamera"
Connect "cam" "" "camxf" "objects"
Create "scr" "screen"
SetAttribute "scr" "resolution" "int[2]" 1 [{RES} {RES}] "oversampling" "int" 1 4 "screenwindow" "double[4]" 1 [-10 -10 10 10]
Connect "scr" "" "cam" "screens"
Create "drv" "outputdriver"
SetAttribute "drv" "drivername" "string" 1 "exr" "imagefilename" "string" 1 "{file}"
Create "ci" "outputlayer"
SetAttribute "ci" "variablename" "string" 1 "Ci" "scalarformat" "string" 1 "float"
Connect "drv" "" "ci" "outputdrivers"
Connect "ci" "" "scr" "outputlayers"
Create "m" "mesh"
SetAttribute "m" "nvertices" "int" 2 [4 4] "P" "point" 6 [ -10 -10 0  0 -10 0  0 10 0  -10 10 0  10 -10 0  10 10 0 ] "P.indices" "int" 8 [0 1 2 3  1 4 5 2]
Connect "m" "" ".root" "objects"
Create "black" "shader"
SetAttribute "black" "shaderfilename" "string" 1 "{lambert}" "Kd" "float" 1 0
Create "ma" "attributes"
Connect "black" "Ci" "ma" "surfaceshader"
Connect "ma" "" "m" "geometryattributes"
Create "fs" "faceset"
SetAttribute "fs" "faces" "int" 1 1
Connect "fs" "" "m" "facesets"
Create "em" "shader"
SetAttribute "em" "shaderfilename" "string" 1 "{emitter}" "power" "float" 1 628.3185307179586
Create "fa" "attributes"
Connect "em" "Ci" "fa" "surfaceshader"
Connect "fa" "" "fs" "geometryattributes"
"#,
        file = file.display(),
        lambert = shader("lambert.oso"),
        emitter = shader("emitter.oso"),
    )
}

/// Mean of the columns `cols`, over the rows away from the image's edges (the pixel
/// filter blends in what lies past them).
fn mean(img: &[f64], cols: std::ops::Range<usize>) -> f64 {
    let rows = 3..RES - 3;
    let n = cols.len() * rows.len();
    rows.flat_map(|y| cols.clone().map(move |x| y * RES + x))
        .map(|i| img[i])
        .sum::<f64>()
        / n as f64
}

/// The left and right halves' means, three pixels away from the seam and the edges.
fn halves(img: &[f64]) -> (f64, f64) {
    (mean(img, 3..RES / 2 - 3), mean(img, RES / 2 + 3..RES - 3))
}

#[test]
fn a_faceset_shades_its_faces_and_follows_edits() {
    let file = out("faces.exr");
    let report = Arc::new(Collect::default());
    let mut engine = Engine::new(report.clone());
    read_stream(scene(&file).as_bytes(), "<test>", &mut engine, &*report);
    engine.synchronize();
    let mut renderer = Renderer::new();
    renderer.render(&engine.snapshot(), &*report, None);
    check(&report);
    let img = red(&file);
    let (left, right) = halves(&img);
    assert!(left.abs() < 1e-6, "left (the mesh's black) = {left}");
    assert!((right - 1.0).abs() < 1e-4, "right (the emitter) = {right}");

    // The faceset moves to face 0: the halves swap.
    read_stream(
        &b"SetAttribute \"fs\" \"faces\" \"int\" 1 0\n"[..],
        "<edit>",
        &mut engine,
        &*report,
    );
    let r = engine.synchronize();
    assert_eq!(r.blas_build.len() + r.blas_refit.len(), 0, "{r:?}");
    renderer.render(&engine.snapshot(), &*report, None);
    check(&report);
    let (left, right) = halves(&red(&file));
    assert!(
        (left - 1.0).abs() < 1e-4 && right.abs() < 1e-6,
        "{left} {right}"
    );

    // Without the faceset, the whole mesh is black.
    read_stream(&b"Delete \"fs\"\n"[..], "<edit>", &mut engine, &*report);
    engine.synchronize();
    renderer.render(&engine.snapshot(), &*report, None);
    check(&report);
    assert!(red(&file).iter().all(|v| v.abs() < 1e-6));
}

/// A faceset emitter lights a white lambert floor below it, as a light of its own faces
/// (the mesh's other face, black, adds nothing): the floor under the emitting half is lit,
/// brighter than under the black half, and the image stays finite.
#[test]
fn a_faceset_emitter_is_a_light_of_its_faces() {
    let file = out("light.exr");
    let report = Arc::new(Collect::default());
    let mut engine = Engine::new(report.clone());
    let mut nsi = scene(&file);
    // The mesh is hidden from the camera, which sees the floor below it.
    nsi += &format!(
        r#"
SetAttribute "ma" "visibility.camera" "int" 1 0
SetAttribute "fa" "visibility.camera" "int" 1 0
Create "floor" "mesh"
SetAttribute "floor" "nvertices" "int" 1 4 "P" "point" 4 [ -10 -10 -1  10 -10 -1  10 10 -1  -10 10 -1 ]
Connect "floor" "" ".root" "objects"
Create "white" "shader"
SetAttribute "white" "shaderfilename" "string" 1 "{lambert}" "Kd" "float" 1 1
Create "wa" "attributes"
Connect "white" "Ci" "wa" "surfaceshader"
Connect "wa" "" "floor" "geometryattributes"
"#,
        lambert = shader("lambert.oso"),
    );
    read_stream(nsi.as_bytes(), "<test>", &mut engine, &*report);
    engine.synchronize();
    Renderer::new().render(&engine.snapshot(), &*report, None);
    check(&report);
    let img = red(&file);
    assert!(img.iter().all(|v| v.is_finite()));
    let (left, right) = halves(&img);
    assert!(right > 0.1, "the floor under the faceset light: {right}");
    assert!(
        right > 2.0 * left,
        "under the light {right}, under the black face {left}"
    );
}
