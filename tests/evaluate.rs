//! `Evaluate` of apistreams: files and buffers, `${VAR}` and `${NSIDIR}`, the include
//! guard, errors, and the engine expanding it in a render context.

mod context_support;

use context_support::*;
use nodal::nsi::diagnostic::Collect;
use nodal::nsi::evaluate::{MAX_DEPTH, evaluate};
use nodal::nsi::{Arg, Code, Command, CommandSink, Diagnostic, Location, Pointer};
use std::io::Write;
use std::path::Path;
use std::sync::Arc;

/// Keeps every command with the location it came from.
#[derive(Default)]
struct Recorder(Vec<(Command, Option<Location>)>);

impl CommandSink for Recorder {
    fn command(&mut self, command: Command, origin: Option<&Location>) {
        self.0.push((command, origin.cloned()));
    }
}

impl Recorder {
    fn handles(&self) -> Vec<String> {
        self.0
            .iter()
            .filter_map(|(c, _)| match c {
                Command::Create { handle, .. } => Some(handle.to_string()),
                _ => None,
            })
            .collect()
    }
}

fn run(args: &[Arg]) -> (Recorder, Vec<Diagnostic>) {
    let report = Collect::default();
    let mut rec = Recorder::default();
    evaluate(args, None, &mut rec, &report);
    (rec, report.take())
}

fn apistream(filename: &str) -> Vec<Arg> {
    vec![
        nodal::string!("type", "apistream"),
        nodal::string!("filename", filename),
    ]
}

/// A path as an NSI string literal.
fn q(path: &Path) -> String {
    let mut out = Vec::new();
    nodal::nsi::ascii::escape_into(&mut out, path.to_string_lossy().as_bytes());
    String::from_utf8_lossy(&out).into_owned()
}

fn evaluate_line(filename: &str) -> String {
    format!("Evaluate \"type\" \"string\" 1 \"apistream\" \"filename\" \"string\" 1 {filename}\n")
}

fn write(path: &Path, text: &str) {
    std::fs::write(path, text).expect("write a scene file");
}

#[test]
fn a_file_is_read_with_its_locations() {
    let dir = scratch("eval-file");
    let path = dir.join("a.nsi");
    write(
        &path,
        "Create \"m\" \"mesh\"\n# a comment\nSetAttribute \"m\" \"nvertices\" \"int\" 1 3\n",
    );
    let (rec, diags) = run(&apistream(&path.to_string_lossy()));
    assert_eq!(diags, vec![]);
    assert_eq!(rec.0.len(), 2);
    let loc = rec.0[1].1.as_ref().expect("a location");
    assert_eq!(&*loc.source, &*path.to_string_lossy());
    assert_eq!((loc.line, loc.column), (3, 1));
}

#[test]
fn a_gzip_file_is_read() {
    let dir = scratch("eval-gzip");
    let path = dir.join("a.nsi.gz");
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    gz.write_all(b"Create \"g\" \"mesh\"\n").expect("compress");
    std::fs::write(&path, gz.finish().expect("compress")).expect("write");
    let (rec, diags) = run(&apistream(&path.to_string_lossy()));
    assert_eq!(diags, vec![]);
    assert_eq!(rec.handles(), ["g"]);
}

#[test]
fn buffers_are_read_from_strings_and_pointers() {
    let text = "Create \"a\" \"set\"\nCreate \"b\" \"set\"\n";
    let first = "Create \"a\" \"set\"\n".len();
    let ty = nodal::string!("type", "apistream");

    let (rec, diags) = run(&[ty.clone(), nodal::string!("buffer", text)]);
    assert_eq!(
        (rec.handles(), diags),
        (vec!["a".into(), "b".into()], vec![])
    );
    assert_eq!(rec.0[1].1.as_ref().map(|l| &*l.source), Some("<buffer>"));

    let owned = Pointer::new(text.as_bytes().to_vec());
    let (rec, diags) = run(&[ty.clone(), Arg::pointer("buffer", &[owned])]);
    assert_eq!(
        (rec.handles(), diags),
        (vec!["a".into(), "b".into()], vec![])
    );

    let shared = Pointer::new(Arc::<[u8]>::from(text.as_bytes()));
    let (rec, diags) = run(&[
        ty.clone(),
        Arg::pointer("buffer", &[shared]),
        nodal::i64!("size", first as i64),
    ]);
    assert_eq!((rec.handles(), diags), (vec!["a".into()], vec![]));

    let (rec, diags) = run(&[ty, Arg::pointer("buffer", &[Pointer::new(42_u32)])]);
    assert!(rec.0.is_empty());
    assert_eq!(diags.len(), 1);
    assert!(diags[0].message.contains("\"buffer\""), "{diags:?}");
}

