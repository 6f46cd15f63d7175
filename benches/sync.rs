//! `sync`: the cost of synchronizing edits against resolving the same scene from scratch.
//!
//! The scene is NSI-style instancing: `groups` transforms under `.root`, each with an
//! attributes node; under each group `placements` transforms; every placement holds the
//! same `cluster` transform, which holds 100 leaf transforms with one of 100 meshes each
//! (each leaf with its own attributes node every 10th). Instances = placements × 100.
//!
//! Run: `cargo bench --bench sync`. Besides criterion's figures it prints one table of
//! best-of-N times and ratios, measured in the same run, and the memory per instance.

mod common;

use common::{Quiet, connect, create, set, translate};
use criterion::{Criterion, criterion_group};
use nodal_engine::Engine;
use nodal_nsi::{Arg, Command, CommandSink};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::Arc;
use std::sync::atomic::{AtomicIsize, Ordering};
use std::time::{Duration, Instant};

/// Counts live heap bytes, to report memory per instance.
struct Counting;
static LIVE: AtomicIsize = AtomicIsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        LIVE.fetch_add(l.size() as isize, Ordering::Relaxed);
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        LIVE.fetch_sub(l.size() as isize, Ordering::Relaxed);
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        LIVE.fetch_add(n as isize - l.size() as isize, Ordering::Relaxed);
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

const MESHES: usize = 100;
const GROUPS: usize = 10;

/// The scene with `instances` render instances (a multiple of 100 × GROUPS).
fn scene(instances: usize) -> Vec<Command> {
    let placements = instances / MESHES / GROUPS;
    let mut c = Vec::new();
    c.push(create("cluster", "transform"));
    for m in 0..MESHES {
        let (mesh, leaf) = (format!("mesh{m}"), format!("leaf{m}"));
        c.push(create(&mesh, "mesh"));
        let p: Vec<[f32; 3]> = (0..4)
            .map(|k| [k as f32, (k * k) as f32, m as f32])
            .collect();
        c.push(set(
            &mesh,
            vec![
                Arg::triples("P", nodal_nsi::Type::Point, &p),
                Arg::integer("nvertices", &[4]),
            ],
        ));
        c.push(create(&leaf, "transform"));
        c.push(set(&leaf, vec![translate(m as f64, 0., 0.)]));
        c.push(connect(&mesh, &leaf, "objects"));
        c.push(connect(&leaf, "cluster", "objects"));
        if m % 10 == 0 {
            let a = format!("leafattr{m}");
            c.push(create(&a, "attributes"));
            c.push(set(&a, vec![Arg::integer("visibility.shadow", &[0])]));
            c.push(connect(&a, &leaf, "geometryattributes"));
        }
    }
    for g in 0..GROUPS {
        let (group, ga) = (format!("group{g}"), format!("groupattr{g}"));
        c.push(create(&group, "transform"));
        c.push(set(&group, vec![translate(0., g as f64 * 100., 0.)]));
        c.push(connect(&group, ".root", "objects"));
        c.push(create(&ga, "attributes"));
        c.push(set(
            &ga,
            vec![Arg::triples(
                "Cs",
                nodal_nsi::Type::Color,
                &[[g as f32, 0.5, 0.5]],
            )],
        ));
        c.push(connect(&ga, &group, "geometryattributes"));
        for p in 0..placements {
            let pl = format!("place{g}_{p}");
            c.push(create(&pl, "transform"));
            c.push(set(&pl, vec![translate(0., 0., p as f64 * 3.)]));
            c.push(connect("cluster", &pl, "objects"));
            c.push(connect(&pl, &group, "objects"));
        }
    }
    c
}

fn build(cmds: &[Command]) -> Engine {
    let mut e = Engine::new(Arc::new(Quiet));
    for c in cmds {
        e.command(c.clone(), None);
    }
    e.synchronize();
    e
}

