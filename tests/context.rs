//! `nodal::Context`: apistream output, Begin arguments, the error handler, threads.

mod context_support;

use context_support::*;
use nodal::nsi::{Arg, Command, Type, Values};
use nodal::{Action, Context, RenderStatus, StatusCallback};
use std::io::Write;
use std::path::Path;
use std::sync::{Arc, Mutex};

fn stream_context<'a>(path: &Path, ears: &Ears, extra: &[Arg]) -> Context<'a> {
    let mut args = vec![
        nodal::string!("type", "apistream"),
        nodal::string!("streamfilename", path.to_string_lossy().into_owned()),
        nodal::callback!("errorhandler", ears.handler()),
    ];
    args.extend_from_slice(extra);
    Context::new(Some(&args)).expect("an apistream context")
}

#[test]
fn context_is_send_sync_and_clone() {
    fn shareable<T: Send + Sync + Clone + 'static>() {}
    shareable::<Context<'static>>();
    let ctx = Context::new(None).expect("a render context");
    let other = ctx.clone();
    assert_eq!(ctx, other);
    assert_ne!(ctx, Context::new(None).expect("another render context"));
}

#[test]
fn apistream_file_reads_back_as_the_calls_made() {
    let dir = scratch("roundtrip");
    let path = dir.join("calls.nsi");
    let ears = Ears::default();
    let ctx = stream_context(&path, &ears, &[]);

    let geometry = vec![
        nodal::point_slice!("P", &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, -0.0]]),
        nodal::i32_slice!("P.indices", &[0, 1, 2]),
        nodal::i32!("nvertices", 3),
        nodal::normal_slice!("N", &[[0.0, 0.0, 1.0]; 3]).per_vertex(),
        nodal::color_slice!("Cs", &[[1.0, 0.5, 0.25]]).per_face(),
        nodal::f32_slice!("st", &[0.0, 0.0, 1.0, 0.0, 0.0, 1.0])
            .array_len(2)
            .per_vertex()
            .linear_interpolation(),
        nodal::string_slice!("tags", &["a \"quoted\" tag", "tab\there"]),
        nodal::i64_slice!("ids", &[-9_000_000_000, 7]),
        nodal::f64_slice!("weights", &[1e300, f64::MIN_POSITIVE]),
        nodal::vector!("up", &[0.0, 1.0, 0.0]),
        nodal::point!("pivot", &[0.1, 0.2, 0.3]),
        nodal::color!("tint", &[0.1, 0.2, 0.3]),
        nodal::normal!("facing", &[0.0, 0.0, -1.0]),
        nodal::vector_slice!("dirs", &[[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]),
        nodal::matrix_f32!("m32", &[2.0; 16]),
        nodal::matrix_f32_slice!("m32s", &[[1.5; 16], [0.5; 16]]),
        nodal::matrix_f64_slice!("m64s", &[[0.25; 16]]),
        nodal::f64!("one", 1.0 / 3.0),
        nodal::i64!("big", i64::MIN),
        nodal::f32!("fov", 35.0),
    ];
    let xform = [nodal::matrix_f64!(
        nodal::MATRIX,
        &[
            1., 0., 0., 0., 0., 1., 0., 0., 0., 0., 1., 0., 0.5, -2., 5., 1.
        ]
    )];
    let eval = [
        nodal::string!("type", "apistream"),
        nodal::string!("filename", "${SCENES}/archive.nsi"),
    ];

    ctx.create("mesh", nodal::MESH, None);
    ctx.create("xform", nodal::TRANSFORM, None);
    ctx.set_attribute("mesh", &geometry);
    ctx.set_attribute_at_time("xform", -0.25, &xform);
    ctx.set_attribute_at_time("xform", 0.25, &xform);
    ctx.connect("mesh", None, "xform", "objects", None);
    ctx.connect(
        "xform",
        Some(""),
        nodal::ROOT,
        "objects",
        Some(&[nodal::i32!("priority", 2), nodal::i32!("strength", 1)]),
    );
    ctx.delete_attribute("mesh", "Cs");
    ctx.disconnect(nodal::ALL, None, "xform", "objects");
    ctx.rename("mesh", "tri", None);
    ctx.evaluate(&eval);
    ctx.delete("xform", Some(&[nodal::i32!("recursive", 1)]));
    ctx.render_control(Action::Synchronize, Some(&[nodal::i32!("progressive", 1)]));
    drop(ctx);

    let want = vec![
        Command::Create {
            handle: "mesh".into(),
            node_type: "mesh".into(),
            args: vec![],
        },
        Command::Create {
            handle: "xform".into(),
            node_type: "transform".into(),
            args: vec![],
        },
        Command::SetAttribute {
            handle: "mesh".into(),
            args: geometry.clone(),
        },
        Command::SetAttributeAtTime {
            handle: "xform".into(),
            time: -0.25,
            args: xform.to_vec(),
        },
        Command::SetAttributeAtTime {
            handle: "xform".into(),
            time: 0.25,
            args: xform.to_vec(),
        },
        Command::Connect {
            from: "mesh".into(),
            from_attr: "".into(),
            to: "xform".into(),
            to_attr: "objects".into(),
            args: vec![],
        },
        Command::Connect {
            from: "xform".into(),
            from_attr: "".into(),
            to: ".root".into(),
            to_attr: "objects".into(),
            args: vec![nodal::i32!("priority", 2), nodal::i32!("strength", 1)],
        },
        Command::DeleteAttribute {
            handle: "mesh".into(),
            name: "Cs".into(),
        },
        Command::Disconnect {
            from: ".all".into(),
            from_attr: "".into(),
            to: "xform".into(),
            to_attr: "objects".into(),
        },
        Command::Rename {
            from: "mesh".into(),
            to: "tri".into(),
            args: vec![],
        },
        Command::Evaluate {
            args: eval.to_vec(),
        },
        Command::Delete {
            handle: "xform".into(),
            args: vec![nodal::i32!("recursive", 1)],
        },
        Command::RenderControl {
            args: vec![
                nodal::i32!("progressive", 1),
                nodal::string!("action", "synchronize"),
            ],
        },
    ];
    assert_same(&read_file(&path), &want);
    assert_eq!(ears.take(), vec![], "a clean scene raises no message");
}

