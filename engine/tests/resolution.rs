//! Rule tests of issue 3, part 3: attribute resolution per path (nsi-spec §F and the
//! 3Delight measurements of external-cases §2.3). The ranking, in order: priority, then a
//! connection over a plain attribute, then `visibility.<ray>` over `visibility`, then the
//! definition closest to the geometry, then the one connected first.

mod common;

use common::*;
use nodal_engine::ValueView;

/// .root ─ t ─ m, with the attributes nodes `far` on t and `near` on m.
fn near_far(far: &str, near: &str) -> Scene {
    Scene::quiet(&format!(
        "{}{}Connect \"m\" \"\" \"t\" \"objects\"\n{}{}",
        triangle("m"),
        transform_under("t", ".root", [0.0; 3]),
        attributes_on("far", "t", far),
        attributes_on("near", "m", near),
    ))
}

const PATH: [&str; 3] = [".root", "t", "m"];

// ---------------------------------------------------------------------------------------
// Priority

#[test]
fn the_higher_priority_wins_over_closeness() {
    let mut s = near_far(
        "\"visibility\" \"int\" 1 0 \"visibility.priority\" \"int\" 1 1",
        "\"visibility\" \"int\" 1 1",
    );
    let v = s.resolved(&PATH, "visibility");
    assert_eq!((int(&v.value), v.from.to_string()), (0, "far".into()));
    // The priority itself is not a resolved attribute.
    assert!(s.attr(&PATH, "visibility.priority").is_none());
    // Raising the near one's priority above it flips the result.
    let r = s.sync("SetAttribute \"near\" \"visibility.priority\" \"int\" 1 2");
    s.expect_quiet();
    assert_eq!(r.instances_attributes_changed, 1);
    let v = s.resolved(&PATH, "visibility");
    assert_eq!((int(&v.value), v.from.to_string()), (1, "near".into()));
    // Negative priorities rank below the default 0.
    s.sync(
        "SetAttribute \"near\" \"visibility.priority\" \"int\" 1 -1 SetAttribute \"far\" \"visibility.priority\" \"int\" 1 0",
    );
    assert_eq!(s.resolved(&PATH, "visibility").from, "far");
}

#[test]
fn a_priority_that_is_not_exactly_one_int_ranks_at_zero() {
    for bad in [
        "\"Cs.priority\" \"int64\" 1 5",
        "\"Cs.priority\" \"int[2]\" 1 [5 5]",
        "\"Cs.priority\" \"int\" 2 [5 5]",
        "\"Cs.priority\" \"float\" 1 5",
    ] {
        let s = near_far(
            &format!("\"Cs\" \"color\" 1 [1 0 0] {bad}"),
            "\"Cs\" \"color\" 1 [0 0 1]",
        );
        let v = s.resolved(&PATH, "Cs");
        assert_eq!(v.from, "near", "{bad}");
        assert_eq!(floats(&v.value), [0.0, 0.0, 1.0], "{bad}");
    }
    // The same priority given as one int counts.
    let s = near_far(
        "\"Cs\" \"color\" 1 [1 0 0] \"Cs.priority\" \"int\" 1 5",
        "\"Cs\" \"color\" 1 [0 0 1]",
    );
    assert_eq!(s.resolved(&PATH, "Cs").from, "far");
}

#[test]
fn a_lone_priority_defines_the_attribute_at_its_default() {
    // The near node only says `visibility.priority 0`: that is a definition of visibility
    // (at its default), closer than the far `visibility 0`.
    let mut s = near_far(
        "\"visibility\" \"int\" 1 0",
        "\"visibility.priority\" \"int\" 1 0",
    );
    let v = s.resolved(&PATH, "visibility");
    assert_eq!(v.value, ValueView::Default);
    assert_eq!(v.from, "near");
    // With priorities it ranks like any definition.
    s.sync("SetAttribute \"far\" \"visibility.priority\" \"int\" 1 3");
    assert_eq!(s.resolved(&PATH, "visibility").from, "far");
    s.sync("SetAttribute \"near\" \"visibility.priority\" \"int\" 1 5");
    let v = s.resolved(&PATH, "visibility");
    assert_eq!(
        (v.value, v.from.to_string()),
        (ValueView::Default, "near".into())
    );
    // A lone priority that is not one int still defines the attribute, ranked at 0.
    s.sync("SetAttribute \"near\" \"visibility.priority\" \"int64\" 1 7");
    s.expect_quiet();
    assert_eq!(s.resolved(&PATH, "visibility").from, "far");
    s.sync("SetAttribute \"far\" \"visibility.priority\" \"int\" 1 0");
    let v = s.resolved(&PATH, "visibility");
    assert_eq!(
        (v.value, v.from.to_string()),
        (ValueView::Default, "near".into())
    );
    // Once the attribute itself is set the priority is no longer alone.
    s.sync("SetAttribute \"near\" \"visibility\" \"int\" 1 0");
    assert_eq!(int(&s.resolved(&PATH, "visibility").value), 0);
    assert_eq!(s.resolved(&PATH, "visibility").from, "near");
}

