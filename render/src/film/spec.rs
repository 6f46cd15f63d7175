//! What a film needs to know about one output layer.

use super::filter::Filter;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LayerSpec {
    /// Values per sample and per pixel (alpha included).
    pub channels: usize,
    pub filter: Filter,
    /// `backgroundvalue`: what a pixel that received no weight resolves to.
    pub background: f32,
}

/// Sums of f64: 53 bits keep Σw·c / Σw equal to c to far better than f32's half-ULP, so
/// a constant input resolves to exactly that value even with negative filter lobes.
pub(super) type Accum = f64;

/// Slots per pixel: the channels, then the weight sum (or, for extremum filters, the
/// sample count).
pub(super) fn stride(spec: &LayerSpec) -> usize {
    spec.channels + 1
}

/// Largest apron of a set of layers: the extra pixels around a tile whose samples the
/// tile must render.
pub fn max_apron(layers: &[LayerSpec]) -> u32 {
    layers.iter().map(|l| l.filter.apron()).max().unwrap_or(0)
}
