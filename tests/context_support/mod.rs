//! Shared by the Context and Evaluate tests: scratch files, an error handler that keeps
//! what it hears, reading a stream back, and running one test again in a child process
//! (to see its stdout and stderr, or to give it environment variables, which a
//! multi-threaded test process must not change in itself).

#![allow(dead_code)]

use nodal::nsi::Command;
use nodal::nsi::ascii::read_stream;
use nodal::nsi::diagnostic::Collect;
use std::path::{Path, PathBuf};
use std::process::Output;
use std::sync::{Arc, Mutex};

/// A fresh scratch directory for one test.
pub fn scratch(test: &str) -> PathBuf {
    let dir =
        Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("nodal-{test}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create scratch directory");
    dir
}

/// What an error handler was told.
#[derive(Clone, Debug, PartialEq)]
pub struct Heard {
    pub level: log::Level,
    pub code: i32,
    pub message: String,
}

#[derive(Clone, Default)]
pub struct Ears(Arc<Mutex<Vec<Heard>>>);

impl Ears {
    pub fn handler(&self) -> nodal::ErrorCallback {
        let heard = self.0.clone();
        nodal::ErrorCallback::new(move |level, code, message: &str| {
            heard.lock().unwrap_or_else(|e| e.into_inner()).push(Heard {
                level,
                code,
                message: message.to_string(),
            });
        })
    }

    pub fn take(&self) -> Vec<Heard> {
        std::mem::take(&mut *self.0.lock().unwrap_or_else(|e| e.into_inner()))
    }
}

/// The commands of a stream, which must read without a single diagnostic.
pub fn read_back(bytes: &[u8]) -> Vec<Command> {
    let report = Collect::default();
    let mut cmds = Vec::new();
    read_stream(bytes, "<test>", &mut cmds, &report);
    let diags = report.take();
    assert!(
        diags.is_empty(),
        "the stream reads with diagnostics: {diags:?}"
    );
    cmds
}

pub fn read_file(path: &Path) -> Vec<Command> {
    read_back(&std::fs::read(path).expect("read the stream file"))
}

/// Asserts two command lists are equal, floats bit for bit.
pub fn assert_same(got: &[Command], want: &[Command]) {
    assert_eq!(got.len(), want.len(), "got {got:#?}\nwant {want:#?}");
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(g.bit_eq(w), "command {i} differs:\n got {g:?}\nwant {w:?}");
    }
}

pub const CHILD_MODE: &str = "NODAL_TEST_CHILD_MODE";

/// The mode this process was started in by [`run_child`], if any.
pub fn child_mode() -> Option<String> {
    std::env::var(CHILD_MODE).ok()
}

/// Runs the test `test` of this test binary in a child process with `mode` (and `envs`),
/// and returns its output once it has passed.
pub fn run_child(test: &str, mode: &str, envs: &[(&str, &str)]) -> Output {
    let exe = std::env::current_exe().expect("the test binary's path");
    let out = std::process::Command::new(exe)
        .args([test, "--exact", "--nocapture", "--test-threads=1"])
        .env(CHILD_MODE, mode)
        .envs(envs.iter().copied())
        .output()
        .expect("run the test binary");
    assert!(
        out.status.success(),
        "child {test} ({mode}) failed\n--- stdout\n{}\n--- stderr\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

pub const BEGIN_MARK: &[u8] = b"\n#<<nodal-child-begin>>\n";
pub const END_MARK: &[u8] = b"\n#<<nodal-child-end>>\n";

/// The bytes a child wrote between [`BEGIN_MARK`] and [`END_MARK`], away from the test
/// harness's own lines.
pub fn between_marks(bytes: &[u8]) -> &[u8] {
    let find = |hay: &[u8], needle: &[u8]| hay.windows(needle.len()).position(|w| w == needle);
    let start = find(bytes, BEGIN_MARK).expect("begin mark") + BEGIN_MARK.len();
    let len = find(&bytes[start..], END_MARK).expect("end mark");
    &bytes[start..start + len]
}

/// A quad with corners `p` under transform "quad_xf" (identity) under `.root`, seen by
/// camera "cam" of `camera_type` on the +Z axis at `z` (under "cam_xf", looking down −Z)
/// through screen "scr" of `resolution` pixels. Tests add their layers and drivers.
pub fn quad_scene(
    ctx: &nodal::Context,
    p: [[f32; 3]; 4],
    camera_type: &str,
    z: f64,
    resolution: [i32; 2],
) {
    let translate = |z: f64| {
        [
            1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, z, 1.0,
        ]
    };
    ctx.create("quad", nodal::MESH, None);
    ctx.set_attribute(
        "quad",
        &[nodal::i32!("nvertices", 4), nodal::point_slice!("P", &p)],
    );
    ctx.create("quad_xf", nodal::TRANSFORM, None);
    ctx.connect("quad", None, "quad_xf", "objects", None);
    ctx.connect("quad_xf", None, nodal::ROOT, "objects", None);
    ctx.create("cam_xf", nodal::TRANSFORM, None);
    ctx.set_attribute(
        "cam_xf",
        &[nodal::matrix_f64!("transformationmatrix", &translate(z))],
    );
    ctx.connect("cam_xf", None, nodal::ROOT, "objects", None);
    ctx.create("cam", camera_type, None);
    ctx.connect("cam", None, "cam_xf", "objects", None);
    ctx.create("scr", nodal::SCREEN, None);
    ctx.set_attribute(
        "scr",
        &[nodal::i32_slice!("resolution", &resolution).array_len(2)],
    );
    ctx.connect("scr", None, "cam", "screens", None);
}
