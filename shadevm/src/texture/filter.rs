//! Filtering: which MIP levels a footprint reads, and interpolation within one level.
//!
//! Coordinates follow OIIO: (s, t) in [0, 1] spans the image, s = 0 is the left edge,
//! t = 0 the top edge (first scanline); texel (i, j) of a `w x h` level has its centre at
//! ((i + 0.5) / w, (j + 0.5) / h) at every level.

use super::image::ImageLevel;
use super::options::Interp;
use super::wrap::Wrap;

/// Up to two levels and their weights (trilinear filtering).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct LevelBlend {
    pub first: usize,
    /// The next-coarser level and its weight, when the footprint falls between two levels.
    pub second: Option<(usize, f32)>,
}

/// Derivatives and filter options of one lookup.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Footprint {
    pub dsdx: f32,
    pub dtdx: f32,
    pub dsdy: f32,
    pub dtdy: f32,
    pub width: f32,
    pub blur: f32,
}

impl Footprint {
    /// The filter width in level-0 texels: the longer of the two screen-space axes of the
    /// footprint, times `width`, plus `blur` (a fraction of the image) in texels.
    ///
    /// Isotropic: a long thin footprint is filtered at its long axis, which over-blurs along
    /// the short one rather than aliasing (OIIO's "conservative_filter"); there is no
    /// anisotropic multi-probe filter.
    ///
    /// Non-finite inputs: a NaN derivative, width or blur counts as 0 (a NaN width as the
    /// default 1), an infinite one as an infinite footprint (the coarsest level, the
    /// image's average): both give finite output instead of poisoning the result.
    pub(crate) fn texels(&self, w0: usize, h0: usize) -> f64 {
        let san = |v: f32| if v.is_nan() { 0.0 } else { f64::from(v).abs() };
        let (w0, h0) = (w0 as f64, h0 as f64);
        let fx = (san(self.dsdx) * w0).hypot(san(self.dtdx) * h0);
        let fy = (san(self.dsdy) * w0).hypot(san(self.dtdy) * h0);
        let width = if self.width.is_nan() {
            1.0
        } else {
            san(self.width)
        };
        let d = fx.max(fy);
        // 0 * inf is NaN: a zero width wins over an infinite derivative (point sampling).
        let scaled = if width == 0.0 { 0.0 } else { d * width };
        scaled + san(self.blur) * w0.max(h0)
    }

    /// The levels to read: level `log2(texels)`, blended linearly in log2 between the two
    /// nearest levels (OIIO `MipModeTrilinear`). A footprint of at most one texel reads level
    /// 0 only (magnification: bilinear at full resolution).
    pub(crate) fn levels(&self, w0: usize, h0: usize, nlevels: usize) -> LevelBlend {
        let coarsest = nlevels.saturating_sub(1);
        let d = self.texels(w0, h0);
        if d.is_nan() || d <= 1.0 {
            return LevelBlend {
                first: 0,
                second: None,
            };
        }
        let lf = d.log2().min(coarsest as f64); // inf -> coarsest
        let first = lf.floor() as usize;
        let frac = (lf - first as f64) as f32;
        let second = (frac > 0.0 && first < coarsest).then_some((first + 1, frac));
        LevelBlend { first, second }
    }
}

/// Coordinates beyond this many texels are clamped before conversion to integers. Far past
/// f32 precision (every texel index there is the same to f32 anyway), far below i64
/// overflow, so periodic wrap of huge coordinates neither panics nor loses its pattern any
/// more than f32 already did.
const COORD_LIMIT: f64 = 1e15;

/// Splits a continuous texel coordinate into an integer index and a fraction in [0, 1).
///
/// A fraction within f32 rounding of 0 or 1 snaps to the texel: an f32 `s` cannot hold
/// (i + 0.5) / w exactly, and without the snap a pixel-centre lookup would mix in a
/// 1e-7 sliver of the neighbour. The snap is below what the f32 input can resolve, so it
/// loses nothing.
#[inline]
fn floor_frac(x: f64) -> (i64, f32) {
    let x = if x.is_nan() {
        0.0
    } else {
        x.clamp(-COORD_LIMIT, COORD_LIMIT)
    };
    let mut i = x.floor();
    let mut f = x - i;
    let eps = 4.0 * f64::from(f32::EPSILON) * x.abs().max(1.0);
    if f < eps {
        f = 0.0;
    } else if 1.0 - f < eps {
        f = 0.0;
        i += 1.0;
    }
    (i as i64, f as f32)
}

