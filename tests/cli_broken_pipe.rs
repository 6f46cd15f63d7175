//! Every subcommand that prints a lot stops quietly when its reader goes away
//! (`nodal cat big.nsi | head -1`): no panic, no "Broken pipe" error, the usual status.

use std::io::{BufRead, BufReader, Read};
use std::path::PathBuf;
use std::process::{Command, Stdio};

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

/// The first line of `nodal ARGS`, read before the pipe is closed; the exit status;
/// stderr.
fn first_line_then_close(args: &[&str]) -> (String, Option<i32>, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_nodal"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run nodal");
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let mut err = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    (line, child.wait().unwrap().code(), err)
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
        let (line, code, err) = first_line_then_close(&args);
        assert!(!line.is_empty(), "{args:?}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(!err.contains("Broken pipe"), "{args:?}: {err}");
        assert_eq!(code, Some(0), "{args:?}");
    }
    let _ = std::fs::remove_file(&scene);
}
