//! Film values → `scalarformat` codes.
//!
//! Integer formats are normalised: unsigned maps [0, 1] to [0, max], signed maps
//! [−1, 1] to [−max, max] (symmetric, so 0 stays 0 and the most negative code is
//! unused). Values are rounded half away from zero, then clamped; NaN becomes 0.
//! Floating-point formats keep the value; NaN becomes 0 and values beyond the
//! format's range become its largest finite value, so no pixel is NaN or infinite.

use half::f16;

use super::dither::dither_noise;
use super::format::{PixelData, ScalarFormat};
use crate::camera::PixelRect;

/// One value as an integer code of `format` (an integer format), `noise` in [−½, ½)
/// added before rounding.
pub fn quantize_integer(format: ScalarFormat, v: f32, noise: f64) -> i64 {
    let Some(max) = format.max_code() else {
        return 0;
    };
    if v.is_nan() {
        return 0;
    }
    let min = if format.is_signed() { -max } else { 0 };
    // f64 holds v·max exactly for every format here (24-bit mantissa × 32-bit code).
    let x = (v as f64 * max as f64 + noise).round();
    if x.is_nan() {
        0
    } else {
        (x.clamp(min as f64, max as f64)) as i64
    }
}

pub fn quantize_half(v: f32) -> f16 {
    if v.is_nan() {
        f16::ZERO
    } else {
        f16::from_f32(v.clamp(-65504.0, 65504.0))
    }
}

pub fn quantize_float(v: f32) -> f32 {
    if v.is_nan() {
        0.0
    } else {
        v.clamp(f32::MIN, f32::MAX)
    }
}

/// How the integer formats are dithered; floating-point formats never are.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Dither {
    #[default]
    Off,
    /// Hash noise keyed by image pixel, channel and this seed (e.g. the layer index).
    Hash { seed: u32 },
}

/// Quantises `values` (row-major over `rect`, `channels` per pixel) to `format`.
/// Missing values read as 0; extra ones are ignored.
pub fn quantize(
    format: ScalarFormat,
    rect: PixelRect,
    channels: usize,
    values: &[f32],
    dither: Dither,
) -> PixelData {
    let n = rect.area() as usize * channels;
    let value = |i: usize| values.get(i).copied().unwrap_or(0.0);
    let noise = |i: usize| match dither {
        Dither::Off => 0.0,
        Dither::Hash { seed } => {
            let pixel = i / channels.max(1);
            let w = rect.width().max(1) as usize;
            let x = rect.x0.wrapping_add((pixel % w) as i32);
            let y = rect.y0.wrapping_add((pixel / w) as i32);
            dither_noise(x, y, (i % channels.max(1)) as u32, seed)
        }
    };
    let int = |i: usize| quantize_integer(format, value(i), noise(i));
    match format {
        ScalarFormat::Int8 => PixelData::Int8((0..n).map(|i| int(i) as i8).collect()),
        ScalarFormat::Uint8 => PixelData::Uint8((0..n).map(|i| int(i) as u8).collect()),
        ScalarFormat::Int16 => PixelData::Int16((0..n).map(|i| int(i) as i16).collect()),
        ScalarFormat::Uint16 => PixelData::Uint16((0..n).map(|i| int(i) as u16).collect()),
        ScalarFormat::Int32 => PixelData::Int32((0..n).map(|i| int(i) as i32).collect()),
        ScalarFormat::Uint32 => PixelData::Uint32((0..n).map(|i| int(i) as u32).collect()),
        ScalarFormat::Half => PixelData::Half((0..n).map(|i| quantize_half(value(i))).collect()),
        ScalarFormat::Float => PixelData::Float((0..n).map(|i| quantize_float(value(i))).collect()),
    }
}
