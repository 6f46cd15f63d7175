//! Shader networks in the snapshot: upstream order, links, handle parameters, and
//! revisions that move only for the networks an edit touched.

use nodal_engine::Engine;
use nodal_engine::networks::{ShaderLink, slot_shader};
use nodal_nsi::ascii::read_stream;
use nodal_nsi::diagnostic::Collect;
use std::sync::Arc;

fn feed(e: &mut Engine, c: &Collect, src: &str) -> nodal_engine::ChangeReport {
    read_stream(src.as_bytes(), "t.nsi", e, c);
    e.synchronize()
}

const SCENE: &str = r#"
Create "m" "mesh"
SetAttribute "m" "P" "point" 3 [0 0 0 1 0 0 0 1 0] "nvertices" "int" 1 3
Connect "m" "" ".root" "objects"
Create "m2" "mesh"
SetAttribute "m2" "P" "point" 3 [0 0 0 1 0 0 0 1 0] "nvertices" "int" 1 3
Connect "m2" "" ".root" "objects"
Create "a" "attributes"
Connect "a" "" "m" "geometryattributes"
Create "a2" "attributes"
Connect "a2" "" "m2" "geometryattributes"
Create "noise" "shader"
SetAttribute "noise" "shaderfilename" "string" 1 "fbm" "octaves" "int" 1 4
Create "check" "shader"
SetAttribute "check" "shaderfilename" "string" 1 "checker"
Create "mat" "shader"
SetAttribute "mat" "shaderfilename" "string" 1 "standardsurface"
Connect "noise" "out" "check" "scale"
Connect "check" "Cout" "mat" "base_color"
Connect "noise" "out" "mat" "specular_roughness"
Create "cam" "transform"
Connect "cam" "" ".root" "objects"
Connect "cam" "" "mat" "spacename"
Connect "mat" "" "a" "surfaceshader"
Create "lam" "shader"
SetAttribute "lam" "shaderfilename" "string" 1 "lambert"
Connect "lam" "" "a2" "surfaceshader"
"#;

#[test]
fn networks_list_upstream_shaders_first_with_their_links() {
    let c = Arc::new(Collect::default());
    let mut e = Engine::new(c.clone());
    let report = feed(&mut e, &c, SCENE);
    assert!(c.take().is_empty());
    assert_eq!(
        report
            .shaders_recompile
            .iter()
            .map(|s| s.to_string())
            .collect::<Vec<_>>(),
        ["lam", "mat"]
    );
    let snap = e.snapshot();
    assert_eq!(snap.networks.len(), 2);
    let mat = snap.networks.iter().find(|n| n.root == "mat").unwrap();
    let names: Vec<String> = mat.nodes.iter().map(|n| n.handle.to_string()).collect();
    assert_eq!(names, ["noise", "check", "mat"]);
    assert_eq!(
        mat.links,
        [
            ShaderLink {
                from: 0,
                from_attr: "out".into(),
                to: 1,
                to_attr: "scale".into()
            },
            ShaderLink {
                from: 1,
                from_attr: "Cout".into(),
                to: 2,
                to_attr: "base_color".into()
            },
            ShaderLink {
                from: 0,
                from_attr: "out".into(),
                to: 2,
                to_attr: "specular_roughness".into()
            },
        ]
    );
    assert_eq!(mat.handles.len(), 1);
    let h = &mat.handles[0];
    assert_eq!(
        (h.node, h.attr.to_string(), h.handle.to_string()),
        (2, "spacename".into(), "cam".into())
    );
    // The handle's node is under .root: its world matrix travels with it, for spaces.
    assert!(h.world.is_some());
    assert!(mat.nodes[0].attributes.get("octaves").is_some());
    // Instances find their network by key.
    let inst = snap
        .instances
        .iter()
        .find(|i| *i.path.last().unwrap() == "m")
        .unwrap();
    assert_eq!(
        slot_shader(&inst.attributes, "surfaceshader"),
        Some(mat.key)
    );
}

#[test]
fn an_edit_moves_only_the_revision_of_its_network() {
    let c = Arc::new(Collect::default());
    let mut e = Engine::new(c.clone());
    feed(&mut e, &c, SCENE);
    let before = e.snapshot();
    let rev = |s: &nodal_engine::RenderSnapshot, root: &str| {
        s.networks.iter().find(|n| n.root == root).unwrap().revision
    };
    // An upstream parameter of "mat"'s network.
    let report = feed(&mut e, &c, r#"SetAttribute "noise" "octaves" "int" 1 6"#);
    assert_eq!(
        report
            .shaders_recompile
            .iter()
            .map(|s| s.to_string())
            .collect::<Vec<_>>(),
        ["mat"]
    );
    assert!(report.blas_build.is_empty() && report.blas_refit.is_empty());
    let after = e.snapshot();
    assert_ne!(rev(&before, "mat"), rev(&after, "mat"));
    assert_eq!(rev(&before, "lam"), rev(&after, "lam"));
    // A connection inside the lambert network.
    let report = feed(
        &mut e,
        &c,
        "Create \"tex\" \"shader\"\nConnect \"tex\" \"Cout\" \"lam\" \"Cs\"",
    );
    assert_eq!(
        report
            .shaders_recompile
            .iter()
            .map(|s| s.to_string())
            .collect::<Vec<_>>(),
        ["lam"]
    );
    let last = e.snapshot();
    assert_eq!(rev(&after, "mat"), rev(&last, "mat"));
    assert_ne!(rev(&after, "lam"), rev(&last, "lam"));
    assert_eq!(
        last.networks
            .iter()
            .find(|n| n.root == "lam")
            .unwrap()
            .nodes
            .len(),
        2
    );
    // Moving a mesh recompiles nothing.
    let report = feed(
        &mut e,
        &c,
        "Create \"t\" \"transform\"\nSetAttribute \"t\" \"transformationmatrix\" \"doublematrix\" 1 [1 0 0 0 0 1 0 0 0 0 1 0 3 0 0 1]",
    );
    assert!(report.shaders_recompile.is_empty());
}