/// In the child: write a stream to `stdout` or `stderr` between marks.
fn child_writes_stream(target: &str) {
    let mark = |m: &[u8]| match target {
        "stdout" => std::io::stdout().write_all(m).expect("write stdout"),
        _ => std::io::stderr().write_all(m).expect("write stderr"),
    };
    mark(BEGIN_MARK);
    let ctx = Context::new(Some(&[
        nodal::string!("type", "apistream"),
        nodal::string!("streamfilename", target),
    ]))
    .expect("a stream context");
    ctx.create("cam", nodal::PERSPECTIVE_CAMERA, None);
    ctx.set_attribute("cam", &[nodal::f32!(nodal::FIELD_OF_VIEW, 35.0)]);
    drop(ctx);
    mark(END_MARK);
}

#[test]
fn stdout_and_stderr_streams() {
    if let Some(target) = child_mode() {
        return child_writes_stream(&target);
    }
    let want = [
        Command::Create {
            handle: "cam".into(),
            node_type: "perspectivecamera".into(),
            args: vec![],
        },
        Command::SetAttribute {
            handle: "cam".into(),
            args: vec![nodal::f32!("fov", 35.0)],
        },
    ];
    let out = run_child("stdout_and_stderr_streams", "stdout", &[]);
    assert_same(&read_back(between_marks(&out.stdout)), &want);
    let out = run_child("stdout_and_stderr_streams", "stderr", &[]);
    assert_same(&read_back(between_marks(&out.stderr)), &want);
}

