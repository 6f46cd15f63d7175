//! A tracing driver for the many-instance case of the `edit` bench (the bench is the
//! measure): 100 bumpy grids of 2·71² triangles, `N` instances of them (first argument,
//! default 10000) on a square lattice of pitch 1.1, seen from above by a 50° pinhole
//! camera at `RES`² pixels (second argument, default 256) in 16×16 tiles, traced `R`
//! times (third argument, default 10) on the current thread. Prints Mrays/s and a hit
//! checksum. `cargo build --release -p nodal-render --example tlas_profile`; `STREAM=1` in
//! the environment traces through `Scene::intersect_stream`.

use glam::{DMat4, DVec3};
use nodal_render::accel::{ALL_RAYS, Blas, BuildQuality, Instance, Ray, Scene};
use std::sync::Arc;
use std::time::Instant;

const MESHES: usize = 100;
const GRID: usize = 71;

fn grid(m: usize) -> (Vec<f32>, Vec<[u32; 3]>) {
    let n = GRID + 1;
    let mut p = Vec::with_capacity(n * n * 3);
    for j in 0..n {
        for i in 0..n {
            let (x, y) = (i as f32 / GRID as f32, j as f32 / GRID as f32);
            p.extend_from_slice(&[
                x - 0.5,
                y - 0.5,
                0.05 * ((x * 9.0 + m as f32).sin() * (y * 7.0).cos()),
            ]);
        }
    }
    let mut t = Vec::with_capacity(GRID * GRID * 2);
    for j in 0..GRID {
        for i in 0..GRID {
            let a = (j * n + i) as u32;
            let n = n as u32;
            t.push([a, a + 1, a + 1 + n]);
            t.push([a, a + 1 + n, a + n]);
        }
    }
    (p, t)
}

fn main() {
    let mut args = std::env::args()
        .skip(1)
        .map(|a| a.parse::<usize>().unwrap_or(0));
    let count = args.next().filter(|&n| n > 0).unwrap_or(10_000);
    let res = args.next().filter(|&n| n > 0).unwrap_or(256) as u32;
    let reps = args.next().filter(|&n| n > 0).unwrap_or(10);
    let mut scene = Scene::new(BuildQuality::Fast);
    for m in 0..MESHES {
        let (p, t) = grid(m);
        scene.set_geometry(
            m as u32,
            Some(Arc::new(Blas::build(&p, &t, BuildQuality::Fast))),
        );
    }
    let side = (count as f64).sqrt().ceil() as usize;
    for k in 0..count {
        let (x, y) = (
            (k % side) as f64 - side as f64 / 2.0,
            (k / side) as f64 - side as f64 / 2.0,
        );
        scene.set_instance(
            k as u32,
            Some(Instance {
                geometry: (k % MESHES) as u32,
                transform: DMat4::from_translation(DVec3::new(x * 1.1, y * 1.1, 0.0)),
                mask: ALL_RAYS,
            }),
        );
    }
    let start = Instant::now();
    scene.commit();
    let committed = start.elapsed();
    let eye = DVec3::new(0.0, 0.0, side as f64 * 1.5);
    let tan = (50f64.to_radians() / 2.0).tan();
    let mut rays = Vec::with_capacity((res * res) as usize);
    for ty in (0..res).step_by(16) {
        for tx in (0..res).step_by(16) {
            for y in ty..(ty + 16).min(res) {
                for x in tx..(tx + 16).min(res) {
                    let sx = ((x as f64 + 0.5) / res as f64 * 2.0 - 1.0) * tan;
                    let sy = (1.0 - (y as f64 + 0.5) / res as f64 * 2.0) * tan;
                    rays.push(Ray::new(eye, DVec3::new(sx, sy, -1.0).normalize()));
                }
            }
        }
    }
    // `STREAM=1`: each 16×16 tile's rays through `Scene::intersect_stream`.
    let stream = std::env::var_os("STREAM").is_some();
    let mut best = f64::INFINITY;
    let mut sum = 0.0f64;
    let mut hits = 0usize;
    let mut out = vec![None; 256];
    for _ in 0..reps {
        let start = Instant::now();
        hits = 0;
        sum = 0.0;
        for tile in rays.chunks(256) {
            if stream {
                scene.intersect_stream(tile, ALL_RAYS, &mut out);
            } else {
                for (r, o) in tile.iter().zip(&mut out) {
                    *o = scene.intersect(r);
                }
            }
            for h in out.iter().take(tile.len()).flatten() {
                hits += 1;
                sum += h.t + h.instance as f64;
            }
        }
        best = best.min(start.elapsed().as_secs_f64());
    }
    println!(
        "{count} instances, TLAS commit {:.1} ms; {} rays, {hits} hits (checksum {sum:.6}), {:.2} Mrays/s",
        committed.as_secs_f64() * 1e3,
        rays.len(),
        rays.len() as f64 / best / 1e6
    );
}
