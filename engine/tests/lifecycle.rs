//! Rule tests of issue 3, part 1: node lifecycle (Create, Delete, Rename, node types,
//! missing handles), attributes (SetAttribute, SetAttributeAtTime, DeleteAttribute, mesh
//! validation) and connections (Connect, Disconnect, `.all`, cycles).

mod common;

use common::*;
use nodal_engine::NodeType;
use nodal_engine::attributes::Attr;
use nodal_engine::xform::Motion;
use nodal_nsi::{Code, Level};

// ---------------------------------------------------------------------------------------
// 1. Lifecycle

#[test]
fn root_and_global_exist_from_the_start() {
    let s = Scene::new();
    assert_eq!(s.handles(), [".global", ".root"]);
    assert_eq!(s.engine.node_type(".root"), Some(NodeType::Root));
    assert_eq!(s.engine.node_type(".global"), Some(NodeType::Global));
    // Re-creating them with their own type is the no-op of an existing handle.
    let mut s = s;
    let r = s.sync("Create \".root\" \"root\" Create \".global\" \"global\"");
    s.expect_quiet();
    assert!(r.is_empty(), "{r:?}");
}

#[test]
fn root_and_global_cannot_be_deleted_or_renamed() {
    let mut s = Scene::quiet(&(triangle("m") + "Connect \"m\" \"\" \".root\" \"objects\""));
    let r = s.sync(
        r#"
Delete ".root"
Delete ".global"
Delete ".root" "recursive" "int" 1 1
Rename ".root" "r"
Rename ".global" "g"
Create "x" "transform"
Rename "x" ".root"
Rename "x" ".global"
"#,
    );
    let e = Level::Error;
    let p = Code::PROTECTED_NODE;
    s.expect_all(&[
        (e, p, &["Delete", "\".root\""]),
        (e, p, &["Delete", "\".global\""]),
        (e, p, &["Delete", "\".root\""]),
        (e, p, &["Rename", "\".root\""]),
        (e, p, &["Rename", "\".global\""]),
        (e, p, &["Rename", "\"x\"", "\".root\""]),
        (e, p, &["Rename", "\"x\"", "\".global\""]),
    ]);
    assert_eq!(r.nodes_deleted, 0);
    assert_eq!(r.nodes_created, 1);
    assert_eq!(s.handles(), [".global", ".root", "m", "x"]);
    assert_eq!(s.engine.node_type("x"), Some(NodeType::Transform));
    // The root still holds its child.
    assert_eq!(s.paths(), [[".root", "m"]]);
}

#[test]
fn create_of_existing_handle() {
    let mut s = Scene::quiet(&(triangle("m") + "Connect \"m\" \"\" \".root\" \"objects\""));
    // Same type: a silent no-op that keeps the node's attributes.
    let r = s.sync("Create \"m\" \"mesh\"");
    s.expect_quiet();
    assert!(r.is_empty(), "{r:?}");
    assert!(s.engine.attributes_of("m").unwrap().get("P").is_some());
    // Another type: an error naming the handle and both types; the existing node is kept.
    let r = s.sync("Create \"m\" \"transform\"");
    s.expect_one(
        Level::Error,
        Code::NODE_EXISTS,
        &["\"m\"", "\"mesh\"", "\"transform\""],
    );
    assert!(r.is_empty(), "{r:?}");
    assert_eq!(s.engine.node_type("m"), Some(NodeType::Mesh));
    assert!(s.engine.attributes_of("m").unwrap().get("P").is_some());
    assert_eq!(s.paths(), [[".root", "m"]]);
}

#[test]
fn delete_removes_node_and_all_its_connections() {
    let mut s = Scene::quiet(&format!(
        "{}{}{}Create \"s\" \"shader\"\nConnect \"s\" \"\" \"a\" \"surfaceshader\"\nConnect \"m\" \"\" \"t\" \"objects\"\n",
        triangle("m"),
        transform_under("t", ".root", [1.0, 0.0, 0.0]),
        attributes_on("a", "m", "\"Cs\" \"color\" 1 [1 0 0]"),
    ));
    assert_eq!(
        s.connections(),
        [
            "t. -> .root.objects",
            "a. -> m.geometryattributes",
            "s. -> a.surfaceshader",
            "m. -> t.objects",
        ]
    );
    assert_eq!(s.resolved(&[".root", "t", "m"], "Cs").from, "a");
    let r = s.sync("Delete \"a\"");
    s.expect_quiet();
    assert_eq!(r.nodes_deleted, 1);
    assert_eq!(r.connections_changed, 2);
    assert_eq!(r.instances_attributes_changed, 1);
    assert!(s.engine.node_type("a").is_none());
    assert_eq!(s.connections(), ["t. -> .root.objects", "m. -> t.objects"]);
    assert!(s.instance(&[".root", "t", "m"]).attributes.is_empty());

    // Deleting a transform removes its connections in both directions: the mesh below it
    // is no longer reachable, but it still exists.
    let r = s.sync("Delete \"t\"");
    s.expect_quiet();
    assert_eq!(r.nodes_deleted, 1);
    assert_eq!(r.instances_removed, 1);
    assert_eq!(r.paths_removed, 2);
    assert!(s.connections().is_empty());
    assert!(s.paths().is_empty());
    assert_eq!(s.handles(), [".global", ".root", "m", "s"]);
}

