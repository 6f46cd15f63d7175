//! Keeping subnormal floats out of the hot loops.
//!
//! An x86 core takes a microcode assist, on the order of a hundred cycles, for each SIMD
//! operation with a subnormal operand or result (unless the thread runs with
//! flush-to-zero, which a library must not impose). Padding a box bound of exactly 0 by
//! one ulp gives ±1.4e-45, a subnormal; on a grid whose coordinates cross 0 that alone
//! halved traversal speed (measured with `examples/trace_profile`). So padded bounds step
//! to the smallest normal instead, and subnormal inputs (positions, rays) are flushed to
//! 0, a change far below anything f32 geometry resolves.

use glam::Vec3A;

/// The next float below `x` that is not subnormal (conservative for a lower bound).
pub(crate) fn below(x: f32) -> f32 {
    let y = x.next_down();
    if y.abs() < f32::MIN_POSITIVE {
        -f32::MIN_POSITIVE
    } else {
        y
    }
}

/// The next float above `x` that is not subnormal (conservative for an upper bound).
pub(crate) fn above(x: f32) -> f32 {
    let y = x.next_up();
    if y.abs() < f32::MIN_POSITIVE {
        f32::MIN_POSITIVE
    } else {
        y
    }
}

/// `x` with subnormal values rounded outward to the smallest normal (for bounds already
/// rounded outward).
pub(crate) fn outward_lower(x: f32) -> f32 {
    if x != 0.0 && x.abs() < f32::MIN_POSITIVE {
        below(x)
    } else {
        x
    }
}

pub(crate) fn outward_upper(x: f32) -> f32 {
    if x != 0.0 && x.abs() < f32::MIN_POSITIVE {
        above(x)
    } else {
        x
    }
}

/// Subnormal components to 0.
pub(crate) fn flush(v: Vec3A) -> Vec3A {
    Vec3A::select(
        v.abs().cmplt(Vec3A::splat(f32::MIN_POSITIVE)),
        Vec3A::ZERO,
        v,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_step_over_subnormals() {
        for x in [0.0f32, -0.0, 1e-40, -1e-40, f32::MIN_POSITIVE] {
            let (lo, hi) = (below(x), above(x));
            assert!(lo < x && hi > x, "{x}: {lo} {hi}");
            assert!(lo.is_normal() && hi.is_normal());
        }
        assert_eq!(below(1.0), 1.0f32.next_down());
        assert_eq!(above(-2.0), (-2.0f32).next_up());
        assert_eq!(outward_lower(1e-40), -f32::MIN_POSITIVE);
        assert_eq!(outward_upper(-1e-40), f32::MIN_POSITIVE);
        assert_eq!(outward_lower(3.0), 3.0);
        assert_eq!(
            flush(Vec3A::new(1e-40, -2.0, -1e-39)),
            Vec3A::new(0.0, -2.0, 0.0)
        );
    }
}