// ---------------------------------------------------------------------------------------
// Connection over plain attribute

#[test]
fn a_connection_beats_a_plain_attribute_of_equal_priority() {
    // The far node connects a shader; the near node sets `surfaceshader` as a plain
    // value. At equal priority the connection wins although it is farther.
    let mut s = near_far("", "\"surfaceshader\" \"string\" 1 \"plastic\"");
    s.sync("Create \"metal\" \"shader\"\nConnect \"metal\" \"\" \"far\" \"surfaceshader\"");
    s.expect_quiet();
    let v = s.resolved(&PATH, "surfaceshader");
    assert_eq!(connected(&v.value), "metal");
    assert_eq!(v.from, "far");
    // A higher priority on the plain attribute beats the connection.
    s.sync("SetAttribute \"near\" \"surfaceshader.priority\" \"int\" 1 1");
    let v = s.resolved(&PATH, "surfaceshader");
    assert!(matches!(v.value, ValueView::Attr(_)), "{v:?}");
    assert_eq!(v.from, "near");
}

// ---------------------------------------------------------------------------------------
// Specific over general

#[test]
fn visibility_ray_beats_visibility_at_equal_priority_even_when_farther() {
    let mut s = near_far(
        "\"visibility.camera\" \"int\" 1 1",
        "\"visibility\" \"int\" 1 0",
    );
    let cam = s.resolved(&PATH, "visibility.camera");
    assert_eq!((int(&cam.value), cam.from.to_string()), (1, "far".into()));
    let all = s.resolved(&PATH, "visibility");
    assert_eq!((int(&all.value), all.from.to_string()), (0, "near".into()));
    // Priority comes first: a general visibility of higher priority wins the camera rays
    // too (the camera entry then reports the general definition).
    s.sync("SetAttribute \"near\" \"visibility.priority\" \"int\" 1 1");
    let cam = s.resolved(&PATH, "visibility.camera");
    assert_eq!((int(&cam.value), cam.from.to_string()), (0, "near".into()));
    // The specific one at the same priority wins again.
    s.sync("SetAttribute \"far\" \"visibility.camera.priority\" \"int\" 1 1");
    let cam = s.resolved(&PATH, "visibility.camera");
    assert_eq!((int(&cam.value), cam.from.to_string()), (1, "far".into()));
}

// ---------------------------------------------------------------------------------------
// Closeness

#[test]
fn the_definition_closest_to_the_geometry_wins() {
    let mut s = near_far("\"Cs\" \"color\" 1 [1 0 0]", "\"Cs\" \"color\" 1 [0 0 1]");
    s.sync(&attributes_on(
        "top",
        ".root",
        "\"Cs\" \"color\" 1 [0 1 0] \"matte\" \"int\" 1 1",
    ));
    s.expect_quiet();
    assert_eq!(s.resolved(&PATH, "Cs").from, "near");
    assert_eq!(s.resolved(&PATH, "matte").from, "top");
    s.sync("DeleteAttribute \"near\" \"Cs\"");
    assert_eq!(s.resolved(&PATH, "Cs").from, "far");
    s.sync("DeleteAttribute \"far\" \"Cs\"");
    assert_eq!(s.resolved(&PATH, "Cs").from, "top");
}

// ---------------------------------------------------------------------------------------
// Connection order

