//! The `nodal` binary as users and scripts see it: exit statuses, standard streams,
//! diagnostic format, and the stream `cat` writes.

use flate2::Compression;
use flate2::write::GzEncoder;
use nodal::nsi::ascii::read_stream;
use nodal::nsi::diagnostic::Collect;
use nodal::nsi::{Command, Diagnostic};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Output, Stdio};

const EXAMPLE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/scenes/cubes.nsi");

/// A stream that exercises what normalisation must preserve: every value type, flags,
/// arrays, escapes, bare and bracketed values, comments, odd spacing, float spellings
/// whose shortest form differs from the input, and every command.
const TRICKY: &str = r#"# comment line
Begin "type" "string" 1 "render"
Create "m" "mesh"SetAttribute "m" "P" "v point" 3 [0 0 0  1.0 0 0  0.1 0.2 0.30000001]
  "nvertices" "int" 1 3 "w" "float" 2 [ 1e-3 -0.0 ] "big" "double" 1 [1e300]
  "n" "int64" 2 [ -9000000000 12 ] "tags" "string" 2 [ "a \"quoted\" word" "tab\there" ]
  "uv" "f float[2]" 1 [ 0.5 0.25 ]   "c" "color" 1 [1 0.5 .25]
  "m" "doublematrix" 1 [1 0 0 0 0 1 0 0 0 0 1 0 10 20 30 1]
SetAttributeAtTime "m" -0.25 "P" "point" 1 [ 1 2 3 ]
Connect "m" "" ".root" "objects" "priority" "int" 1 [2] "value" "int" 1 1
Rename "m" "mesh"
Disconnect "mesh" "" ".root" "objects"
DeleteAttribute "mesh" "w"
Delete "mesh" "recursive" "int" 1 1
Evaluate "type" "string" 1 "apistream" "filename" "string" 1 "other.nsi"
RenderControl "action" "string" 1 "start"
End
"#;

fn nodal(args: &[&str], stdin: Option<&[u8]>) -> Output {
    nodal_in(None, args, stdin)
}

fn nodal_in(dir: Option<&Path>, args: &[&str], stdin: Option<&[u8]>) -> Output {
    let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_nodal"));
    cmd.args(args)
        .stdin(if stdin.is_some() {
            Stdio::piped()
        } else {
            Stdio::null()
        })
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    if let Some(d) = dir {
        cmd.current_dir(d);
    }
    let mut child = cmd.spawn().expect("run nodal");
    if let Some(input) = stdin {
        // Written from a thread: a large input would otherwise fill the pipe while the
        // child waits on a full stdout.
        let mut pipe = child.stdin.take().expect("stdin pipe");
        let input = input.to_vec();
        std::thread::spawn(move || pipe.write_all(&input).expect("write stdin"));
    }
    child.wait_with_output().expect("wait for nodal")
}

fn status(o: &Output) -> i32 {
    o.status.code().expect("nodal exited by a signal")
}

fn text(b: &[u8]) -> String {
    String::from_utf8(b.to_vec()).expect("utf-8 output")
}

/// A fresh directory for one test.
fn scratch(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("cli")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("create scratch dir");
    d
}

fn write(dir: &Path, name: &str, content: &[u8]) -> String {
    let p = dir.join(name);
    std::fs::write(&p, content).expect("write test file");
    p.to_str().expect("utf-8 path").to_owned()
}

fn parse(stream: &[u8]) -> (Vec<Command>, Vec<Diagnostic>) {
    let collect = Collect::default();
    let mut cmds: Vec<Command> = Vec::new();
    read_stream(stream, "<test>", &mut cmds, &collect);
    (cmds, collect.take())
}

fn assert_same_commands(a: &[Command], b: &[Command]) {
    assert_eq!(a.len(), b.len(), "command counts differ");
    for (x, y) in a.iter().zip(b) {
        assert!(x.bit_eq(y), "commands differ:\n{x:?}\n{y:?}");
    }
}

