//! `edit`: the interactive-edit benchmark. Latency from an edit to the first finished
//! frame (256×256, 1 sample per pixel) against the same scene built and rendered from
//! scratch, in the same run, at 1k and 10k instances of 100 meshes (1M triangles).
//!
//! Run: `cargo bench --bench edit`. Prints a table of best-of-N times, the ratio to the
//! from-scratch frame, and the BVH work each edit did (BLAS built / refitted, TLAS update).

mod common;

use common::{Quiet, connect, create, set, translate};
use criterion::{Criterion, criterion_group};
use nodal_engine::Engine;
use nodal_nsi::{Arg, Command, CommandSink, Type};
use nodal_render::frame::{FrameReport, Renderer};
use std::sync::Arc;
use std::time::{Duration, Instant};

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

struct Session {
    engine: Engine,
    renderer: Renderer,
}

impl Session {
    fn frame(&mut self, cmds: &[Command]) -> FrameReport {
        for c in cmds {
            self.engine.command(c.clone(), None);
        }
        self.engine.synchronize();
        let snap = self.engine.snapshot();
        self.renderer.render(&snap, &Quiet, None)
    }

    fn scratch(cmds: &[Command]) -> (Session, FrameReport) {
        let mut s = Session {
            engine: Engine::new(Arc::new(Quiet)),
            renderer: Renderer::new(),
        };
        let r = s.frame(cmds);
        (s, r)
    }
}

/// (name, edit, its undo).
fn edits() -> Vec<(&'static str, Vec<Command>, Vec<Command>)> {
    let light = vec![
        create("light", "mesh"),
        set("light", grid(0, 3.0)),
        create("light_attr", "attributes"),
        create("emitter", "shader"),
        connect("emitter", "light_attr", "surfaceshader"),
        connect("light_attr", "light", "geometryattributes"),
        connect("light", ".root", "objects"),
    ];
    vec![
        (
            "move one instance",
            vec![set("inst7", vec![translate(0.3, 0.2, 0.5)])],
            vec![set("inst7", vec![translate(0.0, 0.0, 0.0)])],
        ),
        (
            "change one shader parameter",
            vec![set("shader3", vec![Arg::float("roughness", &[0.9])])],
            vec![set("shader3", vec![Arg::float("roughness", &[0.5])])],
        ),
        (
            "edit one mesh's points",
            vec![set("mesh5", vec![grid(5, 0.1).remove(0)])],
            vec![set("mesh5", vec![grid(5, 0.0).remove(0)])],
        ),
        (
            "add and remove a light",
            light,
            vec![Command::Delete {
                handle: "light".into(),
                args: vec![Arg::integer("recursive", &[1])],
            }],
        ),
    ]
}

fn best_of(n: usize, mut f: impl FnMut() -> Duration) -> Duration {
    (0..n).map(|_| f()).min().unwrap_or_default()
}

fn summary() {
    println!("\nedit summary (edit → first finished 256×256 frame, best of N, one run):");
    println!(
        "{:>6} {:<30} {:>10} {:>10} {:>8}  BVH work of the edit",
        "inst", "edit", "edit", "scratch", "ratio"
    );
    for instances in [1_000, 10_000] {
        let cmds = scene(instances);
        let scratch = best_of(3, || {
            let t = Instant::now();
            let s = Session::scratch(&cmds);
            let d = t.elapsed();
            drop(s);
            d
        });
        let (mut s, _) = Session::scratch(&cmds);
        for (name, fwd, back) in edits() {
            let mut work = FrameReport::default();
            let d = best_of(5, || {
                let t = Instant::now();
                work = s.frame(&fwd);
                let d = t.elapsed();
                s.frame(&back);
                d
            });
            println!(
                "{instances:>6} {name:<30} {:>8.2}ms {:>8.1}ms {:>7.0}×  BLAS built {}, refit {}, TLAS {:?}",
                d.as_secs_f64() * 1e3,
                scratch.as_secs_f64() * 1e3,
                scratch.as_secs_f64() / d.as_secs_f64().max(1e-9),
                work.blas_built,
                work.blas_refit,
                work.tlas
            );
        }
    }
}

fn benches(c: &mut Criterion) {
    for instances in [1_000, 10_000] {
        let cmds = scene(instances);
        let mut g = c.benchmark_group(format!("edit/{instances}"));
        g.sample_size(10);
        g.bench_function("from scratch", |b| b.iter(|| Session::scratch(&cmds)));
        let (mut s, _) = Session::scratch(&cmds);
        for (name, fwd, back) in edits() {
            g.bench_function(name, |b| {
                b.iter(|| {
                    s.frame(&fwd);
                    s.frame(&back);
                })
            });
        }
        g.finish();
    }
}

criterion_group!(group, benches);

fn main() {
    group();
    Criterion::default().configure_from_args().final_summary();
    summary();
}
