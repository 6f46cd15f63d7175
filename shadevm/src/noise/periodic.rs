//! Periods: how `pnoise`/`psnoise` wrap the integer lattice, and how `pcellnoise`/
//! `phashnoise` wrap their input coordinates.
//!
//! A period is floored to an integer and raised to at least 1. So a period of 0 (or any
//! value below 1) means period 1, not "not periodic": OSL has no such escape. A NaN period
//! is 1 for Perlin noise (its integer conversion saturates) but, for cell and hash noise,
//! makes the wrapped coordinate NaN, as OSL's float arithmetic does.

use super::hash::{ifloor, inthash1, inthash2, inthash3, inthash4};

/// The lattice a Perlin noise hashes its corners on: unbounded, or wrapped per axis.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Lattice {
    period: Option<[i32; 4]>,
}

impl Lattice {
    pub(crate) const UNBOUNDED: Lattice = Lattice { period: None };

    /// Periods per axis, as OSL's `HashScalarPeriodic` reads them.
    pub(crate) fn periodic(periods: [f32; 4]) -> Lattice {
        Lattice {
            period: Some(periods.map(|p| ifloor(p).max(1))),
        }
    }

    #[inline]
    fn wrap(&self, axis: usize, x: i32) -> u32 {
        match self.period {
            None => x as u32,
            // rem_euclid is OSL's imod for the positive periods this allows.
            Some(p) => x.rem_euclid(p[axis]) as u32,
        }
    }

    #[inline]
    pub(crate) fn hash1(&self, x: i32) -> u32 {
        inthash1(self.wrap(0, x))
    }

    #[inline]
    pub(crate) fn hash2(&self, x: i32, y: i32) -> u32 {
        inthash2(self.wrap(0, x), self.wrap(1, y))
    }

    #[inline]
    pub(crate) fn hash3(&self, x: i32, y: i32, z: i32) -> u32 {
        inthash3(self.wrap(0, x), self.wrap(1, y), self.wrap(2, z))
    }

    #[inline]
    pub(crate) fn hash4(&self, x: i32, y: i32, z: i32, w: i32) -> u32 {
        inthash4(
            self.wrap(0, x),
            self.wrap(1, y),
            self.wrap(2, z),
            self.wrap(3, w),
        )
    }
}

/// A coordinate brought into `[0, period)`, as OSL's periodic cell and hash noise do before
/// converting it. The arithmetic is OSL's, so `phashnoise` sees the same float bits.
pub(crate) fn wrap_coord(s: f32, period: f32) -> f32 {
    let mut p = period.floor();
    if p < 1.0 {
        p = 1.0;
    }
    s - p * (s / p).floor()
}
