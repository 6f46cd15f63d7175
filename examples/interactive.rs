//! An interactive render driven through the embedding API: build a scene, start an
//! interactive render, then move an object, change a material parameter and a light,
//! synchronizing after each edit, and save every converged frame.
//!
//! Run: `cargo run --release --example interactive` (writes interactive_*.exr and prints
//! the status of each frame). Shading is not there yet, so the `Ci` layer is black; the
//! built-in `N.world` and `z` layers show the edits.

use nodal::{Action, Context, RenderStatus, StatusCallback};
use std::sync::mpsc;

fn translate(x: f64, y: f64, z: f64) -> [f64; 16] {
    [
        1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, x, y, z, 1.0,
    ]
}

fn scene(ctx: &Context) {
    // A cube: 8 shared corners, 6 quads.
    ctx.create("cube", nodal::MESH, None);
    ctx.set_attribute(
        "cube",
        &[
            nodal::i32_slice!("nvertices", &[4; 6]),
            nodal::point_slice!(
                "P",
                &[
                    [-0.5, -0.5, -0.5],
                    [0.5, -0.5, -0.5],
                    [0.5, 0.5, -0.5],
                    [-0.5, 0.5, -0.5],
                    [-0.5, -0.5, 0.5],
                    [0.5, -0.5, 0.5],
                    [0.5, 0.5, 0.5],
                    [-0.5, 0.5, 0.5]
                ]
            ),
            nodal::i32_slice!(
                "P.indices",
                &[
                    0, 3, 2, 1, 4, 5, 6, 7, 0, 1, 5, 4, 3, 7, 6, 2, 0, 4, 7, 3, 1, 2, 6, 5
                ]
            ),
        ],
    );
    ctx.create("cube_xf", nodal::TRANSFORM, None);
    ctx.set_attribute(
        "cube_xf",
        &[nodal::matrix_f64!(
            "transformationmatrix",
            &translate(0.0, 0.5, 0.0)
        )],
    );
    ctx.connect("cube", None, "cube_xf", "objects", None);
    ctx.connect("cube_xf", None, nodal::ROOT, "objects", None);

    // A material and a light, as NSI has them: a shader on an attributes node, and an
    // emissive quad, above and in front of the cube so that the camera sees the lit side.
    ctx.create("matte", nodal::SHADER, None);
    ctx.set_attribute(
        "matte",
        &[
            nodal::string!("shaderfilename", "examples/shaders/matte.oso"),
            nodal::color!("Cd", &[0.7, 0.7, 0.7]),
        ],
    );
    ctx.create("cube_attr", nodal::ATTRIBUTES, None);
    ctx.connect("matte", None, "cube_attr", "surfaceshader", None);
    ctx.connect("cube_attr", None, "cube_xf", "geometryattributes", None);
    ctx.create("light", nodal::MESH, None);
    ctx.set_attribute(
        "light",
        &[
            nodal::i32!("nvertices", 4),
            nodal::point_slice!(
                "P",
                &[
                    [-0.5, 3.0, 1.0],
                    [0.5, 3.0, 1.0],
                    [0.5, 3.0, 2.0],
                    [-0.5, 3.0, 2.0]
                ]
            ),
        ],
    );
    ctx.create("emitter", nodal::SHADER, None);
    ctx.set_attribute(
        "emitter",
        &[
            nodal::string!("shaderfilename", "examples/shaders/emitter.oso"),
            nodal::f32!("power", 40.0),
        ],
    );
    ctx.create("light_attr", nodal::ATTRIBUTES, None);
    ctx.set_attribute("light_attr", &[nodal::i32!("visibility.camera", 0)]);
    ctx.connect("emitter", None, "light_attr", "surfaceshader", None);
    ctx.connect("light_attr", None, "light", "geometryattributes", None);
    ctx.connect("light", None, nodal::ROOT, "objects", None);

    // A floor under it all, in the default material (no surface shader: a diffuse 0.8).
    ctx.create("floor", nodal::MESH, None);
    ctx.set_attribute(
        "floor",
        &[
            nodal::i32!("nvertices", 4),
            nodal::point_slice!(
                "P",
                &[
                    [-4.0, 0.0, -4.0],
                    [-4.0, 0.0, 4.0],
                    [4.0, 0.0, 4.0],
                    [4.0, 0.0, -4.0]
                ]
            ),
        ],
    );
    ctx.connect("floor", None, nodal::ROOT, "objects", None);

    // Camera, screen, layers and one EXR driver.
    ctx.create("cam_xf", nodal::TRANSFORM, None);
    ctx.set_attribute(
        "cam_xf",
        &[nodal::matrix_f64!(
            "transformationmatrix",
            &translate(0.0, 0.8, 4.0)
        )],
    );
    ctx.connect("cam_xf", None, nodal::ROOT, "objects", None);
    ctx.create("cam", nodal::PERSPECTIVE_CAMERA, None);
    ctx.set_attribute("cam", &[nodal::f32!("fov", 40.0)]);
    ctx.connect("cam", None, "cam_xf", "objects", None);
    ctx.create("scr", nodal::SCREEN, None);
    ctx.set_attribute(
        "scr",
        &[
            nodal::i32_slice!("resolution", &[320, 240]).array_len(2),
            nodal::i32!("oversampling", 4),
        ],
    );
    ctx.connect("scr", None, "cam", "screens", None);
    ctx.create("drv", nodal::OUTPUT_DRIVER, None);
    ctx.set_attribute("drv", &[nodal::string!("drivername", "exr")]);
    for (layer, var, source, ty) in [
        ("beauty", "Ci", "shader", "color"),
        ("normals", "N.world", "builtin", "vector"),
        ("depth", "z", "builtin", "scalar"),
    ] {
        ctx.create(layer, nodal::OUTPUT_LAYER, None);
        ctx.set_attribute(
            layer,
            &[
                nodal::string!("variablename", var),
                nodal::string!("variablesource", source),
                nodal::string!("layertype", ty),
                nodal::string!("scalarformat", "half"),
            ],
        );
        ctx.connect(layer, None, "scr", "outputlayers", None);
        ctx.connect("drv", None, layer, "outputdrivers", None);
    }
}

