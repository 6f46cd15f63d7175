//! Cell noise (one hash per unit lattice cell) and hash noise (one hash per distinct float
//! input), both in [0, 1].
//!
//! They differ only in how a coordinate becomes a hash word: cell noise floors it (with
//! x86's saturation, see [`ifloor`]), hash noise takes its IEEE bits, so `0.0` and `-0.0`
//! hash differently, as in OSL. Vector results hash one extra word, 0, 1 or 2, per component.

use super::hash::{bits_to_01, ifloor, inthash};
use super::periodic::wrap_coord;

/// How a coordinate becomes a hash word.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Key {
    Cell,
    Bits,
}

impl Key {
    fn word(self, x: f32) -> u32 {
        match self {
            Key::Cell => ifloor(x) as u32,
            Key::Bits => x.to_bits(),
        }
    }
}

/// Hash words of the coordinates, wrapped first when periods are given.
fn words(key: Key, p: &[f32], period: Option<&[f32]>) -> ([u32; 5], usize) {
    let mut w = [0u32; 5];
    for (i, &x) in p.iter().enumerate() {
        let x = match period {
            Some(per) => wrap_coord(x, per[i]),
            None => x,
        };
        w[i] = key.word(x);
    }
    (w, p.len())
}

/// The float result.
pub(crate) fn scalar(key: Key, p: &[f32], period: Option<&[f32]>) -> f32 {
    let (w, n) = words(key, p, period);
    bits_to_01(inthash(&w[..n]))
}

/// The three components of the vector result.
pub(crate) fn vector(key: Key, p: &[f32], period: Option<&[f32]>) -> [f32; 3] {
    let (mut w, n) = words(key, p, period);
    std::array::from_fn(|c| {
        w[n] = c as u32;
        bits_to_01(inthash(&w[..=n]))
    })
}