/// A shader network feeding an attributes node: `recursive` deletes the network, except a
/// node that also feeds a survivor and a node whose connection has `strength` > 0 (and
/// what lies upstream of those).
#[test]
fn recursive_delete_takes_only_what_feeds_only_the_deleted() {
    let mut s = Scene::quiet(&format!(
        r#"{}{}{}
Create "surf" "shader"
Create "tex" "shader"
Create "noise" "shader"
Create "shared" "shader"
Create "other" "shader"
Create "strong" "shader"
Create "strongfeed" "shader"
Connect "m" "" ".root" "objects"
Connect "surf" "Ci" "a" "surfaceshader"
Connect "tex" "out" "surf" "color"
Connect "noise" "out" "tex" "uv"
Connect "shared" "out" "tex" "scale"
Connect "shared" "out" "other" "scale"
Connect "other" "Ci" "a2" "surfaceshader"
Connect "strong" "out" "surf" "roughness" "strength" "int" 1 1
Connect "strongfeed" "out" "strong" "in"
"#,
        triangle("m"),
        attributes_on("a", "m", "\"Cs\" \"color\" 1 [1 0 0]"),
        attributes_on("a2", "m", "\"matte\" \"int\" 1 1"),
    ));
    let r = s.sync("Delete \"a\" \"recursive\" \"int\" 1 1");
    s.expect_quiet();
    assert_eq!(r.nodes_deleted, 4, "a, surf, tex, noise");
    assert_eq!(
        s.handles(),
        [
            ".global",
            ".root",
            "a2",
            "m",
            "other",
            "shared",
            "strong",
            "strongfeed"
        ]
    );
    assert_eq!(
        s.connections(),
        [
            "a2. -> m.geometryattributes",
            "m. -> .root.objects",
            "shared.out -> other.scale",
            "other.Ci -> a2.surfaceshader",
            "strongfeed.out -> strong.in",
        ]
    );
    // The mesh (downstream of the attributes node) and its other attributes survive.
    let inst = s.instance(&[".root", "m"]);
    let names: Vec<String> = inst.attributes.iter().map(|a| a.name.to_string()).collect();
    assert_eq!(names, ["matte", "surfaceshader"]);
    assert_eq!(connected(&inst.attributes[1].value), "other");
}

/// On a transform the upstream nodes are its children and their attributes: a subtree that
/// feeds only the transform goes with it, a child also under another transform stays.
#[test]
fn recursive_delete_of_a_transform() {
    let mut s = Scene::quiet(&format!(
        "{}{}{}{}{}Connect \"m1\" \"\" \"t\" \"objects\"\nConnect \"m2\" \"\" \"t\" \"objects\"\nConnect \"m2\" \"\" \"t2\" \"objects\"\n",
        transform_under("t", ".root", [0.0; 3]),
        transform_under("t2", ".root", [0.0; 3]),
        triangle("m1"),
        triangle("m2"),
        attributes_on("a1", "m1", "\"matte\" \"int\" 1 1"),
    ));
    let r = s.sync("Delete \"t\" \"recursive\" \"int\" 1 1");
    s.expect_quiet();
    assert_eq!(r.nodes_deleted, 3, "t, m1, a1");
    assert_eq!(s.handles(), [".global", ".root", "m2", "t2"]);
    assert_eq!(s.paths(), [[".root", "t2", "m2"]]);
}