/// Names the file the next frame is saved to.
fn save_as(ctx: &Context, n: usize) -> String {
    let name = format!("interactive_{n}.exr");
    ctx.set_attribute("drv", &[nodal::string!("imagefilename", name.as_str())]);
    name
}

fn main() {
    let ctx = Context::new(None).expect("a render context");
    scene(&ctx);
    let (tx, rx) = mpsc::channel();
    let status = StatusCallback::new(move |_: &Context, s: RenderStatus| {
        let _ = tx.send(s);
    });
    let mut file = save_as(&ctx, 0);
    ctx.render_control(
        Action::Start,
        Some(&[
            nodal::i32!("interactive", 1),
            nodal::callback!("callback", status),
        ]),
    );

    type Edit<'a> = (&'a str, &'a dyn Fn(&Context));
    let edits: [Edit; 3] = [
        ("move the cube", &|c| {
            c.set_attribute(
                "cube_xf",
                &[nodal::matrix_f64!(
                    "transformationmatrix",
                    &translate(0.8, 0.5, -0.5)
                )],
            )
        }),
        ("change the material", &|c| {
            c.set_attribute("matte", &[nodal::color!("Cd", &[0.1, 0.3, 0.8])])
        }),
        ("change the light", &|c| {
            c.set_attribute("emitter", &[nodal::f32!("power", 80.0)])
        }),
    ];
    for (i, (what, edit)) in edits.iter().enumerate() {
        // Wait until the current frame has converged, then edit and synchronize.
        let s = rx.recv().expect("a status");
        println!("{file}: {s:?}");
        edit(&ctx);
        file = save_as(&ctx, i + 1);
        println!("{what}; synchronize");
        ctx.render_control(Action::Synchronize, None);
        println!("  {:?}", rx.recv().expect("a status"));
    }
    let s = rx.recv().expect("a status");
    println!("{file}: {s:?}");
    ctx.render_control(Action::Stop, None);
}