#[test]
fn two_attributes_nodes_on_one_node_the_first_connected_wins() {
    // "b" is created first but connected second.
    let mut s = Scene::quiet(&format!(
        r#"{}
Connect "m" "" ".root" "objects"
Create "b" "attributes"
Create "a" "attributes"
SetAttribute "b" "Cs" "color" 1 [0 0 1]
SetAttribute "a" "Cs" "color" 1 [1 0 0]
Connect "a" "" "m" "geometryattributes"
Connect "b" "" "m" "geometryattributes"
Create "sa" "shader"
Create "sb" "shader"
Connect "sb" "" "b" "surfaceshader"
Connect "sa" "" "a" "surfaceshader"
"#,
        triangle("m")
    ));
    let path = [".root", "m"];
    assert_eq!(s.resolved(&path, "Cs").from, "a");
    assert_eq!(floats(&s.resolved(&path, "Cs").value), [1.0, 0.0, 0.0]);
    // For shaders too: the order of the attributes nodes counts, not that of the shader
    // connections.
    let sh = s.resolved(&path, "surfaceshader");
    assert_eq!(
        (connected(&sh.value), sh.from.to_string()),
        ("sa".into(), "a".into())
    );
    // Reconnecting "a" puts it after "b".
    let r = s.sync(
        "Disconnect \"a\" \"\" \"m\" \"geometryattributes\"\nConnect \"a\" \"\" \"m\" \"geometryattributes\"",
    );
    s.expect_quiet();
    assert_eq!(r.instances_attributes_changed, 1);
    assert_eq!(s.resolved(&path, "Cs").from, "b");
    assert_eq!(connected(&s.resolved(&path, "surfaceshader").value), "sb");
}

// ---------------------------------------------------------------------------------------
// Connection priorities

#[test]
fn connection_priority_counts_on_shader_slots() {
    let mut s = near_far("", "");
    s.sync(
        r#"
Create "farshader" "shader"
Create "nearshader" "shader"
Connect "farshader" "Ci" "far" "surfaceshader" "priority" "int" 1 1
Connect "nearshader" "Ci" "near" "surfaceshader"
"#,
    );
    s.expect_quiet();
    let v = s.resolved(&PATH, "surfaceshader");
    assert_eq!(
        (connected(&v.value), v.from.to_string()),
        ("farshader".into(), "far".into())
    );
    // Without the priority the closer one wins.
    s.sync(
        "Disconnect \"farshader\" \"Ci\" \"far\" \"surfaceshader\"\nConnect \"farshader\" \"Ci\" \"far\" \"surfaceshader\"",
    );
    assert_eq!(
        connected(&s.resolved(&PATH, "surfaceshader").value),
        "nearshader"
    );
}

/// The decisive scene of external-cases §2.3: a connection priority on
/// `geometryattributes` is ignored, so the near `visibility 0` keeps the mesh hidden.
#[test]
fn connection_priority_on_geometryattributes_is_ignored() {
    let s = Scene::quiet(&format!(
        r#"{}{}
Connect "m" "" "t" "objects"
Create "near" "attributes"
SetAttribute "near" "visibility" "int" 1 0
Connect "near" "" "m" "geometryattributes"
Create "far" "attributes"
SetAttribute "far" "visibility" "int" 1 1
Connect "far" "" "t" "geometryattributes" "priority" "int" 1 10
"#,
        triangle("m"),
        transform_under("t", ".root", [0.0; 3]),
    ));
    let v = s.resolved(&PATH, "visibility");
    assert_eq!((int(&v.value), v.from.to_string()), (0, "near".into()));
    // On one node the connection priority does not reorder the attributes nodes either.
    let s = Scene::quiet(&format!(
        r#"{}
Connect "m" "" ".root" "objects"
{}
Create "second" "attributes"
SetAttribute "second" "visibility" "int" 1 1
Connect "second" "" "m" "geometryattributes" "priority" "int" 1 10
"#,
        triangle("m"),
        attributes_on("first", "m", "\"visibility\" \"int\" 1 0"),
    ));
    assert_eq!(s.resolved(&[".root", "m"], "visibility").from, "first");
}

// ---------------------------------------------------------------------------------------
// Sets