#[test]
fn rename_keeps_attributes_and_connections() {
    let mut s = Scene::quiet(&format!(
        "{}{}{}Create \"s\" \"shader\"\nConnect \"s\" \"\" \"a\" \"surfaceshader\"\nConnect \"m\" \"\" \"t\" \"objects\"\n",
        triangle("m"),
        transform_under("t", ".root", [3.0, 0.0, 0.0]),
        attributes_on("a", "m", "\"Cs\" \"color\" 1 [1 0 0]"),
    ));
    s.sync("Rename \"m\" \"m2\" Rename \"t\" \"t9\" Rename \"a\" \"b\" Rename \"s\" \"s2\"");
    s.expect_quiet();
    for gone in ["m", "t", "a", "s"] {
        assert!(s.engine.node_type(gone).is_none(), "{gone}");
    }
    assert_eq!(s.engine.node_type("m2"), Some(NodeType::Mesh));
    assert!(s.engine.attributes_of("m2").unwrap().get("P").is_some());
    assert!(s.engine.attributes_of("b").unwrap().get("Cs").is_some());
    assert_eq!(
        s.connections(),
        [
            "t9. -> .root.objects",
            "b. -> m2.geometryattributes",
            "s2. -> b.surfaceshader",
            "m2. -> t9.objects",
        ]
    );
    let path = [".root", "t9", "m2"];
    assert_eq!(translation(&s.instance(&path).world), [3.0, 0.0, 0.0]);
    assert_eq!(s.resolved(&path, "Cs").from, "b");
    assert_eq!(connected(&s.resolved(&path, "surfaceshader").value), "s2");
    // Renaming to the same handle does nothing.
    let r = s.sync("Rename \"m2\" \"m2\"");
    s.expect_quiet();
    assert!(r.is_empty(), "{r:?}");
}

#[test]
fn rename_onto_an_existing_handle_deletes_that_node_first() {
    let mut s = Scene::quiet(&format!(
        "{}{}{}{}Connect \"m\" \"\" \"t\" \"objects\"\nConnect \"vm\" \"\" \"victim\" \"objects\"\n{}",
        triangle("m"),
        triangle("vm"),
        transform_under("t", ".root", [0.0; 3]),
        transform_under("victim", ".root", [0.0; 3]),
        attributes_on("va", "victim", "\"matte\" \"int\" 1 1"),
    ));
    assert_eq!(s.paths(), [[".root", "t", "m"], [".root", "victim", "vm"]]);
    let r = s.sync("Rename \"m\" \"victim\"");
    s.expect_quiet();
    assert_eq!(r.nodes_deleted, 1);
    assert_eq!(s.engine.node_type("victim"), Some(NodeType::Mesh));
    assert!(s.engine.attributes_of("victim").unwrap().get("P").is_some());
    // The old "victim" transform went with all its connections: its child and its
    // attributes node still exist, unconnected.
    assert_eq!(
        s.connections(),
        ["t. -> .root.objects", "victim. -> t.objects"]
    );
    assert_eq!(s.handles(), [".global", ".root", "t", "va", "victim", "vm"]);
    assert_eq!(s.paths(), [[".root", "t", "victim"]]);
}

#[test]
fn every_node_type_of_the_book_is_accepted() {
    let types = [
        ("set", NodeType::Set),
        ("shader", NodeType::Shader),
        ("attributes", NodeType::Attributes),
        ("transform", NodeType::Transform),
        ("instances", NodeType::Instances),
        ("plane", NodeType::Plane),
        ("mesh", NodeType::Mesh),
        ("faceset", NodeType::FaceSet),
        ("curves", NodeType::Curves),
        ("cubiccurves", NodeType::Curves),
        ("particles", NodeType::Particles),
        ("procedural", NodeType::Procedural),
        ("volume", NodeType::Volume),
        ("vdbparticles", NodeType::VdbParticles),
        ("nurbs", NodeType::Nurbs),
        ("t-nurcc", NodeType::TNurcc),
        ("environment", NodeType::Environment),
        ("outputdriver", NodeType::OutputDriver),
        ("outputlayer", NodeType::OutputLayer),
        ("screen", NodeType::Screen),
        ("perspectivecamera", NodeType::PerspectiveCamera),
        ("orthographiccamera", NodeType::OrthographicCamera),
        ("fisheyecamera", NodeType::FisheyeCamera),
        ("cylindricalcamera", NodeType::CylindricalCamera),
        ("sphericalcamera", NodeType::SphericalCamera),
    ];
    let src: String = types
        .iter()
        .map(|(t, _)| format!("Create \"n_{t}\" \"{t}\"\n"))
        .collect();
    let mut s = Scene::new();
    let r = s.sync(&src);
    s.expect_quiet();
    assert_eq!(r.nodes_created, types.len());
    for (t, ty) in &types {
        assert_eq!(
            s.engine.node_type(&format!("n_{t}")).as_ref(),
            Some(ty),
            "{t}"
        );
    }
    // `root` and `global` are the types of the two nodes that always exist: creating them
    // under their own handles is a no-op; another node of those types is refused.
    s.sync("Create \".root\" \"root\" Create \".global\" \"global\"");
    s.expect_quiet();
    s.sync("Create \"r2\" \"root\" Create \"g2\" \"global\"");
    s.expect_all(&[
        (Level::Error, Code::PROTECTED_NODE, &["\"root\""]),
        (Level::Error, Code::PROTECTED_NODE, &["\"global\""]),
    ]);
    assert!(s.engine.node_type("r2").is_none());
    assert!(s.engine.node_type("g2").is_none());
}

