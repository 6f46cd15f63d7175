//! What is not rendered yet says so, once: motion blur (a scene with time samples, a
//! transform's or a geometry attribute's, renders at time 0), subdivision (a mesh renders
//! as its polygons) and geometry types other than meshes (once per type); a still polygon
//! scene says nothing.

mod scene_support;

use nodal_engine::Engine;
use nodal_nsi::Diagnostic;
use nodal_nsi::ascii::read_stream;
use nodal_nsi::diagnostic::Collect;
use nodal_render::frame::Renderer;
use scene_support::{null_view, problems};
use std::sync::Arc;

/// A view of `z` over a triangle under the transform `t`.
fn base() -> String {
    null_view("z")
        + r#"
Create "t" "transform"
Connect "t" "" ".root" "objects"
Create "m" "mesh"
SetAttribute "m" "nvertices" "int" 1 3 "P" "point" 3 [ -1 -1 -5  1 -1 -5  0 1 -5 ]
Connect "m" "" "t" "objects"
"#
}

/// The warnings of two frames of `base()` + `extra`.
fn warnings(extra: &str) -> Vec<Diagnostic> {
    let report = Arc::new(Collect::default());
    let mut engine = Engine::new(report.clone());
    read_stream(
        format!("{}{extra}", base()).as_bytes(),
        "<test>",
        &mut engine,
        &*report,
    );
    engine.synchronize();
    let mut r = Renderer::new();
    for _ in 0..2 {
        r.render(&engine.snapshot(), &*report, None);
    }
    problems(&report)
}

#[test]
fn time_samples_are_reported_once_as_not_rendered() {
    assert_eq!(warnings(""), vec![]);
    let moved = warnings(
        "SetAttributeAtTime \"t\" 0 \"transformationmatrix\" \"doublematrix\" 1 [1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1]\n\
         SetAttributeAtTime \"t\" 1 \"transformationmatrix\" \"doublematrix\" 1 [1 0 0 0 0 1 0 0 0 0 1 0 1 0 0 1]\n",
    );
    assert_eq!(moved.len(), 1, "{moved:#?}");
    assert!(
        moved[0].message.contains("\"m\"") && moved[0].message.contains("motion blur"),
        "{}",
        moved[0].message
    );
    let deformed = warnings(
        "SetAttributeAtTime \"m\" 0 \"P\" \"point\" 3 [ -1 -1 -5  1 -1 -5  0 1 -5 ]\n\
         SetAttributeAtTime \"m\" 1 \"P\" \"point\" 3 [ -1 -1 -6  1 -1 -6  0 1 -6 ]\n",
    );
    assert_eq!(deformed.len(), 1, "{deformed:#?}");
    assert!(
        deformed[0].message.contains("\"P\" of \"m\""),
        "{}",
        deformed[0].message
    );
}

#[test]
fn subdivision_is_reported_once_as_not_applied() {
    let w = warnings("SetAttribute \"m\" \"subdivision.scheme\" \"string\" 1 \"catmull-clark\"\n");
    assert_eq!(w.len(), 1, "{w:#?}");
    assert!(
        w[0].message.contains("catmull-clark") && w[0].message.contains("\"m\""),
        "{}",
        w[0].message
    );
}

#[test]
fn a_geometry_type_not_rendered_is_reported_once_for_all_its_nodes() {
    let mut extra = String::new();
    for i in 0..5 {
        extra += &format!(
            "Create \"p{i}\" \"particles\"\nSetAttribute \"p{i}\" \"P\" \"point\" 1 [0 0 -5] \"width\" \"float\" 1 0.1\nConnect \"p{i}\" \"\" \".root\" \"objects\"\n"
        );
    }
    let w = warnings(&extra);
    assert_eq!(w.len(), 1, "{w:#?}");
    assert!(
        w[0].message.contains("particles \"p")
            && w[0].message.contains("nor is any other particles node"),
        "{}",
        w[0].message
    );
}