#[test]
fn default_handler_prints_level_and_message_to_stderr() {
    if child_mode().is_some() {
        std::io::stderr()
            .write_all(BEGIN_MARK)
            .expect("write stderr");
        let ctx = Context::new(Some(&[nodal::string!("type", "nonsense")])).expect("context");
        ctx.set_attribute(
            "screen",
            &[nodal::i32_slice!("resolution", &[640, 480, 1]).array_len(2)],
        );
        drop(ctx);
        std::io::stderr().write_all(END_MARK).expect("write stderr");
        return;
    }
    let out = run_child(
        "default_handler_prints_level_and_message_to_stderr",
        "go",
        &[],
    );
    let text = String::from_utf8_lossy(between_marks(&out.stderr)).into_owned();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 2, "{text}");
    assert!(
        lines[0].starts_with("error: Begin: unknown context type \"nonsense\""),
        "{text}"
    );
    assert!(
        lines[1].starts_with("error: SetAttribute \"screen\": argument \"resolution\""),
        "{text}"
    );
}

#[test]
fn binary_formats_write_ascii_and_warn_once() {
    let dir = scratch("binary");
    for (file, format, warnings) in [
        ("a.nsi", "binarynsi", 1),
        ("b.nsi", "autonsi", 1),
        ("c.nsia", "autonsi", 0),
        ("d.nsi", "nsi", 0),
    ] {
        let path = dir.join(file);
        let ears = Ears::default();
        let ctx = stream_context(&path, &ears, &[nodal::string!("streamformat", format)]);
        for i in 0..3 {
            ctx.create(&format!("n{i}"), nodal::SET, None);
            ctx.render_control(Action::Synchronize, None);
        }
        drop(ctx);
        let heard = ears.take();
        assert_eq!(heard.len(), warnings, "{file} {format}: {heard:?}");
        for h in &heard {
            assert_eq!(h.level, log::Level::Warn);
            assert_eq!(h.code, nodal::nsi::Code::NOT_AVAILABLE.0);
            assert!(h.message.contains("writing"), "{h:?}");
            assert!(h.message.contains(file), "{h:?}");
        }
        assert_eq!(read_file(&path).len(), 6, "{file} is ASCII NSI");
    }
}

#[test]
fn gzip_streams() {
    let dir = scratch("gzip");
    for option in ["stream.compression", "streamcompression"] {
        let path = dir.join(format!("{option}.nsi.gz"));
        let ears = Ears::default();
        let ctx = stream_context(&path, &ears, &[nodal::string!(option, "gzip")]);
        ctx.create("m", nodal::MESH, None);
        ctx.set_attribute("m", &[nodal::i32_slice!("nvertices", &[3; 1000])]);
        drop(ctx);
        let bytes = std::fs::read(&path).expect("read the gzip stream");
        assert_eq!(&bytes[..2], &[0x1f, 0x8b], "{option}: gzip magic");
        assert!(bytes.len() < 1000, "{option}: compressed");
        let cmds = read_back(&bytes);
        assert_eq!(cmds.len(), 2);
        assert_eq!(cmds[1].args()[0].as_i32(), Some(&[3; 1000][..]));
        assert_eq!(ears.take(), vec![]);
    }
}

#[test]
fn bad_argument_is_reported_dropped_and_the_context_goes_on() {
    let dir = scratch("badarg");
    let path = dir.join("s.nsi");
    let ears = Ears::default();
    let ctx = stream_context(&path, &ears, &[]);
    let short_points = Arg::new("P", Type::Point, Values::F32(vec![0.0, 1.0].into()));
    ctx.set_attribute(
        "m",
        &[
            nodal::i32!("nvertices", 3),
            short_points,
            nodal::i32_slice!("resolution", &[1, 2, 3]).array_len(2),
        ],
    );
    ctx.set_attribute("m", &[nodal::f32!("width", 0.5)]);
    drop(ctx);

    let heard = ears.take();
    assert_eq!(heard.len(), 2, "{heard:?}");
    for (h, name) in heard.iter().zip(["\"P\"", "\"resolution\""]) {
        assert_eq!(h.level, log::Level::Error);
        assert_eq!(h.code, nodal::nsi::Code::INVALID_ARGUMENT.0);
        assert!(h.message.starts_with("SetAttribute \"m\": "), "{h:?}");
        assert!(h.message.contains(name), "{h:?}");
    }
    let cmds = read_file(&path);
    assert_same(
        &cmds,
        &[
            Command::SetAttribute {
                handle: "m".into(),
                args: vec![nodal::i32!("nvertices", 3)],
            },
            Command::SetAttribute {
                handle: "m".into(),
                args: vec![nodal::f32!("width", 0.5)],
            },
        ],
    );
}

