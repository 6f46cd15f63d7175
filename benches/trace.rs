//! `trace`: BVH build and primary-ray throughput of `nodal_render::accel` on a displaced
//! grid of 1,002,528 triangles, on 1 and 2 threads.
//!
//! Rays are a 1024×1024 pinhole camera's, traced through the whole two-level scene (TLAS,
//! f64 instance transform, BLAS) to the closest hit's ids, barycentrics and distance (what
//! Embree's `rtcIntersect` returns), either in tile order (16×16 tiles, the way the
//! renderer traces: coherent) or the same rays shuffled. A row "+ surface" also computes
//! each hit's surface (f64 point, unit normals, spawn offset), as shading does, to show what
//! that costs; a row "stream" traces each tile through `Scene::intersect_stream` (the
//! renderer's way with camera rays). For reference the table also traces obvhs's own BVH2 and CWBVH
//! (Möller–Trumbore, not watertight, one level) on the same rays.
//!
//! Run: `cargo bench --bench trace`. It first prints one table (each cell the best of 3
//! runs, measured in this run), then criterion's figures.

#[path = "common/terrain.rs"]
mod terrain;

use criterion::{Criterion, Throughput, criterion_group};
use glam::Vec3A;
use nodal_render::accel::{ALL_RAYS, Blas, BuildQuality, Instance, Ray, Scene};
use obvhs::BvhBuildParams;
use obvhs::ray::{Ray as ORay, RayHit};
use obvhs::triangle::Triangle;
use rayon::prelude::*;
use std::sync::Arc;
use std::time::{Duration, Instant};
use terrain::{EYE, TILE, camera, points, tile_order, triangles};

const RES: u32 = 1024;

/// The terrain's points as flat xyz, and its triangles.
fn terrain() -> (Vec<f32>, Vec<[u32; 3]>) {
    (points().concat(), triangles())
}

/// The camera's rays, in tile order.
fn camera_rays() -> Vec<Ray> {
    camera_rays_at(RES)
}

/// The same camera's rays at `res`² pixels.
fn camera_rays_at(res: u32) -> Vec<Ray> {
    let dir = camera(res);
    tile_order(res)
        .map(|(x, y)| Ray::new(EYE, dir(x as f64, y as f64)))
        .collect()
}

fn shuffled(rays: &[Ray]) -> Vec<Ray> {
    let mut out = rays.to_vec();
    let mut s = 0x9E37_79B9_7F4A_7C15u64;
    for i in (1..out.len()).rev() {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        out.swap(i, (s % (i as u64 + 1)) as usize);
    }
    out
}

fn scene(blas: Arc<Blas>, quality: BuildQuality) -> Scene {
    let mut s = Scene::new(quality);
    s.set_geometry(0, Some(blas));
    s.set_instance(
        0,
        Some(Instance {
            geometry: 0,
            transform: glam::DMat4::IDENTITY,
            mask: ALL_RAYS,
        }),
    );
    s.commit();
    s
}

/// Hits, tracing tile-sized chunks in parallel as the renderer will.
fn trace(scene: &Scene, rays: &[Ray]) -> usize {
    rays.par_chunks((TILE * TILE) as usize)
        .map(|c| c.iter().filter(|r| scene.intersect(r).is_some()).count())
        .sum()
}

/// [`trace`] through `Scene::intersect_stream`, a tile at a time, as the renderer traces
/// camera rays.
fn trace_stream(scene: &Scene, rays: &[Ray]) -> usize {
    rays.par_chunks((TILE * TILE) as usize)
        .map(|c| {
            let mut out = vec![None; c.len()];
            scene.intersect_stream(c, ALL_RAYS, &mut out);
            out.iter().flatten().count()
        })
        .sum()
}

/// [`trace`], with the surface at each hit.
fn trace_surfaces(scene: &Scene, rays: &[Ray]) -> usize {
    rays.par_chunks((TILE * TILE) as usize)
        .map(|c| {
            c.iter().filter_map(|r| scene.intersect(r)).fold(0, |n, h| {
                std::hint::black_box(h.surface());
                n + 1
            })
        })
        .sum()
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a rayon pool")
}

