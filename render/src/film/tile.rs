//! Per-tile accumulation of filtered samples.
//!
//! **Why tiles need no neighbours.** A sample is splatted into every pixel its filter
//! covers, but a [`TileFilm`] keeps only the contributions that land on its own pixels.
//! To complete those pixels, the renderer draws samples in the tile's *sample region*
//! (the tile grown by the filters' apron, see [`TileFilm::sample_region`]), and each
//! pixel's samples must depend only on that pixel, the sample index and the pass (not
//! on which tile asks). Then every pixel sees the same samples, splatted in the same
//! order (the renderer walks the region row-major), whatever the bucket size, order or
//! thread count: the image is bit-identical and has no seams, and a tile is final, ready
//! to stream to a driver, as soon as it is done. The price is that apron samples are
//! traced by both neighbours: 13% more camera rays with 32-pixel buckets and the
//! default 3-pixel filter, 27% with 16-pixel buckets.

use glam::DVec2;

use super::filter::{FilterKind, MAX_FILTER_WIDTH};
use super::spec::{Accum, LayerSpec, max_apron, stride};
use crate::camera::PixelRect;

/// Widest footprint in pixels, per axis, of any filter.
const FOOTPRINT: usize = MAX_FILTER_WIDTH as usize + 2;

#[derive(Clone, Debug)]
pub(super) struct TileLayer {
    pub(super) spec: LayerSpec,
    pub(super) data: Vec<Accum>,
}

/// Weighted sums for one tile and every layer.
#[derive(Clone, Debug)]
pub struct TileFilm {
    rect: PixelRect,
    layers: Vec<TileLayer>,
}

impl TileFilm {
    pub fn new(rect: PixelRect, layers: &[LayerSpec]) -> TileFilm {
        let px = rect.area() as usize;
        let layers = layers
            .iter()
            .map(|&spec| TileLayer {
                spec,
                data: vec![0.0; px * stride(&spec)],
            })
            .collect();
        TileFilm { rect, layers }
    }

    pub fn rect(&self) -> PixelRect {
        self.rect
    }

    pub fn layer_count(&self) -> usize {
        self.layers.len()
    }

    pub(super) fn layers(&self) -> &[TileLayer] {
        &self.layers
    }

    /// The pixels whose samples this tile must render (see the module docs).
    pub fn sample_region(&self) -> PixelRect {
        let specs: Vec<LayerSpec> = self.layers.iter().map(|l| l.spec).collect();
        self.rect.expand(max_apron(&specs))
    }

