//! Camera hits shaded eight at a time (the default) give the image that shading each one
//! alone gives (`.global` `nodal.batchshading` 0), bit for bit: on a scene with a shader
//! network reading a primvar, several materials side by side and in a faceset, a holdout,
//! a half-transparent surface, an emitter seen directly and an AOV.

mod scene_support;

use scene_support::{channels, render_quietly, scratch, shader};
use std::path::Path;

const RES: usize = 40;

fn scene(file: &Path, batch: i32) -> String {
    let (lambert, emitter) = (shader("lambert.oso"), shader("emitter.oso"));
    let (surface, fbm, checker) = (
        shader("standardsurface.oso"),
        shader("fbm.oso"),
        shader("checker.oso"),
    );
    format!(
        r#"
SetAttribute ".global" "nodal.batchshading" "int" 1 {batch} "quality.shadingsamples" "int" 1 2
Create "camxf" "transform"
SetAttribute "camxf" "transformationmatrix" "doublematrix" 1 [1 0 0 0 0 1 0 0 0 0 1 0 0.3 -0.2 6 1]
Connect "camxf" "" ".root" "objects"
Create "cam" "perspectivecamera"
SetAttribute "cam" "fov" "float" 1 50
Connect "cam" "" "camxf" "objects"
Create "scr" "screen"
SetAttribute "scr" "resolution" "int[2]" 1 [{RES} {RES}] "oversampling" "int" 1 6
Connect "scr" "" "cam" "screens"
Create "drv" "outputdriver"
SetAttribute "drv" "drivername" "string" 1 "exr" "imagefilename" "string" 1 "{file}"
Create "ci" "outputlayer"
SetAttribute "ci" "variablename" "string" 1 "Ci" "scalarformat" "string" 1 "float" "withalpha" "int" 1 1
Connect "drv" "" "ci" "outputdrivers"
Connect "ci" "" "scr" "outputlayers"
Create "z" "outputlayer"
SetAttribute "z" "variablename" "string" 1 "z" "scalarformat" "string" 1 "float"
Connect "drv" "" "z" "outputdrivers"
Connect "z" "" "scr" "outputlayers"

Create "floor" "mesh"
SetAttribute "floor" "nvertices" "int" 2 [4 4] "P" "point" 6 [ -4 -3 -1  0 -3 0  0 3 0  -4 3 -1  4 -3 -1  4 3 -1 ] "P.indices" "int" 8 [0 1 2 3  1 4 5 2] "st" "float[2]" 6 [0 0  0.5 0  0.5 1  0 1  1 0  1 1]
Connect "floor" "" ".root" "objects"
Create "noise" "shader"
SetAttribute "noise" "shaderfilename" "string" 1 "{fbm}" "scale" "float" 1 6
Create "check" "shader"
SetAttribute "check" "shaderfilename" "string" 1 "{checker}" "scale" "float" 1 8 "color1" "color" 1 [0.8 0.2 0.1]
Create "std" "shader"
SetAttribute "std" "shaderfilename" "string" 1 "{surface}"
Connect "noise" "Fout" "std" "specular_roughness"
Connect "check" "Cout" "std" "base_color"
Create "fa" "attributes"
Connect "std" "Ci" "fa" "surfaceshader"
Connect "fa" "" "floor" "geometryattributes"
Create "right" "faceset"
SetAttribute "right" "faces" "int" 1 1
Connect "right" "" "floor" "facesets"
Create "grey" "shader"
SetAttribute "grey" "shaderfilename" "string" 1 "{lambert}" "Kd" "float" 1 0.5
Create "ga" "attributes"
Connect "grey" "Ci" "ga" "surfaceshader"
Connect "ga" "" "right" "geometryattributes"

Create "veil" "mesh"
SetAttribute "veil" "nvertices" "int" 1 4 "P" "point" 4 [ -1 -1 1  1 -1 1  1 0.5 1  -1 0.5 1 ]
Connect "veil" "" ".root" "objects"
Create "half" "shader"
SetAttribute "half" "shaderfilename" "string" 1 "{surface}" "opacity" "color" 1 [0.5 0.5 0.5]
Create "va" "attributes"
Connect "half" "Ci" "va" "surfaceshader"
Connect "va" "" "veil" "geometryattributes"

Create "cutout" "mesh"
SetAttribute "cutout" "nvertices" "int" 1 4 "P" "point" 4 [ 1.5 0.5 0.5  2.5 0.5 0.5  2.5 1.5 0.5  1.5 1.5 0.5 ]
Connect "cutout" "" ".root" "objects"
Create "ma" "attributes"
SetAttribute "ma" "matte" "int" 1 1
Connect "ma" "" "cutout" "geometryattributes"

Create "lamp" "mesh"
SetAttribute "lamp" "nvertices" "int" 1 4 "P" "point" 4 [ -2.5 1.5 1  -1.5 1.5 1  -1.5 2.5 1.5  -2.5 2.5 1.5 ]
Connect "lamp" "" ".root" "objects"
Create "em" "shader"
SetAttribute "em" "shaderfilename" "string" 1 "{emitter}" "power" "float" 1 40
Create "la" "attributes"
Connect "em" "Ci" "la" "surfaceshader"
Connect "la" "" "lamp" "geometryattributes"
RenderControl "action" "string" 1 "start"
RenderControl "action" "string" 1 "wait"
"#,
        file = file.display()
    )
}

#[test]
fn batched_camera_shading_renders_the_same_image() {
    let (batched, alone) = (
        scratch("batch_shading", "batched.exr"),
        scratch("batch_shading", "alone.exr"),
    );
    render_quietly(&scene(&batched, 1));
    render_quietly(&scene(&alone, 0));
    let (a, b) = (channels(&batched), channels(&alone));
    assert_eq!(
        a.keys().collect::<Vec<_>>(),
        b.keys().collect::<Vec<_>>(),
        "channels"
    );
    for (name, va) in &a {
        let vb = &b[name];
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert!(bits(va) == bits(vb), "channel {name} differs");
    }
    // The frame shows something of each part: lit floor, emitter, holdout.
    let r = &a["Ci.R"];
    let lit = r.iter().filter(|&&x| x > 0.01).count();
    assert!(lit > RES * RES / 4, "{lit} lit pixels");
    assert!(r.iter().any(|&x| x > 1.0), "the emitter is seen");
    assert!(a["Ci.A"].contains(&0.0), "the holdout cuts alpha");
}
