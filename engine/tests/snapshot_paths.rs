//! Instance paths in snapshots: kept between snapshots, renewed by a rename.

use nodal_engine::Engine;
use nodal_nsi::ascii::read_stream;
use nodal_nsi::diagnostic::Collect;
use std::sync::Arc;

fn paths(e: &mut Engine) -> Vec<Vec<String>> {
    e.snapshot()
        .instances
        .iter()
        .map(|i| i.path.iter().map(|h| h.to_string()).collect())
        .collect()
}

#[test]
fn a_rename_shows_in_the_next_snapshot_paths_and_ids() {
    let c = Arc::new(Collect::default());
    let mut e = Engine::new(c.clone());
    let src = r#"
Create "m" "mesh"
SetAttribute "m" "P" "point" 3 [0 0 0 1 0 0 0 1 0] "nvertices" "int" 1 3
Create "t" "transform"
Connect "m" "" "t" "objects"
Connect "t" "" ".root" "objects"
"#;
    read_stream(src.as_bytes(), "t.nsi", &mut e, &*c);
    e.synchronize();
    assert_eq!(paths(&mut e), [[".root", "t", "m"]]);
    let before = e.snapshot().instances[0].id;
    // An unrelated edit: the cached path is reused, same id.
    read_stream(
        br#"Create "other" "transform""#.as_slice(),
        "t.nsi",
        &mut e,
        &*c,
    );
    e.synchronize();
    assert_eq!(e.snapshot().instances[0].id, before);
    read_stream(br#"Rename "t" "moved""#.as_slice(), "t.nsi", &mut e, &*c);
    e.synchronize();
    assert_eq!(paths(&mut e), [[".root", "moved", "m"]]);
    // The id is the hash of the new path, as a from-scratch scene would have it.
    let mut fresh = Engine::new(c.clone());
    read_stream(
        src.replace("\"t\"", "\"moved\"").as_bytes(),
        "t.nsi",
        &mut fresh,
        &*c,
    );
    fresh.synchronize();
    assert_eq!(
        e.snapshot().instances[0].id,
        fresh.snapshot().instances[0].id
    );
    assert!(c.take().is_empty());
}