fn gzip(data: &[u8]) -> Vec<u8> {
    let mut e = GzEncoder::new(Vec::new(), Compression::default());
    e.write_all(data).expect("gzip");
    e.finish().expect("gzip")
}

#[test]
fn cat_round_trips_the_commands_and_is_idempotent() {
    let dir = scratch("round_trip");
    let tricky = write(&dir, "tricky.nsi", TRICKY.as_bytes());
    for input in [EXAMPLE, tricky.as_str()] {
        let original = std::fs::read(input).expect("read input");
        let (want, d) = parse(&original);
        assert!(d.is_empty(), "{input} should parse cleanly: {d:?}");
        assert!(want.len() > 10);

        let once = nodal(&["cat", input], None);
        assert_eq!(status(&once), 0, "{}", text(&once.stderr));
        assert!(once.stderr.is_empty(), "{}", text(&once.stderr));
        let (got, d) = parse(&once.stdout);
        assert!(d.is_empty(), "cat output should parse cleanly: {d:?}");
        assert_same_commands(&want, &got);

        let twice = nodal(&["cat", "-"], Some(&once.stdout));
        assert_eq!(status(&twice), 0);
        assert_eq!(
            text(&twice.stdout),
            text(&once.stdout),
            "cat of cat differs"
        );
    }
}

#[test]
fn cat_normalises_spelling() {
    let out = nodal(
        &["cat", "-"],
        Some(b"Create   \"a\"\t\"mesh\" # why\nSetAttribute \"a\" \"x\" \"float\" 1 [ 1.50 ]\n"),
    );
    assert_eq!(status(&out), 0);
    assert_eq!(
        text(&out.stdout),
        "Create \"a\" \"mesh\"\nSetAttribute \"a\"\n  \"x\" \"float\" 1 1.5\n"
    );
}

#[test]
fn cat_reads_stdin_and_writes_stdout_with_dash() {
    let input = std::fs::read(EXAMPLE).expect("read example");
    let from_file = nodal(&["cat", EXAMPLE], None);
    let piped = nodal(&["cat", "-", "-o", "-"], Some(&input));
    assert_eq!(status(&piped), 0, "{}", text(&piped.stderr));
    assert!(!piped.stdout.is_empty());
    assert_eq!(piped.stdout, from_file.stdout);
}

#[test]
fn cat_writes_to_a_file_and_concatenates_inputs() {
    let dir = scratch("output_file");
    let a = write(&dir, "a.nsi", b"Create \"a\" \"mesh\"\n");
    let b = write(&dir, "b.nsi", b"Create \"b\" \"transform\"\n");
    let out = dir.join("out.nsi");
    let o = nodal(&["cat", &a, &b, "-o", out.to_str().unwrap()], None);
    assert_eq!(status(&o), 0, "{}", text(&o.stderr));
    assert!(o.stdout.is_empty(), "nothing goes to stdout with -o");
    assert_eq!(
        std::fs::read_to_string(&out).unwrap(),
        "Create \"a\" \"mesh\"\nCreate \"b\" \"transform\"\n"
    );
}

#[test]
fn cat_refuses_to_overwrite_an_input() {
    let dir = scratch("overwrite");
    let a = write(&dir, "a.nsi", b"Create \"a\" \"mesh\"\n");
    let o = nodal(&["cat", &a, "-o", &a], None);
    assert_eq!(status(&o), 2);
    assert!(text(&o.stderr).contains("is also the input"));
    assert_eq!(std::fs::read(&a).unwrap(), b"Create \"a\" \"mesh\"\n");
}

#[test]
fn cat_reads_gzip_input() {
    let dir = scratch("gzip");
    let plain = std::fs::read(EXAMPLE).unwrap();
    let gz = write(&dir, "cubes.nsi.gz", &gzip(&plain));
    let from_gz = nodal(&["cat", &gz], None);
    assert_eq!(status(&from_gz), 0, "{}", text(&from_gz.stderr));
    assert_eq!(from_gz.stdout, nodal(&["cat", EXAMPLE], None).stdout);

    let piped = nodal(&["cat", "-"], Some(&gzip(&plain)));
    assert_eq!(piped.stdout, from_gz.stdout);

    let checked = nodal(&["check", &gz], None);
    assert_eq!(status(&checked), 0, "{}", text(&checked.stderr));
}