    /// Adds one sample at raster position `raster` to `layer`: `values` are its
    /// channels (missing ones read as 0). Non-finite values are clamped (NaN to 0) so
    /// that one bad sample cannot turn a neighbourhood into NaN; a non-finite position
    /// or an unknown layer is ignored.
    pub fn splat(&mut self, layer: usize, raster: DVec2, values: &[f32]) {
        let rect = self.rect;
        let Some(l) = self.layers.get_mut(layer) else {
            return;
        };
        if !raster.is_finite() || rect.is_empty() {
            return;
        }
        let spec = l.spec;
        let filter = spec.filter;
        let mut v = [0.0 as Accum; 16];
        let channels = spec.channels.min(v.len());
        for (c, slot) in v.iter_mut().enumerate().take(channels) {
            let x = values.get(c).copied().unwrap_or(0.0);
            *slot = if x.is_nan() {
                0.0
            } else {
                x.clamp(f32::MIN, f32::MAX) as Accum
            };
        }
        let s = stride(&spec);
        let width = rect.width() as usize;
        let inside = |x: i64, y: i64| {
            (rect.x0 as i64..rect.x1 as i64).contains(&x)
                && (rect.y0 as i64..rect.y1 as i64).contains(&y)
        };
        let at = |x: i64, y: i64| {
            ((y - rect.y0 as i64) as usize * width + (x - rect.x0 as i64) as usize) * s
        };
        if filter.is_one_pixel() {
            // The one pixel whose half-open box holds the sample, at weight 1: what the
            // loop below finds, without testing the neighbours it would reject.
            let (x, y) = (box_pixel(raster.x), box_pixel(raster.y));
            if inside(x, y) {
                let base = at(x, y);
                accumulate(&spec, &mut l.data[base..base + s], &v[..channels], 1.0);
            }
            return;
        }
        // Pixel p's centre is p + ½; candidates have |raster − p − ½| < r, clipped to the
        // tile.
        let r = filter.radius();
        let lo = |s: f64| (floor(s - 0.5 - r) as i64).max(i32::MIN as i64);
        let hi = |s: f64| (-floor(-(s - 0.5 + r)) as i64).min(i32::MAX as i64);
        let x0 = lo(raster.x).max(rect.x0 as i64);
        let x1 = hi(raster.x).min(rect.x1 as i64 - 1);
        let y0 = lo(raster.y).max(rect.y0 as i64);
        let y1 = hi(raster.y).min(rect.y1 as i64 - 1);
        if x0 > x1 || y0 > y1 {
            return;
        }
        // Separable weights per column, computed once per sample rather than per pixel;
        // the footprint is at most 2·MAX_FILTER_WIDTH/2 + 2 columns wide.
        let mut wx = [0.0f64; FOOTPRINT];
        let columns = ((x1 - x0 + 1) as usize).min(FOOTPRINT);
        if filter.is_separable() {
            for (i, w) in wx.iter_mut().enumerate().take(columns) {
                *w = filter.weight_1d(raster.x - ((x0 + i as i64) as f64 + 0.5));
            }
        }
        for py in y0..=y1 {
            let dy = raster.y - (py as f64 + 0.5);
            let wy = if filter.is_separable() {
                filter.weight_1d(dy)
            } else {
                1.0
            };
            if wy == 0.0 {
                continue;
            }
            for (i, &wxi) in wx.iter().enumerate().take(columns) {
                let px = x0 + i as i64;
                let w = if filter.is_separable() {
                    wy * wxi
                } else {
                    filter.weight(raster.x - (px as f64 + 0.5), dy)
                };
                if w == 0.0 {
                    continue;
                }
                let base = at(px, py);
                accumulate(&spec, &mut l.data[base..base + s], &v[..channels], w);
            }
        }
    }

    /// The tile's pixels normalised, for one layer: row-major, channels interleaved.
    pub fn resolve(&self, layer: usize) -> Vec<f32> {
        match self.layers.get(layer) {
            Some(l) => resolve_pixels(&l.spec, &l.data),
            None => Vec::new(),
        }
    }
}

/// `x.floor()` for the finite values a splat sees, inline: without SSE4.1 in the baseline
/// target, `f64::floor` is a call into a software routine, twice per sample and axis.
#[inline]
fn floor(x: f64) -> f64 {
    // Beyond 2^52 every f64 is an integer; `as` saturates, and the caller clamps.
    if x.abs() >= 4_503_599_627_370_496.0 {
        return x;
    }
    let t = x as i64 as f64;
    if t > x { t - 1.0 } else { t }
}

/// The pixel whose half-open box filter `[p, p + 1)` (offsets `[−½, ½)` from its centre,
/// as `Filter::weight_1d` tests them, rounding included) holds coordinate `x`.
#[inline]
fn box_pixel(x: f64) -> i64 {
    let p = floor(x) as i64;
    let d = x - (p as f64 + 0.5);
    if d >= 0.5 {
        p + 1
    } else if d < -0.5 {
        p - 1
    } else {
        p
    }
}