#[test]
fn sets_are_sources_after_own_attributes_and_before_the_next_node_up() {
    let mut s = Scene::quiet(&format!(
        r#"{}{}
Connect "m" "" "t" "objects"
Create "S2" "set"
Create "S1" "set"
Create "S3" "set"
Create "S5" "set"
Create "S6" "set"
{}{}{}{}{}{}{}
Connect "m" "" "S1" "members"
Connect "m" "" "S2" "members"
Connect "t" "" "S3" "members"
Connect "m" "" "S5" "members"
Connect "S5" "" "S6" "members"
"#,
        triangle("m"),
        transform_under("t", ".root", [0.0; 3]),
        attributes_on(
            "a2",
            "S2",
            "\"matte\" \"int\" 1 0 \"roughness\" \"float\" 1 0.5"
        ),
        attributes_on(
            "a1",
            "S1",
            "\"matte\" \"int\" 1 1 \"Cs\" \"color\" 1 [1 1 1]"
        ),
        attributes_on("own", "m", "\"Cs\" \"color\" 1 [0 0 1]"),
        attributes_on(
            "up",
            "t",
            "\"roughness\" \"float\" 1 0.9 \"uv2\" \"int\" 1 1"
        ),
        attributes_on("a3", "S3", "\"uv2\" \"int\" 1 3 \"st\" \"int\" 1 3"),
        attributes_on("a5", "S5", "\"id\" \"int\" 1 5"),
        attributes_on("a6", "S6", "\"st\" \"int\" 1 6 \"id\" \"int\" 1 6"),
    ));
    // The node's own attributes nodes first.
    assert_eq!(s.resolved(&PATH, "Cs").from, "own");
    // Then its sets in membership order (S1 joined first, though created after S2).
    assert_eq!(s.resolved(&PATH, "matte").from, "a1");
    // A set of the geometry is closer than the transform above it.
    assert_eq!(s.resolved(&PATH, "roughness").from, "a2");
    // A set of the transform ranks at the transform's level: after its own attributes
    // node, before anything farther up.
    assert_eq!(s.resolved(&PATH, "uv2").from, "up");
    assert_eq!(s.resolved(&PATH, "st").from, "a3");
    // Direct membership only: S6 holds S5, not m.
    assert_eq!(s.resolved(&PATH, "id").from, "a5");
    assert_eq!(int(&s.resolved(&PATH, "id").value), 5);
    s.sync("DeleteAttribute \"a3\" \"st\"");
    assert!(s.attr(&PATH, "st").is_none(), "S6's st must not reach m");

    // Incremental: a priority on the second set wins; leaving a set drops its attributes.
    let r = s.sync("SetAttribute \"a2\" \"matte.priority\" \"int\" 1 1");
    assert_eq!(r.instances_attributes_changed, 1);
    assert_eq!(s.resolved(&PATH, "matte").from, "a2");
    s.sync("Disconnect \"m\" \"\" \"S2\" \"members\"");
    assert_eq!(s.resolved(&PATH, "matte").from, "a1");
    assert_eq!(s.resolved(&PATH, "roughness").from, "up");
    // Joining again, and an attributes node added to a set later, reach the member.
    s.sync(&format!(
        "Connect \"m\" \"\" \"S2\" \"members\"\n{}",
        attributes_on("late", "S2", "\"late\" \"int\" 1 1")
    ));
    s.expect_quiet();
    assert_eq!(s.resolved(&PATH, "late").from, "late");
    assert_eq!(s.resolved(&PATH, "roughness").from, "a2");
}

// ---------------------------------------------------------------------------------------
// Inter-object visibility: the manual's Figure 5.9

const GHOST_SCENE: &str = r#"
Create "ghost_xform" "transform"
Connect "ghost_xform" "" ".root" "objects"
Create "ghost_attributes" "attributes"
SetAttribute "ghost_attributes" "visibility" "int" 1 0
Connect "ghost_attributes" "" "ghost_xform" "geometryattributes"
Create "hat_attributes" "attributes"
SetAttribute "hat_attributes" "visibility" "int" 1 1
Connect "hat_attributes" "" "hat" "geometryattributes"
Connect "body" "" "ghost_xform" "objects"
Connect "hat" "" "ghost_xform" "objects"
Create "mirror_attribute" "attributes"
Connect "mirror_attribute" "" "mirror" "geometryattributes"
Connect "mirror" "" ".root" "objects"
Connect "mirror_attribute" "" "ghost_attributes" "visibility" "value" "int" 1 [1] "priority" "int" 1 [2]
"#;

fn ghost_scene() -> Scene {
    Scene::quiet(&(triangle("body") + &triangle("hat") + &triangle("mirror") + GHOST_SCENE))
}