#[test]
fn cat_reports_errors_keeps_the_good_commands_and_exits_1() {
    let o = nodal(
        &["cat", "-"],
        Some(b"Create \"a\" \"mesh\"\nFrob 1 2\nCreate \"b\" \"mesh\"\n"),
    );
    assert_eq!(status(&o), 1);
    assert_eq!(
        text(&o.stdout),
        "Create \"a\" \"mesh\"\nCreate \"b\" \"mesh\"\n"
    );
    let err = text(&o.stderr);
    assert!(
        err.starts_with("<stdin>:2:1: error: ") && err.contains("'Frob'"),
        "{err}"
    );
}

const BAD: &str = "Create \"a\" \"mesh\"
Frob \"x\"
SetAttribute \"a\"
  \"P\" \"point\" 1 [ 0 1 abc ]
  \"w\" \"float\" 2 [ 1 2 3 ]
Create \"b\" \"transform\"
";

#[test]
fn check_prints_located_diagnostics_and_exits_1_on_errors() {
    let dir = scratch("check_bad");
    let bad = write(&dir, "bad.nsi", BAD.as_bytes());
    let o = nodal(&["check", &bad], None);
    assert_eq!(status(&o), 1);
    let err = text(&o.stderr);
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 3, "{err}");
    let expect = [
        (format!("{bad}:2:1: error: "), "'Frob'"),
        (format!("{bad}:4:23: error: "), "'abc'"),
        (format!("{bad}:5:17: warning: "), "\"w\""),
    ];
    for (line, (prefix, word)) in lines.iter().zip(&expect) {
        assert!(
            line.starts_with(prefix.as_str()) && line.contains(word),
            "{line:?} should start with {prefix:?} and mention {word}"
        );
    }
    assert_eq!(text(&o.stdout), "1 file, 3 commands: 2 errors, 1 warning\n");
}

#[test]
fn diagnostics_inside_multi_line_lists_point_at_the_token() {
    let o = nodal(
        &["check", "-"],
        Some(
            b"Create \"a\" \"mesh\" SetAttribute \"a\"\n  \"P\" \"point\" 3 [ 0 1 2\n    3 4 5\n  6 x7 8 ] \"n\" \"int\" 3 [ 1\n 2 3 4 ]\n",
        ),
    );
    assert_eq!(status(&o), 1);
    let err = text(&o.stderr);
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 2, "{err}");
    assert!(
        lines[0].starts_with("<stdin>:4:5: error: ") && lines[0].contains("'x7'"),
        "{err}"
    );
    assert!(lines[1].starts_with("<stdin>:4:24: warning: "), "{err}");
}

#[test]
fn render_control_without_a_known_action_is_an_error_at_its_line() {
    let o = nodal(
        &["check", "-"],
        Some(
            b"RenderControl \"action\" \"string\" 1 \"bogus\"\nRenderControl\n\
RenderControl \"action\" \"int\" 1 1\nRenderControl \"action\" \"string\" 1 \"wait\"\n",
        ),
    );
    assert_eq!(status(&o), 1);
    let err = text(&o.stderr);
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 3, "{err}");
    for (line, (at, word)) in lines.iter().zip([
        ("<stdin>:1:1: error: ", "unknown action \"bogus\""),
        ("<stdin>:2:1: error: ", "no \"action\""),
        ("<stdin>:3:1: error: ", "must be one string, not 1 int"),
    ]) {
        assert!(line.starts_with(at) && line.contains(word), "{line:?}");
    }
    assert_eq!(
        text(&o.stdout),
        "1 file, 4 commands: 3 errors, 0 warnings\n"
    );
}