#[test]
fn duplicate_argument_names_last_wins() {
    let dir = scratch("dup");
    let path = dir.join("s.nsi");
    let ears = Ears::default();
    let ctx = stream_context(
        &path,
        &ears,
        // A later Begin argument overrides an earlier one too.
        &[
            nodal::string!("streamformat", "binarynsi"),
            nodal::string!("streamformat", "nsi"),
        ],
    );
    ctx.set_attribute(
        "m",
        &[
            nodal::f32!("a", 1.0),
            nodal::i32!("b", 1),
            nodal::f32!("a", 2.0),
            nodal::string!("b", "two"),
        ],
    );
    drop(ctx);
    assert_eq!(
        ears.take(),
        vec![],
        "streamformat nsi won: no binary warning"
    );
    assert_same(
        &read_file(&path),
        &[Command::SetAttribute {
            handle: "m".into(),
            args: vec![nodal::f32!("a", 2.0), nodal::string!("b", "two")],
        }],
    );
}

#[test]
fn bad_begin_type_is_reported_and_a_render_context_made() {
    let ears = Ears::default();
    let ctx = Context::new(Some(&[
        nodal::string!("type", "apistreem"),
        nodal::callback!("errorhandler", ears.handler()),
    ]))
    .expect("a render context despite the typo");
    let heard = ears.take();
    assert_eq!(heard.len(), 1, "{heard:?}");
    assert_eq!(heard[0].level, log::Level::Error);
    assert_eq!(heard[0].code, nodal::nsi::Code::UNKNOWN_VALUE.0);
    assert!(heard[0].message.contains("\"apistreem\""), "{heard:?}");

    // It works as a render context: calls apply, and start says rendering is not there.
    ctx.create("m", nodal::MESH, None);
    ctx.set_attribute("m", &[nodal::i32!("nvertices", 3)]);
    ctx.set_attribute("m", &[nodal::i32_slice!("bad", &[1, 2, 3]).array_len(2)]);
    ctx.render_control(Action::Start, None);
    ctx.render_control(Action::Wait, None);
    let heard = ears.take();
    let codes: Vec<i32> = heard.iter().map(|h| h.code).collect();
    assert!(
        codes.contains(&nodal::nsi::Code::INVALID_ARGUMENT.0),
        "{heard:?}"
    );
    assert!(
        codes.contains(&nodal::nsi::Code::NOTHING_TO_RENDER.0),
        "{heard:?}"
    );
}

#[test]
fn apistream_that_cannot_be_opened_is_none_and_says_why() {
    let dir = scratch("nostream");
    let ears = Ears::default();
    let path = dir.join("no/such/dir/s.nsi");
    let ctx = Context::new(Some(&[
        nodal::string!("type", "apistream"),
        nodal::string!("streamfilename", path.to_string_lossy().into_owned()),
        nodal::callback!("errorhandler", ears.handler()),
    ]));
    assert!(ctx.is_none());
    let heard = ears.take();
    assert_eq!(heard.len(), 1, "{heard:?}");
    assert_eq!(heard[0].code, nodal::nsi::Code::IO.0);
    assert!(heard[0].message.contains("no/such/dir/s.nsi"), "{heard:?}");

    let ctx = Context::new(Some(&[
        nodal::string!("type", "apistream"),
        nodal::callback!("errorhandler", ears.handler()),
    ]));
    assert!(ctx.is_none());
    let heard = ears.take();
    assert_eq!(heard.len(), 1, "{heard:?}");
    assert_eq!(heard[0].code, nodal::nsi::Code::MISSING_ARGUMENT.0);
}

