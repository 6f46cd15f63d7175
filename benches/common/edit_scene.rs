//! The scene of the `edit` bench (and of `examples/edit_profile.rs`, its profiling driver):
//! 100 bumpy mesh grids placed as many times as asked, a camera, a 256×256 `z` layer into
//! a null driver.

use crate::common::{connect, create, set, translate};
use nodal_nsi::{Arg, Command, Type};

pub const MESHES: usize = 100;
/// Quads per side of each mesh grid: 2 × 71² ≈ 10k triangles per mesh.
pub const GRID: usize = 71;

/// A bumpy grid in the unit square, seeded by `m`.
pub fn grid(m: usize, lift: f32) -> Vec<Arg> {
    let n = GRID + 1;
    let mut p = Vec::with_capacity(n * n);
    for j in 0..n {
        for i in 0..n {
            let (x, y) = (i as f32 / GRID as f32, j as f32 / GRID as f32);
            p.push([
                x - 0.5,
                y - 0.5,
                0.05 * ((x * 9.0 + m as f32).sin() * (y * 7.0).cos()) + lift,
            ]);
        }
    }
    let mut idx = Vec::with_capacity(GRID * GRID * 4);
    for j in 0..GRID {
        for i in 0..GRID {
            let a = (j * n + i) as i32;
            idx.extend_from_slice(&[a, a + 1, a + 1 + n as i32, a + n as i32]);
        }
    }
    vec![
        Arg::triples("P", Type::Point, &p),
        Arg::integer("nvertices", &vec![4; GRID * GRID]),
        Arg::integer("P.indices", &idx),
    ]
}

pub fn scene(instances: usize) -> Vec<Command> {
    let mut c = Vec::new();
    for m in 0..MESHES {
        let mesh = format!("mesh{m}");
        c.push(create(&mesh, "mesh"));
        c.push(set(&mesh, grid(m, 0.0)));
        let (a, s) = (format!("attr{m}"), format!("shader{m}"));
        c.push(create(&a, "attributes"));
        c.push(create(&s, "shader"));
        c.push(set(&s, vec![Arg::float("roughness", &[0.5])]));
        c.push(connect(&s, &a, "surfaceshader"));
        c.push(connect(&a, &mesh, "geometryattributes"));
    }
    let side = (instances as f64).sqrt().ceil() as usize;
    for k in 0..instances {
        let t = format!("inst{k}");
        c.push(create(&t, "transform"));
        let (x, y) = (
            (k % side) as f64 - side as f64 / 2.0,
            (k / side) as f64 - side as f64 / 2.0,
        );
        c.push(set(&t, vec![translate(x * 1.1, y * 1.1, 0.0)]));
        c.push(connect(&format!("mesh{}", k % MESHES), &t, "objects"));
        c.push(connect(&t, ".root", "objects"));
    }
    c.push(create("cam_xf", "transform"));
    c.push(set("cam_xf", vec![translate(0.0, 0.0, side as f64 * 1.5)]));
    c.push(connect("cam_xf", ".root", "objects"));
    c.push(create("cam", "perspectivecamera"));
    c.push(set("cam", vec![Arg::float("fov", &[50.0])]));
    c.push(connect("cam", "cam_xf", "objects"));
    c.push(create("scr", "screen"));
    c.push(set(
        "scr",
        vec![
            Arg::integer("resolution", &[256, 256]).array_len(2),
            Arg::integer("oversampling", &[1]),
        ],
    ));
    c.push(connect("scr", "cam", "screens"));
    c.push(create("z", "outputlayer"));
    c.push(set(
        "z",
        vec![
            Arg::string("variablename", &["z"]),
            Arg::string("variablesource", &["builtin"]),
            Arg::string("layertype", &["scalar"]),
            Arg::string("filter", &["box"]),
        ],
    ));
    c.push(connect("z", "scr", "outputlayers"));
    c.push(create("drv", "outputdriver"));
    c.push(set("drv", vec![Arg::string("drivername", &["null"])]));
    c.push(connect("drv", "z", "outputdrivers"));
    c
}