/// Each instance's path and how many override receivers it carries, from a snapshot.
fn carried(s: &mut Scene) -> Vec<(Vec<String>, usize)> {
    let snap = s.engine.snapshot();
    let mut out: Vec<_> = (snap.instances.iter())
        .map(|i| (strings(&i.path), i.carries.len()))
        .collect();
    out.sort();
    out
}

#[test]
fn an_override_that_stops_winning_is_carried_no_more() {
    // The mirror carries its override's receiver while the override wins somewhere. Once
    // the ghost's and the hat's own visibility outrank it (priority 3 over its 2), nothing
    // is carried: in the snapshot patched after the edit as in one built from scratch.
    let mut s = ghost_scene();
    let before = carried(&mut s);
    let mirror = |c: &[(Vec<String>, usize)]| {
        c.iter()
            .find(|(p, _)| p.last().map(String::as_str) == Some("mirror"))
            .map(|(_, n)| *n)
    };
    assert_eq!(mirror(&before), Some(1), "{before:?}");
    let edit = r#"
SetAttribute "ghost_attributes" "visibility.priority" "int" 1 3
SetAttribute "hat_attributes" "visibility.priority" "int" 1 3
"#;
    s.sync(edit);
    s.expect_quiet();
    let after = carried(&mut s);
    assert!(after.iter().all(|(_, n)| *n == 0), "{after:?}");
    let mut fresh = Scene::quiet(
        &(triangle("body") + &triangle("hat") + &triangle("mirror") + GHOST_SCENE + edit),
    );
    assert_eq!(carried(&mut fresh), after);
    // And back: the override wins again and is carried again.
    s.sync(
        "DeleteAttribute \"ghost_attributes\" \"visibility.priority\"\nDeleteAttribute \"hat_attributes\" \"visibility.priority\"",
    );
    assert_eq!(carried(&mut s), before);
}

#[test]
fn ghost_is_invisible_except_from_the_mirror() {
    let s = ghost_scene();
    let v = s.resolved(&[".root", "ghost_xform", "body"], "visibility");
    assert_eq!(
        (int(&v.value), v.from.to_string()),
        (0, "ghost_attributes".into())
    );
    // Rays leaving objects that carry mirror_attribute see the injected value 1.
    assert_eq!(
        conditional_ints(&v),
        [(
            "mirror_attribute".to_string(),
            1,
            "ghost_attributes".to_string()
        )]
    );
    // The mirror itself resolves nothing from its outgoing override.
    assert!(s.instance(&[".root", "mirror"]).attributes.is_empty());
}

#[test]
fn the_hat_is_visible_to_every_ray() {
    let mut s = ghost_scene();
    let v = s.resolved(&[".root", "ghost_xform", "hat"], "visibility");
    // Closer than the ghost's visibility 0: the hat's own value wins for ordinary rays.
    assert_eq!(
        (int(&v.value), v.from.to_string()),
        (1, "hat_attributes".into())
    );
    // For mirror rays the override (priority 2 over the hat's 0, and a connection over a
    // plain attribute) still ranks higher; it injects 1 as well, so the hat is visible to
    // every ray either way.
    assert_eq!(
        conditional_ints(&v),
        [(
            "mirror_attribute".to_string(),
            1,
            "ghost_attributes".to_string()
        )]
    );
    // Outranking the override removes it from the hat's resolution.
    let r = s.sync("SetAttribute \"hat_attributes\" \"visibility.priority\" \"int\" 1 3");
    s.expect_quiet();
    assert_eq!(r.instances_attributes_changed, 1);
    let v = s.resolved(&[".root", "ghost_xform", "hat"], "visibility");
    assert_eq!(
        (int(&v.value), v.from.to_string()),
        (1, "hat_attributes".into())
    );
    assert!(v.conditional.is_empty(), "{v:?}");
    // The body keeps its override.
    let b = s.resolved(&[".root", "ghost_xform", "body"], "visibility");
    assert_eq!(b.conditional.len(), 1);
}