#[test]
fn four_threads_keep_their_own_order() {
    const CALLS: i32 = 500;
    let dir = scratch("threads");
    let path = dir.join("s.nsi");
    let ears = Ears::default();
    let ctx = stream_context(&path, &ears, &[]);
    let threads: Vec<_> = (0..4)
        .map(|t| {
            let ctx = ctx.clone();
            std::thread::spawn(move || {
                let handle = format!("t{t}");
                ctx.create(&handle, nodal::TRANSFORM, None);
                for i in 0..CALLS {
                    ctx.set_attribute(
                        &handle,
                        &[nodal::i32!("seq", i), nodal::f32!("t", t as f32)],
                    );
                }
            })
        })
        .collect();
    for t in threads {
        t.join().expect("a calling thread");
    }
    drop(ctx);

    let cmds = read_file(&path);
    assert_eq!(cmds.len(), 4 * (1 + CALLS as usize));
    for t in 0..4 {
        let handle = format!("t{t}");
        let mine: Vec<&Command> = cmds
            .iter()
            .filter(|c| match c {
                Command::Create { handle: h, .. } | Command::SetAttribute { handle: h, .. } => {
                    *h == handle.as_str()
                }
                _ => false,
            })
            .collect();
        assert_eq!(mine.len(), 1 + CALLS as usize);
        assert!(
            matches!(mine[0], Command::Create { .. }),
            "{handle} starts with Create"
        );
        let seq: Vec<i32> = mine[1..]
            .iter()
            .map(|c| c.args()[0].as_i32().expect("seq")[0])
            .collect();
        assert_eq!(seq, (0..CALLS).collect::<Vec<_>>(), "{handle} in order");
    }
}

#[test]
fn the_last_clone_ends_the_context() {
    let dir = scratch("lastclone");
    let path = dir.join("s.nsi.gz");
    let ears = Ears::default();
    let ctx = stream_context(
        &path,
        &ears,
        &[nodal::string!("stream.compression", "gzip")],
    );
    let clone = ctx.clone();
    ctx.create("first", nodal::SET, None);
    drop(ctx);
    clone.create("second", nodal::SET, None);
    drop(clone);
    // Every call is there, and the gzip trailer too (the reader reports a truncated one).
    let handles: Vec<String> = read_file(&path)
        .iter()
        .map(|c| match c {
            Command::Create { handle, .. } => handle.to_string(),
            other => panic!("unexpected {other:?}"),
        })
        .collect();
    assert_eq!(handles, ["first", "second"]);
}

#[test]
fn start_with_nothing_to_render_warns_once_and_reports_aborted() {
    let ears = Ears::default();
    let ctx = Context::new(Some(&[nodal::callback!("errorhandler", ears.handler())]))
        .expect("a render context");
    let statuses = Arc::new(Mutex::new(Vec::new()));
    let seen = statuses.clone();
    let status = StatusCallback::new(move |_ctx: &Context, status: RenderStatus| {
        seen.lock().unwrap_or_else(|e| e.into_inner()).push(status);
    });
    for _ in 0..2 {
        ctx.render_control(
            Action::Start,
            Some(&[
                nodal::i32!("interactive", true as _),
                nodal::callback!("callback", status.clone()),
            ]),
        );
        ctx.render_control(Action::Wait, None);
    }
    let heard = ears.take();
    assert_eq!(heard.len(), 1, "said once per context: {heard:?}");
    assert_eq!(heard[0].level, log::Level::Warn);
    assert_eq!(heard[0].code, nodal::nsi::Code::NOTHING_TO_RENDER.0);
    assert!(heard[0].message.contains("nothing to render"), "{heard:?}");
    assert_eq!(
        *statuses.lock().unwrap_or_else(|e| e.into_inner()),
        [RenderStatus::Aborted, RenderStatus::Aborted]
    );

    ctx.render_control(
        Action::Start,
        Some(&[nodal::string!("callback", "not a closure")]),
    );
    let heard = ears.take();
    assert_eq!(heard.len(), 1, "{heard:?}");
    assert!(heard[0].message.contains("\"callback\""), "{heard:?}");
}

