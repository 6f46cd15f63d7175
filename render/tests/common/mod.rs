//! Test helpers: a deterministic per-pixel sampler, the contract the film relies on.

#![allow(dead_code)]

use glam::DVec2;

fn mix(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb_352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846c_a68b);
    x ^= x >> 16;
    x
}

/// Raster positions of the `n` samples of pixel (x, y) in `pass`: an R2 sequence with a
/// per-pixel rotation, a function of the pixel alone.
pub fn pixel_samples(x: i32, y: i32, pass: u32, n: u32) -> Vec<DVec2> {
    let h = mix(mix(mix(x as u32) ^ y as u32) ^ pass);
    let rx = (h & 0xffff) as f64 / 65536.0;
    let ry = (h >> 16) as f64 / 65536.0;
    const A1: f64 = 0.754_877_666_246_692_7;
    const A2: f64 = 0.569_840_290_998_053_3;
    (0..n)
        .map(|i| {
            let u = (rx + A1 * i as f64).fract();
            let v = (ry + A2 * i as f64).fract();
            DVec2::new(x as f64 + u, y as f64 + v)
        })
        .collect()
}