#[test]
fn an_override_without_priority_still_beats_the_plain_attribute() {
    // The manual: the priority 2 "could have been omitted since connections always
    // override regular attributes of equivalent priority".
    let s = Scene::quiet(
        &(triangle("body")
            + &triangle("hat")
            + &triangle("mirror")
            + &GHOST_SCENE.replace(" \"priority\" \"int\" 1 [2]", "")),
    );
    let v = s.resolved(&[".root", "ghost_xform", "body"], "visibility");
    assert_eq!(int(&v.value), 0);
    assert_eq!(
        conditional_ints(&v),
        [(
            "mirror_attribute".to_string(),
            1,
            "ghost_attributes".to_string()
        )]
    );
    // An unconditional definition of higher priority hides the ghost from the mirror too.
    let mut s = s;
    s.sync("SetAttribute \"ghost_attributes\" \"visibility.priority\" \"int\" 1 1");
    let v = s.resolved(&[".root", "ghost_xform", "body"], "visibility");
    assert!(v.conditional.is_empty(), "{v:?}");
    // Disconnecting the override removes it.
    let mut s = ghost_scene();
    let r = s.sync("Disconnect \"mirror_attribute\" \"\" \"ghost_attributes\" \"visibility\"");
    s.expect_quiet();
    assert_eq!(r.instances_attributes_changed, 2, "body and hat");
    let v = s.resolved(&[".root", "ghost_xform", "body"], "visibility");
    assert!(v.conditional.is_empty(), "{v:?}");
}

// ---------------------------------------------------------------------------------------
// The manual's Figures 5.2 and 5.3

/// Figure 5.2: a material attached at a parent transform reaches the geometry below
/// (inheritance); one attached directly upstream of a geometry overrides it.
#[test]
fn figure_5_2_inheritance_and_override() {
    let s = Scene::quiet(&format!(
        r#"{}{}{}{}{}
Connect "geo_a" "" "T_a" "objects"
Connect "geo_b" "" "T_b" "objects"
Create "metal" "shader"
Create "plastic" "shader"
{}{}
Connect "metal" "" "metal_attr" "surfaceshader"
Connect "plastic" "" "plastic_attr" "surfaceshader"
"#,
        triangle("geo_a"),
        triangle("geo_b"),
        transform_under("T_top", ".root", [0.0; 3]),
        transform_under("T_a", "T_top", [0.0; 3]),
        transform_under("T_b", "T_top", [0.0; 3]),
        attributes_on("metal_attr", "T_top", "\"st\" \"float[2]\" 1 [0.5 0.5]"),
        attributes_on("plastic_attr", "T_b", "\"st\" \"float[2]\" 1 [0.25 0.75]"),
    ));
    let a = [".root", "T_top", "T_a", "geo_a"];
    let b = [".root", "T_top", "T_b", "geo_b"];
    let sa = s.resolved(&a, "surfaceshader");
    assert_eq!(
        (connected(&sa.value), sa.from.to_string()),
        ("metal".into(), "metal_attr".into())
    );
    let sb = s.resolved(&b, "surfaceshader");
    assert_eq!(
        (connected(&sb.value), sb.from.to_string()),
        ("plastic".into(), "plastic_attr".into())
    );
    // Any non-intrinsic attribute is inherited and overridden the same way.
    assert_eq!(floats(&s.resolved(&a, "st").value), [0.5, 0.5]);
    assert_eq!(floats(&s.resolved(&b, "st").value), [0.25, 0.75]);
}

/// Figure 5.3: one geometry instanced three times under a common transform whose
/// attributes all instances inherit, with a per-instance override on one of them; and two
/// instances whose transforms each carry their own attributes node.
#[test]
fn figure_5_3_per_instance_override() {
    let mut src = triangle("geo") + &transform_under("T", ".root", [0.0; 3]);
    for (i, x) in [("T1", 1.0), ("T2", 2.0), ("T3", 3.0)] {
        src += &transform_under(i, "T", [x, 0.0, 0.0]);
        src += &format!("Connect \"geo\" \"\" \"{i}\" \"objects\"\n");
    }
    src += "Create \"A\" \"shader\"\nCreate \"B\" \"shader\"\n";
    src += &attributes_on("base", "T", "\"matte\" \"int\" 1 0");
    src += "Connect \"A\" \"\" \"base\" \"surfaceshader\"\n";
    src += &attributes_on("override", "T3", "\"matte\" \"int\" 1 1");
    src += "Connect \"B\" \"\" \"override\" \"surfaceshader\"\n";
    src += &attributes_on("c1", "T1", "\"Cs\" \"color\" 1 [1 0 0]");
    src += &attributes_on("c2", "T2", "\"Cs\" \"color\" 1 [0 1 0]");
    let s = Scene::quiet(&src);
    assert_eq!(s.paths().len(), 3);
    let p = |t: &'static str| [".root", "T", t, "geo"];
    for t in ["T1", "T2"] {
        assert_eq!(connected(&s.resolved(&p(t), "surfaceshader").value), "A");
        assert_eq!(s.resolved(&p(t), "matte").from, "base");
    }
    assert_eq!(connected(&s.resolved(&p("T3"), "surfaceshader").value), "B");
    assert_eq!(int(&s.resolved(&p("T3"), "matte").value), 1);
    assert_eq!(floats(&s.resolved(&p("T1"), "Cs").value), [1.0, 0.0, 0.0]);
    assert_eq!(floats(&s.resolved(&p("T2"), "Cs").value), [0.0, 1.0, 0.0]);
    assert!(s.attr(&p("T3"), "Cs").is_none());
    assert_eq!(translation(&s.instance(&p("T3")).world), [3.0, 0.0, 0.0]);
}

