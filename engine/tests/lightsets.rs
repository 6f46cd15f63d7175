//! `outputlayer.lightset` in the snapshot: direct lights and set members, expanded.

use nodal_engine::Engine;
use nodal_nsi::ascii::read_stream;
use nodal_nsi::diagnostic::Collect;
use std::sync::Arc;

#[test]
fn lightsets_list_lights_with_sets_expanded() {
    let c = Arc::new(Collect::default());
    let mut e = Engine::new(c.clone());
    let src = r#"
Create "cam" "perspectivecamera"
Connect "cam" "" ".root" "objects"
Create "scr" "screen"
Connect "scr" "" "cam" "screens"
Create "all" "outputlayer"
Connect "all" "" "scr" "outputlayers"
Create "key" "outputlayer"
Connect "key" "" "scr" "outputlayers"
Create "l1" "mesh"
Create "l2" "mesh"
Create "l3" "environment"
Create "inner" "set"
Connect "l2" "" "inner" "objects"
Create "outer" "set"
Connect "inner" "" "outer" "objects"
Connect "l3" "" "outer" "members"
Connect "l1" "" "key" "lightset"
Connect "outer" "" "key" "lightset"
"#;
    read_stream(src.as_bytes(), "t.nsi", &mut e, &*c);
    e.synchronize();
    let snap = e.snapshot();
    let layers = &snap.views[0].layers;
    let by = |h: &str| layers.iter().find(|l| l.layer.handle == h).unwrap();
    assert!(by("all").lightset.is_empty());
    let names: Vec<String> = by("key").lightset.iter().map(|s| s.to_string()).collect();
    assert_eq!(names, ["l1", "l2", "l3"]);
    // Removing a set member shows in the next snapshot.
    read_stream(
        br#"Disconnect "l2" "" "inner" "objects""#.as_slice(),
        "t.nsi",
        &mut e,
        &*c,
    );
    e.synchronize();
    let snap = e.snapshot();
    let key = snap.views[0]
        .layers
        .iter()
        .find(|l| l.layer.handle == "key")
        .unwrap();
    let names: Vec<String> = key.lightset.iter().map(|s| s.to_string()).collect();
    assert_eq!(names, ["l1", "l3"]);
}
