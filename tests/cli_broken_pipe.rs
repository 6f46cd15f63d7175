//! Every subcommand that prints a lot stops quietly when its reader goes away
//! (`nodal cat big.nsi | head -1`): no panic, no "Broken pipe" error, the usual status.

mod pipe_support;

use pipe_support::first_line_then_close;
use std::path::PathBuf;

/// The example scene 64 times over (~1.2 MB, far more than a pipe holds).
fn big_scene() -> PathBuf {
    let scene = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/scenes/cubes.nsi"
    ))
    .unwrap();
    let path = std::env::temp_dir().join(format!("nodal-broken-pipe-{}.nsi", std::process::id()));
    std::fs::write(&path, scene.repeat(64)).unwrap();
    path
}

#[test]
fn cat_and_inspect_stop_quietly() {
    let scene = big_scene();
    let s = scene.to_str().unwrap();
    for args in [
        vec!["cat", s],
        vec!["inspect", s],
        vec!["inspect", "--json", s],
    ] {
        let (line, code, err) = first_line_then_close(&args, &std::env::temp_dir());
        assert!(!line.is_empty(), "{args:?}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(!err.contains("Broken pipe"), "{args:?}: {err}");
        assert_eq!(code, Some(0), "{args:?}");
    }
    let _ = std::fs::remove_file(&scene);
}