fn best_of<T>(runs: usize, mut f: impl FnMut() -> T) -> (Duration, T) {
    let mut best = Duration::MAX;
    let mut out = None;
    for _ in 0..runs {
        let t = Instant::now();
        let r = f();
        best = best.min(t.elapsed());
        out = Some(r);
    }
    (best, out.expect("at least one run"))
}

/// The obvhs reference: its own traversal and Möller–Trumbore over triangles in leaf
/// order.
enum Reference {
    Bvh2(obvhs::bvh2::Bvh2, Vec<Triangle>),
    Cwbvh(obvhs::cwbvh::CwBvh, Vec<Triangle>),
}

impl Reference {
    fn hit(&self, r: &Ray) -> bool {
        let ray = ORay::new(r.origin.as_vec3a(), r.dir.as_vec3a(), 0.0, f32::INFINITY);
        let mut hit = RayHit::none();
        match self {
            Reference::Bvh2(b, t) => b.ray_traverse(ray, &mut hit, |ray, i| t[i].intersect(ray)),
            Reference::Cwbvh(b, t) => b.ray_traverse(ray, &mut hit, |ray, i| t[i].intersect(ray)),
        }
    }

    fn trace(&self, rays: &[Ray]) -> usize {
        rays.par_chunks((TILE * TILE) as usize)
            .map(|c| c.iter().filter(|r| self.hit(r)).count())
            .sum()
    }
}

fn reference(positions: &[f32], tris: &[[u32; 3]], cw: bool) -> Reference {
    let v = |i: u32| Vec3A::from_slice(&positions[i as usize * 3..]);
    let tris: Vec<Triangle> = tris
        .iter()
        .map(|t| Triangle {
            v0: v(t[0]),
            v1: v(t[1]),
            v2: v(t[2]),
        })
        .collect();
    let params = BvhBuildParams::medium_build();
    let mut d = Duration::default();
    if cw {
        let b = obvhs::cwbvh::builder::build_cwbvh_from_tris(&tris, params, &mut d);
        let t = b
            .primitive_indices
            .iter()
            .map(|&i| tris[i as usize])
            .collect();
        Reference::Cwbvh(b, t)
    } else {
        let b = obvhs::bvh2::builder::build_bvh2_from_tris(&tris, params, &mut d);
        let t = b
            .primitive_indices
            .iter()
            .map(|&i| tris[i as usize])
            .collect();
        Reference::Bvh2(b, t)
    }
}

fn mrays(n: usize, d: Duration) -> f64 {
    n as f64 / d.as_secs_f64() / 1e6
}

