//! Facesets (nsi-spec §E.6, §F.3): attributes nodes on a faceset's `geometryattributes`
//! apply to its faces, one level below the mesh; edits to the faceset, its attributes and
//! its connections reach the snapshot.

mod common;

use common::*;
use nodal_engine::resolve::{Value, effective};

/// `m` under .root with `base` (Cs red) on the mesh and faceset `fs` of faces `faces`
/// carrying `top` (Cs blue).
fn scene(faces: &str) -> Scene {
    Scene::quiet(&format!(
        "{}Connect \"m\" \"\" \".root\" \"objects\"\n{}\
         Create \"fs\" \"faceset\"\nSetAttribute \"fs\" \"faces\" \"int\" {faces}\n\
         Connect \"fs\" \"\" \"m\" \"facesets\"\n{}",
        triangle("m"),
        attributes_on("base", "m", "\"Cs\" \"color\" 1 [1 0 0]"),
        attributes_on("top", "fs", "\"Cs\" \"color\" 1 [0 0 1]"),
    ))
}

/// A faceset's faces and `Cs`.
type FaceColour = (Vec<i32>, Vec<f32>);

/// The `Cs` of the instance, and of each of its facesets with their faces.
fn colours(s: &mut Scene) -> (Vec<f32>, Vec<FaceColour>) {
    let snap = s.engine.snapshot();
    assert_eq!(snap.instances.len(), 1);
    let inst = &snap.instances[0];
    let cs = |set: &nodal_engine::resolve::ResolvedSet| match effective(set, "Cs", &[]) {
        Some(w) => match &w.value {
            Value::Attr(a) => a.first().as_f32().map(<[f32]>::to_vec).unwrap_or_default(),
            _ => vec![],
        },
        None => vec![],
    };
    let sets = inst
        .facesets
        .iter()
        .map(|f| (f.faces.to_vec(), cs(&f.attributes)))
        .collect();
    (cs(&inst.attributes), sets)
}

#[test]
fn a_facesets_attributes_win_over_the_meshs_for_its_faces() {
    let mut s = scene("1 0");
    let (mesh, sets) = colours(&mut s);
    assert_eq!(mesh, [1.0, 0.0, 0.0]);
    assert_eq!(sets, [(vec![0], vec![0.0, 0.0, 1.0])]);
    assert_eq!(s.engine.snapshot().instances[0].facesets[0].handle, "fs");
}

#[test]
fn a_higher_priority_on_the_mesh_beats_the_faceset() {
    let mut s = scene("1 0");
    s.sync("SetAttribute \"base\" \"Cs.priority\" \"int\" 1 1");
    s.expect_quiet();
    assert_eq!(colours(&mut s).1, [(vec![0], vec![1.0, 0.0, 0.0])]);
}

#[test]
fn edits_of_faces_attributes_and_connections_reach_the_snapshot() {
    let mut s = scene("1 0");
    let r = s.sync("SetAttribute \"fs\" \"faces\" \"int\" 2 [0 3]");
    s.expect_quiet();
    assert_eq!(r.instances_attributes_changed, 1);
    assert_eq!(colours(&mut s).1, [(vec![0, 3], vec![0.0, 0.0, 1.0])]);

    s.sync("SetAttribute \"top\" \"Cs\" \"color\" 1 [0 1 0]");
    assert_eq!(colours(&mut s).1, [(vec![0, 3], vec![0.0, 1.0, 0.0])]);

    // Without its attributes, the faceset has the mesh's.
    s.sync("Disconnect \"top\" \"\" \"fs\" \"geometryattributes\"");
    assert_eq!(colours(&mut s).1, [(vec![0, 3], vec![1.0, 0.0, 0.0])]);
    s.sync("Connect \"top\" \"\" \"fs\" \"geometryattributes\"");
    assert_eq!(colours(&mut s).1, [(vec![0, 3], vec![0.0, 1.0, 0.0])]);

    // Detached from the mesh, and deleted.
    s.sync("Disconnect \"fs\" \"\" \"m\" \"facesets\"");
    assert_eq!(colours(&mut s).1, []);
    s.sync("Connect \"fs\" \"\" \"m\" \"facesets\"");
    assert_eq!(colours(&mut s).1.len(), 1);
    s.sync("Delete \"fs\"");
    s.expect_quiet();
    assert_eq!(colours(&mut s), (vec![1.0, 0.0, 0.0], vec![]));
}

#[test]
fn incremental_facesets_equal_a_scene_built_at_once() {
    let mut s = scene("1 0");
    s.sync(
        "SetAttribute \"fs\" \"faces\" \"int\" 1 1 SetAttribute \"top\" \"Cs\" \"color\" 1 [0 1 1]",
    );
    let fresh = {
        let mut f = scene("1 1");
        f.sync("SetAttribute \"top\" \"Cs\" \"color\" 1 [0 1 1]");
        colours(&mut f)
    };
    assert_eq!(colours(&mut s), fresh);
}
