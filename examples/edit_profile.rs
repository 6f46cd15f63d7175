//! A profiling driver for the `edit` bench's "move one instance" case (the bench is the
//! measure): builds its scene at `N` instances (first argument, default 10000), then moves
//! one instance and back `R` times (second argument, default 20), printing each frame's
//! time. `cargo build --release --example edit_profile`, then `perf record -g` it.

#[path = "../benches/common/mod.rs"]
mod common;

use common::{Quiet, connect, create, set, translate};
use nodal_engine::Engine;
use nodal_nsi::{Arg, Command, CommandSink, Type};
use nodal_render::frame::Renderer;
use std::sync::Arc;
use std::time::Instant;

const MESHES: usize = 100;
/// Quads per side of each mesh grid: 2 × 71² ≈ 10k triangles per mesh.
const GRID: usize = 71;

/// A bumpy grid in the unit square, seeded by `m`.
fn grid(m: usize, lift: f32) -> Vec<Arg> {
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

fn scene(instances: usize) -> Vec<Command> {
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

fn main() {
    let mut args = std::env::args()
        .skip(1)
        .map(|a| a.parse::<usize>().unwrap_or(0));
    let n = args.next().filter(|&n| n > 0).unwrap_or(10_000);
    let reps = args.next().filter(|&n| n > 0).unwrap_or(20);
    let mut engine = Engine::new(Arc::new(Quiet));
    let mut renderer = Renderer::new();
    let mut frame = |cmds: &[Command]| {
        for c in cmds {
            engine.command(c.clone(), None);
        }
        let t = Instant::now();
        engine.synchronize();
        let snap = engine.snapshot();
        let synced = t.elapsed();
        renderer.render(&snap, &Quiet, None);
        (synced, t.elapsed())
    };
    let t = Instant::now();
    frame(&scene(n));
    println!(
        "{n} instances: from scratch {:.1} ms",
        t.elapsed().as_secs_f64() * 1e3
    );
    let fwd = vec![set("inst7", vec![translate(0.3, 0.2, 0.5)])];
    let back = vec![set("inst7", vec![translate(0.0, 0.0, 0.0)])];
    let mut best = f64::INFINITY;
    let mut best_sync = f64::INFINITY;
    for _ in 0..reps {
        let (s, d) = frame(&fwd);
        best = best.min(d.as_secs_f64());
        best_sync = best_sync.min(s.as_secs_f64());
        frame(&back);
    }
    println!(
        "move one instance: best {:.2} ms (synchronize + snapshot {:.2} ms)",
        best * 1e3,
        best_sync * 1e3
    );
}