// ---------------------------------------------------------------------------------------
// Root attributes and connection values

#[test]
fn attributes_on_the_root_apply_to_everything() {
    let mut s = Scene::quiet(&format!(
        r#"{}{}{}{}
Connect "m1" "" ".root" "objects"
Connect "m2" "" "t" "objects"
Create "inst" "instances"
Connect "inst" "" "t" "objects"
Connect "m3" "" "inst" "sourcemodels"
SetAttribute "inst" "transformationmatrices" "doublematrix" 2 [1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1 1 0 0 0 0 1 0 0 0 0 1 0 5 0 0 1]
{}"#,
        triangle("m1"),
        triangle("m2"),
        triangle("m3"),
        transform_under("t", ".root", [0.0; 3]),
        attributes_on("global_attrs", ".root", "\"matte\" \"int\" 1 1"),
    ));
    let inst = s.engine.instances();
    assert_eq!(inst.len(), 4);
    for i in &inst {
        let m = i.attributes.iter().find(|a| a.name == "matte").unwrap();
        assert_eq!(
            (int(&m.value), m.from.to_string()),
            (1, "global_attrs".into()),
            "{:?}",
            i.path
        );
    }
    // And an edit there reaches every instance.
    let r = s.sync("SetAttribute \"global_attrs\" \"matte\" \"int\" 1 0");
    assert_eq!(r.instances_attributes_changed, 4);
}

#[test]
fn connection_valued_attributes_report_the_connected_handle() {
    let s = near_far("", "");
    let mut s = s;
    s.sync(
        r#"
Create "surf" "shader"
Create "disp" "shader"
Create "vol" "shader"
Connect "surf" "Ci" "near" "surfaceshader"
Connect "disp" "out" "far" "displacementshader"
Connect "vol" "" "near" "volumeshader"
"#,
    );
    s.expect_quiet();
    let names: Vec<(String, String, String)> = s
        .instance(&PATH)
        .attributes
        .iter()
        .map(|a| (a.name.to_string(), connected(&a.value), a.from.to_string()))
        .collect();
    let t = |a: &str, b: &str, c: &str| (a.to_string(), b.to_string(), c.to_string());
    assert_eq!(
        names,
        [
            t("displacementshader", "disp", "far"),
            t("surfaceshader", "surf", "near"),
            t("volumeshader", "vol", "near"),
        ]
    );
    // Renaming the shader renames the reported handle.
    s.sync("Rename \"surf\" \"surf2\"");
    assert_eq!(
        connected(&s.resolved(&PATH, "surfaceshader").value),
        "surf2"
    );
}

#[test]
fn a_priority_on_a_connected_attribute_does_not_hide_the_connection() {
    // `surfaceshader.priority` next to a connected surface shader is not a lone priority:
    // the shader stays the value of the attribute.
    let mut s = near_far("", "\"surfaceshader.priority\" \"int\" 1 5");
    s.sync("Create \"sh\" \"shader\"\nConnect \"sh\" \"\" \"near\" \"surfaceshader\"");
    s.expect_quiet();
    let v = s.resolved(&PATH, "surfaceshader");
    assert_eq!(
        (connected(&v.value), v.from.to_string()),
        ("sh".into(), "near".into())
    );
    // Without the connection the priority is alone again and defines the default.
    let r = s.sync("Disconnect \"sh\" \"\" \"near\" \"surfaceshader\"");
    assert_eq!(r.instances_attributes_changed, 1);
    let v = s.resolved(&PATH, "surfaceshader");
    assert_eq!(
        (v.value, v.from.to_string()),
        (ValueView::Default, "near".into())
    );
}