/// In the child, `NODAL_EVAL_DIR` is set; no other test sees it.
fn child_expands_variables() {
    let dir = std::env::var("NODAL_EVAL_DIR").expect("set by the parent");
    write(
        &Path::new(&dir).join("a.nsi"),
        "Create \"from-env\" \"set\"\n",
    );

    let (rec, diags) = run(&apistream("${NODAL_EVAL_DIR}/a.nsi"));
    assert_eq!(
        (rec.handles(), diags),
        (vec!["from-env".to_string()], vec![])
    );

    for unexpanded in [
        "$NODAL_EVAL_DIR/a.nsi",
        "${NODAL_EVAL_UNSET_0xC0FFEE}/a.nsi",
    ] {
        let (rec, diags) = run(&apistream(unexpanded));
        assert!(rec.0.is_empty());
        assert_eq!(diags.len(), 1, "{diags:?}");
        assert_eq!(diags[0].code, Code::IO);
        assert!(
            diags[0].message.contains(&format!("\"{unexpanded}\"")),
            "the path is shown as written: {diags:?}"
        );
    }
}

#[test]
fn environment_variables_expand_in_file_names() {
    if child_mode().is_some() {
        return child_expands_variables();
    }
    let dir = scratch("eval-env");
    run_child(
        "environment_variables_expand_in_file_names",
        "go",
        &[("NODAL_EVAL_DIR", &dir.to_string_lossy())],
    );
}

#[test]
fn nsidir_is_the_directory_of_the_evaluated_file() {
    let dir = scratch("eval-nsidir");
    let scene = dir.join("scene");
    std::fs::create_dir_all(scene.join("parts")).expect("mkdir");
    write(&scene.join("parts/sub.nsi"), "Create \"sub\" \"set\"\n");
    write(
        &scene.join("main.nsi"),
        &format!(
            "{}SetAttribute \"env\" \"texturename\" \"string\" 1 \"${{NSIDIR}}/sky.tdl\"\n",
            evaluate_line("\"${NSIDIR}/parts/sub.nsi\"")
        ),
    );
    let main = scene.join("main.nsi").to_string_lossy().into_owned();
    let texture = |rec: &Recorder| {
        rec.0
            .iter()
            .find_map(|(c, _)| match c {
                Command::SetAttribute { args, .. } => Some(args[0].as_strings()?[0].to_string()),
                _ => None,
            })
            .expect("the SetAttribute")
    };

    let (rec, diags) = run(&apistream(&main));
    assert_eq!(diags, vec![]);
    assert_eq!(rec.handles(), ["sub"]);
    assert_eq!(
        texture(&rec),
        format!("{}/sky.tdl", scene.to_string_lossy())
    );

    // Off for main's content; the nested Evaluate's own default still finds its file.
    let mut args = apistream(&main);
    args.push(nodal::i32!("replacensidir", 0));
    let (rec, diags) = run(&args);
    assert_eq!(diags, vec![]);
    assert_eq!(rec.handles(), ["sub"]);
    assert_eq!(texture(&rec), "${NSIDIR}/sky.tdl");
}

#[test]
fn a_file_that_includes_itself_is_stopped_naming_the_chain() {
    let dir = scratch("eval-self");
    let lone = dir.join("loop.nsi");
    write(
        &lone,
        &format!("Create \"once\" \"set\"\n{}", evaluate_line(&q(&lone))),
    );
    let (rec, diags) = run(&apistream(&lone.to_string_lossy()));
    assert_eq!(rec.handles(), ["once"], "the content applies once");
    assert_eq!(diags.len(), 1, "{diags:?}");
    let shown = lone.to_string_lossy();
    assert!(
        diags[0].message.contains(&format!("{shown} → {shown}")),
        "{diags:?}"
    );
    let loc = diags[0].location.as_ref().expect("located at the Evaluate");
    assert_eq!((&*loc.source, loc.line), (&*shown, 2));

    let a = dir.join("a.nsi");
    let b = dir.join("b.nsi");
    write(&a, &evaluate_line(&q(&b)));
    write(
        &b,
        &format!("Create \"in-b\" \"set\"\n{}", evaluate_line(&q(&a))),
    );
    let (rec, diags) = run(&apistream(&a.to_string_lossy()));
    assert_eq!(rec.handles(), ["in-b"]);
    assert_eq!(diags.len(), 1, "{diags:?}");
    let (a, b) = (a.to_string_lossy(), b.to_string_lossy());
    assert!(
        diags[0].message.contains(&format!("{a} → {b} → {a}")),
        "{diags:?}"
    );
}