/// Adds `weight * level(s, t)` to `dst`, channel `first + k` into `dst[k]`.
/// The caller guarantees `first + dst.len() <= level.channels()`.
#[allow(clippy::too_many_arguments)] // one lookup's worth of state; a struct would only rename it
pub(crate) fn accumulate(
    level: &ImageLevel,
    s: f32,
    t: f32,
    swrap: Wrap,
    twrap: Wrap,
    interp: Interp,
    first: usize,
    dst: &mut [f32],
    weight: f32,
) {
    let (w, h) = (level.width(), level.height());
    let mut tap = |x: i64, y: i64, wt: f32| {
        if wt == 0.0 {
            return;
        }
        // A black-wrapped texel adds nothing, i.e. reads as zero in every channel.
        if let (Some(x), Some(y)) = (swrap.apply(x, w), twrap.apply(y, h)) {
            let texel = &level.texel(x, y)[first..first + dst.len()];
            for (d, v) in dst.iter_mut().zip(texel) {
                *d += wt * v;
            }
        }
    };
    let sx = f64::from(s) * w as f64;
    let ty = f64::from(t) * h as f64;
    match interp {
        Interp::Closest => {
            // The texel containing the point: no half-texel shift.
            let (x, _) = floor_frac(sx);
            let (y, _) = floor_frac(ty);
            tap(x, y, weight);
        }
        Interp::Bilinear | Interp::SmartBicubic => {
            let (x, fx) = floor_frac(sx - 0.5);
            let (y, fy) = floor_frac(ty - 0.5);
            for (dy, wy) in [(0, 1.0 - fy), (1, fy)] {
                for (dx, wx) in [(0, 1.0 - fx), (1, fx)] {
                    tap(x + dx, y + dy, weight * wx * wy);
                }
            }
        }
        Interp::Bicubic => {
            let (x, fx) = floor_frac(sx - 0.5);
            let (y, fy) = floor_frac(ty - 0.5);
            let (wxs, wys) = (bspline_weights(fx), bspline_weights(fy));
            for (dy, wy) in (-1..=2).zip(wys) {
                for (dx, wx) in (-1..=2).zip(wxs) {
                    tap(x + dx, y + dy, weight * wx * wy);
                }
            }
        }
    }
}

/// Uniform cubic B-spline weights of the taps at -1, 0, 1, 2 for fraction `f`
/// (OIIO `evalBSplineWeights`). They sum to 1 and are never negative, so no ringing.
#[inline]
fn bspline_weights(f: f32) -> [f32; 4] {
    let one_f = 1.0 - f;
    let f2 = f * f;
    let f3 = f2 * f;
    [
        one_f * one_f * one_f / 6.0,
        (3.0 * f3 - 6.0 * f2 + 4.0) / 6.0,
        (-3.0 * f3 + 3.0 * f2 + 3.0 * f + 1.0) / 6.0,
        f3 / 6.0,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fp(d: f32) -> Footprint {
        Footprint {
            dsdx: d,
            dtdx: 0.0,
            dsdy: 0.0,
            dtdy: d,
            width: 1.0,
            blur: 0.0,
        }
    }

    #[test]
    fn level_choice() {
        let none = LevelBlend {
            first: 0,
            second: None,
        };
        assert_eq!(fp(0.0).levels(64, 64, 7), none);
        assert_eq!(fp(1.0 / 64.0).levels(64, 64, 7), none);
        assert_eq!(fp(4.0 / 64.0).levels(64, 64, 7).first, 2);
        assert_eq!(fp(f32::INFINITY).levels(64, 64, 7).first, 6);
        assert_eq!(fp(f32::NAN).levels(64, 64, 7), none);
        let b = fp(3.0 / 64.0).levels(64, 64, 7);
        assert_eq!(b.first, 1);
        let (l, w) = b.second.unwrap();
        assert_eq!(l, 2);
        assert!((w - (3.0f32.log2() - 1.0)).abs() < 1e-5);
    }

    #[test]
    fn bspline_sums_to_one() {
        for f in [0.0, 0.25, 0.5, 0.999] {
            let s: f32 = bspline_weights(f).iter().sum();
            assert!((s - 1.0).abs() < 1e-6);
        }
    }
}