#[test]
fn an_override_of_visibility_shows_on_the_ray_specific_entries_it_wins() {
    // The ghost is also hidden from reflection rays specifically. The mirror's override
    // of the general `visibility` has priority 2, so it still wins for rays leaving the
    // mirror: the `visibility.reflection` entry must list it.
    let mut s = ghost_scene();
    s.sync("SetAttribute \"ghost_attributes\" \"visibility.reflection\" \"int\" 1 0");
    s.expect_quiet();
    let body = [".root", "ghost_xform", "body"];
    let v = s.resolved(&body, "visibility.reflection");
    assert_eq!(
        (int(&v.value), v.from.to_string()),
        (0, "ghost_attributes".into())
    );
    assert_eq!(
        conditional_ints(&v),
        [(
            "mirror_attribute".to_string(),
            1,
            "ghost_attributes".to_string()
        )]
    );
    // At priority 2 they tie on priority and the connection wins (connection over plain
    // comes before specific over general); at 3 the specific attribute outranks it and
    // the override no longer applies to reflection rays.
    s.sync("SetAttribute \"ghost_attributes\" \"visibility.reflection.priority\" \"int\" 1 2");
    let v = s.resolved(&body, "visibility.reflection");
    assert_eq!(conditional_ints(&v).len(), 1, "{v:?}");
    s.sync("SetAttribute \"ghost_attributes\" \"visibility.reflection.priority\" \"int\" 1 3");
    let v = s.resolved(&body, "visibility.reflection");
    assert_eq!(int(&v.value), 0);
    assert!(v.conditional.is_empty(), "{v:?}");
    assert_eq!(s.resolved(&body, "visibility").conditional.len(), 1);
    // An override of `visibility.camera` on the hat loses, for mirror rays, to the
    // ghost's priority-2 override of the general `visibility`.
    s.sync(
        "Connect \"mirror_attribute\" \"\" \"hat_attributes\" \"visibility.camera\" \"value\" \"int\" 1 0",
    );
    s.expect_quiet();
    let v = s.resolved(&[".root", "ghost_xform", "hat"], "visibility.camera");
    assert_eq!(
        (int(&v.value), v.from.to_string()),
        (1, "hat_attributes".into())
    );
    assert_eq!(
        conditional_ints(&v),
        [(
            "mirror_attribute".to_string(),
            1,
            "ghost_attributes".to_string()
        )]
    );
    // A ray-specific attribute defined only by an override is listed, with no
    // unconditional value.
    s.sync(
        "Connect \"hat_attributes\" \"\" \"mirror_attribute\" \"visibility.camera\" \"value\" \"int\" 1 0",
    );
    s.expect_quiet();
    let v = s.resolved(&[".root", "mirror"], "visibility.camera");
    assert_eq!(
        (v.value.clone(), v.from.to_string()),
        (ValueView::Default, String::new())
    );
    assert_eq!(
        conditional_ints(&v),
        [(
            "hat_attributes".to_string(),
            0,
            "mirror_attribute".to_string()
        )]
    );
}

#[test]
fn deleting_a_set_or_an_override_receiver_updates_the_members() {
    let mut s = Scene::quiet(&format!(
        "{}Connect \"m\" \"\" \".root\" \"objects\"\nCreate \"S\" \"set\"\nConnect \"m\" \"\" \"S\" \"members\"\n{}",
        triangle("m"),
        attributes_on("a", "S", "\"matte\" \"int\" 1 1"),
    ));
    assert_eq!(s.resolved(&[".root", "m"], "matte").from, "a");
    let r = s.sync("Delete \"S\"");
    s.expect_quiet();
    assert_eq!(r.instances_attributes_changed, 1);
    assert!(s.attr(&[".root", "m"], "matte").is_none());

    let mut s = ghost_scene();
    let r = s.sync("Delete \"mirror_attribute\"");
    s.expect_quiet();
    assert_eq!(r.instances_attributes_changed, 2, "body and hat");
    for geo in ["body", "hat"] {
        let v = s.resolved(&[".root", "ghost_xform", geo], "visibility");
        assert!(v.conditional.is_empty(), "{v:?}");
    }
}