#[test]
fn check_exits_0_on_a_clean_scene_and_on_warnings_only() {
    let o = nodal(&["check", EXAMPLE], None);
    assert_eq!(status(&o), 0, "{}", text(&o.stderr));
    assert!(o.stderr.is_empty(), "{}", text(&o.stderr));
    assert_eq!(
        text(&o.stdout),
        "1 file, 61 commands: 0 errors, 0 warnings\n"
    );

    let o = nodal(
        &["check", "-"],
        Some(b"Create \"a\" \"mesh\" SetAttribute \"a\" \"w\" \"float\" 1 [ 1 2 ]\n"),
    );
    assert_eq!(status(&o), 0);
    assert!(text(&o.stderr).starts_with("<stdin>:1:50: warning: "));
    assert_eq!(text(&o.stdout), "1 file, 2 commands: 0 errors, 1 warning\n");
}

#[test]
fn check_applies_several_files_and_reports_missing_ones() {
    let dir = scratch("check_many");
    let a = write(&dir, "a.nsi", b"Create \"a\" \"mesh\"\n");
    let missing = dir.join("missing.nsi");
    let missing = missing.to_str().unwrap();
    let o = nodal(&["check", &a, missing, &a], None);
    assert_eq!(status(&o), 1);
    let err = text(&o.stderr);
    assert!(
        err.starts_with(&format!("{missing}: error: cannot open: ")),
        "{err}"
    );
    assert_eq!(
        text(&o.stdout),
        "3 files, 2 commands: 1 error, 0 warnings\n"
    );
}

/// A small scene for `render`: one quad seen by a camera, a depth layer into an EXR.
const QUAD: &str = r#"
Create "quad" "mesh"
SetAttribute "quad" "nvertices" "int" 1 4 "P" "point" 4 [ -1 -1 0  1 -1 0  1 1 0  -1 1 0 ]
Connect "quad" "" ".root" "objects"
Create "cam_xf" "transform"
SetAttribute "cam_xf" "transformationmatrix" "doublematrix" 1 [ 1 0 0 0 0 1 0 0 0 0 1 0 0 0 3 1 ]
Connect "cam_xf" "" ".root" "objects"
Create "cam" "perspectivecamera"
Connect "cam" "" "cam_xf" "objects"
Create "scr" "screen"
SetAttribute "scr" "resolution" "int[2]" 1 [ 16 8 ] "oversampling" "int" 1 2
Connect "scr" "" "cam" "screens"
Create "z" "outputlayer"
SetAttribute "z" "variablename" "string" 1 "z" "variablesource" "string" 1 "builtin"
  "layertype" "string" 1 "scalar" "scalarformat" "string" 1 "float"
Connect "z" "" "scr" "outputlayers"
Create "drv" "outputdriver"
SetAttribute "drv" "drivername" "string" 1 "exr" "imagefilename" "string" 1 "quad.exr"
Connect "drv" "" "z" "outputdrivers"
"#;

#[test]
fn render_writes_the_scene_outputs_and_one_frame_per_start() {
    let dir = scratch("render");
    let o = nodal_in(Some(&dir), &["render", "-"], Some(QUAD.as_bytes()));
    assert_eq!(status(&o), 0, "{}", text(&o.stderr));
    assert!(
        text(&o.stdout).ends_with("0 errors, 0 warnings; 1 frame\n"),
        "{}",
        text(&o.stdout)
    );
    // 16 × 8 pixels and the default filter's 1-pixel apron around the one bucket: 18 × 10
    // pixels of 2 samples.
    assert!(
        text(&o.stderr).contains("frame 1: 1 view rendered, 360 camera rays"),
        "{}",
        text(&o.stderr)
    );
    assert!(dir.join("quad.exr").is_file());
    let twice = format!(
        "{QUAD}RenderControl \"action\" \"string\" 1 \"start\"\nSetAttribute \"scr\" \"oversampling\" \"int\" 1 1\nRenderControl \"action\" \"string\" 1 \"start\"\n"
    );
    let o = nodal_in(Some(&dir), &["render", "-"], Some(twice.as_bytes()));
    assert_eq!(status(&o), 0, "{}", text(&o.stderr));
    assert!(
        text(&o.stdout).ends_with("; 2 frames\n"),
        "{}",
        text(&o.stdout)
    );
    assert!(
        text(&o.stderr).contains("frame 2: 1 view rendered, 180 camera rays"),
        "{}",
        text(&o.stderr)
    );
}

