//! Deterministic dither noise: a hash of pixel, channel and seed, so the same image
//! quantises the same way whatever the tile order or thread count.

/// Chris Wellons' `lowbias32` integer hash: full avalanche at two multiplies.
fn mix(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb_352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846c_a68b);
    x ^= x >> 16;
    x
}

/// Uniform noise in [−½, ½) for one value; added before rounding it changes the code
/// by at most one step and leaves the expected code equal to the unrounded value.
pub fn dither_noise(x: i32, y: i32, channel: u32, seed: u32) -> f64 {
    let h = mix(mix(mix(seed ^ 0x9e37_79b9) ^ x as u32) ^ (y as u32)) ^ channel;
    let h = mix(h);
    // 24 bits: exactly representable, and finer than any step a code can show.
    (h >> 8) as f64 / (1u32 << 24) as f64 - 0.5
}