#[test]
fn render_control_in_a_stream_keeps_the_action_and_drops_the_callback() {
    let dir = scratch("rcstream");
    let path = dir.join("s.nsi");
    let ears = Ears::default();
    let ctx = stream_context(&path, &ears, &[]);
    let status = StatusCallback::new(|_: &Context, _| {});
    ctx.render_control(
        Action::Start,
        Some(&[
            nodal::string!("action", "stop"),
            nodal::callback!("callback", status),
            nodal::i32!("frame", 7),
        ]),
    );
    drop(ctx);
    assert_eq!(
        ears.take(),
        vec![],
        "a stream does not render, so it does not warn"
    );
    assert_same(
        &read_file(&path),
        &[Command::RenderControl {
            args: vec![nodal::i32!("frame", 7), nodal::string!("action", "start")],
        }],
    );
}

#[cfg(target_os = "linux")]
#[test]
fn a_stream_write_error_is_reported_once_and_calls_go_on() {
    let ears = Ears::default();
    let ctx = stream_context(Path::new("/dev/full"), &ears, &[]);
    assert_eq!(format!("{ctx:?}"), "Context { type: \"apistream\" }");
    for i in 0..3 {
        ctx.create(&format!("n{i}"), nodal::SET, None);
        ctx.render_control(Action::Synchronize, None);
    }
    drop(ctx);
    let heard = ears.take();
    assert_eq!(heard.len(), 1, "{heard:?}");
    assert_eq!(heard[0].level, log::Level::Error);
    assert_eq!(heard[0].code, nodal::nsi::Code::IO.0);
    assert!(heard[0].message.contains("/dev/full"), "{heard:?}");
}

#[test]
fn start_renders_the_views_and_reports_completed() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("context-render");
    std::fs::create_dir_all(&dir).expect("scratch dir");
    let image = dir.join("quad.exr");
    let _ = std::fs::remove_file(&image);
    let ears = Ears::default();
    let ctx = Context::new(Some(&[nodal::callback!("errorhandler", ears.handler())]))
        .expect("a render context");
    let p = [
        [-1.0, -1.0, 0.0],
        [1.0, -1.0, 0.0],
        [1.0, 1.0, 0.0],
        [-1.0, 1.0, 0.0],
    ];
    quad_scene(&ctx, p, nodal::PERSPECTIVE_CAMERA, 3.0, [8, 8]);
    ctx.create("alpha", nodal::OUTPUT_LAYER, None);
    ctx.set_attribute(
        "alpha",
        &[
            nodal::string!("variablename", "alpha"),
            nodal::string!("variablesource", "builtin"),
            nodal::string!("layertype", "scalar"),
        ],
    );
    ctx.connect("alpha", None, "scr", "outputlayers", None);
    ctx.create("drv", nodal::OUTPUT_DRIVER, None);
    ctx.set_attribute(
        "drv",
        &[
            nodal::string!("drivername", "exr"),
            nodal::string!("imagefilename", image.to_string_lossy().as_ref()),
        ],
    );
    ctx.connect("drv", None, "alpha", "outputdrivers", None);
    let statuses = Arc::new(Mutex::new(Vec::new()));
    let seen = statuses.clone();
    let status = StatusCallback::new(move |_ctx: &Context, status: RenderStatus| {
        seen.lock().unwrap_or_else(|e| e.into_inner()).push(status);
    });
    ctx.render_control(Action::Start, Some(&[nodal::callback!("callback", status)]));
    ctx.render_control(Action::Wait, None);
    assert!(ears.take().is_empty());
    assert_eq!(
        *statuses.lock().unwrap_or_else(|e| e.into_inner()),
        [RenderStatus::Completed]
    );
    assert!(image.is_file(), "start wrote {}", image.display());
}
