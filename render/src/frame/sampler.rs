//! Camera sample positions: a function of (pixel, sample index, seed) only, which is what
//! makes images identical for any bucket order, bucket size and thread count.

use glam::DVec2;

fn mix(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb_352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846c_a68b);
    x ^= x >> 16;
    x
}

/// The per-pixel rotation of the sequence (Cranley–Patterson), decorrelating neighbours.
/// The constant keeps pixel (0, 0) of seed 0 (frame 0) off `mix`'s fixed point
/// `mix(0) = 0`: a zero rotation puts its first sample exactly on the frame's corner,
/// where an edge lying on the frame's border is a tie.
fn rotation(x: i32, y: i32, seed: u32) -> (f64, f64) {
    let h = mix(mix(mix(x as u32 ^ 0x85eb_ca6b) ^ y as u32) ^ seed);
    let h2 = mix(h ^ 0x9e37_79b9);
    (
        f64::from(h) / 4_294_967_296.0,
        f64::from(h2) / 4_294_967_296.0,
    )
}

/// The R2 low-discrepancy sequence's constants (1/g and 1/g² for the plastic number g).
const A1: f64 = 0.754_877_666_246_692_7;
const A2: f64 = 0.569_840_290_998_053_3;

/// Sample `i` of pixel (x, y): a raster position inside the pixel.
pub fn pixel_sample(x: i32, y: i32, i: u32, seed: u32) -> DVec2 {
    let (rx, ry) = rotation(x, y, seed);
    let u = fract(rx + A1 * f64::from(i));
    let v = fract(ry + A2 * f64::from(i));
    DVec2::new(f64::from(x) + u, f64::from(y) + v)
}

/// `t.fract()` for `0 ≤ t < 2³³` (the rotation plus `i` steps of a constant below one):
/// the truncating cast is one instruction, where `f64::fract` calls libm's `trunc` on
/// x86-64 without SSE4.1 (twice a camera sample).
fn fract(t: f64) -> f64 {
    t - (t as u64) as f64
}

/// The seed of a frame: `.global` `frame`, unless the screen asks for a static pattern.
pub fn frame_seed(frame: f64, static_pattern: bool) -> u32 {
    if static_pattern {
        0
    } else {
        mix(frame.to_bits() as u32 ^ (frame.to_bits() >> 32) as u32)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cast_fract_is_f64_fract_over_the_sample_range() {
        for i in [0u32, 1, 2, 3, 1000, 65_535, 1 << 20, u32::MAX - 1, u32::MAX] {
            for r in [0.0, 0.25, 0.999_999_999, 1.0 - f64::EPSILON / 2.0] {
                for a in [A1, A2] {
                    let t = r + a * f64::from(i);
                    assert_eq!(fract(t).to_bits(), t.fract().to_bits(), "{t}");
                }
            }
        }
    }

    #[test]
    fn samples_stay_in_their_pixel_and_depend_only_on_their_inputs() {
        for (x, y) in [(0, 0), (-3, 7), (1919, 1079)] {
            for i in 0..64 {
                let p = pixel_sample(x, y, i, 5);
                assert!(p.x >= f64::from(x) && p.x < f64::from(x + 1));
                assert!(p.y >= f64::from(y) && p.y < f64::from(y + 1));
                assert_eq!(p, pixel_sample(x, y, i, 5));
            }
        }
        assert_ne!(pixel_sample(3, 4, 0, 1), pixel_sample(3, 4, 0, 2));
        // Frame 0's first pixel is rotated like any other: no sample on its corner.
        let first = pixel_sample(0, 0, 0, frame_seed(0.0, false));
        assert!(first.x > 0.0 && first.y > 0.0, "{first}");
    }

    #[test]
    fn samples_cover_the_pixel_evenly() {
        // 256 samples in 16 × 16 strata: a low-discrepancy sequence leaves few empty.
        let mut hit = [false; 256];
        for i in 0..256 {
            let p = pixel_sample(10, 20, i, 0);
            let (sx, sy) = (
                ((p.x - 10.0) * 16.0) as usize,
                ((p.y - 20.0) * 16.0) as usize,
            );
            hit[sy * 16 + sx] = true;
        }
        assert!(hit.iter().filter(|&&h| h).count() > 140);
    }
}