fn accumulate(spec: &LayerSpec, px: &mut [Accum], v: &[Accum], w: f64) {
    let n = spec.channels;
    let (sums, rest) = px.split_at_mut(n);
    let count = &mut rest[0];
    let values = (0..n).map(|c| v.get(c).copied().unwrap_or(0.0));
    match extremum(spec) {
        Some(take_min) => {
            let first = *count == 0.0;
            for (slot, x) in sums.iter_mut().zip(values) {
                if first || better(x, *slot, take_min) {
                    *slot = x;
                }
            }
            *count += 1.0;
        }
        None => {
            for (slot, x) in sums.iter_mut().zip(values) {
                *slot += w * x;
            }
            *count += w;
        }
    }
}

/// `Some(true)` for zmin, `Some(false)` for zmax, `None` for weighted filters.
fn extremum(spec: &LayerSpec) -> Option<bool> {
    match spec.filter.kind() {
        FilterKind::ZMin => Some(true),
        FilterKind::ZMax => Some(false),
        _ => None,
    }
}

fn better(x: Accum, current: Accum, take_min: bool) -> bool {
    if take_min { x < current } else { x > current }
}

/// Combines accumulated pixel `src` into `dst` (same layer).
pub(super) fn combine(spec: &LayerSpec, dst: &mut [Accum], src: &[Accum]) {
    let n = spec.channels;
    match extremum(spec) {
        Some(take_min) => {
            if src[n] == 0.0 {
                return;
            }
            let first = dst[n] == 0.0;
            for (d, &s) in dst[..n].iter_mut().zip(&src[..n]) {
                if first || better(s, *d, take_min) {
                    *d = s;
                }
            }
            dst[n] += src[n];
        }
        None => {
            for (d, &s) in dst.iter_mut().zip(src) {
                *d += s;
            }
        }
    }
}

/// Normalised values of accumulated pixels; a pixel with no weight gets the background
/// value.
pub(super) fn resolve_pixels(spec: &LayerSpec, data: &[Accum]) -> Vec<f32> {
    let n = spec.channels;
    let s = stride(spec);
    let mut out = Vec::with_capacity(data.len() / s.max(1) * n);
    for px in data.chunks_exact(s) {
        let w = px[n];
        if spec.filter.is_extremum() {
            if w > 0.0 {
                out.extend(px[..n].iter().map(|&x| x as f32));
            } else {
                out.extend(std::iter::repeat_n(spec.background, n));
            }
        } else if w.abs() > 1e-12 {
            // A negative sum is legitimate with negative lobes and few samples: the
            // quotient is still the weighted mean (a constant stays that constant).
            out.extend(px[..n].iter().map(|&x| (x / w) as f32));
        } else {
            out.extend(std::iter::repeat_n(spec.background, n));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::film::filter::Filter;

    fn values() -> Vec<f64> {
        let mut xs = vec![0.0, -0.0, 0.5, -0.5, 1.0, -1.0, 1e-300, -1e-300, 2.5, -2.5];
        xs.extend([
            4_503_599_627_370_496.0,
            -4_503_599_627_370_495.5,
            1e300,
            -1e300,
        ]);
        let mut s = 0x9E37_79B9_7F4A_7C15u64;
        for _ in 0..20_000 {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            let x = (s >> 11) as f64 / (1u64 << 53) as f64 * 200.0 - 100.0;
            // Exact pixel edges and centres, and their neighbours, as often as others.
            let r = x.round();
            xs.extend([
                x,
                r,
                r + 0.5,
                r.next_up(),
                r.next_down(),
                (r + 0.5).next_down(),
            ]);
        }
        xs
    }

    #[test]
    fn floor_is_f64_floor() {
        for x in values() {
            assert_eq!(floor(x), x.floor(), "{x}");
        }
    }

    #[test]
    fn the_box_pixel_is_the_one_the_box_weight_accepts() {
        let f = Filter::new(FilterKind::Box, 1.0);
        for x in values().into_iter().filter(|x| x.abs() < 1e6) {
            let p = box_pixel(x);
            let w = |p: i64| f.weight_1d(x - (p as f64 + 0.5));
            assert_eq!((w(p - 1), w(p), w(p + 1)), (0.0, 1.0, 0.0), "{x}");
        }
    }
}
