//! Perlin's 3D float noise of eight points at once, for batched shading: one point per
//! vector lane (the one-point kernel works across one point's corners instead, one
//! dependency chain per point) — eight per AVX2 vector where the CPU has it, else four per
//! SSE2 vector; point by point on other targets. (A portable eight-lane loop compiled for
//! AVX2 measured no faster: its float-to-int conversions stayed scalar.)
//!
//! Each point runs the one-point kernel's operations in its order — the floor, lookup3's
//! integer steps, the gradient's sign flips, the blends along z, x then y — so the bits
//! are the one-point kernel's; `tests` compares the two.

/// Points per call.
pub const LANES: usize = 8;

type Lf = [f32; LANES];

/// Signed Perlin noise (`snoise`) of the points (`x[l]`, `y[l]`, `z[l]`) on the unbounded
/// lattice.
pub fn snoise3(x: &Lf, y: &Lf, z: &Lf) -> Lf {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2.
            return unsafe { avx2(x, y, z) };
        }
        sse2(x, y, z)
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        std::array::from_fn(|l| super::snoise(glam::Vec3::new(x[l], y[l], z[l])))
    }
}

/// The eight points in one AVX2 vector.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn avx2(x: &Lf, y: &Lf, z: &Lf) -> Lf {
    use std::arch::x86_64::{_mm256_loadu_ps, _mm256_storeu_ps};
    let mut out = [0.0; LANES];
    // SAFETY: each load and store covers the eight elements of an 8-element array.
    unsafe {
        let r = super::perlin_avx2::snoise3_points(
            _mm256_loadu_ps(x.as_ptr()),
            _mm256_loadu_ps(y.as_ptr()),
            _mm256_loadu_ps(z.as_ptr()),
        );
        _mm256_storeu_ps(out.as_mut_ptr(), r);
    }
    out
}

/// Four points per SSE2 vector, which every x86-64 CPU has.
#[cfg(target_arch = "x86_64")]
fn sse2(x: &Lf, y: &Lf, z: &Lf) -> Lf {
    use std::arch::x86_64::{_mm_loadu_ps, _mm_storeu_ps};
    let mut out = [0.0; LANES];
    for k in (0..LANES).step_by(4) {
        // SAFETY: SSE2 is part of every x86-64 target; each load and store covers
        // elements k..k + 4 of an 8-element array.
        unsafe {
            let r = super::perlin_sse2::snoise3_points(
                _mm_loadu_ps(x[k..].as_ptr()),
                _mm_loadu_ps(y[k..].as_ptr()),
                _mm_loadu_ps(z[k..].as_ptr()),
            );
            _mm_storeu_ps(out[k..].as_mut_ptr(), r);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::noise::snoise;
    use glam::Vec3;

    /// Each lane gives the one-point kernel's bits: ordinary, negative, cell-edge, huge,
    /// tiny and non-finite coordinates, mixed within one call.
    #[test]
    fn lanes_equal_the_one_point_kernel() {
        let specials = [
            0.0f32,
            -0.0,
            1.0,
            -1.0,
            0.5,
            -2.75,
            1e-30,
            -1e-30,
            8_388_607.5,
            8_388_608.0,
            3e9,
            -3e9,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            123.456,
        ];
        let mut state = 0x2545_f491_u32;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            state
        };
        for round in 0..4000 {
            let mut pick = || {
                let r = next();
                if r % 7 == 0 {
                    specials[(r >> 8) as usize % specials.len()]
                } else {
                    // Spread over many cells, negative and positive.
                    (r as i32 as f32) * if round % 2 == 0 { 1e-7 } else { 3e-5 }
                }
            };
            let p: [[f32; LANES]; 3] = std::array::from_fn(|_| std::array::from_fn(|_| pick()));
            let mut paths = vec![("dispatched", snoise3(&p[0], &p[1], &p[2]))];
            #[cfg(target_arch = "x86_64")]
            {
                paths.push(("sse2", sse2(&p[0], &p[1], &p[2])));
                if std::arch::is_x86_feature_detected!("avx2") {
                    // SAFETY: the CPU has AVX2.
                    paths.push(("avx2", unsafe { avx2(&p[0], &p[1], &p[2]) }));
                }
            }
            for (path, got) in paths {
                for l in 0..LANES {
                    let want = snoise(Vec3::new(p[0][l], p[1][l], p[2][l]));
                    assert_eq!(
                        got[l].to_bits(),
                        want.to_bits(),
                        "{path} at {:?}",
                        (p[0][l], p[1][l], p[2][l])
                    );
                }
            }
        }
    }
}