fn summary() {
    let (positions, tris) = terrain();
    let rays = camera_rays();
    let mixed = shuffled(&rays);
    let pools = [pool(1), pool(2)];
    println!(
        "\ntrace: {} triangles, {}x{} primary rays; best of 3 per cell",
        tris.len(),
        RES,
        RES
    );
    println!(
        "{:<34} {:>18} {:>18}",
        "BLAS build", "1 thread", "2 threads"
    );
    let mut blas = Vec::new();
    for (q, name) in [
        (BuildQuality::Fast, "Fast (obvhs very_fast)"),
        (BuildQuality::High, "High (medium, reinsert 0.2)"),
    ] {
        let mut cells = Vec::new();
        for p in &pools {
            let (d, b) = best_of(3, || p.install(|| Blas::build(&positions, &tris, q)));
            cells.push(format!(
                "{:.3} s {:5.2} Mt/s",
                d.as_secs_f64(),
                tris.len() as f64 / d.as_secs_f64() / 1e6
            ));
            blas.push(Arc::new(b));
        }
        println!("{name:<34} {:>18} {:>18}", cells[0], cells[1]);
    }
    let (d, _) = best_of(3, || {
        let mut b = (*blas[3]).clone();
        pools[0].install(|| b.refit(&positions).map(|_| ()))
    });
    println!(
        "{:<34} {:>18}",
        "refit (same points)",
        format!("{:.3} s", d.as_secs_f64())
    );

    println!(
        "\n{:<34} {:>9} {:>9} {:>9} {:>9}   hits",
        "primary rays, Mrays/s", "tile 1T", "tile 2T", "shuf 1T", "shuf 2T"
    );
    let row = |name: &str, f: &(dyn Fn(&[Ray]) -> usize + Sync)| {
        let mut cells = Vec::new();
        let mut hits = 0;
        for rs in [&rays, &mixed] {
            for p in &pools {
                let (d, h) = best_of(3, || p.install(|| f(rs)));
                cells.push(mrays(rs.len(), d));
                hits = h;
            }
        }
        println!(
            "{name:<34} {:>9.2} {:>9.2} {:>9.2} {:>9.2}   {:.1}%",
            cells[0],
            cells[1],
            cells[2],
            cells[3],
            100.0 * hits as f64 / rays.len() as f64
        );
    };
    for (k, name) in [(1, "nodal BVH8, Fast"), (3, "nodal BVH8, High")] {
        let s = scene(blas[k].clone(), BuildQuality::Fast);
        row(name, &|rs| trace(&s, rs));
    }
    let s = scene(blas[3].clone(), BuildQuality::Fast);
    row("nodal BVH8, High, + surface", &|rs| trace_surfaces(&s, rs));
    row("nodal BVH8, High, stream", &|rs| trace_stream(&s, rs));
    for (cw, name) in [
        (false, "obvhs BVH2 medium (reference)"),
        (true, "obvhs CWBVH medium (reference)"),
    ] {
        let r = pools[1].install(|| reference(&positions, &tris, cw));
        row(name, &|rs| r.trace(rs));
    }

    // What a fresh BLAS costs next to the frame it serves: the interactive trade-off.
    let frame = camera_rays_at(512);
    let (build, b) = best_of(3, || {
        pools[1].install(|| Blas::build(&positions, &tris, BuildQuality::Fast))
    });
    let s = scene(Arc::new(b), BuildQuality::Fast);
    let (render, _) = best_of(3, || pools[1].install(|| trace(&s, &frame)));
    println!(
        "\nBLAS build (Fast, 2 threads) {:.3} s against one 512x512 frame of primary rays (2 threads) {:.3} s: the build costs {:.1} frames",
        build.as_secs_f64(),
        render.as_secs_f64(),
        build.as_secs_f64() / render.as_secs_f64()
    );
}

fn benches(c: &mut Criterion) {
    let (positions, tris) = terrain();
    let rays = camera_rays();
    let mixed = shuffled(&rays);
    let mut g = c.benchmark_group("trace");
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(6));
    g.throughput(Throughput::Elements(tris.len() as u64));
    for threads in [1, 2] {
        let p = pool(threads);
        for (q, name) in [(BuildQuality::Fast, "fast"), (BuildQuality::High, "high")] {
            g.bench_function(format!("build/{name}/{threads}T"), |b| {
                b.iter(|| p.install(|| Blas::build(&positions, &tris, q)))
            });
        }
    }
    let blas = Arc::new(pool(2).install(|| Blas::build(&positions, &tris, BuildQuality::High)));
    let s = scene(blas, BuildQuality::Fast);
    g.throughput(Throughput::Elements(rays.len() as u64));
    for threads in [1, 2] {
        let p = pool(threads);
        g.bench_function(format!("primary/coherent/{threads}T"), |b| {
            b.iter(|| p.install(|| trace(&s, &rays)))
        });
        g.bench_function(format!("primary/shuffled/{threads}T"), |b| {
            b.iter(|| p.install(|| trace(&s, &mixed)))
        });
    }
    g.finish();
}

criterion_group!(group, benches);

fn main() {
    summary();
    group();
    Criterion::default().configure_from_args().final_summary();
}
