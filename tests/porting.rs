//! Code written for the `nsi` crate 0.10, ported by one line: `use nodal as nsi;`.
//!
//! The scene code below is the `nsi` crate's README example and its `live_edit` and
//! `reference` tests, its `ErrorCallback` and `StatusCallback` doc examples, plus the
//! shapes user code gives its own helpers (`&nsi::Context`, `nsi::Context<'a>` in a
//! struct, `Option<&nsi::ArgSlice>`). Only what a renderer could not do (3Delight's
//! display driver, a real render) changes: the checks read the apistream back.

use nodal as nsi;

mod context_support;

use context_support::{read_file, scratch};
use nodal::nsi::Command;
use std::num::NonZeroUsize;
use std::sync::{Arc, Mutex};

/// A helper with the signature nsi-crate code gives its own functions.
fn add_dodecahedron(ctx: &nsi::Context, handle: &str, args: Option<&nsi::ArgSlice>) {
    // 12 regular pentagon faces.
    let face_index: [i32; 60] = [
        0, 16, 2, 10, 8, 0, 8, 4, 14, 12, 16, 17, 1, 12, 0, 1, 9, 11, 3, 17, 1, 12, 14, 5, 9, 2,
        13, 15, 6, 10, 13, 3, 17, 16, 2, 3, 11, 7, 15, 13, 4, 8, 10, 6, 18, 14, 5, 19, 18, 4, 5,
        19, 7, 11, 9, 15, 7, 19, 18, 6,
    ];

    // Golden ratio.
    let phi: f32 = 0.5 * (1.0 + 5_f32.sqrt());

    // Golden ratio conjugate.
    let phi_c: f32 = phi - 1.0;

    // 20 control points, each a Point3F32 ([f32; 3]).
    let positions: [nsi::Point3F32; 20] = [
        [1., 1., 1.],
        [1., 1., -1.],
        [1., -1., 1.],
        [1., -1., -1.],
        [-1., 1., 1.],
        [-1., 1., -1.],
        [-1., -1., 1.],
        [-1., -1., -1.],
        [0., phi_c, phi],
        [0., phi_c, -phi],
        [0., -phi_c, phi],
        [0., -phi_c, -phi],
        [phi_c, phi, 0.],
        [phi_c, -phi, 0.],
        [-phi_c, phi, 0.],
        [-phi_c, -phi, 0.],
        [phi, 0., phi_c],
        [phi, 0., -phi_c],
        [-phi, 0., phi_c],
        [-phi, 0., -phi_c],
    ];

    ctx.create(handle, nsi::MESH, args);
    ctx.connect(handle, None, nsi::ROOT, "objects", None);
    ctx.set_attribute(
        handle,
        &[
            nsi::point_slice!(nsi::POSITION, &positions),
            nsi::i32_slice!("P.indices", &face_index),
            // 5 vertices per each face.
            nsi::i32_slice!("nvertices", &[5; 12]),
            // Render this as a subdivison surface.
            nsi::string!("subdivision.scheme", "catmull-clark"),
            nsi::i32_slice!(
                "subdivision.creasevertices",
                &[
                    0, 8, 0, 12, 0, 16, 1, 9, 1, 12, 1, 17, 2, 10, 2, 13, 2, 16, 3, 11, 3, 13, 3,
                    17, 4, 8, 4, 14, 4, 18, 5, 9, 5, 14, 5, 19, 6, 10, 6, 15, 6, 18, 7, 11, 7, 15,
                    7, 19, 8, 10, 9, 11, 12, 14, 13, 15, 16, 17, 18, 19,
                ]
            ),
            nsi::f32_slice!("subdivision.creasesharpness", &[4.2; 30]),
        ],
    );
}

