//! Periods: how `pnoise`/`psnoise` wrap the integer lattice, and how `pcellnoise`/
//! `phashnoise` wrap their input coordinates.
//!
//! A period is floored to an integer and raised to at least 1. So a period of 0 (or any
//! value below 1) means period 1, not "not periodic": OSL has no such escape. A NaN period
//! is 1 for Perlin noise (its integer conversion saturates) but, for cell and hash noise,
//! makes the wrapped coordinate NaN, as OSL's float arithmetic does.

use super::hash::{ifloor, inthash};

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

    /// The lattice words of each axis' two cell edges, `cell` and `cell + 1`, wrapped.
    #[inline(always)]
    pub(crate) fn edges<const N: usize>(&self, cell: [i32; N]) -> [[u32; 2]; N] {
        let mut edges = [[0u32; 2]; N];
        for (d, e) in edges.iter_mut().enumerate() {
            *e = [self.wrap(d, cell[d]), self.wrap(d, cell[d].wrapping_add(1))];
        }
        edges
    }

    /// The hashes of the `2^N` corners of `cell` (`K` = 2^N; corner `k` steps axis `d` by
    /// one when bit `d` of `k` is set). Each axis is wrapped once, not once per corner.
    #[inline(always)]
    pub(crate) fn corner_hashes<const N: usize, const K: usize>(&self, cell: [i32; N]) -> [u32; K] {
        let edges = self.edges(cell);
        let mut hashes = [0u32; K];
        for (k, h) in hashes.iter_mut().enumerate() {
            let mut words = [0u32; N];
            for (d, w) in words.iter_mut().enumerate() {
                *w = edges[d][(k >> d) & 1];
            }
            *h = inthash(&words);
        }
        hashes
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