fn edit(e: &mut Engine, cmds: &[Command]) {
    for c in cmds {
        e.command(c.clone(), None);
    }
    e.synchronize();
}

/// The edits measured, each given as (name, forward edit, the edit that undoes it).
fn edits(instances: usize) -> Vec<(&'static str, Vec<Command>, Vec<Command>)> {
    let placements = instances / MESHES / GROUPS;
    let one_percent = (placements * GROUPS / 100).max(1);
    let victims: Vec<String> = (0..one_percent)
        .map(|k| format!("place{}_{}", k % GROUPS, k / GROUPS))
        .collect();
    let detach: Vec<Command> = victims
        .iter()
        .map(|p| Command::Disconnect {
            from: p.as_str().into(),
            from_attr: "".into(),
            to: format!("group{}", p[5..].split('_').next().unwrap_or("0")).into(),
            to_attr: "objects".into(),
        })
        .collect();
    let attach: Vec<Command> = victims
        .iter()
        .map(|p| {
            connect(
                p,
                &format!("group{}", p[5..].split('_').next().unwrap_or("0")),
                "objects",
            )
        })
        .collect();
    vec![
        (
            "move one placement (100 instances)",
            vec![set("place3_1", vec![translate(1., 2., 3.)])],
            vec![set("place3_1", vec![translate(0., 0., 3.)])],
        ),
        (
            "attributes edit high in the tree",
            vec![set(
                "groupattr0",
                vec![Arg::triples("Cs", nodal_nsi::Type::Color, &[[9., 9., 9.]])],
            )],
            vec![set(
                "groupattr0",
                vec![Arg::triples(
                    "Cs",
                    nodal_nsi::Type::Color,
                    &[[0., 0.5, 0.5]],
                )],
            )],
        ),
        ("remove 1% of instances", detach, attach),
        ("no-op synchronize", vec![], vec![]),
    ]
}

fn best_of(n: usize, mut f: impl FnMut() -> Duration) -> Duration {
    (0..n).map(|_| f()).min().unwrap_or_default()
}

fn summary() {
    println!("\nsync summary (best of N, one run):");
    println!(
        "{:>8} {:<38} {:>12} {:>12} {:>10}",
        "inst", "edit", "edit", "scratch", "ratio"
    );
    for instances in [10_000, 100_000] {
        let cmds = scene(instances);
        let before = LIVE.load(Ordering::Relaxed);
        let mut e = build(&cmds);
        let after = LIVE.load(Ordering::Relaxed);
        let scratch = best_of(3, || {
            let t = Instant::now();
            let e = build(&cmds);
            let d = t.elapsed();
            drop(e);
            d
        });
        for (name, fwd, back) in edits(instances) {
            let d = best_of(7, || {
                let t = Instant::now();
                edit(&mut e, &fwd);
                let d = t.elapsed();
                edit(&mut e, &back);
                d
            });
            println!(
                "{instances:>8} {name:<38} {:>10.1}µs {:>10.1}ms {:>9.0}×",
                d.as_secs_f64() * 1e6,
                scratch.as_secs_f64() * 1e3,
                scratch.as_secs_f64() / d.as_secs_f64().max(1e-9)
            );
        }
        println!(
            "{instances:>8} memory: {:.0} bytes per instance (whole engine, {} instances)",
            (after - before) as f64 / instances as f64,
            e.instances().len()
        );
    }
}

fn benches(c: &mut Criterion) {
    for instances in [10_000, 100_000] {
        let cmds = scene(instances);
        let mut g = c.benchmark_group(format!("sync/{instances}"));
        g.sample_size(10);
        g.bench_function("from scratch", |b| b.iter(|| build(&cmds)));
        let mut e = build(&cmds);
        for (name, fwd, back) in edits(instances) {
            g.bench_function(name, |b| {
                b.iter(|| {
                    edit(&mut e, &fwd);
                    edit(&mut e, &back);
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