#[test]
fn unknown_node_type_is_kept_with_a_warning() {
    let mut s = Scene::new();
    let r = s.sync(&(triangle("m") + "Create \"x\" \"bogus\"\nConnect \"m\" \"\" \"x\" \"objects\"\nConnect \"x\" \"\" \".root\" \"objects\"\nConnect \"m\" \"\" \".root\" \"objects\""));
    s.expect_one(
        Level::Warning,
        Code::UNKNOWN_NODE_TYPE,
        &["\"x\"", "\"bogus\""],
    );
    assert_eq!(r.nodes_created, 2);
    assert_eq!(
        s.engine.node_type("x"),
        Some(NodeType::Unknown("bogus".into()))
    );
    // It is stored and connected, but has no effect: nothing renders through it.
    assert_eq!(s.connections().len(), 3);
    assert_eq!(s.paths(), [[".root", "m"]]);
}

#[test]
fn calls_on_missing_handles_are_errors_and_the_rest_applies() {
    let mut s = Scene::new();
    s.sync(&format!(
        r#"
Delete "nope1"
{}
Rename "nope2" "x"
SetAttribute "nope3" "Cs" "color" 1 [1 0 0]
Connect "m" "" ".root" "objects"
SetAttributeAtTime "nope4" 0.5 "Cs" "color" 1 [1 0 0]
DeleteAttribute "nope5" "P"
Connect "nope6" "" ".root" "objects"
Connect "m" "" "nope7" "objects"
Create "t" "transform"
Disconnect "nope8" "" ".root" "objects"
Disconnect "m" "" "nope9" "objects"
Delete "nope10" "recursive" "int" 1 1
Connect "m" "" "t" "objects"
Connect "t" "" ".root" "objects"
"#,
        triangle("m")
    ));
    let e = Level::Error;
    let u = Code::UNKNOWN_NODE;
    let d = s.expect_all(&[
        (e, u, &["Delete", "\"nope1\""]),
        (e, u, &["Rename", "\"nope2\""]),
        (e, u, &["SetAttribute", "\"nope3\""]),
        (e, u, &["SetAttributeAtTime", "\"nope4\""]),
        (e, u, &["DeleteAttribute", "\"nope5\""]),
        (e, u, &["Connect", "\"nope6\""]),
        (e, u, &["Connect", "\"nope7\""]),
        (e, u, &["Disconnect", "\"nope8\""]),
        (e, u, &["Disconnect", "\"nope9\""]),
        (e, u, &["Delete", "\"nope10\""]),
    ]);
    // Each error points at its command in the stream.
    let lines: Vec<u32> = d
        .iter()
        .map(|d| d.location.as_ref().unwrap().line)
        .collect();
    assert_eq!(lines, [2, 6, 7, 9, 10, 11, 12, 14, 15, 16]);
    assert_eq!(s.paths(), [&[".root", "m"][..], &[".root", "t", "m"]]);
}

// ---------------------------------------------------------------------------------------
// 2. Attributes

fn matrix_text(tx: f64) -> String {
    translate(tx, 0.0, 0.0)
}

fn samples(s: &Scene, handle: &str, name: &str) -> Vec<(f64, f64)> {
    match s.engine.attributes_of(handle).unwrap().get(name) {
        Some(Attr::Samples(v)) => v
            .iter()
            .map(|(t, a)| (*t, a.as_f64().unwrap()[12]))
            .collect(),
        other => panic!("expected samples, got {other:?}"),
    }
}

