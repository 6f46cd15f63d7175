//! The scene of the `trace` and `shade` benches: a displaced grid of 1,002,528 triangles
//! over [-1, 1]² (hills and ripples), and a pinhole camera above it looking across,
//! its pixels in 16×16 tile order as the renderer traces them.

use glam::DVec3;

/// Quads per side: 2·GRID² triangles.
pub const GRID: u32 = 708;
/// Tile side, in pixels.
pub const TILE: u32 = 16;
/// Where the camera is.
pub const EYE: DVec3 = DVec3::new(0.0, -1.7, 0.8);

/// The grid's points, row by row.
pub fn points() -> Vec<[f32; 3]> {
    let n = GRID;
    let mut p = Vec::with_capacity(((n + 1) * (n + 1)) as usize);
    for j in 0..=n {
        for i in 0..=n {
            let (x, y) = (
                i as f32 / n as f32 * 2.0 - 1.0,
                j as f32 / n as f32 * 2.0 - 1.0,
            );
            let z = 0.12 * (3.0 * x).sin() * (2.5 * y).cos()
                + 0.03 * (17.0 * x + 11.0 * y).sin()
                + 0.01 * (53.0 * x).cos() * (47.0 * y).sin();
            p.push([x, y, z]);
        }
    }
    p
}

/// Two triangles per quad, indices into `points`.
pub fn triangles() -> Vec<[u32; 3]> {
    let n = GRID;
    let id = |i: u32, j: u32| j * (n + 1) + i;
    let mut t = Vec::with_capacity((2 * n * n) as usize);
    for j in 0..n {
        for i in 0..n {
            t.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            t.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    t
}

/// The unit direction through raster point (x + ½, y + ½) of a `res`² image (50° fov).
pub fn camera(res: u32) -> impl Fn(f64, f64) -> DVec3 {
    let forward = (DVec3::new(0.0, 0.2, -0.1) - EYE).normalize();
    let right = forward.cross(DVec3::Z).normalize();
    let up = right.cross(forward);
    let tan = (50f64.to_radians() / 2.0).tan();
    move |x, y| {
        let sx = ((x + 0.5) / res as f64 * 2.0 - 1.0) * tan;
        let sy = (1.0 - (y + 0.5) / res as f64 * 2.0) * tan;
        (forward + right * sx + up * sy).normalize()
    }
}

/// The pixels of a `res`² image in tile order (`res` a multiple of `TILE`).
pub fn tile_order(res: u32) -> impl Iterator<Item = (u32, u32)> {
    (0..res).step_by(TILE as usize).flat_map(move |ty| {
        (0..res).step_by(TILE as usize).flat_map(move |tx| {
            (ty..ty + TILE).flat_map(move |y| (tx..tx + TILE).map(move |x| (x, y)))
        })
    })
}
