use nodal_engine::{Engine, ValueView};
use nodal_nsi::ascii::read_stream;
use nodal_nsi::diagnostic::Collect;
use std::sync::Arc;

fn engine(src: &str) -> (Engine, Arc<Collect>) {
    let c = Arc::new(Collect::default());
    let mut e = Engine::new(c.clone());
    read_stream(src.as_bytes(), "t.nsi", &mut e, &*c);
    e.synchronize();
    (e, c)
}

#[test]
fn two_transforms_two_instances() {
    let (mut e, c) = engine(
        r#"
Create "m" "mesh"
SetAttribute "m" "P" "point" 3 [0 0 0 1 0 0 0 1 0] "nvertices" "int" 1 3
Create "t1" "transform"
SetAttribute "t1" "transformationmatrix" "doublematrix" 1 [1 0 0 0 0 1 0 0 0 0 1 0 5 0 0 1]
Create "t2" "transform"
Connect "m" "" "t1" "objects"
Connect "m" "" "t2" "objects"
Connect "t1" "" ".root" "objects"
Connect "t2" "" ".root" "objects"
Create "a" "attributes"
SetAttribute "a" "visibility" "int" 1 0 "visibility.camera" "int" 1 1
Connect "a" "" "t1" "geometryattributes"
Create "s" "shader"
Connect "s" "" "a" "surfaceshader"
"#,
    );
    assert!(c.take().is_empty());
    let inst = e.instances();
    assert_eq!(inst.len(), 2);
    assert_eq!(
        inst[0]
            .path
            .iter()
            .map(|h| h.to_string())
            .collect::<Vec<_>>(),
        [".root", "t1", "m"]
    );
    assert_eq!(inst[0].world.nsi_array()[12], 5.0);
    assert_eq!(inst[1].world.nsi_array()[12], 0.0);
    let names: Vec<String> = inst[0]
        .attributes
        .iter()
        .map(|a| a.name.to_string())
        .collect();
    assert_eq!(names, ["surfaceshader", "visibility", "visibility.camera"]);
    assert_eq!(
        inst[0].attributes[0].value,
        ValueView::Connected("s".into())
    );
    assert!(inst[1].attributes.is_empty());
    e.check_integrity().unwrap();

    // Move t2: one instance moves, no BLAS work.
    read_stream(
        &br#"SetAttribute "t2" "transformationmatrix" "doublematrix" 1 [1 0 0 0 0 1 0 0 0 0 1 0 0 7 0 1]"#[..],
        "edit",
        &mut e,
        &*c,
    );
    let r = e.synchronize();
    assert_eq!(r.instances_moved, 1);
    assert!(r.blas_build.is_empty() && r.blas_refit.is_empty());
    // No-op sync.
    assert!(e.synchronize().is_empty());
    // Cycle rejected.
    read_stream(
        &br#"Connect "t1" "" "t1" "objects" Connect ".root" "" "t2" "objects""#[..],
        "cyc",
        &mut e,
        &*c,
    );
    e.synchronize();
    let d = c.take();
    assert_eq!(d.len(), 2, "{d:?}");
    assert!(d[0].message.contains("cycle"), "{}", d[0]);
    println!("{}\n{}", d[0], d[1]);
}

#[test]
fn non_attributes_source_ignored() {
    let (mut e, _c) = engine(
        r#"
Create "m0" "mesh" Create "t0" "transform" Create "a0" "attributes"
SetAttribute "m0" "P" "point" 3 [0 0 0 1 0 0 0 1 0] "nvertices" "int" 1 3
Connect "m0" "" ".root" "objects"
Connect "t0" "" "m0" "geometryattributes"
"#,
    );
    read_stream(
        &br#"Connect "a0" "" "t0" "geometryattributes""#[..],
        "x",
        &mut e,
        &*_c,
    );
    e.synchronize();
    assert!(
        e.instances()[0].attributes.is_empty(),
        "{:?}",
        e.instances()[0].attributes
    );
}