#[test]
fn render_exits_1_when_the_scene_has_errors() {
    let o = nodal(&["render", "-"], Some(BAD.as_bytes()));
    assert_eq!(status(&o), 1);
}

#[test]
fn usage_errors_exit_2() {
    for args in [
        &[][..],
        &["frobnicate"],
        &["check"],
        &["cat"],
        &["render"],
        &["cat", "--no-such-flag", EXAMPLE],
        &["cat", EXAMPLE, "-o"],
    ] {
        let o = nodal(args, None);
        assert_eq!(status(&o), 2, "nodal {args:?}");
        assert!(o.stdout.is_empty(), "nodal {args:?}");
        assert!(!o.stderr.is_empty(), "nodal {args:?}");
    }
}

#[test]
fn help_and_version() {
    let o = nodal(&["--help"], None);
    assert_eq!(status(&o), 0);
    let help = text(&o.stdout);
    for sub in ["cat", "check", "render"] {
        assert!(help.contains(&format!("  {sub} ")), "{help}");
    }
    for (sub, words) in [
        (
            "cat",
            &["Usage: nodal cat", "--output <OUT>", "<FILE>..."][..],
        ),
        ("check", &["Usage: nodal check", "<FILE>..."]),
        ("render", &["Usage: nodal render", "RenderControl"]),
    ] {
        let o = nodal(&[sub, "--help"], None);
        assert_eq!(status(&o), 0);
        let h = text(&o.stdout);
        for w in words {
            assert!(h.contains(w), "`nodal {sub} --help` lacks {w:?}:\n{h}");
        }
    }
    let o = nodal(&["--version"], None);
    assert_eq!(status(&o), 0);
    assert_eq!(
        text(&o.stdout),
        format!("nodal {}\n", env!("CARGO_PKG_VERSION"))
    );
}

/// One of each problem a render finds only when it prepares its frame: an unknown shader
/// parameter, a missing shader file, a degenerate face, a geometry type not rendered, an
/// output layer without a driver. The beauty goes to `out.exr`.
const RENDER_PROBLEMS: &str = r#"
Create "cam" "perspectivecamera"
Connect "cam" "" ".root" "objects"
Create "scr" "screen"
SetAttribute "scr" "resolution" "int[2]" 1 [8 8]
Connect "scr" "" "cam" "screens"
Create "drv" "outputdriver"
SetAttribute "drv" "drivername" "string" 1 "exr" "imagefilename" "string" 1 "out.exr"
Create "ci" "outputlayer"
SetAttribute "ci" "variablename" "string" 1 "Ci"
Connect "drv" "" "ci" "outputdrivers"
Connect "ci" "" "scr" "outputlayers"
Create "z" "outputlayer"
SetAttribute "z" "variablename" "string" 1 "z"
Connect "z" "" "scr" "outputlayers"
Create "m" "mesh"
SetAttribute "m" "nvertices" "int" 2 [3 3] "P" "point" 6 [ -1 -1 -5  1 -1 -5  0 1 -5  0 0 -5  0 0 -5  0 0 -5 ]
Connect "m" "" ".root" "objects"
Create "s" "shader"
SetAttribute "s" "shaderfilename" "string" 1 "emitter" "nosuchparameter" "float" 1 1
Create "a" "attributes"
Connect "s" "Ci" "a" "surfaceshader"
Connect "a" "" "m" "geometryattributes"
Create "m2" "mesh"
SetAttribute "m2" "nvertices" "int" 1 3 "P" "point" 3 [ -1 -1 -6  1 -1 -6  0 1 -6 ]
Connect "m2" "" ".root" "objects"
Create "s2" "shader"
SetAttribute "s2" "shaderfilename" "string" 1 "no/such/shader.oso"
Create "a2" "attributes"
Connect "s2" "Ci" "a2" "surfaceshader"
Connect "a2" "" "m2" "geometryattributes"
Create "c" "curves"
SetAttribute "c" "nvertices" "int" 1 4 "P" "point" 4 [ 0 0 -5  1 1 -5  2 2 -5  3 3 -5 ]
Connect "c" "" ".root" "objects"
"#;