/// A top-level stream that evaluates itself: its commands were applied once as they were
/// read, so the Evaluate stops at once instead of applying them a second time.
#[test]
fn a_stream_that_evaluates_itself_is_not_applied_twice() {
    let dir = scratch("eval-self-top");
    let top = dir.join("top.nsi");
    write(
        &top,
        &format!("Create \"once\" \"set\"\n{}", evaluate_line(&q(&top))),
    );
    let shown = top.to_string_lossy();
    let report = Collect::default();
    let mut rec = Recorder::default();
    let at = Location {
        source: Arc::from(&*shown),
        line: 2,
        column: 1,
    };
    evaluate(&apistream(&shown), Some(&at), &mut rec, &report);
    let diags = report.take();
    assert_eq!(rec.handles(), Vec::<String>::new());
    assert_eq!(diags.len(), 1, "{diags:?}");
    assert!(
        diags[0].message.contains(&format!("{shown} → {shown}")),
        "{diags:?}"
    );
}

#[test]
fn nesting_deeper_than_the_limit_is_stopped() {
    let dir = scratch("eval-deep");
    let files = MAX_DEPTH + 6;
    let name = |i: usize| dir.join(format!("f{i}.nsi"));
    for i in 0..files {
        let mut text = format!("Create \"n{i}\" \"set\"\n");
        if i + 1 < files {
            text += &evaluate_line(&q(&name(i + 1)));
        }
        write(&name(i), &text);
    }
    let (rec, diags) = run(&apistream(&name(0).to_string_lossy()));
    assert_eq!(
        rec.handles().len(),
        MAX_DEPTH,
        "the first {MAX_DEPTH} files apply"
    );
    assert_eq!(diags.len(), 1, "{diags:?}");
    assert!(
        diags[0]
            .message
            .contains(&format!("deeper than {MAX_DEPTH}")),
        "{diags:?}"
    );
    assert!(
        diags[0]
            .message
            .contains(&format!("f0.nsi → {}", name(1).to_string_lossy())),
        "{diags:?}"
    );
}

#[test]
fn a_missing_file_names_the_path_and_where_it_was_asked_for() {
    let dir = scratch("eval-missing");
    let main = dir.join("main.nsi");
    let missing = dir.join("nope.nsi");
    write(
        &main,
        &format!(
            "Create \"before\" \"set\"\n\n{}Create \"after\" \"set\"\n",
            evaluate_line(&q(&missing))
        ),
    );
    let (rec, diags) = run(&apistream(&main.to_string_lossy()));
    assert_eq!(
        rec.handles(),
        ["before", "after"],
        "the rest of the stream applies"
    );
    assert_eq!(diags.len(), 1, "{diags:?}");
    assert_eq!(diags[0].code, Code::IO);
    assert!(
        diags[0].message.contains(&*missing.to_string_lossy()),
        "{diags:?}"
    );
    let located = diags[0].located_message();
    assert!(
        located.starts_with(&format!("{}:3:1: ", main.to_string_lossy())),
        "{located}"
    );

    let (_, diags) = run(&apistream(&dir.to_string_lossy()));
    assert_eq!(diags.len(), 1);
    assert!(diags[0].message.contains("directory"), "{diags:?}");
}

#[test]
fn a_render_context_evaluates_into_its_engine() {
    let dir = scratch("eval-context");
    let bad = dir.join("bad.nsi");
    write(&bad, "Create \"m\" \"mesh\"\nCreate \"unterminated\n");
    let ears = Ears::default();
    let ctx = nodal::Context::new(Some(&[nodal::callback!("errorhandler", ears.handler())]))
        .expect("a render context");

    ctx.evaluate(&apistream(&bad.to_string_lossy()));
    let heard = ears.take();
    assert!(
        !heard.is_empty(),
        "the reader's error about line 2 reaches the handler"
    );
    assert!(
        heard[0]
            .message
            .starts_with(&format!("{}:2:", bad.to_string_lossy())),
        "{heard:?}"
    );

    let missing = dir.join("missing.nsi");
    ctx.evaluate(&apistream(&missing.to_string_lossy()));
    let heard = ears.take();
    assert_eq!(heard.len(), 1, "{heard:?}");
    assert_eq!(heard[0].level, log::Level::Error);
    assert_eq!(heard[0].code, Code::IO.0);
    assert!(heard[0].message.contains(&*missing.to_string_lossy()));

    ctx.evaluate(&[
        nodal::string!("type", "lua"),
        nodal::string!("script", "nsi.Create('x', 'set')"),
    ]);
    let heard = ears.take();
    assert_eq!(heard.len(), 1, "{heard:?}");
    assert_eq!(heard[0].code, Code::NOT_AVAILABLE.0);
}
