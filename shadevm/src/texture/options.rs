//! Per-lookup options: the subset of OIIO's `TextureOpt` that OSL's `texture()` sets.

use super::wrap::Wrap;

/// Interpolation within one MIP level (OSL's `"interp"` argument).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Interp {
    /// The texel containing the point (no blending within a level).
    Closest,
    /// 2x2 texels, weighted by distance to pixel centres.
    Bilinear,
    /// 4x4 texels with uniform cubic B-spline weights, as OIIO's `sample_bicubic`
    /// (`evalBSplineWeights`). B-splines are smooth but approximating: they do not return
    /// the exact texel value at pixel centres.
    Bicubic,
    /// OIIO's default: bicubic when magnifying (the lookup reads only level 0),
    /// bilinear otherwise, where the extra smoothness is invisible but costs 4x taps.
    #[default]
    SmartBicubic,
}

impl Interp {
    /// Parses an OSL/OIIO interpolation name; `None` if unknown (OIIO ignores unknown names
    /// and keeps its default, which callers get with `.unwrap_or_default()`).
    pub fn from_name(name: &str) -> Option<Self> {
        Some(match name {
            "closest" => Self::Closest,
            "linear" | "bilinear" => Self::Bilinear,
            "cubic" | "bicubic" => Self::Bicubic,
            "smartcubic" | "smartbicubic" => Self::SmartBicubic,
            _ => return None,
        })
    }
}

/// Options of one lookup. `Default` matches OSL's defaults for `texture()`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TextureOpt {
    /// Wrap mode along s (horizontal).
    pub swrap: Wrap,
    /// Wrap mode along t (vertical, t = 0 is the top scanline).
    pub twrap: Wrap,
    /// Interpolation within a MIP level.
    pub interp: Interp,
    /// File channel that lands in `out[0]`.
    pub firstchannel: u32,
    /// When set, a missing or unreadable file is not an error: `out[c]` gets
    /// `missingcolor[c]` (channels past 4 get `missingcolor[3]`) and the lookup returns `Ok`.
    /// This is OIIO's `missingcolor`; OSL passes its `"missingcolor"` here.
    pub missingcolor: Option<[f32; 4]>,
    /// Alpha for a missing file when `missingcolor` is set (OSL's `"missingalpha"`).
    pub missingalpha: f32,
    /// Extra blur, in units of the whole image (OIIO `sblur`/`tblur`): 0.1 widens the
    /// filter by a tenth of the image.
    pub blur: f32,
    /// Multiplier for the derivatives (OIIO `swidth`/`twidth`); 0 point-samples level 0.
    pub width: f32,
    /// Value of requested channels the file does not have (OIIO `fill`, OSL default 0).
    pub fill: f32,
}

impl Default for TextureOpt {
    fn default() -> Self {
        Self {
            swrap: Wrap::Default,
            twrap: Wrap::Default,
            interp: Interp::default(),
            firstchannel: 0,
            missingcolor: None,
            missingalpha: 0.0,
            blur: 0.0,
            width: 1.0,
            fill: 0.0,
        }
    }
}