/// The warning lines of `stderr`, sorted.
fn warning_lines(stderr: &[u8]) -> Vec<String> {
    let mut w: Vec<String> = (text(stderr).lines())
        .filter(|l| l.contains("warning: ") || l.contains("error: "))
        .map(str::to_owned)
        .collect();
    w.sort();
    w
}

#[test]
fn check_reports_what_a_render_finds_once_each_and_writes_nothing() {
    let dir = scratch("check_render_problems");
    let scene = write(&dir, "scene.nsi", RENDER_PROBLEMS.as_bytes());
    let o = nodal_in(Some(&dir), &["check", &scene], None);
    assert_eq!(status(&o), 0, "{}", text(&o.stderr));
    let check = warning_lines(&o.stderr);
    for word in [
        "shader \"s\" (emitter) has no parameter \"nosuchparameter\"",
        "cannot find \"no/such/shader.oso\"",
        "mesh \"m\": 1 degenerate face(s) dropped",
        "curves \"c\": this geometry type is not rendered yet",
        "outputlayer \"z\" of camera \".root > cam\" through screen \"scr\" has no output driver",
    ] {
        assert_eq!(
            check.iter().filter(|l| l.contains(word)).count(),
            1,
            "{word:?} once in {check:#?}"
        );
    }
    // Scene-level: no file, line or column.
    assert!(
        check.iter().all(|l| l.starts_with("warning: ")),
        "{check:#?}"
    );
    assert_eq!(check.len(), 5, "{check:#?}");
    assert_eq!(
        text(&o.stdout),
        "1 file, 33 commands: 0 errors, 5 warnings\n"
    );
    assert!(
        !dir.join("out.exr").exists(),
        "check wrote the driver's file"
    );
    // A render says the same, and does write the file.
    let o = nodal_in(Some(&dir), &["render", &scene], None);
    assert_eq!(status(&o), 0, "{}", text(&o.stderr));
    assert_eq!(warning_lines(&o.stderr), check);
    assert!(dir.join("out.exr").exists());
}

#[test]
fn check_counts_stream_and_scene_problems_together() {
    let o = nodal(
        &["check", "-"],
        Some(
            b"Frob\nCreate \"c\" \"curves\"\nSetAttribute \"c\" \"nvertices\" \"int\" 1 4 \
              \"P\" \"point\" 4 [ 0 0 0  1 1 1  2 2 2  3 3 3 ]\nConnect \"c\" \"\" \".root\" \"objects\"\n",
        ),
    );
    assert_eq!(status(&o), 1);
    let err = text(&o.stderr);
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 2, "{err}");
    assert!(lines[0].starts_with("<stdin>:1:1: error: "), "{err}");
    assert_eq!(
        lines[1],
        "warning: curves \"c\": this geometry type is not rendered yet (nor is any other curves node)"
    );
    assert_eq!(text(&o.stdout), "1 file, 3 commands: 1 error, 1 warning\n");
}

