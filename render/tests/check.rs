//! `Renderer::check` says what a render of the same snapshot says about its preparation,
//! the same text once each, without opening a driver or building a mesh's whole BVH.

mod scene_support;

use nodal_engine::Engine;
use nodal_nsi::ascii::read_stream;
use nodal_nsi::diagnostic::Collect;
use nodal_nsi::{Diagnostic, Level};
use nodal_render::frame::Renderer;
use scene_support::null_view;
use std::sync::Arc;

/// Problems of every kind a frame's preparation finds.
const PROBLEMS: &str = r#"
Create "t" "transform"
SetAttributeAtTime "t" 0 "transformationmatrix" "doublematrix" 1 [1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1]
SetAttributeAtTime "t" 1 "transformationmatrix" "doublematrix" 1 [1 0 0 0 0 1 0 0 0 0 1 0 1 0 0 1]
Connect "t" "" ".root" "objects"
Create "m" "mesh"
SetAttribute "m" "nvertices" "int" 2 [3 3] "P" "point" 6 [ -1 -1 -5  1 -1 -5  0 1 -5  0 0 0  0 0 0  0 0 0 ]
SetAttribute "m" "N" "normal" 4 [ 0 0 1  0 0 1  0 0 1  0 0 1 ] "subdivision.scheme" "string" 1 "catmull-clark"
Connect "m" "" "t" "objects"
Create "flat" "transform"
SetAttribute "flat" "transformationmatrix" "doublematrix" 1 [1 0 0 0 0 0 0 0 0 0 1 0 0 0 0 1]
Connect "flat" "" ".root" "objects"
Connect "m" "" "flat" "objects"
Create "c" "curves"
SetAttribute "c" "nvertices" "int" 1 4 "P" "point" 4 [ 0 0 0  1 1 1  2 2 2  3 3 3 ]
Connect "c" "" ".root" "objects"
Create "s" "shader"
SetAttribute "s" "shaderfilename" "string" 1 "emitter" "nosuch" "float" 1 1
Create "gone" "shader"
SetAttribute "gone" "shaderfilename" "string" 1 "/nonexistent/gone.oso"
Connect "gone" "Cout" "s" "Cs"
Create "a" "attributes"
Connect "s" "Ci" "a" "surfaceshader"
Connect "a" "" "m" "geometryattributes"
SetAttribute "cam" "fov" "float" 1 -5
Create "nodrv" "outputlayer"
SetAttribute "nodrv" "variablename" "string" 1 "z" "filter" "string" 1 "nosuchfilter"
Connect "nodrv" "" "scr" "outputlayers"
SetAttribute "layer" "scalarformat" "string" 1 "nosuchformat"
Create "lonely" "screen"
Connect "nodrv" "" "lonely" "outputlayers"
"#;

fn snapshot(stream: &str) -> (Engine, Arc<Collect>) {
    let report = Arc::new(Collect::default());
    let mut engine = Engine::new(report.clone());
    read_stream(stream.as_bytes(), "<test>", &mut engine, &*report);
    engine.synchronize();
    assert_eq!(report.take(), vec![], "the stream itself is clean");
    (engine, report)
}

fn messages(d: Vec<Diagnostic>) -> Vec<String> {
    let mut m: Vec<String> = (d.into_iter())
        .filter(|d| d.level >= Level::Warning)
        .map(|d| format!("{:?}: {}", d.level, d.message))
        .collect();
    m.sort();
    m
}

#[test]
fn a_check_says_what_a_render_says_once_each() {
    let (mut engine, report) = snapshot(&format!("{}{PROBLEMS}", null_view("Ci")));
    let snap = engine.snapshot();
    let checked = Renderer::check(&snap, &*report);
    let check = messages(report.take());
    Renderer::new().render(&snap, &*report, None);
    let render = messages(report.take());
    assert_eq!(check, render);
    for word in [
        "motion blur",
        "1 degenerate face(s) dropped",
        "\"N\"",
        "subdivision (catmull-clark)",
        "instance(s) cannot be traced",
        "curves \"c\": this geometry type is not rendered yet",
        "has no parameter \"nosuch\"",
        "cannot find \"/nonexistent/gone.oso\"",
        "fov",
        "outputlayer \"nodrv\" of",
        "unknown filter \"nosuchfilter\"",
        "unknown format \"nosuchformat\"",
        "screen \"lonely\"",
    ] {
        assert_eq!(
            check.iter().filter(|m| m.contains(word)).count(),
            1,
            "{word:?} once in {check:#?}"
        );
    }
    assert_eq!(checked.views_rendered, 0);
    assert_eq!(checked.camera_rays, 0);
}

#[test]
fn a_check_builds_no_whole_bvh() {
    // 2 × 100² triangles: a render builds their BLAS, a check a stand-in of a few.
    let n = 100;
    let mut p = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            p.push(format!("{i} {j} -5"));
        }
    }
    let mut idx = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let a = j * (n + 1) + i;
            idx.push(format!("{a} {} {} {}", a + 1, a + n + 2, a + n + 1));
        }
    }
    // And a mesh of only zero-area faces: its instance is rejected by a check as by a
    // render.
    let flat: Vec<String> = (0..40)
        .map(|i| format!("{i} 0 0  {i} 0 0  {i} 0 0"))
        .collect();
    let stream = format!(
        "{view}Create \"g\" \"mesh\"\nSetAttribute \"g\" \"nvertices\" \"int\" {} [{}] \
         \"P\" \"point\" {} [{}] \"P.indices\" \"int\" {} [{}]\nConnect \"g\" \"\" \".root\" \"objects\"\n\
         Create \"f\" \"mesh\"\nSetAttribute \"f\" \"nvertices\" \"int\" 40 [{}] \"P\" \"point\" 120 [{}]\n\
         Connect \"f\" \"\" \".root\" \"objects\"\n",
        n * n,
        vec!["4"; n * n].join(" "),
        p.len(),
        p.join(" "),
        4 * n * n,
        idx.join(" "),
        vec!["3"; 40].join(" "),
        flat.join(" "),
        view = null_view("Ci"),
    );
    let (mut engine, report) = snapshot(&stream);
    let snap = engine.snapshot();
    let checked = Renderer::check(&snap, &*report);
    let check = messages(report.take());
    let rendered = Renderer::new().render(&snap, &*report, None);
    let render = messages(report.take());
    assert_eq!(check, render);
    assert!(
        check
            .iter()
            .any(|m| m.contains("1 instance(s) cannot be traced")),
        "{check:#?}"
    );
    assert_eq!(rendered.blas_built, 2);
    assert_eq!(checked.blas_built, 0);
}

#[test]
fn a_check_of_a_part_of_a_scene_is_quiet() {
    let (mut engine, report) = snapshot(
        "Create \"s\" \"shader\"\nSetAttribute \"s\" \"shaderfilename\" \"string\" 1 \"emitter\"\n\
         Create \"a\" \"attributes\"\nConnect \"s\" \"Ci\" \"a\" \"surfaceshader\"\n",
    );
    Renderer::check(&engine.snapshot(), &*report);
    assert_eq!(messages(report.take()), Vec::<String>::new());
}
