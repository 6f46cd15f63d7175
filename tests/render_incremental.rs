//! The engine's changes drive the renderer's BVH work across frames: a transform edit
//! touches only the TLAS, a `P` edit with the same topology refits that one BLAS, a
//! topology edit rebuilds that one BLAS, a shader or attribute edit builds no BVH.

mod session_support;

use nodal_render::accel::TlasUpdate;
use session_support::Session;

const SCENE: &str = r#"
Create "a" "mesh"
SetAttribute "a" "nvertices" "int" 1 4 "P" "point" 4 [ -1 -1 0  1 -1 0  1 1 0  -1 1 0 ]
Create "b" "mesh"
SetAttribute "b" "nvertices" "int" 1 3 "P" "point" 3 [ 0 0 -1  1 0 -1  0 1 -1 ]
Create "ta" "transform" Connect "a" "" "ta" "objects" Connect "ta" "" ".root" "objects"
Create "tb" "transform" Connect "b" "" "tb" "objects" Connect "tb" "" ".root" "objects"
Create "attr" "attributes" Connect "attr" "" "ta" "geometryattributes"
Create "sh" "shader" Connect "sh" "" "attr" "surfaceshader"
Create "cam_xf" "transform"
SetAttribute "cam_xf" "transformationmatrix" "doublematrix" 1 [ 1 0 0 0 0 1 0 0 0 0 1 0 0 0 4 1 ]
Connect "cam_xf" "" ".root" "objects"
Create "cam" "perspectivecamera" Connect "cam" "" "cam_xf" "objects"
Create "scr" "screen" SetAttribute "scr" "resolution" "int[2]" 1 [ 8 8 ]
Connect "scr" "" "cam" "screens"
Create "z" "outputlayer"
SetAttribute "z" "variablename" "string" 1 "z" "variablesource" "string" 1 "builtin" "layertype" "string" 1 "scalar"
Connect "z" "" "scr" "outputlayers"
Create "drv" "outputdriver" SetAttribute "drv" "drivername" "string" 1 "null"
Connect "drv" "" "z" "outputdrivers"
"#;

#[test]
fn each_kind_of_edit_does_only_its_own_bvh_work() {
    let mut s = Session::from_nsi(SCENE);
    let first = s.frame();
    assert_eq!((first.blas_built, first.blas_refit), (2, 0), "{first:?}");
    assert_eq!(first.tlas, Some(TlasUpdate::Rebuilt));
    assert_eq!(first.views_rendered, 1);

    // Nothing changed: no BVH work at all.
    let again = s.frame();
    assert_eq!(
        (again.blas_built, again.blas_refit, again.tlas),
        (0, 0, Some(TlasUpdate::Unchanged))
    );

    // A transform edit: no BLAS work, the TLAS follows.
    s.apply(r#"SetAttribute "tb" "transformationmatrix" "doublematrix" 1 [ 1 0 0 0 0 1 0 0 0 0 1 0 0.5 0 0 1 ]"#);
    let moved = s.frame();
    assert_eq!((moved.blas_built, moved.blas_refit), (0, 0), "{moved:?}");
    assert_ne!(moved.tlas, Some(TlasUpdate::Unchanged));

    // Same topology, new points: one refit.
    s.apply(r#"SetAttribute "a" "P" "point" 4 [ -1 -1 0.5  1 -1 0  1 1 0  -1 1 0 ]"#);
    let refit = s.frame();
    assert_eq!((refit.blas_built, refit.blas_refit), (0, 1), "{refit:?}");

    // New topology: one build.
    s.apply(r#"SetAttribute "b" "nvertices" "int" 1 4 "P" "point" 4 [ 0 0 -1  1 0 -1  1 1 -1  0 1 -1 ]"#);
    let rebuilt = s.frame();
    assert_eq!(
        (rebuilt.blas_built, rebuilt.blas_refit),
        (1, 0),
        "{rebuilt:?}"
    );

    // A shader parameter and an attribute: no BVH work.
    s.apply(r#"SetAttribute "sh" "Kd" "float" 1 0.3 SetAttribute "attr" "matte" "int" 1 1"#);
    let shading = s.frame();
    assert_eq!(
        (shading.blas_built, shading.blas_refit, shading.tlas),
        (0, 0, Some(TlasUpdate::Unchanged)),
        "{shading:?}"
    );

    // A second instance of "a" reuses its BLAS.
    s.apply(r#"Create "ta2" "transform" Connect "a" "" "ta2" "objects" Connect "ta2" "" ".root" "objects""#);
    let instanced = s.frame();
    assert_eq!(
        (instanced.blas_built, instanced.blas_refit),
        (0, 0),
        "{instanced:?}"
    );
    assert_eq!(instanced.tlas, Some(TlasUpdate::Rebuilt));
    let errors: Vec<_> = s
        .report
        .take()
        .into_iter()
        .filter(|d| d.level >= nodal_nsi::Level::Error)
        .collect();
    assert!(errors.is_empty(), "{errors:?}");
}
