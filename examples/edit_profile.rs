//! A profiling driver for the `edit` bench's "move one instance" case (the bench is the
//! measure): builds its scene at `N` instances (first argument, default 10000), then moves
//! one instance and back `R` times (second argument, default 20), printing each frame's
//! time. `cargo build --release --example edit_profile`, then `perf record -g` it.

#[path = "../benches/common/mod.rs"]
mod common;
#[path = "../benches/common/edit_scene.rs"]
mod edit_scene;

use edit_scene::scene;

use common::{Quiet, set, translate};
use nodal_engine::Engine;
use nodal_nsi::{Command, CommandSink};
use nodal_render::frame::Renderer;
use std::sync::Arc;
use std::time::Instant;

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