/// The `live_edit` scene of the nsi crate's tests.
fn live_edit_scene(c: &nsi::Context) {
    // Setup a camera transform.
    c.create("cam1_trs", nsi::TRANSFORM, None);
    c.connect("cam1_trs", None, nsi::ROOT, "objects", None);

    c.set_attribute(
        "cam1_trs",
        &[nsi::matrix_f64!(
            "transformationmatrix",
            &[
                1., 0., 0., 0., 0., 1., 0., 0., 0., 0., 1., 0., 0., 0., 5., 1.,
            ]
        )],
    );

    // Setup a camera.
    c.create("cam1", nsi::PERSPECTIVE_CAMERA, None);

    c.set_attribute("cam1", &[nsi::f32!("fov", 35.)]);
    c.connect("cam1", None, "cam1_trs", "objects", None);

    // Setup a screen.
    c.create("s1", nsi::SCREEN, None);
    c.connect("s1", None, "cam1", "screens", None);
    c.set_attribute(
        "s1",
        &[
            nsi::i32_slice!("resolution", &[1280, 720])
                .array_len(const { NonZeroUsize::new(2).unwrap() }),
            nsi::i32!("oversampling", 16),
        ],
    );

    // Setup an output layer.
    c.create("beauty", nsi::OUTPUT_LAYER, None);
    c.set_attribute(
        "beauty",
        &[
            nsi::string!("variablename", "Ci"),
            nsi::i32!("withalpha", 1),
            nsi::string!("scalarformat", "half"),
            nsi::color!("some_color", &[0.1f32, 0.2, 0.3]),
        ],
    );
    c.connect("beauty", None, "s1", "outputlayers", None);

    // Setup an output driver.
    c.create("driver1", nsi::OUTPUT_DRIVER, None);
    c.connect("driver1", None, "beauty", "outputdrivers", None);
    c.set_attribute("driver1", &[nsi::string!("drivername", "idisplay")]);

    // Add a plane.
    c.create("mesh1", nsi::MESH, None);
    c.connect("mesh1", None, nsi::ROOT, "objects", None);
    c.set_attribute(
        "mesh1",
        &[
            nsi::i32!("nvertices", 4),
            nsi::point_slice!(
                "P",
                &[
                    [-1.0f32, -0.8, -1.],
                    [-1., -0.8, 1.],
                    [1., -0.8, 1.],
                    [1., -0.8, -1.0]
                ]
            ),
        ],
    );

    c.create("plane_attribs", nsi::ATTRIBUTES, None);
    c.connect("plane_attribs", None, "mesh1", "geometryattributes", None);

    // Add a basic shader for the plane.
    c.create("shader1", nsi::SHADER, None);
    c.set_attribute(
        "shader1",
        &[nsi::string!("shaderfilename", "${DELIGHT}/osl/matteObject")],
    );
    c.connect("shader1", None, "plane_attribs", "surfaceshader", None);

    // Add a triangular light, with shader.
    c.create("light1_trs", nsi::TRANSFORM, None);
    c.connect("light1_trs", None, nsi::ROOT, "objects", None);

    c.set_attribute(
        "light1_trs",
        &[nsi::matrix_f64!(
            "transformationmatrix",
            &[
                0.1f64, 0., 0., 0., 0., 0.1, 0., 0., 0., 0., 0.1, 0., 0., 4., 0., 1.,
            ]
        )],
    );

    c.create("light1", nsi::MESH, None);
    // This one is connected to the transform instead of the mesh
    // itself. Because we can.
    c.connect("light1", None, "light1_trs", "objects", None);
    c.set_attribute(
        "light1",
        &[
            nsi::i32!("nvertices", 3),
            nsi::point_slice!("P", &[[-1., 0., 0.], [0., 0., 1.], [1., 0., 0.]]),
        ],
    );

    c.create("light1_shader", nsi::SHADER, None);
    c.set_attribute(
        "light1_shader",
        &[
            nsi::string!("shaderfilename", "areaLight"),
            nsi::f32!("intensity", 8.0),
        ],
    );

    c.create("light1_attribs", nsi::ATTRIBUTES, None);
    c.connect(
        "light1_attribs",
        None,
        "light1_trs",
        "geometryattributes",
        None,
    );
    c.connect(
        "light1_shader",
        None,
        "light1_attribs",
        "surfaceshader",
        None,
    );

    c.render_control(nsi::Action::Start, None);
    c.render_control(nsi::Action::Wait, None);
}

/// User code keeps contexts in its own types.
struct Exporter<'a> {
    ctx: nsi::Context<'a>,
}

fn error_handler(seen: Arc<Mutex<Vec<String>>>) -> nsi::ErrorCallback {
    use log::Level;
    nsi::ErrorCallback::new(move |level: Level, message_id: i32, message: &str| {
        let line = match level {
            Level::Error => format!("error [{message_id}] {message}"),
            Level::Warn => format!("warn [{message_id}] {message}"),
            Level::Info => format!("info [{message_id}] {message}"),
            Level::Debug => format!("debug [{message_id}] {message}"),
            Level::Trace => format!("trace [{message_id}] {message}"),
        };
        seen.lock().unwrap_or_else(|e| e.into_inner()).push(line);
    })
}