#[test]
fn set_attribute_replaces_value_and_every_time_sample() {
    let mut s = Scene::quiet(
        &(triangle("m")
            + &transform_under("t", ".root", [0.0; 3])
            + "Connect \"m\" \"\" \"t\" \"objects\""),
    );
    s.sync(&format!(
        "SetAttributeAtTime \"t\" 0 {}\nSetAttributeAtTime \"t\" 1 {}",
        matrix_text(1.0),
        matrix_text(2.0)
    ));
    s.expect_quiet();
    assert_eq!(
        samples(&s, "t", "transformationmatrix"),
        [(0.0, 1.0), (1.0, 2.0)]
    );
    s.sync(&format!("SetAttribute \"t\" {}", matrix_text(7.0)));
    s.expect_quiet();
    match s
        .engine
        .attributes_of("t")
        .unwrap()
        .get("transformationmatrix")
    {
        Some(Attr::Static(a)) => assert_eq!(a.as_f64().unwrap()[12], 7.0),
        other => panic!("{other:?}"),
    }
    assert_eq!(
        translation(&s.instance(&[".root", "t", "m"]).world),
        [7.0, 0.0, 0.0]
    );
    // And a sample replaces the static value.
    s.sync(&format!(
        "SetAttributeAtTime \"t\" 0.25 {}",
        matrix_text(9.0)
    ));
    s.expect_quiet();
    assert_eq!(samples(&s, "t", "transformationmatrix"), [(0.25, 9.0)]);
}