#[test]
fn check_reports_every_problem_of_a_shader_network() {
    // Two shaders without a master and a parameter the other has not: all three said,
    // not only the first.
    let o = nodal(
        &["check", "-"],
        Some(
            b"Create \"s\" \"shader\"\nSetAttribute \"s\" \"shaderfilename\" \"string\" 1 \"emitter\" \
              \"nosuchparameter\" \"float\" 1 1\n\
              Create \"g1\" \"shader\"\nSetAttribute \"g1\" \"shaderfilename\" \"string\" 1 \"no/such/one.oso\"\n\
              Create \"g2\" \"shader\"\nSetAttribute \"g2\" \"shaderfilename\" \"string\" 1 \"no/such/two.oso\"\n\
              Connect \"g1\" \"Cout\" \"s\" \"Cs\"\nConnect \"g2\" \"Cout\" \"s\" \"power\"\n\
              Create \"a\" \"attributes\"\nConnect \"s\" \"Ci\" \"a\" \"surfaceshader\"\n\
              Create \"m\" \"mesh\"\nSetAttribute \"m\" \"nvertices\" \"int\" 1 3 \
              \"P\" \"point\" 3 [ 0 0 0  1 0 0  0 1 0 ]\n\
              Connect \"a\" \"\" \"m\" \"geometryattributes\"\nConnect \"m\" \"\" \".root\" \"objects\"\n",
        ),
    );
    assert_eq!(status(&o), 0);
    let w = warning_lines(&o.stderr);
    assert_eq!(w.len(), 3, "{w:#?}");
    for word in [
        "no parameter \"nosuchparameter\"",
        "no/such/one.oso",
        "no/such/two.oso",
    ] {
        assert_eq!(w.iter().filter(|l| l.contains(word)).count(), 1, "{w:#?}");
    }
    assert!(
        w.iter()
            .all(|l| l.starts_with("warning: shader network \"s\": ")),
        "{w:#?}"
    );
}

#[test]
fn check_of_the_example_is_clean_and_writes_no_image() {
    // From the repository, where the example's shader paths lead; its driver writes
    // `cubes.exr` there.
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let image = root.join("cubes.exr");
    let before = std::fs::metadata(&image).and_then(|m| m.modified()).ok();
    let o = nodal_in(Some(root), &["check", EXAMPLE], None);
    assert_eq!(status(&o), 0, "{}", text(&o.stderr));
    assert!(o.stderr.is_empty(), "{}", text(&o.stderr));
    assert_eq!(
        text(&o.stdout),
        "1 file, 61 commands: 0 errors, 0 warnings\n"
    );
    let after = std::fs::metadata(&image).and_then(|m| m.modified()).ok();
    assert_eq!(before, after, "check wrote {}", image.display());
}

/// A scene file read by `check`, `inspect` or `render` is read as `Evaluate` reads one
/// (as `renderdl FILE` does): `${NSIDIR}` in its strings is its own directory, whatever the
/// working directory; `cat` keeps the text as written.
#[test]
fn nsidir_in_a_scene_file_is_its_directory() {
    let dir = scratch("nsidir");
    let shaders = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/shaders/matte.oso");
    std::fs::copy(shaders, dir.join("matte.oso")).expect("copy a shader");
    let scene = b"Create \"s\" \"shader\"\n\
SetAttribute \"s\" \"shaderfilename\" \"string\" 1 \"${NSIDIR}/matte.oso\"\n\
Create \"a\" \"attributes\"\nConnect \"s\" \"Ci\" \"a\" \"surfaceshader\"\n\
Create \"m\" \"mesh\"\nSetAttribute \"m\" \"nvertices\" \"int\" 1 3 \"P\" \"point\" 3 [0 0 -5 1 0 -5 0 1 -5]\n\
Connect \"m\" \"\" \".root\" \"objects\"\nConnect \"a\" \"\" \"m\" \"geometryattributes\"\n";
    let file = write(&dir, "scene.nsi", scene);
    // From another directory: the shader is found next to the scene.
    let elsewhere = scratch("nsidir-cwd");
    let o = nodal_in(Some(&elsewhere), &["check", &file], None);
    assert_eq!(status(&o), 0, "{}", text(&o.stderr));
    assert_eq!(text(&o.stderr), "");
    // Without the shader there, the warning names the expanded path.
    std::fs::remove_file(dir.join("matte.oso")).expect("remove the shader");
    let o = nodal_in(Some(&elsewhere), &["check", &file], None);
    let err = text(&o.stderr);
    assert!(
        err.contains(&format!("{}/matte.oso", dir.display())),
        "{err}"
    );
    let o = nodal(&["cat", &file], None);
    assert!(text(&o.stdout).contains("\"${NSIDIR}/matte.oso\""));
}