#[test]
fn nsi_crate_scenes_port_unchanged() {
    let dir = scratch("porting");
    let path = dir.join("ported.nsi");
    let seen = Arc::new(Mutex::new(Vec::new()));
    let exporter = Exporter {
        ctx: nsi::Context::new(Some(&[
            nsi::string!(nsi::STREAM_FILENAME, path.to_string_lossy().into_owned()),
            nsi::string!("type", "apistream"),
            nsi::callback!("errorhandler", error_handler(seen.clone())),
        ]))
        .expect("Could not create NSI context."),
    };
    add_dodecahedron(&exporter.ctx, "dodecahedron", None);
    live_edit_scene(&exporter.ctx);
    drop(exporter);
    assert_eq!(
        *seen.lock().unwrap_or_else(|e| e.into_inner()),
        Vec::<String>::new()
    );

    let cmds = read_file(&path);
    let set = |handle: &str| -> Vec<&nodal::Arg> {
        cmds.iter()
            .filter_map(|c| match c {
                Command::SetAttribute { handle: h, args } if *h == handle => Some(args),
                _ => None,
            })
            .flatten()
            .collect()
    };
    let p = set("dodecahedron")[0];
    assert_eq!((p.name().to_str(), p.count()), (Some("P"), 20));
    let creases = set("dodecahedron")[4];
    assert_eq!(creases.as_i32().map(<[i32]>::len), Some(60));
    let res = set("s1")[0];
    assert_eq!((res.count(), res.array_length()), (1, 2));
    assert_eq!(res.as_i32(), Some(&[1280, 720][..]));
    assert_eq!(set("cam1_trs")[0].as_f64().map(|m| m[14]), Some(5.0));
    assert_eq!(
        set("shader1")[0].as_strings().map(|s| s[0].to_string()),
        Some("${DELIGHT}/osl/matteObject".to_string())
    );
    let actions: Vec<String> = cmds
        .iter()
        .filter_map(|c| match c {
            Command::RenderControl { args } => Some(args[0].as_strings()?[0].to_string()),
            _ => None,
        })
        .collect();
    assert_eq!(actions, ["start", "wait"]);
    let creates = cmds
        .iter()
        .filter(|c| matches!(c, Command::Create { .. }))
        .count();
    assert_eq!(creates, 13);
}

#[test]
fn nsi_crate_callbacks_and_references_port_unchanged() {
    // The nsi crate's `reference` test: the payload outlives the context.
    let foo = Box::new(42u64);
    let seen = Arc::new(Mutex::new(Vec::new()));
    let ctx = nsi::Context::new(Some(&[nsi::callback!(
        "errorhandler",
        error_handler(seen.clone())
    )]))
    .expect("Could not create NSI context.");

    ctx.create("driver1", nsi::OUTPUT_DRIVER, None);
    ctx.connect("driver1", None, "beauty", "outputdrivers", None);
    ctx.set_attribute(
        "driver1",
        &[
            nsi::string!("drivername", "idisplay"),
            // Pass a pointer to foo to NSI
            nsi::reference!("_foo", &foo),
        ],
    );

    // The render_control doc example.
    let statuses = Arc::new(Mutex::new(Vec::new()));
    let status_log = statuses.clone();
    let status_callback =
        nsi::StatusCallback::new(move |_ctx: &nsi::Context, status: nsi::RenderStatus| {
            status_log
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .push(status);
        });

    // The renderer will abort because we didn't define an output driver.
    // So our status_callback() above will receive RenderStatus::Aborted.
    ctx.render_control(
        nsi::Action::Start,
        Some(&[
            nsi::i32!("interactive", true as _),
            nsi::callback!("callback", status_callback),
        ]),
    );

    // Block until the renderer is really done.
    ctx.render_control(nsi::Action::Wait, None);
    drop(ctx);

    assert_eq!(*foo, 42);
    assert_eq!(
        *statuses.lock().unwrap_or_else(|e| e.into_inner()),
        [nsi::RenderStatus::Aborted]
    );
    // The scene connects to a "beauty" layer it never made: the engine says so at start.
    let seen = seen.lock().unwrap_or_else(|e| e.into_inner());
    assert_eq!(seen.len(), 2, "{seen:?}");
    assert!(
        seen[0].starts_with("error [") && seen[0].contains("\"beauty\""),
        "{seen:?}"
    );
    assert!(
        seen[1].starts_with("warn [5001] the scene has no camera")
            && seen[1].contains("nothing to render"),
        "{seen:?}"
    );
}