#[test]
fn time_samples_are_sorted_and_replaced_at_equal_times() {
    let mut s = Scene::quiet(
        &(triangle("m")
            + &transform_under("t", ".root", [0.0; 3])
            + "Connect \"m\" \"\" \"t\" \"objects\""),
    );
    s.feed("DeleteAttribute \"t\" \"transformationmatrix\"");
    for (t, x) in [(1.0, 10.0), (-0.5, -5.0), (0.5, 5.0), (0.0, 0.5)] {
        s.feed(&format!("SetAttributeAtTime \"t\" {t} {}", matrix_text(x)));
    }
    s.engine.synchronize();
    s.expect_quiet();
    assert_eq!(
        samples(&s, "t", "transformationmatrix"),
        [(-0.5, -5.0), (0.0, 0.5), (0.5, 5.0), (1.0, 10.0)]
    );
    s.sync(&format!(
        "SetAttributeAtTime \"t\" 0.5 {}",
        matrix_text(50.0)
    ));
    s.expect_quiet();
    assert_eq!(
        samples(&s, "t", "transformationmatrix"),
        [(-0.5, -5.0), (0.0, 0.5), (0.5, 50.0), (1.0, 10.0)]
    );
    // The world matrix of the instance carries the same samples.
    match &s.instance(&[".root", "t", "m"]).world {
        Motion::Samples(v) => {
            let got: Vec<(f64, f64)> = v.iter().map(|(t, m)| (*t, m.w_axis.x)).collect();
            assert_eq!(got, [(-0.5, -5.0), (0.0, 0.5), (0.5, 50.0), (1.0, 10.0)]);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_sample_of_another_type_unsets_the_attribute() {
    let mut s = Scene::quiet(
        &(triangle("m")
            + &transform_under("t", ".root", [0.0; 3])
            + "Connect \"m\" \"\" \"t\" \"objects\""),
    );
    s.sync(&format!(
        "SetAttributeAtTime \"t\" 0 {}\nSetAttributeAtTime \"t\" 1 {}",
        matrix_text(1.0),
        matrix_text(2.0)
    ));
    s.expect_quiet();
    let r = s.sync(
        "SetAttributeAtTime \"t\" 0.5 \"transformationmatrix\" \"matrix\" 1 [1 0 0 0 0 1 0 0 0 0 1 0 4 0 0 1]",
    );
    s.expect_one(
        Level::Error,
        Code::INVALID_ATTRIBUTE,
        &[
            "\"t\"",
            "\"transformationmatrix\"",
            "matrix",
            "doublematrix",
            "unset",
        ],
    );
    assert!(
        s.engine
            .attributes_of("t")
            .unwrap()
            .get("transformationmatrix")
            .is_none()
    );
    // Unset: the transform is identity again.
    assert_eq!(
        static_matrix(&s.instance(&[".root", "t", "m"]).world),
        glam::DMat4::IDENTITY.to_cols_array()
    );
    assert_eq!(r.instances_moved, 1);
    // A sample of a different array length is a different type too.
    s.sync(
        "SetAttributeAtTime \"m\" 0 \"uv\" \"float[2]\" 1 [0 0]\nSetAttributeAtTime \"m\" 1 \"uv\" \"float[3]\" 1 [0 0 0]",
    );
    s.expect_one(Level::Error, Code::INVALID_ATTRIBUTE, &["\"m\"", "\"uv\""]);
    assert!(s.engine.attributes_of("m").unwrap().get("uv").is_none());
}

#[test]
fn delete_attribute_returns_to_the_default() {
    let mut s = Scene::quiet(&format!(
        "{}{}{}Connect \"m\" \"\" \"t\" \"objects\"\n",
        triangle("m"),
        transform_under("t", ".root", [5.0, 6.0, 7.0]),
        attributes_on("a", "t", "\"Cs\" \"color\" 1 [1 0 0] \"matte\" \"int\" 1 1"),
    ));
    let path = [".root", "t", "m"];
    assert_eq!(translation(&s.instance(&path).world), [5.0, 6.0, 7.0]);
    let r = s.sync("DeleteAttribute \"t\" \"transformationmatrix\"");
    s.expect_quiet();
    assert_eq!(r.instances_moved, 1);
    assert_eq!(
        static_matrix(&s.instance(&path).world),
        glam::DMat4::IDENTITY.to_cols_array()
    );
    let r = s.sync("DeleteAttribute \"a\" \"Cs\"");
    s.expect_quiet();
    assert_eq!(r.instances_attributes_changed, 1);
    assert!(s.attr(&path, "Cs").is_none());
    assert_eq!(int(&s.resolved(&path, "matte").value), 1);
    // Deleting an attribute that is not set is a no-op.
    let r = s.sync("DeleteAttribute \"a\" \"Cs\"");
    s.expect_quiet();
    assert!(r.is_empty(), "{r:?}");
}

/// A broken mesh is reported once, naming it, and skipped; the rest of the scene renders;
/// fixing it brings it back with a BLAS build.
fn broken_mesh_case(bad: &str, needle: &str, fix: &str) {
    let mut s = Scene::new();
    s.sync(&format!(
        "{}Create \"bad\" \"mesh\"\nSetAttribute \"bad\" {bad}\n{}Connect \"ok\" \"\" \".root\" \"objects\"\nConnect \"bad\" \"\" \".root\" \"objects\"\n",
        triangle("ok"),
        attributes_on("a", "bad", "\"matte\" \"int\" 1 1"),
    ));
    s.expect_one(
        Level::Error,
        Code::INVALID_GEOMETRY,
        &["mesh \"bad\"", needle, "not rendered"],
    );
    assert_eq!(s.paths(), [[".root", "ok"]]);
    assert!(s.engine.attributes_of("bad").unwrap().get("P").is_some());
    // Synchronizes that do not touch the mesh do not repeat the error.
    s.sync("SetAttribute \"ok\" \"P\" \"point\" 3 [0 0 1 1 0 1 0 1 1]");
    s.sync("SetAttribute \"a\" \"matte\" \"int\" 1 0");
    s.sync("");
    s.expect_quiet();
    assert_eq!(s.paths(), [[".root", "ok"]]);
    let r = s.sync(&format!("SetAttribute \"bad\" {fix}"));
    s.expect_quiet();
    assert_eq!(r.blas_build, ["bad"]);
    assert!(r.blas_refit.is_empty());
    assert_eq!(s.paths(), [[".root", "bad"], [".root", "ok"]]);
    assert_eq!(int(&s.resolved(&[".root", "bad"], "matte").value), 0);
}

#[test]
fn mesh_with_too_many_points_for_nvertices() {
    broken_mesh_case(
        "\"P\" \"point\" 4 [0 0 0 1 0 0 0 1 0 1 1 0] \"nvertices\" \"int\" 1 3",
        "\"P\" has 4 points but \"nvertices\" adds up to 3",
        "\"nvertices\" \"int\" 1 4",
    );
}

#[test]
fn mesh_with_nholes_that_do_not_match_nvertices() {
    broken_mesh_case(
        "\"P\" \"point\" 7 [0 0 0 4 0 0 4 4 0 0 4 0 1 1 0 2 1 0 1 2 0] \"nvertices\" \"int\" 2 [4 3] \"nholes\" \"int\" 1 0",
        "\"nholes\" describes 1 loops",
        "\"nholes\" \"int\" 1 1",
    );
}

#[test]
fn mesh_with_p_indices_count_mismatch() {
    broken_mesh_case(
        "\"P\" \"point\" 3 [0 0 0 1 0 0 0 1 0] \"nvertices\" \"int\" 1 3 \"P.indices\" \"int\" 2 [0 1]",
        "\"P.indices\" has 2 values but \"nvertices\" adds up to 3",
        "\"P.indices\" \"int\" 3 [0 1 2]",
    );
}

#[test]
fn mesh_with_p_indices_out_of_range() {
    broken_mesh_case(
        "\"P\" \"point\" 3 [0 0 0 1 0 0 0 1 0] \"nvertices\" \"int\" 1 3 \"P.indices\" \"int\" 3 [0 1 3]",
        "\"P.indices\"[2] = 3 is outside the 3 points",
        "\"P.indices\" \"int\" 3 [0 1 2]",
    );
    broken_mesh_case(
        "\"P\" \"point\" 3 [0 0 0 1 0 0 0 1 0] \"nvertices\" \"int\" 1 3 \"P.indices\" \"int\" 3 [0 -1 2]",
        "\"P.indices\"[1] = -1",
        "\"P.indices\" \"int\" 3 [0 1 2]",
    );
}

// ---------------------------------------------------------------------------------------
// 3. Connections

#[test]
fn connecting_an_existing_connection_is_a_no_op() {
    let mut s = Scene::quiet(&format!(
        "{}{}Connect \"m\" \"\" \".root\" \"objects\"\n",
        triangle("m"),
        attributes_on("a", "m", "\"matte\" \"int\" 1 1"),
    ));
    let before = s.connections();
    let r = s.sync(
        "Connect \"m\" \"\" \".root\" \"objects\"\nConnect \"a\" \"\" \"m\" \"geometryattributes\" \"priority\" \"int\" 1 5",
    );
    s.expect_quiet();
    assert!(r.is_empty(), "{r:?}");
    assert_eq!(r.connections_changed, 0);
    assert_eq!(s.connections(), before);
    assert_eq!(s.paths(), [[".root", "m"]]);
}

#[test]
fn disconnecting_a_missing_connection_is_not_an_error() {
    let mut s = Scene::quiet(&(triangle("m") + "Create \"t\" \"transform\""));
    let r = s.sync(
        "Disconnect \"m\" \"\" \"t\" \"objects\"\nDisconnect \"m\" \"\" \".root\" \"objects\"",
    );
    s.expect_quiet();
    assert!(r.is_empty(), "{r:?}");
}

#[test]
fn disconnect_all_from_the_root() {
    let mut s = Scene::quiet(&format!(
        "{}{}{}Create \"c\" \"perspectivecamera\"\nConnect \"c\" \"\" \".root\" \"objects\"\nConnect \"m1\" \"\" \"t\" \"objects\"\nConnect \"m2\" \"\" \".root\" \"objects\"\n",
        triangle("m1"),
        triangle("m2"),
        transform_under("t", ".root", [0.0; 3]),
    ));
    assert_eq!(s.paths().len(), 2);
    let r = s.sync("Disconnect \".all\" \"\" \".root\" \"objects\"");
    s.expect_quiet();
    assert_eq!(r.connections_changed, 3);
    assert_eq!(r.instances_removed, 2);
    assert!(r.cameras_changed);
    assert!(s.paths().is_empty());
    assert!(s.engine.cameras().is_empty());
    // Only the root's children were detached.
    assert_eq!(s.connections(), ["m1. -> t.objects"]);
}

#[test]
fn disconnect_all_as_destination_and_attribute_names() {
    let mut s = Scene::quiet(&format!(
        r#"{}{}{}{}{}
Connect "m" "" "t1" "objects"
Connect "m" "" "t2" "objects"
Create "s" "shader"
Connect "s" "Ci" "a" "surfaceshader"
Connect "s" "Ci" "a" "displacementshader"
Connect "s" "out" "a" "volumeshader"
"#,
        triangle("m"),
        transform_under("t1", ".root", [0.0; 3]),
        transform_under("t2", ".root", [0.0; 3]),
        attributes_on("a", "m", "\"matte\" \"int\" 1 1"),
        attributes_on("b", "m", "\"Cs\" \"color\" 1 [1 0 0]"),
    ));
    assert_eq!(s.paths().len(), 2);
    // `.all` as the destination: m leaves every parent's objects.
    s.sync("Disconnect \"m\" \"\" \".all\" \"objects\"");
    s.expect_quiet();
    assert!(s.paths().is_empty());
    // `.all` as the source attribute: both "Ci" connections go, "out" stays.
    s.sync("Disconnect \"s\" \".all\" \"a\" \"surfaceshader\" Disconnect \"s\" \".all\" \"a\" \"displacementshader\"");
    s.expect_quiet();
    assert!(
        s.connections()
            .contains(&"s.out -> a.volumeshader".to_string())
    );
    assert!(!s.connections().iter().any(|c| c.starts_with("s.Ci")));
    // `.all` as the destination attribute: everything from s to a.
    s.sync("Disconnect \"s\" \"out\" \"a\" \".all\"");
    s.expect_quiet();
    assert!(!s.connections().iter().any(|c| c.starts_with("s.")));
    // `.all` everywhere but the destination: everything into m.
    s.sync("Disconnect \".all\" \".all\" \"m\" \".all\"");
    s.expect_quiet();
    assert_eq!(
        s.connections(),
        ["t1. -> .root.objects", "t2. -> .root.objects"]
    );
}

#[test]
fn connect_needs_both_nodes_and_refuses_the_all_wildcard() {
    let mut s = Scene::quiet(&triangle("m"));
    let r = s.sync(
        "Connect \"m\" \"\" \"ghost\" \"objects\"\nConnect \"ghost\" \"\" \"m\" \"geometryattributes\"\nConnect \".all\" \"\" \".root\" \"objects\"\nConnect \"m\" \"\" \".root\" \"objects\"",
    );
    s.expect_all(&[
        (Level::Error, Code::UNKNOWN_NODE, &["Connect", "\"ghost\""]),
        (Level::Error, Code::UNKNOWN_NODE, &["Connect", "\"ghost\""]),
        (Level::Error, Code::BAD_CONNECTION, &["\".all\""]),
    ]);
    assert_eq!(r.connections_changed, 1);
    assert_eq!(s.connections(), ["m. -> .root.objects"]);
}

#[test]
fn hierarchy_cycles_are_rejected_naming_the_cycle() {
    let mut s = Scene::quiet(&format!(
        "{}{}{}{}Connect \"m\" \"\" \"t3\" \"objects\"\n",
        transform_under("t1", ".root", [0.0; 3]),
        transform_under("t2", "t1", [0.0; 3]),
        transform_under("t3", "t2", [0.0; 3]),
        triangle("m"),
    ));
    let before = s.connections();
    let r = s.sync(
        r#"
Connect "t1" "" "t3" "objects"
Connect "t2" "" "t2" "objects"
Connect ".root" "" "t1" "objects"
Create "i" "instances"
Connect "i" "" ".root" "objects"
Connect "t3" "" "i" "sourcemodels"
Connect "i" "" "t3" "objects"
"#,
    );
    let c = Code::CYCLE;
    let e = Level::Error;
    s.expect_all(&[
        (e, c, &["\"t1\" → \"t3\" → \"t2\" → \"t1\"", "rejected"]),
        (e, c, &["\"t2\" → \"t2\"", "rejected"]),
        (e, c, &["\".root\" → \"t1\" → \".root\"", "rejected"]),
        (e, c, &["\"i\" → \"t3\" → \"i\"", "rejected"]),
    ]);
    // Only the two valid connections were made.
    assert_eq!(r.connections_changed, 2);
    let mut after = before.clone();
    after.extend([
        "i. -> .root.objects".to_string(),
        "t3. -> i.sourcemodels".to_string(),
    ]);
    assert_eq!(s.connections(), after);
    assert_eq!(s.paths(), [[".root", "t1", "t2", "t3", "m"]]);
}

#[test]
fn shader_cycles_are_rejected_naming_the_cycle() {
    let mut s = Scene::quiet(
        r#"
Create "s1" "shader" Create "s2" "shader" Create "s3" "shader"
Connect "s1" "out" "s2" "in"
Connect "s2" "out" "s3" "in"
"#,
    );
    let r = s.sync("Connect \"s3\" \"out\" \"s1\" \"in\"\nConnect \"s1\" \"out\" \"s1\" \"other\"\nConnect \"s1\" \"out\" \"s3\" \"other\"");
    s.expect_all(&[
        (
            Level::Error,
            Code::CYCLE,
            &["\"s3\" → \"s1\" → \"s2\" → \"s3\"", "rejected"],
        ),
        (Level::Error, Code::CYCLE, &["\"s1\" → \"s1\""]),
    ]);
    // A second path between two shaders is not a cycle.
    assert_eq!(r.connections_changed, 1);
    assert_eq!(
        s.connections(),
        ["s1.out -> s2.in", "s2.out -> s3.in", "s1.out -> s3.other"]
    );
}

#[test]
fn deleting_a_geometry_or_camera_reports_its_instances_and_views() {
    let mut s = Scene::quiet(&format!(
        "{}{}{}Connect \"m\" \"\" \"t1\" \"objects\"\nConnect \"m\" \"\" \"t2\" \"objects\"\nCreate \"cam\" \"perspectivecamera\"\nConnect \"cam\" \"\" \"t1\" \"objects\"\n",
        triangle("m"),
        transform_under("t1", ".root", [0.0; 3]),
        transform_under("t2", ".root", [0.0; 3]),
    ));
    let r = s.sync("Delete \"m\"");
    s.expect_quiet();
    assert_eq!(r.nodes_deleted, 1);
    assert_eq!(r.paths_removed, 2);
    assert_eq!(r.instances_removed, 2);
    assert!(!r.cameras_changed);
    assert!(s.paths().is_empty());
    let r = s.sync("Delete \"cam\"");
    s.expect_quiet();
    assert_eq!(r.paths_removed, 1);
    assert!(r.cameras_changed);
    assert!(s.engine.cameras().is_empty());
}