#[test]
fn snapshot_is_shared_until_something_changes() {
    let (mut e, _c) = engine(
        r#"
Create "m" "mesh" SetAttribute "m" "P" "point" 3 [0 0 0 1 0 0 0 1 0] "nvertices" "int" 1 3
Create "t1" "transform" Create "t2" "transform"
Connect "m" "" "t1" "objects" Connect "m" "" "t2" "objects"
Connect "t1" "" ".root" "objects" Connect "t2" "" ".root" "objects"
Create "cam" "perspectivecamera" Connect "cam" "" "t1" "objects"
Create "s" "screen" Connect "s" "" "cam" "screens"
Create "l" "outputlayer" Connect "l" "" "s" "outputlayers"
Create "d" "outputdriver" Connect "d" "" "l" "outputdrivers"
"#,
    );
    let a = e.snapshot();
    assert_eq!(a.geometries.len(), 1);
    assert_eq!(a.instances.len(), 2);
    assert!(a.instances.iter().all(|i| i.geometry == 0));
    assert_ne!(a.instances[0].id, a.instances[1].id);
    assert_eq!(a.views.len(), 1);
    assert_eq!(a.views[0].layers[0].drivers[0].handle, "d");
    e.synchronize();
    assert!(
        Arc::ptr_eq(&a, &e.snapshot()),
        "a no-op synchronize republishes nothing"
    );
    read_stream(
        &br#"SetAttribute "m" "P" "point" 3 [0 0 1 1 0 0 0 1 0]"#[..],
        "edit",
        &mut e,
        &*_c,
    );
    let r = e.synchronize();
    assert_eq!(r.blas_refit, vec![nodal_nsi::NsiStr::from("m")]);
    let b = e.snapshot();
    assert!(b.generation > a.generation);
    let (ga, gb) = (&a.geometries[0], &b.geometries[0]);
    assert_eq!(ga.key, gb.key);
    assert_eq!(ga.topology_revision, gb.topology_revision);
    assert_ne!(ga.points_revision, gb.points_revision);
    // The old snapshot is untouched by the edit.
    match &*ga.decl {
        nodal_engine::geometry::GeometryDecl::Mesh(m) => assert_eq!(m.p[0].1[2], 0.0),
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_geometry_turning_invalid_and_valid_again_leaves_and_rejoins_the_snapshot() {
    let (mut e, c) = engine(
        r#"
Create "m" "mesh" SetAttribute "m" "P" "point" 3 [0 0 0 1 0 0 0 1 0] "nvertices" "int" 1 3
Create "t1" "transform" Create "t2" "transform"
Connect "m" "" "t1" "objects" Connect "m" "" "t2" "objects"
Connect "t1" "" ".root" "objects" Connect "t2" "" ".root" "objects"
"#,
    );
    let counts = |e: &mut Engine| {
        let s = e.snapshot();
        (s.geometries.len(), s.instances.len())
    };
    assert_eq!(counts(&mut e), (1, 2));
    // Attribute edits only: the snapshot after each builds on the one before.
    for (edit, expected) in [
        (r#"SetAttribute "m" "nvertices" "int" 1 4"#, (0, 0)),
        (r#"SetAttribute "m" "nvertices" "int" 1 3"#, (1, 2)),
    ] {
        read_stream(edit.as_bytes(), "edit", &mut e, &*c);
        e.synchronize();
        assert_eq!(counts(&mut e), expected, "after {edit}");
    }
}

#[test]
fn a_screen_without_a_camera_under_root_is_listed_as_unviewed() {
    let (mut e, _c) = engine(
        r#"
Create "cam" "perspectivecamera"
Create "s" "screen" Connect "s" "" "cam" "screens"
Create "l" "outputlayer" Connect "l" "" "s" "outputlayers"
Create "lonely" "screen"
"#,
    );
    let snap = e.snapshot();
    assert!(snap.views.is_empty());
    assert_eq!(snap.unviewed_screens, vec![nodal_nsi::NsiStr::from("s")]);
    read_stream(
        &br#"Connect "cam" "" ".root" "objects""#[..],
        "edit",
        &mut e,
        &*_c,
    );
    e.synchronize();
    let snap = e.snapshot();
    assert_eq!(snap.views.len(), 1);
    assert!(snap.unviewed_screens.is_empty());
}

#[test]
fn curves_and_particles_are_validated_like_meshes() {
    let (mut e, c) = engine(
        r#"
Create "hair" "curves"
SetAttribute "hair" "nvertices" "int" 1 4 "P" "point" 8 [0 0 0 0 1 0 0 2 0 0 3 0  1 0 0 1 1 0 1 2 0 1 3 0]
  "width" "float" 1 0.1
Connect "hair" "" ".root" "objects"
Create "dots" "particles"
SetAttribute "dots" "P" "point" 2 [0 0 0 1 1 1] "width" "float" 2 [0.1 0.2]
Connect "dots" "" ".root" "objects"
"#,
    );
    assert!(c.take().is_empty());
    assert_eq!(e.instances().len(), 2);
    let snap = e.snapshot();
    let curves = snap.geometries.iter().find_map(|g| match &*g.decl {
        nodal_engine::geometry::GeometryDecl::Curves(c) => Some(c.clone()),
        _ => None,
    });
    assert_eq!(
        curves.expect("curves decoded").nvertices.to_vec(),
        vec![4, 4]
    );

    // Broken: 7 points are not whole curves of 4; linear curves of 1 vertex; a width per
    // particle that does not match.
    for (edit, needle, left) in [
        (
            r#"SetAttribute "hair" "P" "point" 7 [0 0 0 0 1 0 0 2 0 0 3 0 1 0 0 1 1 0 1 2 0]"#,
            "whole number of curves",
            1,
        ),
        (
            r#"SetAttribute "hair" "P" "point" 2 [0 0 0 1 0 0] "nvertices" "int" 2 [1 1] "basis" "string" 1 "linear""#,
            "needs at least 2",
            1,
        ),
        (
            r#"SetAttribute "dots" "width" "float" 3 [1 2 3]"#,
            "one per particle (2)",
            0,
        ),
    ] {
        read_stream(edit.as_bytes(), "edit", &mut e, &*c);
        e.synchronize();
        let d = c.take();
        assert_eq!(d.len(), 1, "{edit}: {d:?}");
        assert_eq!(d[0].code, nodal_nsi::Code::INVALID_GEOMETRY);
        assert!(d[0].message.contains(needle), "{}", d[0].message);
        assert_eq!(
            e.instances().len(),
            left,
            "broken geometry is skipped, the rest stays"
        );
        e.synchronize();
        assert!(c.take().is_empty(), "reported once");
    }
    read_stream(
        &br#"SetAttribute "dots" "width" "float" 1 0.5"#[..],
        "fix",
        &mut e,
        &*c,
    );
    let r = e.synchronize();
    assert_eq!(r.blas_build, vec![nodal_nsi::NsiStr::from("dots")]);
    assert_eq!(e.instances().len(), 1);
    read_stream(
        &br#"SetAttribute "hair" "nvertices" "int" 1 2"#[..],
        "fix",
        &mut e,
        &*c,
    );
    e.synchronize();
    assert!(c.take().is_empty());
    assert_eq!(e.instances().len(), 2);
}
