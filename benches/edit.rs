//! `edit`: the interactive-edit benchmark. Latency from an edit to the first finished
//! frame (256×256, 1 sample per pixel) against the same scene built and rendered from
//! scratch, in the same run, at 1k and 10k instances of 100 meshes (1M triangles).
//!
//! Run: `cargo bench --bench edit`. Prints a table of best-of-N times, the ratio to the
//! from-scratch frame, and the BVH work each edit did (BLAS built / refitted, TLAS update).

mod common;
#[path = "common/edit_scene.rs"]
mod edit_scene;

use edit_scene::{grid, scene};

use common::{Quiet, connect, create, set, translate};
use criterion::{Criterion, criterion_group};
use nodal_engine::Engine;
use nodal_nsi::{Arg, Command, CommandSink};
use nodal_render::frame::{FrameReport, Renderer};
use std::sync::Arc;
use std::time::{Duration, Instant};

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
