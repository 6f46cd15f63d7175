//! A small single-threaded tracing driver for profilers (the `trace` bench is the measure):
//! `cargo build --release -p nodal-render --example trace_profile` then
//! `valgrind --tool=callgrind target/release/examples/trace_profile` (or `perf record`).
//! Arguments: grid size (default 300, 2·n² triangles), image size (default 256), mode
//! (0 closest hits, 2 occlusion), and `FTZ=1` in the environment runs with
//! flush-to-zero (a way to spot subnormal slowdowns).

use glam::{DMat4, DVec3};
use nodal_render::accel::{ALL_RAYS, Blas, BuildQuality, Instance, Ray, Scene};
use std::sync::Arc;
use std::time::Instant;

fn main() {
    let mut args = std::env::args()
        .skip(1)
        .map(|a| a.parse::<u32>().unwrap_or(0));
    let n = args.next().filter(|&n| n > 0).unwrap_or(300);
    let res = args.next().filter(|&n| n > 0).unwrap_or(256);
    let mut p = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            let (x, y) = (
                i as f32 / n as f32 * 2.0 - 1.0,
                j as f32 / n as f32 * 2.0 - 1.0,
            );
            let z = 0.12 * (3.0 * x).sin() * (2.5 * y).cos() + 0.03 * (17.0 * x + 11.0 * y).sin();
            p.extend_from_slice(&[x, y, z]);
        }
    }
    let id = |i: u32, j: u32| j * (n + 1) + i;
    let mut t = Vec::new();
    for j in 0..n {
        for i in 0..n {
            t.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            t.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    let start = Instant::now();
    let blas = Blas::build(&p, &t, BuildQuality::High);
    let built = start.elapsed();
    let mut scene = Scene::new(BuildQuality::Fast);
    scene.set_geometry(0, Some(Arc::new(blas)));
    scene.set_instance(
        0,
        Some(Instance {
            geometry: 0,
            transform: DMat4::IDENTITY,
            mask: ALL_RAYS,
        }),
    );
    scene.commit();
    let eye = DVec3::new(0.0, -1.7, 0.8);
    let forward = (DVec3::new(0.0, 0.2, -0.1) - eye).normalize();
    let right = forward.cross(DVec3::Z).normalize();
    let up = right.cross(forward);
    let tan = (50f64.to_radians() / 2.0).tan();
    let mode = args.next().unwrap_or(0);
    #[cfg(target_arch = "x86_64")]
    if std::env::var_os("FTZ").is_some() {
        // SAFETY: sets the flush-to-zero and denormals-are-zero bits of this thread's
        // MXCSR; a diagnostic run only.
        #[allow(deprecated)]
        unsafe {
            std::arch::x86_64::_mm_setcsr(std::arch::x86_64::_mm_getcsr() | 0x8040)
        };
    }
    let start = Instant::now();
    let mut hits = 0usize;
    let mut tile = Vec::with_capacity(256);
    // In 16×16 tiles, as the renderer traces.
    for ty in (0..res).step_by(16) {
        for tx in (0..res).step_by(16) {
            tile.clear();
            for y in ty..(ty + 16).min(res) {
                for x in tx..(tx + 16).min(res) {
                    let sx = ((x as f64 + 0.5) / res as f64 * 2.0 - 1.0) * tan;
                    let sy = (1.0 - (y as f64 + 0.5) / res as f64 * 2.0) * tan;
                    tile.push(Ray::new(eye, (forward + right * sx + up * sy).normalize()));
                }
            }
            hits += match mode {
                2 => tile.iter().filter(|r| scene.occluded(r)).count(),
                _ => tile.iter().filter(|r| scene.intersect(r).is_some()).count(),
            };
        }
    }
    let traced = start.elapsed();
    println!(
        "{} triangles built in {:.3} s; {} rays, {} hits, {:.2} Mrays/s",
        t.len(),
        built.as_secs_f64(),
        res * res,
        hits,
        (res * res) as f64 / traced.as_secs_f64() / 1e6
    );
}
